//! Picking through the hierarchy: exact cases, degenerate nodes, sections, far-from-origin
//! precision, and agreement with a brute-force f64 reference on random hierarchies.

use glam::{DQuat, DVec3, Vec3};
use riss_math::{Plane, Ray};
use riss_scene::{Hit, HitError, Mesh, MeshId, NodeId, PickOptions, Scene, Transform};

mod common;
use common::{brute_force, unit_cube};

fn close(a: DVec3, b: DVec3, tolerance: f64) -> bool {
    (a - b).abs().max_element() <= tolerance
}

fn ray(origin: [f64; 3], direction: [f64; 3]) -> Ray {
    Ray::new(DVec3::from_array(origin), DVec3::from_array(direction)).unwrap()
}

fn check_hit_consistency(scene: &Scene, hit: &Hit, ray: &Ray) {
    assert!(
        close(ray.at(hit.t), hit.point_in_world, 1e-9 * (1.0 + hit.t)),
        "{hit:?}"
    );
    assert!((hit.barycentric.element_sum() - 1.0).abs() < 1e-12);
    assert!((hit.normal_in_world.length() - 1.0).abs() < 1e-12);
    assert!((hit.normal_in_local.length() - 1.0).abs() < 1e-12);
    assert_eq!(
        hit.front_face,
        ray.direction().dot(hit.normal_in_world) < 0.0
    );
    let node = scene.node(hit.node).unwrap();
    assert!(close(
        node.world_from_local().transform_point3(hit.point_in_local),
        hit.point_in_world,
        1e-9
    ));
}

#[test]
fn picks_a_cube_face_in_local_coordinates() {
    let mut scene = Scene::new();
    let cube = scene.add_mesh(unit_cube());
    let root = scene
        .add_node(None, "root", Transform::IDENTITY, None)
        .unwrap();
    let node = scene
        .add_node(Some(root), "box", Transform::IDENTITY, Some(cube))
        .unwrap();
    let r = ray([0.2, 0.1, 5.0], [0.0, 0.0, -1.0]);
    let hit = scene.pick(&r).unwrap();
    assert_eq!(hit.node, node);
    assert_eq!(scene.path(hit.node).as_deref(), Some("root/box"));
    assert!(
        hit.triangle == 2 || hit.triangle == 3,
        "+z face: {}",
        hit.triangle
    );
    assert!((hit.t - 4.5).abs() < 1e-12);
    assert!(close(hit.point_in_local, DVec3::new(0.2, 0.1, 0.5), 1e-12));
    assert!(close(hit.normal_in_local, DVec3::Z, 1e-12) && hit.front_face);
    check_hit_consistency(&scene, &hit, &r);
    // From inside, the same face is hit from the back.
    let inside = ray([0.2, 0.1, 0.0], [0.0, 0.0, 1.0]);
    let back = scene.pick(&inside).unwrap();
    assert!(!back.front_face && (back.t - 0.5).abs() < 1e-12);
    assert!(
        scene
            .pick(&ray([3.0, 3.0, 5.0], [0.0, 0.0, -1.0]))
            .is_none()
    );
}

