//! A sheet: views laid out at one true scale (1 model unit = 1 mm at 1:1), the three Risse
//! in first-angle (ISO E) or third-angle (ISO A) arrangement, aligned, with a title block.

use std::fmt;
use std::str::FromStr;

use glam::DVec2;
use riss_scene::Scene;

use crate::draw::{DrawingOptions, Polyline, ViewLines, draw_view_with};
use crate::lines::{EdgeCache, KeepEdges};
use crate::view::DrawingView;

/// How the three Risse are arranged (ISO 5456-2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ProjectionMethod {
    /// First angle (ISO method E, Europe): the top view below the front view, the view from
    /// the left to its right.
    #[default]
    FirstAngle,
    /// Third angle (ISO method A, America): the top view above the front view, the view
    /// from the right to its right.
    ThirdAngle,
}

impl ProjectionMethod {
    /// `first` or `third`.
    pub fn name(self) -> &'static str {
        match self {
            ProjectionMethod::FirstAngle => "first",
            ProjectionMethod::ThirdAngle => "third",
        }
    }
}

impl FromStr for ProjectionMethod {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "first" | "e" | "iso-e" | "first-angle" => Ok(ProjectionMethod::FirstAngle),
            "third" | "a" | "iso-a" | "third-angle" => Ok(ProjectionMethod::ThirdAngle),
            _ => Err(format!(
                "unknown projection {s:?} (expected first or third)"
            )),
        }
    }
}

/// A drawing scale: `sheet` mm on the sheet for `model` model units (1:2 draws 2 units as
/// 1 mm; 5:1 draws 1 unit as 5 mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    /// The sheet side.
    pub sheet: f64,
    /// The model side.
    pub model: f64,
}

impl Scale {
    /// Millimetres on the sheet per model unit.
    pub fn factor(&self) -> f64 {
        self.sheet / self.model
    }
}

impl fmt::Display for Scale {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.sheet, self.model)
    }
}

impl FromStr for Scale {
    type Err = String;

    /// `1:N`, `N:1` or `A:B`, both sides positive and finite.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let refuse = || format!("scale {s:?} is not A:B with positive, finite A and B (1:2, 5:1)");
        let (a, b) = s.split_once(':').ok_or_else(refuse)?;
        let (sheet, model): (f64, f64) = (
            a.trim().parse().map_err(|_| refuse())?,
            b.trim().parse().map_err(|_| refuse())?,
        );
        if !(sheet.is_finite() && model.is_finite() && sheet > 0.0 && model > 0.0) {
            return Err(refuse());
        }
        Ok(Scale { sheet, model })
    }
}

/// The ISO 5455 scales tried, largest first, when none is given: enlargements from
/// 5,000,000:1 down (the 1-2-5 series, for tiny parts in large units, such as a model in
/// metres) and reductions down to 1:5,000,000,000.
fn standard_scales() -> Vec<Scale> {
    let mut out = Vec::new();
    let mut decade = 1e6;
    while decade >= 1.0 {
        for n in [5.0, 2.0, 1.0] {
            if n * decade > 1.0 {
                out.push(Scale {
                    sheet: n * decade,
                    model: 1.0,
                });
            }
        }
        decade /= 10.0;
    }
    let mut decade = 1.0;
    for _ in 0..9 {
        for n in [1.0, 2.0, 5.0] {
            out.push(Scale {
                sheet: 1.0,
                model: n * decade,
            });
        }
        decade *= 10.0;
    }
    out
}

/// ISO 216 A sizes, landscape (mm), smallest first.
const A_SIZES: [(&str, f64, f64); 5] = [
    ("A4", 297.0, 210.0),
    ("A3", 420.0, 297.0),
    ("A2", 594.0, 420.0),
    ("A1", 841.0, 594.0),
    ("A0", 1189.0, 841.0),
];

/// The sheet's border and the title block's size (mm).
pub const MARGIN: f64 = 10.0;
/// Title block width (mm).
pub const TITLE_WIDTH: f64 = 120.0;
/// Title block height (mm).
pub const TITLE_HEIGHT: f64 = 30.0;

/// Which views a sheet shows.
#[derive(Debug, Clone, PartialEq)]
pub enum ViewSet {
    /// Front, top and the side view of the projection method, aligned.
    ThreeViews,
    /// The three views aligned as [`ViewSet::ThreeViews`] lays them out, and these views
    /// in a row beside the top view, in the quadrant the three leave free (where a
    /// drawing's pictorial view goes).
    ThreeViewsWith(Vec<DrawingView>),
    /// These views in a row (a single pictorial view, say).
    Views(Vec<DrawingView>),
}

/// What a sheet holds besides the lines.
#[derive(Debug, Clone, PartialEq)]
pub struct SheetOptions {
    /// The views.
    pub views: ViewSet,
    /// First or third angle (for the three views' arrangement, and the title block's
    /// symbol).
    pub method: ProjectionMethod,
    /// The scale; `None`: the largest ISO 5455 scale at which the views fit an A3 sheet.
    pub scale: Option<Scale>,
    /// The title (the scene's name).
    pub title: String,
    /// Lines: crease angle, hidden lines, section.
    pub drawing: DrawingOptions,
}

