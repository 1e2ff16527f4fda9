//! The one BVH builder of the scene: obvhs's PLOC, reinsertion, then conversion to a
//! CwBvh, for the triangles of a mesh and for the nodes of the top level alike, with the
//! guards that keep obvhs from panicking or overflowing the stack on hostile input.

use glam::{DVec3, Vec3, Vec3A};
use obvhs::{
    aabb::Aabb as BvhAabb,
    bvh2::reinsertion::ReinsertionOptimizer,
    cwbvh::{CwBvh, bvh2_to_cwbvh::bvh2_to_cwbvh},
    ploc::{PlocBuilder, PlocSearchDistance, SortPrecision},
};
use rayon::prelude::*;

/// obvhs's CwBvh traversal keeps a fixed stack of 32 entries and silently overwrites
/// its top entry when it is full, which would drop hits. A BVH deeper than this is not
/// built; the mesh (or the top level) is searched primitive by primitive instead (correct,
/// slower).
const MAX_TRAVERSAL_DEPTH: u32 = 28;

/// Builds a CwBvh over `boxes` (primitive i is box i) with at most
/// `max_primitives_per_leaf` primitives in a leaf; `None` when obvhs cannot build one
/// safely ([`bvh_build_is_safe`]) or the result is deeper than its traversal can follow
/// ([`MAX_TRAVERSAL_DEPTH`]): the caller then tests every primitive.
pub(crate) fn build_cwbvh(boxes: &[BvhAabb], max_primitives_per_leaf: u32) -> Option<CwBvh> {
    build_cwbvh_over(
        boxes,
        (0..boxes.len() as u32).collect(),
        max_primitives_per_leaf,
    )
}

/// [`build_cwbvh`] over references: box `k` bounds (part of) primitive `primitives[k]`,
/// which is what the tree's `primitive_indices` then name (a primitive split into several
/// references appears several times).
pub(crate) fn build_cwbvh_over(
    boxes: &[BvhAabb],
    primitives: Vec<u32>,
    max_primitives_per_leaf: u32,
) -> Option<CwBvh> {
    if !bvh_build_is_safe(boxes) {
        return None;
    }
    // The steps of obvhs's build_cwbvh, without its debug-build validation, which
    // panics (rather than erring) on a BVH deeper than its traversal stack.
    let mut bvh2 = PlocBuilder::with_capacity(boxes.len()).build(
        PlocSearchDistance::Minimum,
        boxes,
        primitives,
        SortPrecision::U64,
        1,
    );
    // Reinsertion batch ratio 0.05 (obvhs's medium preset): 0.25 gave no measurable
    // gain in traversal but cost 0.85 s more per million triangles at load.
    ReinsertionOptimizer::default().run(&mut bvh2, 0.05, None);
    let bvh = bvh2_to_cwbvh(&bvh2, max_primitives_per_leaf, true, false);
    (cwbvh_depth(&bvh) < MAX_TRAVERSAL_DEPTH).then_some(bvh)
}

/// A reference is split while its box's half area is more than this many times the
/// area of the part of its triangle it holds (estimated; see [`split_slivers`]): its box
/// is then almost all empty. Ordinary triangles' boxes have 1 to 4 times their area.
const SPLIT_EMPTINESS: f32 = 16.0;
/// A reference is split only where its two halves' boxes together have at most this
/// fraction of its box's half area: true of long thin triangles lying across the axes
/// (a diagonal sliver's halves have about half), not of ordinary triangles, whose
/// halves' boxes cover most of the original (0.75 and more).
const SPLIT_GAIN: f32 = 0.6;
/// At most this many references per triangle in all (the budget of extra references is
/// this minus one, times the triangle count), so memory and build time stay bounded.
const SPLIT_BUDGET: usize = 4;
/// Split planes tried across the box's longest axis, at i / SPLIT_TESTS of it (7 planes
/// instead of 3 picked no faster on the 2000-cylinder mesh, at a quarter more split time).
const SPLIT_TESTS: u32 = 4;

