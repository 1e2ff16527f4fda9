//! The renderer: device, pipelines, per-frame buffers, targets and readback.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;

use glam::{DMat3, DMat4, DVec2, DVec3};
use riss_math::{Containment, DepthRange, Frustum, Projection};

use crate::gpu::{
    self, DRAW_MIRRORED, DRAW_SELECTED, DrawRecord, FrameUniform, NONE, OverlayVertex,
    VIEW_ORTHOGRAPHIC, ViewRecord,
};
use crate::image::{Frame, PickImage, RenderedView, RgbaImage};
use crate::{
    DrawList, GpuMesh, MeshData, MeshEdges, Overlays, PixelRect, RenderError, RenderMode, Shading,
    View, grid_spacing, shaders,
};

/// The format of the select buffer: `[node + 1, triangle]` per pixel.
pub const ID_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rg32Uint;
/// The format of the unbiased surface depth written beside the ids.
pub const PICK_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;
/// The depth buffer format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The colour format of headless renderers (linear shading, sRGB storage).
pub const HEADLESS_COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// The grid's window depth: behind everything.
const GRID_DEPTH: f64 = 0.999_999;
/// Background colour (linear).
const BACKGROUND: [f64; 4] = [0.028, 0.03, 0.034, 1.0];
/// Direction towards the headlight in view space: from the camera, a little up and left.
const LIGHT_IN_VIEW: DVec3 = DVec3::new(-0.3, 0.4, 1.0);
const BORDER: [f32; 4] = [0.16, 0.16, 0.18, 1.0];
const MARKER: [f32; 4] = [1.0, 0.85, 0.1, 1.0];
const MARKER_OUTLINE: [f32; 4] = [0.0, 0.0, 0.0, 1.0];
const AXIS_COLORS: [[f32; 4]; 3] = [
    [0.9, 0.12, 0.12, 1.0],
    [0.2, 0.8, 0.15, 1.0],
    [0.2, 0.4, 1.0, 1.0],
];

/// How [`Renderer::new_headless_with`] chooses an adapter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HeadlessOptions {
    /// The backends to try.
    pub backends: wgpu::Backends,
    /// Prefer a CPU adapter (lavapipe) over a GPU: golden images are made on lavapipe.
    pub prefer_cpu: bool,
}

impl Default for HeadlessOptions {
    /// Vulkan, Metal and DirectX 12 (or the backends `WGPU_BACKEND` names), GPUs first.
    /// OpenGL is left out: it has no primitive index.
    fn default() -> Self {
        Self {
            backends: wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY),
            prefer_cpu: false,
        }
    }
}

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

/// A render target: colour, select buffer (ids), unbiased depth beside the ids, and the
/// depth buffer, all of one size.
#[derive(Debug)]
pub struct Target {
    width: u32,
    height: u32,
    color: wgpu::Texture,
    color_view: wgpu::TextureView,
    ids: wgpu::Texture,
    ids_view: wgpu::TextureView,
    pick_depth: wgpu::Texture,
    pick_depth_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
}

impl Target {
    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }
    /// The colour texture (format: the renderer's colour format; usable as a texture
    /// binding, e.g. to show it in egui).
    pub fn color_texture(&self) -> &wgpu::Texture {
        &self.color
    }
    /// A view of the colour texture.
    pub fn color_view(&self) -> &wgpu::TextureView {
        &self.color_view
    }
    /// The select buffer texture ([`ID_FORMAT`]).
    pub fn id_texture(&self) -> &wgpu::Texture {
        &self.ids
    }
}

struct Pipelines {
    triangles: wgpu::RenderPipeline,
    triangles_id_only: wgpu::RenderPipeline,
    triangles_xray: wgpu::RenderPipeline,
    edges: wgpu::RenderPipeline,
    edges_hidden: wgpu::RenderPipeline,
    grid: wgpu::RenderPipeline,
    overlay: wgpu::RenderPipeline,
}

/// A growable GPU buffer.
struct DynamicBuffer {
    buffer: wgpu::Buffer,
    capacity: u64,
    usage: wgpu::BufferUsages,
    label: &'static str,
}

impl DynamicBuffer {
    fn new(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages) -> Self {
        let capacity = 4096;
        Self {
            buffer: create_buffer(device, label, capacity, usage),
            capacity,
            usage,
            label,
        }
    }

