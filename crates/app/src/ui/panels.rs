//! The side panels and the status bar: outliner, node properties, pick inspector and
//! measure. Each is a function of an [`egui::Ui`] and the [`EditorState`], so that UI
//! tests drive them directly.

use glam::{DQuat, DVec3, EulerRot};
use riss_math::DAabb;
use riss_scene::{NodeId, Transform};

use riss_editor::inspect::{format_scalar, format_vec3};
use riss_editor::state::{EditorState, SelectionMode};

/// Outliner state that lives across frames: the node being renamed and its text.
#[derive(Debug, Default, Clone)]
pub struct OutlinerState {
    /// The node being renamed, with the text typed so far.
    pub renaming: Option<(NodeId, String)>,
}

/// The outliner: the node tree. Click selects (Shift adds, Ctrl toggles), the eye
/// toggles visibility, double-click renames, drag a row onto another to reparent (onto
/// the bottom area: to the top level), right-click for isolate / delete / frame.
pub fn outliner(ui: &mut egui::Ui, state: &mut EditorState, outliner: &mut OutlinerState) {
    let roots = state.doc.scene.roots().to_vec();
    egui::ScrollArea::vertical()
        .id_salt("outliner scroll")
        .auto_shrink([false, true])
        .max_height(ui.available_height() * 0.4)
        .show(ui, |ui| {
            for root in roots {
                node_row(ui, state, outliner, root, 0);
            }
            // The drop area below the tree: to the top level.
            let (rect, response) = ui
                .allocate_exact_size(egui::vec2(ui.available_width(), 18.0), egui::Sense::hover());
            if response.dnd_hover_payload::<NodeId>().is_some() {
                ui.painter().rect_stroke(
                    rect,
                    2.0,
                    ui.visuals().selection.stroke,
                    egui::StrokeKind::Inside,
                );
            }
            if let Some(node) = response.dnd_release_payload::<NodeId>() {
                state.reparent(*node, None);
            }
        });
}

fn node_row(
    ui: &mut egui::Ui,
    state: &mut EditorState,
    outliner: &mut OutlinerState,
    id: NodeId,
    depth: usize,
) {
    let Some(node) = state.doc.scene.node(id) else {
        return;
    };
    let name = node.name().to_owned();
    let visible = node.visible();
    let shown = node.effectively_visible();
    let children = node.children().to_vec();
    let selected = state.doc.selected.contains(&id);
    let row_id = ui.scope_id().with(("outliner node", id.index()));
    let open_id = row_id.with("open");
    let mut open = ui.data(|d| d.get_temp::<bool>(open_id)).unwrap_or(true);

    let row = ui.horizontal(|ui| {
        ui.add_space(depth as f32 * 14.0);
        if children.is_empty() {
            ui.add_space(ui.spacing().icon_width);
        } else if ui
            .add(egui::Button::new(if open { "-" } else { "+" }).frame(false))
            .on_hover_text(if open { "Collapse" } else { "Expand" })
            .clicked()
        {
            open = !open;
        }
        let eye = ui
            .add(egui::Checkbox::without_text(&mut visible.clone()))
            .on_hover_text(if visible {
                "Shown: click to hide"
            } else {
                "Hidden: click to show"
            });
        if eye.clicked() {
            state.set_visible(id, !visible);
        }
        let renaming = outliner.renaming.as_ref().is_some_and(|(n, _)| *n == id);
        if renaming {
            let (_, text) = outliner.renaming.as_mut()?;
            let edit = ui.add(
                egui::TextEdit::singleline(text)
                    .id(row_id.with("rename"))
                    .hint_text("Node name")
                    .desired_width(140.0),
            );
            edit.request_focus();
            let enter = ui.input(|i| i.key_pressed(egui::Key::Enter));
            let escape = ui.input(|i| i.key_pressed(egui::Key::Escape));
            if escape {
                outliner.renaming = None;
            } else if enter || edit.lost_focus() {
                let text = text.clone();
                outliner.renaming = None;
                state.rename(id, &text);
            }
            return None;
        }
        let mut label = egui::RichText::new(&name);
        if !shown {
            label = label.weak();
        }
        let response =
            ui.add(egui::Button::selectable(selected, label).sense(egui::Sense::click_and_drag()));
        response.dnd_set_drag_payload(id);
        if response.double_clicked() {
            outliner.renaming = Some((id, name.clone()));
        } else if response.clicked() {
            let modifiers = ui.input(|i| i.modifiers);
            let op = riss_editor::state::Modifiers {
                shift: modifiers.shift,
                ctrl: modifiers.command,
                alt: modifiers.alt,
            }
            .select_op();
            let after = riss_editor::selection::apply_click(&state.doc.selected, Some(id), op);
            state.set_selection(after);
        }
        response.context_menu(|ui| {
            if ui.button("Rename").clicked() {
                outliner.renaming = Some((id, name.clone()));
                ui.close();
            }
            if ui.button("Isolate").clicked() {
                state.isolate(id);
                ui.close();
            }
            if ui.button(if visible { "Hide" } else { "Show" }).clicked() {
                state.set_visible(id, !visible);
                ui.close();
            }
            if ui.button("Move to top level").clicked() {
                state.reparent(id, None);
                ui.close();
            }
            if ui.button("Delete").clicked() {
                state.set_selection(vec![id]);
                state.delete_selected();
                ui.close();
            }
        });
        Some(response)
    });
    let row_response = row.inner.unwrap_or(row.response);
    if let Some(dragged) = row_response.dnd_hover_payload::<NodeId>()
        && *dragged != id
    {
        ui.painter().rect_stroke(
            row_response.rect,
            2.0,
            ui.visuals().selection.stroke,
            egui::StrokeKind::Inside,
        );
    }
    if let Some(dragged) = row_response.dnd_release_payload::<NodeId>()
        && *dragged != id
    {
        state.reparent(*dragged, Some(id));
    }
    ui.data_mut(|d| d.insert_temp(open_id, open));
    if open {
        for child in children {
            node_row(ui, state, outliner, child, depth + 1);
        }
    }
}

