//! The view transform (`view_from_world`) and a camera that combines it with a projection.

use glam::{DMat4, DVec2, DVec3, DVec4};

use crate::{
    DepthRange, MathError, Ray, Viewport, frustum_gl, frustum_zo, orthographic_gl, orthographic_zo,
};

/// Relative size of |f x up| below which `up` counts as parallel to the view direction.
const PARALLEL_EPSILON: f64 = 1e-12;

/// The right-handed view transform of glm `lookAt` / glam `look_at_rh`:
///
/// f = normalize(center - eye), s = normalize(f x up), u = s x f; the matrix has rows
/// (s, -s.eye), (u, -u.eye), (-f, f.eye), (0, 0, 0, 1). View space has +X = s (right),
/// +Y = u (up) and looks down -Z, so `center` lands on the negative z axis.
///
/// Errors: [`MathError::EyeAtCenter`] when eye == center, and
/// [`MathError::UpParallelToView`] when `up` is zero or parallel to center - eye.
pub fn look_at(eye: DVec3, center: DVec3, up: DVec3) -> Result<DMat4, MathError> {
    if !(eye.is_finite() && center.is_finite() && up.is_finite()) {
        return Err(MathError::NonFinite);
    }
    let forward = (center - eye)
        .try_normalize()
        .ok_or(MathError::EyeAtCenter)?;
    let up_length = up.length();
    let side = forward.cross(up);
    if up_length == 0.0 || side.length() <= PARALLEL_EPSILON * up_length {
        return Err(MathError::UpParallelToView);
    }
    let side = side.normalize();
    let camera_up = side.cross(forward);
    Ok(DMat4::from_cols(
        DVec4::new(side.x, camera_up.x, -forward.x, 0.0),
        DVec4::new(side.y, camera_up.y, -forward.y, 0.0),
        DVec4::new(side.z, camera_up.z, -forward.z, 0.0),
        DVec4::new(-side.dot(eye), -camera_up.dot(eye), forward.dot(eye), 1.0),
    ))
}

/// [`look_at`] with a defined fallback for a degenerate `up`: when `up` is parallel to the
/// view direction, a world axis is used instead: -Z when looking down (as the top view
/// does, so screen right stays +X), +Z when looking up, and +Y otherwise. Only
/// `eye == center` (or non-finite input) is still an error.
pub fn look_at_or_fallback(eye: DVec3, center: DVec3, up: DVec3) -> Result<DMat4, MathError> {
    match look_at(eye, center, up) {
        Err(MathError::UpParallelToView) => {
            let forward = (center - eye).normalize();
            let abs = forward.abs();
            let fallback = if abs.y >= abs.x && abs.y >= abs.z {
                // Looking down (the top view), screen up is -Z; looking up, +Z. Either way
                // screen right stays +X.
                if forward.y < 0.0 { -DVec3::Z } else { DVec3::Z }
            } else {
                DVec3::Y
            };
            look_at(eye, center, fallback)
        }
        other => other,
    }
}

/// The lecture's literal view basis: w = normalize(center - eye),
/// u = normalize(up x w) (that is, u = v x w with v the up direction) and v = w x u,
/// with rows (u, v, w) and translation -R eye.
///
/// The view direction maps to **+z** here, unlike [`look_at`], whose view direction maps
/// to -z. The frame is still right-handed: it is [`look_at`]'s turned half way about the
/// view y axis (u = -s, v = u, w = f), so screen x points the other way. It exists to
/// document and test that difference; riss uses [`look_at`].
pub fn look_at_chapter(eye: DVec3, center: DVec3, up: DVec3) -> Result<DMat4, MathError> {
    if !(eye.is_finite() && center.is_finite() && up.is_finite()) {
        return Err(MathError::NonFinite);
    }
    let w = (center - eye)
        .try_normalize()
        .ok_or(MathError::EyeAtCenter)?;
    let u = up
        .cross(w)
        .try_normalize()
        .ok_or(MathError::UpParallelToView)?;
    let v = w.cross(u);
    Ok(DMat4::from_cols(
        DVec4::new(u.x, v.x, w.x, 0.0),
        DVec4::new(u.y, v.y, w.y, 0.0),
        DVec4::new(u.z, v.z, w.z, 0.0),
        DVec4::new(-u.dot(eye), -v.dot(eye), -w.dot(eye), 1.0),
    ))
}

/// How a [`Camera`] projects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// Perspective with vertical field of view `fovy` (radians); the horizontal extent
    /// follows from the viewport's aspect = width / height.
    Perspective {
        /// Vertical field of view in radians, in (0, pi).
        fovy: f64,
        /// Distance of the near plane in front of the eye (> 0).
        near: f64,
        /// Distance of the far plane in front of the eye (> near).
        far: f64,
    },
    /// Parallel projection showing `height` world units vertically, centred on the view
    /// axis; the width follows from the aspect. With a `shear`, an oblique projection
    /// (cavalier, cabinet): a point at depth d (along the view direction) is drawn
    /// `shear * (d - d0)` away from where the orthographic projection draws it, d0 being
    /// the centre's depth (so the centre stays in the middle), and projectors run along
    /// (-shear.x, -shear.y, 1) in view coordinates (x right, y up, depth), not along the
    /// view axis.
    Orthographic {
        /// Visible height in world units (> 0).
        height: f64,
        /// Near plane distance along the view direction; may be negative (behind the eye),
        /// which a parallel projection allows.
        near: f64,
        /// Far plane distance along the view direction.
        far: f64,
        /// Screen offset per unit of depth: zero for orthographic views.
        shear: DVec2,
    },
}

/// A camera: eye, centre and up (the lecture's model), and a projection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position in world space.
    pub eye: DVec3,
    /// The point looked at, in world space.
    pub center: DVec3,
    /// The approximate up direction in world space.
    pub up: DVec3,
    /// The projection.
    pub projection: Projection,
}

