//! Tests of the glTF importer on small files written here by hand: JSON text with base64
//! `data:` buffers, or a GLB assembled byte by byte.

use std::path::{Path, PathBuf};

use glam::{DMat4, DQuat, DVec3, Vec3};
use riss_scene::import::gltf::{MAX_ELEMENTS, import_gltf, import_gltf_bytes};
use riss_scene::import::{ImportError, ImportedScene, import_file};

// ---------------------------------------------------------------------------------------
// Building glTF files
// ---------------------------------------------------------------------------------------

fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(char::from(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// One binary buffer with its buffer views and accessors, written out as a .gltf (data:
/// URI) or a .glb (BIN chunk) around the rest of the document.
#[derive(Default)]
struct Doc {
    bin: Vec<u8>,
    views: Vec<String>,
    accessors: Vec<String>,
}

impl Doc {
    fn view(&mut self, bytes: &[u8]) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.views.push(format!(
            r#"{{"buffer":0,"byteOffset":{offset},"byteLength":{}}}"#,
            bytes.len()
        ));
        self.views.len() - 1
    }

    fn accessor(&mut self, json: String) -> usize {
        self.accessors.push(json);
        self.accessors.len() - 1
    }

    fn vec3_view(&mut self, values: &[[f32; 3]]) -> usize {
        let bytes: Vec<u8> = values
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        self.view(&bytes)
    }

    /// A POSITION accessor, with the min/max that glTF requires (finite parts only).
    fn positions(&mut self, values: &[[f32; 3]]) -> usize {
        let view = self.vec3_view(values);
        let mut min = [f32::INFINITY; 3];
        let mut max = [f32::NEG_INFINITY; 3];
        for v in values {
            for k in 0..3 {
                if v[k].is_finite() {
                    min[k] = min[k].min(v[k]);
                    max[k] = max[k].max(v[k]);
                }
            }
        }
        let fix = |a: [f32; 3]| a.map(|x| if x.is_finite() { x } else { 0.0 });
        self.accessor(format!(
            r#"{{"bufferView":{view},"componentType":5126,"count":{},"type":"VEC3","min":{:?},"max":{:?}}}"#,
            values.len(),
            fix(min),
            fix(max)
        ))
    }

    fn normals(&mut self, values: &[[f32; 3]]) -> usize {
        let view = self.vec3_view(values);
        self.accessor(format!(
            r#"{{"bufferView":{view},"componentType":5126,"count":{},"type":"VEC3"}}"#,
            values.len()
        ))
    }

    fn indices_u16(&mut self, values: &[u16]) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.accessor(format!(
            r#"{{"bufferView":{view},"componentType":5123,"count":{},"type":"SCALAR"}}"#,
            values.len()
        ))
    }

    fn indices_u32(&mut self, values: &[u32]) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.accessor(format!(
            r#"{{"bufferView":{view},"componentType":5125,"count":{},"type":"SCALAR"}}"#,
            values.len()
        ))
    }

    fn document(&self, buffer: Option<String>, rest: &str) -> String {
        let mut members = vec![r#""asset":{"version":"2.0"}"#.to_owned()];
        if let Some(buffer) = buffer {
            members.push(format!(r#""buffers":[{buffer}]"#));
        }
        if !self.views.is_empty() {
            members.push(format!(r#""bufferViews":[{}]"#, self.views.join(",")));
        }
        if !self.accessors.is_empty() {
            members.push(format!(r#""accessors":[{}]"#, self.accessors.join(",")));
        }
        if !rest.is_empty() {
            members.push(rest.to_owned());
        }
        format!("{{{}}}", members.join(",\n"))
    }

    /// The .gltf text: the buffer as a base64 data: URI.
    fn gltf(&self, rest: &str) -> String {
        let buffer = (!self.bin.is_empty()).then(|| {
            format!(
                r#"{{"byteLength":{},"uri":"data:application/octet-stream;base64,{}"}}"#,
                self.bin.len(),
                base64(&self.bin)
            )
        });
        self.document(buffer, rest)
    }

    /// The same document as a .glb: the buffer is the BIN chunk.
    fn glb(&self, rest: &str) -> Vec<u8> {
        let buffer =
            (!self.bin.is_empty()).then(|| format!(r#"{{"byteLength":{}}}"#, self.bin.len()));
        let json = self.document(buffer, rest);
        let bin = (!self.bin.is_empty()).then_some(&self.bin[..]);
        assemble_glb(json.as_bytes(), bin)
    }
}

/// A GLB: 12-byte header, JSON chunk padded with spaces, BIN chunk padded with zeros.
fn assemble_glb(json: &[u8], bin: Option<&[u8]>) -> Vec<u8> {
    let mut json = json.to_vec();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&0u32.to_le_bytes()); // total length, patched below
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    if let Some(bin) = bin {
        let mut bin = bin.to_vec();
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
    }
    let total = out.len() as u32;
    out[8..12].copy_from_slice(&total.to_le_bytes());
    out
}

/// A folder under the system temp dir, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let path =
            std::env::temp_dir().join(format!("riss-gltf-{name}-{}-{nanos}", std::process::id()));
        std::fs::create_dir_all(&path).unwrap();
        TempDir(path)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn load(json: &str) -> ImportedScene {
    import_gltf_bytes(Path::new("test.gltf"), json.as_bytes(), None)
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Imports bytes expected to fail; checks the error is a glTF error whose pointer contains
/// `pointer` and whose message names the file and the pointer. Returns the message.
fn load_err(name: &str, bytes: &[u8], pointer: &str) -> String {
    let error = match import_gltf_bytes(Path::new(name), bytes, None) {
        Ok(scene) => panic!("expected an error at {pointer}, got {scene:?}"),
        Err(error) => error,
    };
    check_err(&error, name, pointer)
}

fn check_err(error: &ImportError, name: &str, pointer: &str) -> String {
    let text = error.to_string();
    match error {
        ImportError::Gltf { pointer: p, .. } => {
            assert!(
                p.contains(pointer),
                "pointer {p:?} does not contain {pointer:?}: {text}"
            )
        }
        other => panic!("expected ImportError::Gltf, got {other:?}"),
    }
    assert!(
        text.contains(name),
        "{text:?} does not name the file {name}"
    );
    assert!(
        text.contains(pointer),
        "{text:?} does not contain {pointer}"
    );
    text
}

fn triangle() -> [[f32; 3]; 3] {
    [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
}

/// A document with one triangle mesh (mesh 0), used by node 0.
fn one_triangle(doc: &mut Doc) -> String {
    let p = doc.positions(&triangle());
    let i = doc.indices_u16(&[0, 1, 2]);
    format!(
        r#""meshes":[{{"name":"tri","primitives":[{{"attributes":{{"POSITION":{p}}},"indices":{i}}}]}}],
"nodes":[{{"name":"n","mesh":0}}],"scenes":[{{"nodes":[0]}}]"#
    )
}

fn face_normal(mesh: &riss_scene::import::ImportedMesh, t: usize) -> Vec3 {
    let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[mesh.indices[3 * t + k] as usize]);
    (b - a).cross(c - a)
}

// ---------------------------------------------------------------------------------------
// Hierarchy and transforms
// ---------------------------------------------------------------------------------------

#[test]
fn three_level_hierarchy_with_trs() {
    let json = r#"{
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 3]}],
        "nodes": [
            {"name": "root", "translation": [1.5, -2, 3], "children": [1]},
            {"name": "arm", "rotation": [0, 0.70710677, 0, 0.70710677], "scale": [2, 0.5, 1],
             "children": [2]},
            {"name": "hand", "translation": [0.1, 0, 0], "scale": [-1, 1, 1]},
            {"name": "other"}
        ]
    }"#;
    let scene = load(json);
    let names: Vec<&str> = scene.nodes.iter().map(|n| n.name.as_str()).collect();
    assert_eq!(names, ["root", "arm", "hand", "other"]);
    let parents: Vec<Option<usize>> = scene.nodes.iter().map(|n| n.parent).collect();
    assert_eq!(parents, [None, Some(0), Some(1), None]);

    let [root, arm, hand, other] = &scene.nodes[..] else {
        unreachable!()
    };
    assert_eq!(root.translation, DVec3::new(1.5, -2.0, 3.0));
    assert_eq!(root.rotation, DQuat::IDENTITY);
    assert_eq!(root.scale, DVec3::ONE);
    // f32 to f64 exactly: the f32 nearest 0.70710677, widened, not re-rounded.
    let h = f64::from(0.707_106_77_f32);
    assert_eq!(arm.rotation, DQuat::from_xyzw(0.0, h, 0.0, h));
    assert_eq!(arm.scale, DVec3::new(2.0, 0.5, 1.0));
    assert_eq!(hand.translation, DVec3::new(f64::from(0.1_f32), 0.0, 0.0));
    assert_eq!(hand.scale, DVec3::new(-1.0, 1.0, 1.0));
    assert_eq!(other.translation, DVec3::ZERO);
    assert!(scene.nodes.iter().all(|n| n.visible && n.mesh.is_none()));
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);

    // The hand's world position: root * arm * hand applied to the origin.
    let local = |n: &riss_scene::import::ImportedNode| {
        DMat4::from_scale_rotation_translation(n.scale, n.rotation, n.translation)
    };
    let world = local(root) * local(arm) * local(hand);
    let p = world.transform_point3(DVec3::ZERO);
    // arm rotates +X to -Z and scales X by 2: 0.1 along X becomes 0.2 along -Z.
    assert!(
        (p - DVec3::new(1.5, -2.0, 3.0 - 0.2)).length() < 1e-6,
        "{p}"
    );
}

#[test]
fn default_scene_then_scene_zero_then_all_roots() {
    let nodes = r#""nodes":[{"name":"a"},{"name":"b","children":[2]},{"name":"c"}]"#;
    let with_default = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":1,"scenes":[{{"nodes":[0]}},{{"nodes":[1]}}],{nodes}}}"#
    );
    let names = |s: &ImportedScene| s.nodes.iter().map(|n| n.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(&load(&with_default)), ["b", "c"]);
    let without_default = format!(
        r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}},{{"nodes":[1]}}],{nodes}}}"#
    );
    assert_eq!(names(&load(&without_default)), ["a"]);
    let no_scenes = format!(r#"{{"asset":{{"version":"2.0"}},{nodes}}}"#);
    assert_eq!(names(&load(&no_scenes)), ["a", "b", "c"]);
}