/// Euler angles (degrees, X then Y then Z) of a rotation, as the properties panel edits
/// them.
pub fn euler_degrees(rotation: DQuat) -> DVec3 {
    let (x, y, z) = rotation.to_euler(EulerRot::XYZ);
    // + 0.0 turns -0.0 into 0.0, which the fields would show as "-0.0°".
    DVec3::new(x.to_degrees(), y.to_degrees(), z.to_degrees()) + DVec3::ZERO
}

/// The rotation of Euler angles in degrees (X then Y then Z).
pub fn rotation_from_degrees(degrees: DVec3) -> DQuat {
    DQuat::from_euler(
        EulerRot::XYZ,
        degrees.x.to_radians(),
        degrees.y.to_radians(),
        degrees.z.to_radians(),
    )
}

/// Three drag values in a row; returns the edited vector and whether a drag started or
/// stopped (so that a drag is one undo step).
fn vec3_row(
    ui: &mut egui::Ui,
    label: &str,
    value: &mut DVec3,
    speed: f64,
    suffix: &str,
) -> (bool, bool, bool) {
    ui.label(label);
    let (mut changed, mut started, mut stopped) = (false, false, false);
    for (axis, component) in
        ["X", "Y", "Z"]
            .into_iter()
            .zip([&mut value.x, &mut value.y, &mut value.z])
    {
        let response = ui
            .add(
                egui::DragValue::new(component)
                    .speed(speed)
                    .max_decimals(6)
                    .suffix(suffix),
            )
            .on_hover_text(format!("{label} {axis}"));
        changed |= response.changed();
        started |= response.drag_started();
        stopped |= response.drag_stopped() || response.lost_focus();
    }
    ui.end_row();
    (changed, started, stopped)
}

