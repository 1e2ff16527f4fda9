//! Object snaps: the point of the scene nearest to the cursor in a view, among the kinds
//! the user enabled (vertices, edge midpoints, points on edges, triangle centres, faces,
//! node origins, node boxes, the 3D cursor, grid points, apparent edge intersections and
//! perpendicular feet from a base point).
//!
//! The query finds its candidates through both BVH levels: around the cursor's pick ray
//! it keeps a cylinder (orthographic views) or a cone (perspective) whose radius is the
//! tolerance in pixels at each depth, tests every BVH box inflated by that radius against
//! the ray, and looks only at the triangles of the leaves it reaches. Nothing loops over all
//! triangles of the scene.
//!
//! Candidates are exact: a vertex snap's local point is the stored vertex, a midpoint
//! (a + b) / 2 and a centre (a + b + c) / 3 in local f64, and the world point is
//! `world_from_local` applied in f64.
//!
//! Which candidate wins (written down in `docs/conventions.md`, after Rhino's habits):
//! point snaps (vertex, midpoint, centre, intersection, perpendicular, origin, box, 3D
//! cursor) before points on edges, before faces, before grid points; within a class the
//! smaller distance in pixels, then the smaller depth, then the lower node id and triangle
//! index, so the answer does not depend on traversal order.

use glam::{DAffine3, DMat4, DVec2, DVec3, Vec3A};
use obvhs::aabb::Aabb as BvhAabb;
use riss_math::{Camera, DepthRange, Projection, Ray, Viewport};

use crate::bvh::traverse_boxes;
use crate::{NodeId, PickOptions, Scene};

/// The kinds of snap.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SnapKind {
    /// A mesh vertex (end point of edges).
    Vertex,
    /// The midpoint of a triangle edge.
    Midpoint,
    /// The nearest point on a triangle edge.
    Edge,
    /// The centre (centroid) of a triangle.
    Centre,
    /// The point of a face under the cursor (the pick).
    Face,
    /// A node's origin.
    Origin,
    /// The centre or a corner of a node's world box.
    Box,
    /// The 3D cursor.
    Cursor,
    /// A grid point on the view plane.
    Grid,
    /// Where two edges cross as seen in the view (the point on the nearer edge).
    Intersection,
    /// The foot of the perpendicular from the base point onto an edge.
    Perpendicular,
}

impl SnapKind {
    /// Every kind, in the order menus list them.
    pub const ALL: [SnapKind; 11] = [
        SnapKind::Vertex,
        SnapKind::Midpoint,
        SnapKind::Edge,
        SnapKind::Centre,
        SnapKind::Face,
        SnapKind::Origin,
        SnapKind::Box,
        SnapKind::Cursor,
        SnapKind::Grid,
        SnapKind::Intersection,
        SnapKind::Perpendicular,
    ];

    /// The name used on the command line, in JSON and in settings.
    pub fn name(self) -> &'static str {
        match self {
            SnapKind::Vertex => "vertex",
            SnapKind::Midpoint => "midpoint",
            SnapKind::Edge => "edge",
            SnapKind::Centre => "centre",
            SnapKind::Face => "face",
            SnapKind::Origin => "origin",
            SnapKind::Box => "box",
            SnapKind::Cursor => "cursor",
            SnapKind::Grid => "grid",
            SnapKind::Intersection => "intersection",
            SnapKind::Perpendicular => "perpendicular",
        }
    }

    /// The kind of a name ([`SnapKind::name`]; `center` is accepted for `centre`).
    pub fn from_name(name: &str) -> Option<SnapKind> {
        if name == "center" {
            return Some(SnapKind::Centre);
        }
        SnapKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The priority class: 0 points, 1 points on edges, 2 faces, 3 grid points.
    fn class(self) -> u8 {
        match self {
            SnapKind::Edge => 1,
            SnapKind::Face => 2,
            SnapKind::Grid => 3,
            _ => 0,
        }
    }

    fn bit(self) -> u16 {
        1 << (self as u16)
    }
}

