//! The command line, run through `riss::cli::run_args` (in process) and, for exit codes
//! and stderr, through the built binary.

use std::path::{Path, PathBuf};
use std::process::Command;

use glam::{DMat4, DVec3};
use riss::Error;
use riss_editor::files::{SceneSource, load_scene};
use riss_editor::views::ViewKind;
use serde_json::Value;

/// Runs the command line in process; stdout and stderr as strings.
fn run(args: &[&str]) -> Result<(String, String), Error> {
    let mut out = Vec::new();
    let mut err = Vec::new();
    let mut full = vec!["riss"];
    full.extend_from_slice(args);
    riss::cli::run_args(full, &mut out, &mut err)?;
    Ok((
        String::from_utf8(out).unwrap(),
        String::from_utf8(err).unwrap(),
    ))
}

/// `riss pick` in process: one parsed JSON value per output line.
fn pick(args: &[&str]) -> Vec<Value> {
    let mut full = vec!["pick"];
    full.extend_from_slice(args);
    let (out, _) = run(&full).unwrap_or_else(|e| panic!("{args:?}: {e}"));
    out.lines()
        .map(|line| serde_json::from_str(line).unwrap())
        .collect()
}

fn vec3(value: &Value) -> DVec3 {
    let a = value.as_array().expect("array of 3");
    assert_eq!(a.len(), 3);
    DVec3::new(
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    )
}

fn assert_close(actual: DVec3, expected: DVec3, tolerance: f64, what: &str) {
    assert!(
        actual.abs_diff_eq(expected, tolerance),
        "{what}: {actual} != {expected} (tolerance {tolerance})"
    );
}

