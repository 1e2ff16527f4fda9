//! Operations on selected triangles through the editor's own actions, each checked against
//! a brute-force expectation: separate and separate by loose parts keep the multiset of
//! world-space triangles exactly; delete, flip and duplicate change exactly what they say;
//! shared meshes are copied on write; vertex moves (G, R) land where typed and picks agree
//! with a loop over every triangle; every operation undoes and redoes exactly and saves
//! and loads back.

mod support;

use glam::{DVec2, DVec3, Vec3};
use riss_editor::EditorState;
use riss_editor::files::{SceneSource, load_scene};
use riss_editor::state::{Key, Modifiers, SelectionMode};
use riss_math::Ray;
use riss_scene::{Mesh, NodeId, PickOptions, Scene, Transform};

// The scene tests' brute-force pick: every triangle of every shown node in f64.
#[path = "../../scene/tests/common/mod.rs"]
mod common;
use common::brute_force;

const TOP: usize = 2;

/// Every drawn triangle in world space as the bits of its corners, rotated to start at
/// the smallest corner (keeping the winding), sorted.
fn world_triangles(scene: &Scene) -> Vec<[[u64; 3]; 3]> {
    let mut out: Vec<_> = scene
        .nodes()
        .flat_map(|(id, _)| world_triangles_of(scene, id))
        .collect();
    out.sort_unstable();
    out
}

/// [`world_triangles`] of one node, unsorted.
fn world_triangles_of(scene: &Scene, node: NodeId) -> Vec<[[u64; 3]; 3]> {
    let node = scene.node(node).unwrap();
    let Some(mesh) = node.mesh().and_then(|m| scene.mesh(m)) else {
        return Vec::new();
    };
    let world = node.world_from_local();
    (0..mesh.triangle_count())
        .map(|t| {
            let tri = mesh
                .triangle_vertices(t)
                .map(|p| world.transform_point3(p).to_array().map(f64::to_bits));
            let start = (0..3).min_by_key(|&k| tri[k]).unwrap();
            [tri[start], tri[(start + 1) % 3], tri[(start + 2) % 3]]
        })
        .collect()
}

/// Picks on a grid of rays through the scene's box agree with brute force in distance.
fn picks_agree(scene: &Scene) {
    let b = scene.visible_world_aabb();
    for i in 0..25 {
        for j in 0..25 {
            let x = b.min.x + (b.max.x - b.min.x) * (i as f64 + 0.37) / 25.0;
            let z = b.min.z + (b.max.z - b.min.z) * (j as f64 + 0.61) / 25.0;
            let ray = Ray::new(DVec3::new(x, b.max.y + 5.0, z), DVec3::NEG_Y).unwrap();
            let got = scene.pick_with(&ray, &PickOptions::default()).map(|h| h.t);
            let expected = brute_force(scene, &ray).first().map(|h| h.2);
            match (got, expected) {
                (None, None) => {}
                (Some(g), Some(e)) => assert!((g - e).abs() <= 1e-9 * e.max(1.0), "{g} vs {e}"),
                other => panic!("pick and brute force disagree: {other:?} on {ray:?}"),
            }
        }
    }
}

fn editor() -> EditorState {
    support::editor_on_default_scene()
}

fn enter_triangles(s: &mut EditorState, path: &str) -> NodeId {
    let node = s.doc.scene.find_by_path(path).unwrap();
    if s.mode == SelectionMode::Triangles {
        s.key(Key::Tab, Modifiers::NONE, Some(TOP));
    }
    s.set_selection(vec![node]);
    s.key(Key::Tab, Modifiers::NONE, Some(TOP));
    assert_eq!(s.mode, SelectionMode::Triangles);
    node
}

fn mesh_of(s: &EditorState, node: NodeId) -> Option<&Mesh> {
    s.doc
        .scene
        .node(node)
        .and_then(riss_scene::Node::mesh)
        .and_then(|m| s.doc.scene.mesh(m))
}

/// The document as far as undo must restore it.
fn snapshot(s: &EditorState) -> String {
    let scene = &s.doc.scene;
    let mut out = String::new();
    for (id, depth) in scene.depth_first() {
        let n = scene.node(id).unwrap();
        out += &format!("{depth} {id} {} {:?}\n", n.name(), n.mesh());
    }
    format!("{out}{:?}", world_triangles(scene))
}