impl Default for SheetOptions {
    fn default() -> Self {
        Self {
            views: ViewSet::ThreeViews,
            method: ProjectionMethod::FirstAngle,
            scale: None,
            title: String::new(),
            drawing: DrawingOptions::default(),
        }
    }
}

/// A view on the sheet: its lines and where they go.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedView {
    /// The lines, in view units.
    pub lines: ViewLines,
    /// Sheet position (mm) of the view's origin: sheet = view * scale + offset.
    pub offset: DVec2,
    /// Millimetres per view unit.
    pub factor: f64,
}

impl PlacedView {
    /// A view point on the sheet (mm, y up).
    pub fn to_sheet(&self, p: DVec2) -> DVec2 {
        p * self.factor + self.offset
    }

    /// The view's frame ([`crate::ViewLines::bounds`]) on the sheet: min and max corners.
    pub fn frame(&self) -> [DVec2; 2] {
        [
            self.to_sheet(self.lines.bounds[0]),
            self.to_sheet(self.lines.bounds[1]),
        ]
    }

    /// A polyline's points on the sheet.
    pub fn sheet_points<'a>(
        &'a self,
        polyline: &Polyline<'a>,
    ) -> impl ExactSizeIterator<Item = DVec2> + use<'a> {
        polyline.points().map(|p| self.to_sheet(p))
    }
}

/// A finished sheet, ready for SVG, PDF or DXF.
#[derive(Debug, Clone, PartialEq)]
pub struct Sheet {
    /// Width (mm).
    pub width: f64,
    /// Height (mm).
    pub height: f64,
    /// `A3` and so on, or `custom`.
    pub size_name: &'static str,
    /// The scale.
    pub scale: Scale,
    /// The arrangement (and the title block's symbol).
    pub method: ProjectionMethod,
    /// The views.
    pub views: Vec<PlacedView>,
    /// The title.
    pub title: String,
}

impl Sheet {
    /// The title block's lower left corner and size (mm).
    pub fn title_block(&self) -> (DVec2, DVec2) {
        (
            DVec2::new(self.width - MARGIN - TITLE_WIDTH, MARGIN),
            DVec2::new(TITLE_WIDTH, TITLE_HEIGHT),
        )
    }
}

/// The views of a [`ViewSet`] in layout order, with the side view the method asks for.
fn views_of(set: &ViewSet, method: ProjectionMethod) -> Vec<DrawingView> {
    let side = match method {
        ProjectionMethod::FirstAngle => DrawingView::Left,
        ProjectionMethod::ThirdAngle => DrawingView::Right,
    };
    let three = [DrawingView::Front, DrawingView::Top, side];
    match set {
        ViewSet::ThreeViews => three.to_vec(),
        ViewSet::ThreeViewsWith(more) => three.iter().chain(more).copied().collect(),
        ViewSet::Views(list) => list.clone(),
    }
}

/// Height (mm) of a view's title, written 3 mm above its frame's top left corner.
pub const VIEW_TITLE_HEIGHT: f64 = 3.5;

/// The width (mm) a view's title may take on the sheet: the sans-serif faces the writers
/// use average about 0.55 of their height per character; 0.6 errs wide.
pub fn title_width(view: DrawingView) -> f64 {
    view.title().chars().count() as f64 * 0.6 * VIEW_TITLE_HEIGHT
}

