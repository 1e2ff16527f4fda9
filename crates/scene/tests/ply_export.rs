//! PLY export: round trips through the PLY importer in world and local coordinates,
//! binary and ASCII, and `save_scene` with a `.ply` name.

use std::path::{Path, PathBuf};

use glam::{DQuat, DVec3, Vec3};
use riss_scene::import::ply::import_ply;
use riss_scene::persist::ply::{PlyEncoding, export_ply};
use riss_scene::persist::{ObjSpace, PersistError, save_scene};
use riss_scene::{Mesh, Scene, Transform};

mod common;

/// A fresh, empty folder for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("riss-ply-export-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A hierarchy far from the origin with a mirrored node, a non-uniform scale and
/// rotation, a mesh with its own normals used twice, a hidden node and a node without a
/// mesh.
fn scene() -> Scene {
    let mut scene = Scene::new();
    let cube = scene.add_mesh(common::unit_cube());
    let tilted: Vec<Vec3> = common::unit_cube()
        .positions()
        .iter()
        .map(|p| *p + Vec3::new(0.0, 0.25 * p.x, 0.0))
        .collect();
    let indices = common::unit_cube().triangles().concat();
    let normals = riss_scene::compute_vertex_normals(&tilted, &indices);
    let smooth = scene.add_mesh(
        Mesh::new(
            "smooth",
            tilted,
            &indices,
            Some(normals),
            [0.2, 0.4, 0.6, 1.0],
        )
        .unwrap(),
    );
    let root = scene
        .add_node(
            None,
            "site",
            Transform::from_translation(DVec3::new(100_000.1, 0.3, -1e-7)),
            None,
        )
        .unwrap();
    scene
        .add_node(
            Some(root),
            "mirrored",
            Transform {
                rotation: DQuat::from_rotation_y(0.3),
                scale: DVec3::new(1.0 / 3.0, 2.0, -0.7),
                translation: DVec3::X * std::f64::consts::PI,
            },
            Some(cube),
        )
        .unwrap();
    scene
        .add_node(
            Some(root),
            "smooth",
            Transform {
                rotation: DQuat::from_rotation_x(1.0 / 3.0),
                scale: DVec3::new(2.0, 1.0, 1.0),
                translation: DVec3::Z * 5.0,
            },
            Some(smooth),
        )
        .unwrap();
    let hidden = scene
        .add_node(
            Some(root),
            "hidden",
            Transform::from_translation(DVec3::Y),
            Some(smooth),
        )
        .unwrap();
    scene.set_visible(hidden, false).unwrap();
    scene
}

/// The nodes with triangles, in depth-first order: what the export merges.
fn parts(scene: &Scene) -> Vec<(riss_scene::NodeId, &Mesh)> {
    scene
        .depth_first()
        .into_iter()
        .filter_map(|(id, _)| {
            let mesh = scene.node(id)?.mesh().and_then(|m| scene.mesh(m))?;
            Some((id, mesh))
        })
        .collect()
}

#[test]
fn export_reimports_to_the_same_triangles_in_world_and_local_binary_and_ascii() {
    let dir = temp_dir("round-trip");
    let scene = scene();
    let parts = parts(&scene);
    assert_eq!(parts.len(), 3);
    for space in [ObjSpace::World, ObjSpace::Local] {
        for encoding in [PlyEncoding::BinaryLittleEndian, PlyEncoding::Ascii] {
            let path = dir.join(format!("{space:?}-{encoding:?}.ply"));
            export_ply(&scene, &path, space, encoding).unwrap();
            let imported = import_ply(&path).unwrap();
            assert!(imported.warnings.is_empty(), "{:?}", imported.warnings);
            let back = &imported.meshes[0];
            let mut vertex_base = 0;
            let mut triangle = 0;
            for (id, mesh) in &parts {
                let node = scene.node(*id).unwrap();
                let world = node.world_from_local();
                let mirrored = space == ObjSpace::World && world.matrix3.determinant() < 0.0;
                for t in 0..mesh.triangle_count() {
                    let mut expected = mesh.triangle_vertices(t);
                    let mut corners = mesh.triangles()[t];
                    if space == ObjSpace::World {
                        expected = expected.map(|p| world.transform_point3(p));
                    }
                    if mirrored {
                        expected.swap(1, 2);
                        corners.swap(1, 2);
                    }
                    let got = &back.indices[3 * triangle..3 * triangle + 3];
                    assert_eq!(
                        got,
                        corners.map(|i| i + vertex_base),
                        "{space:?} triangle {triangle}"
                    );
                    for (g, e) in got.iter().zip(expected) {
                        let g = back.positions[*g as usize].as_dvec3();
                        match space {
                            // Stored f32 values come back bit for bit.
                            ObjSpace::Local => assert_eq!(g, e),
                            // Written as double, read back into riss's f32 meshes.
                            ObjSpace::World => assert!(
                                (g - e).abs().max_element()
                                    <= f64::from(f32::EPSILON) * e.abs().max_element(),
                                "{g} vs {e}"
                            ),
                        }
                    }
                    triangle += 1;
                }
                // Normals: the mesh's own (or computed), through the inverse transpose in
                // world space; still facing out of a mirrored node.
                let normals = back.normals.as_ref().unwrap();
                let original = mesh.normals().map(<[Vec3]>::to_vec).unwrap_or_else(|| {
                    riss_scene::compute_vertex_normals(
                        mesh.positions(),
                        mesh.triangles().as_flattened(),
                    )
                });
                let inverse_transpose = node.local_from_world().unwrap().matrix3.transpose();
                for (k, n) in original.iter().enumerate() {
                    let expected = match space {
                        ObjSpace::World => (inverse_transpose * n.as_dvec3()).normalize(),
                        ObjSpace::Local => n.as_dvec3(),
                    };
                    let got = normals[vertex_base as usize + k].as_dvec3();
                    assert!(
                        (got - expected).length() < 1e-6,
                        "{space:?}: {got} vs {expected}"
                    );
                }
                vertex_base += mesh.positions().len() as u32;
            }
            assert_eq!(back.positions.len(), vertex_base as usize);
            assert_eq!(back.indices.len(), 3 * triangle);
        }
    }
}

