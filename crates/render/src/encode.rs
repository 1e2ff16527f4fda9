//! Pass encoding: one render pass over the whole target that clears it and draws every
//! view of a [`Plan`] into its rectangle, in the order its mode needs.

use crate::pipelines::{Kind, Pipelines};
use crate::plan::{Plan, PlannedDraw};
use crate::target::Target;
use crate::uniforms::{RecordOffsets, Uniforms};
use crate::{DrawList, RenderMode};

/// Background colour (linear).
const BACKGROUND: [f64; 4] = [0.028, 0.03, 0.034, 1.0];

/// Records the pass that draws `plan` into `target`, whose records `uniforms` holds at
/// `offsets`.
pub(crate) fn encode_views(
    encoder: &mut wgpu::CommandEncoder,
    target: &Target,
    list: &DrawList,
    plan: &Plan,
    pipelines: &Pipelines,
    uniforms: &Uniforms,
    offsets: RecordOffsets,
) {
    let color_format = pipelines.color_format;
    let clear = |color: wgpu::Color| wgpu::Operations {
        load: wgpu::LoadOp::Clear(color),
        store: wgpu::StoreOp::Store,
    };
    let background = if color_format.is_srgb() {
        BACKGROUND
    } else {
        let [r, g, b, a] = BACKGROUND;
        [
            srgb_from_linear(r),
            srgb_from_linear(g),
            srgb_from_linear(b),
            a,
        ]
    };
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("riss views"),
        color_attachments: &[
            Some(wgpu::RenderPassColorAttachment {
                view: &target.color_view,
                depth_slice: None,
                resolve_target: None,
                ops: clear(wgpu::Color {
                    r: background[0],
                    g: background[1],
                    b: background[2],
                    a: background[3],
                }),
            }),
            Some(wgpu::RenderPassColorAttachment {
                view: &target.ids_view,
                depth_slice: None,
                resolve_target: None,
                ops: clear(wgpu::Color::TRANSPARENT),
            }),
            Some(wgpu::RenderPassColorAttachment {
                view: &target.pick_depth_view,
                depth_slice: None,
                resolve_target: None,
                ops: clear(wgpu::Color::WHITE),
            }),
        ],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &target.depth_view,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_bind_group(0, &uniforms.frame_group, &[]);
    for (view_index, view) in plan.views.iter().enumerate() {
        let r = view.rect;
        pass.set_viewport(
            r.x as f32,
            r.y as f32,
            r.width as f32,
            r.height as f32,
            0.0,
            1.0,
        );
        pass.set_scissor_rect(r.x, r.y, r.width, r.height);
        let p = pipelines;
        let group = &uniforms.record_group;
        let view_at = offsets.view(view_index);
        let records = |draw: &PlannedDraw| [offsets.draw(draw.record), view_at];
        let grid = |pass: &mut wgpu::RenderPass<'_>| {
            if view.grid {
                pass.set_pipeline(p.get(Kind::Grid));
                pass.set_bind_group(1, group, &[0, view_at]);
                pass.draw(0..3, 0..1);
            }
        };
        let draws = &view.draws;
        match view.mode {
            RenderMode::Shaded => {
                draw_triangles(
                    &mut pass,
                    p.get(Kind::Triangles),
                    list,
                    draws,
                    group,
                    records,
                );
                draw_edges(
                    &mut pass,
                    p.get(Kind::Edges),
                    list,
                    draws,
                    false,
                    group,
                    records,
                );
                grid(&mut pass);
            }
            RenderMode::Wireframe | RenderMode::XRay => {
                // The grid first: the surfaces that follow are invisible (or
                // see-through) and must not hide it.
                grid(&mut pass);
                let id_only = p.get(Kind::TrianglesIdOnly);
                draw_triangles(&mut pass, id_only, list, draws, group, records);
                let all = view.mode == RenderMode::Wireframe;
                if view.mode == RenderMode::XRay {
                    let xray = p.get(Kind::TrianglesXray);
                    draw_triangles(&mut pass, xray, list, draws, group, records);
                }
                let hidden = p.get(Kind::EdgesHidden);
                draw_edges(&mut pass, hidden, list, draws, all, group, records);
                draw_edges(
                    &mut pass,
                    p.get(Kind::Edges),
                    list,
                    draws,
                    all,
                    group,
                    records,
                );
            }
        }
        if !view.overlay.is_empty() {
            // Overlay vertices are in target pixels: the viewport is the whole
            // target, the scissor keeps them inside the view.
            pass.set_viewport(
                0.0,
                0.0,
                target.width as f32,
                target.height as f32,
                0.0,
                1.0,
            );
            pass.set_pipeline(p.get(Kind::Overlay));
            pass.set_bind_group(1, group, &[0, view_at]);
            pass.set_vertex_buffer(0, uniforms.overlay_vertices().slice(..));
            pass.draw(view.overlay.clone(), 0..1);
        }
    }
}

/// The sRGB encoding of a linear channel value (for clearing a non-sRGB target).
fn srgb_from_linear(c: f64) -> f64 {
    if c <= 0.0031308 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Draws the triangles of `draws` with `pipeline`; `offsets` gives each draw's record
/// offsets (draw, view).
fn draw_triangles(
    pass: &mut wgpu::RenderPass<'_>,
    pipeline: &wgpu::RenderPipeline,
    list: &DrawList,
    draws: &[PlannedDraw],
    group: &wgpu::BindGroup,
    offsets: impl Fn(&PlannedDraw) -> [u32; 2],
) {
    pass.set_pipeline(pipeline);
    for draw in draws {
        let mesh = &list.items[draw.item].mesh.buffers;
        let (Some(vertices), Some(triangles)) = (&mesh.vertices, &mesh.triangles) else {
            continue;
        };
        pass.set_bind_group(1, group, &offsets(draw));
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.set_index_buffer(triangles.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..mesh.triangle_count * 3, 0, 0..1);
    }
}

/// Draws the feature edges (or, with `all_edges`, every edge) of `draws`.
fn draw_edges(
    pass: &mut wgpu::RenderPass<'_>,
    pipeline: &wgpu::RenderPipeline,
    list: &DrawList,
    draws: &[PlannedDraw],
    all_edges: bool,
    group: &wgpu::BindGroup,
    offsets: impl Fn(&PlannedDraw) -> [u32; 2],
) {
    pass.set_pipeline(pipeline);
    for draw in draws {
        let mesh = &list.items[draw.item].mesh.buffers;
        let (edges, count) = if all_edges {
            (&mesh.all_edges, mesh.edge_count)
        } else {
            (&mesh.feature_edges, mesh.feature_edge_count)
        };
        let (Some(vertices), Some(edges)) = (&mesh.vertices, edges) else {
            continue;
        };
        pass.set_bind_group(1, group, &offsets(draw));
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.set_index_buffer(edges.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..count * 2, 0, 0..1);
    }
}
