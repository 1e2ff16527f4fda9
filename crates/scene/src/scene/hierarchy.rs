//! The hierarchy's edits: reparent and move, remove and restore (one subtree, or many
//! with one refresh), and new siblings inserted in bulk.

use std::collections::HashMap;

use glam::DAffine3;

use super::{MeshId, Node, NodeId, RemovedSubtree, Scene};
use crate::{SceneError, Transform};

impl Scene {
    /// Moves a node under `new_parent` (or to the roots), at the end of its children.
    /// With `keep_world`, the local transform is recomputed so that the node stays where
    /// it is in the world (exact unless the new parent's transform has shear relative to
    /// the node, which T * R * S cannot express); without, the local transform is kept and
    /// the node moves with its new parent. Putting a node under itself or a descendant is
    /// [`SceneError::CycleInHierarchy`].
    pub fn reparent(
        &mut self,
        id: NodeId,
        new_parent: Option<NodeId>,
        keep_world: bool,
    ) -> Result<(), SceneError> {
        let node = self.get(id)?;
        let world = node.world_from_local;
        let old_parent = node.parent;
        self.check_new_parent(id, new_parent)?;
        self.detach(id)?;
        match new_parent {
            Some(p) => self.node_mut(p)?.children.push(id),
            None => self.roots.push(id),
        }
        self.node_mut(id)?.parent = new_parent;
        if keep_world {
            let parent_world = match new_parent {
                Some(p) => self.get(p)?.world_from_local,
                None => DAffine3::IDENTITY,
            };
            let local = parent_world.inverse() * world;
            let transform = Transform::from_affine(&local);
            if transform.is_finite() {
                self.node_mut(id)?.local = transform;
            }
        }
        self.refresh_subtree(id);
        if let Some(p) = old_parent {
            self.refresh_ancestors(p);
        }
        self.rebuild_top_level();
        Ok(())
    }

    /// Checks that `new_parent` (when given) is a live node that `id` may move under:
    /// not `id` itself or one of its descendants, which would make a cycle.
    pub(super) fn check_new_parent(
        &self,
        id: NodeId,
        new_parent: Option<NodeId>,
    ) -> Result<(), SceneError> {
        if let Some(p) = new_parent {
            self.get(p)?;
            if self.is_ancestor_or_self(id, p) {
                return Err(SceneError::CycleInHierarchy {
                    node: id.0,
                    new_parent: p.0,
                });
            }
        }
        Ok(())
    }

    pub(super) fn detach(&mut self, id: NodeId) -> Result<(), SceneError> {
        match self.get(id)?.parent {
            Some(p) => self.node_mut(p)?.children.retain(|&c| c != id),
            None => self.roots.retain(|&c| c != id),
        }
        Ok(())
    }

    /// Deletes a node and its subtree. The ids are never given to another node, and the
    /// returned [`RemovedSubtree`] can put the nodes back exactly ([`Scene::restore`]),
    /// which is how the editor undoes a delete.
    pub fn remove(&mut self, id: NodeId) -> Result<RemovedSubtree, SceneError> {
        let parent = self.get(id)?.parent;
        let index = self.child_index(id).unwrap_or(0);
        self.detach(id)?;
        let nodes = self.take_subtree(id);
        if let Some(p) = parent {
            self.refresh_ancestors(p);
        }
        self.rebuild_top_level();
        Ok(RemovedSubtree {
            root: id,
            parent,
            index,
            nodes,
        })
    }

    /// Takes `id` and its descendants out of the arena (parents first); the caller has
    /// detached `id` from its siblings.
    pub(super) fn take_subtree(&mut self, id: NodeId) -> Vec<(NodeId, Node)> {
        let mut nodes = Vec::new();
        let mut stack = vec![id];
        while let Some(current) = stack.pop() {
            if let Some(node) = self
                .nodes
                .get_mut(current.0 as usize)
                .and_then(Option::take)
            {
                stack.extend(node.children.iter().rev());
                nodes.push((current, node));
            }
        }
        nodes
    }

