//! View state and navigation: pan, zoom to the cursor, orbit, frame; and linked
//! orthographic views whose shared axes stay aligned.

use glam::{DQuat, DVec2, DVec3};
use riss_math::{Camera, DAabb, Projection, Viewport};

use super::{ViewKind, frame_all};

/// Smallest and largest visible height of an orthographic view (world units), so that
/// zooming can neither collapse nor overflow the projection.
const ORTHO_HEIGHT_RANGE: (f64, f64) = (1e-6, 1e9);

/// One viewport's camera, as the editor navigates it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewState {
    /// Which view this is (axis views may be flipped; perspective orbits).
    pub kind: ViewKind,
    /// The camera.
    pub camera: Camera,
}

impl ViewState {
    /// The view framing `bounds` in a `width` x `height` viewport ("frame all").
    pub fn framed(kind: ViewKind, bounds: DAabb, width: u32, height: u32) -> Self {
        Self {
            kind,
            camera: frame_all(kind, bounds, width, height),
        }
    }

    /// World units per pixel at the camera's centre: the orthographic height over the
    /// viewport height, or the perspective field of view at the centre's distance.
    pub fn units_per_pixel(&self, viewport: &Viewport) -> f64 {
        match self.camera.projection {
            Projection::Orthographic { height, .. } => height / viewport.height,
            Projection::Perspective { fovy, .. } => {
                2.0 * (fovy * 0.5).tan() * self.camera.eye.distance(self.camera.center)
                    / viewport.height
            }
        }
    }

    /// The view's screen right, screen up and view direction in world space (unit);
    /// `None` for a camera whose eye sits on its centre.
    pub fn screen_axes(&self) -> Option<(DVec3, DVec3, DVec3)> {
        let forward = self.camera.forward().ok()?;
        let right = forward
            .cross(self.camera.up)
            .try_normalize()
            .unwrap_or(self.kind.screen_right());
        Some((right, right.cross(forward), forward))
    }

    /// Moves the view so that the scene follows the cursor by `delta` pixels (x right,
    /// y down): the camera moves the other way in its view plane.
    pub fn pan(&mut self, delta: DVec2, viewport: &Viewport) {
        let Some((right, up, _)) = self.screen_axes() else {
            return;
        };
        let scale = self.units_per_pixel(viewport);
        let shift = (-delta.x * right + delta.y * up) * scale;
        self.camera.eye += shift;
        self.camera.center += shift;
    }

    /// Zooms by `factor` (> 1 zooms in) keeping the world point under `cursor` (pixel
    /// coordinates in `viewport`) where it is on the screen.
    pub fn zoom_at(&mut self, cursor: DVec2, factor: f64, viewport: &Viewport) {
        if !(factor.is_finite() && factor > 0.0) {
            return;
        }
        let Some((right, up, forward)) = self.screen_axes() else {
            return;
        };
        // The cursor's offset from the viewport centre, in world units at the centre.
        let Ok(ndc) = viewport.ndc_from_pixel(cursor) else {
            return;
        };
        let before = self.units_per_pixel(viewport);
        let offset = DVec2::new(ndc.x * viewport.width, ndc.y * viewport.height) * 0.5 * before;
        match &mut self.camera.projection {
            Projection::Orthographic { height, .. } => {
                let new_height =
                    (*height / factor).clamp(ORTHO_HEIGHT_RANGE.0, ORTHO_HEIGHT_RANGE.1);
                let ratio = new_height / *height;
                *height = new_height;
                // Keep the point under the cursor fixed: move the centre towards it.
                let shift = (offset.x * right + offset.y * up) * (1.0 - ratio);
                self.camera.eye += shift;
                self.camera.center += shift;
            }
            Projection::Perspective { near, far, .. } => {
                // Dolly towards the cursor's point on the focal plane.
                let target = self.camera.center + offset.x * right + offset.y * up;
                let distance = self.camera.eye.distance(self.camera.center);
                let new_distance = (distance / factor).max(1e-6);
                let ratio = new_distance / distance;
                self.camera.center = target + (self.camera.center - target) * ratio;
                self.camera.eye = self.camera.center - forward * new_distance;
                *near = (*near * ratio).max(1e-6);
                *far *= ratio;
            }
        }
    }

