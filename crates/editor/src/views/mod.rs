//! The editor's views and the camera each one starts with ("frame all").
//!
//! The six axis views are orthographic `look_at` cameras whose screen axes follow
//! `docs/conventions.md`:
//!
//! | view | CLI name | looks along | screen right | screen up |
//! |---|---|---|---|---|
//! | [`ViewKind::Top`] (Grundriss) | `top` | -Y | +X | -Z |
//! | [`ViewKind::Bottom`] | `bottom` | +Y | +X | +Z |
//! | [`ViewKind::Front`] (Aufriss) | `front` | -Z | +X | +Y |
//! | [`ViewKind::Back`] | `back` | +Z | -X | +Y |
//! | [`ViewKind::Side`] (Kreuzriss) | `side` (`right`) | -X | -Z | +Y |
//! | [`ViewKind::OppositeSide`] | `left` | +X | +Z | +Y |
//! | [`ViewKind::Perspective`] | `persp` | -(1, 0.8, 1.3) | | +Y (approx.) |
//!
//! [`frame_all`] gives the camera a view starts with for a scene's bounding box.

use std::fmt;
use std::str::FromStr;

use glam::{DVec2, DVec3};
use riss_math::{Camera, DAabb, Plane, Projection};

mod state;

pub use state::{ViewState, sync_linked};

/// Vertical field of view of the perspective view (45 degrees).
pub const PERSPECTIVE_FOVY: f64 = std::f64::consts::FRAC_PI_4;

/// How much larger than the framed extent the visible area is: 10 % (5 % each side).
pub const FRAME_MARGIN: f64 = 1.1;

/// The editor's 2x2 layout and `riss render --view all`: top left Front (Aufriss), top
/// right Side (Kreuzriss), bottom left Top (Grundriss), bottom right Perspective. Front
/// sits above Top and beside Side, so that Front and Top share X column-wise and Front
/// and Side share Y row-wise.
pub const LAYOUT_2X2: [ViewKind; 4] = [
    ViewKind::Front,
    ViewKind::Side,
    ViewKind::Top,
    ViewKind::Perspective,
];

/// How a pane draws the scene. The app maps it to the renderer's mode; settings store
/// it by [`ViewMode::name`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ViewMode {
    /// Lit triangles with feature edges.
    #[default]
    Shaded,
    /// Every edge, no faces.
    Wireframe,
    /// See-through faces with every edge; picking reaches what lies behind.
    XRay,
}

impl ViewMode {
    /// Every mode, in menu order.
    pub const ALL: [ViewMode; 3] = [ViewMode::Shaded, ViewMode::Wireframe, ViewMode::XRay];

    /// The name settings and the command line use: `shaded`, `wireframe`, `xray`.
    pub fn name(self) -> &'static str {
        match self {
            ViewMode::Shaded => "shaded",
            ViewMode::Wireframe => "wireframe",
            ViewMode::XRay => "xray",
        }
    }

    /// The label of the pane header's menu.
    pub fn label(self) -> &'static str {
        match self {
            ViewMode::Shaded => "Shaded",
            ViewMode::Wireframe => "Wireframe",
            ViewMode::XRay => "X-ray",
        }
    }

    /// The mode a name gives, forgiving case, spaces and dashes (`X-Ray` is `xray`), as
    /// a hand-edited settings file may have it.
    pub fn from_name(name: &str) -> Option<ViewMode> {
        let name = name.trim().to_ascii_lowercase().replace('-', "");
        ViewMode::ALL.into_iter().find(|m| m.name() == name)
    }
}

