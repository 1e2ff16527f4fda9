//! The eframe application: menus, panels, the view area, the file dialogs and questions
//! of the document session (riss-editor's [`Session`]), toasts and persisted settings.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use riss_editor::files::{EditorSettings, ViewSettings};
use riss_editor::keys::{Action, action_for};
use riss_editor::state::{EditorState, Key, Message, MessageLevel, Modifiers, SelectionMode};
use riss_editor::{Polled, SaveOutcome, Session};
use riss_render::DrawList;
use riss_scene::persist::ObjSpace;

use crate::draw_list::{Highlights, build_draw_list};
use crate::ui::gpu::{ViewEdges, ViewResources};

mod bars;
mod dialogs;
use crate::ui::panels::{self, OutlinerState};
use crate::ui::viewports::{self, ViewArea};

/// The key the settings are stored under in eframe's storage.
pub const SETTINGS_KEY: &str = "riss-settings";
/// How long a toast stays.
const TOAST_TIME: Duration = Duration::from_secs(6);

pub use riss_editor::Startup;

/// The editor application.
pub struct RissApp {
    /// Everything the user edits and sees (public for UI tests).
    pub state: EditorState,
    area: ViewArea,
    outliner: OutlinerState,
    settings: EditorSettings,
    session: Session<ViewEdges>,
    toasts: Vec<(Message, Instant)>,
    draw_cache: Option<(u64, Arc<DrawList>)>,
    render_state: Option<egui_wgpu::RenderState>,
    gpu_error: Option<String>,
    show_controls: bool,
    /// File > Export drawing, while open.
    drawing_dialog: Option<crate::ui::drawing_dialog::DrawingDialog>,
    title: String,
}

impl RissApp {
    /// Builds the app: restores settings, sets up the GPU views and opens `startup`.
    pub fn new(cc: &eframe::CreationContext<'_>, startup: Startup) -> Self {
        let untitled_folder = eframe::storage_dir("riss").unwrap_or_else(std::env::temp_dir);
        Self::with_untitled_folder(cc, startup, untitled_folder)
    }

    /// [`Self::new`] with the folder for the untitled scene's recovery file: UI tests pass
    /// a temporary one, so that they neither offer nor overwrite the user's autosave.
    pub fn with_untitled_folder(
        cc: &eframe::CreationContext<'_>,
        startup: Startup,
        untitled_folder: PathBuf,
    ) -> Self {
        // Settings that do not parse (a newer or hand-broken file) give the defaults.
        let settings = cc
            .storage
            .and_then(|s| s.get_string(SETTINGS_KEY))
            .and_then(|json| EditorSettings::from_json(&json).ok())
            .unwrap_or_default();
        Self::with_settings(cc, startup, untitled_folder, settings)
    }

    /// [`Self::with_untitled_folder`] with the settings given instead of the stored ones
    /// (tests check that what one run saves, the next restores).
    pub fn with_settings(
        cc: &eframe::CreationContext<'_>,
        startup: Startup,
        untitled_folder: PathBuf,
        settings: EditorSettings,
    ) -> Self {
        let scene = match riss_editor::files::load_scene(&riss_editor::files::SceneSource::Default)
        {
            Ok(loaded) => loaded.scene,
            Err(_) => riss_scene::Scene::new(),
        };
        let mut app = Self {
            state: EditorState::new(scene),
            area: ViewArea::default(),
            outliner: OutlinerState::default(),
            settings,
            session: Session::new(untitled_folder, Arc::new(ViewEdges)),
            toasts: Vec::new(),
            draw_cache: None,
            render_state: None,
            gpu_error: None,
            show_controls: false,
            drawing_dialog: None,
            title: String::new(),
        };
        app.apply_settings();
        match cc.wgpu_render_state.as_ref() {
            Some(render_state) => match ViewResources::new(render_state) {
                Ok(resources) => {
                    render_state
                        .renderer
                        .write()
                        .callback_resources
                        .insert(resources);
                    app.render_state = Some(render_state.clone());
                }
                Err(e) => app.gpu_error = Some(format!("The views cannot be drawn: {e}")),
            },
            None => app.gpu_error = Some("The views need the wgpu renderer.".to_owned()),
        }
        app.session.start(&mut app.state, startup);
        app
    }

