//! One view of a scene as polylines: lines extracted, split by visibility, coincident pieces
//! kept once, short ones taken into their neighbours, and chained.

use std::collections::HashMap;
use std::sync::Arc;

use glam::{DVec2, DVec3};
use rayon::prelude::*;
use riss_scene::{NodeId, Scene};

use crate::hidden::Occluders;
use crate::lines::{EdgeCache, LineOptions, SectionPlane, extract_lines_cached};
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

/// A chain of pieces of one node with one visibility.
#[derive(Debug, Clone, PartialEq)]
pub struct Polyline {
    /// The node the lines belong to.
    pub node: NodeId,
    /// Its path (`assembly/arm`), shared by the node's polylines.
    pub path: Arc<str>,
    /// 0 for visible lines; otherwise how many faces lie in front (hidden): of a closed
    /// part only those turned towards the viewer, one for each of its walls in front.
    pub hidden_by: u32,
    /// The points in view units (the view's x and y before the drawing's scale).
    pub points: Vec<DVec2>,
    /// The world points the `points` are projections of.
    pub world: Vec<DVec3>,
}

impl Polyline {
    /// Whether the line is visible.
    pub fn is_visible(&self) -> bool {
        self.hidden_by == 0
    }
}

/// The lines of one view.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewLines {
    /// The view.
    pub view: DrawingView,
    /// Its polylines: visible ones first, then hidden ones, each in a fixed order.
    pub polylines: Vec<Polyline>,
    /// The view's frame in view space (x, y), what the sheet layout aligns views by: for
    /// the principal views the box of the scene's shown geometry (exactly the world box's
    /// two axes); for pictorial views (axonometric, oblique, perspective) the box of the
    /// lines drawn.
    pub bounds: [DVec2; 2],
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
    let clips: Vec<SectionPlane> = section.into_iter().chain(near).collect();
    let occluders = Occluders::new(scene, &to_view, &clips, projection.viewer(), cache);
    let epsilon = occluders.epsilon;
    let shortest = 100.0 * epsilon;
    // Each line's pieces: (node, hidden_by, view a, view b, world a, world b).
    let pieces: Vec<Piece> = lines
        .par_chunks(LINES_PER_TASK)
        .flat_map_iter(|run| {
            let segments: Vec<(DVec3, DVec3)> =
                run.iter().map(|l| (to_view(l.a), to_view(l.b))).collect();
            let classified = occluders.classify_all(&segments);
            run.iter()
                .zip(segments)
                .zip(classified)
                .filter(move |((_, (a, b)), _)| (*b - *a).truncate().length() > epsilon)
                .flat_map(move |((line, (a, b)), pieces)| {
                    let pieces = absorb_short(pieces, (b - a).truncate().length(), shortest);
                    pieces.into_iter().map(move |(t0, t1, count)| {
                        let at = |t: f64| {
                            if t == 0.0 {
                                (a, line.a)
                            } else if t == 1.0 {
                                (b, line.b)
                            } else {
                                let s = projection.world_parameter(line.a, line.b, t);
                                (a + (b - a) * t, line.a + (line.b - line.a) * s)
                            }
                        };
                        let ((va, wa), (vb, wb)) = (at(t0), at(t1));
                        (line.node, count, va, vb, wa, wb)
                    })
                })
        })
        .filter(|p| options.hidden || p.1 == 0)
        .collect();
    // Pieces that coincide on the sheet (parts touching along an edge, an edge seen
    // exactly behind another) once: the one nearest the viewer, the first of equals (by
    // node id), at the place of the first.
    let pieces = keep_coincident_once(&pieces);
    let mut polylines = chain(scene, &pieces);
    polylines.sort_by_key(|p| (p.hidden_by, p.node));
    let b = scene.visible_world_aabb();
    let drawn = || {
        let mut lo = DVec2::INFINITY;
        let mut hi = DVec2::NEG_INFINITY;
        for p in polylines.iter().flat_map(|p| &p.points) {
            lo = lo.min(*p);
            hi = hi.max(*p);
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
        polylines,
        bounds,
    }
}

