//! Projections against closed forms, glam, and the glm/cglm/DirectXMath reference values.

use glam::camera::rh::proj::{directx as dx_proj, opengl as gl_proj};
use glam::{DMat4, DVec4, Mat4};
use riss_math::{
    DepthRange, frustum_gl, frustum_zo, orthographic_gl, orthographic_zo, perspective_gl,
    perspective_zo,
};

fn assert_mat_close(actual: DMat4, expected: [[f64; 4]; 4], tolerance: f64) {
    let a = actual.to_cols_array_2d();
    for c in 0..4 {
        for r in 0..4 {
            assert!(
                (a[c][r] - expected[c][r]).abs() <= tolerance,
                "col {c} row {r}: {} vs {}\n{actual}",
                a[c][r],
                expected[c][r]
            );
        }
    }
}

fn assert_matches_glam(actual: DMat4, glam: Mat4) {
    // glam computes in f32: compare relative to the magnitude of each entry.
    let scale = actual
        .to_cols_array()
        .iter()
        .fold(1.0_f64, |m, x| m.max(x.abs()));
    assert_mat_close(actual, glam.as_dmat4().to_cols_array_2d(), 1e-6 * scale);
}

#[test]
fn perspective_matches_glm_and_cglm_values() {
    let fovy = std::f64::consts::FRAC_PI_4;
    // cglm test_cam_rh_no.h / glm perspectiveRH_NO(pi/4, 4/3, 0.1, 100).
    let gl = perspective_gl(fovy, 640.0 / 480.0, 0.1, 100.0).unwrap();
    assert_mat_close(
        gl,
        [
            [1.8106601, 0.0, 0.0, 0.0],
            [0.0, 2.4142134, 0.0, 0.0],
            [0.0, 0.0, -1.0020020, -1.0],
            [0.0, 0.0, -0.2002002, 0.0],
        ],
        1e-6,
    );
    // cglm test_cam_rh_zo.h.
    let zo = perspective_zo(fovy, 640.0 / 480.0, 0.1, 100.0).unwrap();
    assert_mat_close(
        zo,
        [
            [1.8106601, 0.0, 0.0, 0.0],
            [0.0, 2.4142134, 0.0, 0.0],
            [0.0, 0.0, -1.0010010, -1.0],
            [0.0, 0.0, -0.1001001, 0.0],
        ],
        1e-6,
    );
    // glm's assertion: near maps to -1 (NO) / 0 (ZO), far to 1.
    for (m, near_z) in [(gl, -1.0), (zo, 0.0)] {
        let near = m.project_point3(glam::DVec3::new(0.0, 0.0, -0.1));
        let far = m.project_point3(glam::DVec3::new(0.0, 0.0, -100.0));
        assert!((near.z - near_z).abs() < 1e-12, "near {near}");
        assert!((far.z - 1.0).abs() < 1e-12, "far {far}");
    }
}

#[test]
fn perspective_matches_glam_test_vectors() {
    let fovy = 90f64.to_radians();
    let gl = perspective_gl(fovy, 2.0, 5.0, 15.0).unwrap();
    assert_mat_close(
        gl,
        [
            [0.5, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, -2.0, -1.0],
            [0.0, 0.0, -15.0, 0.0],
        ],
        1e-12,
    );
    let close = |a: DVec4, b: DVec4| (a - b).abs().max_element() < 1e-12;
    assert!(close(
        gl * DVec4::new(5.0, 5.0, -15.0, 1.0),
        DVec4::new(2.5, 5.0, 15.0, 15.0)
    ));
    assert!(close(
        gl * DVec4::new(5.0, 5.0, -5.0, 1.0),
        DVec4::new(2.5, 5.0, -5.0, 5.0)
    ));
    let zo = perspective_zo(fovy, 2.0, 5.0, 15.0).unwrap();
    let far = zo * DVec4::new(5.0, 5.0, -15.0, 1.0);
    let near = zo * DVec4::new(5.0, 5.0, -5.0, 1.0);
    assert!((far - DVec4::new(2.5, 5.0, 15.0, 15.0)).abs().max_element() < 1e-12);
    assert!((near - DVec4::new(2.5, 5.0, 0.0, 5.0)).abs().max_element() < 1e-12);
    assert_matches_glam(gl, gl_proj::perspective(fovy as f32, 2.0, 5.0, 15.0));
    assert_matches_glam(zo, dx_proj::perspective(fovy as f32, 2.0, 5.0, 15.0));
}