fn matrix_json(m: &DMat4) -> String {
    let values: Vec<String> = m
        .to_cols_array()
        .iter()
        .map(|&v| format!("{:?}", v as f32))
        .collect();
    format!("[{}]", values.join(","))
}

#[test]
fn matrix_is_decomposed_into_trs() {
    let rotation = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, -0.5).normalize(), 0.7);
    let matrix = DMat4::from_scale_rotation_translation(
        DVec3::new(2.0, -3.0, 0.5),
        rotation,
        DVec3::new(10.0, -4.0, 0.25),
    );
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"nodes":[{{"matrix":{}}}]}}"#,
        matrix_json(&matrix)
    );
    let scene = load(&json);
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let node = &scene.nodes[0];
    assert!((node.rotation.length() - 1.0).abs() < 1e-12);
    // Compose back and compare with the matrix as the file holds it (f32 entries).
    let file_matrix = DMat4::from_cols_array(&matrix.to_cols_array().map(|v| f64::from(v as f32)));
    let back = DMat4::from_scale_rotation_translation(node.scale, node.rotation, node.translation);
    for (a, b) in back.to_cols_array().iter().zip(file_matrix.to_cols_array()) {
        assert!((a - b).abs() < 1e-6, "{back} vs {file_matrix}");
    }
    // Translation is copied exactly; the negative determinant shows as one negative scale.
    assert_eq!(node.translation, DVec3::new(10.0, -4.0, 0.25));
    assert!(
        (node.scale.abs() - DVec3::new(2.0, 3.0, 0.5))
            .abs()
            .max_element()
            < 1e-6
    );
    assert!(node.scale.x * node.scale.y * node.scale.z < 0.0);
}

#[test]
fn sheared_matrix_keeps_decomposition_with_warning() {
    // The Y axis leans into X: shear, which no TRS can express.
    let json = r#"{"asset":{"version":"2.0"},"nodes":[{"name":"a"},
        {"matrix":[1,0,0,0, 0.5,1,0,0, 0,0,1,0, 3,4,5,1]}]}"#;
    let scene = import_gltf_bytes(Path::new("shear.gltf"), json.as_bytes(), None).unwrap();
    assert_eq!(scene.warnings.len(), 1, "{:?}", scene.warnings);
    let warning = scene.warnings[0].to_string();
    assert!(
        warning.contains("shear.gltf") && warning.contains("/nodes/1"),
        "{warning}"
    );
    assert!(warning.contains("shear"), "{warning}");
    let node = &scene.nodes[1];
    assert_eq!(node.translation, DVec3::new(3.0, 4.0, 5.0));
    assert!((node.rotation.length() - 1.0).abs() < 1e-12);
    assert!(node.scale.is_finite() && node.rotation.is_finite());
}

