//! PLY import: the real files of `tests/data/ply` (assimp's test models, see its
//! README.md), files written here for one behaviour each, and bad input.
//!
//! ant-half.ply (LGPL) and pond.0.ply (2 MB) stay outside the repository; their tests
//! read them from `../shared/data/stl-ply` (or `$RISS_SHARED/data/stl-ply`) when it
//! exists and pass with a note when it does not, unless `$RISS_SHARED` is set.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use glam::Vec3;
use riss_scene::Scene;
use riss_scene::import::obj::import_obj_bytes;
use riss_scene::import::ply::{
    BodyOffset, DEFAULT_COLOR, PlyLocation, import_ply, import_ply_bytes,
};
use riss_scene::import::{Format, ImportError, ImportedMesh, ImportedScene, import_file};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/ply")
        .join(name)
}

/// `<shared>/data/stl-ply/<name>` when it is there; see the module documentation.
fn shared(name: &str) -> Option<PathBuf> {
    let asked = std::env::var_os("RISS_SHARED").map(PathBuf::from);
    let root = asked
        .clone()
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    let path = root.join("data/stl-ply").join(name);
    if path.is_file() {
        return Some(path);
    }
    assert!(asked.is_none(), "{} not found", path.display());
    println!("note: {name} not found in ../shared/data/stl-ply; its test is skipped");
    None
}

/// Imports a file that must load, checks the invariants the scene relies on and that the
/// scene builds.
fn ok(path: &Path) -> ImportedScene {
    let scene = import_ply(path).unwrap_or_else(|e| panic!("{e}"));
    assert_valid(&scene);
    scene
}

fn ok_bytes(bytes: &[u8]) -> ImportedScene {
    let scene = import_ply_bytes(Path::new("test.ply"), bytes).unwrap_or_else(|e| panic!("{e}"));
    assert_valid(&scene);
    scene
}

fn assert_valid(scene: &ImportedScene) {
    assert_eq!(scene.nodes.len(), 1, "one node");
    for mesh in &scene.meshes {
        assert!(mesh.positions.iter().all(|p| p.is_finite()));
        assert_eq!(mesh.indices.len() % 3, 0);
        assert!(
            mesh.indices
                .iter()
                .all(|&i| (i as usize) < mesh.positions.len())
        );
        let normals = mesh.normals.as_ref().expect("normals");
        assert_eq!(normals.len(), mesh.positions.len());
        assert!(
            normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-4),
            "unit normals"
        );
        assert!(mesh.color.iter().all(|c| (0.0..=1.0).contains(c)));
    }
    Scene::from_imported(scene.clone()).expect("the scene builds");
}

fn mesh(scene: &ImportedScene) -> &ImportedMesh {
    assert_eq!(scene.meshes.len(), 1, "one mesh");
    assert_eq!(scene.nodes[0].mesh, Some(0));
    &scene.meshes[0]
}

/// `bytes` with the first `from` replaced by `to`.
fn replace(bytes: &[u8], from: &str, to: &str) -> Vec<u8> {
    let at = bytes
        .windows(from.len())
        .position(|w| w == from.as_bytes())
        .unwrap_or_else(|| panic!("no {from:?}"));
    [&bytes[..at], to.as_bytes(), &bytes[at + from.len()..]].concat()
}

/// Where the body of cube_binary.ply (8 vertices of 12 bytes, 12 faces of 13) starts.
fn cube_binary_body(bytes: &[u8]) -> usize {
    bytes.len() - 8 * 12 - 12 * 13
}

fn triangles(scene: &ImportedScene) -> usize {
    scene.meshes.iter().map(|m| m.indices.len() / 3).sum()
}

fn has_warning(scene: &ImportedScene, text: &str) -> bool {
    scene.warnings.iter().any(|w| w.message.contains(text))
}

/// The error of bytes that must fail, as (location, message); checks that the shown
/// error names the file and the location.
fn err(bytes: &[u8]) -> (PlyLocation, String) {
    let error = import_ply_bytes(Path::new("bad.ply"), bytes).expect_err("must fail");
    located(&error, "bad.ply")
}

fn located(error: &ImportError, name: &str) -> (PlyLocation, String) {
    let shown = error.to_string();
    let ImportError::Ply {
        location, message, ..
    } = error
    else {
        panic!("not a PLY error: {shown}");
    };
    assert!(shown.contains(&format!("{name}: {location}: ")), "{shown}");
    (location.clone(), message.clone())
}

fn header_line(location: &PlyLocation) -> usize {
    match location {
        PlyLocation::HeaderLine(line) => *line,
        other => panic!("expected a header line, got {other}"),
    }
}