/// The built binary, for exit codes and stderr.
fn binary(args: &[&str]) -> (Option<i32>, String, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_riss"))
        .args(args)
        .output()
        .unwrap();
    (
        output.status.code(),
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

/// The default scene's nodes (path, depth), in depth-first order, as the generator
/// script `scripts/make_default_scene.py` lays them out.
const DEFAULT_NODES: [(&str, usize); 16] = [
    ("assembly", 0),
    ("assembly/base_plate", 1),
    ("assembly/base_plate/bolt_0", 2),
    ("assembly/base_plate/bolt_1", 2),
    ("assembly/base_plate/bolt_2", 2),
    ("assembly/base_plate/bolt_3", 2),
    ("assembly/base_plate/service_cover", 2),
    ("assembly/base_plate/column", 2),
    ("assembly/base_plate/column/shoulder", 3),
    ("assembly/base_plate/column/arm", 3),
    ("assembly/base_plate/column/arm/elbow", 4),
    ("assembly/base_plate/column/arm/forearm", 4),
    ("assembly/base_plate/column/arm/forearm/wrist", 5),
    ("assembly/base_plate/column/arm/forearm/gripper", 5),
    (
        "assembly/base_plate/column/arm/forearm/gripper/finger_left",
        6,
    ),
    (
        "assembly/base_plate/column/arm/forearm/gripper/finger_right",
        6,
    ),
];

// ---------------------------------------------------------------------------------------
// OBJ fixtures

/// The OBJ text of an axis-aligned box as group `name`: 8 vertices (numbered from
/// `first_vertex`, 1-based) and 12 triangles, faces in the order +X, -X, +Y, -Y, +Z, -Z,
/// each quad (p0, p1, p2, p3) counter-clockwise from outside, written as the triangles
/// (p0, p1, p2), (p0, p2, p3) (the default scene's generator uses the same layout).
fn box_obj(name: &str, lo: DVec3, hi: DVec3, first_vertex: usize) -> String {
    let corner = |x: bool, y: bool, z: bool| {
        DVec3::new(
            if x { hi.x } else { lo.x },
            if y { hi.y } else { lo.y },
            if z { hi.z } else { lo.z },
        )
    };
    let mut vertices: Vec<DVec3> = Vec::new();
    let mut index = |p: DVec3| match vertices.iter().position(|&v| v == p) {
        Some(i) => i,
        None => {
            vertices.push(p);
            vertices.len() - 1
        }
    };
    let (f, t) = (false, true);
    let faces = [
        [(t, f, t), (t, f, f), (t, t, f), (t, t, t)],
        [(f, f, f), (f, f, t), (f, t, t), (f, t, f)],
        [(f, t, t), (t, t, t), (t, t, f), (f, t, f)],
        [(f, f, f), (t, f, f), (t, f, t), (f, f, t)],
        [(f, f, t), (t, f, t), (t, t, t), (f, t, t)],
        [(t, f, f), (f, f, f), (f, t, f), (t, t, f)],
    ];
    let mut triangles = Vec::new();
    for face in faces {
        let q = face.map(|(x, y, z)| index(corner(x, y, z)) + first_vertex);
        triangles.push([q[0], q[1], q[2]]);
        triangles.push([q[0], q[2], q[3]]);
    }
    let mut text = format!("g {name}\n");
    for v in &vertices {
        text += &format!("v {} {} {}\n", v.x, v.y, v.z);
    }
    for [a, b, c] in triangles {
        text += &format!("f {a} {b} {c}\n");
    }
    text
}

/// A temp folder with `boxes.obj`: group `near` (x 2..3, y and z -0.5..0.5) and group
/// `far` (x 5..7, y and z -1..1).
fn boxes_fixture() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("boxes.obj");
    let text = box_obj(
        "near",
        DVec3::new(2.0, -0.5, -0.5),
        DVec3::new(3.0, 0.5, 0.5),
        1,
    ) + &box_obj(
        "far",
        DVec3::new(5.0, -1.0, -1.0),
        DVec3::new(7.0, 1.0, 1.0),
        9,
    );
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

fn write_file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

// ---------------------------------------------------------------------------------------
// info

#[test]
fn info_tree_lists_every_node_indented_by_depth() {
    let (out, _) = run(&["info"]).unwrap();
    let lines: Vec<&str> = out.lines().collect();
    assert!(lines[0].contains("default_scene.gltf"), "{}", lines[0]);
    // Line 1 is the column header; node lines follow in depth-first order.
    for (k, (path, depth)) in DEFAULT_NODES.iter().enumerate() {
        let line = lines[2 + k];
        let name = path.rsplit('/').next().unwrap();
        let indent = "  ".repeat(*depth);
        assert!(
            line.starts_with(&format!("{indent}{name} ")),
            "{line:?} for {path}"
        );
        assert!(!line[indent.len()..].starts_with(' '));
    }
    let plate = lines[3];
    assert!(plate.contains("plate") && plate.contains(" 12 "), "{plate}");
    assert!(
        plate.contains("(-1.5, -0.1, -1)..(1.5, 0.1, 1)"),
        "local box: {plate}"
    );
    assert!(
        plate.contains("(-1.5, 0, -1)..(1.5, 0.2, 1)"),
        "world box: {plate}"
    );
    assert!(lines[8].contains("service_cover") && lines[8].contains("[hidden]"));
    assert!(!lines[3].contains("hidden"));
    let total = lines[2 + DEFAULT_NODES.len()];
    assert!(
        total.starts_with("total: 16 nodes (1 hidden), 9 meshes, 260 triangles"),
        "{total}"
    );
    assert!(lines[3 + DEFAULT_NODES.len()].contains("scene+BVH build"));
    // Explicit names of the default scene give the same report.
    assert_eq!(
        run(&["info", "-"]).unwrap().0.lines().nth(5),
        lines.get(5).copied()
    );
    assert_eq!(
        run(&["info", "default"]).unwrap().0.lines().nth(5),
        lines.get(5).copied()
    );
}

#[test]
fn info_json_describes_every_node() {
    let (out, _) = run(&["info", "--json"]).unwrap();
    let doc: Value = serde_json::from_str(&out).unwrap();
    let nodes = doc["nodes"].as_array().unwrap();
    assert_eq!(nodes.len(), DEFAULT_NODES.len());
    for (node, (path, depth)) in nodes.iter().zip(DEFAULT_NODES) {
        assert_eq!(node["path"], path);
        assert_eq!(node["name"], path.rsplit('/').next().unwrap());
        assert_eq!(node["depth"], depth);
        let parent = path.rsplit_once('/').map(|(p, _)| p);
        assert_eq!(node["parent"].as_str(), parent);
        let hidden = path.ends_with("service_cover");
        assert_eq!(node["visible"], !hidden);
        assert_eq!(node["effectively_visible"], !hidden);
    }
    // The root has no mesh: no local or world box, but a subtree box.
    assert_eq!(nodes[0]["mesh"], Value::Null);
    assert_eq!(nodes[0]["triangles"], 0);
    assert_eq!(nodes[0]["local_aabb"], Value::Null);
    assert_eq!(nodes[0]["world_aabb"], Value::Null);
    assert!(nodes[0]["subtree_aabb"]["min"].is_array());
    // The plate: a 3 x 0.2 x 2 box (f32 data) raised by 0.1.
    let plate = &nodes[1];
    assert_eq!(plate["mesh"], "plate");
    assert_eq!(plate["triangles"], 12);
    let local_min = vec3(&plate["local_aabb"]["min"]);
    let world_min = vec3(&plate["world_aabb"]["min"]);
    let world_max = vec3(&plate["world_aabb"]["max"]);
    assert_close(local_min, DVec3::new(-1.5, -0.1, -1.0), 1e-7, "local min");
    assert_close(world_min, DVec3::new(-1.5, 0.0, -1.0), 1e-7, "world min");
    assert_close(world_max, DVec3::new(1.5, 0.2, 1.0), 1e-7, "world max");
    // Instancing: the four bolts share one 64-triangle mesh.
    for bolt in &nodes[2..6] {
        assert_eq!(bolt["mesh"], "bolt");
        assert_eq!(bolt["triangles"], 64);
    }
    let totals = &doc["totals"];
    assert_eq!(totals["nodes"], 16);
    assert_eq!(totals["hidden_nodes"], 1);
    assert_eq!(totals["meshes"], 9);
    assert_eq!(totals["stored_triangles"], 260);
    let timings = &doc["timings_ms"];
    for key in ["parse", "scene_build", "total"] {
        assert!(timings[key].as_f64().unwrap() >= 0.0, "{key}");
    }
    assert_eq!(doc["warnings"], Value::Array(vec![]));
}

#[test]
fn info_reads_obj_files() {
    let (_dir, path) = boxes_fixture();
    let (out, _) = run(&["info", path.to_str().unwrap(), "--json"]).unwrap();
    let doc: Value = serde_json::from_str(&out).unwrap();
    let paths: Vec<&str> = doc["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n["path"].as_str().unwrap())
        .collect();
    assert_eq!(paths, ["boxes", "boxes/near", "boxes/far"]);
    let far = &doc["nodes"][2];
    assert_eq!(far["triangles"], 12);
    assert_close(
        vec3(&far["world_aabb"]["min"]),
        DVec3::new(5.0, -1.0, -1.0),
        0.0,
        "far min",
    );
    assert_close(
        vec3(&far["world_aabb"]["max"]),
        DVec3::new(7.0, 1.0, 1.0),
        0.0,
        "far max",
    );
    let (text, _) = run(&["info", path.to_str().unwrap()]).unwrap();
    assert!(
        text.contains("  near ") && text.contains("  far "),
        "{text}"
    );
}

#[test]
fn info_warnings_go_to_stderr() {
    let dir = tempfile::tempdir().unwrap();
    // A 2-index face is dropped with a warning.
    let path = write_file(
        dir.path(),
        "warn.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2\n",
    );
    let (out, err) = run(&["info", path.to_str().unwrap()]).unwrap();
    assert!(err.starts_with("warning: "), "{err:?}");
    assert!(err.contains("warn.obj"), "{err:?}");
    assert!(!out.contains("warning"));
    let (out, _) = run(&["info", path.to_str().unwrap(), "--json"]).unwrap();
    let doc: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        doc["warnings"].as_array().unwrap().len(),
        err.lines().count()
    );
}

// ---------------------------------------------------------------------------------------
// pick with rays

#[test]
fn ray_at_a_known_box_reports_node_triangle_t_and_points() {
    let (_dir, path) = boxes_fixture();
    // Origin (-1, 0.1, 0.2), direction +X (given with length 2). It enters `near` through
    // its -X face x = 2 at t = 3, point (2, 0.1, 0.2). That face is triangles 2 and 3:
    // p0 (2,-.5,-.5), p1 (2,-.5,.5), p2 (2,.5,.5), p3 (2,.5,-.5); the point has z > y, so
    // it is in (p0, p1, p2) = triangle 2. Solving P = u p0 + v p1 + w p2 in (y, z):
    // v = z - y = 0.1, w = y + 0.5 = 0.6, u = 0.3.
    let lines = pick(&[path.to_str().unwrap(), "--ray=-1,0.1,0.2,2,0,0"]);
    assert_eq!(lines.len(), 1);
    let line = &lines[0];
    let ray = &line["query"]["ray"];
    assert_eq!(vec3(&ray["origin"]), DVec3::new(-1.0, 0.1, 0.2));
    assert_eq!(vec3(&ray["direction"]), DVec3::X);
    assert!(line["query"].get("view").is_none() && line["query"].get("clip_from_world").is_none());
    assert!(line.get("hits").is_none());
    let hit = &line["hit"];
    assert_eq!(hit["node"], "boxes/near");
    assert_eq!(hit["triangle"], 2);
    assert!((hit["t"].as_f64().unwrap() - 3.0).abs() < 1e-12);
    assert_close(
        vec3(&hit["world"]),
        DVec3::new(2.0, 0.1, 0.2),
        1e-12,
        "world",
    );
    assert_close(
        vec3(&hit["local"]),
        DVec3::new(2.0, 0.1, 0.2),
        1e-12,
        "local",
    );
    assert_close(
        vec3(&hit["barycentric"]),
        DVec3::new(0.3, 0.1, 0.6),
        1e-12,
        "barycentric",
    );
    assert_close(
        vec3(&hit["normal_world"]),
        DVec3::NEG_X,
        1e-12,
        "normal_world",
    );
    assert_close(
        vec3(&hit["normal_local"]),
        DVec3::NEG_X,
        1e-12,
        "normal_local",
    );
    assert_eq!(hit["front_face"], true);
}

#[test]
fn all_lists_every_hit_sorted_by_t() {
    let (_dir, path) = boxes_fixture();
    // Through both boxes: near's -X (t 3) and +X (t 4) faces, far's -X (t 6) and +X
    // (t 8). On the +X faces (p0 (x,-s,s), p1 (x,-s,-s), p2 (x,s,-s), p3 (x,s,s)) the
    // point has z > -y, so it is in (p0, p2, p3) = triangle 1.
    let lines = pick(&[path.to_str().unwrap(), "--ray=-1,0.1,0.2,1,0,0", "--all"]);
    let hits = lines[0]["hits"].as_array().unwrap();
    let got: Vec<(&str, u64, f64, bool)> = hits
        .iter()
        .map(|h| {
            (
                h["node"].as_str().unwrap(),
                h["triangle"].as_u64().unwrap(),
                h["t"].as_f64().unwrap(),
                h["front_face"].as_bool().unwrap(),
            )
        })
        .collect();
    let expected = [
        ("boxes/near", 2, 3.0, true),
        ("boxes/near", 1, 4.0, false),
        ("boxes/far", 2, 6.0, true),
        ("boxes/far", 1, 8.0, false),
    ];
    assert_eq!(got.len(), expected.len(), "{got:?}");
    for (g, e) in got.iter().zip(expected) {
        assert_eq!((g.0, g.1, g.3), (e.0, e.1, e.3));
        assert!((g.2 - e.2).abs() < 1e-12, "{got:?}");
    }
    assert_eq!(lines[0]["hit"], hits[0]);
    // The same ray backwards from beyond `far` hits in the reverse order.
    let lines = pick(&[path.to_str().unwrap(), "--ray=10,0.1,0.2,-1,0,0", "--all"]);
    let nodes: Vec<&str> = lines[0]["hits"]
        .as_array()
        .unwrap()
        .iter()
        .map(|h| h["node"].as_str().unwrap())
        .collect();
    assert_eq!(
        nodes,
        ["boxes/far", "boxes/far", "boxes/near", "boxes/near"]
    );
    // A miss: `hit` is null and `hits` empty.
    let lines = pick(&[path.to_str().unwrap(), "--ray=-1,5,0,1,0,0", "--all"]);
    assert_eq!(lines[0]["hit"], Value::Null);
    assert_eq!(lines[0]["hits"], Value::Array(vec![]));
}

#[test]
fn all_on_the_default_scene_is_sorted_and_starts_with_the_nearest() {
    // Straight down through bolt_0 (at x 1.3, z 0.8 on the plate) and the plate.
    let lines = pick(&[
        "-",
        "--ray=1.3,5,0.8,0,-1,0",
        "--ray=0.05,5,0.05,0,-1,0.001",
        "--all",
    ]);
    for line in &lines {
        let hits = line["hits"].as_array().unwrap();
        assert!(hits.len() >= 4, "{hits:?}");
        let ts: Vec<f64> = hits.iter().map(|h| h["t"].as_f64().unwrap()).collect();
        assert!(ts.windows(2).all(|w| w[0] <= w[1]), "{ts:?}");
        assert_eq!(line["hit"], hits[0]);
    }
    let first = &lines[0]["hit"];
    assert_eq!(first["node"], "assembly/base_plate/bolt_0");
    // The bolt's top: plate top 0.2 + bolt height 0.06 (f32 data).
    assert!((first["t"].as_f64().unwrap() - (5.0 - 0.26)).abs() < 1e-6);
    // Its local point is relative to the bolt's own origin (1.3, 0.2, 0.8).
    assert_close(
        vec3(&first["local"]),
        DVec3::new(0.0, 0.06, 0.0),
        1e-6,
        "bolt local",
    );
    // The second ray goes down the column's axis: shoulder joint first.
    assert_eq!(
        lines[1]["hit"]["node"],
        "assembly/base_plate/column/shoulder"
    );
}

#[test]
fn ray_on_the_plate_of_the_default_scene() {
    // Down onto the plate's top face (local y 0.1, the node raised by 0.1) at (1, 0.5):
    // +Y face = triangles 4 and 5, p0 (-1.5,.1,1), p1 (1.5,.1,1), p2 (1.5,.1,-1),
    // p3 (-1.5,.1,-1). In (x, z) the point (1, 0.5) lies in (p0, p1, p2) = triangle 4:
    // x: -1.5u + 1.5(v + w) = 1 gives u = 1/6; z: u + v - w = 0.5 gives w = 1/4, v = 7/12.
    let lines = pick(&["default", "--ray=1,5,0.5,0,-3,0"]);
    let hit = &lines[0]["hit"];
    assert_eq!(hit["node"], "assembly/base_plate");
    assert_eq!(hit["triangle"], 4);
    // glTF stores translations in f32 too: the plate's top is at 2 * 0.1f32.
    let top = f64::from(0.1_f32);
    assert!((hit["t"].as_f64().unwrap() - (5.0 - 2.0 * top)).abs() < 1e-12);
    assert_close(
        vec3(&hit["world"]),
        DVec3::new(1.0, 2.0 * top, 0.5),
        1e-12,
        "world",
    );
    assert_close(
        vec3(&hit["local"]),
        DVec3::new(1.0, top, 0.5),
        1e-12,
        "local",
    );
    assert_close(
        vec3(&hit["barycentric"]),
        DVec3::new(1.0 / 6.0, 7.0 / 12.0, 0.25),
        1e-12,
        "bary",
    );
    assert_close(vec3(&hit["normal_world"]), DVec3::Y, 1e-12, "normal");
    assert_eq!(hit["front_face"], true);
    // The hidden service cover (x -1.3..-0.5, on the plate) is not picked.
    let lines = pick(&["default", "--ray=-0.9,5,0,0,-1,0", "--all"]);
    assert_eq!(lines[0]["hit"]["node"], "assembly/base_plate");
    let nodes = lines[0]["hits"]
        .as_array()
        .unwrap()
        .iter()
        .map(|h| h["node"].clone());
    assert!(nodes.into_iter().all(|n| n == "assembly/base_plate"));
}

#[test]
fn ray_at_the_mirrored_finger_reports_its_local_frame() {
    // finger_right is the finger mesh under scale (1, 1, -1), below a forearm with
    // non-uniform scale. Aim at a point of its local +Y face (y = 0.03) from outside,
    // along the world normal.
    let loaded = load_scene(&SceneSource::Default).unwrap();
    let scene = &loaded.scene;
    let id = scene
        .find_by_path("assembly/base_plate/column/arm/forearm/gripper/finger_right")
        .unwrap();
    let node = scene.node(id).unwrap();
    let world_from_local = node.world_from_local();
    assert!(world_from_local.matrix3.determinant() < 0.0, "a mirror");
    let local = DVec3::new(0.28, f64::from(0.03_f32), 0.025);
    let world = world_from_local.transform_point3(local);
    let normal = (world_from_local.matrix3.inverse().transpose() * DVec3::Y).normalize();
    let origin = world + 0.5 * normal;
    let ray = format!(
        "--ray={},{},{},{},{},{}",
        origin.x, origin.y, origin.z, -normal.x, -normal.y, -normal.z
    );
    let lines = pick(&["-", &ray]);
    let hit = &lines[0]["hit"];
    assert_eq!(
        hit["node"],
        "assembly/base_plate/column/arm/forearm/gripper/finger_right"
    );
    assert!((hit["t"].as_f64().unwrap() - 0.5).abs() < 1e-9);
    assert_close(vec3(&hit["local"]), local, 1e-9, "local");
    assert_close(vec3(&hit["world"]), world, 1e-9, "world");
    assert_close(vec3(&hit["normal_local"]), DVec3::Y, 1e-12, "normal_local");
    assert_close(vec3(&hit["normal_world"]), normal, 1e-9, "normal_world");
    assert_eq!(hit["front_face"], true);
    // +Y face: triangles 4 and 5 of the finger box.
    let triangle = hit["triangle"].as_u64().unwrap();
    assert!(triangle == 4 || triangle == 5, "{triangle}");
}

#[test]
fn negative_numbers_parse_with_and_without_equals() {
    let (_dir, path) = boxes_fixture();
    let path = path.to_str().unwrap();
    for args in [
        vec![path, "--ray=-1,0,0,1,0,0"],
        vec![path, "--ray", "-1,0,0,1,0,0"],
        vec![path, "--ray", "-1,-0,-0,1e0,0,0"],
    ] {
        let lines = pick(&args);
        assert_eq!(
            vec3(&lines[0]["query"]["ray"]["origin"]),
            DVec3::new(-1.0, 0.0, 0.0)
        );
        assert_eq!(lines[0]["hit"]["node"], "boxes/near");
    }
    let lines = pick(&[path, "--ray=9,-0.25,-0.5,-2,0,0.5"]);
    let direction = vec3(&lines[0]["query"]["ray"]["direction"]);
    assert_close(
        direction,
        DVec3::new(-2.0, 0.0, 0.5).normalize(),
        1e-15,
        "normalized",
    );
    // Negative pixels parse and are then outside the viewport.
    let err = run(&[
        "pick", "-", "--view", "top", "--size", "8x8", "--pixel", "-1,3",
    ])
    .unwrap_err();
    assert!(
        matches!(err, Error::PixelOutside { x: -1, y: 3, .. }),
        "{err}"
    );
}

#[test]
fn queries_print_in_the_order_given() {
    let lines = pick(&[
        "-",
        "--ray=1,5,0.5,0,-1,0",
        "--view=top",
        "--pixel=10,10",
        "--size=40x30",
        "--ray=-10,0.1,0,1,0,0",
        "--pixel=20,15",
    ]);
    assert_eq!(lines.len(), 4);
    assert!(lines[0]["query"].get("pixel").is_none());
    assert_eq!(lines[1]["query"]["pixel"], serde_json::json!([10, 10]));
    assert!(lines[2]["query"].get("pixel").is_none());
    assert_eq!(
        vec3(&lines[2]["query"]["ray"]["origin"]),
        DVec3::new(-10.0, 0.1, 0.0)
    );
    assert_eq!(lines[3]["query"]["pixel"], serde_json::json!([20, 15]));
    assert_eq!(lines[3]["query"]["view"], "top");
    assert_eq!(lines[3]["query"]["size"], serde_json::json!([40, 30]));
}

// ---------------------------------------------------------------------------------------
// pick with pixels

fn clip_from_world(query: &Value) -> DMat4 {
    let numbers: Vec<f64> = query["clip_from_world"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    DMat4::from_cols_array(&numbers.try_into().unwrap())
}

/// Pixel position and depth of a world point (top-left origin, z in [0, 1]).
fn project(clip_from_world: &DMat4, width: f64, height: f64, point: DVec3) -> DVec3 {
    let clip = *clip_from_world * point.extend(1.0);
    let ndc = clip.truncate() / clip.w;
    DVec3::new(
        (ndc.x + 1.0) * 0.5 * width,
        (1.0 - ndc.y) * 0.5 * height,
        ndc.z,
    )
}

#[test]
fn centre_pixel_of_the_top_view_hits_and_projects_back() {
    let lines = pick(&[
        "-",
        "--view",
        "top",
        "--size",
        "800x600",
        "--pixel=400,300",
        "--pixel=399,299",
        "--all",
    ]);
    for line in &lines {
        let query = &line["query"];
        let [x, y] = [0, 1].map(|i| query["pixel"][i].as_f64().unwrap());
        let hit = &line["hit"];
        assert!(
            hit.is_object(),
            "the top view's centre shows the model: {line}"
        );
        let m = clip_from_world(query);
        let p = project(&m, 800.0, 600.0, vec3(&hit["world"]));
        assert!(
            (p.x - (x + 0.5)).abs() < 1e-3 && (p.y - (y + 0.5)).abs() < 1e-3,
            "{p} for ({x}, {y})"
        );
        assert!(p.z > 0.0 && p.z < 1.0);
        // The top view looks straight down.
        assert_close(
            vec3(&query["ray"]["direction"]),
            DVec3::NEG_Y,
            1e-15,
            "direction",
        );
        // The ray starts on the near plane (depth 0), above the model.
        let origin = project(&m, 800.0, 600.0, vec3(&query["ray"]["origin"]));
        assert!(origin.z.abs() < 1e-9, "{origin}");
        assert_eq!(line["hits"][0], *hit);
    }
    // Seen from above, the centre is on the arm (it lies over the plate's middle).
    assert_eq!(lines[0]["hit"]["node"], "assembly/base_plate/column/arm");
    assert_eq!(lines[0]["hit"]["front_face"], true);
}

#[test]
fn every_view_projects_its_hits_back_onto_their_pixels() {
    for view in [
        "top",
        "bottom",
        "front",
        "back",
        "side",
        "left",
        "persp",
        "Perspective",
        "TOP",
    ] {
        for (width, height) in [(800u32, 600u32), (300, 500)] {
            let size = format!("{width}x{height}");
            let pixels: Vec<String> = (0..9)
                .flat_map(|i| {
                    (0..9).map(move |j| {
                        format!(
                            "--pixel={},{}",
                            (2 * i + 1) * width / 18,
                            (2 * j + 1) * height / 18
                        )
                    })
                })
                .collect();
            let mut args = vec!["-", "--view", view, "--size", size.as_str()];
            args.extend(pixels.iter().map(String::as_str));
            let lines = pick(&args);
            assert_eq!(lines.len(), 81);
            let mut hits = 0;
            for line in &lines {
                let query = &line["query"];
                assert_eq!(
                    query["view"].as_str().unwrap(),
                    view.to_ascii_lowercase().replace("perspective", "persp")
                );
                let m = clip_from_world(query);
                let [x, y] = [0, 1].map(|i| query["pixel"][i].as_f64().unwrap() + 0.5);
                let direction = vec3(&query["ray"]["direction"]);
                assert!((direction.length() - 1.0).abs() < 1e-12);
                if line["hit"].is_object() {
                    hits += 1;
                    let p = project(
                        &m,
                        f64::from(width),
                        f64::from(height),
                        vec3(&line["hit"]["world"]),
                    );
                    assert!(
                        (p.x - x).abs() < 1e-3 && (p.y - y).abs() < 1e-3,
                        "{view}: {p} for ({x}, {y})"
                    );
                    assert!(p.z > 0.0 && p.z < 1.0, "{view}: depth {}", p.z);
                    assert!(line["hit"]["t"].as_f64().unwrap() > 0.0);
                }
            }
            assert!(
                hits >= 3,
                "{view} {size}: only {hits} of 81 pixels hit the model"
            );
        }
    }
}

#[test]
fn pixel_queries_on_an_obj_file() {
    let (_dir, path) = boxes_fixture();
    // The front view looks along -Z at the centre of both boxes (x 4.5, y 0), showing
    // x 4.5 -+ 2.75 and y -+ 2.75 (the 5-unit width times the 1.1 margin) in 100 x 100
    // pixels. The centre of pixel (77, 50) is world x = 4.5 + (77.5 / 50 - 1) * 2.75 =
    // 6.0125, y = -0.0275: on far's +Z face (z = 1), p0 (5,-1) p1 (7,-1) p2 (7,1) p3 (5,1)
    // in (x, y), below the diagonal y = x - 6, so in (p0, p1, p2) = triangle 8. Pixel
    // (50, 50) looks between the boxes, pixel (20, 50) (x 2.8775) at near.
    let lines = pick(&[
        path.to_str().unwrap(),
        "--view=front",
        "--size=100x100",
        "--pixel=77,50",
        "--pixel=50,50",
        "--pixel=20,50",
        "--pixel=0,0",
    ]);
    let hit = &lines[0]["hit"];
    assert_eq!(hit["node"], "boxes/far");
    assert_eq!(hit["triangle"], 8);
    assert_close(
        vec3(&hit["world"]),
        DVec3::new(6.0125, -0.0275, 1.0),
        1e-12,
        "world",
    );
    assert_close(vec3(&hit["normal_world"]), DVec3::Z, 1e-12, "normal");
    assert_eq!(lines[1]["hit"], Value::Null, "between the boxes");
    assert_eq!(lines[2]["hit"]["node"], "boxes/near");
    assert_eq!(lines[3]["hit"], Value::Null, "the corner shows the margin");
}

// ---------------------------------------------------------------------------------------
// errors

#[test]
fn a_missing_file_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no_such_scene.obj");
    let missing = missing.to_str().unwrap();
    for args in [
        vec!["info", missing],
        vec!["pick", missing, "--ray=0,0,0,1,0,0"],
    ] {
        let err = run(&args).unwrap_err();
        assert!(
            matches!(err, Error::Editor(riss_editor::Error::Import(_))),
            "{err:?}"
        );
        assert!(err.to_string().contains("no_such_scene.obj"), "{err}");
        let (code, out, stderr) = binary(&args);
        assert_eq!(code, Some(1), "{stderr}");
        assert!(out.is_empty());
        assert!(
            stderr.contains("no_such_scene.obj") && stderr.contains("cannot read"),
            "{stderr}"
        );
        assert!(!stderr.contains("panicked"));
    }
}

#[test]
fn bad_files_are_errors_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        write_file(
            dir.path(),
            "nan.obj",
            "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n",
        ),
        write_file(dir.path(), "broken.gltf", "{ \"asset\": "),
        write_file(dir.path(), "empty.glb", ""),
        write_file(
            dir.path(),
            "mesh.stl",
            "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nendloop\nendfacet\nendsolid x\n",
        ),
        write_file(dir.path(), "notes.xyz", "hello\n"),
    ];
    for path in &cases {
        let name = path.file_name().unwrap().to_str().unwrap();
        let err = run(&["info", path.to_str().unwrap()]).unwrap_err();
        assert!(err.to_string().contains(name), "{name}: {err}");
        let (code, _, stderr) = binary(&["pick", path.to_str().unwrap(), "--ray=0,0,0,1,0,0"]);
        assert_eq!(code, Some(1), "{name}: {stderr}");
        assert!(
            stderr.contains(name) && !stderr.contains("panicked"),
            "{stderr}"
        );
    }
    let err = run(&["info", cases[0].to_str().unwrap()]).unwrap_err();
    assert!(
        err.to_string().contains("nan.obj:2"),
        "names the line: {err}"
    );
}

