//! Keeping the cached world data current: world transforms, visibility and boxes of a
//! subtree, its ancestors' subtree boxes, and the top-level BVH over the pickable nodes.

use glam::{DAffine3, DVec3, Vec3A};
use obvhs::aabb::Aabb as BvhAabb;
use riss_math::DAabb;

use super::{Node, NodeId, Scene, TOP_LEVEL_BRUTE_FORCE, TopLevel};
use crate::bvh::build_cwbvh;

impl Scene {
    /// Recomputes world transforms, visibility and boxes of `id`'s subtree (parents
    /// first, iteratively), then the subtree boxes of its ancestors, then the top level.
    pub(super) fn refresh_subtree(&mut self, id: NodeId) {
        self.recompute_world(id);
        if let Some(parent) = self.node(id).and_then(|n| n.parent) {
            self.refresh_ancestors(parent);
        }
        self.rebuild_top_level();
    }

    /// Recomputes world data below (and including) `id`; no ancestors, no top level.
    pub(super) fn recompute_world(&mut self, id: NodeId) {
        let mut order = Vec::new();
        let mut stack = vec![id];
        while let Some(current) = stack.pop() {
            let Some(node) = self.node(current) else {
                continue;
            };
            let (parent_world, parent_visible) = match node.parent.and_then(|p| self.node(p)) {
                Some(p) => (p.world_from_local, p.effectively_visible),
                None => (DAffine3::IDENTITY, true),
            };
            let world = parent_world * node.local.to_affine();
            let local_box = self.local_box(node.mesh);
            let children = node.children.clone();
            let node = self.nodes[current.0 as usize].as_mut().expect("live node");
            node.world_from_local = world;
            node.local_from_world = invert(&world);
            node.effectively_visible = parent_visible && node.visible;
            node.world_aabb = local_box.as_daabb().transformed(&world);
            order.push(current);
            stack.extend(children.into_iter().rev());
        }
        // Subtree boxes bottom-up: children were pushed after their parents.
        for &current in order.iter().rev() {
            self.recompute_subtree_box(current);
        }
    }

    fn recompute_subtree_box(&mut self, id: NodeId) {
        let Some(node) = self.node(id) else { return };
        let subtree = node
            .children
            .iter()
            .filter_map(|&c| self.node(c))
            .fold(node.world_aabb, |b, c| b.union(&c.subtree_aabb));
        if let Some(node) = self.nodes[id.0 as usize].as_mut() {
            node.subtree_aabb = subtree;
        }
    }

    pub(super) fn refresh_ancestors(&mut self, from: NodeId) {
        let mut current = Some(from);
        while let Some(c) = current {
            self.recompute_subtree_box(c);
            current = self.node(c).and_then(|n| n.parent);
        }
    }

    /// Recomputes everything (after bulk construction).
    pub(super) fn refresh_all(&mut self) {
        for root in self.roots.clone() {
            self.recompute_world(root);
        }
        self.rebuild_top_level();
    }

    /// Whether a pick may hit this node: shown, with triangles, invertible.
    pub(crate) fn is_pickable(&self, node: &Node) -> bool {
        node.effectively_visible
            && node.local_from_world.is_some()
            && node
                .mesh
                .and_then(|m| self.mesh(m))
                .is_some_and(|m| m.triangle_count() > 0)
            && !node.world_aabb.is_empty()
    }

    /// Rebuilds the top-level BVH over the world boxes of pickable nodes.
    pub(super) fn rebuild_top_level(&mut self) {
        let nodes: Vec<NodeId> = self
            .nodes()
            .filter(|(_, n)| self.is_pickable(n))
            .map(|(id, _)| id)
            .collect();
        let bounds = nodes.iter().fold(DAabb::EMPTY, |b, &id| {
            b.union(&self.nodes[id.0 as usize].as_ref().expect("live").world_aabb)
        });
        let origin = if bounds.is_empty() {
            DVec3::ZERO
        } else {
            bounds.center()
        };
        if nodes.len() <= TOP_LEVEL_BRUTE_FORCE {
            self.top_level = TopLevel {
                nodes,
                bvh: None,
                origin,
            };
            return;
        }
        // Pad each f32 box by a small fraction of the scene's size: the f32 ray and the
        // quantised CwBvh boxes round, and the exact test happens per node in f64 anyway.
        let padding = (bounds.size().max_element() * 1e-5).max(1e-6);
        let boxes: Vec<BvhAabb> = nodes
            .iter()
            .map(|&id| {
                let b = self.nodes[id.0 as usize].as_ref().expect("live").world_aabb;
                let relative = DAabb::new(b.min - origin - padding, b.max - origin + padding)
                    .as_aabb_conservative();
                BvhAabb::new(Vec3A::from(relative.min), Vec3A::from(relative.max))
            })
            .collect();
        let bvh = build_cwbvh(&boxes, 1);
        self.top_level = TopLevel { nodes, bvh, origin };
    }
}

/// The inverse of an affine transform, or `None` when it is singular or not finite.
///
/// Singular is judged relative to the axes' lengths: a zero scale anywhere on the path
/// from the root leaves a determinant of rounding size (~1e-16 of |x||y||z|), not exactly
/// zero, and inverting that would send rays to 1e15.
fn invert(m: &DAffine3) -> Option<DAffine3> {
    let det = m.matrix3.determinant();
    let axes = m.matrix3.x_axis.length() * m.matrix3.y_axis.length() * m.matrix3.z_axis.length();
    if !(det.is_finite() && axes.is_finite() && det.abs() > 1e-10 * axes && axes > 0.0) {
        return None;
    }
    let inverse = m.inverse();
    inverse.is_finite().then_some(inverse)
}