#[test]
fn scaled_and_rotated_nodes_give_world_distances_and_unit_normals() {
    let mut scene = Scene::new();
    let cube = scene.add_mesh(unit_cube());
    let rotation = DQuat::from_rotation_y(0.5) * DQuat::from_rotation_x(0.3);
    let transform = Transform {
        translation: DVec3::new(1.0, -2.0, 3.0),
        rotation,
        scale: DVec3::new(2.0, 3.0, 0.5),
    };
    let node = scene.add_node(None, "n", transform, Some(cube)).unwrap();
    let world = scene.node(node).unwrap().world_from_local();
    // Aim at the centre of the local +x face from outside along its world normal.
    let face_center = world.transform_point3(DVec3::new(0.5, 0.0, 0.0));
    let face_normal = (world.matrix3.inverse().transpose() * DVec3::X).normalize();
    let r = Ray::new(face_center + face_normal * 7.0, -face_normal).unwrap();
    let hit = scene.pick(&r).unwrap();
    assert!((hit.t - 7.0).abs() < 1e-9, "t in world units: {}", hit.t);
    assert!(close(hit.point_in_local, DVec3::new(0.5, 0.0, 0.0), 1e-9));
    assert!(
        close(hit.normal_in_world, face_normal, 1e-9),
        "inverse transpose normal"
    );
    assert!(close(hit.normal_in_local, DVec3::X, 1e-12));
    check_hit_consistency(&scene, &hit, &r);
    // The world normal is perpendicular to the world-space triangle.
    let mesh = scene
        .mesh(scene.node(node).unwrap().mesh().unwrap())
        .unwrap();
    let [a, b, c] = mesh
        .triangle_vertices(hit.triangle as usize)
        .map(|p| world.transform_point3(p));
    assert!(
        (b - a).dot(hit.normal_in_world).abs() < 1e-9
            && (c - a).dot(hit.normal_in_world).abs() < 1e-9
    );
}

#[test]
fn mirrored_nodes_keep_outward_normals_and_front_faces() {
    let mut scene = Scene::new();
    let cube = scene.add_mesh(unit_cube());
    let mirrored = Transform {
        scale: DVec3::new(-1.0, 1.0, 1.0),
        ..Transform::from_translation(DVec3::new(5.0, 0.0, 0.0))
    };
    let node = scene
        .add_node(None, "mirror", mirrored, Some(cube))
        .unwrap();
    // From +x in world: the mirror maps local -x to world +x.
    let r = ray([10.0, 0.1, 0.2], [-1.0, 0.0, 0.0]);
    let hit = scene.pick(&r).unwrap();
    assert_eq!(hit.node, node);
    assert!((hit.t - 4.5).abs() < 1e-12);
    assert!(close(hit.point_in_local, DVec3::new(-0.5, 0.1, 0.2), 1e-12));
    assert!(close(hit.normal_in_local, -DVec3::X, 1e-12));
    assert!(
        close(hit.normal_in_world, DVec3::X, 1e-12),
        "outward in world: {}",
        hit.normal_in_world
    );
    assert!(hit.front_face, "hit from outside is the front face");
    check_hit_consistency(&scene, &hit, &r);
}

#[test]
fn hit_at_a_world_point_matches_the_pick_there() {
    // Non-uniform scale, rotation and a mirror: the cases where normals go wrong.
    let mut scene = Scene::new();
    let cube = scene.add_mesh(unit_cube());
    let transform = Transform {
        translation: DVec3::new(1.0, -2.0, 3.0),
        rotation: DQuat::from_rotation_y(0.5) * DQuat::from_rotation_x(0.3),
        scale: DVec3::new(-2.0, 3.0, 0.5),
    };
    let node = scene.add_node(None, "n", transform, Some(cube)).unwrap();
    let world = scene.node(node).unwrap().world_from_local();
    for target_in_local in [
        DVec3::new(0.5, 0.1, -0.2),
        DVec3::new(-0.2, 0.5, 0.3),
        DVec3::new(0.1, -0.3, -0.5),
    ] {
        let target = world.transform_point3(target_in_local);
        let r = Ray::new(
            target + DVec3::new(3.0, 4.0, 5.0),
            DVec3::new(-3.0, -4.0, -5.0),
        )
        .unwrap();
        let picked = scene.pick(&r).unwrap();
        let at = scene
            .hit_at(picked.node, picked.triangle, picked.point_in_world, &r)
            .unwrap();
        assert_eq!((at.node, at.triangle), (picked.node, picked.triangle));
        assert!((at.t - picked.t).abs() < 1e-9, "{} vs {}", at.t, picked.t);
        assert!(close(at.point_in_world, picked.point_in_world, 0.0));
        assert!(close(at.point_in_local, picked.point_in_local, 1e-9));
        assert!(close(at.barycentric, picked.barycentric, 1e-9));
        assert_eq!(at.normal_in_local, picked.normal_in_local);
        assert_eq!(at.normal_in_world, picked.normal_in_world);
        assert_eq!(at.front_face, picked.front_face);
        check_hit_consistency(&scene, &at, &r);
    }
}

