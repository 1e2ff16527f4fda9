//! How a mesh's triangles hang together, with vertices welded by exact position (OBJ and
//! STL repeat vertices): loose parts, faces of similar direction, one ring more or less
//! of a selection, and the measures the inspector shows for a selection.

use std::collections::HashMap;

use glam::{DVec3, Vec3};
use rayon::prelude::*;
use riss_math::DAabb;

use crate::Mesh;
use crate::mesh_edit::BitSet;

/// A vertex position as exact bits (-0.0 taken as 0.0), so that positions OBJ and STL
/// repeat weld into one vertex and nothing else does.
fn weld_key(p: Vec3) -> [u32; 3] {
    [p.x + 0.0, p.y + 0.0, p.z + 0.0].map(f32::to_bits)
}

/// Every vertex's welded id (equal positions, equal ids, numbered from 0 in order of
/// first appearance) and the number of welded vertices: the one weld of select linked,
/// loose parts, vertex moves and the drawings' edges.
pub fn welded_vertex_ids(positions: &[Vec3]) -> (Vec<u32>, usize) {
    if positions.len() < PARALLEL_WELD_VERTICES {
        let mut welded: HashMap<[u32; 3], u32> = HashMap::with_capacity(positions.len());
        let ids = positions
            .iter()
            .map(|&p| {
                let next = welded.len() as u32;
                *welded.entry(weld_key(p)).or_insert(next)
            })
            .collect();
        return (ids, welded.len());
    }
    // Big meshes: the vertices sorted by position (and index) in parallel, so that equal
    // positions come together, the first of each in front; the same numbering.
    let mut keyed: Vec<([u32; 3], u32)> = positions
        .par_iter()
        .enumerate()
        .map(|(i, &p)| (weld_key(p), i as u32))
        .collect();
    keyed.par_sort_unstable();
    // Each vertex's first equal (itself where it comes first).
    let mut first = vec![0u32; positions.len()];
    for same in keyed.chunk_by(|x, y| x.0 == y.0) {
        for &(_, i) in same {
            first[i as usize] = same[0].1;
        }
    }
    drop(keyed);
    // Numbered in order of first appearance: a vertex's first equal comes before it.
    let mut ids = vec![0u32; positions.len()];
    let mut count = 0;
    for i in 0..positions.len() {
        let f = first[i] as usize;
        if f == i {
            ids[i] = count;
            count += 1;
        } else {
            ids[i] = ids[f];
        }
    }
    (ids, count as usize)
}

/// From this many vertices on, [`welded_vertex_ids`] sorts in parallel instead of hashing.
const PARALLEL_WELD_VERTICES: usize = 1 << 16;

/// Union-find over triangle indices (regions of a mesh's triangles).
#[derive(Debug, Clone)]
pub struct Regions(Vec<u32>);

impl Regions {
    /// Every triangle in a region of its own.
    pub fn new(count: usize) -> Self {
        Self((0..count as u32).collect())
    }

    /// The region's representative (its smallest triangle index).
    pub fn find(&mut self, mut t: u32) -> u32 {
        while self.0[t as usize] != t {
            let up = self.0[self.0[t as usize] as usize];
            self.0[t as usize] = up;
            t = up;
        }
        t
    }

    /// Joins the regions of `a` and `b`.
    pub fn union(&mut self, a: u32, b: u32) {
        let (a, b) = (self.find(a), self.find(b));
        if a != b {
            let (low, high) = (a.min(b), a.max(b));
            self.0[high as usize] = low;
        }
    }
}

/// Joins every two triangles that share a welded vertex.
pub(crate) fn vertex_regions(mesh: &Mesh, welded: &[u32], welded_count: usize) -> Regions {
    let mut regions = Regions::new(mesh.triangles().len());
    let mut first = vec![u32::MAX; welded_count];
    for (t, tri) in mesh.triangles().iter().enumerate() {
        for &v in tri {
            let w = welded[v as usize] as usize;
            if first[w] == u32::MAX {
                first[w] = t as u32;
            } else {
                regions.union(first[w], t as u32);
            }
        }
    }
    regions
}