#[test]
fn separate_keeps_every_world_triangle_and_undoes_exactly() {
    let mut s = editor();
    let start = snapshot(&s);
    let triangles = world_triangles(&s.doc.scene);
    let arm = enter_triangles(&mut s, "assembly/base_plate/column/arm");
    assert!(s.select_triangles(&[0, 1, 5, 7]));
    assert!(s.key(Key::Letter('p'), Modifiers::NONE, Some(TOP)));
    assert_eq!(
        world_triangles(&s.doc.scene),
        triangles,
        "exactly the same triangles"
    );
    let new = s
        .doc
        .scene
        .find_by_path("assembly/base_plate/column/arm.001")
        .unwrap();
    let (n, a) = (
        s.doc.scene.node(new).unwrap(),
        s.doc.scene.node(arm).unwrap(),
    );
    assert_eq!(n.parent(), a.parent());
    assert_eq!(n.local_transform(), a.local_transform());
    assert_eq!(mesh_of(&s, new).unwrap().triangle_count(), 4);
    assert_eq!(mesh_of(&s, arm).unwrap().triangle_count(), 8);
    assert_eq!(
        s.doc.scene.child_index(new),
        Some(s.doc.scene.child_index(arm).unwrap() + 1)
    );
    assert_eq!(s.doc.triangles.count_in(arm), 0);
    picks_agree(&s.doc.scene);
    let after = snapshot(&s);
    s.undo();
    assert_eq!(snapshot(&s), start);
    s.redo();
    assert_eq!(snapshot(&s), after, "redo brings back the same node id");
    assert!(s.doc.scene.node(new).is_some());
}

#[test]
fn duplicate_adds_a_copy_and_leaves_the_node_as_it_was() {
    let mut s = editor();
    let triangles = world_triangles(&s.doc.scene);
    let plate = enter_triangles(&mut s, "assembly/base_plate");
    let mesh = s.doc.scene.node(plate).unwrap().mesh();
    s.select_all();
    assert!(s.key(Key::Letter('d'), Modifiers::SHIFT, Some(TOP)));
    let copy = s.doc.scene.find_by_path("assembly/base_plate.001").unwrap();
    assert_eq!(s.doc.scene.node(plate).unwrap().mesh(), mesh);
    assert_eq!(s.doc.triangles.count_in(plate), 12, "the selection stays");
    let mut expected = triangles.clone();
    expected.extend(world_triangles_of(&s.doc.scene, plate));
    expected.sort_unstable();
    assert_eq!(world_triangles(&s.doc.scene), expected);
    s.undo();
    assert_eq!(world_triangles(&s.doc.scene), triangles);
    assert!(s.doc.scene.node(copy).is_none());
}

#[test]
fn separate_loose_parts_makes_one_node_per_part() {
    let mut scene = Scene::new();
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for k in 0..5u32 {
        let base = positions.len() as u32;
        let x = k as f32 * 3.0;
        positions.extend([
            Vec3::new(x, 0.0, 0.0),
            Vec3::new(x + 1.0, 0.0, 0.0),
            Vec3::new(x, 0.0, 1.0),
            Vec3::new(x + 1.0, 0.0, 1.0),
        ]);
        indices.extend([base, base + 2, base + 1, base + 1, base + 2, base + 3]);
    }
    let mesh = Mesh::new("strips", positions, &indices, None, [1.0; 4]).unwrap();
    let m = scene.add_mesh(mesh);
    let group = scene
        .add_node(None, "group", Transform::IDENTITY, None)
        .unwrap();
    let node = scene
        .add_node(
            Some(group),
            "strips",
            Transform::from_translation(DVec3::Y),
            Some(m),
        )
        .unwrap();
    let mut s = EditorState::new(scene);
    let triangles = world_triangles(&s.doc.scene);
    s.set_selection(vec![node]);
    assert!(s.key(Key::Letter('p'), Modifiers::SHIFT, Some(TOP)));
    let children = s.doc.scene.node(group).unwrap().children().to_vec();
    assert_eq!(children.len(), 6, "the node and one node per part");
    assert!(s.doc.scene.node(node).unwrap().mesh().is_none());
    assert_eq!(world_triangles(&s.doc.scene), triangles);
    let names: Vec<&str> = children[1..]
        .iter()
        .map(|&c| s.doc.scene.node(c).unwrap().name())
        .collect();
    assert_eq!(
        names,
        [
            "strips.001",
            "strips.002",
            "strips.003",
            "strips.004",
            "strips.005"
        ]
    );
    assert_eq!(s.doc.selected, children[1..].to_vec());
    assert_eq!(s.mode, SelectionMode::Objects);
    s.undo();
    assert_eq!(s.doc.scene.node(group).unwrap().children(), &[node]);
    assert_eq!(s.doc.selected, vec![node]);
}

