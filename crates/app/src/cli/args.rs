//! The command line's argument types and parsers. This module imports no command, so
//! that every command module can use it without a cycle.

use std::ffi::OsString;
use std::path::PathBuf;

use clap::{Args, CommandFactory, FromArgMatches, Parser, Subcommand, ValueEnum};
use glam::DVec3;
use riss_editor::views::ViewKind;
use riss_math::Ray;

/// The subcommands, listed when `riss` runs without one.
pub const SUBCOMMAND_HINT: &str = "\
Subcommands (`riss [FILE]` without one opens the editor window):
  riss info [SCENE] [--json]
      the hierarchy: triangle counts, local and world boxes, load timings
  riss pick SCENE --ray=OX,OY,OZ,DX,DY,DZ [--ray=...]... [--all]
  riss pick SCENE --view top|front|side|persp --size WxH --pixel=X,Y [--pixel=...]... [--all]
      one JSON line per query: the node, triangle, distance and points hit
  riss convert IN OUT [--local] [--ascii]
      convert between .obj, .gltf, .glb, .stl and .ply by the extensions
  riss render SCENE --out FILE.png [--view all|top|front|side|persp] [--size WxH] [--mode shaded|wireframe|xray]
      the starting views headless to a PNG (all: front, side / top, persp)
  riss snap SCENE --view VIEW --size WxH --pixel=X,Y [--pixel=...]... [--tolerance PX] [--kinds vertex,midpoint,...] [--section DEPTH]
      one JSON line per pixel: the object snap nearest it (kind, node, world and local point)
  riss edit IN --out OUT [--node PATH] [--select-triangles LIST] [--select-linked T] [--select-box VIEW WxH X0,Y0,X1,Y1]
            [--delete] [--separate NAME] [--separate-loose] [--duplicate NAME] [--flip] [--move DX,DY,DZ]...
      steps applied in order, as the editor does them; the result written to OUT
  riss drawing SCENE --out FILE.svg|.pdf|.dxf [--views front,top,side|iso|cavalier|...] [--projection first|third]
               [--scale 1:N] [--no-hidden] [--crease DEG] [--section DEPTH] [--json PIECES.json]
      a drawing with exact hidden lines, at true scale, with a title block
  riss help [SUBCOMMAND]
SCENE is an .obj, .gltf, .glb or .stl file; '-' or 'default' is the built-in default scene.
";

/// riss: a CAD-style mesh editor (command line).
#[derive(Debug, Parser)]
#[command(name = "riss", version, about, long_about = None, args_conflicts_with_subcommands = true)]
pub struct Cli {
    /// What to do; without one, the `riss` binary opens the editor window (on FILE, or
    /// the default scene), and `riss::cli::run` prints the default scene's hierarchy.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// The scene the editor opens (.obj, .gltf, .glb, .stl); it must exist, so that a mistyped
    /// subcommand is an error here rather than a window with an error in it.
    #[arg(value_name = "FILE", value_parser = existing_file)]
    pub file: Option<PathBuf>,
}

/// The editor's FILE argument: an existing file.
fn existing_file(text: &str) -> Result<PathBuf, String> {
    let path = PathBuf::from(text);
    if path.is_file() {
        Ok(path)
    } else {
        Err(format!(
            "no such file, and no subcommand {text:?} (subcommands: info, pick, convert, render, snap, edit, drawing)"
        ))
    }
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print a scene's hierarchy: triangle counts, local and world boxes, load timings.
    Info(InfoArgs),
    /// Pick a scene with world rays or view pixels; one JSON line per query.
    Pick(PickArgs),
    /// Convert between OBJ, .gltf, .glb and STL (by the extensions).
    Convert(ConvertArgs),
    /// Render the starting views headless to a PNG.
    Render(RenderArgs),
    /// Object snaps at view pixels; one JSON line per pixel.
    Snap(SnapArgs),
    /// Edit a scene's triangles and nodes by steps applied in order, and write the result.
    Edit(EditArgs),
    /// A drawing of the scene with exact hidden lines: SVG, PDF or DXF.
    Drawing(DrawingArgs),
}

