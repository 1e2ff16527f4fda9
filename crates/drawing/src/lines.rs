//! The lines a view draws, in world space: silhouettes, creases, boundary edges (and edges
//! of three or more triangles), and section lines, with vertices welded by exact position.

use std::collections::HashMap;

use glam::{DAffine3, DVec3};
use rayon::prelude::*;
use riss_scene::{Mesh, MeshId, NodeId, Scene};

/// What makes a line a line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LineKind {
    /// An edge used by one triangle, or by three or more.
    Boundary,
    /// An edge between a triangle facing the viewer and one facing away.
    Silhouette,
    /// An edge whose two triangles meet at more than the crease angle.
    Crease,
    /// Where the section plane cuts a triangle.
    Section,
}

/// A line segment of one node, in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// The node it belongs to.
    pub node: NodeId,
    /// What it is.
    pub kind: LineKind,
    /// One end.
    pub a: DVec3,
    /// The other end.
    pub b: DVec3,
}

/// A plane that cuts the scene for a section view: what lies on the viewer's side of it
/// (`normal . (p - point) < 0`, the normal pointing away from the viewer) is cut away.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionPlane {
    /// A point of the plane.
    pub point: DVec3,
    /// Unit normal, pointing away from the viewer (into what is kept).
    pub normal: DVec3,
}

impl SectionPlane {
    /// Signed distance: negative on the cut-away side.
    pub fn distance(&self, p: DVec3) -> f64 {
        self.normal.dot(p - self.point)
    }

    /// The part of segment a-b that is kept, if any.
    pub fn clip_segment(&self, a: DVec3, b: DVec3) -> Option<(DVec3, DVec3)> {
        let (da, db) = (self.distance(a), self.distance(b));
        match (da >= 0.0, db >= 0.0) {
            (true, true) => Some((a, b)),
            (false, false) => None,
            (true, false) => Some((a, a + (b - a) * (da / (da - db)))),
            (false, true) => Some((a + (b - a) * (da / (da - db)), b)),
        }
    }

    /// The kept part of a triangle as up to two triangles.
    pub fn clip_triangle(&self, t: [DVec3; 3]) -> Vec<[DVec3; 3]> {
        let d = t.map(|p| self.distance(p));
        if d.iter().all(|&x| x >= 0.0) {
            return vec![t];
        }
        if d.iter().all(|&x| x < 0.0) {
            return Vec::new();
        }
        let mut polygon = Vec::with_capacity(4);
        for i in 0..3 {
            let j = (i + 1) % 3;
            if d[i] >= 0.0 {
                polygon.push(t[i]);
            }
            if (d[i] >= 0.0) != (d[j] >= 0.0) {
                polygon.push(t[i] + (t[j] - t[i]) * (d[i] / (d[i] - d[j])));
            }
        }
        (1..polygon.len() - 1)
            .map(|k| [polygon[0], polygon[k], polygon[k + 1]])
            .collect()
    }

    /// Where the plane cuts a triangle: a segment, when it crosses it.
    pub fn cut_triangle(&self, t: [DVec3; 3]) -> Option<(DVec3, DVec3)> {
        let d = t.map(|p| self.distance(p));
        let mut points = Vec::with_capacity(2);
        for i in 0..3 {
            let j = (i + 1) % 3;
            if (d[i] < 0.0) != (d[j] < 0.0) {
                points.push(t[i] + (t[j] - t[i]) * (d[i] / (d[i] - d[j])));
            }
        }
        (points.len() == 2).then(|| (points[0], points[1]))
    }
}

/// Where the viewer is, for telling the faces turned towards it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Viewer {
    /// Far away along a direction: the projectors' (unit, away from the viewer) of a
    /// parallel view.
    Direction(DVec3),
    /// At a point: a perspective view's eye.
    Eye(DVec3),
}

impl Viewer {
    /// Negative when a face with `normal` through `point` is turned towards the viewer,
    /// positive when away, zero when seen edge-on.
    pub fn facing(&self, normal: DVec3, point: DVec3) -> f64 {
        match self {
            Viewer::Direction(projector) => normal.dot(*projector),
            Viewer::Eye(eye) => normal.dot(point - *eye),
        }
    }
}

/// Which lines to extract.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineOptions {
    /// Edges whose triangles meet at more than this many degrees are creases.
    pub crease_degrees: f64,
    /// The section plane, if the view is a section.
    pub section: Option<SectionPlane>,
    /// A plane that cuts lines away like the section plane but draws no section lines: a
    /// perspective view's near plane.
    pub clip: Option<SectionPlane>,
}

impl Default for LineOptions {
    fn default() -> Self {
        Self {
            crease_degrees: 30.0,
            section: None,
            clip: None,
        }
    }
}

/// The edges of a mesh with vertices welded by exact position: each edge once, with the
/// triangles using it (degenerate triangles are left out: they have no direction).
pub(crate) struct MeshEdges {
    /// (vertex a, vertex b) of each edge, as indices of the mesh's positions.
    ends: Vec<[u32; 2]>,
    /// The triangles of edge `e`: `triangles[start[e]..start[e + 1]]`.
    start: Vec<u32>,
    triangles: Vec<u32>,
}

