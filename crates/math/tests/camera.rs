//! look_at against glam/glm/DirectXMath, the lecture's basis, degenerate input, Camera.

use glam::{DMat4, DVec3, DVec4, Vec3};
use riss_math::{
    Camera, DepthRange, MathError, Projection, look_at, look_at_chapter, look_at_or_fallback,
};

fn close(a: DVec3, b: DVec3, tolerance: f64) -> bool {
    (a - b).abs().max_element() <= tolerance
}

#[test]
fn look_at_matches_glam_test_vector() {
    // glam tests/mat4.rs: look_at_rh(eye (0,0,-5), center 0, up +X) maps (1,0,0) to (0,1,-5).
    let m = look_at(DVec3::new(0.0, 0.0, -5.0), DVec3::ZERO, DVec3::X).unwrap();
    assert!(close(
        m.transform_point3(DVec3::X),
        DVec3::new(0.0, 1.0, -5.0),
        1e-12
    ));
    let expected = DMat4::from_cols(
        DVec4::new(0.0, 1.0, 0.0, 0.0),
        DVec4::new(1.0, 0.0, 0.0, 0.0),
        DVec4::new(0.0, 0.0, -1.0, 0.0),
        DVec4::new(0.0, 0.0, -5.0, 1.0),
    );
    assert!(m.abs_diff_eq(expected, 1e-12), "{m}");
}

#[test]
fn look_at_matches_glam_for_random_inputs() {
    let mut seed = 0x1234_5678_u64;
    let mut next = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 20.0 - 10.0
    };
    for _ in 0..200 {
        let eye = DVec3::new(next(), next(), next());
        let center = DVec3::new(next(), next(), next());
        let up = DVec3::new(next(), next(), next());
        let ours = look_at(eye, center, up).unwrap();
        let glam =
            glam::camera::rh::view::look_at_mat4(eye.as_vec3(), center.as_vec3(), up.as_vec3());
        assert!(ours.abs_diff_eq(glam.as_dmat4(), 1e-4), "{ours} vs {glam}");
    }
}

#[test]
fn look_at_matches_directxmath_and_glm() {
    // DirectXMath Test093 basis; glm lookAtRH(eye (5,6,7), eye - 15.3 z, 0.75 y).
    let x = DVec3::new(-0.227921, -0.341882, -0.911685);
    let y = DVec3::new(-0.082918, 0.939743, -0.331674);
    let z = DVec3::new(0.970142, 0.0, -0.242536);
    let eye = DVec3::new(5.0, 6.0, 7.0);
    let m = look_at(eye, eye - 15.3 * z, 0.75 * y).unwrap();
    let expected = DMat4::from_cols(
        DVec4::new(-0.2279216, -0.0829186, 0.9701424, 0.0),
        DVec4::new(-0.3418817, 0.9397432, 0.0, 0.0),
        DVec4::new(-0.9116846, -0.3316739, -0.2425361, 0.0),
        DVec4::new(9.5726910, -2.9021487, -3.1529598, 1.0),
    );
    assert!(m.abs_diff_eq(expected, 2e-5), "{m}");
    assert!(close(m.row(0).truncate(), x, 2e-6));
}

#[test]
fn look_at_sends_center_down_minus_z_and_keeps_handedness() {
    let eye = DVec3::new(3.0, -2.0, 8.0);
    let center = DVec3::new(-1.0, 4.0, 0.5);
    let m = look_at(eye, center, DVec3::Y).unwrap();
    let c = m.transform_point3(center);
    assert!(c.x.abs() < 1e-12 && c.y.abs() < 1e-12 && c.z < 0.0, "{c}");
    assert!((c.z + eye.distance(center)).abs() < 1e-12);
    assert!(close(m.transform_point3(eye), DVec3::ZERO, 1e-12));
    // A rotation, not a mirror.
    assert!((glam::DMat3::from_mat4(m).determinant() - 1.0).abs() < 1e-12);
}

