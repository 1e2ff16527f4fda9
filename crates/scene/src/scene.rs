//! The node arena, its cached world transforms and boxes, and the top-level BVH.

use std::collections::HashMap;
use std::sync::Arc;

use glam::{DAffine3, DVec3, Vec3A};
use obvhs::{aabb::Aabb as BvhAabb, cwbvh::CwBvh};
use riss_math::{Aabb, DAabb};

use crate::bvh::build_cwbvh;
use crate::{Mesh, SceneError, Transform, import::ImportedScene};

/// A node's id. Ids are indices into the scene's arena and are never reused: a deleted
/// node's id stays dead, so an id held by the editor (selection, undo) can never come to
/// name another node.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub(crate) u32);

impl NodeId {
    /// The arena index (also the node's pick id in image-space picking).
    pub fn index(self) -> u32 {
        self.0
    }

    /// The id with this arena index, e.g. decoded from the select buffer. It may name
    /// no live node; [`Scene::node`] tells.
    pub fn from_index(index: u32) -> Self {
        Self(index)
    }
}

impl std::fmt::Display for NodeId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "#{}", self.0)
    }
}

/// A mesh's id within its scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MeshId(pub(crate) u32);

impl MeshId {
    /// The index into the scene's mesh list.
    pub fn index(self) -> u32 {
        self.0
    }
}

/// A node of the hierarchy with its cached world data.
#[derive(Debug, Clone)]
pub struct Node {
    name: String,
    parent: Option<NodeId>,
    children: Vec<NodeId>,
    visible: bool,
    local: Transform,
    mesh: Option<MeshId>,
    world_from_local: DAffine3,
    local_from_world: Option<DAffine3>,
    effectively_visible: bool,
    world_aabb: DAabb,
    subtree_aabb: DAabb,
}

impl Node {
    /// A node not yet placed: its world data are computed by the scene's refresh.
    fn fresh(
        name: String,
        parent: Option<NodeId>,
        local: Transform,
        mesh: Option<MeshId>,
        visible: bool,
    ) -> Self {
        Node {
            name,
            parent,
            children: Vec::new(),
            visible,
            local,
            mesh,
            world_from_local: DAffine3::IDENTITY,
            local_from_world: Some(DAffine3::IDENTITY),
            effectively_visible: visible,
            world_aabb: DAabb::EMPTY,
            subtree_aabb: DAabb::EMPTY,
        }
    }

    /// The node's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The parent, `None` for a root.
    pub fn parent(&self) -> Option<NodeId> {
        self.parent
    }
    /// The children, in order.
    pub fn children(&self) -> &[NodeId] {
        &self.children
    }
    /// The node's own visibility flag.
    pub fn visible(&self) -> bool {
        self.visible
    }
    /// Whether the node is shown: its own flag and every ancestor's are set (hiding a
    /// node hides its subtree, as in three.js and most scene graphs).
    pub fn effectively_visible(&self) -> bool {
        self.effectively_visible
    }
    /// The local transform (parent_from_local).
    pub fn local_transform(&self) -> &Transform {
        &self.local
    }
    /// The mesh this node draws, if any.
    pub fn mesh(&self) -> Option<MeshId> {
        self.mesh
    }
    /// world_from_local, composed in f64 from the root down.
    pub fn world_from_local(&self) -> DAffine3 {
        self.world_from_local
    }
    /// local_from_world; `None` when the world transform cannot be inverted (a zero
    /// scale somewhere on the path), in which case the node cannot be picked.
    pub fn local_from_world(&self) -> Option<DAffine3> {
        self.local_from_world
    }
    /// The box of the node's own mesh in world space (EMPTY without a mesh).
    pub fn world_aabb(&self) -> DAabb {
        self.world_aabb
    }
    /// The box of this node and everything below it, in world space.
    pub fn subtree_aabb(&self) -> DAabb {
        self.subtree_aabb
    }
}

