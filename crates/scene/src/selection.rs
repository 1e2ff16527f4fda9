//! Triangle selection within nodes: sets of triangle indices per node, selected by ray or
//! by a rectangle in a view.

use std::collections::BTreeMap;

use glam::{DVec2, DVec4};
use riss_math::{Camera, DepthRange, Ray, Viewport};

use crate::topology::{Regions, vertex_regions, welded_vertex_ids};
use crate::{NodeId, PickOptions, Scene};

/// A set of triangle indices of one mesh, as a bit set (1 bit per triangle).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct TriangleSet {
    bits: Vec<u64>,
    triangle_count: usize,
    selected: usize,
}

impl TriangleSet {
    /// An empty set for a mesh with `triangle_count` triangles.
    pub fn new(triangle_count: usize) -> Self {
        Self {
            bits: vec![0; triangle_count.div_ceil(64)],
            triangle_count,
            selected: 0,
        }
    }

    /// Number of triangles of the mesh (the set's universe).
    pub fn triangle_count(&self) -> usize {
        self.triangle_count
    }

    /// Number of selected triangles.
    pub fn len(&self) -> usize {
        self.selected
    }

    /// Whether nothing is selected.
    pub fn is_empty(&self) -> bool {
        self.selected == 0
    }

    /// Whether `triangle` is selected (false when out of range).
    pub fn contains(&self, triangle: u32) -> bool {
        let t = triangle as usize;
        t < self.triangle_count && self.bits[t / 64] & (1 << (t % 64)) != 0
    }

    /// Selects or deselects one triangle; returns whether the set changed. Indices out of
    /// range are ignored.
    pub fn set(&mut self, triangle: u32, selected: bool) -> bool {
        let t = triangle as usize;
        if t >= self.triangle_count || self.contains(triangle) == selected {
            return false;
        }
        self.bits[t / 64] ^= 1 << (t % 64);
        if selected {
            self.selected += 1;
        } else {
            self.selected -= 1;
        }
        true
    }

    /// Flips one triangle's state.
    pub fn toggle(&mut self, triangle: u32) -> bool {
        let now = self.contains(triangle);
        self.set(triangle, !now)
    }

    /// Selects exactly the triangles that were not selected.
    pub fn invert(&mut self) {
        for word in &mut self.bits {
            *word = !*word;
        }
        // Clear the padding bits past the last triangle.
        let tail = self.triangle_count % 64;
        if tail != 0
            && let Some(last) = self.bits.last_mut()
        {
            *last &= (1u64 << tail) - 1;
        }
        self.selected = self.triangle_count - self.selected;
    }

    /// Deselects everything.
    pub fn clear(&mut self) {
        self.bits.iter_mut().for_each(|w| *w = 0);
        self.selected = 0;
    }

    /// The selected triangle indices in increasing order.
    pub fn iter(&self) -> impl Iterator<Item = u32> + '_ {
        self.bits.iter().enumerate().flat_map(|(w, &word)| {
            let mut word = word;
            std::iter::from_fn(move || {
                if word == 0 {
                    return None;
                }
                let bit = word.trailing_zeros();
                word &= word - 1;
                Some((w * 64) as u32 + bit)
            })
        })
    }
}

/// How a selection gesture combines with what is selected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SelectMode {
    /// Replace the node's selection (plain click or drag).
    Replace,
    /// Add to it (Shift).
    Add,
    /// Remove from it (Ctrl+Shift / Alt).
    Remove,
    /// Flip each triangle (Ctrl).
    Toggle,
}

/// Which triangles a rectangle selects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RectMode {
    /// Triangles whose projection lies wholly inside the rectangle.
    Inside,
    /// Triangles whose projection overlaps the rectangle at all.
    Touching,
}

/// Selected triangles, per node.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct TriangleSelection {
    sets: BTreeMap<NodeId, TriangleSet>,
}

impl TriangleSelection {
    /// No triangles selected.
    pub fn new() -> Self {
        Self::default()
    }

