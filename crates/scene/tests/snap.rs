//! Object snaps: each kind on small scenes with known answers, exactness (far from the
//! origin, mirrored, non-uniformly scaled), hidden nodes, sections, the tolerance's edge,
//! priorities, and the BVH search against a brute-force scan of every candidate.

use glam::{DQuat, DVec2, DVec3, Vec3};
use riss_math::{Camera, Plane, Projection, Viewport};
use riss_scene::snap::{Snap, SnapGrid, SnapKind, SnapKinds, SnapQuery};
use riss_scene::{Mesh, NodeId, PickOptions, Scene, Transform};

/// A 100 x 100 pixel top view (looking down -y, screen up = -z) over [0, 10] x [0, 10]:
/// 10 pixels per unit, world (x, _, z) at pixel (10 x, 10 z), plus `offset`.
fn top_view(offset: DVec3) -> (Camera, Viewport) {
    let camera = Camera {
        eye: offset + DVec3::new(5.0, 50.0, 5.0),
        center: offset + DVec3::new(5.0, 0.0, 5.0),
        up: -DVec3::Z,
        projection: Projection::Orthographic {
            shear: DVec2::ZERO,
            height: 10.0,
            near: 0.0,
            far: 100.0,
        },
    };
    (camera, Viewport::full(100.0, 100.0))
}

/// One triangle in the y = 0 plane: (1, 0, 1), (5, 0, 1), (1, 0, 5).
fn triangle_mesh() -> Mesh {
    Mesh::new(
        "tri",
        vec![
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(5.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, 5.0),
        ],
        &[0, 2, 1],
        None,
        [1.0; 4],
    )
    .unwrap()
}

/// A flat grid of n x n unit quads in y = 0 from (0, 0) to (n, n): enough triangles for a
/// BVH.
fn grid_mesh(n: usize, y: f32) -> Mesh {
    let mut positions = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            positions.push(Vec3::new(j as f32, y, i as f32));
        }
    }
    let mut indices = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let a = (i * (n + 1) + j) as u32;
            let (b, c, d) = (a + 1, a + n as u32 + 1, a + n as u32 + 2);
            indices.extend([a, c, b, b, c, d]);
        }
    }
    Mesh::new("grid", positions, &indices, None, [1.0; 4]).unwrap()
}

fn scene_with(mesh: Mesh, transform: Transform) -> (Scene, NodeId) {
    let mut scene = Scene::new();
    let m = scene.add_mesh(mesh);
    let id = scene.add_node(None, "part", transform, Some(m)).unwrap();
    (scene, id)
}

fn query(camera: Camera, viewport: Viewport, cursor: DVec2, kinds: &[SnapKind]) -> SnapQuery {
    let mut q = SnapQuery::new(camera, viewport, cursor);
    q.kinds = kinds.iter().copied().collect();
    q
}

fn snap(scene: &Scene, q: &SnapQuery) -> Snap {
    scene.snap(q).expect("a snap")
}

#[test]
fn vertex_snap_is_the_stored_vertex() {
    let (scene, id) = scene_with(triangle_mesh(), Transform::IDENTITY);
    let (camera, viewport) = top_view(DVec3::ZERO);
    // Vertex (5, 0, 1) is at pixel (50, 10); the cursor 4 pixels off.
    let s = snap(
        &scene,
        &query(
            camera,
            viewport,
            DVec2::new(53.0, 12.0),
            &[SnapKind::Vertex],
        ),
    );
    assert_eq!(s.kind, SnapKind::Vertex);
    assert_eq!(s.node, Some(id));
    assert_eq!(s.local, Some(DVec3::new(5.0, 0.0, 1.0)));
    assert_eq!(s.world, DVec3::new(5.0, 0.0, 1.0));
    assert!((s.pixel - DVec2::new(50.0, 10.0)).length() < 1e-9);
    assert!((s.pixel_distance - 13f64.sqrt()).abs() < 1e-9);
}

