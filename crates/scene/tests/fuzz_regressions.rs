//! Regression tests for what fuzzing found (docs/fuzzing.md), and for the bounds on
//! hostile input: counts over the limits are errors before anything is allocated, hostile
//! polygons take linear time, and deep hierarchies use no recursion.
//!
//! Every file under `tests/data/fuzz-crashers/{obj,gltf}/` is a minimized input that
//! crashed, hung or exhausted memory once; each must now give either a clear error that
//! names the file and a line (OBJ) or a JSON pointer (glTF), or a valid scene that can be
//! built and picked, which is what the fuzz targets check. Files named `scene-*` import
//! fine but used to crash `Scene::from_imported` inside obvhs (see
//! `known_scene_builder_crashes`); riss now refuses to build such BVHs and searches
//! those meshes triangle by triangle.

use std::path::{Path, PathBuf};

use glam::DVec3;
use riss_math::Ray;
use riss_scene::import::gltf::{MAX_ELEMENTS, MAX_ZERO_FILLED_ELEMENTS, import_gltf_bytes};
use riss_scene::import::obj::import_obj_bytes;
use riss_scene::import::{ImportError, ImportedScene};
use riss_scene::{PickOptions, Scene};

fn crashers(kind: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/fuzz-crashers")
        .join(kind);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.is_file())
        .collect();
    files.sort();
    files
}

fn is_scene_crasher(path: &Path) -> bool {
    path.file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.starts_with("scene-"))
}

fn name_of(path: &Path) -> String {
    path.file_name().unwrap().to_string_lossy().into_owned()
}

/// An OBJ error must be a parse error naming the file and a line, and not one of the
/// importer's fallbacks (a caught tobj panic, or a tobj error the scan let through).
fn check_obj_error(error: &ImportError, name: &str) {
    let text = error.to_string();
    let ImportError::Parse { line, message, .. } = error else {
        panic!("{name}: not a parse error: {text}");
    };
    assert!(*line >= 1, "{text}");
    assert!(text.contains(&format!("{name}:{line}:")), "{text}");
    assert!(!message.starts_with("OBJ parser failed"), "{text}");
    assert!(!message.starts_with("cannot parse OBJ"), "{text}");
}

/// A glTF error must name the file and a pointer, and not be a caught panic.
fn check_gltf_error(error: &ImportError, name: &str) {
    let text = error.to_string();
    let ImportError::Gltf { pointer, .. } = error else {
        panic!("{name}: not a glTF error: {text}");
    };
    assert_ne!(pointer, "(internal)", "{text}");
    assert!(!pointer.is_empty(), "{text}");
    assert!(text.contains(name), "{text}");
}

/// What the fuzz targets check on a successful import: the documented invariants, then
/// the scene builder and a few picks through the scene's box.
fn check_scene(name: &str, imported: ImportedScene) {
    for (i, node) in imported.nodes.iter().enumerate() {
        assert!(node.parent.is_none_or(|p| p < i), "{name}: node {i}");
        assert!(
            node.mesh.is_none_or(|m| m < imported.meshes.len()),
            "{name}: node {i}"
        );
        assert!(
            node.translation.is_finite() && node.rotation.is_finite() && node.scale.is_finite(),
            "{name}: node {i}"
        );
    }
    for (m, mesh) in imported.meshes.iter().enumerate() {
        assert!(
            mesh.positions.iter().all(|p| p.is_finite()),
            "{name}: mesh {m}"
        );
        assert_eq!(mesh.indices.len() % 3, 0, "{name}: mesh {m}");
        assert!(
            mesh.indices
                .iter()
                .all(|&i| (i as usize) < mesh.positions.len()),
            "{name}: mesh {m}"
        );
        if let Some(normals) = &mesh.normals {
            assert_eq!(normals.len(), mesh.positions.len(), "{name}: mesh {m}");
            assert!(normals.iter().all(|n| n.is_finite()), "{name}: mesh {m}");
        }
    }
    let scene = Scene::from_imported(imported).unwrap_or_else(|e| panic!("{name}: {e}"));
    let bounds = scene.visible_world_aabb();
    let (center, reach) = if bounds.is_empty() {
        (DVec3::ZERO, 1.0)
    } else {
        (bounds.center(), bounds.size().max_element() * 2.0 + 1.0)
    };
    for direction in [
        DVec3::NEG_X,
        DVec3::NEG_Y,
        DVec3::NEG_Z,
        DVec3::ONE.normalize(),
    ] {
        let ray = Ray::new(center - direction * reach, direction).unwrap();
        for hit in scene
            .pick(&ray)
            .into_iter()
            .chain(scene.pick_all(&ray, &PickOptions::default()))
        {
            assert!(hit.t.is_finite() && hit.t >= 0.0, "{name}: {hit:?}");
        }
    }
}

