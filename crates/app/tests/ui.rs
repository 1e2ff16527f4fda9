//! UI tests of the editor window with egui_kittest: the whole eframe app (menus, panels,
//! the four views drawn by riss-render inside egui paint callbacks) driven by simulated
//! mouse and keyboard input, queried through its AccessKit tree and rendered with wgpu.
//!
//! The views need a Vulkan adapter with the features riss-render asks for; here and in
//! CI that is lavapipe (mesa-vulkan-drivers), which renders without a display.
//!
//! Each app gets a temporary folder for the untitled scene's recovery file, so that the
//! tests neither read nor overwrite the user's autosave.
//!
//! Snapshots: the tests that render the window compare it with the committed image
//! `tests/snapshots/NAME.png`, within a tolerance (lavapipe is deterministic on one
//! machine; drivers and font rasterisers differ slightly elsewhere). A mismatch writes the
//! image and a difference image to `target/ui-snapshots/`. `UPDATE_SNAPSHOTS=1` rewrites
//! the committed images; look at every rewritten one before committing it.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use riss::ui::viewports::HEADER_HEIGHT;
use riss::ui::{RissApp, Startup, panels};
use riss_editor::state::{DragTool, EditorState, SelectionMode};
use riss_scene::NodeId;

/// The window size of the full-app tests (points; one pixel per point).
const WINDOW: egui::Vec2 = egui::vec2(1400.0, 900.0);

/// The whole editor with the default scene, rendering with riss's wgpu setup.
fn app(untitled_folder: &Path) -> Harness<'static, RissApp> {
    let folder = untitled_folder.to_path_buf();
    Harness::builder()
        .with_size(WINDOW)
        .wgpu_setup(riss::ui::gpu::wgpu_setup())
        .build_eframe(move |cc| RissApp::with_untitled_folder(cc, Startup::DefaultScene, folder))
}

fn node_named(state: &EditorState, name: &str) -> NodeId {
    state
        .doc
        .scene
        .nodes()
        .find(|(_, n)| n.name() == name)
        .map(|(id, _)| id)
        .unwrap_or_else(|| panic!("no node named {name:?}"))
}

fn has_node_named(state: &EditorState, name: &str) -> bool {
    state.doc.scene.nodes().any(|(_, n)| n.name() == name)
}

/// The rects of the widgets (not plain labels) named `label`, or described so (the
/// rotation fields are named by their suffix, "°"), top to bottom, left to right.
fn widget_rects<S>(harness: &Harness<'_, S>, label: &str) -> Vec<egui::Rect> {
    let mut rects: Vec<egui::Rect> = harness
        .query_all_by(|n| {
            n.role() != Role::Label
                && (n.label().as_deref() == Some(label)
                    || n.description().as_deref() == Some(label))
        })
        .map(|n| n.rect())
        .collect();
    rects.sort_by(|a, b| {
        (a.top(), a.left())
            .partial_cmp(&(b.top(), b.left()))
            .unwrap()
    });
    rects
}

/// The one widget (not a plain label) named `label`.
fn widget_rect<S>(harness: &Harness<'_, S>, label: &str) -> egui::Rect {
    let rects = widget_rects(harness, label);
    assert_eq!(rects.len(), 1, "widgets named {label:?}: {rects:?}");
    rects[0]
}

/// The outliner's visibility checkbox in the row of the node button named `name`.
fn eye_rect<S>(harness: &Harness<'_, S>, name: &str) -> egui::Rect {
    let row = widget_rect(harness, name);
    ["Shown: click to hide", "Hidden: click to show"]
        .into_iter()
        .flat_map(|label| widget_rects(harness, label))
        .filter(|r| r.right() <= row.left())
        .min_by(|a, b| {
            (a.center().y - row.center().y)
                .abs()
                .total_cmp(&(b.center().y - row.center().y).abs())
        })
        .unwrap_or_else(|| panic!("no visibility checkbox beside {name:?}"))
}

/// Whether a plain label (not a widget) with exactly this text is shown.
fn shows_label<S>(harness: &Harness<'_, S>, text: &str) -> bool {
    harness
        .query_by(|n| n.role() == Role::Label && n.value().as_deref() == Some(text))
        .is_some()
}

/// The status bar's text (the label that starts with the selection mode).
fn status_text(harness: &Harness<'_, RissApp>) -> String {
    harness
        .query_all_by(|n| n.role() == Role::Label)
        .filter_map(|n| n.value())
        .find(|v| v.starts_with("Objects") || v.starts_with("Triangles"))
        .unwrap_or_default()
}

/// The four panes' view rects (below their headers): each header starts 4 points left of
/// its view-kind combo box and is centred on it; the view's size is what the pane told
/// the editor.
fn view_rects(harness: &Harness<'_, RissApp>) -> [egui::Rect; 4] {
    let mut combos: Vec<egui::Rect> = harness
        .query_all_by_role_and_label(Role::ComboBox, "View")
        .map(|n| n.rect())
        .collect();
    assert_eq!(combos.len(), 4, "view-kind combo boxes: {combos:?}");
    combos.sort_by(|a, b| {
        (a.top(), a.left())
            .partial_cmp(&(b.top(), b.left()))
            .unwrap()
    });
    let state = &harness.state().state;
    std::array::from_fn(|i| {
        let combo = combos[i];
        let min = egui::pos2(
            combo.left() - 4.0,
            combo.center().y - HEADER_HEIGHT / 2.0 + HEADER_HEIGHT,
        );
        let size = state.panes[i].size;
        egui::Rect::from_min_size(min, egui::vec2(size.x as f32, size.y as f32))
    })
}

