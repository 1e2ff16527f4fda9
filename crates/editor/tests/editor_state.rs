//! The editor driven the way a user drives it, without a window: clicks and boxes in the
//! panes, keys, typed transform values, view navigation, section planes, outliner edits,
//! and a long random session that undoes and redoes exactly.

use glam::{DAffine3, DMat3, DQuat, DVec2, DVec3};
use riss_editor::EditorState;
use riss_editor::ViewMode;
use riss_editor::files::{SceneSource, load_scene};
use riss_editor::state::{Key, MessageLevel, Modifiers, SelectionMode};
use riss_editor::transform_tool::ToolKind;
use riss_editor::views::ViewKind;
use riss_math::DAabb;
use riss_scene::NodeId;
use riss_scene::selection::TriangleSelection;

/// The 2x2 layout: front, side (top row), top, perspective (bottom row).
const FRONT: usize = 0;
const SIDE: usize = 1;
const TOP: usize = 2;
const PERSP: usize = 3;
const PANE_SIZE: DVec2 = DVec2::new(800.0, 600.0);

const ALT: Modifiers = Modifiers::ALT;
const CTRL_SHIFT: Modifiers = Modifiers::CTRL_SHIFT;

/// The editor on the default scene, every pane laid out at 800 x 600, object snapping off
/// (these tests drive free and step-snapped moves; tests/snapping.rs has object snaps).
fn editor() -> EditorState {
    let scene = load_scene(&SceneSource::Default).unwrap().scene;
    let mut state = EditorState::new(scene);
    state.snapping.enabled = false;
    for pane in 0..4 {
        state.set_pane_size(pane, PANE_SIZE);
    }
    assert_eq!(state.panes[FRONT].view.kind, ViewKind::Front);
    assert_eq!(state.panes[SIDE].view.kind, ViewKind::Side);
    assert_eq!(state.panes[TOP].view.kind, ViewKind::Top);
    assert_eq!(state.panes[PERSP].view.kind, ViewKind::Perspective);
    state
}

/// The node with this name (names are unique in the default scene).
fn id(state: &EditorState, name: &str) -> NodeId {
    state
        .doc
        .scene
        .nodes()
        .find(|(_, n)| n.name() == name)
        .map(|(id, _)| id)
        .unwrap_or_else(|| panic!("no node {name:?}"))
}

fn world(state: &EditorState, node: NodeId) -> DAffine3 {
    state.doc.scene.node(node).unwrap().world_from_local()
}

fn world_box(state: &EditorState, node: NodeId) -> DAabb {
    state.doc.scene.node(node).unwrap().world_aabb()
}

/// A world point in a pane's pixels, with its window depth (0 near, 1 far).
fn to_window(state: &EditorState, pane: usize, point: DVec3) -> DVec3 {
    let p = &state.panes[pane];
    p.view
        .camera
        .project_to_pixel(point, &p.viewport())
        .unwrap()
}

/// Like [`to_window`], `None` where the point has no pixel (on the eye plane, or not
/// finite).
fn to_window_checked(state: &EditorState, pane: usize, point: DVec3) -> Option<DVec2> {
    let p = &state.panes[pane];
    p.view
        .camera
        .project_to_pixel(point, &p.viewport())
        .map(|w| w.truncate())
}

fn to_pixel(state: &EditorState, pane: usize, point: DVec3) -> DVec2 {
    to_window(state, pane, point).truncate()
}

/// The pixel of a node's world box centre in a pane.
fn centre_pixel(state: &EditorState, pane: usize, node: NodeId) -> DVec2 {
    to_pixel(state, pane, world_box(state, node).center())
}

/// The distinct nodes under a pixel, nearest first.
fn nodes_under(state: &EditorState, pane: usize, pixel: DVec2) -> Vec<NodeId> {
    let mut nodes = Vec::new();
    for hit in state.hits(pane, pixel) {
        if !nodes.contains(&hit.node) {
            nodes.push(hit.node);
        }
    }
    nodes
}

/// The pixel rectangle around a world box's projection, `margin` pixels larger.
fn screen_rect(state: &EditorState, pane: usize, b: &DAabb, margin: f64) -> (DVec2, DVec2) {
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for corner in b.corners() {
        let p = to_pixel(state, pane, corner);
        lo = lo.min(p);
        hi = hi.max(p);
    }
    (lo - margin, hi + margin)
}

/// A pixel of the top view that shows nothing (the frame leaves a margin around the
/// scene).
const EMPTY_PIXEL: DVec2 = DVec2::new(2.0, 2.0);

fn affine_diff(a: &DAffine3, b: &DAffine3) -> f64 {
    [
        a.matrix3.x_axis - b.matrix3.x_axis,
        a.matrix3.y_axis - b.matrix3.y_axis,
        a.matrix3.z_axis - b.matrix3.z_axis,
        a.translation - b.translation,
    ]
    .iter()
    .map(|d| d.abs().max_element())
    .fold(0.0, f64::max)
}

fn affine_close(a: &DAffine3, b: &DAffine3, eps: f64) -> bool {
    let d = affine_diff(a, b);
    if d > eps {
        eprintln!("affine difference {d:e} > {eps:e}");
    }
    d <= eps
}

/// T(pivot) * m * T(-pivot).
fn about(pivot: DVec3, m: DMat3) -> DAffine3 {
    DAffine3 {
        matrix3: m,
        translation: pivot - m * pivot,
    }
}

fn type_keys(state: &mut EditorState, pane: usize, keys: &[Key]) {
    for &key in keys {
        assert!(
            state.key(key, Modifiers::NONE, Some(pane)),
            "{key:?} was not used"
        );
    }
}

fn errors(state: &mut EditorState) -> Vec<String> {
    state
        .take_messages()
        .into_iter()
        .filter(|m| m.level == MessageLevel::Error)
        .map(|m| m.text)
        .collect()
}

// ----- picking and selection --------------------------------------------------------

#[test]
fn clicks_pick_cycle_add_toggle_and_clear() {
    let mut s = editor();
    let (shoulder, column, plate) = (id(&s, "shoulder"), id(&s, "column"), id(&s, "base_plate"));
    let bolts: Vec<NodeId> = (0..4).map(|i| id(&s, &format!("bolt_{i}"))).collect();

    // Straight down through the column's axis: the shoulder on top, then what lies below.
    let spot = centre_pixel(&s, TOP, column);
    let stack = nodes_under(&s, TOP, spot);
    assert_eq!(stack.first(), Some(&shoulder), "{stack:?}");
    assert!(
        stack.contains(&column) && stack.contains(&plate),
        "{stack:?}"
    );
    // Each click at the same spot selects the next one behind, wrapping around.
    for (k, &expected) in stack.iter().chain(stack.first()).enumerate() {
        s.click(TOP, spot, Modifiers::NONE);
        assert_eq!(s.doc.selected, vec![expected], "click {k} at the same spot");
        assert_eq!(s.pick.as_ref().map(|p| p.node), Some(expected));
    }
    s.click(TOP, spot, Modifiers::NONE);
    assert_eq!(s.doc.selected, vec![stack[1 % stack.len()]]);

    // Somewhere else starts at the nearest again; coming back too.
    // (The fourth bolt lies under the forearm.)
    let bolt_px: Vec<DVec2> = bolts[..3]
        .iter()
        .map(|&b| centre_pixel(&s, TOP, b))
        .collect();
    for (i, &px) in bolt_px.iter().enumerate() {
        assert_eq!(nodes_under(&s, TOP, px).first(), Some(&bolts[i]));
    }
    s.click(TOP, bolt_px[0], Modifiers::NONE);
    assert_eq!(s.doc.selected, vec![bolts[0]]);
    s.click(TOP, spot, Modifiers::NONE);
    assert_eq!(s.doc.selected, vec![shoulder]);

    // Shift adds (the last one is active); Shift on a selected one makes it active.
    s.click(TOP, bolt_px[0], Modifiers::SHIFT);
    s.click(TOP, bolt_px[1], Modifiers::SHIFT);
    assert_eq!(s.doc.selected, vec![shoulder, bolts[0], bolts[1]]);
    assert_eq!(s.active_node(), Some(bolts[1]));
    s.click(TOP, bolt_px[0], Modifiers::SHIFT);
    assert_eq!(s.doc.selected, vec![shoulder, bolts[1], bolts[0]]);
    // Ctrl toggles.
    s.click(TOP, bolt_px[1], Modifiers::CTRL);
    assert_eq!(s.doc.selected, vec![shoulder, bolts[0]]);
    s.click(TOP, bolt_px[2], Modifiers::CTRL);
    assert_eq!(s.doc.selected, vec![shoulder, bolts[0], bolts[2]]);
    // Empty space: Shift and Ctrl keep the selection, a plain click clears it.
    assert!(s.hits(TOP, EMPTY_PIXEL).is_empty());
    s.click(TOP, EMPTY_PIXEL, Modifiers::SHIFT);
    s.click(TOP, EMPTY_PIXEL, Modifiers::CTRL);
    assert_eq!(s.doc.selected, vec![shoulder, bolts[0], bolts[2]]);
    s.click(TOP, EMPTY_PIXEL, Modifiers::NONE);
    assert!(s.doc.selected.is_empty());
    // Selecting is undoable, one click a step.
    s.key(Key::Letter('z'), Modifiers::CTRL, Some(TOP));
    assert_eq!(s.doc.selected, vec![shoulder, bolts[0], bolts[2]]);
    s.key(Key::Letter('z'), Modifiers::CTRL, Some(TOP));
    assert_eq!(s.doc.selected, vec![shoulder, bolts[0]]);
    s.key(Key::Letter('y'), Modifiers::CTRL, Some(TOP));
    assert_eq!(s.doc.selected, vec![shoulder, bolts[0], bolts[2]]);
}

