//! Drawings of the document: the choices of File > Export drawing and `riss drawing`, the
//! sheet they make, and the file they write (SVG, PDF or DXF by the extension, crash-safe).

use std::path::{Path, PathBuf};

use riss_drawing::{
    DrawingOptions, DrawingView, ProjectionMethod, Scale, Sheet, SheetOptions, ViewSet, make_sheet,
    pieces_json, to_dxf, to_pdf, to_svg,
};
use riss_math::{Camera, CentralProjection, Projection};
use riss_scene::Scene;
use riss_scene::persist::{PersistError, atomic_write};

/// File dialog filters for drawings (label, extensions).
pub const DRAWING_FORMATS: &[(&str, &[&str])] = &[
    ("SVG drawing", &["svg"]),
    ("PDF drawing", &["pdf"]),
    ("DXF drawing", &["dxf"]),
];

/// Which views a drawing shows, as the export dialog offers them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DrawingViews {
    /// Front, top and side, aligned (the three Risse).
    ThreeViews,
    /// The three Risse, aligned, and an isometric view in the quadrant they leave free.
    ThreeViewsAndIsometric,
    /// One view.
    One(DrawingView),
}

impl DrawingViews {
    /// The choices of the export dialog, in its order.
    pub const CHOICES: [DrawingViews; 14] = [
        DrawingViews::ThreeViews,
        DrawingViews::ThreeViewsAndIsometric,
        DrawingViews::One(DrawingView::Front),
        DrawingViews::One(DrawingView::Top),
        DrawingViews::One(DrawingView::Right),
        DrawingViews::One(DrawingView::Left),
        DrawingViews::One(DrawingView::Back),
        DrawingViews::One(DrawingView::Bottom),
        DrawingViews::One(DrawingView::Isometric),
        DrawingViews::One(DrawingView::Dimetric),
        DrawingViews::One(DrawingView::Trimetric),
        DrawingViews::One(DrawingView::Cavalier(45.0)),
        DrawingViews::One(DrawingView::Cabinet(45.0)),
        DrawingViews::One(DrawingView::Perspective(None)),
    ];

    /// The label of the choice.
    pub fn label(self) -> &'static str {
        match self {
            DrawingViews::ThreeViews => "Three views (front, top, side)",
            DrawingViews::ThreeViewsAndIsometric => "Three views and isometric",
            DrawingViews::One(view) => view.title(),
        }
    }
}

/// Everything a drawing export is asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawingRequest {
    /// The views.
    pub views: DrawingViews,
    /// First or third angle.
    pub method: ProjectionMethod,
    /// `None`: the largest ISO 5455 scale that fits A3.
    pub scale: Option<Scale>,
    /// Draw hidden lines.
    pub hidden: bool,
    /// Crease angle (degrees).
    pub crease_degrees: f64,
    /// A section at this fraction of the depth, if any.
    pub section: Option<f64>,
    /// The receding axis's angle of oblique views (degrees).
    pub oblique_angle: f64,
    /// The title block's name.
    pub title: String,
    /// The camera of perspective views (the editor's perspective pane); `None` frames the
    /// scene from the pane's default direction.
    pub perspective_camera: Option<CentralProjection>,
}

impl Default for DrawingRequest {
    fn default() -> Self {
        Self {
            views: DrawingViews::ThreeViews,
            method: ProjectionMethod::FirstAngle,
            scale: None,
            hidden: true,
            crease_degrees: 30.0,
            section: None,
            oblique_angle: 45.0,
            title: String::new(),
            perspective_camera: None,
        }
    }
}

impl DrawingRequest {
    /// The sheet options of the request.
    pub fn sheet_options(&self) -> SheetOptions {
        let angle = self.oblique_angle;
        let views = match self.views {
            DrawingViews::ThreeViews => ViewSet::ThreeViews,
            DrawingViews::ThreeViewsAndIsometric => {
                ViewSet::ThreeViewsWith(vec![DrawingView::Isometric])
            }
            DrawingViews::One(DrawingView::Cavalier(_)) => {
                ViewSet::Views(vec![DrawingView::Cavalier(angle)])
            }
            DrawingViews::One(DrawingView::Cabinet(_)) => {
                ViewSet::Views(vec![DrawingView::Cabinet(angle)])
            }
            DrawingViews::One(DrawingView::Perspective(_)) => {
                ViewSet::Views(vec![DrawingView::Perspective(self.perspective_camera)])
            }
            DrawingViews::One(view) => ViewSet::Views(vec![view]),
        };
        SheetOptions {
            views,
            method: self.method,
            scale: self.scale,
            title: self.title.clone(),
            drawing: DrawingOptions {
                crease_degrees: self.crease_degrees,
                hidden: self.hidden,
                section: self.section,
            },
        }
    }