#[test]
fn bad_rays_are_clear_usage_errors() {
    for (ray, says) in [
        ("--ray=1,2,3", "6"),
        ("--ray=0,0,0,0,0,0", "direction"),
        ("--ray=1,2,x,0,0,1", "\"x\""),
        ("--ray=1,2,3,0,0,inf", "finite"),
    ] {
        let err = run(&["pick", "-", ray]).unwrap_err();
        let Error::Usage(usage) = &err else {
            panic!("{ray}: {err:?}")
        };
        let message = usage.to_string();
        assert!(
            message.contains("--ray") && message.contains(says),
            "{ray}: {message}"
        );
        let (code, out, stderr) = binary(&["pick", "-", ray]);
        assert_eq!(code, Some(2), "{ray}: {stderr}");
        assert!(out.is_empty());
        assert!(
            stderr.contains("--ray") && stderr.contains(says),
            "{stderr}"
        );
    }
}

#[test]
fn other_bad_arguments_are_errors() {
    let pixel = run(&["pick", "-", "--view=top", "--size=80x60", "--pixel=80,0"]).unwrap_err();
    assert!(
        matches!(
            pixel,
            Error::PixelOutside {
                x: 80,
                y: 0,
                width: 80,
                height: 60
            }
        ),
        "{pixel}"
    );
    assert!(pixel.to_string().contains("outside"));
    let (code, out, stderr) = binary(&["pick", "-", "--view=top", "--size=80x60", "--pixel=3,60"]);
    assert_eq!(code, Some(1));
    assert!(out.is_empty(), "nothing printed before the error: {out}");
    assert!(stderr.contains("--pixel=3,60"), "{stderr}");
    assert!(matches!(run(&["pick", "-"]).unwrap_err(), Error::NoQuery));
    for args in [
        vec!["pick", "-", "--view=diagonal", "--size=8x8", "--pixel=1,1"],
        vec!["pick", "-", "--view=top", "--size=0x8", "--pixel=1,1"],
        vec!["pick", "-", "--view=top", "--pixel=1,1"],
        vec!["pick", "--ray=0,0,0,1,0,0"],
        vec!["frobnicate"],
    ] {
        assert!(
            matches!(run(&args).unwrap_err(), Error::Usage(_)),
            "{args:?}"
        );
        let (code, _, stderr) = binary(&args);
        assert_eq!(code, Some(2), "{args:?}: {stderr}");
    }
}

