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

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::{DAffine3, DMat4, DQuat, DVec3};
    use riss_math::{Aabb, Plane};

    use super::*;
    use crate::test_support::{bare_view, cube, cube_at, front};
    use crate::{DrawItem, GpuMesh, Overlays, TriangleBits};

    fn list(items: Vec<DrawItem>) -> DrawList {
        DrawList {
            items,
            picked_point: None,
        }
    }

    fn planned_items(view: &PlannedView) -> Vec<usize> {
        view.draws.iter().map(|d| d.item).collect()
    }

    #[test]
    fn an_item_outside_the_view_frustum_is_not_planned() {
        // Visible: x and y in [-2, 2], z from 9.9 down to -90 (eye at z = 10).
        let view = bare_view(front(DVec3::ZERO, 4.0), PixelRect::full(64, 64));
        let items = list(vec![
            cube_at(DVec3::ZERO, 0),
            cube_at(DVec3::new(10.0, 0.0, 0.0), 1),
            cube_at(DVec3::new(0.0, 0.0, -200.0), 2),
            cube_at(DVec3::new(0.0, 0.0, 20.0), 3),
            // Straddles the right edge of the view: drawn.
            cube_at(DVec3::new(2.2, 0.0, 0.0), 4),
        ]);
        let plan = plan(64, 64, &items, &[view]).unwrap();
        assert_eq!(planned_items(&plan.views[0]), [0, 4]);
        assert_eq!(
            plan.stats.views,
            [ViewStats {
                drawn_items: 2,
                culled_items: 3,
                triangles: 24,
            }]
        );
        assert_eq!(plan.draw_records.len(), 2);
    }

    #[test]
    fn an_item_wholly_cut_away_by_the_section_is_skipped_in_that_view_only() {
        let camera = front(DVec3::ZERO, 20.0);
        let cut = View {
            // Cuts away x > 0.
            section: Some(Plane::from_normal_d(DVec3::X, 0.0).unwrap()),
            ..bare_view(camera, PixelRect::new(0, 0, 32, 32))
        };
        let whole = bare_view(camera, PixelRect::new(32, 0, 32, 32));
        let items = list(vec![
            cube_at(DVec3::new(3.0, 0.0, 0.0), 0),
            cube_at(DVec3::new(-3.0, 0.0, 0.0), 1),
            // Reaches from x = -0.3 to 0.7: partly kept.
            cube_at(DVec3::new(0.2, 0.0, 0.0), 2),
        ]);
        let plan = plan(64, 32, &items, &[cut, whole]).unwrap();
        assert_eq!(planned_items(&plan.views[0]), [1, 2]);
        assert_eq!(plan.stats.views[0].culled_items, 1);
        assert_eq!(planned_items(&plan.views[1]), [0, 1, 2]);
        assert_eq!(plan.stats.views[1].culled_items, 0);
        // The view's records follow: draws of view 0, then of view 1.
        let records: Vec<u32> = plan
            .views
            .iter()
            .flat_map(|v| &v.draws)
            .map(|d| d.record)
            .collect();
        assert_eq!(records, [0, 1, 2, 3, 4]);
    }

    #[test]
    fn clip_from_local_is_clip_from_world_times_world_from_local_in_f64() {
        // Far from the origin, where composing in f32 would move the item by pixels.
        let far = DVec3::new(1.0e7 + 0.25, -2.0e6, 3.0e6 + 0.125);
        let view = bare_view(front(far, 4.0), PixelRect::full(100, 100));
        let world_from_local = DAffine3::from_scale_rotation_translation(
            DVec3::new(0.5, 2.0, 1.5),
            DQuat::from_rotation_y(0.3),
            far + DVec3::new(0.5, -0.25, 0.0),
        );
        let items = list(vec![cube(world_from_local, 7)]);
        let plan = plan(100, 100, &items, &[view]).unwrap();
        let record = &plan.draw_records[plan.views[0].draws[0].record as usize];

        let m = ViewMatrices::new(&view).unwrap();
        let world_from_local = DMat4::from(world_from_local);
        let clip_from_local = m.clip_from_world * world_from_local;
        assert_eq!(record.clip_from_local, gpu::mat4_cols(&clip_from_local));
        let view_from_local = m.view_from_world * world_from_local;
        assert_eq!(record.view_from_local, gpu::mat4_cols(&view_from_local));
        let normal_from_local = DMat3::from_mat4(view_from_local).inverse().transpose();
        assert_eq!(
            record.normal_from_local,
            gpu::mat3_cols_padded(&normal_from_local)
        );

        // The local origin lands 0.5 right and 0.25 below the centre of a 4-unit view.
        let clip = glam::Mat4::from_cols_array_2d(&record.clip_from_local) * glam::Vec4::W;
        assert!((clip.x / clip.w - 0.25).abs() < 1e-6, "{clip}");
        assert!((clip.y / clip.w + 0.125).abs() < 1e-6, "{clip}");
        // Composed in f32 the same matrices put it elsewhere.
        let in_f32 = m.clip_from_world.as_mat4() * world_from_local.as_mat4() * glam::Vec4::W;
        assert!((in_f32.x / in_f32.w - 0.25).abs() > 1e-3, "{in_f32}");
    }

    #[test]
    fn records_carry_the_pick_id_flags_selection_and_hover() {
        let camera = front(DVec3::ZERO, 20.0);
        let views = [
            bare_view(camera, PixelRect::new(0, 0, 32, 32)),
            bare_view(camera, PixelRect::new(32, 0, 32, 32)),
        ];
        let mut selected = cube_at(DVec3::new(-4.0, 0.0, 0.0), 0);
        selected.selected = true;
        selected.selected_triangles = Some(Arc::new(TriangleBits::from_indices([1, 40])));
        let mut mirrored = cube(DAffine3::from_scale(DVec3::new(-1.0, 1.0, 1.0)), 1);
        mirrored.hovered_triangle = Some(5);
        // An empty selection uploads nothing.
        let mut plain = cube_at(DVec3::new(4.0, 0.0, 0.0), 2);
        plain.selected_triangles = Some(Arc::new(TriangleBits::new()));
        let items = list(vec![selected, mirrored, plain]);
        let plan = plan(64, 32, &items, &views).unwrap();

        let bits = TriangleBits::from_indices([1, 40]);
        assert_eq!(plan.selection_words, bits.words());
        for view in &plan.views {
            let ids: Vec<[u32; 4]> = view
                .draws
                .iter()
                .map(|d| plan.draw_records[d.record as usize].ids)
                .collect();
            assert_eq!(
                ids,
                [
                    [1, DRAW_SELECTED, 0, NONE],
                    [2, DRAW_MIRRORED, NONE, 5],
                    [3, 0, NONE, NONE],
                ]
            );
            let words: Vec<u32> = view
                .draws
                .iter()
                .map(|d| plan.draw_records[d.record as usize].params[0])
                .collect();
            assert_eq!(words, [2, 0, 0]);
        }
    }

    #[test]
    fn empty_meshes_are_not_counted_and_collapsed_transforms_are_culled() {
        let view = bare_view(front(DVec3::ZERO, 4.0), PixelRect::full(32, 32));
        let empty = DrawItem::new(
            GpuMesh::without_buffers(0, 0, Aabb::EMPTY),
            DAffine3::IDENTITY,
            [1.0; 4],
            0,
        );
        let flat = cube(DAffine3::from_scale(DVec3::new(1.0, 0.0, 1.0)), 1);
        let plan = plan(32, 32, &list(vec![empty, flat]), &[view]).unwrap();
        assert!(plan.views[0].draws.is_empty());
        assert_eq!(
            plan.stats.views[0],
            ViewStats {
                drawn_items: 0,
                culled_items: 1,
                triangles: 0,
            }
        );
    }

    #[test]
    fn a_view_outside_the_target_or_with_a_degenerate_camera_is_an_error() {
        let good = bare_view(front(DVec3::ZERO, 4.0), PixelRect::full(32, 32));
        let items = list(vec![cube_at(DVec3::ZERO, 0)]);
        for rect in [PixelRect::new(0, 0, 0, 32), PixelRect::new(16, 0, 17, 32)] {
            let bad = View { rect, ..good };
            assert!(
                matches!(
                    plan(32, 32, &items, &[good, bad]),
                    Err(RenderError::InvalidView { index: 1, .. })
                ),
                "{rect:?}"
            );
        }
        let mut camera = good.camera;
        camera.eye = camera.center;
        let bad = View { camera, ..good };
        assert!(matches!(
            plan(32, 32, &items, &[bad]),
            Err(RenderError::Camera { index: 0, .. })
        ));
    }

    #[test]
    fn each_view_owns_the_range_of_its_overlay_vertices() {
        let camera = front(DVec3::ZERO, 4.0);
        let border = |rect| View {
            overlays: Overlays {
                border: true,
                ..bare_view(camera, rect).overlays
            },
            ..bare_view(camera, rect)
        };
        let views = [
            border(PixelRect::new(0, 0, 32, 32)),
            bare_view(camera, PixelRect::new(32, 0, 32, 32)),
            border(PixelRect::new(0, 32, 64, 32)),
        ];
        let plan = plan(64, 64, &list(Vec::new()), &views).unwrap();
        let ranges: Vec<_> = plan.views.iter().map(|v| v.overlay.clone()).collect();
        // A border is four rectangles of six vertices.
        assert_eq!(ranges, [0..24, 24..24, 24..48]);
        assert_eq!(plan.overlay.len(), 48);
        let rects: Vec<_> = plan.views.iter().map(|v| v.rect).collect();
        assert_eq!(rects, views.map(|v| v.rect));
        assert!(plan.views.iter().all(|v| !v.grid));
    }
}
