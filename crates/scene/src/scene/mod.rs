//! The node arena, its cached world transforms and boxes, and the top-level BVH: the
//! types and the arena's basics here; the hierarchy's edits in `hierarchy`, the meshes in
//! `meshes`, and keeping the cached world data current in `refresh`.

use std::sync::Arc;

use glam::{DAffine3, DVec3};
use obvhs::cwbvh::CwBvh;
use riss_math::DAabb;

use crate::{Mesh, SceneError, Transform, import::ImportedScene};

mod hierarchy;
mod meshes;
mod refresh;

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
    /// The subtree's box over its shown nodes only: what the scene's visible box is made
    /// of, kept current with the subtree boxes.
    visible_subtree_aabb: DAabb,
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
            visible_subtree_aabb: DAabb::EMPTY,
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
    /// The pickable nodes, in id order (primitive `i` of the BVH is `nodes[i]`).
    pub(crate) nodes: Vec<NodeId>,
    /// What a pick needs of each of `nodes`, side by side: reading it through the node
    /// and the scene's mesh list costs a cache miss or two per node a ray meets, which on
    /// 10,000 nodes is much of the pick's time.
    pub(crate) entries: Vec<PickEntry>,
    pub(crate) bvh: Option<CwBvh>,
    pub(crate) origin: DVec3,
    /// The padding of the f32 boxes, fixed at the build so that refits match it.
    pub(crate) padding: f64,
    /// The BVH's summed child box area when it was built: a refit that grows it past
    /// 1.25 times rebuilds instead.
    pub(crate) built_area: f64,
}

/// A pickable node as [`TopLevel`] keeps it for picking.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PickEntry {
    /// The node's local_from_world.
    pub(crate) local_from_world: DAffine3,
    /// Whether that is the identity (the ray is used as it is).
    pub(crate) identity: bool,
    /// The node's mesh, as its index in the scene's mesh list.
    pub(crate) mesh: u32,
    /// That mesh's local box: a ray that misses it never reads the mesh.
    pub(crate) local_box: riss_math::Aabb,
}

/// Below this many pickable nodes, the top level is a plain list.
const TOP_LEVEL_BRUTE_FORCE: usize = 8;

/// The scene: a node arena, shared meshes and the top-level BVH. Cloning is cheap for
/// the geometry (meshes are shared), so a snapshot can go to a background thread.
#[derive(Clone)]
pub struct Scene {
    nodes: Vec<Option<Node>>,
    roots: Vec<NodeId>,
    meshes: Vec<Arc<Mesh>>,
    pub(crate) top_level: TopLevel,
    /// The union of the shown nodes' world boxes, kept current by every refresh.
    visible_box: DAabb,
}

impl Default for Scene {
    fn default() -> Self {
        Self {
            nodes: Vec::new(),
            roots: Vec::new(),
            meshes: Vec::new(),
            top_level: TopLevel::default(),
            visible_box: DAabb::EMPTY,
        }
    }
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
        scene.build_deferred_bvhs_in_background();
        Ok(scene)
    }

    /// Builds every mesh BVH that is not built yet, waiting for background builds under
    /// way: for benchmarks and tools that want picking at full speed from the first ray.
    pub fn ensure_bvhs(&self) {
        for mesh in &self.meshes {
            mesh.ensure_bvh();
        }
    }

    /// Starts one background thread that builds the BVHs that big meshes leave for later
    /// (largest first), so that a loaded file can be shown and picked at once: until a
    /// mesh's BVH is done, picks on it test every triangle.
    fn build_deferred_bvhs_in_background(&self) {
        let mut waiting: Vec<Arc<Mesh>> = self
            .meshes
            .iter()
            .filter(|m| !m.is_bvh_ready())
            .cloned()
            .collect();
        if waiting.is_empty() {
            return;
        }
        waiting.sort_by_key(|m| std::cmp::Reverse(m.triangle_count()));
        for mesh in &waiting {
            mesh.mark_bvh_building();
        }
        // The thread holds the meshes weakly: once the scene (and every copy of it) lets
        // a mesh go, as when another file is opened, the thread skips it instead of
        // building a tree no one will use.
        let started = std::thread::Builder::new().name("riss-bvh".into()).spawn({
            let waiting: Vec<std::sync::Weak<Mesh>> = waiting.iter().map(Arc::downgrade).collect();
            move || {
                for mesh in waiting {
                    if let Some(mesh) = mesh.upgrade() {
                        mesh.finish_bvh_building();
                    }
                }
            }
        });
        if started.is_err() {
            // No thread to spare: build here, as without deferral.
            for mesh in waiting {
                mesh.finish_bvh_building();
            }
        }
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
        self.visible_box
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
                + self.top_level.entries.capacity() * size_of::<PickEntry>()
                + self
                    .top_level
                    .bvh
                    .as_ref()
                    .map_or(0, |b| b.nodes.capacity() * 80),
        }
    }
}
