//! Images read back from the GPU: colour (RGBA8, sRGB) and the select buffer (ids and
//! depth), PNG files, and a tolerant comparison for golden tests.

use std::io::{BufRead, Seek, Write};

use glam::{DMat4, DVec3};
use riss_math::{Camera, DepthRange, PickId, viewport::unproject_with_inverse};

use crate::{PixelRect, RenderError};

/// An 8-bit RGBA image, rows from the top, sRGB-encoded (as PNG stores it).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbaImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 4` bytes, row by row.
    pub data: Vec<u8>,
}

impl RgbaImage {
    /// The pixel at column x, row y.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = ((y as usize) * (self.width as usize) + x as usize) * 4;
        [
            self.data[i],
            self.data[i + 1],
            self.data[i + 2],
            self.data[i + 3],
        ]
    }

    /// Writes the image as a PNG (sRGB chunk set).
    pub fn write_png(&self, writer: impl Write) -> Result<(), RenderError> {
        let mut encoder = png::Encoder::new(writer, self.width, self.height);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let mut writer = encoder
            .write_header()
            .map_err(|e| RenderError::Png(e.to_string()))?;
        writer
            .write_image_data(&self.data)
            .map_err(|e| RenderError::Png(e.to_string()))?;
        writer.finish().map_err(|e| RenderError::Png(e.to_string()))
    }

    /// Reads an 8-bit RGB or RGBA PNG (RGB gets alpha 255).
    pub fn read_png(reader: impl BufRead + Seek) -> Result<Self, RenderError> {
        let png_error = |e: png::DecodingError| RenderError::Png(e.to_string());
        let mut decoder = png::Decoder::new(reader);
        decoder.set_transformations(png::Transformations::EXPAND);
        let mut reader = decoder.read_info().map_err(png_error)?;
        let size = reader
            .output_buffer_size()
            .ok_or_else(|| RenderError::Png("image too large".into()))?;
        let mut buffer = vec![0; size];
        let info = reader.next_frame(&mut buffer).map_err(png_error)?;
        buffer.truncate(info.buffer_size());
        if info.bit_depth != png::BitDepth::Eight {
            return Err(RenderError::Png(format!(
                "expected 8 bits per channel, got {:?}",
                info.bit_depth
            )));
        }
        let data = match info.color_type {
            png::ColorType::Rgba => buffer,
            png::ColorType::Rgb => buffer
                .chunks_exact(3)
                .flat_map(|c| [c[0], c[1], c[2], 255])
                .collect(),
            other => {
                return Err(RenderError::Png(format!(
                    "expected an RGB or RGBA image, got {other:?}"
                )));
            }
        };
        Ok(Self {
            width: info.width,
            height: info.height,
            data,
        })
    }

    /// Compares two images pixel by pixel: a pixel differs when any channel differs by
    /// more than `channel_tolerance`. `None` when the sizes differ.
    pub fn diff(&self, other: &RgbaImage, channel_tolerance: u8) -> Option<ImageDiff> {
        if self.width != other.width || self.height != other.height {
            return None;
        }
        let mut differing = 0;
        let mut max_channel = 0;
        let mut sum = 0u64;
        for (a, b) in self.data.chunks_exact(4).zip(other.data.chunks_exact(4)) {
            let d = a
                .iter()
                .zip(b)
                .map(|(x, y)| x.abs_diff(*y))
                .max()
                .unwrap_or(0);
            max_channel = max_channel.max(d);
            sum += u64::from(d);
            if d > channel_tolerance {
                differing += 1;
            }
        }
        let pixels = (self.width as usize * self.height as usize).max(1);
        Some(ImageDiff {
            differing_pixels: differing,
            differing_fraction: differing as f64 / pixels as f64,
            max_channel_difference: max_channel,
            mean_channel_difference: sum as f64 / pixels as f64,
        })
    }
}

/// The result of [`RgbaImage::diff`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageDiff {
    /// Pixels with a channel beyond the tolerance.
    pub differing_pixels: usize,
    /// The same as a fraction of all pixels.
    pub differing_fraction: f64,
    /// The largest difference of any channel.
    pub max_channel_difference: u8,
    /// The mean over pixels of the largest channel difference.
    pub mean_channel_difference: f64,
}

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
    pub point_world: DVec3,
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
    pub stats: crate::RenderStats,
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
        let point_world = self.views[view].unproject(x, y, depth)?;
        Some(GpuPick {
            view,
            id,
            depth,
            point_world,
        })
    }
}