/// Node properties: name, path, the local transform as editable numbers (live while the
/// tools move the node), the world transform, and the local and world boxes.
pub fn properties(ui: &mut egui::Ui, state: &mut EditorState) {
    let Some(id) = state.active_node() else {
        ui.weak("Select a node to see its properties.");
        return;
    };
    let scene = &state.doc.scene;
    let Some(node) = scene.node(id) else {
        return;
    };
    let path = scene.path(id).unwrap_or_default();
    let local = *node.local_transform();
    let world = node.world_from_local();
    let world_trs = Transform::from_affine(&world);
    let local_box = node
        .mesh()
        .and_then(|m| scene.mesh(m))
        .map(|m| m.local_aabb().as_daabb());
    let world_box = node.world_aabb();
    let triangles = node
        .mesh()
        .and_then(|m| scene.mesh(m))
        .map_or(0, riss_scene::Mesh::triangle_count);
    let precision = state.precision;

    ui.label(egui::RichText::new(node.name()).strong());
    ui.weak(&path);
    if triangles > 0 {
        let picked = state.doc.triangles.count_in(id);
        ui.label(format!("{triangles} triangles, {picked} selected"));
    }
    if let Some(measures) = state.triangle_measures() {
        egui::CollapsingHeader::new("Selected triangles")
            .default_open(true)
            .show(ui, |ui| {
                egui::Grid::new("selected triangles")
                    .num_columns(2)
                    .show(ui, |ui| {
                        ui.label("Triangles");
                        ui.monospace(measures.triangles.to_string());
                        ui.end_row();
                        ui.label("Area (local)");
                        ui.monospace(format_scalar(measures.local_area, precision));
                        ui.end_row();
                        ui.label("Area (world)");
                        ui.monospace(format_scalar(measures.world_area, precision));
                        ui.end_row();
                        box_rows(ui, "Local", &measures.local_box, precision);
                        box_rows(ui, "World", &measures.world_box, precision);
                    });
            });
    }

    let mut edited = local;
    let mut rotation = euler_degrees(local.rotation);
    let (mut changed, mut started, mut stopped) = (false, false, false);
    egui::Grid::new("local transform")
        .num_columns(4)
        .show(ui, |ui| {
            let mut merge = |r: (bool, bool, bool)| {
                changed |= r.0;
                started |= r.1;
                stopped |= r.2;
            };
            merge(vec3_row(
                ui,
                "Translation",
                &mut edited.translation,
                0.01,
                "",
            ));
            merge(vec3_row(ui, "Rotation", &mut rotation, 0.5, "°"));
            merge(vec3_row(ui, "Scale", &mut edited.scale, 0.01, ""));
        });
    if started {
        state.begin_group("Edit transform");
    }
    if changed {
        if rotation != euler_degrees(local.rotation) {
            edited.rotation = rotation_from_degrees(rotation);
        }
        let finite = edited.translation.is_finite()
            && edited.scale.is_finite()
            && edited.rotation.is_finite();
        if finite {
            state.set_local_transform(id, edited);
        }
    }
    if stopped {
        state.end_group();
    }
    if ui.button("Reset transform").clicked() {
        state.set_local_transform(id, Transform::IDENTITY);
    }

    egui::CollapsingHeader::new("World transform")
        .default_open(true)
        .show(ui, |ui| {
            egui::Grid::new("world transform")
                .num_columns(2)
                .show(ui, |ui| {
                    ui.label("Translation");
                    ui.monospace(format_vec3(world_trs.translation, precision));
                    ui.end_row();
                    ui.label("Rotation");
                    ui.monospace(format!(
                        "{}°",
                        format_vec3(euler_degrees(world_trs.rotation), precision.min(3))
                    ));
                    ui.end_row();
                    ui.label("Scale");
                    ui.monospace(format_vec3(world_trs.scale, precision));
                    ui.end_row();
                });
        });
    egui::CollapsingHeader::new("Bounds")
        .default_open(true)
        .show(ui, |ui| {
            egui::Grid::new("bounds").num_columns(2).show(ui, |ui| {
                if let Some(b) = local_box {
                    box_rows(ui, "Local", &b, precision);
                }
                box_rows(ui, "World", &world_box, precision);
            });
        });
}