/// The loose parts of `mesh`: triangles connected through shared (welded) vertices, each
/// part's triangles in increasing order, parts ordered by their first triangle.
pub fn loose_parts(mesh: &Mesh) -> Vec<Vec<u32>> {
    let (welded, count) = welded_vertex_ids(mesh.positions());
    let mut regions = vertex_regions(mesh, &welded, count);
    let mut part_of_root: HashMap<u32, usize> = HashMap::new();
    let mut parts: Vec<Vec<u32>> = Vec::new();
    for t in 0..mesh.triangles().len() as u32 {
        let root = regions.find(t);
        let index = *part_of_root.entry(root).or_insert_with(|| {
            parts.push(Vec::new());
            parts.len() - 1
        });
        parts[index].push(t);
    }
    parts
}

/// The unit normal of a triangle (zero for a degenerate one).
fn face_normal(mesh: &Mesh, triangle: usize) -> DVec3 {
    let [a, b, c] = mesh.triangle_vertices(triangle);
    (b - a).cross(c - a).normalize_or_zero()
}

/// Triangles whose normal is within `degrees` of the normal of `seed` (select similar):
/// with `connected`, only those reached from the seed across shared (welded) edges
/// through such triangles; otherwise every one in the mesh. Increasing order; the seed
/// is always in it (empty when the seed is out of range). A degenerate seed has no
/// direction: only degenerate triangles are similar to it.
pub fn similar_triangles(mesh: &Mesh, seed: u32, degrees: f64, connected: bool) -> Vec<u32> {
    let count = mesh.triangles().len();
    if seed as usize >= count {
        return Vec::new();
    }
    let reference = face_normal(mesh, seed as usize);
    let cos_limit = degrees.clamp(0.0, 180.0).to_radians().cos();
    let similar = |t: usize| {
        let n = face_normal(mesh, t);
        if reference == DVec3::ZERO || n == DVec3::ZERO {
            return reference == n;
        }
        n.dot(reference) >= cos_limit - 1e-12
    };
    if !connected {
        return (0..count as u32)
            .filter(|&t| t == seed || similar(t as usize))
            .collect();
    }
    let (welded, _) = welded_vertex_ids(mesh.positions());
    let edge = |t: usize, k: usize| {
        let tri = mesh.triangles()[t];
        let (a, b) = (welded[tri[k] as usize], welded[tri[(k + 1) % 3] as usize]);
        (a.min(b), a.max(b))
    };
    let mut by_edge: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
    for t in 0..count {
        for k in 0..3 {
            by_edge.entry(edge(t, k)).or_default().push(t as u32);
        }
    }
    let mut reached = BitSet::new(count);
    reached.insert(seed);
    let mut stack = vec![seed];
    let mut out = vec![seed];
    while let Some(t) = stack.pop() {
        for k in 0..3 {
            for &next in &by_edge[&edge(t as usize, k)] {
                if !reached.contains(next) && similar(next as usize) {
                    reached.insert(next);
                    stack.push(next);
                    out.push(next);
                }
            }
        }
    }
    out.sort_unstable();
    out
}

/// Marks, per welded vertex, whether a triangle in (`in_set == true`) or out of the set
/// uses it.
fn welded_touched(mesh: &Mesh, set: &BitSet, in_set: bool) -> (Vec<u32>, BitSet) {
    let (welded, count) = welded_vertex_ids(mesh.positions());
    let mut touched = BitSet::new(count);
    for (t, tri) in mesh.triangles().iter().enumerate() {
        if set.contains(t as u32) == in_set {
            tri.iter().for_each(|&v| touched.insert(welded[v as usize]));
        }
    }
    (welded, touched)
}

/// The selection grown by one ring: every triangle that shares a (welded) vertex with a
/// selected one, the selected ones included; increasing order.
pub fn grown_selection(mesh: &Mesh, selected: &[u32]) -> Vec<u32> {
    let count = mesh.triangles().len();
    let set = BitSet::from_members(count, selected.iter().copied());
    let (welded, touched) = welded_touched(mesh, &set, true);
    (0..count as u32)
        .filter(|&t| {
            mesh.triangles()[t as usize]
                .iter()
                .any(|&v| touched.contains(welded[v as usize]))
        })
        .collect()
}

