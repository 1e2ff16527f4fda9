//! The WGSL sources (`crates/render/shaders/*.wgsl`, compiled in). Each module
//! the renderer builds is `common.wgsl` followed by one pipeline family's file.

/// Declarations shared by every module (structs, bindings, helpers).
pub const COMMON: &str = include_str!("../shaders/common.wgsl");
/// Triangles and edges.
pub const MESH: &str = include_str!("../shaders/mesh.wgsl");
/// The grid and world axes of orthographic views.
pub const GRID: &str = include_str!("../shaders/grid.wgsl");
/// Screen-space overlays.
pub const OVERLAY: &str = include_str!("../shaders/overlay.wgsl");
/// Copies a target into another pass ([`crate::Blitter`]); stands alone, without
/// `common.wgsl`.
pub const BLIT: &str = include_str!("../shaders/blit.wgsl");

fn with_common(source: &str) -> String {
    format!("{COMMON}\n{source}")
}

/// The mesh module as the renderer compiles it.
pub fn mesh() -> String {
    with_common(MESH)
}

/// The grid module as the renderer compiles it.
pub fn grid() -> String {
    with_common(GRID)
}

/// The overlay module as the renderer compiles it.
pub fn overlay() -> String {
    with_common(OVERLAY)
}

/// Every module the renderer compiles, with the file it comes from.
pub fn modules() -> Vec<(&'static str, String)> {
    vec![
        ("mesh.wgsl", mesh()),
        ("grid.wgsl", grid()),
        ("overlay.wgsl", overlay()),
        ("blit.wgsl", BLIT.to_owned()),
    ]
}

/// Every `.wgsl` file of `shaders/` that the renderer uses, by file name.
pub const FILES: &[&str] = &[
    "common.wgsl",
    "mesh.wgsl",
    "grid.wgsl",
    "overlay.wgsl",
    "blit.wgsl",
];
