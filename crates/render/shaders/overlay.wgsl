// Screen-space overlays (after common.wgsl): view borders, the axis triad in a corner of
// every view, the marker at the last picked point. The CPU builds them as triangles in
// target pixel coordinates (top-left origin, y down).

struct OverlayIn {
    @location(0) pixel: vec2<f32>,
    @location(1) color: vec4<f32>,
};

struct OverlayVarying {
    @builtin(position) position: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_overlay(v: OverlayIn) -> OverlayVarying {
    let ndc = vec2<f32>(
        2.0 * v.pixel.x / frame.target_size.x - 1.0,
        1.0 - 2.0 * v.pixel.y / frame.target_size.y,
    );
    var out: OverlayVarying;
    out.position = vec4<f32>(ndc, 0.0, 1.0);
    out.color = v.color;
    return out;
}

@fragment
fn fs_overlay(in: OverlayVarying) -> Targets {
    return color_only(in.color);
}