#[test]
fn clicking_the_same_pixel_in_another_pane_starts_at_the_nearest() {
    // Panes have their own pixels: the same coordinates in another view are another
    // spot, so a click there must not continue the first pane's cycle.
    let mut s = editor();
    let mut found = None;
    'search: for j in (20..580).step_by(7) {
        for i in (20..780).step_by(7) {
            let px = DVec2::new(f64::from(i), f64::from(j));
            let a = nodes_under(&s, FRONT, px);
            if a.len() >= 2 && a == nodes_under(&s, SIDE, px) {
                found = Some((px, a));
                break 'search;
            }
        }
    }
    let (px, stack) = found.expect("a pixel where front and side see the same stack");
    s.click(FRONT, px, Modifiers::NONE);
    assert_eq!(s.doc.selected, vec![stack[0]]);
    s.click(SIDE, px, Modifiers::NONE);
    assert_eq!(s.doc.selected, vec![stack[0]], "a new spot: the nearest");
    s.click(SIDE, px, Modifiers::NONE);
    assert_eq!(
        s.doc.selected,
        vec![stack[1]],
        "the same spot: the next behind"
    );
}

#[test]
fn box_select_inside_touching_add_toggle() {
    let mut s = editor();
    let plate = id(&s, "base_plate");
    let bolts: Vec<NodeId> = (0..4).map(|i| id(&s, &format!("bolt_{i}"))).collect();
    let (a, b) = screen_rect(&s, TOP, &world_box(&s, bolts[0]), 3.0);
    s.box_select(TOP, a, b, Modifiers::NONE);
    assert_eq!(
        s.doc.selected,
        vec![bolts[0]],
        "only what lies wholly inside"
    );
    let (c, d) = screen_rect(&s, TOP, &world_box(&s, bolts[1]), 3.0);
    // Dragged the other way round.
    s.box_select(TOP, d, c, Modifiers::SHIFT);
    assert_eq!(s.doc.selected, vec![bolts[0], bolts[1]]);
    s.box_select(TOP, a, b, Modifiers::CTRL);
    assert_eq!(s.doc.selected, vec![bolts[1]]);
    // Alt: touching, so the plate under the bolt too.
    s.box_select(TOP, a, b, ALT);
    assert_eq!(s.doc.selected, vec![plate, bolts[0]]);
    // The whole view: every shown node with a mesh (the hidden cover is left out).
    s.box_select(TOP, DVec2::ZERO, PANE_SIZE, Modifiers::NONE);
    let shown: Vec<NodeId> = s
        .doc
        .scene
        .depth_first()
        .into_iter()
        .map(|(id, _)| id)
        .filter(|&id| {
            let n = s.doc.scene.node(id).unwrap();
            n.effectively_visible() && n.mesh().is_some()
        })
        .collect();
    assert_eq!(shown.len(), 14);
    assert_eq!(s.doc.selected, shown);
    assert!(!s.doc.selected.contains(&id(&s, "service_cover")));
    // An empty box clears.
    s.box_select(TOP, EMPTY_PIXEL, EMPTY_PIXEL + 3.0, Modifiers::NONE);
    assert!(s.doc.selected.is_empty());
}

#[test]
fn pick_report_local_point_is_the_world_point_in_node_coordinates() {
    let mut s = editor();
    let mut checked = 0;
    for pane in [FRONT, SIDE, TOP, PERSP] {
        for name in [
            "arm",
            "forearm",
            "gripper",
            "finger_left",
            "elbow",
            "base_plate",
        ] {
            let node = id(&s, name);
            let px = centre_pixel(&s, pane, node);
            // A new spot each time (the far corner first), so no cycling.
            s.click(pane, EMPTY_PIXEL, Modifiers::NONE);
            s.pick = None;
            s.click(pane, px, Modifiers::NONE);
            let Some(report) = s.pick.clone() else {
                assert!(s.hits(pane, px).is_empty());
                continue;
            };
            assert_eq!(Some(report.node), s.active_node(), "{name} in pane {pane}");
            let n = s.doc.scene.node(report.node).unwrap();
            let local = n
                .local_from_world()
                .unwrap()
                .transform_point3(report.point_in_world);
            assert!(
                report.point_in_local.abs_diff_eq(local, 1e-9),
                "{name} in pane {pane}: {} vs {local}",
                report.point_in_local
            );
            assert!(report.distance > 0.0, "{name} in pane {pane}");
            let origin = report.ray_origin.unwrap();
            assert!(
                (report.point_in_world.distance(origin) - report.distance).abs() < 1e-9,
                "{name} in pane {pane}"
            );
            // The hit lies under the click and on the node.
            let back = to_pixel(&s, pane, report.point_in_world);
            assert!(back.distance(px) < 1e-6, "{name} in pane {pane}: {back}");
            let b = n.world_aabb();
            assert!(
                b.min.cmple(report.point_in_world + 1e-9).all()
                    && b.max.cmpge(report.point_in_world - 1e-9).all()
            );
            assert_eq!(report.node_path, s.doc.scene.path(report.node).unwrap());
            checked += 1;
        }
    }
    assert!(checked >= 20, "only {checked} picks hit");
}

// ----- triangle mode ----------------------------------------------------------------

#[test]
fn triangle_mode_selects_triangles_of_the_active_node() {
    let mut s = editor();
    let plate = id(&s, "base_plate");
    // Tab needs an active node with a mesh.
    assert!(s.key(Key::Tab, Modifiers::NONE, Some(TOP)));
    assert_eq!(s.mode, SelectionMode::Objects);
    let e = errors(&mut s);
    assert!(e.iter().any(|t| t.contains("Triangle mode")), "{e:?}");
    s.set_selection(vec![id(&s, "assembly")]);
    s.key(Key::Tab, Modifiers::NONE, Some(TOP));
    assert_eq!(s.mode, SelectionMode::Objects, "the assembly has no mesh");
    assert_eq!(errors(&mut s).len(), 1);

    // Select the plate with a click where nothing covers it.
    let on_plate = |s: &EditorState, x: f64, z: f64| to_pixel(s, TOP, DVec3::new(x, 0.2, z));
    let p1 = on_plate(&s, -0.9, 0.5);
    assert_eq!(nodes_under(&s, TOP, p1).first(), Some(&plate));
    s.click(TOP, p1, Modifiers::NONE);
    assert_eq!(s.active_node(), Some(plate));
    s.key(Key::Tab, Modifiers::NONE, Some(TOP));
    assert_eq!(s.mode, SelectionMode::Triangles);
    assert!(s.take_messages().is_empty());

    // A click selects the plate's triangle under the cursor (one of its top face).
    s.click(TOP, p1, Modifiers::NONE);
    assert_eq!(s.doc.triangles.count(), 1);
    let t1 = s.pick.as_ref().unwrap().triangle;
    assert!(s.doc.triangles.contains(plate, t1));
    assert_eq!(s.doc.selected, vec![plate], "node selection unchanged");
    // Shift adds: the other triangle of the top face is near the opposite corner.
    let mut t2 = None;
    for (x, z) in [(0.9, 0.5), (-0.9, -0.5)] {
        let p = on_plate(&s, x, z);
        s.click(TOP, p, Modifiers::SHIFT);
        let t = s.pick.as_ref().unwrap().triangle;
        if t != t1 {
            t2 = Some((t, p));
            break;
        }
    }
    let (t2, p2) = t2.expect("the top face has two triangles");
    assert_eq!(s.doc.triangles.count_in(plate), 2);
    assert!(s.doc.triangles.contains(plate, t1) && s.doc.triangles.contains(plate, t2));
    let two = s.doc.triangles.clone();
    // Ctrl toggles one off.
    s.click(TOP, p1, Modifiers::CTRL);
    assert!(!s.doc.triangles.contains(plate, t1));
    assert_eq!(s.doc.triangles.count_in(plate), 1);
    // Undo and redo of triangle selection.
    s.undo();
    assert_eq!(s.doc.triangles, two);
    s.redo();
    assert_eq!(s.doc.triangles.count_in(plate), 1);
    s.undo();
    // A plain click beside the plate clears its triangles.
    s.click(TOP, EMPTY_PIXEL, Modifiers::NONE);
    assert_eq!(s.doc.triangles.count(), 0);
    assert_eq!(
        s.doc.selected,
        vec![plate],
        "still in triangle mode on the plate"
    );
    s.undo();
    assert_eq!(s.doc.triangles, two);

    // A box over the whole plate in the top view: shaded, only triangles that can be
    // seen (not the bottom); x-ray, all of them.
    let (a, b) = screen_rect(&s, TOP, &world_box(&s, plate), 2.0);
    s.key(Key::Letter('a'), ALT, Some(TOP));
    assert_eq!(s.doc.triangles.count(), 0, "Alt+A deselects the triangles");
    s.box_select(TOP, a, b, Modifiers::NONE);
    let seen = s.doc.triangles.count_in(plate);
    assert!((1..12).contains(&seen), "{seen}");
    s.set_render_mode(TOP, ViewMode::XRay);
    s.box_select(TOP, a, b, Modifiers::NONE);
    let all = s.doc.triangles.count_in(plate);
    assert!(all > seen, "{all} vs {seen}");
    s.undo();
    assert_eq!(s.doc.triangles.count_in(plate), seen);
    s.undo();
    assert_eq!(s.doc.triangles.count(), 0);
    s.undo();
    assert_eq!(s.doc.triangles, two);
    // A small box (Shift) adds what it touches to the selection.
    s.set_render_mode(TOP, ViewMode::Shaded);
    s.deselect_all();
    assert_eq!(s.doc.triangles.count(), 0);
    s.box_select(TOP, p1 - 2.0, p1 + 2.0, Modifiers::NONE);
    assert_eq!(s.doc.triangles.count_in(plate), 1);
    assert!(s.doc.triangles.contains(plate, t1));
    // In x-ray (every triangle counts, seen or not), Shift adds what a small box
    // touches: the top triangle there and the bottom one below it.
    s.set_render_mode(TOP, ViewMode::XRay);
    s.box_select(TOP, p2 - 2.0, p2 + 2.0, Modifiers::SHIFT);
    assert!(s.doc.triangles.contains(plate, t1) && s.doc.triangles.contains(plate, t2));
    let chosen = s.doc.triangles.count_in(plate);
    assert!(chosen >= 3, "{chosen}");

    // Tab back to objects: clicks select nodes again.
    s.key(Key::Tab, Modifiers::NONE, Some(TOP));
    assert_eq!(s.mode, SelectionMode::Objects);
    let bolt = id(&s, "bolt_0");
    s.click(TOP, centre_pixel(&s, TOP, bolt), Modifiers::NONE);
    assert_eq!(s.doc.selected, vec![bolt]);
    assert_eq!(
        s.doc.triangles.count_in(plate),
        chosen,
        "triangles stay selected"
    );
}