fn pointer_button(harness: &Harness<'_, RissApp>, pos: egui::Pos2, pressed: bool) {
    harness.event(egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    });
}

/// A left click at `pos` that leaves the pointer there (so that the views keep their
/// hover).
fn click_at(harness: &mut Harness<'_, RissApp>, pos: egui::Pos2) {
    harness.hover_at(pos);
    pointer_button(harness, pos, true);
    pointer_button(harness, pos, false);
    harness.run();
}

/// Two clicks at `pos`, each pressed and released within one frame, one frame apart
/// (a frame is a quarter of a second in the harness, within egui's double-click time).
fn double_click_at(harness: &mut Harness<'_, RissApp>, pos: egui::Pos2) {
    harness.hover_at(pos);
    harness.step();
    for _ in 0..2 {
        for pressed in [true, false] {
            harness.input_mut().events.push(egui::Event::PointerButton {
                pos,
                button: egui::PointerButton::Primary,
                pressed,
                modifiers: egui::Modifiers::NONE,
            });
        }
        harness.step();
    }
    harness.run();
}

fn wait_for(what: &str, mut done: impl FnMut() -> bool) {
    let deadline = Instant::now() + Duration::from_secs(20);
    while !done() {
        assert!(Instant::now() < deadline, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn outliner_selects_renames_hides_and_undoes() {
    let folder = tempfile::tempdir().unwrap();
    let recovery = folder.path().join(".untitled.recovery.glb");
    let mut harness = app(folder.path());

    // The default scene's tree, expanded.
    for name in [
        "assembly",
        "base_plate",
        "column",
        "shoulder",
        "arm",
        "gripper",
    ] {
        widget_rect(&harness, name);
    }
    assert!(shows_label(
        &harness,
        "Select a node to see its properties."
    ));
    assert!(shows_label(&harness, "default scene"));

    // Click selects; the properties panel shows the node's path and local transform.
    let arm = node_named(&harness.state().state, "arm");
    let path = harness.state().state.doc.scene.path(arm).unwrap();
    harness.get_by_label("arm").click();
    harness.run();
    assert_eq!(harness.state().state.doc.selected, vec![arm]);
    assert!(shows_label(&harness, &path), "the path {path:?} is shown");
    // Local transform grid and world transform grid.
    assert_eq!(harness.query_all_by_label("Translation").count(), 2);
    for label in [
        "Translation X",
        "Translation Y",
        "Translation Z",
        "Rotation Z",
        "Scale Y",
    ] {
        widget_rect(&harness, label);
    }
    assert!(status_text(&harness).contains("1 selected"));

    // Double-click renames: select the text, type, Enter.
    let row = widget_rect(&harness, "arm");
    double_click_at(&mut harness, row.center());
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    harness.event(egui::Event::Text("lever".to_owned()));
    harness.key_press(egui::Key::Enter);
    harness.run();
    let state = &harness.state().state;
    assert_eq!(state.doc.scene.node(arm).unwrap().name(), "lever");
    assert!(!has_node_named(state, "arm"));
    assert_eq!(state.history.undo_label(), Some("Rename"));
    widget_rect(&harness, "lever");
    assert!(widget_rects(&harness, "arm").is_empty());
    assert!(shows_label(&harness, "default scene (modified)"));

    // The edit reached the autosave, in the folder the app was given.
    wait_for("the recovery file", || recovery.exists());

    // The eye hides the node (one undo step) ...
    let eye = eye_rect(&harness, "lever");
    click_at(&mut harness, eye.center());
    let node = harness.state().state.doc.scene.node(arm).unwrap();
    assert!(!node.visible());
    assert_eq!(harness.state().state.history.undo_label(), Some("Hide"));
    assert!(
        widget_rects(&harness, "Hidden: click to show")
            .iter()
            .any(|r| (r.center().y - eye.center().y).abs() < 1.0),
        "the lever's checkbox says it is hidden"
    );

    // ... and Ctrl+Z, a key press in the window, shows it again; once more undoes the
    // rename.
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    harness.run();
    assert!(harness.state().state.doc.scene.node(arm).unwrap().visible());
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    harness.run();
    assert_eq!(
        harness.state().state.doc.scene.node(arm).unwrap().name(),
        "arm"
    );
    widget_rect(&harness, "arm");

    // Ctrl+Shift+Z redoes.
    harness.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    harness.run();
    assert_eq!(
        harness.state().state.doc.scene.node(arm).unwrap().name(),
        "lever"
    );
}

/// The properties panel on its own (no window, no GPU): a drag on a translation field
/// and a typed value each change the local transform as one undo step.
#[test]
fn properties_edits_translation_as_one_undo_step() {
    let scene = riss_editor::files::load_scene(&riss_editor::files::SceneSource::Default)
        .unwrap()
        .scene;
    let mut state = EditorState::new(scene);
    let arm = node_named(&state, "arm");
    state.set_selection(vec![arm]);
    let mut harness = Harness::builder()
        .with_size(egui::vec2(420.0, 600.0))
        .build_ui_state(
            |ui, state: &mut EditorState| panels::properties(ui, state),
            state,
        );
    let local =
        |h: &Harness<'_, EditorState>| *h.state().doc.scene.node(arm).unwrap().local_transform();
    let before = local(&harness);
    assert_eq!(harness.state().history.undo_label(), Some("Select"));

    // Drag "Translation X" to the right in several moves: one step.
    let field = widget_rect(&harness, "Translation X");
    let start = field.center();
    harness.drag_at(start);
    for i in 1..=5 {
        harness.hover_at(start + egui::vec2(10.0 * i as f32, 0.0));
    }
    harness.drop_at(start + egui::vec2(50.0, 0.0));
    harness.run();
    let dragged = local(&harness);
    assert!(
        dragged.translation.x > before.translation.x + 0.2,
        "{} -> {}",
        before.translation.x,
        dragged.translation.x
    );
    assert_eq!(dragged.translation.y, before.translation.y);
    assert_eq!(dragged.translation.z, before.translation.z);
    assert_eq!(dragged.rotation, before.rotation);
    assert_eq!(dragged.scale, before.scale);
    assert_eq!(harness.state().history.undo_label(), Some("Edit transform"));
    harness.state_mut().undo();
    harness.run();
    assert_eq!(local(&harness), before, "one undo restores the whole drag");
    assert_eq!(harness.state().history.undo_label(), Some("Select"));

    // Click "Translation Y", type a value, Enter: one step.
    harness.get_by_label("Translation Y").click();
    harness.run();
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    harness.event(egui::Event::Text("2.5".to_owned()));
    harness.key_press(egui::Key::Enter);
    harness.run();
    let typed = local(&harness);
    assert_eq!(typed.translation.y, 2.5);
    assert_eq!(typed.translation.x, before.translation.x);
    assert_eq!(harness.state().history.undo_label(), Some("Edit transform"));
    harness.state_mut().undo();
    harness.run();
    assert_eq!(local(&harness), before);

    // Reset transform: identity, undoable.
    harness.get_by_label("Reset transform").click();
    harness.run();
    assert_eq!(local(&harness), riss_scene::Transform::IDENTITY);
    harness.state_mut().undo();
    harness.run();
    assert_eq!(local(&harness), before);
}

fn snapshot_dir() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target"),
        PathBuf::from,
    );
    target.join("ui-snapshots")
}

/// A rendered window: RGBA rows, one pixel per point.
struct Pixels {
    width: u32,
    height: u32,
    rgba: Vec<u8>,
}

impl Pixels {
    fn get(&self, x: u32, y: u32) -> [u8; 4] {
        let i = 4 * (y as usize * self.width as usize + x as usize);
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }

    /// The pixel coordinates inside `rect`.
    fn coords(&self, rect: egui::Rect) -> impl Iterator<Item = (u32, u32)> + use<> {
        let (x0, y0) = (rect.left().ceil() as u32, rect.top().ceil() as u32);
        let x1 = (rect.right().floor() as u32).min(self.width);
        let y1 = (rect.bottom().floor() as u32).min(self.height);
        (y0..y1).flat_map(move |y| (x0..x1).map(move |x| (x, y)))
    }
}

/// A pixel counts as changed when a channel differs by more than this.
const SNAPSHOT_CHANNEL_TOLERANCE: u8 = 24;
/// A snapshot matches when at most this fraction of its pixels changed (text that
/// rasterises a little differently, a timing in a message).
const SNAPSHOT_CHANGED_FRACTION: f64 = 0.005;

/// The committed snapshot `name`.
fn committed_snapshot(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/snapshots")
        .join(format!("{name}.png"))
}

/// How `actual` differs from `expected`: the changed pixels and an image that shows
/// them in red over a faded `expected`.
fn snapshot_difference(
    expected: &image::RgbaImage,
    actual: &image::RgbaImage,
) -> (usize, image::RgbaImage) {
    let mut diff = image::RgbaImage::new(actual.width(), actual.height());
    let mut changed = 0;
    for (x, y, pixel) in actual.enumerate_pixels() {
        let before = expected.get_pixel(x, y);
        let differs = pixel
            .0
            .iter()
            .zip(before.0)
            .any(|(&a, b)| a.abs_diff(b) > SNAPSHOT_CHANNEL_TOLERANCE);
        changed += usize::from(differs);
        let faded = |c: u8| 128 + c / 2;
        diff.put_pixel(
            x,
            y,
            if differs {
                image::Rgba([255, 0, 0, 255])
            } else {
                image::Rgba([faded(before[0]), faded(before[1]), faded(before[2]), 255])
            },
        );
    }
    (changed, diff)
}

/// Renders the window with wgpu (the views' paint callbacks included) and compares it
/// with the committed snapshot `name` (see the module docs).
fn render(harness: &mut Harness<'_, RissApp>, name: &str) -> Pixels {
    let image = harness.render().expect("render the window");
    let committed = committed_snapshot(name);
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some_and(|v| v == "1") {
        std::fs::create_dir_all(committed.parent().unwrap()).unwrap();
        image.save(&committed).unwrap();
        eprintln!("wrote {}", committed.display());
    } else {
        let expected = image::open(&committed)
            .unwrap_or_else(|e| {
                panic!("{}: {e}; UPDATE_SNAPSHOTS=1 writes it", committed.display())
            })
            .into_rgba8();
        assert_eq!(
            expected.dimensions(),
            image.dimensions(),
            "{name}: the snapshot has another size"
        );
        let (changed, diff) = snapshot_difference(&expected, &image);
        let fraction = changed as f64 / (image.width() as f64 * image.height() as f64);
        if fraction > SNAPSHOT_CHANGED_FRACTION {
            let dir = snapshot_dir();
            std::fs::create_dir_all(&dir).unwrap();
            image.save(dir.join(format!("{name}.png"))).unwrap();
            diff.save(dir.join(format!("{name}.diff.png"))).unwrap();
            panic!(
                "{name}: {changed} pixels ({:.2} %) differ from {} (at most {:.2} % may); \
                 the image and its difference are in {}",
                fraction * 100.0,
                committed.display(),
                SNAPSHOT_CHANGED_FRACTION * 100.0,
                dir.display()
            );
        }
    }
    Pixels {
        width: image.width(),
        height: image.height(),
        rgba: image.into_raw(),
    }
}

/// The pixels of `rect` whose colour differs from the most common one there, as a
/// fraction of the rect.
fn non_background_fraction(image: &Pixels, rect: egui::Rect) -> f64 {
    let mut counts = std::collections::HashMap::<[u8; 4], usize>::new();
    for (x, y) in image.coords(rect) {
        *counts.entry(image.get(x, y)).or_default() += 1;
    }
    let total: usize = counts.values().sum();
    let background = counts.values().copied().max().unwrap_or(0);
    (total - background) as f64 / total.max(1) as f64
}

/// Pixels of `rect` that differ between two images.
fn changed_pixels(a: &Pixels, b: &Pixels, rect: egui::Rect) -> usize {
    a.coords(rect)
        .filter(|&(x, y)| a.get(x, y) != b.get(x, y))
        .count()
}

/// A pixel of `pane` (relative to its view) where the scene is hit: the centre if it
/// is, else the first on a coarse grid.
fn pixel_on_scene(state: &EditorState, pane: usize) -> glam::DVec2 {
    let size = state.panes[pane].size;
    let centre = size * 0.5;
    std::iter::once(centre)
        .chain(
            (1..10)
                .flat_map(|j| (1..10).map(move |i| size * glam::dvec2(i as f64, j as f64) / 10.0)),
        )
        .find(|p| !state.hits(pane, *p).is_empty())
        .expect("the scene is somewhere in the view")
}

#[test]
fn views_render_pick_and_status() {
    let folder = tempfile::tempdir().unwrap();
    let mut harness = app(folder.path());
    let views = view_rects(&harness);
    let kinds: Vec<_> = harness
        .state()
        .state
        .panes
        .iter()
        .map(|p| p.view.kind.name())
        .collect();
    assert_eq!(kinds, ["front", "side", "top", "persp"]);

    // The paint callbacks draw the scene into every pane (not just egui's overlays: the
    // view's name and the 3D cursor cover far less than this).
    let first = render(&mut harness, "default_scene");
    for (i, rect) in views.iter().enumerate() {
        let fraction = non_background_fraction(&first, *rect);
        assert!(
            fraction > 0.03,
            "pane {i} ({}) looks empty: {fraction}",
            kinds[i]
        );
    }
    harness.run();
    assert!(
        harness.query_by_label_contains("Drawing failed").is_none(),
        "no drawing error was reported"
    );

    // Hovering a view names it in the status bar.
    harness.hover_at(views[1].center());
    harness.run();
    assert!(
        status_text(&harness).contains("side: world"),
        "{}",
        status_text(&harness)
    );

    // A click on the scene in the top view picks: the inspector shows the point.
    let pixel = pixel_on_scene(&harness.state().state, 2);
    let pos = views[2].min + egui::vec2(pixel.x as f32, pixel.y as f32);
    assert!(harness.state().state.pick.is_none());
    assert!(shows_label(
        &harness,
        "Click a surface to inspect the picked point."
    ));
    click_at(&mut harness, pos);
    let state = &harness.state().state;
    let pick = state.pick.as_ref().expect("the click picked a point");
    assert_eq!(state.doc.selected, vec![pick.node], "and selected the node");
    let world_point = pick
        .lines(state.precision)
        .into_iter()
        .find(|(label, _)| *label == "world point")
        .expect("a world point line");
    for label in [
        "node",
        "triangle",
        "local point",
        "world point",
        "world normal",
        "distance",
    ] {
        assert!(shows_label(&harness, label), "inspector row {label:?}");
    }
    assert!(
        shows_label(&harness, &world_point.1),
        "the world point's value"
    );
    assert!(
        harness.query_all_by_label("Copy").count() >= 10,
        "a copy button per row"
    );
    let status = status_text(&harness);
    assert!(
        status.contains("top: world") && status.contains("1 selected"),
        "{status}"
    );

    // Copy all puts the report on the clipboard.
    harness.get_by_label("Copy all").click_accesskit();
    harness.step();
    let copied: Vec<String> = harness
        .output()
        .platform_output
        .commands
        .iter()
        .filter_map(|c| match c {
            egui::OutputCommand::CopyText(text) => Some(text.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(copied.len(), 1, "{copied:?}");
    assert!(
        copied[0].contains(&format!("world point\t{}", world_point.1)),
        "{copied:?}"
    );
    harness.run();

    // The views are drawn again when only the editor changed (no resize): deselecting
    // with Alt+A takes the highlight off.
    let picked = render(&mut harness, "picked");
    let views = view_rects(&harness);
    harness.key_press_modifiers(egui::Modifiers::ALT, egui::Key::A);
    harness.run();
    assert!(harness.state().state.doc.selected.is_empty());
    assert_eq!(view_rects(&harness), views, "same layout");
    let deselected = render(&mut harness, "deselected");
    assert!(
        changed_pixels(&picked, &deselected, views[0]) > 1000,
        "the front view shows the selection"
    );

    // Select the picked node again, for triangle mode.
    click_at(&mut harness, pos);
    assert_eq!(harness.state().state.doc.selected.len(), 1);

    // Tab toggles triangle mode (a node with a mesh is selected) and back: the first Tab
    // must not leave egui's keyboard focus on a widget.
    harness.key_press(egui::Key::Tab);
    harness.run();
    assert_eq!(harness.state().state.mode, SelectionMode::Triangles);
    assert!(status_text(&harness).starts_with("Triangles"));
    harness.key_press(egui::Key::Tab);
    harness.run();
    assert_eq!(harness.state().state.mode, SelectionMode::Objects);

    // The mode buttons.
    for (label, mode) in [
        ("Triangles", SelectionMode::Triangles),
        ("Objects", SelectionMode::Objects),
    ] {
        let button = widget_rect(&harness, label);
        click_at(&mut harness, button.center());
        assert_eq!(harness.state().state.mode, mode, "{label}");
    }

    // The drag tool buttons.
    for (label, tool) in [
        ("Move", DragTool::Move),
        ("Rotate", DragTool::Rotate),
        ("Scale", DragTool::Scale),
        ("Select", DragTool::Select),
    ] {
        let button = widget_rect(&harness, label);
        click_at(&mut harness, button.center());
        assert_eq!(harness.state().state.drag_tool, tool, "{label}");
    }

    // Maximise the front view and back. (The side panel widened for the selection's
    // properties, so the views are narrower than at the start.)
    let views = view_rects(&harness);
    let max = widget_rects(&harness, "Max");
    assert_eq!(max.len(), 4);
    click_at(&mut harness, max[0].center());
    assert_eq!(harness.state().state.maximised, Some(0));
    assert_eq!(
        harness
            .query_all_by_role_and_label(Role::ComboBox, "View")
            .count(),
        1
    );
    harness.get_by_label("Restore").click();
    harness.run();
    assert_eq!(harness.state().state.maximised, None);
    assert_eq!(view_rects(&harness), views);
}

/// What one run saves (layout, view settings, precision, recent files), the next restores.
#[test]
fn settings_persist_between_runs() {
    use riss_editor::ViewMode;
    use riss_editor::files::EditorSettings;
    use riss_editor::views::ViewKind;

    let folder = tempfile::tempdir().unwrap();
    let recent = folder.path().join("recent.obj");
    std::fs::write(&recent, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let mut first = app(folder.path());
    first.run();
    let state = &mut first.state_mut().state;
    state.set_view_kind(0, ViewKind::Back);
    state.set_render_mode(1, ViewMode::Wireframe);
    state.set_section(2, 0.25);
    state.toggle_maximised(3);
    state.precision = 7;
    state.set_linked_views(false);
    first.run();
    let mut settings_first = first.state_mut().settings_json();
    let mut restored = EditorSettings::from_json(&settings_first).unwrap();
    restored.recent.add(&recent);
    settings_first = restored.to_json();

    let untitled = folder.path().to_path_buf();
    let mut second = Harness::builder()
        .with_size(WINDOW)
        .wgpu_setup(riss::ui::gpu::wgpu_setup())
        .build_eframe(move |cc| {
            RissApp::with_settings(cc, Startup::DefaultScene, untitled, restored)
        });
    second.run();
    let app = second.state_mut();
    assert_eq!(app.state.panes[0].view.kind, ViewKind::Back);
    assert_eq!(app.state.panes[1].mode, ViewMode::Wireframe);
    assert_eq!(app.state.panes[2].section, 0.25);
    assert_eq!(app.state.maximised, Some(3));
    assert_eq!(app.state.precision, 7);
    assert!(!app.state.linked_views);
    assert_eq!(
        app.settings_json(),
        settings_first,
        "the second run saves what it restored"
    );
    // The recent file is in the File menu.
    second.get_by_label("File").click();
    second.run();
    second.get_by_label("Open recent").hover();
    second.run();
    assert!(
        second
            .query_by_label(&recent.canonicalize().unwrap().display().to_string())
            .is_some(),
        "the recent file is listed"
    );
}

/// Dragging an outliner row onto another reparents it (keeping its world placement), and
/// onto the area below the tree moves it to the top level; each is one undo step.
#[test]
fn outliner_drag_reparents() {
    let folder = tempfile::tempdir().unwrap();
    let mut harness = app(folder.path());
    harness.run();
    let bolt = node_named(&harness.state().state, "bolt_0");
    let column = node_named(&harness.state().state, "column");
    let world_before = harness
        .state()
        .state
        .doc
        .scene
        .node(bolt)
        .unwrap()
        .world_from_local();

    let from = widget_rect(&harness, "bolt_0").center();
    let to = widget_rect(&harness, "column").center();
    harness.drag_at(from);
    for i in 1..=8 {
        harness.hover_at(from.lerp(to, i as f32 / 8.0));
    }
    harness.drop_at(to);
    harness.run();
    let state = &harness.state().state;
    let node = state.doc.scene.node(bolt).unwrap();
    assert_eq!(node.parent(), Some(column), "bolt_0 moved under column");
    let world_after = node.world_from_local();
    assert!(
        (world_after.translation - world_before.translation).length() < 1e-9
            && (world_after.matrix3 - world_before.matrix3).abs_diff_eq(glam::DMat3::ZERO, 1e-9),
        "the world placement is kept"
    );
    assert_eq!(state.history.undo_label(), Some("Reparent"));

    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    harness.run();
    assert_ne!(
        harness.state().state.doc.scene.node(bolt).unwrap().parent(),
        Some(column),
        "undo puts it back"
    );
}

/// A left drag on empty space in a view draws a box and selects what lies inside; G, X,
/// a typed 1 and Enter then move the selection one unit along X.
#[test]
fn box_select_and_typed_move_in_a_view() {
    let folder = tempfile::tempdir().unwrap();
    let mut harness = app(folder.path());
    harness.run();
    let views = view_rects(&harness);
    // The top view (bottom left): a box over the whole pane selects every shown part.
    let top = views[2];
    let (a, b) = (
        top.min + egui::vec2(3.0, 3.0),
        top.max - egui::vec2(3.0, 3.0),
    );
    harness.drag_at(a);
    for i in 1..=6 {
        harness.hover_at(a.lerp(b, i as f32 / 6.0));
    }
    harness.drop_at(b);
    harness.run();
    let selected = harness.state().state.doc.selected.len();
    assert!(selected >= 10, "the box selected {selected} nodes");

    let root = harness.state().state.doc.scene.roots()[0];
    harness.state_mut().state.set_selection(vec![root]);
    let before = harness
        .state()
        .state
        .doc
        .scene
        .node(root)
        .unwrap()
        .world_from_local()
        .translation;
    harness.hover_at(top.center());
    harness.run();
    for key in [
        egui::Key::G,
        egui::Key::X,
        egui::Key::Num1,
        egui::Key::Enter,
    ] {
        harness.key_press(key);
        harness.run();
    }
    let after = harness
        .state()
        .state
        .doc
        .scene
        .node(root)
        .unwrap()
        .world_from_local()
        .translation;
    assert!(
        (after - before - glam::DVec3::X).length() < 1e-12,
        "{before} -> {after}"
    );
    assert_eq!(harness.state().state.history.undo_label(), Some("Move"));
    assert!(!harness.state().state.tool_active());
}

/// A file dropped on the window, as the window system hands it over.
#[derive(Debug)]
struct Dropped(PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &Path {
        &self.0
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

/// A grid of `n` x `n` quads (2 n² triangles) as OBJ text.
fn grid_obj(n: usize) -> String {
    let mut text = String::with_capacity(n * n * 40);
    for j in 0..=n {
        for i in 0..=n {
            text.push_str(&format!("v {i} 0 {j}\n"));
        }
    }
    let at = |i: usize, j: usize| j * (n + 1) + i + 1;
    for j in 0..n {
        for i in 0..n {
            text.push_str(&format!(
                "f {} {} {} {}\n",
                at(i, j),
                at(i, j + 1),
                at(i + 1, j + 1),
                at(i + 1, j)
            ));
        }
    }
    text
}

/// Dropping a large file opens it in the background: frames keep coming while it loads
/// (the window answers input), the status bar shows the load, and the scene is replaced
/// when it is done. A broken file gives a message in the window naming the file, and
/// the scene stays.
#[test]
fn dropped_files_load_in_the_background_and_errors_show_in_the_window() {
    let folder = tempfile::tempdir().unwrap();
    let big = folder.path().join("big_grid.obj");
    std::fs::write(&big, grid_obj(300)).unwrap();
    let mut harness = app(folder.path());
    harness.run();

    harness
        .input_mut()
        .dropped_files
        .push(std::sync::Arc::new(Dropped(big.clone())));
    harness.step();
    assert!(harness.state().is_loading(), "the drop started a load");
    let mut frames_while_loading = 0;
    let deadline = Instant::now() + Duration::from_secs(60);
    while harness.state().is_loading() {
        assert!(Instant::now() < deadline, "the load did not finish");
        // The UI keeps answering: a frame with the pointer over the outliner.
        harness.hover_at(egui::pos2(WINDOW.x - 100.0, 100.0));
        harness.step();
        frames_while_loading += 1;
    }
    harness.run();
    assert!(frames_while_loading >= 1);
    let app = harness.state();
    assert_eq!(app.file(), Some(big.as_path()));
    assert_eq!(
        app.state.doc.scene.stats().instanced_triangles,
        2 * 300 * 300
    );
    assert!(
        harness
            .query_all_by(|n| n.value().is_some_and(|v| v.contains("Opened"))
                || n.label().is_some_and(|l| l.contains("Opened")))
            .next()
            .is_some(),
        "an info message says the file opened"
    );

    let broken = folder.path().join("broken.obj");
    std::fs::write(&broken, "v 0 0 0\nv 1 0 0\nf 1 2 7\n").unwrap();
    harness
        .input_mut()
        .dropped_files
        .push(std::sync::Arc::new(Dropped(broken.clone())));
    harness.step();
    let deadline = Instant::now() + Duration::from_secs(20);
    while harness.state().is_loading() {
        assert!(Instant::now() < deadline, "the load did not finish");
        harness.step();
    }
    harness.run();
    assert!(
        harness
            .query_all_by(|n| {
                n.value()
                    .or_else(|| n.label())
                    .is_some_and(|t| t.contains("broken.obj"))
            })
            .next()
            .is_some(),
        "an error message names broken.obj"
    );
    assert_eq!(
        harness.state().file(),
        Some(big.as_path()),
        "the open scene stays"
    );
    assert_eq!(
        harness.state().state.doc.scene.stats().instanced_triangles,
        2 * 300 * 300
    );
}

/// The per-view settings change what the view draws: the section slider cuts the model
/// open, x-ray and wireframe redraw the pane, and a measure between two clicks shows its
/// distance in the inspector and as a line in the views. Writes
/// `target/ui-snapshots/sections-modes-measure.png`.
#[test]
fn sections_modes_and_measure_show_in_the_views() {
    use riss_editor::ViewMode;
    let folder = tempfile::tempdir().unwrap();
    let mut harness = app(folder.path());
    harness.run();
    let views = view_rects(&harness);
    let before = render(&mut harness, "before-sections");

    {
        let state = &mut harness.state_mut().state;
        state.set_section(0, 0.5);
        state.set_render_mode(1, ViewMode::XRay);
        state.set_render_mode(3, ViewMode::Wireframe);
    }
    harness.run();
    // Measure in the top view: M, then two clicks on the plate's corners.
    harness.hover_at(views[2].center());
    harness.run();
    harness.key_press(egui::Key::M);
    harness.run();
    assert!(harness.state().state.measuring);
    let plate = node_named(&harness.state().state, "base_plate");
    let plate_box = harness
        .state()
        .state
        .doc
        .scene
        .node(plate)
        .unwrap()
        .world_aabb();
    let state = &harness.state().state;
    let on_plate = |t: f64| {
        let p = plate_box.min.lerp(plate_box.max, t);
        let pixel = to_pixel(state, 2, glam::DVec3::new(p.x, plate_box.max.y, p.z));
        views[2].min + egui::vec2(pixel.x as f32, pixel.y as f32)
    };
    let (a, b) = (on_plate(0.2), on_plate(0.8));
    click_at(&mut harness, a);
    click_at(&mut harness, b);
    let distance = harness
        .state()
        .state
        .measure
        .distance()
        .expect("two measure points");
    assert!(distance > 0.1, "{distance}");
    let shown = riss_editor::inspect::format_scalar(distance, harness.state().state.precision);
    assert!(
        harness
            .query_all_by(|n| n.value().or_else(|| n.label()).is_some_and(|t| t == shown))
            .next()
            .is_some(),
        "the inspector shows the distance {shown}"
    );
    let after = render(&mut harness, "sections-modes-measure");
    for (pane, what) in [(0, "section"), (1, "x-ray"), (3, "wireframe")] {
        let changed = changed_pixels(&before, &after, views[pane]);
        let area = (views[pane].width() * views[pane].height()) as usize;
        assert!(
            changed * 50 > area,
            "{what}: only {changed} of {area} pixels changed in pane {pane}"
        );
    }
}

/// A pane pixel (relative to the view) of a world point.
fn to_pixel(state: &EditorState, pane: usize, world: glam::DVec3) -> glam::DVec2 {
    let p = &state.panes[pane];
    p.view
        .camera
        .project_to_pixel(world, &p.viewport())
        .unwrap()
        .truncate()
}

/// An autosave left by a session that did not end (newer than its file) is offered at
/// the next start: Recover brings the unsaved scene back, marked modified; Discard
/// removes the recovery file.
#[test]
fn an_autosave_from_a_crashed_session_is_offered_back() {
    let folder = tempfile::tempdir().unwrap();
    let recovery = folder.path().join(".untitled.recovery.glb");
    // What the crashed session had: the default scene with a renamed root.
    let mut scene = riss_editor::files::load_scene(&riss_editor::files::SceneSource::Default)
        .unwrap()
        .scene;
    let root = scene.roots()[0];
    scene.rename(root, "unsaved_work").unwrap();
    std::fs::write(
        &recovery,
        riss_scene::persist::gltf::to_glb(&scene).unwrap(),
    )
    .unwrap();

    let mut harness = app(folder.path());
    harness.run();
    assert!(
        harness.query_by_label("Recover").is_some(),
        "the recovery question is shown"
    );
    harness.get_by_label("Recover").click();
    harness.step();
    // The autosave loads in the background, as an open does.
    let deadline = Instant::now() + Duration::from_secs(20);
    while harness.state().is_loading() {
        assert!(Instant::now() < deadline, "the recovery did not finish");
        harness.step();
    }
    harness.run();
    let state = &harness.state().state;
    assert!(
        has_node_named(state, "unsaved_work"),
        "the unsaved scene is back"
    );
    assert!(state.is_dirty(), "recovered work is not saved yet");
    assert!(harness.query_by_label("Recover").is_none());

    // The next start offers it again (it is still newer than any file); Discard removes it.
    drop(harness);
    let mut harness = app(folder.path());
    harness.run();
    harness.get_by_label("Discard").click();
    harness.run();
    assert!(!recovery.exists(), "discarded");
    assert!(!has_node_named(&harness.state().state, "unsaved_work"));
}

/// A move started with G in one view keeps following the cursor when it crosses into
/// another view (in the first view's plane), and Esc puts everything back.
#[test]
fn a_key_started_move_follows_the_cursor_across_views() {
    let folder = tempfile::tempdir().unwrap();
    let mut harness = app(folder.path());
    harness.run();
    let views = view_rects(&harness);
    let root = harness.state().state.doc.scene.roots()[0];
    harness.state_mut().state.set_selection(vec![root]);
    let translation = |h: &Harness<'_, RissApp>| {
        h.state()
            .state
            .doc
            .scene
            .node(root)
            .unwrap()
            .local_transform()
            .translation
    };
    let before = translation(&harness);
    // Start in the top view (bottom left), then go up into the front view above it.
    harness.hover_at(views[2].center());
    harness.run();
    harness.key_press(egui::Key::G);
    harness.run();
    assert!(harness.state().state.tool_active());
    harness.hover_at(views[0].center());
    harness.run();
    let moved = translation(&harness);
    // Up on the screen in the top view is -Z.
    assert!(
        moved.z < before.z - 0.1 && (moved.y - before.y).abs() < 1e-12,
        "{before} -> {moved}"
    );
    harness.key_press(egui::Key::Escape);
    harness.run();
    assert_eq!(translation(&harness), before);
    assert!(!harness.state().state.tool_active());
}

/// A move with a base point picked on one part (B) and the cursor near another part's
/// vertex: the snap marker and its label show in the top view, the status bar names the
/// snap, and Enter carries the base point exactly onto the snapped vertex.
#[test]
fn a_snapped_move_shows_its_marker_and_lands_on_the_vertex() {
    let folder = tempfile::tempdir().unwrap();
    let mut harness = app(folder.path());
    harness.run();
    let views = view_rects(&harness);
    let state = &harness.state().state;
    let vertex_of = |name: &str| {
        let node = state.doc.scene.node(node_named(state, name)).unwrap();
        let mesh = state.doc.scene.mesh(node.mesh().unwrap()).unwrap();
        node.world_from_local()
            .transform_point3(mesh.triangle_vertices(0)[0])
    };
    // A bolt (on the plate) onto a vertex of the arm, which the bolt does not carry.
    let (base_guess, target_guess) = (vertex_of("bolt_0"), vertex_of("arm"));
    let plate = node_named(state, "bolt_0");
    let at = |world: glam::DVec3| {
        let p = to_pixel(state, 2, world);
        views[2].min + egui::vec2(p.x as f32 + 2.0, p.y as f32 - 1.0)
    };
    let (base_at, target_at) = (at(base_guess), at(target_guess));
    harness.state_mut().state.set_selection(vec![plate]);
    // Vertices only, as chosen in the Snap menu.
    harness.state_mut().state.snapping.kinds =
        [riss_scene::snap::SnapKind::Vertex].into_iter().collect();
    harness.hover_at(base_at);
    harness.run();
    harness.key_press(egui::Key::G);
    harness.run();
    harness.key_press(egui::Key::B);
    harness.run();
    let base = harness.state().state.base_point().expect("a base point");
    let plate_local = harness
        .state()
        .state
        .doc
        .scene
        .node(plate)
        .unwrap()
        .local_from_world()
        .unwrap()
        .transform_point3(base);
    for i in 1..=4 {
        harness.hover_at(base_at.lerp(target_at, i as f32 / 4.0));
        harness.run();
    }
    let marker = harness
        .state()
        .state
        .snap_marker()
        .cloned()
        .expect("a snap marker near the arm's vertex");
    assert_eq!(marker.pane, 2);
    assert!(
        status_text(&harness).contains("Snap vertex"),
        "{}",
        status_text(&harness)
    );
    render(&mut harness, "snapped-move");
    harness.key_press(egui::Key::Enter);
    harness.run();
    let moved = harness
        .state()
        .state
        .doc
        .scene
        .node(plate)
        .unwrap()
        .world_from_local()
        .transform_point3(plate_local);
    let size = harness
        .state()
        .state
        .doc
        .scene
        .visible_world_aabb()
        .size()
        .max_element();
    assert!(
        (moved - marker.snap.world).length() <= 1e-9 * size,
        "{moved} vs {}",
        marker.snap.world
    );
    assert_eq!(harness.state().state.history.undo_label(), Some("Move"));
}

/// File > Export drawing opens a window with a preview of the sheet, made on a worker
/// thread: the default scene's views drawn on white paper.
#[test]
fn export_drawing_previews_the_sheet() {
    let folder = tempfile::tempdir().unwrap();
    let mut harness = app(folder.path());
    harness.run();
    harness.get_by_label("File").click();
    harness.run();
    harness
        .get_by_label("Export drawing (SVG/PDF/DXF)…")
        .click();
    // The window repaints while the sheet is made: steps, not a settled run.
    harness.step();
    wait_for("the sheet's preview", || {
        harness.step();
        harness.query_by_label_contains("mm, scale").is_some()
            && harness.query_by_label_contains("updating").is_none()
    });
    harness.run();
    let image = harness.render().expect("render the window");
    let pixels = Pixels {
        width: image.width(),
        height: image.height(),
        rgba: image.into_raw(),
    };
    // The paper: the box of the white pixels.
    let everything = egui::Rect::from_min_size(
        egui::Pos2::ZERO,
        egui::vec2(pixels.width as f32, pixels.height as f32),
    );
    let mut paper = egui::Rect::NOTHING;
    let mut white = 0;
    for (x, y) in pixels.coords(everything) {
        if pixels.get(x, y)[..3] == [255, 255, 255] {
            paper.extend_with(egui::pos2(x as f32, y as f32));
            white += 1;
        }
    }
    assert!(white > 100_000, "no sheet is shown ({white} white pixels)");
    // Ink where the views lie: inside the border, left of the title block (bottom right).
    let views = egui::Rect::from_min_max(
        paper.lerp_inside(egui::vec2(0.1, 0.1)),
        paper.lerp_inside(egui::vec2(0.55, 0.9)),
    );
    let (mut ink, mut all) = (0, 0);
    for (x, y) in pixels.coords(views) {
        all += 1;
        if pixels.get(x, y)[..3].iter().all(|&c| c < 128) {
            ink += 1;
        }
    }
    assert!(
        ink as f64 > 0.005 * all as f64,
        "the preview shows no views: {ink} of {all} pixels inked"
    );
}
