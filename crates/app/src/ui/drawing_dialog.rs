//! File > Export drawing: the choices of `riss drawing` ([`DrawingRequest`]), a preview of
//! the sheet, and the export to SVG, PDF or DXF through the same
//! [`riss_editor::files::write_drawing`].

use egui::{Color32, Pos2, Shape, Stroke, Vec2};
use riss_drawing::{ProjectionMethod, Scale, Sheet};
use riss_editor::files::{DRAWING_FORMATS, DrawingRequest, DrawingViews, write_drawing};
use riss_editor::state::{EditorState, MessageLevel};
use riss_scene::Scene;

/// The export window's state: the request being edited and the preview of its sheet.
#[derive(Debug)]
pub struct DrawingDialog {
    request: DrawingRequest,
    scale_text: String,
    section: f64,
    use_section: bool,
    /// The sheet for (request, scene content revision), recomputed when either changes.
    preview: Option<(DrawingRequest, u64, Sheet)>,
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
        let mut export = false;
        egui::Window::new("Export drawing")
            .open(&mut open)
            .resizable(false)
            .show(ctx, |ui| {
                self.choices(ui);
                let sheet = self.sheet(&state.doc.scene, state.content_revision());
                ui.separator();
                preview(ui, sheet);
                ui.label(format!(
                    "{} {:.0} x {:.0} mm, scale {}",
                    sheet.size_name, sheet.width, sheet.height, sheet.scale
                ));
                if ui.button("Export SVG / PDF / DXF…").clicked() {
                    export = true;
                }
            });
        if export {
            let mut dialog = rfd::FileDialog::new();
            for (label, extensions) in DRAWING_FORMATS {
                dialog = dialog.add_filter(*label, extensions);
            }
            if let Some(name) = suggested.file_name().and_then(|n| n.to_str()) {
                dialog = dialog.set_file_name(name);
            }
            if let Some(path) = dialog.save_file() {
                let sheet = self.sheet(&state.doc.scene, state.content_revision());
                match write_drawing(sheet, &path, None) {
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
                ui.label("Views");
                egui::ComboBox::from_id_salt("drawing views")
                    .selected_text(self.request.views.label())
                    .show_ui(ui, |ui| {
                        for choice in DrawingViews::CHOICES {
                            ui.selectable_value(&mut self.request.views, choice, choice.label());
                        }
                    });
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
                ui.label("Scale");
                ui.horizontal(|ui| {
                    ui.add(egui::TextEdit::singleline(&mut self.scale_text).desired_width(60.0));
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
                ui.label("Creases above");
                ui.add(
                    egui::Slider::new(&mut self.request.crease_degrees, 0.0..=180.0).suffix("°"),
                );
                ui.end_row();
                ui.label("Section");
                ui.horizontal(|ui| {
                    ui.checkbox(&mut self.use_section, "");
                    ui.add_enabled(
                        self.use_section,
                        egui::Slider::new(&mut self.section, 0.0..=1.0),
                    );
                });
                self.request.section = self.use_section.then_some(self.section);
                ui.end_row();
                ui.label("Oblique angle");
                ui.add(egui::Slider::new(&mut self.request.oblique_angle, 0.0..=90.0).suffix("°"));
                ui.end_row();
            });
    }

    fn sheet(&mut self, scene: &Scene, revision: u64) -> &Sheet {
        let stale = self
            .preview
            .as_ref()
            .is_none_or(|(request, at, _)| *request != self.request || *at != revision);
        if stale {
            let sheet = self.request.sheet(scene);
            self.preview = Some((self.request.clone(), revision, sheet));
        }
        &self.preview.as_ref().expect("just made").2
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
        for p in &view.lines.polylines {
            let points: Vec<Pos2> = view.sheet_points(p).map(to).collect();
            if p.is_visible() {
                painter.add(Shape::line(points, ink));
            } else {
                painter.extend(Shape::dashed_line(&points, thin, 3.0, 2.0));
            }
        }
    }
}
