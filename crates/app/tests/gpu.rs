//! The two picking paths cross-check each other: riss-render's select buffer (ids and
//! depth, rendered on lavapipe) and riss-scene's CPU ray pick. And `riss render` /
//! `riss pick --gpu` on the command line.
//!
//! These tests need a Vulkan adapter; without one they fail with a message naming the
//! Debian package mesa-vulkan-drivers (they do not skip).

use std::path::{Path, PathBuf};

use glam::{DVec2, DVec3};
use riss::draw_list::{GpuScene, Highlights, build_draw_list, node_for_pick};
use riss_editor::files::{SceneSource, load_scene};
use riss_editor::views::{ViewKind, frame_all};
use riss_math::{Plane, Viewport};
use riss_render::{Frame, PixelRect, Renderer, View};
use riss_scene::{PickOptions, Scene};
use serde_json::Value;

fn renderer() -> Renderer {
    Renderer::new_headless_cpu().unwrap_or_else(|e| panic!("{e}"))
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scene/tests/data/meshes")
        .join(name)
}

/// Whether pixel (x, y) and its 8 neighbours all have the same id (not on or next to a
/// triangle edge or a silhouette).
fn interior(frame: &Frame, x: u32, y: u32) -> bool {
    let id = frame.picks.raw(x, y);
    (-1i64..=1).all(|dy| {
        (-1i64..=1).all(|dx| {
            let (nx, ny) = (i64::from(x) + dx, i64::from(y) + dy);
            nx >= 0
                && ny >= 0
                && frame.picks.raw(nx as u32, ny as u32).is_some()
                && frame.picks.raw(nx as u32, ny as u32) == id
        })
    })
}

struct CrossCheck {
    compared: usize,
    hits: usize,
    max_distance: f64,
}

/// Renders one view of `scene` (its starting camera, optionally with a section) and
/// compares every `step`-th interior pixel with the CPU pick of the pixel centre's ray.
fn cross_check(scene: &Scene, view: ViewKind, section: Option<Plane>, step: u32) -> CrossCheck {
    let (width, height) = (160, 120);
    let bounds = scene.visible_world_aabb();
    let camera = frame_all(view, bounds, width, height);
    let mut gpu_view = View::new(camera, PixelRect::full(width, height));
    gpu_view.section = section;
    let mut renderer = renderer();
    let gpu = GpuScene::upload(&renderer, scene).unwrap();
    let list = build_draw_list(scene, &gpu, &Highlights::default());
    let frame = renderer
        .render_offscreen(&list, &[gpu_view], width, height)
        .unwrap();
    let viewport = Viewport::full(f64::from(width), f64::from(height));
    let options = PickOptions {
        clip_plane: section,
        ..PickOptions::default()
    };
    let extent = bounds.size().length();
    let mut result = CrossCheck {
        compared: 0,
        hits: 0,
        max_distance: 0.0,
    };
    for y in (1..height - 1).step_by(step as usize) {
        for x in (1..width - 1).step_by(step as usize) {
            if !interior(&frame, x, y) {
                continue;
            }
            let pixel = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
            let ray = camera.pick_ray(&viewport, pixel).unwrap();
            let cpu = scene.pick_with(&ray, &options);
            let gpu = frame.pick(x, y);
            result.compared += 1;
            match (cpu, gpu) {
                (None, None) => {}
                (Some(cpu), Some(gpu)) => {
                    result.hits += 1;
                    let node = node_for_pick(scene, gpu.id.node);
                    assert_eq!(
                        (node, gpu.id.triangle),
                        (Some(cpu.node), cpu.triangle),
                        "{view} pixel {x},{y}: GPU {:?} vs CPU {} triangle {}",
                        gpu.id,
                        scene.path(cpu.node).unwrap_or_default(),
                        cpu.triangle
                    );
                    let distance = gpu.point_in_world.distance(cpu.point_in_world);
                    assert!(
                        distance <= 1e-4 * extent,
                        "{view} pixel {x},{y}: GPU point {} vs CPU {} ({distance})",
                        gpu.point_in_world,
                        cpu.point_in_world
                    );
                    result.max_distance = result.max_distance.max(distance);
                }
                (cpu, gpu) => panic!(
                    "{view} pixel {x},{y}: CPU {:?} vs GPU {gpu:?}",
                    cpu.map(|h| (scene.path(h.node), h.triangle))
                ),
            }
        }
    }
    result
}

const VIEWS: [ViewKind; 4] = [
    ViewKind::Top,
    ViewKind::Front,
    ViewKind::Side,
    ViewKind::Perspective,
];