    fn apply_settings(&mut self) {
        let s = &self.settings;
        self.area.split_x = s.split_x;
        self.area.split_y = s.split_y;
        self.state.maximised = s.maximised;
        self.state.precision = s.inspector_precision;
        self.state.snap.grid_step = s.grid_snap;
        self.state.snap.angle_step_degrees = s.angle_snap_degrees;
        self.state.snapping.enabled = s.object_snap;
        self.state.snapping.kinds = s.snap_kind_set();
        self.state.snapping.tolerance = s.snap_tolerance;
        self.state.snapping.visible_only = s.snap_visible_only;
        self.state.set_linked_views(s.linked_views);
        let views = s.views.clone();
        for (index, view) in views.iter().enumerate() {
            if let Some(kind) = view.kind() {
                self.state.set_view_kind(index, kind);
            }
            self.state.set_render_mode(index, view.mode);
            self.state.set_section(index, f64::from(view.section));
        }
    }

    fn collect_settings(&mut self) {
        let s = &mut self.settings;
        s.split_x = self.area.split_x;
        s.split_y = self.area.split_y;
        s.maximised = self.state.maximised;
        s.inspector_precision = self.state.precision;
        s.linked_views = self.state.linked_views;
        s.grid_snap = self.state.snap.grid_step;
        s.angle_snap_degrees = self.state.snap.angle_step_degrees;
        s.object_snap = self.state.snapping.enabled;
        s.set_snap_kinds(self.state.snapping.kinds);
        s.snap_tolerance = self.state.snapping.tolerance;
        s.snap_visible_only = self.state.snapping.visible_only;
        for (index, pane) in self.state.panes.iter().enumerate() {
            let mut view = ViewSettings::new(pane.view.kind);
            view.mode = pane.mode;
            view.section = pane.section as f32;
            s.views[index] = view;
        }
    }

    /// The settings as they would be saved now.
    pub fn settings_json(&mut self) -> String {
        self.collect_settings();
        self.settings.to_json()
    }

    /// The file being edited, if it came from one.
    pub fn file(&self) -> Option<&Path> {
        self.session.file()
    }

    /// Whether a file is loading in the background.
    pub fn is_loading(&self) -> bool {
        self.session.is_loading()
    }

    // ----- files ----------------------------------------------------------------------

    /// Starts loading a scene file in the background; the window stays responsive and
    /// the status bar shows progress.
    pub fn open(&mut self, path: PathBuf) {
        self.session.open(path);
    }

    fn poll_load(&mut self, ctx: &egui::Context) {
        match self
            .session
            .poll(&mut self.state, &mut self.settings.recent)
        {
            Polled::Idle | Polled::Failed => {}
            Polled::Loading(_) => ctx.request_repaint_after(Duration::from_millis(50)),
            Polled::Replaced(edges) => {
                if let Some(render_state) = &self.render_state
                    && let Some(resources) = render_state
                        .renderer
                        .write()
                        .callback_resources
                        .get_mut::<ViewResources>()
                {
                    resources.set_pending_edges(edges);
                }
                self.draw_cache = None;
            }
        }
    }

    fn open_dialog(&mut self) {
        let mut dialog = rfd::FileDialog::new()
            .add_filter(
                "Meshes and scenes",
                &["obj", "glb", "gltf", "stl", "STL", "ply", "PLY"],
            )
            .add_filter("Wavefront OBJ", &["obj"])
            .add_filter("glTF", &["glb", "gltf"])
            // Both cases: some dialogs match patterns case-sensitively, and CAD programs
            // often write `.STL`.
            .add_filter("STL", &["stl", "STL"])
            .add_filter("PLY", &["ply", "PLY"]);
        if let Some(dir) = self.session.file().and_then(Path::parent) {
            dialog = dialog.set_directory(dir);
        }
        if let Some(path) = dialog.pick_file() {
            self.open(path);
        }
    }

    /// Saves to the open file (a .glb or .gltf); other files and the default scene ask
    /// for a name first.
    pub fn save(&mut self) {
        if let SaveOutcome::NeedsName(suggested) = self
            .session
            .save(&mut self.state, &mut self.settings.recent)
        {
            self.save_as_dialog(&suggested);
        }
    }

    fn save_as_dialog(&mut self, suggested: &Path) {
        let mut dialog = rfd::FileDialog::new()
            .add_filter("glTF binary", &["glb"])
            .add_filter("glTF", &["gltf"]);
        if let Some(name) = suggested.file_name().and_then(|n| n.to_str()) {
            dialog = dialog.set_file_name(name);
        }
        if let Some(dir) = suggested.parent().filter(|d| !d.as_os_str().is_empty()) {
            dialog = dialog.set_directory(dir);
        }
        if let Some(path) = dialog.save_file() {
            self.save_as(&path);
        }
    }

