//! The view frustum as six planes, and culling of boxes and spheres against it.

use glam::{DMat4, DVec3, DVec4};

use crate::{DAabb, DepthRange, MathError, Plane, Sphere};

/// How a volume lies relative to the frustum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Containment {
    /// Entirely inside: draw without clipping.
    Inside,
    /// Possibly crossing the boundary (conservative: a volume near a corner may be
    /// reported here although it is outside).
    Intersecting,
    /// Certainly outside: cull.
    Outside,
}

/// The six planes of a view frustum in world space, normals pointing inwards, in the
/// order left, right, bottom, top, near, far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frustum {
    /// The planes; a point is inside when its signed distance to each is >= 0.
    pub planes: [Plane; 6],
}

impl Frustum {
    /// Extracts the planes from `clip_from_world` (Gribb and Hartmann). With rows r0..r3 of
    /// the matrix, a point is inside when -w <= x, y <= w and z_min <= z <= w, that is:
    /// left r3 + r0, right r3 - r0, bottom r3 + r1, top r3 - r1, far r3 - r2, and near
    /// r3 + r2 for z in [-1, 1] ([`DepthRange::NegativeOneToOne`]) or r2 alone for z in
    /// [0, 1] ([`DepthRange::ZeroToOne`]). Works for perspective and orthographic
    /// matrices alike.
    pub fn from_clip_from_world(
        clip_from_world: &DMat4,
        depth: DepthRange,
    ) -> Result<Self, MathError> {
        let m = clip_from_world;
        let (r0, r1, r2, r3) = (m.row(0), m.row(1), m.row(2), m.row(3));
        let near = match depth {
            DepthRange::NegativeOneToOne => r3 + r2,
            DepthRange::ZeroToOne => r2,
        };
        let plane = |v: DVec4| Plane::from_normal_d(v.truncate(), -v.w);
        Ok(Self {
            planes: [
                plane(r3 + r0)?,
                plane(r3 - r0)?,
                plane(r3 + r1)?,
                plane(r3 - r1)?,
                plane(near)?,
                plane(r3 - r2)?,
            ],
        })
    }

    /// Whether `point` is inside (or on) every plane.
    pub fn contains_point(&self, point: DVec3) -> bool {
        self.planes.iter().all(|p| p.signed_distance(point) >= 0.0)
    }

    /// Classifies a box: for each plane the corner farthest along the normal (the
    /// "p-vertex") decides Outside, the nearest (the "n-vertex") decides whether the box
    /// is wholly inside that plane.
    pub fn classify_aabb(&self, aabb: &DAabb) -> Containment {
        if aabb.is_empty() {
            return Containment::Outside;
        }
        let mut result = Containment::Inside;
        for plane in &self.planes {
            let n = plane.normal();
            let positive = DVec3::select(n.cmpge(DVec3::ZERO), aabb.max, aabb.min);
            let negative = DVec3::select(n.cmpge(DVec3::ZERO), aabb.min, aabb.max);
            if plane.signed_distance(positive) < 0.0 {
                return Containment::Outside;
            }
            if plane.signed_distance(negative) < 0.0 {
                result = Containment::Intersecting;
            }
        }
        result
    }

    /// Classifies a sphere by the signed distance of its centre to each plane.
    pub fn classify_sphere(&self, sphere: &Sphere) -> Containment {
        let mut result = Containment::Inside;
        for plane in &self.planes {
            let distance = plane.signed_distance(sphere.center);
            if distance < -sphere.radius {
                return Containment::Outside;
            }
            if distance < sphere.radius {
                result = Containment::Intersecting;
            }
        }
        result
    }
}
