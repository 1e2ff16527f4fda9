//! What the fuzz targets check, shared by all of them (see `docs/fuzzing.md`).
//!
//! An input passes when the importer returns either a clear error or a scene that keeps
//! every promise [`ImportedScene`] documents, that [`Scene::from_imported`] accepts, and
//! that survives a handful of picks. Anything else panics, and libFuzzer reports the
//! input: libfuzzer-sys installs a panic hook that aborts, so a panic is caught even where
//! the importer itself would turn it into an error with `catch_unwind`.

use std::path::Path;

use glam::DVec3;
use riss_math::{Plane, Ray};
use riss_scene::import::ply::{self, BodyOffset, PlyLocation};
use riss_scene::import::{ImportError, ImportedScene, gltf, obj, stl};
use riss_scene::{PickOptions, Scene};

/// The file name the inputs are imported under (it must appear in every message).
pub const OBJ_NAME: &str = "fuzz.obj";
/// The file name glTF inputs are imported under.
pub const GLTF_NAME: &str = "fuzz.gltf";
/// The file name STL inputs are imported under.
pub const STL_NAME: &str = "fuzz.stl";
/// The file name PLY inputs are imported under (its stem, `fuzz`, names the node and mesh).
pub const PLY_NAME: &str = "fuzz.ply";

/// Imports `data` as OBJ (no material folder, so no file is opened) and checks the result.
pub fn check_obj(data: &[u8]) {
    match obj::import_obj_bytes(Path::new(OBJ_NAME), data, None) {
        Ok(imported) => check_scene(imported),
        Err(error) => check_obj_error(&error),
    }
}

/// Imports `data` as glTF or GLB (no base folder: external buffers are refused) and checks
/// the result.
pub fn check_gltf(data: &[u8]) {
    match gltf::import_gltf_bytes(Path::new(GLTF_NAME), data, None) {
        Ok(imported) => check_scene(imported),
        Err(error) => check_gltf_error(&error),
    }
}

/// Imports `data` as STL (binary or ASCII) and checks the result.
pub fn check_stl(data: &[u8]) {
    match stl::import_stl_bytes(Path::new(STL_NAME), data) {
        Ok(imported) => {
            check_stl_scene(&imported, data);
            check_scene(imported);
        }
        Err(error) => check_stl_error(&error, data.len()),
    }
}

/// What an STL import promises beyond the general invariants: one root node per solid,
/// three vertices per facet in order, a unit (or fallback) normal per vertex, and for a
/// binary file, exactly the facets its size holds.
pub fn check_stl_scene(imported: &ImportedScene, data: &[u8]) {
    assert!(!imported.nodes.is_empty(), "an STL import without nodes");
    for node in &imported.nodes {
        assert!(node.parent.is_none(), "an STL solid that is not a root");
        assert!(!node.name.is_empty(), "an STL node without a name");
    }
    for mesh in &imported.meshes {
        let expected: Vec<u32> = (0..mesh.positions.len() as u32).collect();
        assert_eq!(
            mesh.indices, expected,
            "STL vertices are not one per corner"
        );
        let normals = mesh.normals.as_ref().expect("STL meshes have normals");
        assert!(
            normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-3),
            "an STL normal that is not unit length"
        );
    }
    let binary_size = data.len() >= 84
        && 84 + 50 * u64::from(u32::from_le_bytes([data[80], data[81], data[82], data[83]]))
            == data.len() as u64;
    if binary_size {
        let corners: usize = imported.meshes.iter().map(|m| m.positions.len()).sum();
        assert_eq!(corners, 3 * (data.len() - 84) / 50, "binary facets lost");
    }
}

/// An STL error is a parse error with a line (ASCII) or a binary error with an offset
/// inside the file (binary), naming the file.
pub fn check_stl_error(error: &ImportError, size: usize) {
    let text = error.to_string();
    match error {
        ImportError::Parse { line, .. } => assert!(*line >= 1, "line 0 in {text}"),
        ImportError::Binary { offset, .. } => {
            assert!(*offset <= size as u64, "offset past the end in {text}")
        }
        _ => panic!("STL import gave an error of another kind: {text}"),
    }
    assert!(
        text.contains(STL_NAME),
        "the error does not name the file: {text}"
    );
}

/// Imports `data` as PLY (ASCII or binary, either byte order) and checks the result.
pub fn check_ply(data: &[u8]) {
    match ply::import_ply_bytes(Path::new(PLY_NAME), data) {
        Ok(imported) => {
            check_ply_scene(&imported);
            check_scene(imported);
        }
        Err(error) => check_ply_error(&error, data.len()),
    }
}

