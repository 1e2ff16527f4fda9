//! Bounding boxes (incl. the lecture's slab slip), spheres and frustum culling.

use glam::{Affine3A, DAffine3, DQuat, DVec3, Quat, Vec3};
use proptest::prelude::*;
use riss_math::{Aabb, Camera, Containment, DAabb, DepthRange, Frustum, Projection, Ray, Sphere};

#[test]
fn aabb_basics() {
    assert!(Aabb::EMPTY.is_empty());
    assert!(!Aabb::EMPTY.contains_point(Vec3::ZERO));
    let b = Aabb::from_points([
        Vec3::new(1.0, -2.0, 3.0),
        Vec3::new(-1.0, 4.0, 0.0),
        Vec3::new(0.0, 0.0, 5.0),
    ]);
    assert_eq!(
        b,
        Aabb::new(Vec3::new(-1.0, -2.0, 0.0), Vec3::new(1.0, 4.0, 5.0))
    );
    assert_eq!(Aabb::from_points(std::iter::empty()), Aabb::EMPTY);
    assert_eq!(Aabb::EMPTY.union(&b), b);
    assert_eq!(b.union(&Aabb::EMPTY), b);
    assert_eq!(b.center(), Vec3::new(0.0, 1.0, 2.5));
    assert_eq!(b.size(), Vec3::new(2.0, 6.0, 5.0));
    assert!(b.contains_point(Vec3::new(1.0, 4.0, 5.0)));
    assert!(!b.contains_point(Vec3::new(1.0, 4.0, 5.1)));
    let touching = Aabb::new(Vec3::new(1.0, 0.0, 0.0), Vec3::new(2.0, 1.0, 1.0));
    let apart = Aabb::new(Vec3::new(1.1, 0.0, 0.0), Vec3::new(2.0, 1.0, 1.0));
    assert!(b.intersects(&touching) && touching.intersects(&b));
    assert!(!b.intersects(&apart) && !apart.intersects(&b));
    assert!(!b.intersects(&Aabb::EMPTY));
    assert_eq!(
        Aabb::EMPTY.transformed(&Affine3A::from_scale(Vec3::splat(2.0))),
        Aabb::EMPTY
    );
}

#[test]
fn conservative_f32_box_contains_the_f64_box() {
    let b = DAabb::new(
        DVec3::new(100000.123456789, -0.1, 1e-9),
        DVec3::new(100000.987654321, 0.3, 2.0),
    );
    let f = b.as_aabb_conservative();
    assert!(f.min.as_dvec3().cmple(b.min).all() && f.max.as_dvec3().cmpge(b.max).all());
    assert_eq!(f.as_daabb().union(&b), f.as_daabb());
}

/// The box of the eight transformed corners, the tightest axis-aligned box possible.
fn corners_box(b: &DAabb, m: &DAffine3) -> DAabb {
    DAabb::from_points((0..8).map(|i| {
        let corner = DVec3::new(
            if i & 1 == 0 { b.min.x } else { b.max.x },
            if i & 2 == 0 { b.min.y } else { b.max.y },
            if i & 4 == 0 { b.min.z } else { b.max.z },
        );
        m.transform_point3(corner)
    }))
}

proptest! {
    /// Transforming a box gives exactly the box of its transformed corners: contains the
    /// whole transformed box, and is no looser than needed.
    #[test]
    fn transformed_box_is_tight(
        min in (-10.0..10.0_f64, -10.0..10.0_f64, -10.0..10.0_f64),
        size in (0.0..5.0_f64, 0.0..5.0_f64, 0.0..5.0_f64),
        scale in (-3.0..3.0_f64, -3.0..3.0_f64, -3.0..3.0_f64),
        axis in (-1.0..1.0_f64, -1.0..1.0_f64, -1.0..1.0_f64),
        angle in 0.0..6.3_f64,
        translation in (-100.0..100.0_f64, -100.0..100.0_f64, -100.0..100.0_f64),
    ) {
        let min = DVec3::new(min.0, min.1, min.2);
        let b = DAabb::new(min, min + DVec3::new(size.0, size.1, size.2));
        let rotation = DQuat::from_axis_angle(DVec3::new(axis.0, axis.1, axis.2).try_normalize().unwrap_or(DVec3::Z), angle);
        let m = DAffine3::from_scale_rotation_translation(DVec3::new(scale.0, scale.1, scale.2), rotation, DVec3::new(translation.0, translation.1, translation.2));
        let transformed = b.transformed(&m);
        let exact = corners_box(&b, &m);
        prop_assert!((transformed.min - exact.min).abs().max_element() < 1e-9);
        prop_assert!((transformed.max - exact.max).abs().max_element() < 1e-9);
    }
}