#[test]
fn non_finite_transform_is_an_error() {
    let json = r#"{"asset":{"version":"2.0"},"nodes":[{"translation":[0,1e39,0]}]}"#;
    // JSON numbers are parsed exactly (serde_json's float_roundtrip), so a value beyond
    // f32 is refused while parsing, with its line and column.
    load_err("inf.gltf", json.as_bytes(), "line 1 column");
    let json = r#"{"asset":{"version":"2.0"},"nodes":[{},{"matrix":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,-1e40,1]}]}"#;
    load_err("inf.gltf", json.as_bytes(), "line 1 column 83");
}

#[test]
fn unnamed_nodes_and_meshes_are_named_by_index() {
    let mut doc = Doc::default();
    let p = doc.positions(&triangle());
    let json = doc.gltf(&format!(
        r#""meshes":[{{"name":"tri","primitives":[{{"attributes":{{"POSITION":{p}}}}}]}},
                    {{"primitives":[{{"attributes":{{"POSITION":{p}}}}}]}}],
           "nodes":[{{"name":"a","children":[1,2]}},{{"mesh":1}},{{"mesh":0}}]"#
    ));
    let scene = load(&json);
    let names: Vec<&str> = scene.nodes.iter().map(|n| n.name.as_str()).collect();
    assert_eq!(names, ["a", "node1", "node2"]);
    let mesh_names: Vec<&str> = scene.meshes.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(mesh_names, ["tri", "mesh1"]);
    assert_eq!(scene.nodes[1].mesh, Some(1));
    assert_eq!(scene.nodes[2].mesh, Some(0));
}

// ---------------------------------------------------------------------------------------
// Meshes
// ---------------------------------------------------------------------------------------

#[test]
fn primitives_are_merged_in_order() {
    let mut doc = Doc::default();
    let p0 = doc.positions(&triangle());
    let i0 = doc.indices_u16(&[2, 1, 0]);
    let p1 = doc.positions(&[
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
        [0.0, 1.0, 1.0],
    ]);
    let i1 = doc.indices_u32(&[0, 1, 2, 2, 3, 0]);
    let json = doc.gltf(&format!(
        r#""meshes":[{{"primitives":[
            {{"attributes":{{"POSITION":{p0}}},"indices":{i0}}},
            {{"attributes":{{"POSITION":{p1}}},"indices":{i1}}},
            {{"attributes":{{"POSITION":{p1}}},"mode":0}}]}}],
           "nodes":[{{"mesh":0}}]"#
    ));
    let scene = import_gltf_bytes(Path::new("prims.gltf"), json.as_bytes(), None).unwrap();
    let mesh = &scene.meshes[0];
    assert_eq!(mesh.positions.len(), 7);
    assert_eq!(mesh.positions[3], Vec3::new(0.0, 0.0, 1.0));
    // Primitive 0's triangle first, then primitive 1's two, offset by 3 vertices.
    assert_eq!(mesh.indices, [2, 1, 0, 3, 4, 5, 5, 6, 3]);
    // The points primitive is skipped, with a warning that names it.
    assert_eq!(scene.warnings.len(), 1, "{:?}", scene.warnings);
    let warning = scene.warnings[0].to_string();
    assert!(
        warning.contains("prims.gltf") && warning.contains("/meshes/0/primitives/2"),
        "{warning}"
    );
}

#[test]
fn strip_and_fan_become_triangle_lists() {
    let mut doc = Doc::default();
    // A strip zig-zagging along +X in the XY plane, counter-clockwise seen from +Z.
    let strip = doc.positions(&[
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [1.0, 0.0, 0.0],
        [2.0, 1.0, 0.0],
    ]);
    // A fan around the origin, counter-clockwise seen from +Z.
    let fan = doc.positions(&[
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ]);
    let fan_indices = doc.indices_u16(&[0, 1, 2, 3, 4]);
    let json = doc.gltf(&format!(
        r#""meshes":[{{"primitives":[
            {{"attributes":{{"POSITION":{strip}}},"mode":5}},
            {{"attributes":{{"POSITION":{fan}}},"indices":{fan_indices},"mode":6}}]}}],
           "nodes":[{{"mesh":0}}]"#
    ));
    let scene = load(&json);
    let mesh = &scene.meshes[0];
    assert_eq!(
        mesh.indices,
        [
            0, 1, 2, 1, 3, 2, 2, 3, 4, /* fan, offset 5 */ 6, 7, 5, 7, 8, 5, 8, 9, 5
        ]
    );
    for t in 0..mesh.indices.len() / 3 {
        let n = face_normal(mesh, t);
        assert!(
            n.z > 0.0 && n.x == 0.0 && n.y == 0.0,
            "triangle {t} faces {n}"
        );
    }
    let normals = mesh.normals.as_ref().unwrap();
    assert!(normals.iter().all(|n| *n == Vec3::Z), "{normals:?}");
}

#[test]
fn one_mesh_used_by_two_nodes_is_instanced() {
    let mut doc = Doc::default();
    let p = doc.positions(&triangle());
    let json = doc.gltf(&format!(
        r#""meshes":[{{"name":"shared","primitives":[{{"attributes":{{"POSITION":{p}}}}}]}},
                    {{"name":"single","primitives":[{{"attributes":{{"POSITION":{p}}}}}]}}],
           "nodes":[{{"mesh":0,"translation":[-1,0,0]}},{{"mesh":0,"translation":[1,0,0]}},{{"mesh":1}}]"#
    ));
    let scene = load(&json);
    assert_eq!(scene.meshes.len(), 2);
    let meshes: Vec<Option<usize>> = scene.nodes.iter().map(|n| n.mesh).collect();
    assert_eq!(meshes, [Some(0), Some(0), Some(1)]);
    assert_eq!(scene.meshes[0].name, "shared");
    // Non-indexed: 0..count.
    assert_eq!(scene.meshes[0].indices, [0, 1, 2]);
}