#[test]
fn perspective_is_frustum_with_symmetric_extent_and_near_does_not_change_fov() {
    let fovy = 1.1_f64;
    let aspect = 1.6;
    for near in [0.01, 0.5, 3.0] {
        let top = near * (fovy / 2.0).tan();
        let right = top * aspect;
        assert_eq!(
            perspective_gl(fovy, aspect, near, 100.0).unwrap(),
            frustum_gl(-right, right, -top, top, near, 100.0).unwrap()
        );
        assert_eq!(
            perspective_zo(fovy, aspect, near, 100.0).unwrap(),
            frustum_zo(-right, right, -top, top, near, 100.0).unwrap()
        );
        // The field of view is the same for every near: x and y scale (m00, m11) depend
        // only on fovy and aspect.
        let m = perspective_zo(fovy, aspect, near, 100.0).unwrap();
        assert!((m.x_axis.x - 1.0 / ((fovy / 2.0).tan() * aspect)).abs() < 1e-12);
        assert!((m.y_axis.y - 1.0 / (fovy / 2.0).tan()).abs() < 1e-12);
        // A point on the top edge of the field of view projects to y = 1.
        let p = m.project_point3(glam::DVec3::new(0.0, 10.0 * (fovy / 2.0).tan(), -10.0));
        assert!((p.y - 1.0).abs() < 1e-12);
    }
}

#[test]
fn frustum_matches_glm_and_closed_form() {
    // cglm test_cam.h frustum(-100, 100, -100, 100, 0.1, 100), values from glm.
    let m = frustum_gl(-100.0, 100.0, -100.0, 100.0, 0.1, 100.0).unwrap();
    assert_mat_close(
        m,
        [
            [0.001, 0.0, 0.0, 0.0],
            [0.0, 0.001, 0.0, 0.0],
            [0.0, 0.0, -1.0020020, -1.0],
            [0.0, 0.0, -0.2002002, 0.0],
        ],
        1e-6,
    );
    // The lecture's closed form for an off-centre frustum: A = -(f+n)/(f-n), B = -2fn/(f-n).
    let (l, r, b, t, n, f) = (-1.0, 3.0, -2.0, 0.5, 0.7, 40.0);
    let m = frustum_gl(l, r, b, t, n, f).unwrap();
    assert_mat_close(
        m,
        [
            [2.0 * n / (r - l), 0.0, 0.0, 0.0],
            [0.0, 2.0 * n / (t - b), 0.0, 0.0],
            [
                (r + l) / (r - l),
                (t + b) / (t - b),
                -(f + n) / (f - n),
                -1.0,
            ],
            [0.0, 0.0, -2.0 * f * n / (f - n), 0.0],
        ],
        1e-15,
    );
    // The near rectangle's corners land on the NDC corners in both conventions.
    for (m, z0) in [(m, -1.0), (frustum_zo(l, r, b, t, n, f).unwrap(), 0.0)] {
        let p = m.project_point3(glam::DVec3::new(l, b, -n));
        assert!(
            (p - glam::DVec3::new(-1.0, -1.0, z0)).abs().max_element() < 1e-12,
            "{p}"
        );
        let q = m.project_point3(glam::DVec3::new(r * f / n, t * f / n, -f));
        assert!((q - glam::DVec3::ONE).abs().max_element() < 1e-12, "{q}");
    }
    assert_matches_glam(
        frustum_zo(l, r, b, t, n, f).unwrap(),
        dx_proj::frustum(l as f32, r as f32, b as f32, t as f32, n as f32, f as f32),
    );
    assert_matches_glam(
        frustum_gl(l, r, b, t, n, f).unwrap(),
        gl_proj::frustum(l as f32, r as f32, b as f32, t as f32, n as f32, f as f32),
    );
}

#[test]
fn orthographic_matches_glam_test_vectors() {
    let gl = orthographic_gl(-10.0, 10.0, -5.0, 5.0, 0.0, -10.0).unwrap();
    assert_mat_close(
        gl,
        [
            [0.1, 0.0, 0.0, 0.0],
            [0.0, 0.2, 0.0, 0.0],
            [0.0, 0.0, 0.2, 0.0],
            [0.0, 0.0, -1.0, 1.0],
        ],
        1e-12,
    );
    assert!(
        (gl * DVec4::new(5.0, 5.0, -5.0, 1.0) - DVec4::new(0.5, 1.0, -2.0, 1.0))
            .abs()
            .max_element()
            < 1e-12
    );
    let zo = orthographic_zo(-10.0, 10.0, -5.0, 5.0, -10.0, 10.0).unwrap();
    assert!(
        (zo * DVec4::new(5.0, 5.0, -5.0, 1.0) - DVec4::new(0.5, 1.0, 0.75, 1.0))
            .abs()
            .max_element()
            < 1e-12
    );
    assert!(
        (zo * DVec4::new(5.0, 5.0, 5.0, 1.0) - DVec4::new(0.5, 1.0, 0.25, 1.0))
            .abs()
            .max_element()
            < 1e-12
    );
    // glm/glam [RUN]: the NO range is twice the ZO range around the middle.
    let gl = orthographic_gl(-10.0, 10.0, -5.0, 5.0, -10.0, 10.0).unwrap();
    assert!(
        (gl * DVec4::new(5.0, 5.0, -5.0, 1.0) - DVec4::new(0.5, 1.0, 0.5, 1.0))
            .abs()
            .max_element()
            < 1e-12
    );
    assert_matches_glam(
        gl,
        gl_proj::orthographic(-10.0, 10.0, -5.0, 5.0, -10.0, 10.0),
    );
    assert_matches_glam(
        zo,
        dx_proj::orthographic(-10.0, 10.0, -5.0, 5.0, -10.0, 10.0),
    );
}