/// Arguments of `riss drawing`.
#[derive(Debug, Clone, Args)]
pub struct DrawingArgs {
    /// The scene (.obj, .gltf, .glb, .stl, .ply; '-' or 'default' for the default scene).
    pub scene: String,
    /// The drawing to write: .svg, .pdf or .dxf (by the extension). Written crash-safely;
    /// nothing is written on an error.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// The views: `front,top,side` (the default: the three Risse, aligned), or any list of
    /// front, back, top, bottom, side (right), left, iso, dimetric, trimetric, cavalier,
    /// cabinet, perspective, laid out in a row.
    #[arg(long, value_name = "VIEWS", value_parser = parse_drawing_views)]
    pub views: Option<DrawingViews>,
    /// First-angle (ISO E, the default) or third-angle (ISO A) arrangement.
    #[arg(long, value_name = "first|third", value_parser = parse_projection_method)]
    pub projection: Option<riss_drawing::ProjectionMethod>,
    /// The scale, `1:N` or `N:1` (1 model unit = 1 mm at 1:1); by default the largest ISO
    /// 5455 scale at which the views fit an A3 sheet.
    #[arg(long, value_name = "A:B", value_parser = parse_drawing_scale)]
    pub scale: Option<riss_drawing::Scale>,
    /// Leave hidden lines out.
    #[arg(long)]
    pub no_hidden: bool,
    /// Edges whose triangles meet at more than DEG degrees are drawn (default 30).
    #[arg(long, value_name = "DEG", default_value_t = 30.0, value_parser = parse_crease)]
    pub crease: f64,
    /// A section: the fraction (0 to 1) of the depth cut away in each view.
    #[arg(long, value_name = "DEPTH", value_parser = parse_section)]
    pub section: Option<f64>,
    /// The angle (degrees) of the receding axis of cavalier and cabinet views.
    #[arg(long, value_name = "DEG", default_value_t = 45.0, value_parser = parse_crease)]
    pub oblique_angle: f64,
    /// Also write every piece as JSON: `[{"view", "class", "hidden_by", "node", "sheet":
    /// [[x, y], ...], "world": [[x, y, z], ...]}]` (sheet in mm).
    #[arg(long, value_name = "PIECES.json")]
    pub json: Option<PathBuf>,
    /// The eye of perspective views (world); without it they look from the front-right-top
    /// and frame the scene, like the editor's perspective pane.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3)]
    pub eye: Option<DVec3>,
    /// The point perspective views look at (with `--eye`; default: the scene's centre).
    /// What lies in the plane through it is drawn at the sheet's scale.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, requires = "eye")]
    pub target: Option<DVec3>,
    /// Up on the sheet for perspective views (with `--eye`; default +Y).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, requires = "eye")]
    pub up: Option<DVec3>,
    /// What lies nearer the eye than this (along the view axis) is cut away (with `--eye`;
    /// default a hundredth of the eye's distance from the target).
    #[arg(long, value_name = "DISTANCE", value_parser = parse_positive, requires = "eye")]
    pub near: Option<f64>,
}

/// The views `--views` lists, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawingViews(pub Vec<riss_drawing::DrawingView>);

/// A comma-separated list of drawing views.
pub fn parse_drawing_views(text: &str) -> Result<DrawingViews, String> {
    let views = text
        .split(',')
        .map(|name| {
            name.parse::<riss_drawing::DrawingView>()
                .map_err(|e| e.to_string())
        })
        .collect::<Result<Vec<_>, _>>()?;
    if views.is_empty() {
        return Err("no view given".to_owned());
    }
    Ok(DrawingViews(views))
}

/// `first` or `third`.
pub fn parse_projection_method(text: &str) -> Result<riss_drawing::ProjectionMethod, String> {
    text.parse()
}

/// `1:N`, `N:1`.
pub fn parse_drawing_scale(text: &str) -> Result<riss_drawing::Scale, String> {
    text.parse()
}

