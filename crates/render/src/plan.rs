//! The culling plan of a frame: which items each view draws, and the draw record of every
//! drawn item in every view, with `clip_from_local = clip_from_world * world_from_local`
//! composed in f64 before it is cast to f32. CPU only; the records are uploaded by
//! [`crate::uniforms::Uniforms::write`] and drawn by [`crate::encode`].

use glam::{DMat3, DMat4, DVec3};
use riss_math::{Containment, DAabb, DepthRange, Frustum, Plane};

use crate::gpu::{self, DRAW_MIRRORED, DRAW_SELECTED, DrawRecord, NONE, OverlayVertex, ViewRecord};
use crate::uniforms::{ViewMatrices, view_record};
use crate::{DrawList, PixelRect, RenderError, RenderMode, View, overlay};

/// What one view drew in the last frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ViewStats {
    /// Items drawn.
    pub drawn_items: usize,
    /// Items skipped: outside the frustum, or wholly on the removed side of the section.
    pub culled_items: usize,
    /// Triangles submitted.
    pub triangles: u64,
}

/// What the views of the last frame drew, in view order.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct RenderStats {
    /// Per view.
    pub views: Vec<ViewStats>,
}

/// One draw of one item in one view.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct PlannedDraw {
    /// The index of its draw record.
    pub record: u32,
    /// The index of the item in the draw list.
    pub item: usize,
}

/// The draws of one view.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct PlannedView {
    pub rect: PixelRect,
    pub mode: RenderMode,
    /// Whether the grid pass runs (the grid or the axes are on).
    pub grid: bool,
    pub draws: Vec<PlannedDraw>,
    /// The view's vertices in [`Plan::overlay`].
    pub overlay: std::ops::Range<u32>,
}

/// Everything a frame draws, before any of it reaches the GPU.
pub(crate) struct Plan {
    /// Per view, in view order.
    pub views: Vec<PlannedView>,
    pub stats: RenderStats,
    /// One per view, in view order.
    pub view_records: Vec<ViewRecord>,
    /// One per drawn item and view; [`PlannedDraw::record`] indexes it.
    pub draw_records: Vec<DrawRecord>,
    /// The selected-triangle bit sets of every item, once each, shared by the views.
    pub selection_words: Vec<u32>,
    /// Overlay vertices of every view, in target pixels.
    pub overlay: Vec<OverlayVertex>,
}

/// Culls `list` against every view, composes the f64 matrices and builds every record of
/// a frame into a `width` x `height` target. Errors for a view whose rectangle is empty
/// or leaves the target, or whose camera has no valid matrices.
pub(crate) fn plan(
    width: u32,
    height: u32,
    list: &DrawList,
    views: &[View],
) -> Result<Plan, RenderError> {
    let mut selection_words: Vec<u32> = Vec::new();
    let selection: Vec<(u32, u32)> = list
        .items
        .iter()
        .map(|item| match &item.selected_triangles {
            Some(bits) if !bits.is_empty() => {
                let offset = selection_words.len() as u32;
                selection_words.extend_from_slice(bits.words());
                (offset, bits.words().len() as u32)
            }
            _ => (NONE, 0),
        })
        .collect();
    let mut view_records = Vec::with_capacity(views.len());
    let mut draw_records = Vec::new();
    let mut overlay = Vec::new();
    let mut planned = Vec::with_capacity(views.len());
    let mut stats = RenderStats::default();
    for (index, view) in views.iter().enumerate() {
        let r = view.rect;
        if r.width == 0
            || r.height == 0
            || u64::from(r.x) + u64::from(r.width) > u64::from(width)
            || u64::from(r.y) + u64::from(r.height) > u64::from(height)
        {
            return Err(RenderError::InvalidView {
                index,
                message: format!(
                    "rectangle {}x{} at ({}, {}) is empty or outside the {}x{} target",
                    r.width, r.height, r.x, r.y, width, height
                ),
            });
        }
        let matrices =
            ViewMatrices::new(view).map_err(|source| RenderError::Camera { index, source })?;
        let view_record = view_record(view, &matrices);
        view_records.push(view_record);
        let frustum =
            Frustum::from_clip_from_world(&matrices.clip_from_world, DepthRange::ZeroToOne).ok();
        let mut view_stats = ViewStats::default();
        let mut draws = Vec::new();
        for (item_index, item) in list.items.iter().enumerate() {
            let count = item.mesh.triangle_count();
            if count == 0 {
                continue;
            }
            let culled = frustum
                .as_ref()
                .is_some_and(|f| f.classify_aabb(&item.world_aabb) == Containment::Outside)
                || view
                    .section
                    .is_some_and(|plane| box_wholly_in_front(&item.world_aabb, &plane));
            if culled {
                view_stats.culled_items += 1;
                continue;
            }
            let world_from_local = DMat4::from(item.world_from_local);
            let view_from_local = matrices.view_from_world * world_from_local;
            let linear = DMat3::from_mat4(view_from_local);
            let determinant = linear.determinant();
            if !(determinant.is_finite() && determinant != 0.0) {
                // A collapsed transform draws nothing.
                view_stats.culled_items += 1;
                continue;
            }
            let normal_from_local = linear.inverse().transpose();
            let clip_from_local = matrices.clip_from_world * world_from_local;
            let (offset, words) = selection[item_index];
            let mut flags = 0;
            if item.selected {
                flags |= DRAW_SELECTED;
            }
            if item.world_from_local.matrix3.determinant() < 0.0 {
                flags |= DRAW_MIRRORED;
            }
            let record = draw_records.len() as u32;
            draw_records.push(DrawRecord {
                clip_from_local: gpu::mat4_cols(&clip_from_local),
                view_from_local: gpu::mat4_cols(&view_from_local),
                normal_from_local: gpu::mat3_cols_padded(&normal_from_local),
                color: item.color,
                ids: [
                    item.pick_id.saturating_add(1),
                    flags,
                    offset,
                    item.hovered_triangle.unwrap_or(NONE),
                ],
                params: [
                    words,
                    view_record.flags[0],
                    view_record.flags[1],
                    view_record.flags[2],
                ],
                clip_plane: view_record.clip_plane,
                light: view_record.light,
            });
            draws.push(PlannedDraw {
                record,
                item: item_index,
            });
            view_stats.drawn_items += 1;
            view_stats.triangles += u64::from(count);
        }
        let start = overlay.len() as u32;
        overlay::build(&mut overlay, view, &matrices, list);
        let end = overlay.len() as u32;
        planned.push(PlannedView {
            rect: r,
            mode: view.mode,
            grid: view.overlays.grid || view.overlays.axes,
            draws,
            overlay: start..end,
        });
        stats.views.push(view_stats);
    }
    Ok(Plan {
        views: planned,
        stats,
        view_records,
        draw_records,
        selection_words,
        overlay,
    })
}

/// Whether a box lies wholly on the positive (cut away) side of a section plane.
fn box_wholly_in_front(aabb: &DAabb, plane: &Plane) -> bool {
    if aabb.is_empty() {
        return false;
    }
    let n = plane.normal();
    // The corner nearest to the back side.
    let nearest = DVec3::select(n.cmpge(DVec3::ZERO), aabb.min, aabb.max);
    plane.signed_distance(nearest) > 0.0
}