    /// Puts a removed subtree back where it was: same ids, same place among its
    /// siblings, same transforms. Fails if its parent no longer exists.
    pub fn restore(&mut self, removed: RemovedSubtree) -> Result<(), SceneError> {
        let RemovedSubtree {
            root,
            parent,
            index,
            nodes,
        } = removed;
        if let Some(p) = parent {
            self.get(p)?;
        }
        // Check every slot first, so that a refused restore changes nothing.
        if let Some((id, _)) = nodes
            .iter()
            .find(|(id, _)| !matches!(self.nodes.get(id.0 as usize), Some(None)))
        {
            return Err(SceneError::NoSuchNode(id.0));
        }
        for (id, node) in nodes {
            self.nodes[id.0 as usize] = Some(node);
        }
        let siblings = match parent {
            Some(p) => &mut self.node_mut(p)?.children,
            None => &mut self.roots,
        };
        siblings.insert(index.min(siblings.len()), root);
        self.refresh_subtree(root);
        Ok(())
    }

    /// The node's position among its siblings (its parent's children, or the roots).
    pub fn child_index(&self, id: NodeId) -> Option<usize> {
        let siblings = match self.node(id)?.parent {
            Some(p) => &self.node(p)?.children,
            None => &self.roots,
        };
        siblings.iter().position(|&c| c == id)
    }

    /// Moves a node under `new_parent` (or to the roots) at position `index` among its
    /// new siblings (clamped; `None` appends), with the given local transform. The
    /// low-level form of [`Scene::reparent`] that undo uses to restore an exact state.
    pub fn move_node(
        &mut self,
        id: NodeId,
        new_parent: Option<NodeId>,
        index: Option<usize>,
        local: Transform,
    ) -> Result<(), SceneError> {
        self.get(id)?;
        if !local.is_finite() {
            return Err(SceneError::NonFiniteTransform(id.0));
        }
        self.check_new_parent(id, new_parent)?;
        let old_parent = self.get(id)?.parent;
        self.detach(id)?;
        let siblings = match new_parent {
            Some(p) => &mut self.node_mut(p)?.children,
            None => &mut self.roots,
        };
        let at = index.unwrap_or(siblings.len()).min(siblings.len());
        siblings.insert(at, id);
        let node = self.node_mut(id)?;
        node.parent = new_parent;
        node.local = local;
        self.refresh_subtree(id);
        if let Some(p) = old_parent {
            self.refresh_ancestors(p);
        }
        self.rebuild_top_level();
        Ok(())
    }

    /// Inserts new nodes right after `sibling` among its siblings, in the order given,
    /// each with `sibling`'s parent, local transform and visibility, a name and a mesh
    /// (separate, duplicate). One refresh for all of them, however many.
    pub fn insert_siblings_after(
        &mut self,
        sibling: NodeId,
        pieces: Vec<(String, Option<MeshId>)>,
    ) -> Result<Vec<NodeId>, SceneError> {
        let node = self.get(sibling)?;
        let (parent, local, visible) = (node.parent, node.local, node.visible);
        if let Some((_, Some(m))) = pieces
            .iter()
            .find(|(_, m)| m.is_some_and(|m| m.0 as usize >= self.meshes.len()))
        {
            return Err(SceneError::NoSuchMesh(m.0));
        }
        let at = self.child_index(sibling).unwrap_or(0) + 1;
        let mut ids = Vec::with_capacity(pieces.len());
        for (name, mesh) in pieces {
            let id = NodeId(self.nodes.len() as u32);
            self.nodes
                .push(Some(Node::fresh(name, parent, local, mesh, visible)));
            ids.push(id);
        }
        let siblings = match parent {
            Some(p) => &mut self.node_mut(p)?.children,
            None => &mut self.roots,
        };
        let at = at.min(siblings.len());
        siblings.splice(at..at, ids.iter().copied());
        for &id in &ids {
            self.recompute_world(id);
        }
        if let Some(p) = parent {
            self.refresh_ancestors(p);
        }
        self.rebuild_top_level();
        Ok(ids)
    }

