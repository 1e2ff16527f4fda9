//! Saving: glTF round trips (bit-exact transforms, stable bytes), the Khronos validator,
//! OBJ and STL export, crash-safe writes (a child killed mid-save), changed-on-disk detection and
//! autosave.

use std::path::{Path, PathBuf};
use std::time::Duration;

use glam::{DQuat, DVec3, Vec3};
use riss_scene::import::{gltf::import_gltf_bytes, import_file, obj::import_obj, stl::import_stl};
use riss_scene::persist::autosave::{Autosaver, check_recovery, recovery_path};
use riss_scene::persist::{
    FileStamp, ObjSpace, PersistError, atomic_write, gltf,
    obj::export_obj,
    save_scene,
    stl::{StlEncoding, export_stl},
};
use riss_scene::{Mesh, Scene, Transform};

mod common;

/// A fresh, empty folder for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("riss-persist-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn default_scene() -> Scene {
    let bytes = include_bytes!("../../../assets/default_scene.gltf");
    Scene::from_imported(import_gltf_bytes(Path::new("default_scene.gltf"), bytes, None).unwrap())
        .unwrap()
}

/// A scene with awkward values: f64 transforms that f32 cannot hold, a mirror, zero
/// scale, a hidden subtree, instancing, normals and colours.
fn awkward_scene() -> Scene {
    let mut scene = Scene::new();
    let cube = scene.add_mesh(common::unit_cube());
    let normals = riss_scene::compute_vertex_normals(
        common::unit_cube().positions(),
        &common::unit_cube().triangles().concat(),
    );
    let smooth = scene.add_mesh(
        Mesh::new(
            "smooth cube",
            common::unit_cube().positions().to_vec(),
            &common::unit_cube().triangles().concat(),
            Some(normals),
            [0.2, 0.4, 0.6, 1.0],
        )
        .unwrap(),
    );
    let root = scene
        .add_node(
            None,
            "site",
            Transform::from_translation(DVec3::new(100_000.1, 0.1 + 0.2, -1e-7)),
            None,
        )
        .unwrap();
    let a = scene
        .add_node(
            Some(root),
            "arm Ä",
            Transform {
                rotation: DQuat::from_rotation_y(0.3) * DQuat::from_rotation_x(1.0 / 3.0),
                scale: DVec3::new(1.0 / 3.0, 2.0, -0.7),
                translation: DVec3::X * std::f64::consts::PI,
            },
            Some(cube),
        )
        .unwrap();
    scene
        .add_node(
            Some(a),
            "flat",
            Transform {
                scale: DVec3::new(1.0, 0.0, 1.0),
                ..Transform::IDENTITY
            },
            Some(smooth),
        )
        .unwrap();
    let hidden = scene
        .add_node(
            Some(root),
            "hidden",
            Transform::from_translation(DVec3::Y),
            Some(cube),
        )
        .unwrap();
    scene
        .add_node(
            Some(hidden),
            "child of hidden",
            Transform::IDENTITY,
            Some(smooth),
        )
        .unwrap();
    scene.set_visible(hidden, false).unwrap();
    scene
        .add_node(None, "second root", Transform::IDENTITY, None)
        .unwrap();
    scene
}

/// Everything a round trip must keep, in depth-first order.
fn describe(scene: &Scene) -> Vec<String> {
    scene
        .depth_first()
        .into_iter()
        .map(|(id, depth)| {
            let node = scene.node(id).unwrap();
            let t = node.local_transform();
            let bits: Vec<u64> = t
                .translation
                .to_array()
                .into_iter()
                .chain(t.rotation.to_array())
                .chain(t.scale.to_array())
                .map(f64::to_bits)
                .collect();
            let mesh = node.mesh().and_then(|m| scene.mesh(m)).map(|m| {
                let triangles: Vec<[[f32; 3]; 3]> = m
                    .triangles()
                    .iter()
                    .map(|t| t.map(|i| m.positions()[i as usize].to_array()))
                    .collect();
                format!("{} {:?} {:?}", m.name(), m.color(), triangles)
            });
            format!(
                "{depth} {} visible {} trs {bits:?} mesh {mesh:?}",
                node.name(),
                node.visible()
            )
        })
        .collect()
}

