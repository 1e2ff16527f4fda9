//! Barycentric coordinates, the lecture's ray-triangle test, and the watertight test.

use glam::{DQuat, DVec3};
use proptest::prelude::*;
use riss_math::{Ray, WatertightRay, barycentric, ray_triangle_chapter};

const A: DVec3 = DVec3::new(5.0, -1.0, 1.0);
const B: DVec3 = DVec3::new(5.0, -1.0, -1.0);
const C: DVec3 = DVec3::new(5.0, 1.0, 0.0);

#[test]
fn barycentric_by_cramers_rule() {
    let (a, b, c) = (
        DVec3::ZERO,
        DVec3::new(4.0, 0.0, 0.0),
        DVec3::new(0.0, 2.0, 0.0),
    );
    assert_eq!(barycentric(a, a, b, c), Some(DVec3::new(1.0, 0.0, 0.0)));
    assert_eq!(barycentric(b, a, b, c), Some(DVec3::new(0.0, 1.0, 0.0)));
    assert_eq!(barycentric(c, a, b, c), Some(DVec3::new(0.0, 0.0, 1.0)));
    let p = 0.2 * a + 0.3 * b + 0.5 * c;
    let bary = barycentric(p, a, b, c).unwrap();
    assert!((bary - DVec3::new(0.2, 0.3, 0.5)).abs().max_element() < 1e-15);
    // Outside: a negative weight.
    let outside = barycentric(DVec3::new(-1.0, 1.0, 0.0), a, b, c).unwrap();
    assert!((outside - DVec3::new(0.75, -0.25, 0.5)).abs().max_element() < 1e-15);
    // Off the plane: the coordinates of the projection.
    assert_eq!(
        barycentric(p + DVec3::Z * 3.0, a, b, c),
        barycentric(p, a, b, c)
    );
    // Degenerate triangles have none.
    assert_eq!(barycentric(p, a, b, b * 2.0), None);
    assert_eq!(barycentric(p, a, a, a), None);
}

#[test]
fn cglm_ray_triangle_vectors() {
    // cglm test_ray.h: origin 0, dir +X hits at t = 5; dir -X misses.
    for hit in [
        ray_triangle_chapter(&Ray::new(DVec3::ZERO, DVec3::X).unwrap(), A, B, C),
        WatertightRay::new(&Ray::new(DVec3::ZERO, DVec3::X).unwrap()).intersect(
            A,
            B,
            C,
            f64::INFINITY,
        ),
    ] {
        let hit = hit.expect("hit");
        assert!((hit.t - 5.0).abs() < 9e-7);
        assert!((hit.barycentric.element_sum() - 1.0).abs() < 1e-12);
    }
    let back = Ray::new(DVec3::ZERO, -DVec3::X).unwrap();
    assert_eq!(ray_triangle_chapter(&back, A, B, C), None);
    assert_eq!(
        WatertightRay::new(&back).intersect(A, B, C, f64::INFINITY),
        None
    );
}

#[test]
fn watertight_reports_barycentrics_front_face_and_respects_t_max() {
    let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
    let target = 0.2 * a + 0.3 * b + 0.5 * c;
    let from_front = Ray::through(DVec3::new(0.1, 0.2, 4.0), target).unwrap();
    let hit = WatertightRay::new(&from_front)
        .intersect(a, b, c, f64::INFINITY)
        .unwrap();
    assert!(
        (hit.barycentric - DVec3::new(0.2, 0.3, 0.5))
            .abs()
            .max_element()
            < 1e-12
    );
    assert!((from_front.at(hit.t) - target).length() < 1e-12);
    assert!(hit.front_face);
    let chapter = ray_triangle_chapter(&from_front, a, b, c).unwrap();
    assert!((chapter.t - hit.t).abs() < 1e-12 && chapter.front_face);
    let from_back = Ray::through(DVec3::new(0.1, 0.2, -4.0), target).unwrap();
    let back = WatertightRay::new(&from_back)
        .intersect(a, b, c, f64::INFINITY)
        .unwrap();
    assert!(!back.front_face);
    assert!(
        !ray_triangle_chapter(&from_back, a, b, c)
            .unwrap()
            .front_face
    );
    assert_eq!(
        WatertightRay::new(&from_front).intersect(a, b, c, hit.t * 0.99),
        None
    );
    // Behind the origin, and zero-area triangles: no hit.
    let away = Ray::new(DVec3::new(0.2, 0.2, 1.0), DVec3::Z).unwrap();
    assert_eq!(
        WatertightRay::new(&away).intersect(a, b, c, f64::INFINITY),
        None
    );
    let down = Ray::new(DVec3::new(0.2, 0.2, 1.0), -DVec3::Z).unwrap();
    assert_eq!(
        WatertightRay::new(&down).intersect(a, b, b, f64::INFINITY),
        None
    );
    assert_eq!(ray_triangle_chapter(&down, a, b, b), None);
}