#[test]
fn delete_flip_and_copy_on_write_leave_other_nodes_alone() {
    let mut s = editor();
    let bolt_1 = s
        .doc
        .scene
        .find_by_path("assembly/base_plate/bolt_1")
        .unwrap();
    let shared = s.doc.scene.node(bolt_1).unwrap().mesh().unwrap();
    let shared_positions = s.doc.scene.mesh(shared).unwrap().positions().to_vec();
    let bolt_0 = enter_triangles(&mut s, "assembly/base_plate/bolt_0");
    assert_eq!(s.doc.scene.node(bolt_0).unwrap().mesh(), Some(shared));
    // Flip some triangles of bolt_0: it gets its own mesh, the other bolts keep theirs.
    assert!(s.select_triangles(&[0, 1, 2]));
    let before = mesh_of(&s, bolt_0).unwrap().triangle_vertices(1);
    assert!(s.key(Key::Letter('n'), Modifiers::ALT, Some(TOP)));
    assert_ne!(s.doc.scene.node(bolt_0).unwrap().mesh(), Some(shared));
    assert_eq!(s.doc.scene.node(bolt_1).unwrap().mesh(), Some(shared));
    assert_eq!(
        s.doc.scene.mesh(shared).unwrap().positions(),
        &shared_positions[..]
    );
    assert_eq!(
        mesh_of(&s, bolt_0).unwrap().triangle_vertices(1),
        [before[0], before[2], before[1]]
    );
    assert!(
        s.geometry_note()
            .is_some_and(|n| n.contains("3 other node"))
    );
    assert_eq!(
        s.doc.triangles.count_in(bolt_0),
        3,
        "a flip keeps the selection"
    );
    // Delete every triangle: the node has no mesh; picks agree with brute force.
    s.select_all();
    assert!(s.key(Key::Delete, Modifiers::NONE, Some(TOP)));
    assert!(s.doc.scene.node(bolt_0).unwrap().mesh().is_none());
    assert_eq!(s.mode, SelectionMode::Objects);
    picks_agree(&s.doc.scene);
    // Undo the delete, the select all and the flip.
    s.undo();
    s.undo();
    s.undo();
    assert_eq!(s.doc.scene.node(bolt_0).unwrap().mesh(), Some(shared));
}

#[test]
fn an_empty_selection_is_a_no_op_with_a_message() {
    let mut s = editor();
    enter_triangles(&mut s, "assembly/base_plate/column/arm");
    let _ = s.take_messages();
    let label = s.history.undo_label().map(str::to_owned);
    let start = snapshot(&s);
    for key in [
        (Key::Letter('p'), Modifiers::NONE),
        (Key::Letter('d'), Modifiers::SHIFT),
        (Key::Letter('n'), Modifiers::ALT),
        (Key::Delete, Modifiers::NONE),
    ] {
        assert!(!s.key(key.0, key.1, Some(TOP)), "{key:?}");
    }
    assert_eq!(snapshot(&s), start);
    assert_eq!(s.history.undo_label().map(str::to_owned), label);
    let messages = s.take_messages();
    assert_eq!(messages.len(), 4);
    assert!(
        messages
            .iter()
            .all(|m| m.text.contains("no triangles selected"))
    );
}

