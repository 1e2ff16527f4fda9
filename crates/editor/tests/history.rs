//! Undo/redo: random edit sequences (node edits and triangle operations: separate,
//! separate by loose parts, delete, flip, duplicate) undone and redone return the document
//! to exactly each earlier state.

use glam::{DQuat, DVec3};
use riss_editor::files::{SceneSource, load_scene};
use riss_editor::{Document, Edit, History, Placement};
use riss_scene::{NodeId, Transform};

/// Everything that must come back: ids, names, hierarchy order, transforms (bits),
/// visibility, world boxes, selection.
fn snapshot(doc: &Document) -> String {
    let scene = &doc.scene;
    let mut out = String::new();
    for (id, depth) in scene.depth_first() {
        let n = scene.node(id).unwrap();
        let t = n.local_transform();
        let bits: Vec<u64> = t
            .translation
            .to_array()
            .into_iter()
            .chain(t.rotation.to_array())
            .chain(t.scale.to_array())
            .map(f64::to_bits)
            .collect();
        let b = n.subtree_aabb();
        let triangles = n
            .mesh()
            .and_then(|m| scene.mesh(m))
            .map(|m| (m.triangle_count(), m.revision()));
        out += &format!(
            "{depth} {id} {} {} {bits:?} {:?} {:?} {:?} {triangles:?}\n",
            n.name(),
            n.visible(),
            b.min.to_array(),
            b.max.to_array(),
            n.mesh(),
        );
    }
    out + &format!("selected {:?}", doc.selected)
}

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn pick<T: Copy>(&mut self, items: &[T]) -> Option<T> {
        (!items.is_empty()).then(|| items[(self.next() % items.len() as u64) as usize])
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A triangle operation on `node`'s mesh as the editor records it: the node's new mesh
/// and the new sibling nodes, with their meshes added to the scene.
fn random_geometry(doc: &mut Document, node: NodeId, rng: &mut Rng) -> Option<Edit> {
    let before = doc.scene.node(node)?.mesh()?;
    let mesh = doc.scene.mesh_arc(before)?;
    let count = mesh.triangle_count() as u32;
    let selected: Vec<u32> = (0..count)
        .filter(|_| rng.next().is_multiple_of(3))
        .collect();
    let (after, pieces) = match rng.next() % 5 {
        // Separate.
        0 => (
            Some(doc.scene.add_mesh(mesh.without(&selected))),
            vec![(
                "piece".to_owned(),
                doc.scene.add_mesh(mesh.subset("piece", &selected)),
            )],
        ),
        // Separate by loose parts.
        1 => {
            let pieces = riss_scene::topology::loose_parts(&mesh)
                .into_iter()
                .map(|part| {
                    (
                        "part".to_owned(),
                        doc.scene.add_mesh(mesh.subset("part", &part)),
                    )
                })
                .collect();
            (None, pieces)
        }
        // Delete.
        2 => (
            Some(doc.scene.add_mesh(mesh.without(&selected))),
            Vec::new(),
        ),
        // Flip.
        3 => (
            Some(doc.scene.add_mesh(mesh.flipped(&selected))),
            Vec::new(),
        ),
        // Duplicate.
        _ => (
            Some(before),
            vec![(
                "copy".to_owned(),
                doc.scene.add_mesh(mesh.subset("copy", &selected)),
            )],
        ),
    };
    Some(Edit::Geometry {
        node,
        before: Some(before),
        after,
        pieces,
        created: Vec::new(),
        removed: None,
    })
}

fn random_edit(doc: &mut Document, rng: &mut Rng) -> Option<Edit> {
    let ids: Vec<NodeId> = doc.scene.nodes().map(|(id, _)| id).collect();
    let node = rng.pick(&ids)?;
    if rng.next().is_multiple_of(4)
        && let Some(edit) = random_geometry(doc, node, rng)
    {
        return Some(edit);
    }
    let n = doc.scene.node(node)?;
    Some(match rng.next() % 6 {
        0 => Edit::Transform {
            node,
            before: *n.local_transform(),
            after: Transform {
                translation: DVec3::new(rng.unit(), rng.unit(), rng.unit()) * 3.0,
                rotation: DQuat::from_rotation_y(rng.unit() * 6.0),
                scale: DVec3::splat(0.5 + rng.unit()),
            },
        },
        1 => Edit::Rename {
            node,
            before: n.name().to_owned(),
            after: format!("renamed{}", rng.next() % 100),
        },
        2 => Edit::Visibility {
            node,
            before: n.visible(),
            after: !n.visible(),
        },
        3 => {
            let parents: Vec<Option<NodeId>> = std::iter::once(None)
                .chain(
                    ids.iter()
                        .copied()
                        .filter(|&p| !doc.scene.is_ancestor_or_self(node, p))
                        .map(Some),
                )
                .collect();
            let parent = rng.pick(&parents)?;
            let siblings = parent.map_or(doc.scene.roots().len(), |p| {
                doc.scene.node(p).unwrap().children().len()
            });
            let mut local = *n.local_transform();
            local.translation.y += 1.0;
            Edit::Move {
                node,
                before: Placement::of(&doc.scene, node).ok()?,
                after: Placement {
                    parent,
                    index: (rng.next() % (siblings as u64 + 1)) as usize,
                    local,
                },
            }
        }
        4 if ids.len() > 3 => Edit::delete(node),
        _ => {
            let mut after = doc.selected.clone();
            after.push(node);
            Edit::Selection {
                before: doc.selected.clone(),
                after,
            }
        }
    })
}

#[test]
fn random_edits_undo_and_redo_exactly() {
    let scene = load_scene(&SceneSource::Default).unwrap().scene;
    let mut rng = Rng(0xDEC0_DE12_3456_789B);
    for _round in 0..20 {
        let mut doc = Document::new(scene.clone());
        let mut history = History::new();
        let mut states = vec![snapshot(&doc)];
        for step in 0..25 {
            // Some steps group several edits (a drag; a multi-node delete).
            let grouped = step % 4 == 3;
            if grouped {
                history.begin_step("group");
            }
            let mut applied = false;
            for _ in 0..if grouped { 3 } else { 1 } {
                if let Some(edit) = random_edit(&mut doc, &mut rng) {
                    history.apply(&mut doc, "edit", edit).unwrap();
                    applied = true;
                }
            }
            if grouped {
                history.end_step();
            }
            // Every recorded step is one undo (even one that changed nothing visible).
            if applied {
                states.push(snapshot(&doc));
            }
        }
        // Undo everything, checking each earlier state on the way.
        let mut index = states.len() - 1;
        while history.undo(&mut doc).unwrap().is_some() {
            index -= 1;
            assert_eq!(snapshot(&doc), states[index], "undo back to state {index}");
        }
        assert_eq!(index, 0);
        // Redo everything.
        while history.redo(&mut doc).unwrap().is_some() {
            index += 1;
            assert_eq!(snapshot(&doc), states[index], "redo to state {index}");
        }
        assert_eq!(index, states.len() - 1);
        // Half way back, then a new edit drops the redo stack.
        for _ in 0..(states.len() / 2) {
            history.undo(&mut doc).unwrap();
        }
        let edit = random_edit(&mut doc, &mut rng).unwrap();
        history.apply(&mut doc, "branch", edit).unwrap();
        assert!(history.redo_label().is_none());
    }
}

#[test]
fn a_drag_is_one_step_and_failed_edits_are_not_recorded() {
    let scene = load_scene(&SceneSource::Default).unwrap().scene;
    let mut doc = Document::new(scene);
    let node = doc
        .scene
        .find_by_path("assembly/base_plate/column/arm")
        .unwrap();
    let start = *doc.scene.node(node).unwrap().local_transform();
    let mut history = History::new();
    history.begin_step("move arm");
    let mut current = start;
    for k in 1..=30 {
        let before = current;
        current.translation.x = start.translation.x + k as f64 * 0.01;
        history
            .apply(
                &mut doc,
                "move",
                Edit::Transform {
                    node,
                    before,
                    after: current,
                },
            )
            .unwrap();
    }
    history.end_step();
    assert_eq!(history.undo_label(), Some("move arm"));
    history.undo(&mut doc).unwrap();
    assert_eq!(
        *doc.scene.node(node).unwrap().local_transform(),
        start,
        "one undo reverts the whole drag"
    );
    assert_eq!(history.undo(&mut doc).unwrap(), None);
    // Moving the column under its own arm is refused and leaves no step behind.
    let column = doc
        .scene
        .find_by_path("assembly/base_plate/column")
        .unwrap();
    let before = Placement::of(&doc.scene, column).unwrap();
    let after = Placement {
        parent: Some(node),
        ..before.clone()
    };
    assert!(
        history
            .apply(
                &mut doc,
                "cycle",
                Edit::Move {
                    node: column,
                    before,
                    after
                }
            )
            .is_err()
    );
    assert_eq!(history.undo_label(), None);
    // A deleted node's id is back after undo, with its subtree.
    let count = doc.scene.stats().nodes;
    history
        .apply(&mut doc, "delete", Edit::delete(column))
        .unwrap();
    assert!(doc.scene.node(node).is_none());
    history.undo(&mut doc).unwrap();
    assert_eq!(doc.scene.stats().nodes, count);
    assert_eq!(
        doc.scene.path(node).unwrap(),
        "assembly/base_plate/column/arm"
    );
}

/// A step whose revert fails part way is undone not at all and stays on its stack (and
/// the same for redo): no half-reverted document.
#[test]
fn a_step_that_cannot_be_undone_whole_is_not_undone_at_all() {
    let scene = load_scene(&SceneSource::Default).unwrap().scene;
    let mut doc = Document::new(scene);
    let arm = doc
        .scene
        .find_by_path("assembly/base_plate/column/arm")
        .unwrap();
    let arm_start = *doc.scene.node(arm).unwrap().local_transform();
    let mut history = History::new();
    history.begin_step("rename and move");
    // First edit: rename a node that will be gone when the step is undone; second: move
    // the arm. Undo reverts the move first, then fails on the rename.
    let victim = doc
        .scene
        .find_by_path("assembly/base_plate/bolt_0")
        .unwrap();
    let old_name = doc.scene.node(victim).unwrap().name().to_owned();
    history
        .apply(
            &mut doc,
            "rename",
            Edit::Rename {
                node: victim,
                before: old_name,
                after: "renamed bolt".into(),
            },
        )
        .unwrap();
    let mut moved = arm_start;
    moved.translation.x += 1.0;
    history
        .apply(
            &mut doc,
            "move",
            Edit::Transform {
                node: arm,
                before: arm_start,
                after: moved,
            },
        )
        .unwrap();
    history.end_step();
    // The renamed node goes behind the history's back (as a failing edit would find it).
    let removed = doc.scene.remove(victim).unwrap();
    let before = snapshot(&doc);

    assert!(history.undo(&mut doc).is_err());
    assert_eq!(snapshot(&doc), before, "nothing is undone");
    assert_eq!(*doc.scene.node(arm).unwrap().local_transform(), moved);
    assert_eq!(
        history.undo_label(),
        Some("rename and move"),
        "the step stays"
    );
    assert_eq!(history.redo_label(), None);

    // With the node back, the same step undoes whole.
    doc.scene.restore(removed).unwrap();
    assert_eq!(
        history.undo(&mut doc).unwrap().as_deref(),
        Some("rename and move")
    );
    assert_eq!(*doc.scene.node(arm).unwrap().local_transform(), arm_start);

    // Redo is atomic too: the node gone again, redo fails and changes nothing.
    let removed = doc.scene.remove(victim).unwrap();
    let before = snapshot(&doc);
    assert!(history.redo(&mut doc).is_err());
    assert_eq!(snapshot(&doc), before, "nothing is redone");
    assert_eq!(history.redo_label(), Some("rename and move"));
    doc.scene.restore(removed).unwrap();
    history.redo(&mut doc).unwrap();
    assert_eq!(*doc.scene.node(arm).unwrap().local_transform(), moved);
    assert_eq!(doc.scene.node(victim).unwrap().name(), "renamed bolt");
}
