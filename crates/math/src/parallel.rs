//! Parallel projections onto a drawing sheet: orthographic (the principal views and the
//! axonometric ones) and oblique (cavalier, cabinet), each one affine map from world to view
//! space, in which every projector (the line of points drawn at one sheet point) runs along
//! the view's z axis. Hidden lines are then a 2D overlap and a depth comparison.

use glam::{DAffine3, DMat3, DVec3};

use crate::MathError;

/// A parallel projection: `view_from_world` takes a world point to view space, where x is
/// to the right on the sheet, y up on the sheet (both in world units, before the drawing's
/// scale) and z is the depth, increasing away from the viewer. For an orthographic
/// projection the map is a rotation; for an oblique one a shear.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParallelProjection {
    view_from_world: DAffine3,
    world_from_view: DAffine3,
}

impl ParallelProjection {
    /// From a world-to-view map, which must be invertible and finite.
    pub fn from_matrix(view_from_world: DAffine3) -> Result<Self, MathError> {
        let det = view_from_world.matrix3.determinant();
        if !(view_from_world.is_finite() && det.is_finite() && det.abs() > 1e-12) {
            return Err(MathError::InvalidProjection("singular parallel projection"));
        }
        Ok(Self {
            view_from_world,
            world_from_view: view_from_world.inverse(),
        })
    }

    /// An orthographic view looking along `direction` with `up` up on the sheet (as
    /// `look_at`: right = direction x up).
    pub fn orthographic(direction: DVec3, up: DVec3) -> Result<Self, MathError> {
        Self::from_matrix(DAffine3::from_mat3(sheet_basis(direction, up)?))
    }

    /// An axonometric (orthographic) view from the front-right-top: the viewer at
    /// `azimuth_degrees` from +Z towards +X and `elevation_degrees` above the horizontal,
    /// +Y up on the sheet.
    pub fn axonometric(azimuth_degrees: f64, elevation_degrees: f64) -> Result<Self, MathError> {
        let (a, e) = (azimuth_degrees.to_radians(), elevation_degrees.to_radians());
        let towards_viewer = DVec3::new(a.sin() * e.cos(), e.sin(), a.cos() * e.cos());
        Self::orthographic(-towards_viewer, DVec3::Y)
    }

    /// Isometric: the three axes equally foreshortened (azimuth 45 degrees, elevation
    /// atan(1 / sqrt 2) = 35.26 degrees).
    pub fn isometric() -> Self {
        Self::axonometric(45.0, (1.0 / 2f64.sqrt()).atan().to_degrees())
            .expect("the isometric projection is valid")
    }

    /// Dimetric after ISO 5456-3: X and Y foreshortened equally, Z to half of them (the
    /// view direction's components 1/3, 1/3, sqrt(7)/3: azimuth 20.70 and elevation 19.47
    /// degrees).
    pub fn dimetric() -> Self {
        let azimuth = (1.0 / 7f64.sqrt()).atan().to_degrees();
        let elevation = (1.0f64 / 3.0).asin().to_degrees();
        Self::axonometric(azimuth, elevation).expect("the dimetric projection is valid")
    }

    /// A trimetric view: the three axes foreshortened differently (azimuth 30, elevation
    /// 20 degrees).
    pub fn trimetric() -> Self {
        Self::axonometric(30.0, 20.0).expect("the trimetric projection is valid")
    }

    /// An oblique view onto the front plane (XY true size): the receding axis (-Z, away
    /// from the viewer) drawn at `angle_degrees` above the sheet's x axis, shortened by
    /// `receding`: 1 is cavalier, 0.5 cabinet. A shear, so the projectors are not
    /// perpendicular to the sheet.
    pub fn oblique(receding: f64, angle_degrees: f64) -> Result<Self, MathError> {
        if !(receding.is_finite() && receding > 0.0 && angle_degrees.is_finite()) {
            return Err(MathError::InvalidProjection(
                "oblique projection needs a positive, finite receding factor",
            ));
        }
        let a = angle_degrees.to_radians();
        // x = X - k cos(a) Z, y = Y - k sin(a) Z, depth = -Z (columns: images of X, Y, Z).
        let m = DMat3::from_cols(
            DVec3::X,
            DVec3::Y,
            DVec3::new(-receding * a.cos(), -receding * a.sin(), -1.0),
        );
        Self::from_matrix(DAffine3::from_mat3(m))
    }

    /// Cavalier oblique at 45 degrees (receding axis at full length).
    pub fn cavalier() -> Self {
        Self::oblique(1.0, 45.0).expect("the cavalier projection is valid")
    }

    /// Cabinet oblique at 45 degrees (receding axis at half length).
    pub fn cabinet() -> Self {
        Self::oblique(0.5, 45.0).expect("the cabinet projection is valid")
    }

    /// World to view.
    pub fn view_from_world(&self) -> DAffine3 {
        self.view_from_world
    }

    /// View to world.
    pub fn world_from_view(&self) -> DAffine3 {
        self.world_from_view
    }

