//! One object snap query on the pick bench's 1M-triangle scenes (the bumpy sphere and the
//! 10,000-node hierarchy) in a front and a perspective view, side by side with a
//! brute-force scan of the same candidates (every vertex, midpoint and centre of every
//! triangle of every node, projected and compared; in perspective the nearest seen one),
//! printed as a ratio.
//!
//! `cargo bench -p riss-scene --bench snap`

mod common;

use std::hint::black_box;
use std::time::{Duration, Instant};

use common::{bumpy_sphere, hierarchy_scene, single_node_scene};
use criterion::Criterion;
use glam::{DVec2, DVec3};
use riss_math::{Camera, Projection, Viewport};
use riss_scene::Scene;
use riss_scene::snap::{SnapKind, SnapKinds, SnapQuery};

/// The candidates the query considers, by brute force: the best point's pixel distance.
/// In perspective the nearest candidates are tried in order until one is seen (nothing in
/// front of it along the pick ray through its pixel), as the query defines.
fn brute_force(scene: &Scene, q: &SnapQuery) -> Option<f64> {
    let mut within: Vec<(f64, f64, DVec3)> = Vec::new();
    for (_, node) in scene.nodes().filter(|(_, n)| n.effectively_visible()) {
        let Some(mesh) = node.mesh().and_then(|m| scene.mesh(m)) else {
            continue;
        };
        let w = node.world_from_local();
        for t in 0..mesh.triangle_count() {
            let c = mesh.triangle_vertices(t);
            let points = [
                c[0],
                c[1],
                c[2],
                (c[0] + c[1]) * 0.5,
                (c[1] + c[2]) * 0.5,
                (c[2] + c[0]) * 0.5,
                (c[0] + c[1] + c[2]) / 3.0,
            ];
            for p in points {
                if let Some(window) = q
                    .camera
                    .project_to_pixel(w.transform_point3(p), &q.viewport)
                {
                    let d = window.truncate().distance(q.cursor);
                    if d <= q.tolerance {
                        within.push((d, window.z, w.transform_point3(p)));
                    }
                }
            }
        }
    }
    within.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    if q.camera.is_orthographic() {
        return within.first().map(|c| c.0);
    }
    let size = scene.visible_world_aabb().size().max_element();
    within
        .into_iter()
        .find(|&(_, _, world)| {
            let Some(window) = q.camera.project_to_pixel(world, &q.viewport) else {
                return false;
            };
            let Ok(ray) = q.camera.pick_ray(&q.viewport, window.truncate()) else {
                return false;
            };
            let along = (world - ray.origin()).dot(ray.direction());
            scene
                .pick(&ray)
                .is_none_or(|hit| hit.t >= along - 1e-6 * size.max(along.abs()))
        })
        .map(|c| c.0)
}

fn views(scene: &Scene) -> Vec<(&'static str, Camera)> {
    let b = scene.visible_world_aabb();
    let (centre, size) = (b.center(), b.size().max_element());
    vec![
        (
            "front",
            Camera {
                eye: centre + DVec3::Z * size * 2.0,
                center: centre,
                up: DVec3::Y,
                projection: Projection::Orthographic {
                    shear: DVec2::ZERO,
                    height: size * 1.1,
                    near: 0.0,
                    far: size * 4.0,
                },
            },
        ),
        (
            "persp",
            Camera {
                eye: centre + DVec3::new(1.0, 0.8, 1.3) * size,
                center: centre,
                up: DVec3::Y,
                projection: Projection::Perspective {
                    fovy: 0.8,
                    near: size * 0.01,
                    far: size * 10.0,
                },
            },
        ),
    ]
}

fn main() {
    let mut criterion = Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(1500))
        .configure_from_args();
    let kinds: SnapKinds = [SnapKind::Vertex, SnapKind::Midpoint, SnapKind::Centre]
        .into_iter()
        .collect();
    let scenes = [
        (
            "sphere_1m",
            single_node_scene("sphere", &bumpy_sphere(1000, 501)),
        ),
        ("hierarchy_10k", hierarchy_scene(false, 7)),
    ];
    let viewport = Viewport::full(800.0, 600.0);
    let mut rows = Vec::new();
    for (name, scene) in &scenes {
        for (view, camera) in views(scene) {
            // A cursor a little off the centre, where the geometry is.
            let mut query = SnapQuery::new(camera, viewport, DVec2::new(413.0, 291.0));
            query.kinds = kinds;
            let fast = scene.snap(&query).map(|s| s.pixel_distance);
            let slow = brute_force(scene, &query);
            // The same answer.
            let agree = match (fast, slow) {
                (Some(a), Some(b)) => (a - b).abs() < 1e-9,
                (None, None) => true,
                _ => false,
            };
            let id = format!("{name}/{view}");
            criterion.bench_function(&format!("snap/{id}"), |b| {
                b.iter(|| black_box(scene.snap(black_box(&query))))
            });
            let time = |f: &dyn Fn()| {
                let runs = 5;
                let start = Instant::now();
                for _ in 0..runs {
                    f();
                }
                start.elapsed() / runs
            };
            let riss = time(&|| {
                black_box(scene.snap(&query));
            });
            let brute = time(&|| {
                black_box(brute_force(scene, &query));
            });
            rows.push((id, riss, brute, agree));
        }
    }
    println!();
    println!("| scene/view | riss snap | brute force | brute / riss | same answer |");
    println!("|---|---:|---:|---:|---|");
    for (id, riss, brute, agree) in rows {
        println!(
            "| {id} | {:.3} ms | {:.1} ms | {:.0}x | {agree} |",
            riss.as_secs_f64() * 1e3,
            brute.as_secs_f64() * 1e3,
            brute.as_secs_f64() / riss.as_secs_f64()
        );
    }
    criterion.final_summary();
}
