//! One view of a scene as polylines: lines extracted, split by visibility, coincident pieces
//! kept once, short ones taken into their neighbours, and chained.

use std::sync::Arc;

use glam::{DVec2, DVec3};
use rayon::prelude::*;
use riss_scene::{NodeId, Scene};

use crate::hidden::{Classified, Occluders};
use crate::lines::{EdgeCache, KeepEdges, LineOptions, SectionPlane, extract_lines_cached};
use crate::view::{DrawingView, ViewProjection};

/// Lines handed to a thread at a time: consecutive lines (one part's edges) share
/// occluder queries within one task.
const LINES_PER_TASK: usize = 128;

/// What a drawing shows and how.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrawingOptions {
    /// Edges whose triangles meet at more than this many degrees are drawn (creases).
    pub crease_degrees: f64,
    /// Whether hidden lines are drawn (dashed).
    pub hidden: bool,
    /// A section: the fraction (0 to 1) of the scene's depth along each view's projectors
    /// cut away from the viewer's side, as the editor's section slider.
    pub section: Option<f64>,
}

impl Default for DrawingOptions {
    fn default() -> Self {
        Self {
            crease_degrees: 30.0,
            hidden: true,
            section: None,
        }
    }
}

/// A chain of pieces of one node with one visibility, as its [`ViewLines`] keeps it.
#[derive(Debug, Clone, Copy)]
pub struct Polyline<'a> {
    /// The node the lines belong to.
    pub node: NodeId,
    /// Its path (`assembly/arm`).
    pub path: &'a str,
    /// 0 for visible lines; otherwise how many faces lie in front (hidden): of a closed
    /// part only those turned towards the viewer, one for each of its walls in front.
    pub hidden_by: u32,
    /// The points in view space: x and y on the sheet in view units (before the drawing's
    /// scale), z the depth away from the viewer.
    pub view_points: &'a [DVec3],
    projection: &'a ViewProjection,
}

impl<'a> Polyline<'a> {
    /// Whether the line is visible.
    pub fn is_visible(&self) -> bool {
        self.hidden_by == 0
    }

    /// The points in view units (the view's x and y before the drawing's scale).
    pub fn points(&self) -> impl ExactSizeIterator<Item = DVec2> + Clone + use<'a> {
        let points: &'a [DVec3] = self.view_points;
        points.iter().map(|p| p.truncate())
    }

    /// The world points the [`points`](Self::points) are projections of.
    pub fn world(&self) -> impl ExactSizeIterator<Item = DVec3> + Clone + use<'a> {
        let (points, projection): (&'a [DVec3], &'a ViewProjection) =
            (self.view_points, self.projection);
        points.iter().map(move |&p| projection.unproject(p))
    }
}

/// What a [`ViewLines`] keeps of one polyline: 16 bytes, its points in the shared list
/// (a sheet of a million triangles holds millions of polylines).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Chain {
    node: NodeId,
    hidden_by: u32,
    /// Where its points end in [`ViewLines::points`]; they start where the previous
    /// chain's end.
    end: usize,
}

/// The lines of one view.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewLines {
    /// The view.
    pub view: DrawingView,
    /// The view's frame in view space (x, y), what the sheet layout aligns views by: for
    /// the principal views the box of the scene's shown geometry (exactly the world box's
    /// two axes); for pictorial views (axonometric, oblique, perspective) the box of the
    /// lines drawn.
    pub bounds: [DVec2; 2],
    chains: Vec<Chain>,
    /// Every polyline's points (view space), one after the other.
    points: Vec<DVec3>,
    /// The path of every node with lines, by node.
    paths: Vec<(NodeId, Arc<str>)>,
    projection: ViewProjection,
}

impl ViewLines {
    /// Its polylines: visible ones first, then hidden ones, each in a fixed order.
    pub fn polylines(
        &self,
    ) -> impl ExactSizeIterator<Item = Polyline<'_>> + DoubleEndedIterator + Clone + '_ {
        self.chains.iter().enumerate().map(move |(i, chain)| {
            let start = if i == 0 { 0 } else { self.chains[i - 1].end };
            let path = self
                .paths
                .binary_search_by_key(&chain.node, |(node, _)| *node)
                .map_or("", |k| &self.paths[k].1);
            Polyline {
                node: chain.node,
                path,
                hidden_by: chain.hidden_by,
                view_points: &self.points[start..chain.end],
                projection: &self.projection,
            }
        })
    }