#[test]
fn base_color_factor_of_the_first_primitive() {
    let mut doc = Doc::default();
    let p = doc.positions(&triangle());
    let prim = |material: &str| format!(r#"{{"attributes":{{"POSITION":{p}}}{material}}}"#);
    let json = doc.gltf(&format!(
        r#""materials":[{{"pbrMetallicRoughness":{{"baseColorFactor":[0.2,0.4,0.6,0.8]}}}},{{}},
                       {{"pbrMetallicRoughness":{{"baseColorFactor":[2,0.5,-1,1]}}}}],
           "meshes":[{{"primitives":[{},{}]}},{{"primitives":[{}]}},{{"primitives":[{}]}},
                     {{"primitives":[{}]}}],
           "nodes":[{{"mesh":0}},{{"mesh":1}},{{"mesh":2}},{{"mesh":3}}]"#,
        prim(r#","material":0"#),
        prim(r#","material":1"#),
        prim(r#","material":1"#),
        prim(""),
        prim(r#","material":2"#),
    ));
    let scene = load(&json);
    let colors: Vec<[f32; 4]> = scene.meshes.iter().map(|m| m.color).collect();
    assert_eq!(
        colors,
        [
            [0.2, 0.4, 0.6, 0.8],
            [1.0; 4],
            [1.0; 4],
            [1.0, 0.5, 0.0, 1.0]
        ]
    );
    assert_eq!(scene.warnings.len(), 1, "{:?}", scene.warnings);
    assert!(
        scene.warnings[0]
            .message
            .contains("/materials/2/pbrMetallicRoughness/baseColorFactor")
    );
}

#[test]
fn visibility_from_riss_extras() {
    let json = r#"{"asset":{"version":"2.0"},"nodes":[
        {"extras":{"riss":{"visible":false}}},
        {"extras":{"riss":{"visible":true}}},
        {"extras":{"other":[1,2,3]}},
        {"extras":"just a string"},
        {},
        {"extras":{"riss":{"visible":"no"}}}]}"#;
    let scene = load(json);
    let visible: Vec<bool> = scene.nodes.iter().map(|n| n.visible).collect();
    assert_eq!(visible, [false, true, true, true, true, true]);
    assert_eq!(scene.warnings.len(), 1, "{:?}", scene.warnings);
    assert!(
        scene.warnings[0]
            .message
            .contains("/nodes/5/extras/riss/visible")
    );
}

#[test]
fn given_normals_are_used_and_missing_ones_computed() {
    let mut doc = Doc::default();
    let p = doc.positions(&triangle());
    // Deliberately not the face normal, to tell given from computed.
    let n = doc.normals(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]]);
    // Vertex 0 is shared by a big triangle in the XY plane (area 2, normal +Z) and a small
    // one in the XZ plane (area 0.125, normal -Y); vertex 5 is used only by a zero-area
    // triangle and vertex 6 by none.
    let weighted = doc.positions(&[
        [0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [0.0, 2.0, 0.0],
        [0.5, 0.0, 0.0],
        [0.0, 0.0, 0.5],
        [3.0, 3.0, 3.0],
        [9.0, 9.0, 9.0],
    ]);
    let wi = doc.indices_u16(&[0, 1, 2, 0, 3, 4, 5, 5, 5]);
    let json = doc.gltf(&format!(
        r#""meshes":[
            {{"primitives":[{{"attributes":{{"POSITION":{p},"NORMAL":{n}}}}}]}},
            {{"primitives":[{{"attributes":{{"POSITION":{weighted}}},"indices":{wi}}}]}},
            {{"primitives":[{{"attributes":{{"POSITION":{p},"NORMAL":{n}}}}},
                            {{"attributes":{{"POSITION":{p}}}}}]}}],
           "nodes":[{{"mesh":0}},{{"mesh":1}},{{"mesh":2}}]"#
    ));
    let scene = load(&json);

    // Given normals: used (made unit length).
    let given = scene.meshes[0].normals.as_ref().unwrap();
    assert_eq!(given, &[Vec3::X, Vec3::Y, Vec3::Z]);

    // Computed, area-weighted: (0,0,0),(0.5,0,0),(0,0,0.5) has normal
    // (0.5,0,0) x (0,0,0.5) = (0,-0.25,0); the big one (2,0,0) x (0,2,0) = (0,0,4).
    let computed = scene.meshes[1].normals.as_ref().unwrap();
    let expected = Vec3::new(0.0, -0.25, 4.0).normalize();
    assert!((computed[0] - expected).length() < 1e-6, "{}", computed[0]);
    assert_eq!(computed[1], Vec3::Z);
    assert_eq!(computed[3], Vec3::NEG_Y);
    for normal in computed {
        assert!(
            normal.is_finite() && (normal.length() - 1.0).abs() < 1e-6,
            "{normal}"
        );
    }

    // One primitive without normals: computed for the whole mesh, with a warning.
    let mixed = scene.meshes[2].normals.as_ref().unwrap();
    assert!(mixed.iter().all(|n| *n == Vec3::Z), "{mixed:?}");
    assert_eq!(scene.warnings.len(), 1, "{:?}", scene.warnings);
    assert!(scene.warnings[0].message.contains("/meshes/2/primitives/1"));
}

#[test]
fn sparse_accessor_substitutes_values() {
    let mut doc = Doc::default();
    let base = doc.vec3_view(&triangle());
    let sparse_indices = doc.view(&2u16.to_le_bytes());
    let sparse_values = doc.vec3_view(&[[5.0, 5.0, 5.0]]);
    let p = doc.accessor(format!(
        r#"{{"bufferView":{base},"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[5,5,5],
            "sparse":{{"count":1,"indices":{{"bufferView":{sparse_indices},"componentType":5123}},
                      "values":{{"bufferView":{sparse_values}}}}}}}"#
    ));
    let json = doc.gltf(&format!(
        r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p}}}}}]}}],"nodes":[{{"mesh":0}}]"#
    ));
    let scene = load(&json);
    assert_eq!(
        scene.meshes[0].positions,
        [Vec3::ZERO, Vec3::X, Vec3::splat(5.0)]
    );
}

// ---------------------------------------------------------------------------------------
// .glb and files
// ---------------------------------------------------------------------------------------

