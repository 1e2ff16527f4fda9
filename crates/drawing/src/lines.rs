//! The lines a view draws, in world space: silhouettes, creases, boundary edges (and edges
//! of three or more triangles), and section lines, with vertices welded by exact position.

use std::collections::HashMap;

use glam::{DAffine3, DVec3};
use rayon::prelude::*;
use riss_scene::topology::Regions;
use riss_scene::{Mesh, MeshId, Node, NodeId, Scene};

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
    /// Per triangle, +1 or -1 where it belongs to a closed part (see [`part_orientations`]),
    /// 0 elsewhere.
    outward: Vec<i8>,
    /// Per triangle, across each of its edges (corner k to corner k + 1) the triangle it
    /// shares that edge with where exactly two use it, in opposite directions (a
    /// consistently turned surface goes on there); [`NO_NEIGHBOUR`] elsewhere.
    neighbours: Vec<[u32; 3]>,
}

/// No triangle across an edge (see [`MeshEdges::neighbours`]).
pub(crate) const NO_NEIGHBOUR: u32 = u32::MAX;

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
        // (lower welded vertex, higher, triangle << 1 | whether it runs from higher to
        // lower). Triangle numbers fit in 31 bits: 2^31 triangles take 24 GiB of indices
        // alone.
        let half_edges = |(t, tri): (usize, &[u32; 3])| {
            let w = tri.map(|v| ids[v as usize]);
            let [a, b, c] = mesh.triangle_vertices(t);
            let kept =
                w[0] != w[1] && w[1] != w[2] && w[0] != w[2] && (b - a).cross(c - a) != DVec3::ZERO;
            kept.then(|| {
                (0..3).map(move |k| {
                    let (x, y) = (w[k], w[(k + 1) % 3]);
                    (x.min(y), x.max(y), (t as u32) << 1 | u32::from(x > y))
                })
            })
            .into_iter()
            .flatten()
        };
        let mut half: Vec<(u32, u32, u32)> = mesh
            .triangles()
            .par_iter()
            .enumerate()
            .with_min_len(4096)
            .flat_map_iter(half_edges)
            .collect();
        half.par_sort_unstable();
        let mut ends = Vec::new();
        let mut start = Vec::new();
        let mut triangles = Vec::with_capacity(half.len());
        for same in half.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
            ends.push([first_of[same[0].0 as usize], first_of[same[0].1 as usize]]);
            start.push(triangles.len() as u32);
            triangles.extend(same.iter().map(|h| h.2 >> 1));
        }
        start.push(triangles.len() as u32);
        let outward = part_orientations(mesh, &half);
        let mut neighbours = vec![[NO_NEIGHBOUR; 3]; mesh.triangle_count()];
        // The corner an edge of welded vertices (x, y) starts at in triangle t.
        let corner = |t: u32, x: u32, y: u32| {
            let w = mesh.triangles()[t as usize].map(|v| ids[v as usize]);
            (0..3).find(|&k| {
                let (u, v) = (w[k], w[(k + 1) % 3]);
                (u == x && v == y) || (u == y && v == x)
            })
        };
        for same in half.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
            if let [x, y] = same
                && (x.2 & 1) != (y.2 & 1)
            {
                let (s, t) = (x.2 >> 1, y.2 >> 1);
                if let (Some(i), Some(j)) = (corner(s, x.0, x.1), corner(t, x.0, x.1)) {
                    neighbours[s as usize][i] = t;
                    neighbours[t as usize][j] = s;
                }
            }
        }
        Self {
            ends,
            start,
            triangles,
            outward,
            neighbours,
        }
    }

    /// Per triangle, the triangle across each of its edges (corner k to corner k + 1)
    /// where exactly two triangles use the edge, in opposite directions, else
    /// [`NO_NEIGHBOUR`].
    pub(crate) fn neighbours(&self) -> &[[u32; 3]] {
        &self.neighbours
    }

    /// Per triangle, +1 or -1 where it belongs to a closed part, 0 elsewhere.
    pub(crate) fn outward(&self) -> &[i8] {
        &self.outward
    }
}

