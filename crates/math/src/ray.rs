//! Rays, segments and lines in f64.

use glam::{DAffine3, DVec3};

use crate::MathError;

/// A half-line `origin + t * direction`, t >= 0, with a unit-length direction.
///
/// The direction is normalised by construction (like bevy_math's `Dir3`), so t is a
/// distance in the units of the ray's space. The fields are private to keep that true.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    origin: DVec3,
    direction: DVec3,
}

impl Ray {
    /// A ray from `origin` along `direction` (normalised here). Errors for a zero or
    /// non-finite direction and for a non-finite origin.
    pub fn new(origin: DVec3, direction: DVec3) -> Result<Self, MathError> {
        if !origin.is_finite() {
            return Err(MathError::NonFinite);
        }
        let direction = direction
            .try_normalize()
            .ok_or(MathError::DegenerateDirection)?;
        Ok(Self { origin, direction })
    }

    /// The ray from `origin` through `target`.
    pub fn through(origin: DVec3, target: DVec3) -> Result<Self, MathError> {
        Self::new(origin, target - origin)
    }

    /// The start point.
    pub fn origin(&self) -> DVec3 {
        self.origin
    }

    /// The unit direction.
    pub fn direction(&self) -> DVec3 {
        self.direction
    }

    /// The point at distance `t` along the ray: origin + t * direction.
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + t * self.direction
    }

    /// The ray in another space: `target_from_source` applied to origin and direction.
    ///
    /// Returns the transformed ray and the factor `k` such that a point at distance `t`
    /// along this ray lies at distance `k * t` along the returned one (k = length of the
    /// transformed direction; for rigid transforms k = 1). Errors when the transform
    /// collapses the direction (scale 0) or is not finite.
    pub fn transformed(&self, target_from_source: &DAffine3) -> Result<(Ray, f64), MathError> {
        let origin = target_from_source.transform_point3(self.origin);
        let direction = target_from_source.transform_vector3(self.direction);
        let scale = direction.length();
        // What `Ray::new` would do, without measuring the direction a second time (the
        // same bits: normalising multiplies by the reciprocal of this length).
        let reciprocal = scale.recip();
        if !(scale.is_finite() && scale > 0.0 && reciprocal.is_finite()) {
            return Err(MathError::DegenerateDirection);
        }
        if !origin.is_finite() {
            return Err(MathError::NonFinite);
        }
        Ok((
            Ray {
                origin,
                direction: direction * reciprocal,
            },
            scale,
        ))
    }
}

/// The segment between two points, `start + s * (end - start)` for s in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// First end point.
    pub start: DVec3,
    /// Second end point.
    pub end: DVec3,
}

impl Segment {
    /// The segment from `start` to `end`.
    pub fn new(start: DVec3, end: DVec3) -> Self {
        Self { start, end }
    }

    /// Euclidean length |end - start|.
    pub fn length(&self) -> f64 {
        (self.end - self.start).length()
    }

    /// The point at parameter s: start + s (end - start).
    pub fn at(&self, s: f64) -> DVec3 {
        self.start + s * (self.end - self.start)
    }

    /// The ray from start towards end; t along it is distance from `start`.
    pub fn to_ray(&self) -> Result<Ray, MathError> {
        Ray::through(self.start, self.end)
    }

    /// The point of the segment closest to `point` (clamped projection).
    pub fn closest_point(&self, point: DVec3) -> DVec3 {
        let delta = self.end - self.start;
        let length_squared = delta.length_squared();
        if length_squared == 0.0 {
            return self.start;
        }
        let s = ((point - self.start).dot(delta) / length_squared).clamp(0.0, 1.0);
        self.at(s)
    }
}

/// An infinite line through `point` with unit `direction`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    point: DVec3,
    direction: DVec3,
}

impl Line {
    /// The line through `point` along `direction` (normalised here).
    pub fn new(point: DVec3, direction: DVec3) -> Result<Self, MathError> {
        if !point.is_finite() {
            return Err(MathError::NonFinite);
        }
        let direction = direction
            .try_normalize()
            .ok_or(MathError::DegenerateDirection)?;
        Ok(Self { point, direction })
    }

    /// A point on the line.
    pub fn point(&self) -> DVec3 {
        self.point
    }

    /// The unit direction.
    pub fn direction(&self) -> DVec3 {
        self.direction
    }

    /// The point of the line closest to `point`: p0 + ((x - p0) . d) d.
    pub fn closest_point(&self, point: DVec3) -> DVec3 {
        self.point + (point - self.point).dot(self.direction) * self.direction
    }

    /// Distance from `point` to the line.
    pub fn distance_to_point(&self, point: DVec3) -> f64 {
        (point - self.closest_point(point)).length()
    }
}