impl fmt::Display for ViewMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One of the editor's views: six orthographic axis views and the perspective view.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ViewKind {
    /// Grundriss: looks down along -Y; screen right +X, screen up -Z (Blender numpad 7).
    Top,
    /// The top view flipped: looks up along +Y; screen right +X, screen up +Z.
    Bottom,
    /// Aufriss: looks along -Z; screen right +X, screen up +Y (numpad 1).
    Front,
    /// The front view flipped: looks along +Z; screen right -X, screen up +Y.
    Back,
    /// Kreuzriss: looks along -X (from +X); screen right -Z, screen up +Y (numpad 3,
    /// Blender's "right" view).
    Side,
    /// The side view flipped: looks along +X; screen right +Z, screen up +Y ("left").
    OppositeSide,
    /// Perspective, 45 degrees vertical field of view, from a 3/4 direction above
    /// (+X, +Y, +Z) towards the centre.
    Perspective,
    /// Isometric (orthographic, the three axes equally foreshortened), as the drawings'.
    Isometric,
    /// Dimetric (ISO 5456-3), as the drawings'.
    Dimetric,
    /// Trimetric (azimuth 30, elevation 20 degrees), as the drawings'.
    Trimetric,
    /// Cavalier oblique onto the front plane: the depth at full length, 45 degrees; pick
    /// rays run along its projector.
    Cavalier,
    /// Cabinet oblique onto the front plane: the depth at half length, 45 degrees.
    Cabinet,
}

impl ViewKind {
    /// Every view, axis views first, then perspective, then the drawings' pictorial views.
    pub const ALL: [ViewKind; 12] = [
        ViewKind::Top,
        ViewKind::Bottom,
        ViewKind::Front,
        ViewKind::Back,
        ViewKind::Side,
        ViewKind::OppositeSide,
        ViewKind::Perspective,
        ViewKind::Isometric,
        ViewKind::Dimetric,
        ViewKind::Trimetric,
        ViewKind::Cavalier,
        ViewKind::Cabinet,
    ];

    /// The drawing view this view shows, for the pictorial presets (their projection is
    /// the drawing's, so what a pane shows is what File > Export drawing draws).
    pub fn drawing_view(self) -> Option<riss_drawing::DrawingView> {
        use riss_drawing::DrawingView as D;
        Some(match self {
            ViewKind::Isometric => D::Isometric,
            ViewKind::Dimetric => D::Dimetric,
            ViewKind::Trimetric => D::Trimetric,
            ViewKind::Cavalier => D::Cavalier(45.0),
            ViewKind::Cabinet => D::Cabinet(45.0),
            _ => return None,
        })
    }

    /// The screen offset per unit of depth of an oblique view (zero for the others): what
    /// [`riss_math::Projection::Orthographic`]'s `shear` gets.
    pub fn shear(self) -> DVec2 {
        let (k, a): (f64, f64) = match self {
            ViewKind::Cavalier => (1.0, 45f64.to_radians()),
            ViewKind::Cabinet => (0.5, 45f64.to_radians()),
            _ => return DVec2::ZERO,
        };
        DVec2::new(k * a.cos(), k * a.sin())
    }