// ----- transform tools --------------------------------------------------------------

#[test]
fn typed_move_moves_exactly_and_undoes_in_one_step() {
    let mut s = editor();
    let (arm, forearm) = (id(&s, "arm"), id(&s, "forearm"));
    s.set_selection(vec![arm]);
    let local = *s.doc.scene.node(arm).unwrap().local_transform();
    let (arm_world, forearm_world) = (world(&s, arm), world(&s, forearm));
    let others: Vec<_> = s
        .doc
        .scene
        .nodes()
        .filter(|&(n, _)| !s.doc.scene.is_ancestor_or_self(arm, n))
        .map(|(n, node)| (n, *node.local_transform()))
        .collect();
    let label = s.history.undo_label().map(str::to_owned);

    type_keys(
        &mut s,
        TOP,
        &[Key::Letter('g'), Key::Letter('x'), Key::Digit(2)],
    );
    assert!(s.tool_active());
    assert_eq!(s.tool_status().as_deref(), Some("Move X 2.000"));
    type_keys(&mut s, TOP, &[Key::Enter]);
    assert!(!s.tool_active());
    let moved = world(&s, arm);
    assert!(
        (moved.translation - arm_world.translation).abs_diff_eq(DVec3::new(2.0, 0.0, 0.0), 1e-12),
        "{} -> {}",
        arm_world.translation,
        moved.translation
    );
    assert!(moved.matrix3.abs_diff_eq(arm_world.matrix3, 1e-12));
    let child = world(&s, forearm);
    assert!(
        (child.translation - forearm_world.translation)
            .abs_diff_eq(DVec3::new(2.0, 0.0, 0.0), 1e-12)
    );
    for &(n, t) in &others {
        assert_eq!(*s.doc.scene.node(n).unwrap().local_transform(), t);
    }
    assert_eq!(s.history.undo_label(), Some("Move"));
    let after = *s.doc.scene.node(arm).unwrap().local_transform();

    // One undo step back, exactly; redo, exactly.
    s.key(Key::Letter('z'), Modifiers::CTRL, None);
    assert_eq!(*s.doc.scene.node(arm).unwrap().local_transform(), local);
    assert_eq!(world(&s, forearm), forearm_world);
    assert_eq!(s.history.undo_label().map(str::to_owned), label);
    s.key(Key::Letter('z'), CTRL_SHIFT, None);
    assert_eq!(*s.doc.scene.node(arm).unwrap().local_transform(), after);

    // Typed negative values, and a typed move in another view.
    s.undo();
    type_keys(
        &mut s,
        FRONT,
        &[
            Key::Letter('g'),
            Key::Letter('y'),
            Key::Minus,
            Key::Digit(1),
            Key::Period,
            Key::Digit(5),
            Key::Enter,
        ],
    );
    let down = world(&s, arm).translation - arm_world.translation;
    assert!(
        down.abs_diff_eq(DVec3::new(0.0, -1.5, 0.0), 1e-12),
        "{down}"
    );
    s.undo();
    assert_eq!(*s.doc.scene.node(arm).unwrap().local_transform(), local);
}

#[test]
fn escape_cancels_a_transform_exactly() {
    let mut s = editor();
    let gripper = id(&s, "gripper");
    s.set_selection(vec![gripper]);
    let label = s.history.undo_label().map(str::to_owned);
    let snapshot = Snapshot::of(&s);
    let start = world(&s, gripper);
    for (tool, axis) in [('g', 'y'), ('r', 'x'), ('s', 'z'), ('g', 'z')] {
        type_keys(
            &mut s,
            SIDE,
            &[Key::Letter(tool), Key::Letter(axis), Key::Digit(3)],
        );
        assert!(s.tool_active());
        assert_ne!(world(&s, gripper), start, "the tool shows its result live");
        // Cursor motion while typing changes nothing either.
        s.hover(SIDE, DVec2::new(123.0, 456.0));
        type_keys(&mut s, SIDE, &[Key::Escape]);
        assert!(!s.tool_active());
        assert_eq!(Snapshot::of(&s), snapshot, "{tool} {axis} cancelled");
        assert_eq!(world(&s, gripper), start);
        assert_eq!(s.history.undo_label().map(str::to_owned), label);
    }
    // An undo during a transform cancels it first and then undoes the last step.
    type_keys(&mut s, SIDE, &[Key::Letter('g'), Key::Digit(4)]);
    s.undo();
    assert!(!s.tool_active());
    assert!(s.doc.selected.is_empty());
    s.redo();
    assert_eq!(Snapshot::of(&s), snapshot);
}

#[test]
fn typed_rotate_and_scale_turn_and_grow_about_the_pivot() {
    let mut s = editor();
    // The arm turns about its pivot and carries its children (the forearm,
    // the wrist further down) along.
    let (arm, wrist) = (id(&s, "arm"), id(&s, "wrist"));
    s.set_selection(vec![arm]);
    let local = *s.doc.scene.node(arm).unwrap().local_transform();
    let (w0, wrist0) = (world(&s, arm), world(&s, wrist));
    let pivot = world_box(&s, arm).center();

    // R 9 0 in the top view: 90 degrees counter-clockwise as seen, about world +Y.
    type_keys(
        &mut s,
        TOP,
        &[Key::Letter('r'), Key::Digit(9), Key::Digit(0), Key::Enter],
    );
    let turn = about(
        pivot,
        DMat3::from_quat(DQuat::from_rotation_y(90f64.to_radians())),
    );
    assert!(affine_close(&world(&s, arm), &(turn * w0), 1e-9));
    assert!(affine_close(&world(&s, wrist), &(turn * wrist0), 1e-9));
    // A quarter turn maps the box onto a box: its centre stays at the pivot.
    assert!(world_box(&s, arm).center().abs_diff_eq(pivot, 1e-9));
    assert_eq!(s.history.undo_label(), Some("Rotate"));
    s.undo();
    assert_eq!(*s.doc.scene.node(arm).unwrap().local_transform(), local);

    // R Z 9 0 in the front view: about world Z.
    type_keys(
        &mut s,
        FRONT,
        &[
            Key::Letter('r'),
            Key::Letter('z'),
            Key::Digit(9),
            Key::Digit(0),
            Key::Enter,
        ],
    );
    let turn = about(
        pivot,
        DMat3::from_quat(DQuat::from_rotation_z(90f64.to_radians())),
    );
    assert!(affine_close(&world(&s, arm), &(turn * w0), 1e-9));
    s.undo();
    assert_eq!(*s.doc.scene.node(arm).unwrap().local_transform(), local);

    // S 2: twice the size about the pivot; the box doubles around its centre.
    let b0 = world_box(&s, arm);
    let wrist_box = world_box(&s, wrist);
    type_keys(
        &mut s,
        PERSP,
        &[Key::Letter('s'), Key::Digit(2), Key::Enter],
    );
    let grow = about(pivot, DMat3::from_diagonal(DVec3::splat(2.0)));
    assert!(affine_close(&world(&s, arm), &(grow * w0), 1e-9));
    let b = world_box(&s, arm);
    assert!(b.center().abs_diff_eq(b0.center(), 1e-9));
    assert!(b.size().abs_diff_eq(b0.size() * 2.0, 1e-9));
    let wb = world_box(&s, wrist);
    assert!(
        wb.center()
            .abs_diff_eq(pivot + (wrist_box.center() - pivot) * 2.0, 1e-9)
    );
    assert_eq!(s.history.undo_label(), Some("Scale"));
    s.undo();
    assert_eq!(*s.doc.scene.node(arm).unwrap().local_transform(), local);
    assert_eq!(world(&s, wrist), wrist0);
}

