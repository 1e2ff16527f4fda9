//! The render pipelines: the views' triangles (shaded, ids only, x-ray), edges (visible,
//! hidden), grid and overlays, all in one layout (frame and record bind groups) and all
//! writing the colour, id and pick depth targets; and, for the shader test, the list of
//! every pipeline riss-render builds with the shader module it compiles ([`all`]).
//!
//! Each view pipeline is one `Kind` with one `Spec`: building and the list both read
//! the specs, so a pipeline that is dropped from the renderer drops out of the list too.

use crate::gpu::{self, OverlayVertex};
use crate::shaders::{self, ShaderModule};
use crate::target::{DEPTH_FORMAT, ID_FORMAT, PICK_DEPTH_FORMAT};

/// One pipeline riss-render builds: the shader module it compiles and its entry points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PipelineShaders {
    /// The pipeline's label.
    pub label: &'static str,
    /// The module its stages come from.
    pub module: ShaderModule,
    /// The vertex entry point.
    pub vertex_entry: &'static str,
    /// The fragment entry point.
    pub fragment_entry: &'static str,
}

/// Every pipeline riss-render builds, the views' and the [`crate::Blitter`]'s, with its
/// shaders.
pub fn all() -> Vec<PipelineShaders> {
    Kind::ALL
        .iter()
        .map(|kind| kind.spec().shaders)
        .chain([crate::blit::PIPELINE])
        .collect()
}

/// The pipelines of a view pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// Lit triangles, writing colour, ids and depth.
    Triangles,
    /// Triangles into the ids and depth only (wireframe and x-ray views).
    TrianglesIdOnly,
    /// See-through triangles: no depth test or write, no ids.
    TrianglesXray,
    /// Edges in front of (or on) the surfaces.
    Edges,
    /// Edges behind the surfaces, faint.
    EdgesHidden,
    /// The grid and axes (a full-screen triangle).
    Grid,
    /// Overlay triangles in target pixels.
    Overlay,
}

impl Kind {
    /// Every kind, in declaration order ([`Pipelines::get`] indexes by it).
    const ALL: [Kind; 7] = [
        Kind::Triangles,
        Kind::TrianglesIdOnly,
        Kind::TrianglesXray,
        Kind::Edges,
        Kind::EdgesHidden,
        Kind::Grid,
        Kind::Overlay,
    ];

    fn spec(self) -> Spec {
        use wgpu::CompareFunction::{Always, Greater, Less, LessEqual};
        use wgpu::PrimitiveTopology::{LineList, TriangleList};
        let shaders = |label, module, vertex_entry, fragment_entry| PipelineShaders {
            label,
            module,
            vertex_entry,
            fragment_entry,
        };
        let mesh = shaders::MESH_MODULE;
        match self {
            Kind::Triangles => Spec {
                shaders: shaders("riss triangles", mesh, "vs_mesh", "fs_triangle"),
                vertices: Vertices::Mesh,
                topology: TriangleList,
                depth: Depth::new(true, Less, true),
                targets: Targets::new(false, true, true),
            },
            Kind::TrianglesIdOnly => Spec {
                shaders: shaders("riss triangles (ids only)", mesh, "vs_mesh", "fs_triangle"),
                vertices: Vertices::Mesh,
                topology: TriangleList,
                depth: Depth::new(true, Less, true),
                targets: Targets::new(false, false, true),
            },
            Kind::TrianglesXray => Spec {
                shaders: shaders(
                    "riss triangles (x-ray)",
                    mesh,
                    "vs_mesh",
                    "fs_triangle_xray",
                ),
                vertices: Vertices::Mesh,
                topology: TriangleList,
                depth: Depth::new(false, Always, false),
                targets: Targets::new(true, true, false),
            },
            Kind::Edges => Spec {
                shaders: shaders("riss edges", mesh, "vs_mesh", "fs_edge"),
                vertices: Vertices::Mesh,
                topology: LineList,
                depth: Depth::new(false, LessEqual, false),
                targets: Targets::new(true, true, false),
            },
            Kind::EdgesHidden => Spec {
                shaders: shaders("riss hidden edges", mesh, "vs_mesh", "fs_edge_hidden"),
                vertices: Vertices::Mesh,
                topology: LineList,
                depth: Depth::new(false, Greater, false),
                targets: Targets::new(true, true, false),
            },
            Kind::Grid => Spec {
                shaders: shaders("riss grid", shaders::GRID_MODULE, "vs_grid", "fs_grid"),
                vertices: Vertices::None,
                topology: TriangleList,
                depth: Depth::new(false, LessEqual, false),
                targets: Targets::new(true, true, false),
            },
            Kind::Overlay => Spec {
                shaders: shaders(
                    "riss overlay",
                    shaders::OVERLAY_MODULE,
                    "vs_overlay",
                    "fs_overlay",
                ),
                vertices: Vertices::Overlay,
                topology: TriangleList,
                depth: Depth::new(false, Always, false),
                targets: Targets::new(true, true, false),
            },
        }
    }
}

// `Pipelines::get` indexes by `kind as usize`: `Kind::ALL` must be in declaration order.
const _: () = {
    let mut i = 0;
    while i < Kind::ALL.len() {
        assert!(Kind::ALL[i] as usize == i);
        i += 1;
    }
};

/// Everything that differs between the view pipelines.
struct Spec {
    shaders: PipelineShaders,
    vertices: Vertices,
    topology: wgpu::PrimitiveTopology,
    depth: Depth,
    targets: Targets,
}

/// The vertex buffer a pipeline reads.
#[derive(Clone, Copy)]
enum Vertices {
    /// [`gpu::Vertex`]: position and normal.
    Mesh,
    /// [`OverlayVertex`]: pixel and colour.
    Overlay,
    /// None: the vertex stage makes its own (the grid's full-screen triangle).
    None,
}

