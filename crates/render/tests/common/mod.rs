//! Test scenes and cameras shared by the render tests.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use glam::{DAffine3, DQuat, DVec3, Vec3};
use riss_math::{Camera, DAabb, Projection};
use riss_render::{
    DrawItem, DrawList, GpuMesh, MeshData, PixelRect, RenderMode, Renderer, RgbaImage, View,
};

/// The headless renderer on lavapipe. Panics (the test fails) with the error's message,
/// which names `mesa-vulkan-drivers`, when there is no adapter: a missing driver must
/// not skip the GPU tests.
pub fn renderer() -> Renderer {
    match Renderer::new_headless_cpu() {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    }
}

/// A box from `min` to `max` with 24 vertices (flat faces) and 12 triangles, wound
/// counter-clockwise seen from outside. Triangle 2k and 2k + 1 make face k, in the order
/// -X, +X, -Y, +Y, -Z, +Z.
pub fn box_mesh(min: Vec3, max: Vec3) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let center = (min + max) * 0.5;
    let half = (max - min) * 0.5;
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let n = Vec3::from_array(std::array::from_fn(|i| if i == axis { sign } else { 0.0 }));
            let u = Vec3::from_array(std::array::from_fn(|i| {
                if i == (axis + 1) % 3 { 1.0 } else { 0.0 }
            }));
            let v = n.cross(u);
            let base = positions.len() as u32;
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                positions.push(center + (n + a * u + b * v) * half);
            }
            triangles.push([base, base + 1, base + 2]);
            triangles.push([base, base + 2, base + 3]);
        }
    }
    (positions, triangles)
}

/// Uploads a mesh.
pub fn upload(renderer: &Renderer, mesh: &(Vec<Vec3>, Vec<[u32; 3]>)) -> GpuMesh {
    renderer
        .upload_mesh(&MeshData {
            positions: &mesh.0,
            triangles: &mesh.1,
            normals: None,
        })
        .unwrap()
}

/// The unit cube around the origin.
pub fn unit_cube(renderer: &Renderer) -> GpuMesh {
    upload(renderer, &box_mesh(Vec3::splat(-0.5), Vec3::splat(0.5)))
}

/// The four standard views: (name, looks along, up).
pub const VIEWS: [(&str, DVec3, DVec3); 4] = [
    ("front", DVec3::NEG_Z, DVec3::Y),
    ("side", DVec3::NEG_X, DVec3::Y),
    ("top", DVec3::NEG_Y, DVec3::NEG_Z),
    ("persp", DVec3::new(-1.0, -0.8, -1.3), DVec3::Y),
];

/// A camera of one of [`VIEWS`] framing `bounds` in a `width` x `height` rectangle (the
/// same rules as the app's frame_all, simplified: a bounding sphere).
pub fn camera(view: usize, bounds: DAabb, width: u32, height: u32) -> Camera {
    let (_, along, up) = VIEWS[view];
    let direction = along.normalize();
    let center = bounds.center();
    let radius = bounds.size().length() * 0.5;
    let aspect = f64::from(width) / f64::from(height);
    if view < 3 {
        let distance = 2.0 * radius;
        Camera {
            eye: center - direction * distance,
            center,
            up,
            projection: Projection::Orthographic {
                shear: glam::DVec2::ZERO,
                height: 2.2 * radius / aspect.min(1.0),
                near: distance - 1.1 * radius,
                far: distance + 1.1 * radius,
            },
        }
    } else {
        let fovy = std::f64::consts::FRAC_PI_4;
        let half = (fovy * 0.5).min(((fovy * 0.5).tan() * aspect).atan());
        let distance = 1.1 * radius / half.sin();
        Camera {
            eye: center - direction * distance,
            center,
            up,
            projection: Projection::Perspective {
                fovy,
                near: distance - 1.1 * radius,
                far: distance + 1.1 * radius,
            },
        }
    }
}

/// The 2x2 layout: front, side / top, perspective (the app's CAD layout).
pub fn four_views(bounds: DAabb, width: u32, height: u32, mode: RenderMode) -> Vec<View> {
    PixelRect::quadrants(width, height)
        .into_iter()
        .enumerate()
        .map(|(i, rect)| {
            let mut view = View::new(camera(i, bounds, rect.width, rect.height), rect);
            view.mode = mode;
            view
        })
        .collect()
}

/// The union of the items' world boxes.
pub fn bounds(list: &DrawList) -> DAabb {
    list.items
        .iter()
        .fold(DAabb::EMPTY, |b, item| b.union(&item.world_aabb))
}

/// An item.
pub fn item(mesh: &GpuMesh, world_from_local: DAffine3, color: [f32; 4], pick: u32) -> DrawItem {
    DrawItem::new(mesh.clone(), world_from_local, color, pick)
}

/// A transform from translation, rotation about an axis, and scale.
pub fn trs(translation: DVec3, axis: DVec3, angle: f64, scale: DVec3) -> DAffine3 {
    DAffine3::from_scale_rotation_translation(
        scale,
        DQuat::from_axis_angle(axis.normalize(), angle),
        translation,
    )
}

/// Where golden images live.
pub fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Where failed comparisons leave their actual images.
pub fn failure_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/golden-failures")
}

/// Compares `image` with `tests/golden/NAME.png` (a pixel differs when a channel is off by
/// more than 24; at most 0.5 % of pixels may differ, mean difference at most 2). With
/// `UPDATE_GOLDEN=1` the golden file is rewritten instead.
pub fn check_golden(name: &str, image: &RgbaImage) {
    let path = golden_dir().join(format!("{name}.png"));
    if std::env::var_os("UPDATE_GOLDEN").is_some_and(|v| v == "1") {
        std::fs::create_dir_all(golden_dir()).unwrap();
        image
            .write_png(std::fs::File::create(&path).unwrap())
            .unwrap();
        return;
    }
    let golden = std::fs::File::open(&path)
        .map(std::io::BufReader::new)
        .map_err(|e| e.to_string())
        .and_then(|f| RgbaImage::read_png(f).map_err(|e| e.to_string()));
    let save_actual = || {
        std::fs::create_dir_all(failure_dir()).unwrap();
        let actual = failure_dir().join(format!("{name}.png"));
        image
            .write_png(std::fs::File::create(&actual).unwrap())
            .unwrap();
        actual
    };
    let golden = match golden {
        Ok(g) => g,
        Err(e) => {
            let actual = save_actual();
            panic!(
                "{name}: cannot read {} ({e}); the rendered image is in {} \
                 (run with UPDATE_GOLDEN=1 to create it)",
                path.display(),
                actual.display()
            );
        }
    };
    let Some(diff) = image.diff(&golden, 24) else {
        let actual = save_actual();
        panic!(
            "{name}: size {}x{} differs from the golden {}x{}; actual image in {}",
            image.width,
            image.height,
            golden.width,
            golden.height,
            actual.display()
        );
    };
    if diff.differing_fraction > 0.005 || diff.mean_channel_difference > 2.0 {
        let actual = save_actual();
        panic!(
            "{name}: differs from {}: {diff:?}; actual image in {}",
            path.display(),
            actual.display()
        );
    }
}