/// What a PLY import promises beyond the general invariants (`riss_scene::import::ply`):
/// one root node named after the file stem with an identity transform, carrying the one
/// mesh when there are triangles and none otherwise (a point cloud or an empty file, with a
/// warning saying so); the mesh has normals and at most [`ply::MAX_ELEMENTS`] vertices and
/// triangle indices; every warning names the file.
pub fn check_ply_scene(imported: &ImportedScene) {
    let stem = Path::new(PLY_NAME)
        .file_stem()
        .and_then(|stem| stem.to_str())
        .expect("PLY_NAME has a stem");
    assert_eq!(imported.nodes.len(), 1, "a PLY import is one node");
    let node = &imported.nodes[0];
    assert_eq!(node.name, stem, "the PLY node is not named after the file");
    assert!(node.parent.is_none(), "the PLY node is not a root");
    assert!(
        node.translation == DVec3::ZERO
            && node.rotation == glam::DQuat::IDENTITY
            && node.scale == DVec3::ONE,
        "the PLY node has a transform"
    );
    assert!(node.visible, "the PLY node is hidden");
    assert!(
        imported.meshes.len() <= 1,
        "a PLY import has one mesh at most"
    );
    match imported.meshes.first() {
        Some(mesh) => {
            assert_eq!(node.mesh, Some(0), "the PLY node does not carry its mesh");
            assert_eq!(mesh.name, stem, "the PLY mesh is not named after the file");
            assert!(!mesh.indices.is_empty(), "a PLY mesh without triangles");
            assert!(
                mesh.positions.len() <= ply::MAX_ELEMENTS,
                "more than MAX_ELEMENTS PLY vertices"
            );
            assert!(
                mesh.indices.len() <= ply::MAX_ELEMENTS,
                "more than MAX_ELEMENTS PLY triangle indices"
            );
            assert!(mesh.normals.is_some(), "a PLY mesh without normals");
        }
        None => {
            assert_eq!(node.mesh, None, "the PLY node names a missing mesh");
            assert!(
                !imported.warnings.is_empty(),
                "a PLY import without triangles and without a warning"
            );
        }
    }
    for warning in &imported.warnings {
        assert_eq!(
            warning.path,
            Path::new(PLY_NAME),
            "a PLY warning that does not name the file: {warning}"
        );
        if let Some(line) = warning.line {
            assert!(line >= 1, "line 0 in a PLY warning: {warning}");
        }
    }
}

/// A PLY error is [`ImportError::Ply`] naming the file and a location: a 1-based header
/// line, or an element entry with its 1-based line (ASCII) or a byte offset inside the
/// file (binary). [`ply::import_ply_bytes`] returns no other variant: the header and body
/// readers' failures all become `ImportError::Ply`, and the bytes are already in memory, so
/// there is no `Io` error (only [`ply::import_ply`] has one).
pub fn check_ply_error(error: &ImportError, size: usize) {
    let text = error.to_string();
    let ImportError::Ply {
        location, message, ..
    } = error
    else {
        panic!("PLY import gave a non-PLY error: {text}");
    };
    match location {
        PlyLocation::HeaderLine(line) => assert!(*line >= 1, "header line 0 in {text}"),
        PlyLocation::Element { element, at, .. } => {
            assert!(!element.is_empty(), "an element without a name in {text}");
            match at {
                BodyOffset::Line(line) => assert!(*line >= 1, "line 0 in {text}"),
                BodyOffset::Byte(byte) => {
                    assert!(*byte <= size as u64, "offset past the end in {text}")
                }
            }
        }
    }
    assert!(!message.is_empty(), "a PLY error without a message: {text}");
    assert!(
        text.contains(PLY_NAME),
        "the error does not name the file: {text}"
    );
}

/// An OBJ error is a parse error with a line, naming the file. The two messages of the
/// importer's fallbacks are failures: "OBJ parser failed" is a caught panic in tobj, and
/// "cannot parse OBJ" is an error tobj found that the importer's own scan let through
/// (its line is only found by bisection).
pub fn check_obj_error(error: &ImportError) {
    let text = error.to_string();
    let ImportError::Parse { line, message, .. } = error else {
        panic!("OBJ import gave a non-parse error: {text}");
    };
    assert!(*line >= 1, "line 0 in {text}");
    assert!(
        text.contains(OBJ_NAME),
        "the error does not name the file: {text}"
    );
    assert!(
        !message.starts_with("OBJ parser failed"),
        "tobj panicked: {text}"
    );
    assert!(
        !message.starts_with("cannot parse OBJ"),
        "tobj refused what the scan accepted: {text}"
    );
}

/// A glTF error names the file and a JSON pointer or byte; "(internal)" is a caught panic.
pub fn check_gltf_error(error: &ImportError) {
    let text = error.to_string();
    let ImportError::Gltf { pointer, .. } = error else {
        panic!("glTF import gave a non-glTF error: {text}");
    };
    assert_ne!(pointer, "(internal)", "the importer panicked: {text}");
    assert!(!pointer.is_empty(), "empty pointer in {text}");
    assert!(
        text.contains(GLTF_NAME),
        "the error does not name the file: {text}"
    );
}

