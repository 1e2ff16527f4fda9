//! Hierarchy edits, cached world transforms and boxes.

use glam::{DQuat, DVec3, Vec3};
use riss_math::DAabb;
use riss_scene::{Mesh, Scene, SceneError, Transform};

mod common;
use common::unit_cube;

fn close(a: DVec3, b: DVec3) -> bool {
    (a - b).abs().max_element() < 1e-9
}

#[test]
fn world_transforms_compose_and_follow_edits() {
    let mut scene = Scene::new();
    let cube = scene.add_mesh(unit_cube());
    let root = scene
        .add_node(
            None,
            "root",
            Transform::from_translation(DVec3::new(10.0, 0.0, 0.0)),
            None,
        )
        .unwrap();
    let arm = scene
        .add_node(
            Some(root),
            "arm",
            Transform {
                rotation: DQuat::from_rotation_z(std::f64::consts::FRAC_PI_2),
                ..Transform::from_translation(DVec3::Y)
            },
            None,
        )
        .unwrap();
    let hand = scene
        .add_node(
            Some(arm),
            "hand",
            Transform {
                scale: DVec3::new(2.0, 1.0, 1.0),
                ..Transform::from_translation(DVec3::X)
            },
            Some(cube),
        )
        .unwrap();
    assert_eq!(scene.path(hand).unwrap(), "root/arm/hand");
    assert_eq!(scene.find_by_path("root/arm"), Some(arm));
    // hand's origin: root (10,0,0) + arm (0,1,0) + rotate 90 deg about z of (1,0,0) = (0,1,0).
    let world = scene.node(hand).unwrap().world_from_local();
    assert!(close(
        world.transform_point3(DVec3::ZERO),
        DVec3::new(10.0, 2.0, 0.0)
    ));
    // The scaled cube's box: local x (scaled 2) turns into world y.
    let b = scene.node(hand).unwrap().world_aabb();
    assert!(
        close(b.min, DVec3::new(9.5, 1.0, -0.5)) && close(b.max, DVec3::new(10.5, 3.0, 0.5)),
        "{b:?}"
    );
    assert_eq!(scene.node(root).unwrap().subtree_aabb(), b);
    assert!(scene.node(root).unwrap().world_aabb().is_empty());
    // Editing the root moves everything below it, and the subtree boxes.
    scene
        .set_local_transform(root, Transform::IDENTITY)
        .unwrap();
    let b2 = scene.node(hand).unwrap().world_aabb();
    assert!(close(b2.min, b.min - DVec3::new(10.0, 0.0, 0.0)));
    assert_eq!(scene.node(root).unwrap().subtree_aabb(), b2);
    assert_eq!(scene.node(arm).unwrap().subtree_aabb(), b2);
    assert!(matches!(
        scene.set_local_transform(root, Transform::from_translation(DVec3::NAN)),
        Err(SceneError::NonFiniteTransform(_))
    ));
}

#[test]
fn reparent_keeps_world_or_local_and_refuses_cycles() {
    let mut scene = Scene::new();
    let cube = scene.add_mesh(unit_cube());
    let a = scene
        .add_node(
            None,
            "a",
            Transform {
                rotation: DQuat::from_rotation_y(0.7),
                scale: DVec3::splat(2.0),
                translation: DVec3::new(1.0, 2.0, 3.0),
            },
            None,
        )
        .unwrap();
    let b = scene
        .add_node(
            Some(a),
            "b",
            Transform::from_translation(DVec3::X),
            Some(cube),
        )
        .unwrap();
    let c = scene
        .add_node(Some(b), "c", Transform::IDENTITY, Some(cube))
        .unwrap();
    let other = scene
        .add_node(
            None,
            "other",
            Transform::from_translation(DVec3::new(-5.0, 0.0, 0.0)),
            None,
        )
        .unwrap();
    assert_eq!(
        scene.reparent(a, Some(c), true),
        Err(SceneError::CycleInHierarchy {
            node: a.index(),
            new_parent: c.index()
        })
    );
    assert_eq!(
        scene.reparent(a, Some(a), true),
        Err(SceneError::CycleInHierarchy {
            node: a.index(),
            new_parent: a.index()
        })
    );
    let before = scene.node(b).unwrap().world_from_local();
    scene.reparent(b, Some(other), true).unwrap();
    let after = scene.node(b).unwrap().world_from_local();
    assert!(before.abs_diff_eq(after, 1e-12), "kept world transform");
    assert_eq!(scene.node(b).unwrap().parent(), Some(other));
    assert_eq!(scene.node(other).unwrap().children(), &[b]);
    assert!(scene.node(a).unwrap().children().is_empty());
    assert!(
        scene.node(a).unwrap().subtree_aabb().is_empty(),
        "old parent's box shrinks"
    );
    // c followed b.
    assert!(
        scene
            .node(c)
            .unwrap()
            .world_from_local()
            .abs_diff_eq(after, 1e-12)
    );
    // Without keep_world the local transform stays and the node moves.
    scene.reparent(b, None, false).unwrap();
    assert_eq!(
        scene.node(b).unwrap().local_transform().translation,
        scene.node(b).unwrap().world_from_local().translation
    );
    assert_eq!(scene.roots(), &[a, other, b]);
}

