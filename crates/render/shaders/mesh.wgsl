// Triangles and edges of the draw items (after common.wgsl).
//
// One vertex stage for both. `draw` (common.wgsl) is the record of this item in this
// view, bound at its own offset for each draw call.
// Triangles are drawn with no culling: back faces are visible and tinted. Which side is
// the front is decided by the rasterizer (counter-clockwise on screen) and flipped for
// mirrored items, whose transform reverses the winding.

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct MeshVarying {
    @builtin(position) position: vec4<f32>,
    @location(0) view_pos: vec3<f32>,
    @location(1) view_normal: vec3<f32>,
    // Clip z and w, interpolated perspective-correctly (both are affine in the vertex
    // position), so z / w is the exact window depth without the depth bias.
    @location(2) clip_zw: vec2<f32>,
};

// Magenta: CAD parts come in greys, blues, and warm paints; a selection tinted towards
// magenta reads on all of them (orange vanished on orange parts, cyan on blue ones).
const HIGHLIGHT: vec3<f32> = vec3<f32>(1.0, 0.3, 0.85);
const SELECTED_TRIANGLE: vec3<f32> = vec3<f32>(1.0, 0.06, 0.02);
const HOVERED_TRIANGLE: vec3<f32> = vec3<f32>(1.0, 0.9, 0.35);
const BACK_FACE: vec3<f32> = vec3<f32>(0.75, 0.06, 0.22);
const EDGE: vec3<f32> = vec3<f32>(0.012, 0.012, 0.015);

@vertex
fn vs_mesh(v: VertexIn) -> MeshVarying {
    let p = vec4<f32>(v.position, 1.0);
    let clip = draw.clip_from_local * p;
    var out: MeshVarying;
    out.position = clip;
    out.view_pos = (draw.view_from_local * p).xyz;
    out.view_normal = draw.normal_from_local * v.normal;
    out.clip_zw = clip.zw;
    return out;
}

fn triangle_selected(triangle: u32) -> bool {
    let offset = draw.ids.z;
    if offset == NONE {
        return false;
    }
    let word = triangle / 32u;
    if word >= draw.params.x {
        return false;
    }
    return ((selection[offset + word] >> (triangle % 32u)) & 1u) != 0u;
}

// The lit colour of a triangle fragment. `flat_normal` comes from screen derivatives
// and always faces the viewer; back faces are mixed with BACK_FACE by `back_tint`.
fn shade(
    in: MeshVarying,
    flat_normal: vec3<f32>,
    rasterizer_front: bool,
    triangle: u32,
    back_tint: f32,
) -> vec3<f32> {
    let flags = draw.ids.y;
    let front = rasterizer_front != ((flags & DRAW_MIRRORED) != 0u);

    var base = draw.color.rgb;
    if (flags & DRAW_SELECTED) != 0u {
        base = mix(base, selection_tint(base), 0.55);
    }
    if triangle_selected(triangle) {
        base = mix(base, SELECTED_TRIANGLE, 0.8);
    }
    if draw.ids.w == triangle {
        base = mix(base, HOVERED_TRIANGLE, 0.55);
    }
    if !front {
        base = mix(base, BACK_FACE, back_tint);
    }

    var n = flat_normal;
    if draw.params.z == 0u {
        let smooth_normal = in.view_normal;
        let length_squared = dot(smooth_normal, smooth_normal);
        if length_squared > 1e-20 {
            n = smooth_normal * inverseSqrt(length_squared);
            if !front {
                n = -n;
            }
        }
    }
    var to_eye = vec3<f32>(0.0, 0.0, 1.0);
    if (draw.params.w & VIEW_ORTHOGRAPHIC) == 0u {
        to_eye = normalize(-in.view_pos);
    }
    let l = draw.light.xyz;
    let diffuse = max(dot(n, l), 0.0);
    let half_vector = normalize(l + to_eye);
    let specular = pow(max(dot(n, half_vector), 0.0), 40.0);
    return base * (0.2 + 0.8 * diffuse) + vec3<f32>(0.12 * specular);
}

fn flat_normal_of(view_pos: vec3<f32>) -> vec3<f32> {
    // dpdx points right and dpdy down the screen, so their cross product points away
    // from the viewer.
    let n = cross(dpdx(view_pos), dpdy(view_pos));
    let length_squared = dot(n, n);
    if length_squared > 0.0 {
        return -n * inverseSqrt(length_squared);
    }
    return vec3<f32>(0.0, 0.0, 1.0);
}

// Opaque triangles (also the id pass of wireframe and x-ray, with colour masked).
@fragment
fn fs_triangle(
    in: MeshVarying,
    @builtin(front_facing) rasterizer_front: bool,
    @builtin(primitive_index) triangle: u32,
) -> Targets {
    let flat_normal = flat_normal_of(in.view_pos);
    if section_removes(draw.clip_plane, in.view_pos) {
        discard;
    }
    var out: Targets;
    out.color = output_color(vec4<f32>(shade(in, flat_normal, rasterizer_front, triangle, 0.6), 1.0));
    out.id = vec2<u32>(draw.ids.x, triangle);
    out.depth = in.clip_zw.x / in.clip_zw.y;
    return out;
}

// X-ray: the same colour, see-through (no depth test, no depth write).
@fragment
fn fs_triangle_xray(
    in: MeshVarying,
    @builtin(front_facing) rasterizer_front: bool,
    @builtin(primitive_index) triangle: u32,
) -> Targets {
    let flat_normal = flat_normal_of(in.view_pos);
    if section_removes(draw.clip_plane, in.view_pos) {
        discard;
    }
    return color_only(vec4<f32>(shade(in, flat_normal, rasterizer_front, triangle, 0.2), 0.25));
}

// What a selected part is tinted towards: the highlight, unless the part is already
// close to it (a magenta material), then white, so that a selection always shows.
fn selection_tint(color: vec3<f32>) -> vec3<f32> {
    return select(HIGHLIGHT, vec3<f32>(1.0), distance(color, HIGHLIGHT) < 0.45);
}

fn edge_color() -> vec3<f32> {
    if (draw.ids.y & DRAW_SELECTED) != 0u {
        return selection_tint(draw.color.rgb);
    }
    if draw.params.y == MODE_SHADED {
        return EDGE;
    }
    // Wireframe and x-ray: the item's colour, lightened to read on the background.
    return mix(draw.color.rgb, vec3<f32>(1.0), 0.35);
}

// Edges in front of (or on) the surfaces.
@fragment
fn fs_edge(in: MeshVarying) -> Targets {
    if section_removes(draw.clip_plane, in.view_pos) {
        discard;
    }
    return color_only(vec4<f32>(edge_color(), 1.0));
}

// Edges hidden behind surfaces (wireframe and x-ray), faint.
@fragment
fn fs_edge_hidden(in: MeshVarying) -> Targets {
    if section_removes(draw.clip_plane, in.view_pos) {
        discard;
    }
    return color_only(vec4<f32>(edge_color(), 0.3));
}