fn entry(location: &PlyLocation) -> (&str, u64, BodyOffset) {
    match location {
        PlyLocation::Element { element, index, at } => (element.as_str(), *index, *at),
        other => panic!("expected an element entry, got {other}"),
    }
}

/// The triangles of a mesh as position triples, each rotated to start at its smallest
/// corner (winding kept), sorted: equal for meshes with the same surface and winding,
/// whatever their vertex order.
fn triangle_set(mesh: &ImportedMesh) -> Vec<[[u32; 3]; 3]> {
    let key = |p: Vec3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
    let mut set: Vec<[[u32; 3]; 3]> = mesh
        .indices
        .chunks_exact(3)
        .map(|t| {
            let corners = [0, 1, 2].map(|k| key(mesh.positions[t[k] as usize]));
            let first = (0..3).min_by_key(|&k| corners[k]).unwrap();
            [0, 1, 2].map(|k| corners[(first + k) % 3])
        })
        .collect();
    set.sort();
    set
}

// ---------------------------------------------------------------------------------------
// The real files

#[test]
fn every_cube_has_twelve_triangles_and_the_ascii_and_binary_cubes_agree() {
    let ascii = ok(&data("cube.ply"));
    let binary = ok(&data("cube_binary.ply"));
    let crlf = ok(&data("cube_binary_header_with_RN_newline.ply"));
    // cube.ply has 6 quads, cube_binary.ply 12 triangles.
    for scene in [&ascii, &binary, &crlf] {
        assert_eq!(mesh(scene).positions.len(), 8);
        assert_eq!(triangles(scene), 12);
    }
    let unit_cube: Vec<Vec3> = (0..8)
        .map(|i| Vec3::new(((i >> 2) & 1) as f32, ((i >> 1) & 1) as f32, (i & 1) as f32))
        .collect();
    let mut corners = mesh(&ascii).positions.clone();
    corners.sort_by(|a, b| a.to_array().partial_cmp(&b.to_array()).unwrap());
    assert_eq!(corners, unit_cube);
    // The same eight corners; a header ending in "\r\n" gives the very same mesh.
    let mut binary_corners = mesh(&binary).positions.clone();
    binary_corners.sort_by(|a, b| a.to_array().partial_cmp(&b.to_array()).unwrap());
    assert_eq!(binary_corners, unit_cube);
    // And the same twelve triangles: the quads are split along the diagonals the binary
    // file uses.
    assert_eq!(triangle_set(mesh(&ascii)), triangle_set(mesh(&binary)));
    let (crlf, binary_mesh) = (mesh(&crlf), mesh(&binary));
    assert_eq!(
        (&crlf.positions, &crlf.indices, &crlf.normals),
        (
            &binary_mesh.positions,
            &binary_mesh.indices,
            &binary_mesh.normals
        )
    );
    // Both close the cube: every edge is shared by exactly two triangles.
    for scene in [&ascii, &binary] {
        let m = mesh(scene);
        let mut edges = std::collections::HashMap::new();
        for t in m.indices.chunks_exact(3) {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
        assert!(edges.values().all(|&n| n == 2), "{edges:?}");
    }
    // Both files list the faces facing outwards: every triangle's normal points away
    // from the centre.
    for scene in [&ascii, &binary] {
        let m = mesh(scene);
        for t in m.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
            let centroid = (a + b + c) / 3.0;
            assert!((b - a).cross(c - a).dot(centroid - Vec3::splat(0.5)) > 0.0);
        }
    }
}

#[test]
fn a_binary_body_that_starts_with_a_newline_byte_is_read_from_that_byte() {
    // Its first vertex's x is the float 0x40bef60a, whose first byte is '\n': a reader
    // that skips white space after `end_header` reads everything shifted.
    let scene = ok(&data("cube_binary_starts_with_nl.ply"));
    let m = mesh(&scene);
    assert_eq!(
        m.positions[0],
        Vec3::new(f32::from_bits(0x40be_f60a), 0.0, 0.0)
    );
    assert_eq!(m.positions.len(), 8);
    assert_eq!(triangles(&scene), 12);
    let min = m.positions.iter().fold(Vec3::INFINITY, |a, &p| a.min(p));
    let max = m
        .positions
        .iter()
        .fold(Vec3::NEG_INFINITY, |a, &p| a.max(p));
    assert_eq!(max - min, Vec3::ONE, "a unit cube");
}

#[test]
fn header_lines_with_trailing_spaces_and_comments_parse() {
    // cube.ply pads its header lines with spaces; cube_binary.ply has a comment.
    assert!(ok(&data("cube.ply")).warnings.is_empty());
    assert!(ok(&data("cube_binary.ply")).warnings.is_empty());
}

