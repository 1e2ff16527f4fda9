//! OBJ import: real meshes, the malformed and hostile files of `tests/data/bad-obj`, and
//! small files written here for one behaviour each.
//!
//! The fixtures are copies in the repository, so a clean clone runs all of this. The
//! Stanford scans and the meshes without a licence are read from `../shared/data/meshes`
//! (or `$RISS_SHARED/data/meshes`) when it exists; their tests print a note and pass when
//! it does not, unless `$RISS_SHARED` is set.

use std::fs;
use std::panic::catch_unwind;
use std::path::{Path, PathBuf};

use glam::{DVec2, DVec3, Vec3};
use riss_scene::import::obj::{DEFAULT_COLOR, FALLBACK_NORMAL, import_obj, import_obj_bytes};
use riss_scene::import::{ImportError, ImportedMesh, ImportedScene, import_file};

fn data(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(path)
}

fn mesh_path(name: &str) -> PathBuf {
    data("meshes").join(name)
}

fn bad_path(name: &str) -> PathBuf {
    data("bad-obj").join(name)
}

/// `<shared>/data/meshes/<name>`, for the files that must not be in the repository:
/// `<shared>` is `$RISS_SHARED`, or `../shared` beside the repository. Without
/// `$RISS_SHARED` a missing file skips its test with a note; with it, a missing file is a
/// failure (the data was asked for).
fn shared_mesh(name: &str) -> Option<PathBuf> {
    let asked = std::env::var_os("RISS_SHARED").map(PathBuf::from);
    let shared = asked
        .clone()
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    let path = shared.join("data/meshes").join(name);
    if path.is_file() {
        return Some(path);
    }
    assert!(
        asked.is_none(),
        "{} not found, though RISS_SHARED names {}",
        path.display(),
        shared.display()
    );
    println!("note: {name} not found in ../shared/data/meshes; its test is skipped");
    None
}

/// Text imported as if it were the file `name` (no material libraries read).
fn import_text(name: &str, text: &str) -> Result<ImportedScene, ImportError> {
    import_obj_bytes(Path::new(name), text.as_bytes(), None)
}

fn ok(path: &Path) -> ImportedScene {
    let scene = import_obj(path).unwrap_or_else(|e| panic!("{e}"));
    assert_valid(&scene);
    scene
}

fn ok_text(text: &str) -> ImportedScene {
    let scene = import_text("test.obj", text).unwrap_or_else(|e| panic!("{e}"));
    assert_valid(&scene);
    scene
}

/// The error of a file that must fail, checking it names the file and the line.
fn parse_error(path: &Path) -> (usize, String) {
    let error = import_obj(path).expect_err("must fail");
    error_line(&error, path)
}

fn error_line(error: &ImportError, path: &Path) -> (usize, String) {
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let shown = error.to_string();
    assert!(shown.contains(&name), "error does not name {name}: {shown}");
    match error {
        ImportError::Parse { line, message, .. } => {
            assert!(shown.contains(&format!(":{line}: ")), "{shown}");
            (*line, message.clone())
        }
        other => panic!("expected a parse error, got {other}"),
    }
}

fn triangle_count(scene: &ImportedScene) -> usize {
    scene.meshes.iter().map(|m| m.indices.len() / 3).sum()
}

fn child_names(scene: &ImportedScene) -> Vec<&str> {
    scene.nodes[1..].iter().map(|n| n.name.as_str()).collect()
}

fn mesh_named<'a>(scene: &'a ImportedScene, name: &str) -> &'a ImportedMesh {
    scene
        .meshes
        .iter()
        .find(|m| m.name == name)
        .unwrap_or_else(|| panic!("no mesh {name}"))
}

fn has_warning(scene: &ImportedScene, line: Option<usize>, text: &str) -> bool {
    scene
        .warnings
        .iter()
        .any(|w| w.line == line && w.message.contains(text))
}

/// Everything the rest of riss relies on: a tree with parents first, meshes referenced in
/// range, triangles only, indices in range, finite positions, unit normals, colours in
/// [0, 1].
fn assert_valid(scene: &ImportedScene) {
    assert!(!scene.nodes.is_empty(), "no root node");
    assert_eq!(scene.nodes[0].parent, None);
    for (i, node) in scene.nodes.iter().enumerate().skip(1) {
        assert!(node.parent.is_some_and(|p| p < i), "node {i} parent");
        assert!(node.visible);
        assert!(node.mesh.is_some_and(|m| m < scene.meshes.len()));
    }
    for mesh in &scene.meshes {
        assert!(!mesh.indices.is_empty(), "empty mesh {}", mesh.name);
        assert_eq!(mesh.indices.len() % 3, 0);
        assert!(
            mesh.indices
                .iter()
                .all(|&i| (i as usize) < mesh.positions.len())
        );
        assert!(mesh.positions.iter().all(|p| p.is_finite()));
        let normals = mesh.normals.as_ref().expect("normals");
        assert_eq!(normals.len(), mesh.positions.len());
        for n in normals {
            assert!(
                (n.length() - 1.0).abs() < 1e-5,
                "normal {n} in {}",
                mesh.name
            );
        }
        assert!(mesh.color.iter().all(|c| (0.0..=1.0).contains(c)));
    }
}