#[test]
fn f32_box_transform_matches_corners() {
    let b = Aabb::new(Vec3::new(-1.0, 0.0, 2.0), Vec3::new(3.0, 1.0, 2.5));
    let m = Affine3A::from_scale_rotation_translation(
        Vec3::new(2.0, -1.0, 0.5),
        Quat::from_rotation_y(0.7),
        Vec3::new(10.0, 0.0, -3.0),
    );
    let exact = corners_box(
        &b.as_daabb(),
        &DAffine3::from_mat4(glam::Mat4::from(m).as_dmat4()),
    );
    let t = b.transformed(&m);
    assert!((t.min.as_dvec3() - exact.min).abs().max_element() < 1e-5);
    assert!((t.max.as_dvec3() - exact.max).abs().max_element() < 1e-5);
}

#[test]
fn slab_test_fixes_the_lectures_tmax_slip() {
    // Ericson 5.3.3 vectors (reference_vectors.md section 6). With `t2 > tmax` the first
    // three are reported as hits; they must miss.
    let cases: [(DVec3, DVec3, DVec3, DVec3, Option<f64>); 7] = [
        (
            DVec3::ZERO,
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(2.0, 0.0, -1.0),
            DVec3::new(3.0, 1.0, 1.0),
            None,
        ),
        (
            DVec3::ZERO,
            DVec3::new(1.0, 0.2, 0.0),
            DVec3::new(2.0, 1.0, -1.0),
            DVec3::new(3.0, 2.0, 1.0),
            None,
        ),
        (
            DVec3::new(2.0, 0.5, 0.5),
            DVec3::X,
            DVec3::ZERO,
            DVec3::ONE,
            None,
        ),
        (
            DVec3::new(-1.0, 0.5, 0.5),
            DVec3::X,
            DVec3::ZERO,
            DVec3::ONE,
            Some(1.0),
        ),
        (
            DVec3::splat(0.5),
            DVec3::Z,
            DVec3::ZERO,
            DVec3::ONE,
            Some(0.0),
        ),
        (
            DVec3::new(0.0, 2.0, 0.0),
            DVec3::X,
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(2.0, 1.0, 1.0),
            None,
        ),
        (
            DVec3::new(0.0, 0.0, 5.0),
            -DVec3::Z,
            -DVec3::ONE,
            DVec3::ONE,
            Some(4.0),
        ),
    ];
    for (origin, direction, min, max, expected) in cases {
        let ray = Ray::new(origin, direction).unwrap();
        let hit = DAabb::new(min, max)
            .intersect_ray(&ray, f64::INFINITY)
            .map(|i| i.t_enter);
        match (hit, expected) {
            (None, None) => {}
            (Some(t), Some(e)) => {
                assert!((t - e).abs() < 1e-12, "{origin} {direction}: {t} vs {e}")
            }
            _ => panic!("{origin} {direction} -> {min} {max}: got {hit:?}, expected {expected:?}"),
        }
        let f32_hit = Aabb::new(min.as_vec3(), max.as_vec3())
            .intersect_ray(&ray, f64::INFINITY)
            .map(|i| i.t_enter);
        assert_eq!(f32_hit.is_some(), expected.is_some());
    }
    // The exit is reported too, and t_max limits the range.
    let ray = Ray::new(DVec3::new(-1.0, 0.5, 0.5), DVec3::X).unwrap();
    let unit = DAabb::new(DVec3::ZERO, DVec3::ONE);
    let interval = unit.intersect_ray(&ray, f64::INFINITY).unwrap();
    assert_eq!((interval.t_enter, interval.t_exit), (1.0, 2.0));
    assert!(unit.intersect_ray(&ray, 0.5).is_none());
    assert!(DAabb::EMPTY.intersect_ray(&ray, f64::INFINITY).is_none());
}

proptest! {
    /// Slab result agrees with sampling the ray: a reported interval's midpoint is inside
    /// the box; a miss means no sampled point of the ray is inside.
    #[test]
    fn slab_test_agrees_with_point_sampling(
        origin in (-4.0..4.0_f64, -4.0..4.0_f64, -4.0..4.0_f64),
        direction in (-1.0..1.0_f64, -1.0..1.0_f64, -1.0..1.0_f64),
        axis_zero in 0usize..4,
    ) {
        let mut direction = DVec3::new(direction.0, direction.1, direction.2);
        if axis_zero < 3 { direction[axis_zero] = 0.0; }
        let Ok(ray) = Ray::new(DVec3::new(origin.0, origin.1, origin.2), direction) else { return Ok(()); };
        let b = DAabb::new(DVec3::new(-1.0, -0.5, 0.0), DVec3::new(1.0, 0.5, 2.0));
        match b.intersect_ray(&ray, f64::INFINITY) {
            Some(i) => {
                prop_assert!(i.t_enter <= i.t_exit);
                let mid = ray.at((i.t_enter + i.t_exit) / 2.0);
                prop_assert!(b.union(&DAabb::new(mid, mid)).size().abs_diff_eq(b.size(), 1e-9));
            }
            None => {
                for k in 0..2000 {
                    let p = ray.at(k as f64 * 0.005);
                    prop_assert!(!b.contains_point(p), "sample {} inside", p);
                }
            }
        }
    }
}

