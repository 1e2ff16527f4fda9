//! Meshes and references shared by the scene tests.
#![allow(dead_code)]

use glam::Vec3;
use riss_math::{Ray, WatertightRay};
use riss_scene::{Mesh, NodeId, Scene};

/// An axis-aligned cube of edge 1 centred at the origin, wound outwards, 12 triangles.
pub fn unit_cube() -> Mesh {
    let p: Vec<Vec3> = (0..8)
        .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32) - 0.5)
        .collect();
    let indices = [
        0, 2, 1, 1, 2, 3, // -z
        4, 5, 6, 5, 7, 6, // +z
        0, 1, 4, 1, 5, 4, // -y
        2, 6, 3, 3, 6, 7, // +y
        0, 4, 2, 2, 4, 6, // -x
        1, 3, 5, 3, 7, 5, // +x
    ];
    Mesh::new("cube", p, &indices, None, [1.0; 4]).unwrap()
}

/// The reference: every triangle of every shown node, in f64, nearest by (t, node,
/// triangle). Independent of both BVH levels.
pub fn brute_force(scene: &Scene, ray: &Ray) -> Vec<(NodeId, u32, f64)> {
    let mut hits = Vec::new();
    for (id, node) in scene.nodes() {
        let (Some(mesh), Some(local_from_world)) = (
            node.mesh().and_then(|m| scene.mesh(m)),
            node.local_from_world(),
        ) else {
            continue;
        };
        if !node.effectively_visible() {
            continue;
        }
        // Like the pick, a node at the identity keeps the world ray as it is.
        let (local, scale) = if local_from_world == glam::DAffine3::IDENTITY {
            (*ray, 1.0)
        } else {
            match ray.transformed(&local_from_world) {
                Ok(moved) => moved,
                Err(_) => continue,
            }
        };
        let watertight = WatertightRay::new(&local);
        for t in 0..mesh.triangle_count() {
            let [a, b, c] = mesh.triangle_vertices(t);
            if let Some(h) = watertight.intersect(a, b, c, f64::INFINITY) {
                hits.push((id, t as u32, h.t / scale));
            }
        }
    }
    hits.sort_by(|a, b| a.2.total_cmp(&b.2).then(a.0.cmp(&b.0)).then(a.1.cmp(&b.1)));
    hits
}