/// Nodes taken out of a scene by [`Scene::remove`], to be put back by [`Scene::restore`].
#[derive(Debug, Clone)]
pub struct RemovedSubtree {
    root: NodeId,
    parent: Option<NodeId>,
    index: usize,
    nodes: Vec<(NodeId, Node)>,
}

impl RemovedSubtree {
    /// The removed node that was the subtree's root.
    pub fn root(&self) -> NodeId {
        self.root
    }

    /// Every removed id, parents first.
    pub fn ids(&self) -> Vec<NodeId> {
        self.nodes.iter().map(|(id, _)| *id).collect()
    }
}

/// Sizes of a scene, for reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SceneStats {
    /// Live nodes.
    pub nodes: usize,
    /// Meshes.
    pub meshes: usize,
    /// Triangles drawn (summed over nodes, so instances count each time).
    pub instanced_triangles: usize,
    /// Triangles stored (summed over meshes).
    pub stored_triangles: usize,
    /// Bytes held by meshes, BVHs and nodes.
    pub heap_bytes: usize,
}

/// The top-level BVH: a CwBvh over the world boxes of pickable nodes, built in
/// coordinates relative to `origin` so that f32 keeps precision far from the world origin.
#[derive(Default, Clone)]
pub(crate) struct TopLevel {
    pub(crate) nodes: Vec<NodeId>,
    pub(crate) bvh: Option<CwBvh>,
    pub(crate) origin: DVec3,
}

/// Below this many pickable nodes, the top level is a plain list.
const TOP_LEVEL_BRUTE_FORCE: usize = 8;

/// The scene: a node arena, shared meshes and the top-level BVH. Cloning is cheap for
/// the geometry (meshes are shared), so a snapshot can go to a background thread.
#[derive(Default, Clone)]
pub struct Scene {
    nodes: Vec<Option<Node>>,
    roots: Vec<NodeId>,
    meshes: Vec<Arc<Mesh>>,
    pub(crate) top_level: TopLevel,
}

impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene")
            .field("stats", &self.stats())
            .finish()
    }
}

impl Scene {
    /// An empty scene.
    pub fn new() -> Self {
        Self::default()
    }

