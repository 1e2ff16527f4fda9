//! The views a drawing shows: the six principal views, the axonometric ones and the
//! oblique ones, each a [`ParallelProjection`] of riss-math.

use std::fmt;
use std::str::FromStr;

use glam::DVec3;
use riss_math::ParallelProjection;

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
}

impl DrawingView {
    /// The projection of the view.
    pub fn projection(self) -> ParallelProjection {
        let ortho = |direction: DVec3, up: DVec3| {
            ParallelProjection::orthographic(direction, up).expect("principal views are valid")
        };
        match self {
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
        }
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
     trimetric, cavalier or cabinet)"
)]
pub struct UnknownView(pub String);

impl FromStr for DrawingView {
    type Err = UnknownView;

    /// Names as [`DrawingView::name`] gives them, and `side` for the right view,
    /// `isometric` for iso; oblique views at 45 degrees.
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
            _ => return Err(UnknownView(s.to_owned())),
        })
    }
}
