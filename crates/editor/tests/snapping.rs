//! Object snapping in the editor, driven as a user drives it: a move whose base point is a
//! vertex of the moved part, carried onto another part's vertex (in one view and across
//! two), typed coordinates, the master switch and Ctrl, and undo.

use glam::{DVec2, DVec3, Vec3};
use riss_editor::EditorState;
use riss_editor::state::{Key, Modifiers};
use riss_scene::snap::SnapKind;
use riss_scene::{Mesh, NodeId, Scene, Transform};

const FRONT: usize = 0;
const TOP: usize = 2;

/// A unit cube's 12 triangles, from (0, 0, 0) to (1, 1, 1).
fn cube() -> Mesh {
    let positions: Vec<Vec3> = (0..8)
        .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
        .collect();
    let indices = [
        0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6,
        1, 3, 5, 3, 7, 5,
    ];
    Mesh::new("cube", positions, &indices, None, [1.0; 4]).unwrap()
}

/// Two cubes: `a` at (0.3, 0.1, 0.2) and `b` at (3.7, 1.9, -2.4) (non-grid offsets, so
/// only an exact snap can land one vertex on another). Every pane 800 x 600.
fn editor() -> (EditorState, NodeId, NodeId) {
    let mut scene = Scene::new();
    let m = scene.add_mesh(cube());
    let place = |t: DVec3| Transform {
        translation: t,
        ..Transform::IDENTITY
    };
    let a = scene
        .add_node(None, "a", place(DVec3::new(0.3, 0.1, 0.2)), Some(m))
        .unwrap();
    let b = scene
        .add_node(None, "b", place(DVec3::new(3.7, 1.9, -2.4)), Some(m))
        .unwrap();
    let mut state = EditorState::new(scene);
    for pane in 0..4 {
        state.set_pane_size(pane, DVec2::new(800.0, 600.0));
    }
    state.snapping.kinds = [SnapKind::Vertex].into_iter().collect();
    (state, a, b)
}

fn pixel(state: &EditorState, pane: usize, world: DVec3) -> DVec2 {
    let p = &state.panes[pane];
    p.view
        .camera
        .project_to_pixel(world, &p.viewport())
        .unwrap()
        .truncate()
}

fn origin(state: &EditorState, node: NodeId) -> DVec3 {
    state
        .doc
        .scene
        .node(node)
        .unwrap()
        .world_from_local()
        .translation
}

fn select(state: &mut EditorState, node: NodeId) {
    state.set_selection(vec![node]);
}

#[test]
fn a_based_move_carries_the_base_vertex_exactly_onto_the_target_vertex() {
    let (mut s, a, b) = editor();
    select(&mut s, a);
    // a's corner (1, 1, 1) local, onto b's corner (0, 1, 0) local: in the top view both
    // are visible from above.
    let base = origin(&s, a) + DVec3::new(1.0, 1.0, 1.0);
    let target = origin(&s, b) + DVec3::new(0.0, 1.0, 0.0);
    let start = pixel(&s, TOP, base) + DVec2::new(2.0, -1.0);
    s.hover(TOP, start);
    assert!(s.key(Key::Letter('g'), Modifiers::NONE, Some(TOP)));
    assert!(s.key(Key::Letter('b'), Modifiers::NONE, Some(TOP)));
    assert_eq!(s.base_point(), Some(base), "the base is the vertex itself");
    // The cursor 3 pixels off the target vertex: the marker names it, the part follows.
    let near_target = pixel(&s, TOP, target) + DVec2::new(-3.0, 2.0);
    s.hover(TOP, near_target);
    let marker = s.snap_marker().expect("a snap marker");
    assert_eq!(marker.snap.kind, SnapKind::Vertex);
    assert_eq!(marker.snap.node, Some(b));
    assert_eq!(marker.path.as_deref(), Some("b"));
    assert!(s.snap_status().unwrap().contains("Snap vertex on b"));
    s.key(Key::Enter, Modifiers::NONE, Some(TOP));
    let moved_vertex = origin(&s, a) + DVec3::new(1.0, 1.0, 1.0);
    let size = 8.0;
    assert!(
        (moved_vertex - target).length() <= 1e-9 * size,
        "{moved_vertex} vs {target}"
    );
    assert!(s.snap_marker().is_none(), "the marker goes with the tool");
    // One undo step back to exactly where it was.
    s.undo();
    assert_eq!(origin(&s, a), DVec3::new(0.3, 0.1, 0.2));
}

