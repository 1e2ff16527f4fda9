//! File > Export drawing: the choices of `riss drawing` ([`DrawingRequest`]), a preview of
//! the sheet, and the export to SVG, PDF or DXF through the same
//! [`riss_editor::files::write_drawing`].

use std::sync::mpsc::{Receiver, TryRecvError};

use egui::{Color32, Pos2, Shape, Stroke, Vec2};
use riss_drawing::{ProjectionMethod, Scale, Sheet};
use riss_editor::files::{
    DRAWING_FORMATS, DrawingRequest, DrawingViews, perspective_drawing_camera, write_drawing,
};
use riss_editor::state::{EditorState, MessageLevel};
use riss_scene::Scene;

/// The export window's state: the request being edited and the preview of its sheet.
#[derive(Debug)]
pub struct DrawingDialog {
    request: DrawingRequest,
    scale_text: String,
    section: f64,
    use_section: bool,
    /// The last sheet made, for (request, scene content revision).
    preview: Option<(DrawingRequest, u64, Sheet)>,
    /// The sheet being made on a worker thread (hidden lines of a big scene take
    /// seconds; the window stays responsive and shows the last sheet meanwhile).
    pending: Option<(DrawingRequest, u64, Receiver<Sheet>)>,
}

impl DrawingDialog {
    /// A dialog for the document named `title`.
    pub fn new(title: String) -> Self {
        Self {
            request: DrawingRequest {
                title,
                ..DrawingRequest::default()
            },
            scale_text: "auto".to_owned(),
            section: 0.5,
            use_section: false,
            preview: None,
            pending: None,
        }
    }

