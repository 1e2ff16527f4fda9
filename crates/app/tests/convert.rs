//! `riss convert` between OBJ, .gltf, .glb and STL.

use riss::cli::run_args;
use riss_scene::Scene;
use riss_scene::import::import_file;

fn run(args: &[&str]) -> (Result<(), riss::Error>, String, String) {
    let mut out = Vec::new();
    let mut err = Vec::new();
    let mut full = vec!["riss"];
    full.extend_from_slice(args);
    let result = run_args(
        full.iter().map(std::ffi::OsString::from),
        &mut out,
        &mut err,
    );
    (
        result,
        String::from_utf8(out).unwrap(),
        String::from_utf8(err).unwrap(),
    )
}

fn load(path: &std::path::Path) -> Scene {
    Scene::from_imported(import_file(path).unwrap()).unwrap()
}

#[test]
fn converts_through_every_format_and_keeps_the_triangles() {
    let dir = std::env::temp_dir().join(format!("riss-convert-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let glb = dir.join("scene.glb");
    let gltf = dir.join("scene.gltf");
    let obj = dir.join("scene.obj");
    let (result, out, _) = run(&["convert", "default", glb.to_str().unwrap()]);
    result.unwrap();
    assert!(
        out.contains("16 nodes") && out.contains("260 triangles"),
        "{out}"
    );
    run(&["convert", glb.to_str().unwrap(), gltf.to_str().unwrap()])
        .0
        .unwrap();
    run(&["convert", gltf.to_str().unwrap(), obj.to_str().unwrap()])
        .0
        .unwrap();
    assert!(dir.join("scene.mtl").exists());
    let from_glb = load(&glb);
    let from_gltf = load(&gltf);
    let paths = |s: &Scene| {
        s.depth_first()
            .into_iter()
            .map(|(id, _)| s.path(id).unwrap())
            .collect::<Vec<_>>()
    };
    assert_eq!(paths(&from_glb), paths(&from_gltf));
    assert_eq!(from_glb.stats(), from_gltf.stats());
    // OBJ flattens the hierarchy into world-space groups: every drawn triangle survives.
    let from_obj = load(&obj);
    assert_eq!(
        from_obj.stats().stored_triangles,
        from_glb.stats().instanced_triangles
    );
    let (a, b) = (from_glb.visible_world_aabb(), from_obj.visible_world_aabb());
    // The OBJ also has the hidden cover; its box is at least the visible one.
    assert!(
        b.min.cmple(a.min + 1e-6).all() && b.max.cmpge(a.max - 1e-6).all(),
        "{a:?} {b:?}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn converts_to_ply_in_world_or_local_coordinates_and_back() {
    let dir = std::env::temp_dir().join(format!("riss-convert-ply-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = |name: &str| dir.join(name).to_str().unwrap().to_owned();
    run(&["convert", "default", &path("source.glb")]).0.unwrap();
    let (result, out, _) = run(&["convert", "default", &path("world.ply")]);
    result.unwrap();
    assert!(out.contains("260 triangles"), "{out}");
    run(&["convert", "-", &path("local.ply"), "--local"])
        .0
        .unwrap();
    run(&["convert", &path("world.ply"), &path("back.glb")])
        .0
        .unwrap();
    assert!(
        std::fs::read(path("world.ply"))
            .unwrap()
            .starts_with(b"ply\nformat binary_little_endian 1.0\n")
    );
    let source = load(&dir.join("source.glb"));
    let world = load(&dir.join("world.ply"));
    let local = load(&dir.join("local.ply"));
    // One mesh with every drawn triangle (hidden ones too), placed in world space.
    assert_eq!(world.stats().meshes, 1);
    assert_eq!(
        world.stats().stored_triangles,
        source.stats().instanced_triangles
    );
    assert_eq!(load(&dir.join("back.glb")).stats(), world.stats());
    let (a, b) = (source.visible_world_aabb(), world.visible_world_aabb());
    assert!(
        b.min.cmple(a.min + 1e-5).all() && b.max.cmpge(a.max - 1e-5).all(),
        "{a:?} {b:?}"
    );
    // Local coordinates leave out every node's placement.
    assert_eq!(
        local.stats().stored_triangles,
        world.stats().stored_triangles
    );
    assert_ne!(local.visible_world_aabb(), b);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_outputs_are_clear_errors_and_write_nothing() {
    let dir = std::env::temp_dir().join(format!("riss-convert-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let step = dir.join("scene.step");
    let (result, _, _) = run(&["convert", "-", step.to_str().unwrap()]);
    let message = result.unwrap_err().to_string();
    assert!(
        message.contains("scene.step") && message.contains("unsupported"),
        "{message}"
    );
    assert!(!step.exists());
    let (result, _, _) = run(&[
        "convert",
        "-",
        dir.join("x.obj").to_str().unwrap(),
        "--ascii",
    ]);
    assert!(result.unwrap_err().to_string().contains("--ascii"));
    let (result, _, _) = run(&[
        "convert",
        "-",
        dir.join("x.glb").to_str().unwrap(),
        "--local",
    ]);
    assert!(result.unwrap_err().to_string().contains("--local"));
    let (result, _, _) = run(&[
        "convert",
        dir.join("missing.obj").to_str().unwrap(),
        dir.join("y.glb").to_str().unwrap(),
    ]);
    assert!(result.unwrap_err().to_string().contains("missing.obj"));
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "nothing written"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Every triangle of a scene in world coordinates, nodes depth-first.
fn world_triangles(scene: &Scene) -> Vec<[glam::DVec3; 3]> {
    let mut triangles = Vec::new();
    for (id, _) in scene.depth_first() {
        let node = scene.node(id).unwrap();
        let Some(mesh) = node.mesh().and_then(|m| scene.mesh(m)) else {
            continue;
        };
        let world = node.world_from_local();
        for t in 0..mesh.triangle_count() {
            triangles.push(mesh.triangle_vertices(t).map(|p| world.transform_point3(p)));
        }
    }
    triangles
}

fn assert_same_triangles(got: &[[glam::DVec3; 3]], expected: &[[glam::DVec3; 3]]) {
    assert_eq!(got.len(), expected.len());
    for (t, (g, e)) in got.iter().zip(expected).enumerate() {
        for (g, e) in g.iter().zip(e) {
            assert!(
                (*g - *e).abs().max_element() <= 1e-6 * (1.0 + e.abs().max_element()),
                "triangle {t}: {g} vs {e}"
            );
        }
    }
}

#[test]
fn obj_to_stl_keeps_world_placement_binary_and_ascii() {
    let dir = std::env::temp_dir().join(format!("riss-convert-stl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let obj = dir.join("in.obj");
    run(&["convert", "default", obj.to_str().unwrap()])
        .0
        .unwrap();
    let from_obj = load(&obj);
    let expected = world_triangles(&from_obj);
    for (name, flags) in [("out.stl", &[][..]), ("out-ascii.STL", &["--ascii"][..])] {
        let stl = dir.join(name);
        let mut args = vec!["convert", obj.to_str().unwrap(), stl.to_str().unwrap()];
        args.extend_from_slice(flags);
        let (result, out, _) = run(&args);
        result.unwrap();
        assert!(out.contains("triangles"), "{out}");
        let bytes = std::fs::read(&stl).unwrap();
        assert_eq!(bytes.starts_with(b"solid "), !flags.is_empty(), "{name}");
        let from_stl = load(&stl);
        assert_same_triangles(&world_triangles(&from_stl), &expected);
    }
    // --local writes each node's own frame: the default scene's placed parts move.
    let local = dir.join("local.stl");
    run(&["convert", "default", local.to_str().unwrap(), "--local"])
        .0
        .unwrap();
    let world = dir.join("world.stl");
    run(&["convert", "default", world.to_str().unwrap()])
        .0
        .unwrap();
    let (local, world) = (load(&local), load(&world));
    assert_eq!(
        local.stats().stored_triangles,
        world.stats().stored_triangles
    );
    assert_ne!(local.visible_world_aabb(), world.visible_world_aabb());
    std::fs::remove_dir_all(&dir).unwrap();
}
