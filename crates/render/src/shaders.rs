//! The WGSL sources (`crates/render/shaders/*.wgsl`, compiled in) and the shader modules
//! made of them. A view pipeline's module is `common.wgsl` followed by one pipeline
//! family's file; the [`crate::Blitter`]'s is `blit.wgsl` alone. Which pipeline compiles
//! which module is listed by [`crate::pipelines::all`].

/// One `.wgsl` file of `crates/render/shaders/`, compiled in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShaderFile {
    /// The file name in `crates/render/shaders/`, e.g. `mesh.wgsl`.
    pub name: &'static str,
    /// Its text.
    pub source: &'static str,
}

/// A [`ShaderFile`] whose name and compiled-in text come from one literal, so that the
/// two cannot disagree.
macro_rules! shader_file {
    ($name:literal) => {
        ShaderFile {
            name: $name,
            source: include_str!(concat!("../shaders/", $name)),
        }
    };
}

/// Declarations shared by every view module (structs, bindings, helpers).
pub const COMMON: ShaderFile = shader_file!("common.wgsl");
/// Triangles and edges.
pub const MESH: ShaderFile = shader_file!("mesh.wgsl");
/// The grid and world axes of orthographic views, the floor grid of perspective ones.
pub const GRID: ShaderFile = shader_file!("grid.wgsl");
/// Screen-space overlays.
pub const OVERLAY: ShaderFile = shader_file!("overlay.wgsl");
/// Copies a target into another pass ([`crate::Blitter`]); stands alone, without
/// `common.wgsl`.
pub const BLIT: ShaderFile = shader_file!("blit.wgsl");

/// A shader module as a pipeline compiles it: its files' text, joined in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShaderModule {
    /// The label wgpu reports the module by.
    pub label: &'static str,
    /// Its files, in order.
    pub files: &'static [ShaderFile],
}

impl ShaderModule {
    /// The WGSL text: the files joined by newlines.
    pub fn source(&self) -> String {
        self.files
            .iter()
            .map(|file| file.source)
            .collect::<Vec<_>>()
            .join("\n")
    }
}

/// The module of the triangle and edge pipelines.
pub const MESH_MODULE: ShaderModule = ShaderModule {
    label: "riss mesh.wgsl",
    files: &[COMMON, MESH],
};
/// The module of the grid pipeline.
pub const GRID_MODULE: ShaderModule = ShaderModule {
    label: "riss grid.wgsl",
    files: &[COMMON, GRID],
};
/// The module of the overlay pipeline.
pub const OVERLAY_MODULE: ShaderModule = ShaderModule {
    label: "riss overlay.wgsl",
    files: &[COMMON, OVERLAY],
};
/// The module of the [`crate::Blitter`].
pub const BLIT_MODULE: ShaderModule = ShaderModule {
    label: "riss blit",
    files: &[BLIT],
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_module_is_its_files_joined_by_newlines() {
        assert_eq!(
            MESH_MODULE.source(),
            format!("{}\n{}", COMMON.source, MESH.source)
        );
        assert_eq!(BLIT_MODULE.source(), BLIT.source);
    }
}
