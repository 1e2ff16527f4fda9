//! The walk of a snap query down both BVH levels: `Scene::snap`.

use glam::DVec3;
use obvhs::aabb::Aabb as BvhAabb;
use riss_math::Ray;

use super::collect::{Collector, is_seen};
use super::frame::{Frame, box_near_ray, search_pixels, widen_max, widen_min};
use super::grid::grid_point;
use super::{Snap, SnapKind, SnapQuery};
use crate::bvh::traverse_boxes;
use crate::{NodeId, Scene};

impl Scene {
    /// The best snap of `query`, or `None` when nothing enabled lies within the
    /// tolerance (or the query is degenerate: a tolerance that is not positive and finite,
    /// an empty viewport, a camera without a pick ray).
    pub fn snap(&self, query: &SnapQuery) -> Option<Snap> {
        self.snap_skipping(query, &|_| false)
    }

    /// [`Scene::snap`] with the nodes for which `skip` is true left out as if hidden: the
    /// parts a move carries must not snap onto themselves, nor hide what they pass over.
    pub fn snap_skipping(&self, query: &SnapQuery, skip: &dyn Fn(NodeId) -> bool) -> Option<Snap> {
        let frame = Frame::new(query)?;
        // The nearest pick first (cheap); all hits only when it lands on a skipped node.
        let surface = |ray: &Ray| match self.pick_with(ray, &query.options) {
            Some(hit) if skip(hit.node) => self
                .pick_all(ray, &query.options)
                .into_iter()
                .find(|hit| !skip(hit.node)),
            other => other,
        };
        let visible_only = query.visible_only || frame.perspective;
        let mut collector = Collector::new(self, query, &frame, visible_only, &surface);
        let triangle_kinds = [
            SnapKind::Vertex,
            SnapKind::Midpoint,
            SnapKind::Edge,
            SnapKind::Centre,
            SnapKind::Intersection,
            SnapKind::Perpendicular,
        ];
        let wants_triangles = triangle_kinds.iter().any(|k| query.kinds.contains(*k));
        let wants_boxes = query.kinds.contains(SnapKind::Box);
        if wants_triangles || wants_boxes {
            for id in self
                .nodes_near_ray(&frame, query.tolerance)
                .into_iter()
                .filter(|&id| !skip(id))
            {
                self.collect_node(&mut collector, id, wants_triangles, wants_boxes);
            }
        }
        collector.intersections();
        if query.kinds.contains(SnapKind::Origin) {
            // Origins may lie outside every box (a group without a mesh), so every
            // visible node with geometry at or below it is projected: one point each.
            let shown = |(id, n): &(NodeId, &crate::Node)| {
                n.effectively_visible() && !n.subtree_aabb().is_empty() && !skip(*id)
            };
            for (id, node) in self.nodes().filter(shown) {
                let origin = node.world_from_local().translation;
                let local = node.local_from_world().map(|_| DVec3::ZERO);
                collector.offer(SnapKind::Origin, Some(id), None, origin, local);
            }
        }
        if let Some(cursor) = query.cursor_3d {
            collector.offer(SnapKind::Cursor, None, None, cursor, None);
        }
        if query.kinds.contains(SnapKind::Face)
            && let Some(hit) = surface(&frame.ray)
        {
            collector.offer(
                SnapKind::Face,
                Some(hit.node),
                Some(hit.triangle),
                hit.point_in_world,
                Some(hit.point_in_local),
            );
        }
        if let Some(grid) = query.grid
            && let Some(point) = grid_point(query, &frame, &grid)
        {
            collector.offer(SnapKind::Grid, None, None, point, None);
        }
        let scene_size = collector.scene_size;
        let mut candidates = collector.best;
        candidates.sort_by(|a, b| {
            if a.before(b) {
                std::cmp::Ordering::Less
            } else if b.before(a) {
                std::cmp::Ordering::Greater
            } else {
                std::cmp::Ordering::Equal
            }
        });
        // Point snaps were checked for visibility as they were found.
        candidates.into_iter().find(|snap| {
            !visible_only || snap.kind.class() == 0 || is_seen(query, snap, &surface, scene_size)
        })
    }

