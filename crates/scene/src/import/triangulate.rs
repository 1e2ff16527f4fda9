//! Polygon triangulation: triangles as they are, quads by their valid diagonal, larger
//! polygons by ear clipping in the plane of their Newell normal. Fans (what tobj does)
//! are wrong for concave polygons; ear clipping is exact for simple ones, and its work is
//! bounded so that hostile polygons cannot make it quadratic.

use glam::{DVec2, DVec3, Vec3};

/// Polygons with more vertices than this use a grid to find the vertices that could lie
/// inside a candidate ear; smaller ones scan the remaining vertices.
const EAR_GRID_MIN_VERTICES: usize = 64;

/// The work ear clipping may do on an n-gon: this many ear candidates and blocking-vertex
/// tests (and grid cells) per vertex, plus [`EAR_WORK_BASE`]. Ear clipping is quadratic in
/// the worst case: a polygon that winds over itself many times (`f 1 2 3 1 2 3 ...`, a
/// repeated pentagram), where every ear test meets O(n) vertices at the same few points,
/// took 1.5 s for 30 000 corners in 60 KB, and the time grows with the square of the
/// length. Past the budget the rest of the polygon is fan-triangulated (always n - 2
/// triangles) with the warning degenerate polygons get, so import time stays linear in
/// the file's size. Measured work per vertex: a 20 000-gon circle 39, a random
/// star-shaped 20 000-gon 377, a 2 000-tooth comb 587 (all within the budget); a
/// 10 000-vertex comb (2 088) and a 20 000-vertex spiral band (12 171) are fanned.
const EAR_WORK_PER_VERTEX: usize = 512;

/// See [`EAR_WORK_PER_VERTEX`]: about 20 ms of work that every polygon may take, so that
/// polygons of up to a few thousand vertices always get the exact algorithm.
const EAR_WORK_BASE: usize = 1 << 20;

/// How a polygon was triangulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Triangulated {
    /// Correctly (triangles as is, quads by their valid diagonal, n-gons by ear clipping
    /// or, when strictly convex, the equivalent fan).
    Exact,
    /// Degenerate polygon: fan over the vertices ear clipping could not reduce.
    Fan,
}

/// Appends the triangles of one face (arity >= 3) to `out`, keeping its winding. Always
/// `arity - 2` triangles, so that triangle indices are predictable.
pub(crate) fn triangulate_face(
    positions: &[Vec3],
    face: &[u32],
    out: &mut Vec<u32>,
    clipper: &mut EarClipper,
) -> Triangulated {
    match face.len() {
        0..=2 => Triangulated::Exact,
        3 => {
            out.extend_from_slice(face);
            Triangulated::Exact
        }
        4 => {
            triangulate_quad(positions, face, out);
            Triangulated::Exact
        }
        _ => clipper.triangulate(positions, face, out),
    }
}

/// Splits a quad along 0-2 (the usual split) unless that diagonal lies outside a concave
/// quad, then along 1-3. "Outside" means one of the two triangles faces against the
/// quad's Newell normal.
fn triangulate_quad(positions: &[Vec3], face: &[u32], out: &mut Vec<u32>) {
    let [a, b, c, d] =
        [face[0], face[1], face[2], face[3]].map(|i| positions[i as usize].as_dvec3());
    let normal = (c - a).cross(d - b);
    let facing = |p: DVec3, q: DVec3, r: DVec3| (q - p).cross(r - p).dot(normal);
    let split_13 = (facing(a, b, c) < 0.0 || facing(a, c, d) < 0.0)
        && facing(a, b, d) >= 0.0
        && facing(b, c, d) >= 0.0;
    if split_13 {
        out.extend_from_slice(&[face[0], face[1], face[3], face[1], face[2], face[3]]);
    } else {
        out.extend_from_slice(&[face[0], face[1], face[2], face[0], face[2], face[3]]);
    }
}

/// Twice the signed area of the 2D triangle (a, b, c): > 0 when counter-clockwise.
fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b - a).perp_dot(c - a)
}