fn reload_glb(bytes: &[u8]) -> Scene {
    Scene::from_imported(import_gltf_bytes(Path::new("saved.glb"), bytes, None).unwrap()).unwrap()
}

#[test]
fn glb_round_trip_is_exact_and_stable() {
    for scene in [default_scene(), awkward_scene()] {
        let bytes = gltf::to_glb(&scene).unwrap();
        let back = reload_glb(&bytes);
        assert_eq!(describe(&back), describe(&scene));
        // Normals that exist are kept exactly.
        for ((_, a), (_, b)) in scene.meshes().zip(back.meshes()) {
            if let Some(normals) = a.normals() {
                assert_eq!(Some(normals), b.normals());
            }
        }
        // Instancing survives: as many meshes as before.
        assert_eq!(back.stats().meshes, scene.stats().meshes);
        let again = gltf::to_glb(&back).unwrap();
        if again != bytes {
            let json = |b: &[u8]| {
                String::from_utf8_lossy(
                    &b[20..20 + u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize],
                )
                .into_owned()
            };
            let (a, b) = (json(&bytes), json(&again));
            let at = a
                .bytes()
                .zip(b.bytes())
                .position(|(x, y)| x != y)
                .unwrap_or(a.len().min(b.len()));
            let first = bytes.iter().zip(&again).position(|(x, y)| x != y);
            eprintln!(
                "lengths {} {} first differing byte {first:?}: {:?} vs {:?}",
                bytes.len(),
                again.len(),
                first.map(|f| &bytes[f..f + 16]),
                first.map(|f| &again[f..f + 16])
            );
            panic!(
                "saving the loaded file again changed the bytes; JSON differs at {at}: {:?} vs {:?}",
                &a[at.saturating_sub(80)..(at + 80).min(a.len())],
                &b[at.saturating_sub(80)..(at + 80).min(b.len())]
            );
        }
        // The embedded-buffer .gltf form round-trips the same way.
        let text = gltf::to_gltf_embedded(&scene).unwrap();
        let from_text =
            Scene::from_imported(import_gltf_bytes(Path::new("saved.gltf"), &text, None).unwrap())
                .unwrap();
        assert_eq!(describe(&from_text), describe(&scene));
        assert!(
            gltf::to_gltf_embedded(&from_text).unwrap() == text,
            "the .gltf form is stable too"
        );
    }
}

#[test]
fn edited_f32_transform_wins_over_stale_exact_extras() {
    // Another tool that changes the node's translation but keeps riss's extras must not
    // have its edit undone by the stale f64 values.
    let mut scene = Scene::new();
    scene
        .add_node(
            None,
            "n",
            Transform::from_translation(DVec3::new(0.1, 0.2, 0.3)),
            None,
        )
        .unwrap();
    let mut document: serde_json::Value =
        serde_json::from_slice(&gltf::to_gltf_embedded(&scene).unwrap()).unwrap();
    assert!(document["nodes"][0]["extras"]["riss"]["trs"].is_array());
    document["nodes"][0]["translation"][0] = serde_json::json!(5.0);
    let edited = serde_json::to_string(&document).unwrap();
    let back = Scene::from_imported(
        import_gltf_bytes(Path::new("edited.gltf"), edited.as_bytes(), None).unwrap(),
    )
    .unwrap();
    let t = back
        .node(back.roots()[0])
        .unwrap()
        .local_transform()
        .translation;
    assert_eq!(t.x, 5.0, "{t}");
}

fn validator_script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tools/gltf-validator/validate.mjs")
}