#[test]
fn obj_crashers_give_clear_errors_or_valid_scenes() {
    let files = crashers("obj");
    assert!(!files.is_empty());
    for path in files {
        let name = name_of(&path);
        let bytes = std::fs::read(&path).unwrap();
        match import_obj_bytes(Path::new(&name), &bytes, None) {
            Err(error) => check_obj_error(&error, &name),
            Ok(imported) if !is_scene_crasher(&path) => check_scene(&name, imported),
            Ok(_) => {}
        }
    }
}

#[test]
fn gltf_crashers_give_clear_errors_or_valid_scenes() {
    let files = crashers("gltf");
    assert!(!files.is_empty());
    for path in files {
        let name = name_of(&path);
        let bytes = std::fs::read(&path).unwrap();
        match import_gltf_bytes(Path::new(&name), &bytes, None) {
            Err(error) => check_gltf_error(&error, &name),
            Ok(imported) if !is_scene_crasher(&path) => check_scene(&name, imported),
            Ok(_) => {}
        }
    }
}

#[test]
fn each_importer_crasher_gives_its_expected_result() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz-crashers");
    // Hung the fuzzer (quadratic ear clipping): now fanned within the work budget.
    let bytes = std::fs::read(dir.join("obj/slow-self-overlapping-ngon.obj")).unwrap();
    let scene = import_obj_bytes(Path::new("slow.obj"), &bytes, None).unwrap();
    assert_eq!(scene.meshes[0].indices.len(), 3 * (20_000 - 2));
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.message.contains("fan-triangulated"))
    );
    // 2^28 zero vertices from 400 bytes: now refused at the accessor's count.
    let name = "oom-zero-filled-accessor.gltf";
    let bytes = std::fs::read(dir.join("gltf").join(name)).unwrap();
    match import_gltf_bytes(Path::new(name), &bytes, None) {
        Err(ImportError::Gltf { pointer, .. }) => assert_eq!(pointer, "/accessors/0/count"),
        other => panic!("{other:?}"),
    }
}

/// Inputs that import correctly and used to make `Scene::from_imported` panic or overflow
/// the stack inside obvhs 0.4, through `Mesh::new` / the top-level BVH (now guarded by
/// `bvh_build_is_safe` in crates/scene/src/bvh.rs): coordinates around 1e21 or more overflow
/// obvhs's f32 BVH costs (`bvh2_to_cwbvh`: a debug assertion, or an index out of bounds
/// in release), and tens of thousands of triangles with the same bounding box make a
/// BVH2 as deep as the triangle count, which `bvh2_to_cwbvh` walks recursively. They
/// must build and pick like any other scene.
#[test]
fn known_scene_builder_crashes() {
    for kind in ["obj", "gltf"] {
        for path in crashers(kind).into_iter().filter(|p| is_scene_crasher(p)) {
            let name = name_of(&path);
            let bytes = std::fs::read(&path).unwrap();
            let imported = if kind == "obj" {
                import_obj_bytes(Path::new(&name), &bytes, None)
            } else {
                import_gltf_bytes(Path::new(&name), &bytes, None)
            };
            check_scene(&name, imported.unwrap_or_else(|e| panic!("{e}")));
        }
    }
    // Many triangles with one bounding box (a face repeated, as CAD exports do).
    let text = format!("v 0 0 0\nv 1 0 0\nv 0 1 0\n{}", "f 1 2 3\n".repeat(50_000));
    let imported = import_obj_bytes(Path::new("repeated.obj"), text.as_bytes(), None).unwrap();
    check_scene("repeated.obj", imported);
}