#[test]
fn snapping_while_dragging_gives_grid_multiples() {
    let mut s = editor();
    let arm = id(&s, "arm");
    s.set_selection(vec![arm]);
    let local = *s.doc.scene.node(arm).unwrap().local_transform();
    let t0 = world(&s, arm).translation;
    let start = centre_pixel(&s, TOP, arm);
    assert!(s.begin_tool(ToolKind::Move, TOP, start, true));
    assert!(s.tool_from_drag());
    let delta = |s: &EditorState| world(s, arm).translation - t0;
    let is_multiple = |x: f64, step: f64| ((x / step).round() * step - x).abs() < 1e-9;

    // Unsnapped, the node follows the cursor: not on the grid.
    let upp = s.panes[TOP].view.units_per_pixel(&s.panes[TOP].viewport());
    s.tool_update(start + DVec2::new(263.0, 101.0));
    let d = delta(&s);
    // Top view: screen right +X, screen down +Z.
    assert!(
        d.abs_diff_eq(DVec3::new(263.0, 0.0, 101.0) * upp, 1e-9),
        "{d}"
    );
    assert!(!is_multiple(d.x, 1.0) || !is_multiple(d.z, 1.0), "{d}");
    // Ctrl: grid multiples.
    s.set_snapping(true);
    let d = delta(&s);
    assert!(
        is_multiple(d.x, 1.0) && is_multiple(d.z, 1.0) && d.y == 0.0,
        "{d}"
    );
    assert!(d.x != 0.0, "{d}");
    s.snap.grid_step = 0.25;
    s.tool_update(start + DVec2::new(-157.0, 77.0));
    let d = delta(&s);
    assert!(
        is_multiple(d.x, 0.25) && is_multiple(d.z, 0.25) && d.y == 0.0,
        "{d}"
    );
    assert!(d.x < 0.0 && d.z > 0.0, "{d}");
    assert!(
        (d - DVec3::new(-157.0, 0.0, 77.0) * upp)
            .abs()
            .max_element()
            <= 0.125 + 1e-9
    );
    let expected = d;
    // Releasing the mouse (a click) confirms, as one step.
    s.click(TOP, start + DVec2::new(-157.0, 77.0), Modifiers::NONE);
    assert!(!s.tool_active());
    assert_eq!(s.doc.selected, vec![arm], "the release did not select");
    assert!(delta(&s).abs_diff_eq(expected, 1e-12));
    s.undo();
    assert_eq!(*s.doc.scene.node(arm).unwrap().local_transform(), local);

    // Rotation snaps to the angle step.
    let r0 = world(&s, arm).matrix3;
    let pivot_px = to_pixel(&s, TOP, world_box(&s, arm).center());
    assert!(s.begin_tool(
        ToolKind::Rotate,
        TOP,
        pivot_px + DVec2::new(100.0, 0.0),
        true
    ));
    s.set_snapping(true);
    s.tool_update(pivot_px + DVec2::new(60.0, -80.0));
    let turned = world(&s, arm).matrix3 * r0.inverse();
    let (axis, angle) = DQuat::from_mat3(&turned).to_axis_angle();
    let degrees = angle.to_degrees();
    assert!(axis.abs_diff_eq(DVec3::Y, 1e-9), "{axis}");
    assert!(is_multiple(degrees, 15.0) && degrees > 1.0, "{degrees}");
    s.key(Key::Escape, Modifiers::NONE, Some(TOP));
    assert_eq!(*s.doc.scene.node(arm).unwrap().local_transform(), local);
}

// ----- views ------------------------------------------------------------------------

#[test]
fn linked_views_keep_shared_axes_aligned() {
    let mut s = editor();
    let persp = s.panes[PERSP].view;
    let p = DVec3::new(0.7, 1.1, -0.4);
    let q = DVec3::new(-1.2, 0.3, 0.9);
    let aligned = |s: &EditorState| {
        let centre = PANE_SIZE * 0.5;
        let (pt, qt) = (to_pixel(s, TOP, p), to_pixel(s, TOP, q));
        let (pf, qf) = (to_pixel(s, FRONT, p), to_pixel(s, FRONT, q));
        let (ps, qs) = (to_pixel(s, SIDE, p), to_pixel(s, SIDE, q));
        // Top and front share X: the same screen x. Front and side share Y: the same
        // screen y. Top and side share Z: down in top is +Z, right in side is -Z.
        (pt.x - pf.x).abs() < 1e-6
            && (qt.x - qf.x).abs() < 1e-6
            && (pf.y - ps.y).abs() < 1e-6
            && (qf.y - qs.y).abs() < 1e-6
            && ((pt.y - centre.y) + (ps.x - centre.x)).abs() < 1e-6
            && ((qt.y - centre.y) + (qs.x - centre.x)).abs() < 1e-6
            && (qt.x - pt.x).abs() > 1.0
    };
    assert!(aligned(&s), "aligned from the start");
    let scale = |s: &EditorState, pane: usize| {
        s.panes[pane]
            .view
            .units_per_pixel(&s.panes[pane].viewport())
    };
    s.pan(TOP, DVec2::new(40.0, -25.0));
    assert!(aligned(&s), "after a pan in top");
    let before = scale(&s, FRONT);
    s.zoom(TOP, DVec2::new(100.0, 200.0), 1.5);
    assert!(aligned(&s), "after a zoom in top");
    assert!((scale(&s, FRONT) - before / 1.5).abs() < 1e-12);
    assert!((scale(&s, SIDE) - before / 1.5).abs() < 1e-12);
    s.zoom(SIDE, DVec2::new(650.0, 80.0), 0.8);
    s.pan(FRONT, DVec2::new(-13.0, 71.0));
    assert!(aligned(&s), "after navigating side and front");
    assert_eq!(
        s.panes[PERSP].view, persp,
        "the perspective view is not linked"
    );

    // Unlinked, the other views stay where they are.
    s.set_linked_views(false);
    let (front, side) = (s.panes[FRONT].view, s.panes[SIDE].view);
    s.pan(TOP, DVec2::new(55.0, 10.0));
    s.zoom(TOP, DVec2::new(300.0, 300.0), 2.0);
    assert_eq!(s.panes[FRONT].view, front);
    assert_eq!(s.panes[SIDE].view, side);
    assert!(!aligned(&s));
    // Linking again aligns them.
    s.set_linked_views(true);
    assert!(aligned(&s), "linked again");
}

#[test]
fn numpad_keys_switch_views_and_maximise_keeps_cameras() {
    let mut s = editor();
    let pane = PERSP;
    let forward = |s: &EditorState| s.panes[pane].view.camera.forward().unwrap();
    for (digit, ctrl, kind) in [
        (7, false, ViewKind::Top),
        (7, true, ViewKind::Bottom),
        (1, false, ViewKind::Front),
        (1, true, ViewKind::Back),
        (3, false, ViewKind::Side),
        (3, true, ViewKind::OppositeSide),
    ] {
        let m = if ctrl {
            Modifiers::CTRL
        } else {
            Modifiers::NONE
        };
        assert!(s.key(Key::Digit(digit), m, Some(pane)));
        assert_eq!(s.panes[pane].view.kind, kind, "{digit} ctrl {ctrl}");
        assert!(s.panes[pane].view.camera.is_orthographic());
        assert!(forward(&s).abs_diff_eq(kind.direction(), 1e-12), "{kind}");
        // The whole scene is in view.
        for c in s.doc.scene.visible_world_aabb().corners() {
            let w = to_window(&s, pane, c);
            assert!(
                w.x >= 0.0 && w.y >= 0.0 && w.x <= 800.0 && w.y <= 600.0,
                "{kind}: {w}"
            );
            assert!(w.z >= 0.0 && w.z <= 1.0, "{kind}: {w}");
        }
    }
    // 9: the opposite view.
    s.key(Key::Digit(9), Modifiers::NONE, Some(pane));
    assert_eq!(s.panes[pane].view.kind, ViewKind::Side);
    // 5 toggles the projection, looking the same way.
    let direction = forward(&s);
    s.key(Key::Digit(5), Modifiers::NONE, Some(pane));
    assert!(!s.panes[pane].view.camera.is_orthographic());
    assert!(forward(&s).abs_diff_eq(direction, 1e-12));
    s.key(Key::Digit(5), Modifiers::NONE, Some(pane));
    assert!(s.panes[pane].view.camera.is_orthographic());
    assert!(forward(&s).abs_diff_eq(direction, 1e-12));
    s.key(Key::Digit(5), Modifiers::NONE, Some(pane));
    assert!(!s.panes[pane].view.camera.is_orthographic());
    // Numpad 4/6 orbit a perspective view.
    let eye = s.panes[pane].view.camera.eye;
    s.key(Key::Digit(6), Modifiers::NONE, Some(pane));
    assert_ne!(s.panes[pane].view.camera.eye, eye);

    // Ctrl+Space maximises the pane under the cursor and back; no camera moves.
    let views: Vec<_> = s.panes.iter().map(|p| p.view).collect();
    assert!(!s.key(Key::Space, Modifiers::NONE, Some(SIDE)));
    assert_eq!(s.maximised, None);
    assert!(s.key(Key::Space, Modifiers::CTRL, Some(SIDE)));
    assert_eq!(s.maximised, Some(SIDE));
    assert_eq!(s.panes.iter().map(|p| p.view).collect::<Vec<_>>(), views);
    s.key(Key::Space, Modifiers::CTRL, Some(SIDE));
    assert_eq!(s.maximised, None);
    assert_eq!(s.panes.iter().map(|p| p.view).collect::<Vec<_>>(), views);
}

