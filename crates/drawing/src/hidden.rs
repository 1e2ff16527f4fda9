//! Exact hidden lines in view space (x, y on the sheet, z the depth away from the viewer):
//! every line is split where its visibility can change (where it crosses a projected
//! triangle edge of the occluders' outline, or passes behind a triangle's plane) and each
//! piece is counted the triangles in front of it, found through a BVH over the projected
//! triangles (of closed parts only those turned towards the viewer). An edge between two
//! occluders of one surface that lie on either side of it on the sheet is no outline: a
//! line passing behind it goes from behind one to behind the other at the same depth.

use glam::{DVec2, DVec3, Vec2, Vec3};
use rayon::prelude::*;
use riss_scene::{BoxTree, Mesh, MeshId, Node, Scene, boxes_overlap};

use crate::lines::{EdgeCache, KeepEdges, NO_NEIGHBOUR, SectionPlane, Viewer};

/// Meshes with fewer triangles than this are gathered in parallel with each other.
const SMALL_MESH: usize = 4096;

/// How many small meshes' occluders are gathered in parallel at a time.
const NODES_PER_BATCH: usize = 256;

/// The most chunks of lines that share one occluder query.
const RUN_LENGTH: usize = 32;

/// The largest sheet diagonal of a run's box, in chunk lengths: a run's finds are
/// filtered by each of its chunks, so its box must stay near each of theirs.
const RUN_EXTENT: f64 = 0.25;

/// The triangles that can hide lines, in view space, with a BVH over their boxes.
pub(crate) struct Occluders {
    triangles: Vec<[DVec3; 3]>,
    /// Per triangle, bit k set where its edge from corner k to corner k + 1 is part of
    /// the occluders' outline on the sheet: where a line crossing it may change its count.
    /// Clear where the edge joins two occluders of one surface lying on either side of it
    /// on the sheet: the line passes from behind one to behind the other at the same depth,
    /// and its count stays (where it passes in front of either, that face's plane cuts it).
    outline: Vec<u8>,
    /// The BVH's items: boxes of triangles or of their parts; `owner` names the triangle.
    tree: BoxTree,
    owner: Vec<u32>,
    /// Per triangle, the strip on the sheet that holds it (widened for the tolerance and
    /// f32 rounding), across its longest edge: a cheap first test of the BVH's finds (a
    /// sliver's box, or the box of its part, holds far more than its shape).
    strips: Vec<Strip>,
    /// The longest stretch of a line one occluder query covers: four typical occluder
    /// boxes, at least 1/256 of the content's size on the sheet.
    chunk_length: f64,
    /// Depth and distance tolerance: 1e-7 of the view's extent. Model positions are f32
    /// (about 6e-8 relative): parts designed to touch meet only to that precision, and
    /// must not hide each other's edges.
    pub(crate) epsilon: f64,
    /// The rounding of view-space arithmetic on coordinates as large as the content's.
    rounding: f64,
}