#[test]
fn written_files_pass_the_khronos_validator() {
    let script = validator_script();
    let modules = script.parent().unwrap().join("node_modules/gltf-validator");
    assert!(
        modules.exists(),
        "the glTF validator is not installed: run `npm ci --prefix tools/gltf-validator` (scripts/test does this)"
    );
    let dir = temp_dir("validator");
    let mut files = Vec::new();
    let meshes = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/meshes");
    let mut scenes = vec![
        ("default".to_string(), default_scene()),
        ("awkward".to_string(), awkward_scene()),
    ];
    for entry in std::fs::read_dir(&meshes).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "obj") {
            let scene = Scene::from_imported(import_obj(&path).unwrap()).unwrap();
            scenes.push((
                path.file_stem().unwrap().to_string_lossy().into_owned(),
                scene,
            ));
        }
    }
    assert!(scenes.len() >= 8);
    for (name, scene) in &scenes {
        for extension in ["glb", "gltf"] {
            let file = dir.join(format!("{name}.{extension}"));
            save_scene(scene, &file, None).unwrap();
            files.push(file);
        }
    }
    let output = std::process::Command::new("node")
        .arg(&script)
        .args(&files)
        .output()
        .expect("node runs");
    let report = String::from_utf8_lossy(&output.stdout);
    let mut checked = 0;
    for line in report.lines() {
        let value: serde_json::Value = serde_json::from_str(line).unwrap();
        assert_eq!(value["errors"], 0, "{line}");
        checked += 1;
    }
    assert_eq!(
        checked,
        files.len(),
        "{report}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(output.status.success());
}

#[test]
fn obj_export_reimports_to_the_same_triangles() {
    let dir = temp_dir("obj");
    let scene = awkward_scene();
    for space in [ObjSpace::World, ObjSpace::Local] {
        let path = dir.join(format!("{space:?}.obj"));
        export_obj(&scene, &path, space).unwrap();
        assert!(path.with_extension("mtl").exists());
        let back = Scene::from_imported(import_obj(&path).unwrap()).unwrap();
        // One group per node with triangles, named by its path, in depth-first order.
        let exported: Vec<_> = scene
            .depth_first()
            .into_iter()
            .filter_map(|(id, _)| scene.node(id).unwrap().mesh().map(|m| (id, m)))
            .collect();
        let groups: Vec<_> = back.depth_first().into_iter().skip(1).collect();
        assert_eq!(groups.len(), exported.len());
        for ((id, mesh_id), (group, _)) in exported.iter().zip(&groups) {
            let node = scene.node(*id).unwrap();
            assert_eq!(
                back.node(*group).unwrap().name(),
                scene.path(*id).unwrap().replace(' ', "_")
            );
            let original = scene.mesh(*mesh_id).unwrap();
            let reread = back
                .mesh(back.node(*group).unwrap().mesh().unwrap())
                .unwrap();
            assert_eq!(reread.triangle_count(), original.triangle_count());
            assert_eq!(reread.color()[..3], original.color()[..3]);
            let world = node.world_from_local();
            let mirrored = space == ObjSpace::World && world.matrix3.determinant() < 0.0;
            for t in 0..original.triangle_count() {
                let mut expected = original.triangle_vertices(t);
                if space == ObjSpace::World {
                    expected = expected.map(|p| world.transform_point3(p));
                }
                if mirrored {
                    expected.swap(1, 2);
                }
                let got = reread.triangle_vertices(t);
                for (g, e) in got.iter().zip(&expected) {
                    assert!(
                        (*g - *e).abs().max_element() <= 1e-7 * (1.0 + e.abs().max_element()),
                        "{space:?} triangle {t}: {g} vs {e}"
                    );
                }
            }
        }
    }
}

/// Every exported node's triangles as they should come back from an STL export: world or
/// local corners, winding reversed for mirrored nodes in world space; with the node's path.
fn expected_stl_triangles(scene: &Scene, space: ObjSpace) -> Vec<(String, Vec<[DVec3; 3]>)> {
    let mut nodes = Vec::new();
    for (id, _) in scene.depth_first() {
        let node = scene.node(id).unwrap();
        let Some(mesh) = node.mesh().and_then(|m| scene.mesh(m)) else {
            continue;
        };
        let world = node.world_from_local();
        let mirrored = space == ObjSpace::World && world.matrix3.determinant() < 0.0;
        let triangles = (0..mesh.triangle_count())
            .map(|t| {
                let mut corners = mesh.triangle_vertices(t);
                if space == ObjSpace::World {
                    corners = corners.map(|p| world.transform_point3(p));
                }
                if mirrored {
                    corners.swap(1, 2);
                }
                corners
            })
            .collect();
        nodes.push((scene.path(id).unwrap(), triangles));
    }
    nodes
}

