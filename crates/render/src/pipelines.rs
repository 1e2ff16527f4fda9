//! The render pipelines of the views: triangles (shaded, ids only, x-ray), edges
//! (visible, hidden), the grid and the overlays, all in one layout (frame and record bind
//! groups) and all writing the colour, id and pick depth targets.

use crate::gpu::{self, OverlayVertex};
use crate::shaders;
use crate::target::{DEPTH_FORMAT, ID_FORMAT, PICK_DEPTH_FORMAT};

/// Every pipeline a view pass uses.
pub(crate) struct Pipelines {
    /// The colour format they draw into.
    pub color_format: wgpu::TextureFormat,
    pub triangles: wgpu::RenderPipeline,
    pub triangles_id_only: wgpu::RenderPipeline,
    pub triangles_xray: wgpu::RenderPipeline,
    pub edges: wgpu::RenderPipeline,
    pub edges_hidden: wgpu::RenderPipeline,
    pub grid: wgpu::RenderPipeline,
    pub overlay: wgpu::RenderPipeline,
}

/// Colour target states: colour (with the given blend and write), ids and pick depth
/// (written or not).
fn targets(
    color_format: wgpu::TextureFormat,
    color_blend: Option<wgpu::BlendState>,
    color_write: bool,
    ids: bool,
) -> [Option<wgpu::ColorTargetState>; 3] {
    let mask = |on: bool| {
        if on {
            wgpu::ColorWrites::ALL
        } else {
            wgpu::ColorWrites::empty()
        }
    };
    [
        Some(wgpu::ColorTargetState {
            format: color_format,
            blend: color_blend,
            write_mask: mask(color_write),
        }),
        Some(wgpu::ColorTargetState {
            format: ID_FORMAT,
            blend: None,
            write_mask: mask(ids),
        }),
        Some(wgpu::ColorTargetState {
            format: PICK_DEPTH_FORMAT,
            blend: None,
            write_mask: mask(ids),
        }),
    ]
}

/// Builds every pipeline for colour targets of `color_format`.
pub(crate) fn create(
    device: &wgpu::Device,
    frame_layout: &wgpu::BindGroupLayout,
    record_layout: &wgpu::BindGroupLayout,
    color_format: wgpu::TextureFormat,
) -> Pipelines {
    let module = |name: &str, source: String| {
        device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(name),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        })
    };
    let mesh = module("riss mesh.wgsl", shaders::mesh());
    let grid = module("riss grid.wgsl", shaders::grid());
    let overlay = module("riss overlay.wgsl", shaders::overlay());
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("riss"),
        bind_group_layouts: &[Some(frame_layout), Some(record_layout)],
        immediate_size: 0,
    });
    let vertex_layout = wgpu::VertexBufferLayout {
        array_stride: size_of::<gpu::Vertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
    };
    let overlay_layout = wgpu::VertexBufferLayout {
        array_stride: size_of::<OverlayVertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x4],
    };
    let depth = |write: bool, compare: wgpu::CompareFunction, bias: bool| wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(write),
        depth_compare: Some(compare),
        stencil: wgpu::StencilState::default(),
        // Triangles are pushed back so that their edges, drawn as lines at the same
        // depth, win the depth test.
        bias: if bias {
            wgpu::DepthBiasState {
                constant: 8,
                slope_scale: 1.0,
                clamp: 0.0,
            }
        } else {
            wgpu::DepthBiasState::default()
        },
    };
    let blend = Some(wgpu::BlendState::ALPHA_BLENDING);
    struct Spec<'a> {
        label: &'a str,
        module: &'a wgpu::ShaderModule,
        vertex: &'a str,
        fragment: &'a str,
        buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
        topology: wgpu::PrimitiveTopology,
        depth: wgpu::DepthStencilState,
        targets: [Option<wgpu::ColorTargetState>; 3],
    }
    let build = |spec: Spec<'_>| {
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(spec.label),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: spec.module,
                entry_point: Some(spec.vertex),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: spec.buffers,
            },
            primitive: wgpu::PrimitiveState {
                topology: spec.topology,
                strip_index_format: None,
                front_face: wgpu::FrontFace::Ccw,
                // Back faces are drawn (and tinted): open meshes are common.
                cull_mode: None,
                unclipped_depth: false,
                polygon_mode: wgpu::PolygonMode::Fill,
                conservative: false,
            },
            depth_stencil: Some(spec.depth),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: spec.module,
                entry_point: Some(spec.fragment),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &spec.targets,
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    let mesh_buffers = [Some(vertex_layout)];
    let overlay_buffers = [Some(overlay_layout)];
    use wgpu::CompareFunction::{Always, Greater, Less, LessEqual};
    use wgpu::PrimitiveTopology::{LineList, TriangleList};
    Pipelines {
        color_format,
        triangles: build(Spec {
            label: "riss triangles",
            module: &mesh,
            vertex: "vs_mesh",
            fragment: "fs_triangle",
            buffers: &mesh_buffers,
            topology: TriangleList,
            depth: depth(true, Less, true),
            targets: targets(color_format, None, true, true),
        }),
        triangles_id_only: build(Spec {
            label: "riss triangles (ids only)",
            module: &mesh,
            vertex: "vs_mesh",
            fragment: "fs_triangle",
            buffers: &mesh_buffers,
            topology: TriangleList,
            depth: depth(true, Less, true),
            targets: targets(color_format, None, false, true),
        }),
        triangles_xray: build(Spec {
            label: "riss triangles (x-ray)",
            module: &mesh,
            vertex: "vs_mesh",
            fragment: "fs_triangle_xray",
            buffers: &mesh_buffers,
            topology: TriangleList,
            depth: depth(false, Always, false),
            targets: targets(color_format, blend, true, false),
        }),
        edges: build(Spec {
            label: "riss edges",
            module: &mesh,
            vertex: "vs_mesh",
            fragment: "fs_edge",
            buffers: &mesh_buffers,
            topology: LineList,
            depth: depth(false, LessEqual, false),
            targets: targets(color_format, blend, true, false),
        }),
        edges_hidden: build(Spec {
            label: "riss hidden edges",
            module: &mesh,
            vertex: "vs_mesh",
            fragment: "fs_edge_hidden",
            buffers: &mesh_buffers,
            topology: LineList,
            depth: depth(false, Greater, false),
            targets: targets(color_format, blend, true, false),
        }),
        grid: build(Spec {
            label: "riss grid",
            module: &grid,
            vertex: "vs_grid",
            fragment: "fs_grid",
            buffers: &[],
            topology: TriangleList,
            depth: depth(false, LessEqual, false),
            targets: targets(color_format, blend, true, false),
        }),
        overlay: build(Spec {
            label: "riss overlay",
            module: &overlay,
            vertex: "vs_overlay",
            fragment: "fs_overlay",
            buffers: &overlay_buffers,
            topology: TriangleList,
            depth: depth(false, Always, false),
            targets: targets(color_format, blend, true, false),
        }),
    }
}