/// Spatial splits of sliver triangles: the references of a BVH over `count` triangles
/// whose corners `corners` gives, as (boxes, triangle of each box). Long thin triangles lying across
/// the axes (the sides of diagonal cylinders) have boxes that are almost all empty and
/// overlap everything near them, so a ray meets hundreds; each is cut into pieces by
/// axis-aligned planes, each piece bounded by its own clipped box. The largest box is
/// split first (a heap), at the best of the [`SPLIT_TESTS`] - 1 planes across its
/// longest axis, while it is [`SPLIT_EMPTINESS`] times emptier than the triangle part it
/// holds and the cut gains [`SPLIT_GAIN`], up to [`SPLIT_BUDGET`] references per
/// triangle. The part a piece holds is estimated as the triangle's area times the share
/// of the triangle's extent along its longest axis that the piece's box spans (exact for
/// a sliver cut across its length). Every box is grown by `padding`; a piece's box also by 16 f32
/// epsilons of its largest coordinate, for the rounding of the clipped corners (a few
/// ulps at each cut), so that the pieces' boxes together always hold the triangle.
pub(crate) fn split_slivers(
    count: usize,
    corners: impl Fn(usize) -> [Vec3A; 3],
    padding: Vec3A,
) -> (Vec<BvhAabb>, Vec<u32>) {
    let triangle_box = |[a, b, c]: [Vec3A; 3]| BvhAabb::new(a.min(b).min(c), a.max(b).max(c));
    let mut boxes: Vec<BvhAabb> = (0..count).map(|t| triangle_box(corners(t))).collect();
    let mut primitives: Vec<u32> = (0..count as u32).collect();
    let mut cut = vec![false; count];
    // Whether the piece `piece` of triangle `t` is worth splitting.
    let too_empty = |t: usize, piece: &BvhAabb| {
        let [a, b, c] = corners(t);
        let whole = triangle_box([a, b, c]);
        let axis = whole.largest_axis();
        let span = whole.max[axis] - whole.min[axis];
        let share = if span > 0.0 {
            ((piece.max[axis] - piece.min[axis]) / span).min(1.0)
        } else {
            1.0
        };
        let held = 0.5 * (b - a).cross(c - a).length() * share;
        let area = piece.half_area();
        area.is_finite() && area > SPLIT_EMPTINESS * held
    };
    if count > 8 {
        let budget = count.saturating_mul(SPLIT_BUDGET);
        // Largest first: (half area bits, reference); positive finite f32 bits order
        // like their values.
        let mut heap: std::collections::BinaryHeap<(u32, u32)> = boxes
            .iter()
            .enumerate()
            .filter(|&(k, b)| too_empty(k, b))
            .map(|(k, b)| (b.half_area().to_bits(), k as u32))
            .collect();
        while boxes.len() < budget
            && let Some((_, k)) = heap.pop()
        {
            let k = k as usize;
            let current = boxes[k];
            let axis = current.largest_axis();
            let triangle = primitives[k] as usize;
            let [a, b, c] = corners(triangle);
            let mut best: Option<(f32, BvhAabb, BvhAabb)> = None;
            for i in 1..SPLIT_TESTS {
                let f = i as f32 / SPLIT_TESTS as f32;
                let position = current.min[axis] * (1.0 - f) + current.max[axis] * f;
                let (left, right) =
                    obvhs::splits::split_triangle(axis as u32, position, [a, b, c, a]);
                let mut left_box = current;
                left_box.max[axis] = position;
                let mut right_box = current;
                right_box.min[axis] = position;
                let (left, right) = (left.intersection(&left_box), right.intersection(&right_box));
                if !left.valid() || !right.valid() {
                    continue;
                }
                let cost = left.half_area() + right.half_area();
                if best.is_none_or(|(c, _, _)| cost < c) {
                    best = Some((cost, left, right));
                }
            }
            let Some((cost, left, right)) = best else {
                continue;
            };
            if cost > SPLIT_GAIN * current.half_area() {
                continue;
            }
            boxes[k] = left;
            boxes.push(right);
            primitives.push(triangle as u32);
            cut[k] = true;
            cut.push(true);
            for (reference, piece) in [(k, left), (boxes.len() - 1, right)] {
                if too_empty(triangle, &piece) {
                    heap.push((piece.half_area().to_bits(), reference as u32));
                }
            }
        }
    }
    for (b, &cut) in boxes.iter_mut().zip(&cut) {
        let slack = if cut {
            padding + Vec3A::splat(16.0 * f32::EPSILON * b.min.abs().max(b.max.abs()).max_element())
        } else {
            padding
        };
        *b = BvhAabb::new(b.min - slack, b.max + slack);
    }
    (boxes, primitives)
}