/// Asserts that `got` equals `expected` to f32 precision (the file holds f32 values).
fn assert_same_corners(got: [DVec3; 3], expected: [DVec3; 3], what: &str) {
    for (g, e) in got.iter().zip(&expected) {
        assert!(
            (*g - *e).abs().max_element() <= 1e-7 * (1.0 + e.abs().max_element()),
            "{what}: {g} vs {e}"
        );
    }
}

#[test]
fn stl_export_reimports_to_the_same_triangles() {
    let dir = temp_dir("stl");
    let scene = awkward_scene();
    for space in [ObjSpace::World, ObjSpace::Local] {
        let expected = expected_stl_triangles(&scene, space);
        assert!(expected.len() > 1);
        // Binary: one solid, every node's triangles in depth-first order.
        let path = dir.join(format!("{space:?}.stl"));
        export_stl(&scene, &path, space, StlEncoding::Binary).unwrap();
        let all: Vec<[DVec3; 3]> = expected.iter().flat_map(|(_, t)| t.clone()).collect();
        let size = std::fs::metadata(&path).unwrap().len();
        assert_eq!(size, 84 + 50 * all.len() as u64);
        let back = Scene::from_imported(import_stl(&path).unwrap()).unwrap();
        let (_, node) = back.nodes().next().unwrap();
        assert_eq!(node.name(), "riss STL export");
        let mesh = back.mesh(node.mesh().unwrap()).unwrap();
        assert_eq!(mesh.triangle_count(), all.len());
        for (t, corners) in all.iter().enumerate() {
            assert_same_corners(
                mesh.triangle_vertices(t),
                *corners,
                &format!("{space:?} {t}"),
            );
        }
        // ASCII: one solid per node, named by its path.
        let path = dir.join(format!("{space:?}-ascii.stl"));
        export_stl(&scene, &path, space, StlEncoding::Ascii).unwrap();
        let back = Scene::from_imported(import_stl(&path).unwrap()).unwrap();
        let roots: Vec<_> = back.roots().to_vec();
        assert_eq!(roots.len(), expected.len());
        for (root, (name, triangles)) in roots.iter().zip(&expected) {
            let node = back.node(*root).unwrap();
            assert_eq!(node.name(), name);
            let mesh = back.mesh(node.mesh().unwrap()).unwrap();
            assert_eq!(mesh.triangle_count(), triangles.len());
            for (t, corners) in triangles.iter().enumerate() {
                assert_same_corners(mesh.triangle_vertices(t), *corners, &format!("{name} {t}"));
            }
        }
    }
}

#[test]
fn stl_saved_by_extension_keeps_world_placement_and_a_single_node_name() {
    let dir = temp_dir("stl-save");
    let mut scene = Scene::new();
    let cube = scene.add_mesh(common::unit_cube());
    let placed = Transform::from_translation(DVec3::new(10.0, -2.0, 3.5));
    scene
        .add_node(None, "solid bracket", placed, Some(cube))
        .unwrap();
    let path = dir.join("bracket.STL");
    save_scene(&scene, &path, None).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    // Binary, and not mistaken for ASCII by readers that trust the first word.
    assert_eq!(bytes.len(), 84 + 50 * 12);
    assert!(!bytes.starts_with(b"solid"));
    let back = Scene::from_imported(import_file(&path).unwrap()).unwrap();
    let (_, node) = back.nodes().next().unwrap();
    assert_eq!(
        node.name(),
        "solid bracket".trim_start_matches("solid ").trim()
    );
    let mesh = back.mesh(node.mesh().unwrap()).unwrap();
    let original = scene.mesh(cube).unwrap();
    for t in 0..12 {
        let expected = original
            .triangle_vertices(t)
            .map(|p| p + DVec3::new(10.0, -2.0, 3.5));
        assert_same_corners(mesh.triangle_vertices(t), expected, &format!("{t}"));
    }
    // An empty scene writes a valid, empty file in both encodings.
    let empty = Scene::new();
    for encoding in [StlEncoding::Binary, StlEncoding::Ascii] {
        let path = dir.join(format!("empty-{encoding:?}.stl"));
        export_stl(&empty, &path, ObjSpace::World, encoding).unwrap();
        let imported = import_stl(&path).unwrap();
        assert!(imported.meshes.is_empty());
    }
}