// ---------------------------------------------------------------------------------------
// the binary

#[test]
fn run_without_a_subcommand_prints_the_default_scene_and_the_subcommands() {
    let (in_process, _) = run(&[]).unwrap();
    assert!(
        in_process.contains("assembly") && in_process.contains("finger_right"),
        "{in_process}"
    );
    assert!(in_process.contains("riss pick SCENE --view"));
}

#[test]
fn the_binary_prints_pick_lines_and_help() {
    let (code, out, _) = binary(&["pick", "-", "--ray=1,5,0.5,0,-1,0", "--ray=1,-5,0.5,0,1,0"]);
    assert_eq!(code, Some(0));
    let lines: Vec<Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    assert_eq!(lines[0]["hit"]["node"], "assembly/base_plate");
    assert_eq!(
        lines[1]["hit"]["front_face"], true,
        "the plate's underside from below"
    );
    let (code, out, _) = binary(&["pick", "--help"]);
    assert_eq!(code, Some(0));
    assert!(out.contains("--ray") && out.contains("--pixel") && out.contains("--all"));
    let (help, _) = run(&["--help"]).unwrap();
    assert!(help.contains("info") && help.contains("pick"));
}

#[test]
fn the_readme_lists_every_control_of_the_editor() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md")).unwrap();
    for control in riss_editor::keys::CONTROLS {
        let row = format!("| {} | {} |", control.input, control.does);
        assert!(readme.contains(&row), "README lacks the controls row {row}");
    }
}

