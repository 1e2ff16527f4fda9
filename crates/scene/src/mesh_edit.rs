//! New meshes from a mesh's triangles (delete, separate, duplicate, flip) and vertices
//! moved in place with a refitted BVH: the geometry behind the editor's triangle work.

use glam::{DVec3, Vec3};
use riss_math::Aabb;

use crate::Mesh;
use crate::SceneError;
use crate::bvh::{cwbvh_area, refit_cwbvh_nodes, stale_nodes};
use crate::mesh::next_revision;

/// A bit per index, for "is this triangle (vertex) in the set" in one load.
pub(crate) struct BitSet(Vec<u64>);

impl BitSet {
    /// An empty set of `len` indices.
    pub(crate) fn new(len: usize) -> Self {
        Self(vec![0; len.div_ceil(64)])
    }

    /// A set of `len` indices with `members` in it (those out of range are ignored).
    pub(crate) fn from_members(len: usize, members: impl IntoIterator<Item = u32>) -> Self {
        let mut set = Self::new(len);
        for m in members {
            if (m as usize) < len {
                set.insert(m);
            }
        }
        set
    }

    pub(crate) fn insert(&mut self, i: u32) {
        self.0[i as usize / 64] |= 1 << (i % 64);
    }

    pub(crate) fn contains(&self, i: u32) -> bool {
        self.0
            .get(i as usize / 64)
            .is_some_and(|w| w & (1 << (i % 64)) != 0)
    }
}

/// What moving a fixed set of vertices touches, found once when a vertex drag starts, so
/// that each of its updates ([`Mesh::apply_vertex_move`]) costs in proportion to what
/// moves, not to the mesh: the normals to recompute and the triangles around them, the
/// box of what stays, and the BVH nodes to refit.
#[derive(Debug, Clone)]
pub struct VertexMove {
    vertices: Vec<u32>,
    /// Per moving vertex: whether a triangle uses it (only those count for the box).
    used: Vec<bool>,
    /// The box of the used vertices that do not move.
    still_box: Aabb,
    /// Vertices whose normal is recomputed, and the triangles around each (CSR:
    /// `around[around_start[k]..around_start[k + 1]]`).
    normal_vertices: Vec<u32>,
    around_start: Vec<u32>,
    around: Vec<u32>,
    /// BVH nodes holding a moved triangle, with their ancestors, children first.
    stale_nodes: Vec<u32>,
    /// The BVH padding at planning: a refit keeps it, so the stale nodes are all that
    /// change.
    padding: Vec3,
    /// The mesh's vertex and triangle counts, checked when applied.
    shape: (usize, usize),
}

impl VertexMove {
    /// The vertices that move, in the order [`Mesh::apply_vertex_move`] takes their
    /// positions.
    pub fn vertices(&self) -> &[u32] {
        &self.vertices
    }
}

impl Mesh {
    /// A mesh of `triangles` of this one (indices into [`Mesh::triangles`], kept in the
    /// order given; out of range ones are left out), named `name`: the vertices those
    /// triangles use, renumbered in order of first use, with their normals; the colour is
    /// kept. Its BVH is built.
    pub fn subset(&self, name: impl Into<String>, triangles: &[u32]) -> Mesh {
        let mut remap = vec![u32::MAX; self.positions.len()];
        let mut positions = Vec::new();
        let mut normals = self.normals.as_ref().map(|_| Vec::new());
        let mut kept = Vec::with_capacity(triangles.len());
        for &t in triangles {
            let Some(&corners) = self.triangles.get(t as usize) else {
                continue;
            };
            kept.push(corners.map(|v| {
                let slot = &mut remap[v as usize];
                if *slot == u32::MAX {
                    *slot = positions.len() as u32;
                    positions.push(self.positions[v as usize]);
                    if let (Some(out), Some(from)) = (&mut normals, &self.normals) {
                        out.push(from[v as usize]);
                    }
                }
                *slot
            }));
        }
        Mesh::from_valid(name.into(), positions, kept, normals, self.color)
    }

    /// The triangles of this mesh not in `removed`, in their order (see [`Mesh::subset`]).
    pub fn without(&self, removed: &[u32]) -> Mesh {
        let gone = BitSet::from_members(self.triangles.len(), removed.iter().copied());
        let kept: Vec<u32> = (0..self.triangles.len() as u32)
            .filter(|&t| !gone.contains(t))
            .collect();
        self.subset(self.name.clone(), &kept)
    }