/// Every corner of `b` projects inside the pane and between its near and far planes.
fn assert_in_view(s: &EditorState, pane: usize, b: &DAabb, what: &str) {
    for c in b.corners() {
        let w = to_window(s, pane, c);
        assert!(
            w.x >= 0.0 && w.y >= 0.0 && w.x <= PANE_SIZE.x && w.y <= PANE_SIZE.y,
            "{what} in pane {pane}: {c} at {w}"
        );
        assert!(
            w.z >= 0.0 && w.z <= 1.0,
            "{what} in pane {pane}: {c} at {w}"
        );
    }
}

#[test]
fn frame_selected_and_frame_all_keep_the_bounds_in_view() {
    let mut s = editor();
    s.orbit(PERSP, DVec2::new(140.0, -60.0));
    for pane in 0..4 {
        // Navigate away first.
        s.pan(pane, DVec2::new(3000.0, -2000.0));
        s.zoom(pane, DVec2::new(10.0, 10.0), 0.05);
        let all = s.doc.scene.visible_world_aabb();
        assert!(s.key(Key::Home, Modifiers::NONE, Some(pane)));
        assert_in_view(&s, pane, &all, "frame all");

        for name in ["finger_left", "bolt_2", "column"] {
            let node = id(&s, name);
            s.set_selection(vec![node]);
            s.pan(pane, DVec2::new(-900.0, 400.0));
            assert!(s.key(Key::Letter('f'), Modifiers::NONE, Some(pane)));
            let b = s.selection_bounds();
            assert_eq!(b, s.doc.scene.node(node).unwrap().subtree_aabb());
            assert_in_view(&s, pane, &b, name);
            // Framed: it fills a good part of the view.
            let (lo, hi) = screen_rect(&s, pane, &b, 0.0);
            let fill = ((hi - lo) / PANE_SIZE).max_element();
            assert!(fill > 0.5, "{name} in pane {pane} fills {fill}");
            // Framing a part does not cut away the rest of the model along the view
            // direction: what lies in front of it stays visible and pickable, what lies
            // behind it stays visible. (In perspective only what is in front of the eye
            // can show.)
            let camera = s.panes[pane].view.camera;
            let forward = camera.forward().unwrap();
            for c in all.corners() {
                let z = to_window(&s, pane, c).z;
                if camera.is_orthographic() {
                    assert!(
                        (0.0..=1.0).contains(&z),
                        "{name} in pane {pane}: the scene corner {c} is clipped ({z})"
                    );
                } else if (c - camera.eye).dot(forward) > 0.0 {
                    assert!(z <= 1.0, "{name} in pane {pane}: {c} is beyond far ({z})");
                }
            }
        }
        // Numpad . frames the selection too.
        s.pan(pane, DVec2::new(500.0, 500.0));
        s.key(Key::Period, Modifiers::NONE, Some(pane));
        assert_in_view(&s, pane, &s.selection_bounds(), "numpad .");
        // No selection: F frames all.
        s.set_selection(Vec::new());
        s.key(Key::Letter('f'), Modifiers::NONE, Some(pane));
        assert_in_view(&s, pane, &all, "F without a selection");
    }
}

#[test]
fn framing_a_part_does_not_change_what_a_click_on_it_picks() {
    // In an axis view a world point lies on the same pick ray before and after framing,
    // so a click on it must find the same node: framing must not move the near plane
    // past what lies in front of the framed part.
    let parts: Vec<NodeId> = {
        let s = editor();
        s.doc
            .scene
            .nodes()
            .filter(|(_, n)| n.effectively_visible() && n.mesh().is_some())
            .map(|(id, _)| id)
            .collect()
    };
    let mut compared = 0;
    for pane in [FRONT, SIDE, TOP] {
        for &part in &parts {
            let mut s = editor();
            let b = world_box(&s, part);
            // Well inside the part's box (rays along its silhouette may go either way).
            let at = [0.3, 0.5, 0.7];
            let points: Vec<DVec3> = (0..3)
                .flat_map(|i| (0..3).map(move |j| (i, j)))
                .map(|(i, j)| {
                    let f = DVec3::new(at[i], at[j], at[(i + j) % 3]);
                    b.min + (b.max - b.min) * f
                })
                .collect();
            let first = |s: &EditorState, p: DVec3| {
                nodes_under(s, pane, to_pixel(s, pane, p)).first().copied()
            };
            let before: Vec<_> = points.iter().map(|&p| first(&s, p)).collect();
            s.set_selection(vec![part]);
            s.frame_selected(pane);
            let after: Vec<_> = points.iter().map(|&p| first(&s, p)).collect();
            let name = s.doc.scene.path(part).unwrap();
            assert_eq!(after, before, "{name} framed in pane {pane}");
            compared += 1;
        }
    }
    assert_eq!(compared, 3 * 14);
}

// ----- section planes ---------------------------------------------------------------

#[test]
fn section_plane_cuts_away_what_lies_in_front() {
    let mut s = editor();
    let (shoulder, gripper) = (id(&s, "shoulder"), id(&s, "gripper"));
    assert!(s.section_plane(TOP).is_none());
    let spot = centre_pixel(&s, TOP, id(&s, "column"));
    s.click(TOP, spot, Modifiers::NONE);
    assert_eq!(s.doc.selected, vec![shoulder]);
    // The gripper reaches out beyond the plate: nothing below it.
    let grip = centre_pixel(&s, TOP, gripper);
    s.click(TOP, grip, Modifiers::NONE);
    assert_eq!(s.doc.selected, vec![gripper]);

    s.set_section(TOP, 0.5);
    let plane = s.section_plane(TOP).expect("a plane at 0.5");
    // Half way down the visible scene (y from 0 to 1.85), facing the viewer above.
    let height = s.doc.scene.visible_world_aabb().center().y;
    assert!(plane.normal().abs_diff_eq(DVec3::Y, 1e-12));
    assert!(plane.signed_distance(DVec3::new(5.0, height, -3.0)).abs() < 1e-12);
    assert!(s.section_plane(FRONT).is_none(), "other panes are not cut");

    s.click(TOP, EMPTY_PIXEL, Modifiers::NONE);
    s.click(TOP, spot, Modifiers::NONE);
    let picked = s.doc.selected.clone();
    assert_eq!(picked.len(), 1);
    assert_ne!(picked[0], shoulder, "the shoulder is cut away");
    let report = s.pick.clone().unwrap();
    assert_eq!(report.node, picked[0]);
    assert!(
        report.point_in_world.y <= height + 1e-9,
        "{}",
        report.point_in_world
    );
    for hit in s.hits(TOP, spot) {
        assert!(hit.point_in_world.y <= height + 1e-9);
    }
    // The gripper lies wholly above the plane: a click there finds nothing.
    s.click(TOP, grip, Modifiers::NONE);
    assert!(s.doc.selected.is_empty());
    // The front view is not cut.
    let front_px = centre_pixel(&s, FRONT, gripper);
    let under = nodes_under(&s, FRONT, front_px);
    assert!(under.contains(&gripper), "{under:?}");
    s.click(FRONT, front_px, Modifiers::NONE);
    assert_eq!(s.doc.selected, vec![under[0]]);

    // Back to 0: no plane, everything picks again.
    s.set_section(TOP, 0.0);
    assert!(s.section_plane(TOP).is_none());
    s.click(TOP, spot, Modifiers::NONE);
    assert_eq!(s.doc.selected, vec![shoulder]);
    // Out of range values are clamped.
    s.set_section(TOP, 7.0);
    assert_eq!(s.panes[TOP].section, 1.0);
    s.set_section(TOP, f64::NAN);
    assert!(s.section_plane(TOP).is_none());
}