    /// How many polylines there are.
    pub fn polyline_count(&self) -> usize {
        self.chains.len()
    }

    /// The view's projection (world to view space).
    pub fn projection(&self) -> &ViewProjection {
        &self.projection
    }
}

/// The section plane of a view at `fraction` of the scene's depth along `projector`.
fn section_plane(scene: &Scene, projector: DVec3, fraction: f64) -> Option<SectionPlane> {
    let b = scene.visible_world_aabb();
    if b.is_empty() {
        return None;
    }
    let corners = (0..8).map(|i| {
        DVec3::new(
            if i & 1 == 0 { b.min.x } else { b.max.x },
            if i & 2 == 0 { b.min.y } else { b.max.y },
            if i & 4 == 0 { b.min.z } else { b.max.z },
        )
    });
    let depths: Vec<f64> = corners.map(|c| c.dot(projector)).collect();
    let near = depths.iter().copied().fold(f64::INFINITY, f64::min);
    let far = depths.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let depth = near + (far - near) * fraction.clamp(0.0, 1.0);
    Some(SectionPlane {
        point: projector * depth,
        normal: projector,
    })
}

/// Draws one view of `scene`: every line split into visible and hidden pieces, exactly.
/// The same input gives the same output on every run and with any number of threads.
pub fn draw_view(scene: &Scene, view: DrawingView, options: &DrawingOptions) -> ViewLines {
    draw_view_cached(scene, view, options, &mut EdgeCache::new())
}

/// [`draw_view`] with the meshes' edges kept in `cache` for the next view.
pub fn draw_view_cached(
    scene: &Scene,
    view: DrawingView,
    options: &DrawingOptions,
    cache: &mut EdgeCache,
) -> ViewLines {
    draw_view_with(scene, view, options, cache, KeepEdges::Yes)
}

/// [`draw_view_cached`], emptying `cache` early where `keep` says no view follows.
pub(crate) fn draw_view_with(
    scene: &Scene,
    view: DrawingView,
    options: &DrawingOptions,
    cache: &mut EdgeCache,
    keep: KeepEdges,
) -> ViewLines {
    let projection = view.projection(scene);
    let section = options
        .section
        .and_then(|f| section_plane(scene, projection.axis(), f));
    let near = projection.near_clip();
    let lines = extract_lines_cached(
        scene,
        projection.viewer(),
        &LineOptions {
            crease_degrees: options.crease_degrees,
            section,
            clip: near,
        },
        cache,
    );
    let to_view = |p: DVec3| projection.project(p);
    // The lines in view space; the pieces refer to them. Made before the occluders, so
    // that the world lines are gone while those are gathered (memory at the peak).
    let segments = Segments {
        ends: lines
            .par_iter()
            .map(|l| (to_view(l.a), to_view(l.b)))
            .collect(),
        nodes: lines.iter().map(|l| l.node).collect(),
    };
    drop(lines);
    let clips: Vec<SectionPlane> = section.into_iter().chain(near).collect();
    let occluders = Occluders::new(scene, &to_view, &clips, projection.viewer(), cache, keep);
    let epsilon = occluders.epsilon;
    let shortest = 100.0 * epsilon;
    // Each worker keeps its buffers from task to task.
    let pieces: Vec<Piece> = segments
        .ends
        .par_chunks(LINES_PER_TASK)
        .enumerate()
        .map_init(
            || (Classified::default(), Vec::new()),
            |(classified, drawn), (task, run)| {
                occluders.classify_all(run, classified);
                let mut out = Vec::new();
                for (k, (a, b)) in run.iter().enumerate() {
                    let length = (*b - *a).truncate().length();
                    if length <= epsilon {
                        continue;
                    }
                    let line = (task * LINES_PER_TASK + k) as u32;
                    absorb_short(classified.of(k), length, shortest, drawn);
                    out.extend(drawn.iter().filter(|p| options.hidden || p.2 == 0).map(
                        |&(t0, t1, hidden_by)| Piece {
                            line,
                            hidden_by,
                            t0,
                            t1,
                        },
                    ));
                }
                out
            },
        )
        .flatten_iter()
        .collect();
    // What the pieces were found with is no longer needed (memory at the peak).
    drop(occluders);
    // Pieces that coincide on the sheet (parts touching along an edge, an edge seen
    // exactly behind another) once: the one nearest the viewer, the first of equals (by
    // node id), at the place of the first.
    let pieces = keep_coincident_once(pieces, &segments);
    let (chains, points) = chain(&pieces, &segments);
    drop(pieces);
    // Each node's path once (its chains come once per count), by node.
    let mut nodes: Vec<NodeId> = chains.iter().map(|c| c.node).collect();
    nodes.sort_unstable();
    nodes.dedup();
    let paths: Vec<(NodeId, Arc<str>)> = nodes
        .into_iter()
        .map(|node| (node, Arc::from(scene.path(node).unwrap_or_default())))
        .collect();
    let b = scene.visible_world_aabb();
    let drawn = || {
        let mut lo = DVec2::INFINITY;
        let mut hi = DVec2::NEG_INFINITY;
        for p in &points {
            lo = lo.min(p.truncate());
            hi = hi.max(p.truncate());
        }
        (lo.x <= hi.x).then_some([lo, hi])
    };
    let bounds = if let ViewProjection::Central(_) = projection {
        // Perspective: the box's corners may lie behind the eye; the frame is what is
        // drawn.
        drawn().unwrap_or([DVec2::ZERO, DVec2::ZERO])
    } else if !view.is_principal()
        && let Some(drawn) = drawn()
    {
        // Axonometric and oblique views: the scene box's projection reaches far past
        // what is drawn (its corners stick out of a rounded part), which would leave the
        // view's title floating above it; the frame is what is drawn. Principal views keep
        // the box, whose projection is exactly the content's extent, so that the three
        // views stay aligned even where one of them draws nothing near its edge.
        drawn
    } else if b.is_empty() {
        [DVec2::ZERO, DVec2::ZERO]
    } else {
        let mut lo = DVec2::INFINITY;
        let mut hi = DVec2::NEG_INFINITY;
        for i in 0..8 {
            let c = DVec3::new(
                if i & 1 == 0 { b.min.x } else { b.max.x },
                if i & 2 == 0 { b.min.y } else { b.max.y },
                if i & 4 == 0 { b.min.z } else { b.max.z },
            );
            let v = to_view(c).truncate();
            lo = lo.min(v);
            hi = hi.max(v);
        }
        [lo, hi]
    };
    ViewLines {
        view,
        bounds,
        chains,
        points,
        paths,
        projection,
    }
}