    fn set_for(&mut self, scene: &Scene, node: NodeId) -> Option<&mut TriangleSet> {
        let count = scene
            .node(node)?
            .mesh()
            .and_then(|m| scene.mesh(m))?
            .triangle_count();
        Some(
            self.sets
                .entry(node)
                .or_insert_with(|| TriangleSet::new(count)),
        )
    }

    /// The node's selected triangles, if any set exists for it.
    pub fn get(&self, node: NodeId) -> Option<&TriangleSet> {
        self.sets.get(&node)
    }

    /// Whether triangle `triangle` of `node` is selected.
    pub fn contains(&self, node: NodeId, triangle: u32) -> bool {
        self.sets.get(&node).is_some_and(|s| s.contains(triangle))
    }

    /// Applies `mode` to the given triangles of `node`. Returns how many triangles
    /// changed state. Nodes without a mesh are ignored.
    pub fn apply(
        &mut self,
        scene: &Scene,
        node: NodeId,
        triangles: &[u32],
        mode: SelectMode,
    ) -> usize {
        let Some(set) = self.set_for(scene, node) else {
            return 0;
        };
        let mut changed = 0;
        if mode == SelectMode::Replace {
            let keep: std::collections::HashSet<u32> = triangles.iter().copied().collect();
            let drop: Vec<u32> = set.iter().filter(|t| !keep.contains(t)).collect();
            for t in drop {
                changed += usize::from(set.set(t, false));
            }
        }
        for &t in triangles {
            changed += usize::from(match mode {
                SelectMode::Replace | SelectMode::Add => set.set(t, true),
                SelectMode::Remove => set.set(t, false),
                SelectMode::Toggle => set.toggle(t),
            });
        }
        changed
    }

    /// Inverts the node's selection.
    pub fn invert(&mut self, scene: &Scene, node: NodeId) {
        if let Some(set) = self.set_for(scene, node) {
            set.invert();
        }
    }

    /// Deselects the node's triangles.
    pub fn clear_node(&mut self, node: NodeId) {
        self.sets.remove(&node);
    }

    /// Deselects everything.
    pub fn clear(&mut self) {
        self.sets.clear();
    }

    /// Total selected triangles over all nodes.
    pub fn count(&self) -> usize {
        self.sets.values().map(TriangleSet::len).sum()
    }

    /// Selected triangles of one node.
    pub fn count_in(&self, node: NodeId) -> usize {
        self.sets.get(&node).map_or(0, TriangleSet::len)
    }

    /// Nodes that have at least one selected triangle.
    pub fn nodes(&self) -> impl Iterator<Item = NodeId> + '_ {
        self.sets
            .iter()
            .filter(|(_, s)| !s.is_empty())
            .map(|(&id, _)| id)
    }

    /// Selects the triangle of `node` that `ray` hits first (the node's own triangles
    /// only; other nodes do not occlude). Returns the triangle, if any.
    pub fn select_by_ray(
        &mut self,
        scene: &Scene,
        node: NodeId,
        ray: &Ray,
        options: &PickOptions,
        mode: SelectMode,
    ) -> Option<u32> {
        let hit = scene.pick_node(node, ray, options)?;
        self.apply(scene, node, &[hit.triangle], mode);
        Some(hit.triangle)
    }

    /// Selects the triangles of `node` that `query` chooses (see [`RectQuery`]) and
    /// applies `mode` to them. Returns the triangles the rectangle chose.
    pub fn select_in_rect(
        &mut self,
        scene: &Scene,
        node: NodeId,
        query: &RectQuery,
        mode: SelectMode,
    ) -> Vec<u32> {
        let chosen = triangles_in_rect(scene, node, query);
        self.apply(scene, node, &chosen, mode);
        chosen
    }
}

