//! Frame time of the four views (2x2, each 800x600) against one view of the same total
//! size (1600x1200, each of the four views alone), for a 100k- and a 1M-triangle mesh, on the headless adapter
//! (lavapipe on the CI machines). A frame is `Renderer::render` (culling, f64 matrices,
//! uploads, one render pass) and waiting for the GPU; no readback.
//!
//! `cargo bench -p riss-render` prints criterion's statistics and then a summary: the
//! median frame times, the ratio four views / one view (target: at most 1.5; against the
//! mean of the four views alone and against the perspective view alone) and the triangles
//! drawn per second.

use std::f32::consts::TAU;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion};
use glam::{DAffine3, DVec3, Vec3};
use riss_math::{Camera, DAabb, Projection};
use riss_render::{DrawItem, DrawList, MeshData, PixelRect, Renderer, Target, View};

const WIDTH: u32 = 1600;
const HEIGHT: u32 = 1200;

/// A torus with `rings` x `segments` quads (2 triangles each).
fn torus(rings: u32, segments: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut positions = Vec::with_capacity((rings * segments) as usize);
    for i in 0..rings {
        let u = i as f32 / rings as f32 * TAU;
        for j in 0..segments {
            let v = j as f32 / segments as f32 * TAU;
            let r = 1.0 + 0.35 * v.cos();
            positions.push(Vec3::new(r * u.cos(), 0.35 * v.sin(), r * u.sin()));
        }
    }
    let mut triangles = Vec::with_capacity((2 * rings * segments) as usize);
    for i in 0..rings {
        for j in 0..segments {
            let a = i * segments + j;
            let b = ((i + 1) % rings) * segments + j;
            let c = ((i + 1) % rings) * segments + (j + 1) % segments;
            let d = i * segments + (j + 1) % segments;
            triangles.push([a, d, c]);
            triangles.push([a, c, b]);
        }
    }
    (positions, triangles)
}

fn camera(direction: DVec3, up: DVec3, perspective: bool, aspect: f64) -> Camera {
    let radius = 1.5;
    let distance = 2.0 * radius / if perspective { 0.38 } else { 1.0 };
    let direction = direction.normalize();
    Camera {
        eye: -direction * distance,
        center: DVec3::ZERO,
        up,
        projection: if perspective {
            Projection::Perspective {
                fovy: std::f64::consts::FRAC_PI_4,
                near: distance - 1.1 * radius,
                far: distance + 1.1 * radius,
            }
        } else {
            Projection::Orthographic {
                shear: glam::DVec2::ZERO,
                height: 2.2 * radius / aspect.min(1.0),
                near: distance - 1.1 * radius,
                far: distance + 1.1 * radius,
            }
        },
    }
}

/// The four views' cameras: front, side, top (orthographic) and perspective.
const SETUPS: [(&str, DVec3, DVec3, bool); 4] = [
    ("front", DVec3::NEG_Z, DVec3::Y, false),
    ("side", DVec3::NEG_X, DVec3::Y, false),
    ("top", DVec3::NEG_Y, DVec3::NEG_Z, false),
    ("persp", DVec3::new(-1.0, -0.8, -1.3), DVec3::Y, true),
];

fn view(setup: usize, rect: PixelRect) -> View {
    let (_, direction, up, perspective) = SETUPS[setup];
    let aspect = f64::from(rect.width) / f64::from(rect.height);
    View::new(camera(direction, up, perspective, aspect), rect)
}

/// The 2x2 layout, each view 800x600.
fn four_views() -> Vec<View> {
    PixelRect::quadrants(WIDTH, HEIGHT)
        .into_iter()
        .enumerate()
        .map(|(i, rect)| view(i, rect))
        .collect()
}

/// One of the four views alone at 1600x1200.
fn one_view(setup: usize) -> Vec<View> {
    vec![view(setup, PixelRect::full(WIDTH, HEIGHT))]
}

