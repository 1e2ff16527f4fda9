//! The command line: `riss info`, `riss pick`, `riss convert`, `riss render`, `riss snap`
//! and `riss edit`.
//!
//! ```text
//! riss info [SCENE] [--json]
//! riss pick SCENE --ray=OX,OY,OZ,DX,DY,DZ [--ray=...]... [--all]
//! riss pick SCENE --view top|front|side|persp --size WxH --pixel=X,Y [--pixel=...]... [--all]
//! riss pick SCENE --view VIEW --size WxH --pixel=X,Y [--pixel=...]... --gpu
//! riss render SCENE --out FILE.png [--view all|VIEW] [--size WxH] [--mode shaded|wireframe|xray]
//! riss snap SCENE --view VIEW --size WxH --pixel=X,Y [--pixel=...]... [--tolerance PX] [--kinds K,...] [--section DEPTH]
//! riss edit IN --out OUT [--node PATH] [--select-triangles LIST] [--select-linked T]
//!           [--select-box VIEW WxH X0,Y0,X1,Y1] [--delete] [--separate NAME] [--separate-loose]
//!           [--duplicate NAME] [--flip] [--move DX,DY,DZ]...
//! ```
//!
//! `edit` applies its steps in the order given, through the editor's own actions
//! ([`edit`]); a failing step (no such node, an index out of range) is an error naming it,
//! and nothing is written.
//!
//! `snap` prints, per pixel, `{"query": {..as pick..}, "snap": null | {"kind": "vertex",
//! "node": "path", "triangle": 7, "world": [..], "local": [..], "pixel": [x, y],
//! "pixel_distance": d}}` ([`snap`]).
//!
//! `riss render` and `pick --gpu` are in [`render`] (`--gpu` in [`gpu_pick_hits`]). With `--gpu`, pixel
//! queries are answered from the select buffer of one render of the view (id buffer and
//! depth) instead of the ray, in the same JSON lines.
//!
//! SCENE is an `.obj`, `.gltf`, `.glb` or `.stl` file; `-` or `default` (or, for `info`, nothing)
//! selects the default scene compiled into the binary.
//!
//! `pick` prints one JSON object per query, one per line, in the order the queries were
//! given (`--ray` and `--pixel` may be mixed):
//!
//! ```text
//! {"query": {"ray": {"origin": [..], "direction": [..]},
//!            "view": "top", "size": [W, H], "pixel": [X, Y], "clip_from_world": [16]},
//!  "hit": null | {"node": "root/arm/hand", "triangle": 12, "t": .., "world": [..],
//!                 "local": [..], "barycentric": [u, v, w], "normal_world": [..],
//!                 "normal_local": [..], "front_face": true},
//!  "hits": [..]}
//! ```
//!
//! `view`, `size`, `pixel` and `clip_from_world` appear only for pixel queries, `hits`
//! (every hit, sorted by t) only with `--all`. The direction is normalized and t is the
//! distance along it in world units. Pixel (X, Y) is the ray through the pixel's centre
//! (X + 0.5, Y + 0.5) of the view's starting camera ([`riss_editor::views::frame_all`] of the
//! scene's visible world box for that size), from [`riss_math::Camera::pick_ray`];
//! `clip_from_world` is that camera's matrix for z in [0, 1]
//! ([`riss_math::DepthRange::ZeroToOne`]), column-major.
//!
//! The functions here take parsed arguments and write to any [`Write`], so they are
//! tested without a process; [`run_args`] also parses.

mod args;
mod convert;
mod drawing;
mod edit;
mod info;
mod pick;
mod render;
mod snap;

use std::ffi::OsString;
use std::io::Write;

pub use args::{
    Cli, Command, ConvertArgs, DrawingArgs, EditArgs, EditStep, InfoArgs, ModeArg, PickArgs,
    PixelArg, QueryRef, RenderArgs, SUBCOMMAND_HINT, ShadingArg, SizeArg, SnapArgs, ViewChoice,
    parse, parse_pixel, parse_ray, parse_size, parse_view_choice,
};
pub use convert::convert;
pub use drawing::drawing;
pub use edit::{edit, parse_triangle_list};
pub use info::{info, info_loaded};
pub use pick::{pick, pick_loaded};
pub use render::{gpu_hit, gpu_pick_hits, layout, render, render_pick_view, write_png_atomically};
pub use snap::snap;

use crate::Error;
use riss_editor::files::LoadedScene;

/// Runs a parsed command line, writing results to `out` and warnings to `err`.
pub fn run(cli: &Cli, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Error> {
    match &cli.command {
        None => {
            let args = InfoArgs {
                scene: None,
                json: false,
            };
            info(&args, out, err)?;
            writeln!(out)?;
            out.write_all(SUBCOMMAND_HINT.as_bytes())?;
            Ok(())
        }
        Some(Command::Info(args)) => info(args, out, err),
        Some(Command::Pick(args)) => pick(args, out, err),
        Some(Command::Convert(args)) => convert(args, out, err),
        Some(Command::Render(args)) => render(args, out, err),
        Some(Command::Snap(args)) => snap(args, out, err),
        Some(Command::Edit(args)) => edit(args, out, err),
        Some(Command::Drawing(args)) => drawing(args, out, err),
    }
}

/// Parses and runs a command line. Help and version text go to `out` (and count as
/// success); a bad command line is [`Error::Usage`].
pub fn run_args<I, T>(args: I, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Error>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    match parse(args) {
        Ok(cli) => run(&cli, out, err),
        Err(e) if !e.use_stderr() => {
            write!(out, "{}", e.render())?;
            Ok(())
        }
        Err(e) => Err(Error::Usage(e)),
    }
}

/// Prints the import warnings of a loaded scene to `err`.
pub(crate) fn warn_all(loaded: &LoadedScene, err: &mut dyn Write) -> Result<(), Error> {
    for warning in &loaded.warnings {
        writeln!(err, "warning: {warning}")?;
    }
    Ok(())
}