#[test]
fn hit_at_refuses_what_names_no_triangle() {
    let mut scene = Scene::new();
    let cube = scene.add_mesh(unit_cube());
    let node = scene
        .add_node(None, "box", Transform::IDENTITY, Some(cube))
        .unwrap();
    let empty = scene
        .add_node(None, "empty", Transform::IDENTITY, None)
        .unwrap();
    let flat = scene
        .add_node(
            None,
            "flat",
            Transform {
                scale: DVec3::new(1.0, 0.0, 1.0),
                ..Transform::IDENTITY
            },
            Some(cube),
        )
        .unwrap();
    let r = ray([0.0, 0.0, 5.0], [0.0, 0.0, -1.0]);
    let p = DVec3::new(0.0, 0.0, 0.5);
    assert!(scene.hit_at(node, 2, p, &r).is_ok());
    assert_eq!(
        scene.hit_at(node, 12, p, &r),
        Err(HitError::NoSuchTriangle {
            node,
            triangle: 12,
            triangles: 12
        })
    );
    assert_eq!(scene.hit_at(empty, 0, p, &r), Err(HitError::NoMesh(empty)));
    assert_eq!(scene.hit_at(flat, 0, p, &r), Err(HitError::Singular(flat)));
    let gone = NodeId::from_index(99);
    assert_eq!(
        scene.hit_at(gone, 0, p, &r),
        Err(HitError::NoSuchNode(gone))
    );
}

#[test]
fn degenerate_and_hidden_nodes_are_skipped_without_nan() {
    let mut scene = Scene::new();
    let cube = scene.add_mesh(unit_cube());
    let flat = Transform {
        scale: DVec3::new(1.0, 0.0, 1.0),
        ..Transform::IDENTITY
    };
    let collapsed = scene.add_node(None, "collapsed", flat, Some(cube)).unwrap();
    assert!(scene.node(collapsed).unwrap().local_from_world().is_none());
    let down = ray([0.1, 5.0, 0.1], [0.0, -1.0, 0.0]);
    assert!(scene.pick(&down).is_none());
    let hidden = scene
        .add_node(None, "hidden", Transform::IDENTITY, Some(cube))
        .unwrap();
    scene.set_visible(hidden, false).unwrap();
    assert!(scene.pick(&down).is_none());
    assert!(scene.pick_all(&down, &PickOptions::default()).is_empty());
    // The active node can still be searched (triangle mode on a hidden node).
    assert_eq!(
        scene
            .pick_node(hidden, &down, &PickOptions::default())
            .unwrap()
            .node,
        hidden
    );
    // Zero-area triangles (repeated or collinear corners) never hit.
    let degenerate = Mesh::new(
        "slivers",
        vec![Vec3::ZERO, Vec3::X, Vec3::new(2.0, 0.0, 0.0), Vec3::Z],
        &[0, 1, 2, 0, 0, 3, 1, 1, 1],
        None,
        [1.0; 4],
    )
    .unwrap();
    let slivers = scene.add_mesh(degenerate);
    scene
        .add_node(None, "slivers", Transform::IDENTITY, Some(slivers))
        .unwrap();
    for r in [
        ray([0.5, 5.0, 0.0], [0.0, -1.0, 0.0]),
        ray([0.0, 5.0, 0.5], [0.0, -1.0, 0.0]),
        ray([0.5, 0.0, 5.0], [0.0, 0.0, -1.0]),
    ] {
        assert!(scene.pick(&r).is_none());
    }
}

