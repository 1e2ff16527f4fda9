//! Mesh data on the GPU: vertices, triangles and edges, uploaded once and shared (the
//! handle is an `Arc`) by every view and every instance that draws the mesh.
//!
//! Edges are extracted once at upload:
//! - *feature edges*, drawn over shaded triangles: boundary edges (one triangle), creases
//!   (the normals of the two triangles differ by more than the crease angle) and
//!   non-manifold edges (three or more triangles);
//! - *all edges*, drawn in wireframe mode: every triangle edge once.
//!
//! Edges are found by vertex *position*, not index, so that vertices split for normals or
//! texture seams do not turn into boundaries.

use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use glam::{DVec3, Vec3};
use riss_math::Aabb;

use crate::RenderError;
use crate::gpu::Vertex;

/// The crease angle riss uses: edges whose faces meet at more than 60 degrees are drawn.
/// Machined parts (90 degree edges) keep their outlines; scanned surfaces, whose noise
/// folds at 30 to 60 degrees everywhere, do not turn into black speckle.
pub const DEFAULT_CREASE_ANGLE: f32 = std::f32::consts::PI / 3.0;

/// Mesh data in local coordinates, as the app hands it to [`crate::Renderer::upload_mesh`].
#[derive(Debug, Clone, Copy)]
pub struct MeshData<'a> {
    /// Vertex positions (f32, local space).
    pub positions: &'a [Vec3],
    /// Triangles as vertex index triples; a triangle's index is its position here, and
    /// it is what the id buffer reports.
    pub triangles: &'a [[u32; 3]],
    /// Per-vertex normals for smooth shading; `None` computes area-weighted ones.
    /// Non-finite or zero normals are replaced by computed ones.
    pub normals: Option<&'a [Vec3]>,
}

/// Line lists of a mesh, as vertex index pairs.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct MeshEdges {
    /// Boundary, crease and non-manifold edges.
    pub feature: Vec<[u32; 2]>,
    /// Every triangle edge, once.
    pub all: Vec<[u32; 2]>,
}

/// Finds the feature edges and all edges of a triangle mesh (see the module docs).
/// `crease_angle` is in radians. Zero-area triangles do not count as neighbours (their
/// normal is undefined); edges whose two ends have the same position are dropped.
/// Triangles that traverse a shared edge in the same direction (inconsistent winding)
/// have one normal flipped before the angle test, so a flat sheet with mixed winding shows
/// no crease.
pub fn extract_edges(positions: &[Vec3], triangles: &[[u32; 3]], crease_angle: f32) -> MeshEdges {
    // Canonical vertex: the first vertex with the same position (bitwise; -0 and 0 alike).
    let mut first_at: HashMap<[u32; 3], u32> = HashMap::with_capacity(positions.len());
    let canonical: Vec<u32> = positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let key = (*p + Vec3::ZERO).to_array().map(f32::to_bits);
            *first_at.entry(key).or_insert(i as u32)
        })
        .collect();
    let normals: Vec<DVec3> = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| positions[i as usize].as_dvec3());
            (b - a).cross(c - a).normalize_or_zero()
        })
        .collect();
    // (low, high, triangle << 1 | reversed) for every edge of every triangle with area.
    let mut entries: Vec<(u32, u32, u32)> = Vec::with_capacity(triangles.len() * 3);
    for (index, t) in triangles.iter().enumerate() {
        if normals[index] == DVec3::ZERO {
            continue;
        }
        for k in 0..3 {
            let (a, b) = (canonical[t[k] as usize], canonical[t[(k + 1) % 3] as usize]);
            if a == b {
                continue;
            }
            let reversed = u32::from(a > b);
            entries.push((a.min(b), a.max(b), ((index as u32) << 1) | reversed));
        }
    }
    entries.sort_unstable();
    let cos_crease = f64::from(crease_angle).cos();
    let mut edges = MeshEdges::default();
    let mut start = 0;
    while start < entries.len() {
        let (a, b, _) = entries[start];
        let mut end = start + 1;
        while end < entries.len() && entries[end].0 == a && entries[end].1 == b {
            end += 1;
        }
        let group = &entries[start..end];
        let edge = [a, b];
        edges.all.push(edge);
        let feature = match group {
            [_] => true,
            [first, second] => {
                let n1 = normals[(first.2 >> 1) as usize];
                let mut n2 = normals[(second.2 >> 1) as usize];
                // Consistently wound neighbours traverse the edge in opposite directions.
                if (first.2 & 1) == (second.2 & 1) {
                    n2 = -n2;
                }
                n1.dot(n2) < cos_crease
            }
            _ => true,
        };
        if feature {
            edges.feature.push(edge);
        }
        start = end;
    }
    edges
}

static NEXT_MESH_ID: AtomicU64 = AtomicU64::new(1);