/// The pieces (t0, t1, count) of a line `length` long on the sheet with every piece
/// shorter than `shortest` taken into the piece before it (the first into the one after),
/// so that a line keeps no slivers of visibility and no gaps; a line shorter than that
/// altogether is one piece, of the count of its longest. Consecutive short pieces are
/// first joined into one of the count of their longest: where many faces' edges lie close
/// together the count may flicker along a stretch far longer than a sliver, which must not
/// go into its neighbour piece by piece.
fn absorb_short(
    pieces: &[(f64, f64, u32)],
    length: f64,
    shortest: f64,
    out: &mut Vec<(f64, f64, u32)>,
) {
    out.clear();
    let short = |p: &(f64, f64, u32)| (p.1 - p.0) * length < shortest;
    let longest = |run: &[(f64, f64, u32)]| {
        run.iter()
            .max_by(|x, y| (x.1 - x.0).total_cmp(&(y.1 - y.0)))
            .map_or(0, |p| p.2)
    };
    if length < shortest {
        out.push((0.0, 1.0, longest(pieces)));
        return;
    }
    let joined = pieces
        .chunk_by(|x, y| short(x) && short(y))
        .map(|run| match run {
            [one] => *one,
            _ => (run[0].0, run[run.len() - 1].1, longest(run)),
        });
    for piece in joined {
        let alone = out.len() == 1;
        let Some(last) = out.last_mut() else {
            out.push(piece);
            continue;
        };
        if alone && short(last) {
            // A short first piece is taken into the one after it.
            *last = (last.0, piece.1, piece.2);
        } else if short(&piece) || last.2 == piece.2 {
            last.1 = piece.1;
        } else {
            out.push(piece);
        }
    }
}

/// A piece of a line: the part from `t0` to `t1` of line `line` (of [`Segments`]), with
/// the faces in front of it counted. 24 bytes: a sheet of a million triangles has
/// millions.
#[derive(Debug, Clone, Copy)]
struct Piece {
    line: u32,
    hidden_by: u32,
    t0: f64,
    t1: f64,
}

