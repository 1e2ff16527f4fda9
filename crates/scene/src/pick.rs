//! Picking in local object coordinates through the hierarchy.

use glam::{DVec3, Vec3A};
use riss_math::{Plane, Ray, TriangleHit};

use crate::scene::TopLevel;
use crate::{Mesh, Node, NodeId, Scene};

/// Options of a pick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PickOptions {
    /// A section plane: hits on its front side (signed distance > 0, the side its normal
    /// points to, towards the viewer) are ignored, so a view can look inside a
    /// construction. `None` keeps everything.
    pub clip_plane: Option<Plane>,
    /// Hits farther than this (world units along the ray) are ignored.
    pub max_distance: f64,
}

impl Default for PickOptions {
    fn default() -> Self {
        Self {
            clip_plane: None,
            max_distance: f64::INFINITY,
        }
    }
}

/// Where a pick ray hit the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Hit {
    /// The node hit; its path from the root (`root/arm/hand`) is [`Scene::path`] of it,
    /// built only when asked for (a pick itself allocates nothing).
    pub node: NodeId,
    /// The triangle's index in the node's mesh (file order).
    pub triangle: u32,
    /// Distance along the world ray (world units; the ray's direction is unit length).
    pub t: f64,
    /// The hit point in world coordinates.
    pub point_in_world: DVec3,
    /// The hit point in the node's local coordinates: from a pick, u A + v B + w C of the
    /// local vertices, so it lies exactly on the triangle; from [`Scene::hit_at`], the
    /// given world point moved into the node's frame.
    pub point_in_local: DVec3,
    /// Barycentric (u, v, w) of the hit: P = u A + v B + w C (from [`Scene::hit_at`], of
    /// the point's projection onto the triangle's plane).
    pub barycentric: DVec3,
    /// Unit geometric normal (b - a) x (c - a) in local coordinates.
    pub normal_in_local: DVec3,
    /// Unit geometric normal in world coordinates: the local normal times the inverse
    /// transpose of world_from_local, normalised (correct under non-uniform scale, and
    /// on the same side of the surface as the local normal under mirroring).
    pub normal_in_world: DVec3,
    /// Whether the ray hit the front (counter-clockwise) side.
    pub front_face: bool,
}

/// Why [`Scene::hit_at`] cannot finish a hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum HitError {
    /// The id names no live node.
    #[error("no node {0}")]
    NoSuchNode(NodeId),
    /// The node has no mesh, so it has no triangles.
    #[error("node {0} has no mesh")]
    NoMesh(NodeId),
    /// The triangle index is past the end of the node's mesh.
    #[error("node {node} has {triangles} triangles; there is no triangle {triangle}")]
    NoSuchTriangle {
        /// The node.
        node: NodeId,
        /// The triangle asked for.
        triangle: u32,
        /// The number of triangles of the node's mesh.
        triangles: usize,
    },
    /// The node's world transform cannot be inverted (a zero scale on its path).
    #[error("node {0} has a singular world transform")]
    Singular(NodeId),
}

/// Where on a triangle a hit lies, in the form its finder knows it.
#[derive(Debug, Clone, Copy)]
enum HitPoint {
    /// A point in world space ([`Scene::hit_at`]).
    World(DVec3),
    /// The CPU pick's ray-triangle test and the world `t` of its hit: the barycentrics
    /// and side come from the watertight test, and the local point is made from them, so
    /// it lies exactly on the triangle.
    Traced { hit: TriangleHit, t: f64 },
}

/// A hit before its path and world data are filled in.
#[derive(Debug, Clone, Copy)]
struct RawHit {
    node: NodeId,
    triangle: u32,
    t: f64,
    hit: TriangleHit,
}

impl RawHit {
    /// Nearest first; on an exact tie (a ray through a shared edge or vertex) the lower
    /// node id, then the lower triangle index, so that the answer does not depend on
    /// traversal order.
    fn key(&self) -> (f64, u32, u32) {
        (self.t, self.node.0, self.triangle)
    }

    fn before(&self, other: &RawHit) -> bool {
        let (a, b) = (self.key(), other.key());
        a.0.total_cmp(&b.0)
            .then(a.1.cmp(&b.1))
            .then(a.2.cmp(&b.2))
            .is_lt()
    }
}

