//! The pick inspector and the measure tool: what a pick hit, in both the node's local
//! frame and the world, as text that can be shown in a panel or copied; and the distance
//! between two picked points.
//!
//! Numbers are formatted here once, so the panel, the clipboard and the status bar agree:
//! a fixed number of decimals, `NaN` and `inf` spelled out, and no `-0.000` (a value that
//! rounds to zero prints as zero, whatever its sign).

use glam::DVec3;
use riss_scene::{Hit, NodeId, Scene};

/// The most decimals shown: f64 carries about 15 to 17 significant digits, so more would
/// print noise.
pub const MAX_PRECISION: usize = 15;

/// Formats a number with `precision` decimals (clamped to 0..=[`MAX_PRECISION`]).
/// NaN prints as `NaN`, infinities as `inf` / `-inf`, and a value that rounds to zero as
/// zero without a minus sign.
pub fn format_scalar(x: f64, precision: usize) -> String {
    if x.is_nan() {
        return "NaN".to_owned();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.to_owned();
    }
    let precision = precision.min(MAX_PRECISION);
    let text = format!("{x:.precision$}");
    // "-0.000" (from -0.0 or a tiny negative value) says nothing a reader can use.
    match text.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_owned(),
        _ => text,
    }
}

/// Formats a vector as `x, y, z`, each with [`format_scalar`].
pub fn format_vec3(v: DVec3, precision: usize) -> String {
    format!(
        "{}, {}, {}",
        format_scalar(v.x, precision),
        format_scalar(v.y, precision),
        format_scalar(v.z, precision)
    )
}

/// Everything a pick found, as the inspector shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct PickReport {
    /// The node's path from the root (`root/arm/hand`).
    pub node_path: String,
    /// The node hit.
    pub node: NodeId,
    /// The triangle's index in the node's mesh (file order).
    pub triangle: u32,
    /// Barycentric (u, v, w) of the hit: P = u A + v B + w C.
    pub barycentric: DVec3,
    /// The hit point in the node's local coordinates.
    pub point_in_local: DVec3,
    /// The hit point in world coordinates.
    pub point_in_world: DVec3,
    /// Unit geometric normal in local coordinates.
    pub normal_in_local: DVec3,
    /// Unit geometric normal in world coordinates.
    pub normal_in_world: DVec3,
    /// Whether the ray hit the triangle's front (counter-clockwise) side.
    pub front_face: bool,
    /// Distance from the ray origin to the hit, world units (the hit's `t`: pick rays
    /// have unit direction).
    pub distance: f64,
    /// Where the pick ray started (the eye, or the near plane in an orthographic view),
    /// so that the reader knows what `distance` is measured from.
    pub ray_origin: Option<DVec3>,
}

impl PickReport {
    /// The report of `hit` in `scene`, with the node's path as the scene names it now (it
    /// may have been renamed since the pick; empty if the node is gone).
    pub fn new(scene: &Scene, hit: &Hit, ray_origin: Option<DVec3>) -> Self {
        Self {
            node_path: scene.path(hit.node).unwrap_or_default(),
            node: hit.node,
            triangle: hit.triangle,
            barycentric: hit.barycentric,
            point_in_local: hit.point_in_local,
            point_in_world: hit.point_in_world,
            normal_in_local: hit.normal_in_local,
            normal_in_world: hit.normal_in_world,
            front_face: hit.front_face,
            distance: hit.t,
            ray_origin,
        }
    }

    /// The report as (label, value) lines, numbers with `precision` decimals.
    pub fn lines(&self, precision: usize) -> Vec<(&'static str, String)> {
        let mut lines = vec![
            ("node", self.node_path.clone()),
            ("node id", self.node.to_string()),
            ("triangle", self.triangle.to_string()),
            ("barycentric", format_vec3(self.barycentric, precision)),
            ("local point", format_vec3(self.point_in_local, precision)),
            ("world point", format_vec3(self.point_in_world, precision)),
            ("local normal", format_vec3(self.normal_in_local, precision)),
            ("world normal", format_vec3(self.normal_in_world, precision)),
            (
                "face",
                if self.front_face { "front" } else { "back" }.to_owned(),
            ),
            ("distance", format_scalar(self.distance, precision)),
        ];
        if let Some(origin) = self.ray_origin {
            lines.push(("ray origin", format_vec3(origin, precision)));
        }
        lines
    }

    /// The report as text for the clipboard: one `label<TAB>value` line each, so that
    /// it pastes into a spreadsheet as two columns.
    pub fn to_clipboard_text(&self, precision: usize) -> String {
        tab_separated(&self.lines(precision))
    }
}