#[test]
fn pick_all_sorts_by_distance_and_the_section_plane_cuts_hits() {
    let mut scene = Scene::new();
    let cube = scene.add_mesh(unit_cube());
    let near = scene
        .add_node(
            None,
            "near",
            Transform::from_translation(DVec3::new(0.0, 0.0, 2.0)),
            Some(cube),
        )
        .unwrap();
    let far = scene
        .add_node(
            None,
            "far",
            Transform::from_translation(DVec3::new(0.0, 0.0, -2.0)),
            Some(cube),
        )
        .unwrap();
    let r = ray([0.1, 0.2, 10.0], [0.0, 0.0, -1.0]);
    let all = scene.pick_all(&r, &PickOptions::default());
    let summary: Vec<(NodeId, f64)> = all.iter().map(|h| (h.node, h.t)).collect();
    assert_eq!(summary.len(), 4);
    let expected = [(near, 7.5), (near, 8.5), (far, 11.5), (far, 12.5)];
    for ((node, t), (en, et)) in summary.iter().zip(expected) {
        assert_eq!(*node, en);
        assert!((t - et).abs() < 1e-12);
    }
    assert_eq!(scene.pick(&r).unwrap().node, near);
    // A section at z = 0 facing the viewer (+z): everything in front of it is ignored.
    let section = PickOptions {
        clip_plane: Some(Plane::from_normal_d(DVec3::Z, 0.0).unwrap()),
        ..PickOptions::default()
    };
    let hit = scene.pick_with(&r, &section).unwrap();
    assert_eq!(hit.node, far);
    assert!((hit.t - 11.5).abs() < 1e-12);
    assert_eq!(scene.pick_all(&r, &section).len(), 2);
    // A section inside the near cube exposes its back face.
    let inside = PickOptions {
        clip_plane: Some(Plane::from_normal_d(DVec3::Z, 2.0).unwrap()),
        ..PickOptions::default()
    };
    let hit = scene.pick_with(&r, &inside).unwrap();
    assert_eq!(hit.node, near);
    assert!(!hit.front_face && (hit.t - 8.5).abs() < 1e-12);
    // The distance limit.
    let short = PickOptions {
        max_distance: 8.0,
        ..PickOptions::default()
    };
    assert_eq!(scene.pick_all(&r, &short).len(), 1);
}

#[test]
fn far_from_the_origin_local_points_stay_exact() {
    let mut scene = Scene::new();
    let cube = scene.add_mesh(unit_cube());
    let far = DVec3::new(1e5, -1e5, 1e5);
    let group = scene
        .add_node(None, "site", Transform::from_translation(far), None)
        .unwrap();
    let part = scene
        .add_node(
            Some(group),
            "part",
            Transform {
                rotation: DQuat::from_rotation_z(0.25),
                ..Transform::from_translation(DVec3::new(0.3, 0.0, 0.0))
            },
            Some(cube),
        )
        .unwrap();
    let world = scene.node(part).unwrap().world_from_local();
    let mut worst: f64 = 0.0;
    for i in 0..200 {
        let target_local = DVec3::new(
            -0.45 + 0.9 * ((i * 37) % 100) as f64 / 100.0,
            -0.45 + 0.9 * ((i * 61) % 100) as f64 / 100.0,
            0.5,
        );
        let target = world.transform_point3(target_local);
        let r = Ray::new(
            target + DVec3::new(0.01, 0.02, 50.0),
            DVec3::new(-0.01, -0.02, -50.0),
        )
        .unwrap();
        let hit = scene.pick(&r).unwrap();
        assert_eq!(hit.node, part);
        worst = worst.max((hit.point_in_local - target_local).length());
    }
    assert!(worst < 1e-4, "local point error {worst}");
    // f64 end to end keeps this far below the requirement.
    assert!(worst < 1e-9, "local point error {worst}");
}

/// A deterministic xorshift generator for the random scenes.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn vec(&mut self, lo: f64, hi: f64) -> DVec3 {
        DVec3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }
}

/// A triangle soup with shared vertices (a jittered grid folded into the unit box).
fn random_mesh(rng: &mut Rng, name: &str) -> Mesh {
    let n = 6;
    let mut positions = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            let p = DVec3::new(
                i as f64 / n as f64 - 0.5,
                rng.range(-0.3, 0.3),
                j as f64 / n as f64 - 0.5,
            );
            positions.push(p.as_vec3());
        }
    }
    let mut indices = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let a = i * (n + 1) + j;
            let (b, c, d) = (a + 1, a + n + 1, a + n + 2);
            indices.extend([a, c, b, b, c, d].map(|x| x as u32));
        }
    }
    Mesh::new(name, positions, &indices, None, [1.0; 4]).unwrap()
}

