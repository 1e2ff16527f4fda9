//! Axis-aligned bounding boxes in f32 ([`Aabb`], mesh data) and f64 ([`DAabb`], world
//! space), and ray vs box by slabs.

use glam::{Affine3A, DAffine3, DVec3, Vec3};

use crate::Ray;

/// The part of a ray inside a box: t in [t_enter, t_exit].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayInterval {
    /// Where the ray enters the box (0 if its origin is inside).
    pub t_enter: f64,
    /// Where the ray leaves the box.
    pub t_exit: f64,
}

/// Slab test shared by both box types, in f64 (the lecture's and Ericson's
/// `IntersectRayAABB`, with its slip fixed).
///
/// Per axis: a ray parallel to the slab misses unless its origin is between the planes;
/// otherwise it is inside the slab for t in [t1, t2], and the ray's interval shrinks to the
/// intersection of all slabs: t_min = max(t_min, t1) and t_max = **min**(t_max, t2). The
/// printed lecture (and the book) has `if (t2 > tmax) tmax = t2`, which never shrinks
/// t_max, so rays that pass beside the box are reported as hits.
fn slab_test(min: DVec3, max: DVec3, ray: &Ray, t_limit: f64) -> Option<RayInterval> {
    let origin = ray.origin();
    let direction = ray.direction();
    let mut t_min = 0.0_f64;
    let mut t_max = t_limit;
    for axis in 0..3 {
        let d = direction[axis];
        let o = origin[axis];
        if d == 0.0 {
            if o < min[axis] || o > max[axis] {
                return None;
            }
        } else {
            let inverse = 1.0 / d;
            let mut t1 = (min[axis] - o) * inverse;
            let mut t2 = (max[axis] - o) * inverse;
            if t1 > t2 {
                std::mem::swap(&mut t1, &mut t2);
            }
            if t1 > t_min {
                t_min = t1;
            }
            if t2 < t_max {
                t_max = t2;
            }
            if t_min > t_max {
                return None;
            }
        }
    }
    Some(RayInterval {
        t_enter: t_min,
        t_exit: t_max,
    })
}

macro_rules! aabb_type {
    ($(#[$doc:meta])* $name:ident, $vec:ty, $scalar:ty, $affine:ty, $to_f64:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name {
            /// Smallest corner (component-wise minimum).
            pub min: $vec,
            /// Largest corner (component-wise maximum).
            pub max: $vec,
        }

        impl $name {
            /// The empty box: min = +inf, max = -inf. It is the identity of
            /// [`union`](Self::union) and contains nothing.
            pub const EMPTY: Self = Self {
                min: <$vec>::splat(<$scalar>::INFINITY),
                max: <$vec>::splat(<$scalar>::NEG_INFINITY),
            };

            /// The box with the given corners (no reordering: min > max on an axis makes
            /// it empty).
            pub fn new(min: $vec, max: $vec) -> Self {
                Self { min, max }
            }

            /// The smallest box containing every point (EMPTY for none).
            pub fn from_points(points: impl IntoIterator<Item = $vec>) -> Self {
                points.into_iter().fold(Self::EMPTY, |b, p| b.including(p))
            }

            /// Whether the box contains no point (min > max on some axis).
            pub fn is_empty(&self) -> bool {
                self.min.cmpgt(self.max).any()
            }

            /// This box grown to contain `point`.
            pub fn including(&self, point: $vec) -> Self {
                Self { min: self.min.min(point), max: self.max.max(point) }
            }

            /// The smallest box containing both boxes.
            pub fn union(&self, other: &Self) -> Self {
                Self { min: self.min.min(other.min), max: self.max.max(other.max) }
            }

            /// The centre point (meaningless for an empty box).
            pub fn center(&self) -> $vec {
                (self.min + self.max) * 0.5
            }

            /// Edge lengths max - min (meaningless for an empty box).
            pub fn size(&self) -> $vec {
                self.max - self.min
            }

            /// The eight corners: bit 0 of the index picks max x, bit 1 max y, bit 2 max z
            /// (meaningless for an empty box).
            pub fn corners(&self) -> [$vec; 8] {
                core::array::from_fn(|i| {
                    <$vec>::new(
                        if i & 1 == 0 { self.min.x } else { self.max.x },
                        if i & 2 == 0 { self.min.y } else { self.max.y },
                        if i & 4 == 0 { self.min.z } else { self.max.z },
                    )
                })
            }

            /// Whether `point` is inside or on the boundary.
            pub fn contains_point(&self, point: $vec) -> bool {
                self.min.cmple(point).all() && point.cmple(self.max).all()
            }

            /// Whether the two boxes overlap (touching counts): on every axis
            /// a.min <= b.max and b.min <= a.max.
            pub fn intersects(&self, other: &Self) -> bool {
                self.min.cmple(other.max).all() && other.min.cmple(self.max).all()
            }

            /// The bounding box of this box after an affine transform, as tight as an
            /// axis-aligned box of the transformed box can be (Arvo's method): the centre is
            /// transformed, and each new half extent is the sum of |m_ij| * half_extent_j.
            /// That equals the box of the eight transformed corners. EMPTY stays EMPTY.
            pub fn transformed(&self, target_from_source: &$affine) -> Self {
                if self.is_empty() {
                    return Self::EMPTY;
                }
                let center = target_from_source.transform_point3(self.center());
                let half = self.size() * 0.5;
                let m = target_from_source.matrix3;
                let half = <$vec>::new(
                    m.row(0).abs().dot(half.into()),
                    m.row(1).abs().dot(half.into()),
                    m.row(2).abs().dot(half.into()),
                );
                Self { min: center - half, max: center + half }
            }

            /// The part of `ray` (t in [0, t_max]) inside the box, by slabs; `None` if the
            /// ray misses it. Computed in f64.
            pub fn intersect_ray(&self, ray: &Ray, t_max: f64) -> Option<RayInterval> {
                if self.is_empty() {
                    return None;
                }
                let to_f64 = $to_f64;
                slab_test(to_f64(self.min), to_f64(self.max), ray, t_max)
            }
        }
    };
}

aabb_type!(
    /// An axis-aligned bounding box in f32, for mesh data in local coordinates.
    Aabb,
    Vec3,
    f32,
    Affine3A,
    |v: Vec3| v.as_dvec3()
);

aabb_type!(
    /// An axis-aligned bounding box in f64, for world space far from the origin.
    DAabb,
    DVec3,
    f64,
    DAffine3,
    |v: DVec3| v
);

impl Aabb {
    /// The same box in f64.
    pub fn as_daabb(&self) -> DAabb {
        DAabb {
            min: self.min.as_dvec3(),
            max: self.max.as_dvec3(),
        }
    }
}

impl DAabb {
    /// The box in f32, rounded outwards so that it still contains every point of this one.
    pub fn as_aabb_conservative(&self) -> Aabb {
        if self.is_empty() {
            return Aabb::EMPTY;
        }
        let round_down = |x: f64| {
            let y = x as f32;
            if (y as f64) > x { y.next_down() } else { y }
        };
        let round_up = |x: f64| {
            let y = x as f32;
            if (y as f64) < x { y.next_up() } else { y }
        };
        Aabb {
            min: Vec3::new(
                round_down(self.min.x),
                round_down(self.min.y),
                round_down(self.min.z),
            ),
            max: Vec3::new(
                round_up(self.max.x),
                round_up(self.max.y),
                round_up(self.max.z),
            ),
        }
    }
}