impl Occluders {
    /// Every shown triangle of `scene` mapped to view space by `to_view` (and cut by the
    /// `clips` planes, world space: a section, a perspective view's near plane). Triangles
    /// that project to no area are left out: seen edge-on they hide nothing. So are the
    /// faces of closed parts (`parts`: the meshes' edges) turned away from `viewer`, where
    /// no clip cuts the mesh: whatever such a face hides, a nearer face of the same part
    /// turned towards the viewer hides too (a ray into a closed part leaves it again).
    pub(crate) fn new(
        scene: &Scene,
        to_view: &(dyn Fn(DVec3) -> DVec3 + Sync),
        clips: &[SectionPlane],
        viewer: Viewer,
        parts: &mut EdgeCache,
        keep: KeepEdges,
    ) -> Self {
        let cache = &*parts;
        // The shown nodes with a mesh, in id order.
        let shown: Vec<(&Node, MeshId, &Mesh)> = scene
            .nodes()
            .filter(|(_, node)| node.effectively_visible() && node.local_from_world().is_some())
            .filter_map(|(_, node)| {
                let mesh_id = node.mesh()?;
                Some((node, mesh_id, scene.mesh(mesh_id)?))
            })
            .collect();
        // Each node whose mesh's neighbours are known has a block (used where it is uncut).
        let mut blocks: Vec<(&[[u32; 3]], usize)> = Vec::new();
        let block_of: Vec<u64> = shown
            .iter()
            .map(|&(_, mesh_id, mesh)| match cache.get(mesh_id) {
                Some(edges) => {
                    blocks.push((edges.neighbours(), mesh.triangle_count()));
                    (blocks.len() as u64 - 1) << 32
                }
                None => NO_SOURCE,
            })
            .collect();
        // The faces of node `k` into `out`.
        let gather = |k: usize, out: &mut (Vec<[DVec3; 3]>, Vec<u64>)| {
            let (node, mesh_id, mesh) = shown[k];
            let world = node.world_from_local();
            // Each vertex moved to world (and view) space once, not once per triangle.
            let world_positions: Vec<DVec3> = mesh
                .positions()
                .par_iter()
                .with_min_len(4096)
                .map(|p| world.transform_point3(p.as_dvec3()))
                .collect();
            let view_positions: Vec<DVec3> = world_positions
                .par_iter()
                .with_min_len(4096)
                .map(|&p| to_view(p))
                .collect();
            let corners = |tri: &[u32; 3], of: &[DVec3]| tri.map(|v| of[v as usize]);
            // Only a whole part is closed. A perspective eye inside a closed part (where a
            // ray from a line would not leave it again) never sees it whole: the part's
            // vertices surround the eye, so some lie behind its near plane.
            let uncut = clips
                .iter()
                .all(|plane| world_positions.iter().all(|&p| plane.distance(p) >= 0.0));
            // A mirroring transform turns the corners' order around.
            let handedness = world.matrix3.determinant().signum();
            let edges = cache.get(mesh_id);
            let outward = edges.map(|e| e.outward());
            let turned_away = |t: usize, tri: &[u32; 3]| {
                let Some(side) = outward.map(|o| o[t]).filter(|&side| side != 0) else {
                    return false;
                };
                let [a, b, c] = corners(tri, &world_positions);
                let normal = (b - a).cross(c - a) * (f64::from(side) * handedness);
                let reach = match viewer {
                    Viewer::Direction(_) => 1.0,
                    Viewer::Eye(eye) => (a - eye).length(),
                };
                // Clearly turned away only: a face nearly edge-on stays (its facing is
                // the least certain, and it costs little).
                viewer.facing(normal, a) > 1e-9 * normal.length() * reach
            };
            if uncut {
                let block = block_of[k];
                out.par_extend(
                    mesh.triangles()
                        .par_iter()
                        .enumerate()
                        .with_min_len(4096)
                        .filter(|&(t, tri)| !turned_away(t, tri))
                        .map(|(t, tri)| {
                            let source = if block == NO_SOURCE {
                                NO_SOURCE
                            } else {
                                block | t as u64
                            };
                            (corners(tri, &view_positions), source)
                        }),
                );
            } else {
                out.par_extend(
                    mesh.triangles()
                        .par_iter()
                        .with_min_len(4096)
                        .flat_map_iter(|tri| {
                            let mut kept = vec![corners(tri, &world_positions)];
                            for plane in clips {
                                kept = kept
                                    .into_iter()
                                    .flat_map(|t| plane.clip_triangle(t))
                                    .collect();
                            }
                            kept.into_iter().map(|t| (t.map(to_view), NO_SOURCE))
                        }),
                );
            }
        };
        // The triangles, and per triangle where it comes from: (block << 32 | mesh
        // triangle) for the whole faces of an uncut mesh (`blocks`: the neighbours and
        // triangle count of each such node's mesh), else `NO_SOURCE`: only whole faces
        // have neighbours to join.
        // A big mesh is gathered in parallel; small ones (a hierarchy's thousands) in
        // parallel with each other, a batch of neighbours at a time, in node order.
        let mut gathered: (Vec<[DVec3; 3]>, Vec<u64>) = Default::default();
        let mut k = 0;
        while k < shown.len() {
            if shown[k].2.triangle_count() >= SMALL_MESH {
                gather(k, &mut gathered);
                k += 1;
                continue;
            }
            let mut end = k;
            while end < shown.len()
                && end - k < NODES_PER_BATCH
                && shown[end].2.triangle_count() < SMALL_MESH
            {
                end += 1;
            }
            let batch: Vec<(Vec<[DVec3; 3]>, Vec<u64>)> = (k..end)
                .into_par_iter()
                .map(|k| {
                    let mut out = Default::default();
                    gather(k, &mut out);
                    out
                })
                .collect();
            for (triangles, sources) in batch {
                gathered.0.extend(triangles);
                gathered.1.extend(sources);
            }
            k = end;
        }
        let (mut triangles, mut sources) = gathered;
        let extent = view_extent(&triangles);
        let epsilon = 1e-7 * extent;
        // Faces seen edge-on (their projection thinner than the tolerance) hide nothing
        // and, on the sheet, have no inside to test against.
        let thick: Vec<bool> = triangles
            .par_iter()
            .with_min_len(4096)
            .map(|v| {
                let (a, b, c) = (v[0].truncate(), v[1].truncate(), v[2].truncate());
                let twice_area = (b - a).perp_dot(c - a).abs();
                let longest = (b - a).length().max((c - b).length()).max((a - c).length());
                twice_area.is_finite() && twice_area > epsilon * longest
            })
            .collect();
        let mut next = thick.iter();
        triangles.retain(|_| next.next() == Some(&true));
        let mut next = thick.iter();
        sources.retain(|_| next.next() == Some(&true));
        let outline = outline_edges(&triangles, &sources, &blocks);
        // What the outline was found with (memory at the tree's build, the peak).
        drop(sources);
        drop(blocks);
        if keep == KeepEdges::No {
            *parts = EdgeCache::new();
        }
        let whole = |t: &[DVec3; 3]| [t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2])];
        let mut lo = DVec2::INFINITY;
        let mut hi = DVec2::NEG_INFINITY;
        for t in &triangles {
            let [a, b] = whole(t);
            lo = lo.min(a.truncate());
            hi = hi.max(b.truncate());
        }
        let size = if triangles.is_empty() {
            1.0
        } else {
            (hi - lo).max_element()
        };
        // Long triangles (slivers) get several boxes, each of the part of the triangle in
        // one slab across its longer side, so that a query near a sliver does not find it
        // everywhere along its whole box (spatial splits of the references).
        let split = (size / 32.0).max(epsilon * 1e3);
        let references: Vec<([DVec3; 2], u32)> = triangles
            .par_iter()
            .enumerate()
            .with_min_len(4096)
            .flat_map_iter(|(i, t)| split_boxes(t, whole(t), split).map(move |b| (b, i as u32)))
            .collect();
        // A query covers a stretch of a line a few typical boxes long: far shorter and its
        // box holds many chunks' worth of queries, far longer and it holds too much.
        let typical = median_diagonal(&references).unwrap_or(size);
        // The tolerance the span test widens by, and f32 rounding of coordinates as large
        // as the content's (a few units in the last place, generously).
        let margin = 2.0 * epsilon + 64.0 * f64::from(f32::EPSILON) * extent;
        let owner = references.iter().map(|&(_, i)| i).collect();
        // The boxes go straight into the tree, and their f64 list is gone before the
        // tree is built (memory at the peak).
        let tree = BoxTree::new(references.into_par_iter().map(|(b, _)| b));
        let strips = triangles
            .par_iter()
            .with_min_len(4096)
            .map(|t| Strip::around(t, margin))
            .collect();
        Self {
            tree,
            owner,
            triangles,
            outline,
            strips,
            epsilon,
            rounding: 64.0 * f64::EPSILON * extent,
            chunk_length: (4.0 * typical).max(size / 256.0).max(epsilon * 1e3),
        }
    }

    /// Whether occluder `i` lies in front of view-space point `p`: covers it on the sheet
    /// (its outline to within rounding) and is nearer there, in its plane, by more than
    /// the tolerance.
    fn hides(&self, i: usize, p: DVec3) -> bool {
        let t = &self.triangles[i];
        let q = p.truncate();
        let [a, b, c] = t.map(|v| v.truncate());
        let area = (b - a).perp_dot(c - a);
        let sign = area.signum();
        // Covered: inside, or outside by no more than rounding (two faces test the edge
        // they share in their own arithmetic, and a point exactly on it must not slip
        // between them). Not by the tolerance: an edge-on face as thin as the tolerance
        // lies between a part's silhouette and the face beyond it, which would hide the
        // silhouette all along a sliver. The depth test keeps a face's own edges and
        // coplanar neighbours visible. Compared as squares: the inward distance is
        // `inward / |edge|`, and no root is needed to tell whether it is below -rounding.
        let rounding_squared = self.rounding * self.rounding;
        for (u, v) in [(a, b), (b, c), (c, a)] {
            let d = v - u;
            let inward = sign * d.perp_dot(q - u);
            if inward < 0.0 && inward * inward > rounding_squared * d.length_squared() {
                return false;
            }
        }
        // The face's depth at q, from its barycentric weights (times the area).
        let weight_a = (b - q).perp_dot(c - q);
        let weight_b = (c - q).perp_dot(a - q);
        let depth = t[2].z + (weight_a * (t[0].z - t[2].z) + weight_b * (t[1].z - t[2].z)) / area;
        depth < p.z - self.epsilon
    }

    /// The pieces of each view-space segment `(a, b)`: (t0, t1, triangles in front),
    /// covering [0, 1] in order, neighbours with the same count merged; the same as
    /// classifying each on its own. Into `into` (its buffers reused from call to call: a
    /// sheet classifies its lines in thousands of calls).
    pub(crate) fn classify_all(&self, segments: &[(DVec3, DVec3)], into: &mut Classified) {
        // A long line is classified in chunks, so that each occluder query's box stays
        // near the line (a long diagonal line's own box holds far more than it).
        let Classified {
            pieces,
            ends,
            chunks,
            shared,
            scratch,
        } = into;
        pieces.clear();
        ends.clear();
        chunks.clear();
        for (segment, &(a, b)) in segments.iter().enumerate() {
            let count = ((b - a).truncate().length() / self.chunk_length)
                .ceil()
                .clamp(1.0, 4096.0) as usize;
            chunks.extend((0..count).map(|k| {
                let (s0, s1) = (k as f64 / count as f64, (k + 1) as f64 / count as f64);
                Chunk {
                    segment,
                    s0,
                    s1,
                    a: a + (b - a) * s0,
                    b: if k + 1 == count { b } else { a + (b - a) * s1 },
                }
            }));
        }
        // Where the current segment's pieces start in `pieces`.
        let mut segment_start = 0;
        let mut first = 0;
        while first < chunks.len() {
            // A run of short chunks close together (the edges around a small part, the
            // segments of a circle) shares one query: each then filters its finds from
            // the run's, the same as its own query would give.
            let (mut lo, mut hi) = (
                chunks[first].a.min(chunks[first].b),
                chunks[first].a.max(chunks[first].b),
            );
            let mut end = first + 1;
            while end < chunks.len() && end - first < RUN_LENGTH {
                let c = &chunks[end];
                let (l, h) = (lo.min(c.a.min(c.b)), hi.max(c.a.max(c.b)));
                if (h - l).truncate().length() > RUN_EXTENT * self.chunk_length {
                    break;
                }
                (lo, hi) = (l, h);
                end += 1;
            }
            let run = if end - first > 1 {
                shared.clear();
                self.tree.query(
                    DVec3::new(lo.x, lo.y, f64::NEG_INFINITY),
                    DVec3::new(hi.x, hi.y, hi.z - self.epsilon),
                    |i| shared.push((self.tree.item_box(i), self.owner[i])),
                );
                Some(shared.as_slice())
            } else {
                None
            };
            for c in &chunks[first..end] {
                if c.s0 == 0.0 {
                    // The segment's first chunk: the one before ends here.
                    if let Some(last) = pieces.last_mut() {
                        last.1 = 1.0;
                    }
                    if c.segment > 0 {
                        ends.push(pieces.len());
                    }
                    segment_start = pieces.len();
                }
                self.classify_chunk(c.a, c.b, run, scratch);
                for &(t0, t1, count) in &scratch.pieces {
                    let (u0, u1) = (c.s0 + (c.s1 - c.s0) * t0, c.s0 + (c.s1 - c.s0) * t1);
                    let mine = pieces.len() > segment_start;
                    match pieces.last_mut() {
                        Some(last) if mine && last.2 == count => last.1 = u1,
                        _ => pieces.push((u0, u1, count)),
                    }
                }
            }
            first = end;
        }
        if let Some(last) = pieces.last_mut() {
            last.1 = 1.0;
        }
        if !segments.is_empty() {
            ends.push(pieces.len());
        }
    }

    /// The pieces of one chunk, into `scratch.pieces`; `run`: the finds of a query whose
    /// box holds the chunk's (item box, triangle), to filter instead of querying the tree.
    fn classify_chunk(
        &self,
        a: DVec3,
        b: DVec3,
        run: Option<&[([Vec3; 2], u32)]>,
        scratch: &mut Scratch,
    ) {
        let min = a.min(b);
        let max = a.max(b);
        let Scratch {
            candidates,
            spans,
            cuts,
            windows,
            covering,
            active,
            pieces,
        } = scratch;
        candidates.clear();
        spans.clear();
        cuts.clear();
        windows.clear();
        covering.clear();
        active.clear();
        pieces.clear();
        // Only triangles reaching nearer than the segment's far end by more than the
        // tolerance can hide any of it (a face never hides its own edges).
        let (a32, b32) = (a.truncate().as_vec2(), b.truncate().as_vec2());
        let (query_min, query_max) = (
            DVec3::new(min.x, min.y, f64::NEG_INFINITY),
            DVec3::new(max.x, max.y, max.z - self.epsilon),
        );
        match run {
            None => self.tree.query(query_min, query_max, |i| {
                let owner = self.owner[i] as usize;
                if self.strips[owner].meets(a32, b32) {
                    candidates.push(owner);
                }
            }),
            Some(found) => {
                let query = BoxTree::query_box(query_min, query_max);
                candidates.extend(
                    found
                        .iter()
                        .filter(|(item, owner)| {
                            boxes_overlap(item, &query)
                                && self.strips[*owner as usize].meets(a32, b32)
                        })
                        .map(|&(_, owner)| owner as usize),
                );
            }
        }
        // A split triangle is found once per part it has there.
        candidates.sort_unstable();
        candidates.dedup();
        // Where along the segment each candidate's shape (widened by twice the
        // tolerance) lies: `hides` is false outside it, so each piece is tested only
        // against the triangles over it, which a sweep keeps. Boxes overlap loosely
        // (a fan of slivers all share one box's worth of space), shapes do not; a
        // triangle whose shape misses the segment is no candidate.
        let (a2, d2) = (a.truncate(), (b - a).truncate());
        cuts.extend([0.0, 1.0]);
        let inverse_length = d2.length().recip();
        let nearer = DVec3::new(0.0, 0.0, self.epsilon);
        for &i in candidates.iter() {
            let t = &self.triangles[i];
            // The span, and where the segment crosses the triangle's outline edges.
            let Some((s0, s1)) =
                span_in_triangle(t, a2, d2, 2.0 * self.epsilon, self.outline[i], cuts)
            else {
                continue;
            };
            spans.push((s0, s1, i));
            for corner in t {
                // A vertex on the line: where a collinear edge of the triangle ends.
                let u = corner.truncate() - a2;
                let along = u.dot(d2) * inverse_length * inverse_length;
                if along > 0.0
                    && along < 1.0
                    && d2.perp_dot(u).abs() * inverse_length <= self.epsilon
                {
                    cuts.push(along);
                }
            }
            // Where the face comes nearer than the segment by the tolerance, from which
            // on it hides it (not where the two pierce: nearly parallel, they part by the
            // tolerance only far from there).
            if let Some(s) = plane_crossing(t, a - nearer, b - nearer) {
                cuts.push(s);
            }
        }
        if spans.is_empty() {
            pieces.push((0.0, 1.0, 0));
            return;
        }
        cuts.sort_unstable_by(f64::total_cmp);
        cuts.dedup();
        // The pieces between the cuts, each tested at its middle.
        windows.extend(cuts.windows(2).filter_map(|pair| {
            let (t0, t1) = (pair[0], pair[1]);
            (t1 > t0).then_some((t0, t1, 0.5 * (t0 + t1)))
        }));
        // The pieces whose middle each span holds: lo..hi. Most spans of a long line
        // behind many faces hold none (a face crossing it narrowly between two cuts):
        // they are dropped here, instead of sorted and swept past.
        covering.extend(spans.iter().filter_map(|&(s0, s1, i)| {
            let lo = windows.partition_point(|w| w.2 < s0);
            if !windows.get(lo).is_some_and(|w| w.2 <= s1) {
                return None;
            }
            let hi = lo + 1 + windows[lo + 1..].partition_point(|w| w.2 <= s1);
            Some((lo as u32, hi as u32, i))
        }));
        covering.sort_unstable_by_key(|c| c.0);
        let mut next = 0;
        for (k, &(t0, t1, m)) in windows.iter().enumerate() {
            let k = k as u32;
            while next < covering.len() && covering[next].0 <= k {
                active.push((covering[next].1, covering[next].2));
                next += 1;
            }
            active.retain(|&(end, _)| end > k);
            let mid = a + (b - a) * m;
            let count = active.iter().filter(|&&(_, i)| self.hides(i, mid)).count() as u32;
            match pieces.last_mut() {
                Some(last) if last.2 == count => last.1 = t1,
                _ => pieces.push((t0, t1, count)),
            }
        }
    }
}