    /// The canonical command-line name: `top`, `bottom`, `front`, `back`, `side`,
    /// `left`, `persp`.
    pub fn name(self) -> &'static str {
        match self {
            ViewKind::Top => "top",
            ViewKind::Bottom => "bottom",
            ViewKind::Front => "front",
            ViewKind::Back => "back",
            ViewKind::Side => "side",
            ViewKind::OppositeSide => "left",
            ViewKind::Perspective => "persp",
            ViewKind::Isometric => "iso",
            ViewKind::Dimetric => "dimetric",
            ViewKind::Trimetric => "trimetric",
            ViewKind::Cavalier => "cavalier",
            ViewKind::Cabinet => "cabinet",
        }
    }

    /// Whether the view projects orthographically (every axis view does).
    pub fn is_orthographic(self) -> bool {
        self != ViewKind::Perspective
    }

    /// The opposite axis view (top <-> bottom, front <-> back, side <-> left); the
    /// perspective view is its own opposite.
    pub fn opposite(self) -> ViewKind {
        match self {
            ViewKind::Top => ViewKind::Bottom,
            ViewKind::Bottom => ViewKind::Top,
            ViewKind::Front => ViewKind::Back,
            ViewKind::Back => ViewKind::Front,
            ViewKind::Side => ViewKind::OppositeSide,
            ViewKind::OppositeSide => ViewKind::Side,
            other => other,
        }
    }

    /// The unit direction the view looks along (center - eye).
    pub fn direction(self) -> DVec3 {
        match self {
            ViewKind::Top => DVec3::NEG_Y,
            ViewKind::Bottom => DVec3::Y,
            ViewKind::Front => DVec3::NEG_Z,
            ViewKind::Back => DVec3::Z,
            ViewKind::Side => DVec3::NEG_X,
            ViewKind::OppositeSide => DVec3::X,
            ViewKind::Perspective => -riss_drawing::PERSPECTIVE_FROM.normalize(),
            // Oblique views look at the front plane; their projector is sheared.
            ViewKind::Cavalier | ViewKind::Cabinet => DVec3::NEG_Z,
            ViewKind::Isometric | ViewKind::Dimetric | ViewKind::Trimetric => self
                .drawing_view()
                .and_then(|v| v.parallel())
                .map_or(DVec3::NEG_Z, |p| p.projector()),
        }
    }

    /// The up vector given to `look_at`. For the axis views it is exactly the screen up
    /// axis; for the perspective view it is +Y (screen up is then +Y tilted towards the
    /// viewer).
    pub fn up(self) -> DVec3 {
        match self {
            ViewKind::Top => DVec3::NEG_Z,
            ViewKind::Bottom => DVec3::Z,
            _ => DVec3::Y,
        }
    }

    /// The world direction that points right on the screen (direction x up).
    pub fn screen_right(self) -> DVec3 {
        self.direction().cross(self.up()).normalize()
    }

    /// The world direction that points up on the screen (right x direction).
    pub fn screen_up(self) -> DVec3 {
        self.screen_right().cross(self.direction())
    }
}

impl fmt::Display for ViewKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A view name that [`ViewKind::from_str`] does not know.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown view {0:?} (expected top, bottom, front, back, side, left, persp, iso, dimetric, \
     trimetric, cavalier or cabinet; also right = side, perspective = persp, \
     grundriss/aufriss/kreuzriss)"
)]
pub struct UnknownView(pub String);

impl FromStr for ViewKind {
    type Err = UnknownView;

    /// Case-insensitive: `top`, `bottom`, `front`, `back`, `side` (or `right`), `left`
    /// (or `opposite-side`), `persp` (or `perspective`); the German names `grundriss`,
    /// `aufriss` and `kreuzriss` select top, front and side.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let view = match s.trim().to_ascii_lowercase().as_str() {
            "top" | "grundriss" => ViewKind::Top,
            "bottom" => ViewKind::Bottom,
            "front" | "aufriss" => ViewKind::Front,
            "back" => ViewKind::Back,
            "side" | "right" | "kreuzriss" => ViewKind::Side,
            "left" | "opposite-side" | "opposite_side" | "oppositeside" => ViewKind::OppositeSide,
            "persp" | "perspective" => ViewKind::Perspective,
            "iso" | "isometric" => ViewKind::Isometric,
            "dimetric" => ViewKind::Dimetric,
            "trimetric" => ViewKind::Trimetric,
            "cavalier" => ViewKind::Cavalier,
            "cabinet" => ViewKind::Cabinet,
            _ => return Err(UnknownView(s.to_owned())),
        };
        Ok(view)
    }
}

/// The box that is framed: `bounds` when it is a non-empty finite box, else the unit cube
/// around the origin.
fn framed_box(bounds: DAabb) -> DAabb {
    if bounds.is_empty() || !(bounds.min.is_finite() && bounds.max.is_finite()) {
        DAabb::new(DVec3::splat(-0.5), DVec3::splat(0.5))
    } else {
        bounds
    }
}