/// A set of snap kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SnapKinds(u16);

impl SnapKinds {
    /// No kind.
    pub const NONE: SnapKinds = SnapKinds(0);

    /// Every kind.
    pub fn all() -> SnapKinds {
        SnapKind::ALL.into_iter().collect()
    }

    /// The kinds a new user starts with, the points a CAD user expects (Rhino's End, Mid,
    /// Cen, Int): vertices, midpoints, centres, origins and intersections. Edges, faces,
    /// boxes, the 3D cursor, grid points and perpendiculars are opt-in, since nearest
    /// points on edges and faces would catch almost every move.
    pub fn default_set() -> SnapKinds {
        [
            SnapKind::Vertex,
            SnapKind::Midpoint,
            SnapKind::Centre,
            SnapKind::Origin,
            SnapKind::Intersection,
        ]
        .into_iter()
        .collect()
    }

    /// Whether `kind` is in the set.
    pub fn contains(self, kind: SnapKind) -> bool {
        self.0 & kind.bit() != 0
    }

    /// The set with `kind` in it or not.
    pub fn with(self, kind: SnapKind, on: bool) -> SnapKinds {
        if on {
            SnapKinds(self.0 | kind.bit())
        } else {
            SnapKinds(self.0 & !kind.bit())
        }
    }

    /// Whether the set is empty.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The kinds in the set, in [`SnapKind::ALL`] order.
    pub fn iter(self) -> impl Iterator<Item = SnapKind> {
        SnapKind::ALL.into_iter().filter(move |k| self.contains(*k))
    }

    /// Parses a comma-separated list of kind names; the error names the unknown one.
    pub fn parse(list: &str) -> Result<SnapKinds, String> {
        let mut kinds = SnapKinds::NONE;
        for name in list.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            let kind = SnapKind::from_name(name).ok_or_else(|| {
                let known: Vec<&str> = SnapKind::ALL.iter().map(|k| k.name()).collect();
                format!("unknown snap kind {name:?} (known: {})", known.join(", "))
            })?;
            kinds = kinds.with(kind, true);
        }
        Ok(kinds)
    }
}

impl FromIterator<SnapKind> for SnapKinds {
    fn from_iter<I: IntoIterator<Item = SnapKind>>(iter: I) -> Self {
        iter.into_iter()
            .fold(SnapKinds::NONE, |set, kind| set.with(kind, true))
    }
}

/// Grid snapping: points spaced `spacing` apart on a plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SnapGrid {
    /// The distance between grid lines (world units, > 0).
    pub spacing: f64,
    /// A point of the grid plane (a grid point).
    pub origin: DVec3,
}

/// One snap query: a pane's camera and viewport, the cursor, the tolerance and what may be
/// snapped to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SnapQuery {
    /// The pane's camera.
    pub camera: Camera,
    /// The pane's rectangle, in pixels.
    pub viewport: Viewport,
    /// The cursor, in pixels (top-left origin).
    pub cursor: DVec2,
    /// How far from the cursor a snap may be, in pixels (> 0).
    pub tolerance: f64,
    /// The enabled kinds.
    pub kinds: SnapKinds,
    /// The pane's pick options: what the section plane cuts away gives no snaps.
    pub options: PickOptions,
    /// Orthographic panes: only points on visible surfaces (perspective panes always).
    pub visible_only: bool,
    /// The 3D cursor (for [`SnapKind::Cursor`]).
    pub cursor_3d: Option<DVec3>,
    /// The base point (for [`SnapKind::Perpendicular`]).
    pub base_point: Option<DVec3>,
    /// The grid (for [`SnapKind::Grid`]): on the plane through its origin facing the
    /// view in orthographic panes, on the horizontal plane through it in perspective.
    pub grid: Option<SnapGrid>,
}

/// The default tolerance, in pixels.
pub const DEFAULT_SNAP_TOLERANCE: f64 = 10.0;