fn type_str(s: &mut EditorState, text: &str) {
    for c in text.chars() {
        match c {
            '0'..='9' => assert!(s.key(Key::Digit(c as u8 - b'0'), Modifiers::NONE, Some(TOP))),
            '.' => assert!(s.key(Key::Period, Modifiers::NONE, Some(TOP))),
            '-' => assert!(s.key(Key::Minus, Modifiers::NONE, Some(TOP))),
            _ => assert!(s.type_text(c)),
        }
    }
}

#[test]
fn g_moves_the_selected_vertices_and_stretches_what_is_attached() {
    let mut s = editor();
    let arm = enter_triangles(&mut s, "assembly/base_plate/column/arm");
    let original = s.doc.scene.node(arm).unwrap().mesh().unwrap();
    let start_mesh = s.doc.scene.mesh_arc(original).unwrap();
    let local_from_world = s.doc.scene.node(arm).unwrap().local_from_world().unwrap();
    assert!(s.select_triangles(&[0]));
    let moving = riss_scene::topology::welded_vertices_of(&start_mesh, &[0]);
    s.hover(TOP, DVec2::new(400.0, 300.0));
    assert!(s.key(Key::Letter('g'), Modifiers::NONE, Some(TOP)));
    type_str(&mut s, "@0,0.5,0");
    // Live while typing: the node draws the moved vertices already.
    assert_ne!(s.doc.scene.node(arm).unwrap().mesh(), Some(original));
    assert!(s.key(Key::Enter, Modifiers::NONE, Some(TOP)));
    let moved = mesh_of(&s, arm).unwrap();
    let delta = local_from_world.transform_vector3(DVec3::new(0.0, 0.5, 0.0));
    for v in 0..start_mesh.positions().len() {
        let before = start_mesh.positions()[v].as_dvec3();
        let after = moved.positions()[v].as_dvec3();
        let expected = if moving.contains(&(v as u32)) {
            before + delta
        } else {
            before
        };
        assert!(
            (after - expected).length() < 1e-6,
            "vertex {v}: {after} vs {expected}"
        );
    }
    assert_eq!(
        moved.triangles(),
        start_mesh.triangles(),
        "triangles stretch, none change"
    );
    assert!(moved.local_aabb().max.y as f64 > start_mesh.local_aabb().max.y as f64);
    picks_agree(&s.doc.scene);
    assert_eq!(s.history.undo_label(), Some("Move vertices"));
    s.undo();
    assert_eq!(s.doc.scene.node(arm).unwrap().mesh(), Some(original));
    picks_agree(&s.doc.scene);
    // Esc puts everything back and leaves no step.
    assert!(s.key(Key::Letter('g'), Modifiers::NONE, Some(TOP)));
    type_str(&mut s, "@1,1,1");
    assert!(s.key(Key::Escape, Modifiers::NONE, Some(TOP)));
    assert_eq!(s.doc.scene.node(arm).unwrap().mesh(), Some(original));
    assert_eq!(s.history.undo_label(), Some("Select triangles"));
}

#[test]
fn r_turns_the_selected_vertices_about_their_centre() {
    let mut s = editor();
    let plate = enter_triangles(&mut s, "assembly/base_plate");
    s.select_all();
    let start = mesh_of(&s, plate).unwrap().local_aabb();
    assert!(s.key(Key::Letter('r'), Modifiers::NONE, Some(TOP)));
    type_str(&mut s, "90");
    assert!(s.key(Key::Enter, Modifiers::NONE, Some(TOP)));
    // A quarter turn about the top view's axis (world y, the plate's local y too):
    // the 3 x 2 plate becomes 2 x 3.
    let turned = mesh_of(&s, plate).unwrap().local_aabb();
    let size = turned.size();
    assert!((size.x - start.size().z).abs() < 1e-5 && (size.z - start.size().x).abs() < 1e-5);
    assert!((turned.center() - start.center()).length() < 1e-5);
    picks_agree(&s.doc.scene);
}