/// The depth test of a pipeline.
#[derive(Clone, Copy)]
struct Depth {
    write: bool,
    compare: wgpu::CompareFunction,
    /// Pushed back, so that edges drawn at the same depth win the test.
    bias: bool,
}

impl Depth {
    const fn new(write: bool, compare: wgpu::CompareFunction, bias: bool) -> Self {
        Self {
            write,
            compare,
            bias,
        }
    }

    fn state(self) -> wgpu::DepthStencilState {
        wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(self.write),
            depth_compare: Some(self.compare),
            stencil: wgpu::StencilState::default(),
            // Triangles are pushed back so that their edges, drawn as lines at the same
            // depth, win the depth test.
            bias: if self.bias {
                wgpu::DepthBiasState {
                    constant: 8,
                    slope_scale: 1.0,
                    clamp: 0.0,
                }
            } else {
                wgpu::DepthBiasState::default()
            },
        }
    }
}

/// What a pipeline writes into the colour, id and pick depth targets.
#[derive(Clone, Copy)]
struct Targets {
    /// Alpha-blend the colour.
    blend: bool,
    /// Write the colour.
    color: bool,
    /// Write the ids and pick depth.
    ids: bool,
}

impl Targets {
    const fn new(blend: bool, color: bool, ids: bool) -> Self {
        Self { blend, color, ids }
    }

    /// Colour target states: colour (with the blend and write), ids and pick depth
    /// (written or not).
    fn states(self, color_format: wgpu::TextureFormat) -> [Option<wgpu::ColorTargetState>; 3] {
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
                blend: self.blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
                write_mask: mask(self.color),
            }),
            Some(wgpu::ColorTargetState {
                format: ID_FORMAT,
                blend: None,
                write_mask: mask(self.ids),
            }),
            Some(wgpu::ColorTargetState {
                format: PICK_DEPTH_FORMAT,
                blend: None,
                write_mask: mask(self.ids),
            }),
        ]
    }
}

/// Every pipeline a view pass uses, built for one colour format.
pub(crate) struct Pipelines {
    /// The colour format they draw into.
    pub color_format: wgpu::TextureFormat,
    /// By [`Kind`], in [`Kind::ALL`] order.
    pipelines: [wgpu::RenderPipeline; Kind::ALL.len()],
}

impl Pipelines {
    /// The pipeline of `kind`.
    pub fn get(&self, kind: Kind) -> &wgpu::RenderPipeline {
        &self.pipelines[kind as usize]
    }
}

/// Builds every view pipeline for colour targets of `color_format`.
pub(crate) fn create(
    device: &wgpu::Device,
    frame_layout: &wgpu::BindGroupLayout,
    record_layout: &wgpu::BindGroupLayout,
    color_format: wgpu::TextureFormat,
) -> Pipelines {
    let specs = Kind::ALL.map(Kind::spec);
    // One wgpu module per distinct shader module (five pipelines share the mesh module).
    let mut modules: Vec<(ShaderModule, wgpu::ShaderModule)> = Vec::new();
    let module_of = specs.each_ref().map(|spec| {
        let module = spec.shaders.module;
        match modules.iter().position(|(m, _)| *m == module) {
            Some(index) => index,
            None => {
                let compiled = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(module.label),
                    source: wgpu::ShaderSource::Wgsl(module.source().into()),
                });
                modules.push((module, compiled));
                modules.len() - 1
            }
        }
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("riss"),
        bind_group_layouts: &[Some(frame_layout), Some(record_layout)],
        immediate_size: 0,
    });
    let mesh_vertices = [Some(wgpu::VertexBufferLayout {
        array_stride: size_of::<gpu::Vertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
    })];
    let overlay_vertices = [Some(wgpu::VertexBufferLayout {
        array_stride: size_of::<OverlayVertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x4],
    })];
    let build = |spec: &Spec, module: &wgpu::ShaderModule| {
        let buffers: &[Option<wgpu::VertexBufferLayout<'_>>] = match spec.vertices {
            Vertices::Mesh => &mesh_vertices,
            Vertices::Overlay => &overlay_vertices,
            Vertices::None => &[],
        };
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(spec.shaders.label),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module,
                entry_point: Some(spec.shaders.vertex_entry),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers,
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
            depth_stencil: Some(spec.depth.state()),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some(spec.shaders.fragment_entry),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &spec.targets.states(color_format),
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    Pipelines {
        color_format,
        pipelines: std::array::from_fn(|i| build(&specs[i], &modules[module_of[i]].1)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_list_has_every_view_pipeline_and_the_blitter_each_once() {
        let labels: Vec<&str> = all().iter().map(|p| p.label).collect();
        assert_eq!(
            labels,
            [
                "riss triangles",
                "riss triangles (ids only)",
                "riss triangles (x-ray)",
                "riss edges",
                "riss hidden edges",
                "riss grid",
                "riss overlay",
                "riss blit",
            ]
        );
    }

    #[test]
    fn only_opaque_triangles_write_ids_and_only_triangles_are_depth_biased() {
        for kind in Kind::ALL {
            let spec = kind.spec();
            let writes_ids = matches!(kind, Kind::Triangles | Kind::TrianglesIdOnly);
            assert_eq!(spec.targets.ids, writes_ids, "{kind:?}");
            // Whatever writes ids writes depth too, so the ids are the nearest surface's.
            assert_eq!(spec.depth.write, writes_ids, "{kind:?}");
            assert_eq!(spec.depth.bias, writes_ids, "{kind:?}");
        }
    }
}