impl SnapQuery {
    /// A query with the default tolerance and kinds and no section, cursor, base or grid.
    pub fn new(camera: Camera, viewport: Viewport, cursor: DVec2) -> Self {
        Self {
            camera,
            viewport,
            cursor,
            tolerance: DEFAULT_SNAP_TOLERANCE,
            kinds: SnapKinds::default_set(),
            options: PickOptions::default(),
            visible_only: false,
            cursor_3d: None,
            base_point: None,
            grid: None,
        }
    }
}

/// A snapped point.
#[derive(Debug, Clone, PartialEq)]
pub struct Snap {
    /// What was snapped to.
    pub kind: SnapKind,
    /// The node it belongs to (none for the 3D cursor and grid points).
    pub node: Option<NodeId>,
    /// The triangle it was found on (vertex, midpoint, edge, centre, face, intersection,
    /// perpendicular).
    pub triangle: Option<u32>,
    /// The point in world coordinates.
    pub world: DVec3,
    /// The point in the node's local coordinates (with a node).
    pub local: Option<DVec3>,
    /// Where the point appears in the pane, in pixels.
    pub pixel: DVec2,
    /// Its distance from the cursor, in pixels.
    pub pixel_distance: f64,
    /// Its window depth in [0, 1] (smaller is nearer).
    pub depth: f64,
}

impl Snap {
    fn key(&self) -> (u8, f64, f64, u32, u32) {
        (
            self.kind.class(),
            self.pixel_distance,
            self.depth,
            self.node.map_or(u32::MAX, |n| n.0),
            self.triangle.unwrap_or(u32::MAX),
        )
    }

    /// Whether this snap wins over `other` (see the module documentation).
    fn before(&self, other: &Snap) -> bool {
        let (a, b) = (self.key(), other.key());
        a.0.cmp(&b.0)
            .then(a.1.total_cmp(&b.1))
            .then(a.2.total_cmp(&b.2))
            .then(a.3.cmp(&b.3))
            .then(a.4.cmp(&b.4))
            .is_lt()
    }
}

/// The cursor's pick ray, the projection and the tolerance region of one query.
struct Frame {
    ray: Ray,
    clip_from_world: DMat4,
    /// World radius of one pixel at distance t along the ray: `r0 + k t`.
    r0: f64,
    k: f64,
    perspective: bool,
}

/// The search radius in pixels for a limit in pixels: a little more, so that rounding
/// never loses a candidate at its edge (candidates are then judged by their exact pixel
/// distance).
fn search_pixels(limit: f64) -> f64 {
    limit * 1.05 + 0.5
}

impl Frame {
    fn new(q: &SnapQuery) -> Option<Frame> {
        if !(q.tolerance.is_finite() && q.tolerance > 0.0) || q.viewport.height <= 0.0 {
            return None;
        }
        let aspect = q.viewport.aspect().ok()?;
        let clip_from_world = q
            .camera
            .clip_from_world(aspect, DepthRange::ZeroToOne)
            .ok()?;
        let ray = q.camera.pick_ray(&q.viewport, q.cursor).ok()?;
        let (r0, k, perspective) = match q.camera.projection {
            Projection::Orthographic { height, .. } => (height / q.viewport.height, 0.0, false),
            Projection::Perspective { fovy, .. } => {
                // Per unit of view depth; t along an off-centre ray is longer than the
                // depth, so k t over-covers.
                let k = 2.0 * (fovy * 0.5).tan() / q.viewport.height;
                (0.0, k, true)
            }
        };
        Some(Frame {
            ray,
            clip_from_world,
            r0,
            k,
            perspective,
        })
    }