/// A rectangle selection in a view: the triangles of a node whose projection in
/// `camera`'s view of `viewport` lies inside (or touches, by `mode`) the pixel rectangle
/// with corners `corner_a` and `corner_b` (in either order). Triangles with a corner
/// behind the eye are never chosen, nor are triangles that the options' section plane
/// cuts away whole (every corner on its cut side), as click picking never finds them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RectQuery {
    /// The view's camera.
    pub camera: Camera,
    /// The view's rectangle of the render target, in pixels.
    pub viewport: Viewport,
    /// One corner of the selection rectangle, in pixels (where the drag started).
    pub corner_a: DVec2,
    /// The opposite corner, in pixels (where the drag is now).
    pub corner_b: DVec2,
    /// Whether a triangle must lie wholly inside the rectangle or only touch it.
    pub mode: RectMode,
    /// Whether a triangle counts only when the pick through the pixel of its centroid
    /// finds it (nothing of the scene in front of it there).
    pub visible_only: bool,
    /// The view's pick options: its section plane hides what lies in front of it, as it
    /// does for click picking (and the visibility picks of `visible_only` use them).
    pub options: PickOptions,
}

impl RectQuery {
    /// A query for the triangles wholly inside the rectangle, ignoring occlusion, with
    /// default pick options; set the other fields to change that.
    pub fn new(camera: Camera, viewport: Viewport, corner_a: DVec2, corner_b: DVec2) -> Self {
        Self {
            camera,
            viewport,
            corner_a,
            corner_b,
            mode: RectMode::Inside,
            visible_only: false,
            options: PickOptions::default(),
        }
    }
}

/// The triangles of `node` that `query` chooses (what
/// [`TriangleSelection::select_in_rect`] selects), without changing a selection; in
/// increasing order.
pub fn triangles_in_rect(scene: &Scene, node: NodeId, query: &RectQuery) -> Vec<u32> {
    let RectQuery {
        camera,
        viewport,
        corner_a,
        corner_b,
        mode: rect_mode,
        visible_only,
        options,
    } = *query;
    let Some(n) = scene.node(node) else {
        return Vec::new();
    };
    let Some(mesh) = n.mesh().and_then(|m| scene.mesh(m)) else {
        return Vec::new();
    };
    let Ok(aspect) = viewport.aspect() else {
        return Vec::new();
    };
    let Ok(clip_from_world) = camera.clip_from_world(aspect, DepthRange::ZeroToOne) else {
        return Vec::new();
    };
    let clip_from_local = clip_from_world * glam::DMat4::from(n.world_from_local());
    let rect_min = corner_a.min(corner_b);
    let rect_max = corner_a.max(corner_b);
    let to_pixel = |p: glam::DVec3| -> Option<DVec2> {
        let clip: DVec4 = clip_from_local * p.extend(1.0);
        (clip.w > 0.0).then(|| viewport.pixel_from_ndc(clip.truncate().truncate() / clip.w))
    };
    let world_from_local = n.world_from_local();
    let mut chosen = Vec::new();
    for triangle in 0..mesh.triangle_count() {
        let [a, b, c] = mesh.triangle_vertices(triangle);
        if let Some(plane) = &options.clip_plane
            && [a, b, c]
                .iter()
                .all(|&p| plane.signed_distance(world_from_local.transform_point3(p)) > 0.0)
        {
            continue;
        }
        let (Some(pa), Some(pb), Some(pc)) = (to_pixel(a), to_pixel(b), to_pixel(c)) else {
            continue;
        };
        let inside = |p: DVec2| p.cmpge(rect_min).all() && p.cmple(rect_max).all();
        let selected = match rect_mode {
            RectMode::Inside => inside(pa) && inside(pb) && inside(pc),
            RectMode::Touching => triangle_overlaps_rect([pa, pb, pc], rect_min, rect_max),
        };
        if !selected {
            continue;
        }
        if visible_only {
            let centroid = (pa + pb + pc) / 3.0;
            let visible = camera
                .pick_ray(&viewport, centroid)
                .ok()
                .and_then(|ray| scene.pick_with(&ray, &options))
                .is_some_and(|hit| hit.node == node && hit.triangle == triangle as u32);
            if !visible {
                continue;
            }
        }
        chosen.push(triangle as u32);
    }
    chosen
}

