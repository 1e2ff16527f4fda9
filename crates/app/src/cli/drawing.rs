//! `riss drawing SCENE --out FILE.svg|.pdf|.dxf`: the scene's views with exact hidden lines
//! on a true-scale sheet ([`riss_drawing::make_sheet`]), and optionally every piece as JSON.

use std::io::Write;

use riss_drawing::{
    DrawingOptions, DrawingView, SheetOptions, ViewSet, make_sheet, pieces_json, to_dxf, to_pdf,
    to_svg,
};
use riss_editor::files::{SceneSource, load_scene};
use riss_scene::persist::atomic_write;

use super::args::DrawingArgs;
use super::warn_all;
use crate::Error;

/// The sheet's output format.
enum Format {
    Svg,
    Pdf,
    Dxf,
}

/// Runs `riss drawing`; one line to `out` saying what was written.
pub fn drawing(args: &DrawingArgs, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Error> {
    let format = match args
        .out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("svg") => Format::Svg,
        Some("pdf") => Format::Pdf,
        Some("dxf") => Format::Dxf,
        _ => {
            return Err(Error::DrawingOption(format!(
                "--out {}: the extension must be .svg, .pdf or .dxf",
                args.out.display()
            )));
        }
    };
    for path in std::iter::once(&args.out).chain(args.json.as_ref()) {
        if let Some(folder) = path.parent().filter(|f| !f.as_os_str().is_empty())
            && !folder.is_dir()
        {
            return Err(Error::DrawingOption(format!(
                "{}: the folder {} does not exist; nothing written",
                path.display(),
                folder.display()
            )));
        }
    }
    let loaded = load_scene(&SceneSource::from_arg(&args.scene))?;
    warn_all(&loaded, err)?;
    let views = match &args.views {
        None => ViewSet::ThreeViews,
        Some(list) if is_three_views(&list.0) => ViewSet::ThreeViews,
        Some(list) => ViewSet::Views(
            list.0
                .iter()
                .map(|&v| match v {
                    DrawingView::Cavalier(_) => DrawingView::Cavalier(args.oblique_angle),
                    DrawingView::Cabinet(_) => DrawingView::Cabinet(args.oblique_angle),
                    other => other,
                })
                .collect(),
        ),
    };
    // The title block names the scene by its file name, not the path it was opened by.
    let title = match &loaded.source {
        SceneSource::File(path) => path
            .file_name()
            .map_or_else(|| loaded.source.label(), |n| n.to_string_lossy().into_owned()),
        SceneSource::Default => loaded.source.label(),
    };
    let options = SheetOptions {
        views,
        method: args.projection.unwrap_or_default(),
        scale: args.scale,
        title: title.clone(),
        drawing: DrawingOptions {
            crease_degrees: args.crease,
            hidden: !args.no_hidden,
            section: args.section,
        },
    };
    let sheet = make_sheet(&loaded.scene, &options);
    let bytes = match format {
        Format::Svg => to_svg(&sheet).into_bytes(),
        Format::Pdf => to_pdf(&sheet),
        Format::Dxf => to_dxf(&sheet)
            .map_err(|e| Error::DrawingOption(format!("{}: {e}", args.out.display())))?,
    };
    let json = match &args.json {
        Some(_) => Some(serde_json::to_vec_pretty(&pieces_json(&sheet))?),
        None => None,
    };
    atomic_write(&args.out, |w| w.write_all(&bytes))?;
    if let (Some(path), Some(json)) = (&args.json, json) {
        atomic_write(path, |w| w.write_all(&json))?;
    }
    let (visible, hidden) =
        sheet
            .views
            .iter()
            .flat_map(|v| &v.lines.polylines)
            .fold((0, 0), |(v, h), p| {
                if p.is_visible() {
                    (v + 1, h)
                } else {
                    (v, h + 1)
                }
            });
    writeln!(
        out,
        "{title} -> {}: {} view(s), {visible} visible and {hidden} hidden polylines, {} {:.0}x{:.0} mm, scale {}",
        args.out.display(),
        sheet.views.len(),
        sheet.size_name,
        sheet.width,
        sheet.height,
        sheet.scale
    )?;
    Ok(())
}

/// Whether the list is front, top and side (right or left) in any order: the aligned
/// three-view layout.
fn is_three_views(list: &[DrawingView]) -> bool {
    list.len() == 3
        && list.contains(&DrawingView::Front)
        && list.contains(&DrawingView::Top)
        && (list.contains(&DrawingView::Right) || list.contains(&DrawingView::Left))
}