/// Per triangle of `mesh`, given its sorted half edges (as [`MeshEdges::of`] makes them):
/// +1 where the triangle belongs to a closed part whose corners run counter-clockwise seen
/// from outside (a positive volume), -1 where they run clockwise (a negative one), and 0
/// where its part is open (an edge of it used by one triangle, by three or more, or twice
/// in the same direction) or encloses no volume to judge by.
///
/// A part is a set of triangles joined through edges each used exactly twice, in opposite
/// directions. Where a line lies behind such a part, a ray from it to the viewer that
/// crosses a face turned away from the viewer (entering the part) leaves it again through
/// a nearer face turned towards the viewer: only those need to be tested as occluders.
fn part_orientations(mesh: &Mesh, half: &[(u32, u32, u32)]) -> Vec<i8> {
    let count = mesh.triangle_count();
    // Triangles joined through the edges that keep a part closed.
    let mut parts = Regions::new(count);
    let mut used = vec![false; count];
    let mut open = vec![false; count];
    for same in half.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
        for h in same {
            used[(h.2 >> 1) as usize] = true;
        }
        match same {
            [x, y] if (x.2 & 1) != (y.2 & 1) => parts.union(x.2 >> 1, y.2 >> 1),
            _ => {
                for h in same {
                    open[(h.2 >> 1) as usize] = true;
                }
            }
        }
    }
    // Per part (its root): open or not, its signed volume (six times, from its root
    // triangle's first corner: near the part, so that far-off coordinates do not cancel
    // it away) and the sum of the terms' sizes.
    let mut volume = vec![0.0f64; count];
    let mut size = vec![0.0f64; count];
    let mut part_open = vec![false; count];
    let roots: Vec<u32> = (0..count as u32).map(|t| parts.find(t)).collect();
    for t in 0..count {
        if !used[t] {
            continue;
        }
        let r = roots[t] as usize;
        part_open[r] |= open[t];
        let origin = mesh.positions()[mesh.triangles()[r][0] as usize].as_dvec3();
        let [a, b, c] = mesh.triangle_vertices(t).map(|p| p - origin);
        let term = a.dot(b.cross(c));
        volume[r] += term;
        size[r] += term.abs();
    }
    (0..count)
        .map(|t| {
            let r = roots[t] as usize;
            // The volume's rounding is far below a millionth of its terms' sizes; a part
            // flatter than that (two faces back to back) has no outside to tell.
            if !used[t] || part_open[r] || volume[r].abs() <= 1e-6 * size[r] {
                0
            } else if volume[r] > 0.0 {
                1
            } else {
                -1
            }
        })
        .collect()
}

/// How many nodes' lines are extracted in parallel at a time.
const NODES_PER_BATCH: usize = 256;

/// The welded edges of meshes, kept across the views of one sheet (they do not depend on
/// the view).
#[derive(Default)]
pub struct EdgeCache(HashMap<MeshId, MeshEdges>);

impl EdgeCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// The edges of `mesh` (made and kept on first use).
    #[cfg(test)]
    pub(crate) fn edges(&mut self, id: MeshId, mesh: &Mesh) -> &MeshEdges {
        self.0.entry(id).or_insert_with(|| MeshEdges::of(mesh))
    }

    /// The edges of a mesh made earlier, if any.
    pub(crate) fn get(&self, id: MeshId) -> Option<&MeshEdges> {
        self.0.get(&id)
    }
}