/// Ear clipping for polygons with 5 or more vertices, with buffers kept between faces.
/// Its work is bounded by [`EAR_WORK_PER_VERTEX`], so that hostile polygons cannot make
/// it quadratic.
///
/// The polygon is projected along the dominant axis of its Newell normal (the best-fit
/// plane's normal), oriented so that it winds counter-clockwise. Dropping a coordinate
/// keeps f32 inputs exact in f64, so orientation signs are reliable. An ear is a strictly
/// convex vertex whose triangle contains no other remaining non-convex vertex (closed
/// test, skipping points at the ear's own corners, which a polygon with a bridge to a
/// hole has twice). After clipping, the search skips one vertex (as earcut does), which
/// gives fewer slivers.
#[derive(Default)]
pub(crate) struct EarClipper {
    points: Vec<DVec2>,
    prev: Vec<usize>,
    next: Vec<usize>,
    convex: Vec<bool>,
    alive: Vec<bool>,
    grid: PointGrid,
}

impl EarClipper {
    fn triangulate(
        &mut self,
        positions: &[Vec3],
        face: &[u32],
        out: &mut Vec<u32>,
    ) -> Triangulated {
        let n = face.len();
        if !self.project(positions, face) {
            fan(face, out);
            return Triangulated::Fan;
        }
        if self.is_strictly_convex() {
            // Ear clipping from vertex 1 gives this fan too; skip the work.
            fan(face, out);
            return Triangulated::Exact;
        }
        self.prev.clear();
        self.prev.extend((0..n).map(|i| (i + n - 1) % n));
        self.next.clear();
        self.next.extend((0..n).map(|i| (i + 1) % n));
        self.alive.clear();
        self.alive.resize(n, true);
        self.convex.clear();
        for i in 0..n {
            let convex = self.is_convex_vertex(i);
            self.convex.push(convex);
        }
        let use_grid = n > EAR_GRID_MIN_VERTICES;
        if use_grid {
            self.grid.build(&self.points, &self.convex);
        }

        let budget = EAR_WORK_PER_VERTEX
            .saturating_mul(n)
            .saturating_add(EAR_WORK_BASE);
        let mut work = 0usize;
        let mut remaining = n;
        let mut ear = 1 % n;
        let mut stop = ear;
        while remaining > 3 {
            if work > budget {
                // Far more work than any simple polygon needs: the polygon overlaps itself
                // everywhere. Fan the rest so that the time stays linear.
                self.fan_remaining(ear, face, out);
                return Triangulated::Fan;
            }
            work += 1;
            let (a, c) = (self.prev[ear], self.next[ear]);
            if self.is_ear(a, ear, c, use_grid, &mut work) {
                out.extend_from_slice(&[face[a], face[ear], face[c]]);
                self.next[a] = c;
                self.prev[c] = a;
                self.alive[ear] = false;
                remaining -= 1;
                self.update_convexity(a, use_grid);
                self.update_convexity(c, use_grid);
                ear = self.next[c];
                stop = ear;
                continue;
            }
            ear = c;
            if ear == stop {
                // A whole round without an ear: the rest is degenerate (collinear,
                // self-intersecting). Fan it so that the triangle count stays n - 2.
                self.fan_remaining(ear, face, out);
                return Triangulated::Fan;
            }
        }
        out.extend_from_slice(&[face[self.prev[ear]], face[ear], face[self.next[ear]]]);
        Triangulated::Exact
    }

    /// Fills `points` with the polygon projected to 2D, counter-clockwise. `false` when
    /// the polygon has no area (Newell normal zero or not finite).
    fn project(&mut self, positions: &[Vec3], face: &[u32]) -> bool {
        let point = |i: u32| positions[i as usize].as_dvec3();
        let origin = point(face[0]);
        let mut normal = DVec3::ZERO;
        let mut previous = DVec3::ZERO;
        for &i in face.iter().skip(1).chain(std::iter::once(&face[0])) {
            let current = point(i) - origin;
            normal += previous.cross(current);
            previous = current;
        }
        if !normal.is_finite() || normal == DVec3::ZERO {
            return false;
        }
        let abs = normal.abs();
        // (u, v, w) cyclic, so that counter-clockwise in (u, v) means normal[w] > 0.
        let (u, v, w) = if abs.x >= abs.y && abs.x >= abs.z {
            (1, 2, 0)
        } else if abs.y >= abs.z {
            (2, 0, 1)
        } else {
            (0, 1, 2)
        };
        let flip = normal[w] < 0.0;
        self.points.clear();
        self.points.extend(face.iter().map(|&i| {
            let p = positions[i as usize].as_dvec3();
            if flip {
                DVec2::new(p[v], p[u])
            } else {
                DVec2::new(p[u], p[v])
            }
        }));
        true
    }