#[test]
fn chapter_basis_maps_forward_to_plus_z() {
    let eye = DVec3::new(1.0, 2.0, 3.0);
    let center = DVec3::new(4.0, -1.0, 0.0);
    let chapter = look_at_chapter(eye, center, DVec3::Y).unwrap();
    let forward = (center - eye).normalize();
    let glm = look_at(eye, center, DVec3::Y).unwrap();
    assert!(close(chapter.transform_vector3(forward), DVec3::Z, 1e-12));
    assert!(close(glm.transform_vector3(forward), -DVec3::Z, 1e-12));
    // The two agree on up, and differ in the sign of x and z: a half turn about y.
    let turn = DMat4::from_rotation_y(std::f64::consts::PI);
    assert!((turn * glm).abs_diff_eq(chapter, 1e-12));
}

#[test]
fn degenerate_look_at_is_an_error_and_the_fallback_is_defined() {
    let eye = DVec3::new(0.0, 10.0, 0.0);
    assert_eq!(look_at(eye, eye, DVec3::Y), Err(MathError::EyeAtCenter));
    assert_eq!(
        look_at(eye, DVec3::ZERO, DVec3::Y),
        Err(MathError::UpParallelToView)
    );
    assert_eq!(
        look_at(eye, DVec3::ZERO, DVec3::ZERO),
        Err(MathError::UpParallelToView)
    );
    assert_eq!(
        look_at(eye, DVec3::ZERO, DVec3::NAN),
        Err(MathError::NonFinite)
    );
    // Looking straight down: screen right stays +X, screen up is -Z (the top view).
    let top = look_at_or_fallback(eye, DVec3::ZERO, DVec3::Y).unwrap();
    assert!(close(top.transform_vector3(DVec3::X), DVec3::X, 1e-12));
    assert!(close(top.transform_vector3(-DVec3::Z), DVec3::Y, 1e-12));
    // Looking straight up (the bottom view): right +X, up +Z.
    let bottom = look_at_or_fallback(-eye, DVec3::ZERO, DVec3::Y).unwrap();
    assert!(close(bottom.transform_vector3(DVec3::X), DVec3::X, 1e-12));
    assert!(close(bottom.transform_vector3(DVec3::Z), DVec3::Y, 1e-12));
    assert_eq!(
        look_at_or_fallback(eye, eye, DVec3::Y),
        Err(MathError::EyeAtCenter)
    );
    let _ = Vec3::ZERO;
}

#[test]
fn camera_composes_view_and_projection() {
    let camera = Camera {
        eye: DVec3::new(0.0, 0.0, 5.0),
        center: DVec3::ZERO,
        up: DVec3::Y,
        projection: Projection::Perspective {
            fovy: 60f64.to_radians(),
            near: 0.1,
            far: 100.0,
        },
    };
    let m = camera
        .clip_from_world(800.0 / 600.0, DepthRange::NegativeOneToOne)
        .unwrap();
    let expected =
        glam::camera::rh::proj::opengl::perspective(60f32.to_radians(), 800.0 / 600.0, 0.1, 100.0)
            * glam::camera::rh::view::look_at_mat4(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y);
    assert!(m.abs_diff_eq(expected.as_dmat4(), 1e-5));
    // The orthographic camera shows `height` world units across the viewport's height.
    let ortho = Camera {
        projection: Projection::Orthographic {
            shear: glam::DVec2::ZERO,
            height: 4.0,
            near: -10.0,
            far: 10.0,
        },
        ..camera
    };
    let m = ortho.clip_from_world(2.0, DepthRange::ZeroToOne).unwrap();
    assert!(close(
        m.project_point3(DVec3::new(4.0, 2.0, 0.0)),
        DVec3::new(1.0, 1.0, 0.75),
        1e-12
    ));
    assert!(ortho.clip_from_world(0.0, DepthRange::ZeroToOne).is_err());
}
