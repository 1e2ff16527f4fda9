//! Projection matrices (`clip_from_view`) for a right-handed view space that looks down -Z.
//!
//! Every projection exists in two depth conventions:
//! - `_gl`: NDC z in [-1, 1], near -> -1, far -> +1 (OpenGL; the lecture's derivation).
//! - `_zo`: NDC z in [0, 1], near -> 0, far -> 1 (wgpu, Direct3D, Metal).
//!
//! `near` and `far` are distances along the view direction (positive in front of the eye),
//! as in glOrtho/glFrustum. NDC x and y are in [-1, 1] with +y up in both conventions.

use glam::{DMat4, DVec4};

use crate::MathError;

/// Which NDC depth range a `clip_from_view` matrix maps near..far to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DepthRange {
    /// z in [-1, 1] (OpenGL, glm's default `_NO`).
    NegativeOneToOne,
    /// z in [0, 1] (wgpu, Direct3D, Metal, glm's `_ZO`).
    ZeroToOne,
}

impl DepthRange {
    /// NDC depth of the near plane: -1 or 0.
    pub fn ndc_near(self) -> f64 {
        match self {
            DepthRange::NegativeOneToOne => -1.0,
            DepthRange::ZeroToOne => 0.0,
        }
    }

    /// Converts NDC depth to window depth in [0, 1] (glm's project: (z + 1) / 2 for
    /// [-1, 1], z itself for [0, 1]).
    pub fn window_from_ndc(self, ndc_z: f64) -> f64 {
        match self {
            DepthRange::NegativeOneToOne => (ndc_z + 1.0) * 0.5,
            DepthRange::ZeroToOne => ndc_z,
        }
    }

    /// Inverse of [`DepthRange::window_from_ndc`].
    pub fn ndc_from_window(self, window_z: f64) -> f64 {
        match self {
            DepthRange::NegativeOneToOne => window_z * 2.0 - 1.0,
            DepthRange::ZeroToOne => window_z,
        }
    }
}

fn check_box(l: f64, r: f64, b: f64, t: f64, n: f64, f: f64) -> Result<(), MathError> {
    if ![l, r, b, t, n, f].iter().all(|x| x.is_finite()) {
        return Err(MathError::NonFinite);
    }
    if l == r {
        return Err(MathError::InvalidProjection("left == right"));
    }
    if b == t {
        return Err(MathError::InvalidProjection("bottom == top"));
    }
    if n == f {
        return Err(MathError::InvalidProjection("near == far"));
    }
    Ok(())
}

/// Orthographic projection mapping the view-space box x in [l, r], y in [b, t],
/// z in [-f, -n] to NDC [-1, 1]^3 (glOrtho):
///
/// ```text
/// | 2/(r-l)   0        0         -(r+l)/(r-l) |
/// | 0         2/(t-b)  0         -(t+b)/(t-b) |
/// | 0         0        -2/(f-n)  -(f+n)/(f-n) |
/// | 0         0        0          1           |
/// ```
pub fn orthographic_gl(l: f64, r: f64, b: f64, t: f64, n: f64, f: f64) -> Result<DMat4, MathError> {
    check_box(l, r, b, t, n, f)?;
    Ok(DMat4::from_cols(
        DVec4::new(2.0 / (r - l), 0.0, 0.0, 0.0),
        DVec4::new(0.0, 2.0 / (t - b), 0.0, 0.0),
        DVec4::new(0.0, 0.0, -2.0 / (f - n), 0.0),
        DVec4::new(
            -(r + l) / (r - l),
            -(t + b) / (t - b),
            -(f + n) / (f - n),
            1.0,
        ),
    ))
}

/// Orthographic projection like [`orthographic_gl`] but with depth in [0, 1]:
/// row 3 of the matrix is (0, 0, -1/(f-n), -n/(f-n)).
pub fn orthographic_zo(l: f64, r: f64, b: f64, t: f64, n: f64, f: f64) -> Result<DMat4, MathError> {
    check_box(l, r, b, t, n, f)?;
    Ok(DMat4::from_cols(
        DVec4::new(2.0 / (r - l), 0.0, 0.0, 0.0),
        DVec4::new(0.0, 2.0 / (t - b), 0.0, 0.0),
        DVec4::new(0.0, 0.0, -1.0 / (f - n), 0.0),
        DVec4::new(-(r + l) / (r - l), -(t + b) / (t - b), -n / (f - n), 1.0),
    ))
}

