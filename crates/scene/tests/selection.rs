//! Triangle selection: set operations, ray and rectangle selection.

use glam::{DVec2, DVec3, Vec3};
use riss_math::{Camera, Plane, Projection, Ray, Viewport};
use riss_scene::selection::{
    RectMode, RectQuery, SelectMode, TriangleSelection, TriangleSet, triangle_overlaps_rect,
};
use riss_scene::{Mesh, NodeId, PickOptions, Scene, Transform};

#[test]
fn triangle_set_operations() {
    let mut set = TriangleSet::new(130);
    assert!(set.is_empty());
    assert!(set.set(3, true) && !set.set(3, true));
    assert!(set.set(129, true));
    assert!(!set.set(130, true), "out of range is ignored");
    assert!(set.toggle(64));
    assert_eq!(set.iter().collect::<Vec<_>>(), vec![3, 64, 129]);
    assert!(set.toggle(64) && !set.contains(64));
    set.invert();
    assert_eq!(set.len(), 128);
    assert!(!set.contains(3) && !set.contains(129) && set.contains(0) && set.contains(128));
    assert_eq!(
        set.iter().count(),
        128,
        "no padding bits past the last triangle"
    );
    set.clear();
    assert_eq!((set.len(), set.iter().count()), (0, 0));
}

/// A flat grid of n x n quads (2 triangles each) in the y = 0 plane, from (0,0) to (n,n),
/// triangle 2 (i n + j) and 2 (i n + j) + 1 covering the quad at x in [j, j+1], z in [i, i+1].
fn grid(n: usize) -> Mesh {
    let mut positions = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            positions.push(Vec3::new(j as f32, 0.0, i as f32));
        }
    }
    let mut indices = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let a = (i * (n + 1) + j) as u32;
            let (b, c, d) = (a + 1, a + n as u32 + 1, a + n as u32 + 2);
            // Counter-clockwise seen from +y.
            indices.extend([a, c, b, b, c, d]);
        }
    }
    Mesh::new("grid", positions, &indices, None, [1.0; 4]).unwrap()
}

/// The top view over the grid: 1 world unit = 10 pixels, world (0, 0, 0) at pixel (0, 0).
fn top_camera() -> (Camera, Viewport) {
    let camera = Camera {
        eye: DVec3::new(5.0, 10.0, 5.0),
        center: DVec3::new(5.0, 0.0, 5.0),
        up: -DVec3::Z,
        projection: Projection::Orthographic {
            shear: DVec2::ZERO,
            height: 10.0,
            near: 0.0,
            far: 20.0,
        },
    };
    (camera, Viewport::full(100.0, 100.0))
}

fn setup() -> (Scene, NodeId) {
    let mut scene = Scene::new();
    let mesh = scene.add_mesh(grid(10));
    let node = scene
        .add_node(None, "grid", Transform::IDENTITY, Some(mesh))
        .unwrap();
    (scene, node)
}

#[test]
fn select_by_ray_with_modes() {
    let (scene, node) = setup();
    let mut selection = TriangleSelection::new();
    let down = |x: f64, z: f64| Ray::new(DVec3::new(x, 5.0, z), -DVec3::Y).unwrap();
    let options = PickOptions::default();
    // Quad (x 2..3, z 4..5) is triangles 2 * (4 * 10 + 2) = 84 (lower-left half) and 85.
    assert_eq!(
        selection.select_by_ray(&scene, node, &down(2.2, 4.2), &options, SelectMode::Replace),
        Some(84)
    );
    assert_eq!(
        selection.select_by_ray(&scene, node, &down(2.8, 4.8), &options, SelectMode::Add),
        Some(85)
    );
    assert_eq!(selection.count_in(node), 2);
    selection.select_by_ray(&scene, node, &down(2.2, 4.2), &options, SelectMode::Toggle);
    assert!(!selection.contains(node, 84) && selection.contains(node, 85));
    selection.select_by_ray(&scene, node, &down(2.8, 4.8), &options, SelectMode::Remove);
    assert_eq!(selection.count(), 0);
    selection.select_by_ray(&scene, node, &down(0.2, 0.2), &options, SelectMode::Add);
    selection.select_by_ray(&scene, node, &down(9.8, 9.8), &options, SelectMode::Replace);
    assert_eq!(
        selection.get(node).unwrap().iter().collect::<Vec<_>>(),
        vec![199]
    );
    selection.invert(&scene, node);
    assert_eq!(selection.count_in(node), 199);
    assert_eq!(
        selection.select_by_ray(&scene, node, &down(20.0, 20.0), &options, SelectMode::Add),
        None
    );
    selection.clear();
    assert_eq!(selection.nodes().count(), 0);
}