/// A scratch folder under the system temp dir, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("riss-obj-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.0.join(name);
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        fs::write(&path, text).unwrap();
        path
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

// ---------------------------------------------------------------------------------------
// Real meshes

#[test]
fn cornell_box_has_8_objects_36_triangles_and_resolves_negative_indices() {
    let scene = ok(&mesh_path("cornell_box.obj"));
    assert_eq!(scene.nodes[0].name, "cornell_box");
    // front_wall has vertices but no faces, so it is dropped.
    assert_eq!(
        child_names(&scene),
        [
            "floor",
            "light",
            "ceiling",
            "back_wall",
            "green_wall",
            "red_wall",
            "short_block",
            "tall_block"
        ]
    );
    assert_eq!(triangle_count(&scene), 36);
    // `f -4 -3 -2 -1` right after the light's four `v` lines.
    let light = mesh_named(&scene, "light");
    let expected = [
        Vec3::new(343.0, 548.0, 227.0),
        Vec3::new(343.0, 548.0, 332.0),
        Vec3::new(213.0, 548.0, 332.0),
        Vec3::new(213.0, 548.0, 227.0),
    ];
    let corners: Vec<Vec3> = [0, 1, 2, 0, 2, 3].map(|i| expected[i]).to_vec();
    let got: Vec<Vec3> = light
        .indices
        .iter()
        .map(|&i| light.positions[i as usize])
        .collect();
    assert_eq!(got, corners);
    // Materials from both `mtllib` lines, comments at the end of mtl lines.
    assert_eq!(mesh_named(&scene, "floor").color, [1.0, 1.0, 1.0, 1.0]);
    assert_eq!(mesh_named(&scene, "red_wall").color, [1.0, 0.0, 0.0, 1.0]);
    assert_eq!(mesh_named(&scene, "green_wall").color, [0.0, 1.0, 0.0, 1.0]);
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
}

#[test]
fn negative_indices_give_the_same_mesh_as_positive_ones() {
    let path = mesh_path("negative_indices.obj");
    let negative = ok(&path);
    assert_eq!(triangle_count(&negative), 12);
    // Resolve every relative index by hand (8 v, 14 vt, 6 vn come before all faces).
    let text = fs::read_to_string(&path).unwrap();
    let counts = [8i64, 14, 6];
    let positive: String = text
        .lines()
        .map(|line| match line.strip_prefix("f ") {
            Some(rest) => {
                let words: Vec<String> = rest
                    .split_whitespace()
                    .map(|word| {
                        let parts: Vec<String> = word
                            .split('/')
                            .enumerate()
                            .map(|(k, x)| (counts[k] + x.parse::<i64>().unwrap() + 1).to_string())
                            .collect();
                        parts.join("/")
                    })
                    .collect();
                format!("f {}\n", words.join(" "))
            }
            None => format!("{line}\n"),
        })
        .collect();
    assert!(!positive.contains("f -") && !positive.contains("/-"));
    let positive = import_text("negative_indices.obj", &positive).unwrap();
    assert_eq!(negative.meshes, positive.meshes);
    // The file's normals are used: every vertex normal is one of the six axis normals.
    let normals = negative.meshes[0].normals.as_ref().unwrap();
    assert!(normals.iter().all(|n| n.abs().max_element() == 1.0));
}

#[test]
fn quad_obj_mixes_face_formats() {
    let scene = ok(&mesh_path("quad.obj"));
    assert_eq!(child_names(&scene), ["Quad", "Quad_face", "Tri_v_vn"]);
    let counts: Vec<usize> = scene.meshes.iter().map(|m| m.indices.len() / 3).collect();
    assert_eq!(counts, [2, 2, 1]);
    // Quad_face has `vn 0 0 1` on every vertex; the convex quad is split 0-2.
    let quad = mesh_named(&scene, "Quad_face");
    assert!(quad.normals.as_ref().unwrap().iter().all(|&n| n == Vec3::Z));
    assert_eq!(quad.indices, [0, 1, 2, 0, 2, 3]);
    // Quad has no vn: computed normals of a square in z = 0, facing +z.
    let computed = mesh_named(&scene, "Quad");
    assert!(
        computed
            .normals
            .as_ref()
            .unwrap()
            .iter()
            .all(|n| (*n - Vec3::Z).length() < 1e-6)
    );
}

/// Twice the signed area of a 2D polygon (shoelace).
fn polygon_area2(points: &[DVec2]) -> f64 {
    (0..points.len())
        .map(|i| points[i].perp_dot(points[(i + 1) % points.len()]))
        .sum()
}