/// An angle in degrees from 0 to 180.
pub fn parse_crease(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if (0.0..=180.0).contains(&v) => Ok(v),
        _ => Err(format!("{text:?} is not an angle from 0 to 180 degrees")),
    }
}

/// A positive, finite number.
pub fn parse_positive(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("{text:?} is not a positive number")),
    }
}

/// Arguments of `riss edit`: the steps are options that may repeat; [`parse`] puts them
/// in the order they were given ([`EditArgs::steps`]).
#[derive(Debug, Clone, Args)]
pub struct EditArgs {
    /// The scene to read (.obj, .gltf, .glb, .stl, .ply; '-' or 'default' for the default
    /// scene).
    pub input: String,
    /// The file to write, in any format riss saves (.glb, .gltf, .obj, .stl, .ply, by the
    /// extension; world coordinates for OBJ, STL and PLY). Nothing is written when a step
    /// fails.
    #[arg(long, value_name = "OUT")]
    pub out: PathBuf,
    /// Step: make the node at PATH (as `riss info` prints it, e.g. `root/arm`) the active
    /// one, in object mode.
    #[arg(long = "node", value_name = "PATH", action = clap::ArgAction::Append)]
    pub nodes: Vec<String>,
    /// Step: select exactly these triangles of the active node (`0-99,120`, or `all`),
    /// in triangle mode.
    #[arg(long = "select-triangles", value_name = "LIST", action = clap::ArgAction::Append)]
    pub select_triangles: Vec<String>,
    /// Step: add the connected part (vertices welded by position) containing TRIANGLE.
    #[arg(long = "select-linked", value_name = "TRIANGLE", action = clap::ArgAction::Append)]
    pub select_linked: Vec<u32>,
    /// Step: box select the active node's triangles in a view (VIEW WxH X0,Y0,X1,Y1, the
    /// view framed as `riss pick` frames it), as the editor does: triangles touching the
    /// box that are visible in the view.
    #[arg(long = "select-box", num_args = 3, value_names = ["VIEW", "WxH", "X0,Y0,X1,Y1"], action = clap::ArgAction::Append)]
    pub select_box: Vec<String>,
    /// Step: delete the selected triangles.
    #[arg(long, num_args = 0, default_missing_value = "true", action = clap::ArgAction::Append)]
    pub delete: Vec<bool>,
    /// Step: the selected triangles become a new node NAME (made unique) after the active one.
    #[arg(long, value_name = "NAME", action = clap::ArgAction::Append)]
    pub separate: Vec<String>,
    /// Step: every loose part of the active node becomes a node of its own.
    #[arg(long = "separate-loose", num_args = 0, default_missing_value = "true", action = clap::ArgAction::Append)]
    pub separate_loose: Vec<bool>,
    /// Step: copy the selected triangles into a new node NAME (made unique).
    #[arg(long, value_name = "NAME", action = clap::ArgAction::Append)]
    pub duplicate: Vec<String>,
    /// Step: reverse the winding and normals of the selected triangles.
    #[arg(long, num_args = 0, default_missing_value = "true", action = clap::ArgAction::Append)]
    pub flip: Vec<bool>,
    /// Step: move the selected triangles' vertices by DX,DY,DZ in the node's local frame
    /// (in object mode: the selected node, along its parent's axes).
    #[arg(long = "move", value_name = "DX,DY,DZ", value_parser = parse_vec3, allow_hyphen_values = true, action = clap::ArgAction::Append)]
    pub moves: Vec<DVec3>,
    /// The steps in the order given (filled by [`parse`]).
    #[arg(skip)]
    pub steps: Vec<EditStep>,
}

