//! `riss render` (the editor's starting views, headless, to a PNG) and `riss pick --gpu`
//! (pixel queries answered from the select buffer instead of the ray).
//!
//! ```text
//! riss render SCENE --out FILE.png [--view all|top|front|side|persp|...] [--size WxH]
//!             [--mode shaded|wireframe|xray] [--shading smooth|flat]
//! ```
//!
//! `--view all` (the default) is the classic CAD 2x2 layout ([`LAYOUT_2X2`]): top left
//! Front (Aufriss), top right Side (Kreuzriss), bottom left Top (Grundriss), bottom right
//! Perspective. Front sits above Top and beside Side, so that Front and Top share the X
//! axis column-wise and Front and Side share the Y axis row-wise (first-angle-style
//! alignment as in the lecture's Haupt-Risse). The three orthographic quadrants are one
//! three-view drawing: framed together at one common scale and aligned
//! ([`frame_all_linked`] of the scene's visible world box), as the editor's linked views
//! are; one view alone is [`frame_all`] for the whole image. The default size is
//! 1600x1200.
//!
//! The PNG is written to a temporary file in the output's folder and renamed over the
//! output at the end, so a failure never leaves a half-written image.

use std::io::Write;
use std::path::Path;
use std::time::Instant;

use glam::DVec2;
use riss_math::{DAabb, Viewport};
use riss_render::{Frame, PixelRect, RenderMode, Renderer, RgbaImage, Shading, View};
use riss_scene::{Hit, Scene};

use super::args::{ModeArg, PickArgs, QueryRef, RenderArgs, ShadingArg, SizeArg, ViewChoice};
use crate::Error;
use crate::draw_list::{GpuScene, Highlights, build_draw_list, node_for_pick};
use riss_editor::files::{SceneSource, load_scene};
use riss_editor::views::{LAYOUT_2X2, ViewKind, frame_all, frame_all_linked};

impl From<ModeArg> for RenderMode {
    fn from(mode: ModeArg) -> Self {
        match mode {
            ModeArg::Shaded => RenderMode::Shaded,
            ModeArg::Wireframe => RenderMode::Wireframe,
            ModeArg::Xray => RenderMode::XRay,
        }
    }
}

impl From<ShadingArg> for Shading {
    fn from(shading: ShadingArg) -> Self {
        match shading {
            ShadingArg::Smooth => Shading::Smooth,
            ShadingArg::Flat => Shading::Flat,
        }
    }
}

/// The views of `choice` for a `width` x `height` image of a scene with this visible
/// world box, each with its starting camera. One view is [`frame_all`] for the whole
/// image; the 2x2 layout is a three-view drawing: its three orthographic views are linked
/// ([`frame_all_linked`]) at one common scale, front and top aligned in X, front and side
/// in height, as the editor's linked views are.
pub fn layout(
    choice: ViewChoice,
    width: u32,
    height: u32,
    bounds: DAabb,
) -> Result<Vec<(ViewKind, View)>, Error> {
    match choice {
        ViewChoice::One(kind) => {
            let camera = frame_all(kind, bounds, width, height);
            Ok(vec![(
                kind,
                View::new(camera, PixelRect::full(width, height)),
            )])
        }
        ViewChoice::All => {
            if width < 2 || height < 2 {
                return Err(Error::RenderOption(format!(
                    "--view all needs an image of at least 2x2 pixels, not {width}x{height}"
                )));
            }
            let rects: Vec<(ViewKind, PixelRect)> = LAYOUT_2X2
                .into_iter()
                .zip(PixelRect::quadrants(width, height))
                .collect();
            let sizes: Vec<(ViewKind, DVec2)> = rects
                .iter()
                .map(|&(kind, rect)| {
                    (
                        kind,
                        DVec2::new(f64::from(rect.width), f64::from(rect.height)),
                    )
                })
                .collect();
            let cameras = frame_all_linked(&sizes, bounds);
            Ok(rects
                .into_iter()
                .zip(cameras)
                .map(|((kind, rect), camera)| (kind, View::new(camera, rect)))
                .collect())
        }
    }
}

/// Writes a PNG through a temporary file in the same folder, renamed over `path` when
/// complete.
pub fn write_png_atomically(path: &Path, image: &RgbaImage) -> Result<(), Error> {
    let io_error = |source: std::io::Error| Error::WriteImage {
        path: path.to_path_buf(),
        source,
    };
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut temporary = tempfile::Builder::new()
        .prefix(".riss-render-")
        .suffix(".png.tmp")
        .tempfile_in(folder)
        .map_err(io_error)?;
    {
        let mut writer = std::io::BufWriter::new(temporary.as_file_mut());
        image
            .write_png(&mut writer)
            .map_err(|e| Error::WriteImage {
                path: path.to_path_buf(),
                source: std::io::Error::other(e.to_string()),
            })?;
        writer.flush().map_err(io_error)?;
    }
    // tempfile creates the file readable by its owner only; an image is for everyone (an
    // existing output keeps its mode).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(path).map_or(0o644, |m| m.permissions().mode() & 0o7777);
        temporary
            .as_file()
            .set_permissions(std::fs::Permissions::from_mode(mode))
            .map_err(io_error)?;
    }
    temporary.as_file().sync_all().map_err(io_error)?;
    temporary.persist(path).map_err(|e| io_error(e.error))?;
    Ok(())
}

