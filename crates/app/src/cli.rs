//! The command line: `riss info`, `riss pick`, `riss convert` and `riss render`.
//!
//! ```text
//! riss info [SCENE] [--json]
//! riss pick SCENE --ray=OX,OY,OZ,DX,DY,DZ [--ray=...]... [--all]
//! riss pick SCENE --view top|front|side|persp --size WxH --pixel=X,Y [--pixel=...]... [--all]
//! riss pick SCENE --view VIEW --size WxH --pixel=X,Y [--pixel=...]... --gpu
//! riss render SCENE --out FILE.png [--view all|VIEW] [--size WxH] [--mode shaded|wireframe|xray]
//! ```
//!
//! `riss render` and `pick --gpu` are in [`crate::render_cmd`]. With `--gpu`, pixel
//! queries are answered from the select buffer of one render of the view (id buffer and
//! depth) instead of the ray, in the same JSON lines.
//!
//! SCENE is an `.obj`, `.gltf` or `.glb` file; `-` or `default` (or, for `info`, nothing)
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
//! (X + 0.5, Y + 0.5) of the view's starting camera ([`crate::views::frame_all`] of the
//! scene's visible world box for that size), from [`riss_math::Camera::pick_ray`];
//! `clip_from_world` is that camera's matrix for z in [0, 1]
//! ([`riss_math::DepthRange::ZeroToOne`]), column-major.
//!
//! The functions here take parsed arguments and write to any [`Write`], so they are
//! tested without a process; [`run_args`] also parses.

use std::ffi::OsString;
use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;
use std::time::Duration;

use clap::{Args, CommandFactory, FromArgMatches, Parser, Subcommand};
use glam::{DVec2, DVec3};
use riss_math::{Aabb, DAabb, DepthRange, Ray, Viewport};
use riss_scene::{Hit, PickOptions, Scene};
use serde::Serialize;

use crate::Error;
use crate::load::{LoadedScene, SceneSource, load_scene};
use crate::views::{ViewKind, frame_all};

/// The subcommands, listed when `riss` runs without one.
pub const SUBCOMMAND_HINT: &str = "\
Subcommands (`riss [FILE]` without one opens the editor window):
  riss info [SCENE] [--json]
      the hierarchy: triangle counts, local and world boxes, load timings
  riss pick SCENE --ray=OX,OY,OZ,DX,DY,DZ [--ray=...]... [--all]
  riss pick SCENE --view top|front|side|persp --size WxH --pixel=X,Y [--pixel=...]... [--all]
      one JSON line per query: the node, triangle, distance and points hit
  riss convert IN OUT [--local]
      convert between .obj, .gltf and .glb by the extensions
  riss render SCENE --out FILE.png [--view all|top|front|side|persp] [--size WxH] [--mode shaded|wireframe|xray]
      the starting views headless to a PNG (all: front, side / top, persp)
  riss help [SUBCOMMAND]
SCENE is an .obj, .gltf or .glb file; '-' or 'default' is the built-in default scene.
";

/// riss: a CAD-style mesh editor (command line).
#[derive(Debug, Parser)]
#[command(name = "riss", version, about, long_about = None, args_conflicts_with_subcommands = true)]
pub struct Cli {
    /// What to do; without one, the `riss` binary opens the editor window (on FILE, or
    /// the default scene), and [`run`] prints the default scene's hierarchy.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// The scene the editor opens (.obj, .gltf, .glb); it must exist, so that a mistyped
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
            "no such file, and no subcommand {text:?} (subcommands: info, pick, convert, render)"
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
    /// Convert between OBJ, .gltf and .glb (by the extensions).
    Convert(crate::convert_cmd::ConvertArgs),
    /// Render the starting views headless to a PNG.
    Render(crate::render_cmd::RenderArgs),
}

/// Arguments of `riss info`.
#[derive(Debug, Clone, Args)]
pub struct InfoArgs {
    /// Scene file (.obj, .gltf, .glb); '-', 'default' or nothing for the default scene.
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
    /// Scene file (.obj, .gltf, .glb); '-' or 'default' for the default scene.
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
    Ok(cli)
}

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
        Some(Command::Convert(args)) => crate::convert_cmd::convert(args, out, err),
        Some(Command::Render(args)) => crate::render_cmd::render(args, out, err),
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