/// One step of `riss edit`.
#[derive(Debug, Clone, PartialEq)]
pub enum EditStep {
    /// `--node PATH`.
    Node(String),
    /// `--select-triangles LIST`.
    SelectTriangles(String),
    /// `--select-linked TRIANGLE`.
    SelectLinked(u32),
    /// `--select-box VIEW WxH X0,Y0,X1,Y1`.
    SelectBox {
        /// The view.
        view: String,
        /// The viewport size.
        size: String,
        /// The corners.
        corners: String,
    },
    /// `--delete`.
    Delete,
    /// `--separate NAME`.
    Separate(String),
    /// `--separate-loose`.
    SeparateLoose,
    /// `--duplicate NAME`.
    Duplicate(String),
    /// `--flip`.
    Flip,
    /// `--move DX,DY,DZ`.
    Move(DVec3),
}

impl EditStep {
    /// The step as typed, for messages (`--separate arm.001`).
    pub fn describe(&self) -> String {
        match self {
            EditStep::Node(p) => format!("--node {p}"),
            EditStep::SelectTriangles(l) => format!("--select-triangles {l}"),
            EditStep::SelectLinked(t) => format!("--select-linked {t}"),
            EditStep::SelectBox {
                view,
                size,
                corners,
            } => format!("--select-box {view} {size} {corners}"),
            EditStep::Delete => "--delete".to_owned(),
            EditStep::Separate(n) => format!("--separate {n}"),
            EditStep::SeparateLoose => "--separate-loose".to_owned(),
            EditStep::Duplicate(n) => format!("--duplicate {n}"),
            EditStep::Flip => "--flip".to_owned(),
            EditStep::Move(d) => format!("--move {},{},{}", d.x, d.y, d.z),
        }
    }
}

/// Parses `N` comma-separated finite numbers; `shape` names them for the error
/// (`X,Y,Z`).
pub fn parse_finite<const N: usize>(text: &str, shape: &str) -> Result<[f64; N], String> {
    let refuse = || format!("{text:?} is not {N} finite numbers {shape}");
    let parts: Vec<f64> = text
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| refuse())?;
    let values: [f64; N] = parts.try_into().map_err(|_| refuse())?;
    if values.iter().all(|v| v.is_finite()) {
        Ok(values)
    } else {
        Err(refuse())
    }
}

/// Parses `X,Y,Z`.
pub fn parse_vec3(text: &str) -> Result<DVec3, String> {
    parse_finite::<3>(text, "X,Y,Z").map(DVec3::from_array)
}

/// Arguments of `riss snap`.
#[derive(Debug, Clone, Args)]
pub struct SnapArgs {
    /// Scene file (.obj, .gltf, .glb, .stl, .ply); '-' or 'default' for the default scene.
    pub scene: String,
    /// The view: top, bottom, front, back, side, left or persp (framed as `riss pick`).
    #[arg(long, value_name = "VIEW")]
    pub view: ViewKind,
    /// The viewport size, e.g. 800x600.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub size: SizeArg,
    /// A pixel of the view (column, row from the top left); the snap nearest its centre.
    #[arg(
        long = "pixel",
        value_name = "X,Y",
        value_parser = parse_pixel,
        allow_hyphen_values = true,
        required = true
    )]
    pub pixels: Vec<PixelArg>,
    /// How far from the pixel a snap may be, in pixels (a positive number).
    #[arg(long, value_name = "PX", default_value = "10", value_parser = parse_tolerance, allow_hyphen_values = true)]
    pub tolerance: f64,
    /// The kinds to snap to, comma-separated: vertex, midpoint, edge, centre, face,
    /// origin, box, cursor, grid, intersection, perpendicular (default: vertex,
    /// midpoint, centre, origin, intersection).
    #[arg(long, value_name = "KINDS", value_parser = parse_snap_kinds)]
    pub kinds: Option<riss_scene::snap::SnapKinds>,
    /// A section: the fraction (0 to 1) of the scene's depth cut away along the view
    /// direction, as the editor's section slider.
    #[arg(long, value_name = "DEPTH", value_parser = parse_section, allow_hyphen_values = true)]
    pub section: Option<f64>,
    /// Orthographic views: snap only to points on visible surfaces.
    #[arg(long)]
    pub visible_only: bool,
    /// The grid spacing of `grid` snaps (world units, on the view plane through the
    /// origin).
    #[arg(long, value_name = "STEP", default_value = "1", value_parser = parse_tolerance)]
    pub grid: f64,
}

