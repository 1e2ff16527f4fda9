//! Exact hidden lines in view space (x, y on the sheet, z the depth away from the viewer):
//! every line is split where its visibility can change (where it crosses a projected
//! triangle edge or pierces a triangle) and each piece is counted the triangles in front
//! of it, found through a BVH over the projected triangles.

use glam::{DVec2, DVec3};
use rayon::prelude::*;
use riss_scene::{BoxTree, Scene};

use crate::lines::SectionPlane;

/// The triangles that can hide lines, in view space, with a BVH over their boxes.
pub(crate) struct Occluders {
    triangles: Vec<[DVec3; 3]>,
    tree: BoxTree,
    /// Depth and distance tolerance: 1e-7 of the view's extent. Model positions are f32
    /// (about 6e-8 relative): parts designed to touch meet only to that precision, and
    /// must not hide each other's edges.
    pub(crate) epsilon: f64,
}

impl Occluders {
    /// Every shown triangle of `scene` mapped to view space by `to_view` (and cut by the
    /// section plane, world space, when given). Triangles that project to no area are left
    /// out: seen edge-on they hide nothing.
    pub(crate) fn new(
        scene: &Scene,
        to_view: &(dyn Fn(DVec3) -> DVec3 + Sync),
        section: Option<&SectionPlane>,
    ) -> Self {
        let mut triangles = Vec::new();
        for (_, node) in scene.nodes() {
            if !node.effectively_visible() || node.local_from_world().is_none() {
                continue;
            }
            let Some(mesh) = node.mesh().and_then(|m| scene.mesh(m)) else {
                continue;
            };
            let world = node.world_from_local();
            let kept: Vec<[DVec3; 3]> = (0..mesh.triangle_count())
                .into_par_iter()
                .with_min_len(4096)
                .flat_map_iter(|t| {
                    let tri = mesh.triangle_vertices(t).map(|p| world.transform_point3(p));
                    let pieces = match section {
                        Some(plane) => plane.clip_triangle(tri),
                        None => vec![tri],
                    };
                    pieces.into_iter().map(|p| p.map(to_view))
                })
                .collect();
            triangles.extend(kept);
        }
        let extent = view_extent(&triangles);
        let epsilon = 1e-7 * extent;
        // Faces seen edge-on (their projection thinner than the tolerance) hide nothing
        // and, on the sheet, have no inside to test against.
        triangles.retain(|v| {
            let (a, b, c) = (v[0].truncate(), v[1].truncate(), v[2].truncate());
            let twice_area = (b - a).perp_dot(c - a).abs();
            let longest = (b - a).length().max((c - b).length()).max((a - c).length());
            twice_area.is_finite() && twice_area > epsilon * longest
        });
        let boxes: Vec<[DVec3; 2]> = triangles
            .iter()
            .map(|t| [t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2])])
            .collect();
        Self {
            tree: BoxTree::new(&boxes),
            triangles,
            epsilon,
        }
    }

    /// How many triangles lie in front of view-space point `p` (cover it on the sheet, its
    /// outline included, and are nearer by more than the tolerance), among `candidates`.
    fn count_in_front(&self, p: DVec3, candidates: &[usize]) -> u32 {
        candidates
            .iter()
            .filter(|&&i| self.hides(&self.triangles[i], p))
            .count() as u32
    }

    fn hides(&self, t: &[DVec3; 3], p: DVec3) -> bool {
        let q = p.truncate();
        let [a, b, c] = t.map(|v| v.truncate());
        let area = (b - a).perp_dot(c - a);
        // Signed distances of q from the three edges, inwards positive.
        let sign = area.signum();
        let distance = |k: usize| {
            let (u, v) = ([a, b, c][k], [a, b, c][(k + 1) % 3]);
            let d = v - u;
            sign * d.perp_dot(q - u) / d.length()
        };
        let d = [distance(0), distance(1), distance(2)];
        // On the outline counts as covered: an edge seen exactly along the outline of a
        // nearer face is behind it (a ray from it to the viewer grazes that face's edge);
        // the depth test keeps a face's own edges and coplanar neighbours visible.
        let eps = self.epsilon;
        let depth = if d.iter().all(|&x| x > eps) {
            let w_a = (b - q).perp_dot(c - q) / area;
            let w_b = (c - q).perp_dot(a - q) / area;
            w_a * t[0].z + w_b * t[1].z + (1.0 - w_a - w_b) * t[2].z
        } else {
            // Near or on the outline: within the tolerance of one of the three edges (as
            // segments, not lines, which run on far past a sharp corner), at that edge's
            // depth there (barycentric depth extrapolates wildly for faces seen nearly
            // edge-on).
            let mut nearest: Option<(f64, f64)> = None;
            for k in 0..3 {
                let (u, v) = (t[k], t[(k + 1) % 3]);
                let e = (v - u).truncate();
                let s = ((q - u.truncate()).dot(e) / e.length_squared()).clamp(0.0, 1.0);
                let on = u + (v - u) * s;
                let gap = (on.truncate() - q).length();
                if nearest.is_none_or(|(g, _)| gap < g) {
                    nearest = Some((gap, on.z));
                }
            }
            match nearest {
                Some((gap, z)) if gap <= eps || d.iter().all(|&x| x >= 0.0) => z,
                _ => return false,
            }
        };
        depth < p.z - eps
    }

    /// The pieces of view-space segment `a`-`b`: (t0, t1, triangles in front), covering
    /// [0, 1] in order, neighbours with the same count merged.
    pub(crate) fn classify(&self, a: DVec3, b: DVec3) -> Vec<(f64, f64, u32)> {
        let min = a.min(b);
        let max = a.max(b);
        let mut candidates = Vec::new();
        self.tree.query(
            DVec3::new(min.x, min.y, f64::NEG_INFINITY),
            DVec3::new(max.x, max.y, max.z),
            |i| candidates.push(i),
        );
        if candidates.is_empty() {
            return vec![(0.0, 1.0, 0)];
        }
        candidates.sort_unstable();
        let mut cuts = vec![0.0, 1.0];
        let (a2, d2) = (a.truncate(), (b - a).truncate());
        for &i in &candidates {
            let t = &self.triangles[i];
            for k in 0..3 {
                let (u, v) = (t[k].truncate(), t[(k + 1) % 3].truncate());
                if let Some(s) = segment_crossing(a2, d2, u, v - u) {
                    cuts.push(s);
                }
                // A vertex on the line: where a collinear edge of the triangle ends.
                let along = (u - a2).dot(d2) / d2.length_squared();
                if along > 0.0 && along < 1.0 && (a2 + d2 * along - u).length() <= self.epsilon {
                    cuts.push(along);
                }
            }
            if let Some(s) = plane_crossing(t, a, b) {
                cuts.push(s);
            }
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        let mut pieces: Vec<(f64, f64, u32)> = Vec::new();
        for pair in cuts.windows(2) {
            let (t0, t1) = (pair[0], pair[1]);
            if t1 <= t0 {
                continue;
            }
            let mid = a + (b - a) * (0.5 * (t0 + t1));
            let count = self.count_in_front(mid, &candidates);
            match pieces.last_mut() {
                Some(last) if last.2 == count => last.1 = t1,
                _ => pieces.push((t0, t1, count)),
            }
        }
        pieces
    }
}