/// Checks the documented invariants of an import, builds the scene and picks in it.
pub fn check_scene(imported: ImportedScene) {
    for (i, node) in imported.nodes.iter().enumerate() {
        if let Some(p) = node.parent {
            assert!(p < i, "node {i} has parent {p}, not an earlier node");
        }
        if let Some(m) = node.mesh {
            assert!(m < imported.meshes.len(), "node {i} uses missing mesh {m}");
        }
        assert!(
            node.translation.is_finite() && node.scale.is_finite() && node.rotation.is_finite(),
            "node {i} has a non-finite transform"
        );
        assert!(
            (node.rotation.length() - 1.0).abs() < 1e-3,
            "node {i} rotation is not unit: {:?}",
            node.rotation
        );
    }
    for (m, mesh) in imported.meshes.iter().enumerate() {
        assert!(
            mesh.positions.iter().all(|p| p.is_finite()),
            "mesh {m} has a non-finite position"
        );
        assert!(
            mesh.indices.len() % 3 == 0,
            "mesh {m} index count not a multiple of 3"
        );
        assert!(
            mesh.indices
                .iter()
                .all(|&i| (i as usize) < mesh.positions.len()),
            "mesh {m} has an index out of range"
        );
        if let Some(normals) = &mesh.normals {
            assert_eq!(normals.len(), mesh.positions.len(), "mesh {m} normal count");
            assert!(
                normals.iter().all(|n| n.is_finite()),
                "mesh {m} has a non-finite normal"
            );
        }
        assert!(
            mesh.color.iter().all(|c| (0.0..=1.0).contains(c)),
            "mesh {m} colour {:?} outside [0, 1]",
            mesh.color
        );
    }
    let scene =
        Scene::from_imported(imported).expect("the scene builder accepts every valid import");
    pick_around(&scene);
}

/// A few picks: along the axes and a diagonal through the centre of the scene's box, at a
/// vertex of the first meshes, with a section plane, and all hits.
fn pick_around(scene: &Scene) {
    let _ = scene.stats();
    let _ = scene.depth_first();
    let bounds = scene.visible_world_aabb();
    let (center, reach) = if bounds.is_empty() {
        (DVec3::ZERO, 1.0)
    } else {
        (bounds.center(), bounds.size().max_element() * 2.0 + 1.0)
    };
    let directions = [
        DVec3::X,
        DVec3::NEG_X,
        DVec3::Y,
        DVec3::NEG_Y,
        DVec3::Z,
        DVec3::NEG_Z,
        DVec3::new(1.0, 1.0, 1.0),
        DVec3::new(-0.3, 0.5, -0.8),
    ];
    let mut targets = vec![center];
    for (_, node) in scene.nodes().filter(|(_, n)| n.mesh().is_some()).take(3) {
        let Some(mesh) = node.mesh().and_then(|m| scene.mesh(m)) else {
            continue;
        };
        if mesh.triangle_count() > 0 {
            let [a, b, c] = mesh.triangle_vertices(0);
            let centroid = (a + b + c) / 3.0;
            targets.push(node.world_from_local().transform_point3(centroid));
        }
    }
    let section = Plane::from_normal_point(DVec3::Z, center).ok();
    for target in targets {
        for direction in directions {
            let direction = direction.normalize();
            let Ok(ray) = Ray::new(target - direction * reach, direction) else {
                continue;
            };
            if let Some(hit) = scene.pick(&ray) {
                check_hit(scene, &hit);
            }
            let clipped = PickOptions {
                clip_plane: section,
                max_distance: reach * 2.0,
            };
            if let Some(hit) = scene.pick_with(&ray, &clipped) {
                check_hit(scene, &hit);
            }
            for hit in scene.pick_all(&ray, &PickOptions::default()) {
                check_hit(scene, &hit);
            }
        }
    }
}

fn check_hit(scene: &Scene, hit: &riss_scene::Hit) {
    let node = scene.node(hit.node).expect("a hit names a live node");
    let mesh = node
        .mesh()
        .and_then(|m| scene.mesh(m))
        .expect("a hit node has a mesh");
    assert!(
        (hit.triangle as usize) < mesh.triangle_count(),
        "hit triangle {} of {}",
        hit.triangle,
        mesh.triangle_count()
    );
    assert!(hit.t.is_finite() && hit.t >= 0.0, "hit t = {}", hit.t);
    assert!(
        hit.point_in_world.is_finite(),
        "hit point {:?}",
        hit.point_in_world
    );
}