#[test]
fn gltf_seeds_of_the_fuzzer_are_valid() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/seeds/gltf");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = name_of(&path);
        let bytes = std::fs::read(&path).unwrap();
        let imported = import_gltf_bytes(Path::new(&name), &bytes, None)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        check_scene(&name, imported);
        count += 1;
    }
    assert!(count >= 10, "{count} seeds");
}

// ---------------------------------------------------------------------------------------
// OBJ: polygons that would take quadratic time
// ---------------------------------------------------------------------------------------

/// A face of `corners` corners that walks a pentagram over and over: every ear test meets
/// thousands of vertices at the same five points. Before the work budget, 30 000 corners
/// (60 KB) took 1.5 s and the time grew with the square of the length.
fn repeated_pentagram(corners: usize) -> String {
    let mut text = String::new();
    for k in 0..5 {
        let angle = std::f64::consts::TAU * f64::from(k) / 5.0;
        text += &format!("v {:.4} {:.4} 0\n", angle.cos(), angle.sin());
    }
    text += "f";
    for i in 0..corners {
        text += &format!(" {}", 1 + (2 * i) % 5);
    }
    text.push('\n');
    text
}

#[test]
fn self_overlapping_polygon_is_fanned_within_the_work_budget() {
    const CORNERS: usize = 100_000;
    let text = repeated_pentagram(CORNERS);
    let started = std::time::Instant::now();
    let scene = import_obj_bytes(Path::new("pentagram.obj"), text.as_bytes(), None).unwrap();
    let elapsed = started.elapsed();
    let mesh = &scene.meshes[0];
    // Always n - 2 triangles, in file order, so triangle indices stay predictable.
    assert_eq!(mesh.indices.len(), 3 * (CORNERS - 2));
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.message.contains("fan-triangulated")),
        "{:?}",
        scene.warnings
    );
    // Generous (debug builds, a shared machine): unbounded, this took minutes.
    assert!(elapsed.as_secs() < 60, "{elapsed:?}");
}

#[test]
fn concave_star_polygon_stays_exact_within_the_work_budget() {
    // A star-shaped 5 000-gon with a radius that jumps at every vertex: every other
    // vertex is reflex, and a fan would leave the polygon. Ear clipping needs about 400
    // units of work per vertex here, inside the budget.
    const N: usize = 5_000;
    let mut text = String::new();
    let mut state: u32 = 12345;
    for i in 0..N {
        state = state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
        let radius = 0.2 + 0.8 * f64::from(state >> 16) / 65_536.0;
        let angle = std::f64::consts::TAU * i as f64 / N as f64;
        text += &format!(
            "v {:.6} {:.6} 0\n",
            radius * angle.cos(),
            radius * angle.sin()
        );
    }
    text += "f";
    for i in 1..=N {
        text += &format!(" {i}");
    }
    text.push('\n');
    let scene = import_obj_bytes(Path::new("star.obj"), text.as_bytes(), None).unwrap();
    assert!(
        !scene
            .warnings
            .iter()
            .any(|w| w.message.contains("fan-triangulated")),
        "{:?}",
        scene.warnings
    );
    let mesh = &scene.meshes[0];
    assert_eq!(mesh.indices.len(), 3 * (N - 2));
    // Every triangle keeps the polygon's (counter-clockwise) winding: none is flipped.
    for tri in mesh.indices.chunks(3) {
        let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[tri[k] as usize].as_dvec3());
        assert!((b - a).cross(c - a).z >= 0.0, "{tri:?}");
    }
}

// ---------------------------------------------------------------------------------------
// glTF: counts checked before anything is read
// ---------------------------------------------------------------------------------------

const TRIANGLE_BUFFER: &str = r#"{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}"#;