    /// Writes `data`, growing the buffer if needed; returns whether it was recreated.
    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, data: &[u8]) -> bool {
        let needed = (data.len() as u64).max(16);
        let mut grown = false;
        if needed > self.capacity {
            self.capacity = needed.next_power_of_two();
            self.buffer = create_buffer(device, self.label, self.capacity, self.usage);
            grown = true;
        }
        if !data.is_empty() {
            queue.write_buffer(&self.buffer, 0, data);
        }
        grown
    }
}

fn create_buffer(
    device: &wgpu::Device,
    label: &str,
    size: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: usage | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// One draw of one item in one view.
struct PlannedDraw {
    record: u32,
    item: usize,
}

/// The draws of one view.
struct PlannedView {
    rect: PixelRect,
    mode: RenderMode,
    grid: bool,
    draws: Vec<PlannedDraw>,
    overlay: std::ops::Range<u32>,
}

/// The wgpu renderer of riss's views.
///
/// Create it headless ([`Renderer::new_headless`]) or on an existing device
/// ([`Renderer::from_device`], e.g. egui-wgpu's). Upload meshes once
/// ([`Renderer::upload_mesh`]), then draw a [`DrawList`] in any number of [`View`]s into a
/// [`Target`] ([`Renderer::render`]) and read back colour or the select buffer, or do all
/// of it at once with [`Renderer::render_offscreen`].
pub struct Renderer {
    /// Unique per renderer; meshes remember it (a mesh belongs to one device).
    id: u64,
    device: wgpu::Device,
    queue: wgpu::Queue,
    color_format: wgpu::TextureFormat,
    adapter_info: Option<wgpu::AdapterInfo>,
    frame_layout: wgpu::BindGroupLayout,
    record_layout: wgpu::BindGroupLayout,
    pipelines: Pipelines,
    frame_uniform: wgpu::Buffer,
    /// Draw records, then view records, each at a multiple of `record_stride`.
    records_buffer: DynamicBuffer,
    selection_buffer: DynamicBuffer,
    overlay_buffer: DynamicBuffer,
    frame_group: wgpu::BindGroup,
    record_group: wgpu::BindGroup,
    record_stride: u64,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("color_format", &self.color_format)
            .field("adapter", &self.adapter_info.as_ref().map(|a| &a.name))
            .finish()
    }
}

fn block_on<F: Future>(future: F) -> F::Output {
    pollster::block_on(future)
}

fn device_type_rank(device_type: wgpu::DeviceType, prefer_cpu: bool) -> u8 {
    use wgpu::DeviceType::*;
    match (device_type, prefer_cpu) {
        (Cpu, true) => 0,
        (DiscreteGpu, _) => 1,
        (IntegratedGpu, _) => 2,
        (VirtualGpu, _) => 3,
        (Cpu, false) => 4,
        (Other, _) => 5,
    }
}

fn backend_rank(backend: wgpu::Backend) -> u8 {
    match backend {
        wgpu::Backend::Vulkan => 0,
        wgpu::Backend::Metal => 1,
        wgpu::Backend::Dx12 => 2,
        wgpu::Backend::Gl => 3,
        _ => 4,
    }
}

impl Renderer {
    /// Device features riss-render needs: `PRIMITIVE_INDEX` (the triangle index in the
    /// fragment stage, for the select buffer and triangle highlights). A device given to
    /// [`Renderer::from_device`] must have them; lavapipe and desktop Vulkan, Metal and
    /// DirectX 12 drivers do.
    pub const REQUIRED_FEATURES: wgpu::Features = wgpu::Features::PRIMITIVE_INDEX;

    /// A renderer with no window, on the best adapter of any backend (GPUs before CPU
    /// drivers). Fails with [`RenderError::NoAdapter`], whose message names the Debian
    /// package `mesa-vulkan-drivers`, when there is none.
    pub fn new_headless() -> Result<Self, RenderError> {
        Self::new_headless_with(HeadlessOptions::default())
    }

    /// A headless renderer on a CPU adapter (lavapipe) if there is one: the tests use it,
    /// because golden images are made on lavapipe.
    pub fn new_headless_cpu() -> Result<Self, RenderError> {
        Self::new_headless_with(HeadlessOptions {
            prefer_cpu: true,
            ..HeadlessOptions::default()
        })
    }

