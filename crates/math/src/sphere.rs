//! Bounding spheres.

use glam::DVec3;

use crate::Ray;

/// A sphere with centre and radius (radius >= 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    /// Centre point.
    pub center: DVec3,
    /// Radius.
    pub radius: f64,
}

impl Sphere {
    /// The sphere with the given centre and radius.
    pub fn new(center: DVec3, radius: f64) -> Self {
        Self { center, radius }
    }

    /// A bounding sphere of the points by Ritter's method (two passes to find a far pair,
    /// then growing to take in every outlier), at most about 5 % larger than the minimal
    /// one for typical meshes. It always contains every point. `None` for no points.
    pub fn from_points(points: &[DVec3]) -> Option<Self> {
        let first = *points.first()?;
        let farthest_from = |p: DVec3| {
            points
                .iter()
                .copied()
                .max_by(|a, b| a.distance_squared(p).total_cmp(&b.distance_squared(p)))
                .unwrap_or(p)
        };
        let x = farthest_from(first);
        let y = farthest_from(x);
        let mut center = (x + y) * 0.5;
        let mut radius = x.distance(y) * 0.5;
        for &p in points {
            let distance = p.distance(center);
            if distance > radius {
                // Grow to the sphere spanning the old one and p.
                let new_radius = (radius + distance) * 0.5;
                center += (p - center) * ((new_radius - radius) / distance);
                radius = new_radius;
            }
        }
        // Rounding in the growth steps can leave a point a few ulps outside.
        let max_distance = points
            .iter()
            .map(|p| p.distance(center))
            .fold(radius, f64::max);
        Some(Self {
            center,
            radius: max_distance,
        })
    }

    /// Whether `point` is inside or on the sphere.
    pub fn contains_point(&self, point: DVec3) -> bool {
        point.distance_squared(self.center) <= self.radius * self.radius
    }

    /// Whether two spheres overlap (touching counts): |c1 - c2| <= r1 + r2.
    pub fn intersects(&self, other: &Sphere) -> bool {
        let reach = self.radius + other.radius;
        self.center.distance_squared(other.center) <= reach * reach
    }

    /// Both parameters (t1 <= t2) where the ray's line meets the sphere, from
    /// |o + t d - c|^2 = r^2 with unit d: t = -b -+ sqrt(b^2 - c), b = d.(o - c),
    /// c = |o - c|^2 - r^2. `None` if the line misses or the whole sphere is behind the
    /// origin (t2 < 0); t1 < 0 < t2 means the origin is inside.
    pub fn intersect_ray(&self, ray: &Ray) -> Option<(f64, f64)> {
        let offset = ray.origin() - self.center;
        let b = ray.direction().dot(offset);
        let c = offset.length_squared() - self.radius * self.radius;
        let discriminant = b * b - c;
        if !(discriminant >= 0.0) {
            return None;
        }
        let root = discriminant.sqrt();
        let (t1, t2) = (-b - root, -b + root);
        (t2 >= 0.0).then_some((t1, t2))
    }
}
