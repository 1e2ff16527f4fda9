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

#[cfg(test)]
mod tests {
    use glam::Vec2;

    use super::*;
    use crate::test_support::{bare_view, front, top};
    use crate::{PixelRect, View};

    fn pixels(vertices: &[OverlayVertex]) -> Vec<[f32; 2]> {
        vertices.iter().map(|v| v.pixel).collect()
    }

    /// Every six vertices are one quad: its centre and colour.
    fn quads(vertices: &[OverlayVertex]) -> Vec<(Vec2, [f32; 4])> {
        assert_eq!(vertices.len() % 6, 0);
        vertices
            .chunks_exact(6)
            .map(|quad| {
                assert!(quad.iter().all(|v| v.color == quad[0].color));
                let sum: Vec2 = quad.iter().map(|v| Vec2::from_array(v.pixel)).sum();
                (sum / 6.0, quad[0].color)
            })
            .collect()
    }

    fn built(view: &View, list: &DrawList) -> Vec<OverlayVertex> {
        let mut out = Vec::new();
        build(&mut out, view, &ViewMatrices::new(view).unwrap(), list);
        out
    }

    fn with(view: View, overlays: impl FnOnce(&mut Overlays)) -> View {
        let mut view = view;
        overlays(&mut view.overlays);
        view
    }

    #[test]
    fn a_line_is_a_quad_widened_on_both_sides_and_extended_past_both_ends() {
        let mut out = Vec::new();
        push_line(&mut out, DVec2::ZERO, DVec2::new(10.0, 0.0), 2.0, MARKER);
        let (a, b, c, d) = ([-1.0, -1.0], [11.0, -1.0], [11.0, 1.0], [-1.0, 1.0]);
        assert_eq!(pixels(&out), [a, b, c, a, c, d]);
        assert!(out.iter().all(|v| v.color == MARKER));
        // A line of no length is still a square around its point, not NaN.
        out.clear();
        push_line(
            &mut out,
            DVec2::new(5.0, 5.0),
            DVec2::new(5.0, 5.0),
            2.0,
            MARKER,
        );
        let (a, b, c, d) = ([4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]);
        assert_eq!(pixels(&out), [a, b, c, a, c, d]);
    }

    #[test]
    fn the_border_is_four_one_pixel_strips_along_the_rectangle() {
        let view = with(
            bare_view(front(DVec3::ZERO, 4.0), PixelRect::new(10, 20, 100, 50)),
            |o| o.border = true,
        );
        let out = built(&view, &DrawList::default());
        assert_eq!(out.len(), 24);
        assert!(out.iter().all(|v| v.color == BORDER));
        let strips: Vec<[f32; 4]> = out
            .chunks_exact(6)
            .map(|q| {
                let (min, max) =
                    q.iter()
                        .fold((Vec2::INFINITY, Vec2::NEG_INFINITY), |(min, max), v| {
                            let p = Vec2::from_array(v.pixel);
                            (min.min(p), max.max(p))
                        });
                [min.x, min.y, max.x, max.y]
            })
            .collect();
        assert_eq!(
            strips,
            [
                [10.0, 20.0, 110.0, 21.0],
                [10.0, 69.0, 110.0, 70.0],
                [10.0, 20.0, 11.0, 70.0],
                [109.0, 20.0, 110.0, 70.0],
            ]
        );
    }

    #[test]
    fn the_pick_marker_is_a_cross_centred_on_the_projected_point() {
        // 10 pixels per unit, the origin at pixel (60, 50) of the view at x = 10.
        let view = with(
            bare_view(front(DVec3::ZERO, 10.0), PixelRect::new(10, 0, 100, 100)),
            |o| o.picked_point = true,
        );
        let picked = |point| DrawList {
            items: Vec::new(),
            picked_point: point,
        };
        let out = built(&view, &picked(Some(DVec3::new(1.0, 2.0, 0.0))));
        // Two diagonals, each an outline under the marker colour.
        let quads = quads(&out);
        assert_eq!(quads.len(), 4);
        for (centre, _) in &quads {
            assert!(
                (*centre - Vec2::new(70.0, 30.0)).length() < 1e-4,
                "{centre}"
            );
        }
        let colors: Vec<_> = quads.iter().map(|q| q.1).collect();
        assert_eq!(colors, [MARKER_OUTLINE, MARKER_OUTLINE, MARKER, MARKER]);

        // Behind the eye, beyond the far plane, or no pick: no marker.
        for point in [
            Some(DVec3::new(1.0, 2.0, 20.0)),
            Some(DVec3::new(0.0, 0.0, -500.0)),
            None,
        ] {
            assert!(built(&view, &picked(point)).is_empty(), "{point:?}");
        }
        let off = with(view, |o| o.picked_point = false);
        assert!(built(&off, &picked(Some(DVec3::ZERO))).is_empty());
    }

    #[test]
    fn the_triad_points_along_the_screen_directions_of_the_world_axes() {
        // 100 pixels high: 12-pixel axes from (22, 78), 10 pixels in from the corner.
        let rect = PixelRect::new(0, 0, 200, 100);
        let [red, green, blue] = AXIS_COLORS;
        let grey = [0.7, 0.7, 0.7, 1.0];
        let origin = Vec2::new(22.0, 78.0);
        let triad = |camera| with(bare_view(camera, rect), |o| o.triad = true);

        // Front: X right, Y up; Z points at the viewer, so it is only a dot, drawn last.
        let front_quads = quads(&built(
            &triad(front(DVec3::ZERO, 4.0)),
            &DrawList::default(),
        ));
        let expected = [
            (origin, grey),
            (origin + Vec2::new(6.0, 0.0), red),
            (origin + Vec2::new(12.0, 0.0), red),
            (origin + Vec2::new(0.0, -6.0), green),
            (origin + Vec2::new(0.0, -12.0), green),
            (origin, blue),
        ];
        assert_quads(&front_quads, &expected);

        // Top: X right, Z down the screen (screen up is -Z); Y points at the viewer.
        let top_quads = quads(&built(&triad(top(4.0)), &DrawList::default()));
        let expected = [
            (origin, grey),
            (origin + Vec2::new(6.0, 0.0), red),
            (origin + Vec2::new(12.0, 0.0), red),
            (origin + Vec2::new(0.0, 6.0), blue),
            (origin + Vec2::new(0.0, 12.0), blue),
            (origin, green),
        ];
        assert_quads(&top_quads, &expected);
    }

    fn assert_quads(actual: &[(Vec2, [f32; 4])], expected: &[(Vec2, [f32; 4])]) {
        assert_eq!(actual.len(), expected.len(), "{actual:?}");
        for ((centre, color), (want_centre, want_color)) in actual.iter().zip(expected) {
            assert!(
                (*centre - *want_centre).length() < 1e-4 && color == want_color,
                "{actual:?}"
            );
        }
    }
}