    /// Orbits a perspective view about its centre: `delta` pixels turn it about world
    /// +Y (horizontal) and about its right axis (vertical), Blender's turntable. Axis
    /// views do not orbit.
    pub fn orbit(&mut self, delta: DVec2) {
        if self.kind.is_orthographic() {
            return;
        }
        let radians_per_pixel = 0.005;
        let offset = self.camera.eye - self.camera.center;
        let yaw = DQuat::from_rotation_y(-delta.x * radians_per_pixel);
        let right = (-offset)
            .cross(DVec3::Y)
            .try_normalize()
            .unwrap_or(DVec3::X);
        let pitch = DQuat::from_axis_angle(right, -delta.y * radians_per_pixel);
        let turned = yaw * pitch * offset;
        // Stop short of the poles, where up would be parallel to the view direction.
        if turned.normalize().dot(DVec3::Y).abs() < 0.999 {
            self.camera.eye = self.camera.center + turned;
        } else {
            self.camera.eye = self.camera.center + yaw * offset;
        }
        self.camera.up = DVec3::Y;
    }
}

/// Which world axes two axis views share on screen: top and front share X, front and
/// side share Y, top and side share Z.
pub fn shared_axes(a: ViewKind, b: ViewKind) -> Vec<DVec3> {
    if !(a.is_orthographic() && b.is_orthographic()) {
        return Vec::new();
    }
    let axes_a = [a.screen_right(), a.screen_up()];
    let axes_b = [b.screen_right(), b.screen_up()];
    [DVec3::X, DVec3::Y, DVec3::Z]
        .into_iter()
        .filter(|axis| {
            axes_a.iter().any(|v| v.dot(*axis).abs() > 0.5)
                && axes_b.iter().any(|v| v.dot(*axis).abs() > 0.5)
        })
        .collect()
}

