//! Triangle meshes in local coordinates, each with its bounding box and BVH.

use std::sync::atomic::{AtomicU64, Ordering};

use glam::{DVec3, Vec3, Vec3A};
use obvhs::{aabb::Aabb as BvhAabb, cwbvh::CwBvh, ray::Ray as BvhRay};
use riss_math::{Aabb, Ray, TriangleHit, WatertightRay};

use crate::SceneError;
use crate::bvh::{build_cwbvh_over, bvh_direction, split_slivers};

/// Triangles at most this many: a BVH costs more than it saves.
const BRUTE_FORCE_TRIANGLES: usize = 8;

/// A triangle mesh: f32 positions in local space, triangles as index triples, optional
/// normals, a colour; with its local bounding box and a BVH built once (refitted when
/// vertices move, see [`Mesh::move_vertices`]).
#[derive(Clone)]
pub struct Mesh {
    pub(crate) name: String,
    pub(crate) positions: Vec<Vec3>,
    pub(crate) triangles: Vec<[u32; 3]>,
    pub(crate) normals: Option<Vec<Vec3>>,
    pub(crate) color: [f32; 4],
    pub(crate) local_aabb: Aabb,
    pub(crate) bvh: Option<CwBvh>,
    pub(crate) revision: u64,
}

/// Source of [`Mesh::revision`] numbers: one per content, process-wide.
static NEXT_REVISION: AtomicU64 = AtomicU64::new(1);

/// A revision number no mesh content has had yet.
pub(crate) fn next_revision() -> u64 {
    NEXT_REVISION.fetch_add(1, Ordering::Relaxed)
}

impl std::fmt::Debug for Mesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mesh")
            .field("name", &self.name)
            .field("vertices", &self.positions.len())
            .field("triangles", &self.triangles.len())
            .field("local_aabb", &self.local_aabb)
            .finish()
    }
}

impl Mesh {
    /// Builds a mesh and its BVH. `indices` holds three vertex indices per triangle.
    ///
    /// Errors: a non-finite position, an index out of range, an index count that is not
    /// a multiple of three, or normals whose count differs from the positions'.
    pub fn new(
        name: impl Into<String>,
        positions: Vec<Vec3>,
        indices: &[u32],
        normals: Option<Vec<Vec3>>,
        color: [f32; 4],
    ) -> Result<Self, SceneError> {
        let name = name.into();
        if let Some(index) = positions.iter().position(|p| !p.is_finite()) {
            return Err(SceneError::InvalidMesh {
                mesh: name,
                message: format!("position {index} is not finite"),
            });
        }
        if !indices.len().is_multiple_of(3) {
            return Err(SceneError::InvalidMesh {
                mesh: name,
                message: format!("{} indices is not a multiple of 3", indices.len()),
            });
        }
        if let Some(bad) = indices.iter().find(|&&i| i as usize >= positions.len()) {
            return Err(SceneError::InvalidMesh {
                mesh: name,
                message: format!("index {bad} out of range for {} vertices", positions.len()),
            });
        }
        if let Some(n) = &normals
            && n.len() != positions.len()
        {
            return Err(SceneError::InvalidMesh {
                mesh: name,
                message: format!("{} normals for {} vertices", n.len(), positions.len()),
            });
        }
        let triangles: Vec<[u32; 3]> = indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        Ok(Self::from_valid(name, positions, triangles, normals, color))
    }

    /// A mesh from parts already known to be valid (finite positions, indices in range,
    /// one normal per position): computes its box and builds its BVH.
    pub(crate) fn from_valid(
        name: String,
        positions: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
        normals: Option<Vec<Vec3>>,
        color: [f32; 4],
    ) -> Self {
        let mut mesh = Self {
            name,
            positions,
            triangles,
            normals,
            color,
            local_aabb: Aabb::EMPTY,
            bvh: None,
            revision: next_revision(),
        };
        mesh.local_aabb = mesh.used_vertices_box();
        mesh.bvh = mesh.build_bvh();
        mesh
    }

    /// The box of the vertices that triangles use.
    pub(crate) fn used_vertices_box(&self) -> Aabb {
        Aabb::from_points(
            self.triangles
                .iter()
                .flat_map(|t| t.iter().map(|&i| self.positions[i as usize])),
        )
    }

    /// The padding every triangle box of the BVH gets (see [`Mesh::build_bvh`]).
    pub(crate) fn bvh_padding(&self) -> Vec3 {
        Vec3::splat((self.local_aabb.size().max_element() * 1e-5).max(1e-6))
    }

    /// The padded box of one triangle, as the BVH holds it.
    pub(crate) fn triangle_box(&self, triangle: usize, padding: Vec3) -> BvhAabb {
        let [a, b, c] = self.triangles[triangle];
        let (a, b, c) = (self.vertex(a), self.vertex(b), self.vertex(c));
        BvhAabb::new(
            (a.min(b).min(c) - padding).into(),
            (a.max(b).max(c) + padding).into(),
        )
    }

    pub(crate) fn build_bvh(&self) -> Option<CwBvh> {
        if self.triangles.len() <= BRUTE_FORCE_TRIANGLES {
            return None;
        }
        // obvhs quantises child boxes relative to their parent's extent; a box with no
        // extent on an axis (any flat, axis-aligned mesh) breaks that and rays miss.
        // Padding every triangle box by a tiny fraction of the mesh keeps boxes solid.
        let padding = self.bvh_padding();
        // Sliver triangles get several references (see `split_slivers`); a triangle
        // then appears more than once in `primitive_indices`.
        let (boxes, primitives) = split_slivers(
            self.triangles.len(),
            |t| self.triangles[t].map(|v| self.vertex(v).into()),
            padding.into(),
        );
        let mut bvh = build_cwbvh_over(&boxes, primitives, 3)?;
        // The conversion reserves a node per primitive; keep only what is used.
        bvh.nodes.shrink_to_fit();
        bvh.primitive_indices.shrink_to_fit();
        Some(bvh)
    }