    /// Removes several nodes with their subtrees, with one refresh for all (undoing a
    /// separate into 100,000 parts must not rebuild the top level 100,000 times). Each
    /// returned subtree remembers its position in its sibling list as it was before the
    /// call, so [`Scene::restore_many`] puts them all back exactly. Ids that are not live,
    /// or lie under another listed id, are refused before anything changes.
    pub fn remove_many(&mut self, ids: &[NodeId]) -> Result<Vec<RemovedSubtree>, SceneError> {
        let listed: std::collections::HashSet<NodeId> = ids.iter().copied().collect();
        for &id in ids {
            let mut above = self.get(id)?.parent;
            while let Some(p) = above {
                if listed.contains(&p) {
                    return Err(SceneError::NoSuchNode(id.0));
                }
                above = self.node(p).and_then(|n| n.parent);
            }
        }
        if listed.len() != ids.len() {
            return Err(SceneError::NoSuchNode(
                ids.iter()
                    .find(|id| ids.iter().filter(|o| o == id).count() > 1)
                    .map_or(0, |id| id.0),
            ));
        }
        // Positions in each sibling list before anything is detached.
        let mut removed = Vec::with_capacity(ids.len());
        let mut parents = std::collections::HashSet::new();
        for &id in ids {
            let parent = self.get(id)?.parent;
            let index = self.child_index(id).unwrap_or(0);
            parents.insert(parent);
            removed.push(RemovedSubtree {
                root: id,
                parent,
                index,
                nodes: Vec::new(),
            });
        }
        for parent in &parents {
            match parent {
                Some(p) => self.node_mut(*p)?.children.retain(|c| !listed.contains(c)),
                None => self.roots.retain(|c| !listed.contains(c)),
            }
        }
        for subtree in &mut removed {
            subtree.nodes = self.take_subtree(subtree.root);
        }
        for p in parents.into_iter().flatten() {
            self.refresh_ancestors(p);
        }
        self.rebuild_top_level();
        Ok(removed)
    }

    /// Puts back what [`Scene::remove_many`] removed: same ids, same positions among
    /// their siblings, one refresh. Refused, changing nothing, when a parent is gone or a
    /// slot is taken.
    pub fn restore_many(&mut self, removed: Vec<RemovedSubtree>) -> Result<(), SceneError> {
        for subtree in &removed {
            if let Some(p) = subtree.parent {
                self.get(p)?;
            }
            if let Some((id, _)) = subtree
                .nodes
                .iter()
                .find(|(id, _)| !matches!(self.nodes.get(id.0 as usize), Some(None)))
            {
                return Err(SceneError::NoSuchNode(id.0));
            }
        }
        let mut by_parent: HashMap<Option<NodeId>, Vec<(usize, NodeId)>> = HashMap::new();
        let mut roots = Vec::with_capacity(removed.len());
        for subtree in removed {
            by_parent
                .entry(subtree.parent)
                .or_default()
                .push((subtree.index, subtree.root));
            roots.push(subtree.root);
            for (id, node) in subtree.nodes {
                self.nodes[id.0 as usize] = Some(node);
            }
        }
        for (parent, mut back) in by_parent {
            back.sort_unstable();
            let siblings = match parent {
                Some(p) => &mut self.node_mut(p)?.children,
                None => &mut self.roots,
            };
            // Merge: each restored node takes its old position; the others fill the rest
            // in their order.
            let staying = std::mem::take(siblings);
            let mut staying = staying.into_iter();
            let mut merged = Vec::with_capacity(staying.len() + back.len());
            for (index, id) in back {
                while merged.len() < index {
                    match staying.next() {
                        Some(s) => merged.push(s),
                        None => break,
                    }
                }
                merged.push(id);
            }
            merged.extend(staying);
            *siblings = merged;
        }
        let mut parents = std::collections::HashSet::new();
        for &root in &roots {
            self.recompute_world(root);
            parents.insert(self.node(root).and_then(|n| n.parent));
        }
        for p in parents.into_iter().flatten() {
            self.refresh_ancestors(p);
        }
        self.rebuild_top_level();
        Ok(())
    }
}
