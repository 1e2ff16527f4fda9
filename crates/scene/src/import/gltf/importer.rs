//! The importer proper: the node hierarchy (checked to be a forest, walked with an
//! explicit stack) and the meshes, whose triangle primitives are merged in file order.

use std::borrow::Cow;
use std::path::Path;

use glam::Vec3;
use gltf::json;
use gltf::json::mesh::{Mode, Semantic};
use gltf::json::validation::Checked;

use super::meshopt::CompressedView;
use super::nodes::{node_transform, node_visible};
use super::{Ctx, MAX_ELEMENTS};
use crate::import::{ImportError, ImportedMesh, ImportedNode, ImportedScene};

/// One import in progress: the validated document, where its buffers come from, and the
/// scene-wide element counts so far.
pub(super) struct Importer<'a> {
    /// Where errors and warnings go.
    pub(super) ctx: Ctx,
    /// The validated document.
    pub(super) root: json::Root,
    /// The folder external buffers are read from; `None` refuses them.
    pub(super) base_dir: Option<&'a Path>,
    /// The GLB BIN chunk and its byte offset in the file.
    pub(super) bin: Option<(&'a [u8], usize)>,
    /// Loaded buffer data, each cut to its declared `byteLength`; loaded on first use so
    /// that a missing file no mesh uses does not fail the import. Decoded compressed
    /// buffer views follow the file's buffers, one slot each.
    pub(super) buffers: Vec<Option<Cow<'a, [u8]>>>,
    /// Each buffer view's meshopt compression record, if it has one.
    pub(super) compressed: Vec<Option<CompressedView>>,
    /// Compressed buffer views decoded so far, and their slots in `buffers`.
    pub(super) decoded_views: Vec<(usize, usize)>,
    /// Vertices of the meshes read so far.
    pub(super) total_vertices: usize,
    /// Triangle-list indices of the meshes read so far.
    pub(super) total_indices: usize,
}

/// Whether the normals given in the file can be used for a whole mesh.
enum NormalsState {
    /// Every triangle primitive so far has finite, non-zero normals.
    Usable,
    /// The primitive at this pointer has no NORMAL attribute.
    Missing(String),
    /// The NORMAL accessor at this pointer has non-finite or zero-length normals.
    Bad(String),
}

/// KHR_draco_mesh_compression, which riss does not decode (decision 0009).
pub(super) const DRACO: &str = "KHR_draco_mesh_compression";