/// Winding number of `p` with respect to a closed 2D polygon.
fn winding_number(points: &[DVec2], p: DVec2) -> i32 {
    let mut winding = 0;
    for i in 0..points.len() {
        let (a, b) = (points[i], points[(i + 1) % points.len()]);
        let side = (b - a).perp_dot(p - a);
        if a.y <= p.y && b.y > p.y && side > 0.0 {
            winding += 1;
        } else if a.y > p.y && b.y <= p.y && side < 0.0 {
            winding -= 1;
        }
    }
    winding
}

#[test]
fn concave_66_gon_is_ear_clipped_not_fanned() {
    let path = mesh_path("concave_polygon.obj");
    let scene = ok(&path);
    assert_eq!(child_names(&scene), ["default"]);
    let mesh = &scene.meshes[0];
    assert_eq!(mesh.indices.len() / 3, 64);
    assert_eq!(mesh.color, [0.141176, 0.184314, 0.411765, 1.0]);

    // The polygon from the file, in file order: it lies in the plane x = -1.146 and is a
    // ring whose two boundaries are joined by a bridge (vertices 31 and 32 appear twice).
    let text = fs::read_to_string(&path).unwrap();
    let v: Vec<DVec3> = text
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let c: Vec<f64> = l
                .split_whitespace()
                .map(|x| x.parse::<f32>().unwrap().into())
                .collect();
            DVec3::new(c[0], c[1], c[2])
        })
        .collect();
    let face: Vec<usize> = text
        .lines()
        .find_map(|l| l.strip_prefix("f "))
        .unwrap()
        .split_whitespace()
        .map(|w| w.split('/').next().unwrap().parse::<usize>().unwrap() - 1)
        .collect();
    assert_eq!(face.len(), 66);
    let polygon: Vec<DVec3> = face.iter().map(|&i| v[i]).collect();
    let newell: DVec3 = (0..66)
        .map(|i| polygon[i].cross(polygon[(i + 1) % 66]))
        .sum();
    let polygon_area = newell.length() / 2.0;
    let to_2d = |p: DVec3| DVec2::new(p.y, p.z);
    let mut outline: Vec<DVec2> = polygon.iter().map(|&p| to_2d(p)).collect();
    if polygon_area2(&outline) < 0.0 {
        outline.reverse();
    }

    let mut area_sum = 0.0;
    for tri in mesh.indices.chunks(3) {
        let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[tri[k] as usize].as_dvec3());
        let normal = (b - a).cross(c - a);
        area_sum += normal.length() / 2.0;
        // Every triangle winds like the polygon (none flipped, so none overlaps another).
        assert!(normal.dot(newell) > 0.0, "triangle {tri:?} is flipped");
        // And lies inside it (the ring has a hole: a fan would cover it).
        let centroid = to_2d((a + b + c) / 3.0);
        assert_eq!(
            winding_number(&outline, centroid),
            1,
            "triangle {tri:?} is outside"
        );
    }
    assert!(
        (area_sum - polygon_area).abs() < 1e-5 * polygon_area,
        "triangles cover {area_sum}, polygon is {polygon_area}"
    );
}

#[test]
fn rabbit_triangulates_quads_and_16_gons() {
    let scene = ok(&mesh_path("rabbit.obj"));
    assert_eq!(scene.nodes.len(), 1 + 9);
    assert_eq!(triangle_count(&scene), 1252);
    assert!(scene.meshes.iter().all(|m| m.color == [1.0, 0.0, 1.0, 1.0]));
    // Each polygon's triangles face the way of the file's normals.
    for mesh in &scene.meshes {
        let normals = mesh.normals.as_ref().unwrap();
        for tri in mesh.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[tri[k] as usize]);
            let n = (b - a).cross(c - a);
            if n.length() > 1e-6 {
                let vertex_normals: Vec3 = tri.iter().map(|&i| normals[i as usize]).sum();
                assert!(n.dot(vertex_normals) > 0.0, "{}: {tri:?}", mesh.name);
            }
        }
    }
}

#[test]
fn regr01_reads_latin1_material_names() {
    let scene = ok(&mesh_path("regr01.obj"));
    assert_eq!(triangle_count(&scene), 2710);
    // `usemtl Terraindæk` (byte 0xE6) finds `newmtl Terraindæk` in the Latin-1 mtl.
    let terrain = mesh_named(&scene, "Terraindek-01");
    assert_eq!(terrain.color, [0.4, 0.3, 0.3, 1.0]);
    assert!(
        !scene
            .warnings
            .iter()
            .any(|w| w.message.contains("Terraind"))
    );
    assert!(has_warning(&scene, Some(4841), "Latin-1"));
    let mtl = scene
        .warnings
        .iter()
        .find(|w| w.path.ends_with("regr01.mtl"))
        .unwrap();
    assert_eq!(mtl.line, Some(67));
}