impl MeshEdges {
    pub(crate) fn of(mesh: &Mesh) -> Self {
        let (ids, welded) = riss_scene::topology::welded_vertex_ids(mesh.positions());
        // A representative vertex of each welded one: its first.
        let mut first_of = vec![u32::MAX; welded];
        for (v, &w) in ids.iter().enumerate() {
            if first_of[w as usize] == u32::MAX {
                first_of[w as usize] = v as u32;
            }
        }
        let mut half: Vec<(u32, u32, u32)> = Vec::with_capacity(mesh.triangle_count() * 3);
        for (t, tri) in mesh.triangles().iter().enumerate() {
            let w = tri.map(|v| ids[v as usize]);
            if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] {
                continue;
            }
            let [a, b, c] = mesh.triangle_vertices(t);
            if (b - a).cross(c - a) == DVec3::ZERO {
                continue;
            }
            for k in 0..3 {
                let (x, y) = (w[k], w[(k + 1) % 3]);
                half.push((x.min(y), x.max(y), t as u32));
            }
        }
        half.par_sort_unstable();
        let mut ends = Vec::new();
        let mut start = Vec::new();
        let mut triangles = Vec::with_capacity(half.len());
        let mut previous = None;
        for &(a, b, t) in &half {
            if previous != Some((a, b)) {
                previous = Some((a, b));
                ends.push([first_of[a as usize], first_of[b as usize]]);
                start.push(triangles.len() as u32);
            }
            triangles.push(t);
        }
        start.push(triangles.len() as u32);
        Self {
            ends,
            start,
            triangles,
        }
    }
}

/// The welded edges of meshes, kept across the views of one sheet (they do not depend on
/// the view).
#[derive(Default)]
pub struct EdgeCache(HashMap<MeshId, MeshEdges>);

impl EdgeCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }
}

impl std::fmt::Debug for EdgeCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EdgeCache")
            .field("meshes", &self.0.len())
            .finish()
    }
}

/// The lines of every shown node of `scene` for a view from `viewer`, in a fixed order
/// (nodes in id order, edges in welded-vertex order).
pub fn extract_lines(scene: &Scene, viewer: Viewer, options: &LineOptions) -> Vec<Line> {
    extract_lines_cached(scene, viewer, options, &mut EdgeCache::new())
}

/// [`extract_lines`] with the meshes' edges taken from (and added to) `cache`.
pub fn extract_lines_cached(
    scene: &Scene,
    viewer: Viewer,
    options: &LineOptions,
    cache: &mut EdgeCache,
) -> Vec<Line> {
    let edges_of = &mut cache.0;
    let mut out = Vec::new();
    let cos_crease = options.crease_degrees.clamp(0.0, 180.0).to_radians().cos();
    for (id, node) in scene.nodes() {
        if !node.effectively_visible() {
            continue;
        }
        let Some(mesh_id) = node.mesh() else { continue };
        let Some(mesh) = scene.mesh(mesh_id) else {
            continue;
        };
        if node.local_from_world().is_none() {
            continue;
        }
        let edges = edges_of
            .entry(mesh_id)
            .or_insert_with(|| MeshEdges::of(mesh));
        let world = node.world_from_local();
        out.extend(node_lines(id, mesh, edges, &world, viewer, cos_crease));
        if let Some(plane) = &options.section {
            for t in 0..mesh.triangle_count() {
                let tri = mesh.triangle_vertices(t).map(|p| world.transform_point3(p));
                if let Some((a, b)) = plane.cut_triangle(tri) {
                    out.push(Line {
                        node: id,
                        kind: LineKind::Section,
                        a,
                        b,
                    });
                }
            }
        }
    }
    if let Some(plane) = &options.section {
        out = out
            .into_iter()
            .filter_map(|line| {
                if line.kind == LineKind::Section {
                    return Some(line);
                }
                plane
                    .clip_segment(line.a, line.b)
                    .map(|(a, b)| Line { a, b, ..line })
            })
            .collect();
    }
    if let Some(plane) = &options.clip {
        out = out
            .into_iter()
            .filter_map(|line| {
                plane
                    .clip_segment(line.a, line.b)
                    .map(|(a, b)| Line { a, b, ..line })
            })
            .collect();
    }
    out
}

/// The lines of one node.
fn node_lines(
    node: NodeId,
    mesh: &Mesh,
    edges: &MeshEdges,
    world: &DAffine3,
    viewer: Viewer,
    cos_crease: f64,
) -> Vec<Line> {
    let normal = |t: u32| {
        let [a, b, c] = mesh
            .triangle_vertices(t as usize)
            .map(|p| world.transform_point3(p));
        (b - a).cross(c - a).normalize_or_zero()
    };
    (0..edges.ends.len())
        .into_par_iter()
        .with_min_len(4096)
        .filter_map(|e| {
            let around = &edges.triangles[edges.start[e] as usize..edges.start[e + 1] as usize];
            let [a, b] = edges.ends[e];
            let p = |v: u32| world.transform_point3(mesh.positions()[v as usize].as_dvec3());
            let kind = match around {
                [_] => LineKind::Boundary,
                [t, u] => {
                    let (n, m) = (normal(*t), normal(*u));
                    // Both faces contain the edge: seen from a point, their facing is
                    // judged at the same place.
                    let at = p(a);
                    let (fn_, fm) = (viewer.facing(n, at), viewer.facing(m, at));
                    if (fn_ < 0.0) != (fm < 0.0) {
                        LineKind::Silhouette
                    } else if n.dot(m) < cos_crease - 1e-12 {
                        LineKind::Crease
                    } else {
                        return None;
                    }
                }
                _ => LineKind::Boundary,
            };
            Some(Line {
                node,
                kind,
                a: p(a),
                b: p(b),
            })
        })
        .collect()
}
