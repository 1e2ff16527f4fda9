//! riss: the editor window and the command line, on the plain-Rust editor of
//! [`riss_editor`] and the renderer of [`riss_render`].
//!
//! - [`cli`]: the `riss info`, `pick`, `convert` and `render` subcommands, as functions
//!   that take parsed arguments and write to any [`std::io::Write`] (`render` and
//!   `pick --gpu` need a GPU adapter or lavapipe at run time).
//! - [`draw_list`]: the scene as riss-render's draw list (meshes uploaded once).
//! - [`ui`]: the eframe/egui window: panels, the four views in paint callbacks, the GPU
//!   glue.
//!
//! Errors are [`Error`]; the binary prints them and exits non-zero. Nothing here panics on
//! bad input (a bad file, bad arguments).

pub mod cli;
pub mod draw_list;
pub mod ui;

use std::path::PathBuf;

/// Why a command failed. Every message is complete on its own (it names the file or the
/// argument), so printing the top-level message is enough.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The command line could not be parsed (or asked for help/version).
    #[error("{0}")]
    Usage(#[from] clap::Error),
    /// Loading, saving or exporting a scene failed (riss-editor's error: an import, a
    /// scene that cannot be built, a write); the message names the file.
    #[error(transparent)]
    Editor(#[from] riss_editor::Error),
    /// Saving or converting failed; the target file is unchanged.
    #[error(transparent)]
    Persist(#[from] riss_scene::persist::PersistError),
    /// A step of `riss edit` could not be carried out; nothing was written.
    #[error("step {step} ({text}): {why}; nothing written")]
    EditStep {
        /// The step's number, from 1.
        step: usize,
        /// The step as given.
        text: String,
        /// Why it failed.
        why: String,
    },
    /// `riss drawing` options that cannot be carried out (an output folder that does not
    /// exist, an unknown format); nothing was written.
    #[error("{0}")]
    DrawingOption(String),
    /// `riss convert` options that do not fit the output format.
    #[error("{0}")]
    ConvertOption(String),
    /// Rendering failed (no adapter: the message names the driver package to install).
    #[error(transparent)]
    Render(#[from] riss_render::RenderError),
    /// `riss render` options that do not fit together.
    #[error("{0}")]
    RenderOption(String),
    /// The rendered image could not be written; no partial file is left.
    #[error("cannot write {}: {source}", path.display())]
    WriteImage {
        /// The output file.
        path: PathBuf,
        /// What failed.
        source: std::io::Error,
    },
    /// A `riss pick --gpu` query that the select buffer cannot answer.
    #[error("{0}")]
    GpuPick(String),
    /// `riss pick` was given no `--ray` and no `--pixel`.
    #[error("pick needs at least one query: --ray=OX,OY,OZ,DX,DY,DZ or --pixel=X,Y")]
    NoQuery,
    /// A `--pixel` query lies outside the `--size` viewport.
    #[error("--pixel={x},{y} is outside the {width}x{height} viewport (0..{width}, 0..{height})")]
    PixelOutside {
        /// Pixel column.
        x: i64,
        /// Pixel row.
        y: i64,
        /// Viewport width.
        width: u32,
        /// Viewport height.
        height: u32,
    },
    /// The view's camera or its pick ray could not be built.
    #[error("{view} view, pixel {x},{y}: {source}")]
    Camera {
        /// The view.
        view: riss_editor::views::ViewKind,
        /// Pixel column.
        x: i64,
        /// Pixel row.
        y: i64,
        /// What riss-math refused.
        source: riss_math::MathError,
    },
    /// Writing the output failed (a closed pipe, a full disk).
    #[error("cannot write output: {0}")]
    Output(#[from] std::io::Error),
    /// The output could not be serialized as JSON.
    #[error("cannot write JSON: {0}")]
    Json(#[from] serde_json::Error),
}