/// A ray direction for obvhs traversal, in f32, with negative zeros made positive:
/// obvhs's `safe_inverse` turns -0.0 into -1/EPSILON, and its octant-ordered CwBvh box
/// test then rejects boxes the ray passes through (a straight-down ray on a flat grid
/// missed everything).
pub(crate) fn bvh_direction(direction: DVec3) -> Vec3A {
    Vec3A::new(
        direction.x as f32 + 0.0,
        direction.y as f32 + 0.0,
        direction.z as f32 + 0.0,
    )
}

/// Largest coordinate obvhs builds a BVH for: near 1e21 its build indexes out of bounds
/// (found by fuzzing); no real model comes close to 1e12.
const MAX_BVH_COORDINATE: f32 = 1e12;

/// Most boxes allowed to share one centre: obvhs's builder recurses once per level, and
/// many identical boxes make a chain as deep as their count (150 000 copies of one
/// triangle overflowed the stack; 30 000 took 4 s).
const MAX_SAME_CENTRE: usize = 1024;

/// From this many boxes on, their checks and conversions run in parallel.
const PARALLEL_BOXES: usize = 16_384;

/// Whether obvhs can build a BVH over `boxes` without panicking, overflowing the stack
/// or taking quadratic time. When not, the caller searches the primitives one by one,
/// which is slow but correct.
fn bvh_build_is_safe(boxes: &[BvhAabb]) -> bool {
    let in_range = |v: Vec3A| v.is_finite() && v.abs().max_element() <= MAX_BVH_COORDINATE;
    if !boxes
        .par_iter()
        .with_min_len(PARALLEL_BOXES)
        .all(|b| in_range(b.min) && in_range(b.max))
    {
        return false;
    }
    if boxes.len() <= MAX_SAME_CENTRE {
        return true;
    }
    // Count equal centres by sorting 64-bit mixes of their bits (a hash map costs ten
    // times more per million triangles; a collision could only make this conservative).
    let mut keys: Vec<u64> = boxes
        .par_iter()
        .with_min_len(PARALLEL_BOXES)
        .map(|b| {
            let c = (b.min + b.max) * 0.5;
            let bits = (u64::from(c.x.to_bits()) << 32 | u64::from(c.y.to_bits()))
                ^ u64::from(c.z.to_bits()).wrapping_mul(0x9E37_79B9_7F4A_7C15);
            bits.wrapping_mul(0xBF58_476D_1CE4_E5B9)
        })
        .collect();
    // rayon sorts short lists on one thread by itself.
    keys.par_sort_unstable();
    let mut run = 1;
    for pair in keys.windows(2) {
        run = if pair[0] == pair[1] { run + 1 } else { 1 };
        if run > MAX_SAME_CENTRE {
            return false;
        }
    }
    true
}

/// Depth of a CwBvh (root = 0), walked with an explicit stack.
fn cwbvh_depth(bvh: &CwBvh) -> u32 {
    if bvh.nodes.is_empty() {
        return 0;
    }
    let mut max_depth = 0;
    let mut stack = vec![(0usize, 0u32)];
    while let Some((index, depth)) = stack.pop() {
        max_depth = max_depth.max(depth);
        let node = &bvh.nodes[index];
        for child in 0..8 {
            let meta = node.child_meta[child];
            if meta == 0 || node.imask & (1 << child) == 0 {
                continue;
            }
            let slot = (meta & 0b11111) as u32 - 24;
            let relative = (node.imask as u32 & !(u32::MAX << slot)).count_ones();
            stack.push((node.child_base_idx as usize + relative as usize, depth + 1));
        }
    }
    max_depth
}