/// Aligns the other axis views with `source` (the one just navigated): on every shared
/// world axis their centres take the source's coordinate, and they take the source's
/// scale (world units per pixel), so a point lines up across the views.
pub fn sync_linked(
    source: &ViewState,
    source_viewport: &Viewport,
    others: &mut [(&mut ViewState, Viewport)],
) {
    if !source.kind.is_orthographic() {
        return;
    }
    let scale = source.units_per_pixel(source_viewport);
    for (view, viewport) in others.iter_mut() {
        if !view.kind.is_orthographic() || view.kind == source.kind {
            continue;
        }
        let axes = shared_axes(source.kind, view.kind);
        if axes.is_empty() {
            continue;
        }
        let mut shift = DVec3::ZERO;
        for axis in axes {
            shift += axis * (source.camera.center.dot(axis) - view.camera.center.dot(axis));
        }
        view.camera.center += shift;
        view.camera.eye += shift;
        if let Projection::Orthographic { height, .. } = &mut view.camera.projection {
            *height = scale * viewport.height;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bounds() -> DAabb {
        DAabb::new(DVec3::new(-2.0, -1.0, -3.0), DVec3::new(4.0, 2.0, 1.0))
    }

    fn screen_of(view: &ViewState, viewport: &Viewport, point: DVec3) -> DVec2 {
        view.camera
            .project_to_pixel(point, viewport)
            .unwrap()
            .truncate()
    }

    #[test]
    fn pan_moves_the_scene_with_the_cursor() {
        let viewport = Viewport::full(800.0, 600.0);
        for kind in ViewKind::ALL {
            let mut view = ViewState::framed(kind, bounds(), 800, 600);
            let point = DVec3::new(0.5, 0.2, -0.4);
            let before = screen_of(&view, &viewport, point);
            view.pan(DVec2::new(37.0, -12.0), &viewport);
            let after = screen_of(&view, &viewport, point);
            if kind.is_orthographic() {
                assert!(
                    (after - before - DVec2::new(37.0, -12.0)).length() < 1e-6,
                    "{kind}: {before} -> {after}"
                );
            } else {
                // In perspective the centre's depth moves exactly; others approximately.
                assert!(
                    (after - before - DVec2::new(37.0, -12.0)).length() < 15.0,
                    "{kind}"
                );
            }
        }
    }

    #[test]
    fn zoom_keeps_the_point_under_the_cursor() {
        let viewport = Viewport::new(10.0, 20.0, 640.0, 480.0);
        for kind in ViewKind::ALL {
            let mut view = ViewState::framed(kind, bounds(), 640, 480);
            let cursor = DVec2::new(500.0, 130.0);
            // A point at the centre's depth that is under the cursor now.
            let ray = view.camera.pick_ray(&viewport, cursor).unwrap();
            let t = (view.camera.center - ray.origin()).dot(view.camera.forward().unwrap())
                / ray.direction().dot(view.camera.forward().unwrap());
            let point = ray.at(t);
            let scale = view.units_per_pixel(&viewport);
            view.zoom_at(cursor, 2.0, &viewport);
            assert!(
                (view.units_per_pixel(&viewport) - scale / 2.0).abs() < 1e-9 * scale,
                "{kind}"
            );
            let after = screen_of(&view, &viewport, point);
            assert!(
                (after - cursor).length() < 1e-6,
                "{kind}: {after} vs {cursor}"
            );
        }
    }

    #[test]
    fn orbit_turns_the_perspective_view_only() {
        let mut ortho = ViewState::framed(ViewKind::Top, bounds(), 100, 100);
        let before = ortho;
        ortho.orbit(DVec2::new(50.0, 10.0));
        assert_eq!(ortho, before);
        let mut persp = ViewState::framed(ViewKind::Perspective, bounds(), 100, 100);
        let distance = persp.camera.eye.distance(persp.camera.center);
        persp.orbit(DVec2::new(80.0, 30.0));
        assert!((persp.camera.eye.distance(persp.camera.center) - distance).abs() < 1e-9);
        assert_ne!(persp.camera.eye, before.camera.eye);
        // Orbiting far up stops at the pole instead of flipping over it.
        for _ in 0..100 {
            persp.orbit(DVec2::new(0.0, 50.0));
        }
        assert!(persp.camera.view_from_world().is_ok());
    }

    #[test]
    fn linked_views_share_their_axes() {
        assert_eq!(shared_axes(ViewKind::Top, ViewKind::Front), vec![DVec3::X]);
        assert_eq!(shared_axes(ViewKind::Front, ViewKind::Side), vec![DVec3::Y]);
        assert_eq!(shared_axes(ViewKind::Top, ViewKind::Side), vec![DVec3::Z]);
        assert!(shared_axes(ViewKind::Top, ViewKind::Perspective).is_empty());
        let (vt, vf, vs) = (
            Viewport::full(400.0, 300.0),
            Viewport::full(400.0, 200.0),
            Viewport::full(300.0, 300.0),
        );
        let mut top = ViewState::framed(ViewKind::Top, bounds(), 400, 300);
        let mut front = ViewState::framed(ViewKind::Front, bounds(), 400, 200);
        let mut side = ViewState::framed(ViewKind::Side, bounds(), 300, 300);
        top.pan(DVec2::new(55.0, 20.0), &vt);
        top.zoom_at(DVec2::new(100.0, 80.0), 1.7, &vt);
        sync_linked(&top, &vt, &mut [(&mut front, vf), (&mut side, vs)]);
        // A world point has the same screen x in top and front (shared X), and its top
        // screen y matches side's screen x (shared Z), at the same scale.
        let p = DVec3::new(1.3, 0.4, -0.8);
        let q = p + DVec3::new(0.5, 0.0, 0.25);
        let (pt, qt) = (screen_of(&top, &vt, p), screen_of(&top, &vt, q));
        let (pf, qf) = (screen_of(&front, &vf, p), screen_of(&front, &vf, q));
        assert!(((qt.x - pt.x) - (qf.x - pf.x)).abs() < 1e-9, "same X scale");
        assert!((top.units_per_pixel(&vt) - front.units_per_pixel(&vf)).abs() < 1e-12);
        assert!((top.units_per_pixel(&vt) - side.units_per_pixel(&vs)).abs() < 1e-12);
        assert!((front.camera.center.x - top.camera.center.x).abs() < 1e-12);
        assert!((side.camera.center.z - top.camera.center.z).abs() < 1e-12);
    }
}