    /// Saves under a new name (replacing a file there) and continues editing that file.
    pub fn save_as(&mut self, path: &Path) {
        self.session
            .save_as(&mut self.state, &mut self.settings.recent, path);
    }

    fn export_dialog(&mut self, space: ObjSpace) {
        let name = self.session.suggested_export_path();
        let mut dialog = rfd::FileDialog::new();
        for (label, extensions) in riss_editor::files::EXPORT_FORMATS {
            dialog = dialog.add_filter(*label, extensions);
        }
        if let Some(n) = name.file_name().and_then(|n| n.to_str()) {
            dialog = dialog.set_file_name(n);
        }
        if let Some(path) = dialog.save_file() {
            self.export(&riss_editor::files::export_path(&path), space);
        }
    }

    /// Exports the scene as OBJ, STL or PLY by the extension (world or local coordinates).
    pub fn export(&mut self, path: &Path, space: ObjSpace) {
        self.session.export(&mut self.state, path, space);
    }

    // ----- frame ------------------------------------------------------------------------

    fn keyboard(&mut self, ctx: &egui::Context) {
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let events = ctx.input(|i| i.events.clone());
        for event in events {
            // Coordinates typed during a move (`x,y,z`, `@dx,dy,dz`) need the characters
            // that are no key of their own.
            if let egui::Event::Text(text) = &event {
                for c in text.chars().filter(|c| matches!(c, ',' | '@')) {
                    self.state.type_text(c);
                }
                continue;
            }
            let egui::Event::Key {
                key,
                pressed: true,
                modifiers,
                ..
            } = event
            else {
                continue;
            };
            let m = Modifiers {
                shift: modifiers.shift,
                ctrl: modifiers.command,
                alt: modifiers.alt,
            };
            let Some(k) = map_key(key) else {
                continue;
            };
            // The window's own actions come first, even while a transform runs.
            match action_for(k, m) {
                Some(Action::Open) => self.open_dialog(),
                Some(Action::SaveAs) => {
                    let suggested = self.session.suggested_save_path();
                    self.save_as_dialog(&suggested);
                }
                Some(Action::Save) => self.save(),
                Some(Action::Quit) => ctx.send_viewport_cmd(egui::ViewportCommand::Close),
                _ => {
                    self.state.key(k, m, None);
                }
            }
        }
        if ctx.input(|i| i.key_pressed(egui::Key::Tab)) {
            // Tab is the mode switch here, not focus navigation: cancel the move egui
            // planned for this pass, or the first widget takes the focus and every
            // shortcut after it goes to that widget.
            ctx.memory_mut(|m| {
                if let Some(id) = m.focused() {
                    m.surrender_focus(id);
                }
                m.move_focus(egui::FocusDirection::None);
            });
        }
    }

    fn dropped_files(&mut self, ctx: &egui::Context) {
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .collect()
        });
        if let Some(path) = dropped.into_iter().next() {
            self.open(path);
        }
    }

    /// The draw list of the editor's current revision, with that revision.
    fn draw_list(&mut self) -> Option<(u64, Arc<DrawList>)> {
        let render_state = self.render_state.as_ref()?;
        if self.gpu_error.is_some() {
            return None;
        }
        let revision = self.state.revision();
        if let Some((r, list)) = &self.draw_cache
            && *r == revision
        {
            return Some((revision, list.clone()));
        }
        let mut renderer = render_state.renderer.write();
        let resources = renderer.callback_resources.get_mut::<ViewResources>()?;
        if let Some(e) = resources.last_error.take() {
            self.state
                .message(MessageLevel::Error, format!("Drawing failed: {e}"));
        }
        if let Err(e) = resources.sync_scene(&self.state.doc.scene, self.state.scene_generation()) {
            self.gpu_error = Some(format!("Cannot upload the meshes: {e}"));
            return None;
        }
        let triangle_mode = self.state.mode == SelectionMode::Triangles;
        let hovered = self
            .state
            .hover
            .as_ref()
            .and_then(|h| h.triangle)
            .filter(|_| triangle_mode);
        let highlights = Highlights {
            selected_nodes: &self.state.doc.selected,
            triangles: (self.state.mode == SelectionMode::Triangles)
                .then_some(&self.state.doc.triangles),
            hovered,
            picked_point: self.state.pick.as_ref().map(|p| p.point_in_world),
        };
        let list = Arc::new(build_draw_list(
            &self.state.doc.scene,
            resources.gpu_scene(),
            &highlights,
        ));
        self.draw_cache = Some((revision, list.clone()));
        Some((revision, list))
    }

    fn update_title(&mut self, ctx: &egui::Context) {
        let title = self.session.title(&self.state);
        if title != self.title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.title = title;
        }
    }
}

