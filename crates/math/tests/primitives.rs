//! Rays, segments, lines and planes, including the IEEE-754 cases of ray vs plane.

use glam::{DAffine3, DQuat, DVec3};
use riss_math::{Line, MathError, Plane, Ray, Segment};

#[test]
fn ray_direction_is_normalized_by_construction() {
    let ray = Ray::new(DVec3::new(1.0, 2.0, 3.0), DVec3::new(0.0, 3.0, 4.0)).unwrap();
    assert!((ray.direction() - DVec3::new(0.0, 0.6, 0.8)).length() < 1e-15);
    assert!((ray.at(5.0) - DVec3::new(1.0, 5.0, 7.0)).length() < 1e-14);
    assert_eq!(
        Ray::new(DVec3::ZERO, DVec3::ZERO),
        Err(MathError::DegenerateDirection)
    );
    assert_eq!(
        Ray::new(DVec3::ZERO, DVec3::new(f64::NAN, 0.0, 1.0)),
        Err(MathError::DegenerateDirection)
    );
    assert_eq!(
        Ray::new(DVec3::INFINITY, DVec3::X),
        Err(MathError::NonFinite)
    );
    // cglm test_ray.h: ray_at(0, normalize(1,1,1), sqrt 3) = (1,1,1).
    let diagonal = Ray::new(DVec3::ZERO, DVec3::ONE).unwrap();
    assert!((diagonal.at(3f64.sqrt()) - DVec3::ONE).abs().max_element() < 1e-15);
}

#[test]
fn transformed_ray_reports_the_distance_scale() {
    let ray = Ray::new(DVec3::new(1.0, 0.0, 0.0), DVec3::X).unwrap();
    let local_from_world = DAffine3::from_scale_rotation_translation(
        DVec3::new(2.0, 3.0, 4.0),
        DQuat::from_rotation_z(0.3),
        DVec3::new(5.0, -1.0, 2.0),
    );
    let (local, scale) = ray.transformed(&local_from_world).unwrap();
    for t in [0.0, 1.0, 7.5] {
        let expected = local_from_world.transform_point3(ray.at(t));
        assert!((local.at(t * scale) - expected).length() < 1e-12);
    }
    let collapse = DAffine3::from_scale(DVec3::new(0.0, 1.0, 1.0));
    assert!(ray.transformed(&collapse).is_err());
}

#[test]
fn segment_and_line_queries() {
    let segment = Segment::new(DVec3::ZERO, DVec3::new(4.0, 0.0, 0.0));
    assert_eq!(segment.length(), 4.0);
    assert_eq!(segment.at(0.25), DVec3::new(1.0, 0.0, 0.0));
    assert_eq!(
        segment.closest_point(DVec3::new(2.0, 5.0, 0.0)),
        DVec3::new(2.0, 0.0, 0.0)
    );
    assert_eq!(
        segment.closest_point(DVec3::new(-3.0, 1.0, 0.0)),
        DVec3::ZERO
    );
    assert_eq!(
        segment.closest_point(DVec3::new(9.0, 1.0, 0.0)),
        DVec3::new(4.0, 0.0, 0.0)
    );
    assert_eq!(segment.to_ray().unwrap().direction(), DVec3::X);
    assert!(Segment::new(DVec3::ONE, DVec3::ONE).to_ray().is_err());
    let line = Line::new(DVec3::new(0.0, 1.0, 0.0), DVec3::new(2.0, 0.0, 0.0)).unwrap();
    assert_eq!(
        line.closest_point(DVec3::new(-7.0, 4.0, 0.0)),
        DVec3::new(-7.0, 1.0, 0.0)
    );
    assert_eq!(line.distance_to_point(DVec3::new(-7.0, 4.0, 4.0)), 5.0);
}

#[test]
fn plane_from_ccw_points_faces_the_viewer() {
    // Counter-clockwise seen from +z: normal +z.
    let plane = Plane::from_points(
        DVec3::new(0.0, 0.0, 2.0),
        DVec3::new(1.0, 0.0, 2.0),
        DVec3::new(0.0, 1.0, 2.0),
    )
    .unwrap();
    assert_eq!(plane.normal(), DVec3::Z);
    assert_eq!(plane.d(), 2.0);
    assert_eq!(plane.signed_distance(DVec3::new(5.0, 5.0, 3.0)), 1.0);
    assert_eq!(
        plane.flipped().signed_distance(DVec3::new(5.0, 5.0, 3.0)),
        -1.0
    );
    assert_eq!(
        Plane::from_points(DVec3::ZERO, DVec3::X, DVec3::X * 2.0),
        Err(MathError::CollinearPoints)
    );
    // n . X = d with a non-unit normal describes the same points after normalisation.
    let scaled = Plane::from_normal_d(DVec3::new(0.0, 0.0, 4.0), 8.0).unwrap();
    assert_eq!((scaled.normal(), scaled.d()), (DVec3::Z, 2.0));
    assert!(Plane::from_normal_d(DVec3::ZERO, 1.0).is_err());
    let through =
        Plane::from_normal_point(DVec3::new(0.0, 2.0, 0.0), DVec3::new(3.0, 4.0, 5.0)).unwrap();
    assert_eq!(through.d(), 4.0);
}

#[test]
fn ray_plane_cases_follow_ieee_reasoning() {
    let plane = Plane::from_normal_d(DVec3::Z, 2.0).unwrap();
    // Ordinary hit, from either side.
    let down = Ray::new(DVec3::new(1.0, 1.0, 5.0), -DVec3::Z).unwrap();
    assert_eq!(plane.intersect_ray(&down), Some(3.0));
    let up = Ray::new(DVec3::new(1.0, 1.0, -1.0), DVec3::new(0.0, 3.0, 4.0)).unwrap();
    assert!((plane.intersect_ray(&up).unwrap() - 3.75).abs() < 1e-12);
    // Plane behind the ray: t < 0 is no hit.
    let away = Ray::new(DVec3::new(1.0, 1.0, 5.0), DVec3::Z).unwrap();
    assert_eq!(plane.intersect_ray(&away), None);
    // Parallel, off the plane: x / 0 = inf, rejected.
    let parallel = Ray::new(DVec3::new(0.0, 0.0, 3.0), DVec3::X).unwrap();
    assert_eq!(plane.intersect_ray(&parallel), None);
    // Parallel, inside the plane: 0 / 0 = NaN, rejected (not a NaN hit).
    let inside = Ray::new(DVec3::new(0.0, 0.0, 2.0), DVec3::X).unwrap();
    assert_eq!(plane.intersect_ray(&inside), None);
    // Origin on the plane, leaving it: t = 0 is a hit.
    let on = Ray::new(DVec3::new(0.0, 0.0, 2.0), DVec3::Z).unwrap();
    assert_eq!(plane.intersect_ray(&on), Some(0.0));
    // Nearly parallel: a huge but finite t is still a correct hit.
    let grazing = Ray::new(DVec3::new(0.0, 0.0, 3.0), DVec3::new(1.0, 0.0, -1e-12)).unwrap();
    let t = plane.intersect_ray(&grazing).unwrap();
    assert!(t.is_finite() && (grazing.at(t).z - 2.0).abs() < 1e-3);
}