#[test]
fn the_select_buffer_agrees_with_the_cpu_pick_on_the_default_scene() {
    let scene = load_scene(&SceneSource::Default).unwrap().scene;
    for view in VIEWS {
        let check = cross_check(&scene, view, None, 2);
        assert!(check.hits > 100, "{view}: only {} hits", check.hits);
        eprintln!(
            "{view}: {} pixels, {} hits, largest point distance {:.2e}",
            check.compared, check.hits, check.max_distance
        );
    }
}

#[test]
fn the_select_buffer_agrees_with_the_cpu_pick_through_a_section() {
    let scene = load_scene(&SceneSource::Default).unwrap().scene;
    // Cut the assembly along a tilted plane; both paths drop the positive side.
    let plane =
        Plane::from_normal_point(DVec3::new(1.0, 0.3, 0.6), DVec3::new(0.3, 0.9, -0.2)).unwrap();
    for view in VIEWS {
        let check = cross_check(&scene, view, Some(plane), 2);
        assert!(check.hits > 50, "{view}: only {} hits", check.hits);
        eprintln!(
            "section {view}: {} pixels, {} hits",
            check.compared, check.hits
        );
    }
}

#[test]
fn the_select_buffer_agrees_with_the_cpu_pick_on_imported_meshes() {
    for name in ["cornell_box.obj", "spider.obj", "rabbit.obj"] {
        let scene = load_scene(&SceneSource::File(data(name))).unwrap().scene;
        for view in VIEWS {
            let check = cross_check(&scene, view, None, 3);
            assert!(check.hits > 5, "{name} {view}: only {} hits", check.hits);
            eprintln!(
                "{name} {view}: {} pixels, {} hits, {:.2e}",
                check.compared, check.hits, check.max_distance
            );
        }
    }
}

#[test]
fn far_from_the_origin_the_paths_still_agree() {
    // The default scene moved to 1e5: f64 composition keeps ids and points exact.
    let mut scene = load_scene(&SceneSource::Default).unwrap().scene;
    let root = scene.roots()[0];
    let mut transform = *scene.node(root).unwrap().local_transform();
    transform.translation += DVec3::new(1e5, -2e5, 1e5);
    scene.set_local_transform(root, transform).unwrap();
    for view in VIEWS {
        let check = cross_check(&scene, view, None, 3);
        assert!(check.hits > 30, "{view}: only {} hits", check.hits);
        eprintln!(
            "far {view}: {} pixels, {} hits, {:.2e}",
            check.compared, check.hits, check.max_distance
        );
    }
}

// ---------------------------------------------------------------------------------------
// The command line

fn run(args: &[&str]) -> Result<String, riss::Error> {
    let mut out = Vec::new();
    let mut err = Vec::new();
    let mut full = vec!["riss"];
    full.extend_from_slice(args);
    riss::cli::run_args(full, &mut out, &mut err)?;
    Ok(String::from_utf8(out).unwrap())
}

fn read_png(path: &Path) -> riss_render::RgbaImage {
    riss_render::RgbaImage::read_png(std::io::BufReader::new(std::fs::File::open(path).unwrap()))
        .unwrap()
}

#[test]
fn riss_render_writes_a_png_of_the_requested_size_and_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("views.png");
    let text = run(&[
        "render",
        "-",
        "--out",
        out.to_str().unwrap(),
        "--size",
        "320x240",
    ])
    .unwrap();
    assert!(text.starts_with("wrote "), "{text}");
    let image = read_png(&out);
    assert_eq!((image.width, image.height), (320, 240));
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(&out).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o644, "the image is readable by everyone");
    }
    // The four quadrants each show part of the scene (not just background).
    let background = image.pixel(1, 1);
    for (x0, y0) in [(0, 0), (160, 0), (0, 120), (160, 120)] {
        let drawn = (y0..y0 + 120)
            .flat_map(|y| (x0..x0 + 160).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let p = image.pixel(x, y);
                p.iter().zip(background).any(|(a, b)| a.abs_diff(b) > 40)
            })
            .count();
        assert!(drawn > 500, "quadrant at {x0},{y0}: {drawn} pixels drawn");
    }
    for mode in ["wireframe", "xray"] {
        let single = dir.path().join(format!("top-{mode}.png"));
        run(&[
            "render",
            "-",
            "--out",
            single.to_str().unwrap(),
            "--view",
            "top",
            "--size",
            "100x80",
            "--mode",
            mode,
            "--shading",
            "flat",
        ])
        .unwrap();
        let image = read_png(&single);
        assert_eq!((image.width, image.height), (100, 80));
    }
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 3, "{names:?}");
}

