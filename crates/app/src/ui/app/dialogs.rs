//! The windows over the views: toasts, the recovery and changed-on-disk questions, the
//! Controls window, and the close guard.

use std::path::Path;
use std::time::Instant;

use riss_editor::keys::CONTROLS;
use riss_editor::state::MessageLevel;

use super::{RissApp, TOAST_TIME};

impl RissApp {
    pub(super) fn toasts(&mut self, ctx: &egui::Context) {
        let now = Instant::now();
        for message in self.state.take_messages() {
            self.toasts.push((message, now));
        }
        self.toasts
            .retain(|(_, at)| now.duration_since(*at) < TOAST_TIME);
        if self.toasts.len() > 6 {
            self.toasts.drain(..self.toasts.len() - 6);
        }
        let Some(oldest) = self.toasts.iter().map(|(_, at)| *at).min() else {
            return;
        };
        ctx.request_repaint_after(TOAST_TIME.saturating_sub(now.duration_since(oldest)));
        egui::Area::new(egui::Id::unique("riss toasts"))
            .anchor(egui::Align2::RIGHT_BOTTOM, egui::vec2(-12.0, -36.0))
            .order(egui::Order::Foreground)
            .show(ctx, |ui| {
                let mut close = None;
                for (index, (message, _)) in self.toasts.iter().enumerate() {
                    let fill = match message.level {
                        MessageLevel::Info => ui.visuals().window_fill,
                        MessageLevel::Error => egui::Color32::from_rgb(90, 30, 30),
                    };
                    egui::Frame::popup(ui.style()).fill(fill).show(ui, |ui| {
                        ui.set_max_width(420.0);
                        ui.horizontal(|ui| {
                            ui.label(&message.text);
                            if ui.small_button("×").clicked() {
                                close = Some(index);
                            }
                        });
                    });
                }
                if let Some(index) = close {
                    self.toasts.remove(index);
                }
            });
    }

    pub(super) fn dialogs(&mut self, ctx: &egui::Context) {
        if let Some(offer) = self.session.recovery_offer().cloned() {
            egui::Window::new("Recover unsaved changes?")
                .collapsible(false)
                .resizable(false)
                .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
                .show(ctx, |ui| {
                    ui.label(format!(
                        "An autosave newer than the file exists:\n{}",
                        offer.recovery.display()
                    ));
                    ui.horizontal(|ui| {
                        if ui.button("Recover").clicked() {
                            self.session.recover();
                        }
                        if ui.button("Discard").clicked() {
                            self.session.discard_recovery(&mut self.state);
                        }
                    });
                });
        }
        if let Some(path) = self.session.overwrite_prompt().map(Path::to_path_buf) {
            egui::Window::new("File changed on disk")
                .collapsible(false)
                .resizable(false)
                .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
                .show(ctx, |ui| {
                    ui.label(format!(
                        "{} was changed by another program since it was opened.",
                        path.display()
                    ));
                    ui.horizontal(|ui| {
                        if ui.button("Overwrite").clicked() {
                            self.session
                                .confirm_overwrite(&mut self.state, &mut self.settings.recent);
                        }
                        if ui.button("Save as…").clicked() {
                            self.session.dismiss_overwrite();
                            let suggested = self.session.suggested_save_path();
                            self.save_as_dialog(&suggested);
                        }
                        if ui.button("Cancel").clicked() {
                            self.session.dismiss_overwrite();
                        }
                    });
                });
        }
        if let Some(dialog) = &mut self.drawing_dialog {
            let suggested =
                riss_editor::files::suggested_drawing_path(&self.session.suggested_save_path());
            if !dialog.show(ctx, &mut self.state, &suggested) {
                self.drawing_dialog = None;
            }
        }
        if self.show_controls {
            let mut open = true;
            egui::Window::new("Controls")
                .open(&mut open)
                .show(ctx, |ui| {
                    egui::Grid::new("controls")
                        .num_columns(2)
                        .striped(true)
                        .show(ui, |ui| {
                            for control in CONTROLS {
                                ui.monospace(control.input);
                                ui.label(control.does);
                                ui.end_row();
                            }
                        });
                });
            self.show_controls = open;
        }
    }

    /// Closing with unsaved changes asks first (the autosave would offer them back, but a
    /// user expects the question).
    pub(super) fn guard_close(&mut self, ctx: &egui::Context) {
        if ctx.input(|i| i.viewport().close_requested())
            && !self.session.close_requested(&self.state)
        {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
        }
        if !self.session.is_asking_to_close() {
            return;
        }
        egui::Window::new("Save changes before closing?")
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
            .show(ctx, |ui| {
                ui.label("The scene has changes that are not saved.");
                ui.horizontal(|ui| {
                    if ui.button("Save").clicked() {
                        self.save();
                        if self.session.close_after_save(&self.state) {
                            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                        }
                    }
                    if ui.button("Discard").clicked() {
                        self.session.close_discarding();
                        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                    }
                    if ui.button("Cancel").clicked() {
                        self.session.cancel_close();
                    }
                });
            });
    }
}