/// A positive finite number (tolerance, grid step).
pub fn parse_tolerance(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("{text:?} is not a positive number")),
    }
}

/// A section depth in [0, 1].
pub fn parse_section(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if (0.0..=1.0).contains(&v) => Ok(v),
        _ => Err(format!("{text:?} is not a number from 0 to 1")),
    }
}

/// A comma-separated list of snap kinds (at least one).
pub fn parse_snap_kinds(text: &str) -> Result<riss_scene::snap::SnapKinds, String> {
    let kinds = riss_scene::snap::SnapKinds::parse(text)?;
    if kinds.is_empty() {
        return Err("no snap kind given".to_owned());
    }
    Ok(kinds)
}

/// Arguments of `riss info`.
#[derive(Debug, Clone, Args)]
pub struct InfoArgs {
    /// Scene file (.obj, .gltf, .glb, .stl); '-', 'default' or nothing for the default scene.
    pub scene: Option<String>,
    /// Print one JSON document instead of the tree.
    #[arg(long)]
    pub json: bool,
}

/// A pixel of a `--pixel=X,Y` query (column X from the left, row Y from the top).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelArg {
    /// Column, 0 at the left.
    pub x: i64,
    /// Row, 0 at the top.
    pub y: i64,
}

/// A viewport size from `--size WxH`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SizeArg {
    /// Width in pixels (>= 1).
    pub width: u32,
    /// Height in pixels (>= 1).
    pub height: u32,
}

/// One query of `riss pick`: an index into [`PickArgs::rays`] or [`PickArgs::pixels`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QueryRef {
    /// The n-th `--ray`.
    Ray(usize),
    /// The n-th `--pixel`.
    Pixel(usize),
}

/// Arguments of `riss pick`.
#[derive(Debug, Clone, Args)]
pub struct PickArgs {
    /// Scene file (.obj, .gltf, .glb, .stl); '-' or 'default' for the default scene.
    pub scene: String,
    /// A world-space ray: origin and direction (any length but zero).
    #[arg(
        long = "ray",
        value_name = "OX,OY,OZ,DX,DY,DZ",
        value_parser = parse_ray,
        allow_hyphen_values = true
    )]
    pub rays: Vec<Ray>,
    /// The view of --pixel queries: top, bottom, front, back, side, left or persp.
    #[arg(long, value_name = "VIEW", requires = "pixels")]
    pub view: Option<ViewKind>,
    /// The viewport size of --pixel queries, e.g. 800x600.
    #[arg(long, value_name = "WxH", value_parser = parse_size, requires = "pixels")]
    pub size: Option<SizeArg>,
    /// A pixel of the view (column, row from the top left); its centre is picked.
    #[arg(
        long = "pixel",
        value_name = "X,Y",
        value_parser = parse_pixel,
        allow_hyphen_values = true,
        requires_all = ["view", "size"]
    )]
    pub pixels: Vec<PixelArg>,
    /// Also list every hit along each ray, sorted by distance.
    #[arg(long)]
    pub all: bool,
    /// Answer pixel queries from the GPU select buffer (ids and depth) instead of the ray.
    #[arg(long)]
    pub gpu: bool,
    /// The order the queries were given in (filled by [`parse`]); when it does not
    /// match `rays` and `pixels`, the rays come first.
    #[arg(skip)]
    pub order: Vec<QueryRef>,
}

impl PickArgs {
    /// The queries in the order they were given.
    pub fn queries(&self) -> Vec<QueryRef> {
        let rays = self
            .order
            .iter()
            .filter(|q| matches!(q, QueryRef::Ray(_)))
            .count();
        if self.order.len() == self.rays.len() + self.pixels.len() && rays == self.rays.len() {
            return self.order.clone();
        }
        (0..self.rays.len())
            .map(QueryRef::Ray)
            .chain((0..self.pixels.len()).map(QueryRef::Pixel))
            .collect()
    }
}