/// Box select respects the pane's section as click select does: what the section cuts
/// away whole is not selected, and a node cut in part is inside when what is left is.
#[test]
fn box_select_respects_the_section_plane() {
    let mut s = editor();
    let gripper = id(&s, "gripper");
    let (a, b) = screen_rect(&s, TOP, &world_box(&s, gripper), 3.0);
    s.box_select(TOP, a, b, ALT);
    assert!(
        s.doc.selected.contains(&gripper),
        "uncut, the box touches the gripper"
    );

    s.set_section(TOP, 0.5);
    s.box_select(TOP, a, b, ALT);
    assert!(
        !s.doc.selected.contains(&gripper),
        "the gripper lies wholly above the section: {:?}",
        s.doc.selected
    );
    s.box_select(TOP, DVec2::ZERO, PANE_SIZE, Modifiers::NONE);
    let plane = s.section_plane(TOP).unwrap();
    for &node in &s.doc.selected {
        let b = world_box(&s, node);
        assert!(
            b.corners().iter().any(|&c| plane.signed_distance(c) <= 0.0),
            "{} is cut away whole but selected",
            s.doc.scene.path(node).unwrap()
        );
    }
    assert!(!s.doc.selected.contains(&gripper));
    assert!(
        s.doc.selected.contains(&id(&s, "base_plate")),
        "the plate below the section stays: {:?}",
        s.doc.selected
    );
}

// ----- outliner edits ---------------------------------------------------------------

#[test]
fn rename_refuses_empty_names() {
    let mut s = editor();
    let arm = id(&s, "arm");
    s.rename(arm, "   ");
    assert_eq!(s.doc.scene.node(arm).unwrap().name(), "arm");
    let messages = s.take_messages();
    assert_eq!(messages.len(), 1);
    assert_eq!(messages[0].level, MessageLevel::Error);
    assert!(messages[0].text.contains("name"), "{}", messages[0].text);
    assert!(s.take_messages().is_empty(), "taken");
    assert!(s.history.undo_label().is_none(), "nothing recorded");

    s.rename(arm, "  upper arm ");
    assert_eq!(s.doc.scene.node(arm).unwrap().name(), "upper arm");
    assert_eq!(
        s.doc.scene.path(id(&s, "elbow")).unwrap(),
        "assembly/base_plate/column/upper arm/elbow"
    );
    assert_eq!(s.history.undo_label(), Some("Rename"));
    s.undo();
    assert_eq!(s.doc.scene.node(arm).unwrap().name(), "arm");
    s.redo();
    assert_eq!(s.doc.scene.node(arm).unwrap().name(), "upper arm");
    assert!(s.take_messages().is_empty());
    // Nothing more to redo: an info message, no error.
    s.redo();
    let m = s.take_messages();
    assert_eq!(m.len(), 1);
    assert_eq!(m[0].level, MessageLevel::Info);
}

fn visibility(s: &EditorState) -> Vec<(String, bool)> {
    s.doc
        .scene
        .depth_first()
        .into_iter()
        .map(|(id, _)| {
            let n = s.doc.scene.node(id).unwrap();
            (n.name().to_owned(), n.visible())
        })
        .collect()
}

fn hidden(s: &EditorState) -> Vec<String> {
    visibility(s)
        .into_iter()
        .filter(|(_, v)| !v)
        .map(|(n, _)| n)
        .collect()
}

#[test]
fn visibility_hide_show_and_isolate() {
    let mut s = editor();
    let start = visibility(&s);
    assert_eq!(hidden(&s), vec!["service_cover"]);
    let bolt = id(&s, "bolt_0");
    s.set_visible(bolt, false);
    assert_eq!(hidden(&s), vec!["bolt_0", "service_cover"]);
    // Hidden nodes cannot be picked.
    s.click(TOP, centre_pixel(&s, TOP, bolt), Modifiers::NONE);
    assert_ne!(s.doc.selected, vec![bolt]);

    // H hides the selection (one step); Alt+H shows everything (one step).
    s.set_selection(vec![id(&s, "arm"), id(&s, "bolt_3")]);
    s.key(Key::Letter('h'), Modifiers::NONE, Some(TOP));
    assert_eq!(hidden(&s), vec!["bolt_0", "bolt_3", "service_cover", "arm"]);
    assert!(
        !s.doc
            .scene
            .node(id(&s, "finger_left"))
            .unwrap()
            .effectively_visible()
    );
    s.key(Key::Letter('h'), ALT, Some(TOP));
    assert!(hidden(&s).is_empty());
    s.undo();
    assert_eq!(hidden(&s), vec!["bolt_0", "bolt_3", "service_cover", "arm"]);
    s.undo();
    assert_eq!(hidden(&s), vec!["bolt_0", "service_cover"]);
    // The two selection steps, then the hide of the bolt.
    s.undo();
    s.undo();
    assert_eq!(hidden(&s), vec!["bolt_0", "service_cover"]);
    s.undo();
    assert_eq!(visibility(&s), start);

    // Isolate: the node, its ancestors and its subtree; again: everything.
    let forearm = id(&s, "forearm");
    s.isolate(forearm);
    assert_eq!(
        hidden(&s),
        vec![
            "bolt_0",
            "bolt_1",
            "bolt_2",
            "bolt_3",
            "service_cover",
            "shoulder",
            "elbow"
        ]
    );
    assert_eq!(s.history.undo_label(), Some("Isolate"));
    s.isolate(forearm);
    assert!(hidden(&s).is_empty(), "{:?}", hidden(&s));
    s.undo();
    s.undo();
    assert_eq!(visibility(&s), start, "each isolate is one step");
}

#[test]
fn reparent_keeps_the_world_placement_and_refuses_cycles() {
    let mut s = editor();
    // The scene's rotations come from f32 quaternions, not exactly unit, so a world
    // matrix under the forearm's rotated non-uniform scale has a shear of about 1e-9
    // that no T * R * S local transform reproduces: that move is checked to 1e-8.
    let moves = [
        ("column", "gripper", 1e-9),
        ("bolt_1", "service_cover", 1e-9),
        ("elbow", "base_plate", 1e-9),
        ("shoulder", "bolt_2", 1e-9),
        ("finger_left", "arm", 1e-9),
        ("forearm", "bolt_0", 1e-8),
    ];
    let all: Vec<NodeId> = s.doc.scene.nodes().map(|(id, _)| id).collect();
    let start = Snapshot::of(&s);
    let world0: Vec<DAffine3> = all.iter().map(|&n| world(&s, n)).collect();
    let mut steps = 0;
    for (name, parent, eps) in moves {
        let (node, parent) = (id(&s, name), id(&s, parent));
        let cycle = s.doc.scene.is_ancestor_or_self(node, parent);
        s.reparent(node, Some(parent));
        if cycle {
            assert_ne!(s.doc.scene.node(node).unwrap().parent(), Some(parent));
            assert_eq!(errors(&mut s).len(), 1, "{name}");
            continue;
        }
        steps += 1;
        assert_eq!(s.doc.scene.node(node).unwrap().parent(), Some(parent));
        assert_eq!(
            s.doc.scene.node(parent).unwrap().children().last(),
            Some(&node)
        );
        for (k, (&n, w)) in all.iter().zip(&world0).enumerate() {
            assert!(
                affine_close(&world(&s, n), w, eps),
                "{name}: node {k} moved in the world"
            );
        }
    }
    assert_eq!(steps, 5, "column under gripper is a cycle");
    // Refused: under itself, under its own descendant.
    let arm = id(&s, "arm");
    let snapshot = Snapshot::of(&s);
    s.reparent(arm, Some(arm));
    s.reparent(id(&s, "column"), Some(arm));
    assert_eq!(errors(&mut s).len(), 2);
    assert_eq!(Snapshot::of(&s), snapshot);
    // To the top level.
    s.reparent(arm, None);
    assert_eq!(s.doc.scene.roots().last(), Some(&arm));
    let k = all.iter().position(|&n| n == arm).unwrap();
    assert!(affine_close(&world(&s, arm), &world0[k], 1e-9));
    steps += 1;
    for _ in 0..steps {
        s.undo();
    }
    assert_eq!(
        Snapshot::of(&s),
        start,
        "undo restores parents and child order"
    );
    assert!(s.history.undo_label().is_none());
}

#[test]
fn delete_and_undo_restore_the_subtree() {
    let mut s = editor();
    let count = s.doc.scene.stats().nodes;
    let (arm, forearm, bolt) = (id(&s, "arm"), id(&s, "forearm"), id(&s, "bolt_1"));
    let subtree: Vec<NodeId> = s
        .doc
        .scene
        .nodes()
        .map(|(n, _)| n)
        .filter(|&n| s.doc.scene.is_ancestor_or_self(arm, n))
        .collect();
    assert_eq!(subtree.len(), 7);
    // Pick the forearm, select a bolt and the arm (a node and its descendant too).
    s.click(FRONT, centre_pixel(&s, FRONT, forearm), Modifiers::NONE);
    assert_eq!(s.pick.as_ref().map(|p| p.node), Some(forearm));
    s.set_selection(vec![bolt, forearm, arm]);
    let start = Snapshot::of(&s);
    s.key(Key::Delete, Modifiers::NONE, Some(FRONT));
    assert_eq!(s.doc.scene.stats().nodes, count - 8);
    for &n in subtree.iter().chain([&bolt]) {
        assert!(s.doc.scene.node(n).is_none());
    }
    assert!(s.doc.selected.is_empty());
    assert!(s.pick.is_none(), "the report of a deleted node is gone");
    assert!(
        s.doc
            .scene
            .find_by_path("assembly/base_plate/column/arm")
            .is_none()
    );
    assert_eq!(s.history.undo_label(), Some("Delete"));
    // One undo brings back everything, with the same ids, order and selection.
    s.undo();
    assert_eq!(Snapshot::of(&s), start);
    s.redo();
    assert_eq!(s.doc.scene.stats().nodes, count - 8);
    s.undo();
    assert_eq!(
        s.doc.scene.path(forearm).unwrap(),
        "assembly/base_plate/column/arm/forearm"
    );
    // X deletes too; with nothing selected it does nothing.
    s.set_selection(Vec::new());
    let label = s.history.undo_label().map(str::to_owned);
    s.key(Key::Letter('x'), Modifiers::NONE, Some(TOP));
    assert_eq!(s.doc.scene.stats().nodes, count);
    assert_eq!(s.history.undo_label().map(str::to_owned), label);
}