/// The size of the view-space content: its box's largest extent or distance from the
/// origin (what coordinates' rounding is relative to); 1 when empty.
fn view_extent(triangles: &[[DVec3; 3]]) -> f64 {
    let mut lo = DVec3::INFINITY;
    let mut hi = DVec3::NEG_INFINITY;
    for t in triangles {
        for v in t {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
    }
    if triangles.is_empty() || !lo.is_finite() || !hi.is_finite() {
        return 1.0;
    }
    (hi - lo)
        .max_element()
        .max(lo.abs().max_element())
        .max(hi.abs().max_element())
        .max(f64::MIN_POSITIVE)
}

/// Where segment p + s d (s in (0, 1)) crosses segment u + r e (r in [0, 1]), as s.
fn segment_crossing(p: DVec2, d: DVec2, u: DVec2, e: DVec2) -> Option<f64> {
    let denominator = d.perp_dot(e);
    if denominator == 0.0 {
        return None;
    }
    let w = u - p;
    let s = w.perp_dot(e) / denominator;
    let r = w.perp_dot(d) / denominator;
    (s > 0.0 && s < 1.0 && (0.0..=1.0).contains(&r)).then_some(s)
}

/// Where segment a-b passes through the plane of triangle `t` (depth equal), as its
/// parameter in (0, 1).
fn plane_crossing(t: &[DVec3; 3], a: DVec3, b: DVec3) -> Option<f64> {
    let n = (t[1] - t[0]).cross(t[2] - t[0]);
    let (da, db) = (n.dot(a - t[0]), n.dot(b - t[0]));
    if (da > 0.0) == (db > 0.0) || da == db {
        return None;
    }
    let s = da / (da - db);
    (s > 0.0 && s < 1.0).then_some(s)
}