#[test]
fn rectangle_selection_inside_and_touching() {
    let (scene, node) = setup();
    let (camera, viewport) = top_camera();
    let options = PickOptions::default();
    let mut selection = TriangleSelection::new();
    // Pixels (19, 19)-(41, 31) cover world x in [1.9, 4.1], z in [1.9, 3.1]: wholly
    // inside are the quads x 2..4, z 2..3 (2 quads, 4 triangles).
    let query = RectQuery {
        options,
        ..RectQuery::new(
            camera,
            viewport,
            DVec2::new(41.0, 31.0),
            DVec2::new(19.0, 19.0),
        )
    };
    let inside = selection.select_in_rect(&scene, node, &query, SelectMode::Replace);
    assert_eq!(inside, vec![44, 45, 46, 47]);
    // Touching: quads x 1..5, z 1..4 touch it (4 x 3 quads = 24 triangles), minus the
    // corner halves the rectangle misses.
    let query = RectQuery {
        corner_a: DVec2::new(19.0, 19.0),
        corner_b: DVec2::new(41.0, 31.0),
        mode: RectMode::Touching,
        ..query
    };
    let touching = riss_scene::selection::triangles_in_rect(&scene, node, &query);
    assert!(touching.len() > inside.len());
    for t in &inside {
        assert!(touching.contains(t));
    }
    // Every touching triangle has a corner or its area within one quad of the rectangle.
    let mesh = scene
        .mesh(scene.node(node).unwrap().mesh().unwrap())
        .unwrap();
    for &t in &touching {
        let [a, b, c] = mesh.triangle_vertices(t as usize);
        let min = a.min(b).min(c);
        let max = a.max(b).max(c);
        assert!(
            max.x >= 1.9 && min.x <= 4.1 && max.z >= 1.9 && min.z <= 3.1,
            "triangle {t}"
        );
    }
    assert_eq!(selection.count_in(node), 4);
}

#[test]
fn visible_only_skips_occluded_triangles() {
    let (mut scene, node) = setup();
    // A roof over x in [0, 5] hides the left half of the grid from the top view.
    let mut roof = grid(1);
    roof = Mesh::new(
        "roof",
        roof.positions().iter().map(|p| *p * 5.0).collect(),
        &roof.triangles().concat(),
        None,
        [1.0; 4],
    )
    .unwrap();
    let roof_mesh = scene.add_mesh(roof);
    scene
        .add_node(
            None,
            "roof",
            Transform::from_translation(DVec3::new(0.0, 1.0, 0.0)),
            Some(roof_mesh),
        )
        .unwrap();
    let (camera, viewport) = top_camera();
    let query = RectQuery::new(camera, viewport, DVec2::ZERO, DVec2::new(100.0, 100.0));
    let everything = |visible_only| {
        let query = RectQuery {
            visible_only,
            ..query
        };
        riss_scene::selection::triangles_in_rect(&scene, node, &query)
    };
    assert_eq!(everything(false).len(), 200);
    let visible = everything(true);
    // Only triangles outside the roof's footprint (x 0..5, z 0..5: 25 quads) remain.
    assert_eq!(visible.len(), 200 - 50);
    // A section plane between the grid (y = 0) and the roof (y = 1), facing the viewer
    // above, cuts the roof away: the visibility picks then see the whole grid.
    let section = RectQuery {
        visible_only: true,
        options: PickOptions {
            clip_plane: Some(Plane::from_normal_d(DVec3::Y, 0.5).unwrap()),
            ..PickOptions::default()
        },
        ..query
    };
    assert_eq!(
        riss_scene::selection::triangles_in_rect(&scene, node, &section).len(),
        200
    );
}

#[test]
fn triangle_rectangle_overlap() {
    let tri = [
        DVec2::new(0.0, 0.0),
        DVec2::new(10.0, 0.0),
        DVec2::new(0.0, 10.0),
    ];
    assert!(triangle_overlaps_rect(
        tri,
        DVec2::new(1.0, 1.0),
        DVec2::new(2.0, 2.0)
    ));
    assert!(triangle_overlaps_rect(
        tri,
        DVec2::new(-5.0, -5.0),
        DVec2::new(20.0, 20.0)
    ));
    // Beyond the hypotenuse: the boxes overlap but the edge separates them.
    assert!(!triangle_overlaps_rect(
        tri,
        DVec2::new(6.0, 6.0),
        DVec2::new(8.0, 8.0)
    ));
    assert!(!triangle_overlaps_rect(
        tri,
        DVec2::new(11.0, 0.0),
        DVec2::new(12.0, 1.0)
    ));
}