fn random_scene(rng: &mut Rng) -> Scene {
    let mut scene = Scene::new();
    let meshes: Vec<MeshId> = (0..4)
        .map(|i| {
            if i == 0 {
                scene.add_mesh(unit_cube())
            } else {
                scene.add_mesh(random_mesh(rng, &format!("m{i}")))
            }
        })
        .collect();
    let mut ids: Vec<NodeId> = Vec::new();
    for i in 0..40 {
        let parent = if ids.is_empty() || rng.next() < 0.2 {
            None
        } else {
            Some(ids[(rng.next() * ids.len() as f64) as usize])
        };
        let mut scale = rng.vec(0.3, 2.5);
        if rng.next() < 0.25 {
            scale.x = -scale.x;
        }
        if rng.next() < 0.03 {
            scale.y = 0.0;
        }
        let transform = Transform {
            translation: rng.vec(-4.0, 4.0),
            rotation: DQuat::from_axis_angle(
                rng.vec(-1.0, 1.0).try_normalize().unwrap_or(DVec3::Y),
                rng.range(0.0, 6.3),
            ),
            scale,
        };
        let mesh = (rng.next() < 0.85).then(|| meshes[(rng.next() * meshes.len() as f64) as usize]);
        let id = scene
            .add_node(parent, format!("n{i}"), transform, mesh)
            .unwrap();
        if rng.next() < 0.08 {
            scene.set_visible(id, false).unwrap();
        }
        ids.push(id);
    }
    scene
}

#[test]
fn pick_agrees_with_brute_force_on_random_hierarchies() {
    let mut rng = Rng(0x5EED_1234_ABCD_0001);
    let mut hits_seen = 0;
    for _ in 0..12 {
        let scene = random_scene(&mut rng);
        let targets: Vec<DVec3> = scene
            .nodes()
            .filter(|(_, n)| !n.world_aabb().is_empty())
            .map(|(_, n)| n.world_aabb().center())
            .collect();
        for k in 0..150 {
            let target = if k % 5 == 0 {
                rng.vec(-6.0, 6.0)
            } else {
                targets[(rng.next() * targets.len() as f64) as usize] + rng.vec(-0.7, 0.7)
            };
            let origin = rng.vec(-1.0, 1.0).normalize() * 25.0;
            let r = if k % 7 == 3 {
                // Axis-aligned, as the orthographic views shoot them, with negative zeros
                // (obvhs mishandles -0.0 unless it is cleaned).
                let axis = [DVec3::X, DVec3::Y, DVec3::Z][k % 3];
                Ray::new(target + axis * 25.0, -axis).unwrap()
            } else {
                Ray::through(origin, target).unwrap()
            };
            let reference = brute_force(&scene, &r);
            let hit = scene.pick(&r);
            match (reference.first(), &hit) {
                (None, None) => {}
                (Some(&(node, triangle, t)), Some(h)) => {
                    assert_eq!((h.node, h.triangle), (node, triangle), "ray {r:?}");
                    assert_eq!(h.t, t, "identical t");
                    check_hit_consistency(&scene, h, &r);
                    hits_seen += 1;
                }
                _ => panic!(
                    "ray {r:?}: reference {:?} vs pick {:?}",
                    reference.first(),
                    hit
                ),
            }
            assert_eq!(pick_all_of(&scene, &r), reference);
        }
    }
    assert!(hits_seen > 500, "the rays should mostly hit: {hits_seen}");
}