/// The pieces (t0, t1, count) of a line `length` long on the sheet with every piece
/// shorter than `shortest` taken into the piece before it (the first into the one after),
/// so that a line keeps no slivers of visibility and no gaps; a line shorter than that
/// altogether is one piece, of the count of its longest.
fn absorb_short(pieces: Vec<(f64, f64, u32)>, length: f64, shortest: f64) -> Vec<(f64, f64, u32)> {
    let short = |p: &(f64, f64, u32)| (p.1 - p.0) * length < shortest;
    if length < shortest {
        let longest = pieces
            .iter()
            .max_by(|x, y| (x.1 - x.0).total_cmp(&(y.1 - y.0)))
            .map_or(0, |p| p.2);
        return vec![(0.0, 1.0, longest)];
    }
    let mut out: Vec<(f64, f64, u32)> = Vec::with_capacity(pieces.len());
    for piece in pieces {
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
    out
}

/// A piece of a line: (node, hidden_by, view a, view b, world a, world b).
type Piece = (NodeId, u32, DVec3, DVec3, DVec3, DVec3);

/// Pieces that coincide on the sheet (parts touching along an edge, an edge seen exactly
/// behind another) once: the one nearest the viewer, the first of equals, at the place of
/// the first. Sorting, not hashing: the same order for any thread count, and fast.
fn keep_coincident_once(pieces: &[Piece]) -> Vec<Piece> {
    let key = |p: &Piece| {
        let (a, b) = (
            [p.2.x.to_bits(), p.2.y.to_bits()],
            [p.3.x.to_bits(), p.3.y.to_bits()],
        );
        if a <= b { (a, b) } else { (b, a) }
    };
    let mut order: Vec<u32> = (0..pieces.len() as u32).collect();
    order.par_sort_unstable_by_key(|&i| (key(&pieces[i as usize]), i));
    let depth = |p: &Piece| p.2.z + p.3.z;
    // (first piece of the place, the piece kept there).
    let mut kept: Vec<(u32, u32)> = order
        .chunk_by(|&i, &j| key(&pieces[i as usize]) == key(&pieces[j as usize]))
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
    kept.par_sort_unstable();
    kept.into_iter()
        .map(|(_, best)| pieces[best as usize])
        .collect()
}

/// Joins pieces of one node and one visibility that meet end to end into polylines
/// (greedily, in piece order, so the result is fixed).
fn chain(scene: &Scene, pieces: &[Piece]) -> Vec<Polyline> {
    let key = |v: DVec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
    // Every piece's two ends (end 2 i + 0 is piece i's start, 2 i + 1 its end), sorted so
    // that the ends at one point of one group lie side by side in piece order; `place[k]`
    // is where end k lies in `ends`, `run[j]` the range of `ends` at the same point as
    // `ends[j]`.
    let end_point = |k: u32| {
        let p = &pieces[(k / 2) as usize];
        if k & 1 == 0 { p.2 } else { p.3 }
    };
    let end_key = |k: u32| {
        let p = &pieces[(k / 2) as usize];
        (p.0, p.1, key(end_point(k)))
    };
    let mut ends: Vec<u32> = (0..2 * pieces.len() as u32).collect();
    ends.par_sort_unstable_by_key(|&k| (end_key(k), k));
    let mut place = vec![0u32; ends.len()];
    let mut run = vec![(0u32, 0u32); ends.len()];
    let mut first = 0;
    for same in ends.chunk_by(|&x, &y| end_key(x) == end_key(y)) {
        let range = (first as u32, (first + same.len()) as u32);
        for (offset, &k) in same.iter().enumerate() {
            place[k as usize] = (first + offset) as u32;
            run[first + offset] = range;
        }
        first += same.len();
    }
    let mut used = vec![false; pieces.len()];
    let mut out = Vec::new();
    let mut paths: HashMap<NodeId, Arc<str>> = HashMap::new();
    for start in 0..pieces.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let p = &pieces[start];
        let mut view = vec![p.2, p.3];
        let mut world = vec![p.4, p.5];
        // Forward from the end, then backward from the start (gathered, then prepended).
        let mut before_view = Vec::new();
        let mut before_world = Vec::new();
        for forward in [true, false] {
            // The end (2 piece + 0 or 1) at the tip.
            let mut tip = 2 * start as u32 + u32::from(forward);
            loop {
                let (from, to) = run[place[tip as usize] as usize];
                let next = ends[from as usize..to as usize]
                    .iter()
                    .map(|&k| k / 2)
                    .find(|&j| !used[j as usize]);
                let Some(j) = next else { break };
                used[j as usize] = true;
                let q = &pieces[j as usize];
                let tip_point = key(end_point(tip));
                // The piece goes on from the end that is not at the tip.
                let (far_view, far_world, far_end) = if key(q.2) == tip_point {
                    (q.3, q.5, 1)
                } else {
                    (q.2, q.4, 0)
                };
                if forward {
                    view.push(far_view);
                    world.push(far_world);
                } else {
                    before_view.push(far_view);
                    before_world.push(far_world);
                }
                tip = 2 * j + far_end;
            }
        }
        before_view.reverse();
        before_world.reverse();
        before_view.extend(view);
        before_world.extend(world);
        let (view, world) = (before_view, before_world);
        let path = paths
            .entry(p.0)
            .or_insert_with(|| Arc::from(scene.path(p.0).unwrap_or_default()))
            .clone();
        out.push(Polyline {
            node: p.0,
            path,
            hidden_by: p.1,
            points: view.iter().map(|v| v.truncate()).collect(),
            world,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::absorb_short;

    #[test]
    fn short_pieces_go_into_their_neighbours_and_short_lines_stay_whole() {
        // A line 10 long, pieces shorter than 1 taken in: a short middle piece into the
        // one before it, whose neighbour of the same count then joins it too.
        let pieces = vec![(0.0, 0.5, 0), (0.5, 0.55, 2), (0.55, 1.0, 0)];
        assert_eq!(absorb_short(pieces, 10.0, 1.0), vec![(0.0, 1.0, 0)]);
        // A short first piece goes into the one after it.
        let pieces = vec![(0.0, 0.05, 1), (0.05, 0.6, 0), (0.6, 1.0, 2)];
        assert_eq!(
            absorb_short(pieces, 10.0, 1.0),
            vec![(0.0, 0.6, 0), (0.6, 1.0, 2)]
        );
        // Pieces long enough stay as they are.
        let pieces = vec![(0.0, 0.3, 1), (0.3, 1.0, 0)];
        assert_eq!(absorb_short(pieces.clone(), 10.0, 1.0), pieces);
        // A line shorter than the shortest piece is one piece of its longest part's count.
        let pieces = vec![(0.0, 0.2, 0), (0.2, 0.9, 3), (0.9, 1.0, 0)];
        assert_eq!(absorb_short(pieces, 0.5, 1.0), vec![(0.0, 1.0, 3)]);
    }
}