    /// The pickable nodes whose world boxes come within the tolerance of the ray, those
    /// whose box centres lie nearest to the ray first (the search narrows fastest).
    fn nodes_near_ray(&self, frame: &Frame, tolerance: f64) -> Vec<NodeId> {
        let top = &self.top_level;
        let pixels = search_pixels(tolerance);
        let (r0, k) = (frame.r0 * pixels, frame.k * pixels);
        let near = |min: DVec3, max: DVec3| box_near_ray(min, max, &frame.ray, r0, k);
        let mut found = Vec::new();
        match &top.bvh {
            None => {
                for &id in &top.nodes {
                    if let Some(node) = self.node(id) {
                        let b = node.world_aabb();
                        if near(b.min, b.max) {
                            found.push(id);
                        }
                    }
                }
            }
            Some(bvh) => {
                let origin = top.origin;
                traverse_boxes(
                    bvh,
                    crate::bvh::bvh_direction(frame.ray.direction()),
                    |b: &BvhAabb| near(widen_min(b.min, origin), widen_max(b.max, origin)),
                    |slot| {
                        let id = top.nodes[bvh.primitive_indices[slot] as usize];
                        if let Some(node) = self.node(id) {
                            let b = node.world_aabb();
                            if near(b.min, b.max) {
                                found.push(id);
                            }
                        }
                    },
                );
            }
        }
        // Each key once (a node lookup and a projection), not once per comparison.
        let mut keyed: Vec<(f64, NodeId)> = found
            .into_iter()
            .map(|id| {
                let c = self
                    .node(id)
                    .map_or(DVec3::ZERO, |n| n.world_aabb().center());
                let along = (c - frame.ray.origin()).dot(frame.ray.direction());
                ((c - frame.ray.at(along)).length_squared(), id)
            })
            .collect();
        keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        keyed.into_iter().map(|(_, id)| id).collect()
    }

    /// The candidates of one node: its triangles near the ray (through its BVH) and the
    /// centre and corners of its world box.
    fn collect_node(
        &self,
        collector: &mut Collector<'_>,
        id: NodeId,
        triangles: bool,
        boxes: bool,
    ) {
        let Some(node) = self.node(id) else { return };
        let (r0, k) = collector.radius();
        let b = node.world_aabb();
        if !box_near_ray(b.min, b.max, &collector.frame.ray, r0, k) {
            return;
        }
        if boxes {
            let b = node.world_aabb();
            collector.offer(SnapKind::Box, Some(id), None, b.center(), None);
            for corner in b.corners() {
                collector.offer(SnapKind::Box, Some(id), None, corner, None);
            }
        }
        if !triangles {
            return;
        }
        let Some((mesh, local_from_world)) = self.node_mesh(node) else {
            return;
        };
        let world_from_local = node.world_from_local();
        let Ok((local_ray, scale)) = collector.frame.ray.transformed(&local_from_world) else {
            return;
        };
        // The world radius at world t is r0 + k t; a local length is at most
        // `stretch` times the world length it comes from, and local t = scale * world t.
        let m = local_from_world.matrix3;
        let stretch =
            (m.x_axis.length_squared() + m.y_axis.length_squared() + m.z_axis.length_squared())
                .sqrt();
        // The radius shrinks as better point snaps turn up: the box test reads it anew.
        let collector = std::cell::RefCell::new(collector);
        let local_radius = |c: &Collector<'_>| {
            let (r0, k) = c.radius();
            (r0 * stretch, k * stretch / scale)
        };
        let visit = |t: usize| {
            let corners = mesh.triangle_vertices(t);
            collector
                .borrow_mut()
                .triangle(id, &world_from_local, t as u32, corners);
        };
        if mesh.is_bvh_building() {
            // A background thread builds the BVH: the stand-in's runs near the ray, nearest
            // first, rather than wait for it (a snap right after opening a big file).
            let along = |b: &riss_math::Aabb| {
                (b.center().as_dvec3() - local_ray.origin()).dot(local_ray.direction())
            };
            let mut runs: Vec<(f64, std::ops::Range<usize>)> = mesh
                .stand_in_runs()
                .filter(|(b, _)| {
                    let (r0, k) = local_radius(&collector.borrow());
                    box_near_ray(
                        widen_min(b.min.into(), DVec3::ZERO),
                        widen_max(b.max.into(), DVec3::ZERO),
                        &local_ray,
                        r0,
                        k,
                    )
                })
                .map(|(b, triangles)| (along(b), triangles))
                .collect();
            runs.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.start.cmp(&y.1.start)));
            runs.into_iter()
                .flat_map(|(_, triangles)| triangles)
                .for_each(visit);
            return;
        }
        match mesh.bvh() {
            None => (0..mesh.triangle_count()).for_each(visit),
            Some(bvh) => traverse_boxes(
                bvh,
                // Front to back, so that the first point snaps found are the visible ones.
                crate::bvh::bvh_direction(local_ray.direction()),
                |b: &BvhAabb| {
                    let (r0, k) = local_radius(&collector.borrow());
                    box_near_ray(
                        widen_min(b.min, DVec3::ZERO),
                        widen_max(b.max, DVec3::ZERO),
                        &local_ray,
                        r0,
                        k,
                    )
                },
                |slot| visit(bvh.primitive_indices[slot] as usize),
            ),
        }
    }
}