/// The selection shrunk by one ring: the selected triangles none of whose (welded)
/// vertices an unselected triangle uses; increasing order.
pub fn shrunk_selection(mesh: &Mesh, selected: &[u32]) -> Vec<u32> {
    let count = mesh.triangles().len();
    let set = BitSet::from_members(count, selected.iter().copied());
    let (welded, outside) = welded_touched(mesh, &set, false);
    (0..count as u32)
        .filter(|&t| {
            set.contains(t)
                && !mesh.triangles()[t as usize]
                    .iter()
                    .any(|&v| outside.contains(welded[v as usize]))
        })
        .collect()
}

/// What the inspector shows for a triangle selection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelectionMeasures {
    /// Selected triangles.
    pub triangles: usize,
    /// Their total area in the node's local units.
    pub local_area: f64,
    /// Their total area in world units (after the node's whole transform).
    pub world_area: f64,
    /// The box of their corners in local coordinates.
    pub local_box: DAabb,
    /// The box of their corners in world coordinates (of the transformed corners, so as
    /// tight as the triangles allow).
    pub world_box: DAabb,
}

/// Count, areas and boxes of `selected` triangles of `mesh` drawn with `world_from_local`
/// (indices out of range are left out).
pub fn selection_measures(
    mesh: &Mesh,
    world_from_local: &glam::DAffine3,
    selected: &[u32],
) -> SelectionMeasures {
    let mut out = SelectionMeasures {
        triangles: 0,
        local_area: 0.0,
        world_area: 0.0,
        local_box: DAabb::EMPTY,
        world_box: DAabb::EMPTY,
    };
    for &t in selected {
        if t as usize >= mesh.triangles().len() {
            continue;
        }
        let local = mesh.triangle_vertices(t as usize);
        let world = local.map(|p| world_from_local.transform_point3(p));
        out.triangles += 1;
        out.local_area += 0.5 * (local[1] - local[0]).cross(local[2] - local[0]).length();
        out.world_area += 0.5 * (world[1] - world[0]).cross(world[2] - world[0]).length();
        for k in 0..3 {
            out.local_box = out.local_box.including(local[k]);
            out.world_box = out.world_box.including(world[k]);
        }
    }
    out
}

/// The vertices that move with `triangles`: every vertex index whose position equals
/// (exactly) a corner of one of them, so that triangles attached by a repeated vertex
/// (OBJ, STL) stretch along; increasing order.
pub fn welded_vertices_of(mesh: &Mesh, triangles: &[u32]) -> Vec<u32> {
    let (welded, count) = welded_vertex_ids(mesh.positions());
    let mut wanted = BitSet::new(count);
    for &t in triangles {
        if let Some(tri) = mesh.triangles().get(t as usize) {
            tri.iter().for_each(|&v| wanted.insert(welded[v as usize]));
        }
    }
    (0..mesh.positions().len() as u32)
        .filter(|&v| wanted.contains(welded[v as usize]))
        .collect()
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::{PARALLEL_WELD_VERTICES, welded_vertex_ids};

    /// Welding by hashing, numbered in order of first appearance: the reference.
    fn hashed(positions: &[Vec3]) -> (Vec<u32>, usize) {
        let mut seen = std::collections::HashMap::new();
        let ids = positions
            .iter()
            .map(|p| {
                let next = seen.len() as u32;
                *seen
                    .entry([p.x + 0.0, p.y + 0.0, p.z + 0.0].map(f32::to_bits))
                    .or_insert(next)
            })
            .collect();
        (ids, seen.len())
    }

    #[test]
    fn big_meshes_weld_in_parallel_to_the_same_ids() {
        // Many repeats of a few thousand positions, signed zeros among them.
        let mut random = crate::test_random::TestRandom::new(12345);
        let mut next = || random.next_u32();
        let values = [-0.0, 0.0, 1.0, -1.0, 0.5, 1e-30, 3.25, 7.0];
        let positions: Vec<Vec3> = (0..3 * PARALLEL_WELD_VERTICES)
            .map(|_| {
                let mut pick = || values[(next() % values.len() as u32) as usize];
                Vec3::new(pick(), pick(), pick())
            })
            .collect();
        let (ids, count) = welded_vertex_ids(&positions);
        // Seven values per coordinate once -0.0 welds with 0.0; every combination occurs.
        assert_eq!(count, 7 * 7 * 7);
        assert_eq!((ids, count), hashed(&positions));
    }
}