/// The radius used to place the camera: the bounding sphere's (half the box diagonal),
/// but never so small that eye, near and far planes coincide in f64 (a box that is a
/// single point, possibly far from the origin).
fn framing_radius(b: &DAabb) -> f64 {
    let radius = b.size().length() * 0.5;
    let magnitude = b.min.abs().max(b.max.abs()).max_element();
    let floor = f64::max(magnitude * 1e-9, 1e-9);
    if radius > floor {
        radius
    } else {
        // A point (or a box thinner than f64 can place a camera around): frame a small
        // box around it instead, relative to its magnitude, or the unit cube's size.
        f64::max(magnitude * 1e-6, 0.5)
    }
}

/// The section plane of a view: perpendicular to the camera's view direction, `section`
/// (in [0, 1]) of the way through the depth of `bounds`, facing the viewer, so that what
/// lies in front of it is cut away; `None` at 0 (no section), for empty bounds or a
/// degenerate camera. The editor's section slider and `riss snap --section` both use it.
pub fn section_plane(camera: &Camera, bounds: &DAabb, section: f64) -> Option<Plane> {
    if !(section > 0.0) || bounds.is_empty() {
        return None;
    }
    let forward = camera.forward().ok()?;
    let (mut near, mut far) = (f64::INFINITY, f64::NEG_INFINITY);
    for corner in bounds.corners() {
        let d = corner.dot(forward);
        near = near.min(d);
        far = far.max(d);
    }
    let depth = near + section.clamp(0.0, 1.0) * (far - near);
    Plane::from_normal_point(-forward, forward * depth).ok()
}

/// The camera a view starts with in the editor ("frame all") for a `width` x `height`
/// viewport showing `bounds` (world space).
///
/// - Axis views: orthographic, looking at the box centre along the view direction. The
///   visible height is the larger of the box's extent along screen up and its extent along
///   screen right divided by the aspect, times [`FRAME_MARGIN`], so the whole box shows
///   with 5 % to spare on the tighter side. The eye is two bounding-sphere radii from the
///   centre (outside the sphere); near is at 0.9 radii in front of the eye and far at
///   3.1 radii, so the near plane lies in front of the whole box (a pick ray starts
///   outside the model) and far beyond it.
/// - Perspective: [`PERSPECTIVE_FOVY`] from the direction (1, 0.8, 1.3) (above, right,
///   in front), at the distance where the bounding sphere fits the smaller of the
///   vertical and horizontal fields of view with 10 % margin; near and far bracket the
///   sphere (near > 0).
///
/// An empty (or non-finite) box frames the unit cube around the origin; a zero size
/// (width or height 0) is treated as aspect 1.
pub fn frame_all(view: ViewKind, bounds: DAabb, width: u32, height: u32) -> Camera {
    let b = framed_box(bounds);
    let aspect = if width > 0 && height > 0 {
        f64::from(width) / f64::from(height)
    } else {
        1.0
    };
    let center = b.center();
    let radius = framing_radius(&b);
    let direction = view.direction();
    let up = view.up();

    if view.is_orthographic() {
        let right_axis = view.screen_right();
        let up_axis = view.screen_up();
        let (mut right_min, mut right_max) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut up_min, mut up_max) = (f64::INFINITY, f64::NEG_INFINITY);
        let shear = view.shear();
        for corner in b.corners() {
            let offset = corner - center;
            // An oblique view draws depth sheared across the screen.
            let depth = offset.dot(direction);
            let r = offset.dot(right_axis) + shear.x * depth;
            let u = offset.dot(up_axis) + shear.y * depth;
            right_min = right_min.min(r);
            right_max = right_max.max(r);
            up_min = up_min.min(u);
            up_max = up_max.max(u);
        }
        // The box is centred on the view axis, so the extents are symmetric.
        let extent_right = 2.0 * f64::max(right_max, -right_min);
        let extent_up = 2.0 * f64::max(up_max, -up_min);
        let mut visible_height = f64::max(extent_up, extent_right / aspect) * FRAME_MARGIN;
        if !(visible_height > radius * 1e-6) {
            // A box seen edge-on as a point (a line along the view direction).
            visible_height = 2.0 * radius * FRAME_MARGIN;
        }
        let distance = 2.0 * radius;
        Camera {
            eye: center - distance * direction,
            center,
            up,
            projection: Projection::Orthographic {
                shear,
                height: visible_height,
                near: distance - FRAME_MARGIN * radius,
                far: distance + FRAME_MARGIN * radius,
            },
        }
    } else {
        let half_fovy = PERSPECTIVE_FOVY * 0.5;
        let half_fovx = ((half_fovy).tan() * aspect).atan();
        let half = half_fovy.min(half_fovx);
        let distance = FRAME_MARGIN * radius / half.sin();
        Camera {
            eye: center - distance * direction,
            center,
            up,
            projection: Projection::Perspective {
                fovy: PERSPECTIVE_FOVY,
                near: distance - FRAME_MARGIN * radius,
                far: distance + FRAME_MARGIN * radius,
            },
        }
    }
}