#[test]
fn spider_has_19_groups_and_its_materials() {
    let scene = ok(&mesh_path("spider.obj"));
    assert_eq!(scene.nodes.len(), 1 + 19);
    assert_eq!(triangle_count(&scene), 1368);
    assert_eq!(
        mesh_named(&scene, "OK").color,
        [0.827451, 0.792157, 0.772549, 1.0]
    );
    // Its `vn 0 0 0` (line 1560) is used by the four teeth groups: only those vertices get
    // computed normals, with one warning per mesh.
    assert_eq!(scene.warnings.len(), 4, "{:?}", scene.warnings);
    assert!(
        scene
            .warnings
            .iter()
            .all(|w| w.message.contains("length 0"))
    );
}

#[test]
fn groups_obj_has_15_objects() {
    let scene = ok(&mesh_path("groups.obj"));
    assert_eq!(scene.nodes.len(), 1 + 15);
    assert_eq!(triangle_count(&scene), 2308);
}

#[test]
fn box_without_final_newline_loads() {
    let scene = ok(&mesh_path("box_without_lineending.obj"));
    assert_eq!(triangle_count(&scene), 12);
}

#[test]
fn missing_mtl_is_a_warning() {
    // CRLF, `mtllib` after `g`, and the library named is `.mat`, which does not exist.
    let scene = ok(&mesh_path("cube_mtllib_after_g.obj"));
    assert_eq!(triangle_count(&scene), 12);
    assert!(has_warning(&scene, Some(2), "not found"));
    assert!(has_warning(&scene, Some(3), "MyMaterial"));
    assert_eq!(scene.meshes[0].color, DEFAULT_COLOR);
}

#[test]
fn import_file_dispatches_obj() {
    let scene = import_file(&mesh_path("box_without_lineending.obj")).unwrap();
    assert_eq!(triangle_count(&scene), 12);
}

#[test]
fn unlicensed_and_stanford_meshes_from_shared_folder() {
    for (name, triangles) in [
        ("suzanne.obj", 968),
        ("teapot.obj", 6320),
        ("stanford-bunny.obj", 69_451),
        ("dragon.obj", 20_000),
        ("armadillo.obj", 99_976),
    ] {
        let Some(path) = shared_mesh(name) else {
            continue;
        };
        let scene = ok(&path);
        assert_eq!(triangle_count(&scene), triangles, "{name}");
        assert_eq!(scene.nodes.len(), 2, "{name}");
    }
}

// ---------------------------------------------------------------------------------------
// Malformed and hostile files

fn all_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            all_files(&path, out);
        } else {
            let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
            // Everything but the sidecars and notes is input (the clusterfuzz files have
            // no extension).
            if !matches!(ext, "mtl" | "md" | "txt") {
                out.push(path);
            }
        }
    }
}

/// The two stress files of the shared collection, generated here (same content).
fn stress_files() -> Vec<(&'static str, Vec<u8>)> {
    let mut ngon = String::new();
    for i in 0..20_000 {
        let angle = std::f64::consts::TAU * f64::from(i) / 20_000.0;
        ngon += &format!("v {:.6} {:.6} 0\n", angle.cos(), angle.sin());
    }
    ngon += "f";
    for i in 1..=20_000 {
        ngon += &format!(" {i}");
    }
    ngon += "\n";
    let long_line = format!(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\n# {}\nf 1 2 3\n",
        "x".repeat(1 << 20)
    );
    vec![
        ("repro_huge-ngon-20k.obj", ngon.into_bytes()),
        ("repro_1MiB-line.obj", long_line.into_bytes()),
    ]
}

#[test]
fn every_bad_file_imports_validly_or_fails_clearly() {
    let mut files = Vec::new();
    all_files(&data("bad-obj"), &mut files);
    files.sort();
    assert!(files.len() >= 130, "{} files", files.len());
    let (mut oks, mut errors) = (0, 0);
    for path in &files {
        let bytes = fs::read(path).unwrap();
        // From disk (materials read) and from memory (none read, as the fuzzer does).
        let results = [
            catch_unwind(|| import_obj(path)),
            catch_unwind(|| import_obj_bytes(path, &bytes, None)),
        ];
        for result in results {
            match result.unwrap_or_else(|_| panic!("{} panicked", path.display())) {
                Ok(scene) => {
                    assert_valid(&scene);
                    oks += 1;
                }
                Err(error) => {
                    error_line(&error, path);
                    errors += 1;
                }
            }
        }
    }
    for (name, bytes) in stress_files() {
        let scene = import_obj_bytes(Path::new(name), &bytes, None).unwrap();
        assert_valid(&scene);
    }
    println!("{oks} imports, {errors} clear errors");
    assert!(oks > 0 && errors > 0);
}