#[test]
fn refusals_come_as_messages() {
    let mut s = editor();
    assert!(s.take_messages().is_empty());
    // G with nothing selected.
    s.key(Key::Letter('g'), Modifiers::NONE, Some(TOP));
    assert!(!s.tool_active());
    let m = s.take_messages();
    assert_eq!(m.len(), 1);
    assert!(m[0].text.contains("Select"), "{m:?}");
    s.undo();
    let m = s.take_messages();
    assert_eq!(m.len(), 1);
    assert!(m[0].text.contains("undo"), "{m:?}");
    s.key(Key::Tab, Modifiers::NONE, None);
    s.rename(id(&s, "arm"), "");
    let column = id(&s, "column");
    s.reparent(column, Some(id(&s, "wrist")));
    let e = errors(&mut s);
    assert_eq!(e.len(), 3, "{e:?}");
    assert!(e[2].contains("cannot move under"), "{e:?}");
    assert!(s.take_messages().is_empty());
}

// ----- a long random session --------------------------------------------------------

/// Everything undo must bring back, compared bit for bit.
#[derive(Debug, Clone, PartialEq)]
struct Snapshot {
    nodes: Vec<NodeSnapshot>,
    roots: Vec<NodeId>,
    selected: Vec<NodeId>,
    triangles: TriangleSelection,
}

#[derive(Debug, Clone, PartialEq)]
struct NodeSnapshot {
    id: NodeId,
    name: String,
    parent: Option<NodeId>,
    children: Vec<NodeId>,
    visible: bool,
    transform_bits: [u64; 10],
    /// The mesh and its content (revision): triangle operations swap meshes.
    mesh: Option<(riss_scene::MeshId, u64)>,
}

impl Snapshot {
    fn of(s: &EditorState) -> Self {
        let scene = &s.doc.scene;
        let nodes = scene
            .nodes()
            .map(|(id, n)| {
                let t = n.local_transform();
                let mut bits = [0u64; 10];
                for (b, x) in bits.iter_mut().zip(
                    t.translation
                        .to_array()
                        .into_iter()
                        .chain(t.rotation.to_array())
                        .chain(t.scale.to_array()),
                ) {
                    *b = x.to_bits();
                }
                NodeSnapshot {
                    id,
                    name: n.name().to_owned(),
                    parent: n.parent(),
                    children: n.children().to_vec(),
                    visible: n.visible(),
                    transform_bits: bits,
                    mesh: n
                        .mesh()
                        .and_then(|m| scene.mesh(m).map(|mesh| (m, mesh.revision()))),
                }
            })
            .collect();
        Self {
            nodes,
            roots: scene.roots().to_vec(),
            selected: s.doc.selected.clone(),
            triangles: s.doc.triangles.clone(),
        }
    }
}

/// xorshift64.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 < percent
    }

    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn pick<T: Copy>(&mut self, items: &[T]) -> Option<T> {
        (!items.is_empty()).then(|| items[self.below(items.len())])
    }

    fn modifiers(&mut self) -> Modifiers {
        match self.below(4) {
            0 => Modifiers::SHIFT,
            1 => Modifiers::CTRL,
            _ => Modifiers::NONE,
        }
    }

    fn pixel(&mut self) -> DVec2 {
        DVec2::new(self.unit(), self.unit()) * PANE_SIZE
    }
}

fn live_nodes(s: &EditorState) -> Vec<NodeId> {
    s.doc.scene.nodes().map(|(id, _)| id).collect()
}

/// One thing a user might do; returns a short description for failure messages.
fn random_action(s: &mut EditorState, rng: &mut Rng) -> String {
    let pane = rng.below(4);
    let nodes = live_nodes(s);
    match rng.below(19) {
        17 | 18 => {
            // Triangle work (in triangle mode; elsewhere most of these do nothing).
            if s.mode != SelectionMode::Triangles && rng.chance(60) {
                s.key(Key::Tab, Modifiers::NONE, Some(pane));
            }
            let (key, m) = [
                (Key::Letter('p'), Modifiers::NONE),
                (Key::Letter('p'), Modifiers::SHIFT),
                (Key::Letter('d'), Modifiers::SHIFT),
                (Key::Letter('n'), ALT),
                (Key::Letter('x'), Modifiers::NONE),
                (Key::Letter('g'), Modifiers::SHIFT),
                (Key::Plus, Modifiers::CTRL),
                (Key::Minus, Modifiers::CTRL),
                (Key::Letter('l'), Modifiers::NONE),
            ][rng.below(9)];
            s.hover(pane, rng.pixel());
            if rng.chance(30) {
                // Something to work on: every triangle of the active node.
                s.key(Key::Letter('a'), Modifiers::NONE, Some(pane));
            }
            s.key(key, m, Some(pane));
            format!("triangles {key:?} {m:?} in {pane}")
        }
        0 | 1 => {
            let px = rng.pixel();
            let m = rng.modifiers();
            s.click(pane, px, m);
            format!("click {pane} {px} {m:?}")
        }
        2 | 3 => {
            // On a node, maybe repeatedly (cycling).
            let Some(node) = rng.pick(&nodes) else {
                return "nothing to click".into();
            };
            // A node without geometry (or one behind the eye) has no centre pixel.
            let b = world_box(s, node);
            let Some(px) = (!b.is_empty())
                .then(|| to_window_checked(s, pane, b.center()))
                .flatten()
            else {
                return format!("no pixel for {node}");
            };
            let m = rng.modifiers();
            for _ in 0..1 + rng.below(3) {
                s.click(pane, px, m);
            }
            format!("click node {node} in {pane} {m:?}")
        }
        4 => {
            let (a, b) = (rng.pixel(), rng.pixel());
            let m = if rng.chance(20) { ALT } else { rng.modifiers() };
            s.box_select(pane, a, b, m);
            format!("box {pane} {a} {b} {m:?}")
        }
        5..=7 => {
            // G / R / S with an axis and a typed value, confirmed or cancelled.
            let tool = ['g', 'r', 's'][rng.below(3)];
            let mut keys = vec![Key::Letter(tool)];
            if rng.chance(70) {
                keys.push(Key::Letter(['x', 'y', 'z'][rng.below(3)]));
            }
            if rng.chance(25) {
                keys.push(Key::Minus);
            }
            for _ in 0..1 + rng.below(2) {
                keys.push(Key::Digit(1 + rng.below(9) as u8));
            }
            if rng.chance(30) {
                keys.push(Key::Period);
                keys.push(Key::Digit(rng.below(10) as u8));
            }
            if rng.chance(10) {
                keys.push(Key::Backspace);
            }
            let end = if rng.chance(80) {
                Key::Enter
            } else {
                Key::Escape
            };
            keys.push(end);
            for &k in &keys {
                s.key(k, Modifiers::NONE, Some(pane));
            }
            assert!(!s.tool_active(), "{keys:?}");
            format!("keys {keys:?} in {pane}")
        }
        8 => {
            // A drag with the move/rotate/scale tool, maybe snapped, released or
            // cancelled.
            let kind = [ToolKind::Move, ToolKind::Rotate, ToolKind::Scale][rng.below(3)];
            let start = rng.pixel();
            if !s.begin_tool(kind, pane, start, true) {
                return format!("no drag {kind:?}");
            }
            for _ in 0..1 + rng.below(4) {
                let p = rng.pixel();
                if rng.chance(30) {
                    s.set_snapping(rng.chance(50));
                }
                s.hover(pane, p);
            }
            let end = rng.pixel();
            match rng.below(4) {
                0 => s.cancel_tool(),
                1 => {
                    s.key(Key::Escape, Modifiers::NONE, Some(pane));
                }
                _ => {
                    s.tool_update(end);
                    s.click(pane, end, Modifiers::NONE);
                }
            }
            assert!(!s.tool_active());
            format!("drag {kind:?} in {pane} from {start} to {end}")
        }
        9 => {
            let Some(node) = rng.pick(&nodes) else {
                return "nothing to rename".into();
            };
            let name = match rng.below(4) {
                0 => "  ".to_owned(),
                1 => format!(" part {} ", rng.below(100)),
                _ => format!("n{}", rng.below(1000)),
            };
            s.rename(node, &name);
            format!("rename {node} {name:?}")
        }
        10 => {
            let Some(node) = rng.pick(&nodes) else {
                return "nothing to show".into();
            };
            match rng.below(5) {
                0 => {
                    let v = rng.chance(50);
                    s.set_visible(node, v);
                    format!("visible {node} {v}")
                }
                1 => {
                    s.key(Key::Letter('h'), Modifiers::NONE, Some(pane));
                    "H".into()
                }
                2 => {
                    s.key(Key::Letter('h'), ALT, Some(pane));
                    "Alt+H".into()
                }
                _ => {
                    s.isolate(node);
                    format!("isolate {node}")
                }
            }
        }
        11 => {
            let Some(node) = rng.pick(&nodes) else {
                return "nothing to reparent".into();
            };
            let parent = if rng.chance(15) {
                None
            } else {
                rng.pick(&nodes)
            };
            s.reparent(node, parent);
            format!("reparent {node} under {parent:?}")
        }
        12 => {
            if nodes.len() > 6 && rng.chance(50) {
                s.key(Key::Delete, Modifiers::NONE, Some(pane));
                "delete".into()
            } else {
                s.key(Key::Letter('a'), Modifiers::NONE, Some(pane));
                "A".into()
            }
        }
        13 => {
            match rng.below(3) {
                0 => s.key(Key::Letter('a'), ALT, Some(pane)),
                1 => s.key(Key::Tab, Modifiers::NONE, Some(pane)),
                _ => s.key(Key::Letter('i'), Modifiers::CTRL, Some(pane)),
            };
            "Alt+A / Tab / Ctrl+I".into()
        }
        14 | 15 => {
            let n = 1 + rng.below(3);
            for _ in 0..n {
                s.key(Key::Letter('z'), Modifiers::CTRL, Some(pane));
            }
            format!("undo x{n}")
        }
        _ => {
            let m = CTRL_SHIFT;
            s.key(Key::Letter('z'), m, Some(pane));
            "redo".into()
        }
    }
}