#[test]
fn blender_files_keep_their_normals_and_skip_texture_coordinates() {
    let wuson = ok(&data("Wuson.ply"));
    let m = mesh(&wuson);
    assert_eq!(m.positions.len(), 11_184);
    assert_eq!(triangles(&wuson), 3_732);
    assert_eq!(wuson.nodes[0].name, "Wuson");
    assert_eq!(m.name, "Wuson");
    // First vertex: "0.163313 0.540615 -0.268688 0.241919 -0.961129 0.133063 0.681180 0.275678"
    assert_eq!(m.positions[0], Vec3::new(0.163313, 0.540615, -0.268688));
    let n = m.normals.as_ref().unwrap()[0];
    assert!(
        (n - Vec3::new(0.241919, -0.961129, 0.133063).normalize()).length() < 1e-6,
        "{n}"
    );
    assert_eq!(&m.indices[m.indices.len() - 3..], &[11181, 11182, 11183]);
    assert_eq!(m.color, DEFAULT_COLOR);
    // Blender 2.47 wrote its credit line without `comment`.
    assert_eq!(wuson.warnings.len(), 1, "{:?}", wuson.warnings);
    assert_eq!(wuson.warnings[0].line, Some(3));
    assert!(
        has_warning(&wuson, "`Created by Blender3D 247"),
        "{:?}",
        wuson.warnings
    );

    let cube_uv = ok(&data("cube_uv.ply"));
    let m = mesh(&cube_uv);
    assert_eq!(m.positions.len(), 24);
    assert_eq!(triangles(&cube_uv), 12);
    assert_eq!(m.normals.as_ref().unwrap()[0], Vec3::new(0.0, 0.0, -1.0));
}

#[test]
fn float_vertex_colours_become_the_mesh_colour() {
    let scene = ok(&data("float-color.ply"));
    let m = mesh(&scene);
    assert_eq!(triangles(&scene), 1);
    assert_eq!(m.positions[2], Vec3::new(200.0, 200.0, 0.0));
    assert_eq!(m.color, [0.0, 0.0, 1.0, 1.0]);
    assert!(has_warning(&scene, "averaged into one mesh colour"));
}

#[test]
fn byte_colours_are_decoded_from_srgb_and_averaged() {
    let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
                property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
                element face 1\nproperty list uchar int vertex_indices\nend_header\n\
                0 0 0 255 0 188\n1 0 0 255 0 188\n0 1 0 0 0 188\n3 0 1 2\n";
    let m = ok_bytes(text.as_bytes()).meshes.remove(0);
    // red: two of three vertices full; blue 188 is sRGB for about 0.5 linear.
    assert!((m.color[0] - 2.0 / 3.0).abs() < 1e-6, "{:?}", m.color);
    assert_eq!(m.color[1], 0.0);
    assert!((m.color[2] - 0.5029).abs() < 1e-3, "{:?}", m.color);
    assert_eq!(m.color[3], 1.0);
}

#[test]
fn a_point_cloud_loads_as_an_empty_scene_with_a_warning() {
    let scene = ok(&data("points.ply"));
    assert!(scene.meshes.is_empty());
    assert_eq!(scene.nodes[0].name, "points");
    assert_eq!(scene.nodes[0].mesh, None);
    assert!(
        has_warning(&scene, "point cloud (4 vertices, no faces)"),
        "{:?}",
        scene.warnings
    );
}

#[test]
fn pond_scan_from_shared_data_is_a_point_cloud() {
    let Some(path) = shared("pond.0.ply") else {
        return;
    };
    let scene = ok(&path);
    assert!(
        has_warning(&scene, "point cloud (70051 vertices"),
        "{:?}",
        scene.warnings
    );
}

#[test]
fn ant_half_from_shared_data_is_a_truncated_file() {
    let Some(path) = shared("ant-half.ply") else {
        return;
    };
    // Its header declares 912 faces; the file stops after 259 of them.
    let (location, message) = located(&import_ply(&path).unwrap_err(), "ant-half.ply");
    assert_eq!(entry(&location), ("face", 259, BodyOffset::Line(755)));
    assert_eq!(message, "the file ends before it");
}

#[test]
fn issue623_a_list_on_the_vertex_that_its_lines_lack_is_an_error() {
    // The header declares a `vertex_indices` list on the vertex element (no face
    // element), but the vertex lines end after the normal.
    let path = data("issue623.ply");
    let (location, message) = located(&import_ply(&path).unwrap_err(), "issue623.ply");
    assert_eq!(entry(&location), ("vertex", 0, BodyOffset::Line(14)));
    assert!(
        message.contains("`vertex_indices`: the line ends before it"),
        "{message}"
    );
}