    /// This mesh with the winding of `flipped` triangles reversed and their normals
    /// negated. A vertex that flipped and unflipped triangles share is split in two, so
    /// that each side keeps a normal facing its own way. Triangle indices do not change.
    pub fn flipped(&self, flipped: &[u32]) -> Mesh {
        let count = self.triangles.len();
        let flip = BitSet::from_members(count, flipped.iter().copied());
        let mut positions = self.positions.clone();
        let mut normals = self.normals.clone();
        let mut triangles = self.triangles.clone();
        if let Some(out) = &mut normals {
            let mut in_flipped = BitSet::new(positions.len());
            let mut in_kept = BitSet::new(positions.len());
            for (t, tri) in self.triangles.iter().enumerate() {
                for &v in tri {
                    if flip.contains(t as u32) {
                        in_flipped.insert(v);
                    } else {
                        in_kept.insert(v);
                    }
                }
            }
            // Vertices only flipped triangles use turn round; shared ones get a twin.
            let mut twin = vec![u32::MAX; self.positions.len()];
            for v in 0..self.positions.len() as u32 {
                if !in_flipped.contains(v) {
                    continue;
                }
                if in_kept.contains(v) {
                    twin[v as usize] = positions.len() as u32;
                    positions.push(self.positions[v as usize]);
                    out.push(-self.normals.as_ref().expect("normals")[v as usize]);
                } else {
                    out[v as usize] = -out[v as usize];
                }
            }
            for (t, tri) in triangles.iter_mut().enumerate() {
                if flip.contains(t as u32) {
                    *tri = tri.map(|v| match twin[v as usize] {
                        u32::MAX => v,
                        other => other,
                    });
                }
            }
        }
        for (t, tri) in triangles.iter_mut().enumerate() {
            if flip.contains(t as u32) {
                tri.swap(1, 2);
            }
        }
        Mesh::from_valid(self.name.clone(), positions, triangles, normals, self.color)
    }

    /// Moves vertices in place: `moved` gives (vertex index, new local position; the last
    /// one counts for a vertex given twice). As [`Mesh::apply_vertex_move`] of a plan for
    /// them: normals recomputed around them, the box and the BVH refitted, a new revision.
    ///
    /// Errors (the mesh unchanged): an index out of range or a position that is not
    /// finite.
    pub fn move_vertices(&mut self, moved: &[(u32, Vec3)]) -> Result<(), SceneError> {
        if let Some(&(v, _)) = moved
            .iter()
            .find(|(v, _)| *v as usize >= self.positions.len())
        {
            return Err(SceneError::InvalidMesh {
                mesh: self.name.clone(),
                message: format!("vertex {v} out of range for {}", self.positions.len()),
            });
        }
        let mut target = vec![None; self.positions.len()];
        for &(v, p) in moved {
            target[v as usize] = Some(p);
        }
        let vertices: Vec<u32> = moved.iter().map(|&(v, _)| v).collect();
        let plan = self.plan_vertex_move(&vertices);
        let positions: Vec<Vec3> = plan
            .vertices()
            .iter()
            .map(|&v| target[v as usize].unwrap_or(self.positions[v as usize]))
            .collect();
        self.apply_vertex_move(&plan, &positions)
    }

    /// Plans moving `vertices` (indices out of range are left out; repeats once).
    pub fn plan_vertex_move(&self, vertices: &[u32]) -> VertexMove {
        let count = self.positions.len();
        let moving = BitSet::from_members(count, vertices.iter().copied());
        let mut listed = BitSet::new(count);
        let vertices: Vec<u32> = vertices
            .iter()
            .copied()
            .filter(|&v| {
                let new = (v as usize) < count && !listed.contains(v);
                if new {
                    listed.insert(v);
                }
                new
            })
            .collect();
        let touched = |tri: &[u32; 3]| tri.iter().any(|&v| moving.contains(v));
        let mut affected = BitSet::new(count);
        let mut moved_triangles = BitSet::new(self.triangles.len());
        let mut still_box = Aabb::EMPTY;
        for (t, tri) in self.triangles.iter().enumerate() {
            if touched(tri) {
                moved_triangles.insert(t as u32);
                tri.iter().for_each(|&v| affected.insert(v));
            }
            for &v in tri {
                if !moving.contains(v) {
                    still_box = still_box.including(self.positions[v as usize]);
                }
            }
        }
        let normal_vertices: Vec<u32> = (0..count as u32)
            .filter(|&v| self.normals.is_some() && affected.contains(v))
            .collect();
        let used = vertices.iter().map(|&v| affected.contains(v)).collect();
        // Triangles around each such vertex, grouped by a counting sort.
        let mut slot = vec![u32::MAX; count];
        for (k, &v) in normal_vertices.iter().enumerate() {
            slot[v as usize] = k as u32;
        }
        let mut around_start = vec![0u32; normal_vertices.len() + 1];
        for tri in &self.triangles {
            for &v in tri {
                if slot[v as usize] != u32::MAX {
                    around_start[slot[v as usize] as usize + 1] += 1;
                }
            }
        }
        for k in 0..normal_vertices.len() {
            around_start[k + 1] += around_start[k];
        }
        let mut fill = around_start.clone();
        let mut around = vec![0u32; around_start[normal_vertices.len()] as usize];
        for (t, tri) in self.triangles.iter().enumerate() {
            for &v in tri {
                let k = slot[v as usize];
                if k != u32::MAX {
                    around[fill[k as usize] as usize] = t as u32;
                    fill[k as usize] += 1;
                }
            }
        }
        // Built now if it waits to be (a deferred one would otherwise be built between
        // planning and applying, and its stale nodes missed).
        let stale_nodes = self
            .bvh()
            .map(|bvh| stale_nodes(bvh, |t| moved_triangles.contains(t)))
            .unwrap_or_default();
        VertexMove {
            vertices,
            used,
            still_box,
            normal_vertices,
            around_start,
            around,
            stale_nodes,
            padding: self.bvh_padding(),
            shape: (count, self.triangles.len()),
        }
    }

