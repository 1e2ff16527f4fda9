//! Meshes shared by the scene tests.

use glam::Vec3;
use riss_scene::Mesh;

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
