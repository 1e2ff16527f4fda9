//! Central (perspective) projection onto a drawing sheet: a projective map from world to
//! view space in which, as for [`crate::ParallelProjection`], every projector (the line of
//! points drawn at one sheet point, here a ray from the eye) runs along the view's z axis.
//! Lines stay lines and planes stay planes in front of the eye, so hidden lines are again a
//! 2D overlap and a depth comparison.

use glam::{DMat3, DMat4, DVec3, DVec4};

use crate::parallel::sheet_basis;
use crate::{DAabb, MathError};

/// A perspective view for a drawing: the eye, the point looked at and the near plane.
///
/// View space: x to the right and y up on the sheet, both `focal * (camera x or y) /
/// distance`, so that what lies in the plane through the target perpendicular to the view
/// axis is drawn at true size; z = `focal * (1 - focal / distance)`, zero on that plane and
/// increasing away from the viewer. `distance` is the depth in front of the eye along the
/// view axis and `focal` the eye's distance from the target. Only points in front of the
/// near plane (`distance >= near`) are mapped; the drawing cuts the rest away.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CentralProjection {
    eye: DVec3,
    /// Rows: right, up, forward (the camera's axes in world space).
    camera_from_world: DMat3,
    focal: f64,
    near: f64,
}

impl CentralProjection {
    /// Looking from `eye` at `target` with `up` up on the sheet; nothing nearer than
    /// `near` in front of the eye is drawn. `near` must be positive and less than the eye's
    /// distance from the target, all inputs finite.
    pub fn new(eye: DVec3, target: DVec3, up: DVec3, near: f64) -> Result<Self, MathError> {
        if !(eye.is_finite() && target.is_finite() && up.is_finite() && near.is_finite()) {
            return Err(MathError::InvalidProjection(
                "perspective view needs finite eye, target, up and near",
            ));
        }
        let focal = (target - eye).length();
        let camera_from_world = sheet_basis(target - eye, up)?;
        if !(near > 0.0 && near < focal) {
            return Err(MathError::InvalidProjection(
                "perspective near plane must lie between the eye and the target",
            ));
        }
        Ok(Self {
            eye,
            camera_from_world,
            focal,
            near,
        })
    }

    /// The view the editor's perspective pane starts with: looking at the centre of
    /// `bounds` from `towards_viewer` (any length), at the distance where the box's
    /// bounding sphere fills `fovy` (radians) with 10 % to spare, +Y up; the near plane just
    /// in front of the sphere (or at a hundredth of the distance). An empty box frames the
    /// unit cube around the origin.
    pub fn framing(bounds: DAabb, towards_viewer: DVec3, fovy: f64) -> Result<Self, MathError> {
        let b = if bounds.is_empty() || !bounds.min.is_finite() || !bounds.max.is_finite() {
            DAabb::new(DVec3::splat(-0.5), DVec3::splat(0.5))
        } else {
            bounds
        };
        let center = b.center();
        let radius = (0.5 * b.size().length())
            .max(1e-9 * center.length())
            .max(1e-300);
        let direction = towards_viewer
            .try_normalize()
            .ok_or(MathError::DegenerateDirection)?;
        if !(fovy > 0.0 && fovy < std::f64::consts::PI) {
            return Err(MathError::InvalidProjection(
                "perspective field of view must lie in (0, pi)",
            ));
        }
        let distance = 1.1 * radius / (0.5 * fovy).sin();
        let up = if direction.cross(DVec3::Y).length() > 1e-9 {
            DVec3::Y
        } else {
            DVec3::NEG_Z
        };
        let near = (distance - 1.1 * radius).max(0.01 * distance);
        Self::new(center + direction * distance, center, up, near)
    }

    /// The eye, in world space.
    pub fn eye(&self) -> DVec3 {
        self.eye
    }

    /// The view axis (unit, away from the viewer), in world space.
    pub fn forward(&self) -> DVec3 {
        self.camera_from_world.row(2)
    }

    /// Up on the sheet (unit), in world space.
    pub fn up(&self) -> DVec3 {
        self.camera_from_world.row(1)
    }

    /// The point looked at: the eye plus the focal distance along the view axis.
    pub fn target(&self) -> DVec3 {
        self.eye + self.forward() * self.focal
    }

    /// The eye's distance from the target: the depth drawn at true size.
    pub fn focal_distance(&self) -> f64 {
        self.focal
    }

    /// The near plane's distance in front of the eye.
    pub fn near(&self) -> f64 {
        self.near
    }

    /// A world point's depth in front of the eye, along the view axis.
    pub fn distance(&self, world: DVec3) -> f64 {
        self.forward().dot(world - self.eye)
    }