    /// Builds a scene from an import: nodes keep their order, names, transforms, meshes
    /// (shared where the import shares them) and visibility; imported roots stay roots.
    pub fn from_imported(imported: ImportedScene) -> Result<Self, SceneError> {
        let mut scene = Scene::new();
        let mesh_ids = imported
            .meshes
            .into_iter()
            .map(|m| {
                Mesh::new(m.name, m.positions, &m.indices, m.normals, m.color)
                    .map(|mesh| scene.add_mesh(mesh))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut ids: Vec<NodeId> = Vec::with_capacity(imported.nodes.len());
        for node in imported.nodes {
            let parent = match node.parent {
                Some(p) if p < ids.len() => Some(ids[p]),
                Some(p) => {
                    return Err(SceneError::NoSuchNode(p as u32));
                }
                None => None,
            };
            let mesh = match node.mesh {
                Some(m) => Some(*mesh_ids.get(m).ok_or(SceneError::NoSuchMesh(m as u32))?),
                None => None,
            };
            let transform = Transform {
                translation: node.translation,
                rotation: node.rotation,
                scale: node.scale,
            };
            let id = scene.insert_node(parent, node.name, transform, mesh, node.visible)?;
            ids.push(id);
        }
        scene.refresh_all();
        Ok(scene)
    }

    /// Adds a mesh; nodes refer to it by the returned id.
    pub fn add_mesh(&mut self, mesh: Mesh) -> MeshId {
        self.meshes.push(Arc::new(mesh));
        MeshId(self.meshes.len() as u32 - 1)
    }

    /// The mesh with this id.
    pub fn mesh(&self, id: MeshId) -> Option<&Mesh> {
        self.meshes.get(id.0 as usize).map(|m| m.as_ref())
    }

    /// A shared handle to the mesh (for renderers that keep it).
    pub fn mesh_arc(&self, id: MeshId) -> Option<Arc<Mesh>> {
        self.meshes.get(id.0 as usize).cloned()
    }

    /// All meshes with their ids.
    pub fn meshes(&self) -> impl Iterator<Item = (MeshId, &Mesh)> {
        self.meshes
            .iter()
            .enumerate()
            .map(|(i, m)| (MeshId(i as u32), m.as_ref()))
    }

    fn insert_node(
        &mut self,
        parent: Option<NodeId>,
        name: String,
        transform: Transform,
        mesh: Option<MeshId>,
        visible: bool,
    ) -> Result<NodeId, SceneError> {
        let id = NodeId(self.nodes.len() as u32);
        if !transform.is_finite() {
            return Err(SceneError::NonFiniteTransform(id.0));
        }
        if let Some(m) = mesh
            && m.0 as usize >= self.meshes.len()
        {
            return Err(SceneError::NoSuchMesh(m.0));
        }
        match parent {
            Some(p) => self.node_mut(p)?.children.push(id),
            None => self.roots.push(id),
        }
        self.nodes
            .push(Some(Node::fresh(name, parent, transform, mesh, visible)));
        Ok(id)
    }

    /// Adds a node under `parent` (or as a root) and returns its id.
    pub fn add_node(
        &mut self,
        parent: Option<NodeId>,
        name: impl Into<String>,
        transform: Transform,
        mesh: Option<MeshId>,
    ) -> Result<NodeId, SceneError> {
        let id = self.insert_node(parent, name.into(), transform, mesh, true)?;
        // A new node has no children: only its own world data are new, and ancestors and
        // the top level change only if it brings geometry.
        self.recompute_world(id);
        if !self.get(id)?.world_aabb.is_empty() {
            if let Some(p) = parent {
                self.refresh_ancestors(p);
            }
            self.rebuild_top_level();
        }
        Ok(id)
    }

    /// The node with this id, if it is alive.
    pub fn node(&self, id: NodeId) -> Option<&Node> {
        self.nodes.get(id.0 as usize).and_then(Option::as_ref)
    }

    fn node_mut(&mut self, id: NodeId) -> Result<&mut Node, SceneError> {
        self.nodes
            .get_mut(id.0 as usize)
            .and_then(Option::as_mut)
            .ok_or(SceneError::NoSuchNode(id.0))
    }

    fn get(&self, id: NodeId) -> Result<&Node, SceneError> {
        self.node(id).ok_or(SceneError::NoSuchNode(id.0))
    }

    /// Every live node with its id, in id order.
    pub fn nodes(&self) -> impl Iterator<Item = (NodeId, &Node)> {
        self.nodes
            .iter()
            .enumerate()
            .filter_map(|(i, n)| n.as_ref().map(|n| (NodeId(i as u32), n)))
    }

    /// The root nodes, in order.
    pub fn roots(&self) -> &[NodeId] {
        &self.roots
    }

    /// Every live node in depth-first order (parents before children, siblings in
    /// order), with its depth. Iterative, so deep hierarchies do not overflow the stack.
    pub fn depth_first(&self) -> Vec<(NodeId, usize)> {
        let mut order = Vec::with_capacity(self.nodes.len());
        let mut stack: Vec<(NodeId, usize)> = self.roots.iter().rev().map(|&r| (r, 0)).collect();
        while let Some((id, depth)) = stack.pop() {
            order.push((id, depth));
            if let Some(node) = self.node(id) {
                stack.extend(node.children.iter().rev().map(|&c| (c, depth + 1)));
            }
        }
        order
    }

    /// The node's path: names from the root down, joined by `/`.
    pub fn path(&self, id: NodeId) -> Option<String> {
        let mut names = Vec::new();
        let mut current = Some(id);
        while let Some(c) = current {
            let node = self.node(c)?;
            names.push(node.name.as_str());
            current = node.parent;
        }
        names.reverse();
        Some(names.join("/"))
    }

    /// The first node (in depth-first order) whose path is `path`.
    pub fn find_by_path(&self, path: &str) -> Option<NodeId> {
        self.depth_first()
            .into_iter()
            .map(|(id, _)| id)
            .find(|&id| self.path(id).as_deref() == Some(path))
    }

    /// Whether `ancestor` is `node` or lies above it.
    pub fn is_ancestor_or_self(&self, ancestor: NodeId, node: NodeId) -> bool {
        let mut current = Some(node);
        while let Some(c) = current {
            if c == ancestor {
                return true;
            }
            current = self.node(c).and_then(|n| n.parent);
        }
        false
    }

    /// Sets a node's local transform; its subtree's world data follow.
    pub fn set_local_transform(
        &mut self,
        id: NodeId,
        transform: Transform,
    ) -> Result<(), SceneError> {
        if !transform.is_finite() {
            return Err(SceneError::NonFiniteTransform(id.0));
        }
        self.node_mut(id)?.local = transform;
        self.refresh_subtree(id);
        Ok(())
    }

    /// Renames a node.
    pub fn rename(&mut self, id: NodeId, name: impl Into<String>) -> Result<(), SceneError> {
        self.node_mut(id)?.name = name.into();
        Ok(())
    }

    /// Shows or hides a node (and so its subtree).
    pub fn set_visible(&mut self, id: NodeId, visible: bool) -> Result<(), SceneError> {
        self.node_mut(id)?.visible = visible;
        self.refresh_subtree(id);
        Ok(())
    }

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
    fn check_new_parent(&self, id: NodeId, new_parent: Option<NodeId>) -> Result<(), SceneError> {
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

    fn detach(&mut self, id: NodeId) -> Result<(), SceneError> {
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
    fn take_subtree(&mut self, id: NodeId) -> Vec<(NodeId, Node)> {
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

    /// Gives a node another mesh (or none); its box, its ancestors' and the top level
    /// follow.
    pub fn set_node_mesh(&mut self, id: NodeId, mesh: Option<MeshId>) -> Result<(), SceneError> {
        if let Some(m) = mesh
            && m.0 as usize >= self.meshes.len()
        {
            return Err(SceneError::NoSuchMesh(m.0));
        }
        self.node_mut(id)?.mesh = mesh;
        self.refresh_subtree(id);
        Ok(())
    }

    /// Drops the newest mesh when it is `id` and no node draws it (a vertex drag that was
    /// cancelled leaves its working copy so); returns whether it did. Older meshes stay:
    /// ids are indices and undo steps name them.
    pub fn discard_mesh(&mut self, id: MeshId) -> bool {
        let last = self.meshes.len().checked_sub(1);
        if last != Some(id.0 as usize) || !self.mesh_users(id).is_empty() {
            return false;
        }
        self.meshes.pop();
        true
    }

    /// The live nodes that draw `mesh`, in id order.
    pub fn mesh_users(&self, mesh: MeshId) -> Vec<NodeId> {
        self.nodes()
            .filter(|(_, n)| n.mesh == Some(mesh))
            .map(|(id, _)| id)
            .collect()
    }

    /// Changes a mesh in place through `edit` (a vertex drag moving the vertices of a
    /// mesh made for it): a snapshot of the scene taken before keeps the old mesh (it is
    /// copied when shared). The boxes of every node drawing it, their ancestors' and the
    /// top level follow. What `edit` returns is passed on; an error of `edit` must leave
    /// the mesh as it was ([`Mesh::move_vertices`] does).
    pub fn edit_mesh<T>(
        &mut self,
        id: MeshId,
        edit: impl FnOnce(&mut Mesh) -> Result<T, SceneError>,
    ) -> Result<T, SceneError> {
        let mesh = self
            .meshes
            .get_mut(id.0 as usize)
            .ok_or(SceneError::NoSuchMesh(id.0))?;
        let result = edit(Arc::make_mut(mesh))?;
        let users = self.mesh_users(id);
        for &user in &users {
            self.recompute_world(user);
        }
        for &user in &users {
            if let Some(p) = self.node(user).and_then(|n| n.parent) {
                self.refresh_ancestors(p);
            }
        }
        self.rebuild_top_level();
        Ok(result)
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

    /// `count` node names made from `base` that no live node has and that differ from
    /// each other, after Blender: `base` itself when it is free, then `stem.001`,
    /// `stem.002`, ... where `stem` is `base` without a `.NNN` suffix of its own.
    pub fn unique_names(&self, base: &str, count: usize) -> Vec<String> {
        let taken: std::collections::HashSet<&str> =
            self.nodes().map(|(_, n)| n.name.as_str()).collect();
        let stem = match base.rsplit_once('.') {
            Some((stem, digits))
                if digits.len() >= 3 && digits.bytes().all(|b| b.is_ascii_digit()) =>
            {
                stem
            }
            _ => base,
        };
        let mut out = Vec::with_capacity(count);
        if count > 0 && !taken.contains(base) {
            out.push(base.to_owned());
        }
        let mut number = 1u64;
        while out.len() < count {
            let name = format!("{stem}.{number:03}");
            if !taken.contains(name.as_str()) && name != base {
                out.push(name);
            }
            number += 1;
        }
        out
    }

    /// The box of every effectively visible node, in world space (EMPTY for none).
    pub fn visible_world_aabb(&self) -> DAabb {
        self.nodes()
            .filter(|(_, n)| n.effectively_visible)
            .fold(DAabb::EMPTY, |b, (_, n)| b.union(&n.world_aabb))
    }

    /// Node, mesh, triangle and memory counts.
    pub fn stats(&self) -> SceneStats {
        let instanced_triangles = self
            .nodes()
            .filter_map(|(_, n)| n.mesh.and_then(|m| self.mesh(m)))
            .map(Mesh::triangle_count)
            .sum();
        SceneStats {
            nodes: self.nodes().count(),
            meshes: self.meshes.len(),
            instanced_triangles,
            stored_triangles: self.meshes.iter().map(|m| m.triangle_count()).sum(),
            heap_bytes: self.meshes.iter().map(|m| m.heap_bytes()).sum::<usize>()
                + self.nodes.capacity() * size_of::<Option<Node>>()
                + self
                    .top_level
                    .bvh
                    .as_ref()
                    .map_or(0, |b| b.nodes.capacity() * 80),
        }
    }

    fn local_box(&self, mesh: Option<MeshId>) -> Aabb {
        mesh.and_then(|m| self.mesh(m))
            .map_or(Aabb::EMPTY, Mesh::local_aabb)
    }

    /// Recomputes world transforms, visibility and boxes of `id`'s subtree (parents
    /// first, iteratively), then the subtree boxes of its ancestors, then the top level.
    fn refresh_subtree(&mut self, id: NodeId) {
        self.recompute_world(id);
        if let Some(parent) = self.node(id).and_then(|n| n.parent) {
            self.refresh_ancestors(parent);
        }
        self.rebuild_top_level();
    }

    /// Recomputes world data below (and including) `id`; no ancestors, no top level.
    fn recompute_world(&mut self, id: NodeId) {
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

    fn refresh_ancestors(&mut self, from: NodeId) {
        let mut current = Some(from);
        while let Some(c) = current {
            self.recompute_subtree_box(c);
            current = self.node(c).and_then(|n| n.parent);
        }
    }

    /// Recomputes everything (after bulk construction).
    fn refresh_all(&mut self) {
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
    fn rebuild_top_level(&mut self) {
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
