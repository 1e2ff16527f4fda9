//! `riss drawing SCENE --out FILE.svg|.pdf|.dxf`: the scene's views with exact hidden lines
//! on a true-scale sheet, and optionally every piece as JSON, through the same
//! [`riss_editor::files::DrawingRequest`] and [`riss_editor::files::write_drawing`] as the
//! editor's File > Export drawing.

use std::io::Write;

use riss_drawing::DrawingView;
use riss_editor::files::{
    DrawingRequest, DrawingViews, SceneSource, check_drawing_path, load_scene, write_drawing,
};

use super::args::DrawingArgs;
use super::warn_all;
use crate::Error;

/// Runs `riss drawing`; one line to `out` saying what was written.
pub fn drawing(args: &DrawingArgs, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Error> {
    // The targets are checked before the scene is loaded (a typo costs no load).
    for path in std::iter::once(&args.out).chain(args.json.as_ref()) {
        check_drawing_path(path)
            .or_else(|e| match e {
                // The JSON file has its own extension.
                riss_editor::files::DrawingError::Format { .. } if path != &args.out => Ok(()),
                e => Err(e),
            })
            .map_err(|e| Error::DrawingOption(e.to_string()))?;
    }
    let loaded = load_scene(&SceneSource::from_arg(&args.scene))?;
    warn_all(&loaded, err)?;
    // The title block names the scene by its file name, not the path it was opened by.
    let title = match &loaded.source {
        SceneSource::File(path) => path.file_name().map_or_else(
            || loaded.source.label(),
            |n| n.to_string_lossy().into_owned(),
        ),
        SceneSource::Default => loaded.source.label(),
    };
    let mut request = DrawingRequest {
        method: args.projection.unwrap_or_default(),
        scale: args.scale,
        hidden: !args.no_hidden,
        crease_degrees: args.crease,
        section: args.section,
        oblique_angle: args.oblique_angle,
        title: title.clone(),
        ..DrawingRequest::default()
    };
    let camera = perspective_camera(args, &loaded.scene)?;
    let mut options = request.sheet_options();
    match &args.views {
        None => {}
        Some(list) if is_three_views(&list.0) => {}
        Some(list) => {
            request.views = DrawingViews::One(list.0[0]);
            options = request.sheet_options();
            let set_up = |views: &[DrawingView]| -> Vec<DrawingView> {
                views
                    .iter()
                    .map(|&v| match v {
                        DrawingView::Cavalier(_) => DrawingView::Cavalier(args.oblique_angle),
                        DrawingView::Cabinet(_) => DrawingView::Cabinet(args.oblique_angle),
                        DrawingView::Perspective(_) => DrawingView::Perspective(camera),
                        other => other,
                    })
                    .collect()
            };
            options.views = match beside_three_views(&list.0) {
                Some(more) => riss_drawing::ViewSet::ThreeViewsWith(set_up(&more)),
                None => riss_drawing::ViewSet::Views(set_up(&list.0)),
            };
        }
    }
    let sheet = riss_drawing::make_sheet(&loaded.scene, &options);
    write_drawing(&sheet, &args.out, args.json.as_deref())
        .map_err(|e| Error::DrawingOption(e.to_string()))?;
    let (visible, hidden) =
        sheet
            .views
            .iter()
            .flat_map(|v| v.lines.polylines())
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

/// The camera `--eye`, `--target`, `--up` and `--near` give perspective views; `None`
/// without `--eye` (the views frame the scene). A usage error when no view is perspective
/// or the camera is degenerate.
fn perspective_camera(
    args: &DrawingArgs,
    scene: &riss_scene::Scene,
) -> Result<Option<riss_math::CentralProjection>, Error> {
    let Some(eye) = args.eye else {
        return Ok(None);
    };
    let has_perspective = args.views.as_ref().is_some_and(|list| {
        list.0
            .iter()
            .any(|v| matches!(v, DrawingView::Perspective(_)))
    });
    if !has_perspective {
        return Err(Error::DrawingOption(
            "--eye: no perspective view to look from (add --views perspective)".to_owned(),
        ));
    }
    let bounds = scene.visible_world_aabb();
    let target = args.target.unwrap_or(if bounds.is_empty() {
        glam::DVec3::ZERO
    } else {
        bounds.center()
    });
    let near = args.near.unwrap_or(0.01 * (target - eye).length());
    riss_math::CentralProjection::new(eye, target, args.up.unwrap_or(glam::DVec3::Y), near)
        .map(Some)
        .map_err(|e| {
            Error::DrawingOption(format!(
                "--eye {eye}, --target {target}, --near {near}: {e}"
            ))
        })
}

/// Where the list holds front, top and one side view (right or left) and more: the
/// others, in order, to go beside the aligned three views.
fn beside_three_views(list: &[DrawingView]) -> Option<Vec<DrawingView>> {
    let sides = |v: &DrawingView| matches!(v, DrawingView::Right | DrawingView::Left);
    let once = |is: &dyn Fn(&DrawingView) -> bool| list.iter().filter(|v| is(v)).count() == 1;
    if list.len() <= 3
        || !once(&|v| *v == DrawingView::Front)
        || !once(&|v| *v == DrawingView::Top)
        || !once(&sides)
    {
        return None;
    }
    Some(
        list.iter()
            .filter(|v| !matches!(v, DrawingView::Front | DrawingView::Top) && !sides(v))
            .copied()
            .collect(),
    )
}

/// Whether the list is front, top and side (right or left) in any order: the aligned
/// three-view layout.
fn is_three_views(list: &[DrawingView]) -> bool {
    list.len() == 3
        && list.contains(&DrawingView::Front)
        && list.contains(&DrawingView::Top)
        && (list.contains(&DrawingView::Right) || list.contains(&DrawingView::Left))
}