    /// A world point in view space.
    pub fn project(&self, world: DVec3) -> DVec3 {
        self.view_from_world.transform_point3(world)
    }

    /// The world point of a view-space point.
    pub fn unproject(&self, view: DVec3) -> DVec3 {
        self.world_from_view.transform_point3(view)
    }

    /// The projectors' world direction, unit length, pointing away from the viewer: where
    /// a pick ray of this view runs. Perpendicular to the sheet for orthographic views,
    /// oblique for oblique ones.
    pub fn projector(&self) -> DVec3 {
        self.world_from_view.transform_vector3(DVec3::Z).normalize()
    }
}

/// The rotation taking world directions to (right, up on the sheet, `direction`) for a view
/// looking along `direction` with `up` up (right = direction x up, as `look_at`): its rows
/// are those three unit vectors.
pub(crate) fn sheet_basis(direction: DVec3, up: DVec3) -> Result<DMat3, MathError> {
    let forward = direction
        .try_normalize()
        .ok_or(MathError::DegenerateDirection)?;
    let right = forward
        .cross(up)
        .try_normalize()
        .ok_or(MathError::UpParallelToView)?;
    let sheet_up = right.cross(forward);
    // Rows right, up, forward: the transpose of the matrix with those columns.
    Ok(DMat3::from_cols(right, sheet_up, forward).transpose())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DVec3, b: DVec3) -> bool {
        (a - b).length() < 1e-12
    }

    #[test]
    fn the_front_view_keeps_x_and_y_and_looks_along_minus_z() {
        let front = ParallelProjection::orthographic(DVec3::NEG_Z, DVec3::Y).unwrap();
        assert!(close(
            front.project(DVec3::new(1.0, 2.0, 3.0)),
            DVec3::new(1.0, 2.0, -3.0)
        ));
        assert!(close(front.projector(), DVec3::NEG_Z));
        let top = ParallelProjection::orthographic(DVec3::NEG_Y, DVec3::NEG_Z).unwrap();
        assert!(close(
            top.project(DVec3::new(1.0, 2.0, 3.0)),
            DVec3::new(1.0, -3.0, -2.0)
        ));
    }

    #[test]
    fn axonometric_views_foreshorten_the_axes_as_named() {
        let length = |p: &ParallelProjection, axis: DVec3| {
            let v = p.project(axis) - p.project(DVec3::ZERO);
            v.truncate().length()
        };
        let iso = ParallelProjection::isometric();
        let (x, y, z) = (
            length(&iso, DVec3::X),
            length(&iso, DVec3::Y),
            length(&iso, DVec3::Z),
        );
        assert!((x - y).abs() < 1e-12 && (y - z).abs() < 1e-12);
        assert!((x - (2.0f64 / 3.0).sqrt()).abs() < 1e-12);
        let di = ParallelProjection::dimetric();
        let (x, y, z) = (
            length(&di, DVec3::X),
            length(&di, DVec3::Y),
            length(&di, DVec3::Z),
        );
        assert!((x - y).abs() < 1e-12 && (z - 0.5 * x).abs() < 1e-12);
        let tri = ParallelProjection::trimetric();
        let (x, y, z) = (
            length(&tri, DVec3::X),
            length(&tri, DVec3::Y),
            length(&tri, DVec3::Z),
        );
        assert!((x - y).abs() > 1e-3 && (y - z).abs() > 1e-3 && (x - z).abs() > 1e-3);
        // Vertical stays vertical on the sheet.
        let up = iso.project(DVec3::Y) - iso.project(DVec3::ZERO);
        assert!(up.x.abs() < 1e-12 && up.y > 0.0);
    }

    #[test]
    fn oblique_views_keep_the_front_plane_and_shear_the_depth() {
        let cav = ParallelProjection::cavalier();
        let cab = ParallelProjection::cabinet();
        // The front plane at true size.
        assert!(close(
            cav.project(DVec3::new(2.0, 3.0, 0.0)),
            DVec3::new(2.0, 3.0, 0.0)
        ));
        // The receding axis at 45 degrees, full and half length.
        let away =
            |p: &ParallelProjection| (p.project(DVec3::NEG_Z) - p.project(DVec3::ZERO)).truncate();
        assert!((away(&cav).length() - 1.0).abs() < 1e-12);
        assert!((away(&cab).length() - 0.5).abs() < 1e-12);
        assert!((away(&cav).y.atan2(away(&cav).x).to_degrees() - 45.0).abs() < 1e-9);
        // Projectors: every point along one maps to the same sheet point, deeper.
        let d = cav.projector();
        let p = DVec3::new(0.3, -0.7, 2.0);
        let (a, b) = (cav.project(p), cav.project(p + 2.5 * d));
        assert!((a.truncate() - b.truncate()).length() < 1e-12 && b.z > a.z);
        assert!(d.dot(DVec3::NEG_Z) < 0.99, "not perpendicular to the sheet");
        assert!(ParallelProjection::oblique(0.0, 45.0).is_err());
        assert!(ParallelProjection::oblique(f64::NAN, 45.0).is_err());
    }
}
