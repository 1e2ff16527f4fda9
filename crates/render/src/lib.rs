//! riss-render: the wgpu renderer of riss's four views, headless or on a given device.
//!
//! The renderer knows no scene graph. The app turns its scene into a [`DrawList`]: one
//! [`DrawItem`] per drawn mesh instance, with a [`GpuMesh`] handle (uploaded once and
//! shared), `world_from_local` in f64, a colour, the node's pick id, highlight flags and
//! its world box. Each [`View`] has its own [`riss_math::Camera`], rectangle of the
//! target, [`RenderMode`], [`Shading`] and optional section plane.
//!
//! What is drawn, per view:
//! - depth-tested triangles lit by a headlight (smooth or flat), back faces visible and
//!   tinted (mirrored items flip their winding and are handled), feature edges (boundary,
//!   creases over 60 degrees) drawn over them as lines, the triangles pushed back by a
//!   depth bias; wireframe (all edges) and x-ray (see-through) modes;
//! - for orthographic views, a grid on the view plane through the origin whose spacing
//!   follows the zoom ([`grid_spacing`]) and the world axes (X red, Y green, Z blue);
//!   for perspective views, a floor grid on the world plane y = 0 with the X and Z axes,
//!   spaced for the focus distance and fading towards the horizon; an axis triad in the
//!   lower-left corner of every view;
//! - highlights: the selected node (tint, edges in the highlight colour), selected
//!   triangles (a bit set indexed by the fragment's primitive index), the hovered
//!   triangle, a cross at the last picked point;
//! - a section: fragments on the positive side of the view's plane are discarded, the
//!   side CPU picks ignore with the same plane.
//!
//! Items are culled per view against [`riss_math::Frustum`]. For every draw and view,
//! `clip_from_local = clip_from_world * world_from_local` is composed in f64 and only then
//! cast to f32, so nodes far from the origin do not jitter.
//!
//! Alongside the colour image every frame writes the select buffer: an `Rg32Uint` target
//! of [`riss_math::PickId::to_rg32`] values (`[node + 1, triangle]`, 0 = background) and
//! the surface's window depth. [`Frame::pick`] reads a pixel and unprojects its depth with
//! the view's f64 inverse `clip_from_world`.
//!
//! Headless use (tests, the `riss render` command line):
//!
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use glam::{DVec3, Vec3};
//! use riss_math::{Camera, Projection};
//! use riss_render::{DrawItem, DrawList, MeshData, PixelRect, Renderer, View};
//! let camera = Camera {
//!     eye: DVec3::new(0.0, 0.0, 5.0),
//!     center: DVec3::ZERO,
//!     up: DVec3::Y,
//!     projection: Projection::Orthographic { height: 4.0, near: 0.1, far: 10.0, shear: glam::DVec2::ZERO },
//! };
//! let positions = [Vec3::ZERO, Vec3::X, Vec3::Y];
//! let mut renderer = Renderer::new_headless_cpu()?;
//! let mesh = renderer.upload_mesh(&MeshData { positions: &positions, triangles: &[[0, 1, 2]], normals: None })?;
//! let list = DrawList {
//!     items: vec![DrawItem::new(mesh, glam::DAffine3::IDENTITY, [0.8, 0.8, 0.8, 1.0], 0)],
//!     picked_point: None,
//! };
//! let views = [View::new(camera, PixelRect::full(64, 48))];
//! let frame = renderer.render_offscreen(&list, &views, 64, 48)?;
//! // The triangle covers the pixel right of and above the centre.
//! assert_eq!(frame.pick(36, 20).map(|p| p.id.triangle), Some(0));
//! frame.image.write_png(std::fs::File::create(std::env::temp_dir().join("riss-doc.png"))?)?;
//! # Ok(()) }
//! ```

mod blit;
mod device;
mod draw;
mod encode;
mod gpu;
mod grid;
mod image;
mod mesh;
mod overlay;
pub mod pipelines;
mod plan;
mod readback;
mod renderer;
pub mod shaders;
mod target;
#[cfg(test)]
mod test_support;
mod uniforms;

pub use blit::Blitter;
pub use device::{HEADLESS_COLOR_FORMAT, HeadlessOptions};
pub use draw::{DrawItem, DrawList, Overlays, PixelRect, RenderMode, Shading, TriangleBits, View};
pub use gpu::STRUCT_SIZES;
pub use grid::{GridSpacing, MIN_LINE_PIXELS, grid_spacing};
pub use image::{ImageDiff, RgbaImage};
pub use mesh::{DEFAULT_CREASE_ANGLE, GpuMesh, MeshData, MeshEdges, extract_edges};
pub use plan::{RenderStats, ViewStats};
pub use readback::{Frame, GpuPick, PickImage, RenderedView};
pub use renderer::Renderer;
pub use target::{DEPTH_FORMAT, ID_FORMAT, PICK_DEPTH_FORMAT, Target};

/// Why rendering failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter with the needed features; the message says how to get lavapipe.
    #[error(
        "no GPU adapter that riss-render can use ({details}). riss renders on a Vulkan, \
         Metal or DirectX 12 GPU, or on Mesa's CPU Vulkan driver (lavapipe): on Debian or \
         Ubuntu install the package mesa-vulkan-drivers (apt-get install mesa-vulkan-drivers)"
    )]
    NoAdapter {
        /// What was found instead.
        details: String,
    },
    /// The adapter refused to create a device.
    #[error("cannot create the GPU device on {0}")]
    RequestDevice(String),
    /// A device given to [`Renderer::from_device`] lacks features.
    #[error(
        "the GPU device lacks features riss-render needs: {0} (request \
         Renderer::REQUIRED_FEATURES when creating it)"
    )]
    MissingFeatures(String),
    /// The colour format is not one riss-render draws into.
    #[error("unsupported colour format {0:?}: use Rgba8 or Bgra8, Unorm or UnormSrgb")]
    UnsupportedFormat(wgpu::TextureFormat),
    /// Mesh data that cannot be uploaded.
    #[error("invalid mesh: {0}")]
    InvalidMesh(String),
    /// A draw item's mesh was uploaded by another renderer (another device).
    #[error("draw item {index}: its mesh was uploaded by another renderer")]
    ForeignMesh {
        /// The item's index in the draw list.
        index: usize,
    },
    /// A target size of zero or beyond the device's limit.
    #[error("invalid target size {width}x{height} (each side 1..={max})")]
    InvalidSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// The device's largest texture side.
        max: u32,
    },
    /// A view that cannot be drawn into the target.
    #[error("view {index}: {message}")]
    InvalidView {
        /// The view's index.
        index: usize,
        /// What is wrong.
        message: String,
    },
    /// A view's camera has no valid matrices.
    #[error("view {index}: camera: {source}")]
    Camera {
        /// The view's index.
        index: usize,
        /// What riss-math refused.
        source: riss_math::MathError,
    },
    /// wgpu reported an error (validation, out of memory).
    #[error("GPU error: {0}")]
    Gpu(String),
    /// Copying or mapping the image back failed.
    #[error("reading the image back failed: {0}")]
    Readback(String),
    /// Encoding or decoding a PNG failed.
    #[error("PNG: {0}")]
    Png(String),
}