/// A document with a bit of everything, for the .gltf/.glb comparison and the fuzzing.
fn rich_document() -> (Doc, String) {
    let mut doc = Doc::default();
    let p = doc.positions(&[
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ]);
    let n = doc.normals(&[[0.0, 0.0, 1.0]; 4]);
    let i = doc.indices_u16(&[0, 1, 2, 2, 3, 0]);
    let rest = format!(
        r#""scene":0,"scenes":[{{"nodes":[0]}}],
"materials":[{{"pbrMetallicRoughness":{{"baseColorFactor":[0.5,0.25,1,1]}}}}],
"meshes":[{{"name":"quad","primitives":[{{"attributes":{{"POSITION":{p},"NORMAL":{n}}},"indices":{i},"material":0}},
                                       {{"attributes":{{"POSITION":{p},"NORMAL":{n}}},"mode":5}}]}}],
"nodes":[{{"name":"top","children":[1,2],"translation":[1,2,3]}},
         {{"mesh":0,"rotation":[0,0,0.38268343,0.9238795]}},
         {{"name":"hidden","mesh":0,"scale":[1,-2,3],"extras":{{"riss":{{"visible":false}}}}}}]"#
    );
    (doc, rest)
}

#[test]
fn glb_and_gltf_give_the_same_scene() {
    let (doc, rest) = rich_document();
    let dir = TempDir::new("glb-vs-gltf");
    let gltf_path = dir.0.join("scene.gltf");
    let glb_path = dir.0.join("scene.glb");
    std::fs::write(&gltf_path, doc.gltf(&rest)).unwrap();
    std::fs::write(&glb_path, doc.glb(&rest)).unwrap();

    let from_gltf = import_gltf(&gltf_path).unwrap_or_else(|e| panic!("{e}"));
    let from_glb = import_file(&glb_path).unwrap_or_else(|e| panic!("{e}"));
    assert!(from_gltf.warnings.is_empty(), "{:?}", from_gltf.warnings);
    assert_eq!(from_gltf, from_glb);
    assert_eq!(from_gltf.nodes.len(), 3);
    assert_eq!(from_gltf.meshes.len(), 1);
    assert_eq!(from_gltf.meshes[0].indices.len(), 3 * (2 + 2));
    assert_eq!(from_gltf.meshes[0].color, [0.5, 0.25, 1.0, 1.0]);
    assert!(!from_gltf.nodes[2].visible);

    let bytes = std::fs::read(&glb_path).unwrap();
    let from_bytes = import_gltf_bytes(&glb_path, &bytes, None).unwrap();
    assert_eq!(from_bytes, from_glb);
}

#[test]
fn external_buffer_beside_the_file_is_read() {
    let (doc, rest) = rich_document();
    let dir = TempDir::new("external");
    std::fs::create_dir_all(dir.0.join("models/data dir")).unwrap();
    std::fs::write(dir.0.join("models/data dir/quad.bin"), &doc.bin).unwrap();
    let buffer = format!(
        r#"{{"byteLength":{},"uri":"./data%20dir/../data%20dir/quad.bin"}}"#,
        doc.bin.len()
    );
    let path = dir.0.join("models/scene.gltf");
    std::fs::write(&path, doc.document(Some(buffer), &rest)).unwrap();
    let external = import_gltf(&path).unwrap_or_else(|e| panic!("{e}"));
    let embedded = load(&doc.gltf(&rest));
    assert_eq!(external.meshes, embedded.meshes);

    // Without a base folder, the same document is refused.
    let bytes = std::fs::read(&path).unwrap();
    let error = import_gltf_bytes(Path::new("scene.gltf"), &bytes, None).unwrap_err();
    check_err(&error, "scene.gltf", "/buffers/0/uri");
}

#[test]
fn external_uri_escaping_the_folder_is_refused() {
    let (doc, rest) = rich_document();
    let dir = TempDir::new("escape");
    std::fs::create_dir_all(dir.0.join("models")).unwrap();
    std::fs::write(dir.0.join("secret.bin"), &doc.bin).unwrap();
    let secret = dir.0.join("secret.bin");
    for uri in [
        "../secret.bin".to_owned(),
        "sub/../../secret.bin".to_owned(),
        "..%2Fsecret.bin".to_owned(),
        "..\\\\secret.bin".to_owned(),
        secret.display().to_string(),
        format!("file://{}", secret.display()),
        "http://example.invalid/secret.bin".to_owned(),
    ] {
        let buffer = format!(r#"{{"byteLength":{},"uri":"{uri}"}}"#, doc.bin.len());
        let path = dir.0.join("models/escape.gltf");
        std::fs::write(&path, doc.document(Some(buffer), &rest)).unwrap();
        let error = import_gltf(&path).expect_err(&uri);
        let text = check_err(&error, "escape.gltf", "/buffers/0/uri");
        assert!(text.contains("refused"), "{uri}: {text}");
    }
}

// ---------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------

#[test]
fn bad_json_reports_line_and_column() {
    let json = "{\n  \"asset\": {\"version\": \"2.0\"},\n  \"nodes\": [{\"name\": \"a\"} {\"name\": \"b\"}]\n}\n";
    let text = load_err("broken.gltf", json.as_bytes(), "line 3 column ");
    assert!(text.contains("invalid JSON"), "{text}");
    // Valid JSON that is no glTF document (no asset).
    let text = load_err("empty.gltf", b"{}", "line 1 column ");
    assert!(text.contains("asset"), "{text}");
    load_err("nothing.gltf", b"", "line 1 column 0");
}

#[test]
fn index_out_of_range_points_at_the_primitive_indices() {
    let mut doc = Doc::default();
    let p = doc.positions(&triangle());
    let good = doc.indices_u16(&[0, 1, 2]);
    let bad = doc.indices_u16(&[0, 1, 3]);
    let json = doc.gltf(&format!(
        r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p}}},"indices":{good}}},
                                    {{"attributes":{{"POSITION":{p}}},"indices":{bad}}}]}}],
           "nodes":[{{"mesh":0}}]"#
    ));
    let text = load_err(
        "index.gltf",
        json.as_bytes(),
        "/meshes/0/primitives/1/indices",
    );
    assert!(text.contains("index 2 is 3"), "{text}");
}

#[test]
fn non_finite_position_is_an_error() {
    let mut doc = Doc::default();
    let p = doc.positions(&[[0.0, 0.0, 0.0], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let json = doc.gltf(&format!(
        r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p}}}}}]}}],"nodes":[{{"mesh":0}}]"#
    ));
    let text = load_err(
        "nan.gltf",
        json.as_bytes(),
        "/meshes/0/primitives/0/attributes/POSITION",
    );
    assert!(text.contains("vertex 1"), "{text}");
}