#[test]
fn atomic_write_failure_keeps_the_old_file() {
    let dir = temp_dir("atomic");
    let target = dir.join("scene.glb");
    std::fs::write(&target, b"old content").unwrap();
    let result = atomic_write(&target, |w| {
        w.write_all(b"half of the new")?;
        Err(std::io::Error::other("disk full"))
    });
    assert!(matches!(result, Err(PersistError::Io { .. })));
    assert_eq!(std::fs::read(&target).unwrap(), b"old content");
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers.len(), 1, "no temporary file left: {leftovers:?}");
    atomic_write(&target, |w| w.write_all(b"new content")).unwrap();
    assert_eq!(std::fs::read(&target).unwrap(), b"new content");
    let error = atomic_write(&dir.join("missing-folder/x.glb"), |w| w.write_all(b"x")).unwrap_err();
    assert!(error.to_string().contains("missing-folder"), "{error}");
}

#[test]
fn a_file_changed_on_disk_is_not_overwritten() {
    let dir = temp_dir("stamp");
    let path = dir.join("scene.glb");
    let scene = awkward_scene();
    let stamp = save_scene(&scene, &path, None).unwrap().unwrap();
    assert_eq!(FileStamp::of(&path).unwrap(), Some(stamp));
    // Saving again over our own file is fine and gives the new stamp.
    let stamp = save_scene(&scene, &path, Some(&stamp)).unwrap().unwrap();
    // Someone else rewrites it (same length even): refused, and the file keeps their data.
    let mut theirs = std::fs::read(&path).unwrap();
    let last = theirs.len() - 1;
    theirs[last] ^= 0xFF;
    std::fs::write(&path, &theirs).unwrap();
    let error = save_scene(&scene, &path, Some(&stamp)).unwrap_err();
    assert!(
        matches!(error, PersistError::ChangedOnDisk { .. }),
        "{error}"
    );
    assert!(error.to_string().contains("scene.glb"));
    assert_eq!(std::fs::read(&path).unwrap(), theirs);
    // A deleted file counts as changed, too.
    std::fs::remove_file(&path).unwrap();
    assert!(matches!(
        save_scene(&scene, &path, Some(&stamp)),
        Err(PersistError::ChangedOnDisk { .. })
    ));
    assert!(matches!(
        save_scene(&scene, &dir.join("x.step"), None),
        Err(PersistError::UnsupportedFormat { .. })
    ));
}

/// A scene big enough that saving takes a while (the kill must land mid-write).
fn big_scene(seed: f32) -> Scene {
    let n = 160;
    let mut positions = Vec::with_capacity((n + 1) * (n + 1));
    for i in 0..=n {
        for j in 0..=n {
            positions.push(Vec3::new(
                i as f32,
                ((i * j) as f32 * 0.01 + seed).sin(),
                j as f32,
            ));
        }
    }
    let mut indices = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let a = (i * (n + 1) + j) as u32;
            indices.extend([
                a,
                a + n as u32 + 1,
                a + 1,
                a + 1,
                a + n as u32 + 1,
                a + n as u32 + 2,
            ]);
        }
    }
    let mut scene = Scene::new();
    let mesh = scene
        .add_mesh(Mesh::new("terrain", positions, &indices, None, [0.5, 0.5, 0.5, 1.0]).unwrap());
    for k in 0..20 {
        scene
            .add_node(
                None,
                format!("tile{k}"),
                Transform::from_translation(DVec3::X * k as f64 * 200.0),
                Some(mesh),
            )
            .unwrap();
    }
    scene
}

/// Run as a child process by `killing_a_save_never_leaves_a_torn_file`: saves the "new"
/// scene over the target again and again until killed.
#[test]
fn crash_child_saves_forever() {
    let Ok(target) = std::env::var("RISS_CRASH_CHILD_TARGET") else {
        return;
    };
    let scene = big_scene(1.0);
    eprintln!("child ready");
    loop {
        save_scene(&scene, Path::new(&target), None).unwrap();
    }
}