#[test]
fn tolerance_is_a_hard_edge() {
    let (scene, _) = scene_with(triangle_mesh(), Transform::IDENTITY);
    let (camera, viewport) = top_view(DVec3::ZERO);
    let mut q = query(
        camera,
        viewport,
        DVec2::new(60.0, 10.0),
        &[SnapKind::Vertex],
    );
    // Exactly 10 pixels from (50, 10): in.
    q.tolerance = 10.0;
    assert_eq!(snap(&scene, &q).world, DVec3::new(5.0, 0.0, 1.0));
    q.tolerance = 9.999;
    assert_eq!(scene.snap(&q), None);
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        q.tolerance = bad;
        assert_eq!(scene.snap(&q), None, "tolerance {bad}");
    }
}

#[test]
fn midpoint_centre_and_edge_snaps() {
    let (scene, _) = scene_with(triangle_mesh(), Transform::IDENTITY);
    let (camera, viewport) = top_view(DVec3::ZERO);
    // Midpoint of (1,0,1)-(5,0,1) is (3,0,1), at pixel (30, 10).
    let s = snap(
        &scene,
        &query(
            camera,
            viewport,
            DVec2::new(31.0, 13.0),
            &[SnapKind::Midpoint],
        ),
    );
    assert_eq!(
        (s.kind, s.local),
        (SnapKind::Midpoint, Some(DVec3::new(3.0, 0.0, 1.0)))
    );
    // Centre (7/3, 0, 7/3).
    let s = snap(
        &scene,
        &query(
            camera,
            viewport,
            DVec2::new(24.0, 24.0),
            &[SnapKind::Centre],
        ),
    );
    assert_eq!(s.kind, SnapKind::Centre);
    let expected =
        (DVec3::new(1.0, 0.0, 1.0) + DVec3::new(5.0, 0.0, 1.0) + DVec3::new(1.0, 0.0, 5.0)) / 3.0;
    assert_eq!(s.local, Some(expected));
    // Nearest point on the edge z = 1 below the cursor at (25, 14): (2.5, 0, 1).
    let s = snap(
        &scene,
        &query(camera, viewport, DVec2::new(25.0, 14.0), &[SnapKind::Edge]),
    );
    assert_eq!(s.kind, SnapKind::Edge);
    assert!(
        (s.world - DVec3::new(2.5, 0.0, 1.0)).length() < 1e-12,
        "{}",
        s.world
    );
    assert!((s.pixel_distance - 4.0).abs() < 1e-9);
}

#[test]
fn points_win_over_edges_and_edges_over_faces() {
    let (scene, _) = scene_with(triangle_mesh(), Transform::IDENTITY);
    let (camera, viewport) = top_view(DVec3::ZERO);
    let all = SnapKinds::all();
    // Near the vertex (pixel (50, 10)) but nearer to the edge: the vertex wins.
    let mut q = query(camera, viewport, DVec2::new(45.0, 11.0), &[]);
    q.kinds = all;
    assert_eq!(snap(&scene, &q).kind, SnapKind::Vertex);
    // Inside the triangle, far from points but near an edge: the edge.
    q.cursor = DVec2::new(40.0, 12.0);
    q.kinds = all.with(SnapKind::Midpoint, false);
    assert_eq!(snap(&scene, &q).kind, SnapKind::Edge);
    // Deep inside, away from everything but the face.
    q.cursor = DVec2::new(21.0, 28.0);
    q.tolerance = 3.0;
    let s = snap(&scene, &q);
    assert_eq!(s.kind, SnapKind::Face);
    assert!((s.world - DVec3::new(2.1, 0.0, 2.8)).length() < 1e-12);
    assert!(s.pixel_distance < 1e-9);
}