/// Calls `visit` with every primitive slot (an index into `primitive_indices`) of the
/// leaves of `bvh` whose boxes pass `keep`, descending only into boxes that pass it, nearer
/// children first along `direction`: the region queries (snapping) on obvhs's CwBvh, whose
/// own traversals test rays only.
pub(crate) fn traverse_boxes(
    bvh: &CwBvh,
    direction: Vec3A,
    mut keep: impl FnMut(&BvhAabb) -> bool,
    mut visit: impl FnMut(usize),
) {
    use glam::UVec2;
    use obvhs::cwbvh::node::extract_byte64;
    if bvh.nodes.is_empty() {
        return;
    }
    // The root's own box first: obvhs's traversal starts inside it.
    if !keep(&bvh.nodes[0].aabb()) {
        return;
    }
    let mut state = bvh.new_traversal(direction);
    let mut node;
    obvhs::traverse!(
        bvh,
        node,
        state,
        {
            let (child_bits8, bit_index8) = node.get_child_and_index_bits(state.oct_inv4);
            let mut mask = 0u32;
            for child in 0..8 {
                if !node.is_child_empty(child) && keep(&node.child_aabb(child)) {
                    mask |= extract_byte64(child_bits8, child) << extract_byte64(bit_index8, child);
                }
            }
            mask
        },
        {
            visit(state.primitive_id as usize);
        }
    );
}

/// The nodes a change of `primitives` makes stale: the leaves' nodes holding them and all
/// their ancestors, children before parents (decreasing index), for
/// [`refit_cwbvh_nodes`].
pub(crate) fn stale_nodes(bvh: &CwBvh, changed: impl Fn(u32) -> bool) -> Vec<u32> {
    let parents = bvh.compute_parents();
    let mut stale = vec![false; bvh.nodes.len()];
    for (index, node) in bvh.nodes.iter().enumerate() {
        let holds_changed = (0..8).any(|child| {
            if node.is_child_empty(child) || !node.is_leaf(child) {
                return false;
            }
            let (start, count) = node.child_primitives(child);
            (start..start + count).any(|k| changed(bvh.primitive_indices[k as usize]))
        });
        if holds_changed {
            let mut current = index;
            while !stale[current] {
                stale[current] = true;
                if current == 0 {
                    break;
                }
                current = parents[current] as usize;
            }
        }
    }
    (0..bvh.nodes.len() as u32)
        .rev()
        .filter(|&i| stale[i as usize])
        .collect()
}

/// Refits the listed nodes (children before parents, as [`stale_nodes`] lists them) to
/// new primitive boxes (`primitive_box(i)` for primitive `i`), keeping the tree: each
/// node's box and quantised child boxes are recomputed as obvhs's conversion quantises
/// them (child boxes rounded outwards, so the tree still bounds every primitive); a child
/// node not listed keeps its box (the union of its quantised child boxes, which bounds
/// it). `false` (and the BVH to be rebuilt) when a box is not finite or too large to
/// build safely. A refitted tree's quality drops as primitives move away from where it
/// was built for ([`cwbvh_area`] tells).
pub(crate) fn refit_cwbvh_nodes(
    bvh: &mut CwBvh,
    order: &[u32],
    primitive_box: impl Fn(u32) -> BvhAabb,
) -> bool {
    const SCALE: f32 = 255.0;
    let mut refitted: std::collections::HashMap<u32, BvhAabb> =
        std::collections::HashMap::with_capacity(order.len());
    let in_range = |v: Vec3A| v.is_finite() && v.abs().max_element() <= MAX_BVH_COORDINATE;
    for &index in order {
        let Some(&node) = bvh.nodes.get(index as usize) else {
            return false;
        };
        let mut child_boxes = [BvhAabb::INVALID; 8];
        for (child, slot) in child_boxes.iter_mut().enumerate() {
            if node.is_child_empty(child) {
                continue;
            }
            if node.is_leaf(child) {
                let (start, count) = node.child_primitives(child);
                for k in start..start + count {
                    *slot = slot.union(&primitive_box(bvh.primitive_indices[k as usize]));
                }
            } else {
                let child_index = node.child_node_index(child);
                if child_index <= index || child_index as usize >= bvh.nodes.len() {
                    return false;
                }
                *slot = match refitted.get(&child_index) {
                    Some(b) => *b,
                    None => {
                        let kept = &bvh.nodes[child_index as usize];
                        (0..8)
                            .filter(|&c| !kept.is_child_empty(c))
                            .fold(BvhAabb::INVALID, |acc, c| acc.union(&kept.child_aabb(c)))
                    }
                };
            }
        }
        let total = child_boxes
            .iter()
            .fold(BvhAabb::INVALID, |acc, b| acc.union(b));
        if !(in_range(total.min) && in_range(total.max)) {
            return false;
        }
        let extent = ((total.max - total.min).max(Vec3A::splat(1e-20)) / SCALE)
            .log2()
            .ceil()
            .exp2();
        let reciprocal = 1.0 / extent;
        let mut updated = node;
        updated.p = total.min.into();
        updated.e = [extent.x, extent.y, extent.z].map(|c| (c.to_bits() >> 23) as u8);
        for (child, b) in child_boxes.iter().enumerate() {
            if node.is_child_empty(child) {
                continue;
            }
            let low = ((b.min - total.min) * reciprocal)
                .floor()
                .clamp(Vec3A::ZERO, Vec3A::splat(SCALE));
            let high = ((b.max - total.min) * reciprocal)
                .ceil()
                .clamp(Vec3A::ZERO, Vec3A::splat(SCALE));
            updated.child_min_x[child] = low.x as u8;
            updated.child_min_y[child] = low.y as u8;
            updated.child_min_z[child] = low.z as u8;
            updated.child_max_x[child] = high.x as u8;
            updated.child_max_y[child] = high.y as u8;
            updated.child_max_z[child] = high.z as u8;
        }
        bvh.nodes[index as usize] = updated;
        refitted.insert(index, total);
    }
    if let Some(root) = refitted.get(&0) {
        bvh.total_aabb = *root;
    }
    bvh.exact_node_aabbs = None;
    true
}

