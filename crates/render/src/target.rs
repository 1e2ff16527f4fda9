//! Render targets: colour, the select buffer (ids), the unbiased depth beside the ids,
//! and the depth buffer, all of one size.

use crate::RenderError;

/// The format of the select buffer: `[node + 1, triangle]` per pixel.
pub const ID_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rg32Uint;
/// The format of the unbiased surface depth written beside the ids.
pub const PICK_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;
/// The depth buffer format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A render target: colour, select buffer (ids), unbiased depth beside the ids, and the
/// depth buffer, all of one size.
#[derive(Debug)]
pub struct Target {
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) color: wgpu::Texture,
    pub(crate) color_view: wgpu::TextureView,
    pub(crate) ids: wgpu::Texture,
    pub(crate) ids_view: wgpu::TextureView,
    pub(crate) pick_depth: wgpu::Texture,
    pub(crate) pick_depth_view: wgpu::TextureView,
    pub(crate) depth_view: wgpu::TextureView,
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

/// A target of the given size on `device`, its colour in `color_format`.
pub(crate) fn create(
    device: &wgpu::Device,
    color_format: wgpu::TextureFormat,
    width: u32,
    height: u32,
) -> Result<Target, RenderError> {
    let max = device.limits().max_texture_dimension_2d;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(RenderError::InvalidSize { width, height, max });
    }
    let texture = |label, format, usage| {
        device.create_texture(&wgpu::TextureDescriptor {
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
        color_format,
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
