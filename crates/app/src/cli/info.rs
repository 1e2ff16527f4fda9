//! `riss info`: a scene's hierarchy with triangle counts, boxes and load timings, as a tree
//! or one JSON document.

use std::fmt::Write as _;
use std::io::Write;
use std::time::Duration;

use riss_editor::files::{LoadedScene, SceneSource, load_scene};
use riss_math::{Aabb, DAabb};
use serde::Serialize;

use super::args::InfoArgs;
use super::warn_all;
use crate::Error;

#[derive(Serialize)]
struct BoxJson {
    min: [f64; 3],
    max: [f64; 3],
}

impl BoxJson {
    fn of(b: &DAabb) -> Option<Self> {
        (!b.is_empty()).then(|| BoxJson {
            min: b.min.to_array(),
            max: b.max.to_array(),
        })
    }
}

#[derive(Serialize)]
struct NodeJson {
    path: String,
    name: String,
    parent: Option<String>,
    depth: usize,
    mesh: Option<String>,
    triangles: usize,
    local_aabb: Option<BoxJson>,
    world_aabb: Option<BoxJson>,
    subtree_aabb: Option<BoxJson>,
    visible: bool,
    effectively_visible: bool,
}

#[derive(Serialize)]
struct TotalsJson {
    nodes: usize,
    hidden_nodes: usize,
    meshes: usize,
    stored_triangles: usize,
    instanced_triangles: usize,
    visible_world_aabb: Option<BoxJson>,
}

#[derive(Serialize)]
struct TimingsJson {
    parse: f64,
    scene_build: f64,
    total: f64,
}

#[derive(Serialize)]
struct InfoJson {
    scene: String,
    nodes: Vec<NodeJson>,
    totals: TotalsJson,
    timings_ms: TimingsJson,
    warnings: Vec<String>,
}