#[test]
fn base_in_one_view_and_target_in_another() {
    let (mut s, a, b) = editor();
    select(&mut s, a);
    let base = origin(&s, a) + DVec3::new(1.0, 0.0, 1.0);
    let target = origin(&s, b) + DVec3::new(0.0, 0.0, 1.0);
    // Base picked in the front view (the corner at y = 0, z = 1 is on the front face).
    s.hover(FRONT, pixel(&s, FRONT, base));
    assert!(s.key(Key::Letter('g'), Modifiers::NONE, Some(FRONT)));
    assert!(s.key(Key::Letter('b'), Modifiers::NONE, Some(FRONT)));
    assert_eq!(s.base_point(), Some(base));
    // Target found in the top view: in the top view the corner (0, 0, 1) lies under
    // (0, 1, 1), and orthographic panes snap behind surfaces too; the nearer one wins.
    s.hover(TOP, pixel(&s, TOP, target) + DVec2::new(1.0, 1.0));
    let snapped = s.snap_marker().unwrap().snap.world;
    assert_eq!(
        snapped,
        target + DVec3::Y,
        "the upper corner is nearer the top view"
    );
    s.key(Key::Enter, Modifiers::NONE, None);
    let moved = origin(&s, a) + DVec3::new(1.0, 0.0, 1.0);
    assert!(
        (moved - snapped).length() <= 1e-12 * 8.0,
        "{moved} vs {snapped}"
    );
}

#[test]
fn an_axis_lock_keeps_only_the_locked_component_of_a_snapped_move() {
    let (mut s, a, b) = editor();
    select(&mut s, a);
    let start_origin = origin(&s, a);
    s.hover(
        TOP,
        pixel(&s, TOP, start_origin + DVec3::new(0.0, 1.0, 0.0)),
    );
    s.key(Key::Letter('g'), Modifiers::NONE, Some(TOP));
    s.key(Key::Letter('b'), Modifiers::NONE, Some(TOP));
    s.key(Key::Letter('x'), Modifiers::NONE, Some(TOP));
    let target = origin(&s, b) + DVec3::new(0.0, 1.0, 0.0);
    s.hover(TOP, pixel(&s, TOP, target));
    s.key(Key::Enter, Modifiers::NONE, None);
    let now = origin(&s, a);
    assert_eq!(now.y, start_origin.y);
    assert_eq!(now.z, start_origin.z);
    assert!((now.x - (target.x - 0.0)).abs() <= 1e-12 * 8.0, "{now}");
}

#[test]
fn typed_absolute_and_relative_coordinates() {
    let (mut s, a, _) = editor();
    select(&mut s, a);
    s.hover(TOP, DVec2::new(400.0, 300.0));
    s.key(Key::Letter('g'), Modifiers::NONE, Some(TOP));
    // @1,-2,0.5: relative, world.
    assert!(s.type_text('@'));
    s.key(Key::Digit(1), Modifiers::NONE, Some(TOP));
    assert!(s.type_text(','));
    s.key(Key::Minus, Modifiers::NONE, Some(TOP));
    s.key(Key::Digit(2), Modifiers::NONE, Some(TOP));
    assert!(s.type_text(','));
    for key in [Key::Digit(0), Key::Period, Key::Digit(5)] {
        s.key(key, Modifiers::NONE, Some(TOP));
    }
    // The cursor moving does not change a typed move.
    s.hover(TOP, DVec2::new(100.0, 100.0));
    s.key(Key::Enter, Modifiers::NONE, None);
    assert_eq!(
        origin(&s, a),
        DVec3::new(0.3, 0.1, 0.2) + DVec3::new(1.0, -2.0, 0.5)
    );
    // 5,6,7: the node origin goes there (no base point picked).
    s.key(Key::Letter('g'), Modifiers::NONE, Some(TOP));
    s.key(Key::Digit(5), Modifiers::NONE, Some(TOP));
    s.type_text(',');
    s.key(Key::Digit(6), Modifiers::NONE, Some(TOP));
    s.type_text(',');
    s.key(Key::Digit(7), Modifiers::NONE, Some(TOP));
    s.key(Key::Enter, Modifiers::NONE, None);
    assert_eq!(origin(&s, a), DVec3::new(5.0, 6.0, 7.0));
}

#[test]
fn master_switch_and_ctrl_invert_snapping() {
    let (mut s, a, b) = editor();
    select(&mut s, a);
    let target = origin(&s, b) + DVec3::new(0.0, 1.0, 0.0);
    s.hover(TOP, DVec2::new(400.0, 300.0));
    s.key(Key::Letter('g'), Modifiers::NONE, Some(TOP));
    s.hover(TOP, pixel(&s, TOP, target));
    assert!(s.snap_marker().is_some());
    // Shift+Tab turns snapping off: no marker, the move follows the cursor freely.
    s.cancel_tool();
    assert!(s.key(Key::Tab, Modifiers::SHIFT, Some(TOP)));
    assert!(!s.object_snapping());
    s.key(Key::Letter('g'), Modifiers::NONE, Some(TOP));
    s.hover(TOP, pixel(&s, TOP, target));
    assert!(s.snap_marker().is_none());
    // Ctrl held inverts it: snapping again.
    s.set_ctrl_held(true);
    assert!(s.object_snapping());
    s.hover(TOP, pixel(&s, TOP, target) + DVec2::new(1.0, 0.0));
    assert!(s.snap_marker().is_some());
    s.set_ctrl_held(false);
    s.cancel_tool();
    assert_eq!(origin(&s, a), DVec3::new(0.3, 0.1, 0.2));
}