/// `riss render`: renders the scene's starting views headless and writes a PNG; prints
/// one summary line to `out`, import warnings to `err`.
pub fn render(args: &RenderArgs, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Error> {
    let started = Instant::now();
    let loaded = load_scene(&SceneSource::from_arg(&args.scene))?;
    for warning in &loaded.warnings {
        writeln!(err, "warning: {warning}")?;
    }
    let scene = &loaded.scene;
    let (width, height) = (args.size.width, args.size.height);
    let mut views = layout(args.view, width, height, scene.visible_world_aabb())?;
    for (_, view) in &mut views {
        view.mode = args.mode.into();
        view.shading = args.shading.into();
    }
    let mut renderer = Renderer::new_headless()?;
    let gpu = GpuScene::upload(&renderer, scene)?;
    let list = build_draw_list(scene, &gpu, &Highlights::default());
    let views: Vec<View> = views.into_iter().map(|(_, v)| v).collect();
    let target = renderer.create_target(width, height)?;
    let stats = renderer.render(&target, &list, &views)?;
    let image = renderer.read_color(&target)?;
    write_png_atomically(&args.out, &image)?;
    let triangles: u64 = stats.views.iter().map(|v| v.triangles).sum();
    let adapter = renderer
        .adapter_info()
        .map_or_else(String::new, |a| format!(", {} ({:?})", a.name, a.backend));
    writeln!(
        out,
        "wrote {} ({width}x{height}, {} view{}, {triangles} triangles drawn{adapter}, {:.0} ms)",
        args.out.display(),
        views.len(),
        if views.len() == 1 { "" } else { "s" },
        started.elapsed().as_secs_f64() * 1e3,
    )?;
    Ok(())
}

/// Renders the one view of a `riss pick --gpu` query: the view's starting camera for the
/// whole `--size`, exactly as the CPU pick builds its rays.
pub fn render_pick_view(scene: &Scene, view: ViewKind, size: SizeArg) -> Result<Frame, Error> {
    let camera = frame_all(view, scene.visible_world_aabb(), size.width, size.height);
    let views = [View::new(camera, PixelRect::full(size.width, size.height))];
    let mut renderer = Renderer::new_headless()?;
    let gpu = GpuScene::upload(&renderer, scene)?;
    let list = build_draw_list(scene, &gpu, &Highlights::default());
    Ok(renderer.render_offscreen(&list, &views, size.width, size.height)?)
}

/// The hit the select buffer reports at pixel (x, y): the node and triangle from the id
/// buffer; the world point from the depth, unprojected with the view's f64 inverse
/// clip_from_world at the pixel's centre; everything else finished by [`Scene::hit_at`]
/// as the CPU pick finishes its hits. `None` for the background.
pub fn gpu_hit(scene: &Scene, frame: &Frame, x: u32, y: u32) -> Result<Option<Hit>, Error> {
    let Some(pick) = frame.pick(x, y) else {
        return Ok(None);
    };
    let view = &frame.views[pick.view];
    let viewport: Viewport = view.rect.viewport();
    let pixel = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
    let ray = view
        .camera
        .pick_ray(&viewport, pixel)
        .map_err(|source| Error::GpuPick(format!("pixel {x},{y}: pick ray: {source}")))?;
    let stale = || {
        Error::GpuPick(format!(
            "pixel {x},{y}: the select buffer names {:?}, which the scene does not have",
            pick.id
        ))
    };
    let node_id = node_for_pick(scene, pick.id.node).ok_or_else(stale)?;
    let hit = scene
        .hit_at(node_id, pick.id.triangle, pick.point_in_world, &ray)
        .map_err(|e| {
            Error::GpuPick(format!(
                "pixel {x},{y}: the select buffer names {:?}, which the scene cannot answer: {e}",
                pick.id
            ))
        })?;
    Ok(Some(hit))
}

/// The answers of `riss pick --gpu`, one per query in order: pixel queries only, from
/// one render of the view at `--size`. A `--ray` query or `--all` is an error (the select
/// buffer holds the nearest surface of view pixels only).
pub fn gpu_pick_hits(scene: &Scene, args: &PickArgs) -> Result<Vec<Option<Hit>>, Error> {
    let queries = args.queries();
    if queries.iter().any(|q| matches!(q, QueryRef::Ray(_))) {
        return Err(Error::GpuPick(
            "--ray queries cannot be answered with --gpu: the select buffer holds what the \
             pixels of a view show (use --pixel=X,Y with --view and --size, or drop --gpu)"
                .into(),
        ));
    }
    if args.all {
        return Err(Error::GpuPick(
            "--all cannot be answered with --gpu: the select buffer holds only the nearest \
             surface of each pixel (drop --gpu for every hit along the ray)"
                .into(),
        ));
    }
    if queries.is_empty() {
        return Err(Error::NoQuery);
    }
    let (Some(view), Some(size)) = (args.view, args.size) else {
        return Err(Error::GpuPick("--pixel needs --view and --size".into()));
    };
    let frame = render_pick_view(scene, view, size)?;
    queries
        .into_iter()
        .map(|query| {
            let n = match query {
                QueryRef::Pixel(n) => n,
                QueryRef::Ray(_) => return Err(Error::GpuPick("--ray with --gpu".into())),
            };
            let pixel = args.pixels[n];
            let inside = (0..i64::from(size.width)).contains(&pixel.x)
                && (0..i64::from(size.height)).contains(&pixel.y);
            if !inside {
                return Err(Error::PixelOutside {
                    x: pixel.x,
                    y: pixel.y,
                    width: size.width,
                    height: size.height,
                });
            }
            gpu_hit(scene, &frame, pixel.x as u32, pixel.y as u32)
        })
        .collect()
}