#[test]
fn truncated_or_broken_glb_reports_the_byte() {
    let (doc, rest) = rich_document();
    let glb = doc.glb(&rest);
    assert!(import_gltf_bytes(Path::new("ok.glb"), &glb, None).is_ok());

    load_err("short.glb", &glb[..8], "byte 0");
    // Cut in the BIN chunk: the header's total length no longer fits.
    let text = load_err("cut.glb", &glb[..glb.len() - 10], "byte 8");
    assert!(text.contains("truncated"), "{text}");

    let mut bad_version = glb.clone();
    bad_version[4] = 1;
    load_err("version.glb", &bad_version, "byte 4");

    // A JSON chunk length that runs past the end of the file.
    let mut long_json = glb.clone();
    long_json[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
    load_err("json.glb", &long_json, "byte 12");

    // Total length below the header size (the gltf crate would underflow here).
    let mut tiny = glb.clone();
    tiny[8..12].copy_from_slice(&4u32.to_le_bytes());
    load_err("tiny.glb", &tiny, "byte 8");

    // A BIN chunk shorter than the buffer's byteLength.
    let json = doc.document(
        Some(format!(r#"{{"byteLength":{}}}"#, doc.bin.len())),
        &rest,
    );
    let short_bin = assemble_glb(json.as_bytes(), Some(&doc.bin[..doc.bin.len() - 8]));
    load_err("bin.glb", &short_bin, "/buffers/0/byteLength");
}

#[test]
fn accessor_past_its_buffer_view_is_an_error() {
    let mut doc = Doc::default();
    let view = doc.vec3_view(&triangle());
    let p = doc.accessor(format!(
        r#"{{"bufferView":{view},"byteOffset":4,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}"#
    ));
    let json = doc.gltf(&format!(
        r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p}}}}}]}}],"nodes":[{{"mesh":0}}]"#
    ));
    let text = load_err("past.gltf", json.as_bytes(), "/accessors/0");
    assert!(
        text.contains("/meshes/0/primitives/0/attributes/POSITION"),
        "{text}"
    );

    // A buffer view past its buffer.
    let json = json.replace(r#""byteLength":36}"#, r#""byteLength":4000}"#);
    load_err("view.gltf", json.as_bytes(), "/bufferViews/0");

    // A buffer whose data is shorter than its byteLength.
    let json = doc.gltf(&format!(
        r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p}}}}}]}}],"nodes":[{{"mesh":0}}]"#
    ));
    let json = json.replacen(r#""byteLength":36,"#, r#""byteLength":40,"#, 1);
    load_err("buffer.gltf", json.as_bytes(), "/buffers/0/byteLength");
}

#[test]
fn huge_declared_counts_are_refused_before_allocating() {
    // No buffer at all: a sparse accessor without bufferView is all zeros, so only the
    // declared count could make it large.
    let too_many = MAX_ELEMENTS + 1;
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},
            "buffers":[{{"byteLength":4,"uri":"data:application/octet-stream;base64,AAAAAA=="}}],
            "bufferViews":[{{"buffer":0,"byteLength":4}}],
            "accessors":[{{"componentType":5126,"count":{too_many},"type":"VEC3","min":[0,0,0],"max":[0,0,0],
                "sparse":{{"count":0,"indices":{{"bufferView":0,"componentType":5125}},"values":{{"bufferView":0}}}}}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
            "nodes":[{{"mesh":0}}]}}"#
    );
    let text = load_err("huge.gltf", json.as_bytes(), "/accessors/0/count");
    assert!(text.contains("limit"), "{text}");

    // A buffer declaring a petabyte is refused before anything is read.
    let mut doc = Doc::default();
    let body = one_triangle(&mut doc);
    let buffer =
        r#"{"byteLength":1000000000000000,"uri":"data:application/octet-stream;base64,AAAA"}"#;
    let json = doc.document(Some(buffer.to_owned()), &body);
    let text = load_err("petabyte.gltf", json.as_bytes(), "/buffers/0/byteLength");
    assert!(text.contains("limit"), "{text}");
}

