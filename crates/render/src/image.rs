//! Colour images (RGBA8, sRGB) as read back from the GPU, PNG files, and a tolerant
//! comparison for golden tests.

use std::io::{BufRead, Seek, Write};

use crate::RenderError;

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
