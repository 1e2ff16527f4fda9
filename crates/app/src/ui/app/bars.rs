//! The menu bar and the status bar.

use riss_editor::state::DragTool;
use riss_editor::state::SelectionMode;
use riss_scene::persist::ObjSpace;

use super::RissApp;
use crate::ui::panels;

impl RissApp {
    pub(super) fn menu_bar(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Open…  Ctrl+O").clicked() {
                    ui.close();
                    self.open_dialog();
                }
                ui.menu_button("Open recent", |ui| {
                    let entries = self.settings.recent.entries().to_vec();
                    if entries.is_empty() {
                        ui.weak("No recent files");
                    }
                    for path in entries {
                        if ui.button(path.display().to_string()).clicked() {
                            ui.close();
                            self.open(path);
                        }
                    }
                });
                ui.separator();
                if ui.button("Save  Ctrl+S").clicked() {
                    ui.close();
                    self.save();
                }
                if ui.button("Save as…  Ctrl+Shift+S").clicked() {
                    ui.close();
                    let suggested = self.session.suggested_save_path();
                    self.save_as_dialog(&suggested);
                }
                if ui
                    .button("Export OBJ/STL/PLY (world coordinates)…")
                    .clicked()
                {
                    ui.close();
                    self.export_dialog(ObjSpace::World);
                }
                if ui
                    .button("Export OBJ/STL/PLY (local coordinates)…")
                    .clicked()
                {
                    ui.close();
                    self.export_dialog(ObjSpace::Local);
                }
                if ui.button("Export drawing (SVG/PDF/DXF)…").clicked() {
                    ui.close();
                    let title = self
                        .session
                        .suggested_save_path()
                        .file_stem()
                        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
                    self.drawing_dialog =
                        Some(crate::ui::drawing_dialog::DrawingDialog::new(title));
                }
                ui.separator();
                if ui.button("Quit  Ctrl+Q").clicked() {
                    ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
                }
            });
            ui.menu_button("Edit", |ui| {
                let undo = self.state.history.undo_label().map(str::to_owned);
                let redo = self.state.history.redo_label().map(str::to_owned);
                if ui
                    .add_enabled(
                        undo.is_some(),
                        egui::Button::new(format!("Undo {}  Ctrl+Z", undo.unwrap_or_default())),
                    )
                    .clicked()
                {
                    self.state.undo();
                }
                if ui
                    .add_enabled(
                        redo.is_some(),
                        egui::Button::new(format!(
                            "Redo {}  Ctrl+Shift+Z",
                            redo.unwrap_or_default()
                        )),
                    )
                    .clicked()
                {
                    self.state.redo();
                }
                ui.separator();
                if ui.button("Select all  A").clicked() {
                    self.state.select_all();
                }
                if ui.button("Deselect all  Alt+A").clicked() {
                    self.state.deselect_all();
                }
                if ui.button("Hide selected  H").clicked() {
                    self.state.hide_selected();
                }
                if ui.button("Show all  Alt+H").clicked() {
                    self.state.show_all();
                }
                if ui.button("Delete  Del").clicked() {
                    if self.state.mode == SelectionMode::Triangles {
                        self.state.delete_triangles();
                    } else {
                        self.state.delete_selected();
                    }
                }
                ui.separator();
                let triangles = self.state.mode == SelectionMode::Triangles;
                ui.add_enabled_ui(triangles, |ui| {
                    ui.label("Triangles (triangle mode)");
                    if ui.button("Grow selection  Ctrl+plus").clicked() {
                        self.state.grow_or_shrink(true);
                    }
                    if ui.button("Shrink selection  Ctrl+minus").clicked() {
                        self.state.grow_or_shrink(false);
                    }
                    ui.horizontal(|ui| {
                        ui.label("Similar within");
                        ui.add(
                            egui::DragValue::new(&mut self.state.similar_degrees)
                                .range(0.0..=180.0)
                                .speed(0.1)
                                .suffix("°"),
                        );
                    });
                    if ui.button("Separate  P").clicked() {
                        self.state.separate_triangles(None);
                    }
                    if ui.button("Duplicate  Shift+D").clicked() {
                        self.state.duplicate_triangles(None);
                    }
                    if ui.button("Flip  Alt+N").clicked() {
                        self.state.flip_triangles();
                    }
                });
                if ui.button("Separate loose parts  Shift+P").clicked() {
                    self.state.separate_loose_parts();
                }
                ui.separator();
                if ui.button("3D cursor to selection").clicked() {
                    self.state.cursor_to_selection();
                }
                ui.separator();
                ui.label("Snapping (hold Ctrl)");
                ui.horizontal(|ui| {
                    ui.label("Grid");
                    ui.add(
                        egui::DragValue::new(&mut self.state.snap.grid_step)
                            .range(1e-6..=1e6)
                            .speed(0.01),
                    );
                });
                ui.horizontal(|ui| {
                    ui.label("Angle");
                    ui.add(
                        egui::DragValue::new(&mut self.state.snap.angle_step_degrees)
                            .range(0.1..=180.0)
                            .suffix("°"),
                    );
                });
            });
            ui.menu_button("Snap", |ui| {
                let snapping = &mut self.state.snapping;
                ui.checkbox(&mut snapping.enabled, "Object snapping  Shift+Tab")
                    .on_hover_text("Ctrl held inverts it");
                ui.separator();
                for kind in riss_scene::snap::SnapKind::ALL {
                    let mut on = snapping.kinds.contains(kind);
                    if ui.checkbox(&mut on, kind.name()).changed() {
                        snapping.kinds = snapping.kinds.with(kind, on);
                    }
                }
                ui.separator();
                ui.checkbox(&mut snapping.visible_only, "Visible surfaces only")
                    .on_hover_text(
                        "Orthographic views; perspective views always snap to what is seen",
                    );
                ui.add(
                    egui::Slider::new(&mut snapping.tolerance, 1.0..=50.0)
                        .text("tolerance (points)"),
                );
            });
            ui.menu_button("View", |ui| {
                let pane = self.state.hover.as_ref().map_or(0, |h| h.pane);
                if ui.button("Frame all  Home").clicked() {
                    for i in 0..4 {
                        self.state.frame_all(i);
                    }
                }
                if ui.button("Frame selected  F").clicked() {
                    for i in 0..4 {
                        self.state.frame_selected(i);
                    }
                }
                if ui.button("Maximise / restore  Ctrl+Space").clicked() {
                    self.state.toggle_maximised(pane);
                }
                let mut linked = self.state.linked_views;
                if ui
                    .checkbox(&mut linked, "Link orthographic views")
                    .changed()
                {
                    self.state.set_linked_views(linked);
                }
                if ui.button("Reset layout").clicked() {
                    self.area.split_x = 0.5;
                    self.area.split_y = 0.5;
                    self.state.maximised = None;
                    for (i, kind) in riss_editor::views::LAYOUT_2X2.into_iter().enumerate() {
                        self.state.set_view_kind(i, kind);
                        self.state.frame_all(i);
                    }
                }
            });
            ui.separator();
            let mut mode = self.state.mode;
            ui.selectable_value(&mut mode, SelectionMode::Objects, "Objects");
            ui.selectable_value(&mut mode, SelectionMode::Triangles, "Triangles")
                .on_hover_text("Select triangles inside the active node (Tab)");
            if mode != self.state.mode {
                self.state.toggle_mode();
            }
            ui.separator();
            for (tool, label, tip) in [
                (
                    DragTool::Select,
                    "Select",
                    "Drag: box select; drag a selected node to move it",
                ),
                (DragTool::Move, "Move", "Drag: move in the view plane (G)"),
                (
                    DragTool::Rotate,
                    "Rotate",
                    "Drag: rotate about the view axis (R)",
                ),
                (
                    DragTool::Scale,
                    "Scale",
                    "Drag: scale about the selection's centre (S)",
                ),
            ] {
                ui.selectable_value(&mut self.state.drag_tool, tool, label)
                    .on_hover_text(tip);
            }
            ui.separator();
            if ui.button("Controls").clicked() {
                self.show_controls = !self.show_controls;
            }
        });
    }

    pub(super) fn status_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            if let Some((path, progress)) = self.session.loading() {
                let name = path
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                match progress {
                    Some(p) => {
                        let bar = egui::ProgressBar::new(p.fraction.unwrap_or(0.0))
                            .desired_width(160.0)
                            .text(format!("{} {name}", p.stage.label()));
                        let bar = if p.fraction.is_none() {
                            bar.animate(true)
                        } else {
                            bar
                        };
                        ui.add(bar);
                    }
                    None => {
                        ui.spinner();
                        ui.label(format!("Opening {name}"));
                    }
                }
                ui.separator();
            }
            let parts = panels::status_text(&self.state);
            ui.label(parts.join("  |  "));
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                let name = self.session.document_name();
                ui.weak(if self.state.is_dirty() {
                    format!("{name} (modified)")
                } else {
                    name
                });
            });
        });
    }
}