fn gltf_err(name: &str, json: &str, pointer: &str) -> String {
    let error = match import_gltf_bytes(Path::new(name), json.as_bytes(), None) {
        Ok(scene) => panic!("{name}: expected an error at {pointer}, got {scene:?}"),
        Err(error) => error,
    };
    check_gltf_error(&error, name);
    let text = error.to_string();
    match &error {
        ImportError::Gltf { pointer: p, .. } => assert_eq!(p, pointer, "{text}"),
        other => panic!("{other:?}"),
    }
    text
}

#[test]
fn zero_filled_accessor_counts_are_limited() {
    // 300 bytes that asked for 2^28 zero vertices (3 GiB) before the limit.
    let accessor = |count: usize| {
        format!(
            r#"{{"asset":{{"version":"2.0"}},
            "buffers":[{{"byteLength":4,"uri":"data:application/octet-stream;base64,AAAAAA=="}}],
            "bufferViews":[{{"buffer":0,"byteLength":4}}],
            "accessors":[{{"componentType":5126,"count":{count},"type":"VEC3","min":[0,0,0],"max":[0,0,0],
                "sparse":{{"count":0,"indices":{{"bufferView":0,"componentType":5125}},"values":{{"bufferView":0}}}}}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
            "nodes":[{{"mesh":0}}]}}"#
        )
    };
    for count in [MAX_ZERO_FILLED_ELEMENTS + 1, MAX_ELEMENTS] {
        let text = gltf_err("zeros.gltf", &accessor(count), "/accessors/0/count");
        assert!(text.contains("without a bufferView"), "{text}");
    }
    // Up to the limit, zeros are read (all at the origin).
    let scene = import_gltf_bytes(Path::new("zeros.gltf"), accessor(6).as_bytes(), None)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.meshes[0].positions.len(), 6);
}

#[test]
fn scene_wide_budgets_are_checked_on_declared_counts_before_reading() {
    // Primitive 0 is a real triangle; primitive 1 declares 2^28 vertices in a buffer that
    // is never loaded (so the check must come before reading).
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},
        "buffers":[{TRIANGLE_BUFFER},{{"byteLength":3221225472,"uri":"data:application/octet-stream;base64,"}}],
        "bufferViews":[{{"buffer":0,"byteLength":36}},{{"buffer":1,"byteLength":3221225472}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
                     {{"bufferView":1,"componentType":5126,"count":{MAX_ELEMENTS},"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}},{{"attributes":{{"POSITION":1}}}}]}}],
        "nodes":[{{"mesh":0}}]}}"#
    );
    let text = gltf_err(
        "vertices.gltf",
        &json,
        "/meshes/0/primitives/1/attributes/POSITION",
    );
    assert!(text.contains("vertices in all"), "{text}");

    // A strip of 2^27 indices would make 3 * (2^27 - 2) triangle-list indices.
    let strip = 1usize << 27;
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},
        "buffers":[{TRIANGLE_BUFFER},{{"byteLength":{strip},"uri":"data:application/octet-stream;base64,"}}],
        "bufferViews":[{{"buffer":0,"byteLength":36}},{{"buffer":1,"byteLength":{strip}}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
                     {{"bufferView":1,"componentType":5121,"count":{strip},"type":"SCALAR"}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1,"mode":5}}]}}],
        "nodes":[{{"mesh":0}}]}}"#
    );
    let text = gltf_err("strip.gltf", &json, "/meshes/0/primitives/0/indices");
    assert!(text.contains("triangle indices in all"), "{text}");

    // A NORMAL accessor whose count differs from POSITION's is refused unread.
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},
        "buffers":[{TRIANGLE_BUFFER},{{"byteLength":3221225472,"uri":"data:application/octet-stream;base64,"}}],
        "bufferViews":[{{"buffer":0,"byteLength":36}},{{"buffer":1,"byteLength":3221225472}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
                     {{"bufferView":1,"componentType":5126,"count":{MAX_ELEMENTS},"type":"VEC3"}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"NORMAL":1}}}}]}}],
        "nodes":[{{"mesh":0}}]}}"#
    );
    let text = gltf_err(
        "normals.gltf",
        &json,
        "/meshes/0/primitives/0/attributes/NORMAL",
    );
    assert!(text.contains("POSITION has 3"), "{text}");
}