/// How many triangles of `node` the section plane of `options` leaves (all of them
/// without one): those with a corner on the kept side. A box that must hold a node whole
/// holds these.
pub fn kept_triangle_count(scene: &Scene, node: NodeId, options: &PickOptions) -> usize {
    let Some(n) = scene.node(node) else {
        return 0;
    };
    let Some(mesh) = n.mesh().and_then(|m| scene.mesh(m)) else {
        return 0;
    };
    let Some(plane) = &options.clip_plane else {
        return mesh.triangle_count();
    };
    let world_from_local = n.world_from_local();
    (0..mesh.triangle_count())
        .filter(|&triangle| {
            mesh.triangle_vertices(triangle)
                .iter()
                .any(|&p| plane.signed_distance(world_from_local.transform_point3(p)) <= 0.0)
        })
        .count()
}

/// Separating-axis test of a 2D triangle against an axis-aligned rectangle: they overlap
/// unless the rectangle's axes or one of the triangle's edge normals separates them.
pub fn triangle_overlaps_rect(triangle: [DVec2; 3], rect_min: DVec2, rect_max: DVec2) -> bool {
    let tri_min = triangle[0].min(triangle[1]).min(triangle[2]);
    let tri_max = triangle[0].max(triangle[1]).max(triangle[2]);
    if tri_max.x < rect_min.x
        || tri_min.x > rect_max.x
        || tri_max.y < rect_min.y
        || tri_min.y > rect_max.y
    {
        return false;
    }
    let corners = [
        rect_min,
        DVec2::new(rect_max.x, rect_min.y),
        rect_max,
        DVec2::new(rect_min.x, rect_max.y),
    ];
    for i in 0..3 {
        let edge = triangle[(i + 1) % 3] - triangle[i];
        let axis = edge.perp();
        if axis == DVec2::ZERO {
            continue;
        }
        // The interval a set of points covers along the axis (no allocation: this runs
        // for every triangle of a box selection).
        let span = |points: &[DVec2]| {
            points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &p| {
                    let v = axis.dot(p);
                    (lo.min(v), hi.max(v))
                })
        };
        let (t_lo, t_hi) = span(&triangle);
        let (r_lo, r_hi) = span(&corners);
        if t_hi < r_lo || r_hi < t_lo {
            return false;
        }
    }
    true
}

/// How [`linked_triangles`] connects triangles.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Linking {
    /// Through any shared vertex: loose parts (what select linked and separate by loose
    /// parts use by default).
    #[default]
    Vertices,
    /// Through shared edges whose dihedral angle is at most this many degrees: a crease
    /// sharper than it delimits the region.
    EdgesWithin(f64),
}

/// The triangles of `mesh` connected to any of `seeds` (seeds out of range are ignored),
/// in increasing order, the seeds included. Vertices are welded by exact position.
pub fn linked_triangles(mesh: &crate::Mesh, seeds: &[u32], linking: Linking) -> Vec<u32> {
    let triangles = mesh.triangles();
    let (ids, welded_count) = welded_vertex_ids(mesh.positions());
    let mut regions = match linking {
        Linking::Vertices => vertex_regions(mesh, &ids, welded_count),
        Linking::EdgesWithin(degrees) => {
            let mut regions = Regions::new(triangles.len());
            let cos_limit = degrees.to_radians().cos();
            let normal = |t: usize| {
                let [a, b, c] = mesh.triangle_vertices(t);
                (b - a).cross(c - a).normalize_or_zero()
            };
            let mut first: std::collections::HashMap<(u32, u32), u32> =
                std::collections::HashMap::new();
            for (t, tri) in triangles.iter().enumerate() {
                for k in 0..3 {
                    let (a, b) = (ids[tri[k] as usize], ids[tri[(k + 1) % 3] as usize]);
                    let edge = (a.min(b), a.max(b));
                    match first.get(&edge) {
                        None => {
                            first.insert(edge, t as u32);
                        }
                        Some(&other) => {
                            if normal(other as usize).dot(normal(t)) >= cos_limit - 1e-12 {
                                regions.union(other, t as u32);
                            }
                        }
                    }
                }
            }
            regions
        }
    };
    let wanted: std::collections::HashSet<u32> = seeds
        .iter()
        .filter(|&&s| (s as usize) < triangles.len())
        .map(|&s| regions.find(s))
        .collect();
    (0..triangles.len() as u32)
        .filter(|&t| wanted.contains(&regions.find(t)))
        .collect()
}