#[test]
fn relative_index_two_before_start_is_an_error_not_a_panic() {
    // tobj 4.0.5 panics here in debug builds ("attempt to multiply with overflow").
    for (file, what) in [
        (
            "repro_tobj_relative-texcoord-two-before-start.obj",
            "texture coordinate",
        ),
        ("repro_tobj_relative-normal-two-before-start.obj", "normal"),
        (
            "repro_tobj_relative-texcoord-before-start.obj",
            "texture coordinate",
        ),
        ("repro_tobj_relative-normal-before-start.obj", "normal"),
    ] {
        let (line, message) = parse_error(&bad_path(file));
        assert_eq!(line, 5, "{file}");
        assert!(
            message.contains(what) && message.contains("before the first"),
            "{message}"
        );
    }
    let (line, message) = parse_error(&bad_path(
        "repro_tinyobj-talos-2020-1212_relative-before-start.obj",
    ));
    assert_eq!((line, message.contains("-4")), (4, true), "{message}");
    let (line, _) = parse_error(&bad_path("invalid-relative-vertex-index.obj"));
    assert_eq!(line, 1);
}

#[test]
fn zero_and_out_of_range_indices_are_errors_naming_the_index() {
    for (file, line, index) in [
        ("repro_tobj_zero-texcoord-normal-index.obj", 6, "index 0"),
        ("repro_vcglib-pr90_zero-index.obj", 7, "index 0"),
        ("issue-140-zero-face-idx.obj", 16, "index 0"),
        ("malformed.obj", 23, "index 12"),
        ("invalid_index.obj", 12, "index 7"),
        ("repro_g3n-pr322_index-999999.obj", 4, "999999"),
        ("repro_g3n-pr322_negative-100.obj", 4, "-100"),
        ("repro_u32-wrap-index.obj", 4, "4294967298"),
        (
            "repro_i64-min-negative-index.obj",
            4,
            "-9223372036854775808",
        ),
        (
            "repro_i64-overflow-index.obj",
            4,
            "99999999999999999999999999",
        ),
        (
            "repro_tobj_huge-texcoord-index.obj",
            5,
            "9223372036854775807",
        ),
        ("repro_pcl-pr6448_vertex-oob-with-normal.obj", 5, "999999"),
        (
            "repro_pcl-pr6448_normal-index-no-normals.obj",
            4,
            "normal index 1",
        ),
        (
            "repro_assimp-5453_vt-index-without-vt.obj",
            5,
            "texture coordinate index 1",
        ),
        ("repro_pcl-pr6448_non-numeric-index.obj", 4, "abc"),
        ("repro_fastobj-38_f-f-infinite-loop.obj", 1, "`f`"),
    ] {
        let (got, message) = parse_error(&bad_path(file));
        assert_eq!(got, line, "{file}: {message}");
        assert!(message.contains(index), "{file}: {message}");
    }
}

#[test]
fn non_finite_positions_are_errors_at_the_first_bad_vertex() {
    let (line, message) = parse_error(&bad_path("repro_nan-inf-positions.obj"));
    assert_eq!(line, 1);
    assert!(message.contains("not finite"), "{message}");
    // nan, inf, then MSVC's 1.#IND: the first one is reported.
    assert_eq!(parse_error(&bad_path("test-nan.obj")).0, 12);
    let (line, message) = import_text("big.obj", "v 0 0 0\nv 1e39 0 0\n")
        .map(|_| ())
        .map_err(|e| error_line(&e, Path::new("big.obj")))
        .unwrap_err();
    assert_eq!(line, 2);
    assert!(message.contains("not finite"), "{message}");
    // w scales x/y/z; a tiny w overflows them.
    assert!(import_text("w.obj", "v 1e30 0 0 1e-30\n").is_err());
    assert!(import_text("w.obj", "v 1 0 0 0\n").is_err());
}

#[test]
fn malformed_numbers_are_errors_naming_the_line() {
    for (file, line) in [
        ("repro_bad-float-token.obj", 1),
        ("repro_vertex-no-components.obj", 1),
        ("repro_truncated_mid-vertex.obj", 6),
    ] {
        assert_eq!(parse_error(&bad_path(file)).0, line, "{file}");
    }
}

#[test]
fn nul_bytes_are_clear_errors() {
    let (line, message) = parse_error(&bad_path("repro_nul-byte.obj"));
    assert_eq!(line, 2);
    assert!(message.contains("NUL"), "{message}");
    let fuzz = bad_path("clusterfuzz-testcase-minimized-fuzz_ParseFromString-4877060179886080");
    assert!(parse_error(&fuzz).1.contains("NUL"));
}

