//! Reading a target back: the colour image, the select buffer (ids and unbiased depth)
//! whole or one pixel, the views' f64 matrices, and [`Frame::pick`], which unprojects a
//! pixel's depth in its view.

use std::sync::mpsc;

use glam::{DMat4, DVec3};
use riss_math::{Camera, DepthRange, PickId, viewport::unproject_with_inverse};

use crate::target::Target;
use crate::uniforms::ViewMatrices;
use crate::{PixelRect, RenderError, RenderStats, RgbaImage, View};

/// The select buffer read back: `[node + 1, triangle]` per pixel
/// ([`PickId::to_rg32`]; 0 in the first channel is the background) and the window depth
/// of the surface in [0, 1] (1 for the background).
#[derive(Debug, Clone, PartialEq)]
pub struct PickImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Row by row.
    pub ids: Vec<[u32; 2]>,
    /// Row by row, window depth (z in [0, 1] of the view's `_zo` projection), without
    /// the depth bias that pushes triangles behind their edges.
    pub depth: Vec<f32>,
}

impl PickImage {
    /// The raw id pair at (x, y), `None` outside the image.
    pub fn raw(&self, x: u32, y: u32) -> Option<[u32; 2]> {
        (x < self.width && y < self.height)
            .then(|| self.ids[y as usize * self.width as usize + x as usize])
    }

    /// The pick id at (x, y): `None` for the background or outside the image.
    pub fn id(&self, x: u32, y: u32) -> Option<PickId> {
        self.raw(x, y).and_then(PickId::from_rg32)
    }

    /// The window depth at (x, y) (1 for the background), `None` outside the image.
    pub fn depth_at(&self, x: u32, y: u32) -> Option<f32> {
        (x < self.width && y < self.height)
            .then(|| self.depth[y as usize * self.width as usize + x as usize])
    }
}

/// A view as it was rendered: its rectangle and the f64 matrices its pixels came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderedView {
    /// The view's rectangle in the target.
    pub rect: PixelRect,
    /// Its camera.
    pub camera: Camera,
    /// clip_from_world for the rectangle's aspect, z in [0, 1].
    pub clip_from_world: DMat4,
    /// Its inverse.
    pub world_from_clip: DMat4,
}

impl RenderedView {
    /// The world point seen at pixel (x, y) with window depth `depth`: the pixel's centre
    /// (x + 0.5, y + 0.5) and the depth unprojected with the f64 inverse of
    /// clip_from_world ([`unproject_with_inverse`], z in [0, 1]).
    pub fn unproject(&self, x: u32, y: u32, depth: f32) -> Option<DVec3> {
        let window = DVec3::new(f64::from(x) + 0.5, f64::from(y) + 0.5, f64::from(depth));
        unproject_with_inverse(
            window,
            &self.world_from_clip,
            &self.rect.viewport(),
            DepthRange::ZeroToOne,
        )
    }
}

/// What the select buffer says about one pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpuPick {
    /// The index of the view the pixel belongs to.
    pub view: usize,
    /// The node and triangle.
    pub id: PickId,
    /// The window depth.
    pub depth: f32,
    /// The depth unprojected to world space (f64).
    pub point_in_world: DVec3,
}

/// An offscreen render read back: the image, the select buffer and the views.
#[derive(Debug, Clone)]
pub struct Frame {
    /// The colour image.
    pub image: RgbaImage,
    /// Ids and depth.
    pub picks: PickImage,
    /// The views in the order they were given.
    pub views: Vec<RenderedView>,
    /// What each view drew.
    pub stats: RenderStats,
}

impl Frame {
    /// The index of the view whose rectangle contains pixel (x, y) (the last one, if
    /// rectangles overlap).
    pub fn view_at(&self, x: u32, y: u32) -> Option<usize> {
        self.views.iter().rposition(|v| v.rect.contains(x, y))
    }

    /// The select buffer at pixel (x, y), with the depth unprojected in that pixel's view.
    /// `None` for the background or a pixel outside every view.
    pub fn pick(&self, x: u32, y: u32) -> Option<GpuPick> {
        let view = self.view_at(x, y)?;
        let id = self.picks.id(x, y)?;
        let depth = self.picks.depth_at(x, y)?;
        let point_in_world = self.views[view].unproject(x, y, depth)?;
        Some(GpuPick {
            view,
            id,
            depth,
            point_in_world,
        })
    }
}

/// The views as they will be rendered (matrices in f64), for unprojecting.
pub(crate) fn rendered_views(views: &[View]) -> Result<Vec<RenderedView>, RenderError> {
    views
        .iter()
        .enumerate()
        .map(|(index, view)| {
            let m =
                ViewMatrices::new(view).map_err(|source| RenderError::Camera { index, source })?;
            Ok(RenderedView {
                rect: view.rect,
                camera: view.camera,
                clip_from_world: m.clip_from_world,
                world_from_clip: m.world_from_clip,
            })
        })
        .collect()
}

