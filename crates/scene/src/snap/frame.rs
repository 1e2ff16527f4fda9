//! The cursor's pick ray, the projection and the tolerance region of one query, and the
//! geometry the candidates need (boxes near the ray, points of segments).

use glam::{DMat4, DVec2, DVec3, Vec3A};
use riss_math::{DAabb, DepthRange, Projection, Ray};

use super::SnapQuery;

/// The cursor's pick ray, the projection and the tolerance region of one query.
pub(super) struct Frame {
    pub(super) ray: Ray,
    pub(super) clip_from_world: DMat4,
    /// World radius of one pixel at distance t along the ray: `r0 + k t`.
    pub(super) r0: f64,
    pub(super) k: f64,
    pub(super) perspective: bool,
}

/// The search radius in pixels for a limit in pixels: a little more, so that rounding
/// never loses a candidate at its edge (candidates are then judged by their exact pixel
/// distance).
pub(super) fn search_pixels(limit: f64) -> f64 {
    limit * 1.05 + 0.5
}

impl Frame {
    pub(super) fn new(q: &SnapQuery) -> Option<Frame> {
        if !(q.tolerance.is_finite() && q.tolerance > 0.0) || q.viewport.height <= 0.0 {
            return None;
        }
        let aspect = q.viewport.aspect().ok()?;
        let clip_from_world = q
            .camera
            .clip_from_world(aspect, DepthRange::ZeroToOne)
            .ok()?;
        let ray = q.camera.pick_ray(&q.viewport, q.cursor).ok()?;
        let (r0, k, perspective) = match q.camera.projection {
            Projection::Orthographic { height, .. } => (height / q.viewport.height, 0.0, false),
            Projection::Perspective { fovy, .. } => {
                // Per unit of view depth; t along an off-centre ray is longer than the
                // depth, so k t over-covers.
                let k = 2.0 * (fovy * 0.5).tan() / q.viewport.height;
                (0.0, k, true)
            }
        };
        Some(Frame {
            ray,
            clip_from_world,
            r0,
            k,
            perspective,
        })
    }

    /// Where a world point appears: pixel and window depth; `None` behind the eye.
    pub(super) fn project(&self, q: &SnapQuery, world: DVec3) -> Option<(DVec2, f64)> {
        let clip = self.clip_from_world * world.extend(1.0);
        if !(clip.w > 0.0) {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        Some((q.viewport.pixel_from_ndc(ndc.truncate()), ndc.z))
    }
}

/// Whether a box (world or local, with the ray in the same frame) comes within radius
/// `r0 + k t` of the ray: the box inflated by the radius at its farthest point is hit.
pub(super) fn box_near_ray(min: DVec3, max: DVec3, ray: &Ray, r0: f64, k: f64) -> bool {
    let far = DAabb::new(min, max)
        .corners()
        .iter()
        .map(|corner| (*corner - ray.origin()).length())
        .fold(0.0, f64::max);
    let r = DVec3::splat(r0 + k * far);
    DAabb::new(min - r, max + r)
        .intersect_ray(ray, f64::INFINITY)
        .is_some()
}

/// The closest points of segment [a, b] and a ray: the parameter s in [0, 1] on the
/// segment.
pub(super) fn segment_param_nearest_ray(a: DVec3, b: DVec3, ray: &Ray) -> f64 {
    let u = b - a;
    let v = ray.direction();
    let w = a - ray.origin();
    let (uu, uv, vv) = (u.dot(u), u.dot(v), v.dot(v));
    let (uw, vw) = (u.dot(w), v.dot(w));
    let denominator = uu * vv - uv * uv;
    let s = if denominator.abs() <= 1e-300 || uu == 0.0 {
        0.0
    } else {
        (uv * vw - vv * uw) / denominator
    };
    s.clamp(0.0, 1.0)
}

/// An f32 box corner as f64 relative to `origin`, moved outwards by a few units in the last
/// place so that the f32 box still holds what it was built around.
pub(super) fn widen_min(p: Vec3A, origin: DVec3) -> DVec3 {
    let p = p.as_dvec3();
    origin + p - p.abs() * 1e-6 - DVec3::splat(1e-30)
}

pub(super) fn widen_max(p: Vec3A, origin: DVec3) -> DVec3 {
    let p = p.as_dvec3();
    origin + p + p.abs() * 1e-6 + DVec3::splat(1e-30)
}

/// Distance from point p to segment [a, b] in the plane.
pub(super) fn distance_to_segment(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let length2 = ab.length_squared();
    let s = if length2 > 0.0 {
        ((p - a).dot(ab) / length2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * s)
}

/// Where segments [a0, a1] and [b0, b1] cross in the plane: the parameters on each.
pub(super) fn segment_crossing(a: [DVec2; 2], b: [DVec2; 2]) -> Option<(f64, f64)> {
    let r = a[1] - a[0];
    let s = b[1] - b[0];
    let denominator = r.perp_dot(s);
    if denominator == 0.0 {
        return None;
    }
    let qp = b[0] - a[0];
    let t = qp.perp_dot(s) / denominator;
    let u = qp.perp_dot(r) / denominator;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u)).then_some((t, u))
}