    /// Where a world point appears: pixel and window depth; `None` behind the eye.
    fn project(&self, q: &SnapQuery, world: DVec3) -> Option<(DVec2, f64)> {
        let clip = self.clip_from_world * world.extend(1.0);
        if !(clip.w > 0.0) {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        Some((q.viewport.pixel_from_ndc(ndc.truncate()), ndc.z))
    }
}

/// Whether a box (world or local, with the ray in the same frame) comes within radius
/// `r0 + k t` of the ray: the box inflated by the radius at its farthest point is hit.
fn box_near_ray(min: DVec3, max: DVec3, ray: &Ray, r0: f64, k: f64) -> bool {
    let far = (0..8)
        .map(|i| {
            let corner = DVec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            );
            (corner - ray.origin()).length()
        })
        .fold(0.0, f64::max);
    let r = r0 + k * far;
    let (lo, hi) = (min - DVec3::splat(r), max + DVec3::splat(r));
    // Slab test from t = 0.
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    for axis in 0..3 {
        let o = ray.origin()[axis];
        let d = ray.direction()[axis];
        if d == 0.0 {
            if o < lo[axis] || o > hi[axis] {
                return false;
            }
            continue;
        }
        let (a, b) = ((lo[axis] - o) / d, (hi[axis] - o) / d);
        t0 = t0.max(a.min(b));
        t1 = t1.min(a.max(b));
        if t0 > t1 {
            return false;
        }
    }
    true
}

/// The closest points of segment [a, b] and a ray: the parameter s in [0, 1] on the
/// segment.
fn segment_param_nearest_ray(a: DVec3, b: DVec3, ray: &Ray) -> f64 {
    let u = b - a;
    let v = ray.direction();
    let w = a - ray.origin();
    let (uu, uv, vv) = (u.dot(u), u.dot(v), v.dot(v));
    let (uw, vw) = (u.dot(w), v.dot(w));
    let denominator = uu * vv - uv * uv;
    let s = if denominator.abs() <= 1e-300 || uu == 0.0 {
        0.0
    } else {
        (uv * vw - vv * uw) / denominator
    };
    s.clamp(0.0, 1.0)
}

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
struct Collector<'a> {
    scene: &'a Scene,
    q: &'a SnapQuery,
    frame: &'a Frame,
    best: Vec<Snap>,
    edges: Vec<SeenEdge>,
    /// The pixel distance of the best point snap so far (the tolerance before one): point
    /// snaps win over every other class, so nothing farther can matter any more and the
    /// search narrows to it.
    point_limit: f64,
    /// Whether candidates must be on visible surfaces.
    visible_only: bool,
    /// The first surface along a ray, the skipped nodes left out.
    surface: &'a dyn Fn(&Ray) -> Option<crate::Hit>,
}