/// A view's lines in view space and their nodes, which the pieces are parts of.
struct Segments {
    ends: Vec<(DVec3, DVec3)>,
    nodes: Vec<NodeId>,
}

impl Segments {
    /// The view point at `t` along line `line`: its ends exactly at 0 and 1. View space is
    /// a projective image of world space: straight lines stay straight, so the point lies
    /// on the line's image.
    fn point(&self, line: u32, t: f64) -> DVec3 {
        let (a, b) = self.ends[line as usize];
        if t == 0.0 {
            a
        } else if t == 1.0 {
            b
        } else {
            a + (b - a) * t
        }
    }

    /// Where a piece starts.
    fn start(&self, p: &Piece) -> DVec3 {
        self.point(p.line, p.t0)
    }

    /// Where a piece ends.
    fn end(&self, p: &Piece) -> DVec3 {
        self.point(p.line, p.t1)
    }

    /// The node of a piece.
    fn node(&self, p: &Piece) -> NodeId {
        self.nodes[p.line as usize]
    }
}

/// Items grouped by equal keys (see [`grouped`]).
struct Groups {
    /// The items, each group's side by side in index order.
    order: Vec<u32>,
    /// Where each group starts in `order`.
    starts: Vec<u32>,
}

impl Groups {
    /// Group `g`'s items.
    fn group(&self, g: usize) -> &[u32] {
        let end = self
            .starts
            .get(g + 1)
            .map_or(self.order.len(), |&e| e as usize);
        &self.order[self.starts[g] as usize..end]
    }

    /// Every group, in order.
    fn iter(&self) -> impl Iterator<Item = &[u32]> {
        (0..self.starts.len()).map(|g| self.group(g))
    }
}

/// The items `0..count` grouped by equal `key`, each group in index order, the groups in
/// a fixed order (by a hash of the key). Sorting 16-byte records of the keys' hashes
/// instead of the keys themselves, and never hashing into a map: the same order for any
/// thread count, and fast on millions of items; keys are looked at again only to tell
/// apart the rare different ones that share a hash.
fn grouped<K: Eq + Ord>(
    count: usize,
    key: impl Fn(u32) -> K + Sync,
    hash: impl Fn(&K) -> u64 + Sync,
) -> Groups {
    let mut records: Vec<(u64, u32)> = (0..count as u32)
        .into_par_iter()
        .map(|i| (hash(&key(i)), i))
        .collect();
    records.par_sort_unstable();
    let mut starts: Vec<u32> = (0..records.len())
        .filter(|&i| i == 0 || records[i].0 != records[i - 1].0)
        .map(|i| i as u32)
        .collect();
    // Runs of one hash whose keys differ (a collision): ordered by the keys themselves and
    // split where they change.
    let end = |g: usize| starts.get(g + 1).map_or(records.len(), |&e| e as usize);
    let mixed: Vec<(usize, usize)> = (0..starts.len())
        .into_par_iter()
        .map(|g| (starts[g] as usize, end(g)))
        .filter(|&(from, to)| {
            to - from > 1 && {
                let first = key(records[from].1);
                records[from + 1..to].iter().any(|r| key(r.1) != first)
            }
        })
        .collect();
    for &(from, to) in &mixed {
        let run = &mut records[from..to];
        run.sort_by(|x, y| key(x.1).cmp(&key(y.1)).then(x.1.cmp(&y.1)));
        for i in from + 1..to {
            if key(records[i].1) != key(records[i - 1].1) {
                starts.push(i as u32);
            }
        }
    }
    if !mixed.is_empty() {
        starts.sort_unstable();
    }
    Groups {
        order: records.into_iter().map(|(_, i)| i).collect(),
        starts,
    }
}

/// A 64-bit hash of words (a multiply-rotate mix, the same on every machine).
fn mix(words: impl IntoIterator<Item = u64>) -> u64 {
    let mut h: u64 = 0x9e37_79b9_7f4a_7c15;
    for w in words {
        h = (h ^ w).wrapping_mul(0xbf58_476d_1ce4_e5b9).rotate_left(31);
    }
    h ^ (h >> 29)
}