fn parse_numbers<const N: usize>(text: &str, what: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(format!(
            "expected {N} comma-separated numbers ({what}), got {}",
            parts.len()
        ));
    }
    let mut values = [0.0; N];
    for (value, part) in values.iter_mut().zip(&parts) {
        let parsed: f64 = part
            .parse()
            .map_err(|_| format!("{part:?} is not a number"))?;
        if !parsed.is_finite() {
            return Err(format!("{part:?} is not a finite number"));
        }
        *value = parsed;
    }
    Ok(values)
}

/// Parses `OX,OY,OZ,DX,DY,DZ` into a ray (direction normalized). Errors for a count other
/// than six, a non-number, a non-finite number, or a zero direction.
pub fn parse_ray(text: &str) -> Result<Ray, String> {
    let [ox, oy, oz, dx, dy, dz] = parse_numbers::<6>(text, "OX,OY,OZ,DX,DY,DZ")?;
    let direction = DVec3::new(dx, dy, dz);
    Ray::new(DVec3::new(ox, oy, oz), direction)
        .map_err(|e| format!("direction ({dx}, {dy}, {dz}) cannot be normalized: {e}"))
}

/// Parses `X,Y` (whole numbers; negative ones parse and are then outside any viewport).
pub fn parse_pixel(text: &str) -> Result<PixelArg, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [x, y] = parts.as_slice() else {
        return Err(format!(
            "expected X,Y (two whole numbers), got {} values",
            parts.len()
        ));
    };
    let number = |s: &str| {
        s.parse::<i64>()
            .map_err(|_| format!("{s:?} is not a whole number of pixels"))
    };
    Ok(PixelArg {
        x: number(x)?,
        y: number(y)?,
    })
}

/// Parses `WxH` (also `W,H`), both at least 1.
pub fn parse_size(text: &str) -> Result<SizeArg, String> {
    let Some((w, h)) = text.split_once(['x', 'X', ',']) else {
        return Err(format!("expected WxH such as 800x600, got {text:?}"));
    };
    let number = |s: &str| match s.trim().parse::<u32>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!(
            "{:?} is not a size in pixels (a whole number >= 1)",
            s.trim()
        )),
    };
    Ok(SizeArg {
        width: number(w)?,
        height: number(h)?,
    })
}

/// Parses a command line (the first item is the program name). `--help` and `--version`
/// come back as a [`clap::Error`] whose [`clap::Error::use_stderr`] is false.
pub fn parse<I, T>(args: I) -> Result<Cli, clap::Error>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let matches = Cli::command().try_get_matches_from(args)?;
    let mut cli = Cli::from_arg_matches(&matches).map_err(|e| e.format(&mut Cli::command()))?;
    if let (Some(Command::Pick(pick)), Some(sub)) =
        (&mut cli.command, matches.subcommand_matches("pick"))
    {
        let mut order: Vec<(usize, QueryRef)> = Vec::new();
        if let Some(indices) = sub.indices_of("rays") {
            order.extend(indices.enumerate().map(|(n, at)| (at, QueryRef::Ray(n))));
        }
        if let Some(indices) = sub.indices_of("pixels") {
            order.extend(indices.enumerate().map(|(n, at)| (at, QueryRef::Pixel(n))));
        }
        order.sort_by_key(|&(at, _)| at);
        pick.order = order.into_iter().map(|(_, q)| q).collect();
    }
    if let (Some(Command::Edit(edit)), Some(sub)) =
        (&mut cli.command, matches.subcommand_matches("edit"))
    {
        edit.steps = edit_steps(edit, sub);
    }
    Ok(cli)
}

/// Arguments of `riss convert`.
#[derive(Debug, Args)]
pub struct ConvertArgs {
    /// The scene to read (`.obj`, `.gltf`, `.glb`, `.stl`, `.ply`, or a file without an
    /// extension told by its content; `-` or `default` for the default scene).
    pub input: String,
    /// The file to write; its extension picks the format (`.glb`, `.gltf`, `.obj` with an
    /// `.mtl` beside it, `.stl`, `.ply`). Written crash-safely: a failure leaves any old
    /// file as it was.
    pub output: PathBuf,
    /// For OBJ, STL and PLY output: write every node's vertices in its local frame instead of
    /// world coordinates.
    #[arg(long)]
    pub local: bool,
    /// For STL and PLY output: write text instead of binary.
    #[arg(long)]
    pub ascii: bool,
}