fn check_frustum(l: f64, r: f64, b: f64, t: f64, n: f64, f: f64) -> Result<(), MathError> {
    check_box(l, r, b, t, n, f)?;
    if n <= 0.0 || f <= 0.0 {
        return Err(MathError::InvalidProjection(
            "perspective near and far must be > 0",
        ));
    }
    Ok(())
}

/// Perspective projection of the frustum whose near rectangle is [l, r] x [b, t] at
/// distance n, cut at distance f (glFrustum). With A = -(f+n)/(f-n) and B = -2fn/(f-n):
///
/// ```text
/// | 2n/(r-l)  0         (r+l)/(r-l)   0 |
/// | 0         2n/(t-b)  (t+b)/(t-b)   0 |
/// | 0         0          A            B |
/// | 0         0         -1            0 |
/// ```
pub fn frustum_gl(l: f64, r: f64, b: f64, t: f64, n: f64, f: f64) -> Result<DMat4, MathError> {
    check_frustum(l, r, b, t, n, f)?;
    Ok(DMat4::from_cols(
        DVec4::new(2.0 * n / (r - l), 0.0, 0.0, 0.0),
        DVec4::new(0.0, 2.0 * n / (t - b), 0.0, 0.0),
        DVec4::new(
            (r + l) / (r - l),
            (t + b) / (t - b),
            -(f + n) / (f - n),
            -1.0,
        ),
        DVec4::new(0.0, 0.0, -2.0 * f * n / (f - n), 0.0),
    ))
}

/// Perspective projection like [`frustum_gl`] with depth in [0, 1]:
/// A = -f/(f-n), B = -fn/(f-n).
pub fn frustum_zo(l: f64, r: f64, b: f64, t: f64, n: f64, f: f64) -> Result<DMat4, MathError> {
    check_frustum(l, r, b, t, n, f)?;
    Ok(DMat4::from_cols(
        DVec4::new(2.0 * n / (r - l), 0.0, 0.0, 0.0),
        DVec4::new(0.0, 2.0 * n / (t - b), 0.0, 0.0),
        DVec4::new((r + l) / (r - l), (t + b) / (t - b), -f / (f - n), -1.0),
        DVec4::new(0.0, 0.0, -f * n / (f - n), 0.0),
    ))
}

/// The symmetric near rectangle of a perspective camera: top = near * tan(fovy / 2),
/// right = top * aspect, with aspect = width / height (glm's convention; not the lecture's
/// ratio of angles). Returns (right, top).
fn perspective_extent(fovy: f64, aspect: f64, near: f64) -> Result<(f64, f64), MathError> {
    if !(fovy.is_finite() && aspect.is_finite() && near.is_finite()) {
        return Err(MathError::NonFinite);
    }
    if !(fovy > 0.0 && fovy < std::f64::consts::PI) {
        return Err(MathError::InvalidProjection("fovy must be in (0, pi)"));
    }
    if aspect <= 0.0 {
        return Err(MathError::InvalidProjection("aspect must be > 0"));
    }
    let top = near * (fovy * 0.5).tan();
    Ok((top * aspect, top))
}

/// Perspective projection from a vertical field of view `fovy` (radians) and
/// `aspect` = width / height, built as `frustum_gl(-r, r, -t, t, near, far)` with
/// t = near * tan(fovy / 2) and r = t * aspect. Because l, r, b, t scale with `near`,
/// moving the near plane does not change the field of view (only depth precision and
/// what is clipped). Equals glm `perspectiveRH_NO` and glam `perspective_rh_gl`.
pub fn perspective_gl(fovy: f64, aspect: f64, near: f64, far: f64) -> Result<DMat4, MathError> {
    let (right, top) = perspective_extent(fovy, aspect, near)?;
    frustum_gl(-right, right, -top, top, near, far)
}

/// Perspective projection like [`perspective_gl`] with depth in [0, 1]; equals glm
/// `perspectiveRH_ZO` and glam `perspective_rh`.
pub fn perspective_zo(fovy: f64, aspect: f64, near: f64, far: f64) -> Result<DMat4, MathError> {
    let (right, top) = perspective_extent(fovy, aspect, near)?;
    frustum_zo(-right, right, -top, top, near, far)
}