#[test]
fn killing_a_save_never_leaves_a_torn_file() {
    let dir = temp_dir("crash");
    let target = dir.join("scene.glb");
    let old = gltf::to_glb(&big_scene(0.0)).unwrap();
    let new = gltf::to_glb(&big_scene(1.0)).unwrap();
    assert!(
        old.len() > 800_000,
        "large enough to be caught mid-write: {}",
        old.len()
    );
    std::fs::write(&target, &old).unwrap();
    let mut seen_new = 0;
    let mut state = 0x1234_5678_u64;
    for round in 0..25 {
        let mut child = std::process::Command::new(std::env::current_exe().unwrap())
            .args([
                "--exact",
                "crash_child_saves_forever",
                "--nocapture",
                "--test-threads=1",
            ])
            .env("RISS_CRASH_CHILD_TARGET", &target)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        std::thread::sleep(Duration::from_millis(50 + state % 400));
        child.kill().unwrap();
        child.wait().unwrap();
        let content = std::fs::read(&target).unwrap();
        assert!(
            content == old || content == new,
            "round {round}: torn file of {} bytes",
            content.len()
        );
        seen_new += usize::from(content == new);
        // The file always loads.
        reload_glb(&content);
    }
    eprintln!("{seen_new} of 25 kills left the new file, the rest the old one");
    // Temporary files of killed writers remain (each one is a kill that landed mid-write);
    // they never replace the target.
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names
            .iter()
            .all(|name| name == "scene.glb" || name.starts_with(".scene.glb.tmp-")),
        "{names:?}"
    );
    let torn_temporaries = names.len() - 1;
    eprintln!("{torn_temporaries} kills interrupted a write");
    assert!(
        torn_temporaries >= 3,
        "too few kills landed mid-write ({torn_temporaries}) for the test to mean anything"
    );
}

#[test]
fn autosave_coalesces_writes_and_offers_recovery() {
    let dir = temp_dir("autosave");
    let scene_path = dir.join("model.glb");
    let recovery = recovery_path(Some(&scene_path), &dir);
    assert_eq!(recovery, dir.join(".model.glb.recovery.glb"));
    assert_eq!(
        recovery_path(None, &dir),
        dir.join(".untitled.recovery.glb")
    );
    let mut scene = awkward_scene();
    save_scene(&scene, &scene_path, None).unwrap();
    assert_eq!(
        check_recovery(Some(&scene_path), &recovery),
        None,
        "no recovery file yet"
    );
    std::thread::sleep(Duration::from_millis(20));
    let autosaver = Autosaver::new(recovery.clone(), Duration::from_millis(400)).unwrap();
    // Fifty edits in quick succession: the first is written at once, the rest coalesce
    // into at most one more write per interval.
    let root = scene.roots()[0];
    for k in 0..50 {
        scene.rename(root, format!("site {k}")).unwrap();
        autosaver.scene_changed(scene.clone());
    }
    std::thread::sleep(Duration::from_millis(100));
    let early = autosaver.status().writes;
    assert!(early <= 2, "{early} writes for 50 quick edits");
    autosaver.flush();
    let status = autosaver.status();
    assert!(
        status.writes <= 3 && status.writes >= 1 && status.last_error.is_none(),
        "{status:?}"
    );
    // The recovery file holds the newest state, and is offered because it is newer.
    let recovered = Scene::from_imported(import_file(&recovery).unwrap()).unwrap();
    assert_eq!(
        recovered.node(recovered.roots()[0]).unwrap().name(),
        "site 49"
    );
    let offer = check_recovery(Some(&scene_path), &recovery).expect("newer recovery is offered");
    assert_eq!(offer.recovery, recovery);
    // Saving the scene makes the recovery file stale; discarding deletes it.
    std::thread::sleep(Duration::from_millis(20));
    save_scene(&scene, &scene_path, None).unwrap();
    assert_eq!(check_recovery(Some(&scene_path), &recovery), None);
    autosaver.discard();
    assert!(!recovery.exists());
    // Dropping the autosaver writes what is pending.
    scene.rename(root, "last words").unwrap();
    autosaver.scene_changed(scene.clone());
    drop(autosaver);
    let recovered = Scene::from_imported(import_file(&recovery).unwrap()).unwrap();
    assert_eq!(
        recovered.node(recovered.roots()[0]).unwrap().name(),
        "last words"
    );
    // A missing scene file (never saved, or deleted) with a recovery file: offered.
    assert!(check_recovery(Some(&dir.join("gone.glb")), &recovery).is_some());
}