    /// The sheet of `scene`.
    pub fn sheet(&self, scene: &Scene) -> Sheet {
        make_sheet(scene, &self.sheet_options())
    }
}

/// The drawing camera of a perspective pane's camera: its eye, centre, up and near plane
/// (the field of view does not matter: the drawing frames what it shows). `None` for an
/// orthographic camera or one the drawing cannot use (near plane past the centre).
pub fn perspective_drawing_camera(camera: &Camera) -> Option<CentralProjection> {
    let Projection::Perspective { near, .. } = camera.projection else {
        return None;
    };
    let focal = camera.eye.distance(camera.center);
    CentralProjection::new(camera.eye, camera.center, camera.up, near.min(0.5 * focal)).ok()
}

/// Why a drawing was not written; nothing was.
#[derive(Debug, thiserror::Error)]
pub enum DrawingError {
    /// The extension is not .svg, .pdf or .dxf.
    #[error("{}: the extension must be .svg, .pdf or .dxf", path.display())]
    Format {
        /// The file asked for.
        path: PathBuf,
    },
    /// The folder of the file does not exist.
    #[error("{}: the folder {} does not exist; nothing written", path.display(), folder.display())]
    NoFolder {
        /// The file asked for.
        path: PathBuf,
        /// Its folder.
        folder: PathBuf,
    },
    /// The DXF writer refused the sheet.
    #[error("{}: {message}", path.display())]
    Dxf {
        /// The file asked for.
        path: PathBuf,
        /// What the writer said.
        message: String,
    },
    /// Writing failed; an old file is as it was.
    #[error(transparent)]
    Persist(#[from] PersistError),
}

/// Checks that `path`'s folder exists.
fn check_folder(path: &Path) -> Result<(), DrawingError> {
    if let Some(folder) = path.parent().filter(|f| !f.as_os_str().is_empty())
        && !folder.is_dir()
    {
        return Err(DrawingError::NoFolder {
            path: path.to_path_buf(),
            folder: folder.to_path_buf(),
        });
    }
    Ok(())
}

/// The drawing formats riss writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum DrawingFormat {
    Svg,
    Pdf,
    Dxf,
}

/// The format `path`'s extension names.
fn drawing_format(path: &Path) -> Result<DrawingFormat, DrawingError> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("svg") => Ok(DrawingFormat::Svg),
        Some("pdf") => Ok(DrawingFormat::Pdf),
        Some("dxf") => Ok(DrawingFormat::Dxf),
        _ => Err(DrawingError::Format {
            path: path.to_path_buf(),
        }),
    }
}

/// Checks a drawing's target before any work: a known extension, an existing folder.
pub fn check_drawing_path(path: &Path) -> Result<(), DrawingError> {
    drawing_format(path)?;
    check_folder(path)
}

/// The file bytes of a sheet for `path`'s extension.
pub fn drawing_bytes(sheet: &Sheet, path: &Path) -> Result<Vec<u8>, DrawingError> {
    match drawing_format(path)? {
        DrawingFormat::Svg => Ok(to_svg(sheet).into_bytes()),
        DrawingFormat::Pdf => Ok(to_pdf(sheet)),
        DrawingFormat::Dxf => to_dxf(sheet).map_err(|e| DrawingError::Dxf {
            path: path.to_path_buf(),
            message: e.to_string(),
        }),
    }
}

/// Writes a sheet (and, with `json`, its pieces): every check first, so that a refusal
/// writes nothing; each file crash-safely.
pub fn write_drawing(sheet: &Sheet, path: &Path, json: Option<&Path>) -> Result<(), DrawingError> {
    check_folder(path)?;
    if let Some(json) = json {
        check_folder(json)?;
    }
    let bytes = drawing_bytes(sheet, path)?;
    let pieces =
        match json {
            Some(_) => Some(serde_json::to_vec_pretty(&pieces_json(sheet)).map_err(|e| {
                PersistError::Io {
                    path: path.to_path_buf(),
                    source: std::io::Error::other(e),
                }
            })?),
            None => None,
        };
    atomic_write(path, |w| w.write_all(&bytes))?;
    if let (Some(json), Some(pieces)) = (json, pieces) {
        atomic_write(json, |w| w.write_all(&pieces))?;
    }
    Ok(())
}

/// A drawing file name next to `scene_path`: `NAME.drawing.svg`.
pub fn suggested_drawing_path(scene_path: &Path) -> PathBuf {
    let stem = scene_path
        .file_stem()
        .map_or_else(|| "drawing".into(), |s| s.to_string_lossy().into_owned());
    scene_path.with_file_name(format!("{stem}.drawing.svg"))
}