#[test]
fn without_a_display_the_editor_says_so_and_points_at_the_command_line() {
    let output = Command::new(env!("CARGO_BIN_EXE_riss"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("no display") && stderr.contains("riss info"),
        "{stderr}"
    );
}

#[test]
fn the_editor_file_argument_must_exist() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("part.obj");
    std::fs::write(&file, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let cli = riss::cli::parse(["riss", file.to_str().unwrap()]).unwrap();
    assert!(cli.command.is_none());
    assert_eq!(cli.file.as_deref(), Some(file.as_path()));
    let missing = dir.path().join("missing.obj");
    let err = riss::cli::parse(["riss", missing.to_str().unwrap()]).unwrap_err();
    assert!(err.to_string().contains("no such file"), "{err}");
    let (code, _, stderr) = binary(&["frobnicate"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("no subcommand \"frobnicate\""), "{stderr}");
}

/// `riss render --view all` is a three-view drawing: front, side and top at one scale,
/// front and top sharing X (one column), front and side sharing heights (one row).
#[test]
fn render_all_lays_out_the_three_views_at_one_scale_and_aligned() {
    let scene = load_scene(&SceneSource::Default).unwrap().scene;
    let bounds = scene.visible_world_aabb();
    let views = riss::cli::layout(riss::cli::ViewChoice::All, 1601, 1201, bounds).unwrap();
    let find = |kind: ViewKind| views.iter().find(|(k, _)| *k == kind).unwrap().1;
    let (front, side, top) = (
        find(ViewKind::Front),
        find(ViewKind::Side),
        find(ViewKind::Top),
    );
    let scale = |view: &riss_render::View| match view.camera.projection {
        riss_math::Projection::Orthographic { height, .. } => height / f64::from(view.rect.height),
        riss_math::Projection::Perspective { .. } => panic!("orthographic expected"),
    };
    assert!((scale(&front) - scale(&side)).abs() < 1e-12 * scale(&front));
    assert!((scale(&front) - scale(&top)).abs() < 1e-12 * scale(&front));
    let pixel = |view: &riss_render::View, point: DVec3| {
        view.camera
            .project_to_pixel(point, &view.rect.viewport())
            .unwrap()
    };
    for point in [
        bounds.min,
        bounds.max,
        bounds.center(),
        DVec3::new(0.3, 1.2, -0.4),
    ] {
        let (f, s, t) = (
            pixel(&front, point),
            pixel(&side, point),
            pixel(&top, point),
        );
        assert!((f.x - t.x).abs() < 1e-6, "{point}: front {f}, top {t}");
        assert!((f.y - s.y).abs() < 1e-6, "{point}: front {f}, side {s}");
    }
}

// ---------------------------------------------------------------------------------------
// snap

/// `riss snap` in process: one parsed JSON value per output line.
fn snap(args: &[&str]) -> Vec<Value> {
    let mut full = vec!["snap"];
    full.extend_from_slice(args);
    let (out, _) = run(&full).unwrap_or_else(|e| panic!("{args:?}: {e}"));
    out.lines()
        .map(|line| serde_json::from_str(line).unwrap())
        .collect()
}

#[test]
fn snap_reports_the_vertex_near_a_pixel_with_local_and_world_points() {
    let (_dir, path) = boxes_fixture();
    let scene = path.to_str().unwrap();
    // Where the front view shows the near box's corner (3, 0.5, 0.5), from the same
    // framing as `riss pick`.
    let loaded = load_scene(&SceneSource::from_arg(scene)).unwrap().scene;
    let camera =
        riss_editor::views::frame_all(ViewKind::Front, loaded.visible_world_aabb(), 400, 300);
    let viewport = riss_math::Viewport::full(400.0, 300.0);
    let corner = DVec3::new(3.0, 0.5, 0.5);
    let at = camera.project_to_pixel(corner, &viewport).unwrap();
    let (x, y) = (at.x.floor() as i64 + 2, at.y.floor() as i64 - 1);
    let pixel = format!("--pixel={x},{y}");
    let lines = snap(&[scene, "--view", "front", "--size", "400x300", &pixel]);
    assert_eq!(lines.len(), 1);
    let line = &lines[0];
    assert_eq!(line["query"]["view"], "front");
    assert_eq!(line["query"]["pixel"][0], x);
    let s = &line["snap"];
    assert_eq!(s["kind"], "vertex", "{line}");
    assert_eq!(s["node"], "boxes/near");
    assert_eq!(vec3(&s["world"]), corner);
    assert_eq!(vec3(&s["local"]), corner);
    assert!(s["triangle"].as_u64().is_some());
    let d = s["pixel_distance"].as_f64().unwrap();
    assert!(d > 0.0 && d <= 10.0, "{d}");
}

#[test]
fn snap_kinds_tolerance_and_section_change_the_answer() {
    let (_dir, path) = boxes_fixture();
    let scene = path.to_str().unwrap();
    // The centre pixel of a 400x300 front view lies between the boxes: nothing within 10
    // pixels but with a huge tolerance something is, and a face needs the face kind.
    let far = snap(&[
        scene,
        "--view",
        "front",
        "--size",
        "400x300",
        "--pixel=200,150",
    ]);
    assert!(far[0]["snap"].is_null(), "{}", far[0]);
    let wide = snap(&[
        scene,
        "--view",
        "front",
        "--size",
        "400x300",
        "--pixel=200,150",
        "--tolerance",
        "400",
    ]);
    assert!(!wide[0]["snap"].is_null());
    // Over the far box's face, with only faces: a face snap at distance 0.
    let face = snap(&[
        scene,
        "--view",
        "front",
        "--size",
        "400x300",
        "--pixel=330,150",
        "--kinds",
        "face",
    ]);
    assert_eq!(face[0]["snap"]["kind"], "face", "{}", face[0]);
    assert_eq!(face[0]["snap"]["node"], "boxes/far");
    // The front view sees the far box's front face (z = 1); a section through the middle
    // cuts it away, and the face snap lands on the inside of its back face (z = -1).
    assert!(
        (vec3(&face[0]["snap"]["world"]).z - 1.0).abs() < 1e-9,
        "{}",
        face[0]
    );
    let cut = snap(&[
        scene,
        "--view",
        "front",
        "--size",
        "400x300",
        "--pixel=330,150",
        "--kinds",
        "face",
        "--section",
        "0.5",
    ]);
    assert_eq!(cut[0]["snap"]["node"], "boxes/far", "{}", cut[0]);
    assert!(
        (vec3(&cut[0]["snap"]["world"]).z + 1.0).abs() < 1e-9,
        "{}",
        cut[0]
    );
}

#[test]
fn snap_usage_errors_name_the_argument() {
    let (_dir, path) = boxes_fixture();
    let scene = path.to_str().unwrap();
    for (extra, named) in [
        (vec!["--tolerance", "0"], "--tolerance"),
        (vec!["--tolerance", "nan"], "--tolerance"),
        (vec!["--kinds", "vertex,corner"], "corner"),
        (vec!["--section", "2"], "--section"),
    ] {
        let mut args = vec![
            "snap",
            scene,
            "--view",
            "top",
            "--size",
            "100x100",
            "--pixel=5,5",
        ];
        args.extend(extra.iter().copied());
        let (code, _, stderr) = binary(&args);
        assert_eq!(code, Some(2), "{extra:?}: {stderr}");
        assert!(stderr.contains(named), "{extra:?}: {stderr}");
    }
    // A pixel outside the view: an error naming it, and nothing printed.
    let (code, stdout, stderr) = binary(&[
        "snap",
        scene,
        "--view",
        "top",
        "--size",
        "100x100",
        "--pixel=5,5",
        "--pixel=100,5",
    ]);
    assert_ne!(code, Some(0));
    assert!(stdout.is_empty(), "{stdout}");
    assert!(stderr.contains("100"), "{stderr}");
}

#[test]
fn snap_on_a_scene_without_geometry_is_null_for_every_pixel() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_file(dir.path(), "empty.obj", "# nothing\n");
    let lines = snap(&[
        path.to_str().unwrap(),
        "--view",
        "top",
        "--size",
        "64x64",
        "--pixel=1,1",
        "--pixel=32,32",
    ]);
    assert_eq!(lines.len(), 2);
    assert!(lines.iter().all(|l| l["snap"].is_null()));
}

/// `riss edit` on the default scene into `dir`; the loaded result.
fn edit_default(dir: &Path, name: &str, steps: &[&str]) -> Result<riss_scene::Scene, Error> {
    let out = dir.join(name);
    let out_text = out.to_str().unwrap().to_owned();
    let mut args = vec!["edit", "default", "--out", out_text.as_str()];
    args.extend_from_slice(steps);
    run(&args)?;
    Ok(load_scene(&SceneSource::File(out)).unwrap().scene)
}

fn triangles_at(scene: &riss_scene::Scene, path: &str) -> usize {
    let node = scene.node(scene.find_by_path(path).unwrap()).unwrap();
    node.mesh()
        .and_then(|m| scene.mesh(m))
        .map_or(0, riss_scene::Mesh::triangle_count)
}

#[test]
fn edit_applies_its_steps_in_the_order_given() {
    let dir = tempfile::tempdir().unwrap();
    let arm = "assembly/base_plate/column/arm";
    let scene = edit_default(
        dir.path(),
        "steps.glb",
        &[
            "--node",
            arm,
            "--select-triangles",
            "0-3,7",
            "--separate",
            "piece",
            "--select-triangles",
            "0",
            "--separate",
            "piece",
            "--select-triangles",
            "all",
            "--flip",
            "--move=0,-0.5,0",
        ],
    )
    .unwrap();
    assert_eq!(triangles_at(&scene, arm), 6);
    assert_eq!(triangles_at(&scene, "assembly/base_plate/column/piece"), 5);
    assert_eq!(
        triangles_at(&scene, "assembly/base_plate/column/piece.001"),
        1,
        "the second --separate came after the second selection, with a unique name"
    );
    // The moved arm: its box went down by 0.5 in its local frame (y is local y).
    let before = load_scene(&SceneSource::Default).unwrap().scene;
    let local_box = |scene: &riss_scene::Scene, path: &str| {
        let node = scene.node(scene.find_by_path(path).unwrap()).unwrap();
        scene.mesh(node.mesh().unwrap()).unwrap().local_aabb()
    };
    let piece = local_box(&scene, "assembly/base_plate/column/piece");
    assert!(piece.max.y <= local_box(&before, arm).max.y);
    assert!((local_box(&scene, arm).min.y - (local_box(&before, arm).min.y - 0.5)).abs() < 1e-6);
    // OBJ, STL and PLY too (world coordinates).
    for name in ["steps.stl", "steps.ply", "steps.obj"] {
        edit_default(
            dir.path(),
            name,
            &["--node", arm, "--select-linked", "0", "--delete"],
        )
        .unwrap();
        let text = run(&["info", dir.path().join(name).to_str().unwrap()])
            .unwrap()
            .0;
        assert!(
            text.contains("580 drawn") || text.contains("580"),
            "{name}: {text}"
        );
    }
}

#[test]
fn edit_box_select_is_the_editors_box_select_in_that_view() {
    let dir = tempfile::tempdir().unwrap();
    let plate = "assembly/base_plate";
    let scene = edit_default(
        dir.path(),
        "box.glb",
        &[
            "--node",
            plate,
            "--select-box",
            "top",
            "800x600",
            "0,0,400,600",
            "--separate",
            "left",
        ],
    )
    .unwrap();
    // The same box in the editor, by hand.
    let source = load_scene(&SceneSource::Default).unwrap().scene;
    let mut state = riss_editor::EditorState::new(source);
    let node = state.doc.scene.find_by_path(plate).unwrap();
    state.set_selection(vec![node]);
    state.key(
        riss_editor::state::Key::Tab,
        riss_editor::state::Modifiers::NONE,
        Some(0),
    );
    let pane = &mut state.panes[0];
    pane.view = riss_editor::views::ViewState::framed(
        ViewKind::Top,
        state.doc.scene.visible_world_aabb(),
        800,
        600,
    );
    pane.size = glam::DVec2::new(800.0, 600.0);
    state.box_select(
        0,
        glam::DVec2::new(0.0, 0.0),
        glam::DVec2::new(400.0, 600.0),
        riss_editor::state::Modifiers::NONE,
    );
    let expected = state.doc.triangles.count_in(node);
    assert!(expected > 0 && expected < 12, "{expected}");
    assert_eq!(triangles_at(&scene, "assembly/left"), expected);
    assert_eq!(triangles_at(&scene, plate), 12 - expected);
}

#[test]
fn edit_errors_name_the_step_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never.glb");
    let cases: [(&[&str], &str); 5] = [
        (
            &["--node", "assembly/nope"],
            "step 1 (--node assembly/nope)",
        ),
        (&["--select-triangles", "0"], "no active node"),
        (
            &["--node", "assembly", "--select-triangles", "0"],
            "has no triangles",
        ),
        (
            &[
                "--node",
                "assembly/base_plate",
                "--select-triangles",
                "0-12",
            ],
            "step 2 (--select-triangles 0-12): triangle 12 out of range",
        ),
        (
            &[
                "--node",
                "assembly/base_plate",
                "--select-box",
                "top",
                "10x10",
                "0,0,x,1",
            ],
            "step 2 (--select-box top 10x10 0,0,x,1)",
        ),
    ];
    for (steps, expected) in cases {
        let result = edit_default(dir.path(), "never.glb", steps);
        let message = result.err().unwrap().to_string();
        assert!(
            message.contains(expected),
            "{message:?} should contain {expected:?}"
        );
        assert!(message.contains("nothing written"));
        assert!(!out.exists());
    }
    // An empty selection is a warning, and the file is still written.
    let (_, err) = run(&[
        "edit",
        "default",
        "--out",
        out.to_str().unwrap(),
        "--node",
        "assembly/base_plate",
        "--delete",
    ])
    .unwrap();
    assert!(err.contains("no triangles selected"), "{err}");
    assert!(out.exists());
}

