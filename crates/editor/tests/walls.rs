//! The crate walls of docs/architecture.md, read from `cargo metadata`: the plain-logic
//! crates (riss-math, riss-scene, riss-editor, riss-drawing) reach no GPU, window or
//! renderer crate, directly or through another crate; riss-drawing builds on riss-math and
//! riss-scene only (not the editor); riss-render reaches neither the scene nor the editor.
//! Dev-dependencies do not count (tests may use anything).

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

use serde_json::Value;

/// (crate, crates it must not reach).
const WALLS: &[(&str, &[&str])] = &[
    ("riss-math", PLAIN_LOGIC_MUST_NOT_REACH),
    ("riss-scene", PLAIN_LOGIC_MUST_NOT_REACH),
    ("riss-editor", PLAIN_LOGIC_MUST_NOT_REACH),
    (
        "riss-drawing",
        &[
            "egui",
            "eframe",
            "winit",
            "wgpu",
            "riss-render",
            "riss-editor",
        ],
    ),
    (
        "riss-render",
        &["riss-scene", "riss-editor", "riss-drawing"],
    ),
];

const PLAIN_LOGIC_MUST_NOT_REACH: &[&str] = &["egui", "eframe", "winit", "wgpu", "riss-render"];

/// The dependency graph by package name: normal and build dependencies only.
type Graph = BTreeMap<String, BTreeSet<String>>;

/// The graph of a `cargo metadata --format-version 1` document.
fn graph(metadata: &Value) -> Graph {
    let names: BTreeMap<&str, &str> = metadata["packages"]
        .as_array()
        .expect("packages")
        .iter()
        .map(|p| (p["id"].as_str().unwrap(), p["name"].as_str().unwrap()))
        .collect();
    let mut graph = Graph::new();
    for node in metadata["resolve"]["nodes"].as_array().expect("resolve") {
        let from = names[node["id"].as_str().unwrap()].to_owned();
        let deps = graph.entry(from).or_default();
        for dep in node["deps"].as_array().unwrap() {
            let counts = dep["dep_kinds"]
                .as_array()
                .unwrap()
                .iter()
                .any(|k| k["kind"].as_str() != Some("dev"));
            if counts {
                deps.insert(names[dep["pkg"].as_str().unwrap()].to_owned());
            }
        }
    }
    graph
}

/// One path from `from` to `to` through the graph, if there is one.
fn path(graph: &Graph, from: &str, to: &str) -> Option<Vec<String>> {
    let mut came_from: BTreeMap<&str, &str> = BTreeMap::new();
    let mut queue = std::collections::VecDeque::from([from]);
    let mut seen = BTreeSet::from([from]);
    while let Some(at) = queue.pop_front() {
        if at == to {
            let mut path = vec![to.to_owned()];
            let mut step = to;
            while let Some(&before) = came_from.get(step) {
                path.push(before.to_owned());
                step = before;
            }
            path.reverse();
            return Some(path);
        }
        for next in graph.get(at).into_iter().flatten() {
            if seen.insert(next.as_str()) {
                came_from.insert(next.as_str(), at);
                queue.push_back(next.as_str());
            }
        }
    }
    None
}

/// Every broken wall, as "crate -> ... -> forbidden".
fn violations(graph: &Graph) -> Vec<String> {
    let mut broken = Vec::new();
    for (krate, forbidden) in WALLS {
        assert!(
            graph.contains_key(*krate),
            "{krate} is not in the workspace"
        );
        for target in *forbidden {
            if let Some(path) = path(graph, krate, target) {
                broken.push(path.join(" -> "));
            }
        }
    }
    broken
}

/// The platform cargo builds for here (`cargo -vV`'s host line).
fn host_platform() -> String {
    let output = Command::new(env!("CARGO"))
        .arg("-vV")
        .output()
        .expect("cargo -vV runs");
    String::from_utf8_lossy(&output.stdout)
        .lines()
        .find_map(|line| line.strip_prefix("host: "))
        .expect("cargo -vV names the host")
        .trim()
        .to_owned()
}

/// The workspace's metadata for this platform (the packages of other platforms are
/// not downloaded here, and the walls are about what this build links).
fn workspace_metadata() -> Value {
    let host = host_platform();
    let output = Command::new(env!("CARGO"))
        .args(["metadata", "--format-version", "1", "--locked", "--offline"])
        .args(["--filter-platform", &host])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata runs");
    assert!(
        output.status.success(),
        "cargo metadata failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("cargo metadata prints JSON")
}

#[test]
fn the_workspace_keeps_its_walls() {
    let graph = graph(&workspace_metadata());
    // The app is where the walls meet: it must see everything, or the check checks
    // nothing.
    for name in ["riss-editor", "riss-render", "riss-drawing", "egui", "wgpu"] {
        assert!(path(&graph, "riss", name).is_some(), "riss reaches {name}");
    }
    let broken = violations(&graph);
    assert!(broken.is_empty(), "broken walls:\n{}", broken.join("\n"));
}

#[test]
fn a_wall_broken_through_another_crate_is_found() {
    let mut graph = graph(&workspace_metadata());
    // As if riss-editor used a helper crate that pulls in wgpu.
    graph
        .entry("riss-editor".to_owned())
        .or_default()
        .insert("helper".to_owned());
    graph.insert("helper".to_owned(), BTreeSet::from(["wgpu".to_owned()]));
    // And riss-render named the scene.
    graph
        .entry("riss-render".to_owned())
        .or_default()
        .insert("riss-scene".to_owned());
    let broken = violations(&graph);
    assert!(
        broken.contains(&"riss-editor -> helper -> wgpu".to_owned()),
        "{broken:?}"
    );
    assert!(
        broken.contains(&"riss-render -> riss-scene".to_owned()),
        "{broken:?}"
    );
}
