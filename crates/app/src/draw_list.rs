//! From the scene graph to riss-render's plain draw list.
//!
//! riss-render knows no scene: the app uploads each [`riss_scene::Mesh`] once
//! ([`GpuScene`]) and turns every shown node with triangles into a
//! [`riss_render::DrawItem`] ([`build_draw_list`]): the shared mesh handle, the node's f64
//! `world_from_local` and world box, the mesh colour, and the node's arena index as its
//! pick id ([`NodeId::index`]), so that the select buffer's `[node + 1, triangle]` names
//! the node ([`node_for_pick`]) and the triangle in the node's mesh.

use std::collections::HashMap;
use std::sync::Arc;

use glam::DVec3;
use riss_render::{
    DrawItem, DrawList, GpuMesh, MeshData, MeshEdges, RenderError, Renderer, TriangleBits,
};
use riss_scene::selection::TriangleSelection;
use riss_scene::{MeshId, NodeId, Scene};

/// The scene's meshes on the GPU, by mesh id, each with the [`riss_scene::Mesh::revision`]
/// it was uploaded at. Meshes are uploaded once and shared by every node that draws them;
/// a mesh whose revision moved on (vertices being dragged) is uploaded again.
#[derive(Debug, Default)]
pub struct GpuScene {
    meshes: Vec<Option<(u64, GpuMesh)>>,
}

impl GpuScene {
    /// Uploads every mesh of the scene.
    pub fn upload(renderer: &Renderer, scene: &Scene) -> Result<Self, RenderError> {
        let mut gpu = Self::default();
        gpu.sync(renderer, scene)?;
        Ok(gpu)
    }

    /// Uploads the meshes added or changed since the last call.
    pub fn sync(&mut self, renderer: &Renderer, scene: &Scene) -> Result<(), RenderError> {
        self.sync_with_edges(renderer, scene, &mut HashMap::new())
    }

    /// [`GpuScene::sync`] using edges extracted beforehand where `edges` has them (taken
    /// out of the map as they are used).
    pub fn sync_with_edges(
        &mut self,
        renderer: &Renderer,
        scene: &Scene,
        edges: &mut HashMap<MeshId, MeshEdges>,
    ) -> Result<(), RenderError> {
        for (id, mesh) in scene.meshes() {
            let index = id.index() as usize;
            if self
                .meshes
                .get(index)
                .is_some_and(|m| m.as_ref().is_some_and(|(r, _)| *r == mesh.revision()))
            {
                continue;
            }
            let data = MeshData {
                positions: mesh.positions(),
                triangles: mesh.triangles(),
                normals: mesh.normals(),
            };
            let uploaded = match edges.remove(&id) {
                Some(edges) => renderer.upload_mesh_with_edges(&data, &edges)?,
                None => renderer.upload_mesh(&data)?,
            };
            if self.meshes.len() <= index {
                self.meshes.resize(index + 1, None);
            }
            self.meshes[index] = Some((mesh.revision(), uploaded));
        }
        Ok(())
    }

    /// The uploaded mesh with this id.
    pub fn mesh(&self, id: MeshId) -> Option<&GpuMesh> {
        self.meshes
            .get(id.index() as usize)
            .and_then(Option::as_ref)
            .map(|(_, mesh)| mesh)
    }
}

/// What the views highlight.
#[derive(Debug, Clone, Copy, Default)]
pub struct Highlights<'a> {
    /// Selected nodes: tinted, edges in the highlight colour.
    pub selected_nodes: &'a [NodeId],
    /// Selected triangles per node.
    pub triangles: Option<&'a TriangleSelection>,
    /// The triangle under the cursor.
    pub hovered: Option<(NodeId, u32)>,
    /// The last picked point (world space), marked in every view.
    pub picked_point: Option<DVec3>,
}

/// The pick id riss-render writes for a node: its arena index.
pub fn pick_id(node: NodeId) -> u32 {
    node.index()
}

/// The node a select-buffer pick id names, if it is alive.
pub fn node_for_pick(scene: &Scene, pick_id: u32) -> Option<NodeId> {
    scene
        .nodes()
        .map(|(id, _)| id)
        .find(|id| id.index() == pick_id)
}

/// One item per effectively visible node that has a mesh with triangles (hidden nodes and
/// nodes under hidden parents are left out, as the CPU pick leaves them out), in node id
/// order.
pub fn build_draw_list(scene: &Scene, gpu: &GpuScene, highlights: &Highlights<'_>) -> DrawList {
    let items = scene
        .nodes()
        .filter(|(_, node)| node.effectively_visible())
        .filter_map(|(id, node)| {
            let mesh_id = node.mesh()?;
            let mesh = scene.mesh(mesh_id)?;
            if mesh.triangle_count() == 0 {
                return None;
            }
            let gpu_mesh = gpu.mesh(mesh_id)?.clone();
            let mut item =
                DrawItem::new(gpu_mesh, node.world_from_local(), mesh.color(), pick_id(id));
            item.world_aabb = node.world_aabb();
            item.selected = highlights.selected_nodes.contains(&id);
            item.selected_triangles = highlights
                .triangles
                .and_then(|selection| selection.get(id))
                .filter(|set| !set.is_empty())
                .map(|set| Arc::new(TriangleBits::from_indices(set.iter())));
            item.hovered_triangle = highlights
                .hovered
                .and_then(|(node, triangle)| (node == id).then_some(triangle));
            Some(item)
        })
        .collect();
    DrawList {
        items,
        picked_point: highlights.picked_point,
    }
}