#[test]
fn deep_hierarchy_loads_without_stack_overflow() {
    const DEPTH: usize = 100_000;
    let mut json = String::from(r#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":["#);
    for i in 0..DEPTH {
        if i > 0 {
            json.push(',');
        }
        if i + 1 < DEPTH {
            json.push_str(&format!(r#"{{"children":[{}]}}"#, i + 1));
        } else {
            json.push_str("{}");
        }
    }
    json.push_str("]}");
    let scene = load(&json);
    assert_eq!(scene.nodes.len(), DEPTH);
    assert!(
        scene
            .nodes
            .iter()
            .enumerate()
            .all(|(i, n)| n.parent == i.checked_sub(1))
    );
    assert_eq!(scene.nodes[DEPTH - 1].name, format!("node{}", DEPTH - 1));

    // The same chain closed into a ring is a cycle, found without recursion either.
    let ring = json.replacen("{}]}", "{\"children\":[0]}]}", 1);
    load_err("ring.gltf", ring.as_bytes(), "/nodes/");
}

#[test]
fn cycles_and_shared_children_are_errors() {
    let doc = |nodes: &str, scenes: &str| {
        format!(r#"{{"asset":{{"version":"2.0"}}{scenes},"nodes":[{nodes}]}}"#)
    };
    // 0 -> 1 -> 2 -> 1: node 1 has two parents.
    let json = doc(
        r#"{"children":[1]},{"children":[2]},{"children":[1]}"#,
        r#","scenes":[{"nodes":[0]}]"#,
    );
    let text = load_err("two.gltf", json.as_bytes(), "/nodes/2/children/0");
    assert!(text.contains("one parent"), "{text}");
    // A pure cycle, with no root at all and no scene.
    let json = doc(r#"{"children":[1]},{"children":[2]},{"children":[0]}"#, "");
    let text = load_err("cycle.gltf", json.as_bytes(), "/nodes/");
    assert!(text.contains("cycle"), "{text}");
    // A node that is its own child.
    let json = doc(r#"{},{"children":[1]}"#, "");
    load_err("self.gltf", json.as_bytes(), "/nodes/1/children/0");
    // A scene that lists a child node as a root.
    let json = doc(r#"{"children":[1]},{}"#, r#","scenes":[{"nodes":[0,1]}]"#);
    load_err("root.gltf", json.as_bytes(), "/scenes/0/nodes/1");
}

#[test]
fn validation_errors_become_json_pointers() {
    let mut doc = Doc::default();
    let body = one_triangle(&mut doc);
    // A node mesh index out of range.
    let json = doc.gltf(&body.replace(r#""mesh":0"#, r#""mesh":7"#));
    let text = load_err("mesh.gltf", json.as_bytes(), "/nodes/0/mesh");
    assert!(text.contains("out of range"), "{text}");
    // A POSITION accessor index out of range (the gltf crate's validation panics here).
    let json = doc.gltf(&body.replace(r#""POSITION":0"#, r#""POSITION":99"#));
    load_err(
        "position.gltf",
        json.as_bytes(),
        "/meshes/0/primitives/0/attributes/POSITION",
    );
    // A missing POSITION attribute.
    let json = doc.gltf(&body.replace(r#""POSITION":0"#, r#""NORMAL":0"#));
    load_err(
        "missing.gltf",
        json.as_bytes(),
        "/meshes/0/primitives/0/attributes/POSITION",
    );
    // An unsupported required extension: the value is in the message.
    let json = doc.gltf(&format!(
        r#"{body},"extensionsRequired":["KHR_draco_mesh_compression"]"#
    ));
    let text = load_err("draco.gltf", json.as_bytes(), "/extensionsRequired/0");
    assert!(text.contains("KHR_draco_mesh_compression"), "{text}");
}

#[test]
fn damaged_files_never_panic() {
    let (doc, rest) = rich_document();
    let inputs = [doc.gltf(&rest).into_bytes(), doc.glb(&rest)];
    let mut imports = 0;
    let mut check = |bytes: &[u8]| {
        imports += 1;
        if let Err(ImportError::Gltf {
            pointer, message, ..
        }) = import_gltf_bytes(Path::new("fuzz.glb"), bytes, None)
        {
            assert_ne!(pointer, "(internal)", "{message}");
        }
    };
    for input in &inputs {
        for len in 0..input.len() {
            check(&input[..len]);
        }
        for at in 0..input.len() {
            for value in [0u8, 0xFF, b'9', b'"', b'-'] {
                let mut damaged = input.clone();
                damaged[at] = value;
                check(&damaged);
            }
        }
    }
    assert!(imports > 1000);
}

// ---------------------------------------------------------------------------------------
// Valid glTF 2.0 that the `gltf` crate alone refuses (tests/data/gltf-lenient)
// ---------------------------------------------------------------------------------------

fn lenient_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/gltf-lenient")
        .join(name)
}

fn lenient(name: &str) -> ImportedScene {
    import_gltf(&lenient_file(name)).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn lenient_files_pass_the_khronos_validator() {
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tools/gltf-validator/validate.mjs");
    assert!(
        script
            .parent()
            .unwrap()
            .join("node_modules/gltf-validator")
            .exists(),
        "the glTF validator is not installed: run `npm ci --prefix tools/gltf-validator`"
    );
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let mut files: Vec<PathBuf> = ["gltf-lenient", "gltf-quantized", "gltf-meshopt"]
        .iter()
        .flat_map(|dir| std::fs::read_dir(data.join(dir)).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "gltf" || e == "glb"))
        .collect();
    files.sort();
    assert!(files.len() >= 12);
    let output = std::process::Command::new("node")
        .arg(&script)
        .args(&files)
        .output()
        .expect("node runs");
    let report = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "validator errors:\n{report}");
    assert_eq!(
        report.matches("\"errors\":0").count(),
        files.len(),
        "{report}"
    );
}

#[test]
fn accessor_without_buffer_view_is_zeros_with_sparse_values() {
    let scene = lenient("sparse_without_buffer_view.gltf");
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let mesh = &scene.meshes[0];
    assert_eq!(
        mesh.positions,
        [
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 3.0, 0.0)
        ]
    );
    assert_eq!(mesh.indices, [0, 1, 2]);
    assert_eq!(face_normal(mesh, 0), Vec3::new(0.0, 0.0, 6.0));
}

#[test]
fn texture_with_extension_only_image_keeps_the_material_colour() {
    let scene = lenient("webp_only_texture.gltf");
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let mesh = &scene.meshes[0];
    assert_eq!(mesh.color, [0.25, 0.5, 0.75, 1.0]);
    assert_eq!(mesh.positions[2], Vec3::new(0.0, 3.0, 0.0));
}

#[test]
fn without_scenes_every_root_node_is_imported_and_pointer_animations_ignored() {
    let scene = lenient("no_scenes_animation_pointer.gltf");
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let names: Vec<&str> = scene.nodes.iter().map(|n| n.name.as_str()).collect();
    assert_eq!(names, ["a", "child", "b"]);
    let parents: Vec<Option<usize>> = scene.nodes.iter().map(|n| n.parent).collect();
    assert_eq!(parents, [None, Some(0), None]);
    assert_eq!(scene.nodes[1].translation, DVec3::new(0.0, 0.0, 1.0));
    assert_eq!(scene.nodes[2].translation, DVec3::new(5.0, 0.0, 0.0));
    // One mesh, instanced by both root nodes.
    assert_eq!(scene.meshes.len(), 1);
    assert_eq!(scene.nodes[0].mesh, Some(0));
    assert_eq!(scene.nodes[2].mesh, Some(0));
    assert_eq!(scene.meshes[0].positions[1], Vec3::new(2.0, 0.0, 0.0));
}

#[test]
fn default_scene_without_nodes_is_empty() {
    let scene = lenient("scene_without_nodes.gltf");
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    assert!(scene.nodes.is_empty());
    assert!(scene.meshes.is_empty());
}

#[test]
fn unknown_required_extension_is_still_refused_by_name() {
    let json = r#"{"asset":{"version":"2.0"},"extensionsUsed":["EXT_unknown_thing"],
        "extensionsRequired":["EXT_unknown_thing"]}"#;
    let message = load_err("req.gltf", json.as_bytes(), "/extensionsRequired/0");
    assert!(message.contains("EXT_unknown_thing"), "{message}");
}

#[test]
fn broken_animation_json_still_reports_the_line() {
    // The lenient second parse drops animations, but a syntax error anywhere is reported
    // where it is in the file.
    let json = "{\"asset\":{\"version\":\"2.0\"},\n\"animations\":[{\"channels\":[}]}";
    load_err("anim.gltf", json.as_bytes(), "line 2 column");
}

#[test]
fn position_without_min_max_loads_with_a_warning_naming_the_accessor() {
    let mut doc = Doc::default();
    let view = doc.vec3_view(&[[0.0, -1.0, 0.0], [4.0, 0.0, 0.5], [0.0, 2.0, 0.0]]);
    let p = doc.accessor(format!(
        r#"{{"bufferView":{view},"componentType":5126,"count":3,"type":"VEC3"}}"#
    ));
    let json = doc.gltf(&format!(
        r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p}}}}}]}}],
"nodes":[{{"mesh":0}}],"scenes":[{{"nodes":[0]}}]"#
    ));
    let scene = load(&json);
    assert_eq!(scene.meshes[0].positions[1], Vec3::new(4.0, 0.0, 0.5));
    assert_eq!(scene.warnings.len(), 1, "{:?}", scene.warnings);
    let message = &scene.warnings[0].message;
    assert!(
        message.starts_with(&format!("/accessors/{p}: ")),
        "{message}"
    );
    assert!(message.contains("min [0.0, -1.0, 0.0]"), "{message}");
    assert!(message.contains("max [4.0, 2.0, 0.5]"), "{message}");
}