/// `label<TAB>value` lines joined by newlines.
fn tab_separated(lines: &[(&'static str, String)]) -> String {
    lines
        .iter()
        .map(|(label, value)| format!("{label}\t{value}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// One picked point of a measurement.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasurePoint {
    /// The point in world coordinates.
    pub world: DVec3,
    /// The path of the node it lies on (empty if none).
    pub node_path: String,
}

/// A distance measurement between two picked points. Adding a third point starts a new
/// measurement from it, so clicking on keeps measuring without a reset.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Measure {
    /// The first point, once picked.
    pub first: Option<MeasurePoint>,
    /// The second point, once picked.
    pub second: Option<MeasurePoint>,
}

impl Measure {
    /// Adds a picked point: it becomes the first, then the second; with both set it
    /// starts over as the new first.
    pub fn add(&mut self, point: MeasurePoint) {
        match (&self.first, &self.second) {
            (None, _) => self.first = Some(point),
            (Some(_), None) => self.second = Some(point),
            (Some(_), Some(_)) => {
                self.first = Some(point);
                self.second = None;
            }
        }
    }

    /// Forgets both points.
    pub fn clear(&mut self) {
        self.first = None;
        self.second = None;
    }

    /// second - first (world), once both are picked.
    pub fn delta(&self) -> Option<DVec3> {
        Some(self.second.as_ref()?.world - self.first.as_ref()?.world)
    }

    /// The distance between the points (world units), once both are picked.
    pub fn distance(&self) -> Option<f64> {
        self.delta().map(DVec3::length)
    }

    /// The measurement as (label, value) lines: the points picked so far, then delta
    /// and distance when both are there.
    pub fn lines(&self, precision: usize) -> Vec<(&'static str, String)> {
        let point_text = |p: &MeasurePoint| {
            let coordinates = format_vec3(p.world, precision);
            if p.node_path.is_empty() {
                coordinates
            } else {
                format!("{coordinates} ({})", p.node_path)
            }
        };
        let mut lines = Vec::new();
        if let Some(p) = &self.first {
            lines.push(("first point", point_text(p)));
        }
        if let Some(p) = &self.second {
            lines.push(("second point", point_text(p)));
        }
        if let (Some(delta), Some(distance)) = (self.delta(), self.distance()) {
            lines.push(("delta", format_vec3(delta, precision)));
            lines.push(("distance", format_scalar(distance, precision)));
        }
        lines
    }

    /// The measurement as `label<TAB>value` lines for the clipboard.
    pub fn to_clipboard_text(&self, precision: usize) -> String {
        tab_separated(&self.lines(precision))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DQuat, Vec3};
    use riss_math::Ray;
    use riss_scene::{Mesh, Transform};

    fn value<'a>(lines: &'a [(&'static str, String)], label: &str) -> &'a str {
        lines
            .iter()
            .find(|(l, _)| *l == label)
            .map(|(_, v)| v.as_str())
            .unwrap_or_else(|| panic!("no line {label:?} in {lines:?}"))
    }

    #[test]
    fn scalars_are_formatted_with_fixed_decimals() {
        assert_eq!(format_scalar(1.23456, 3), "1.235");
        assert_eq!(format_scalar(1.5, 0), "2");
        assert_eq!(format_scalar(-2.0, 2), "-2.00");
        assert_eq!(format_scalar(-0.0, 3), "0.000");
        // Tiny negatives that round to zero lose their sign too.
        assert_eq!(format_scalar(-0.0004, 3), "0.000");
        assert_eq!(format_scalar(-0.4, 0), "0");
        assert_eq!(format_scalar(-0.0006, 3), "-0.001");
        assert_eq!(format_scalar(f64::NAN, 3), "NaN");
        assert_eq!(format_scalar(f64::INFINITY, 3), "inf");
        assert_eq!(format_scalar(f64::NEG_INFINITY, 3), "-inf");
        // Precision is clamped to 15 decimals.
        assert_eq!(format_scalar(0.5, 40), format!("0.5{}", "0".repeat(14)));
        assert_eq!(
            format_vec3(DVec3::new(1.0, -0.0, f64::NAN), 2),
            "1.00, 0.00, NaN"
        );
    }

    /// A unit cube (edge 1, centred at the origin, wound outwards) under a parent, both
    /// with rotation, non-uniform scale and a translation far from the origin.
    fn scene_with_cube() -> (Scene, NodeId) {
        let positions: Vec<Vec3> = (0..8)
            .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32) - 0.5)
            .collect();
        let indices = [
            0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4,
            6, 1, 3, 5, 3, 7, 5,
        ];
        let mesh = Mesh::new("cube", positions, &indices, None, [1.0; 4]).unwrap();
        let mut scene = Scene::new();
        let mesh = scene.add_mesh(mesh);
        let parent = scene
            .add_node(
                None,
                "root",
                Transform {
                    translation: DVec3::new(1000.0, 5.0, -3.0),
                    rotation: DQuat::from_rotation_y(0.4),
                    scale: DVec3::splat(2.0),
                },
                None,
            )
            .unwrap();
        let cube = scene
            .add_node(
                Some(parent),
                "box",
                Transform {
                    translation: DVec3::new(0.5, 1.0, 0.0),
                    rotation: DQuat::from_rotation_z(0.3),
                    scale: DVec3::new(1.0, 3.0, 0.5),
                },
                Some(mesh),
            )
            .unwrap();
        (scene, cube)
    }

    #[test]
    fn a_real_pick_reports_consistent_local_and_world_data() {
        let (scene, cube) = scene_with_cube();
        let target = scene.node(cube).unwrap().world_aabb().center();
        let origin = target + DVec3::new(0.3, 20.0, 0.2);
        let ray = Ray::through(origin, target).unwrap();
        let hit = scene.pick(&ray).expect("the ray hits the cube");
        let report = PickReport::new(&scene, &hit, Some(ray.origin()));

        assert_eq!(report.node, cube);
        assert_eq!(report.node_path, "root/box");
        assert_eq!(report.triangle, hit.triangle);
        assert_eq!(report.distance, hit.t);
        assert!((report.distance - (report.point_in_world - origin).length()).abs() < 1e-9);
        // The local point is the world point in the node's frame.
        let node = scene.node(cube).unwrap();
        let local_from_world = node.local_from_world().unwrap();
        let expected_local = local_from_world.transform_point3(report.point_in_world);
        assert!(
            report.point_in_local.abs_diff_eq(expected_local, 1e-9),
            "{} vs {expected_local}",
            report.point_in_local
        );
        // The ray comes from above: it hits the cube's upper side from the front.
        assert!(report.front_face);
        assert!(report.normal_in_world.dot(ray.direction()) < 0.0);
        assert!((report.normal_in_world.length() - 1.0).abs() < 1e-12);
        assert!((report.barycentric.element_sum() - 1.0).abs() < 1e-9);

        let lines = report.lines(4);
        assert_eq!(value(&lines, "node"), "root/box");
        assert_eq!(value(&lines, "node id"), cube.to_string());
        assert_eq!(value(&lines, "triangle"), hit.triangle.to_string());
        assert_eq!(value(&lines, "face"), "front");
        assert_eq!(
            value(&lines, "world point"),
            format_vec3(hit.point_in_world, 4)
        );
        assert_eq!(
            value(&lines, "local point"),
            format_vec3(hit.point_in_local, 4)
        );
        assert_eq!(value(&lines, "distance"), format_scalar(hit.t, 4));
        assert_eq!(value(&lines, "ray origin"), format_vec3(origin, 4));

        let text = report.to_clipboard_text(4);
        assert_eq!(text.lines().count(), lines.len());
        assert!(text.starts_with("node\troot/box\n"));
        assert!(text.contains(&format!(
            "world point\t{}",
            format_vec3(hit.point_in_world, 4)
        )));
        // Without an origin there is no origin line.
        assert_eq!(
            PickReport::new(&scene, &hit, None).lines(4).len(),
            lines.len() - 1
        );
    }

    fn point(x: f64, y: f64, z: f64, path: &str) -> MeasurePoint {
        MeasurePoint {
            world: DVec3::new(x, y, z),
            node_path: path.to_owned(),
        }
    }

    #[test]
    fn measure_two_points_and_restart_with_a_third() {
        let mut m = Measure::default();
        assert_eq!(m.distance(), None);
        assert!(m.lines(3).is_empty());
        m.add(point(1.0, 2.0, 3.0, "a"));
        assert_eq!(m.distance(), None);
        assert_eq!(m.delta(), None);
        assert_eq!(
            m.lines(3),
            vec![("first point", "1.000, 2.000, 3.000 (a)".to_owned())]
        );
        m.add(point(4.0, 6.0, 3.0, ""));
        assert_eq!(m.delta(), Some(DVec3::new(3.0, 4.0, 0.0)));
        assert_eq!(m.distance(), Some(5.0));
        let lines = m.lines(2);
        assert_eq!(value(&lines, "second point"), "4.00, 6.00, 3.00");
        assert_eq!(value(&lines, "delta"), "3.00, 4.00, 0.00");
        assert_eq!(value(&lines, "distance"), "5.00");
        assert_eq!(m.to_clipboard_text(1).lines().last(), Some("distance\t5.0"));

        // A third point starts a new measurement from it.
        m.add(point(-1.0, 0.0, 0.0, "c"));
        assert_eq!(m.first, Some(point(-1.0, 0.0, 0.0, "c")));
        assert_eq!(m.second, None);
        assert_eq!(m.distance(), None);
        m.add(point(-1.0, 0.0, -2.5, "d"));
        assert_eq!(m.distance(), Some(2.5));
        assert_eq!(m.delta(), Some(DVec3::new(0.0, 0.0, -2.5)));

        m.clear();
        assert_eq!(m, Measure::default());
    }
}