fn box_rows(ui: &mut egui::Ui, label: &str, b: &DAabb, precision: usize) {
    if b.is_empty() {
        ui.label(label);
        ui.weak("empty");
        ui.end_row();
        return;
    }
    ui.label(format!("{label} min"));
    ui.monospace(format_vec3(b.min, precision));
    ui.end_row();
    ui.label(format!("{label} max"));
    ui.monospace(format_vec3(b.max, precision));
    ui.end_row();
    ui.label(format!("{label} size"));
    ui.monospace(format_vec3(b.size(), precision));
    ui.end_row();
}

/// The pick inspector: the last pick's node path, triangle, barycentric, local and world
/// point and normal, distance, each with a copy button; the precision; and the measure
/// between two picked points.
pub fn inspector(ui: &mut egui::Ui, state: &mut EditorState) {
    ui.horizontal(|ui| {
        ui.label("Precision");
        let mut precision = state.precision;
        if ui
            .add(egui::DragValue::new(&mut precision).range(0..=15))
            .on_hover_text("Decimals shown")
            .changed()
        {
            state.precision = precision;
        }
    });
    let precision = state.precision;
    match &state.pick {
        None => {
            ui.weak("Click a surface to inspect the picked point.");
        }
        Some(report) => {
            let lines = report.lines(precision);
            egui::Grid::new("pick inspector")
                .num_columns(3)
                .show(ui, |ui| {
                    // The button before the value: long values (high precision) run
                    // off the panel's edge, the button stays in reach.
                    for (label, value) in &lines {
                        ui.label(*label);
                        if ui
                            .small_button("Copy")
                            .on_hover_text(format!("Copy {label}"))
                            .clicked()
                        {
                            ui.ctx().copy_text(value.clone());
                        }
                        ui.monospace(value);
                        ui.end_row();
                    }
                });
            if ui.button("Copy all").clicked() {
                ui.ctx().copy_text(report.to_clipboard_text(precision));
            }
        }
    }
    ui.separator();
    ui.horizontal(|ui| {
        let mut measuring = state.measuring;
        if ui
            .toggle_value(&mut measuring, "Measure")
            .on_hover_text("Clicks in the views pick measure points (M)")
            .changed()
        {
            state.measuring = measuring;
        }
        if ui.button("Clear").clicked() {
            state.measure.clear();
        }
    });
    let lines = state.measure.lines(precision);
    if lines.is_empty() {
        ui.weak("Measure: pick two points.");
    } else {
        egui::Grid::new("measure").num_columns(2).show(ui, |ui| {
            for (label, value) in lines {
                ui.label(label);
                ui.monospace(value);
                ui.end_row();
            }
        });
    }
}

/// The status bar's text: mode, tool, the cursor on the view plane (world) and in the
/// hovered node's local frame, and the selection.
pub fn status_text(state: &EditorState) -> Vec<String> {
    let precision = state.precision.min(6);
    let mut parts = Vec::new();
    parts.push(match state.mode {
        SelectionMode::Objects => "Objects".to_owned(),
        SelectionMode::Triangles => "Triangles".to_owned(),
    });
    if let Some(tool) = state.tool_status() {
        parts.push(tool);
    } else if state.measuring {
        parts.push("Measuring".to_owned());
    }
    if let Some(snap) = state.snap_status() {
        parts.push(snap);
    } else if let Some(hover) = &state.hover {
        parts.push(format!(
            "{}: world {} (view plane)",
            state.panes[hover.pane].view.kind.name(),
            format_vec3(hover.world_on_plane, precision)
        ));
        if let (Some((_, path, local)), Some(world)) = (&hover.node, hover.hit_world) {
            parts.push(format!(
                "{path}: world {}, local {}",
                format_vec3(world, precision),
                format_vec3(*local, precision)
            ));
        }
    }
    if let Some(note) = state.geometry_note() {
        parts.push(note.to_owned());
    }
    let selected = state.doc.selected.len();
    if selected > 0 {
        parts.push(format!("{selected} selected"));
    }
    let triangles = state.doc.triangles.count();
    if triangles > 0 {
        let noun = if triangles == 1 {
            "triangle"
        } else {
            "triangles"
        };
        parts.push(format!("{triangles} {noun} selected"));
    }
    if let Some(distance) = state.measure.distance() {
        parts.push(format!("distance {}", format_scalar(distance, precision)));
    }
    parts
}
