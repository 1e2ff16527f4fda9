//! Working with triangles of one node: select linked (L) and grow to linked (Ctrl+L) on a
//! mesh that holds two loose parts, undone as one step each.

use glam::{DVec2, DVec3, Vec3};
use riss_editor::EditorState;
use riss_editor::state::{Key, Modifiers, SelectionMode};
use riss_scene::{Mesh, Scene, Transform};

const TOP: usize = 2;

/// Two unit cubes in one mesh, each with its own vertices: at the origin and at x = 3.
fn two_cubes() -> Mesh {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    let faces = [
        0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6,
        1, 3, 5, 3, 7, 5,
    ];
    for offset in [0.0f32, 3.0] {
        let base = positions.len() as u32;
        positions.extend((0..8).map(|i| {
            Vec3::new(
                (i & 1) as f32 + offset,
                ((i >> 1) & 1) as f32,
                ((i >> 2) & 1) as f32,
            )
        }));
        indices.extend(faces.iter().map(|&i| i + base));
    }
    Mesh::new("two", positions, &indices, None, [1.0; 4]).unwrap()
}

#[test]
fn select_linked_adds_the_part_under_the_cursor_and_ctrl_l_grows() {
    let mut scene = Scene::new();
    let m = scene.add_mesh(two_cubes());
    let node = scene
        .add_node(None, "two", Transform::IDENTITY, Some(m))
        .unwrap();
    let mut s = EditorState::new(scene);
    for pane in 0..4 {
        s.set_pane_size(pane, DVec2::new(800.0, 600.0));
    }
    s.set_selection(vec![node]);
    assert!(s.key(Key::Tab, Modifiers::NONE, Some(TOP)));
    assert_eq!(s.mode, SelectionMode::Triangles);
    let pixel = |s: &EditorState, world: DVec3| {
        let p = &s.panes[TOP];
        p.view
            .camera
            .project_to_pixel(world, &p.viewport())
            .unwrap()
            .truncate()
    };
    // L over the first cube: its 12 triangles, nothing of the second.
    let over_first = pixel(&s, DVec3::new(0.5, 1.0, 0.5));
    s.hover(TOP, over_first);
    assert!(s.key(Key::Letter('l'), Modifiers::NONE, Some(TOP)));
    assert_eq!(s.doc.triangles.count_in(node), 12);
    assert!((0..12).all(|t| s.doc.triangles.contains(node, t)));
    // One triangle of the second cube by a click, then Ctrl+L: both whole cubes.
    let over_second = pixel(&s, DVec3::new(3.5, 1.0, 0.5));
    s.click(TOP, over_second, Modifiers::SHIFT);
    assert_eq!(s.doc.triangles.count_in(node), 13);
    assert!(s.key(Key::Letter('l'), Modifiers::CTRL, Some(TOP)));
    assert_eq!(s.doc.triangles.count_in(node), 24);
    // Each was one undo step.
    s.undo();
    assert_eq!(s.doc.triangles.count_in(node), 13);
    s.undo();
    s.undo();
    assert_eq!(s.doc.triangles.count_in(node), 0);
    // In object mode L does nothing.
    s.key(Key::Tab, Modifiers::NONE, Some(TOP));
    assert!(!s.key(Key::Letter('l'), Modifiers::NONE, Some(TOP)));
}