/// View offsets (mm) for a factor, in a frame whose content starts at the origin; and the
/// content's size. A view narrower than its title is given the title's width, so that the
/// next view (and its title) starts clear of it.
fn layout(
    set: &ViewSet,
    method: ProjectionMethod,
    views: &[ViewLines],
    factor: f64,
    gap: f64,
) -> (Vec<DVec2>, DVec2) {
    let size = |v: &ViewLines| (v.bounds[1] - v.bounds[0]) * factor;
    let width = |v: &ViewLines| size(v).x.max(title_width(v.view));
    // Front, top and side: the top shares the front's X, above or below it; the side
    // shares its heights, to its right.
    let three = || {
        let (front, top, side) = (&views[0], &views[1], &views[2]);
        let front_offset = -front.bounds[0] * factor;
        let top_y = match method {
            ProjectionMethod::FirstAngle => -gap - top.bounds[1].y * factor,
            ProjectionMethod::ThirdAngle => size(front).y + gap - top.bounds[0].y * factor,
        };
        let top_offset = DVec2::new(front_offset.x, top_y);
        let side_offset = DVec2::new(
            width(front) + gap - side.bounds[0].x * factor,
            front_offset.y,
        );
        vec![front_offset, top_offset, side_offset]
    };
    let mut offsets: Vec<DVec2> = match set {
        ViewSet::ThreeViews => three(),
        ViewSet::ThreeViewsWith(_) => {
            let mut offsets = three();
            let (top, side) = (&views[1], &views[2]);
            // The free quadrant: from the side view's left edge on, level with the top
            // view: hanging from its top edge below the front (first angle), standing on
            // its bottom edge above it (third angle).
            let mut x = offsets[2].x + side.bounds[0].x * factor;
            for v in &views[3..] {
                let y = match method {
                    ProjectionMethod::FirstAngle => {
                        offsets[1].y + top.bounds[1].y * factor - v.bounds[1].y * factor
                    }
                    ProjectionMethod::ThirdAngle => {
                        offsets[1].y + top.bounds[0].y * factor - v.bounds[0].y * factor
                    }
                };
                offsets.push(DVec2::new(x - v.bounds[0].x * factor, y));
                x += width(v) + gap;
            }
            offsets
        }
        ViewSet::Views(_) => {
            let mut x = 0.0;
            views
                .iter()
                .map(|v| {
                    let offset = DVec2::new(x - v.bounds[0].x * factor, -v.bounds[0].y * factor);
                    x += width(v) + gap;
                    offset
                })
                .collect()
        }
    };
    let mut lo = DVec2::INFINITY;
    let mut hi = DVec2::NEG_INFINITY;
    for (v, o) in views.iter().zip(&offsets) {
        lo = lo.min(v.bounds[0] * factor + *o);
        hi = hi.max(v.bounds[1] * factor + *o);
        hi.x = hi.x.max(v.bounds[0].x * factor + o.x + title_width(v.view));
    }
    if !lo.is_finite() {
        return (offsets, DVec2::ZERO);
    }
    for o in &mut offsets {
        *o -= lo;
    }
    (offsets, hi - lo)
}

/// Draws the views of `options` and lays them out on a sheet.
pub fn make_sheet(scene: &Scene, options: &SheetOptions) -> Sheet {
    let kinds = views_of(&options.views, options.method);
    let mut edges = EdgeCache::new();
    let lines: Vec<ViewLines> = kinds
        .iter()
        .enumerate()
        .map(|(k, &view)| {
            let keep = if k + 1 < kinds.len() {
                KeepEdges::Yes
            } else {
                KeepEdges::No
            };
            draw_view_with(scene, view, &options.drawing, &mut edges, keep)
        })
        .collect();
    let gap_for = |content: DVec2| (0.08 * content.max_element()).clamp(10.0, 40.0);
    // The room for the views: inside the border, above the title block, with 6 mm more on
    // top for the view titles.
    let free = |w: f64, h: f64| {
        DVec2::new(
            w - 2.0 * MARGIN - 10.0,
            h - 2.0 * MARGIN - TITLE_HEIGHT - 16.0,
        )
    };
    // With nothing to fit (an empty scene, or only a point), every scale fits: 1:1 then,
    // not the largest enlargement.
    let nothing_to_fit = lines.iter().all(|l| {
        let extent = l.bounds[1] - l.bounds[0];
        !(extent.max_element() > 0.0 && extent.is_finite())
    });
    let one_to_one = Scale {
        sheet: 1.0,
        model: 1.0,
    };
    let scale = options.scale.unwrap_or_else(|| {
        if nothing_to_fit {
            return one_to_one;
        }
        let room = free(A_SIZES[1].1, A_SIZES[1].2);
        standard_scales()
            .into_iter()
            .find(|s| {
                let (_, unscaled) = layout(&options.views, options.method, &lines, s.factor(), 0.0);
                let content = unscaled + DVec2::splat(2.0 * gap_for(unscaled));
                content.x <= room.x && content.y <= room.y
            })
            .unwrap_or(one_to_one)
    });
    let factor = scale.factor();
    let (_, unscaled) = layout(&options.views, options.method, &lines, factor, 0.0);
    let gap = gap_for(unscaled);
    let (offsets, content) = layout(&options.views, options.method, &lines, factor, gap);
    let (size_name, width, height) = A_SIZES
        .iter()
        .find(|(_, w, h)| {
            let room = free(*w, *h);
            content.x <= room.x && content.y <= room.y
        })
        .copied()
        .unwrap_or((
            "custom",
            (content.x + 2.0 * MARGIN + 10.0).max(TITLE_WIDTH + 2.0 * MARGIN),
            content.y + 2.0 * MARGIN + TITLE_HEIGHT + 16.0,
        ));
    // Centre the content in the room above the title block.
    let room_origin = DVec2::new(MARGIN + 5.0, MARGIN + TITLE_HEIGHT + 5.0);
    let room = free(width, height);
    let shift = room_origin + (room - content).max(DVec2::ZERO) * 0.5;
    let views = lines
        .into_iter()
        .zip(offsets)
        .map(|(lines, offset)| PlacedView {
            lines,
            offset: offset + shift,
            factor,
        })
        .collect();
    Sheet {
        width,
        height,
        size_name,
        scale,
        method: options.method,
        views,
        title: options.title.clone(),
    }
}