#[test]
fn the_jvn42386607_exploit_payload_is_refused_at_its_header() {
    let path = data("payload_JVN42386607");
    let bytes = std::fs::read(&path).unwrap();
    let (location, message) = located(
        &import_ply_bytes(&path, &bytes).unwrap_err(),
        "payload_JVN42386607",
    );
    // `format ascii` without a version.
    assert_eq!(header_line(&location), 2, "{message}");
    // With the version, the second `element vertex` (what the exploit relies on) is
    // refused.
    let fixed = replace(&bytes, "format ascii\n", "format ascii 1.0\n");
    let (location, message) = err(&fixed);
    assert_eq!(header_line(&location), 6);
    assert!(
        message.contains("declared a second time (first on header line 3)"),
        "{message}"
    );
}

#[test]
fn the_extension_picks_the_ply_importer_in_any_case() {
    for name in ["a.ply", "b.PLY", "c.Ply"] {
        assert_eq!(Format::of(Path::new(name)).unwrap(), Format::Ply);
    }
    let scene = import_file(&data("cube.ply")).unwrap();
    assert_eq!(triangles(&scene), 12);
}

// ---------------------------------------------------------------------------------------
// Files written here

/// A little writer for binary test files.
struct Writer {
    bytes: Vec<u8>,
    big: bool,
}

impl Writer {
    fn new(header: &str, big: bool) -> Self {
        Self {
            bytes: header.as_bytes().to_vec(),
            big,
        }
    }
    fn f32(&mut self, v: f32) -> &mut Self {
        let b = if self.big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        };
        self.bytes.extend_from_slice(&b);
        self
    }
    fn f64(&mut self, v: f64) -> &mut Self {
        let b = if self.big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        };
        self.bytes.extend_from_slice(&b);
        self
    }
    fn i32(&mut self, v: i32) -> &mut Self {
        let b = if self.big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        };
        self.bytes.extend_from_slice(&b);
        self
    }
    fn u32(&mut self, v: u32) -> &mut Self {
        let b = if self.big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        };
        self.bytes.extend_from_slice(&b);
        self
    }
    fn i16(&mut self, v: i16) -> &mut Self {
        let b = if self.big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        };
        self.bytes.extend_from_slice(&b);
        self
    }
    fn u16(&mut self, v: u16) -> &mut Self {
        let b = if self.big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        };
        self.bytes.extend_from_slice(&b);
        self
    }
    fn u8(&mut self, v: u8) -> &mut Self {
        self.bytes.push(v);
        self
    }
}

/// A header with every scalar type under one of its names, unknown properties (scalars
/// and lists) before and after the kept ones, an unknown element between vertex and face,
/// and a face property after the index list.
fn mixed_header(format: &str) -> String {
    format!(
        "ply\nformat {format} 1.0\ncomment every type\nobj_info made for a test\n\
         element vertex 4\nproperty int8 flag\nproperty double x\nproperty float32 y\n\
         property short z\nproperty list uint8 uint16 ring\nproperty ushort quality\n\
         element edge 2\nproperty list uchar int vertex_pair\nproperty uint32 weight\n\
         element face 2\nproperty uchar kind\nproperty list uint16 uint32 vertex_indices\n\
         property list char float texcoord\nproperty int16 group\nend_header\n"
    )
}

/// The mixed file in binary, in either byte order.
fn mixed_binary(big: bool) -> Vec<u8> {
    let format = if big {
        "binary_big_endian"
    } else {
        "binary_little_endian"
    };
    let mut w = Writer::new(&mixed_header(format), big);
    let vertices = [(0.5, 0.0, 0), (1.0, 0.0, 0), (1.0, 2.0, 0), (0.0, 2.0, -3)];
    for (k, (x, y, z)) in vertices.into_iter().enumerate() {
        w.u8(k as u8).f64(x).f32(y).i16(z);
        // A ring of k values, then the quality.
        w.u8(k as u8);
        for v in 0..k {
            w.u16(v as u16);
        }
        w.u16(7);
    }
    for _ in 0..2 {
        w.u8(2).i32(0).i32(1).u32(99);
    }
    // A triangle and a quad, each with two texture coordinates and a group.
    w.u8(1).u16(3).u32(0).u32(1).u32(2);
    w.u8(2).f32(0.0).f32(1.0).i16(-1);
    w.u8(1).u16(4).u32(0).u32(1).u32(2).u32(3);
    w.u8(0).i16(5);
    w.bytes
}

fn mixed_ascii() -> String {
    mixed_header("ascii")
        + "0 0.5 0 0 0 7\n1 1 0 0 1 0 7\n2 1 2 0 2 0 1 7\n3 0 2 -3 3 0 1 2 7\n\
           2 0 1 99\n2 0 1 99\n1 3 0 1 2 2 0 1 -1\n1 4 0 1 2 3 0 5\n"
}