// ---------------------------------------------------------------------------------------
// Depth: no recursion on depth from input
// ---------------------------------------------------------------------------------------

/// A glTF chain of `depth` nodes, each the only child of the one before; the last one
/// carries a triangle.
fn chain_json(depth: usize) -> String {
    let mut nodes = Vec::with_capacity(depth);
    for i in 0..depth {
        if i + 1 < depth {
            nodes.push(format!(
                r#"{{"children":[{}],"translation":[0,0,0.001]}}"#,
                i + 1
            ));
        } else {
            nodes.push(r#"{"mesh":0}"#.to_owned());
        }
    }
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{}],
        "buffers":[{TRIANGLE_BUFFER}],"bufferViews":[{{"buffer":0,"byteLength":36}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}]}}"#,
        nodes.join(",")
    )
}

#[test]
fn deep_chain_builds_edits_picks_and_drops_without_recursion() {
    // Run on a thread with a small stack (256 KiB): any recursion per level of the
    // 100 000-deep chain would overflow it.
    const DEPTH: usize = 100_000;
    let json = chain_json(DEPTH);
    std::thread::Builder::new()
        .stack_size(256 << 10)
        .spawn(move || {
            let imported = import_gltf_bytes(Path::new("chain.gltf"), json.as_bytes(), None)
                .unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(imported.nodes.len(), DEPTH);
            let mut scene = Scene::from_imported(imported).unwrap();
            let order = scene.depth_first();
            assert_eq!(order.len(), DEPTH);
            let (leaf, depth) = *order.last().unwrap();
            assert_eq!(depth, DEPTH - 1);
            // The leaf's world transform went through every level: 0.001 per level.
            let z = scene.node(leaf).unwrap().world_from_local().translation.z;
            let expected = f64::from(0.001f32) * (DEPTH - 1) as f64;
            assert!((z - expected).abs() < 1e-9, "{z} {expected}");
            let ray = Ray::new(DVec3::new(0.25, 0.25, z + 1.0), DVec3::NEG_Z).unwrap();
            let hit = scene.pick(&ray).expect("the leaf's triangle is hit");
            assert_eq!(hit.node, leaf);
            let path = scene.path(hit.node).unwrap();
            assert_eq!(path.matches('/').count(), DEPTH - 1);
            // An edit at the root updates the whole chain.
            let root = scene.roots()[0];
            let mut moved = *scene.node(root).unwrap().local_transform();
            moved.translation.x = 10.0;
            scene.set_local_transform(root, moved).unwrap();
            let x = scene.node(leaf).unwrap().world_from_local().translation.x;
            assert_eq!(x, 10.0);
            let removed = scene.remove(root).unwrap();
            drop(removed);
            assert_eq!(scene.nodes().count(), 0);
            drop(scene);
        })
        .unwrap()
        .join()
        .unwrap();
}

#[test]
fn deeply_nested_json_is_refused_without_overflowing_the_stack() {
    // serde_json's recursion limit (128) stops nesting in the typed model, in unknown
    // members and in extras alike.
    let deep = format!("{}{}", "[".repeat(100_000), "]".repeat(100_000));
    let cases = [
        format!(r#"{{"asset":{{"version":"2.0"}},"nodes":[{{"extras":{deep}}}]}}"#),
        format!(r#"{{"asset":{{"version":"2.0"}},"unknown":{deep}}}"#),
        format!(r#"{{"asset":{{"version":"2.0"}},"extras":{deep}}}"#),
        format!(r#"{{"asset":{{"version":"2.0"}},"nodes":[{{"children":{deep}}}]}}"#),
    ];
    std::thread::Builder::new()
        .stack_size(1 << 20)
        .spawn(move || {
            for json in cases {
                match import_gltf_bytes(Path::new("deep.gltf"), json.as_bytes(), None) {
                    Ok(_) => {}
                    Err(error) => check_gltf_error(&error, "deep.gltf"),
                }
            }
        })
        .unwrap()
        .join()
        .unwrap();
}