fn milliseconds(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// The data `riss info` prints, per node in depth-first order.
fn info_json(loaded: &LoadedScene) -> InfoJson {
    let scene = &loaded.scene;
    let mesh_box = |id| -> Option<Aabb> { scene.mesh(id).map(|m| m.local_aabb()) };
    let nodes = scene
        .depth_first()
        .into_iter()
        .filter_map(|(id, depth)| {
            let node = scene.node(id)?;
            let mesh = node.mesh().and_then(|m| scene.mesh(m));
            Some(NodeJson {
                path: scene.path(id).unwrap_or_default(),
                name: node.name().to_owned(),
                parent: node.parent().and_then(|p| scene.path(p)),
                depth,
                mesh: mesh.map(|m| m.name().to_owned()),
                triangles: mesh.map_or(0, |m| m.triangle_count()),
                local_aabb: node
                    .mesh()
                    .and_then(mesh_box)
                    .and_then(|b| BoxJson::of(&b.as_daabb())),
                world_aabb: BoxJson::of(&node.world_aabb()),
                subtree_aabb: BoxJson::of(&node.subtree_aabb()),
                visible: node.visible(),
                effectively_visible: node.effectively_visible(),
            })
        })
        .collect::<Vec<_>>();
    let stats = scene.stats();
    InfoJson {
        scene: loaded.source.label(),
        totals: TotalsJson {
            nodes: stats.nodes,
            hidden_nodes: nodes.iter().filter(|n| !n.effectively_visible).count(),
            meshes: stats.meshes,
            stored_triangles: stats.stored_triangles,
            instanced_triangles: stats.instanced_triangles,
            visible_world_aabb: BoxJson::of(&scene.visible_world_aabb()),
        },
        nodes,
        timings_ms: TimingsJson {
            parse: milliseconds(loaded.parse_time),
            scene_build: milliseconds(loaded.build_time),
            total: milliseconds(loaded.parse_time + loaded.build_time),
        },
        warnings: loaded.warnings.iter().map(ToString::to_string).collect(),
    }
}

/// A number for people: at most 4 decimals, trailing zeros dropped, no "-0".
fn number(x: f64) -> String {
    if !x.is_finite() {
        return x.to_string();
    }
    if x != 0.0 && (x.abs() >= 1e9 || x.abs() < 1e-4) {
        return format!("{x:.3e}");
    }
    let mut s = format!("{x:.4}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" { "0".to_owned() } else { s }
}

fn point(p: [f64; 3]) -> String {
    format!("({}, {}, {})", number(p[0]), number(p[1]), number(p[2]))
}

fn boxed(b: &Option<BoxJson>) -> String {
    match b {
        Some(b) => format!("{}..{}", point(b.min), point(b.max)),
        None => "empty".to_owned(),
    }
}

/// The human-readable tree of `riss info`.
fn write_info_text(report: &InfoJson, out: &mut dyn Write) -> Result<(), Error> {
    let mut text = String::new();
    let label = if report.scene == riss_editor::files::DEFAULT_SCENE_NAME {
        format!("{} (the built-in default scene)", report.scene)
    } else {
        report.scene.clone()
    };
    let _ = writeln!(text, "scene {label}");
    let width = report
        .nodes
        .iter()
        .map(|n| 2 * n.depth + n.name.chars().count())
        .max()
        .unwrap_or(0)
        .max(4);
    let mesh_width = report
        .nodes
        .iter()
        .filter_map(|n| n.mesh.as_ref().map(|m| m.chars().count()))
        .max()
        .unwrap_or(0)
        .max(7);
    let _ = writeln!(
        text,
        "{:width$}  {:mesh_width$}  {:>9}  local box (mesh)  |  world box (node)",
        "node", "mesh", "triangles"
    );
    for node in &report.nodes {
        let name = format!("{}{}", "  ".repeat(node.depth), node.name);
        let hidden = match (node.visible, node.effectively_visible) {
            (false, _) => "  [hidden]",
            (true, false) => "  [hidden by a parent]",
            (true, true) => "",
        };
        match &node.mesh {
            Some(mesh) => {
                let _ = writeln!(
                    text,
                    "{name:width$}  {mesh:mesh_width$}  {:>9}  {}  |  {}{hidden}",
                    node.triangles,
                    boxed(&node.local_aabb),
                    boxed(&node.world_aabb),
                );
            }
            None => {
                let _ = writeln!(
                    text,
                    "{name:width$}  {:mesh_width$}  {:>9}  subtree {}{hidden}",
                    "-",
                    "-",
                    boxed(&node.subtree_aabb),
                );
            }
        }
    }
    let t = &report.totals;
    let _ = writeln!(
        text,
        "total: {} nodes ({} hidden), {} meshes, {} triangles stored, {} drawn (instances \
         counted each time); visible world box {}",
        t.nodes,
        t.hidden_nodes,
        t.meshes,
        t.stored_triangles,
        t.instanced_triangles,
        boxed(&t.visible_world_aabb),
    );
    let ms = &report.timings_ms;
    let _ = writeln!(
        text,
        "load: parse {:.3} ms, scene+BVH build {:.3} ms, total {:.3} ms",
        ms.parse, ms.scene_build, ms.total
    );
    out.write_all(text.as_bytes())?;
    Ok(())
}

/// `riss info`: the hierarchy of a scene, as a tree or (with `--json`) one JSON
/// document. Import warnings go to `err`.
pub fn info(args: &InfoArgs, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Error> {
    let source = args
        .scene
        .as_deref()
        .map_or(SceneSource::Default, SceneSource::from_arg);
    let loaded = load_scene(&source)?;
    warn_all(&loaded, err)?;
    info_loaded(&loaded, args.json, out)
}

/// `riss info` for a scene that is already loaded.
pub fn info_loaded(loaded: &LoadedScene, json: bool, out: &mut dyn Write) -> Result<(), Error> {
    let report = info_json(loaded);
    if json {
        // Serialized first, so that a failed write is an output error (a closed pipe).
        let text = serde_json::to_string_pretty(&report)?;
        writeln!(out, "{text}")?;
        Ok(())
    } else {
        write_info_text(&report, out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_for_people() {
        assert_eq!(number(1.0), "1");
        assert_eq!(number(-0.00001), "-1.000e-5");
        assert_eq!(number(-0.0), "0");
        assert_eq!(number(0.30000000000000004), "0.3");
        assert_eq!(number(-1.25), "-1.25");
        assert_eq!(number(100000.0), "100000");
    }
}