/// No source: a triangle of a cut mesh (see [`Occluders::new`]).
const NO_SOURCE: u64 = u64::MAX;

/// Per occluder, the edges of the occluders' outline (see [`Occluders::outline`]): every
/// edge, but those shared with a neighbouring occluder of the same mesh (`sources`: (block
/// << 32 | mesh triangle); `blocks`: each block's neighbours and triangle count) that
/// lies on the other side of the edge on the sheet (the same turn, the surface being
/// consistently turned across the edge).
fn outline_edges(
    triangles: &[[DVec3; 3]],
    sources: &[u64],
    blocks: &[(&[[u32; 3]], usize)],
) -> Vec<u8> {
    // Where each block's mesh triangles went among the occluders.
    let mut slots: Vec<Vec<u32>> = blocks.iter().map(|&(_, n)| vec![u32::MAX; n]).collect();
    for (i, &source) in sources.iter().enumerate() {
        if source != NO_SOURCE {
            slots[(source >> 32) as usize][(source & 0xffff_ffff) as usize] = i as u32;
        }
    }
    let turn = |t: &[DVec3; 3]| {
        let [a, b, c] = t.map(|v| v.truncate());
        (b - a).perp_dot(c - a) > 0.0
    };
    triangles
        .par_iter()
        .zip(sources)
        .with_min_len(4096)
        .map(|(t, &source)| {
            if source == NO_SOURCE {
                return 0b111;
            }
            let (block, own) = ((source >> 32) as usize, (source & 0xffff_ffff) as usize);
            let (neighbours, slot) = (blocks[block].0, &slots[block]);
            let mut edges = 0b111;
            for (k, &across) in neighbours[own].iter().enumerate() {
                if across == NO_NEIGHBOUR {
                    continue;
                }
                let j = slot[across as usize];
                if j != u32::MAX && turn(&triangles[j as usize]) == turn(t) {
                    edges &= !(1 << k);
                }
            }
            edges
        })
        .collect()
}

