//! The candidates of one query: the points of triangles, apparent intersections of their
//! edges, and whether a point is seen.

use glam::{DAffine3, DVec2, DVec3};
use riss_math::Ray;

use super::frame::{
    Frame, distance_to_segment, search_pixels, segment_crossing, segment_param_nearest_ray,
};
use super::{Snap, SnapKind, SnapQuery};
use crate::{NodeId, Scene};

/// One edge seen in the pane (for apparent intersections).
#[derive(Clone, Copy)]
struct SeenEdge {
    node: NodeId,
    triangle: u32,
    local: [DVec3; 2],
    world: [DVec3; 2],
    pixel: [DVec2; 2],
    depth: [f64; 2],
}

/// The most edges kept for apparent intersections (pairs grow with the square).
const MAX_INTERSECTION_EDGES: usize = 256;

/// Collects candidates and keeps the best.
pub(super) struct Collector<'a> {
    scene: &'a Scene,
    q: &'a SnapQuery,
    pub(super) frame: &'a Frame,
    pub(super) best: Vec<Snap>,
    edges: Vec<SeenEdge>,
    /// The pixel distance of the best point snap so far (the tolerance before one): point
    /// snaps win over every other class, so nothing farther can matter any more and the
    /// search narrows to it.
    point_limit: f64,
    /// Whether candidates must be on visible surfaces.
    visible_only: bool,
    /// The first surface along a ray, the skipped nodes left out.
    surface: &'a dyn Fn(&Ray) -> Option<crate::Hit>,
    /// The size of the visible scene (the depth tolerance of visibility checks).
    pub(super) scene_size: f64,
}

impl<'a> Collector<'a> {
    /// A collector for one query; `surface` finds the first surface along a ray (the
    /// skipped nodes left out).
    pub(super) fn new(
        scene: &'a Scene,
        q: &'a SnapQuery,
        frame: &'a Frame,
        visible_only: bool,
        surface: &'a dyn Fn(&Ray) -> Option<crate::Hit>,
    ) -> Self {
        Self {
            scene,
            q,
            frame,
            best: Vec::new(),
            edges: Vec::new(),
            point_limit: q.tolerance,
            visible_only,
            surface,
            scene_size: scene.visible_world_aabb().size().max_element().max(1e-9),
        }
    }

    /// The current search radius: world radius of it at distance t is `r0 + k t`.
    pub(super) fn radius(&self) -> (f64, f64) {
        let pixels = search_pixels(self.point_limit);
        (self.frame.r0 * pixels, self.frame.k * pixels)
    }

    /// Offers a point; kept when within the tolerance and not cut away by the section.
    pub(super) fn offer(
        &mut self,
        kind: SnapKind,
        node: Option<NodeId>,
        triangle: Option<u32>,
        world: DVec3,
        local: Option<DVec3>,
    ) {
        if !self.q.kinds.contains(kind) || !world.is_finite() {
            return;
        }
        if let Some(plane) = &self.q.options.clip_plane
            && plane.signed_distance(world) > 0.0
        {
            return;
        }
        let Some((pixel, depth)) = self.frame.project(self.q, world) else {
            return;
        };
        let pixel_distance = pixel.distance(self.q.cursor);
        if !(pixel_distance <= self.q.tolerance) {
            return;
        }
        let snap = Snap {
            kind,
            node,
            triangle,
            world,
            local,
            pixel,
            pixel_distance,
            depth,
        };
        if kind.class() == 0 {
            if pixel_distance > self.point_limit {
                return;
            }
            // Visibility is decided now for point snaps, since the search narrows to the
            // best one: only a candidate that would improve on it is checked.
            if self.visible_only && !is_seen(self.q, &snap, self.surface, self.scene_size) {
                return;
            }
            self.point_limit = pixel_distance;
        }
        self.best.push(snap);
    }