#[test]
fn random_session_undoes_and_redoes_exactly() {
    for seed in [0x9E37_79B9_7F4A_7C15_u64, 0xDEAD_BEEF_1234_5678, 42] {
        let mut s = editor();
        let mut rng = Rng(seed);
        let first = Snapshot::of(&s);
        let mut log = Vec::new();
        for step in 0..200 {
            let what = random_action(&mut s, &mut rng);
            log.push(what);
            assert!(!s.tool_active(), "step {step}: {log:?}");
            for &n in &s.doc.selected {
                assert!(s.doc.scene.node(n).is_some(), "step {step}: {log:?}");
            }
            for (_, n) in s.doc.scene.nodes() {
                assert!(n.world_from_local().is_finite(), "step {step}: {log:?}");
            }
            let _ = s.take_messages();
        }
        let last = Snapshot::of(&s);
        assert_ne!(last, first, "seed {seed:x}: the session changed something");

        let mut undone = 0;
        while s.history.undo_label().is_some() {
            s.undo();
            undone += 1;
            assert!(undone < 10_000);
        }
        assert!(undone > 20, "seed {seed:x}: only {undone} steps");
        assert_eq!(
            errors(&mut s),
            Vec::<String>::new(),
            "seed {seed:x}: undo failed"
        );
        assert_eq!(Snapshot::of(&s), first, "seed {seed:x}: undo all\n{log:#?}");

        // Redoing as many steps returns to the end of the session (if the session ended
        // with undos, the steps it undid can then still be redone).
        for _ in 0..undone {
            assert!(s.history.redo_label().is_some());
            s.redo();
        }
        assert_eq!(errors(&mut s), Vec::<String>::new());
        assert_eq!(Snapshot::of(&s), last, "seed {seed:x}: redo all\n{log:#?}");
    }
}

#[test]
fn modified_follows_undo_back_to_the_saved_state() {
    let mut state = editor();
    assert!(!state.is_dirty());
    let node = state.doc.scene.roots()[0];
    state.set_selection(vec![node]);
    assert!(!state.is_dirty(), "selecting does not modify the scene");
    state.rename(node, "renamed");
    assert!(state.is_dirty());
    state.undo();
    assert!(!state.is_dirty(), "undone back to the file's state");
    state.redo();
    assert!(state.is_dirty());
    state.mark_saved();
    assert!(!state.is_dirty());
    state.undo();
    assert!(state.is_dirty(), "undone past the save");
    state.redo();
    assert!(!state.is_dirty());
    state.mark_unsaved();
    assert!(state.is_dirty());
}

#[test]
fn a_part_moved_towards_the_viewer_stays_inside_every_depth_range() {
    let mut state = editor();
    let arm = id(&state, "arm");
    state.set_selection(vec![arm]);
    // Top view (pane 2) looks down -Y: lift the arm 50 units towards its eye.
    type_keys(
        &mut state,
        2,
        &[
            Key::Letter('g'),
            Key::Letter('y'),
            Key::Digit(5),
            Key::Digit(0),
            Key::Enter,
        ],
    );
    let moved = state.doc.scene.node(arm).unwrap().subtree_aabb();
    assert!(moved.min.y > 40.0, "{moved:?}");
    for (index, pane) in state.panes.iter().enumerate() {
        let camera = pane.view.camera;
        let forward = camera.forward().unwrap();
        let (near, far) = match camera.projection {
            riss_math::Projection::Orthographic { near, far, .. }
            | riss_math::Projection::Perspective { near, far, .. } => (near, far),
        };
        for corner in state.doc.scene.visible_world_aabb().corners() {
            let depth = (corner - camera.eye).dot(forward);
            if !camera.is_orthographic() && depth <= 0.0 {
                // Behind a perspective eye nothing can be shown; the eye stays put.
                continue;
            }
            assert!(
                depth > near && depth < far,
                "pane {index}: corner {corner} at depth {depth} outside {near}..{far}"
            );
        }
    }
    // And a click on the lifted arm in the top view picks it.
    let pixel = centre_pixel(&state, 2, arm);
    state.click(2, pixel, Modifiers::NONE);
    assert!(
        state
            .pick
            .as_ref()
            .is_some_and(|p| p.node_path.contains("arm"))
    );
}

#[test]
fn hovering_another_pane_does_not_drive_a_tool_and_hover_sees_the_moved_part() {
    let mut state = editor();
    let arm = id(&state, "arm");
    state.set_selection(vec![arm]);
    let before = *state.doc.scene.node(arm).unwrap().local_transform();
    let start = centre_pixel(&state, 2, arm);
    state.hover(2, start);
    assert!(state.key(Key::Letter('g'), Modifiers::NONE, Some(2)));
    state.hover(2, start + DVec2::new(40.0, 0.0));
    let moved = *state.doc.scene.node(arm).unwrap().local_transform();
    assert_ne!(moved, before);
    // Pane 0's pixels are another coordinate system: without an object snap there, the
    // tool stays where it was.
    state.hover(0, DVec2::new(5.0, 5.0));
    assert_eq!(*state.doc.scene.node(arm).unwrap().local_transform(), moved);
    // Back in the tool's pane the hover pick sees the arm where it is now (its centre
    // followed the cursor), not where it was.
    state.hover(2, start + DVec2::new(40.0, 0.0));
    let hover = state.hover.as_ref().unwrap();
    assert!(
        hover
            .node
            .as_ref()
            .is_some_and(|(n, _, _)| state.doc.scene.is_ancestor_or_self(arm, *n)),
        "the moved arm is under the cursor: {:?}",
        hover.node
    );
    state.key(Key::Escape, Modifiers::NONE, Some(2));
}

#[test]
fn framing_with_linked_views_shows_everything_in_every_orthographic_view() {
    // A tall, thin part: the top view alone would frame it far tighter than the front
    // and side views need.
    let mut scene = riss_scene::Scene::new();
    let mesh = scene.add_mesh(
        riss_scene::Mesh::new(
            "tall",
            vec![
                glam::Vec3::new(-0.5, 0.0, -0.5),
                glam::Vec3::new(0.5, 0.0, -0.5),
                glam::Vec3::new(0.5, 10.0, 0.5),
                glam::Vec3::new(-0.5, 10.0, 0.5),
            ],
            &[0, 1, 2, 0, 2, 3],
            None,
            [0.8, 0.8, 0.8, 1.0],
        )
        .unwrap(),
    );
    scene
        .add_node(None, "tall", riss_scene::Transform::IDENTITY, Some(mesh))
        .unwrap();
    let mut state = editor();
    for pane in 0..4 {
        state.set_pane_size(pane, PANE_SIZE);
    }
    state.replace_scene(scene);
    let bounds = state.doc.scene.visible_world_aabb();
    for pane in 0..3 {
        let size = state.panes[pane].size;
        for corner in bounds.corners() {
            let p = to_pixel(&state, pane, corner);
            assert!(
                p.x >= 0.0 && p.y >= 0.0 && p.x <= size.x && p.y <= size.y,
                "pane {pane}: corner {corner} at pixel {p} outside {size}"
            );
        }
    }
    // Home in the top view keeps the front and side views whole, too.
    state.frame_all(2);
    for pane in 0..3 {
        let size = state.panes[pane].size;
        for corner in bounds.corners() {
            let p = to_pixel(&state, pane, corner);
            assert!(p.x >= 0.0 && p.y >= 0.0 && p.x <= size.x && p.y <= size.y);
        }
    }
}