/// The summed surface area of every child box of `bvh`: the surface area heuristic's
/// measure of a tree's quality for fixed contents (smaller is better), to tell when a
/// refitted tree has become worse than a rebuilt one would be.
pub(crate) fn cwbvh_area(bvh: &CwBvh) -> f64 {
    bvh.nodes
        .iter()
        .map(|node| {
            (0..8)
                .filter(|&c| !node.is_child_empty(c))
                .map(|c| f64::from(node.child_aabb(c).surface_area()))
                .sum::<f64>()
        })
        .sum()
}

/// A BVH over boxes for region queries, built with the guards of the mesh BVHs: when
/// obvhs cannot build one safely (non-finite or huge boxes, thousands of equal centres),
/// every box is tested instead. obvhs's binary PLOC tree is collapsed to four children
/// per node, whose boxes a query tests together. What other crates (riss-drawing's
/// occluder search) use, so that the tree and its pitfalls stay in one place.
#[derive(Clone)]
pub struct BoxTree {
    boxes: Vec<BvhAabb>,
    tree: Option<WideTree>,
}

/// A binary tree collapsed to four children per node, their boxes side by side so that
/// a query tests all four at once.
#[derive(Clone)]
struct WideTree {
    nodes: Vec<WideNode>,
    /// The binary tree's leaves of several items: (first, count) into `items`.
    leaves: Vec<(u32, u32)>,
    /// The items in leaf order (the binary tree's primitive indices).
    items: Vec<u32>,
}

/// Four children: their boxes (per axis, per child) and what each is: [`WideTree`] node
/// `k`, or `LEAF_ITEM | item`, or `LEAF_RANGE | leaf`; empty children have NaN boxes,
/// which no test passes.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct WideNode {
    min: [[f32; 4]; 3],
    max: [[f32; 4]; 3],
    child: [u32; 4],
}

/// A child of a [`WideNode`] that is one item (its box is the item's).
const LEAF_ITEM: u32 = 1 << 31;
/// A child of a [`WideNode`] that is a leaf of several items (`WideTree::leaves`).
const LEAF_RANGE: u32 = 1 << 30;
/// What remains of a child's word once its kind is taken off.
const CHILD_INDEX: u32 = LEAF_RANGE - 1;