    /// The candidates of one triangle of a node.
    pub(super) fn triangle(
        &mut self,
        id: NodeId,
        world_from_local: &DAffine3,
        t: u32,
        corners: [DVec3; 3],
    ) {
        let to_world = |p: DVec3| world_from_local.transform_point3(p);
        let world = corners.map(to_world);
        if let Some(plane) = &self.q.options.clip_plane
            && world.iter().all(|&p| plane.signed_distance(p) > 0.0)
        {
            return;
        }
        for k in 0..3 {
            self.offer(
                SnapKind::Vertex,
                Some(id),
                Some(t),
                world[k],
                Some(corners[k]),
            );
        }
        for k in 0..3 {
            let (a, b) = (corners[k], corners[(k + 1) % 3]);
            let mid = (a + b) * 0.5;
            self.offer(
                SnapKind::Midpoint,
                Some(id),
                Some(t),
                to_world(mid),
                Some(mid),
            );
            let (wa, wb) = (world[k], world[(k + 1) % 3]);
            if self.q.kinds.contains(SnapKind::Edge) {
                let s = segment_param_nearest_ray(wa, wb, &self.frame.ray);
                let local = a + (b - a) * s;
                self.offer(
                    SnapKind::Edge,
                    Some(id),
                    Some(t),
                    to_world(local),
                    Some(local),
                );
            }
            if self.q.kinds.contains(SnapKind::Perpendicular)
                && let Some(base) = self.q.base_point
            {
                let edge = wb - wa;
                let length2 = edge.length_squared();
                if length2 > 0.0 {
                    let s = (base - wa).dot(edge) / length2;
                    if (0.0..=1.0).contains(&s) {
                        let local = a + (b - a) * s;
                        self.offer(
                            SnapKind::Perpendicular,
                            Some(id),
                            Some(t),
                            to_world(local),
                            Some(local),
                        );
                    }
                }
            }
            if self.q.kinds.contains(SnapKind::Intersection)
                && self.edges.len() < MAX_INTERSECTION_EDGES
                && let (Some((pa, da)), Some((pb, db))) = (
                    self.frame.project(self.q, wa),
                    self.frame.project(self.q, wb),
                )
                && distance_to_segment(self.q.cursor, pa, pb) <= self.q.tolerance
            {
                self.edges.push(SeenEdge {
                    node: id,
                    triangle: t,
                    local: [a, b],
                    world: [wa, wb],
                    pixel: [pa, pb],
                    depth: [da, db],
                });
            }
        }
        let centre = (corners[0] + corners[1] + corners[2]) / 3.0;
        self.offer(
            SnapKind::Centre,
            Some(id),
            Some(t),
            to_world(centre),
            Some(centre),
        );
    }

    /// Apparent intersections of the collected edges: where two cross in the pane, the
    /// point on the nearer one.
    pub(super) fn intersections(&mut self) {
        let edges = std::mem::take(&mut self.edges);
        for (i, e) in edges.iter().enumerate() {
            for f in &edges[i + 1..] {
                let Some((s, u)) = segment_crossing(e.pixel, f.pixel) else {
                    continue;
                };
                // Edges that meet at a shared vertex are vertex snaps, not intersections.
                if [s, u].iter().any(|x| *x <= 1e-9 || *x >= 1.0 - 1e-9) {
                    continue;
                }
                let depth_e = e.depth[0] + (e.depth[1] - e.depth[0]) * s;
                let depth_f = f.depth[0] + (f.depth[1] - f.depth[0]) * u;
                // The 2D parameter is the 3D one in orthographic panes; in perspective the
                // point is re-found on the edge as the one nearest to the ray through
                // the crossing pixel.
                let (edge, param) = if depth_e <= depth_f { (e, s) } else { (f, u) };
                let param = if self.frame.perspective {
                    let pixel = edge.pixel[0] + (edge.pixel[1] - edge.pixel[0]) * param;
                    match self.q.camera.pick_ray(&self.q.viewport, pixel) {
                        Ok(ray) => segment_param_nearest_ray(edge.world[0], edge.world[1], &ray),
                        Err(_) => continue,
                    }
                } else {
                    param
                };
                let local = edge.local[0] + (edge.local[1] - edge.local[0]) * param;
                let world = self
                    .scene
                    .node(edge.node)
                    .map(|n| n.world_from_local().transform_point3(local));
                if let Some(world) = world {
                    self.offer(
                        SnapKind::Intersection,
                        Some(edge.node),
                        Some(edge.triangle),
                        world,
                        Some(local),
                    );
                }
            }
        }
    }
}

/// Whether a snapped point is on a visible surface: nothing nearer along the pick ray
/// through its pixel (within a small tolerance of its depth).
pub(super) fn is_seen(
    query: &SnapQuery,
    snap: &Snap,
    surface: &dyn Fn(&Ray) -> Option<crate::Hit>,
    scene_size: f64,
) -> bool {
    let Ok(ray) = query.camera.pick_ray(&query.viewport, snap.pixel) else {
        return false;
    };
    let along = (snap.world - ray.origin()).dot(ray.direction());
    match surface(&ray) {
        None => true,
        Some(hit) => hit.t >= along - 1e-6 * scene_size.max(along.abs()),
    }
}