/// The editor's key for a window key.
pub fn map_key(key: egui::Key) -> Option<Key> {
    use egui::Key as K;
    let name = key.name();
    Some(match key {
        K::Num0
        | K::Num1
        | K::Num2
        | K::Num3
        | K::Num4
        | K::Num5
        | K::Num6
        | K::Num7
        | K::Num8
        | K::Num9 => Key::Digit(name.bytes().next()? - b'0'),
        K::Period => Key::Period,
        K::Minus => Key::Minus,
        K::Plus | K::Equals => Key::Plus,
        K::Tab => Key::Tab,
        K::Enter => Key::Enter,
        K::Escape => Key::Escape,
        K::Backspace => Key::Backspace,
        K::Delete => Key::Delete,
        K::Home => Key::Home,
        K::Space => Key::Space,
        _ if name.len() == 1 && name.as_bytes()[0].is_ascii_alphabetic() => {
            Key::Letter(char::from(name.as_bytes()[0].to_ascii_lowercase()))
        }
        _ => return None,
    })
}

impl eframe::App for RissApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.poll_load(&ctx);
        self.dropped_files(&ctx);
        self.keyboard(&ctx);
        egui::Panel::top("riss menu").show(ui, |ui| self.menu_bar(ui));
        egui::Panel::bottom("riss status").show(ui, |ui| self.status_bar(ui));
        egui::Panel::right("riss panels")
            .resizable(true)
            .default_size(400.0)
            .show(ui, |ui| {
                // Both ways: wide values scroll instead of widening the panel (and
                // shifting the views) whenever the selection changes.
                egui::ScrollArea::both()
                    .id_salt("panels scroll")
                    .auto_shrink([false, false])
                    .show(ui, |ui| {
                        egui::CollapsingHeader::new("Outliner")
                            .default_open(true)
                            .show(ui, |ui| {
                                panels::outliner(ui, &mut self.state, &mut self.outliner);
                            });
                        // The inspector before the properties: what was picked is what
                        // a click asks about, and it stays in sight.
                        egui::CollapsingHeader::new("Pick inspector")
                            .default_open(true)
                            .show(ui, |ui| {
                                panels::inspector(ui, &mut self.state);
                            });
                        egui::CollapsingHeader::new("Properties")
                            .default_open(true)
                            .show(ui, |ui| {
                                panels::properties(ui, &mut self.state);
                            });
                    });
            });
        let list = self.draw_list();
        let gpu_error = self.gpu_error.clone();
        egui::CentralPanel::default()
            .frame(egui::Frame::NONE)
            .show(ui, |ui| {
                viewports::show(
                    ui,
                    &mut self.state,
                    &mut self.area,
                    list.clone(),
                    gpu_error.as_deref(),
                );
            });
        // A click in one pane changed the editor after the list was built: the panes drew
        // the frame's list; draw once more with the new one.
        if list.is_some_and(|(revision, _)| revision != self.state.revision()) {
            ctx.request_repaint();
        }
        self.toasts(&ctx);
        self.dialogs(&ctx);
        self.guard_close(&ctx);
        self.session.autosave_tick(&self.state);
        self.update_title(&ctx);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        storage.set_string(SETTINGS_KEY, self.settings_json());
    }

    fn on_exit(&mut self) {
        self.session.flush();
    }
}

/// Opens the editor window and runs until it closes.
pub fn run(startup: Startup) -> Result<(), eframe::Error> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("riss")
            .with_inner_size([1400.0, 900.0])
            .with_min_inner_size([640.0, 400.0])
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: egui_wgpu::WgpuConfiguration {
            wgpu_setup: crate::ui::gpu::wgpu_setup(),
            ..Default::default()
        },
        persist_window: true,
        ..Default::default()
    };
    eframe::run_native(
        "riss",
        options,
        Box::new(move |cc| Ok(Box::new(RissApp::new(cc, startup)))),
    )
}