    /// All turns strictly left and the boundary winds once (the x direction of the edges
    /// changes sign at most twice; a pentagram turns left everywhere but winds twice).
    fn is_strictly_convex(&self) -> bool {
        let points = &self.points;
        let n = points.len();
        let mut first_sign = 0.0;
        let mut last_sign = 0.0;
        let mut changes = 0;
        for i in 0..n {
            let (a, b, c) = (points[i], points[(i + 1) % n], points[(i + 2) % n]);
            if orient(a, b, c) <= 0.0 {
                return false;
            }
            let dx = b.x - a.x;
            if dx != 0.0 {
                let sign = dx.signum();
                if last_sign != 0.0 && sign != last_sign {
                    changes += 1;
                }
                if first_sign == 0.0 {
                    first_sign = sign;
                }
                last_sign = sign;
            }
        }
        if last_sign != first_sign {
            changes += 1;
        }
        changes <= 2
    }

    fn is_convex_vertex(&self, i: usize) -> bool {
        orient(
            self.points[self.prev[i]],
            self.points[i],
            self.points[self.next[i]],
        ) > 0.0
    }

    fn update_convexity(&mut self, i: usize, use_grid: bool) {
        let convex = self.is_convex_vertex(i);
        // Clipping an ear of a simple polygon only makes its neighbours more convex; a
        // degenerate polygon can do the opposite, and then the grid must know the vertex.
        if use_grid && self.convex[i] && !convex {
            self.grid.insert(i, self.points[i]);
        }
        self.convex[i] = convex;
    }

    /// Fans the polygon that is left (linked through `next`) from `first`: n - 2 triangles
    /// in all, whatever was clipped before.
    fn fan_remaining(&self, first: usize, face: &[u32], out: &mut Vec<u32>) {
        let mut v = self.next[first];
        while self.next[v] != first {
            out.extend_from_slice(&[face[first], face[v], face[self.next[v]]]);
            v = self.next[v];
        }
    }

    /// Whether (a, b, c) is an ear; adds the vertices it tested to `work`.
    fn is_ear(&self, a: usize, b: usize, c: usize, use_grid: bool, work: &mut usize) -> bool {
        let (pa, pb, pc) = (self.points[a], self.points[b], self.points[c]);
        if orient(pa, pb, pc) <= 0.0 {
            return false;
        }
        let min = pa.min(pb).min(pc);
        let max = pa.max(pb).max(pc);
        let mut blocks = |p: usize| {
            *work += 1;
            if !self.alive[p] || self.convex[p] || p == a || p == b || p == c {
                return false;
            }
            let q = self.points[p];
            if q.x < min.x || q.x > max.x || q.y < min.y || q.y > max.y {
                return false;
            }
            if q == pa || q == pb || q == pc {
                return false;
            }
            orient(pa, pb, q) >= 0.0 && orient(pb, pc, q) >= 0.0 && orient(pc, pa, q) >= 0.0
        };
        if use_grid {
            let mut cells = 0;
            let blocked = self.grid.any_in(min, max, &mut cells, blocks);
            *work += cells;
            !blocked
        } else {
            let mut p = self.next[c];
            while p != a {
                if blocks(p) {
                    return false;
                }
                p = self.next[p];
            }
            true
        }
    }
}

/// A uniform grid over the polygon's bounding box holding the vertices that may block
/// ears (non-convex ones), so that the ear test of a big polygon looks at few of them.
#[derive(Default)]
struct PointGrid {
    min: DVec2,
    cells_per_unit: DVec2,
    side: usize,
    cells: Vec<Vec<usize>>,
}