#[test]
fn orthographic_matches_directxmath_closed_form() {
    // XMMatrixOrthographicRH(w, h, n, f): m00 = 2/w, m11 = 2/h, m22 = 1/(n-f), m32 = n/(n-f).
    for (w, h) in [(1.0, 1.0), (10.0, 10.0), (3.0, 2.0), (0.2, 0.5)] {
        for (n, f) in [
            (0.0, 1.0),
            (1.0, -1.0),
            (-1.0, 10.0),
            (5.0, 1000.0),
            (0.01, 0.02),
        ] {
            let m = orthographic_zo(-w / 2.0, w / 2.0, -h / 2.0, h / 2.0, n, f).unwrap();
            let expected = [
                [2.0 / w, 0.0, 0.0, 0.0],
                [0.0, 2.0 / h, 0.0, 0.0],
                [0.0, 0.0, 1.0 / (n - f), 0.0],
                [0.0, 0.0, n / (n - f), 1.0],
            ];
            assert_mat_close(m, expected, 1e-9);
        }
    }
}

#[test]
fn gl_to_zo_conversion_relates_the_two_conventions() {
    // OPENGL_TO_WGPU * perspective_gl == perspective_zo (reference_vectors.md).
    let gl_to_zo = DMat4::from_cols(
        DVec4::X,
        DVec4::Y,
        DVec4::new(0.0, 0.0, 0.5, 0.0),
        DVec4::new(0.0, 0.0, 0.5, 1.0),
    );
    let a = gl_to_zo * perspective_gl(1.0, 4.0 / 3.0, 0.1, 100.0).unwrap();
    let b = perspective_zo(1.0, 4.0 / 3.0, 0.1, 100.0).unwrap();
    assert!(a.abs_diff_eq(b, 1e-12));
    let a = gl_to_zo * orthographic_gl(-3.0, 2.0, -1.0, 4.0, -5.0, 7.0).unwrap();
    let b = orthographic_zo(-3.0, 2.0, -1.0, 4.0, -5.0, 7.0).unwrap();
    assert!(a.abs_diff_eq(b, 1e-12));
}

#[test]
fn depth_range_window_mapping_round_trips() {
    for depth in [DepthRange::NegativeOneToOne, DepthRange::ZeroToOne] {
        assert_eq!(depth.window_from_ndc(depth.ndc_near()), 0.0);
        assert_eq!(depth.window_from_ndc(1.0), 1.0);
        for z in [0.0, 0.25, 0.9] {
            assert!((depth.window_from_ndc(depth.ndc_from_window(z)) - z).abs() < 1e-15);
        }
    }
}

#[test]
fn degenerate_projections_are_errors_not_nan() {
    assert!(orthographic_gl(1.0, 1.0, 0.0, 1.0, 0.0, 1.0).is_err());
    assert!(orthographic_zo(0.0, 1.0, 2.0, 2.0, 0.0, 1.0).is_err());
    assert!(orthographic_zo(0.0, 1.0, 0.0, 1.0, 3.0, 3.0).is_err());
    assert!(frustum_gl(-1.0, 1.0, -1.0, 1.0, 0.0, 10.0).is_err());
    assert!(frustum_zo(-1.0, 1.0, -1.0, 1.0, -1.0, 10.0).is_err());
    assert!(perspective_gl(0.0, 1.0, 1.0, 2.0).is_err());
    assert!(perspective_zo(std::f64::consts::PI, 1.0, 1.0, 2.0).is_err());
    assert!(perspective_zo(1.0, 0.0, 1.0, 2.0).is_err());
    assert!(perspective_zo(1.0, 1.0, f64::NAN, 2.0).is_err());
    assert!(perspective_zo(1.0, 1.0, 1.0, 1.0).is_err());
}
