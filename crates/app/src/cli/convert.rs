//! `riss convert IN OUT`: converts between OBJ, .gltf, .glb, STL and PLY by the
//! extensions.

use std::io::Write;

use riss_editor::files::{ExportEncoding, SceneSource, export_scene, load_scene};
use riss_scene::persist::{ObjSpace, save_scene};

use super::args::ConvertArgs;
use crate::Error;
/// Runs `riss convert`: reads, writes, and reports what was written to `out`; import
/// warnings go to `err`.
pub fn convert(args: &ConvertArgs, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Error> {
    let loaded = load_scene(&SceneSource::from_arg(&args.input))?;
    for warning in &loaded.warnings {
        let _ = writeln!(err, "warning: {warning}");
    }
    let scene = &loaded.scene;
    let extension = args
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let space = if args.local {
        ObjSpace::Local
    } else {
        ObjSpace::World
    };
    if args.ascii && !matches!(extension.as_deref(), Some("stl") | Some("ply")) {
        return Err(Error::ConvertOption(
            "--ascii applies only to STL and PLY output".into(),
        ));
    }
    match extension.as_deref() {
        Some("glb") | Some("gltf") => {
            if args.local {
                return Err(Error::ConvertOption(
                    "--local applies only to OBJ, STL and PLY output".into(),
                ));
            }
            save_scene(scene, &args.output, None)?;
        }
        _ => {
            let encoding = if args.ascii {
                ExportEncoding::Ascii
            } else {
                ExportEncoding::Binary
            };
            export_scene(scene, &args.output, space, encoding)?;
        }
    }
    let stats = scene.stats();
    writeln!(
        out,
        "{} -> {}: {} nodes, {} meshes, {} triangles",
        loaded.source.label(),
        args.output.display(),
        stats.nodes,
        stats.meshes,
        stats.stored_triangles
    )
    .map_err(Error::Output)?;
    Ok(())
}