fn warn_all(loaded: &LoadedScene, err: &mut dyn Write) -> Result<(), Error> {
    for warning in &loaded.warnings {
        writeln!(err, "warning: {warning}")?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// riss info

#[derive(Serialize)]
struct BoxJson {
    min: [f64; 3],
    max: [f64; 3],
}

impl BoxJson {
    fn of(b: &DAabb) -> Option<Self> {
        (!b.is_empty()).then(|| BoxJson {
            min: b.min.to_array(),
            max: b.max.to_array(),
        })
    }
}

#[derive(Serialize)]
struct NodeJson {
    path: String,
    name: String,
    parent: Option<String>,
    depth: usize,
    mesh: Option<String>,
    triangles: usize,
    local_aabb: Option<BoxJson>,
    world_aabb: Option<BoxJson>,
    subtree_aabb: Option<BoxJson>,
    visible: bool,
    effectively_visible: bool,
}

#[derive(Serialize)]
struct TotalsJson {
    nodes: usize,
    hidden_nodes: usize,
    meshes: usize,
    stored_triangles: usize,
    instanced_triangles: usize,
    visible_world_aabb: Option<BoxJson>,
}

#[derive(Serialize)]
struct TimingsJson {
    parse: f64,
    scene_build: f64,
    total: f64,
}

#[derive(Serialize)]
struct InfoJson {
    scene: String,
    nodes: Vec<NodeJson>,
    totals: TotalsJson,
    timings_ms: TimingsJson,
    warnings: Vec<String>,
}

fn milliseconds(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// The data `riss info` prints, per node in depth-first order.
fn info_json(loaded: &LoadedScene) -> InfoJson {
    let scene = &loaded.scene;
    let mesh_box = |id| -> Option<Aabb> { scene.mesh(id).map(|m| m.local_aabb()) };
    let nodes = scene
        .depth_first()
        .into_iter()
        .filter_map(|(id, depth)| {
            let node = scene.node(id)?;
            let mesh = node.mesh().and_then(|m| scene.mesh(m));
            Some(NodeJson {
                path: scene.path(id).unwrap_or_default(),
                name: node.name().to_owned(),
                parent: node.parent().and_then(|p| scene.path(p)),
                depth,
                mesh: mesh.map(|m| m.name().to_owned()),
                triangles: mesh.map_or(0, |m| m.triangle_count()),
                local_aabb: node
                    .mesh()
                    .and_then(mesh_box)
                    .and_then(|b| BoxJson::of(&b.as_daabb())),
                world_aabb: BoxJson::of(&node.world_aabb()),
                subtree_aabb: BoxJson::of(&node.subtree_aabb()),
                visible: node.visible(),
                effectively_visible: node.effectively_visible(),
            })
        })
        .collect::<Vec<_>>();
    let stats = scene.stats();
    InfoJson {
        scene: loaded.source.label(),
        totals: TotalsJson {
            nodes: stats.nodes,
            hidden_nodes: nodes.iter().filter(|n| !n.effectively_visible).count(),
            meshes: stats.meshes,
            stored_triangles: stats.stored_triangles,
            instanced_triangles: stats.instanced_triangles,
            visible_world_aabb: BoxJson::of(&scene.visible_world_aabb()),
        },
        nodes,
        timings_ms: TimingsJson {
            parse: milliseconds(loaded.parse_time),
            scene_build: milliseconds(loaded.build_time),
            total: milliseconds(loaded.parse_time + loaded.build_time),
        },
        warnings: loaded.warnings.iter().map(ToString::to_string).collect(),
    }
}

/// A number for people: at most 4 decimals, trailing zeros dropped, no "-0".
fn number(x: f64) -> String {
    if !x.is_finite() {
        return x.to_string();
    }
    if x != 0.0 && (x.abs() >= 1e9 || x.abs() < 1e-4) {
        return format!("{x:.3e}");
    }
    let mut s = format!("{x:.4}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" { "0".to_owned() } else { s }
}

fn point(p: [f64; 3]) -> String {
    format!("({}, {}, {})", number(p[0]), number(p[1]), number(p[2]))
}

fn boxed(b: &Option<BoxJson>) -> String {
    match b {
        Some(b) => format!("{}..{}", point(b.min), point(b.max)),
        None => "empty".to_owned(),
    }
}

/// The human-readable tree of `riss info`.
fn write_info_text(report: &InfoJson, out: &mut dyn Write) -> Result<(), Error> {
    let mut text = String::new();
    let label = if report.scene == crate::load::DEFAULT_SCENE_NAME {
        format!("{} (the built-in default scene)", report.scene)
    } else {
        report.scene.clone()
    };
    let _ = writeln!(text, "scene {label}");
    let width = report
        .nodes
        .iter()
        .map(|n| 2 * n.depth + n.name.chars().count())
        .max()
        .unwrap_or(0)
        .max(4);
    let mesh_width = report
        .nodes
        .iter()
        .filter_map(|n| n.mesh.as_ref().map(|m| m.chars().count()))
        .max()
        .unwrap_or(0)
        .max(7);
    let _ = writeln!(
        text,
        "{:width$}  {:mesh_width$}  {:>9}  local box (mesh)  |  world box (node)",
        "node", "mesh", "triangles"
    );
    for node in &report.nodes {
        let name = format!("{}{}", "  ".repeat(node.depth), node.name);
        let hidden = match (node.visible, node.effectively_visible) {
            (false, _) => "  [hidden]",
            (true, false) => "  [hidden by a parent]",
            (true, true) => "",
        };
        match &node.mesh {
            Some(mesh) => {
                let _ = writeln!(
                    text,
                    "{name:width$}  {mesh:mesh_width$}  {:>9}  {}  |  {}{hidden}",
                    node.triangles,
                    boxed(&node.local_aabb),
                    boxed(&node.world_aabb),
                );
            }
            None => {
                let _ = writeln!(
                    text,
                    "{name:width$}  {:mesh_width$}  {:>9}  subtree {}{hidden}",
                    "-",
                    "-",
                    boxed(&node.subtree_aabb),
                );
            }
        }
    }
    let t = &report.totals;
    let _ = writeln!(
        text,
        "total: {} nodes ({} hidden), {} meshes, {} triangles stored, {} drawn (instances \
         counted each time); visible world box {}",
        t.nodes,
        t.hidden_nodes,
        t.meshes,
        t.stored_triangles,
        t.instanced_triangles,
        boxed(&t.visible_world_aabb),
    );
    let ms = &report.timings_ms;
    let _ = writeln!(
        text,
        "load: parse {:.3} ms, scene+BVH build {:.3} ms, total {:.3} ms",
        ms.parse, ms.scene_build, ms.total
    );
    out.write_all(text.as_bytes())?;
    Ok(())
}

/// `riss info`: the hierarchy of a scene, as a tree or (with `--json`) one JSON
/// document. Import warnings go to `err`.
pub fn info(args: &InfoArgs, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Error> {
    let source = args
        .scene
        .as_deref()
        .map_or(SceneSource::Default, SceneSource::from_arg);
    let loaded = load_scene(&source)?;
    warn_all(&loaded, err)?;
    info_loaded(&loaded, args.json, out)
}

/// `riss info` for a scene that is already loaded.
pub fn info_loaded(loaded: &LoadedScene, json: bool, out: &mut dyn Write) -> Result<(), Error> {
    let report = info_json(loaded);
    if json {
        // Serialized first, so that a failed write is an output error (a closed pipe).
        let text = serde_json::to_string_pretty(&report)?;
        writeln!(out, "{text}")?;
        Ok(())
    } else {
        write_info_text(&report, out)
    }
}

// ---------------------------------------------------------------------------------------
// riss pick

#[derive(Serialize)]
struct RayJson {
    origin: [f64; 3],
    direction: [f64; 3],
}

#[derive(Serialize)]
struct QueryJson {
    ray: RayJson,
    #[serde(skip_serializing_if = "Option::is_none")]
    view: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    size: Option<[u32; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pixel: Option<[i64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    clip_from_world: Option<[f64; 16]>,
}

#[derive(Serialize)]
struct HitJson {
    node: String,
    triangle: u32,
    t: f64,
    world: [f64; 3],
    local: [f64; 3],
    barycentric: [f64; 3],
    normal_world: [f64; 3],
    normal_local: [f64; 3],
    front_face: bool,
}

/// The components of a vector for output, with -0 written as 0.
fn components(v: DVec3) -> [f64; 3] {
    (v + DVec3::ZERO).to_array()
}

impl From<&Hit> for HitJson {
    fn from(hit: &Hit) -> Self {
        HitJson {
            node: hit.path.clone(),
            triangle: hit.triangle,
            t: hit.t,
            world: components(hit.point_in_world),
            local: components(hit.point_in_local),
            barycentric: components(hit.barycentric),
            normal_world: components(hit.normal_in_world),
            normal_local: components(hit.normal_in_local),
            front_face: hit.front_face,
        }
    }
}

#[derive(Serialize)]
struct PickLineJson {
    query: QueryJson,
    hit: Option<HitJson>,
    #[serde(skip_serializing_if = "Option::is_none")]
    hits: Option<Vec<HitJson>>,
}

/// Turns every query into a world ray with its description, before anything is printed
/// (so that a bad pixel gives an error and no partial output).
fn build_queries(args: &PickArgs, scene: &Scene) -> Result<Vec<(Ray, QueryJson)>, Error> {
    let queries = args.queries();
    if queries.is_empty() {
        return Err(Error::NoQuery);
    }
    let ray_json = |ray: &Ray| RayJson {
        origin: components(ray.origin()),
        direction: components(ray.direction()),
    };
    // The view and size are required with --pixel by the parser; structs built by hand
    // may still lack them.
    let camera_for_pixels = match (args.view, args.size) {
        (Some(view), Some(size)) => Some((
            view,
            size,
            frame_all(view, scene.visible_world_aabb(), size.width, size.height),
        )),
        _ => None,
    };
    queries
        .into_iter()
        .map(|query| match query {
            QueryRef::Ray(n) => {
                let ray = args.rays[n];
                let json = QueryJson {
                    ray: ray_json(&ray),
                    view: None,
                    size: None,
                    pixel: None,
                    clip_from_world: None,
                };
                Ok((ray, json))
            }
            QueryRef::Pixel(n) => {
                let pixel = args.pixels[n];
                let Some((view, size, camera)) = camera_for_pixels else {
                    return Err(Error::Usage(clap::Error::raw(
                        clap::error::ErrorKind::MissingRequiredArgument,
                        "--pixel needs --view and --size\n",
                    )));
                };
                if !(0..i64::from(size.width)).contains(&pixel.x)
                    || !(0..i64::from(size.height)).contains(&pixel.y)
                {
                    return Err(Error::PixelOutside {
                        x: pixel.x,
                        y: pixel.y,
                        width: size.width,
                        height: size.height,
                    });
                }
                let camera_error = |source| Error::Camera {
                    view,
                    x: pixel.x,
                    y: pixel.y,
                    source,
                };
                let viewport = Viewport::full(f64::from(size.width), f64::from(size.height));
                let aspect = viewport.aspect().map_err(camera_error)?;
                let clip_from_world = camera
                    .clip_from_world(aspect, DepthRange::ZeroToOne)
                    .map_err(camera_error)?;
                let centre = DVec2::new(pixel.x as f64 + 0.5, pixel.y as f64 + 0.5);
                let ray = camera.pick_ray(&viewport, centre).map_err(camera_error)?;
                let json = QueryJson {
                    ray: ray_json(&ray),
                    view: Some(view.name()),
                    size: Some([size.width, size.height]),
                    pixel: Some([pixel.x, pixel.y]),
                    clip_from_world: Some(clip_from_world.to_cols_array()),
                };
                Ok((ray, json))
            }
        })
        .collect()
}

/// `riss pick`: one JSON line per query, in order. Import warnings go to `err`.
pub fn pick(args: &PickArgs, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Error> {
    let loaded = load_scene(&SceneSource::from_arg(&args.scene))?;
    warn_all(&loaded, err)?;
    pick_loaded(&loaded.scene, args, out)
}

/// `riss pick` on a scene that is already loaded (`args.scene` is not read). With
/// `--gpu` the hits come from [`crate::render_cmd::gpu_pick_hits`].
pub fn pick_loaded(scene: &Scene, args: &PickArgs, out: &mut dyn Write) -> Result<(), Error> {
    let queries = build_queries(args, scene)?;
    let mut gpu_hits = if args.gpu {
        Some(crate::render_cmd::gpu_pick_hits(scene, args)?.into_iter())
    } else {
        None
    };
    for (ray, query) in queries {
        let hit = match &mut gpu_hits {
            Some(hits) => hits.next().flatten(),
            None => scene.pick(&ray),
        };
        let hits = args.all.then(|| {
            scene
                .pick_all(&ray, &PickOptions::default())
                .iter()
                .map(HitJson::from)
                .collect()
        });
        let line = PickLineJson {
            query,
            hit: hit.as_ref().map(HitJson::from),
            hits,
        };
        let text = serde_json::to_string(&line)?;
        writeln!(out, "{text}")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn numbers_for_people() {
        assert_eq!(number(1.0), "1");
        assert_eq!(number(-0.00001), "-1.000e-5");
        assert_eq!(number(-0.0), "0");
        assert_eq!(number(0.30000000000000004), "0.3");
        assert_eq!(number(-1.25), "-1.25");
        assert_eq!(number(100000.0), "100000");
    }
}