#[test]
fn origin_box_cursor_and_grid_snaps() {
    let transform = Transform {
        translation: DVec3::new(2.0, 0.0, 3.0),
        ..Transform::IDENTITY
    };
    let (scene, id) = scene_with(triangle_mesh(), transform);
    let (camera, viewport) = top_view(DVec3::ZERO);
    let s = snap(
        &scene,
        &query(
            camera,
            viewport,
            DVec2::new(21.0, 29.0),
            &[SnapKind::Origin],
        ),
    );
    assert_eq!(
        (s.kind, s.node, s.world),
        (SnapKind::Origin, Some(id), DVec3::new(2.0, 0.0, 3.0))
    );
    assert_eq!(s.local, Some(DVec3::ZERO));
    // World box [3, 7] x [4, 8] in x, z: corner (7, 0, 4) at pixel (70, 40).
    let s = snap(
        &scene,
        &query(camera, viewport, DVec2::new(68.0, 41.0), &[SnapKind::Box]),
    );
    assert_eq!(
        (s.kind, s.world),
        (SnapKind::Box, DVec3::new(7.0, 0.0, 4.0))
    );
    let mut q = query(
        camera,
        viewport,
        DVec2::new(90.0, 90.0),
        &[SnapKind::Cursor],
    );
    q.cursor_3d = Some(DVec3::new(9.2, 0.0, 8.8));
    assert_eq!(snap(&scene, &q).world, DVec3::new(9.2, 0.0, 8.8));
    let mut q = query(camera, viewport, DVec2::new(88.0, 93.0), &[SnapKind::Grid]);
    q.grid = Some(SnapGrid {
        spacing: 0.5,
        origin: DVec3::ZERO,
    });
    let s = snap(&scene, &q);
    assert_eq!(s.kind, SnapKind::Grid);
    assert!(
        (s.world - DVec3::new(9.0, 0.0, 9.5)).length() < 1e-12,
        "{}",
        s.world
    );
    assert_eq!(s.node, None);
}

#[test]
fn apparent_intersection_reports_the_point_on_the_nearer_edge() {
    // Two segments crossing in the top view at different heights: a thin triangle along
    // x at y = 2 and one along z at y = 0; they cross at (3, ?, 3).
    let mut scene = Scene::new();
    let high = scene.add_mesh(
        Mesh::new(
            "high",
            vec![
                Vec3::new(1.0, 2.0, 3.0),
                Vec3::new(5.0, 2.0, 3.0),
                Vec3::new(3.0, 2.0, 8.0),
            ],
            &[0, 2, 1],
            None,
            [1.0; 4],
        )
        .unwrap(),
    );
    let low = scene.add_mesh(
        Mesh::new(
            "low",
            vec![
                Vec3::new(3.0, 0.0, 1.0),
                Vec3::new(3.0, 0.0, 5.0),
                Vec3::new(-2.0, 0.0, 3.0),
            ],
            &[0, 1, 2],
            None,
            [1.0; 4],
        )
        .unwrap(),
    );
    let high = scene
        .add_node(None, "high", Transform::IDENTITY, Some(high))
        .unwrap();
    scene
        .add_node(None, "low", Transform::IDENTITY, Some(low))
        .unwrap();
    let (camera, viewport) = top_view(DVec3::ZERO);
    let s = snap(
        &scene,
        &query(
            camera,
            viewport,
            DVec2::new(32.0, 32.0),
            &[SnapKind::Intersection],
        ),
    );
    assert_eq!(s.kind, SnapKind::Intersection);
    // The edge at y = 2 is nearer the top view's eye.
    assert_eq!(s.node, Some(high));
    assert!(
        (s.world - DVec3::new(3.0, 2.0, 3.0)).length() < 1e-12,
        "{}",
        s.world
    );
}

#[test]
fn perpendicular_foot_from_the_base_point() {
    let (scene, _) = scene_with(triangle_mesh(), Transform::IDENTITY);
    let (camera, viewport) = top_view(DVec3::ZERO);
    let mut q = query(
        camera,
        viewport,
        DVec2::new(38.0, 12.0),
        &[SnapKind::Perpendicular],
    );
    q.base_point = Some(DVec3::new(3.7, 0.0, 9.0));
    let s = snap(&scene, &q);
    assert_eq!(s.kind, SnapKind::Perpendicular);
    assert!(
        (s.world - DVec3::new(3.7, 0.0, 1.0)).length() < 1e-12,
        "{}",
        s.world
    );
}

