// Shared declarations of riss-render's shaders. The renderer prepends this file to
// mesh.wgsl, grid.wgsl and overlay.wgsl; the structs mirror `crates/render/src/gpu.rs`
// (`#[repr(C)]`, sizes checked by a test against naga's layout of this file).
//
// Spaces: `local` (mesh data, f32), `view` (right-handed, looking down -Z, +Y up),
// `clip` (wgpu, z in [0, 1]). The CPU composes clip_from_local and view_from_local in
// f64 per draw and per view and casts them to f32 here, so no world coordinate (which
// may be 1e5 or more) ever reaches the GPU.

enable primitive_index;

struct FrameUniform {
    // Size of the whole render target in pixels.
    target_size: vec2<f32>,
    // 1 when the colour target is not an sRGB format: the shader then encodes itself.
    encode_srgb: u32,
    pad: u32,
};

struct ViewRecord {
    // The view's rectangle in target pixels: x, y (top left), width, height.
    rect: vec4<f32>,
    // Section plane in view space: fragments with dot(xyz, p) - w > 0 are discarded.
    // All zero: no section.
    clip_plane: vec4<f32>,
    // xyz: unit direction towards the headlight in view space.
    light: vec4<f32>,
    // Grid: plane coordinates (a, b) of the view centre modulo the major spacing, and
    // the half extents of the view in world units.
    grid_fine: vec4<f32>,
    // Grid: plane coordinates (a, b) of the view centre, minor and major spacing.
    grid_coarse: vec4<f32>,
    // World axes X, Y, Z in plane coordinates (a, b); z = 1 when the axis lies in the
    // view plane (drawn), 0 otherwise.
    axis_x: vec4<f32>,
    axis_y: vec4<f32>,
    axis_z: vec4<f32>,
    // x: NDC depth of the grid (behind all geometry); y: pixels per world unit.
    params: vec4<f32>,
    // x: mode (0 shaded, 1 wireframe, 2 x-ray); y: shading (0 smooth, 1 flat);
    // z: bit 0 orthographic; w: bit 0 grid lines.
    flags: vec4<u32>,
    // Perspective floor grid (the world plane y = 0): the pixel's view ray is
    // forward + ndc.x * right + ndc.y * up (world directions, the half-field tangents
    // folded in); w of right and up: minor and major spacing.
    floor_right: vec4<f32>,
    floor_up: vec4<f32>,
    // xyz: view direction; w: distance at which the grid has faded out (0: no floor).
    floor_forward: vec4<f32>,
    // The eye: x and z modulo the major spacing (exact far from the origin), y its height.
    floor_eye: vec4<f32>,
    // The eye unreduced (for the axes, which only show near the origin).
    floor_eye_exact: vec4<f32>,
};

struct DrawRecord {
    clip_from_local: mat4x4<f32>,
    view_from_local: mat4x4<f32>,
    // Inverse transpose of view_from_local's linear part (normals).
    normal_from_local: mat3x3<f32>,
    // Linear RGBA base colour.
    color: vec4<f32>,
    // x: node pick id + 1 (0 is the background); y: draw flags (bit 0 node selected,
    // bit 1 mirrored: det < 0, winding flipped); z: first word of this item's triangle
    // bit set in `selection`, or NONE; w: hovered triangle, or NONE.
    ids: vec4<u32>,
    // x: number of words of the bit set; y: the view's mode (0 shaded, 1 wireframe,
    // 2 x-ray); z: shading (0 smooth, 1 flat); w: view flags (bit 0 orthographic).
    params: vec4<u32>,
    // The view's section plane in view space: fragments with dot(xyz, p) - w > 0 are
    // discarded. All zero: no section.
    clip_plane: vec4<f32>,
    // xyz: unit direction towards the headlight in view space.
    light: vec4<f32>,
};

const NONE: u32 = 0xffffffffu;
const DRAW_SELECTED: u32 = 1u;
const DRAW_MIRRORED: u32 = 2u;
const MODE_SHADED: u32 = 0u;
const MODE_WIREFRAME: u32 = 1u;
const MODE_XRAY: u32 = 2u;
const VIEW_ORTHOGRAPHIC: u32 = 1u;
const VIEW_GRID: u32 = 1u;

// The draw and view records are uniform buffers bound at a dynamic offset per draw, so
// every invocation of a draw reads the same record: cheap scalar loads on any GPU and on a
// CPU driver (lavapipe), unlike a storage buffer indexed by the instance. Only the
// triangle bit set is a storage buffer, indexed by the primitive index.
@group(0) @binding(0) var<uniform> frame: FrameUniform;
@group(0) @binding(1) var<storage, read> selection: array<u32>;
@group(1) @binding(0) var<uniform> draw: DrawRecord;
@group(1) @binding(1) var<uniform> view: ViewRecord;

// Every fragment stage writes all three colour targets; each pipeline's write masks
// decide which ones it changes.
struct Targets {
    // Linear RGBA (sRGB-encoded here only when frame.encode_srgb is set).
    @location(0) color: vec4<f32>,
    // PickId::to_rg32: [node + 1, triangle].
    @location(1) id: vec2<u32>,
    // Window depth of the surface, without the depth bias the depth buffer has.
    @location(2) depth: f32,
};

fn srgb_from_linear(c: vec3<f32>) -> vec3<f32> {
    let low = c * 12.92;
    let high = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(high, low, c <= vec3<f32>(0.0031308));
}

fn output_color(c: vec4<f32>) -> vec4<f32> {
    if frame.encode_srgb != 0u {
        return vec4<f32>(srgb_from_linear(clamp(c.rgb, vec3<f32>(0.0), vec3<f32>(1.0))), c.a);
    }
    return c;
}

fn color_only(c: vec4<f32>) -> Targets {
    var out: Targets;
    out.color = output_color(c);
    out.id = vec2<u32>(0u, 0u);
    out.depth = 1.0;
    return out;
}

// Whether a view-space point lies on the positive (removed) side of a section plane
// (view space: dot(xyz, p) - w > 0); an all-zero plane removes nothing.
fn section_removes(plane: vec4<f32>, view_pos: vec3<f32>) -> bool {
    return dot(plane.xyz, plane.xyz) > 0.0 && dot(plane.xyz, view_pos) - plane.w > 0.0;
}