    /// The mesh name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Vertex positions in local space.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Triangles as vertex index triples, in file order (triangle index = position here).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Per-vertex normals, if any.
    pub fn normals(&self) -> Option<&[Vec3]> {
        self.normals.as_deref()
    }

    /// Linear RGBA colour.
    pub fn color(&self) -> [f32; 4] {
        self.color
    }

    /// A number that changes whenever the mesh's content does (new meshes and every
    /// in-place vertex move get a new one): what a renderer compares to know it must
    /// upload again.
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The bounding box of the vertices that triangles use, in local space.
    pub fn local_aabb(&self) -> Aabb {
        self.local_aabb
    }

    /// Whether picking uses a BVH (false for tiny meshes, and for the pathological case of
    /// a BVH deeper than obvhs can traverse).
    pub fn has_bvh(&self) -> bool {
        self.bvh.is_some()
    }

    /// Number of triangle references in the BVH (0 without one): the triangle count, plus
    /// one for every extra piece a sliver triangle was split into.
    pub fn bvh_reference_count(&self) -> usize {
        self.bvh.as_ref().map_or(0, |b| b.primitive_indices.len())
    }

    /// Number of CwBvh nodes (0 without a BVH).
    pub fn bvh_node_count(&self) -> usize {
        self.bvh.as_ref().map_or(0, |b| b.nodes.len())
    }

    /// Bytes held by this mesh (positions, triangles, normals, BVH), for memory reports.
    pub fn heap_bytes(&self) -> usize {
        let bvh = self.bvh.as_ref().map_or(0, |b| {
            b.nodes.capacity() * size_of::<obvhs::cwbvh::node::CwBvhNode>()
                + b.primitive_indices.capacity() * 4
        });
        self.positions.capacity() * 12
            + self.triangles.capacity() * 12
            + self.normals.as_ref().map_or(0, |n| n.capacity() * 12)
            + self.name.capacity()
            + bvh
    }

    fn vertex(&self, index: u32) -> Vec3 {
        self.positions[index as usize]
    }

    /// The mesh's BVH (none for very small meshes, or when it could not be built safely).
    pub(crate) fn bvh(&self) -> Option<&CwBvh> {
        self.bvh.as_ref()
    }

    /// The corners of triangle `triangle` in f64.
    pub fn triangle_vertices(&self, triangle: usize) -> [DVec3; 3] {
        let [a, b, c] = self.triangles[triangle];
        [
            self.vertex(a).as_dvec3(),
            self.vertex(b).as_dvec3(),
            self.vertex(c).as_dvec3(),
        ]
    }

    /// Tests one triangle with the watertight test.
    fn test_triangle(
        &self,
        ray: &WatertightRay,
        triangle: usize,
        t_max: f64,
    ) -> Option<TriangleHit> {
        let [a, b, c] = self.triangle_vertices(triangle);
        ray.intersect(a, b, c, t_max)
    }

    /// Calls `visit` for every triangle the local ray hits with t in [t_min, t_max]
    /// (local units). `visit` returns the new t_max (nearest-hit search shrinks it; an
    /// all-hits search returns it unchanged).
    pub(crate) fn raycast(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        mut visit: impl FnMut(usize, TriangleHit) -> f64,
    ) {
        let Some(box_range) = self.local_aabb.intersect_ray(ray, t_max) else {
            return;
        };
        if box_range.t_exit < t_min {
            return;
        }
        let watertight = WatertightRay::new(ray);
        let mut t_max = t_max;
        let Some(bvh) = &self.bvh else {
            for triangle in 0..self.triangles.len() {
                if let Some(hit) = self.test_triangle(&watertight, triangle, t_max)
                    && hit.t >= t_min
                {
                    t_max = visit(triangle, hit);
                }
            }
            return;
        };
        // Start the f32 traversal ray where it enters the mesh box, so that its rounding
        // is relative to the mesh's size, not to the distance of the camera. A small step
        // back keeps triangles on the box face.
        let extent = self.local_aabb.size().max_element() as f64;
        let start = (box_range.t_enter.max(t_min) - 1e-3 * extent).max(0.0);
        let origin = ray.at(start);
        let direction = ray.direction();
        let bvh_ray = BvhRay::new(
            Vec3A::new(origin.x as f32, origin.y as f32, origin.z as f32),
            // + 0.0 turns -0.0 into +0.0 (see `bvh_direction`).
            bvh_direction(direction),
            0.0,
            f32::INFINITY,
        );
        let mut hit_record = obvhs::ray::RayHit::none();
        bvh.ray_traverse(bvh_ray, &mut hit_record, |_, slot| {
            let triangle = bvh.primitive_indices[slot] as usize;
            if let Some(hit) = self.test_triangle(&watertight, triangle, t_max)
                && hit.t >= t_min
            {
                t_max = visit(triangle, hit);
            }
            // obvhs prunes boxes beyond the returned distance (in its shifted frame);
            // round up and widen so that boxes touching the current best are still
            // entered (ties on shared edges are resolved by the caller).
            if t_max.is_finite() {
                let local = (t_max - start) as f32;
                local.next_up() + 1e-6 * extent as f32 + local.abs() * 1e-6
            } else {
                f32::INFINITY
            }
        });
    }
}

/// Area-weighted vertex normals of a flat index list (three per triangle); see
/// [`riss_math::area_weighted_normals`].
pub fn compute_vertex_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    riss_math::area_weighted_normals(positions, indices.as_chunks::<3>().0)
}