    /// A headless renderer with explicit options.
    pub fn new_headless_with(options: HeadlessOptions) -> Result<Self, RenderError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends: options.backends,
            ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
        });
        let adapters = block_on(instance.enumerate_adapters(options.backends));
        let mut seen = Vec::new();
        let mut usable = Vec::new();
        for adapter in adapters {
            let info = adapter.get_info();
            let has_features = adapter.features().contains(Self::REQUIRED_FEATURES);
            seen.push(format!(
                "{} ({:?}, {:?}{})",
                info.name,
                info.backend,
                info.device_type,
                if has_features {
                    ""
                } else {
                    ", lacks PRIMITIVE_INDEX"
                }
            ));
            if has_features {
                usable.push((adapter, info));
            }
        }
        usable.sort_by_key(|(_, info)| {
            (
                device_type_rank(info.device_type, options.prefer_cpu),
                backend_rank(info.backend),
            )
        });
        let Some((adapter, info)) = usable.into_iter().next() else {
            let details = if seen.is_empty() {
                format!("no adapter found for backends {:?}", options.backends)
            } else {
                format!("adapters found: {}", seen.join("; "))
            };
            return Err(RenderError::NoAdapter { details });
        };
        let (device, queue) = block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("riss-render"),
            required_features: Self::REQUIRED_FEATURES,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| RenderError::RequestDevice(format!("{}: {e}", info.name)))?;
        let mut renderer = Self::from_device(device, queue, HEADLESS_COLOR_FORMAT)?;
        renderer.adapter_info = Some(info);
        Ok(renderer)
    }

    /// A renderer on an existing device and queue (the editor passes egui-wgpu's), drawing
    /// into colour targets of `color_format` (Rgba8 or Bgra8, Unorm or UnormSrgb; with a
    /// non-sRGB format the shaders encode sRGB themselves). The device must have
    /// [`Renderer::REQUIRED_FEATURES`].
    pub fn from_device(
        device: wgpu::Device,
        queue: wgpu::Queue,
        color_format: wgpu::TextureFormat,
    ) -> Result<Self, RenderError> {
        use wgpu::TextureFormat as F;
        if !matches!(
            color_format,
            F::Rgba8Unorm | F::Rgba8UnormSrgb | F::Bgra8Unorm | F::Bgra8UnormSrgb
        ) {
            return Err(RenderError::UnsupportedFormat(color_format));
        }
        let missing = Self::REQUIRED_FEATURES - device.features();
        if !missing.is_empty() {
            return Err(RenderError::MissingFeatures(format!("{missing:?}")));
        }
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("riss frame"),
            entries: &[
                layout_entry(0, wgpu::BufferBindingType::Uniform, false, None),
                layout_entry(
                    1,
                    wgpu::BufferBindingType::Storage { read_only: true },
                    false,
                    None,
                ),
            ],
        });
        let record_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("riss records"),
            entries: &[
                layout_entry(
                    0,
                    wgpu::BufferBindingType::Uniform,
                    true,
                    wgpu::BufferSize::new(size_of::<DrawRecord>() as u64),
                ),
                layout_entry(
                    1,
                    wgpu::BufferBindingType::Uniform,
                    true,
                    wgpu::BufferSize::new(size_of::<ViewRecord>() as u64),
                ),
            ],
        });
        let alignment = u64::from(device.limits().min_uniform_buffer_offset_alignment).max(1);
        let record_stride = gpu::RECORD_STRIDE.div_ceil(alignment) * alignment;
        let pipelines = create_pipelines(&device, &frame_layout, &record_layout, color_format);
        let frame_uniform = create_buffer(
            &device,
            "riss frame uniform",
            size_of::<FrameUniform>() as u64,
            wgpu::BufferUsages::UNIFORM,
        );
        let records_buffer =
            DynamicBuffer::new(&device, "riss records", wgpu::BufferUsages::UNIFORM);
        let selection_buffer =
            DynamicBuffer::new(&device, "riss selection", wgpu::BufferUsages::STORAGE);
        let overlay_buffer =
            DynamicBuffer::new(&device, "riss overlay", wgpu::BufferUsages::VERTEX);
        let frame_group =
            create_frame_group(&device, &frame_layout, &frame_uniform, &selection_buffer);
        let record_group = create_record_group(&device, &record_layout, &records_buffer);
        if let Some(error) = block_on(scope.pop()) {
            return Err(RenderError::Gpu(error.to_string()));
        }
        static NEXT_RENDERER: AtomicU64 = AtomicU64::new(1);
        Ok(Self {
            id: NEXT_RENDERER.fetch_add(1, Ordering::Relaxed),
            device,
            queue,
            color_format,
            adapter_info: None,
            frame_layout,
            record_layout,
            pipelines,
            frame_uniform,
            records_buffer,
            selection_buffer,
            overlay_buffer,
            frame_group,
            record_group,
            record_stride,
        })
    }

    /// The device.
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The queue.
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// The colour format targets have.
    pub fn color_format(&self) -> wgpu::TextureFormat {
        self.color_format
    }

    /// The adapter of a headless renderer (`None` for [`Renderer::from_device`]).
    pub fn adapter_info(&self) -> Option<&wgpu::AdapterInfo> {
        self.adapter_info.as_ref()
    }

    /// Uploads a mesh once (vertices, triangles, and the edges extracted from them); the
    /// handle is shared by every item and view that draws it.
    pub fn upload_mesh(&self, mesh: &MeshData<'_>) -> Result<GpuMesh, RenderError> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let result = crate::mesh::upload(&self.device, self.id, mesh, None);
        if let Some(error) = block_on(scope.pop()) {
            return Err(RenderError::Gpu(error.to_string()));
        }
        result
    }

    /// [`Renderer::upload_mesh`] with edges extracted beforehand
    /// ([`crate::extract_edges`], e.g. on a loader thread, since extraction is most of an
    /// upload's time). Edges naming a vertex the mesh lacks are an error.
    pub fn upload_mesh_with_edges(
        &self,
        mesh: &MeshData<'_>,
        edges: &MeshEdges,
    ) -> Result<GpuMesh, RenderError> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let result = crate::mesh::upload(&self.device, self.id, mesh, Some(edges));
        if let Some(error) = block_on(scope.pop()) {
            return Err(RenderError::Gpu(error.to_string()));
        }
        result
    }

    /// A target of the given size.
    pub fn create_target(&self, width: u32, height: u32) -> Result<Target, RenderError> {
        let max = self.device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::InvalidSize { width, height, max });
        }
        let texture = |label, format, usage| {
            self.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
        let color = texture(
            "riss colour",
            self.color_format,
            attachment | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let ids = texture("riss ids", ID_FORMAT, attachment);
        let pick_depth = texture("riss pick depth", PICK_DEPTH_FORMAT, attachment);
        let depth = texture(
            "riss depth",
            DEPTH_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let view = |t: &wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor::default());
        Ok(Target {
            width,
            height,
            color_view: view(&color),
            ids_view: view(&ids),
            pick_depth_view: view(&pick_depth),
            depth_view: view(&depth),
            color,
            ids,
            pick_depth,
        })
    }

    /// Draws `list` in every view into `target` and submits the work. Views are drawn in
    /// order, each into its own rectangle (which must lie inside the target), with its own
    /// camera, mode and section.
    pub fn render(
        &mut self,
        target: &Target,
        list: &DrawList,
        views: &[View],
    ) -> Result<RenderStats, RenderError> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let result = self.render_inner(target, list, views);
        if let Some(error) = block_on(scope.pop()) {
            return Err(RenderError::Gpu(error.to_string()));
        }
        result
    }

    fn render_inner(
        &mut self,
        target: &Target,
        list: &DrawList,
        views: &[View],
    ) -> Result<RenderStats, RenderError> {
        if let Some(index) = list
            .items
            .iter()
            .position(|item| item.mesh.buffers.renderer != self.id)
        {
            return Err(RenderError::ForeignMesh { index });
        }
        let (plan, stats, records) = self.plan(target, list, views)?;
        let PlanRecords {
            view_records,
            draw_records,
            selection_words,
            overlay,
        } = records;
        let frame = FrameUniform {
            target_size: [target.width as f32, target.height as f32],
            encode_srgb: u32::from(!self.color_format.is_srgb()),
            pad: 0,
        };
        self.queue
            .write_buffer(&self.frame_uniform, 0, bytemuck::bytes_of(&frame));
        // Draw records first, then view records, each `record_stride` apart.
        let stride = self.record_stride as usize;
        let mut records = vec![0u8; (draw_records.len() + view_records.len()) * stride];
        for (i, record) in draw_records.iter().enumerate() {
            let bytes = bytemuck::bytes_of(record);
            records[i * stride..i * stride + bytes.len()].copy_from_slice(bytes);
        }
        let view_base = draw_records.len();
        for (i, record) in view_records.iter().enumerate() {
            let bytes = bytemuck::bytes_of(record);
            let at = (view_base + i) * stride;
            records[at..at + bytes.len()].copy_from_slice(bytes);
        }
        let draw_offset = |record: u32| (record as usize * stride) as u32;
        let view_offset = |view: usize| ((view_base + view) * stride) as u32;
        let (device, queue) = (&self.device, &self.queue);
        // The record window must fit even when there is no draw record at offset 0.
        records.resize(records.len().max(2 * stride), 0);
        if self.records_buffer.write(device, queue, &records) {
            self.record_group =
                create_record_group(&self.device, &self.record_layout, &self.records_buffer);
        }
        if self
            .selection_buffer
            .write(device, queue, bytemuck::cast_slice(&selection_words))
        {
            self.frame_group = create_frame_group(
                &self.device,
                &self.frame_layout,
                &self.frame_uniform,
                &self.selection_buffer,
            );
        }
        self.overlay_buffer
            .write(device, queue, bytemuck::cast_slice(&overlay));

        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("riss frame"),
            });
        {
            let clear = |color: wgpu::Color| wgpu::Operations {
                load: wgpu::LoadOp::Clear(color),
                store: wgpu::StoreOp::Store,
            };
            let background = if self.color_format.is_srgb() {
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
            pass.set_bind_group(0, &self.frame_group, &[]);
            for (view_index, view) in plan.iter().enumerate() {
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
                let p = &self.pipelines;
                let group = &self.record_group;
                let view_at = view_offset(view_index);
                let records = |draw: &PlannedDraw| [draw_offset(draw.record), view_at];
                let grid = |pass: &mut wgpu::RenderPass<'_>| {
                    if view.grid {
                        pass.set_pipeline(&p.grid);
                        pass.set_bind_group(1, group, &[0, view_at]);
                        pass.draw(0..3, 0..1);
                    }
                };
                let draws = &view.draws;
                match view.mode {
                    RenderMode::Shaded => {
                        draw_triangles(&mut pass, &p.triangles, list, draws, group, records);
                        draw_edges(&mut pass, &p.edges, list, draws, false, group, records);
                        grid(&mut pass);
                    }
                    RenderMode::Wireframe | RenderMode::XRay => {
                        // The grid first: the surfaces that follow are invisible (or
                        // see-through) and must not hide it.
                        grid(&mut pass);
                        let id_only = &p.triangles_id_only;
                        draw_triangles(&mut pass, id_only, list, draws, group, records);
                        let all = view.mode == RenderMode::Wireframe;
                        if view.mode == RenderMode::XRay {
                            let xray = &p.triangles_xray;
                            draw_triangles(&mut pass, xray, list, draws, group, records);
                        }
                        let hidden = &p.edges_hidden;
                        draw_edges(&mut pass, hidden, list, draws, all, group, records);
                        draw_edges(&mut pass, &p.edges, list, draws, all, group, records);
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
                    pass.set_pipeline(&p.overlay);
                    pass.set_bind_group(1, group, &[0, view_at]);
                    pass.set_vertex_buffer(0, self.overlay_buffer.buffer.slice(..));
                    pass.draw(view.overlay.clone(), 0..1);
                }
            }
        }
        self.queue.submit([encoder.finish()]);
        Ok(stats)
    }

    /// Culls, composes the f64 matrices and builds every record of a frame.
    fn plan(
        &self,
        target: &Target,
        list: &DrawList,
        views: &[View],
    ) -> Result<(Vec<PlannedView>, RenderStats, PlanRecords), RenderError> {
        // Selection bit sets, once per item (shared by the views).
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
        let mut plan = Vec::with_capacity(views.len());
        let mut stats = RenderStats::default();
        for (index, view) in views.iter().enumerate() {
            let r = view.rect;
            if r.width == 0
                || r.height == 0
                || u64::from(r.x) + u64::from(r.width) > u64::from(target.width)
                || u64::from(r.y) + u64::from(r.height) > u64::from(target.height)
            {
                return Err(RenderError::InvalidView {
                    index,
                    message: format!(
                        "rectangle {}x{} at ({}, {}) is empty or outside the {}x{} target",
                        r.width, r.height, r.x, r.y, target.width, target.height
                    ),
                });
            }
            let matrices =
                ViewMatrices::new(view).map_err(|source| RenderError::Camera { index, source })?;
            let view_record = view_record(view, &matrices);
            view_records.push(view_record);
            let frustum =
                Frustum::from_clip_from_world(&matrices.clip_from_world, DepthRange::ZeroToOne)
                    .ok();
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
            build_overlay(&mut overlay, view, &matrices, list);
            let end = overlay.len() as u32;
            plan.push(PlannedView {
                rect: r,
                mode: view.mode,
                grid: view.overlays.grid || view.overlays.axes,
                draws,
                overlay: start..end,
            });
            stats.views.push(view_stats);
        }
        Ok((
            plan,
            stats,
            PlanRecords {
                view_records,
                draw_records,
                selection_words,
                overlay,
            },
        ))
    }

    /// The views as they will be rendered (matrices in f64), for unprojecting.
    pub fn rendered_views(&self, views: &[View]) -> Result<Vec<RenderedView>, RenderError> {
        views
            .iter()
            .enumerate()
            .map(|(index, view)| {
                let m = ViewMatrices::new(view)
                    .map_err(|source| RenderError::Camera { index, source })?;
                Ok(RenderedView {
                    rect: view.rect,
                    camera: view.camera,
                    clip_from_world: m.clip_from_world,
                    world_from_clip: m.world_from_clip,
                })
            })
            .collect()
    }

    /// Reads the colour image back (RGBA8, sRGB-encoded as the target stores it; BGRA
    /// targets are swizzled to RGBA).
    pub fn read_color(&self, target: &Target) -> Result<RgbaImage, RenderError> {
        let bytes = self.read_texture(&target.color, 4, (0, 0), (target.width, target.height))?;
        let mut data = bytes;
        if matches!(
            self.color_format,
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
        ) {
            for pixel in data.chunks_exact_mut(4) {
                pixel.swap(0, 2);
            }
        }
        Ok(RgbaImage {
            width: target.width,
            height: target.height,
            data,
        })
    }

    /// Reads the whole select buffer back: ids and unbiased depth.
    pub fn read_picks(&self, target: &Target) -> Result<PickImage, RenderError> {
        let size = (target.width, target.height);
        let ids = self.read_texture(&target.ids, 8, (0, 0), size)?;
        let depth = self.read_texture(&target.pick_depth, 4, (0, 0), size)?;
        Ok(PickImage {
            width: target.width,
            height: target.height,
            ids: bytemuck::pod_collect_to_vec(&ids),
            depth: bytemuck::pod_collect_to_vec(&depth),
        })
    }

    /// Reads one pixel of the select buffer: `([node + 1, triangle], depth)`.
    pub fn read_pick_pixel(
        &self,
        target: &Target,
        x: u32,
        y: u32,
    ) -> Result<([u32; 2], f32), RenderError> {
        if x >= target.width || y >= target.height {
            return Err(RenderError::Readback(format!(
                "pixel ({x}, {y}) is outside the {}x{} target",
                target.width, target.height
            )));
        }
        let ids = self.read_texture(&target.ids, 8, (x, y), (1, 1))?;
        let depth = self.read_texture(&target.pick_depth, 4, (x, y), (1, 1))?;
        let ids: Vec<u32> = bytemuck::pod_collect_to_vec(&ids);
        let depth: Vec<f32> = bytemuck::pod_collect_to_vec(&depth);
        Ok(([ids[0], ids[1]], depth[0]))
    }

    /// Renders into a new target of the given size and reads everything back.
    pub fn render_offscreen(
        &mut self,
        list: &DrawList,
        views: &[View],
        width: u32,
        height: u32,
    ) -> Result<Frame, RenderError> {
        let target = self.create_target(width, height)?;
        let stats = self.render(&target, list, views)?;
        Ok(Frame {
            image: self.read_color(&target)?,
            picks: self.read_picks(&target)?,
            views: self.rendered_views(views)?,
            stats,
        })
    }

    /// Copies a region of a texture into tightly packed bytes.
    fn read_texture(
        &self,
        texture: &wgpu::Texture,
        bytes_per_pixel: u32,
        origin: (u32, u32),
        size: (u32, u32),
    ) -> Result<Vec<u8>, RenderError> {
        let (width, height) = size;
        let row = width * bytes_per_pixel;
        let padded_row =
            row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("riss readback"),
            size: u64::from(padded_row) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("riss readback"),
            });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: origin.0,
                    y: origin.1,
                    z: 0,
                },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        self.queue.submit([encoder.finish()]);
        let (sender, receiver) = mpsc::channel();
        buffer.map_async(wgpu::MapMode::Read, .., move |result| {
            let _ = sender.send(result);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        receiver
            .recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mut data = Vec::with_capacity((row * height) as usize);
        {
            let mapped = buffer
                .get_mapped_range(..)
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            for r in 0..height as usize {
                let start = r * padded_row as usize;
                data.extend_from_slice(&mapped[start..start + row as usize]);
            }
        }
        buffer.unmap();
        Ok(data)
    }

    /// Waits until the GPU has finished all submitted work (for timing).
    pub fn wait_idle(&self) -> Result<(), RenderError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| RenderError::Gpu(e.to_string()))
    }
}