#[test]
fn hovering_without_a_tool_makes_no_snap_query() {
    let (mut s, _, b) = editor();
    let target = origin(&s, b);
    s.hover(TOP, pixel(&s, TOP, target));
    assert!(
        s.snap_marker().is_none(),
        "no point is wanted, so no marker"
    );
    // Measuring wants points: the measure point is the snapped vertex exactly.
    s.key(Key::Letter('m'), Modifiers::NONE, Some(TOP));
    let p = pixel(&s, TOP, target + DVec3::Y) + DVec2::new(2.0, 2.0);
    s.hover(TOP, p);
    assert!(s.snap_marker().is_some());
    s.click(TOP, p, Modifiers::NONE);
    assert_eq!(s.measure.first.as_ref().unwrap().world, target + DVec3::Y);
}

#[test]
fn a_rotation_about_a_snapped_pivot_turns_a_snapped_reference_onto_the_target_direction() {
    let (mut s, a, b) = editor();
    select(&mut s, a);
    let o = origin(&s, a);
    // R with the cursor near a's corner (1, 1, 0): the reference starts there.
    let reference = o + DVec3::new(1.0, 1.0, 0.0);
    s.hover(TOP, pixel(&s, TOP, reference) + DVec2::new(2.0, 2.0));
    assert!(s.key(Key::Letter('r'), Modifiers::NONE, Some(TOP)));
    // B near a's corner (0, 1, 0): the pivot.
    let pivot = o + DVec3::new(0.0, 1.0, 0.0);
    s.hover(TOP, pixel(&s, TOP, pivot) + DVec2::new(-1.0, 2.0));
    assert!(s.key(Key::Letter('b'), Modifiers::NONE, Some(TOP)));
    assert_eq!(s.tool_pivot().map(|(_, p)| p), Some(pivot));
    // The cursor near b's corner: the reference turns towards it about the pivot.
    let target = origin(&s, b) + DVec3::new(0.0, 1.0, 1.0);
    s.hover(TOP, pixel(&s, TOP, target) + DVec2::new(3.0, 0.0));
    s.key(Key::Enter, Modifiers::NONE, None);
    let w = s.doc.scene.node(a).unwrap().world_from_local();
    let turned = w.transform_point3(DVec3::new(1.0, 1.0, 0.0));
    let pivot_now = w.transform_point3(DVec3::new(0.0, 1.0, 0.0));
    assert!(
        (pivot_now - pivot).length() < 1e-12,
        "the pivot stays: {pivot_now}"
    );
    // In the top view's plane the turned reference points at the target.
    let flat = |v: DVec3| DVec2::new(v.x, v.z);
    let (d1, d2) = (flat(turned - pivot), flat(target - pivot));
    assert!(d1.perp_dot(d2).abs() < 1e-9 * d2.length(), "{d1} vs {d2}");
    assert!(d1.dot(d2) > 0.0);
    assert!(
        (turned.y - pivot.y).abs() < 1e-12,
        "a turn about the view axis"
    );
}

#[test]
fn typed_coordinates_in_the_parents_frame() {
    // b under a parent that is moved by (10, 0, 0) and scaled by 2: in its frame, (1, 2, 3)
    // is world (12, 4, 6), and @1,0,0 moves by 2 along world X.
    let mut scene = Scene::new();
    let m = scene.add_mesh(cube());
    let parent = scene
        .add_node(
            None,
            "parent",
            Transform {
                translation: DVec3::new(10.0, 0.0, 0.0),
                scale: DVec3::splat(2.0),
                ..Transform::IDENTITY
            },
            None,
        )
        .unwrap();
    let child = scene
        .add_node(Some(parent), "child", Transform::IDENTITY, Some(m))
        .unwrap();
    let mut s = EditorState::new(scene);
    for pane in 0..4 {
        s.set_pane_size(pane, DVec2::new(800.0, 600.0));
    }
    select(&mut s, child);
    s.hover(TOP, DVec2::new(400.0, 300.0));
    let type_vector = |s: &mut EditorState, text: &str| {
        for c in text.chars() {
            match c {
                '0'..='9' => {
                    s.key(Key::Digit(c as u8 - b'0'), Modifiers::NONE, Some(TOP));
                }
                '-' => {
                    s.key(Key::Minus, Modifiers::NONE, Some(TOP));
                }
                _ => {
                    s.type_text(c);
                }
            }
        }
    };
    s.key(Key::Letter('g'), Modifiers::NONE, Some(TOP));
    s.key(Key::Letter('l'), Modifiers::NONE, Some(TOP));
    type_vector(&mut s, "1,2,3");
    assert!(s.tool_status().unwrap().starts_with("Move (parent frame)"));
    s.key(Key::Enter, Modifiers::NONE, None);
    assert_eq!(origin(&s, child), DVec3::new(12.0, 4.0, 6.0));
    s.key(Key::Letter('g'), Modifiers::NONE, Some(TOP));
    s.key(Key::Letter('l'), Modifiers::NONE, Some(TOP));
    type_vector(&mut s, "@1,0,0");
    s.key(Key::Enter, Modifiers::NONE, None);
    assert_eq!(origin(&s, child), DVec3::new(14.0, 4.0, 6.0));
}
