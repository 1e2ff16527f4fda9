//! The structs the shaders read, `#[repr(C)]` with bytemuck, mirroring
//! `shaders/common.wgsl`. Their sizes are asserted here and compared with naga's layout
//! of the WGSL structs in `tests/shaders.rs`.

use bytemuck::{Pod, Zeroable};

/// Per-frame uniform (`FrameUniform` in WGSL).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub(crate) struct FrameUniform {
    pub target_size: [f32; 2],
    pub encode_srgb: u32,
    pub pad: u32,
}

/// Per-view record (`ViewRecord` in WGSL).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub(crate) struct ViewRecord {
    pub rect: [f32; 4],
    pub clip_plane: [f32; 4],
    pub light: [f32; 4],
    pub grid_fine: [f32; 4],
    pub grid_coarse: [f32; 4],
    pub axis_x: [f32; 4],
    pub axis_y: [f32; 4],
    pub axis_z: [f32; 4],
    pub params: [f32; 4],
    pub flags: [u32; 4],
    pub floor_right: [f32; 4],
    pub floor_up: [f32; 4],
    pub floor_forward: [f32; 4],
    pub floor_eye: [f32; 4],
    pub floor_eye_exact: [f32; 4],
}

/// Per view and draw item (`DrawRecord` in WGSL).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub(crate) struct DrawRecord {
    pub clip_from_local: [[f32; 4]; 4],
    pub view_from_local: [[f32; 4]; 4],
    pub normal_from_local: [[f32; 4]; 3],
    pub color: [f32; 4],
    /// pick (node + 1), flags, selection offset, hovered triangle.
    pub ids: [u32; 4],
    /// selection words, view mode, shading, view flags.
    pub params: [u32; 4],
    pub clip_plane: [f32; 4],
    pub light: [f32; 4],
}

/// A mesh vertex: local position and normal.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub(crate) struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
}

/// An overlay vertex in target pixels with a linear RGBA colour.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub(crate) struct OverlayVertex {
    pub pixel: [f32; 2],
    pub color: [f32; 4],
}

/// `DrawRecord::flags` bit: the node is selected.
pub(crate) const DRAW_SELECTED: u32 = 1;
/// `DrawRecord::flags` bit: the transform mirrors (det < 0).
pub(crate) const DRAW_MIRRORED: u32 = 2;
/// "No value" in u32 fields (selection offset, hovered triangle).
pub(crate) const NONE: u32 = u32::MAX;
/// `ViewRecord::flags[2]` bit: orthographic projection.
pub(crate) const VIEW_ORTHOGRAPHIC: u32 = 1;

const _: () = assert!(size_of::<FrameUniform>() == 16);
const _: () = assert!(size_of::<ViewRecord>() == 240);
const _: () = assert!(size_of::<DrawRecord>() == 256);
/// Records are bound at offsets that are multiples of this (and of the device's
/// alignment).
pub(crate) const RECORD_STRIDE: u64 = 256;
const _: () = assert!(size_of::<ViewRecord>() as u64 <= RECORD_STRIDE);
const _: () = assert!(size_of::<Vertex>() == 24);
const _: () = assert!(size_of::<OverlayVertex>() == 24);

/// The size in bytes of every struct shared with WGSL, by its WGSL name, for the test that
/// compares them with naga's layout.
pub const STRUCT_SIZES: &[(&str, usize)] = &[
    ("FrameUniform", size_of::<FrameUniform>()),
    ("ViewRecord", size_of::<ViewRecord>()),
    ("DrawRecord", size_of::<DrawRecord>()),
];

/// A `DMat4` as f32 columns.
pub(crate) fn mat4_cols(m: &glam::DMat4) -> [[f32; 4]; 4] {
    m.as_mat4().to_cols_array_2d()
}

/// A `DMat3` as three f32 columns padded to vec4 (WGSL `mat3x3<f32>` layout).
pub(crate) fn mat3_cols_padded(m: &glam::DMat3) -> [[f32; 4]; 3] {
    let m = m.as_mat3();
    [
        m.x_axis.extend(0.0).to_array(),
        m.y_axis.extend(0.0).to_array(),
        m.z_axis.extend(0.0).to_array(),
    ]
}
