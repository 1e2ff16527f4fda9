//! `riss edit IN --out OUT [STEP]...`: the editor's triangle and node operations as a
//! script. Every step calls the same [`EditorState`] method the editor's keys and menus
//! call; the steps run in the order given, and OUT is written only when all of them did.

use std::io::Write;

use glam::DVec2;
use riss_editor::files::{ExportEncoding, SceneSource, export_scene, load_scene};
use riss_editor::state::{EditorState, MessageLevel, Modifiers, SelectionMode};
use riss_editor::views::{ViewKind, ViewMode, ViewState};
use riss_scene::persist::{ObjSpace, save_scene};

use super::args::{EditArgs, EditStep, parse_finite, parse_size};
use super::warn_all;
use crate::Error;

/// Runs `riss edit`: loads IN, applies the steps, writes OUT; one line per step to `out`,
/// no-op steps (an empty selection) as warnings to `err`.
pub fn edit(args: &EditArgs, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Error> {
    let loaded = load_scene(&SceneSource::from_arg(&args.input))?;
    warn_all(&loaded, err)?;
    let source = loaded.source.label();
    let mut state = EditorState::new(loaded.scene);
    state.snapping.enabled = false;
    let mut report = Vec::with_capacity(args.steps.len());
    for (index, step) in args.steps.iter().enumerate() {
        let fail = |why: String| Error::EditStep {
            step: index + 1,
            text: step.describe(),
            why,
        };
        let done = apply_step(&mut state, step).map_err(&fail)?;
        let mut notes = Vec::new();
        for message in state.take_messages() {
            match message.level {
                MessageLevel::Error => return Err(fail(message.text)),
                MessageLevel::Info => notes.push(message.text),
            }
        }
        if !done {
            for note in &notes {
                writeln!(
                    err,
                    "warning: step {} ({}): {note}",
                    index + 1,
                    step.describe()
                )?;
            }
        }
        report.push(format!(
            "step {} ({}): {}",
            index + 1,
            step.describe(),
            summary(&state)
        ));
    }
    write_result(&state, args)?;
    for line in report {
        writeln!(out, "{line}")?;
    }
    let stats = state.doc.scene.stats();
    writeln!(
        out,
        "{source} -> {}: {} nodes, {} triangles",
        args.out.display(),
        stats.nodes,
        stats.instanced_triangles
    )?;
    Ok(())
}

/// Applies one step; `Ok(false)` when it was a no-op (its message says why).
fn apply_step(state: &mut EditorState, step: &EditStep) -> Result<bool, String> {
    match step {
        EditStep::Node(path) => {
            let id =
                state.doc.scene.find_by_path(path).ok_or_else(|| {
                    format!("no node {path:?} (paths as `riss info` prints them)")
                })?;
            state.mode = SelectionMode::Objects;
            state.set_selection(vec![id]);
            Ok(true)
        }
        EditStep::SelectTriangles(list) => {
            let count = active_triangle_count(state)?;
            let triangles = parse_triangle_list(list, count)?;
            Ok(state.select_triangles(&triangles))
        }
        EditStep::SelectLinked(triangle) => {
            let count = active_triangle_count(state)?;
            if *triangle as usize >= count {
                return Err(format!(
                    "triangle {triangle} out of range: the active node has {count}"
                ));
            }
            Ok(state.select_linked_triangle(*triangle))
        }
        EditStep::SelectBox {
            view,
            size,
            corners,
        } => {
            active_triangle_count(state)?;
            let kind: ViewKind = view.parse().map_err(|e| format!("{e}"))?;
            let size = parse_size(size)?;
            let [x0, y0, x1, y1] = parse_finite::<4>(corners, "X0,Y0,X1,Y1")?;
            let bounds = state.doc.scene.visible_world_aabb();
            let pane = &mut state.panes[0];
            pane.view = ViewState::framed(kind, bounds, size.width, size.height);
            pane.size = DVec2::new(f64::from(size.width), f64::from(size.height));
            pane.mode = ViewMode::Shaded;
            pane.section = 0.0;
            state.mode = SelectionMode::Triangles;
            state.box_select(0, DVec2::new(x0, y0), DVec2::new(x1, y1), Modifiers::NONE);
            Ok(true)
        }
        EditStep::Delete => {
            triangle_mode(state)?;
            Ok(state.delete_triangles())
        }
        EditStep::Separate(name) => {
            triangle_mode(state)?;
            Ok(state.separate_triangles(Some(&unique(state, name))))
        }
        EditStep::SeparateLoose => {
            active_triangle_count(state)?;
            Ok(state.separate_loose_parts())
        }
        EditStep::Duplicate(name) => {
            triangle_mode(state)?;
            Ok(state.duplicate_triangles(Some(&unique(state, name))))
        }
        EditStep::Flip => {
            triangle_mode(state)?;
            Ok(state.flip_triangles())
        }
        EditStep::Move(delta) => Ok(state.move_selection_by(*delta)),
    }
}

/// Work on the active node's triangles: triangle mode (what `--node` left as object
/// mode); an error without an active node with triangles.
fn triangle_mode(state: &mut EditorState) -> Result<(), String> {
    active_triangle_count(state)?;
    state.mode = SelectionMode::Triangles;
    Ok(())
}

/// NAME, or NAME with a number when a node has it already.
fn unique(state: &EditorState, name: &str) -> String {
    state
        .doc
        .scene
        .unique_names(name, 1)
        .pop()
        .unwrap_or_else(|| name.to_owned())
}

/// The active node's triangle count; an error without an active node with triangles.
fn active_triangle_count(state: &EditorState) -> Result<usize, String> {
    let node = state
        .active_node()
        .ok_or("no active node: give --node PATH first")?;
    let count = state
        .doc
        .scene
        .node(node)
        .and_then(riss_scene::Node::mesh)
        .and_then(|m| state.doc.scene.mesh(m))
        .map_or(0, riss_scene::Mesh::triangle_count);
    if count == 0 {
        let path = state.doc.scene.path(node).unwrap_or_default();
        return Err(format!("the active node {path:?} has no triangles"));
    }
    Ok(count)
}

/// `all`, or comma-separated indices and inclusive ranges (`0-99,120`), each below
/// `count`.
pub fn parse_triangle_list(list: &str, count: usize) -> Result<Vec<u32>, String> {
    if list.trim() == "all" {
        return Ok((0..count as u32).collect());
    }
    let index = |text: &str| -> Result<u32, String> {
        let t: u32 = text
            .trim()
            .parse()
            .map_err(|_| format!("{text:?} is not a triangle index"))?;
        if t as usize >= count {
            return Err(format!(
                "triangle {t} out of range: the active node has {count}"
            ));
        }
        Ok(t)
    };
    let mut out = Vec::new();
    for part in list.split(',') {
        match part.split_once('-') {
            Some((from, to)) => {
                let (from, to) = (index(from)?, index(to)?);
                if from > to {
                    return Err(format!("range {part:?} runs backwards"));
                }
                out.extend(from..=to);
            }
            None => out.push(index(part)?),
        }
    }
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

/// What the document looks like after a step: the active node and its selection.
fn summary(state: &EditorState) -> String {
    let scene = &state.doc.scene;
    let Some(node) = state.active_node() else {
        return format!("{} nodes, nothing active", scene.stats().nodes);
    };
    let path = scene.path(node).unwrap_or_default();
    let triangles = scene
        .node(node)
        .and_then(riss_scene::Node::mesh)
        .and_then(|m| scene.mesh(m))
        .map_or(0, riss_scene::Mesh::triangle_count);
    let selected = state.doc.triangles.count_in(node);
    format!(
        "active {path:?}, {triangles} triangles, {selected} selected; {} selected node(s), {} nodes",
        state.doc.selected.len(),
        scene.stats().nodes
    )
}

/// Writes the document to OUT by its extension (crash-safe: a failure leaves an old OUT
/// as it was).
fn write_result(state: &EditorState, args: &EditArgs) -> Result<(), Error> {
    let extension = args
        .out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("glb") | Some("gltf") => {
            save_scene(&state.doc.scene, &args.out, None)?;
        }
        _ => export_scene(
            &state.doc.scene,
            &args.out,
            ObjSpace::World,
            ExportEncoding::Binary,
        )?,
    }
    Ok(())
}