/// The pieces of a run of segments (see [`Occluders::classify_all`]), all in one list:
/// segment k's are `pieces[ends[k - 1]..ends[k]]`; and the buffers that made them.
#[derive(Default)]
pub(crate) struct Classified {
    pieces: Vec<(f64, f64, u32)>,
    ends: Vec<usize>,
    chunks: Vec<Chunk>,
    shared: Vec<([Vec3; 2], u32)>,
    scratch: Scratch,
}

impl Classified {
    /// The pieces of segment `k`.
    pub(crate) fn of(&self, k: usize) -> &[(f64, f64, u32)] {
        let start = if k == 0 { 0 } else { self.ends[k - 1] };
        &self.pieces[start..self.ends[k]]
    }
}

/// A stretch of a segment that one occluder query covers: from `s0` to `s1` along
/// segment `segment`, which puts it from `a` to `b`.
struct Chunk {
    segment: usize,
    s0: f64,
    s1: f64,
    a: DVec3,
    b: DVec3,
}

/// The buffers one chunk's classification works in, kept from chunk to chunk (a
/// sheet classifies millions).
#[derive(Default)]
struct Scratch {
    /// The triangles found near the chunk.
    candidates: Vec<usize>,
    /// (where it starts, where it ends, triangle) of each candidate over the chunk.
    spans: Vec<(f64, f64, usize)>,
    /// Where visibility may change along the chunk.
    cuts: Vec<f64>,
    /// The pieces between the cuts: (t0, t1, middle).
    windows: Vec<(f64, f64, f64)>,
    /// Per span that holds the middle of some of them, those pieces: (first, past the
    /// last, triangle).
    covering: Vec<(u32, u32, usize)>,
    /// The spans over the piece the sweep is at: (past its last piece, triangle).
    active: Vec<(u32, usize)>,
    /// The chunk's pieces: (t0, t1, triangles in front).
    pieces: Vec<(f64, f64, u32)>,
}