impl WideTree {
    /// Collapses `bvh` (binary, its root at node 0), or `None` where its indices do not
    /// fit the children's 30 bits.
    fn collapse(mut bvh: obvhs::bvh2::Bvh2) -> Option<Self> {
        if bvh.nodes.is_empty()
            || bvh.nodes.len() > CHILD_INDEX as usize
            || bvh.primitive_indices.len() > CHILD_INDEX as usize
        {
            return None;
        }
        let mut tree = Self {
            nodes: Vec::with_capacity(bvh.nodes.len() / 3 + 1),
            leaves: Vec::new(),
            // Moved, not copied: the binary tree is dropped after its collapse.
            items: std::mem::take(&mut bvh.primitive_indices),
        };
        // (binary node, wide node it becomes), a wide node for every binary node kept
        // inner; the root is one, even when it is a leaf (a node with one child).
        let mut pending = vec![(0u32, 0u32)];
        tree.nodes.push(WideNode::EMPTY);
        while let Some((binary, wide)) = pending.pop() {
            let root = &bvh.nodes[binary as usize];
            // The binary node's children, the largest inner one opened while room is left.
            let (mut children, mut count) = if root.is_leaf() {
                ([binary, 0, 0, 0], 1)
            } else {
                ([root.first_index, root.first_index + 1, 0, 0], 2)
            };
            // Each child's half area, or None for a leaf (read once per child).
            let opening = |c: u32| {
                let node = &bvh.nodes[c as usize];
                (!node.is_leaf()).then(|| node.aabb().half_area())
            };
            let mut areas = [None; 4];
            for k in 0..count {
                areas[k] = opening(children[k]);
            }
            while count < 4 {
                let mut widest: Option<(usize, f32)> = None;
                for (k, area) in areas[..count].iter().enumerate() {
                    if let Some(area) = *area
                        && widest.is_none_or(|(_, w)| area > w)
                    {
                        widest = Some((k, area));
                    }
                }
                let Some((k, _)) = widest else { break };
                let opened = bvh.nodes[children[k] as usize].first_index;
                (children[k], children[count]) = (opened, opened + 1);
                (areas[k], areas[count]) = (opening(opened), opening(opened + 1));
                count += 1;
            }
            let mut node = WideNode::EMPTY;
            for (k, &c) in children[..count].iter().enumerate() {
                let child = &bvh.nodes[c as usize];
                let aabb = child.aabb();
                for axis in 0..3 {
                    node.min[axis][k] = aabb.min[axis];
                    node.max[axis][k] = aabb.max[axis];
                }
                node.child[k] = if !child.is_leaf() {
                    let index = tree.nodes.len() as u32;
                    tree.nodes.push(WideNode::EMPTY);
                    pending.push((c, index));
                    index
                } else if child.prim_count == 1 {
                    LEAF_ITEM | child.first_index
                } else {
                    tree.leaves.push((child.first_index, child.prim_count));
                    LEAF_RANGE | (tree.leaves.len() as u32 - 1)
                };
            }
            tree.nodes[wide as usize] = node;
        }
        (tree.leaves.len() <= CHILD_INDEX as usize).then_some(tree)
    }

    /// Calls `visit` with every item of the tree's leaves whose box overlaps `query`
    /// (`boxes`: the items' boxes, for leaves of several).
    fn query(&self, boxes: &[BvhAabb], query: &BvhAabb, visit: &mut impl FnMut(usize)) {
        let (lo, hi) = (query.min.to_array(), query.max.to_array());
        let mut stack = QueryStack::default();
        stack.push(0);
        while let Some(index) = stack.pop() {
            let node = &self.nodes[index as usize];
            // All four children at once (no early exit, so that the tests vectorise).
            let mut hit = [true; 4];
            for axis in 0..3 {
                for (k, hit) in hit.iter_mut().enumerate() {
                    *hit &= (node.min[axis][k] <= hi[axis]) & (node.max[axis][k] >= lo[axis]);
                }
            }
            for (&hit, &child) in hit.iter().zip(&node.child) {
                if !hit {
                    continue;
                }
                if child & LEAF_ITEM != 0 {
                    // A one-item leaf's box is the item's, just tested the same way.
                    visit(self.items[(child & !LEAF_ITEM) as usize] as usize);
                } else if child & LEAF_RANGE != 0 {
                    let (first, count) = self.leaves[(child & CHILD_INDEX) as usize];
                    for &item in &self.items[first as usize..(first + count) as usize] {
                        if aabbs_overlap(&boxes[item as usize], query) {
                            visit(item as usize);
                        }
                    }
                } else {
                    stack.push(child);
                }
            }
        }
    }
}