#[test]
fn line_primitives_are_skipped_with_warnings_naming_them() {
    let mut doc = Doc::default();
    let p = doc.positions(&triangle());
    let json = doc.gltf(&format!(
        r#""meshes":[{{"primitives":[
            {{"attributes":{{"POSITION":{p}}},"mode":1}},
            {{"attributes":{{"POSITION":{p}}},"mode":2}},
            {{"attributes":{{"POSITION":{p}}},"mode":3}},
            {{"attributes":{{"POSITION":{p}}},"mode":4}}]}}],
           "nodes":[{{"mesh":0}}]"#
    ));
    let scene = load(&json);
    assert_eq!(scene.meshes[0].indices, [0, 1, 2]);
    assert_eq!(scene.meshes[0].positions.len(), 3);
    let warnings: Vec<String> = scene.warnings.iter().map(|w| w.message.clone()).collect();
    assert_eq!(warnings.len(), 3, "{warnings:?}");
    for (k, what) in ["Lines", "LineLoop", "LineStrip"].iter().enumerate() {
        assert!(
            warnings[k].starts_with(&format!("/meshes/0/primitives/{k}: {what} ")),
            "{warnings:?}"
        );
    }
}

#[test]
fn quantized_positions_and_normals_are_decoded() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gltf-quantized/quantized.gltf");
    let scene = import_gltf(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let [ushort, short] = &scene.meshes[..] else {
        panic!("{:?}", scene.meshes)
    };
    // UNSIGNED_SHORT, not normalized: the integers themselves; the node dequantizes.
    assert_eq!(ushort.name, "ushort");
    assert_eq!(
        ushort.positions,
        [
            Vec3::ZERO,
            Vec3::new(200.0, 0.0, 0.0),
            Vec3::new(0.0, 300.0, 0.0)
        ]
    );
    let node = &scene.nodes[0];
    assert_eq!(node.translation, DVec3::new(1.0, 0.0, 0.0));
    assert_eq!(node.scale, DVec3::splat(f64::from(0.01_f32)));
    // BYTE normalized normals: 127 is exactly 1.
    assert_eq!(ushort.normals.as_deref(), Some(&[Vec3::Z; 3][..]));
    // SHORT normalized: c / 32767.
    assert_eq!(
        short.positions,
        [
            Vec3::new(-1.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 16384.0 / 32767.0, 0.0)
        ]
    );
    assert_eq!(short.normals.as_deref(), Some(&[Vec3::Z; 3][..]));
}

#[test]
fn normalized_signed_minimum_is_clamped_to_minus_one() {
    let mut doc = Doc::default();
    let p = doc.positions(&triangle());
    // BYTE normalized normals with -128, which is below -127 and must read as -1.
    let view = doc.view(&[0, 0, 0x80, 0, 0, 0x80, 0, 0, 0x80]);
    let n = doc.accessor(format!(
        r#"{{"bufferView":{view},"componentType":5120,"normalized":true,"count":3,"type":"VEC3"}}"#
    ));
    let json = doc.gltf(&format!(
        r#""extensionsUsed":["KHR_mesh_quantization"],"extensionsRequired":["KHR_mesh_quantization"],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p},"NORMAL":{n}}}}}]}}],
"nodes":[{{"mesh":0}}]"#
    ));
    let scene = load(&json);
    assert_eq!(
        scene.meshes[0].normals.as_deref(),
        Some(&[Vec3::NEG_Z; 3][..])
    );
}

// ---------------------------------------------------------------------------------------
// Draco, which riss does not decode: refused by name, never read as zeros (meshopt is
// decoded: tests/gltf_meshopt.rs)
// ---------------------------------------------------------------------------------------

#[test]
fn required_draco_is_refused_by_name() {
    let extension = "KHR_draco_mesh_compression";
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"extensionsUsed":["{extension}"],
        "extensionsRequired":["{extension}"]}}"#
    );
    let message = load_err("c.gltf", json.as_bytes(), "/extensionsRequired/0");
    assert!(message.contains(extension), "{message}");
}

#[test]
fn optional_draco_without_fallback_data_is_an_error_not_zeros() {
    let json = r#"{"asset":{"version":"2.0"},"extensionsUsed":["KHR_draco_mesh_compression"],
        "accessors":[{"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
        "nodes":[{"mesh":0}]}"#;
    let message = load_err(
        "d.gltf",
        json.as_bytes(),
        "/meshes/0/primitives/0/attributes/POSITION",
    );
    assert!(message.contains("KHR_draco_mesh_compression"), "{message}");
}

#[test]
fn meshopt_fallback_buffer_is_an_error_naming_the_extension() {
    let json = r#"{"asset":{"version":"2.0"},"extensionsUsed":["EXT_meshopt_compression"],
        "buffers":[{"byteLength":36}],
        "bufferViews":[{"buffer":0,"byteLength":36}],
        "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",
            "min":[0,0,0],"max":[1,1,0]}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
        "nodes":[{"mesh":0}]}"#;
    let message = load_err("m.gltf", json.as_bytes(), "/buffers/0");
    assert!(message.contains("EXT_meshopt_compression"), "{message}");
}
