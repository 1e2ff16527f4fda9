//! riss-scene: the scene graph of riss.
//!
//! - Nodes live in an arena with stable ids ([`NodeId`], never reused), names,
//!   parent/children, visibility and a local [`Transform`]. World transforms are composed
//!   in f64 and cached; an edit recomputes only the subtree it changes.
//! - Meshes ([`Mesh`]: f32 positions in local space, triangles, optional normals, colour)
//!   are shared between nodes (instancing); each has its local bounding box and an obvhs
//!   CwBvh built once. Nodes carry world and subtree bounding boxes.
//! - A top-level BVH over the nodes' world boxes lets a pick test few nodes.
//! - [`Scene::pick`] / [`Scene::pick_all`] move the world ray into each candidate node's
//!   local frame and report the hit in local and world coordinates ([`Hit`]).
//! - [`Scene::snap`] finds object snaps (vertices, midpoints, edges, faces, origins, ...)
//!   near the cursor of a view through both BVH levels ([`snap`]).
//! - Triangle work ([`Mesh::subset`], [`Mesh::flipped`], [`Mesh::move_vertices`] with a
//!   refitted BVH; [`Scene::insert_siblings_after`] and [`Scene::remove_many`] for separate and
//!   duplicate) and how triangles
//!   connect ([`topology`]: loose parts, similar faces, grow and shrink).
//! - Importers for OBJ, glTF, STL and PLY ([`import`]), triangle selection
//!   ([`selection`]), and saving: glTF/GLB scene files, OBJ, STL and PLY export,
//!   crash-safe writes and autosave
//!   ([`persist`]).

mod bvh;
pub use bvh::{BoxTree, boxes_overlap};
pub mod import;
mod mesh;
mod mesh_edit;
mod panics;
pub mod persist;
mod pick;
mod scene;
pub mod selection;
pub mod snap;
#[cfg(test)]
mod test_random;
pub mod topology;
mod transform;

pub use mesh::{Mesh, compute_vertex_normals};
pub use mesh_edit::VertexMove;
pub use panics::panic_message;
pub use pick::{Hit, HitError, PickOptions};
pub use scene::{MeshId, Node, NodeId, RemovedSubtree, Scene, SceneStats};
pub use transform::Transform;

/// Why a scene operation was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SceneError {
    /// The node id does not name a live node (it was deleted or never existed).
    #[error("no node with id {0}")]
    NoSuchNode(u32),
    /// The mesh id does not name a mesh of this scene.
    #[error("no mesh with id {0}")]
    NoSuchMesh(u32),
    /// Reparenting would put a node under itself or one of its descendants.
    #[error("cannot move node {node} under its own descendant {new_parent}")]
    CycleInHierarchy {
        /// The node being moved.
        node: u32,
        /// The requested parent.
        new_parent: u32,
    },
    /// A transform with NaN or infinite components.
    #[error("transform of node {0} is not finite")]
    NonFiniteTransform(u32),
    /// Mesh data that cannot be used.
    #[error("mesh {mesh:?}: {message}")]
    InvalidMesh {
        /// The mesh name.
        mesh: String,
        /// What is wrong.
        message: String,
    },
}