/// A query's stack of nodes to visit: in place while it is shallow (no allocation for a
/// query of a sound tree), on the heap beyond.
struct QueryStack {
    shallow: [u32; 64],
    len: usize,
    deep: Vec<u32>,
}

impl Default for QueryStack {
    fn default() -> Self {
        Self {
            shallow: [0; 64],
            len: 0,
            deep: Vec::new(),
        }
    }
}

impl QueryStack {
    #[inline]
    fn push(&mut self, node: u32) {
        if self.len < self.shallow.len() {
            self.shallow[self.len] = node;
            self.len += 1;
        } else {
            self.deep.push(node);
        }
    }

    /// The node pushed last (the deep part holds the later pushes).
    #[inline]
    fn pop(&mut self) -> Option<u32> {
        if let Some(node) = self.deep.pop() {
            return Some(node);
        }
        self.len = self.len.checked_sub(1)?;
        Some(self.shallow[self.len])
    }
}

impl WideNode {
    /// A node without children.
    const EMPTY: Self = Self {
        min: [[f32::NAN; 4]; 3],
        max: [[f32::NAN; 4]; 3],
        child: [0; 4],
    };
}

impl std::fmt::Debug for BoxTree {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BoxTree")
            .field("boxes", &self.boxes.len())
            .field("tree", &self.tree.is_some())
            .finish()
    }
}

impl BoxTree {
    /// Builds the tree over `boxes` (`[min, max]` each); box `i` is item `i`. Boxes that
    /// are not finite are never found.
    pub fn new<I>(boxes: I) -> Self
    where
        I: IntoParallelIterator<Item = [DVec3; 2]>,
        I::Iter: IndexedParallelIterator,
    {
        let boxes: Vec<BvhAabb> = boxes
            .into_par_iter()
            .with_min_len(PARALLEL_BOXES)
            .map(|[min, max]| {
                let lo = min.as_vec3();
                let hi = max.as_vec3();
                // Round outwards so that the f32 box holds the f64 one.
                let down = |v: f32| if v.is_finite() { v.next_down() } else { v };
                let up = |v: f32| if v.is_finite() { v.next_up() } else { v };
                BvhAabb::new(
                    Vec3A::new(down(lo.x), down(lo.y), down(lo.z)),
                    Vec3A::new(up(hi.x), up(hi.y), up(hi.z)),
                )
            })
            .collect();
        let tree = (boxes.len() > 8 && bvh_build_is_safe(&boxes))
            .then(|| {
                // No reinsertion pass: region queries gain little from it, and a drawing
                // builds a tree per view.
                let bvh = PlocBuilder::with_capacity(boxes.len()).build(
                    PlocSearchDistance::Minimum,
                    &boxes,
                    (0..boxes.len() as u32).collect(),
                    SortPrecision::U64,
                    1,
                );
                WideTree::collapse(bvh)
            })
            .flatten();
        Self { boxes, tree }
    }

    /// Number of boxes.
    pub fn len(&self) -> usize {
        self.boxes.len()
    }

    /// Whether there are no boxes.
    pub fn is_empty(&self) -> bool {
        self.boxes.is_empty()
    }

    /// The f32 box the tree keeps for `item` (the one given, rounded outwards).
    #[inline]
    pub fn item_box(&self, item: usize) -> [Vec3; 2] {
        let b = &self.boxes[item];
        [b.min.into(), b.max.into()]
    }

    /// The f32 box that [`BoxTree::query`] tests the items' boxes against for `[min,
    /// max]` (rounded outwards): an item is found where [`boxes_overlap`] holds for the
    /// two.
    #[inline]
    pub fn query_box(min: DVec3, max: DVec3) -> [Vec3; 2] {
        let (lo, hi) = (min.as_vec3(), max.as_vec3());
        [
            Vec3::new(lo.x.next_down(), lo.y.next_down(), lo.z.next_down()),
            Vec3::new(hi.x.next_up(), hi.y.next_up(), hi.z.next_up()),
        ]
    }