/// The GPU buffers of one mesh.
#[derive(Debug)]
pub(crate) struct MeshBuffers {
    pub id: u64,
    /// The renderer that uploaded it.
    pub renderer: u64,
    /// Vertices (position, normal); `None` for a mesh without triangles.
    pub vertices: Option<wgpu::Buffer>,
    pub triangles: Option<wgpu::Buffer>,
    pub feature_edges: Option<wgpu::Buffer>,
    pub all_edges: Option<wgpu::Buffer>,
    pub vertex_count: u32,
    pub triangle_count: u32,
    pub feature_edge_count: u32,
    pub edge_count: u32,
    pub local_aabb: Aabb,
}

/// A mesh uploaded to the GPU. Cloning is cheap (an `Arc`): every view and every
/// instance of the mesh draws from the same buffers.
#[derive(Debug, Clone)]
pub struct GpuMesh {
    pub(crate) buffers: Arc<MeshBuffers>,
}

impl GpuMesh {
    /// A number unique to this upload (for caches keyed by mesh).
    pub fn id(&self) -> u64 {
        self.buffers.id
    }
    /// Number of triangles.
    pub fn triangle_count(&self) -> u32 {
        self.buffers.triangle_count
    }
    /// Number of vertices.
    pub fn vertex_count(&self) -> u32 {
        self.buffers.vertex_count
    }
    /// Number of feature edges (boundary, crease, non-manifold).
    pub fn feature_edge_count(&self) -> u32 {
        self.buffers.feature_edge_count
    }
    /// Number of distinct triangle edges (wireframe).
    pub fn edge_count(&self) -> u32 {
        self.buffers.edge_count
    }
    /// The bounding box of the vertices the triangles use, in local space.
    pub fn local_aabb(&self) -> Aabb {
        self.buffers.local_aabb
    }
    /// Whether two handles share the same buffers.
    pub fn ptr_eq(&self, other: &GpuMesh) -> bool {
        Arc::ptr_eq(&self.buffers, &other.buffers)
    }
}

#[cfg(test)]
impl GpuMesh {
    /// A mesh with a triangle count and a box but no GPU buffers, for the tests of the
    /// CPU planning (culling, records, overlays); drawing it draws nothing.
    pub(crate) fn without_buffers(renderer: u64, triangle_count: u32, local_aabb: Aabb) -> Self {
        Self {
            buffers: Arc::new(MeshBuffers {
                id: NEXT_MESH_ID.fetch_add(1, Ordering::Relaxed),
                renderer,
                vertices: None,
                triangles: None,
                feature_edges: None,
                all_edges: None,
                vertex_count: 0,
                triangle_count,
                feature_edge_count: 0,
                edge_count: 0,
                local_aabb,
            }),
        }
    }
}

fn buffer_with(
    device: &wgpu::Device,
    label: &str,
    contents: &[u8],
    usage: wgpu::BufferUsages,
) -> Option<wgpu::Buffer> {
    use wgpu::util::DeviceExt;
    (!contents.is_empty()).then(|| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage,
        })
    })
}