#[test]
fn every_type_and_skipped_elements_read_the_same_in_ascii_and_both_byte_orders() {
    let ascii = ok_bytes(mixed_ascii().as_bytes());
    let little = ok_bytes(&mixed_binary(false));
    let big = ok_bytes(&mixed_binary(true));
    let m = mesh(&ascii);
    assert_eq!(
        m.positions,
        vec![
            Vec3::new(0.5, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 2.0, 0.0),
            Vec3::new(0.0, 2.0, -3.0),
        ]
    );
    // The triangle, then the quad's two triangles.
    assert_eq!(triangles(&ascii), 3);
    assert_eq!(&m.indices[..3], &[0, 1, 2]);
    assert_eq!(mesh(&little), m);
    assert_eq!(mesh(&big), m);
}

#[test]
fn every_type_alias_is_accepted() {
    let pairs = [
        ("char", "int8"),
        ("uchar", "uint8"),
        ("short", "int16"),
        ("ushort", "uint16"),
        ("int", "int32"),
        ("uint", "uint32"),
        ("float", "float32"),
        ("double", "float64"),
    ];
    for (a, b) in pairs {
        for ty in [a, b] {
            let text = format!(
                "ply\nformat ascii 1.0\nelement vertex 3\nproperty {ty} x\nproperty {ty} y\n\
                 property {ty} z\nelement face 1\nproperty list {count} {index} vertex_index\n\
                 end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                count = if ty.contains("float") || ty == "double" {
                    "uchar"
                } else {
                    ty
                },
                index = if ty.contains("float") || ty == "double" {
                    "int"
                } else {
                    ty
                },
            );
            let scene = ok_bytes(text.as_bytes());
            assert_eq!(mesh(&scene).positions[1], Vec3::X, "{ty}");
            assert_eq!(triangles(&scene), 1, "{ty}");
        }
    }
}

#[test]
fn faces_before_vertices_are_read() {
    let text = "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\n\
                element vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n\
                3 2 1 0\n0 0 0\n1 0 0\n0 1 0\n";
    assert_eq!(mesh(&ok_bytes(text.as_bytes())).indices, vec![2, 1, 0]);
}

#[test]
fn polygons_are_triangulated_as_obj_polygons_are() {
    // A concave hexagon (an arrow) that a fan from vertex 0 would get wrong.
    let points = [
        (0.0, 0.0),
        (4.0, 0.0),
        (4.0, 4.0),
        (2.0, 1.0),
        (0.0, 4.0),
        (-1.0, 2.0),
    ];
    let mut ply = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\n\
         property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n",
        points.len()
    );
    let mut obj = String::new();
    for (x, y) in points {
        ply += &format!("{x} {y} 0\n");
        obj += &format!("v {x} {y} 0\n");
    }
    ply += "6 0 1 2 3 4 5\n";
    obj += "f 1 2 3 4 5 6\n";
    let from_ply = ok_bytes(ply.as_bytes());
    let from_obj = import_obj_bytes(Path::new("arrow.obj"), obj.as_bytes(), None).unwrap();
    assert_eq!(triangles(&from_ply), 4);
    assert_eq!(mesh(&from_ply).indices, from_obj.meshes[0].indices);
    // Every triangle faces +z (a fan from vertex 0 would make one face -z).
    let m = mesh(&from_ply);
    for t in m.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
        assert!((b - a).cross(c - a).z > 0.0, "{t:?}");
    }
}

fn triangle_with_normals(normals: [&str; 3]) -> String {
    format!(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
         property float z\nproperty float nx\nproperty float ny\nproperty float nz\n\
         element face 1\nproperty list uchar int vertex_indices\nend_header\n\
         0 0 0 {}\n1 0 0 {}\n0 1 0 {}\n3 0 1 2\n",
        normals[0], normals[1], normals[2]
    )
}

#[test]
fn normals_come_from_the_file_when_finite_else_they_are_computed() {
    let given = ok_bytes(triangle_with_normals(["0 0 2", "0 1 0", "1 0 0"]).as_bytes());
    assert_eq!(
        mesh(&given).normals.as_ref().unwrap(),
        &vec![Vec3::Z, Vec3::Y, Vec3::X],
        "normalised file normals"
    );
    let zero = ok_bytes(triangle_with_normals(["0 0 0", "0 1 0", "1 0 0"]).as_bytes());
    assert_eq!(
        mesh(&zero).normals.as_ref().unwrap(),
        &vec![Vec3::Z, Vec3::Y, Vec3::X]
    );
    assert!(has_warning(&zero, "1 vertex normal(s) have length 0"));
    let nan = ok_bytes(triangle_with_normals(["0 0 1", "nan 1 0", "1 0 0"]).as_bytes());
    assert_eq!(mesh(&nan).normals.as_ref().unwrap(), &vec![Vec3::Z; 3]);
    assert!(has_warning(&nan, "normal of vertex 1 is NaN or infinite"));
}