/// Pieces that coincide on the sheet (parts touching along an edge, an edge seen exactly
/// behind another) once: the one nearest the viewer, the first of equals, at the place of
/// the first.
fn keep_coincident_once(pieces: Vec<Piece>, segments: &Segments) -> Vec<Piece> {
    let key = |i: u32| {
        let p = &pieces[i as usize];
        let (a, b) = (segments.start(p), segments.end(p));
        let (a, b) = (
            [a.x.to_bits(), a.y.to_bits()],
            [b.x.to_bits(), b.y.to_bits()],
        );
        if a <= b { (a, b) } else { (b, a) }
    };
    let places = grouped(pieces.len(), key, |&(a, b)| mix([a[0], a[1], b[0], b[1]]));
    let depth = |p: &Piece| segments.start(p).z + segments.end(p).z;
    // (first piece of the place, the piece kept there).
    let mut kept: Vec<(u32, u32)> = places
        .iter()
        .map(|same| {
            let mut best = same[0];
            for &i in &same[1..] {
                if depth(&pieces[i as usize]) < depth(&pieces[best as usize]) {
                    best = i;
                }
            }
            (same[0], best)
        })
        .collect();
    drop(places);
    kept.par_sort_unstable();
    // In place: the j-th kept piece comes from at or after j (each place's first piece
    // is its earliest, and the places are in the order of their first pieces), so nothing
    // is read after it was written over.
    let mut pieces = pieces;
    for (j, &(_, best)) in kept.iter().enumerate() {
        pieces[j] = pieces[best as usize];
    }
    pieces.truncate(kept.len());
    pieces.shrink_to_fit();
    pieces
}

/// Joins pieces of one node and one visibility that meet end to end into polylines
/// (greedily, in piece order, so the result is fixed): the chains, visible ones first,
/// then hidden ones, each by node, and their points one after the other. Pieces of
/// different nodes never join, so each node is chained on its own, in parallel and in
/// cache: the same chains as chaining all pieces at once in piece order.
fn chain(pieces: &[Piece], segments: &Segments) -> (Vec<Chain>, Vec<DVec3>) {
    let end_point = |k: u32| {
        let p = &pieces[(k / 2) as usize];
        if k & 1 == 0 {
            segments.start(p)
        } else {
            segments.end(p)
        }
    };
    // The pieces of each node side by side, in piece order (the lines come node by node,
    // so this is most often the order they are in already).
    let node_of = |i: u32| segments.node(&pieces[i as usize]);
    let mut by_node: Vec<u32> = (0..pieces.len() as u32).collect();
    if by_node.windows(2).any(|w| node_of(w[0]) > node_of(w[1])) {
        by_node.par_sort_unstable_by_key(|&i| (node_of(i), i));
    }
    let runs: Vec<&[u32]> = by_node
        .chunk_by(|&x, &y| node_of(x) == node_of(y))
        .collect();
    // Per node: its chains and their ends.
    let per_node: Vec<NodeChains> = runs
        .par_iter()
        .with_min_len(16)
        .map(|run| chain_node(run, node_of(run[0]), pieces, &end_point))
        .collect();
    drop(runs);
    drop(by_node);
    // Visible first, then by count and node, each in the order found (by first piece,
    // which no two chains share: the fields after it never decide), with the node's
    // chain's ends as a range of its list.
    let mut order: Vec<(u32, NodeId, u32, u32, u32, u32)> = per_node
        .iter()
        .enumerate()
        .flat_map(|(n, (found, _))| {
            found
                .iter()
                .enumerate()
                .map(move |(c, &(count, node, first, stop))| {
                    let begin = if c == 0 { 0 } else { found[c - 1].3 };
                    (count, node, first, n as u32, begin as u32, stop as u32)
                })
        })
        .collect();
    // Only the ends are needed from here on (memory at the peak).
    let per_node: Vec<Vec<u32>> = per_node.into_iter().map(|(_, refs)| refs).collect();
    order.par_sort_unstable();
    let refs_of =
        |n: u32, begin: u32, stop: u32| &per_node[n as usize][begin as usize..stop as usize];
    let mut end = 0;
    let chains: Vec<Chain> = order
        .iter()
        .map(|&(hidden_by, node, _, _, begin, stop)| {
            end += (stop - begin) as usize;
            Chain {
                node,
                hidden_by,
                end,
            }
        })
        .collect();
    // The points written in parallel, blocks of chains into their own parts of the list.
    let mut points = vec![DVec3::ZERO; end];
    let mut jobs = Vec::new();
    let mut rest: &mut [DVec3] = &mut points;
    for block in order.chunks(4096) {
        let length = block
            .iter()
            .map(|&(_, _, _, _, begin, stop)| (stop - begin) as usize)
            .sum();
        let (head, tail) = rest.split_at_mut(length);
        jobs.push((block, head));
        rest = tail;
    }
    jobs.into_par_iter().for_each(|(block, out)| {
        let all = block
            .iter()
            .flat_map(|&(_, _, _, n, begin, stop)| refs_of(n, begin, stop));
        for (slot, &k) in out.iter_mut().zip(all) {
            *slot = end_point(k);
        }
    });
    (chains, points)
}