/// Reads the colour image back (RGBA8; BGRA formats are swizzled to RGBA).
pub(crate) fn read_color(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    color_format: wgpu::TextureFormat,
    target: &Target,
) -> Result<RgbaImage, RenderError> {
    let bytes = read_texture(
        device,
        queue,
        &target.color,
        4,
        (0, 0),
        (target.width, target.height),
    )?;
    let mut data = bytes;
    if matches!(
        color_format,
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
pub(crate) fn read_picks(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    target: &Target,
) -> Result<PickImage, RenderError> {
    let size = (target.width, target.height);
    let ids = read_texture(device, queue, &target.ids, 8, (0, 0), size)?;
    let depth = read_texture(device, queue, &target.pick_depth, 4, (0, 0), size)?;
    Ok(PickImage {
        width: target.width,
        height: target.height,
        ids: bytemuck::pod_collect_to_vec(&ids),
        depth: bytemuck::pod_collect_to_vec(&depth),
    })
}

/// Reads one pixel of the select buffer: `([node + 1, triangle], depth)`.
pub(crate) fn read_pick_pixel(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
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
    let ids = read_texture(device, queue, &target.ids, 8, (x, y), (1, 1))?;
    let depth = read_texture(device, queue, &target.pick_depth, 4, (x, y), (1, 1))?;
    let ids: Vec<u32> = bytemuck::pod_collect_to_vec(&ids);
    let depth: Vec<f32> = bytemuck::pod_collect_to_vec(&depth);
    Ok(([ids[0], ids[1]], depth[0]))
}

/// Copies a region of a texture into tightly packed bytes.
fn read_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    bytes_per_pixel: u32,
    origin: (u32, u32),
    size: (u32, u32),
) -> Result<Vec<u8>, RenderError> {
    let (width, height) = size;
    let row = width * bytes_per_pixel;
    let padded_row =
        row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("riss readback"),
        size: u64::from(padded_row) * u64::from(height),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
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
    queue.submit([encoder.finish()]);
    let (sender, receiver) = mpsc::channel();
    buffer.map_async(wgpu::MapMode::Read, .., move |result| {
        let _ = sender.send(result);
    });
    device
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{bare_view, front};

    /// A 40x20 frame of two views side by side, Front views centred on x = 0 and x = 100,
    /// with `ids` and `depth` at the given pixels (everything else background).
    fn frame(hits: &[(u32, u32, PickId, f32)]) -> Frame {
        let (width, height) = (40, 20);
        let views = [
            bare_view(front(DVec3::ZERO, 2.0), PixelRect::new(0, 0, 20, 20)),
            bare_view(
                front(DVec3::new(100.0, 0.0, 0.0), 2.0),
                PixelRect::new(20, 0, 20, 20),
            ),
        ];
        let mut picks = PickImage {
            width,
            height,
            ids: vec![[0, 0]; 800],
            depth: vec![1.0; 800],
        };
        for &(x, y, id, depth) in hits {
            let i = (y * width + x) as usize;
            picks.ids[i] = id.to_rg32().unwrap();
            picks.depth[i] = depth;
        }
        Frame {
            image: RgbaImage {
                width,
                height,
                data: vec![0; 3200],
            },
            picks,
            views: rendered_views(&views).unwrap(),
            stats: RenderStats::default(),
        }
    }

    #[test]
    fn a_pick_unprojects_the_pixel_depth_in_the_view_it_lies_in() {
        let id = PickId {
            node: 3,
            triangle: 17,
        };
        let frame = frame(&[(5, 12, id, 0.25), (25, 12, id, 0.25)]);
        let left = frame.pick(5, 12).unwrap();
        let right = frame.pick(25, 12).unwrap();
        assert_eq!((left.view, left.id, left.depth), (0, id, 0.25));
        assert_eq!(right.view, 1);
        // Ten pixels per unit: pixel centre (5.5, 12.5) is 0.45 left of and 0.25 below
        // the centre; depth 0.25 of near 0.1 .. far 100 from the eye at z = 10.
        let z = 10.0 - (0.1 + 0.25 * (100.0 - 0.1));
        for (pick, centre_x) in [(left, 0.0), (right, 100.0)] {
            let expected = DVec3::new(centre_x - 0.45, -0.25, z);
            assert!(
                (pick.point_in_world - expected).length() < 1e-6,
                "{} vs {expected}",
                pick.point_in_world
            );
            // And it projects back to the pixel's centre at its depth.
            let view = &frame.views[pick.view];
            let window = riss_math::project(
                pick.point_in_world,
                &view.clip_from_world,
                &view.rect.viewport(),
                DepthRange::ZeroToOne,
            )
            .unwrap();
            let x = if pick.view == 0 { 5.5 } else { 25.5 };
            assert!(
                (window - DVec3::new(x, 12.5, 0.25)).length() < 1e-9,
                "{window}"
            );
        }
    }

    #[test]
    fn the_background_and_pixels_outside_every_view_pick_nothing() {
        let frame = frame(&[]);
        assert_eq!(frame.pick(5, 5), None);
        assert_eq!(frame.view_at(5, 5), Some(0));
        assert_eq!(frame.view_at(39, 19), Some(1));
        assert_eq!(frame.view_at(40, 0), None);
        assert_eq!(frame.pick(40, 0), None);
        assert_eq!(frame.picks.raw(0, 20), None);
    }
}