    /// Calls `visit` with every item whose box overlaps `[min, max]` (touching counts), in
    /// no particular order; each once.
    pub fn query(&self, min: DVec3, max: DVec3, mut visit: impl FnMut(usize)) {
        let [lo, hi] = Self::query_box(min, max);
        let query = BvhAabb::new(lo.into(), hi.into());
        let Some(tree) = &self.tree else {
            for (i, b) in self.boxes.iter().enumerate() {
                if aabbs_overlap(b, &query) {
                    visit(i);
                }
            }
            return;
        };
        tree.query(&self.boxes, &query, &mut visit);
    }
}

/// Whether item box `b` overlaps `query` (touching counts): [`boxes_overlap`] on the
/// tree's own box type.
#[inline]
fn aabbs_overlap(b: &BvhAabb, query: &BvhAabb) -> bool {
    b.min.cmple(query.max).all() && b.max.cmpge(query.min).all()
}

/// Whether two `[min, max]` boxes overlap (touching counts): the test of
/// [`BoxTree::query`], for filtering its finds for a smaller box the same way.
#[inline]
pub fn boxes_overlap(a: &[Vec3; 2], b: &[Vec3; 2]) -> bool {
    a[0].cmple(b[1]).all() && a[1].cmpge(b[0]).all()
}

#[cfg(test)]
mod tests {
    use glam::DVec3;
    use rayon::prelude::*;

    use super::{BoxTree, boxes_overlap};

    /// Items `query` finds, sorted, and those the brute force over every box finds.
    fn found_and_expected(tree: &BoxTree, min: DVec3, max: DVec3) -> (Vec<usize>, Vec<usize>) {
        let mut found = Vec::new();
        tree.query(min, max, |i| found.push(i));
        found.sort_unstable();
        let query = BoxTree::query_box(min, max);
        let expected = (0..tree.len())
            .filter(|&i| boxes_overlap(&tree.item_box(i), &query))
            .collect();
        (found, expected)
    }

    #[test]
    fn queries_find_every_overlapping_box_once() {
        let mut random = crate::test_random::TestRandom::new(99);
        let mut unit = || random.unit();
        // Small, long, flat and repeated boxes, enough of them for a deep tree.
        let mut boxes = Vec::new();
        for k in 0..20_000 {
            let corner = DVec3::new(unit(), unit(), unit()) * 100.0;
            let size = match k % 4 {
                0 => DVec3::new(unit(), unit(), unit()),
                1 => DVec3::new(30.0 * unit(), 0.01, 0.01),
                2 => DVec3::new(unit(), unit(), 0.0),
                _ => DVec3::splat(0.5),
            };
            boxes.push([corner, corner + size]);
            if k % 50 == 0 {
                boxes.push([corner, corner + size]);
            }
        }
        let tree = BoxTree::new(boxes.par_iter().copied());
        assert!(tree.tree.is_some(), "a tree is built for these boxes");
        let mut nonempty = 0;
        for q in 0..300 {
            let corner = DVec3::new(unit(), unit(), unit()) * 100.0;
            let size = DVec3::new(unit(), unit(), unit()) * if q % 3 == 0 { 20.0 } else { 2.0 };
            let (min, max) = match q % 5 {
                // Unbounded in depth, as the occluder queries are.
                0 => (
                    DVec3::new(corner.x, corner.y, f64::NEG_INFINITY),
                    corner + size,
                ),
                // A point.
                1 => (corner, corner),
                _ => (corner, corner + size),
            };
            let (found, expected) = found_and_expected(&tree, min, max);
            assert_eq!(found, expected, "query {q}");
            nonempty += usize::from(!found.is_empty());
        }
        assert!(nonempty > 100, "most queries find something ({nonempty})");
        // Everything, and nothing.
        let all = DVec3::splat(f64::INFINITY);
        let (found, expected) = found_and_expected(&tree, -all, all);
        assert_eq!(found.len(), boxes.len());
        assert_eq!(found, expected);
        let (found, _) = found_and_expected(&tree, DVec3::splat(500.0), DVec3::splat(600.0));
        assert!(found.is_empty());
    }
}
