//! Triangles: barycentric coordinates and ray-triangle intersection.
//!
//! Barycentric (u, v, w) weigh the vertices (a, b, c): P = u A + v B + w C, u + v + w = 1.
//! A triangle's front is the side its normal (b - a) x (c - a) points to, i.e. where a, b,
//! c appear counter-clockwise.

use glam::{DVec3, Vec3};

use crate::{Plane, Ray};

/// A ray-triangle hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleHit {
    /// Distance along the ray (the ray's direction is unit length).
    pub t: f64,
    /// Barycentric (u, v, w) of the hit point: P = u A + v B + w C.
    pub barycentric: DVec3,
    /// Whether the ray hits the front side (ray direction . normal < 0).
    pub front_face: bool,
}

/// Barycentric coordinates of `p` with respect to triangle (a, b, c), by Cramer's rule on
/// the 2x2 normal equations of p - a = v (b - a) + w (c - a):
///
/// ```text
/// d00 = e0.e0, d01 = e0.e1, d11 = e1.e1, d20 = (p-a).e0, d21 = (p-a).e1
/// den = d00 d11 - d01^2, v = (d11 d20 - d01 d21) / den, w = (d00 d21 - d01 d20) / den,
/// u = 1 - v - w
/// ```
///
/// with e0 = b - a and e1 = c - a. For a point off the plane this gives the coordinates of
/// its orthogonal projection. `None` for a degenerate (zero-area) triangle.
pub fn barycentric(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> Option<DVec3> {
    let e0 = b - a;
    let e1 = c - a;
    let e2 = p - a;
    let d00 = e0.dot(e0);
    let d01 = e0.dot(e1);
    let d11 = e1.dot(e1);
    let d20 = e2.dot(e0);
    let d21 = e2.dot(e1);
    let denominator = d00 * d11 - d01 * d01;
    // The Gram determinant is |e0 x e1|^2; compare it relative to the edge lengths so
    // that slivers are degenerate at every scale.
    if !(denominator > f64::EPSILON * d00 * d11) {
        return None;
    }
    let v = (d11 * d20 - d01 * d21) / denominator;
    let w = (d00 * d21 - d01 * d20) / denominator;
    Some(DVec3::new(1.0 - v - w, v, w))
}

/// The lecture's ray-triangle test: intersect the ray with the triangle's plane, then
/// accept the point if its barycentric coordinates are all >= 0.
///
/// Not watertight: at a shared edge the two triangles compute the point and the
/// coordinates with different rounding, so a ray can slip between them. Picking uses
/// [`WatertightRay`]; this form is kept as the reference the lecture gives.
pub fn ray_triangle_chapter(ray: &Ray, a: DVec3, b: DVec3, c: DVec3) -> Option<TriangleHit> {
    let plane = Plane::from_points(a, b, c).ok()?;
    let t = plane.intersect_ray(ray)?;
    let barycentric = barycentric(ray.at(t), a, b, c)?;
    if barycentric.min_element() < 0.0 {
        return None;
    }
    Some(TriangleHit {
        t,
        barycentric,
        front_face: plane.normal().dot(ray.direction()) < 0.0,
    })
}

/// A ray prepared for the watertight ray-triangle test of Woop, Benthin and Wald,
/// "Watertight Ray/Triangle Intersection", JCGT 2(1), 2013.
///
/// The ray is sheared so that it becomes the +z axis; triangles are then tested with 2D
/// edge functions in that frame. Because the edge function of a shared edge is computed
/// from the same two vertices in the same way for both neighbours, a ray through an edge
/// or vertex hits at least one of the triangles sharing it: no leaks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WatertightRay {
    origin: DVec3,
    direction: DVec3,
    kx: usize,
    ky: usize,
    kz: usize,
    shear_x: f64,
    shear_y: f64,
    shear_z: f64,
}

impl WatertightRay {
    /// Precomputes the permutation and shear for `ray`.
    pub fn new(ray: &Ray) -> Self {
        let direction = ray.direction();
        let abs = direction.abs();
        // kz: the dimension where the direction is largest, so the shear is bounded.
        let kz = if abs.x >= abs.y && abs.x >= abs.z {
            0
        } else if abs.y >= abs.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Swapping keeps the winding of the triangle as seen along the ray.
        if direction[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        Self {
            origin: ray.origin(),
            direction,
            kx,
            ky,
            kz,
            shear_x: direction[kx] / direction[kz],
            shear_y: direction[ky] / direction[kz],
            shear_z: 1.0 / direction[kz],
        }
    }

    /// Tests triangle (a, b, c) for a hit with 0 <= t <= `t_max`. Returns t and the
    /// barycentric (u, v, w) with P = u A + v B + w C; `None` for misses and for
    /// zero-area triangles (seen edge-on along the ray).
    pub fn intersect(&self, a: DVec3, b: DVec3, c: DVec3, t_max: f64) -> Option<TriangleHit> {
        let (kx, ky, kz) = (self.kx, self.ky, self.kz);
        let a_rel = a - self.origin;
        let b_rel = b - self.origin;
        let c_rel = c - self.origin;
        let ax = a_rel[kx] - self.shear_x * a_rel[kz];
        let ay = a_rel[ky] - self.shear_y * a_rel[kz];
        let bx = b_rel[kx] - self.shear_x * b_rel[kz];
        let by = b_rel[ky] - self.shear_y * b_rel[kz];
        let cx = c_rel[kx] - self.shear_x * c_rel[kz];
        let cy = c_rel[ky] - self.shear_y * c_rel[kz];
        // Edge functions: u for edge bc (weight of a), v for ca, w for ab.
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let determinant = u + v + w;
        if determinant == 0.0 || !determinant.is_finite() {
            return None;
        }
        let az = self.shear_z * a_rel[kz];
        let bz = self.shear_z * b_rel[kz];
        let cz = self.shear_z * c_rel[kz];
        let scaled_t = u * az + v * bz + w * cz;
        // t = scaled_t / determinant must lie in [0, t_max]; compare without dividing,
        // minding the sign of the determinant.
        if determinant < 0.0 {
            if scaled_t > 0.0 || scaled_t < t_max * determinant {
                return None;
            }
        } else if scaled_t < 0.0 || scaled_t > t_max * determinant {
            return None;
        }
        let inverse = 1.0 / determinant;
        let normal = (b - a).cross(c - a);
        Some(TriangleHit {
            t: scaled_t * inverse,
            barycentric: DVec3::new(u * inverse, v * inverse, w * inverse),
            front_face: normal.dot(self.direction) < 0.0,
        })
    }
}

/// What [`area_weighted_normals`] gives a vertex that no triangle with area touches.
pub const FALLBACK_NORMAL: Vec3 = Vec3::Z;

/// Area-weighted vertex normals: each triangle adds its unnormalised normal
/// (b - a) x (c - a), twice its area, to its three corners; the sums are normalised.
/// Zero-area and non-finite triangles add nothing, and a vertex that no triangle with area
/// touches gets [`FALLBACK_NORMAL`], so every normal is unit length and none is NaN.
/// Summed in f64. Indices must be `< positions.len()`.
pub fn area_weighted_normals(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let mut sums = vec![DVec3::ZERO; positions.len()];
    for triangle in triangles {
        let [a, b, c] = triangle.map(|i| positions[i as usize].as_dvec3());
        let normal = (b - a).cross(c - a);
        if normal.is_finite() {
            for &i in triangle {
                sums[i as usize] += normal;
            }
        }
    }
    sums.into_iter()
        .map(|n| n.try_normalize().map_or(FALLBACK_NORMAL, |n| n.as_vec3()))
        .collect()
}