impl Collector<'_> {
    /// The current search radius: world radius of it at distance t is `r0 + k t`.
    fn radius(&self) -> (f64, f64) {
        let pixels = search_pixels(self.point_limit);
        (self.frame.r0 * pixels, self.frame.k * pixels)
    }

    /// Offers a point; kept when within the tolerance and not cut away by the section.
    fn offer(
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
            if self.visible_only && !is_seen(self.q, &snap, self.surface, self.scene) {
                return;
            }
            self.point_limit = pixel_distance;
        }
        self.best.push(snap);
    }

    /// The candidates of one triangle of a node.
    fn triangle(&mut self, id: NodeId, world_from_local: &DAffine3, t: u32, corners: [DVec3; 3]) {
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
    fn intersections(&mut self) {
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

/// Distance from point p to segment [a, b] in the plane.
fn distance_to_segment(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let length2 = ab.length_squared();
    let s = if length2 > 0.0 {
        ((p - a).dot(ab) / length2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * s)
}

/// Where segments [a0, a1] and [b0, b1] cross in the plane: the parameters on each.
fn segment_crossing(a: [DVec2; 2], b: [DVec2; 2]) -> Option<(f64, f64)> {
    let r = a[1] - a[0];
    let s = b[1] - b[0];
    let denominator = r.perp_dot(s);
    if denominator == 0.0 {
        return None;
    }
    let qp = b[0] - a[0];
    let t = qp.perp_dot(s) / denominator;
    let u = qp.perp_dot(r) / denominator;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u)).then_some((t, u))
}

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
        let mut collector = Collector {
            scene: self,
            q: query,
            frame: &frame,
            best: Vec::new(),
            edges: Vec::new(),
            point_limit: query.tolerance,
            visible_only,
            surface: &surface,
        };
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
            !visible_only || snap.kind.class() == 0 || is_seen(query, snap, &surface, self)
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
        let distance = |id: &NodeId| {
            let c = self
                .node(*id)
                .map_or(DVec3::ZERO, |n| n.world_aabb().center());
            let along = (c - frame.ray.origin()).dot(frame.ray.direction());
            (c - frame.ray.at(along)).length_squared()
        };
        found.sort_by(|a, b| distance(a).total_cmp(&distance(b)).then(a.cmp(b)));
        found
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

/// Whether a snapped point is on a visible surface: nothing nearer along the pick ray
/// through its pixel (within a small tolerance of its depth).
fn is_seen(
    query: &SnapQuery,
    snap: &Snap,
    surface: &dyn Fn(&Ray) -> Option<crate::Hit>,
    scene: &Scene,
) -> bool {
    let Ok(ray) = query.camera.pick_ray(&query.viewport, snap.pixel) else {
        return false;
    };
    let along = (snap.world - ray.origin()).dot(ray.direction());
    let scene_size = scene.visible_world_aabb().size().max_element().max(1e-9);
    match surface(&ray) {
        None => true,
        Some(hit) => hit.t >= along - 1e-6 * scene_size.max(along.abs()),
    }
}

/// An f32 box corner as f64 relative to `origin`, moved outwards by a few units in the last
/// place so that the f32 box still holds what it was built around.
fn widen_min(p: Vec3A, origin: DVec3) -> DVec3 {
    let p = p.as_dvec3();
    origin + p - p.abs() * 1e-6 - DVec3::splat(1e-30)
}

fn widen_max(p: Vec3A, origin: DVec3) -> DVec3 {
    let p = p.as_dvec3();
    origin + p + p.abs() * 1e-6 + DVec3::splat(1e-30)
}

/// The grid point nearest to the cursor: on the plane through the grid origin facing the
/// view (orthographic) or the horizontal plane through it (perspective).
fn grid_point(q: &SnapQuery, frame: &Frame, grid: &SnapGrid) -> Option<DVec3> {
    if !(grid.spacing.is_finite() && grid.spacing > 0.0) {
        return None;
    }
    let normal = if frame.perspective {
        DVec3::Y
    } else {
        q.camera.forward().ok()?
    };
    let ray = &frame.ray;
    let slope = normal.dot(ray.direction());
    if slope.abs() < 1e-12 {
        return None;
    }
    let t = normal.dot(grid.origin - ray.origin()) / slope;
    let on_plane = ray.at(t);
    // Round in the plane's own axes: two world axes for axis-aligned planes (the views'
    // planes), otherwise an orthonormal pair.
    let (u, v) = plane_axes(normal);
    let d = on_plane - grid.origin;
    let round = |x: f64| (x / grid.spacing).round() * grid.spacing;
    let point = grid.origin + u * round(d.dot(u)) + v * round(d.dot(v));
    Some(point)
}

/// Two unit axes spanning the plane with this normal: world axes when the normal is one.
fn plane_axes(normal: DVec3) -> (DVec3, DVec3) {
    let n = normal.abs();
    if n.x >= n.y && n.x >= n.z && n.y == 0.0 && n.z == 0.0 {
        (DVec3::Y, DVec3::Z)
    } else if n.y >= n.z && n.x == 0.0 && n.z == 0.0 {
        (DVec3::X, DVec3::Z)
    } else if n.x == 0.0 && n.y == 0.0 {
        (DVec3::X, DVec3::Y)
    } else {
        let u = normal.any_orthonormal_vector();
        (u, normal.cross(u).normalize())
    }
}