/// A strip of the sheet, `low <= normal . p <= high`, in f32: 16 bytes per triangle.
#[derive(Debug, Clone, Copy)]
struct Strip {
    normal: Vec2,
    low: f32,
    high: f32,
}

impl Strip {
    /// The strip across triangle `t`'s longest edge (on the sheet) that holds it, widened
    /// by `margin` on both sides and rounded outwards.
    fn around(t: &[DVec3; 3], margin: f64) -> Self {
        let v = t.map(|p| p.truncate());
        let longest = (0..3)
            .max_by(|&i, &j| {
                let length = |k: usize| (v[(k + 1) % 3] - v[k]).length_squared();
                length(i).total_cmp(&length(j))
            })
            .unwrap_or(0);
        let normal = (v[(longest + 1) % 3] - v[longest])
            .perp()
            .normalize_or_zero();
        let along: [f64; 3] = v.map(|p| normal.dot(p));
        let low = along[0].min(along[1]).min(along[2]) - margin;
        let high = along[0].max(along[1]).max(along[2]) + margin;
        if !(normal.is_finite() && normal != DVec2::ZERO && low.is_finite() && high.is_finite()) {
            // Nothing to narrow by: every segment meets it.
            return Self {
                normal: Vec2::ZERO,
                low: -1.0,
                high: 1.0,
            };
        }
        Self {
            normal: normal.as_vec2(),
            low: (low as f32).next_down(),
            high: (high as f32).next_up(),
        }
    }

    /// Whether the segment from `a` to `b` may meet the strip (never false where it does).
    fn meets(&self, a: Vec2, b: Vec2) -> bool {
        let (da, db) = (self.normal.dot(a), self.normal.dot(b));
        da.max(db) >= self.low && da.min(db) <= self.high
    }
}

