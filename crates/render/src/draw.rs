//! What the renderer draws: a plain draw list (no scene graph) and the views.

use std::sync::Arc;

use glam::{DAffine3, DVec3};
use riss_math::{Camera, DAabb, Plane, Viewport};

use crate::GpuMesh;

/// A set of triangle indices of one mesh as a bit set (bit `t % 32` of word `t / 32`),
/// the layout of the selection storage buffer the fragment stage reads.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TriangleBits {
    words: Vec<u32>,
}

impl TriangleBits {
    /// The empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// The set of the given triangle indices.
    pub fn from_indices(indices: impl IntoIterator<Item = u32>) -> Self {
        let mut bits = Self::new();
        for t in indices {
            bits.insert(t);
        }
        bits
    }

    /// Adds a triangle.
    pub fn insert(&mut self, triangle: u32) {
        let word = (triangle / 32) as usize;
        if word >= self.words.len() {
            self.words.resize(word + 1, 0);
        }
        self.words[word] |= 1 << (triangle % 32);
    }

    /// Whether the triangle is in the set.
    pub fn contains(&self, triangle: u32) -> bool {
        self.words
            .get((triangle / 32) as usize)
            .is_some_and(|w| w & (1 << (triangle % 32)) != 0)
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.words.iter().all(|&w| w == 0)
    }

    /// The words as uploaded.
    pub fn words(&self) -> &[u32] {
        &self.words
    }
}

/// One drawn mesh instance: what the app derives from a scene node.
#[derive(Debug, Clone)]
pub struct DrawItem {
    /// The uploaded mesh.
    pub mesh: GpuMesh,
    /// world_from_local in f64; composed with each view's clip_from_world in f64 before
    /// it is cast to f32, so instances far from the origin do not jitter.
    pub world_from_local: DAffine3,
    /// Linear RGBA base colour.
    pub color: [f32; 4],
    /// The node's pick index: the id buffer holds `[pick_id + 1, triangle]`
    /// ([`riss_math::PickId::to_rg32`]). At most `u32::MAX - 1`.
    pub pick_id: u32,
    /// The node is selected: tinted, and its edges drawn in the highlight colour.
    pub selected: bool,
    /// Selected triangles of this node, highlighted.
    pub selected_triangles: Option<Arc<TriangleBits>>,
    /// The triangle under the cursor, highlighted.
    pub hovered_triangle: Option<u32>,
    /// The item's box in world space, for frustum culling (conservative: it must contain
    /// the mesh as transformed).
    pub world_aabb: DAabb,
}

impl DrawItem {
    /// An item with no highlights; its world box is the mesh box through the transform.
    pub fn new(mesh: GpuMesh, world_from_local: DAffine3, color: [f32; 4], pick_id: u32) -> Self {
        let world_aabb = mesh.local_aabb().as_daabb().transformed(&world_from_local);
        Self {
            mesh,
            world_from_local,
            color,
            pick_id,
            selected: false,
            selected_triangles: None,
            hovered_triangle: None,
            world_aabb,
        }
    }
}

/// Everything the views show.
#[derive(Debug, Clone, Default)]
pub struct DrawList {
    /// The mesh instances.
    pub items: Vec<DrawItem>,
    /// Where the last pick hit, in world space: marked with a small cross in every view.
    pub picked_point: Option<DVec3>,
}

/// How a view draws triangles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RenderMode {
    /// Lit, depth-tested triangles with feature edges drawn over them.
    #[default]
    Shaded,
    /// Every triangle edge; edges behind surfaces faint. Triangles go only into the id
    /// buffer (so picking still works).
    Wireframe,
    /// See-through triangles (no depth test, no depth write) with their feature edges;
    /// edges behind surfaces faint. Ids and depth are those of the nearest surface.
    XRay,
}

/// How a view computes normals for lighting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Shading {
    /// Interpolated vertex normals.
    #[default]
    Smooth,
    /// One normal per triangle, from screen-space derivatives.
    Flat,
}

/// A rectangle of the render target in whole pixels (top-left origin).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelRect {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width (>= 1).
    pub width: u32,
    /// Height (>= 1).
    pub height: u32,
}

impl PixelRect {
    /// A rectangle.
    pub fn new(x: u32, y: u32, width: u32, height: u32) -> Self {
        Self {
            x,
            y,
            width,
            height,
        }
    }

    /// The whole `width` x `height` target.
    pub fn full(width: u32, height: u32) -> Self {
        Self::new(0, 0, width, height)
    }

    /// The same rectangle as a riss-math viewport (for projecting and picking).
    pub fn viewport(&self) -> Viewport {
        Viewport::new(
            f64::from(self.x),
            f64::from(self.y),
            f64::from(self.width),
            f64::from(self.height),
        )
    }

    /// Whether pixel (x, y) lies inside.
    pub fn contains(&self, x: u32, y: u32) -> bool {
        x >= self.x
            && y >= self.y
            && u64::from(x) < u64::from(self.x) + u64::from(self.width)
            && u64::from(y) < u64::from(self.y) + u64::from(self.height)
    }

    /// The four quadrants of a `width` x `height` target, in the order top-left,
    /// top-right, bottom-left, bottom-right. With an odd size the right column and
    /// bottom row are one pixel larger. Each side must be at least 2.
    pub fn quadrants(width: u32, height: u32) -> [PixelRect; 4] {
        let left = width / 2;
        let top = height / 2;
        [
            PixelRect::new(0, 0, left, top),
            PixelRect::new(left, 0, width - left, top),
            PixelRect::new(0, top, left, height - top),
            PixelRect::new(left, top, width - left, height - top),
        ]
    }
}

/// Which overlays a view draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Overlays {
    /// Grid on the view plane through the origin (orthographic views only).
    pub grid: bool,
    /// The world axes in the grid plane (orthographic views only).
    pub axes: bool,
    /// The small axis triad in the lower-left corner.
    pub triad: bool,
    /// A one-pixel frame around the view's rectangle.
    pub border: bool,
    /// The marker at [`DrawList::picked_point`].
    pub picked_point: bool,
}

impl Default for Overlays {
    fn default() -> Self {
        Self {
            grid: true,
            axes: true,
            triad: true,
            border: true,
            picked_point: true,
        }
    }
}

/// One view: a camera drawing into a rectangle of the target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// The camera (its projection decides orthographic or perspective).
    pub camera: Camera,
    /// Where in the target the view draws.
    pub rect: PixelRect,
    /// Shaded, wireframe or x-ray.
    pub mode: RenderMode,
    /// Smooth or flat normals.
    pub shading: Shading,
    /// A section plane in world space: everything on its positive side (where its normal
    /// points, signed distance > 0) is cut away, in the image and in the id buffer. This
    /// is the side riss-scene's `PickOptions::clip_plane` makes CPU picks ignore.
    pub section: Option<Plane>,
    /// Grid, axes, triad, border, pick marker.
    pub overlays: Overlays,
}

impl View {
    /// A shaded, smooth view with every overlay and no section.
    pub fn new(camera: Camera, rect: PixelRect) -> Self {
        Self {
            camera,
            rect,
            mode: RenderMode::Shaded,
            shading: Shading::Smooth,
            section: None,
            overlays: Overlays::default(),
        }
    }
}