#[test]
fn the_header_says_what_was_written() {
    let dir = temp_dir("header");
    let scene = scene();
    let header = |space, encoding| {
        let path = dir.join("h.ply");
        export_ply(&scene, &path, space, encoding).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let end = bytes
            .windows(11)
            .position(|w| w == b"end_header\n")
            .unwrap();
        String::from_utf8(bytes[..end].to_vec()).unwrap()
    };
    let world = header(ObjSpace::World, PlyEncoding::BinaryLittleEndian);
    assert!(
        world.starts_with(
            "ply\nformat binary_little_endian 1.0\ncomment riss PLY export, world coordinates\n"
        ),
        "{world}"
    );
    assert!(
        world.contains("element vertex 24\nproperty double x\n"),
        "{world}"
    );
    assert!(
        world.contains("element face 36\nproperty list uchar uint vertex_indices\n"),
        "{world}"
    );
    let local = header(ObjSpace::Local, PlyEncoding::Ascii);
    assert!(
        local.starts_with("ply\nformat ascii 1.0\ncomment riss PLY export, local coordinates\n"),
        "{local}"
    );
    assert!(local.contains("property float x\n"), "{local}");
}

#[test]
fn save_scene_writes_binary_ply_in_world_coordinates() {
    let dir = temp_dir("save");
    let scene = scene();
    let path = dir.join("scene.PLY");
    let stamp = save_scene(&scene, &path, None).unwrap();
    assert!(stamp.is_some());
    let bytes = std::fs::read(&path).unwrap();
    assert!(bytes.starts_with(b"ply\nformat binary_little_endian 1.0\n"));
    let back = Scene::from_imported(import_ply(&path).unwrap()).unwrap();
    assert_eq!(back.stats().stored_triangles, 36);
    // The whole scene, hidden node included, in world space.
    let world_vertices = parts(&scene).into_iter().flat_map(|(id, mesh)| {
        let world = scene.node(id).unwrap().world_from_local();
        mesh.positions()
            .iter()
            .map(move |p| world.transform_point3(p.as_dvec3()))
    });
    let expected = riss_math::DAabb::from_points(world_vertices);
    let got = back.visible_world_aabb();
    assert!(
        (got.min - expected.min).abs().max_element() < 1e-2,
        "{got:?} {expected:?}"
    );
    assert!(
        (got.max - expected.max).abs().max_element() < 1e-2,
        "{got:?} {expected:?}"
    );
}

#[test]
fn a_failed_export_is_an_error_naming_the_file_and_writes_nothing() {
    let dir = temp_dir("fail");
    let path = dir.join("missing-folder").join("scene.ply");
    let error = export_ply(&scene(), &path, ObjSpace::World, PlyEncoding::default()).unwrap_err();
    assert!(matches!(error, PersistError::Io { .. }), "{error}");
    assert!(error.to_string().contains("scene.ply"), "{error}");
    assert!(!Path::new(&path).exists());
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

#[test]
fn an_empty_scene_exports_an_empty_mesh() {
    let dir = temp_dir("empty");
    let path = dir.join("empty.ply");
    export_ply(
        &Scene::new(),
        &path,
        ObjSpace::Local,
        PlyEncoding::BinaryLittleEndian,
    )
    .unwrap();
    let imported = import_ply(&path).unwrap();
    assert!(imported.meshes.is_empty());
    assert!(
        imported
            .warnings
            .iter()
            .any(|w| w.message.contains("no vertices and no faces"))
    );
}
