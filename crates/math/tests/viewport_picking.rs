//! Viewport mapping, project/unproject against glm, and picking rays (property-tested).

use glam::{DMat4, DVec2, DVec3};
use proptest::prelude::*;
use riss_math::{
    Camera, DepthRange, Projection, Viewport, perspective_gl, perspective_zo, project, unproject,
};

fn close(a: DVec3, b: DVec3, tolerance: f64) -> bool {
    (a - b).abs().max_element() <= tolerance
}

fn reference_view() -> DMat4 {
    riss_math::look_at(DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, DVec3::Y).unwrap()
}

#[test]
fn pixel_and_ndc_conventions() {
    let viewport = Viewport::new(100.0, 50.0, 800.0, 600.0);
    // Top-left corner of the viewport is NDC (-1, 1); y grows downwards.
    assert_eq!(
        viewport.pixel_from_ndc(DVec2::new(-1.0, 1.0)),
        DVec2::new(100.0, 50.0)
    );
    assert_eq!(
        viewport.pixel_from_ndc(DVec2::new(1.0, -1.0)),
        DVec2::new(900.0, 650.0)
    );
    assert_eq!(
        viewport.pixel_from_ndc(DVec2::ZERO),
        DVec2::new(500.0, 350.0)
    );
    assert_eq!(Viewport::pixel_center(0, 0), DVec2::new(0.5, 0.5));
    let p = DVec2::new(123.25, 456.5);
    let back = viewport.pixel_from_ndc(viewport.ndc_from_pixel(p).unwrap());
    assert!((back - p).abs().max_element() < 1e-12);
    assert!(
        Viewport::new(0.0, 0.0, 0.0, 10.0)
            .ndc_from_pixel(p)
            .is_err()
    );
    assert!(viewport.contains(DVec2::new(100.0, 50.0)));
    assert!(!viewport.contains(DVec2::new(900.0, 100.0)));
}

#[test]
fn project_matches_glm_project_no() {
    // glm projectNO with lookAt(0,0,5), perspective(60 deg, 4/3, 0.1, 100), viewport 800x600.
    // glm's window origin is bottom-left: y_riss = 600 - y_glm.
    let clip_from_world =
        perspective_gl(60f64.to_radians(), 800.0 / 600.0, 0.1, 100.0).unwrap() * reference_view();
    let viewport = Viewport::full(800.0, 600.0);
    let depth = DepthRange::NegativeOneToOne;
    let a = project(DVec3::ZERO, &clip_from_world, &viewport, depth).unwrap();
    assert!(close(a, DVec3::new(400.0, 300.0, 0.9809810), 1e-5), "{a}");
    let b = project(
        DVec3::new(1.0, 1.0, 0.0),
        &clip_from_world,
        &viewport,
        depth,
    )
    .unwrap();
    assert!(
        close(
            b,
            DVec3::new(503.9230347, 600.0 - 403.9230347, 0.9809810),
            1e-4
        ),
        "{b}"
    );
    // unProjectNO at window z = 0 / 1 (glm pixel (0,0) bottom-left = riss (0, 600)).
    let near = unproject(
        DVec3::new(0.0, 600.0, 0.0),
        &clip_from_world,
        &viewport,
        depth,
    )
    .unwrap();
    assert!(
        close(near, DVec3::new(-0.0769800, -0.0577350, 4.9), 1e-6),
        "{near}"
    );
    let far = unproject(
        DVec3::new(0.0, 600.0, 1.0),
        &clip_from_world,
        &viewport,
        depth,
    )
    .unwrap();
    // glm (f32) prints (-76.98195, -57.73645, -95.00243); the exact far point is at
    // z = 5 - 100 = -95, which f64 reproduces.
    assert!(
        close(far, DVec3::new(-76.98195, -57.73645, -95.00243), 3e-3),
        "{far}"
    );
    assert!((far.z + 95.0).abs() < 1e-9, "{far}");
    let direction = (far - near).normalize();
    assert!(close(
        direction,
        DVec3::new(-0.5547004, -0.4160252, -0.7205766),
        1e-6
    ));
}

#[test]
fn unproject_zo_matches_wgpu_reference_rays() {
    let clip_from_world =
        perspective_zo(60f64.to_radians(), 800.0 / 600.0, 0.1, 100.0).unwrap() * reference_view();
    let viewport = Viewport::full(800.0, 600.0);
    let depth = DepthRange::ZeroToOne;
    let cases = [
        (
            DVec2::new(400.0, 300.0),
            DVec3::new(0.0, 0.0, 4.9),
            DVec3::new(0.0, 0.0, -1.0),
        ),
        (
            DVec2::new(0.0, 0.0),
            DVec3::new(-0.07698, 0.057735, 4.9),
            DVec3::new(-0.5547007, 0.4160256, -0.7205761),
        ),
        (
            DVec2::new(800.0, 600.0),
            DVec3::new(0.07698, -0.057735, 4.9),
            DVec3::new(0.5547007, -0.4160256, -0.7205761),
        ),
        (
            DVec2::new(600.0, 150.0),
            DVec3::new(0.03849, 0.0288675, 4.9),
            DVec3::new(0.3468445, 0.2601334, -0.9011268),
        ),
    ];
    for (pixel, near_expected, direction_expected) in cases {
        let near = unproject(pixel.extend(0.0), &clip_from_world, &viewport, depth).unwrap();
        let far = unproject(pixel.extend(1.0), &clip_from_world, &viewport, depth).unwrap();
        assert!(close(near, near_expected, 1e-5), "{pixel}: {near}");
        assert!(
            close((far - near).normalize(), direction_expected, 1e-6),
            "{pixel}"
        );
    }
    // Mixing conventions is caught: a [-1, 1] unproject of a [0, 1] matrix moves the
    // near point off z = 4.9.
    let wrong = unproject(
        DVec3::new(400.0, 300.0, 0.0),
        &clip_from_world,
        &viewport,
        DepthRange::NegativeOneToOne,
    )
    .unwrap();
    assert!((wrong.z - 4.9).abs() > 1e-3);
}

