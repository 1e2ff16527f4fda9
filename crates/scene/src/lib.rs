//! riss-scene: the scene graph of riss (nodes with local transforms, shared meshes with
//! BVHs, per-node bounding boxes), importers for OBJ and glTF, and picking in local object
//! coordinates through the hierarchy.

pub mod import;
