// The grid of an orthographic view, on the view plane through the world origin, and the
// world axes that lie in that plane (after common.wgsl).
//
// One triangle covers the view behind all geometry (every plane parallel to the view plane
// projects the same in an orthographic view); the fragment stage finds the lines
// procedurally. Plane coordinates (a, b) run along screen right and screen up. The CPU
// passes the view centre's coordinates modulo the major spacing (computed in f64), so the
// grid stays exact far from the origin; the axes use the unreduced coordinates, which are
// small wherever an axis is in view.

struct GridVarying {
    @builtin(position) position: vec4<f32>,
};

const GRID_MINOR: vec3<f32> = vec3<f32>(0.11, 0.11, 0.12);
const GRID_MAJOR: vec3<f32> = vec3<f32>(0.2, 0.2, 0.22);
const AXIS_X: vec3<f32> = vec3<f32>(0.85, 0.1, 0.1);
const AXIS_Y: vec3<f32> = vec3<f32>(0.15, 0.7, 0.1);
const AXIS_Z: vec3<f32> = vec3<f32>(0.12, 0.3, 0.95);

@vertex
fn vs_grid(@builtin(vertex_index) vertex: u32) -> GridVarying {
    // One triangle covering NDC [-1, 1]^2 (the scissor and viewport clip it).
    let ndc = vec2<f32>(f32(vertex & 1u) * 4.0 - 1.0, f32(vertex >> 1u) * 4.0 - 1.0);
    var out: GridVarying;
    out.position = vec4<f32>(ndc, view.params.x, 1.0);
    return out;
}

// Coverage of a line family with the given spacing: 1 on a line, falling to 0 one pixel
// away. `pixel` is the size of a pixel in world units.
fn line_coverage(coordinate: vec2<f32>, spacing: f32, pixel: vec2<f32>) -> f32 {
    let distance = abs(coordinate - spacing * round(coordinate / spacing)) / pixel;
    return clamp(1.0 - min(distance.x, distance.y), 0.0, 1.0);
}

fn axis_coverage(axis: vec4<f32>, coordinate: vec2<f32>, pixel: f32) -> f32 {
    if axis.z < 0.5 {
        return 0.0;
    }
    let distance = abs(axis.x * coordinate.y - axis.y * coordinate.x) / pixel;
    return clamp(1.5 - distance, 0.0, 1.0);
}

// The floor of a perspective view: the world plane y = 0 under (or over) the eye, with
// lines antialiased by their screen-space derivatives and faded with distance, and the X
// (red) and Z (blue) axes on it.
fn floor_color(ndc: vec2<f32>) -> vec4<f32> {
    let direction = view.floor_forward.xyz + ndc.x * view.floor_right.xyz
        + ndc.y * view.floor_up.xyz;
    let height = view.floor_eye.y;
    // Where the ray meets the floor (t along the unnormalised direction); rays that never
    // do get a far-away t that fades to nothing. Derivatives need uniform control flow, so
    // every pixel computes them.
    let hits = direction.y * height < 0.0;
    let t = select(1e9, -height / direction.y, hits);
    let reduced = view.floor_eye.xz + t * direction.xz;
    let exact = view.floor_eye_exact.xz + t * direction.xz;
    let width = max(fwidth(reduced), vec2<f32>(1e-9));
    let distance = t * length(direction);
    let fade = clamp(1.0 - distance / view.floor_forward.w, 0.0, 1.0);
    var minor = line_coverage(reduced, view.floor_right.w, width);
    var major = line_coverage(reduced, view.floor_up.w, width);
    // Lines closer together than a few pixels turn into noise: fade them out.
    minor *= clamp(view.floor_right.w / max(width.x, width.y) / 4.0 - 1.0, 0.0, 1.0);
    major *= clamp(view.floor_up.w / max(width.x, width.y) / 4.0 - 1.0, 0.0, 1.0);
    var color = vec4<f32>(GRID_MINOR, minor);
    if major > 0.0 {
        color = vec4<f32>(mix(GRID_MINOR, GRID_MAJOR, major), max(minor, major));
    }
    let axis_width = max(fwidth(exact), vec2<f32>(1e-9));
    let x = clamp(1.5 - abs(exact.y) / axis_width.y, 0.0, 1.0);
    let z = clamp(1.5 - abs(exact.x) / axis_width.x, 0.0, 1.0);
    if x > 0.0 {
        color = vec4<f32>(mix(color.rgb, AXIS_X, x), max(color.a, x));
    }
    if z > 0.0 {
        color = vec4<f32>(mix(color.rgb, AXIS_Z, z), max(color.a, z));
    }
    return vec4<f32>(color.rgb, select(0.0, color.a * fade, hits));
}

@fragment
fn fs_grid(in: GridVarying) -> Targets {
    // NDC of the pixel centre, from its window position (no derivatives needed).
    let ndc = vec2<f32>(
        2.0 * (in.position.x - view.rect.x) / view.rect.z - 1.0,
        1.0 - 2.0 * (in.position.y - view.rect.y) / view.rect.w,
    );
    if (view.flags.z & VIEW_ORTHOGRAPHIC) == 0u {
        let floor = floor_color(ndc);
        if floor.a <= 0.0 {
            discard;
        }
        return color_only(floor);
    }
    let fine = view.grid_fine.xy + ndc * view.grid_fine.zw;
    let coarse = view.grid_coarse.xy + ndc * view.grid_fine.zw;
    // World units per pixel.
    let pixel = 2.0 * view.grid_fine.zw / view.rect.zw;
    var minor = 0.0;
    var major = 0.0;
    if (view.flags.w & VIEW_GRID) != 0u {
        minor = line_coverage(fine, view.grid_coarse.z, pixel);
        major = line_coverage(fine, view.grid_coarse.w, pixel);
    }
    let pixel_size = max(pixel.x, pixel.y);

    var color = vec4<f32>(GRID_MINOR, minor);
    if major > 0.0 {
        color = vec4<f32>(mix(GRID_MINOR, GRID_MAJOR, major), max(minor, major));
    }
    let x = axis_coverage(view.axis_x, coarse, pixel_size);
    let y = axis_coverage(view.axis_y, coarse, pixel_size);
    let z = axis_coverage(view.axis_z, coarse, pixel_size);
    if x > 0.0 {
        color = vec4<f32>(mix(color.rgb, AXIS_X, x), max(color.a, x));
    }
    if y > 0.0 {
        color = vec4<f32>(mix(color.rgb, AXIS_Y, y), max(color.a, y));
    }
    if z > 0.0 {
        color = vec4<f32>(mix(color.rgb, AXIS_Z, z), max(color.a, z));
    }
    if color.a <= 0.0 {
        discard;
    }
    return color_only(color);
}