#[test]
fn visibility_rename_delete_and_stable_ids() {
    let mut scene = Scene::new();
    let cube = scene.add_mesh(unit_cube());
    let a = scene
        .add_node(None, "a", Transform::IDENTITY, None)
        .unwrap();
    let b = scene
        .add_node(Some(a), "b", Transform::IDENTITY, Some(cube))
        .unwrap();
    let c = scene
        .add_node(
            Some(b),
            "c",
            Transform::from_translation(DVec3::X * 3.0),
            Some(cube),
        )
        .unwrap();
    scene.set_visible(a, false).unwrap();
    assert!(!scene.node(c).unwrap().effectively_visible() && scene.node(c).unwrap().visible());
    assert!(scene.visible_world_aabb().is_empty());
    scene.set_visible(a, true).unwrap();
    assert!(scene.node(c).unwrap().effectively_visible());
    let everything = scene.visible_world_aabb();
    assert_eq!(
        everything,
        DAabb::new(DVec3::splat(-0.5), DVec3::new(3.5, 0.5, 0.5))
    );
    scene.rename(c, "renamed").unwrap();
    assert_eq!(scene.path(c).unwrap(), "a/b/renamed");
    let removed = scene.remove(b).unwrap();
    assert_eq!(removed.ids(), vec![b, c]);
    assert!(scene.node(b).is_none() && scene.node(c).is_none());
    assert_eq!(scene.rename(c, "x"), Err(SceneError::NoSuchNode(c.index())));
    assert!(scene.node(a).unwrap().children().is_empty());
    // New nodes never take a deleted id.
    let d = scene
        .add_node(None, "d", Transform::IDENTITY, Some(cube))
        .unwrap();
    assert!(d.index() > c.index());
    assert_eq!(scene.stats().nodes, 2);
    assert_eq!(scene.depth_first(), vec![(a, 0), (d, 0)]);
}

#[test]
fn deep_hierarchies_do_not_recurse() {
    let mut scene = Scene::new();
    let cube = scene.add_mesh(unit_cube());
    let mut parent = scene
        .add_node(None, "n0", Transform::IDENTITY, Some(cube))
        .unwrap();
    let root = parent;
    for i in 1..20_000 {
        parent = scene
            .add_node(
                Some(parent),
                format!("n{i}"),
                Transform::from_translation(DVec3::X * 0.001),
                None,
            )
            .unwrap();
    }
    // Moving the root updates 20k world transforms without a stack overflow.
    scene
        .set_local_transform(root, Transform::from_translation(DVec3::Y))
        .unwrap();
    let last = scene.node(parent).unwrap().world_from_local().translation;
    assert!(
        (last - DVec3::new(19.999, 1.0, 0.0)).length() < 1e-9,
        "{last}"
    );
    assert_eq!(scene.depth_first().len(), 20_000);
}

#[test]
fn invalid_meshes_are_errors() {
    assert!(Mesh::new("m", vec![Vec3::ZERO], &[0, 0, 1], None, [1.0; 4]).is_err());
    assert!(Mesh::new("m", vec![Vec3::NAN; 3], &[0, 1, 2], None, [1.0; 4]).is_err());
    assert!(Mesh::new("m", vec![Vec3::ZERO; 3], &[0, 1], None, [1.0; 4]).is_err());
    assert!(
        Mesh::new(
            "m",
            vec![Vec3::ZERO; 3],
            &[0, 1, 2],
            Some(vec![Vec3::Z]),
            [1.0; 4]
        )
        .is_err()
    );
    let ok = Mesh::new(
        "m",
        vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        &[0, 1, 2],
        None,
        [1.0; 4],
    )
    .unwrap();
    assert_eq!(ok.triangle_count(), 1);
    assert!(!ok.has_bvh());
}

#[test]
fn removed_subtrees_and_moves_restore_exactly() {
    let mut scene = Scene::new();
    let cube = scene.add_mesh(unit_cube());
    let a = scene
        .add_node(None, "a", Transform::from_translation(DVec3::X), None)
        .unwrap();
    let b = scene
        .add_node(Some(a), "b", Transform::IDENTITY, Some(cube))
        .unwrap();
    let c = scene
        .add_node(
            Some(a),
            "c",
            Transform::from_translation(DVec3::Y),
            Some(cube),
        )
        .unwrap();
    let d = scene
        .add_node(Some(b), "d", Transform::IDENTITY, Some(cube))
        .unwrap();
    let before = scene.node(a).unwrap().subtree_aabb();
    let removed = scene.remove(b).unwrap();
    assert_eq!(removed.root(), b);
    assert_eq!(scene.node(a).unwrap().children(), &[c]);
    scene.restore(removed).unwrap();
    // Same ids, same sibling order, same boxes.
    assert_eq!(scene.node(a).unwrap().children(), &[b, c]);
    assert_eq!(scene.node(b).unwrap().children(), &[d]);
    assert_eq!(scene.node(a).unwrap().subtree_aabb(), before);
    assert_eq!(scene.child_index(c), Some(1));
    // move_node puts a node at an exact place with an exact local transform.
    scene
        .move_node(c, None, Some(0), Transform::from_translation(DVec3::Z))
        .unwrap();
    assert_eq!(scene.roots(), &[c, a]);
    assert_eq!(
        scene.node(c).unwrap().world_from_local().translation,
        DVec3::Z
    );
    assert!(matches!(
        scene.move_node(a, Some(d), None, Transform::IDENTITY),
        Err(SceneError::CycleInHierarchy { .. })
    ));
    // A subtree whose parent is gone cannot come back.
    let removed = scene.remove(d).unwrap();
    scene.remove(b).unwrap();
    assert!(scene.restore(removed).is_err());
}