/// Whether the edge cache is needed after a view.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum KeepEdges {
    /// More views follow: keep the edges.
    Yes,
    /// The sheet's last view: the edges are emptied as soon as its occluders' outline is
    /// known, so that they do not add to the memory peak of its occluder tree, pieces and
    /// chains.
    No,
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
    let cos_crease = options.crease_degrees.clamp(0.0, 180.0).to_radians().cos();
    // The shown nodes with a mesh, in id order.
    let shown: Vec<(NodeId, &Node, MeshId, &Mesh)> = scene
        .nodes()
        .filter(|(_, node)| node.effectively_visible() && node.local_from_world().is_some())
        .filter_map(|(id, node)| {
            let mesh_id = node.mesh()?;
            Some((id, node, mesh_id, scene.mesh(mesh_id)?))
        })
        .collect();
    // The edges of meshes not yet in the cache, each made once, meshes in parallel (a
    // hierarchy has thousands of small ones).
    let mut missing: Vec<(MeshId, &Mesh)> = shown
        .iter()
        .filter(|(_, _, mesh_id, _)| cache.get(*mesh_id).is_none())
        .map(|&(_, _, mesh_id, mesh)| (mesh_id, mesh))
        .collect();
    missing.sort_unstable_by_key(|(mesh_id, _)| *mesh_id);
    missing.dedup_by_key(|(mesh_id, _)| *mesh_id);
    let made: Vec<(MeshId, MeshEdges)> = missing
        .into_par_iter()
        .map(|(mesh_id, mesh)| (mesh_id, MeshEdges::of(mesh)))
        .collect();
    cache.0.extend(made);
    let cache = &*cache;
    let node_lines_of = |&(id, node, mesh_id, mesh): &(NodeId, &Node, MeshId, &Mesh)| {
        let Some(edges) = cache.get(mesh_id) else {
            return Vec::new();
        };
        let world = node.world_from_local();
        let mut lines = node_lines(id, mesh, edges, &world, viewer, cos_crease);
        if let Some(plane) = &options.section {
            lines.extend((0..mesh.triangle_count()).filter_map(|t| {
                let tri = mesh.triangle_vertices(t).map(|p| world.transform_point3(p));
                plane.cut_triangle(tri).map(|(a, b)| Line {
                    node: id,
                    kind: LineKind::Section,
                    a,
                    b,
                })
            }));
        }
        lines
    };
    // Nodes in parallel, a batch at a time, so that only a batch's lines are held twice.
    let mut out = Vec::new();
    for batch in shown.chunks(NODES_PER_BATCH) {
        let lines: Vec<Vec<Line>> = batch.par_iter().map(node_lines_of).collect();
        for node in lines {
            out.extend(node);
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

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;

    /// A unit cube's 12 triangles (counter-clockwise seen from outside), its corners
    /// moved by `offset`, each triangle with its own three vertices (as STL repeats them).
    fn cube(offset: Vec3, inside_out: bool) -> (Vec<Vec3>, Vec<u32>) {
        let corner = |i: u32| {
            Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32) + offset
        };
        let faces: [[u32; 3]; 12] = [
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ];
        let mut positions = Vec::new();
        for f in faces {
            let f = if inside_out { [f[0], f[2], f[1]] } else { f };
            positions.extend(f.map(corner));
        }
        let indices = (0..positions.len() as u32).collect();
        (positions, indices)
    }

    fn outward(positions: Vec<Vec3>, indices: &[u32]) -> Vec<i8> {
        let mesh = Mesh::new("parts", positions, indices, None, [1.0; 4]).unwrap();
        MeshEdges::of(&mesh).outward().to_vec()
    }

    #[test]
    fn closed_parts_get_the_sign_of_their_volume_and_open_ones_none() {
        let (p, i) = cube(Vec3::ZERO, false);
        assert_eq!(outward(p, &i), vec![1; 12]);
        let (p, i) = cube(Vec3::ZERO, true);
        assert_eq!(outward(p, &i), vec![-1; 12]);
        // One face gone: the part is open.
        let (p, mut i) = cube(Vec3::ZERO, false);
        i.truncate(33);
        assert_eq!(outward(p, &i), vec![0; 11]);
        // A cube with one triangle turned around: closed, but not consistently.
        let (p, mut i) = cube(Vec3::ZERO, false);
        i.swap(0, 1);
        assert_eq!(outward(p, &i), vec![0; 12]);
    }

    #[test]
    fn each_part_of_a_mesh_is_judged_on_its_own() {
        // Far from the origin (the volume is taken near each part), one inside out, one
        // open, one a square sheet with both sides (closed, but enclosing nothing).
        let (mut p, mut i) = cube(Vec3::splat(1000.0), false);
        let (q, j) = cube(Vec3::new(1003.0, 1000.0, 1000.0), true);
        let base = p.len() as u32;
        p.extend(q);
        i.extend(j.iter().map(|&k| k + base));
        let (q, j) = cube(Vec3::new(1006.0, 1000.0, 1000.0), false);
        let base = p.len() as u32;
        p.extend(q);
        i.extend(j[..33].iter().map(|&k| k + base));
        let base = p.len() as u32;
        p.extend([
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
        ]);
        i.extend([0, 1, 2, 2, 1, 3, 0, 2, 1, 2, 3, 1].map(|k| k + base));
        let signs = outward(p, &i);
        assert_eq!(signs[..12], [1; 12]);
        assert_eq!(signs[12..24], [-1; 12]);
        assert_eq!(signs[24..35], [0; 11]);
        assert_eq!(signs[35..], [0; 4]);
    }
}