#[test]
fn drawing_writes_svg_pdf_dxf_and_json_pieces() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["sheet.svg", "sheet.pdf", "sheet.dxf"] {
        let out = dir.path().join(name);
        let json = dir.path().join(format!("{name}.json"));
        let (text, _) = run(&[
            "drawing",
            "default",
            "--out",
            out.to_str().unwrap(),
            "--json",
            json.to_str().unwrap(),
            "--projection",
            "third",
            "--scale",
            "10:1",
        ])
        .unwrap();
        assert!(
            text.contains("3 view(s)") && text.contains("scale 10:1"),
            "{text}"
        );
        let bytes = std::fs::read(&out).unwrap();
        match name {
            "sheet.svg" => assert!(bytes.starts_with(b"<?xml")),
            "sheet.pdf" => assert!(bytes.starts_with(b"%PDF-")),
            _ => assert!(String::from_utf8_lossy(&bytes).contains("LWPOLYLINE")),
        }
        let pieces: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
        let pieces = pieces.as_array().unwrap();
        assert!(!pieces.is_empty());
        for piece in pieces {
            for field in ["view", "class", "node", "sheet", "world"] {
                assert!(piece.get(field).is_some(), "{field} in {piece}");
            }
            assert!(matches!(
                piece["class"].as_str(),
                Some("visible" | "hidden")
            ));
            assert!(matches!(
                piece["view"].as_str(),
                Some("front" | "top" | "right")
            ));
        }
    }
    // Pictorial views, no hidden lines, a crease angle and a section.
    let out = dir.path().join("iso.svg");
    let json = dir.path().join("iso.json");
    run(&[
        "drawing",
        "default",
        "--out",
        out.to_str().unwrap(),
        "--views",
        "iso,cabinet",
        "--no-hidden",
        "--crease",
        "60",
        "--section",
        "0.5",
        "--json",
        json.to_str().unwrap(),
    ])
    .unwrap();
    let pieces: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert!(
        pieces
            .as_array()
            .unwrap()
            .iter()
            .all(|p| p["class"] == "visible")
    );
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(svg.contains(r#"id="view-iso""#) && svg.contains(r#"id="view-cabinet""#));
}

#[test]
fn drawing_three_views_with_a_pictorial_one_keep_them_aligned() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("four.json");
    run(&[
        "drawing",
        "default",
        "--out",
        dir.path().join("four.svg").to_str().unwrap(),
        "--views",
        "iso,front,top,side",
        "--json",
        json.to_str().unwrap(),
    ])
    .unwrap();
    let pieces: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    // Per view, the sheet x of world x = 0 and the sheet extent, from the pieces' world
    // and sheet points (a principal view maps world x or z linearly to sheet x).
    let frame = |view: &str| {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut samples = Vec::new();
        for p in pieces
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| p["view"] == view)
        {
            for (w, s) in p["world"]
                .as_array()
                .unwrap()
                .iter()
                .zip(p["sheet"].as_array().unwrap())
            {
                let (wx, sx) = (w[0].as_f64().unwrap(), s[0].as_f64().unwrap());
                lo = lo.min(sx);
                hi = hi.max(sx);
                samples.push((wx, sx, s[1].as_f64().unwrap(), w[1].as_f64().unwrap()));
            }
        }
        assert!(!samples.is_empty(), "{view} is drawn");
        (lo, hi, samples)
    };
    let (front_lo, front_hi, front) = frame("front");
    let (_, _, top) = frame("top");
    let (iso_lo, _, _) = frame("iso");
    // Front and top share X: the same world x lands on the same sheet x.
    let fit = |samples: &[(f64, f64, f64, f64)]| {
        let by_x = |x: &&(f64, f64, f64, f64), y: &&(f64, f64, f64, f64)| x.0.total_cmp(&y.0);
        let a = *samples.iter().min_by(by_x).unwrap();
        let b = *samples.iter().max_by(by_x).unwrap();
        assert!(b.0 - a.0 > 0.5, "samples across the scene");
        let slope = (b.1 - a.1) / (b.0 - a.0);
        (slope, a.1 - slope * a.0)
    };
    let ((fs, fo), (ts, to)) = (fit(&front), fit(&top));
    assert!(
        (fs - ts).abs() < 1e-9 && (fo - to).abs() < 1e-6,
        "front {fs} {fo}, top {ts} {to}"
    );
    // The isometric view is beside them, right of the front view.
    assert!(iso_lo > front_hi && front_lo < front_hi);
}