/// The scale (world units per pixel) at which `bounds` fits every orthographic view of
/// `views` (kind, and size in pixels or points) as [`frame_all`] frames it: the largest
/// of their own scales, so that no view crops. Perspective views do not count. `None` when
/// no view is orthographic or the scale is not finite.
pub fn common_scale(views: &[(ViewKind, DVec2)], bounds: DAabb) -> Option<f64> {
    let scale = views
        .iter()
        .filter(|(kind, _)| kind.is_orthographic())
        .filter_map(|&(kind, size)| {
            let Projection::Orthographic { height, .. } =
                frame_all(kind, bounds, size.x as u32, size.y as u32).projection
            else {
                return None;
            };
            Some(height / size.y.max(1.0))
        })
        .fold(f64::NAN, f64::max);
    (scale.is_finite() && scale > 0.0).then_some(scale)
}

/// The cameras `views` (kind and size) start with when their orthographic views are
/// linked, as the editor's views and a three-view drawing are: each is [`frame_all`], and
/// every orthographic one shows [`common_scale`] world units per pixel. Since each looks
/// at the box centre, views that share an axis (front and top share X, front and side
/// share Y, top and side share Z) show it at the same place along that axis: a view laid
/// out beside or below another lines up with it.
pub fn frame_all_linked(views: &[(ViewKind, DVec2)], bounds: DAabb) -> Vec<Camera> {
    let scale = common_scale(views, bounds);
    views
        .iter()
        .map(|&(kind, size)| {
            let mut camera = frame_all(kind, bounds, size.x as u32, size.y as u32);
            if let (Some(scale), Projection::Orthographic { height, .. }) =
                (scale, &mut camera.projection)
            {
                *height = scale * size.y.max(1.0);
            }
            camera
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linked_views_share_one_scale_and_line_up() {
        let bounds = DAabb::new(DVec3::new(-1.0, 0.0, -3.0), DVec3::new(5.0, 2.0, 1.0));
        let size = DVec2::new(640.0, 480.0);
        let views: Vec<(ViewKind, DVec2)> = LAYOUT_2X2.iter().map(|&k| (k, size)).collect();
        let cameras = frame_all_linked(&views, bounds);
        let viewport = Viewport::full(size.x, size.y);
        let scales: Vec<f64> = cameras
            .iter()
            .filter_map(|c| match c.projection {
                Projection::Orthographic { height, .. } => Some(height / size.y),
                Projection::Perspective { .. } => None,
            })
            .collect();
        assert_eq!(scales.len(), 3);
        assert!(scales.iter().all(|&s| s == scales[0]), "{scales:?}");
        assert_eq!(Some(scales[0]), common_scale(&views, bounds));
        // The widest view alone sets the scale: no view crops the box.
        for (camera, (kind, _)) in cameras.iter().zip(&views) {
            for corner in bounds.corners() {
                let p = camera.project_to_pixel(corner, &viewport).unwrap();
                assert!(
                    p.x >= 0.0 && p.x <= size.x && p.y >= 0.0 && p.y <= size.y,
                    "{kind}: {corner} at {p}"
                );
            }
        }
        // A point lies at the same column in front and top, at the same row in front
        // and side.
        let [front, side, top, _] = [0, 1, 2, 3].map(|i| cameras[i]);
        for point in [DVec3::new(4.0, 1.5, -2.0), DVec3::new(-0.5, 0.25, 0.5)] {
            let f = front.project_to_pixel(point, &viewport).unwrap();
            let t = top.project_to_pixel(point, &viewport).unwrap();
            let s = side.project_to_pixel(point, &viewport).unwrap();
            assert!((f.x - t.x).abs() < 1e-9, "front {f} top {t}");
            assert!((f.y - s.y).abs() < 1e-9, "front {f} side {s}");
        }
        // Framed alone, the views would not share a scale.
        let alone: Vec<f64> = views[..3]
            .iter()
            .map(
                |&(kind, size)| match frame_all(kind, bounds, 640, 480).projection {
                    Projection::Orthographic { height, .. } => height / size.y,
                    Projection::Perspective { .. } => unreachable!(),
                },
            )
            .collect();
        assert!(alone.iter().any(|&s| s != alone[0]), "{alone:?}");
    }
    use glam::DVec2;
    use riss_math::{DepthRange, Viewport};

    const SIZES: [(u32, u32); 5] = [(800, 600), (600, 800), (1000, 100), (100, 1000), (1, 1)];

    fn boxes() -> Vec<DAabb> {
        vec![
            DAabb::new(DVec3::new(-1.0, -2.0, -3.0), DVec3::new(4.0, 0.5, 1.0)),
            DAabb::new(
                DVec3::new(1e5, 1e5 - 1.0, -1e5),
                DVec3::new(1e5 + 2.0, 1e5, -1e5 + 0.5),
            ),
            // Flat boxes: a plane seen face-on and edge-on in some views.
            DAabb::new(DVec3::new(-3.0, 0.0, -1.0), DVec3::new(3.0, 0.0, 1.0)),
            DAabb::new(DVec3::new(0.0, 0.0, -5.0), DVec3::new(0.0, 0.0, 5.0)),
            // A single point and the empty box.
            DAabb::new(DVec3::splat(7.0), DVec3::splat(7.0)),
            DAabb::EMPTY,
        ]
    }

    fn ndc(camera: &Camera, aspect: f64, point: DVec3) -> DVec3 {
        let clip = camera
            .clip_from_world(aspect, DepthRange::ZeroToOne)
            .unwrap()
            * point.extend(1.0);
        clip.truncate() / clip.w
    }

    #[test]
    fn names_parse_case_insensitively_and_round_trip() {
        for view in ViewKind::ALL {
            assert_eq!(view.name().parse::<ViewKind>(), Ok(view));
            assert_eq!(view.name().to_uppercase().parse::<ViewKind>(), Ok(view));
            assert_eq!(view.to_string(), view.name());
        }
        assert_eq!("Persp".parse(), Ok(ViewKind::Perspective));
        assert_eq!("perspective".parse(), Ok(ViewKind::Perspective));
        assert_eq!("RIGHT".parse(), Ok(ViewKind::Side));
        assert_eq!("Grundriss".parse(), Ok(ViewKind::Top));
        assert!("diagonal".parse::<ViewKind>().is_err());
        assert!("".parse::<ViewKind>().is_err());
    }

    #[test]
    fn opposite_views_look_the_other_way() {
        for view in ViewKind::ALL {
            assert_eq!(view.opposite().opposite(), view);
            // The axis views flip; the pictorial and perspective views are their own.
            if view.is_orthographic() && view.opposite() != view {
                assert_eq!(view.opposite().direction(), -view.direction());
            }
        }
    }

    #[test]
    fn every_corner_projects_inside_the_viewport() {
        for view in ViewKind::ALL {
            for bounds in boxes() {
                for (w, h) in SIZES {
                    let camera = frame_all(view, bounds, w, h);
                    let aspect = f64::from(w) / f64::from(h);
                    let framed = framed_box(bounds);
                    for corner in framed.corners() {
                        let p = ndc(&camera, aspect, corner);
                        assert!(
                            p.x.abs() <= 1.0 && p.y.abs() <= 1.0,
                            "{view} {bounds:?} {w}x{h}: corner {corner} at ndc {p}"
                        );
                        assert!(
                            p.z > 0.0 && p.z < 1.0,
                            "{view} {bounds:?} {w}x{h}: corner {corner} depth {}",
                            p.z
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_box_fills_the_view_with_the_margin() {
        // The tighter direction shows the box with exactly 10 % to spare.
        let bounds = DAabb::new(DVec3::new(-1.0, -2.0, -3.0), DVec3::new(4.0, 0.5, 1.0));
        for view in ViewKind::ALL.into_iter().filter(|v| v.is_orthographic()) {
            for (w, h) in SIZES {
                let camera = frame_all(view, bounds, w, h);
                let aspect = f64::from(w) / f64::from(h);
                let max = bounds
                    .corners()
                    .into_iter()
                    .map(|c| ndc(&camera, aspect, c))
                    .fold(0.0_f64, |m, p| m.max(p.x.abs()).max(p.y.abs()));
                assert!(
                    (max - 1.0 / FRAME_MARGIN).abs() < 1e-9,
                    "{view} {w}x{h}: {max}"
                );
            }
        }
    }

    #[test]
    fn ortho_screen_axes_follow_the_conventions() {
        // (view, looks along, world direction that goes right, world direction that goes up)
        let table = [
            (ViewKind::Top, DVec3::NEG_Y, DVec3::X, DVec3::NEG_Z),
            (ViewKind::Bottom, DVec3::Y, DVec3::X, DVec3::Z),
            (ViewKind::Front, DVec3::NEG_Z, DVec3::X, DVec3::Y),
            (ViewKind::Back, DVec3::Z, DVec3::NEG_X, DVec3::Y),
            (ViewKind::Side, DVec3::NEG_X, DVec3::NEG_Z, DVec3::Y),
            (ViewKind::OppositeSide, DVec3::X, DVec3::Z, DVec3::Y),
        ];
        let bounds = DAabb::new(DVec3::splat(-1.0), DVec3::splat(1.0));
        for (view, along, right, up) in table {
            assert_eq!(view.direction(), along, "{view}");
            assert!(view.screen_right().abs_diff_eq(right, 1e-15), "{view}");
            assert!(view.screen_up().abs_diff_eq(up, 1e-15), "{view}");
            let camera = frame_all(view, bounds, 640, 480);
            assert!(camera.is_orthographic());
            assert!(camera.forward().unwrap().abs_diff_eq(along, 1e-15));
            // Project the centre moved along each axis: right goes to +x, up to +y, and
            // the point further along the view direction gets a larger depth.
            let aspect = 640.0 / 480.0;
            let origin = ndc(&camera, aspect, DVec3::ZERO);
            let to_right = ndc(&camera, aspect, 0.5 * right) - origin;
            let to_up = ndc(&camera, aspect, 0.5 * up) - origin;
            let deeper = ndc(&camera, aspect, 0.5 * along) - origin;
            assert!(
                to_right.x > 0.0 && to_right.y.abs() < 1e-12 && to_right.z.abs() < 1e-12,
                "{view}"
            );
            assert!(
                to_up.y > 0.0 && to_up.x.abs() < 1e-12 && to_up.z.abs() < 1e-12,
                "{view}"
            );
            assert!(
                deeper.z > 0.0 && deeper.x.abs() < 1e-12 && deeper.y.abs() < 1e-12,
                "{view}"
            );
        }
    }

    #[test]
    fn view_from_world_uses_the_given_up_for_every_axis_view() {
        // look_at must not need its fallback: the given up is never parallel to the view.
        for view in ViewKind::ALL {
            let camera = frame_all(view, DAabb::EMPTY, 100, 100);
            riss_math::look_at(camera.eye, camera.center, camera.up).unwrap();
        }
    }

    #[test]
    fn centre_pick_ray_starts_outside_the_box() {
        for view in ViewKind::ALL {
            for bounds in boxes() {
                for (w, h) in SIZES {
                    let camera = frame_all(view, bounds, w, h);
                    let viewport = Viewport::full(f64::from(w), f64::from(h));
                    let centre = DVec2::new(f64::from(w) * 0.5, f64::from(h) * 0.5);
                    let ray = camera.pick_ray(&viewport, centre).unwrap();
                    let framed = framed_box(bounds);
                    assert!(!framed.contains_point(ray.origin()), "{view} {bounds:?}");
                    // The centre ray passes through the box centre.
                    let to_centre = framed.center() - ray.origin();
                    let t = to_centre.dot(ray.direction());
                    let scale = framed.center().abs().max_element().max(1.0);
                    assert!(t > 0.0);
                    assert!(ray.at(t).distance(framed.center()) < 1e-9 * scale, "{view}");
                    // It enters the box after its origin (the box grown by the rounding
                    // of unprojection, for boxes that are a point or a plane).
                    let slack = DVec3::splat(1e-12 * scale);
                    let grown = DAabb::new(framed.min - slack, framed.max + slack);
                    let hit = grown
                        .intersect_ray(&ray, f64::INFINITY)
                        .unwrap_or_else(|| panic!("{view} {bounds:?} {w}x{h}: {ray:?} misses"));
                    assert!(hit.t_enter > 0.0, "{view} {bounds:?}");
                }
            }
        }
    }

    #[test]
    fn perspective_sees_the_bounding_sphere_with_margin() {
        let bounds = DAabb::new(DVec3::new(-1.0, -2.0, -3.0), DVec3::new(4.0, 0.5, 1.0));
        for (w, h) in SIZES {
            let camera = frame_all(ViewKind::Perspective, bounds, w, h);
            let Projection::Perspective { fovy, near, far } = camera.projection else {
                panic!("perspective expected");
            };
            assert_eq!(fovy, PERSPECTIVE_FOVY);
            let radius = bounds.size().length() * 0.5;
            let distance = camera.eye.distance(bounds.center());
            assert!(near > 0.0 && near < distance - radius);
            assert!(far > distance + radius);
            let aspect = f64::from(w) / f64::from(h);
            let half_x = ((fovy * 0.5).tan() * aspect).atan();
            let half = (fovy * 0.5).min(half_x);
            assert!((radius / distance - half.sin() / FRAME_MARGIN).abs() < 1e-12);
            // The eye is above, right and in front of the centre.
            let offset = camera.eye - bounds.center();
            assert!(offset.x > 0.0 && offset.y > 0.0 && offset.z > 0.0);
            assert!(
                offset
                    .normalize()
                    .abs_diff_eq(DVec3::new(1.0, 0.8, 1.3).normalize(), 1e-12)
            );
        }
    }

    #[test]
    fn an_empty_box_frames_the_unit_cube() {
        for view in ViewKind::ALL {
            let empty = frame_all(view, DAabb::EMPTY, 300, 200);
            let cube = frame_all(
                view,
                DAabb::new(DVec3::splat(-0.5), DVec3::splat(0.5)),
                300,
                200,
            );
            assert_eq!(empty, cube);
            assert_eq!(empty.center, DVec3::ZERO);
        }
    }
}