#[test]
fn spheres() {
    let points: Vec<DVec3> = (0..500)
        .map(|i| {
            let a = i as f64 * 0.37;
            DVec3::new(a.cos() * 3.0, (a * 1.7).sin() * 2.0, (a * 0.3).sin())
                + DVec3::new(10.0, -4.0, 2.0)
        })
        .collect();
    let s = Sphere::from_points(&points).unwrap();
    assert!(points.iter().all(|&p| s.contains_point(p)));
    // Ritter's sphere is not far from the smallest: at most the box's half diagonal.
    let b = DAabb::from_points(points.iter().copied());
    assert!(s.radius <= b.size().length() / 2.0 + 1e-9, "{}", s.radius);
    assert!(Sphere::from_points(&[]).is_none());
    assert_eq!(
        Sphere::from_points(&[DVec3::ONE]).unwrap(),
        Sphere::new(DVec3::ONE, 0.0)
    );
    let a = Sphere::new(DVec3::ZERO, 1.0);
    assert!(a.intersects(&Sphere::new(DVec3::new(3.0, 0.0, 0.0), 2.0)));
    assert!(!a.intersects(&Sphere::new(DVec3::new(3.0, 0.0, 0.0), 1.9)));
    // cglm test_ray.h sphere cases: sphere (5,0,0) r 1.
    let s = Sphere::new(DVec3::new(5.0, 0.0, 0.0), 1.0);
    assert!(
        s.intersect_ray(&Ray::new(DVec3::new(10.0, 3.0, 0.0), DVec3::X).unwrap())
            .is_none()
    );
    let (t1, t2) = s
        .intersect_ray(&Ray::new(DVec3::new(5.0, 0.5, 0.0), DVec3::X).unwrap())
        .unwrap();
    assert!(t1 < 0.0 && t2 > 0.0);
    let (t1, t2) = s
        .intersect_ray(&Ray::new(DVec3::ZERO, DVec3::X).unwrap())
        .unwrap();
    assert!((t1 - 4.0).abs() < 1e-12 && (t2 - 6.0).abs() < 1e-12);
    assert!(
        s.intersect_ray(&Ray::new(DVec3::new(7.0, 0.0, 0.0), DVec3::X).unwrap())
            .is_none()
    );
}

fn cameras() -> Vec<Camera> {
    vec![
        Camera {
            eye: DVec3::new(3.0, 2.0, 8.0),
            center: DVec3::new(0.0, 0.5, 0.0),
            up: DVec3::Y,
            projection: Projection::Perspective {
                fovy: 0.9,
                near: 0.5,
                far: 20.0,
            },
        },
        Camera {
            eye: DVec3::new(0.0, 10.0, 0.0),
            center: DVec3::ZERO,
            up: -DVec3::Z,
            projection: Projection::Orthographic {
                shear: glam::DVec2::ZERO,
                height: 6.0,
                near: -2.0,
                far: 15.0,
            },
        },
    ]
}

/// Samples of a box on a 5x5x5 lattice (corners, faces and interior).
fn box_samples(b: &DAabb) -> impl Iterator<Item = DVec3> + '_ {
    (0..125).map(move |i| {
        let f = DVec3::new((i % 5) as f64, ((i / 5) % 5) as f64, (i / 25) as f64) / 4.0;
        b.min + f * b.size()
    })
}

