//! `riss snap`: the object snap nearest each pixel of a view, one JSON line per pixel, from
//! the same query the editor runs ([`riss_scene::Scene::snap`]).

use std::io::Write;

use riss_editor::files::{SceneSource, load_scene};
use riss_editor::views::{frame_all, section_plane};
use riss_math::Viewport;
use riss_scene::PickOptions;
use riss_scene::snap::{SnapGrid, SnapKinds, SnapQuery};
use serde::Serialize;

use super::args::SnapArgs;
use super::pick::{QueryJson, components, pixel_query};
use super::warn_all;
use crate::Error;

#[derive(Serialize)]
struct SnapJson {
    kind: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    node: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    triangle: Option<u32>,
    world: [f64; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    local: Option<[f64; 3]>,
    pixel: [f64; 2],
    pixel_distance: f64,
}

#[derive(Serialize)]
struct SnapLineJson {
    query: QueryJson,
    snap: Option<SnapJson>,
}

/// `riss snap`: every pixel is checked before anything is printed (a pixel outside the
/// view is an error naming it, and nothing is written).
pub fn snap(args: &SnapArgs, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Error> {
    let loaded = load_scene(&SceneSource::from_arg(&args.scene))?;
    warn_all(&loaded, err)?;
    let scene = &loaded.scene;
    let bounds = scene.visible_world_aabb();
    let camera = frame_all(args.view, bounds, args.size.width, args.size.height);
    let viewport = Viewport::full(f64::from(args.size.width), f64::from(args.size.height));
    let options = PickOptions {
        clip_plane: args
            .section
            .and_then(|depth| section_plane(&camera, &bounds, depth)),
        ..PickOptions::default()
    };
    let queries = args
        .pixels
        .iter()
        .map(|&pixel| pixel_query(args.view, args.size, &camera, pixel))
        .collect::<Result<Vec<_>, Error>>()?;
    for (_, query, centre) in queries {
        let mut q = SnapQuery::new(camera, viewport, centre);
        q.tolerance = args.tolerance;
        q.kinds = args.kinds.unwrap_or_else(SnapKinds::default_set);
        q.options = options;
        q.visible_only = args.visible_only;
        q.grid = Some(SnapGrid {
            spacing: args.grid,
            origin: glam::DVec3::ZERO,
        });
        let snap = scene.snap(&q).map(|s| SnapJson {
            kind: s.kind.name(),
            node: s.node.and_then(|n| scene.path(n)),
            triangle: s.triangle,
            world: components(s.world),
            local: s.local.map(components),
            pixel: s.pixel.to_array(),
            pixel_distance: s.pixel_distance,
        });
        let text = serde_json::to_string(&SnapLineJson { query, snap })?;
        writeln!(out, "{text}")?;
    }
    Ok(())
}