/// Two unit squares side by side in y = 0 (sharing no vertex index but two positions, as
/// STL and OBJ repeat vertices), a square folded up by 90 degrees along the second one's
/// far edge, and a separate triangle far away.
fn parts() -> Mesh {
    let v = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    let positions = vec![
        // square A: 0..4
        v(0.0, 0.0, 0.0),
        v(1.0, 0.0, 0.0),
        v(1.0, 0.0, 1.0),
        v(0.0, 0.0, 1.0),
        // square B, its own copies of A's right edge: 4..8
        v(1.0, 0.0, 0.0),
        v(2.0, 0.0, 0.0),
        v(2.0, 0.0, 1.0),
        v(1.0, 0.0, 1.0),
        // folded square C on B's right edge (x = 2), standing up: 8..12
        v(2.0, 0.0, 0.0),
        v(2.0, 1.0, 0.0),
        v(2.0, 1.0, 1.0),
        v(2.0, 0.0, 1.0),
        // a loose triangle: 12..15
        v(9.0, 0.0, 9.0),
        v(10.0, 0.0, 9.0),
        v(9.0, 0.0, 10.0),
    ];
    let indices = [
        0, 3, 2, 0, 2, 1, // A: triangles 0, 1
        4, 7, 6, 4, 6, 5, // B: 2, 3
        8, 9, 10, 8, 10, 11, // C: 4, 5
        12, 14, 13, // loose: 6
    ];
    Mesh::new("parts", positions, &indices, None, [1.0; 4]).unwrap()
}

#[test]
fn linked_triangles_weld_by_exact_position_and_stop_at_loose_parts() {
    use riss_scene::selection::{Linking, linked_triangles};
    let mesh = parts();
    assert_eq!(
        linked_triangles(&mesh, &[0], Linking::Vertices),
        vec![0, 1, 2, 3, 4, 5]
    );
    assert_eq!(linked_triangles(&mesh, &[6], Linking::Vertices), vec![6]);
    assert_eq!(
        linked_triangles(&mesh, &[6, 3], Linking::Vertices),
        vec![0, 1, 2, 3, 4, 5, 6]
    );
    // A 30 degree crease limit stops at the 90 degree fold; 90 degrees crosses it.
    assert_eq!(
        linked_triangles(&mesh, &[0], Linking::EdgesWithin(30.0)),
        vec![0, 1, 2, 3]
    );
    assert_eq!(
        linked_triangles(&mesh, &[5], Linking::EdgesWithin(30.0)),
        vec![4, 5]
    );
    assert_eq!(
        linked_triangles(&mesh, &[0], Linking::EdgesWithin(90.0)),
        vec![0, 1, 2, 3, 4, 5]
    );
    // Seeds out of range are ignored.
    assert!(linked_triangles(&mesh, &[99], Linking::Vertices).is_empty());
}

#[test]
fn linked_triangles_agree_with_a_flood_fill_on_random_soups() {
    use riss_scene::selection::{Linking, linked_triangles};
    // Random triangles on a small integer lattice (many shared positions), checked against
    // a plain flood fill over "shares a position".
    let mut state = 12345u64;
    let mut next = |n: u64| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 33) % n
    };
    for _ in 0..20 {
        let count = 40;
        let mut positions = Vec::new();
        for _ in 0..count * 3 {
            positions.push(Vec3::new(next(6) as f32, next(6) as f32, 0.0));
        }
        let indices: Vec<u32> = (0..positions.len() as u32).collect();
        let mesh = Mesh::new("soup", positions.clone(), &indices, None, [1.0; 4]).unwrap();
        let corners = |t: usize| [positions[3 * t], positions[3 * t + 1], positions[3 * t + 2]];
        let seed = next(count as u64) as usize;
        let mut reached = vec![false; count];
        reached[seed] = true;
        let mut stack = vec![seed];
        while let Some(t) = stack.pop() {
            let around = corners(t);
            for (u, seen) in reached.iter_mut().enumerate() {
                if !*seen && around.iter().any(|p| corners(u).contains(p)) {
                    *seen = true;
                    stack.push(u);
                }
            }
        }
        let expected: Vec<u32> = (0..count as u32).filter(|&t| reached[t as usize]).collect();
        assert_eq!(
            linked_triangles(&mesh, &[seed as u32], Linking::Vertices),
            expected
        );
    }
}