/// The range [t_min, t_max] of the world ray that the options keep; `None` if empty.
fn kept_range(ray: &Ray, options: &PickOptions) -> Option<(f64, f64)> {
    let mut range = (0.0, options.max_distance);
    if let Some(plane) = &options.clip_plane {
        let start = plane.signed_distance(ray.origin());
        let slope = plane.normal().dot(ray.direction());
        // signed distance along the ray: start + t * slope; keep where it is <= 0.
        if slope == 0.0 {
            if start > 0.0 {
                return None;
            }
        } else {
            let t_plane = -start / slope;
            if slope < 0.0 {
                range.0 = f64::max(range.0, t_plane);
            } else {
                range.1 = f64::min(range.1, t_plane);
            }
        }
    }
    (range.0 <= range.1).then_some(range)
}

/// Moves the world ray into a node's local frame (`local_from_world`; `None`: the
/// identity, the ray kept as it is, no re-normalisation) and searches its mesh. `visit`
/// gets hits with t in world units and returns the new world t_max.
fn raycast_mesh(
    id: NodeId,
    mesh: &Mesh,
    local_from_world: Option<&glam::DAffine3>,
    ray: &Ray,
    t_min: f64,
    t_max: f64,
    visit: impl FnMut(RawHit) -> f64,
) {
    // No world-box test here: the top level's box (or, for a handful of nodes, the mesh's
    // own box test that follows) rejects as cheaply.
    let Some((local_ray, scale)) = local_ray(ray, local_from_world) else {
        return;
    };
    mesh.raycast(
        &local_ray,
        t_min * scale,
        t_max * scale,
        world_hits(id, scale, visit),
    );
}

/// The world ray in a node's local frame and the local units per world unit; `None`
/// when the transform leaves no direction.
fn local_ray(ray: &Ray, local_from_world: Option<&glam::DAffine3>) -> Option<(Ray, f64)> {
    match local_from_world {
        None => Some((*ray, 1.0)),
        Some(transform) => ray.transformed(transform).ok(),
    }
}

/// A mesh's visitor (local hits, local t_max) for `visit` (world hits of node `id`, world
/// t_max), `scale` local units per world unit.
fn world_hits(
    id: NodeId,
    scale: f64,
    mut visit: impl FnMut(RawHit) -> f64,
) -> impl FnMut(usize, TriangleHit) -> f64 {
    move |triangle, hit| {
        let new_max = visit(RawHit {
            node: id,
            triangle: triangle as u32,
            t: hit.t / scale,
            hit,
        });
        new_max * scale
    }
}

/// The world ray as obvhs traverses the top level: in f32, relative to the top level's
/// origin (so that rounding is relative to the scene, not to the world origin).
fn top_level_ray(ray: &Ray, top_origin: DVec3) -> obvhs::ray::Ray {
    let origin = ray.origin() - top_origin;
    obvhs::ray::Ray::new(
        Vec3A::new(origin.x as f32, origin.y as f32, origin.z as f32),
        crate::bvh::bvh_direction(ray.direction()),
        0.0,
        f32::INFINITY,
    )
}

impl Scene {
    /// The nearest hit of a world ray, or `None`.
    pub fn pick(&self, ray: &Ray) -> Option<Hit> {
        self.pick_with(ray, &PickOptions::default())
    }