/// The size of the view-space content: its box's largest extent or distance from the
/// origin (what coordinates' rounding is relative to); 1 when empty.
fn view_extent(triangles: &[[DVec3; 3]]) -> f64 {
    let mut lo = DVec3::INFINITY;
    let mut hi = DVec3::NEG_INFINITY;
    for t in triangles {
        for v in t {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
    }
    if triangles.is_empty() || !lo.is_finite() || !hi.is_finite() {
        return 1.0;
    }
    (hi - lo)
        .max_element()
        .max(lo.abs().max_element())
        .max(hi.abs().max_element())
        .max(f64::MIN_POSITIVE)
}

/// The median sheet diagonal of (up to 4096 evenly spaced of) the references' boxes.
fn median_diagonal(references: &[([DVec3; 2], u32)]) -> Option<f64> {
    if references.is_empty() {
        return None;
    }
    let step = references.len().div_ceil(4096);
    let mut diagonals: Vec<f64> = references
        .iter()
        .step_by(step)
        .map(|(b, _)| (b[1] - b[0]).truncate().length())
        .collect();
    let middle = diagonals.len() / 2;
    let (_, median, _) = diagonals.select_nth_unstable_by(middle, f64::total_cmp);
    Some(*median)
}

/// A triangle is cut into slabs only when its box on the sheet is more than this many
/// times its area: a long triangle along a sheet axis fills its box, and its slabs would
/// be found by the same queries as the whole (a bigger tree for nothing).
const SPLIT_EMPTINESS: f64 = 4.0;

/// The boxes of a triangle for the occluder BVH: its own box, or, when it is longer than
/// `split` on the sheet and fills little of its box, the boxes of its parts in slabs
/// `split` wide across its longer side (at most 16), each with the depth range of that
/// part.
fn split_boxes(t: &[DVec3; 3], whole: [DVec3; 2], split: f64) -> impl Iterator<Item = [DVec3; 2]> {
    let extent = (whole[1] - whole[0]).truncate();
    let axis = if extent.x >= extent.y { 0 } else { 1 };
    let length = extent[axis];
    let v = t.map(|p| p.truncate());
    let area = 0.5 * (v[1] - v[0]).perp_dot(v[2] - v[0]).abs();
    let parts = if length > 2.0 * split && extent.x * extent.y > SPLIT_EMPTINESS * area {
        ((length / split).ceil() as usize).min(16)
    } else {
        1
    };
    let t = *t;
    (0..parts).filter_map(move |k| {
        if parts == 1 {
            return Some(whole);
        }
        let s0 = whole[0][axis] + length * k as f64 / parts as f64;
        let s1 = if k + 1 == parts {
            whole[1][axis]
        } else {
            whole[0][axis] + length * (k + 1) as f64 / parts as f64
        };
        slab_box(&t, axis, s0, s1)
    })
}

/// The box of the part of triangle `t` with coordinate `axis` (0: x, 1: y) in [s0, s1].
fn slab_box(t: &[DVec3; 3], axis: usize, s0: f64, s1: f64) -> Option<[DVec3; 2]> {
    let mut lo = DVec3::INFINITY;
    let mut hi = DVec3::NEG_INFINITY;
    let mut add = |p: DVec3| {
        lo = lo.min(p);
        hi = hi.max(p);
    };
    for k in 0..3 {
        let (u, v) = (t[k], t[(k + 1) % 3]);
        if (s0..=s1).contains(&u[axis]) {
            add(u);
        }
        // Where the edge crosses the slab's two sides.
        for s in [s0, s1] {
            let (a, b) = (u[axis], v[axis]);
            if (a - s) * (b - s) < 0.0 {
                add(u + (v - u) * ((s - a) / (b - a)));
            }
        }
    }
    (lo.x <= hi.x).then_some([lo, hi])
}

/// The parameters s in [0, 1] where a + s d lies in triangle `t`'s projection widened by
/// `eps` (every inward edge distance at least -eps): one interval, as the widened
/// triangle is convex, or `None`. Where it is some, also pushes to `crossings` the s in
/// (0, 1) where the segment crosses an edge k of the triangle itself with bit k of
/// `outline` set: where it enters or leaves the unwidened triangle through that edge.
fn span_in_triangle(
    t: &[DVec3; 3],
    a: DVec2,
    d: DVec2,
    eps: f64,
    outline: u8,
    crossings: &mut Vec<f64>,
) -> Option<(f64, f64)> {
    let v = t.map(|p| p.truncate());
    let sign = (v[1] - v[0]).perp_dot(v[2] - v[0]).signum();
    let (mut s0, mut s1) = (0.0f64, 1.0f64);
    // Where the segment's line enters and leaves the unwidened triangle, and through
    // which edges.
    let (mut enter, mut enter_edge) = (f64::NEG_INFINITY, 3);
    let (mut leave, mut leave_edge) = (f64::INFINITY, 3);
    for k in 0..3 {
        let (u, w) = (v[k], v[(k + 1) % 3]);
        let e = w - u;
        // Inward distance times the edge's length at s: inside + slope * s; kept
        // where it is at least -eps times the length.
        let inside = sign * e.perp_dot(a - u);
        let slope = sign * e.perp_dot(d);
        let widened = inside + eps * e.length();
        if slope == 0.0 {
            if !(widened >= 0.0) {
                return None;
            }
        } else if slope > 0.0 {
            s0 = s0.max(-widened / slope);
            let s = -inside / slope;
            if s > enter {
                (enter, enter_edge) = (s, k);
            }
        } else {
            s1 = s1.min(-widened / slope);
            let s = -inside / slope;
            if s < leave {
                (leave, leave_edge) = (s, k);
            }
        }
    }
    if !(s0 <= s1) {
        return None;
    }
    if enter <= leave {
        for (s, k) in [(enter, enter_edge), (leave, leave_edge)] {
            if k < 3 && outline & (1 << k) != 0 && s > 0.0 && s < 1.0 {
                crossings.push(s);
            }
        }
    }
    Some((s0, s1))
}

/// Where segment a-b passes through the plane of triangle `t` (depth equal), as its
/// parameter in (0, 1).
fn plane_crossing(t: &[DVec3; 3], a: DVec3, b: DVec3) -> Option<f64> {
    let n = (t[1] - t[0]).cross(t[2] - t[0]);
    let (da, db) = (n.dot(a - t[0]), n.dot(b - t[0]));
    if (da > 0.0) == (db > 0.0) || da == db {
        return None;
    }
    let s = da / (da - db);
    (s > 0.0 && s < 1.0).then_some(s)
}

#[cfg(test)]
mod tests {
    use glam::{DQuat, Vec3};
    use riss_scene::{Mesh, Transform};

    use super::*;
    use crate::lines::{LineOptions, extract_lines};
    use crate::view::DrawingView;

    /// Open thin tubes (16 long sliver sides each, their rims boundary edges) in a few
    /// directions.
    fn tubes() -> Scene {
        let (n, radius, length) = (16u32, 0.05f32, 3.0f32);
        let positions: Vec<Vec3> = (0..2 * n)
            .map(|i| {
                let a = (i % n) as f32 / n as f32 * std::f32::consts::TAU;
                Vec3::new(radius * a.cos(), radius * a.sin(), length * (i / n) as f32)
            })
            .collect();
        let indices: Vec<u32> = (0..n)
            .flat_map(|k| {
                let next = (k + 1) % n;
                [k, next, n + next, k, n + next, n + k]
            })
            .collect();
        let mut scene = Scene::new();
        let tube = scene.add_mesh(Mesh::new("tube", positions, &indices, None, [1.0; 4]).unwrap());
        for (k, axis) in [
            DVec3::new(1.0, 0.4, 0.2),
            DVec3::new(-0.3, 1.0, 0.5),
            DVec3::new(0.2, -0.6, 1.0),
            DVec3::new(0.7, 0.7, -0.1),
        ]
        .into_iter()
        .enumerate()
        {
            let t = Transform {
                translation: DVec3::new(k as f64 * 0.3 - 0.5, 0.2 * k as f64, -0.1 * k as f64),
                rotation: DQuat::from_rotation_arc(DVec3::Z, axis.normalize()),
                scale: DVec3::ONE,
            };
            scene
                .add_node(None, format!("tube{k}"), t, Some(tube))
                .unwrap();
        }
        scene
    }

    #[test]
    fn segments_sharing_queries_get_the_pieces_they_get_alone() {
        let scene = tubes();
        for view in [DrawingView::Front, DrawingView::Isometric] {
            let projection = view.projection(&scene);
            let to_view = |p: DVec3| projection.project(p);
            let occluders = Occluders::new(
                &scene,
                &to_view,
                &[],
                projection.viewer(),
                &mut EdgeCache::new(),
                KeepEdges::Yes,
            );
            let segments: Vec<(DVec3, DVec3)> =
                extract_lines(&scene, projection.viewer(), &LineOptions::default())
                    .iter()
                    .map(|l| (to_view(l.a), to_view(l.b)))
                    .collect();
            let classify = |segments: &[(DVec3, DVec3)]| {
                let mut classified = Classified::default();
                occluders.classify_all(segments, &mut classified);
                (0..segments.len())
                    .map(|k| classified.of(k).to_vec())
                    .collect::<Vec<_>>()
            };
            let together = classify(&segments);
            let alone: Vec<_> = segments.iter().map(|&s| classify(&[s]).remove(0)).collect();
            assert_eq!(together, alone, "{view}");
            // Something is hidden, and some segments are cut into several pieces.
            assert!(together.iter().any(|p| p.iter().any(|&(_, _, c)| c > 0)));
            assert!(together.iter().any(|p| p.len() > 1));
        }
    }

    #[test]
    fn strips_never_reject_a_segment_that_meets_the_triangle() {
        // Slivers and ordinary triangles far from the origin and near it, segments short
        // and long: wherever the exact span test finds the segment in the (widened)
        // triangle, the f32 strip must let it through.
        let mut state = 0x51A1_2026_u64;
        let mut unit = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut met, mut narrowed) = (0, 0);
        for round in 0..20_000 {
            let offset = if round % 2 == 0 { 0.0 } else { 1e4 };
            let base = DVec3::new(unit() + offset, unit() - offset, unit());
            let along = DVec3::new(unit() - 0.5, unit() - 0.5, 0.0) * 10.0;
            let across = DVec3::new(-along.y, along.x, 0.0) * (unit() * unit() * 0.01);
            let t = [base, base + along, base + along * unit() + across];
            let extent = 1e4 + 10.0;
            let epsilon = 1e-7 * extent;
            let margin = 2.0 * epsilon + 64.0 * f64::from(f32::EPSILON) * extent;
            let strip = Strip::around(&t, margin);
            let a = (base + along * unit() + across * (unit() * 40.0 - 20.0)).truncate();
            let d =
                DVec2::new(unit() - 0.5, unit() - 0.5) * if round % 3 == 0 { 5.0 } else { 0.01 };
            let meets = strip.meets(a.as_vec2(), (a + d).as_vec2());
            if span_in_triangle(&t, a, d, 2.0 * epsilon, 0, &mut Vec::new()).is_some() {
                met += 1;
                assert!(meets, "{t:?}: segment {a} + {d} meets it but not its strip");
            } else if !meets {
                narrowed += 1;
            }
        }
        assert!(
            met > 1000 && narrowed > 1000,
            "{met} met, {narrowed} narrowed"
        );
    }

    /// A unit cube (counter-clockwise seen from outside), or the cube without its last
    /// triangle (open).
    fn cube(open: bool) -> Mesh {
        let positions: Vec<Vec3> = (0..8)
            .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
            .collect();
        let mut indices = vec![
            0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4,
            6, 1, 3, 5, 3, 7, 5,
        ];
        if open {
            indices.truncate(33);
        }
        Mesh::new("cube", positions, &indices, None, [1.0; 4]).unwrap()
    }

    /// How many triangles of `mesh`, shown by one node with `scale`, occlude in the
    /// isometric view.
    fn occluder_count(mesh: Mesh, scale: DVec3) -> usize {
        let mut scene = Scene::new();
        let id = scene.add_mesh(mesh);
        let t = Transform {
            scale,
            ..Transform::IDENTITY
        };
        scene.add_node(None, "part", t, Some(id)).unwrap();
        single_mesh_occluders(&scene, id, DrawingView::Isometric)
            .triangles
            .len()
    }

    /// The occluders of `scene` in `view`, with the edges of mesh `id` known.
    fn single_mesh_occluders(scene: &Scene, id: MeshId, view: DrawingView) -> Occluders {
        let projection = view.projection(scene);
        let to_view = |p: DVec3| projection.project(p);
        let mut parts = EdgeCache::new();
        parts.edges(id, scene.mesh(id).unwrap());
        Occluders::new(
            scene,
            &to_view,
            &[],
            projection.viewer(),
            &mut parts,
            KeepEdges::Yes,
        )
    }

    #[test]
    fn closed_parts_keep_only_the_faces_turned_towards_the_viewer() {
        // Three faces of a cube are seen from an isometric view, each of two triangles.
        assert_eq!(occluder_count(cube(false), DVec3::ONE), 6);
        // Mirrored, its corners run the other way round, and so does its volume.
        assert_eq!(occluder_count(cube(false), DVec3::new(-1.0, 1.0, 1.0)), 6);
        // An open part hides with every face.
        assert_eq!(occluder_count(cube(true), DVec3::ONE), 11);
    }

    /// The outline bits of the occluders of `mesh` (one node, no transform) in `view`.
    fn outline_of(mesh: Mesh, view: DrawingView) -> Vec<u8> {
        let mut scene = Scene::new();
        let id = scene.add_mesh(mesh);
        scene
            .add_node(None, "part", Transform::IDENTITY, Some(id))
            .unwrap();
        single_mesh_occluders(&scene, id, view).outline
    }

    #[test]
    fn only_edges_where_a_surface_ends_on_the_sheet_are_its_outline() {
        // Seen isometrically, a closed cube shows three faces, six triangles: its
        // outline is the hexagon around them, six edges; the face diagonals and the
        // edges between the faces are inside.
        let bits = |edges: &[u8]| edges.iter().map(|e| e.count_ones()).sum::<u32>();
        assert_eq!(bits(&outline_of(cube(false), DrawingView::Isometric)), 6);
        // Two triangles sharing the edge from (0, 0, 0) to (1, 0, 0), seen from the
        // front (along -z). Flat, they lie on either side of it: inside. Folded over
        // (the second rising towards the viewer, an open mesh keeps both faces), both
        // lie on one side of it on the sheet: a line crossing the edge there passes
        // from behind two faces to behind none, so the edge is outline for both.
        let sheet = |third: Vec3| {
            let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, third];
            Mesh::new("pair", positions, &[0, 1, 2, 1, 0, 3], None, [1.0; 4]).unwrap()
        };
        let flat = outline_of(sheet(Vec3::NEG_Y), DrawingView::Front);
        assert_eq!(flat, vec![0b110, 0b110]);
        let folded = outline_of(sheet(Vec3::new(0.0, 1.0, 1.0)), DrawingView::Front);
        assert_eq!(folded, vec![0b111, 0b111]);
    }

    #[test]
    fn an_eye_inside_a_closed_part_sees_nothing_beyond_its_walls() {
        // A closed room (a cube 10 wide around the eye) and a box outside it, behind the
        // wall the eye looks at: every face of the room is turned away from the eye, yet
        // the box stays hidden (the near plane cuts the room, which keeps its faces).
        let mut scene = Scene::new();
        let closed = scene.add_mesh(cube(false));
        let room = Transform {
            translation: DVec3::splat(-5.0),
            scale: DVec3::splat(10.0),
            ..Transform::IDENTITY
        };
        scene.add_node(None, "room", room, Some(closed)).unwrap();
        let outside = Transform::from_translation(DVec3::new(-0.5, -0.5, -8.0));
        let boxed = scene.add_node(None, "box", outside, Some(closed)).unwrap();
        let camera =
            riss_math::CentralProjection::new(DVec3::ZERO, DVec3::NEG_Z, DVec3::Y, 0.1).unwrap();
        let drawing = crate::draw::draw_view(
            &scene,
            DrawingView::Perspective(Some(camera)),
            &crate::draw::DrawingOptions::default(),
        );
        let of_box: Vec<_> = drawing.polylines().filter(|p| p.node == boxed).collect();
        assert!(!of_box.is_empty());
        assert!(of_box.iter().all(|p| !p.is_visible()));
        assert!(drawing.polylines().any(|p| p.is_visible()));
    }
}