#[test]
fn riss_render_failures_leave_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no/such/folder/out.png");
    let error = run(&["render", "-", "--out", missing.to_str().unwrap()]).unwrap_err();
    assert!(error.to_string().contains("out.png"), "{error}");
    assert!(!missing.exists());
    // A bad scene fails before anything is written.
    let out = dir.path().join("out.png");
    assert!(
        run(&[
            "render",
            "no-such-scene.obj",
            "--out",
            out.to_str().unwrap()
        ])
        .is_err()
    );
    assert!(!out.exists());
    assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none());
    // Bad options.
    assert!(run(&["render", "-", "--out", "x.png", "--view", "diagonal"]).is_err());
    assert!(run(&["render", "-", "--out", "x.png", "--mode", "sketch"]).is_err());
    assert!(run(&["render", "-", "--out", "x.png", "--size", "0x10"]).is_err());
    assert!(!Path::new("x.png").exists());
}

fn pick_lines(args: &[&str]) -> Vec<Value> {
    let mut full = vec!["pick"];
    full.extend_from_slice(args);
    run(&full)
        .unwrap_or_else(|e| panic!("{args:?}: {e}"))
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn vec3(v: &Value) -> DVec3 {
    let a = v.as_array().unwrap();
    DVec3::new(
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    )
}

#[test]
fn pick_with_gpu_answers_like_the_cpu_pick() {
    // Pixels inside faces of the default scene in each view, and background pixels.
    let scene = load_scene(&SceneSource::Default).unwrap().scene;
    let (width, height) = (200, 150);
    for view in VIEWS {
        let camera = frame_all(view, scene.visible_world_aabb(), width, height);
        let mut renderer = renderer();
        let gpu = GpuScene::upload(&renderer, &scene).unwrap();
        let list = build_draw_list(&scene, &gpu, &Highlights::default());
        let frame = renderer
            .render_offscreen(
                &list,
                &[View::new(camera, PixelRect::full(width, height))],
                width,
                height,
            )
            .unwrap();
        // Up to 12 interior pixels spread over the image, and the corner (background).
        let mut pixels = vec![(0u32, 0u32)];
        for y in (5..height - 5).step_by(3) {
            for x in (5..width - 5).step_by(7) {
                if pixels.len() < 13
                    && frame.picks.id(x, y).is_some()
                    && interior(&frame, x, y)
                    && pixels.iter().all(|p| p.1 + 6 < y || p.0.abs_diff(x) > 20)
                {
                    pixels.push((x, y));
                }
            }
        }
        assert!(pixels.len() > 5, "{view}: {pixels:?}");
        let mut args: Vec<String> = vec![
            "-".into(),
            format!("--view={}", view.name()),
            format!("--size={width}x{height}"),
        ];
        args.extend(pixels.iter().map(|(x, y)| format!("--pixel={x},{y}")));
        let args_ref: Vec<&str> = args.iter().map(String::as_str).collect();
        let cpu = pick_lines(&args_ref);
        let mut gpu_args = args_ref.clone();
        gpu_args.push("--gpu");
        let gpu = pick_lines(&gpu_args);
        assert_eq!(cpu.len(), gpu.len());
        for (c, g) in cpu.iter().zip(&gpu) {
            assert_eq!(c["query"], g["query"], "the same query");
            let (ch, gh) = (&c["hit"], &g["hit"]);
            if ch.is_null() {
                assert!(gh.is_null(), "{view}: {g}");
                continue;
            }
            assert_eq!(ch["node"], gh["node"], "{view}: {c} vs {g}");
            assert_eq!(ch["triangle"], gh["triangle"], "{view}");
            assert_eq!(ch["front_face"], gh["front_face"], "{view}");
            for (key, tolerance) in [
                ("world", 1e-4),
                ("local", 1e-4),
                ("barycentric", 1e-3),
                ("normal_world", 1e-9),
                ("normal_local", 1e-9),
            ] {
                let d = vec3(&ch[key]).distance(vec3(&gh[key]));
                assert!(d < tolerance, "{view} {key}: {} vs {}", ch[key], gh[key]);
            }
            let t = (ch["t"].as_f64().unwrap() - gh["t"].as_f64().unwrap()).abs();
            assert!(t < 1e-4, "{view} t: {} vs {}", ch["t"], gh["t"]);
        }
    }
}

#[test]
fn pick_with_gpu_refuses_rays_and_all() {
    let error = run(&["pick", "-", "--ray=0,5,0,0,-1,0", "--gpu"]).unwrap_err();
    assert!(error.to_string().contains("--ray"), "{error}");
    assert!(error.to_string().contains("--gpu"), "{error}");
    let error = run(&[
        "pick",
        "-",
        "--view=top",
        "--size=10x10",
        "--pixel=5,5",
        "--all",
        "--gpu",
    ])
    .unwrap_err();
    assert!(error.to_string().contains("--all"), "{error}");
    let error = run(&[
        "pick",
        "-",
        "--view=top",
        "--size=10x10",
        "--pixel=50,5",
        "--gpu",
    ])
    .unwrap_err();
    assert!(matches!(error, riss::Error::PixelOutside { .. }), "{error}");
}