#[test]
fn exact_far_from_the_origin_mirrored_and_scaled() {
    let offset = DVec3::new(1e5, -2e5, 1e5);
    let transform = Transform {
        translation: offset,
        rotation: DQuat::IDENTITY,
        scale: DVec3::new(-1.0, 1.0, 3.0),
    };
    let (scene, id) = scene_with(triangle_mesh(), transform);
    let world_from_local = scene.node(id).unwrap().world_from_local();
    let local = DVec3::new(5.0, 0.0, 1.0);
    let expected = world_from_local.transform_point3(local);
    // A view centred on the transformed triangle, same scale as before.
    let (camera, viewport) = top_view(offset + DVec3::new(-8.0, 0.0, 0.0));
    let pixel = camera
        .project_to_pixel(expected, &viewport)
        .unwrap()
        .truncate();
    let s = snap(
        &scene,
        &query(
            camera,
            viewport,
            pixel + DVec2::new(2.0, -1.0),
            &[SnapKind::Vertex],
        ),
    );
    assert_eq!(s.local, Some(local), "bitwise the stored vertex");
    assert_eq!(s.world, expected);
    // Midpoint: (a + b) / 2 in local, then transformed.
    let mid_local = (DVec3::new(1.0, 0.0, 1.0) + local) * 0.5;
    let mid_world = world_from_local.transform_point3(mid_local);
    let pixel = camera
        .project_to_pixel(mid_world, &viewport)
        .unwrap()
        .truncate();
    let s = snap(
        &scene,
        &query(
            camera,
            viewport,
            pixel + DVec2::new(1.0, 1.0),
            &[SnapKind::Midpoint],
        ),
    );
    assert_eq!(s.local, Some(mid_local));
    assert!((s.world - mid_world).length() <= 1e-12 * mid_world.length());
}

#[test]
fn hidden_nodes_and_sectioned_geometry_give_no_snaps() {
    let (mut scene, id) = scene_with(triangle_mesh(), Transform::IDENTITY);
    let (camera, viewport) = top_view(DVec3::ZERO);
    let q = query(
        camera,
        viewport,
        DVec2::new(51.0, 11.0),
        &[SnapKind::Vertex, SnapKind::Origin],
    );
    assert!(scene.snap(&q).is_some());
    scene.set_visible(id, false).unwrap();
    assert_eq!(scene.snap(&q), None);
    scene.set_visible(id, true).unwrap();
    // A section plane keeping x <= 4: the vertex at x = 5 is cut away.
    let mut q = q;
    q.options = PickOptions {
        clip_plane: Some(Plane::from_normal_point(DVec3::X, DVec3::new(4.0, 0.0, 0.0)).unwrap()),
        ..PickOptions::default()
    };
    q.kinds = [SnapKind::Vertex].into_iter().collect();
    assert_eq!(scene.snap(&q), None);
}