#[test]
fn short_faces_are_dropped_with_a_warning_and_crlf_bodies_read() {
    let text = "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\n\
                property float y\r\nproperty float z\r\nelement face 3\r\n\
                property list uchar int vertex_indices\r\nend_header\r\n\
                0 0 0\r\n1 0 0\r\n\r\n0 1 0\r\n2 0 1\r\n3 0 1 2\r\n0\r\n";
    let scene = ok_bytes(text.as_bytes());
    assert_eq!(mesh(&scene).indices, vec![0, 1, 2]);
    assert!(has_warning(
        &scene,
        "2 face(s) with fewer than 3 vertices dropped"
    ));
}

#[test]
fn data_after_the_last_element_is_a_warning() {
    let mut bytes = std::fs::read(data("cube_binary.ply")).unwrap();
    bytes.extend_from_slice(b"junk");
    let scene = ok_bytes(&bytes);
    assert_eq!(triangles(&scene), 12);
    assert!(has_warning(
        &scene,
        "4 byte(s) after the last element ignored"
    ));
}

// ---------------------------------------------------------------------------------------
// Bad input

const TRIANGLE_HEADER: &str = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n\
                               property float y\nproperty float z\nelement face 1\n\
                               property list uchar int vertex_indices\nend_header\n";

#[test]
fn a_face_index_out_of_range_names_the_face() {
    let text = format!("{TRIANGLE_HEADER}0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
    let (location, message) = err(text.as_bytes());
    assert_eq!(entry(&location), ("face", 0, BodyOffset::Line(13)));
    assert!(
        message.contains("vertex index 3 is out of range (the file has 3 vertices)"),
        "{message}"
    );
    let negative = format!("{TRIANGLE_HEADER}0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n");
    let (_, message) = err(negative.as_bytes());
    assert!(
        message.contains("vertex index -1 is out of range"),
        "{message}"
    );
    // In a binary file the error gives the face's byte offset.
    let mut bytes = std::fs::read(data("cube_binary.ply")).unwrap();
    let last_index = bytes.len() - 4;
    bytes[last_index..].copy_from_slice(&8i32.to_le_bytes());
    let (location, message) = err(&bytes);
    let faces = cube_binary_body(&bytes) + 8 * 12;
    assert_eq!(
        entry(&location),
        ("face", 11, BodyOffset::Byte((faces + 11 * 13) as u64))
    );
    assert!(
        message.contains("vertex index 8 is out of range"),
        "{message}"
    );
}

#[test]
fn a_list_longer_than_the_file_or_line_is_an_error_before_reading_it() {
    // Binary: the last face claims 255 indices; 12 bytes are left.
    let mut bytes = std::fs::read(data("cube_binary.ply")).unwrap();
    let at = bytes.len() - 13;
    bytes[at] = 255;
    let (location, message) = err(&bytes);
    assert_eq!(entry(&location).1, 11);
    assert!(
        message.contains("a list of 255 values, more than the rest of the file can hold"),
        "{message}"
    );
    // A uint length of 4 billion in a binary file.
    let header = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n\
                  property float y\nproperty float z\nelement face 1\n\
                  property list uint int vertex_indices\nend_header\n";
    let mut w = Writer::new(header, false);
    for _ in 0..9 {
        w.f32(0.0);
    }
    w.u32(u32::MAX).i32(0);
    let (_, message) = err(&w.bytes);
    assert!(
        message.contains(&format!("a list of {} values", u32::MAX)),
        "{message}"
    );
    // ASCII: the length says 9, the line has 3 values.
    let text = format!("{TRIANGLE_HEADER}0 0 0\n1 0 0\n0 1 0\n9 0 1 2\n");
    let (location, message) = err(text.as_bytes());
    assert_eq!(entry(&location), ("face", 0, BodyOffset::Line(13)));
    assert!(
        message.contains("more than the rest of the line can hold"),
        "{message}"
    );
}

#[test]
fn counts_larger_than_the_file_can_hold_are_refused_at_their_header_line() {
    for count in ["100", "4000000000", "18446744073709551615"] {
        let text = TRIANGLE_HEADER.replace("element vertex 3", &format!("element vertex {count}"));
        let text = format!("{text}0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
        let start = Instant::now();
        let (location, message) = err(text.as_bytes());
        assert!(start.elapsed() < Duration::from_secs(1));
        assert_eq!(header_line(&location), 3, "{message}");
        assert!(
            message.contains(&format!("declares {count} entries")),
            "{message}"
        );
    }
    let binary = std::fs::read(data("cube_binary.ply")).unwrap();
    let (location, message) = err(&replace(
        &binary,
        "element face 12",
        "element face 99999999",
    ));
    assert_eq!(header_line(&location), 8, "{message}");
    // An element without properties takes no bytes: any count is read at once.
    let text = TRIANGLE_HEADER.replace(
        "end_header",
        "element nothing 18446744073709551615\nend_header",
    );
    let start = Instant::now();
    let scene = ok_bytes(format!("{text}0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").as_bytes());
    assert!(start.elapsed() < Duration::from_secs(1));
    assert_eq!(triangles(&scene), 1);
}

#[test]
fn non_finite_positions_name_the_vertex() {
    let cases = [
        ("nan", "position (1, NaN, 0) is not finite"),
        ("inf", "position (1, inf, 0) is not finite"),
        ("-infinity", "position (1, -inf, 0) is not finite"),
        ("1e39", "is not finite as a 32-bit float"),
    ];
    for (bad, expected) in cases {
        let text = format!("{TRIANGLE_HEADER}0 0 0\n1 {bad} 0\n0 1 0\n3 0 1 2\n");
        let (location, message) = err(text.as_bytes());
        assert_eq!(
            entry(&location),
            ("vertex", 1, BodyOffset::Line(11)),
            "{bad}"
        );
        assert!(message.contains(expected), "{message}");
    }
    let mut bytes = std::fs::read(data("cube_binary.ply")).unwrap();
    let third_vertex = cube_binary_body(&bytes) + 2 * 12;
    bytes[third_vertex + 4..third_vertex + 8].copy_from_slice(&f32::NAN.to_le_bytes());
    let (location, _) = err(&bytes);
    assert_eq!(
        entry(&location),
        ("vertex", 2, BodyOffset::Byte(third_vertex as u64))
    );
}

#[test]
fn a_truncated_binary_body_names_the_entry_where_it_ends() {
    let bytes = std::fs::read(data("cube_binary.ply")).unwrap();
    // Cut inside face 5 (faces start after 8 vertices of 12 bytes; 13 bytes a face).
    let faces = cube_binary_body(&bytes) + 96;
    let (location, message) = err(&bytes[..faces + 5 * 13 + 6]);
    assert_eq!(
        entry(&location),
        ("face", 5, BodyOffset::Byte((faces + 5 * 13) as u64))
    );
    assert!(
        message.contains("more than the rest of the file can hold"),
        "{message}"
    );
    // Cut inside a vertex, or right after the vertices: the count check refuses it at
    // the element that no longer fits.
    assert_eq!(header_line(&err(&bytes[..faces - 5]).0), 4);
    assert_eq!(header_line(&err(&bytes[..faces]).0), 8);
    // A scalar after a list that fits, cut off.
    let header = "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\n\
                  property float y\nproperty float z\nelement face 1\n\
                  property list uchar int vertex_indices\nproperty double area\nend_header\n";
    let mut w = Writer::new(header, true);
    for _ in 0..9 {
        w.f32(0.0);
    }
    w.u8(3).i32(0).i32(1).i32(2).u8(0);
    let (location, message) = err(&w.bytes);
    assert_eq!(entry(&location).0, "face");
    assert_eq!(message, "property `area`: the file ends inside it");
    // An ASCII file that stops early.
    let text = format!("{TRIANGLE_HEADER}0 0 0\n1 0 0\n0 1 0\n");
    let (location, message) = err(text.as_bytes());
    assert_eq!(entry(&location), ("face", 0, BodyOffset::Line(13)));
    assert_eq!(message, "the file ends before it");
}

#[test]
fn malformed_ascii_values_name_the_entry_and_property() {
    let cases = [
        (
            "0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n",
            ("vertex", 1, 11),
            "property `y`: `x` is not a number",
        ),
        (
            "0 0 0\n1 0\n0 1 0\n3 0 1 2\n",
            ("vertex", 1, 11),
            "property `z`: the line ends before it",
        ),
        (
            "0 0 0\n1 0 0 5\n0 1 0\n3 0 1 2\n",
            ("vertex", 1, 11),
            "more values than the header declares",
        ),
        (
            "0 0 0\n1 0 0\n0 1 0\n3 0 1 2.5\n",
            ("face", 0, 13),
            "`2.5` is not a whole number",
        ),
        (
            "0 0 0\n1 0 0\n0 1 0\n300 0 1 2\n",
            ("face", 0, 13),
            "300 is out of range for `uchar`",
        ),
    ];
    for (body, (element, index, line), expected) in cases {
        let (location, message) = err(format!("{TRIANGLE_HEADER}{body}").as_bytes());
        assert_eq!(
            entry(&location),
            (element, index, BodyOffset::Line(line)),
            "{body}"
        );
        assert!(message.contains(expected), "{message}");
    }
}

#[test]
fn malformed_headers_name_the_line() {
    let cases: &[(&str, usize, &str)] = &[
        ("", 1, "the file is empty"),
        ("solid cube\n", 1, "not a PLY file"),
        (
            "ply\nformat ascii 1.0\nelement vertex 3\n",
            3,
            "without an `end_header`",
        ),
        (
            "ply\nformat ascii 2.0\nend_header\n",
            2,
            "unsupported PLY version `2.0`",
        ),
        (
            "ply\nformat utf8 1.0\nend_header\n",
            2,
            "unknown PLY format `utf8`",
        ),
        (
            "ply\nformat ascii 1.0\nformat ascii 1.0\nend_header\n",
            3,
            "a second `format` line",
        ),
        ("ply\nelement vertex 0\nend_header\n", 2, "no `format` line"),
        (
            "ply\nformat ascii 1.0\nproperty float x\nend_header\n",
            3,
            "before any `element`",
        ),
        (
            "ply\nformat ascii 1.0\nelement vertex -1\nend_header\n",
            3,
            "count `-1` is not a whole number",
        ),
        (
            "ply\nformat ascii 1.0\nelement vertex\nend_header\n",
            3,
            "expected `element NAME COUNT`",
        ),
        (
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\nend_header\n",
            4,
            "unknown property type `half`",
        ),
        (
            "ply\nformat ascii 1.0\nelement face 1\nproperty list float int vertex_indices\nend_header\n",
            4,
            "must be an integer type",
        ),
        (
            "ply\nformat ascii 1.0\nelement v 1\nproperty float x\nproperty float x\nend_header\n",
            5,
            "declared a second time",
        ),
        (
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n",
            3,
            "has no property `z`",
        ),
        (
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty list uchar float z\nend_header\n0 0 0\n",
            6,
            "must be a number, not a list",
        ),
        (
            "ply\nformat ascii 1.0\nelement vertex 3\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n3 0 1 2\n",
            3,
            "has no property `x`",
        ),
        (
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nend_header\n0 0 0\n1 0 0\n0 1 0\n",
            7,
            "has no `vertex_indices`",
        ),
        (
            "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n3 0 1 2\n",
            3,
            "faces but no `vertex` element",
        ),
        (
            &format!(
                "{}3 0 0 0\n",
                TRIANGLE_HEADER.replace("vertex_indices", "corners")
            )
            .replace("element vertex 3", "element vertex 0"),
            7,
            "has no `vertex_indices`",
        ),
        (
            &format!(
                "{}0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                TRIANGLE_HEADER.replace("list uchar int", "list uchar float")
            ),
            8,
            "must be integers, not `float`",
        ),
    ];
    for &(text, line, expected) in cases {
        let (location, message) = err(text.as_bytes());
        assert_eq!(header_line(&location), line, "{text:?}: {message}");
        assert!(message.contains(expected), "{text:?}: {message}");
    }
}

#[test]
fn header_lines_without_a_keyword_are_comments_with_a_warning() {
    let text = TRIANGLE_HEADER.replace("element face", "made by hand\nelement face");
    let scene = ok_bytes(format!("{text}0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").as_bytes());
    assert_eq!(triangles(&scene), 1);
    assert_eq!(scene.warnings[0].line, Some(7));
    assert!(has_warning(
        &scene,
        "header line `made by hand` is not a PLY keyword"
    ));
}

#[test]
fn errors_show_the_file_and_the_place() {
    let text = format!("{TRIANGLE_HEADER}0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
    let error = import_ply_bytes(Path::new("dir/model.ply"), text.as_bytes()).unwrap_err();
    assert_eq!(
        error.to_string(),
        "dir/model.ply: face 0 (line 13): property `vertex_indices`: vertex index 7 is out of \
         range (the file has 3 vertices)"
    );
    let error = import_ply_bytes(Path::new("m.ply"), b"ply\nformat ascii\n").unwrap_err();
    assert!(
        error.to_string().starts_with("m.ply: header line 2: "),
        "{error}"
    );
}

#[test]
fn every_prefix_of_a_real_file_gives_an_error_or_a_scene_quickly() {
    for name in ["cube_binary.ply", "cube.ply", "cube_uv.ply"] {
        let bytes = std::fs::read(data(name)).unwrap();
        for end in 0..bytes.len() {
            match import_ply_bytes(Path::new(name), &bytes[..end]) {
                Ok(scene) => assert_valid(&scene),
                Err(error) => {
                    located(&error, name);
                }
            }
        }
    }
}
