//! The views a drawing shows: the six principal views, the axonometric ones and the
//! oblique ones, each a [`ParallelProjection`] of riss-math, and perspective views, a
//! [`CentralProjection`].

use std::fmt;
use std::str::FromStr;

use glam::DVec3;
use riss_math::{CentralProjection, ParallelProjection};
use riss_scene::Scene;

use crate::lines::{SectionPlane, Viewer};

/// Where a perspective view without a camera of its own looks from, as the editor's
/// perspective pane: above, right and in front of the scene.
pub const PERSPECTIVE_FROM: DVec3 = DVec3::new(1.0, 0.8, 1.3);

/// The vertical field of view (degrees) a perspective view without a camera of its own
/// frames the scene in, as the editor's perspective pane.
pub const PERSPECTIVE_FOVY_DEGREES: f64 = 45.0;

/// One view of a drawing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DrawingView {
    /// Aufriss: looking along -Z, +Y up.
    Front,
    /// Looking along +Z.
    Back,
    /// Grundriss: looking down -Y, -Z up on the sheet.
    Top,
    /// Looking up +Y, +Z up on the sheet.
    Bottom,
    /// Kreuzriss from the right: looking along -X (the editor's Side view).
    Right,
    /// From the left: looking along +X.
    Left,
    /// Isometric.
    Isometric,
    /// Dimetric (ISO 5456-3).
    Dimetric,
    /// Trimetric (azimuth 30, elevation 20 degrees).
    Trimetric,
    /// Cavalier oblique: receding axis at full length, at this many degrees.
    Cavalier(f64),
    /// Cabinet oblique: receding axis at half length, at this many degrees.
    Cabinet(f64),
    /// Perspective from a camera, or (`None`) from [`PERSPECTIVE_FROM`], framing the
    /// scene's shown geometry in [`PERSPECTIVE_FOVY_DEGREES`] like the editor's
    /// perspective pane. Not to scale: what lies in the plane through the camera's target
    /// is drawn at the sheet's scale, nearer things larger, farther ones smaller.
    Perspective(Option<CentralProjection>),
}

/// How a view maps world space to view space (x, y on the sheet, z the depth away from
/// the viewer), parallel or central.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ViewProjection {
    /// Orthographic or oblique: projectors all parallel.
    Parallel(ParallelProjection),
    /// Perspective: projectors through the eye.
    Central(CentralProjection),
}

impl ViewProjection {
    /// A world point in view space.
    pub fn project(&self, world: DVec3) -> DVec3 {
        match self {
            ViewProjection::Parallel(p) => p.project(world),
            ViewProjection::Central(p) => p.project(world),
        }
    }

    /// The world point of a view-space point.
    pub fn unproject(&self, view: DVec3) -> DVec3 {
        match self {
            ViewProjection::Parallel(p) => p.unproject(view),
            ViewProjection::Central(p) => p.unproject(view),
        }
    }

    /// Where the viewer is, for telling the faces turned towards it.
    pub fn viewer(&self) -> Viewer {
        match self {
            ViewProjection::Parallel(p) => Viewer::Direction(p.projector()),
            ViewProjection::Central(p) => Viewer::Eye(p.eye()),
        }
    }

    /// The view axis (unit, away from the viewer): what section planes are perpendicular
    /// to.
    pub fn axis(&self) -> DVec3 {
        match self {
            ViewProjection::Parallel(p) => p.projector(),
            ViewProjection::Central(p) => p.forward(),
        }
    }

    /// The projector through world point `p` (unit, away from the viewer).
    pub fn projector_at(&self, p: DVec3) -> DVec3 {
        match self {
            ViewProjection::Parallel(projection) => projection.projector(),
            ViewProjection::Central(projection) => (p - projection.eye()).normalize_or_zero(),
        }
    }

    /// The plane that cuts away what lies too near the eye (or behind it): a perspective
    /// view's near plane.
    pub fn near_clip(&self) -> Option<SectionPlane> {
        match self {
            ViewProjection::Parallel(_) => None,
            ViewProjection::Central(p) => Some(SectionPlane {
                point: p.eye() + p.forward() * p.near(),
                normal: p.forward(),
            }),
        }
    }

    /// The parameter along world segment `a`-`b` of the point drawn at parameter `t` along
    /// its projection: `t` itself for parallel projections; for central ones the
    /// perspective division undone (so that the world point lies exactly on the segment).
    pub fn world_parameter(&self, a: DVec3, b: DVec3, t: f64) -> f64 {
        match self {
            ViewProjection::Parallel(_) => t,
            ViewProjection::Central(p) => {
                let (wa, wb) = (p.distance(a), p.distance(b));
                t * wa / ((1.0 - t) * wb + t * wa)
            }
        }
    }
}