fn frame(renderer: &mut Renderer, target: &Target, list: &DrawList, views: &[View]) -> u64 {
    let stats = renderer.render(target, list, views).expect("render");
    renderer.wait_idle().expect("wait");
    stats.views.iter().map(|v| v.triangles).sum()
}

fn median_frame(
    renderer: &mut Renderer,
    target: &Target,
    list: &DrawList,
    views: &[View],
    frames: usize,
) -> (Duration, u64) {
    frame(renderer, target, list, views);
    let mut times = Vec::with_capacity(frames);
    let mut triangles = 0;
    for _ in 0..frames {
        let start = Instant::now();
        triangles = frame(renderer, target, list, views);
        times.push(start.elapsed());
    }
    times.sort();
    (times[frames / 2], triangles)
}

fn main() {
    let mut renderer = match Renderer::new_headless() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let adapter = renderer
        .adapter_info()
        .map(|a| format!("{} ({:?}, {:?})", a.name, a.backend, a.device_type))
        .unwrap_or_default();
    let target = renderer.create_target(WIDTH, HEIGHT).expect("target");
    let scenes = [("100k", torus(250, 200)), ("1M", torus(1000, 500))];
    let lists: Vec<(&str, DrawList)> = scenes
        .iter()
        .map(|(name, (positions, triangles))| {
            let mesh = renderer
                .upload_mesh(&MeshData {
                    positions,
                    triangles,
                    normals: None,
                })
                .expect("upload");
            let mut item = DrawItem::new(mesh, DAffine3::IDENTITY, [0.7, 0.7, 0.72, 1.0], 0);
            item.world_aabb = DAabb::new(DVec3::new(-1.4, -0.4, -1.4), DVec3::new(1.4, 0.4, 1.4));
            (
                *name,
                DrawList {
                    items: vec![item],
                    picked_point: None,
                },
            )
        })
        .collect();
    let four = four_views();
    let persp = one_view(3);

    let mut criterion = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .configure_from_args();
    {
        let mut group = criterion.benchmark_group(format!("frame {WIDTH}x{HEIGHT}"));
        for (scene, list) in &lists {
            for (layout, views) in [("1 view (persp)", &persp), ("4 views", &four)] {
                group.bench_function(BenchmarkId::new(layout, *scene), |b| {
                    b.iter(|| frame(&mut renderer, &target, list, views))
                });
            }
        }
        group.finish();
    }
    criterion.final_summary();

    // The summary: four views against each view alone at the full size. Per-pixel work
    // dominates on a CPU driver, so the fair single-view cost is the mean of the four
    // views alone (each covers the mesh differently); the perspective view alone is
    // printed too.
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    let rate = |t: u64, d: Duration| t as f64 / d.as_secs_f64() / 1e6;
    println!();
    println!("riss-render frame times on {adapter}, {WIDTH}x{HEIGHT}, median of 7 frames:");
    for (scene, list) in &lists {
        let (four_time, four_triangles) = median_frame(&mut renderer, &target, list, &four, 7);
        let mut singles = Vec::new();
        for (setup, (name, ..)) in SETUPS.iter().enumerate() {
            let (time, triangles) = median_frame(&mut renderer, &target, list, &one_view(setup), 7);
            println!(
                "  {scene:>4} triangles, {name:>5} alone: {:8.1} ms ({:6.1} M triangles/s)",
                ms(time),
                rate(triangles, time)
            );
            singles.push(time);
        }
        let mean = singles.iter().sum::<Duration>() / singles.len() as u32;
        println!(
            "  {scene:>4} triangles, 4 views:     {:8.1} ms ({:6.1} M triangles/s); \
             4 views / mean of one view = {:.2}, / perspective alone = {:.2} (target <= 1.5)",
            ms(four_time),
            rate(four_triangles, four_time),
            four_time.as_secs_f64() / mean.as_secs_f64(),
            four_time.as_secs_f64() / singles[3].as_secs_f64(),
        );
    }
}