impl Camera {
    /// `view_from_world`: [`look_at_or_fallback`] of eye, center, up.
    pub fn view_from_world(&self) -> Result<DMat4, MathError> {
        look_at_or_fallback(self.eye, self.center, self.up)
    }

    /// `clip_from_view` for a viewport with `aspect` = width / height, in the given depth
    /// convention.
    pub fn clip_from_view(&self, aspect: f64, depth: DepthRange) -> Result<DMat4, MathError> {
        if !(aspect.is_finite() && aspect > 0.0) {
            return Err(MathError::InvalidProjection("aspect must be > 0"));
        }
        match self.projection {
            Projection::Perspective { fovy, near, far } => {
                if !(fovy > 0.0 && fovy < std::f64::consts::PI) {
                    return Err(MathError::InvalidProjection("fovy must be in (0, pi)"));
                }
                let top = near * (fovy * 0.5).tan();
                let right = top * aspect;
                match depth {
                    DepthRange::NegativeOneToOne => frustum_gl(-right, right, -top, top, near, far),
                    DepthRange::ZeroToOne => frustum_zo(-right, right, -top, top, near, far),
                }
            }
            Projection::Orthographic {
                height,
                near,
                far,
                shear,
            } => {
                if !(height > 0.0) {
                    return Err(MathError::InvalidProjection(
                        "orthographic height must be > 0",
                    ));
                }
                if !shear.is_finite() {
                    return Err(MathError::InvalidProjection("oblique shear must be finite"));
                }
                let top = height * 0.5;
                let right = top * aspect;
                let parallel = match depth {
                    DepthRange::NegativeOneToOne => {
                        orthographic_gl(-right, right, -top, top, near, far)
                    }
                    DepthRange::ZeroToOne => orthographic_zo(-right, right, -top, top, near, far),
                }?;
                // View space looks along -z: depth = -z. The shear is about the centre's
                // depth d0, so the centre stays in the middle of the view:
                // x' = x + shear.x * (depth - d0) = x - shear.x * (z + d0).
                let d0 = (self.center - self.eye).length();
                let oblique = DMat4::from_cols(
                    DVec4::X,
                    DVec4::Y,
                    DVec4::new(-shear.x, -shear.y, 1.0, 0.0),
                    DVec4::new(-shear.x * d0, -shear.y * d0, 0.0, 1.0),
                );
                Ok(parallel * oblique)
            }
        }
    }

    /// `clip_from_world = clip_from_view * view_from_world`.
    pub fn clip_from_world(&self, aspect: f64, depth: DepthRange) -> Result<DMat4, MathError> {
        Ok(self.clip_from_view(aspect, depth)? * self.view_from_world()?)
    }

    /// Where `point_in_world` appears in `viewport`: the pixel position (x, y, top-left
    /// origin, fractional) and the window depth z in [0, 1] for points between the near
    /// and far planes (wgpu's depth range). The one derivation of world point to pane
    /// pixel, the inverse of [`Camera::pick_ray`]'s pixel. `None` when there is no such
    /// pixel: an empty viewport, a degenerate camera, a point on the eye plane of a
    /// perspective camera, or non-finite input.
    pub fn project_to_pixel(&self, point_in_world: DVec3, viewport: &Viewport) -> Option<DVec3> {
        let depth = DepthRange::ZeroToOne;
        let clip_from_world = self.clip_from_world(viewport.aspect().ok()?, depth).ok()?;
        crate::project(point_in_world, &clip_from_world, viewport, depth)
            .filter(|window| window.is_finite())
    }

    /// Unit view direction, center - eye normalised.
    pub fn forward(&self) -> Result<DVec3, MathError> {
        (self.center - self.eye)
            .try_normalize()
            .ok_or(MathError::EyeAtCenter)
    }

    /// Whether the projection is orthographic.
    pub fn is_orthographic(&self) -> bool {
        matches!(self.projection, Projection::Orthographic { .. })
    }

    /// The world-space picking ray through the point `pixel` (pixel coordinates, top-left
    /// origin; the centre of pixel (i, j) is (i + 0.5, j + 0.5)) of `viewport`.
    ///
    /// - Perspective: from the eye through the pixel's point on the near plane.
    /// - Orthographic: origin at the pixel's point on the near plane, direction the view
    ///   direction. (A ray from the eye would be wrong: every pixel's ray is parallel.)
    /// - Oblique (an orthographic projection with a shear): along the projector, which
    ///   is not the view direction.
    ///
    /// Every point of the ray projects back onto `pixel`.
    pub fn pick_ray(&self, viewport: &Viewport, pixel: DVec2) -> Result<Ray, MathError> {
        let depth = DepthRange::ZeroToOne;
        let clip_from_world = self.clip_from_world(viewport.aspect()?, depth)?;
        let world_from_clip = clip_from_world.inverse();
        if !world_from_clip.is_finite() {
            return Err(MathError::SingularMatrix);
        }
        let ndc = viewport.ndc_from_pixel(pixel)?;
        let near_point = world_from_clip.project_point3(ndc.extend(depth.ndc_near()));
        if !near_point.is_finite() {
            return Err(MathError::NonFinite);
        }
        match self.projection {
            Projection::Perspective { .. } => Ray::new(self.eye, near_point - self.eye),
            Projection::Orthographic { shear, .. } if shear == DVec2::ZERO => {
                Ray::new(near_point, self.forward()?)
            }
            // Oblique: along the projector, from the pixel's near point to its far point.
            Projection::Orthographic { .. } => {
                let far_point = world_from_clip.project_point3(ndc.extend(1.0));
                Ray::new(near_point, far_point - near_point)
            }
        }
    }
}