#[test]
fn drawing_perspective_views_look_from_the_eye_given() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("persp.json");
    let eye = DVec3::new(2.0, 1.5, 3.0);
    let target = DVec3::new(0.0, 0.5, 0.0);
    run(&[
        "drawing",
        "default",
        "--out",
        dir.path().join("persp.svg").to_str().unwrap(),
        "--views",
        "perspective",
        "--eye",
        "2,1.5,3",
        "--target",
        "0,0.5,0",
        "--json",
        json.to_str().unwrap(),
    ])
    .unwrap();
    let pieces: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let pieces = pieces.as_array().unwrap();
    assert!(pieces.len() > 20 && pieces.iter().all(|p| p["view"] == "perspective"));
    // The sheet is a central projection from the eye: the sheet points of world points
    // are, up to one scale and offset, their directions from the eye divided by depth.
    let forward = (target - eye).normalize();
    let right = forward.cross(DVec3::Y).normalize();
    let up = right.cross(forward);
    let mut fits = Vec::new();
    for piece in pieces {
        for (w, s) in piece["world"]
            .as_array()
            .unwrap()
            .iter()
            .zip(piece["sheet"].as_array().unwrap())
        {
            let w: Vec<f64> = w
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let s: Vec<f64> = s
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let c = DVec3::new(w[0], w[1], w[2]) - eye;
            let depth = c.dot(forward);
            assert!(depth > 0.0);
            fits.push((c.dot(right) / depth, c.dot(up) / depth, s[0], s[1]));
        }
    }
    // Sheet x = k * u + x0 and sheet y = k * v + y0 (mm, y up) for one k.
    let (a, b) = (fits[0], fits[fits.len() / 2]);
    let k = (b.2 - a.2) / (b.0 - a.0);
    assert!(k > 0.0);
    for (u, v, x, y) in &fits {
        assert!((a.2 + k * (u - a.0) - x).abs() < 1e-6, "x {x}");
        assert!((a.3 + k * (v - a.1) - y).abs() < 1e-6, "y {y}");
    }
    // The eye needs a perspective view, and a place apart from the target.
    let out = dir.path().join("never.svg");
    for (args, named) in [
        (vec!["--views", "front", "--eye", "1,2,3"], "--eye"),
        (
            vec!["--views", "persp", "--eye", "0,0,0", "--target", "0,0,0"],
            "--eye",
        ),
        (
            vec!["--views", "persp", "--eye", "5,0,0", "--near=-1"],
            "--near",
        ),
    ] {
        let mut full = vec!["drawing", "default", "--out", out.to_str().unwrap()];
        full.extend(args);
        let message = run(&full).err().unwrap().to_string();
        assert!(message.contains(named), "{message}");
    }
    assert!(!out.exists());
}

#[test]
fn drawing_refuses_bad_arguments_naming_them_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never.svg");
    let out = out.to_str().unwrap();
    for (args, named) in [
        (vec!["--views", "front,sideways"], "--views"),
        (vec!["--scale", "0:1"], "--scale"),
        (vec!["--scale", "1:-2"], "--scale"),
        (vec!["--projection", "fourth"], "--projection"),
    ] {
        let mut full = vec!["drawing", "default", "--out", out];
        full.extend(args);
        let message = run(&full).err().unwrap().to_string();
        assert!(message.contains(named), "{message}");
    }
    let missing = dir.path().join("no/such/folder/sheet.svg");
    let message = run(&["drawing", "default", "--out", missing.to_str().unwrap()])
        .err()
        .unwrap()
        .to_string();
    assert!(
        message.contains("does not exist") && message.contains("no/such/folder"),
        "{message}"
    );
    let message = run(&[
        "drawing",
        "default",
        "--out",
        dir.path().join("x.png").to_str().unwrap(),
    ])
    .err()
    .unwrap()
    .to_string();
    assert!(message.contains(".svg, .pdf or .dxf"), "{message}");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "nothing written"
    );
}