/// One node's chains, each as (count, node, first piece, where its ends stop in the
/// second list), and their ends (2 piece + 0 or 1) one after the other.
type NodeChains = (Vec<(u32, NodeId, u32, usize)>, Vec<u32>);

/// The chains of one node's pieces (`run`, in piece order), greedily in that order: each
/// unused piece starts a chain, which goes on through the first unused piece (by end) of
/// the same count at its end point, then back the same way from its start.
fn chain_node(
    run: &[u32],
    node: NodeId,
    pieces: &[Piece],
    end_point: &(impl Fn(u32) -> DVec3 + Sync),
) -> NodeChains {
    let bits = |v: DVec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
    // The run's ends (2 r + 0 is its r-th piece's start, 2 r + 1 its end), ordered by
    // count and point, then by end: those at one point of one count side by side, in
    // piece order.
    let local_end = |e: u32| 2 * run[(e / 2) as usize] + (e & 1);
    let mut ends: Vec<(u32, [u64; 3], u32)> = (0..2 * run.len() as u32)
        .map(|e| {
            let k = local_end(e);
            (pieces[(k / 2) as usize].hidden_by, bits(end_point(k)), e)
        })
        .collect();
    ends.sort_unstable();
    // Per end, the range of `ends` at its point.
    let mut group = vec![(0u32, 0u32); ends.len()];
    let mut from = 0;
    for same in ends.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
        let to = from + same.len();
        for &(_, _, e) in same {
            group[e as usize] = (from as u32, to as u32);
        }
        from = to;
    }
    let mut used = vec![false; run.len()];
    let mut found = Vec::new();
    let mut refs: Vec<u32> = Vec::with_capacity(run.len() + run.len() / 2);
    let (mut after, mut before) = (Vec::new(), Vec::new());
    for start in 0..run.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        after.clear();
        before.clear();
        after.extend([2 * start as u32, 2 * start as u32 + 1]);
        // Forward from the end, then backward from the start (gathered, then prepended).
        for forward in [true, false] {
            // The end (2 r + 0 or 1) at the tip.
            let mut tip = 2 * start as u32 + u32::from(forward);
            loop {
                let (from, to) = group[tip as usize];
                let next = ends[from as usize..to as usize]
                    .iter()
                    .find(|&&(_, _, e)| !used[(e / 2) as usize]);
                // The end of the next piece at the tip.
                let Some(&(_, _, at_tip)) = next else { break };
                let j = at_tip / 2;
                used[j as usize] = true;
                // The piece goes on from its other end.
                let far_end = 1 - (at_tip & 1);
                if forward {
                    after.push(2 * j + far_end);
                } else {
                    before.push(2 * j + far_end);
                }
                tip = 2 * j + far_end;
            }
        }
        refs.extend(before.iter().rev().map(|&e| local_end(e)));
        refs.extend(after.iter().map(|&e| local_end(e)));
        let first = run[start];
        let p = &pieces[first as usize];
        found.push((p.hidden_by, node, first, refs.len()));
    }
    (found, refs)
}

#[cfg(test)]
mod tests {
    use super::{Piece, Segments, absorb_short, chain, grouped};
    use glam::DVec3;
    use riss_scene::NodeId;

    #[test]
    fn equal_keys_are_grouped_in_index_order_even_where_hashes_collide() {
        let groups = |hash: fn(&u32) -> u64| {
            let mut found: Vec<Vec<u32>> = grouped(10, |i| i % 3, hash)
                .iter()
                .map(<[u32]>::to_vec)
                .collect();
            found.sort();
            found
        };
        let expected = vec![vec![0, 3, 6, 9], vec![1, 4, 7], vec![2, 5, 8]];
        assert_eq!(groups(|&k| u64::from(k) * 0x9e37_79b9), expected);
        // Every key with the same hash: told apart by the keys themselves.
        assert_eq!(groups(|_| 7), expected);
    }