    /// Puts the planned vertices at `positions` (one per [`VertexMove::vertices`], local):
    /// their normals recomputed, the box and the stale BVH nodes refitted, a new revision.
    /// Costs in proportion to what moves.
    ///
    /// Errors (the mesh unchanged): a plan made for another mesh, a position count that
    /// differs, or a position that is not finite.
    pub fn apply_vertex_move(
        &mut self,
        plan: &VertexMove,
        positions: &[Vec3],
    ) -> Result<(), SceneError> {
        let refuse = |message: String| SceneError::InvalidMesh {
            mesh: self.name.clone(),
            message,
        };
        if plan.shape != (self.positions.len(), self.triangles.len()) {
            return Err(refuse(
                "the vertex move was planned for another mesh".into(),
            ));
        }
        if positions.len() != plan.vertices.len() {
            return Err(refuse(format!(
                "{} positions for {} moving vertices",
                positions.len(),
                plan.vertices.len()
            )));
        }
        if let Some(p) = positions.iter().find(|p| !p.is_finite()) {
            return Err(refuse(format!("a vertex cannot move to {p}")));
        }
        let mut moved_box = Aabb::EMPTY;
        for ((&v, &p), &used) in plan.vertices.iter().zip(positions).zip(&plan.used) {
            self.positions[v as usize] = p;
            if used {
                moved_box = moved_box.including(p);
            }
        }
        if self.normals.is_some() {
            for (k, &v) in plan.normal_vertices.iter().enumerate() {
                let range = plan.around_start[k] as usize..plan.around_start[k + 1] as usize;
                let sum = plan.around[range]
                    .iter()
                    .map(|&t| {
                        let [a, b, c] = self.triangle_vertices(t as usize);
                        (b - a).cross(c - a)
                    })
                    .fold(DVec3::ZERO, |acc, n| acc + n);
                if let (Some(n), Some(normals)) = (sum.try_normalize(), &mut self.normals) {
                    normals[v as usize] = n.as_vec3();
                }
            }
        }
        self.local_aabb = plan.still_box.union(&moved_box);
        let refitted = match self.take_built_bvh() {
            Some(mut bvh) => {
                let ok = refit_cwbvh_nodes(&mut bvh, &plan.stale_nodes, |t| {
                    self.triangle_box(t as usize, plan.padding)
                });
                ok.then_some(bvh)
            }
            None => None,
        };
        match refitted {
            Some(bvh) => self.set_bvh(bvh),
            None => self.reset_bvh(),
        }
        self.revision = next_revision();
        Ok(())
    }

    /// The surface-area measure of the BVH's quality (summed child box areas): a rebuild is
    /// worth it when a refitted tree's measure has grown well past the built one's.
    /// 0 without a BVH.
    pub fn bvh_area(&self) -> f64 {
        self.bvh().map_or(0.0, cwbvh_area)
    }

    /// Builds the BVH anew for the current positions (a refitted tree picks more slowly
    /// the further vertices moved; the editor rebuilds when a vertex move is confirmed).
    pub fn rebuild_bvh(&mut self) {
        self.build_bvh_now();
    }

    /// Renames the mesh.
    pub fn set_name(&mut self, name: impl Into<String>) {
        self.name = name.into();
    }
}