#[test]
fn operations_save_and_load_back() {
    let mut s = editor();
    let arm = enter_triangles(&mut s, "assembly/base_plate/column/arm");
    s.select_triangles(&[2, 3, 4]);
    s.separate_triangles(Some("arm part"));
    s.select_triangles(&[0, 1]);
    s.flip_triangles();
    let bolt = enter_triangles(&mut s, "assembly/base_plate/bolt_2");
    s.select_triangles(&[5, 6]);
    s.move_selection_by(DVec3::new(0.0, 0.25, 0.0));
    let _ = (arm, bolt);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("edited.glb");
    riss_scene::persist::save_scene(&s.doc.scene, &path, None).unwrap();
    let back = load_scene(&SceneSource::File(path)).unwrap().scene;
    let local = |scene: &Scene| {
        let mut out = Vec::new();
        for (id, _) in scene.depth_first() {
            let node = scene.node(id).unwrap();
            let tris = node.mesh().and_then(|m| scene.mesh(m)).map(|m| {
                (0..m.triangle_count())
                    .map(|t| {
                        m.triangle_vertices(t)
                            .map(|p| p.to_array().map(f64::to_bits))
                    })
                    .collect::<Vec<_>>()
            });
            out.push((scene.path(id).unwrap(), tris));
        }
        out
    };
    assert_eq!(local(&back), local(&s.doc.scene));
}

#[test]
fn select_similar_grow_and_shrink_by_keys() {
    let mut s = editor();
    let plate = enter_triangles(&mut s, "assembly/base_plate");
    // The plate's top face, seen from the top view, away from the column and bolts.
    let p = &s.panes[TOP];
    let over = p
        .view
        .camera
        .project_to_pixel(DVec3::new(0.9, 0.2, -0.3), &p.viewport())
        .unwrap()
        .truncate();
    s.hover(TOP, over);
    assert!(s.key(Key::Letter('g'), Modifiers::SHIFT, Some(TOP)));
    assert_eq!(
        s.doc.triangles.count_in(plate),
        2,
        "the two triangles facing up"
    );
    let mesh = mesh_of(&s, plate).unwrap();
    for t in s.doc.triangles.get(plate).unwrap().iter() {
        let [a, b, c] = mesh.triangle_vertices(t as usize);
        assert!((b - a).cross(c - a).normalize().y > 0.999);
    }
    assert!(s.key(Key::Plus, Modifiers::CTRL, Some(TOP)));
    assert_eq!(
        s.doc.triangles.count_in(plate),
        10,
        "the top and the sides: every triangle at a top corner"
    );
    assert!(s.key(Key::Minus, Modifiers::CTRL, Some(TOP)));
    assert_eq!(
        s.doc.triangles.count_in(plate),
        2,
        "the sides touch the bottom: back to the top face"
    );
    s.undo();
    assert_eq!(s.doc.triangles.count_in(plate), 10);
}

#[test]
fn separating_100000_loose_parts_undoes_and_redoes() {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for k in 0..100_000u32 {
        let (x, y) = ((k % 400) as f32 * 2.0, (k / 400) as f32 * 2.0);
        positions.extend([
            Vec3::new(x, 0.0, y),
            Vec3::new(x + 1.0, 0.0, y),
            Vec3::new(x, 0.0, y + 1.0),
        ]);
        indices.extend([3 * k, 3 * k + 2, 3 * k + 1]);
    }
    let mut scene = Scene::new();
    let m = scene.add_mesh(Mesh::new("dust", positions, &indices, None, [1.0; 4]).unwrap());
    let node = scene
        .add_node(None, "dust", Transform::IDENTITY, Some(m))
        .unwrap();
    let mut s = EditorState::new(scene);
    s.set_selection(vec![node]);
    let triangles = world_triangles(&s.doc.scene);
    assert!(s.separate_loose_parts());
    assert_eq!(s.doc.scene.roots().len(), 100_001);
    assert_eq!(s.doc.selected.len(), 100_000);
    assert_eq!(world_triangles(&s.doc.scene), triangles);
    let ray = Ray::new(DVec3::new(0.25, 5.0, 0.25), DVec3::NEG_Y).unwrap();
    assert_eq!(
        s.doc.scene.pick(&ray).map(|h| h.node),
        Some(s.doc.selected[0])
    );
    s.undo();
    assert_eq!(s.doc.scene.roots(), &[node]);
    assert_eq!(s.doc.scene.pick(&ray).map(|h| h.node), Some(node));
    s.redo();
    assert_eq!(s.doc.scene.roots().len(), 100_001);
    assert_eq!(world_triangles(&s.doc.scene), triangles);
}
