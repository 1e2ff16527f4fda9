//! `riss pick`: world rays or view pixels, one JSON line per query.

use std::io::Write;

use glam::{DVec2, DVec3};
use riss_editor::files::{SceneSource, load_scene};
use riss_editor::views::ViewKind;
use riss_editor::views::frame_all;
use riss_math::{Camera, DepthRange, Ray, Viewport};
use riss_scene::{Hit, PickOptions, Scene};
use serde::Serialize;

use super::args::{PickArgs, PixelArg, QueryRef, SizeArg};
use super::warn_all;
use crate::Error;

#[derive(Serialize)]
pub(super) struct RayJson {
    origin: [f64; 3],
    direction: [f64; 3],
}

#[derive(Serialize)]
pub(super) struct QueryJson {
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
pub(super) fn components(v: DVec3) -> [f64; 3] {
    (v + DVec3::ZERO).to_array()
}

impl HitJson {
    /// The JSON of `hit`, naming its node by its path in `scene`.
    fn new(scene: &Scene, hit: &Hit) -> Self {
        HitJson {
            node: scene.path(hit.node).unwrap_or_default(),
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
                let (ray, json, _) = pixel_query(view, size, &camera, pixel)?;
                Ok((ray, json))
            }
        })
        .collect()
}

/// The ray through the centre of a pixel of a view's starting camera, the query as
/// `riss pick` prints it, and the pixel's centre; a pixel outside the view is an error
/// naming it.
pub(super) fn pixel_query(
    view: ViewKind,
    size: SizeArg,
    camera: &Camera,
    pixel: PixelArg,
) -> Result<(Ray, QueryJson, DVec2), Error> {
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
        ray: RayJson {
            origin: components(ray.origin()),
            direction: components(ray.direction()),
        },
        view: Some(view.name()),
        size: Some([size.width, size.height]),
        pixel: Some([pixel.x, pixel.y]),
        clip_from_world: Some(clip_from_world.to_cols_array()),
    };
    Ok((ray, json, centre))
}

/// `riss pick`: one JSON line per query, in order. Import warnings go to `err`.
pub fn pick(args: &PickArgs, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Error> {
    let loaded = load_scene(&SceneSource::from_arg(&args.scene))?;
    warn_all(&loaded, err)?;
    pick_loaded(&loaded.scene, args, out)
}

/// `riss pick` on a scene that is already loaded (`args.scene` is not read). With
/// `--gpu` the hits come from [`super::render::gpu_pick_hits`].
pub fn pick_loaded(scene: &Scene, args: &PickArgs, out: &mut dyn Write) -> Result<(), Error> {
    let queries = build_queries(args, scene)?;
    let mut gpu_hits = if args.gpu {
        Some(super::render::gpu_pick_hits(scene, args)?.into_iter())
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
                .map(|hit| HitJson::new(scene, hit))
                .collect()
        });
        let line = PickLineJson {
            query,
            hit: hit.as_ref().map(|hit| HitJson::new(scene, hit)),
            hits,
        };
        let text = serde_json::to_string(&line)?;
        writeln!(out, "{text}")?;
    }
    Ok(())
}
