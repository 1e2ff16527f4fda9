//! Cameras, views and draw items for the unit tests of the CPU parts (no GPU: items carry
//! meshes without buffers).

use glam::{DAffine3, DVec3, Vec3};
use riss_math::{Aabb, Camera, Projection};

use crate::{DrawItem, GpuMesh, Overlays, PixelRect, View};

/// An orthographic camera looking along -Z at `center` (the Front view: right +X, up +Y),
/// from 10 units away, showing `height` units; near 0.1, far 100.
pub fn front(center: DVec3, height: f64) -> Camera {
    Camera {
        eye: center + DVec3::new(0.0, 0.0, 10.0),
        center,
        up: DVec3::Y,
        projection: Projection::Orthographic {
            shear: glam::DVec2::ZERO,
            height,
            near: 0.1,
            far: 100.0,
        },
    }
}

/// An orthographic camera looking along -Y at the origin (the Top view: right +X,
/// up -Z), showing `height` units.
pub fn top(height: f64) -> Camera {
    Camera {
        eye: DVec3::new(0.0, 10.0, 0.0),
        center: DVec3::ZERO,
        up: DVec3::NEG_Z,
        projection: Projection::Orthographic {
            shear: glam::DVec2::ZERO,
            height,
            near: 0.1,
            far: 100.0,
        },
    }
}

/// A view with no overlays at all.
pub fn bare_view(camera: Camera, rect: PixelRect) -> View {
    View {
        overlays: Overlays {
            grid: false,
            axes: false,
            triad: false,
            border: false,
            picked_point: false,
        },
        ..View::new(camera, rect)
    }
}

/// A unit cube (local box -0.5..0.5, 12 triangles) placed by `world_from_local`.
pub fn cube(world_from_local: DAffine3, pick_id: u32) -> DrawItem {
    let mesh = GpuMesh::without_buffers(0, 12, Aabb::new(Vec3::splat(-0.5), Vec3::splat(0.5)));
    DrawItem::new(mesh, world_from_local, [0.8, 0.8, 0.8, 1.0], pick_id)
}

/// A unit cube translated to `center`.
pub fn cube_at(center: DVec3, pick_id: u32) -> DrawItem {
    cube(DAffine3::from_translation(center), pick_id)
}