/// The steps of `riss edit` in the order of their positions on the command line.
fn edit_steps(edit: &EditArgs, sub: &clap::ArgMatches) -> Vec<EditStep> {
    let mut order: Vec<(usize, EditStep)> = Vec::new();
    // Only what the command line gave counts (not a default value's index).
    let at = |id: &str| -> Vec<usize> {
        if sub.value_source(id) != Some(clap::parser::ValueSource::CommandLine) {
            return Vec::new();
        }
        sub.indices_of(id)
            .map(Iterator::collect)
            .unwrap_or_default()
    };
    for (i, path) in at("nodes").into_iter().zip(&edit.nodes) {
        order.push((i, EditStep::Node(path.clone())));
    }
    for (i, list) in at("select_triangles")
        .into_iter()
        .zip(&edit.select_triangles)
    {
        order.push((i, EditStep::SelectTriangles(list.clone())));
    }
    for (i, &t) in at("select_linked").into_iter().zip(&edit.select_linked) {
        order.push((i, EditStep::SelectLinked(t)));
    }
    // Three values per box: the index of each occurrence's first value.
    let boxes = at("select_box");
    for (k, values) in edit.select_box.chunks_exact(3).enumerate() {
        if let Some(&i) = boxes.get(3 * k) {
            order.push((
                i,
                EditStep::SelectBox {
                    view: values[0].clone(),
                    size: values[1].clone(),
                    corners: values[2].clone(),
                },
            ));
        }
    }
    for i in at("delete") {
        order.push((i, EditStep::Delete));
    }
    for (i, name) in at("separate").into_iter().zip(&edit.separate) {
        order.push((i, EditStep::Separate(name.clone())));
    }
    for i in at("separate_loose") {
        order.push((i, EditStep::SeparateLoose));
    }
    for (i, name) in at("duplicate").into_iter().zip(&edit.duplicate) {
        order.push((i, EditStep::Duplicate(name.clone())));
    }
    for i in at("flip") {
        order.push((i, EditStep::Flip));
    }
    for (i, &d) in at("moves").into_iter().zip(&edit.moves) {
        order.push((i, EditStep::Move(d)));
    }
    order.sort_by_key(|(i, _)| *i);
    order.into_iter().map(|(_, step)| step).collect()
}

/// Which views `riss render` draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViewChoice {
    /// The 2x2 layout (front, side / top, perspective).
    All,
    /// One view filling the image.
    One(ViewKind),
}

/// Parses `all` or a view name ([`ViewKind`]'s names).
pub fn parse_view_choice(text: &str) -> Result<ViewChoice, String> {
    if text.trim().eq_ignore_ascii_case("all") {
        return Ok(ViewChoice::All);
    }
    text.parse::<ViewKind>()
        .map(ViewChoice::One)
        .map_err(|e| format!("{e}, or all"))
}

/// `--mode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModeArg {
    /// Lit triangles with feature edges.
    Shaded,
    /// Every triangle edge.
    Wireframe,
    /// See-through triangles with their edges.
    Xray,
}

/// `--shading`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ShadingArg {
    /// Interpolated vertex normals.
    Smooth,
    /// One normal per triangle.
    Flat,
}

