//! Overlay geometry, built on the CPU in target pixels: the marker at the picked point,
//! the axis triad in the lower-left corner and the view's border, as triangles.

use glam::{DVec2, DVec3};
use riss_math::DepthRange;

use crate::gpu::OverlayVertex;
use crate::uniforms::ViewMatrices;
use crate::{DrawList, Overlays, View};

/// The one-pixel frame around a view (linear RGBA, as every colour here).
const BORDER: [f32; 4] = [0.16, 0.16, 0.18, 1.0];
/// The cross at the picked point, drawn over a wider outline so it shows on any colour.
const MARKER: [f32; 4] = [1.0, 0.85, 0.1, 1.0];
const MARKER_OUTLINE: [f32; 4] = [0.0, 0.0, 0.0, 1.0];
/// X red, Y green, Z blue.
const AXIS_COLORS: [[f32; 4]; 3] = [
    [0.9, 0.12, 0.12, 1.0],
    [0.2, 0.8, 0.15, 1.0],
    [0.2, 0.4, 1.0, 1.0],
];

/// Pushes a quad (two triangles) for the thick line from `a` to `b` (pixels).
fn push_line(out: &mut Vec<OverlayVertex>, a: DVec2, b: DVec2, width: f64, color: [f32; 4]) {
    let direction = (b - a).try_normalize().unwrap_or(DVec2::X);
    let normal = direction.perp() * (width * 0.5);
    let along = direction * (width * 0.5);
    let (a, b) = (a - along, b + along);
    let corners = [a - normal, b - normal, b + normal, a + normal];
    for i in [0, 1, 2, 0, 2, 3] {
        out.push(OverlayVertex {
            pixel: corners[i].as_vec2().to_array(),
            color,
        });
    }
}

/// Pushes an axis-aligned rectangle (two triangles) from `min` to `max` (pixels).
fn push_rect(out: &mut Vec<OverlayVertex>, min: DVec2, max: DVec2, color: [f32; 4]) {
    let corners = [min, DVec2::new(max.x, min.y), max, DVec2::new(min.x, max.y)];
    for i in [0, 1, 2, 0, 2, 3] {
        out.push(OverlayVertex {
            pixel: corners[i].as_vec2().to_array(),
            color,
        });
    }
}

/// Appends the overlays of `view` to `out`, in target pixels; `m` are its matrices.
pub(crate) fn build(out: &mut Vec<OverlayVertex>, view: &View, m: &ViewMatrices, list: &DrawList) {
    let r = view.rect;
    let (x0, y0) = (f64::from(r.x), f64::from(r.y));
    let (x1, y1) = (x0 + f64::from(r.width), y0 + f64::from(r.height));
    let Overlays {
        triad,
        border,
        picked_point,
        ..
    } = view.overlays;
    if picked_point
        && let Some(point) = list.picked_point
        && let Some(window) = riss_math::project(
            point,
            &m.clip_from_world,
            &r.viewport(),
            DepthRange::ZeroToOne,
        )
    {
        let clip = m.clip_from_world * point.extend(1.0);
        let p = window.truncate();
        if clip.w > 0.0 && (0.0..=1.0).contains(&window.z) && p.is_finite() {
            let arm = 7.0;
            for (width, color) in [(4.0, MARKER_OUTLINE), (2.0, MARKER)] {
                push_line(
                    out,
                    p - DVec2::splat(arm),
                    p + DVec2::splat(arm),
                    width,
                    color,
                );
                push_line(
                    out,
                    p + DVec2::new(-arm, arm),
                    p + DVec2::new(arm, -arm),
                    width,
                    color,
                );
            }
        }
    }
    if triad {
        let length = (f64::from(r.width.min(r.height)) * 0.09).clamp(12.0, 36.0);
        let origin = DVec2::new(x0 + length + 10.0, y1 - length - 10.0);
        let mut axes: Vec<(f64, DVec2, [f32; 4])> = (0..3)
            .map(|i| {
                let e = DVec3::AXES[i];
                let v = m.view_from_world.transform_vector3(e);
                // Screen y points down.
                (v.z, DVec2::new(v.x, -v.y), AXIS_COLORS[i])
            })
            .collect();
        // Farthest first, so nearer axes are drawn over it.
        axes.sort_by(|a, b| a.0.total_cmp(&b.0));
        push_rect(
            out,
            origin - DVec2::splat(2.0),
            origin + DVec2::splat(2.0),
            [0.7, 0.7, 0.7, 1.0],
        );
        for (_, direction, color) in axes {
            let tip = origin + direction * length;
            if direction.length() * length > 1.5 {
                push_line(out, origin, tip, 2.0, color);
            }
            push_rect(out, tip - DVec2::splat(2.5), tip + DVec2::splat(2.5), color);
        }
    }
    if border {
        push_rect(out, DVec2::new(x0, y0), DVec2::new(x1, y0 + 1.0), BORDER);
        push_rect(out, DVec2::new(x0, y1 - 1.0), DVec2::new(x1, y1), BORDER);
        push_rect(out, DVec2::new(x0, y0), DVec2::new(x0 + 1.0, y1), BORDER);
        push_rect(out, DVec2::new(x1 - 1.0, y0), DVec2::new(x1, y1), BORDER);
    }
}
