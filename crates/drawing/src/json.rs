//! Every piece of a drawing as JSON, so that any tool can check it: the view, the class, the
//! node, the points on the sheet (mm, y up) and the world points they are projections of.

use serde::Serialize;

use crate::sheet::Sheet;

/// One polyline of a view.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PieceJson {
    /// The view's name (`front`).
    pub view: &'static str,
    /// `visible` or `hidden`.
    pub class: &'static str,
    /// For hidden pieces, how many faces lie in front (of a closed part only those turned
    /// towards the viewer); 0 for visible ones.
    pub hidden_by: u32,
    /// The node's path.
    pub node: String,
    /// Sheet points (mm).
    pub sheet: Vec<[f64; 2]>,
    /// World points.
    pub world: Vec<[f64; 3]>,
}

/// Every polyline of every view of `sheet`, in drawing order.
pub fn pieces_json(sheet: &Sheet) -> Vec<PieceJson> {
    let mut out = Vec::new();
    for view in &sheet.views {
        for polyline in view.lines.polylines() {
            out.push(PieceJson {
                view: view.lines.view.name(),
                class: if polyline.is_visible() {
                    "visible"
                } else {
                    "hidden"
                },
                hidden_by: polyline.hidden_by,
                node: polyline.path.to_string(),
                sheet: view.sheet_points(&polyline).map(|p| p.to_array()).collect(),
                world: polyline.world().map(|w| w.to_array()).collect(),
            });
        }
    }
    out
}