/// Validates, extracts edges and uploads.
pub(crate) fn upload(
    device: &wgpu::Device,
    renderer: u64,
    data: &MeshData<'_>,
    edges: Option<&MeshEdges>,
) -> Result<GpuMesh, RenderError> {
    let vertex_count = data.positions.len();
    if vertex_count > u32::MAX as usize || data.triangles.len() > (u32::MAX / 3) as usize {
        return Err(RenderError::InvalidMesh(
            "too many vertices or triangles".into(),
        ));
    }
    if let Some(i) = data.positions.iter().position(|p| !p.is_finite()) {
        return Err(RenderError::InvalidMesh(format!(
            "position {i} is not finite"
        )));
    }
    if let Some((t, bad)) = data.triangles.iter().enumerate().find_map(|(t, tri)| {
        tri.iter()
            .find(|&&i| i as usize >= vertex_count)
            .map(|&i| (t, i))
    }) {
        return Err(RenderError::InvalidMesh(format!(
            "triangle {t} uses vertex {bad}, but there are {vertex_count} vertices"
        )));
    }
    if let Some(n) = data.normals
        && n.len() != vertex_count
    {
        return Err(RenderError::InvalidMesh(format!(
            "{} normals for {vertex_count} vertices",
            n.len()
        )));
    }
    let computed = riss_math::area_weighted_normals(data.positions, data.triangles);
    let vertices: Vec<Vertex> = data
        .positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let normal = data
                .normals
                .map(|n| n[i])
                .and_then(|n| n.try_normalize())
                .unwrap_or(computed[i]);
            Vertex {
                position: p.to_array(),
                normal: normal.to_array(),
            }
        })
        .collect();
    let extracted;
    let edges = match edges {
        Some(edges) => {
            if let Some(bad) = edges
                .feature
                .iter()
                .chain(&edges.all)
                .flatten()
                .find(|&&i| i as usize >= vertex_count)
            {
                return Err(RenderError::InvalidMesh(format!(
                    "an edge uses vertex {bad}, but there are {vertex_count} vertices"
                )));
            }
            edges
        }
        None => {
            extracted = extract_edges(data.positions, data.triangles, DEFAULT_CREASE_ANGLE);
            &extracted
        }
    };
    let local_aabb = Aabb::from_points(
        data.triangles
            .iter()
            .flat_map(|t| t.iter().map(|&i| data.positions[i as usize])),
    );
    let has_triangles = !data.triangles.is_empty();
    let index = wgpu::BufferUsages::INDEX;
    let buffers = MeshBuffers {
        id: NEXT_MESH_ID.fetch_add(1, Ordering::Relaxed),
        renderer,
        vertices: if has_triangles {
            buffer_with(
                device,
                "riss mesh vertices",
                bytemuck::cast_slice(&vertices),
                wgpu::BufferUsages::VERTEX,
            )
        } else {
            None
        },
        triangles: buffer_with(
            device,
            "riss mesh triangles",
            bytemuck::cast_slice(data.triangles),
            index,
        ),
        feature_edges: buffer_with(
            device,
            "riss mesh feature edges",
            bytemuck::cast_slice(&edges.feature),
            index,
        ),
        all_edges: buffer_with(
            device,
            "riss mesh edges",
            bytemuck::cast_slice(&edges.all),
            index,
        ),
        vertex_count: vertex_count as u32,
        triangle_count: data.triangles.len() as u32,
        feature_edge_count: edges.feature.len() as u32,
        edge_count: edges.all.len() as u32,
        local_aabb,
    };
    Ok(GpuMesh {
        buffers: Arc::new(buffers),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit cube with 24 vertices (split per face, as flat-shaded files have it).
    fn split_cube() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for axis in 0..3 {
            for sign in [-1.0f32, 1.0] {
                let n =
                    Vec3::from_array(std::array::from_fn(|i| if i == axis { sign } else { 0.0 }));
                let u = Vec3::from_array(std::array::from_fn(|i| {
                    if i == (axis + 1) % 3 { 1.0 } else { 0.0 }
                }));
                let v = n.cross(u);
                let base = positions.len() as u32;
                for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                    positions.push(0.5 * (n + a * u + b * v));
                }
                triangles.push([base, base + 1, base + 2]);
                triangles.push([base, base + 2, base + 3]);
            }
        }
        (positions, triangles)
    }

    #[test]
    fn a_cube_has_twelve_feature_edges_and_eighteen_edges() {
        let (positions, triangles) = split_cube();
        let edges = extract_edges(&positions, &triangles, DEFAULT_CREASE_ANGLE);
        // 12 cube edges are creases (90 degrees); the 6 face diagonals are flat.
        assert_eq!(edges.feature.len(), 12);
        assert_eq!(edges.all.len(), 18);
    }

    #[test]
    fn a_quad_has_four_boundary_edges_and_no_inner_one() {
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        let edges = extract_edges(&positions, &[[0, 1, 2], [0, 2, 3]], DEFAULT_CREASE_ANGLE);
        assert_eq!(edges.feature.len(), 4);
        assert!(!edges.feature.contains(&[0, 2]));
        assert_eq!(edges.all.len(), 5);
        // Mixed winding on a flat quad is still flat.
        let edges = extract_edges(&positions, &[[0, 1, 2], [0, 3, 2]], DEFAULT_CREASE_ANGLE);
        assert_eq!(edges.feature.len(), 4);
    }

    #[test]
    fn a_shallow_fold_is_not_a_crease_and_a_steep_one_is() {
        for (degrees, expect_crease) in [(50.0f32, false), (70.0, true)] {
            let angle = degrees.to_radians();
            let positions = vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(-1.0, 0.0, 0.0),
                Vec3::new(angle.cos(), 0.0, angle.sin()),
            ];
            let triangles = [[0, 1, 2], [0, 3, 1]];
            let edges = extract_edges(&positions, &triangles, DEFAULT_CREASE_ANGLE);
            assert_eq!(edges.feature.contains(&[0, 1]), expect_crease, "{degrees}");
        }
    }

    #[test]
    fn degenerate_triangles_add_no_edges() {
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
        let edges = extract_edges(&positions, &[[0, 1, 2], [0, 0, 1]], DEFAULT_CREASE_ANGLE);
        assert!(edges.all.is_empty() && edges.feature.is_empty());
    }

    #[test]
    fn normals_are_unit_and_isolated_vertices_get_z() {
        let (positions, triangles) = split_cube();
        let mut positions = positions;
        positions.push(Vec3::splat(9.0));
        let normals = riss_math::area_weighted_normals(&positions, &triangles);
        assert!(normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-6));
        assert_eq!(*normals.last().unwrap(), Vec3::Z);
    }
}