    /// A world point in view space; meaningful for points in front of the eye (the result
    /// is not finite at distance 0).
    pub fn project(&self, world: DVec3) -> DVec3 {
        let c = self.camera_from_world * (world - self.eye);
        let f = self.focal;
        DVec3::new(f * c.x / c.z, f * c.y / c.z, f - f * f / c.z)
    }

    /// The world point of a view-space point (depth below `focal`, in front of the eye).
    pub fn unproject(&self, view: DVec3) -> DVec3 {
        let f = self.focal;
        let distance = f * f / (f - view.z);
        let c = DVec3::new(view.x * distance / f, view.y * distance / f, distance);
        self.eye + self.camera_from_world.transpose() * c
    }

    /// The projection as one homogeneous matrix: `project(p)` is the perspective division
    /// of `matrix * (p, 1)`.
    pub fn matrix(&self) -> DMat4 {
        let f = self.focal;
        let r = self.camera_from_world;
        let t = -(r * self.eye);
        // Rows: f * camera x, f * camera y, f * camera z - f^2, camera z.
        let row = |k: usize| r.row(k).extend(t[k]);
        let rows = [
            row(0) * f,
            row(1) * f,
            row(2) * f - DVec4::new(0.0, 0.0, 0.0, f * f),
            row(2),
        ];
        DMat4::from_cols(rows[0], rows[1], rows[2], rows[3]).transpose()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_target_plane_is_drawn_at_true_size() {
        let p =
            CentralProjection::new(DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO, DVec3::Y, 1.0).unwrap();
        let v = p.project(DVec3::new(2.0, 3.0, 0.0));
        assert!((v - DVec3::new(2.0, 3.0, 0.0)).length() < 1e-12, "{v}");
        // Twice as far: half the size, deeper.
        let far = p.project(DVec3::new(2.0, 3.0, -10.0));
        assert!((far - DVec3::new(1.0, 1.5, 5.0)).length() < 1e-12, "{far}");
        assert!(p.project(DVec3::new(0.0, 0.0, 5.0)).z < 0.0);
    }

    #[test]
    fn unproject_inverts_project_and_the_matrix_agrees() {
        let p = CentralProjection::new(
            DVec3::new(3.0, 4.0, 7.0),
            DVec3::new(0.5, 0.2, -0.3),
            DVec3::Y,
            0.1,
        )
        .unwrap();
        let m = p.matrix();
        for w in [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, -2.0, 0.5),
            DVec3::new(-3.0, 1.0, -4.0),
        ] {
            let v = p.project(w);
            assert!((p.unproject(v) - w).length() < 1e-12);
            let h = m * w.extend(1.0);
            assert!((h.truncate() / h.w - v).length() < 1e-12);
        }
        assert!((p.target() - DVec3::new(0.5, 0.2, -0.3)).length() < 1e-12);
    }

    #[test]
    fn lines_stay_lines() {
        let p =
            CentralProjection::new(DVec3::new(2.0, 5.0, 9.0), DVec3::ZERO, DVec3::Y, 0.5).unwrap();
        let (a, b) = (DVec3::new(-1.0, 0.0, 1.0), DVec3::new(2.0, 1.0, -3.0));
        let (pa, pb) = (p.project(a), p.project(b));
        for s in [0.1, 0.4, 0.8] {
            let q = p.project(a + (b - a) * s);
            // Collinear with the projected ends, depth included.
            let cross = (pb - pa).cross(q - pa).length();
            assert!(cross < 1e-10 * (pb - pa).length_squared(), "{cross}");
        }
    }

    #[test]
    fn bad_views_are_refused() {
        assert!(CentralProjection::new(DVec3::ZERO, DVec3::ZERO, DVec3::Y, 0.1).is_err());
        assert!(CentralProjection::new(DVec3::Z, DVec3::ZERO, DVec3::Z, 0.1).is_err());
        assert!(CentralProjection::new(DVec3::Z, DVec3::ZERO, DVec3::Y, 0.0).is_err());
        assert!(CentralProjection::new(DVec3::Z, DVec3::ZERO, DVec3::Y, 2.0).is_err());
        let framed = CentralProjection::framing(
            DAabb::new(DVec3::splat(-1.0), DVec3::splat(1.0)),
            DVec3::new(1.0, 0.8, 1.3),
            45f64.to_radians(),
        )
        .unwrap();
        // The whole box lies in front of the near plane.
        for x in [-1.0, 1.0] {
            for y in [-1.0, 1.0] {
                for z in [-1.0, 1.0] {
                    assert!(framed.distance(DVec3::new(x, y, z)) > framed.near());
                }
            }
        }
    }
}
