//! The renderer: one public face over device choice ([`crate::device`]), targets
//! ([`crate::target`]), the culling plan ([`crate::plan`]), uniforms, pipelines, pass
//! encoding ([`crate::encode`]) and readback ([`crate::readback`]).

use std::sync::atomic::{AtomicU64, Ordering};

use crate::device::{self, HeadlessOptions, block_on};
use crate::pipelines::{self, Pipelines};
use crate::uniforms::{self, Uniforms};
use crate::{
    DrawList, Frame, GpuMesh, MeshData, MeshEdges, PickImage, RenderError, RenderStats,
    RenderedView, RgbaImage, Target, View, plan, readback, target,
};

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
    pipelines: Pipelines,
    uniforms: Uniforms,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("color_format", &self.color_format)
            .field("adapter", &self.adapter_info.as_ref().map(|a| &a.name))
            .finish()
    }
}

impl Renderer {
    /// Device features riss-render needs: `PRIMITIVE_INDEX` (the triangle index in the
    /// fragment stage, for the select buffer and triangle highlights). A device given to
    /// [`Renderer::from_device`] must have them; lavapipe and desktop Vulkan, Metal and
    /// DirectX 12 drivers do.
    pub const REQUIRED_FEATURES: wgpu::Features = device::REQUIRED_FEATURES;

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
        let (device, queue, info) = device::request_headless(options)?;
        let mut renderer = Self::from_device(device, queue, device::HEADLESS_COLOR_FORMAT)?;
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
        device::check(&device, color_format)?;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let uniforms = Uniforms::new(&device);
        let pipelines = pipelines::create(
            &device,
            &uniforms.frame_layout,
            &uniforms.record_layout,
            color_format,
        );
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
            pipelines,
            uniforms,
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
        target::create(&self.device, self.color_format, width, height)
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
        let plan = plan::plan(target.width, target.height, list, views)?;
        let frame = uniforms::frame_uniform(target.width, target.height, self.color_format);
        let offsets = self
            .uniforms
            .write(&self.device, &self.queue, &frame, &plan);
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("riss frame"),
            });
        crate::encode::encode_views(
            &mut encoder,
            target,
            list,
            &plan,
            &self.pipelines,
            &self.uniforms,
            offsets,
        );
        self.queue.submit([encoder.finish()]);
        Ok(plan.stats)
    }

    /// The views as they will be rendered (matrices in f64), for unprojecting.
    pub fn rendered_views(&self, views: &[View]) -> Result<Vec<RenderedView>, RenderError> {
        readback::rendered_views(views)
    }

    /// Reads the colour image back (RGBA8, sRGB-encoded as the target stores it; BGRA
    /// targets are swizzled to RGBA).
    pub fn read_color(&self, target: &Target) -> Result<RgbaImage, RenderError> {
        readback::read_color(&self.device, &self.queue, self.color_format, target)
    }

    /// Reads the whole select buffer back: ids and unbiased depth.
    pub fn read_picks(&self, target: &Target) -> Result<PickImage, RenderError> {
        readback::read_picks(&self.device, &self.queue, target)
    }

    /// Reads one pixel of the select buffer: `([node + 1, triangle], depth)`.
    pub fn read_pick_pixel(
        &self,
        target: &Target,
        x: u32,
        y: u32,
    ) -> Result<([u32; 2], f32), RenderError> {
        readback::read_pick_pixel(&self.device, &self.queue, target, x, y)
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

    /// Waits until the GPU has finished all submitted work (for timing).
    pub fn wait_idle(&self) -> Result<(), RenderError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| RenderError::Gpu(e.to_string()))
    }
}