/// UTF-16 with a byte order mark (big or little endian) is decoded: the same box as its
/// UTF-8 text.
#[test]
fn utf16_files_with_a_byte_order_mark_load() {
    let path = bad_path("box_UTF16BE.obj");
    let big_endian = fs::read(&path).unwrap();
    let units: Vec<u16> = big_endian[2..]
        .chunks_exact(2)
        .map(|p| u16::from_be_bytes([p[0], p[1]]))
        .collect();
    let utf8 = String::from_utf16(&units).unwrap();
    let expected = import_obj_bytes(&path, utf8.as_bytes(), None).unwrap();
    assert_eq!(triangle_count(&expected), 12, "a box of 6 quads");
    let from_be = import_obj_bytes(&path, &big_endian, None).unwrap();
    assert_eq!(from_be.meshes, expected.meshes);
    let mut little_endian = vec![0xFF, 0xFE];
    little_endian.extend(units.iter().flat_map(|u| u.to_le_bytes()));
    let from_le = import_obj_bytes(&path, &little_endian, None).unwrap();
    assert_eq!(from_le.meshes, expected.meshes);
    // Broken UTF-16 is an error naming the line: an unpaired surrogate on line 2, and
    // half a character at the end.
    let mut broken = vec![0xFF, 0xFE];
    broken.extend("v 0 0 0\nv ".encode_utf16().flat_map(|u| u.to_le_bytes()));
    broken.extend(0xD800u16.to_le_bytes());
    let message = import_obj_bytes(&path, &broken, None)
        .unwrap_err()
        .to_string();
    assert!(
        message.contains(":2:") && message.contains("surrogate"),
        "{message}"
    );
    let mut odd = little_endian.clone();
    odd.push(b'v');
    let message = import_obj_bytes(&path, &odd, None).unwrap_err().to_string();
    assert!(message.contains("half a character"), "{message}");
}

#[test]
fn latin1_file_loads() {
    let scene = ok(&bad_path("repro_latin1-byte.obj"));
    assert_eq!(triangle_count(&scene), 1);
    assert!(has_warning(&scene, Some(4), "Latin-1"));
    // `usemtl café` has no library: the name survives into the warning.
    assert!(has_warning(&scene, Some(4), "café"));
}

#[test]
fn mtllib_path_traversal_is_refused() {
    let scene = ok(&bad_path("repro_mtllib-path-traversal.obj"));
    assert_eq!(triangle_count(&scene), 1);
    assert!(has_warning(&scene, Some(1), "refused"));

    // A library that exists outside the model's folder must not be read: had it been,
    // the mesh would be red.
    let dir = TempDir::new("traversal");
    dir.write("outside.mtl", "newmtl red\nKd 1 0 0\n");
    let red_face = "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n";
    for mtllib in ["../outside.mtl", "..\\outside.mtl", "sub/../../outside.mtl"] {
        let model = dir.write("model/m.obj", &format!("mtllib {mtllib}\n{red_face}"));
        let scene = ok(&model);
        assert_eq!(scene.meshes[0].color, DEFAULT_COLOR, "{mtllib}");
        assert!(has_warning(&scene, Some(1), "refused"), "{mtllib}");
    }
    let absolute = dir.0.join("outside.mtl");
    let model = dir.write(
        "model/m.obj",
        &format!("mtllib {}\n{red_face}", absolute.display()),
    );
    assert_eq!(ok(&model).meshes[0].color, DEFAULT_COLOR);
    // The same library inside the folder is read.
    dir.write("model/inside.mtl", "newmtl red\nKd 1 0 0\n");
    let model = dir.write("model/m.obj", &format!("mtllib inside.mtl\n{red_face}"));
    assert_eq!(ok(&model).meshes[0].color, [1.0, 0.0, 0.0, 1.0]);
}

#[test]
fn windows_paths_spaces_and_several_libraries_in_mtllib() {
    let dir = TempDir::new("mtlpaths");
    dir.write("mats/a.mtl", "newmtl a\nKd 0 0 1\n");
    dir.write("b.mtl", "newmtl b\nKd 0 1 0\n");
    dir.write("with space.mtl", "newmtl c\nKd 1 0 0\n");
    let faces = "v 0 0 0\nv 1 0 0\nv 0 1 0\ng A\nusemtl a\nf 1 2 3\ng B\nusemtl b\nf 1 2 3\n";
    let model = dir.write("m.obj", &format!("mtllib .\\mats\\a.mtl b.mtl\n{faces}"));
    let scene = ok(&model);
    assert_eq!(mesh_named(&scene, "A").color, [0.0, 0.0, 1.0, 1.0]);
    assert_eq!(mesh_named(&scene, "B").color, [0.0, 1.0, 0.0, 1.0]);
    let model = dir.write(
        "m.obj",
        "mtllib with space.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl c\nf 1 2 3\n",
    );
    assert_eq!(ok(&model).meshes[0].color, [1.0, 0.0, 0.0, 1.0]);
}