proptest! {
    /// Frustum classification is consistent with sampled points of the volume:
    /// Outside -> no sample inside; Inside -> every sample inside.
    #[test]
    fn frustum_classification_agrees_with_samples(
        camera_index in 0usize..2,
        depth_zo in any::<bool>(),
        center in (-12.0..12.0_f64, -12.0..12.0_f64, -12.0..12.0_f64),
        size in (0.01..6.0_f64, 0.01..6.0_f64, 0.01..6.0_f64),
    ) {
        let camera = cameras()[camera_index];
        let depth = if depth_zo { DepthRange::ZeroToOne } else { DepthRange::NegativeOneToOne };
        let clip_from_world = camera.clip_from_world(1.5, depth).unwrap();
        let frustum = Frustum::from_clip_from_world(&clip_from_world, depth).unwrap();
        let center = DVec3::new(center.0, center.1, center.2);
        let half = DVec3::new(size.0, size.1, size.2) / 2.0;
        let b = DAabb::new(center - half, center + half);
        // "Inside the frustum" by the definition of clip space.
        let in_clip = |p: DVec3| {
            let c = clip_from_world * p.extend(1.0);
            let z_min = if depth_zo { 0.0 } else { -c.w };
            c.x.abs() <= c.w * (1.0 + 1e-9) && c.y.abs() <= c.w * (1.0 + 1e-9) && c.z >= z_min - 1e-9 * c.w.abs() && c.z <= c.w * (1.0 + 1e-9)
        };
        for p in box_samples(&b) {
            prop_assert_eq!(frustum.contains_point(p), in_clip(p), "point {}", p);
        }
        let inside_count = box_samples(&b).filter(|&p| in_clip(p)).count();
        match frustum.classify_aabb(&b) {
            Containment::Outside => prop_assert_eq!(inside_count, 0),
            Containment::Inside => prop_assert_eq!(inside_count, 125),
            Containment::Intersecting => {}
        }
        if inside_count > 0 && inside_count < 125 {
            prop_assert_eq!(frustum.classify_aabb(&b), Containment::Intersecting);
        }
        let sphere = Sphere::new(center, half.length());
        let sphere_samples: Vec<DVec3> = box_samples(&DAabb::new(center - half.length(), center + half.length()))
            .filter(|&p| sphere.contains_point(p))
            .chain(std::iter::once(center))
            .collect();
        let inside = sphere_samples.iter().filter(|&&p| in_clip(p)).count();
        match frustum.classify_sphere(&sphere) {
            Containment::Outside => prop_assert_eq!(inside, 0),
            Containment::Inside => prop_assert_eq!(inside, sphere_samples.len()),
            Containment::Intersecting => {}
        }
        if inside > 0 && inside < sphere_samples.len() {
            prop_assert_eq!(frustum.classify_sphere(&sphere), Containment::Intersecting);
        }
    }
}

#[test]
fn frustum_planes_point_inwards_and_cull_obvious_cases() {
    let camera = cameras()[0];
    for depth in [DepthRange::ZeroToOne, DepthRange::NegativeOneToOne] {
        let frustum =
            Frustum::from_clip_from_world(&camera.clip_from_world(1.0, depth).unwrap(), depth)
                .unwrap();
        assert!(frustum.contains_point(camera.center));
        assert!(!frustum.contains_point(camera.eye));
        let near_point = camera.eye + camera.forward().unwrap() * 0.5;
        assert!(frustum.planes[4].signed_distance(near_point).abs() < 1e-9);
        let behind = DAabb::new(camera.eye * 2.0 - DVec3::ONE, camera.eye * 2.0 + DVec3::ONE);
        assert_eq!(frustum.classify_aabb(&behind), Containment::Outside);
        let small = DAabb::new(camera.center - 0.1, camera.center + 0.1);
        assert_eq!(frustum.classify_aabb(&small), Containment::Inside);
        let huge = DAabb::new(DVec3::splat(-100.0), DVec3::splat(100.0));
        assert_eq!(frustum.classify_aabb(&huge), Containment::Intersecting);
        assert_eq!(frustum.classify_aabb(&DAabb::EMPTY), Containment::Outside);
        assert_eq!(
            frustum.classify_sphere(&Sphere::new(camera.center, 0.1)),
            Containment::Inside
        );
        assert_eq!(
            frustum.classify_sphere(&Sphere::new(-camera.eye * 3.0, 1.0)),
            Containment::Outside
        );
    }
}

#[test]
fn corners_are_the_eight_combinations_of_min_and_max() {
    let b = DAabb::new(DVec3::new(-1.0, 2.0, -3.0), DVec3::new(4.0, 5.0, 6.0));
    let corners = b.corners();
    assert_eq!(corners[0], b.min);
    assert_eq!(corners[7], b.max);
    assert_eq!(corners[1], DVec3::new(4.0, 2.0, -3.0));
    assert_eq!(corners[6], DVec3::new(-1.0, 5.0, 6.0));
    for (i, a) in corners.iter().enumerate() {
        assert!(b.contains_point(*a));
        assert!(
            corners[i + 1..].iter().all(|c| c != a),
            "corner {i} repeats"
        );
    }
    assert_eq!(DAabb::from_points(corners), b);
}
