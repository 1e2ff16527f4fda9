//! Keeping the cached world data current: world transforms, visibility and boxes of a
//! subtree, its ancestors' subtree boxes, and the top-level BVH over the pickable nodes.

use glam::{DAffine3, DVec3, Vec3A};
use obvhs::aabb::Aabb as BvhAabb;
use riss_math::DAabb;

use super::{Node, NodeId, PickEntry, Scene, TOP_LEVEL_BRUTE_FORCE, TopLevel};
use crate::bvh::{build_cwbvh, cwbvh_area, refit_cwbvh_nodes, stale_nodes};

impl Scene {
    /// Recomputes world transforms, visibility and boxes of `id`'s subtree (parents
    /// first, iteratively), then the subtree boxes of its ancestors, then the top level.
    pub(super) fn refresh_subtree(&mut self, id: NodeId) {
        let changed = self.recompute_world(id);
        if let Some(parent) = self.node(id).and_then(|n| n.parent) {
            self.refresh_ancestors(parent);
        }
        self.update_top_level(&changed);
    }

    /// Recomputes world data below (and including) `id`; no ancestors, no top level.
    /// Returns the nodes recomputed.
    pub(super) fn recompute_world(&mut self, id: NodeId) -> Vec<NodeId> {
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
        order
    }

    fn recompute_subtree_box(&mut self, id: NodeId) {
        let Some(node) = self.node(id) else { return };
        let own_visible = if node.effectively_visible {
            node.world_aabb
        } else {
            DAabb::EMPTY
        };
        let (subtree, visible) = node
            .children
            .iter()
            .filter_map(|&c| self.node(c))
            .fold((node.world_aabb, own_visible), |(b, v), c| {
                (b.union(&c.subtree_aabb), v.union(&c.visible_subtree_aabb))
            });
        if let Some(node) = self.nodes[id.0 as usize].as_mut() {
            node.subtree_aabb = subtree;
            node.visible_subtree_aabb = visible;
        }
    }

    /// The union of the roots' shown subtree boxes, cached as the scene's visible box.
    fn recompute_visible_box(&mut self) {
        self.visible_box = self
            .roots
            .iter()
            .filter_map(|&r| self.node(r))
            .fold(DAabb::EMPTY, |b, n| b.union(&n.visible_subtree_aabb));
    }

    /// Brings the top level up to date after the world data of `changed` moved: refits
    /// the BVH over their new boxes when the set of pickable nodes is the same and the
    /// refitted tree stays within 1.25 times the box area it was built with; rebuilds
    /// otherwise. The visible box is refreshed either way.
    pub(super) fn update_top_level(&mut self, changed: &[NodeId]) {
        if !self.refit_top_level(changed) {
            self.rebuild_top_level();
        } else {
            self.recompute_visible_box();
        }
    }

    /// The refit of [`Scene::update_top_level`]; `false` when a rebuild is needed.
    fn refit_top_level(&mut self, changed: &[NodeId]) -> bool {
        let top = &self.top_level;
        if top.bvh.is_none() {
            return false;
        }
        // The BVH's primitives are the pickable nodes in id order.
        let mut primitives = Vec::with_capacity(changed.len());
        for &id in changed {
            let Some(node) = self.node(id) else {
                return false;
            };
            match (top.nodes.binary_search(&id), self.is_pickable(node)) {
                (Ok(index), true) => primitives.push(index as u32),
                (Err(_), false) => {}
                // A node became pickable or stopped being so.
                _ => return false,
            }
        }
        if primitives.is_empty() {
            return true;
        }
        // Their transforms (or meshes' boxes) moved: their entries too.
        for &p in &primitives {
            let id = self.top_level.nodes[p as usize];
            match self.pick_entry(id) {
                Some(entry) => self.top_level.entries[p as usize] = entry,
                None => return false,
            }
        }
        let top = &self.top_level;
        let Some(bvh) = &top.bvh else {
            return false;
        };
        primitives.sort_unstable();
        let stale = stale_nodes(bvh, |p| primitives.binary_search(&p).is_ok());
        // Refitted in place: a refit that fails or grows the tree too much is followed by
        // a rebuild, which replaces it.
        let (origin, padding, built_area) = (top.origin, top.padding, top.built_area);
        let Some(mut bvh) = self.top_level.bvh.take() else {
            return false;
        };
        let nodes = &self.top_level.nodes;
        let boxes = |p: u32| self.top_level_box(nodes[p as usize], origin, padding);
        let kept =
            refit_cwbvh_nodes(&mut bvh, &stale, boxes) && cwbvh_area(&bvh) <= 1.25 * built_area;
        self.top_level.bvh = Some(bvh);
        kept
    }