#[test]
fn edits_keep_pick_and_reference_in_agreement() {
    let mut rng = Rng(0xFACE_FEED_0000_0042);
    let mut scene = random_scene(&mut rng);
    let ids: Vec<NodeId> = scene.nodes().map(|(id, _)| id).collect();
    // Nudges refit the top level; far moves grow it past the limit and rebuild it, as
    // reparenting, hiding and removing do.
    for step in 0..120 {
        let id = ids[(rng.next() * ids.len() as f64) as usize];
        let Some(node) = scene.node(id) else {
            continue;
        };
        if step % 2 == 1 {
            let mut t = *node.local_transform();
            t.translation += if step % 10 == 9 {
                rng.vec(-20.0, 20.0)
            } else {
                rng.vec(-0.05, 0.05)
            };
            scene.set_local_transform(id, t).unwrap();
            check_after_edit(&scene, &mut rng);
            continue;
        }
        match (step / 2) % 4 {
            0 => scene
                .set_local_transform(id, Transform::from_translation(rng.vec(-3.0, 3.0)))
                .unwrap(),
            1 => {
                let other = ids[(rng.next() * ids.len() as f64) as usize];
                let _ = scene.reparent(id, scene.node(other).map(|_| other), rng.next() < 0.5);
            }
            2 => scene.set_visible(id, rng.next() < 0.7).unwrap(),
            _ => {
                if rng.next() < 0.3 {
                    scene.remove(id).unwrap();
                }
            }
        }
        check_after_edit(&scene, &mut rng);
    }
}

/// Picks and pick_all against brute force, and the cached visible box against the union of
/// the shown nodes' boxes.
fn check_after_edit(scene: &Scene, rng: &mut Rng) {
    for _ in 0..20 {
        let r = Ray::through(rng.vec(-1.0, 1.0).normalize() * 25.0, rng.vec(-3.0, 3.0)).unwrap();
        let reference = brute_force(scene, &r);
        let got = scene.pick(&r).map(|h| (h.node, h.triangle, h.t));
        assert_eq!(got, reference.first().copied());
        assert_eq!(pick_all_of(scene, &r), reference);
    }
    let union = scene
        .nodes()
        .filter(|(_, n)| n.effectively_visible())
        .fold(riss_math::DAabb::EMPTY, |b, (_, n)| {
            b.union(&n.world_aabb())
        });
    assert_eq!(scene.visible_world_aabb(), union);
}

/// Every hit of `ray` as (node, triangle, t), nearest first.
fn pick_all_of(scene: &Scene, ray: &Ray) -> Vec<(NodeId, u32, f64)> {
    scene
        .pick_all(ray, &PickOptions::default())
        .iter()
        .map(|h| (h.node, h.triangle, h.t))
        .collect()
}

/// Thin cylinders lying across the axes (their side triangles are slivers whose boxes are
/// almost all empty) among small axis-aligned ones, as one mesh.
fn sliver_mesh(rng: &mut Rng) -> Mesh {
    sliver_mesh_at(rng, DVec3::ZERO)
}

/// [`sliver_mesh`] with its local coordinates moved by `offset`.
fn sliver_mesh_at(rng: &mut Rng, offset: DVec3) -> Mesh {
    let segments = 24;
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for i in 0..30 {
        let axis = if i % 3 == 0 {
            [DVec3::X, DVec3::Y, DVec3::Z][i / 3 % 3]
        } else {
            rng.vec(-1.0, 1.0).try_normalize().unwrap_or(DVec3::X)
        };
        let rotation = DQuat::from_rotation_arc(DVec3::Z, axis);
        let start = offset + rng.vec(-3.0, 3.0);
        let (radius, length) = (rng.range(0.01, 0.05), rng.range(3.0, 6.0));
        let base = positions.len() as u32;
        for k in 0..segments {
            let angle = k as f64 / segments as f64 * std::f64::consts::TAU;
            for z in [0.0, length] {
                let local = DVec3::new(radius * angle.cos(), radius * angle.sin(), z);
                positions.push((start + rotation * local).as_vec3());
            }
        }
        for k in 0..segments as u32 {
            let next = (k + 1) % segments as u32;
            let (a, b, c, d) = (
                base + 2 * k,
                base + 2 * k + 1,
                base + 2 * next,
                base + 2 * next + 1,
            );
            indices.extend([a, c, b, b, c, d]);
        }
    }
    Mesh::new("slivers", positions, &indices, None, [1.0; 4]).unwrap()
}

