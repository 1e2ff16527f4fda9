//! Planes in Hessian normal form, n . X = d.

use glam::DVec3;

use crate::{MathError, Ray};

/// The plane of points X with `normal . X = d`, `normal` of unit length. The normal's side
/// is the front (positive signed distance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    normal: DVec3,
    d: f64,
}

impl Plane {
    /// The plane through three points; its normal is (b - a) x (c - a), normalised, so that
    /// a, b, c appear counter-clockwise when seen from the front. Errors for collinear or
    /// coincident points.
    pub fn from_points(a: DVec3, b: DVec3, c: DVec3) -> Result<Self, MathError> {
        if !(a.is_finite() && b.is_finite() && c.is_finite()) {
            return Err(MathError::NonFinite);
        }
        let normal = (b - a)
            .cross(c - a)
            .try_normalize()
            .ok_or(MathError::CollinearPoints)?;
        Ok(Self {
            normal,
            d: normal.dot(a),
        })
    }

    /// The plane n . X = d. `normal` need not be unit length: both n and d are divided by
    /// |n| so that the plane is the same set of points.
    pub fn from_normal_d(normal: DVec3, d: f64) -> Result<Self, MathError> {
        if !d.is_finite() {
            return Err(MathError::NonFinite);
        }
        let length = normal.length();
        if !(length.is_finite() && length > 0.0) {
            return Err(MathError::DegenerateDirection);
        }
        Ok(Self {
            normal: normal / length,
            d: d / length,
        })
    }

    /// The plane through `point` with the given normal (normalised here).
    pub fn from_normal_point(normal: DVec3, point: DVec3) -> Result<Self, MathError> {
        let normal = normal
            .try_normalize()
            .ok_or(MathError::DegenerateDirection)?;
        if !point.is_finite() {
            return Err(MathError::NonFinite);
        }
        Ok(Self {
            normal,
            d: normal.dot(point),
        })
    }

    /// The unit normal.
    pub fn normal(&self) -> DVec3 {
        self.normal
    }

    /// The offset d of n . X = d (the signed distance of the plane from the origin).
    pub fn d(&self) -> f64 {
        self.d
    }

    /// Signed distance n . p - d: positive in front, negative behind.
    pub fn signed_distance(&self, point: DVec3) -> f64 {
        self.normal.dot(point) - self.d
    }

    /// The same plane facing the other way.
    pub fn flipped(&self) -> Self {
        Self {
            normal: -self.normal,
            d: -self.d,
        }
    }

    /// Ray parameter of the intersection, t = (d - n . o) / (n . dir), if t >= 0.
    ///
    /// The lecture's IEEE-754 argument, made exact: a ray parallel to the plane has
    /// n . dir = 0, so t = (non-zero) / 0 = +-inf, and a ray inside the plane gives
    /// 0 / 0 = NaN. Accepting only `t.is_finite() && t >= 0` rejects both without a special
    /// case, and no NaN ever leaves this function. (Ray directions are unit and finite by
    /// construction, so n . dir is never NaN itself.)
    pub fn intersect_ray(&self, ray: &Ray) -> Option<f64> {
        let t = (self.d - self.normal.dot(ray.origin())) / self.normal.dot(ray.direction());
        (t.is_finite() && t >= 0.0).then_some(t)
    }
}