    /// What a pick needs of a pickable node; `None` when it has no mesh or no inverse.
    fn pick_entry(&self, id: NodeId) -> Option<PickEntry> {
        let node = self.node(id)?;
        let local_from_world = node.local_from_world?;
        let mesh = node.mesh?;
        let local_box = self.mesh(mesh)?.local_aabb();
        Some(PickEntry {
            local_from_world,
            identity: local_from_world == DAffine3::IDENTITY,
            mesh: mesh.0,
            local_box,
        })
    }

    /// A pickable node's f32 box for the top-level BVH: relative to `origin`, padded.
    fn top_level_box(&self, id: NodeId, origin: DVec3, padding: f64) -> BvhAabb {
        let b = self.nodes[id.0 as usize].as_ref().expect("live").world_aabb;
        let relative =
            DAabb::new(b.min - origin - padding, b.max - origin + padding).as_aabb_conservative();
        BvhAabb::new(Vec3A::from(relative.min), Vec3A::from(relative.max))
    }

    pub(super) fn refresh_ancestors(&mut self, from: NodeId) {
        let mut current = Some(from);
        while let Some(c) = current {
            self.recompute_subtree_box(c);
            current = self.node(c).and_then(|n| n.parent);
        }
    }

    /// Recomputes every node's world data and rebuilds the top-level BVH from scratch:
    /// what a refresh after bulk construction does (edits keep these current by
    /// themselves, refitting where they can).
    pub fn rebuild_world_data(&mut self) {
        self.refresh_all();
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

    /// Rebuilds the top-level BVH over the world boxes of pickable nodes, and the visible
    /// box.
    pub(super) fn rebuild_top_level(&mut self) {
        self.recompute_visible_box();
        // Pickable nodes have a mesh and an inverse, so each has its entry.
        let (nodes, entries): (Vec<NodeId>, Vec<PickEntry>) = self
            .nodes()
            .filter(|(_, n)| self.is_pickable(n))
            .filter_map(|(id, _)| Some((id, self.pick_entry(id)?)))
            .unzip();
        let bounds = nodes.iter().fold(DAabb::EMPTY, |b, &id| {
            b.union(&self.nodes[id.0 as usize].as_ref().expect("live").world_aabb)
        });
        let origin = if bounds.is_empty() {
            DVec3::ZERO
        } else {
            bounds.center()
        };
        // Pad each f32 box by a small fraction of the scene's size: the f32 ray and the
        // quantised CwBvh boxes round, and the exact test happens per node in f64 anyway.
        let padding = (bounds.size().max_element() * 1e-5).max(1e-6);
        if nodes.len() <= TOP_LEVEL_BRUTE_FORCE {
            self.top_level = TopLevel {
                nodes,
                entries,
                bvh: None,
                origin,
                padding,
                built_area: 0.0,
            };
            return;
        }
        let boxes: Vec<BvhAabb> = nodes
            .iter()
            .map(|&id| self.top_level_box(id, origin, padding))
            .collect();
        let bvh = build_cwbvh(&boxes, 1);
        let built_area = bvh.as_ref().map_or(0.0, cwbvh_area);
        self.top_level = TopLevel {
            nodes,
            entries,
            bvh,
            origin,
            padding,
            built_area,
        };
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