/// Arguments of `riss render`.
#[derive(Debug, Clone, Args)]
pub struct RenderArgs {
    /// Scene file (.obj, .gltf, .glb, .stl); '-' or 'default' for the default scene.
    pub scene: String,
    /// The PNG to write.
    #[arg(long, value_name = "FILE.png")]
    pub out: PathBuf,
    /// all (2x2: front, side / top, persp) or one of top, bottom, front, back, side,
    /// left, persp.
    #[arg(long, value_name = "VIEW", default_value = "all", value_parser = parse_view_choice)]
    pub view: ViewChoice,
    /// Image size in pixels.
    #[arg(long, value_name = "WxH", default_value = "1600x1200", value_parser = parse_size)]
    pub size: SizeArg,
    /// How triangles are drawn.
    #[arg(long, value_enum, default_value_t = ModeArg::Shaded)]
    pub mode: ModeArg,
    /// How normals are computed for lighting.
    #[arg(long, value_enum, default_value_t = ShadingArg::Smooth)]
    pub shading: ShadingArg,
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn rays_parse_with_negative_numbers_and_are_normalized() {
        let ray = parse_ray("-1,0,-2.5,3,0,-4").unwrap();
        assert_eq!(ray.origin(), DVec3::new(-1.0, 0.0, -2.5));
        assert!(
            ray.direction()
                .abs_diff_eq(DVec3::new(0.6, 0.0, -0.8), 1e-15)
        );
        assert!(parse_ray(" 1, 2, 3, 0, 0, 1e-3 ").is_ok());
    }

    #[test]
    fn bad_rays_are_refused() {
        assert!(parse_ray("0,0,0,0,0,0").unwrap_err().contains("direction"));
        assert!(parse_ray("1,2,3").unwrap_err().contains("6"));
        assert!(parse_ray("1,2,3,4,5,6,7").is_err());
        assert!(parse_ray("1,2,x,4,5,6").unwrap_err().contains("\"x\""));
        assert!(parse_ray("1,2,inf,4,5,6").is_err());
        assert!(parse_ray("1,2,NaN,4,5,6").is_err());
        assert!(parse_ray("").is_err());
    }

    #[test]
    fn pixels_and_sizes_parse() {
        assert_eq!(parse_pixel("3,-4"), Ok(PixelArg { x: 3, y: -4 }));
        assert!(parse_pixel("3").is_err());
        assert!(parse_pixel("3.5,1").is_err());
        assert_eq!(
            parse_size("800x600"),
            Ok(SizeArg {
                width: 800,
                height: 600
            })
        );
        assert_eq!(
            parse_size("8X6"),
            Ok(SizeArg {
                width: 8,
                height: 6
            })
        );
        assert!(parse_size("0x600").is_err());
        assert!(parse_size("800").is_err());
        assert!(parse_size("-8x6").is_err());
    }

    #[test]
    fn queries_keep_their_command_line_order() {
        let cli = parse([
            "riss",
            "pick",
            "-",
            "--pixel=1,2",
            "--ray=0,0,0,1,0,0",
            "--view",
            "top",
            "--pixel",
            "3,4",
            "--size",
            "10x10",
            "--ray",
            "-1,0,0,0,0,1",
        ])
        .unwrap();
        let Some(Command::Pick(pick)) = cli.command else {
            panic!("pick expected")
        };
        assert_eq!(
            pick.queries(),
            [
                QueryRef::Pixel(0),
                QueryRef::Ray(0),
                QueryRef::Pixel(1),
                QueryRef::Ray(1)
            ]
        );
        assert_eq!(pick.rays[1].origin(), DVec3::new(-1.0, 0.0, 0.0));
        assert_eq!(pick.view, Some(ViewKind::Top));
    }

    #[test]
    fn pixel_queries_need_view_and_size() {
        assert!(parse(["riss", "pick", "-", "--pixel=1,2"]).is_err());
        assert!(parse(["riss", "pick", "-", "--pixel=1,2", "--view=top"]).is_err());
        assert!(parse(["riss", "pick", "-", "--view=top", "--size=3x3"]).is_err());
        assert!(
            parse([
                "riss",
                "pick",
                "-",
                "--pixel=1,2",
                "--view=diag",
                "--size=3x3"
            ])
            .is_err()
        );
        assert!(
            parse(["riss", "pick", "--ray=0,0,0,1,0,0"]).is_err(),
            "SCENE is required"
        );
    }
}
