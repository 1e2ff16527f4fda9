//! The views on the GPU inside egui: riss-render draws each pane into its own target in
//! an egui paint callback's `prepare`, and `paint` copies that target into egui's pass.
//! A pane is drawn again only when its key (editor revision, size) changed, so hovering
//! and panel work cost one copy per view, not a render.

use std::collections::HashMap;
use std::sync::Arc;

use riss_editor::ViewMode;
use riss_editor::files::MeshPrepare;
use riss_render::{Blitter, DrawList, MeshEdges, RenderError, RenderMode, Renderer, Target, View};
use riss_scene::{Mesh, MeshId, Scene};

use crate::draw_list::GpuScene;

/// The renderer's mode for the editor's view mode.
pub fn render_mode(mode: ViewMode) -> RenderMode {
    match mode {
        ViewMode::Shaded => RenderMode::Shaded,
        ViewMode::Wireframe => RenderMode::Wireframe,
        ViewMode::XRay => RenderMode::XRay,
    }
}

/// The editor's load hook: each loaded mesh's edges for the views, extracted on the
/// loader thread (extraction is most of an upload, which would otherwise run on the UI
/// thread in the first frame after a load).
#[derive(Debug, Clone, Copy, Default)]
pub struct ViewEdges;

impl MeshPrepare for ViewEdges {
    type Prepared = MeshEdges;
    fn prepare(&self, mesh: &Mesh) -> MeshEdges {
        riss_render::extract_edges(
            mesh.positions(),
            mesh.triangles(),
            riss_render::DEFAULT_CREASE_ANGLE,
        )
    }
}

/// Requests the device features riss-render needs when the adapter has them (the views
/// report the missing feature otherwise; the rest of the editor still works).
pub fn wgpu_setup() -> egui_wgpu::WgpuSetup {
    let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    setup.device_descriptor = Arc::new(|adapter| {
        let base = if adapter.get_info().backend == wgpu::Backend::Gl {
            wgpu::Limits::downlevel_webgl2_defaults()
        } else {
            wgpu::Limits::default()
        };
        wgpu::DeviceDescriptor {
            label: Some("riss editor device"),
            required_features: adapter.features() & Renderer::REQUIRED_FEATURES,
            required_limits: wgpu::Limits {
                max_texture_dimension_2d: 8192,
                ..base
            },
            ..Default::default()
        }
    });
    egui_wgpu::WgpuSetup::CreateNew(setup)
}

/// What the views keep on the GPU: the renderer, the uploaded meshes, a target per pane.
pub struct ViewResources {
    renderer: Renderer,
    blitter: Blitter,
    scene: GpuScene,
    scene_generation: u64,
    panes: [Option<PaneTarget>; 4],
    pending_edges: HashMap<MeshId, MeshEdges>,
    /// The last rendering error (shown in the window).
    pub last_error: Option<String>,
}

struct PaneTarget {
    target: Target,
    source: wgpu::BindGroup,
    drawn_key: Option<(u64, u64)>,
}

impl ViewResources {
    /// Builds the renderer on egui's device. The views draw in a format with the same sRGB
    /// encoding as egui's target, so the copy is exact.
    pub fn new(render_state: &egui_wgpu::RenderState) -> Result<Self, RenderError> {
        let format = if render_state.target_format.is_srgb() {
            wgpu::TextureFormat::Rgba8UnormSrgb
        } else {
            wgpu::TextureFormat::Rgba8Unorm
        };
        let renderer = Renderer::from_device(
            render_state.device.clone(),
            render_state.queue.clone(),
            format,
        )?;
        let blitter = Blitter::new(&render_state.device, render_state.target_format)?;
        Ok(Self {
            renderer,
            blitter,
            scene: GpuScene::default(),
            scene_generation: 0,
            panes: [None, None, None, None],
            pending_edges: HashMap::new(),
            last_error: None,
        })
    }

    /// Edges the loader extracted for the next document's meshes (used by its upload).
    pub fn set_pending_edges(&mut self, edges: impl IntoIterator<Item = (MeshId, MeshEdges)>) {
        self.pending_edges = edges.into_iter().collect();
    }

    /// Uploads the scene's meshes when the document changed (or new meshes appeared).
    pub fn sync_scene(&mut self, scene: &Scene, generation: u64) -> Result<(), RenderError> {
        if generation != self.scene_generation {
            self.scene = GpuScene::default();
            self.scene_generation = generation;
            for pane in self.panes.iter_mut().flatten() {
                pane.drawn_key = None;
            }
        }
        let result = self
            .scene
            .sync_with_edges(&self.renderer, scene, &mut self.pending_edges);
        self.pending_edges.clear();
        result
    }

    /// The uploaded meshes (to build draw lists with).
    pub fn gpu_scene(&self) -> &GpuScene {
        &self.scene
    }

    fn prepare(&mut self, callback: &PaneCallback) -> Result<(), RenderError> {
        let [width, height] = callback.size;
        let slot = &mut self.panes[callback.pane];
        if slot
            .as_ref()
            .is_none_or(|p| p.target.width() != width || p.target.height() != height)
        {
            let target = self.renderer.create_target(width, height)?;
            let source = self.blitter.bind(self.renderer.device(), &target);
            *slot = Some(PaneTarget {
                target,
                source,
                drawn_key: None,
            });
        }
        let Some(pane) = slot.as_mut() else {
            return Ok(());
        };
        let key = (
            callback.revision,
            u64::from(width) << 32 | u64::from(height),
        );
        if pane.drawn_key != Some(key) {
            self.renderer.render(
                &pane.target,
                &callback.list,
                std::slice::from_ref(&callback.view),
            )?;
            pane.drawn_key = Some(key);
        }
        Ok(())
    }
}

/// One pane's paint callback.
pub struct PaneCallback {
    /// Which pane (0..4).
    pub pane: usize,
    /// The editor revision the list and view belong to.
    pub revision: u64,
    /// What to draw (shared by the four panes).
    pub list: Arc<DrawList>,
    /// The pane's view; its rect covers the whole target.
    pub view: View,
    /// The target size in physical pixels.
    pub size: [u32; 2],
}

impl egui_wgpu::CallbackTrait for PaneCallback {
    fn prepare(
        &self,
        _device: &wgpu::Device,
        _queue: &wgpu::Queue,
        _screen_descriptor: &egui_wgpu::ScreenDescriptor,
        _egui_encoder: &mut wgpu::CommandEncoder,
        callback_resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        if let Some(resources) = callback_resources.get_mut::<ViewResources>()
            && let Err(e) = resources.prepare(self)
        {
            resources.last_error = Some(e.to_string());
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        callback_resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(resources) = callback_resources.get::<ViewResources>() else {
            return;
        };
        if let Some(Some(pane)) = resources.panes.get(self.pane)
            && pane.drawn_key.is_some()
        {
            resources.blitter.draw(render_pass, &pane.source);
        }
    }
}