    #[test]
    fn pieces_meeting_end_to_end_are_chained_by_node_and_count() {
        let v = |x: f64, y: f64| DVec3::new(x, y, 0.0);
        let (part, other) = (NodeId::from_index(1), NodeId::from_index(2));
        let segments = Segments {
            ends: vec![
                (v(0.0, 0.0), v(1.0, 0.0)),
                (v(1.0, 0.0), v(1.0, 1.0)),
                // Drawn the other way round: joined at its end.
                (v(2.0, 2.0), v(1.0, 1.0)),
                (v(0.0, 0.0), v(0.0, -1.0)),
                (v(1.0, 1.0), v(3.0, 1.0)),
            ],
            nodes: vec![part, part, part, part, other],
        };
        let whole = |line: u32, hidden_by: u32| Piece {
            line,
            hidden_by,
            t0: 0.0,
            t1: 1.0,
        };
        // Line 3 is hidden (not joined to the visible ones), line 4 another node's.
        let pieces = [
            whole(1, 0),
            whole(3, 2),
            whole(0, 0),
            whole(4, 0),
            whole(2, 0),
        ];
        let (chains, points) = chain(&pieces, &segments);
        let spans: Vec<(NodeId, u32, Vec<DVec3>)> = chains
            .iter()
            .scan(0, |start, c| {
                let span = points[*start..c.end].to_vec();
                *start = c.end;
                Some((c.node, c.hidden_by, span))
            })
            .collect();
        assert_eq!(
            spans,
            vec![
                (
                    part,
                    0,
                    vec![v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0), v(2.0, 2.0)]
                ),
                (other, 0, vec![v(1.0, 1.0), v(3.0, 1.0)]),
                (part, 2, vec![v(0.0, 0.0), v(0.0, -1.0)]),
            ]
        );
    }

    fn absorbed(pieces: Vec<(f64, f64, u32)>, length: f64, shortest: f64) -> Vec<(f64, f64, u32)> {
        let mut out = Vec::new();
        absorb_short(&pieces, length, shortest, &mut out);
        out
    }

    #[test]
    fn short_pieces_go_into_their_neighbours_and_short_lines_stay_whole() {
        // A line 10 long, pieces shorter than 1 taken in: a short middle piece into the
        // one before it, whose neighbour of the same count then joins it too.
        let pieces = vec![(0.0, 0.5, 0), (0.5, 0.55, 2), (0.55, 1.0, 0)];
        assert_eq!(absorbed(pieces, 10.0, 1.0), vec![(0.0, 1.0, 0)]);
        // A short first piece goes into the one after it.
        let pieces = vec![(0.0, 0.05, 1), (0.05, 0.6, 0), (0.6, 1.0, 2)];
        assert_eq!(
            absorbed(pieces, 10.0, 1.0),
            vec![(0.0, 0.6, 0), (0.6, 1.0, 2)]
        );
        // Pieces long enough stay as they are.
        let pieces = vec![(0.0, 0.3, 1), (0.3, 1.0, 0)];
        assert_eq!(absorbed(pieces.clone(), 10.0, 1.0), pieces);
        // A line shorter than the shortest piece is one piece of its longest part's count.
        let pieces = vec![(0.0, 0.2, 0), (0.2, 0.9, 3), (0.9, 1.0, 0)];
        assert_eq!(absorbed(pieces, 0.5, 1.0), vec![(0.0, 1.0, 3)]);
        // Thirty short pieces behind one and two faces in turn, 1.5 long together: one
        // hidden piece, not taken into the visible one before them.
        let mut pieces = vec![(0.0, 0.5, 0)];
        pieces.extend((0..30).map(|k| {
            let t = 0.5 + 0.005 * f64::from(k);
            (t, t + 0.005, 1 + k % 2)
        }));
        pieces.push((0.65, 1.0, 0));
        let drawn = absorbed(pieces, 10.0, 1.0);
        assert_eq!(drawn.len(), 3);
        assert_eq!((drawn[0], drawn[2]), ((0.0, 0.5, 0), (drawn[1].1, 1.0, 0)));
        assert!(drawn[1].2 > 0 && (drawn[1].1 - 0.65).abs() < 1e-12);
    }
}
