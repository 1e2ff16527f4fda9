//! Grid snaps: the grid point nearest to the cursor on the view's plane.

use glam::DVec3;

use super::frame::Frame;
use super::{SnapGrid, SnapQuery};

/// The grid point nearest to the cursor: on the plane through the grid origin facing the
/// view (orthographic) or the horizontal plane through it (perspective).
pub(super) fn grid_point(q: &SnapQuery, frame: &Frame, grid: &SnapGrid) -> Option<DVec3> {
    if !(grid.spacing.is_finite() && grid.spacing > 0.0) {
        return None;
    }
    let normal = if frame.perspective {
        DVec3::Y
    } else {
        q.camera.forward().ok()?
    };
    let ray = &frame.ray;
    let slope = normal.dot(ray.direction());
    if slope.abs() < 1e-12 {
        return None;
    }
    let t = normal.dot(grid.origin - ray.origin()) / slope;
    let on_plane = ray.at(t);
    // Round in the plane's own axes: two world axes for axis-aligned planes (the views'
    // planes), otherwise an orthonormal pair.
    let (u, v) = plane_axes(normal);
    let d = on_plane - grid.origin;
    let round = |x: f64| (x / grid.spacing).round() * grid.spacing;
    let point = grid.origin + u * round(d.dot(u)) + v * round(d.dot(v));
    Some(point)
}

/// Two unit axes spanning the plane with this normal: world axes when the normal is one.
fn plane_axes(normal: DVec3) -> (DVec3, DVec3) {
    let n = normal.abs();
    if n.x >= n.y && n.x >= n.z && n.y == 0.0 && n.z == 0.0 {
        (DVec3::Y, DVec3::Z)
    } else if n.y >= n.z && n.x == 0.0 && n.z == 0.0 {
        (DVec3::X, DVec3::Z)
    } else if n.x == 0.0 && n.y == 0.0 {
        (DVec3::X, DVec3::Y)
    } else {
        let u = normal.any_orthonormal_vector();
        (u, normal.cross(u).normalize())
    }
}