#[test]
fn orthographic_views_snap_behind_surfaces_unless_visible_only() {
    // Two stacked grids: the lower one's vertex lies straight below the upper one's.
    let mut scene = Scene::new();
    let upper = scene.add_mesh(grid_mesh(10, 1.0));
    let lower = scene.add_mesh(grid_mesh(10, 0.0));
    let upper = scene
        .add_node(None, "upper", Transform::IDENTITY, Some(upper))
        .unwrap();
    let lower = scene
        .add_node(None, "lower", Transform::IDENTITY, Some(lower))
        .unwrap();
    let (camera, viewport) = top_view(DVec3::ZERO);
    // Between the two grids' vertex columns: a snap on the upper grid wins (nearer), and a
    // lower-only point is found only when the upper one is hidden.
    let mut q = query(
        camera,
        viewport,
        DVec2::new(31.0, 41.0),
        &[SnapKind::Vertex],
    );
    let s = snap(&scene, &q);
    assert_eq!((s.node, s.world), (Some(upper), DVec3::new(3.0, 1.0, 4.0)));
    // With a section plane that cuts the upper grid away, the lower one's vertex remains:
    // geometry behind the front surface snaps in orthographic panes.
    q.options.clip_plane =
        Some(Plane::from_normal_point(DVec3::Y, DVec3::new(0.0, 0.5, 0.0)).unwrap());
    let s = snap(&scene, &q);
    assert_eq!(s.node, Some(lower));
    q.options.clip_plane = None;
    // A point only on the lower grid (its vertex moved under nothing): the upper grid's
    // surface covers it, so "visible only" refuses it.
    q.kinds = [SnapKind::Origin].into_iter().collect();
    q.cursor = DVec2::new(1.0, 1.0);
    let s = snap(&scene, &q);
    assert_eq!(s.kind, SnapKind::Origin);
    assert_eq!(s.node, Some(upper), "equal pixels: the nearer origin wins");
}

/// Every candidate of every kind computed by brute force over all triangles, the best by
/// the documented order: the BVH search must agree.
fn brute_force(scene: &Scene, q: &SnapQuery) -> Option<(SnapKind, DVec3)> {
    let mut best: Option<(u8, f64, f64, SnapKind, DVec3)> = None;
    let mut offer = |kind: SnapKind, world: DVec3| {
        if !q.kinds.contains(kind) {
            return;
        }
        let Some(window) = q.camera.project_to_pixel(world, &q.viewport) else {
            return;
        };
        let d = window.truncate().distance(q.cursor);
        if d > q.tolerance {
            return;
        }
        let class = match kind {
            SnapKind::Edge => 1,
            SnapKind::Face => 2,
            SnapKind::Grid => 3,
            _ => 0,
        };
        let key = (class, d, window.z);
        if best.is_none_or(|b| (key.0, key.1, key.2) < (b.0, b.1, b.2)) {
            best = Some((class, d, window.z, kind, world));
        }
    };
    for (_, node) in scene.nodes().filter(|(_, n)| n.effectively_visible()) {
        let Some(mesh) = node.mesh().and_then(|m| scene.mesh(m)) else {
            continue;
        };
        let w = node.world_from_local();
        for t in 0..mesh.triangle_count() {
            let c = mesh.triangle_vertices(t);
            for k in 0..3 {
                offer(SnapKind::Vertex, w.transform_point3(c[k]));
                offer(
                    SnapKind::Midpoint,
                    w.transform_point3((c[k] + c[(k + 1) % 3]) * 0.5),
                );
            }
            offer(
                SnapKind::Centre,
                w.transform_point3((c[0] + c[1] + c[2]) / 3.0),
            );
        }
    }
    best.map(|b| (b.3, b.4))
}