    /// Shows the window; returns false once it is closed.
    pub fn show(
        &mut self,
        ctx: &egui::Context,
        state: &mut EditorState,
        suggested: &std::path::Path,
    ) -> bool {
        let mut open = true;
        // Perspective drawings look through the perspective pane's camera as it is now.
        self.request.perspective_camera = state
            .panes
            .iter()
            .find_map(|pane| perspective_drawing_camera(&pane.view.camera));
        let mut export = false;
        egui::Window::new("Export drawing")
            .open(&mut open)
            .resizable(false)
            .show(ctx, |ui| {
                self.choices(ui);
                self.update_preview(&state.doc.scene, state.content_revision());
                ui.separator();
                if let Some((_, _, sheet)) = &self.preview {
                    preview(ui, sheet);
                    let updating = if self.pending.is_some() {
                        " (updating…)"
                    } else {
                        ""
                    };
                    ui.label(format!(
                        "{} {:.0} x {:.0} mm, scale {}{updating}",
                        sheet.size_name, sheet.width, sheet.height, sheet.scale
                    ));
                } else {
                    ui.spinner();
                }
                if ui.button("Export SVG / PDF / DXF…").clicked() {
                    export = true;
                }
            });
        if self.pending.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
        }
        if export {
            let mut dialog = rfd::FileDialog::new();
            for (label, extensions) in DRAWING_FORMATS {
                dialog = dialog.add_filter(*label, extensions);
            }
            if let Some(name) = suggested.file_name().and_then(|n| n.to_str()) {
                dialog = dialog.set_file_name(name);
            }
            if let Some(path) = dialog.save_file() {
                // The preview when it is of this request and scene; else made now.
                let revision = state.content_revision();
                let sheet = match &self.preview {
                    Some((request, at, sheet)) if *request == self.request && *at == revision => {
                        sheet.clone()
                    }
                    _ => self.request.sheet(&state.doc.scene),
                };
                match write_drawing(&sheet, &path, None) {
                    Ok(()) => state.message(
                        MessageLevel::Info,
                        format!("Drawing exported to {}", path.display()),
                    ),
                    Err(e) => state.message(MessageLevel::Error, e.to_string()),
                }
            }
        }
        open
    }

    fn choices(&mut self, ui: &mut egui::Ui) {
        egui::Grid::new("drawing choices")
            .num_columns(2)
            .show(ui, |ui| {
                // Each choice named by the label before it, for screen readers.
                let label = ui.label("Views");
                egui::ComboBox::from_id_salt("drawing views")
                    .selected_text(self.request.views.label())
                    .show_ui(ui, |ui| {
                        for choice in DrawingViews::CHOICES {
                            ui.selectable_value(&mut self.request.views, choice, choice.label());
                        }
                    })
                    .response
                    .labelled_by(label.id);
                ui.end_row();
                ui.label("Arrangement");
                ui.horizontal(|ui| {
                    ui.radio_value(
                        &mut self.request.method,
                        ProjectionMethod::FirstAngle,
                        "First angle (ISO E)",
                    );
                    ui.radio_value(
                        &mut self.request.method,
                        ProjectionMethod::ThirdAngle,
                        "Third angle (ISO A)",
                    );
                });
                ui.end_row();
                let label = ui.label("Scale");
                ui.horizontal(|ui| {
                    ui.add(egui::TextEdit::singleline(&mut self.scale_text).desired_width(60.0))
                        .labelled_by(label.id);
                    let text = self.scale_text.trim();
                    if text.is_empty() || text == "auto" {
                        self.request.scale = None;
                        ui.weak("auto (fits A3)");
                    } else {
                        match text.parse::<Scale>() {
                            Ok(scale) => self.request.scale = Some(scale),
                            Err(e) => {
                                ui.colored_label(Color32::LIGHT_RED, e);
                            }
                        }
                    }
                });
                ui.end_row();
                ui.label("Hidden lines");
                ui.checkbox(&mut self.request.hidden, "dashed");
                ui.end_row();
                let label = ui.label("Creases above");
                ui.add(
                    egui::Slider::new(&mut self.request.crease_degrees, 0.0..=180.0).suffix("°"),
                )
                .labelled_by(label.id);
                ui.end_row();
                let label = ui.label("Section");
                ui.horizontal(|ui| {
                    ui.checkbox(&mut self.use_section, "").labelled_by(label.id);
                    ui.add_enabled(
                        self.use_section,
                        egui::Slider::new(&mut self.section, 0.0..=1.0),
                    )
                    .labelled_by(label.id);
                });
                self.request.section = self.use_section.then_some(self.section);
                ui.end_row();
                let label = ui.label("Oblique angle");
                ui.add(egui::Slider::new(&mut self.request.oblique_angle, 0.0..=90.0).suffix("°"))
                    .labelled_by(label.id);
                ui.end_row();
            });
    }

    /// Takes a finished sheet from the worker, and starts one for the current request
    /// and scene when neither the preview nor the work in progress is of them.
    fn update_preview(&mut self, scene: &Scene, revision: u64) {
        if let Some((request, at, receiver)) = &self.pending {
            match receiver.try_recv() {
                Ok(sheet) => {
                    self.preview = Some((request.clone(), *at, sheet));
                    self.pending = None;
                }
                Err(TryRecvError::Disconnected) => self.pending = None,
                Err(TryRecvError::Empty) => {}
            }
        }
        let current = |r: &DrawingRequest, at: u64| *r == self.request && at == revision;
        let shown = self
            .preview
            .as_ref()
            .is_some_and(|(r, at, _)| current(r, *at));
        let coming = self
            .pending
            .as_ref()
            .is_some_and(|(r, at, _)| current(r, *at));
        // One worker at a time: while choices change faster than sheets are made, the
        // latest request starts when the running one is done.
        if shown || coming || self.pending.is_some() {
            return;
        }
        // A snapshot shares the meshes; the worker owns it.
        let (snapshot, request) = (scene.clone(), self.request.clone());
        let (sender, receiver) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = sender.send(request.sheet(&snapshot));
        });
        self.pending = Some((self.request.clone(), revision, receiver));
    }
}

/// The sheet drawn into a box of the window: border, visible lines solid, hidden dashed.
fn preview(ui: &mut egui::Ui, sheet: &Sheet) {
    let width = 480.0;
    let height = (width * sheet.height / sheet.width) as f32;
    let (rect, _) = ui.allocate_exact_size(Vec2::new(width as f32, height), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 0.0, Color32::WHITE);
    let k = f64::from(rect.width()) / sheet.width;
    let to = |p: glam::DVec2| {
        Pos2::new(
            rect.left() + (p.x * k) as f32,
            rect.bottom() - (p.y * k) as f32,
        )
    };
    let ink = Stroke::new(1.0, Color32::BLACK);
    let thin = Stroke::new(0.6, Color32::DARK_GRAY);
    for line in sheet.decor().lines {
        painter.add(Shape::line(line.into_iter().map(to).collect(), thin));
    }
    for view in &sheet.views {
        for p in view.lines.polylines() {
            let points: Vec<Pos2> = view.sheet_points(&p).map(to).collect();
            if p.is_visible() {
                painter.add(Shape::line(points, ink));
            } else {
                painter.extend(Shape::dashed_line(&points, thin, 3.0, 2.0));
            }
        }
    }
}