struct PlanRecords {
    view_records: Vec<ViewRecord>,
    draw_records: Vec<DrawRecord>,
    selection_words: Vec<u32>,
    overlay: Vec<OverlayVertex>,
}

/// Whether a box lies wholly on the positive (cut away) side of a section plane.
fn box_wholly_in_front(aabb: &riss_math::DAabb, plane: &riss_math::Plane) -> bool {
    if aabb.is_empty() {
        return false;
    }
    let n = plane.normal();
    // The corner nearest to the back side.
    let nearest = DVec3::select(n.cmpge(DVec3::ZERO), aabb.min, aabb.max);
    plane.signed_distance(nearest) > 0.0
}

fn srgb_from_linear(c: f64) -> f64 {
    if c <= 0.0031308 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// The f64 matrices of one view.
struct ViewMatrices {
    view_from_world: DMat4,
    clip_from_world: DMat4,
    world_from_clip: DMat4,
    aspect: f64,
}

impl ViewMatrices {
    fn new(view: &View) -> Result<Self, riss_math::MathError> {
        let aspect = view.rect.viewport().aspect()?;
        let view_from_world = view.camera.view_from_world()?;
        let clip_from_world =
            view.camera.clip_from_view(aspect, DepthRange::ZeroToOne)? * view_from_world;
        let world_from_clip = clip_from_world.inverse();
        if !world_from_clip.is_finite() {
            return Err(riss_math::MathError::SingularMatrix);
        }
        Ok(Self {
            view_from_world,
            clip_from_world,
            world_from_clip,
            aspect,
        })
    }
}

fn view_record(view: &View, m: &ViewMatrices) -> ViewRecord {
    let r = view.rect;
    let clip_plane = match view.section {
        Some(plane) => {
            let normal = m.view_from_world.transform_vector3(plane.normal());
            let point = m
                .view_from_world
                .transform_point3(plane.normal() * plane.d());
            let normal = normal.normalize_or_zero();
            [
                normal.x as f32,
                normal.y as f32,
                normal.z as f32,
                normal.dot(point) as f32,
            ]
        }
        None => [0.0; 4],
    };
    let light = LIGHT_IN_VIEW.normalize().as_vec3();
    let mut record = ViewRecord {
        rect: [r.x as f32, r.y as f32, r.width as f32, r.height as f32],
        clip_plane,
        light: light.extend(0.0).to_array(),
        grid_fine: [0.0; 4],
        grid_coarse: [0.0; 4],
        axis_x: [0.0; 4],
        axis_y: [0.0; 4],
        axis_z: [0.0; 4],
        params: [1.0, 0.0, 0.0, 0.0],
        floor_right: [0.0; 4],
        floor_up: [0.0; 4],
        floor_forward: [0.0; 4],
        floor_eye: [0.0; 4],
        floor_eye_exact: [0.0; 4],
        flags: [
            match view.mode {
                RenderMode::Shaded => 0,
                RenderMode::Wireframe => 1,
                RenderMode::XRay => 2,
            },
            match view.shading {
                Shading::Smooth => 0,
                Shading::Flat => 1,
            },
            if view.camera.is_orthographic() {
                VIEW_ORTHOGRAPHIC
            } else {
                0
            },
            u32::from(view.overlays.grid),
        ],
    };
    if let Projection::Perspective { fovy, .. } = view.camera.projection
        && view.overlays.grid
    {
        // The floor grid: spacing from the scale at the focus distance (the camera
        // centre), fading out at twenty times that distance.
        let focus = view.camera.eye.distance(view.camera.center).max(1e-9);
        let tan_y = (fovy * 0.5).tan();
        let pixels_per_unit = f64::from(r.height) / (2.0 * focus * tan_y);
        if let Some(spacing) = grid_spacing(pixels_per_unit) {
            let right = m.view_from_world.row(0).truncate();
            let up = m.view_from_world.row(1).truncate();
            let forward = -m.view_from_world.row(2).truncate();
            let eye = view.camera.eye;
            let f = |v: DVec3, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
            record.floor_right = f(right * tan_y * m.aspect, spacing.minor);
            record.floor_up = f(up * tan_y, spacing.major);
            record.floor_forward = f(forward, focus * 20.0);
            record.floor_eye = f(
                DVec3::new(
                    eye.x.rem_euclid(spacing.major),
                    eye.y,
                    eye.z.rem_euclid(spacing.major),
                ),
                0.0,
            );
            record.floor_eye_exact = f(eye, 0.0);
            record.params = [GRID_DEPTH as f32, pixels_per_unit as f32, 0.0, 0.0];
        }
    }
    if let Projection::Orthographic { height, .. } = view.camera.projection {
        let half_height = height * 0.5;
        let half_width = half_height * m.aspect;
        let pixels_per_unit = f64::from(r.height) / height;
        if let Some(spacing) = grid_spacing(pixels_per_unit) {
            // Screen right and up in world space: the first two rows of view_from_world.
            let right = m.view_from_world.row(0).truncate();
            let up = m.view_from_world.row(1).truncate();
            let forward = -m.view_from_world.row(2).truncate();
            let a = view.camera.center.dot(right);
            let b = view.camera.center.dot(up);
            record.grid_fine = [
                a.rem_euclid(spacing.major) as f32,
                b.rem_euclid(spacing.major) as f32,
                half_width as f32,
                half_height as f32,
            ];
            record.grid_coarse = [
                a as f32,
                b as f32,
                spacing.minor as f32,
                spacing.major as f32,
            ];
            if view.overlays.axes {
                let axis = |e: DVec3| {
                    let in_plane = e.dot(forward).abs() < 1e-9;
                    [
                        e.dot(right) as f32,
                        e.dot(up) as f32,
                        if in_plane { 1.0 } else { 0.0 },
                        0.0,
                    ]
                };
                record.axis_x = axis(DVec3::X);
                record.axis_y = axis(DVec3::Y);
                record.axis_z = axis(DVec3::Z);
            }
            // In an orthographic view every plane parallel to the view plane projects
            // the same; the grid is drawn behind all geometry, so that it never cuts
            // through a model or shows over a face that lies in its plane.
            record.params = [GRID_DEPTH as f32, pixels_per_unit as f32, 0.0, 0.0];
        }
    }
    record
}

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

fn push_rect(out: &mut Vec<OverlayVertex>, min: DVec2, max: DVec2, color: [f32; 4]) {
    let corners = [min, DVec2::new(max.x, min.y), max, DVec2::new(min.x, max.y)];
    for i in [0, 1, 2, 0, 2, 3] {
        out.push(OverlayVertex {
            pixel: corners[i].as_vec2().to_array(),
            color,
        });
    }
}

fn build_overlay(out: &mut Vec<OverlayVertex>, view: &View, m: &ViewMatrices, list: &DrawList) {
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

fn layout_entry(
    binding: u32,
    ty: wgpu::BufferBindingType,
    has_dynamic_offset: bool,
    min_binding_size: Option<wgpu::BufferSize>,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset,
            min_binding_size,
        },
        count: None,
    }
}

fn create_frame_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    frame: &wgpu::Buffer,
    selection: &DynamicBuffer,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("riss frame"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: frame.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: selection.buffer.as_entire_binding(),
            },
        ],
    })
}

/// The draw and view record windows into the records buffer (dynamic offsets).
fn create_record_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    records: &DynamicBuffer,
) -> wgpu::BindGroup {
    let window = |size: usize| {
        wgpu::BindingResource::Buffer(wgpu::BufferBinding {
            buffer: &records.buffer,
            offset: 0,
            size: wgpu::BufferSize::new(size as u64),
        })
    };
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("riss records"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: window(size_of::<DrawRecord>()),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: window(size_of::<ViewRecord>()),
            },
        ],
    })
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

fn create_pipelines(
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
