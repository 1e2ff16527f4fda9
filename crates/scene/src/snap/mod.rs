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

//!
//! The parts: this module holds the query's types and the order of candidates; `frame`
//! the cursor's ray, projection and tolerance region with the geometry they need,
//! `collect` the candidates of triangles and their visibility, `search` the walk down both
//! BVH levels (`Scene::snap`), `grid` grid points.

use glam::{DVec2, DVec3};
use riss_math::{Camera, Viewport};

use crate::{NodeId, PickOptions};

mod collect;
mod frame;
mod grid;
mod search;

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
    pub(super) fn class(self) -> u8 {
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
    pub(super) fn before(&self, other: &Snap) -> bool {
        let (a, b) = (self.key(), other.key());
        a.0.cmp(&b.0)
            .then(a.1.total_cmp(&b.1))
            .then(a.2.total_cmp(&b.2))
            .then(a.3.cmp(&b.3))
            .then(a.4.cmp(&b.4))
            .is_lt()
    }
}