    /// The nearest hit of a world ray with options (section plane, distance limit).
    pub fn pick_with(&self, ray: &Ray, options: &PickOptions) -> Option<Hit> {
        let (t_min, t_max) = kept_range(ray, options)?;
        let mut best: Option<RawHit> = None;
        let top = &self.top_level;
        let visit_node = |primitive: usize, best: &mut Option<RawHit>| {
            let limit = best.map_or(t_max, |b| b.t);
            self.raycast_entry(top, primitive, ray, t_min, limit, |raw| {
                if best.is_none_or(|b| raw.before(&b)) {
                    *best = Some(raw);
                }
                best.map_or(t_max, |b| b.t)
            });
        };
        match &top.bvh {
            None => {
                for primitive in 0..top.nodes.len() {
                    visit_node(primitive, &mut best);
                }
            }
            Some(bvh) => {
                let bvh_ray = top_level_ray(ray, top.origin);
                let mut record = obvhs::ray::RayHit::none();
                bvh.ray_traverse(bvh_ray, &mut record, |_, slot| {
                    visit_node(bvh.primitive_indices[slot] as usize, &mut best);
                    // Keep entering boxes that reach the current best distance (ties).
                    best.map_or(f32::INFINITY, |b| {
                        let t = b.t as f32;
                        t.next_up() + t.abs() * 1e-5
                    })
                });
            }
        }
        best.and_then(|raw| self.finish_hit(ray, raw))
    }

