//! Triangle meshes in local coordinates, each with its bounding box and BVH.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use glam::{DVec3, Vec3, Vec3A};
use obvhs::{aabb::Aabb as BvhAabb, cwbvh::CwBvh, ray::Ray as BvhRay};
use riss_math::{Aabb, Ray, RayInterval, TriangleHit, WatertightRay};

use crate::SceneError;
use crate::bvh::{build_cwbvh_over, bvh_direction, split_slivers};

/// Triangles at most this many: a BVH costs more than it saves.
const BRUTE_FORCE_TRIANGLES: usize = 8;

/// Meshes with more triangles than this get their BVH when first needed (or from a
/// background build, see [`Mesh::mark_bvh_building`]) rather than when they are made: a
/// loaded file can be shown and picked before its big meshes' BVHs are done.
pub(crate) const DEFERRED_BVH_TRIANGLES: usize = 1 << 16;

/// Consecutive triangles per box of the stand-in that picks use while a BVH is being
/// built: triangles near each other in a file lie near each other in space in most meshes
/// (exporters write them surface by surface), so a box over each run of them lets a pick
/// skip most of the mesh; in a mesh without that order it costs little more than testing
/// every triangle.
const STAND_IN_RUN: usize = 256;

/// A mesh's BVH: built with the mesh (small meshes) or later, once (big ones).
#[derive(Default)]
pub(crate) struct MeshBvh {
    built: OnceLock<Option<CwBvh>>,
    /// Set while a background thread builds it: picks meanwhile go through the stand-in
    /// instead of waiting for it.
    building: AtomicBool,
    /// The boxes (padded like the BVH's) of each [`STAND_IN_RUN`] consecutive triangles,
    /// made by the first pick that needs them.
    stand_in: OnceLock<Vec<Aabb>>,
}

impl Clone for MeshBvh {
    fn clone(&self) -> Self {
        // A copy's BVH is its own: built already, or built when it needs one.
        Self {
            built: self.built.clone(),
            building: AtomicBool::new(false),
            stand_in: self.stand_in.clone(),
        }
    }
}

impl MeshBvh {
    /// A slot holding `bvh`, built.
    fn holding(bvh: Option<CwBvh>) -> Self {
        let slot = Self::default();
        let _ = slot.built.set(bvh);
        slot
    }
}