/// A closed, convex mesh: an icosahedron subdivided once (80 triangles), on the unit
/// sphere, consistently wound outwards.
fn icosphere() -> (Vec<DVec3>, Vec<[usize; 3]>) {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut vertices: Vec<DVec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| DVec3::new(x, y, z).normalize())
    .collect();
    let faces = [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let mut midpoints = std::collections::HashMap::new();
    let mut midpoint = |i: usize, j: usize, vertices: &mut Vec<DVec3>| {
        *midpoints.entry((i.min(j), i.max(j))).or_insert_with(|| {
            vertices.push(((vertices[i] + vertices[j]) * 0.5).normalize());
            vertices.len() - 1
        })
    };
    let mut triangles = Vec::new();
    for [a, b, c] in faces {
        let ab = midpoint(a, b, &mut vertices);
        let bc = midpoint(b, c, &mut vertices);
        let ca = midpoint(c, a, &mut vertices);
        triangles.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
    }
    (vertices, triangles)
}

fn edges(triangles: &[[usize; 3]]) -> Vec<(usize, usize)> {
    let mut edges: Vec<(usize, usize)> = triangles
        .iter()
        .flat_map(|&[a, b, c]| [(a, b), (b, c), (c, a)])
        .map(|(i, j)| (i.min(j), i.max(j)))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    edges
}

#[test]
fn icosphere_is_closed() {
    let (vertices, triangles) = icosphere();
    assert_eq!(triangles.len(), 80);
    // Every edge is shared by exactly two triangles: V - E + F = 2.
    assert_eq!(
        vertices.len() as i64 - edges(&triangles).len() as i64 + triangles.len() as i64,
        2
    );
    for &[a, b, c] in &triangles {
        let (a, b, c) = (vertices[a], vertices[b], vertices[c]);
        assert!((b - a).cross(c - a).dot(a + b + c) > 0.0, "outward winding");
    }
}