impl PointGrid {
    fn build(&mut self, points: &[DVec2], convex: &[bool]) {
        let candidates = convex.iter().filter(|&&c| !c).count();
        let side = ((candidates as f64).sqrt().ceil() as usize).clamp(1, 1024);
        let (mut min, mut max) = (points[0], points[0]);
        for &p in points {
            min = min.min(p);
            max = max.max(p);
        }
        let extent = max - min;
        let scale = |e: f64| if e > 0.0 { side as f64 / e } else { 0.0 };
        self.min = min;
        self.cells_per_unit = DVec2::new(scale(extent.x), scale(extent.y));
        self.side = side;
        for cell in &mut self.cells {
            cell.clear();
        }
        self.cells.resize_with(side * side, Vec::new);
        for (i, &p) in points.iter().enumerate() {
            if !convex[i] {
                self.insert(i, p);
            }
        }
    }

    fn cell(&self, p: DVec2) -> (usize, usize) {
        let rel = (p - self.min) * self.cells_per_unit;
        let clamp = |x: f64| (x.max(0.0) as usize).min(self.side - 1);
        (clamp(rel.x), clamp(rel.y))
    }

    fn insert(&mut self, i: usize, p: DVec2) {
        let (x, y) = self.cell(p);
        self.cells[y * self.side + x].push(i);
    }

    /// Whether `test` holds for a point in a cell that overlaps the box; counts the cells
    /// looked at in `cells`.
    fn any_in(
        &self,
        min: DVec2,
        max: DVec2,
        cells: &mut usize,
        mut test: impl FnMut(usize) -> bool,
    ) -> bool {
        let (x0, y0) = self.cell(min);
        let (x1, y1) = self.cell(max);
        for y in y0..=y1 {
            for x in x0..=x1 {
                *cells += 1;
                if self.cells[y * self.side + x].iter().any(|&i| test(i)) {
                    return true;
                }
            }
        }
        false
    }
}

/// Fan from the first vertex: (0, i, i + 1).
fn fan(face: &[u32], out: &mut Vec<u32>) {
    for i in 1..face.len() - 1 {
        out.extend_from_slice(&[face[0], face[i], face[i + 1]]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri_area_2d(points: &[DVec2], tri: &[u32]) -> f64 {
        orient(
            points[tri[0] as usize],
            points[tri[1] as usize],
            points[tri[2] as usize],
        ) / 2.0
    }

    fn clip(points2: &[[f32; 2]]) -> (Vec<u32>, Triangulated) {
        let positions: Vec<Vec3> = points2.iter().map(|p| Vec3::new(p[0], p[1], 0.0)).collect();
        let face: Vec<u32> = (0..positions.len() as u32).collect();
        let mut out = Vec::new();
        let mut clipper = EarClipper::default();
        let how = triangulate_face(&positions, &face, &mut out, &mut clipper);
        (out, how)
    }

    #[test]
    fn concave_polygon_triangles_cover_it_exactly() {
        // An L shape: vertex 3 is reflex, a fan from 0 would leave the polygon.
        let l = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ];
        let (tris, how) = clip(&l);
        assert_eq!(how, Triangulated::Exact);
        assert_eq!(tris.len(), 12);
        let points: Vec<DVec2> = l
            .iter()
            .map(|p| DVec2::new(p[0].into(), p[1].into()))
            .collect();
        let total: f64 = tris.chunks(3).map(|t| tri_area_2d(&points, t)).sum();
        assert!((total - 3.0).abs() < 1e-12);
        assert!(tris.chunks(3).all(|t| tri_area_2d(&points, t) > 0.0));
    }

    #[test]
    fn convex_quad_uses_the_usual_split_and_concave_quad_the_other() {
        let (tris, _) = clip(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        assert_eq!(tris, [0, 1, 2, 0, 2, 3]);
        // Dart: vertex 1 is reflex, so the 0-2 diagonal lies outside.
        let (tris, _) = clip(&[[0.0, 0.0], [1.0, 0.8], [2.0, 0.0], [1.0, 2.0]]);
        assert_eq!(tris, [0, 1, 3, 1, 2, 3]);
    }

    #[test]
    fn collinear_polygon_falls_back_to_a_fan() {
        let (tris, how) = clip(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 0.0]]);
        assert_eq!(how, Triangulated::Fan);
        assert_eq!(tris.len(), 9);
    }
}