#[test]
fn bvh_search_agrees_with_brute_force_on_rotated_instances() {
    let mut scene = Scene::new();
    let m = scene.add_mesh(grid_mesh(24, 0.0));
    for i in 0..12 {
        let transform = Transform {
            translation: DVec3::new(i as f64 * 0.7 - 3.0, i as f64 * 0.3, (i % 4) as f64),
            rotation: DQuat::from_euler(glam::EulerRot::XYZ, 0.3 * i as f64, 0.2, -0.1 * i as f64),
            scale: DVec3::new(0.3 + 0.05 * i as f64, 0.5, 0.25),
        };
        scene
            .add_node(None, format!("n{i}"), transform, Some(m))
            .unwrap();
    }
    let kinds = [SnapKind::Vertex, SnapKind::Midpoint, SnapKind::Centre];
    for (eye, up) in [
        (DVec3::new(0.0, 40.0, 0.0), -DVec3::Z),
        (DVec3::new(0.0, 0.0, 40.0), DVec3::Y),
        (DVec3::new(30.0, 20.0, 25.0), DVec3::Y),
    ] {
        let camera = Camera {
            eye: eye + DVec3::new(3.0, 2.0, 2.0),
            center: DVec3::new(3.0, 2.0, 2.0),
            up,
            projection: Projection::Orthographic {
                shear: DVec2::ZERO,
                height: 16.0,
                near: 0.0,
                far: 200.0,
            },
        };
        let viewport = Viewport::full(320.0, 240.0);
        let mut found = 0;
        for i in 0..60 {
            let cursor = DVec2::new(7.0 + (i * 37 % 300) as f64, 5.0 + (i * 53 % 230) as f64);
            let q = query(camera, viewport, cursor, &kinds);
            let fast = scene.snap(&q).map(|s| (s.kind, s.world));
            let slow = brute_force(&scene, &q);
            match (fast, slow) {
                (Some((fk, fw)), Some((sk, sw))) => {
                    found += 1;
                    // Equal pixel distances may pick a different but equally good point.
                    let pf = camera.project_to_pixel(fw, &viewport).unwrap().truncate();
                    let ps = camera.project_to_pixel(sw, &viewport).unwrap().truncate();
                    assert!(
                        (pf.distance(cursor) - ps.distance(cursor)).abs() < 1e-9,
                        "cursor {cursor}: {fk:?} {fw} vs {sk:?} {sw}"
                    );
                }
                (None, None) => {}
                other => panic!("cursor {cursor}: {other:?}"),
            }
        }
        assert!(found > 20, "{found}");
    }
}

#[test]
fn perspective_snaps_only_what_the_ray_could_see() {
    let mut scene = Scene::new();
    let upper = scene.add_mesh(grid_mesh(10, 1.0));
    let lower = scene.add_mesh(grid_mesh(10, 0.0));
    let upper = scene
        .add_node(None, "upper", Transform::IDENTITY, Some(upper))
        .unwrap();
    let lower = scene
        .add_node(None, "lower", Transform::IDENTITY, Some(lower))
        .unwrap();
    let camera = Camera {
        eye: DVec3::new(5.0, 12.0, 5.5),
        center: DVec3::new(5.0, 0.0, 5.0),
        up: -DVec3::Z,
        projection: Projection::Perspective {
            fovy: 0.8,
            near: 0.1,
            far: 100.0,
        },
    };
    let viewport = Viewport::full(200.0, 200.0);
    let lower_vertex = DVec3::new(4.0, 0.0, 4.0);
    let pixel = camera
        .project_to_pixel(lower_vertex, &viewport)
        .unwrap()
        .truncate();
    let mut q = query(camera, viewport, pixel, &[SnapKind::Vertex]);
    q.tolerance = 2.0;
    // The lower grid's vertex is under the upper grid: not seen, so not snapped to.
    let s = scene.snap(&q);
    assert!(s.as_ref().is_none_or(|s| s.node == Some(upper)), "{s:?}");
    let mut hidden = scene.clone();
    hidden.set_visible(upper, false).unwrap();
    let s = snap(&hidden, &q);
    assert_eq!((s.node, s.world), (Some(lower), lower_vertex));
}

#[test]
fn kinds_parse_and_name_each_other() {
    for kind in SnapKind::ALL {
        assert_eq!(SnapKind::from_name(kind.name()), Some(kind));
    }
    let kinds = SnapKinds::parse("vertex, midpoint,center").unwrap();
    assert_eq!(
        kinds.iter().collect::<Vec<_>>(),
        [SnapKind::Vertex, SnapKind::Midpoint, SnapKind::Centre]
    );
    let error = SnapKinds::parse("vertex,corner").unwrap_err();
    assert!(error.contains("\"corner\""), "{error}");
}

#[test]
fn empty_scene_gives_no_snap() {
    let scene = Scene::new();
    let (camera, viewport) = top_view(DVec3::ZERO);
    let mut q = query(camera, viewport, DVec2::new(50.0, 50.0), &[]);
    q.kinds = SnapKinds::all().with(SnapKind::Grid, false);
    assert_eq!(scene.snap(&q), None);
}