/// A ray that crosses the surface of the convex mesh (centred at `center`, radius about
/// `scale`) exactly at `target`, and the distance along it to `target`. From outside:
/// the origin lies beyond `target` as seen from an interior point, and the ray heads for
/// that interior point, so it enters at `target`. From inside: the ray starts at the
/// interior point and leaves at `target`. Either way a triangle at `target` must be hit;
/// silhouette rays that only graze the surface are not generated.
fn through_surface_point(
    target: DVec3,
    center: DVec3,
    scale: f64,
    from_outside: bool,
    random: &mut impl FnMut() -> f64,
) -> (Ray, f64) {
    let interior =
        center + DVec3::new(random() - 0.5, random() - 0.5, random() - 0.5) * 0.6 * scale;
    let outward = (target - interior).normalize();
    if from_outside {
        let origin = target + outward * (0.5 + 1.5 * random()) * scale;
        (
            Ray::through(origin, interior).unwrap(),
            origin.distance(target),
        )
    } else {
        (
            Ray::through(interior, target).unwrap(),
            interior.distance(target),
        )
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    /// 100 cases x 1000 rays = 100k rays aimed exactly at vertices and at points of
    /// shared edges of a closed mesh, from outside and inside: every ray must hit.
    #[test]
    fn watertight_test_never_leaks_through_edges_or_vertices(
        axis in (-1.0..1.0_f64, -1.0..1.0_f64, -1.0..1.0_f64),
        angle in 0.0..6.3_f64,
        scale in 0.001..1000.0_f64,
        offset in (-1e3..1e3_f64, -1e3..1e3_f64, -1e3..1e3_f64),
        seed in any::<u64>(),
    ) {
        let (vertices, triangles) = icosphere();
        let rotation = DQuat::from_axis_angle(DVec3::new(axis.0, axis.1, axis.2).try_normalize().unwrap_or(DVec3::Y), angle);
        let offset = DVec3::new(offset.0, offset.1, offset.2);
        let vertices: Vec<DVec3> = vertices.iter().map(|&v| rotation * v * scale + offset).collect();
        let edges = edges(&triangles);
        let mut state = seed | 1;
        let mut random = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut leaks = 0;
        let mut chapter_leaks = 0;
        for i in 0..1000 {
            let target = if i % 4 == 0 {
                vertices[(random() * vertices.len() as f64) as usize % vertices.len()]
            } else {
                let (a, b) = edges[(random() * edges.len() as f64) as usize % edges.len()];
                vertices[a] + random() * (vertices[b] - vertices[a])
            };
            let (ray, entry) = through_surface_point(target, offset, scale, i % 2 == 0, &mut random);
            let watertight = WatertightRay::new(&ray);
            let mut hit = false;
            let mut chapter_hit = false;
            for &[a, b, c] in &triangles {
                if let Some(h) = watertight.intersect(vertices[a], vertices[b], vertices[c], f64::INFINITY) {
                    prop_assert!((h.barycentric.element_sum() - 1.0).abs() < 1e-9);
                    prop_assert!(h.barycentric.min_element() >= 0.0);
                    hit |= (h.t - entry).abs() <= 1e-9 * scale;
                }
                chapter_hit |= ray_triangle_chapter(&ray, vertices[a], vertices[b], vertices[c])
                    .is_some_and(|h| (h.t - entry).abs() <= 1e-9 * scale);
            }
            leaks += usize::from(!hit);
            chapter_leaks += usize::from(!chapter_hit);
        }
        prop_assert_eq!(leaks, 0, "watertight test leaked (chapter test leaked {})", chapter_leaks);
    }
}

#[test]
fn chapter_test_leaks_where_the_watertight_test_does_not() {
    // The reason picking uses the watertight form: aimed at shared edges, the lecture's
    // plane + barycentric test lets some rays through a closed mesh.
    let (vertices, triangles) = icosphere();
    let edges = edges(&triangles);
    let mut chapter_leaks = 0;
    let mut watertight_leaks = 0;
    let mut state = 0x9E37_79B9_7F4A_7C15_u64;
    let mut random = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..20_000 {
        let (a, b) = edges[(random() * edges.len() as f64) as usize % edges.len()];
        let target = vertices[a] + random() * (vertices[b] - vertices[a]);
        let (ray, entry) = through_surface_point(target, DVec3::ZERO, 1.0, true, &mut random);
        let watertight = WatertightRay::new(&ray);
        let tri = |&[a, b, c]: &[usize; 3]| (vertices[a], vertices[b], vertices[c]);
        let at_entry = |t: f64| (t - entry).abs() <= 1e-9;
        chapter_leaks +=
            usize::from(!triangles.iter().map(tri).any(|(a, b, c)| {
                ray_triangle_chapter(&ray, a, b, c).is_some_and(|h| at_entry(h.t))
            }));
        watertight_leaks += usize::from(!triangles.iter().map(tri).any(|(a, b, c)| {
            watertight
                .intersect(a, b, c, f64::INFINITY)
                .is_some_and(|h| at_entry(h.t))
        }));
    }
    eprintln!(
        "edge rays: chapter test leaked {chapter_leaks} of 20000, watertight {watertight_leaks}"
    );
    assert_eq!(watertight_leaks, 0);
    assert!(
        chapter_leaks > 0,
        "expected the non-watertight test to leak at least once"
    );
}

#[test]
fn area_weighted_normals_weigh_by_area_and_never_nan() {
    use glam::Vec3;
    use riss_math::{FALLBACK_NORMAL, area_weighted_normals};
    // Vertex 0 is shared by a big triangle facing +Z and a small one facing +X: the big
    // one dominates. Vertex 5 belongs only to a zero-area triangle, vertex 6 to none.
    let positions = [
        Vec3::ZERO,
        Vec3::new(4.0, 0.0, 0.0),
        Vec3::new(0.0, 4.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(7.0, 7.0, 7.0),
        Vec3::ONE,
    ];
    let normals = area_weighted_normals(&positions, &[[0, 1, 2], [0, 3, 4], [5, 5, 5]]);
    let expected_0 = (Vec3::new(0.0, 0.0, 16.0) + Vec3::new(1.0, 0.0, 0.0)).normalize();
    assert!((normals[0] - expected_0).length() < 1e-6, "{}", normals[0]);
    assert!((normals[1] - Vec3::Z).length() < 1e-6);
    assert!((normals[3] - Vec3::X).length() < 1e-6);
    assert_eq!(normals[5], FALLBACK_NORMAL);
    assert_eq!(normals[6], FALLBACK_NORMAL);
    assert!(normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-6));
}