    /// Every hit of a world ray within the options' range, nearest first (repeated
    /// clicks on the same spot cycle through them).
    pub fn pick_all(&self, ray: &Ray, options: &PickOptions) -> Vec<Hit> {
        let Some((t_min, t_max)) = kept_range(ray, options) else {
            return Vec::new();
        };
        let mut hits: Vec<RawHit> = Vec::new();
        let top = &self.top_level;
        let mut visit_node = |primitive: usize| {
            self.raycast_entry(top, primitive, ray, t_min, t_max, |raw| {
                hits.push(raw);
                t_max
            });
        };
        match &top.bvh {
            None => (0..top.nodes.len()).for_each(&mut visit_node),
            Some(bvh) => {
                let bvh_ray = top_level_ray(ray, top.origin);
                bvh.ray_traverse_anyhit(bvh_ray, |_, slot| {
                    visit_node(bvh.primitive_indices[slot] as usize);
                });
            }
        }
        hits.sort_by(|a, b| {
            let (a, b) = (a.key(), b.key());
            a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2))
        });
        // A sliver triangle split into several BVH references is found once per
        // reference the ray enters, always with the same t: the copies sort together.
        hits.dedup_by(|a, b| a.node == b.node && a.triangle == b.triangle);
        hits.into_iter()
            .filter_map(|raw| self.finish_hit(ray, raw))
            .collect()
    }

    /// The nearest hit on one node only (triangle selection inside the active node);
    /// hidden nodes are still tested.
    pub fn pick_node(&self, id: NodeId, ray: &Ray, options: &PickOptions) -> Option<Hit> {
        let (t_min, t_max) = kept_range(ray, options)?;
        let mut best: Option<RawHit> = None;
        self.raycast_node_any_visibility(id, ray, t_min, t_max, |raw| {
            if best.is_none_or(|b| raw.before(&b)) {
                best = Some(raw);
            }
            best.map_or(t_max, |b| b.t)
        });
        best.and_then(|raw| self.finish_hit(ray, raw))
    }

    /// Searches primitive `primitive` of the top level (a pickable node) through its
    /// entry, as [`Scene::raycast_node_any_visibility`] does through the node.
    fn raycast_entry(
        &self,
        top: &TopLevel,
        primitive: usize,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        visit: impl FnMut(RawHit) -> f64,
    ) {
        let entry = &top.entries[primitive];
        let transform = (!entry.identity).then_some(&entry.local_from_world);
        let Some((local_ray, scale)) = local_ray(ray, transform) else {
            return;
        };
        let Some(box_range) = entry.local_box.intersect_ray(&local_ray, t_max * scale) else {
            return;
        };
        let Some(mesh) = self.mesh(crate::MeshId(entry.mesh)) else {
            return;
        };
        let id = top.nodes[primitive];
        mesh.raycast_entered(
            &local_ray,
            &entry.local_box,
            box_range,
            t_min * scale,
            t_max * scale,
            world_hits(id, scale, visit),
        );
    }

    /// Moves the world ray into the node's local frame and searches its mesh. `visit`
    /// gets hits with t in world units and returns the new world t_max.
    fn raycast_node_any_visibility(
        &self,
        id: NodeId,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        visit: impl FnMut(RawHit) -> f64,
    ) {
        let Some(node) = self.node(id) else { return };
        let Some((mesh, local_from_world)) = self.node_mesh(node) else {
            return;
        };
        let transform = (local_from_world != glam::DAffine3::IDENTITY).then_some(&local_from_world);
        raycast_mesh(id, mesh, transform, ray, t_min, t_max, visit);
    }

    pub(crate) fn node_mesh<'a>(&'a self, node: &Node) -> Option<(&'a Mesh, glam::DAffine3)> {
        let mesh = self.mesh(node.mesh()?)?;
        Some((mesh, node.local_from_world()?))
    }

    /// Finishes a hit of the CPU pick from the ray-triangle test's result.
    fn finish_hit(&self, ray: &Ray, raw: RawHit) -> Option<Hit> {
        let at = HitPoint::Traced {
            hit: raw.hit,
            t: raw.t,
        };
        self.finish_hit_at(raw.node, raw.triangle, at, ray).ok()
    }

    /// The hit at `point_in_world` on triangle `triangle` of `node`, seen along `ray`:
    /// what an image-space pick (node and triangle from the select buffer, the world point
    /// unprojected from the depth buffer, the pixel's pick ray) needs to report the
    /// [`Hit`] that [`Scene::pick`] reports there (up to the rounding of the world point).
    ///
    /// The local point is the world point moved into the node's frame; the barycentrics
    /// are those of its projection onto the triangle's plane (NaN for a triangle without
    /// area); `t` is the distance of the world point along the ray (negative behind its
    /// origin); the normals are the triangle's geometric normals (unit; the world normal
    /// through the inverse transpose of world_from_local, so correct under non-uniform
    /// scale and mirroring); `front_face` is whether the ray runs against the world normal.
    ///
    /// Errors: a node that is not alive or has no mesh, a triangle index out of range, or a
    /// world transform that cannot be inverted.
    pub fn hit_at(
        &self,
        node: NodeId,
        triangle: u32,
        point_in_world: DVec3,
        ray: &Ray,
    ) -> Result<Hit, HitError> {
        self.finish_hit_at(node, triangle, HitPoint::World(point_in_world), ray)
    }

    /// The one place a hit is finished, for the CPU pick and for [`Scene::hit_at`] alike:
    /// the local and world points, barycentrics and the normals of a hit on a
    /// triangle.
    fn finish_hit_at(
        &self,
        id: NodeId,
        triangle: u32,
        at: HitPoint,
        ray: &Ray,
    ) -> Result<Hit, HitError> {
        let node = self.node(id).ok_or(HitError::NoSuchNode(id))?;
        let mesh = node
            .mesh()
            .and_then(|m| self.mesh(m))
            .ok_or(HitError::NoMesh(id))?;
        if triangle as usize >= mesh.triangle_count() {
            return Err(HitError::NoSuchTriangle {
                node: id,
                triangle,
                triangles: mesh.triangle_count(),
            });
        }
        let local_from_world = node.local_from_world().ok_or(HitError::Singular(id))?;
        let [a, b, c] = mesh.triangle_vertices(triangle as usize);
        let normal_in_local = (b - a).cross(c - a).normalize_or_zero();
        let normal_in_world =
            (local_from_world.matrix3.transpose() * normal_in_local).normalize_or_zero();
        let (point_in_local, point_in_world, barycentric, t, front_face) = match at {
            HitPoint::World(point_in_world) => {
                let point_in_local = local_from_world.transform_point3(point_in_world);
                (
                    point_in_local,
                    point_in_world,
                    riss_math::barycentric(point_in_local, a, b, c).unwrap_or(DVec3::NAN),
                    (point_in_world - ray.origin()).dot(ray.direction()),
                    ray.direction().dot(normal_in_world) < 0.0,
                )
            }
            HitPoint::Traced { hit, t } => {
                let bary = hit.barycentric;
                let point_in_local = bary.x * a + bary.y * b + bary.z * c;
                (
                    point_in_local,
                    node.world_from_local().transform_point3(point_in_local),
                    bary,
                    t,
                    hit.front_face,
                )
            }
        };
        Ok(Hit {
            node: id,
            triangle,
            t,
            point_in_world,
            point_in_local,
            barycentric,
            normal_in_local,
            normal_in_world,
            front_face,
        })
    }
}