#[test]
fn sliver_triangles_split_in_the_bvh_are_picked_and_listed_once() {
    let mut rng = Rng(0x511_7E25_0000_0001);
    let mesh = sliver_mesh(&mut rng);
    assert!(
        mesh.bvh_reference_count() > mesh.triangle_count() * 3 / 2,
        "the diagonal slivers should be split: {} references for {} triangles",
        mesh.bvh_reference_count(),
        mesh.triangle_count()
    );
    let mut scene = Scene::new();
    let id = scene.add_mesh(mesh);
    scene
        .add_node(None, "slivers", Transform::IDENTITY, Some(id))
        .unwrap();
    // Rays from all around, aimed near vertices of the cylinders (so that most pass
    // close to slivers), against every triangle tested in turn.
    let check = |scene: &Scene, rng: &mut Rng| {
        let positions = scene.mesh(id).unwrap().positions().to_vec();
        let mut hits = 0;
        for _ in 0..400 {
            let near = positions[(rng.next() * positions.len() as f64) as usize].as_dvec3();
            let target = near + rng.vec(-0.05, 0.05);
            let r = Ray::through(rng.vec(-1.0, 1.0).normalize() * 20.0, target).unwrap();
            let reference = brute_force(scene, &r);
            let got = scene.pick(&r).map(|h| (h.node, h.triangle, h.t));
            assert_eq!(got, reference.first().copied(), "ray {r:?}");
            hits += usize::from(got.is_some());
            assert_eq!(pick_all_of(scene, &r), reference, "ray {r:?}");
        }
        hits
    };
    let hits = check(&scene, &mut rng);
    assert!(hits > 100, "most rays should hit the slivers: {hits}");
    // Moving vertices refits the split tree (each reference takes its whole triangle's
    // box); picks still agree.
    let moved: Vec<(u32, Vec3)> = (0..40)
        .map(|v| {
            let p = scene.mesh(id).unwrap().positions()[v as usize];
            (v, p + rng.vec(-0.05, 0.05).as_vec3())
        })
        .collect();
    scene.edit_mesh(id, |m| m.move_vertices(&moved)).unwrap();
    check(&scene, &mut rng);
}

#[test]
fn sliver_pieces_far_from_the_local_origin_still_hold_their_triangles() {
    // Coordinates near 5000: an f32 ulp there (5e-4) is larger than the BVH's padding for
    // a 10-unit mesh (1e-4), so the rounding of the clipped pieces' corners is not
    // covered by the padding alone.
    let mut rng = Rng(0x511_7E25_0000_0002);
    let offset = DVec3::new(5000.0, -3000.0, 2000.0);
    let mesh = sliver_mesh_at(&mut rng, offset);
    assert!(mesh.bvh_reference_count() > mesh.triangle_count() * 3 / 2);
    let positions = mesh.positions().to_vec();
    let mut scene = Scene::new();
    let id = scene.add_mesh(mesh);
    scene
        .add_node(None, "far", Transform::from_translation(-offset), Some(id))
        .unwrap();
    let mut hits = 0;
    for _ in 0..600 {
        let near = positions[(rng.next() * positions.len() as f64) as usize].as_dvec3() - offset;
        let r = Ray::through(
            rng.vec(-1.0, 1.0).normalize() * 20.0,
            near + rng.vec(-0.03, 0.03),
        )
        .unwrap();
        let reference = brute_force(&scene, &r);
        let got = scene.pick(&r).map(|h| (h.node, h.triangle, h.t));
        assert_eq!(got, reference.first().copied(), "ray {r:?}");
        assert_eq!(pick_all_of(&scene, &r), reference, "ray {r:?}");
        hits += usize::from(got.is_some());
    }
    assert!(hits > 150, "most rays should hit: {hits}");
}