impl DrawingView {
    /// The projection of the view of `scene` (which frames perspective views without a
    /// camera of their own).
    pub fn projection(self, scene: &Scene) -> ViewProjection {
        match self {
            DrawingView::Perspective(camera) => {
                ViewProjection::Central(camera.unwrap_or_else(|| {
                    CentralProjection::framing(
                        scene.visible_world_aabb(),
                        PERSPECTIVE_FROM,
                        PERSPECTIVE_FOVY_DEGREES.to_radians(),
                    )
                    .expect("the default perspective direction and field of view are valid")
                }))
            }
            parallel => ViewProjection::Parallel(
                parallel
                    .parallel()
                    .expect("every view but perspective is parallel"),
            ),
        }
    }

    /// The parallel projection of the view; `None` for perspective views.
    pub fn parallel(self) -> Option<ParallelProjection> {
        let ortho = |direction: DVec3, up: DVec3| {
            ParallelProjection::orthographic(direction, up).expect("principal views are valid")
        };
        Some(match self {
            DrawingView::Front => ortho(DVec3::NEG_Z, DVec3::Y),
            DrawingView::Back => ortho(DVec3::Z, DVec3::Y),
            DrawingView::Top => ortho(DVec3::NEG_Y, DVec3::NEG_Z),
            DrawingView::Bottom => ortho(DVec3::Y, DVec3::Z),
            DrawingView::Right => ortho(DVec3::NEG_X, DVec3::Y),
            DrawingView::Left => ortho(DVec3::X, DVec3::Y),
            DrawingView::Isometric => ParallelProjection::isometric(),
            DrawingView::Dimetric => ParallelProjection::dimetric(),
            DrawingView::Trimetric => ParallelProjection::trimetric(),
            DrawingView::Cavalier(angle) => {
                ParallelProjection::oblique(1.0, angle).expect("a finite angle")
            }
            DrawingView::Cabinet(angle) => {
                ParallelProjection::oblique(0.5, angle).expect("a finite angle")
            }
            DrawingView::Perspective(_) => return None,
        })
    }

    /// The view's name as the command line and the drawing's ids spell it.
    pub fn name(self) -> &'static str {
        match self {
            DrawingView::Front => "front",
            DrawingView::Back => "back",
            DrawingView::Top => "top",
            DrawingView::Bottom => "bottom",
            DrawingView::Right => "right",
            DrawingView::Left => "left",
            DrawingView::Isometric => "iso",
            DrawingView::Dimetric => "dimetric",
            DrawingView::Trimetric => "trimetric",
            DrawingView::Cavalier(_) => "cavalier",
            DrawingView::Cabinet(_) => "cabinet",
            DrawingView::Perspective(_) => "perspective",
        }
    }

    /// The view's title on the sheet.
    pub fn title(self) -> &'static str {
        match self {
            DrawingView::Front => "Front (Aufriss)",
            DrawingView::Back => "Back",
            DrawingView::Top => "Top (Grundriss)",
            DrawingView::Bottom => "Bottom",
            DrawingView::Right => "Right (Kreuzriss)",
            DrawingView::Left => "Left (Kreuzriss)",
            DrawingView::Isometric => "Isometric",
            DrawingView::Dimetric => "Dimetric",
            DrawingView::Trimetric => "Trimetric",
            DrawingView::Cavalier(_) => "Cavalier",
            DrawingView::Cabinet(_) => "Cabinet",
            DrawingView::Perspective(_) => "Perspective",
        }
    }

    /// Whether the view is true to scale along the sheet's axes (principal views).
    pub fn is_principal(self) -> bool {
        matches!(
            self,
            DrawingView::Front
                | DrawingView::Back
                | DrawingView::Top
                | DrawingView::Bottom
                | DrawingView::Right
                | DrawingView::Left
        )
    }
}

impl fmt::Display for DrawingView {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A view name [`DrawingView::from_str`] does not know.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown view {0:?} (expected front, back, top, bottom, side or right, left, iso, dimetric, \
     trimetric, cavalier, cabinet or perspective)"
)]
pub struct UnknownView(pub String);

impl FromStr for DrawingView {
    type Err = UnknownView;

    /// Names as [`DrawingView::name`] gives them, and `side` for the right view,
    /// `isometric` for iso, `persp` for perspective (framing the scene); oblique views at
    /// 45 degrees.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s.trim().to_ascii_lowercase().as_str() {
            "front" => DrawingView::Front,
            "back" => DrawingView::Back,
            "top" => DrawingView::Top,
            "bottom" => DrawingView::Bottom,
            "right" | "side" => DrawingView::Right,
            "left" => DrawingView::Left,
            "iso" | "isometric" => DrawingView::Isometric,
            "dimetric" => DrawingView::Dimetric,
            "trimetric" => DrawingView::Trimetric,
            "cavalier" => DrawingView::Cavalier(45.0),
            "cabinet" => DrawingView::Cabinet(45.0),
            "perspective" | "persp" => DrawingView::Perspective(None),
            _ => return Err(UnknownView(s.to_owned())),
        })
    }
}
