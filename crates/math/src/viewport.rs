//! Viewports: NDC <-> pixel mapping, project and unproject.
//!
//! Pixel coordinates have their origin at the top-left corner of the target, x right and
//! y down; pixel (i, j) covers [i, i + 1) x [j, j + 1) and has its centre at
//! (i + 0.5, j + 0.5). A viewport is any rectangle of the target, so the four views of
//! riss are four viewports of one image. glm's `project`/`unProject` use a bottom-left
//! origin instead: y_glm = H - y_riss, with H the height of the whole target.

use glam::{DMat4, DVec2, DVec3, DVec4};

use crate::{DepthRange, MathError};

/// A rectangle of the render target in pixels (top-left origin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viewport {
    /// Left edge in pixels.
    pub x: f64,
    /// Top edge in pixels.
    pub y: f64,
    /// Width in pixels (> 0).
    pub width: f64,
    /// Height in pixels (> 0).
    pub height: f64,
}

impl Viewport {
    /// A viewport at (x, y) with the given size.
    pub fn new(x: f64, y: f64, width: f64, height: f64) -> Self {
        Self {
            x,
            y,
            width,
            height,
        }
    }

    /// A viewport covering a whole `width` x `height` target.
    pub fn full(width: f64, height: f64) -> Self {
        Self::new(0.0, 0.0, width, height)
    }

    fn check(&self) -> Result<(), MathError> {
        if !(self.x.is_finite() && self.y.is_finite()) {
            return Err(MathError::NonFinite);
        }
        if !(self.width > 0.0
            && self.height > 0.0
            && self.width.is_finite()
            && self.height.is_finite())
        {
            return Err(MathError::EmptyViewport);
        }
        Ok(())
    }

    /// width / height, the aspect the projections take.
    pub fn aspect(&self) -> Result<f64, MathError> {
        self.check()?;
        Ok(self.width / self.height)
    }

    /// The centre of pixel (i, j): (i + 0.5, j + 0.5).
    pub fn pixel_center(i: i64, j: i64) -> DVec2 {
        DVec2::new(i as f64 + 0.5, j as f64 + 0.5)
    }

    /// NDC (x, y in [-1, 1], y up) to pixel coordinates:
    /// px = x0 + (ndc.x + 1) / 2 * width, py = y0 + (1 - ndc.y) / 2 * height.
    pub fn pixel_from_ndc(&self, ndc: DVec2) -> DVec2 {
        DVec2::new(
            self.x + (ndc.x + 1.0) * 0.5 * self.width,
            self.y + (1.0 - ndc.y) * 0.5 * self.height,
        )
    }

    /// Pixel coordinates to NDC, the inverse of [`Viewport::pixel_from_ndc`]:
    /// ndc.x = 2 (px - x0) / width - 1, ndc.y = 1 - 2 (py - y0) / height.
    pub fn ndc_from_pixel(&self, pixel: DVec2) -> Result<DVec2, MathError> {
        self.check()?;
        if !pixel.is_finite() {
            return Err(MathError::NonFinite);
        }
        Ok(DVec2::new(
            2.0 * (pixel.x - self.x) / self.width - 1.0,
            1.0 - 2.0 * (pixel.y - self.y) / self.height,
        ))
    }

    /// Whether a pixel position lies inside the viewport rectangle.
    pub fn contains(&self, pixel: DVec2) -> bool {
        pixel.x >= self.x
            && pixel.y >= self.y
            && pixel.x < self.x + self.width
            && pixel.y < self.y + self.height
    }
}

/// Projects a world point to window coordinates: (pixel x, pixel y, window depth in
/// [0, 1]), where depth 0 is the near plane in both conventions (glm `project`, with the
/// top-left pixel origin). `None` when the point is on the eye plane (clip w = 0).
pub fn project(
    point_in_world: DVec3,
    clip_from_world: &DMat4,
    viewport: &Viewport,
    depth: DepthRange,
) -> Option<DVec3> {
    let clip = *clip_from_world * point_in_world.extend(1.0);
    if clip.w == 0.0 || !clip.is_finite() {
        return None;
    }
    let ndc = clip.truncate() / clip.w;
    let pixel = viewport.pixel_from_ndc(ndc.truncate());
    Some(pixel.extend(depth.window_from_ndc(ndc.z)))
}

/// Unprojects window coordinates (pixel x, pixel y, window depth in [0, 1]) back to a
/// world point: window -> NDC -> `world_from_clip` -> divide by w (glm `unProject` /
/// `unProjectZO` with a top-left origin). `None` for a singular matrix, an empty
/// viewport, or a point at infinity.
pub fn unproject(
    window: DVec3,
    clip_from_world: &DMat4,
    viewport: &Viewport,
    depth: DepthRange,
) -> Option<DVec3> {
    let world_from_clip = clip_from_world.inverse();
    if !world_from_clip.is_finite() {
        return None;
    }
    unproject_with_inverse(window, &world_from_clip, viewport, depth)
}

/// [`unproject`] with `world_from_clip` already inverted (for many points per frame).
pub fn unproject_with_inverse(
    window: DVec3,
    world_from_clip: &DMat4,
    viewport: &Viewport,
    depth: DepthRange,
) -> Option<DVec3> {
    let ndc = viewport.ndc_from_pixel(window.truncate()).ok()?;
    let clip = DVec4::new(ndc.x, ndc.y, depth.ndc_from_window(window.z), 1.0);
    let world = *world_from_clip * clip;
    if world.w == 0.0 || !world.is_finite() {
        return None;
    }
    let point = world.truncate() / world.w;
    point.is_finite().then_some(point)
}