#[test]
fn project_unproject_round_trip_in_a_sub_viewport() {
    // cglm test_project.h setup, in a viewport that is not at the origin.
    let model = DMat4::from_translation(DVec3::new(0.0, 0.0, -10.0));
    let view = riss_math::look_at(DVec3::new(13.0, 45.0, 0.74), DVec3::ZERO, DVec3::Y).unwrap();
    let clip_from_world =
        perspective_gl(std::f64::consts::FRAC_PI_4, 0.5, 0.01, 100.0).unwrap() * view * model;
    let viewport = Viewport::new(37.0, 11.0, 800.0, 600.0);
    for depth in [DepthRange::NegativeOneToOne, DepthRange::ZeroToOne] {
        let clip = if depth == DepthRange::ZeroToOne {
            perspective_zo(std::f64::consts::FRAC_PI_4, 0.5, 0.01, 100.0).unwrap() * view * model
        } else {
            clip_from_world
        };
        let point = DVec3::new(1.5, -2.0, 3.25);
        let window = project(point, &clip, &viewport, depth).unwrap();
        let back = unproject(window, &clip, &viewport, depth).unwrap();
        // f64 makes cglm's 0.01 tolerance (for f32) unnecessary.
        assert!(close(back, point, 1e-8), "{back}");
    }
    let identity = DMat4::IDENTITY;
    let w = project(
        DVec3::new(0.25, -0.5, 0.5),
        &identity,
        &Viewport::full(2.0, 2.0),
        DepthRange::ZeroToOne,
    )
    .unwrap();
    assert_eq!(w, DVec3::new(1.25, 1.5, 0.5));
}

fn camera_strategy() -> impl Strategy<Value = (Camera, Viewport, DVec2)> {
    let v = || -50.0..50.0_f64;
    (
        (v(), v(), v()),
        (v(), v(), v()),
        (-1.0..1.0_f64, -1.0..1.0_f64, -1.0..1.0_f64),
        any::<bool>(),
        (0.2..2.8_f64, 0.5..200.0_f64),
        (
            -20.0..20.0_f64,
            10.0..1000.0_f64,
            4.0..2000.0_f64,
            4.0..2000.0_f64,
        ),
        (0.0..1.0_f64, 0.0..1.0_f64),
    )
        .prop_filter_map(
            "degenerate camera",
            |(eye, center, up, ortho, (fovy, height), (vx, vy, w, h), (px, py))| {
                let eye = DVec3::new(eye.0, eye.1, eye.2);
                let center = DVec3::new(center.0, center.1, center.2);
                let up = DVec3::new(up.0, up.1, up.2);
                if eye.distance(center) < 0.1 || up.length() < 0.1 {
                    return None;
                }
                let projection = if ortho {
                    Projection::Orthographic {
                        shear: DVec2::ZERO,
                        height,
                        near: -50.0,
                        far: 500.0,
                    }
                } else {
                    Projection::Perspective {
                        fovy,
                        near: 0.05,
                        far: 500.0,
                    }
                };
                let viewport = Viewport::new(vx, vy, w, h);
                let pixel = DVec2::new(vx + px * w, vy + py * h);
                Some((
                    Camera {
                        eye,
                        center,
                        up,
                        projection,
                    },
                    viewport,
                    pixel,
                ))
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Every point of a picking ray projects back to the pixel it was made for.
    #[test]
    fn every_point_of_a_pick_ray_projects_to_its_pixel((camera, viewport, pixel) in camera_strategy(), t in 0.0..400.0_f64) {
        let ray = camera.pick_ray(&viewport, pixel).unwrap();
        // Points between the eye and the near plane are clipped but still project along
        // the ray; stay in front of the eye for perspective (t > 0).
        let t = t.max(1e-3);
        let window = camera.project_to_pixel(ray.at(t), &viewport).unwrap();
        prop_assert!((window.truncate() - pixel).length() < 1e-3, "t {} pixel {} got {}", t, pixel, window);
        // The ray's direction is unit length by construction.
        prop_assert!((ray.direction().length() - 1.0).abs() < 1e-12);
    }

    /// A point on the eye plane of a perspective camera has no pixel.
    #[test]
    fn the_eye_plane_has_no_pixel((camera, viewport, _pixel) in camera_strategy()) {
        if let Projection::Perspective { .. } = camera.projection {
            prop_assert!(camera.project_to_pixel(camera.eye, &viewport).is_none());
        }
    }

    /// Orthographic rays start on the near plane and run along the view direction;
    /// perspective rays start at the eye.
    #[test]
    fn pick_ray_origins_follow_the_projection((camera, viewport, pixel) in camera_strategy()) {
        let ray = camera.pick_ray(&viewport, pixel).unwrap();
        let forward = camera.forward().unwrap();
        match camera.projection {
            Projection::Orthographic { near, .. } => {
                prop_assert!((ray.direction() - forward).length() < 1e-9);
                prop_assert!(((ray.origin() - camera.eye).dot(forward) - near).abs() < 1e-6);
            }
            Projection::Perspective { near, .. } => {
                prop_assert!((ray.origin() - camera.eye).length() < 1e-12);
                // The ray passes through the near plane at distance `near` along forward.
                let t = near / ray.direction().dot(forward);
                let window = camera.project_to_pixel(ray.at(t), &viewport).unwrap();
                prop_assert!(window.z.abs() < 1e-6, "near point depth {}", window.z);
            }
        }
    }
}