/// A triangle mesh: f32 positions in local space, triangles as index triples, optional
/// normals, a colour; with its local bounding box and a BVH built once (refitted when
/// vertices move, see [`Mesh::move_vertices`]): with the mesh, or for big meshes when
/// first needed or in the background.
#[derive(Clone)]
pub struct Mesh {
    pub(crate) name: String,
    pub(crate) positions: Vec<Vec3>,
    pub(crate) triangles: Vec<[u32; 3]>,
    pub(crate) normals: Option<Vec<Vec3>>,
    pub(crate) color: [f32; 4],
    pub(crate) local_aabb: Aabb,
    pub(crate) bvh: MeshBvh,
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
    /// one normal per position): computes its box and builds its BVH (or, for a big
    /// mesh, leaves it for later).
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
            bvh: MeshBvh::default(),
            revision: next_revision(),
        };
        mesh.local_aabb = mesh.used_vertices_box();
        mesh.reset_bvh();
        mesh
    }

    /// Builds the BVH anew for the current content: now for small meshes, when first
    /// needed for big ones.
    pub(crate) fn reset_bvh(&mut self) {
        self.bvh = if self.triangles.len() > DEFERRED_BVH_TRIANGLES {
            MeshBvh::default()
        } else {
            MeshBvh::holding(self.build_bvh())
        };
    }

    /// Builds the BVH anew for the current content, now, whatever the mesh's size.
    pub(crate) fn build_bvh_now(&mut self) {
        self.bvh = MeshBvh::holding(self.build_bvh());
    }

    /// Puts `bvh` in place (a refitted tree).
    pub(crate) fn set_bvh(&mut self, bvh: CwBvh) {
        self.bvh = MeshBvh::holding(Some(bvh));
    }

    /// Takes the BVH out if it is built (for refitting), leaving none built.
    pub(crate) fn take_built_bvh(&mut self) -> Option<CwBvh> {
        std::mem::take(&mut self.bvh).built.into_inner().flatten()
    }

    /// Whether another thread is building the BVH right now (and it is not done): what
    /// needs it then goes through [`Mesh::stand_in_runs`] rather than wait.
    pub(crate) fn is_bvh_building(&self) -> bool {
        self.bvh.built.get().is_none() && self.bvh.building.load(Ordering::Acquire)
    }

    /// The stand-in's runs: each box (padded like the BVH's) with the triangles it holds.
    pub(crate) fn stand_in_runs(&self) -> impl Iterator<Item = (&Aabb, std::ops::Range<usize>)> {
        let count = self.triangles.len();
        self.stand_in_boxes()
            .iter()
            .enumerate()
            .map(move |(run, b)| (b, run * STAND_IN_RUN..((run + 1) * STAND_IN_RUN).min(count)))
    }

    /// The stand-in's run boxes (see [`STAND_IN_RUN`]), made on first use.
    fn stand_in_boxes(&self) -> &[Aabb] {
        self.bvh.stand_in.get_or_init(|| {
            let padding = self.bvh_padding();
            self.triangles
                .chunks(STAND_IN_RUN)
                .map(|run| {
                    let b = Aabb::from_points(run.iter().flatten().map(|&v| self.vertex(v)));
                    Aabb::new(b.min - padding, b.max + padding)
                })
                .collect()
        })
    }

    /// The BVH if it is built already (none for small meshes without one), without
    /// building it.
    pub(crate) fn built_bvh(&self) -> Option<&CwBvh> {
        self.bvh.built.get().and_then(Option::as_ref)
    }

    /// Whether the BVH is built (or the mesh needs none); false while it waits to be
    /// built on first use or by a background build.
    pub fn is_bvh_ready(&self) -> bool {
        self.bvh.built.get().is_some()
    }

    /// Builds the BVH now if it is not built yet (waiting for a background build that is
    /// under way): for benchmarks and tools that want picking at full speed from the
    /// first ray.
    pub fn ensure_bvh(&self) {
        let _ = self.bvh();
    }

    /// Marks the BVH as being built by another thread, which must then call
    /// [`Mesh::ensure_bvh`]; until it is done, picks test every triangle rather than wait.
    /// Does nothing when it is built already.
    pub(crate) fn mark_bvh_building(&self) {
        if !self.is_bvh_ready() {
            self.bvh.building.store(true, Ordering::Release);
        }
    }

    /// The background build's end: builds (if no one has) and lifts the mark.
    pub(crate) fn finish_bvh_building(&self) {
        self.ensure_bvh();
        self.bvh.building.store(false, Ordering::Release);
    }

    /// The box of the vertices that triangles use.
    pub(crate) fn used_vertices_box(&self) -> Aabb {
        // Used vertices marked first, then one pass along the positions: a gather per
        // triangle corner costs several times more on a big mesh.
        let mut used = vec![false; self.positions.len()];
        for &v in self.triangles.as_flattened() {
            used[v as usize] = true;
        }
        Aabb::from_points(
            self.positions
                .iter()
                .zip(&used)
                .filter(|&(_, &is_used)| is_used)
                .map(|(p, _)| *p),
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
        self.bvh().is_some()
    }

    /// Number of triangle references in the BVH (0 without one): the triangle count, plus
    /// one for every extra piece a sliver triangle was split into.
    pub fn bvh_reference_count(&self) -> usize {
        self.bvh().map_or(0, |b| b.primitive_indices.len())
    }

    /// Number of CwBvh nodes (0 without a BVH).
    pub fn bvh_node_count(&self) -> usize {
        self.bvh().map_or(0, |b| b.nodes.len())
    }

    /// Bytes held by this mesh (positions, triangles, normals, BVH if built), for memory
    /// reports.
    pub fn heap_bytes(&self) -> usize {
        let bvh = self.built_bvh().map_or(0, |b| {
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

    /// The mesh's BVH (none for very small meshes, or when it could not be built safely),
    /// built now if it is not yet (waiting for a background build under way).
    pub(crate) fn bvh(&self) -> Option<&CwBvh> {
        self.bvh.built.get_or_init(|| self.build_bvh()).as_ref()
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
        visit: impl FnMut(usize, TriangleHit) -> f64,
    ) {
        let Some(box_range) = self.local_aabb.intersect_ray(ray, t_max) else {
            return;
        };
        self.raycast_entered(ray, &self.local_aabb, box_range, t_min, t_max, visit);
    }

    /// [`Mesh::raycast`] for a ray whose part inside the mesh's box is known: `box_range`,
    /// the slab test up to `t_max` of `local_box`, a copy of the mesh's local box (so that
    /// the mesh itself is read only where the ray meets it).
    pub(crate) fn raycast_entered(
        &self,
        ray: &Ray,
        local_box: &Aabb,
        box_range: RayInterval,
        t_min: f64,
        t_max: f64,
        mut visit: impl FnMut(usize, TriangleHit) -> f64,
    ) {
        if box_range.t_exit < t_min {
            return;
        }
        let watertight = WatertightRay::new(ray);
        let mut t_max = t_max;
        // While a background thread builds the BVH, every triangle is tested: the same
        // answer (the caller resolves ties), sooner than waiting.
        let bvh = match self.bvh.built.get() {
            Some(built) => built.as_ref(),
            None if self.bvh.building.load(Ordering::Acquire) => None,
            None => self.bvh(),
        };
        let Some(bvh) = bvh else {
            // Every triangle of `range`, each hit handed to `visit`.
            let mut test_range = |range: std::ops::Range<usize>, t_max: &mut f64| {
                for triangle in range {
                    if let Some(hit) = self.test_triangle(&watertight, triangle, *t_max)
                        && hit.t >= t_min
                    {
                        *t_max = visit(triangle, hit);
                    }
                }
            };
            if self.triangles.len() <= DEFERRED_BVH_TRIANGLES {
                test_range(0..self.triangles.len(), &mut t_max);
                return;
            }
            // The stand-in: the runs whose box the ray meets, nearest first, until the
            // next run's box starts beyond the nearest hit so far (one that starts exactly
            // there is still tested: ties are the caller's).
            let mut runs: Vec<(f64, std::ops::Range<usize>)> = self
                .stand_in_runs()
                .filter_map(|(b, triangles)| {
                    b.intersect_ray(ray, t_max)
                        .filter(|range| range.t_exit >= t_min)
                        .map(|range| (range.t_enter, triangles))
                })
                .collect();
            runs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.start.cmp(&b.1.start)));
            for (enter, triangles) in runs {
                if enter > t_max {
                    break;
                }
                test_range(triangles, &mut t_max);
            }
            return;
        };
        // Start the f32 traversal ray where it enters the mesh box, so that its rounding
        // is relative to the mesh's size, not to the distance of the camera. A small step
        // back keeps triangles on the box face.
        let extent = local_box.size().max_element() as f64;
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

#[cfg(test)]
mod tests {
    use glam::{DQuat, DVec3, Vec3};
    use riss_math::Ray;

    use crate::{Scene, Transform};

    use super::{DEFERRED_BVH_TRIANGLES, Mesh};

    /// A bumpy 200 x 200 grid (80,000 triangles: its BVH is deferred), turned a little;
    /// its triangles row by row, or `shuffled` (no order a stand-in box could use).
    fn bumpy_grid_scene(shuffled: bool) -> (Scene, std::sync::Arc<Mesh>) {
        bumpy_grid_scene_of(200, shuffled)
    }

    /// A bumpy n x n grid of squares (two triangles each), turned, in a scene.
    fn bumpy_grid_scene_of(n: u32, shuffled: bool) -> (Scene, std::sync::Arc<Mesh>) {
        let positions = (0..=n)
            .flat_map(|j| {
                (0..=n).map(move |i| {
                    let (x, y) = (i as f32 / n as f32, j as f32 / n as f32);
                    Vec3::new(x, y, 0.05 * (17.0 * x).sin() * (13.0 * y).cos())
                })
            })
            .collect();
        let mut triangles: Vec<[u32; 3]> = (0..n)
            .flat_map(|j| {
                (0..n).flat_map(move |i| {
                    let k = j * (n + 1) + i;
                    [[k, k + 1, k + n + 2], [k, k + n + 2, k + n + 1]]
                })
            })
            .collect();
        if shuffled {
            let mut random = crate::test_random::TestRandom::new(0x5EED);
            for i in (1..triangles.len()).rev() {
                triangles.swap(i, random.next_u32() as usize % (i + 1));
            }
        }
        let indices: Vec<u32> = triangles.into_iter().flatten().collect();
        let mesh = Mesh::new("grid", positions, &indices, None, [1.0; 4]).unwrap();
        assert!(mesh.triangle_count() > DEFERRED_BVH_TRIANGLES);
        let mut scene = Scene::new();
        let id = scene.add_mesh(mesh);
        let turned = Transform {
            translation: DVec3::new(0.2, -0.1, 0.3),
            rotation: DQuat::from_rotation_x(0.3),
            scale: DVec3::ONE,
        };
        scene.add_node(None, "grid", turned, Some(id)).unwrap();
        let mesh = scene.mesh_arc(id).unwrap();
        (scene, mesh)
    }

    #[test]
    fn picks_while_the_bvh_is_being_built_agree_with_it() {
        for shuffled in [false, true] {
            picks_during_the_build_agree_with_the_bvh(shuffled);
        }
    }

    fn picks_during_the_build_agree_with_the_bvh(shuffled: bool) {
        let (scene, mesh) = bumpy_grid_scene(shuffled);
        assert!(!mesh.is_bvh_ready(), "a big mesh defers its BVH");
        mesh.mark_bvh_building();
        // Rays down onto the grid, through vertices and edges too (ties).
        let rays: Vec<Ray> = (0..400)
            .map(|k| {
                let (i, j) = (k % 20, k / 20);
                let at = DVec3::new(
                    0.25 + 0.9 * i as f64 / 19.0,
                    -0.05 + 0.85 * j as f64 / 19.0,
                    2.0,
                );
                Ray::new(at, DVec3::new(0.01 * (k % 7) as f64, 0.0, -1.0)).unwrap()
            })
            .collect();
        during_and_after_the_build(&mesh, 300, || rays.iter().map(|r| scene.pick(r)).collect());
    }

    /// Runs `answers` while the BVH is marked as being built and after it is built:
    /// the same answers, at least `found` of them some, and the tree not built by them.
    fn during_and_after_the_build<T: PartialEq + std::fmt::Debug>(
        mesh: &Mesh,
        found: usize,
        answers: impl Fn() -> Vec<Option<T>>,
    ) {
        let meanwhile = answers();
        assert!(
            !mesh.is_bvh_ready(),
            "answers during the build do not build it"
        );
        assert!(meanwhile.iter().filter(|h| h.is_some()).count() > found);
        mesh.finish_bvh_building();
        assert!(mesh.is_bvh_ready() && mesh.has_bvh());
        assert_eq!(meanwhile, answers());
    }

    #[test]
    fn snaps_while_the_bvh_is_being_built_agree_with_it_and_do_not_wait() {
        use crate::snap::SnapQuery;
        use glam::DVec2;
        use riss_math::{Camera, Projection, Viewport};
        let (scene, mesh) = bumpy_grid_scene(true);
        mesh.mark_bvh_building();
        // Looking down onto the grid; cursors all over the pane.
        let camera = Camera {
            eye: DVec3::new(0.7, 0.3, 5.0),
            center: DVec3::new(0.7, 0.3, 0.0),
            up: DVec3::Y,
            projection: Projection::Orthographic {
                shear: DVec2::ZERO,
                height: 1.2,
                near: 0.0,
                far: 10.0,
            },
        };
        let viewport = Viewport::full(100.0, 100.0);
        let queries: Vec<SnapQuery> = (0..64)
            .map(|k| {
                let cursor = DVec2::new(6.0 + 12.5 * (k % 8) as f64, 6.0 + 12.5 * (k / 8) as f64);
                SnapQuery::new(camera, viewport, cursor)
            })
            .collect();
        during_and_after_the_build(&mesh, 40, || {
            queries.iter().map(|q| scene.snap(q)).collect()
        });
    }

    #[test]
    fn the_background_build_lets_go_of_meshes_the_scene_dropped() {
        use crate::import::{ImportedMesh, ImportedNode, ImportedScene};
        // Two big meshes: the thread builds the larger one's tree first.
        let grid = |n: u32| {
            let (_, mesh) = bumpy_grid_scene_of(n, false);
            ImportedMesh {
                name: format!("grid{n}"),
                positions: mesh.positions().to_vec(),
                indices: mesh.triangles().as_flattened().to_vec(),
                normals: None,
                color: [1.0; 4],
            }
        };
        let node = |mesh: usize| ImportedNode {
            name: format!("n{mesh}"),
            parent: None,
            translation: DVec3::ZERO,
            rotation: DQuat::IDENTITY,
            scale: DVec3::ONE,
            mesh: Some(mesh),
            visible: true,
        };
        let scene = Scene::from_imported(ImportedScene {
            nodes: vec![node(0), node(1)],
            meshes: vec![grid(240), grid(200)],
            warnings: Vec::new(),
        })
        .unwrap();
        let smaller = scene
            .meshes()
            .min_by_key(|(_, m)| m.triangle_count())
            .map(|(id, _)| std::sync::Arc::downgrade(&scene.mesh_arc(id).unwrap()))
            .unwrap();
        assert!(smaller.upgrade().is_some_and(|m| !m.is_bvh_ready()));
        drop(scene);
        // The thread is still building the larger mesh's tree; the smaller one is gone
        // at once, not kept until the thread comes to it.
        assert!(smaller.upgrade().is_none());
    }

    #[test]
    fn the_box_holds_the_vertices_triangles_use_and_no_other() {
        let positions = vec![
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(1e6, -1e6, 5.0), // used by no triangle
            Vec3::new(-1.0, 0.5, 3.0),
            Vec3::new(0.0, 4.0, -2.0),
        ];
        let mesh = Mesh::new("t", positions, &[0, 2, 3], None, [1.0; 4]).unwrap();
        let b = mesh.local_aabb();
        assert_eq!(
            (b.min, b.max),
            (Vec3::new(-1.0, 0.5, -2.0), Vec3::new(1.0, 4.0, 3.0))
        );
    }

    #[test]
    fn a_deferred_bvh_is_built_on_first_use_when_no_thread_builds_it() {
        let (scene, mesh) = bumpy_grid_scene(false);
        assert!(!mesh.is_bvh_ready());
        let ray = Ray::new(DVec3::new(0.7, 0.4, 2.0), DVec3::NEG_Z).unwrap();
        assert!(scene.pick(&ray).is_some());
        assert!(mesh.is_bvh_ready(), "the first pick built it");
        assert!(mesh.bvh_reference_count() >= mesh.triangle_count());
    }
}