impl Importer<'_> {
    /// Whether the file lists `name` in `extensionsUsed`.
    pub(super) fn uses_extension(&self, name: &str) -> bool {
        self.root.extensions_used.iter().any(|e| e == name)
    }

    /// Imports the default scene's hierarchy and the meshes it uses.
    pub(super) fn run(mut self) -> Result<ImportedScene, ImportError> {
        let parents = self.check_hierarchy()?;
        let roots = self.scene_roots(&parents)?;

        // Depth-first, children in file order, with an explicit stack: parents come before
        // their children, and input depth never becomes call-stack depth. The hierarchy
        // check above guarantees every node is reached at most once.
        let mut nodes = Vec::new();
        let mut node_meshes: Vec<Option<usize>> = Vec::new();
        let mut stack: Vec<(usize, Option<usize>)> =
            roots.iter().rev().map(|&r| (r, None)).collect();
        while let Some((index, parent)) = stack.pop() {
            let node = &self.root.nodes[index];
            let (translation, rotation, scale) = node_transform(&mut self.ctx, index, node)?;
            let visible = node_visible(&mut self.ctx, index, node);
            let name = node.name.clone().unwrap_or_else(|| format!("node{index}"));
            let out_index = nodes.len();
            nodes.push(ImportedNode {
                name,
                parent,
                translation,
                rotation,
                scale,
                mesh: None,
                visible,
            });
            node_meshes.push(node.mesh.map(|m| m.value()));
            if let Some(children) = &node.children {
                stack.extend(children.iter().rev().map(|c| (c.value(), Some(out_index))));
            }
        }

        // Each glTF mesh used becomes one ImportedMesh, in glTF index order, shared by
        // every node that uses it (instancing).
        let mut used: Vec<usize> = node_meshes.iter().flatten().copied().collect();
        used.sort_unstable();
        used.dedup();
        let mut mesh_map = vec![None; self.root.meshes.len()];
        let mut meshes = Vec::with_capacity(used.len());
        for m in used {
            let Some(slot) = mesh_map.get_mut(m) else {
                return Err(self
                    .ctx
                    .error(format!("/meshes/{m}"), "mesh index out of range"));
            };
            *slot = Some(meshes.len());
            meshes.push(self.import_mesh(m)?);
        }
        for (node, gltf_mesh) in nodes.iter_mut().zip(node_meshes) {
            node.mesh = gltf_mesh.and_then(|m| mesh_map.get(m).copied().flatten());
        }

        Ok(ImportedScene {
            nodes,
            meshes,
            warnings: self.ctx.warnings,
        })
    }

    /// Checks that the nodes form disjoint trees (what glTF requires) and returns each
    /// node's parent and its slot in the parent's `children`.
    ///
    /// Checking the whole node array, not just the scene, means no later walk can loop.
    fn check_hierarchy(&self) -> Result<Vec<Option<(usize, usize)>>, ImportError> {
        let nodes = &self.root.nodes;
        let mut parents: Vec<Option<(usize, usize)>> = vec![None; nodes.len()];
        for (p, node) in nodes.iter().enumerate() {
            for (k, child) in node.children.iter().flatten().enumerate() {
                let c = child.value();
                let pointer = format!("/nodes/{p}/children/{k}");
                if c >= nodes.len() {
                    return Err(self
                        .ctx
                        .error(pointer, format!("node index {c} is out of range")));
                }
                if c == p {
                    return Err(self
                        .ctx
                        .error(pointer, format!("node {p} is its own child")));
                }
                if let Some((q, j)) = parents[c] {
                    return Err(self.ctx.error(
                        pointer,
                        format!(
                            "node {c} already has a parent (/nodes/{q}/children/{j}); a glTF \
                             node may have only one parent"
                        ),
                    ));
                }
                parents[c] = Some((p, k));
            }
        }

        // With one parent per node, a node lies in a tree exactly when walking up its
        // parents ends at a root; otherwise the walk enters a cycle. Each node is walked
        // once: 0 = unknown, 1 = on the current walk, 2 = known to reach a root.
        let mut state = vec![0u8; nodes.len()];
        let mut walk: Vec<usize> = Vec::new();
        for start in 0..nodes.len() {
            let mut current = start;
            walk.clear();
            loop {
                match state[current] {
                    2 => break,
                    1 => {
                        // `current` was reached again: the walk closed a cycle.
                        let (parent, slot) = parents[current].unwrap_or((current, 0));
                        let first = walk.iter().position(|&n| n == current).unwrap_or(0);
                        let cycle: Vec<String> = walk[first..]
                            .iter()
                            .take(8)
                            .map(|n| n.to_string())
                            .collect();
                        return Err(self.ctx.error(
                            format!("/nodes/{parent}/children/{slot}"),
                            format!(
                                "the node hierarchy has a cycle (child to parent: {}{}); glTF \
                                 nodes must form trees",
                                cycle.join(" -> "),
                                if walk.len() - first > 8 {
                                    " -> ..."
                                } else {
                                    ""
                                }
                            ),
                        ));
                    }
                    _ => {
                        state[current] = 1;
                        walk.push(current);
                        match parents[current] {
                            Some((parent, _)) => current = parent,
                            None => break,
                        }
                    }
                }
            }
            for &n in &walk {
                state[n] = 2;
            }
        }
        Ok(parents)
    }

    /// The root nodes to import: the default scene's, scene 0's, or every root node.
    fn scene_roots(&self, parents: &[Option<(usize, usize)>]) -> Result<Vec<usize>, ImportError> {
        let scene = match self.root.scene {
            Some(index) => Some(index.value()),
            None if !self.root.scenes.is_empty() => Some(0),
            None => None,
        };
        let Some(s) = scene else {
            return Ok((0..parents.len())
                .filter(|&n| parents[n].is_none())
                .collect());
        };
        let Some(scene) = self.root.scenes.get(s) else {
            return Err(self
                .ctx
                .error("/scene", format!("scene index {s} is out of range")));
        };
        let mut seen = vec![false; parents.len()];
        let mut roots = Vec::with_capacity(scene.nodes.len());
        for (k, node) in scene.nodes.iter().enumerate() {
            let n = node.value();
            let pointer = format!("/scenes/{s}/nodes/{k}");
            match (parents.get(n), seen.get(n)) {
                (None, _) | (_, None) => {
                    return Err(self
                        .ctx
                        .error(pointer, format!("node index {n} is out of range")));
                }
                (Some(Some((p, j))), _) => {
                    return Err(self.ctx.error(
                        pointer,
                        format!(
                            "node {n} is a root of scene {s} but also a child of node {p} \
                             (/nodes/{p}/children/{j})"
                        ),
                    ));
                }
                (_, Some(true)) => {
                    return Err(self
                        .ctx
                        .error(pointer, format!("node {n} is listed twice in scene {s}")));
                }
                _ => {}
            }
            seen[n] = true;
            roots.push(n);
        }
        Ok(roots)
    }

    /// Imports glTF mesh `m`: its triangle primitives merged, in order, into one mesh.
    fn import_mesh(&mut self, m: usize) -> Result<ImportedMesh, ImportError> {
        let Some(mesh) = self.root.meshes.get(m) else {
            return Err(self
                .ctx
                .error(format!("/meshes/{m}"), "mesh index out of range"));
        };
        let name = mesh.name.clone().unwrap_or_else(|| format!("mesh{m}"));
        let primitive_count = mesh.primitives.len();

        let mut positions: Vec<Vec3> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut given_normals: Vec<Vec3> = Vec::new();
        let mut normals = NormalsState::Usable;
        let mut any_normals_given = false;
        let mut triangle_primitives = 0usize;
        let mut color: Option<[f32; 4]> = None;

        for p in 0..primitive_count {
            let prim_ptr = format!("/meshes/{m}/primitives/{p}");
            let primitive = &self.root.meshes[m].primitives[p];
            let mode = match primitive.mode {
                Checked::Valid(mode) => mode,
                Checked::Invalid => {
                    return Err(self.ctx.error(format!("{prim_ptr}/mode"), "invalid mode"));
                }
            };
            if !matches!(
                mode,
                Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
            ) {
                self.ctx.warn(
                    &prim_ptr,
                    format!("{mode:?} primitive skipped (riss imports triangles only)"),
                );
                continue;
            }
            let Some(position_accessor) = primitive
                .attributes
                .get(&Checked::Valid(Semantic::Positions))
                .map(|a| a.value())
            else {
                return Err(self.ctx.error(
                    format!("{prim_ptr}/attributes"),
                    "primitive has no POSITION attribute",
                ));
            };
            let normal_accessor = primitive
                .attributes
                .get(&Checked::Valid(Semantic::Normals))
                .map(|a| a.value());
            let index_accessor = primitive.indices.map(|a| a.value());
            let material = primitive.material.map(|a| a.value());

            if color.is_none() {
                color = Some(self.base_color(material)?);
            }

            // Positions: within the scene-wide vertex budget (checked on the declared
            // count, before anything is read; a count over the limit by itself is the
            // accessor's error), and finite.
            let pos_ptr = format!("{prim_ptr}/attributes/POSITION");
            let declared = self.declared_count(position_accessor);
            if declared <= MAX_ELEMENTS as u64
                && (self.total_vertices as u64).saturating_add(declared) > MAX_ELEMENTS as u64
            {
                return Err(self.ctx.error(
                    pos_ptr,
                    format!(
                        "the file has more than {MAX_ELEMENTS} vertices in all (this primitive \
                         adds {declared} to {})",
                        self.total_vertices
                    ),
                ));
            }
            let prim_positions = self.read_vec3(position_accessor, &pos_ptr)?;
            self.warn_missing_bounds(position_accessor, &prim_positions);
            if let Some((k, v)) = prim_positions
                .iter()
                .enumerate()
                .find(|(_, v)| !v.iter().all(|c| c.is_finite()))
            {
                return Err(self.ctx.error(
                    pos_ptr,
                    format!(
                        "vertex {k} is ({}, {}, {}); positions must be finite",
                        v[0], v[1], v[2]
                    ),
                ));
            }
            let vertex_count = prim_positions.len();
            self.total_vertices = self.total_vertices.saturating_add(vertex_count);

            // Indices: the triangle list they make within the scene-wide budget (checked
            // on the declared count, before reading), each below the vertex count.
            let idx_ptr = format!("{prim_ptr}/indices");
            let declared = index_accessor.map_or(vertex_count as u64, |a| self.declared_count(a));
            let declared_triangle_indices = match mode {
                Mode::Triangles => declared / 3 * 3,
                _ => declared.saturating_sub(2).saturating_mul(3),
            };
            if declared <= MAX_ELEMENTS as u64
                && (self.total_indices as u64).saturating_add(declared_triangle_indices)
                    > MAX_ELEMENTS as u64
            {
                return Err(self.ctx.error(
                    idx_ptr,
                    format!(
                        "the file has more than {MAX_ELEMENTS} triangle indices in all (this \
                         primitive adds {declared_triangle_indices} to {})",
                        self.total_indices
                    ),
                ));
            }
            let local: Vec<u32> = match index_accessor {
                Some(a) => {
                    let local = self.read_indices(a, &idx_ptr)?;
                    if let Some((k, &i)) = local
                        .iter()
                        .enumerate()
                        .find(|(_, i)| **i as usize >= vertex_count)
                    {
                        return Err(self.ctx.error(
                            idx_ptr,
                            format!(
                                "index {k} is {i}, but the primitive has {vertex_count} vertices"
                            ),
                        ));
                    }
                    local
                }
                // Non-indexed: vertices in order. vertex_count <= MAX_ELEMENTS < 2^32.
                None => (0..vertex_count as u32).collect(),
            };

            // Triangle list, offset by the vertices already merged.
            let triangle_count = match mode {
                Mode::Triangles => local.len() / 3,
                _ => local.len().saturating_sub(2),
            };
            self.total_indices = self.total_indices.saturating_add(triangle_count * 3);
            if self.total_indices > MAX_ELEMENTS {
                return Err(self.ctx.error(
                    idx_ptr,
                    format!("the file has more than {MAX_ELEMENTS} triangle indices in all"),
                ));
            }
            let leftover = match mode {
                Mode::Triangles => local.len() % 3,
                _ if local.len() < 3 => local.len(),
                _ => 0,
            };
            if leftover != 0 {
                self.ctx.warn(
                    &idx_ptr,
                    format!("{leftover} index(es) that make no whole triangle were ignored"),
                );
            }
            let base = positions.len() as u32;
            indices.reserve(triangle_count * 3);
            append_triangles(mode, &local, base, &mut indices);
            positions.extend(prim_positions.iter().map(|v| Vec3::from_array(*v)));
            triangle_primitives += 1;

            // Normals: used only when every triangle primitive has usable ones.
            any_normals_given |= normal_accessor.is_some();
            if matches!(normals, NormalsState::Usable) {
                let normal_ptr = format!("{prim_ptr}/attributes/NORMAL");
                match normal_accessor {
                    None => normals = NormalsState::Missing(prim_ptr.clone()),
                    Some(a) => {
                        // The count first: a mismatch reads nothing.
                        let declared = self.declared_count(a);
                        if declared != vertex_count as u64 {
                            return Err(self.ctx.error(
                                normal_ptr,
                                format!(
                                    "NORMAL has {declared} elements but POSITION has \
                                     {vertex_count}"
                                ),
                            ));
                        }
                        let given = self.read_vec3(a, &normal_ptr)?;
                        let unit: Option<Vec<Vec3>> = given
                            .iter()
                            .map(|n| {
                                // Keep normals that are unit to f32 precision as they are
                                // (renormalising moves them by an ulp, and a saved file
                                // would then not read back bit for bit).
                                let n = Vec3::from_array(*n);
                                if (n.length_squared() - 1.0).abs() < 1e-6 {
                                    Some(n)
                                } else {
                                    n.try_normalize()
                                }
                            })
                            .collect();
                        match unit {
                            Some(unit) => given_normals.extend(unit),
                            None => normals = NormalsState::Bad(normal_ptr),
                        }
                    }
                }
            }
        }

        let normals = match normals {
            NormalsState::Usable if triangle_primitives > 0 => given_normals,
            NormalsState::Usable => Vec::new(),
            NormalsState::Missing(pointer) => {
                // Only worth a warning when some normals were given and are not used.
                if any_normals_given {
                    self.ctx.warn(
                        &pointer,
                        "primitive has no normals, so normals were computed for the whole mesh",
                    );
                }
                crate::compute_vertex_normals(&positions, &indices)
            }
            NormalsState::Bad(pointer) => {
                self.ctx.warn(
                    &pointer,
                    "non-finite or zero-length normals; normals were computed for the whole \
                     mesh",
                );
                crate::compute_vertex_normals(&positions, &indices)
            }
        };

        Ok(ImportedMesh {
            name,
            positions,
            indices,
            normals: Some(normals),
            color: color.unwrap_or([1.0; 4]),
        })
    }

    /// Warns when a POSITION accessor lacks the `min`/`max` glTF requires of it; riss
    /// computes the bounds itself (they are named in the warning), so nothing else changes.
    fn warn_missing_bounds(&mut self, accessor: usize, positions: &[[f32; 3]]) {
        let Some(a) = self.root.accessors.get(accessor) else {
            return;
        };
        if a.min.is_some() && a.max.is_some() {
            return;
        }
        let mut min = [f32::INFINITY; 3];
        let mut max = [f32::NEG_INFINITY; 3];
        for v in positions {
            for k in 0..3 {
                min[k] = min[k].min(v[k]);
                max[k] = max[k].max(v[k]);
            }
        }
        self.ctx.warn(
            &format!("/accessors/{accessor}"),
            format!(
                "POSITION accessor has no min/max; computed from its {} vertices: min {min:?}, \
                 max {max:?}",
                positions.len()
            ),
        );
    }

    /// The base colour factor of a material (glTF's default material is white).
    fn base_color(&mut self, material: Option<usize>) -> Result<[f32; 4], ImportError> {
        let Some(k) = material else {
            return Ok([1.0; 4]);
        };
        let pointer = format!("/materials/{k}/pbrMetallicRoughness/baseColorFactor");
        let Some(material) = self.root.materials.get(k) else {
            return Err(self
                .ctx
                .error(format!("/materials/{k}"), "material index out of range"));
        };
        let factor = material.pbr_metallic_roughness.base_color_factor.0;
        if !factor.iter().all(|c| c.is_finite()) {
            return Err(self.ctx.error(pointer, format!("{factor:?} is not finite")));
        }
        let clamped = factor.map(|c| c.clamp(0.0, 1.0));
        if clamped != factor {
            self.ctx.warn(
                &pointer,
                format!("{factor:?} is outside [0, 1]; clamped to {clamped:?}"),
            );
        }
        Ok(clamped)
    }
}

/// Appends the triangles of a primitive's vertex list, offset by `base`.
///
/// The orders are the glTF specification's (3.7.2.1): strip triangle i is
/// (v[i], v[i + 1 + i % 2], v[i + 2 - i % 2]), so every triangle keeps the strip's winding;
/// fan triangle i is (v[i + 1], v[i + 2], v[0]).
fn append_triangles(mode: Mode, local: &[u32], base: u32, out: &mut Vec<u32>) {
    match mode {
        Mode::Triangles => {
            for tri in local.chunks_exact(3) {
                out.extend(tri.iter().map(|&i| base + i));
            }
        }
        Mode::TriangleStrip => {
            for i in 0..local.len().saturating_sub(2) {
                let odd = i % 2;
                out.extend([local[i], local[i + 1 + odd], local[i + 2 - odd]].map(|v| base + v));
            }
        }
        Mode::TriangleFan => {
            for i in 0..local.len().saturating_sub(2) {
                out.extend([local[i + 1], local[i + 2], local[0]].map(|v| base + v));
            }
        }
        _ => {}
    }
}
