//! riss-drawing: three-view drawings of riss scenes that one can measure from.
//!
//! - [`DrawingView`]: the six principal views, isometric, dimetric and trimetric, cavalier
//!   and cabinet, each a [`riss_math::ParallelProjection`].
//! - [`draw_view`]: the lines of a view ([`lines`]: silhouettes, creases, boundary and
//!   section lines, vertices welded by exact position), split exactly into visible and
//!   hidden pieces wherever a line crosses a projected triangle edge or pierces a triangle,
//!   occluders found through a BVH over the projected triangles ([`riss_scene::BoxTree`]);
//!   coincident pieces once, short ones taken into their neighbours, chained into
//!   [`Polyline`]s.
//! - [`make_sheet`]: the views at one true scale (1 model unit = 1 mm at 1:1) on an ISO A
//!   sheet, the three Risse aligned in first- or third-angle arrangement, a title block.
//! - Writers: [`to_svg`], [`to_pdf`] (vector, one page of the sheet's size), [`to_dxf`]
//!   (model units, layers VISIBLE and HIDDEN), and [`pieces_json`] (every piece with its
//!   sheet and world points, for any tool to check a drawing).

mod decor;
mod draw;
mod dxf_out;
mod hidden;
mod json;
pub mod lines;
mod pdf;
mod sheet;
mod svg;
mod view;

pub use decor::{Circle, Decor, Text};
pub use draw::{DrawingOptions, Polyline, ViewLines, draw_view, draw_view_cached};
pub use dxf_out::to_dxf;
pub use json::{PieceJson, pieces_json};
pub use pdf::to_pdf;
pub use sheet::{
    MARGIN, PlacedView, ProjectionMethod, Scale, Sheet, SheetOptions, TITLE_HEIGHT, TITLE_WIDTH,
    VIEW_TITLE_HEIGHT, ViewSet, make_sheet, title_width,
};
pub use svg::{HIDDEN_DASH, HIDDEN_WIDTH, VISIBLE_WIDTH, to_svg};
pub use view::{
    DrawingView, PERSPECTIVE_FOVY_DEGREES, PERSPECTIVE_FROM, UnknownView, ViewProjection,
};
