//! The scene's meshes: the shared arena, which node draws which, and meshes changed in
//! place (a vertex drag's working copy) with every node drawing them refreshed.

use std::sync::Arc;

use riss_math::Aabb;

use super::{MeshId, NodeId, Scene};
use crate::{Mesh, SceneError};

impl Scene {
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
        let mut changed = Vec::new();
        for &user in &users {
            changed.extend(self.recompute_world(user));
        }
        for &user in &users {
            if let Some(p) = self.node(user).and_then(|n| n.parent) {
                self.refresh_ancestors(p);
            }
        }
        self.update_top_level(&changed);
        Ok(result)
    }

    pub(super) fn local_box(&self, mesh: Option<MeshId>) -> Aabb {
        mesh.and_then(|m| self.mesh(m))
            .map_or(Aabb::EMPTY, Mesh::local_aabb)
    }
}