#[test]
fn bad_mtl_lines_are_skipped_with_warnings() {
    let dir = TempDir::new("badmtl");
    // `Kd 1 1` panics in tobj's MTL parser; `Ns x` would fail the whole file.
    dir.write(
        "m.mtl",
        "newmtl a\nKd 1 1\nNs x\nnewmtl b\nKd 0 1 0\nnewmtl\nmap_Kd\nnewmtl c\nKd nan 0 0\n",
    );
    let model = dir.write(
        "m.obj",
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\ng A\nusemtl a\nf 1 2 3\ng B\nusemtl b\nf 1 2 3\ng C\nusemtl c\nf 1 2 3\n",
    );
    let scene = ok(&model);
    assert_eq!(mesh_named(&scene, "A").color, DEFAULT_COLOR);
    assert_eq!(mesh_named(&scene, "B").color, [0.0, 1.0, 0.0, 1.0]);
    assert_eq!(mesh_named(&scene, "C").color, DEFAULT_COLOR);
    let mtl_lines: Vec<Option<usize>> = scene
        .warnings
        .iter()
        .filter(|w| w.path.ends_with("m.mtl"))
        .map(|w| w.line)
        .collect();
    assert_eq!(mtl_lines, [Some(2), Some(3), Some(6), Some(7)]);
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.message.contains("non-finite Kd"))
    );
}

#[test]
fn no_material_dir_reads_no_library() {
    let path = mesh_path("cornell_box.obj");
    let scene = import_obj_bytes(&path, &fs::read(&path).unwrap(), None).unwrap();
    assert!(scene.meshes.iter().all(|m| m.color == DEFAULT_COLOR));
    assert!(has_warning(&scene, Some(8), "not read"));
}

#[test]
fn short_faces_lines_and_points_are_dropped_with_warnings() {
    let scene = ok(&bad_path("invalid-face-definition.obj"));
    // `f 1` and `f 8 7` are the only faces: nothing is left.
    assert!(scene.meshes.is_empty());
    assert_eq!(scene.nodes.len(), 1);
    assert!(has_warning(&scene, Some(15), "dropped"));
    assert!(has_warning(&scene, Some(18), "dropped"));

    let scene = ok(&bad_path("repro_assimp-pr1654_line-with-one-index.obj"));
    assert_eq!(triangle_count(&scene), 1);
    for line in 7..=10 {
        assert!(has_warning(&scene, Some(line), "line element"));
    }
    let scene = ok(&bad_path("notenoughindices.obj"));
    assert_eq!(triangle_count(&scene), 1);
    assert!(has_warning(&scene, Some(9), "dropped"));
    // A polyline is not a polygon, though tobj would read it as one.
    let scene = ok_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nl 1 2 3 4\np 1\nf 1 2 3\n");
    assert_eq!(triangle_count(&scene), 1);
    assert!(has_warning(&scene, Some(5), "line element"));
    assert!(has_warning(&scene, Some(6), "point element"));
    // The vertices of dropped elements do not end up in the mesh.
    assert_eq!(scene.meshes[0].positions.len(), 3);
}

#[test]
fn malformed2_drops_the_empty_face_and_warns_about_the_material() {
    let scene = ok(&bad_path("malformed2.obj"));
    assert_eq!(triangle_count(&scene), 10);
    assert!(has_warning(&scene, Some(23), "dropped"));
    assert!(has_warning(&scene, Some(22), "DefaultDoesNotExist"));
}

#[test]
fn empty_files_give_an_empty_scene_with_a_warning() {
    for file in [
        "empty.obj",
        "obj_empty.obj",
        "repro_truncated_two-index-face.obj",
    ] {
        let scene = ok(&bad_path(file));
        assert_eq!(scene.nodes.len(), 1, "{file}");
        assert!(scene.meshes.is_empty(), "{file}");
        assert!(
            scene
                .warnings
                .iter()
                .any(|w| w.message.contains("no faces")),
            "{file}"
        );
    }
    assert_eq!(ok(&bad_path("empty.obj")).nodes[0].name, "empty");
}

#[test]
fn zero_area_triangles_are_kept_in_file_order() {
    let scene = ok(&bad_path("repro_degenerate-faces.obj"));
    assert_eq!(triangle_count(&scene), 2);
    let scene = ok_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 1 1\nf 1 2 3\nf 2 2 3\n");
    let mesh = &scene.meshes[0];
    assert_eq!(mesh.indices, [0, 0, 0, 0, 1, 2, 1, 1, 2]);
}

#[test]
fn non_finite_normals_are_replaced_by_computed_ones() {
    let scene = ok(&bad_path("repro_assimp-1201_huge-float.obj"));
    assert!(has_warning(&scene, Some(5), "computed"));
    let normals = scene.meshes[0].normals.as_ref().unwrap();
    // The triangle lies in z = 0 and winds counter-clockwise seen from +z.
    assert!(normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6));
}

#[test]
fn computed_normals_are_area_weighted_and_defined_everywhere() {
    // A big and a small triangle meet at vertex 1 at right angles; vertex 4 is used
    // only by a zero-area triangle.
    let scene = ok_text(
        "v 0 0 0\nv 10 0 0\nv 0 10 0\nv 0 0 1\nv 0 1 0\nv 5 5 5\nf 1 2 3\nf 1 5 4\nf 6 6 6\n",
    );
    let mesh = &scene.meshes[0];
    let normals = mesh.normals.as_ref().unwrap();
    let vertex = |p: Vec3| mesh.positions.iter().position(|&q| q == p).unwrap();
    let shared = normals[vertex(Vec3::ZERO)];
    // Areas 50 and 0.5: the weighted mean of +z and +x (f 1 5 4 winds to +x).
    let expected = (Vec3::Z * 50.0 + Vec3::X * 0.5).normalize();
    assert!((shared - expected).length() < 1e-6, "{shared}");
    assert_eq!(normals[vertex(Vec3::splat(5.0))], FALLBACK_NORMAL);
    // Some vertices with a file normal and some without: all computed.
    let scene = ok_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 -1\nf 1//1 2//1 3\n");
    assert!(
        scene.meshes[0]
            .normals
            .as_ref()
            .unwrap()
            .iter()
            .all(|&n| n == Vec3::Z)
    );
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.message.contains("no normal"))
    );
    // Non-unit file normals are normalised.
    let scene = ok_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 -3\nf 1//1 2//1 3//1\n");
    assert!(
        scene.meshes[0]
            .normals
            .as_ref()
            .unwrap()
            .iter()
            .all(|&n| n == -Vec3::Z)
    );
}

#[test]
fn concave_quads_are_split_along_the_inner_diagonal() {
    // A dart: vertex 2 is reflex, so the usual 1-3 split would leave the quad.
    let scene = ok_text("v 0 0 0\nv 1 0.8 0\nv 2 0 0\nv 1 2 0\nf 1 2 3 4\n");
    assert_eq!(scene.meshes[0].indices, [0, 1, 3, 1, 2, 3]);
    let scene = ok_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
    assert_eq!(scene.meshes[0].indices, [0, 1, 2, 0, 2, 3]);
}

#[test]
fn huge_ngon_is_triangulated_inside_the_circle() {
    let (_, bytes) = stress_files().swap_remove(0);
    let scene = import_obj_bytes(Path::new("ngon.obj"), &bytes, None).unwrap();
    let mesh = &scene.meshes[0];
    assert_eq!(mesh.indices.len() / 3, 19_998);
    let area: f64 = mesh
        .indices
        .chunks(3)
        .map(|t| {
            let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize].as_dvec3());
            (b - a).cross(c - a).length() / 2.0
        })
        .sum();
    // Unsigned areas add up to the polygon's area (about pi) only if no triangle is
    // flipped or overlaps another.
    assert!((area - std::f64::consts::PI).abs() < 1e-4, "{area}");
}

#[test]
fn tobj_misreadings_are_corrected() {
    // Inline comments, an indented `g`, a tab after `usemtl`, a 1D `vt`, lone CRs.
    let scene = ok_text(
        "v 0 0 0 # origin\nv 1 0 0\nv 0 1 0\nvt 0.5\n  g  indented name \nusemtl\tm\nf 1/1 2/1 3/1 # tri\r\rv 1 1 0\rf 2 4 3\r",
    );
    assert_eq!(child_names(&scene), ["indented name"]);
    assert_eq!(triangle_count(&scene), 2);
    assert!(has_warning(&scene, Some(6), "`m`"));
    // Colours on some vertices only (tobj: FaceColorOutOfBounds).
    let scene = ok_text("v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0\nf 3 2 1\n");
    assert_eq!(triangle_count(&scene), 1);
    // A colour that is not numbers: tobj keeps the part before the bad value, which puts
    // colours out of step with vertices.
    let scene = ok_text("v 0 0 0 1 x 0\nv 1 0 0 1 x 0\nv 0 1 0 1 x 0\nf 3 2 1\n");
    assert_eq!(triangle_count(&scene), 1);
    // A UTF-8 byte order mark does not hide the first line.
    let scene = ok_text("\u{feff}v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    assert_eq!(triangle_count(&scene), 1);
}

#[test]
fn one_unnamed_model_still_gets_a_child_node() {
    let scene = ok_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    assert_eq!(scene.nodes.len(), 2);
    assert_eq!(scene.nodes[0].name, "test");
    assert_eq!(scene.nodes[1].parent, Some(0));
    assert_eq!(scene.nodes[1].mesh, Some(0));
    assert_eq!(scene.meshes[0].color, DEFAULT_COLOR);
}

#[test]
fn warnings_are_capped() {
    let mut text = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    for _ in 0..1000 {
        text += "l 1 2\n";
    }
    let scene = ok_text(&text);
    assert!(scene.warnings.len() <= 101);
    assert!(
        scene
            .warnings
            .last()
            .unwrap()
            .message
            .contains("more warnings")
    );
}

#[test]
fn io_errors_name_the_file() {
    let missing = data("meshes/does-not-exist.obj");
    let error = import_obj(&missing).unwrap_err();
    assert!(matches!(error, ImportError::Io { .. }));
    assert!(error.to_string().contains("does-not-exist.obj"));
}
