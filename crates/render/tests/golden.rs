//! Golden images: small scenes in the four views (front, side / top, perspective) at
//! 256x192, rendered on lavapipe and compared with tolerance against
//! `tests/golden/*.png`. `UPDATE_GOLDEN=1 cargo test -p riss-render --test golden`
//! rewrites them; look at every rewritten image before committing it.

mod common;

use common::*;
use glam::{DAffine3, DVec3, Vec3};
use riss_render::{DrawList, RenderMode, Renderer, TriangleBits};
use std::sync::Arc;

const WIDTH: u32 = 256;
const HEIGHT: u32 = 192;

const GREY: [f32; 4] = [0.6, 0.6, 0.62, 1.0];
const BLUE: [f32; 4] = [0.25, 0.45, 0.8, 1.0];
const GREEN: [f32; 4] = [0.3, 0.65, 0.3, 1.0];
const SAND: [f32; 4] = [0.8, 0.65, 0.4, 1.0];

/// Renders the four views at the golden size. With `GOLDEN_PREVIEW=1`, also writes a
/// render four times as large to `target/golden-preview/NAME.png`, for looking at.
fn render(
    renderer: &mut Renderer,
    name: &str,
    list: &DrawList,
    mode: RenderMode,
) -> riss_render::Frame {
    if std::env::var_os("GOLDEN_PREVIEW").is_some_and(|v| v == "1") {
        let (w, h) = (WIDTH * 4, HEIGHT * 4);
        let views = four_views(bounds(list), w, h, mode);
        let frame = renderer.render_offscreen(list, &views, w, h).unwrap();
        let dir = failure_dir().join("../golden-preview");
        std::fs::create_dir_all(&dir).unwrap();
        let file = std::fs::File::create(dir.join(format!("{name}.png"))).unwrap();
        frame.image.write_png(file).unwrap();
    }
    let views = four_views(bounds(list), WIDTH, HEIGHT, mode);
    renderer
        .render_offscreen(list, &views, WIDTH, HEIGHT)
        .unwrap()
}

fn cube_list(renderer: &Renderer) -> DrawList {
    let cube = common::unit_cube(renderer);
    DrawList {
        items: vec![item(&cube, DAffine3::IDENTITY, GREY, 0)],
        picked_point: None,
    }
}

#[test]
fn unit_cube() {
    let mut renderer = renderer();
    let list = cube_list(&renderer);
    check_golden(
        "cube",
        &render(&mut renderer, "cube", &list, RenderMode::Shaded).image,
    );
}

#[test]
fn unit_cube_wireframe() {
    let mut renderer = renderer();
    let list = cube_list(&renderer);
    check_golden(
        "cube_wireframe",
        &render(
            &mut renderer,
            "cube_wireframe",
            &list,
            RenderMode::Wireframe,
        )
        .image,
    );
}

#[test]
fn unit_cube_xray() {
    let mut renderer = renderer();
    let list = cube_list(&renderer);
    check_golden(
        "cube_xray",
        &render(&mut renderer, "cube_xray", &list, RenderMode::XRay).image,
    );
}

/// A plate, a cube on it, and a post on the cube, each placed relative to its parent
/// (world_from_local = parent's * local), the cube mesh instanced twice; the middle node
/// is selected, two of the post's triangles are selected and one is hovered, and a picked
/// point is marked.
fn nested_list(renderer: &Renderer) -> DrawList {
    let plate = upload(
        renderer,
        &box_mesh(Vec3::new(-1.0, -0.1, -0.6), Vec3::new(1.0, 0.1, 0.6)),
    );
    let cube = common::unit_cube(renderer);
    let post = upload(
        renderer,
        &box_mesh(Vec3::new(-0.15, 0.0, -0.15), Vec3::new(0.15, 1.0, 0.15)),
    );
    let root = trs(DVec3::new(0.2, 0.0, 0.0), DVec3::Y, 0.35, DVec3::ONE);
    let middle = root * trs(DVec3::new(0.4, 0.5, 0.0), DVec3::Y, 0.5, DVec3::splat(0.6));
    let top = middle * trs(DVec3::new(0.0, 0.5, 0.0), DVec3::Z, -0.4, DVec3::splat(0.8));
    let side = root
        * trs(
            DVec3::new(-0.6, 0.35, 0.2),
            DVec3::X,
            0.3,
            DVec3::splat(0.4),
        );
    let mut items = vec![
        item(&plate, root, GREY, 0),
        item(&cube, middle, BLUE, 1),
        item(&post, top, GREEN, 2),
        item(&cube, side, SAND, 3),
    ];
    items[1].selected = true;
    items[2].selected_triangles = Some(Arc::new(TriangleBits::from_indices([10, 11])));
    items[2].hovered_triangle = Some(0);
    let picked = top.transform_point3(DVec3::new(0.15, 0.6, 0.0));
    DrawList {
        items,
        picked_point: Some(picked),
    }
}

#[test]
fn nested_hierarchy() {
    let mut renderer = renderer();
    let list = nested_list(&renderer);
    check_golden(
        "nested",
        &render(&mut renderer, "nested", &list, RenderMode::Shaded).image,
    );
}

/// A wedge (an asymmetric shape) and its mirror image (scale -1 in x), the same colour:
/// both must look lit alike, with no back-face tint on the mirror; and an open box (no
/// top) whose inside shows tinted back faces.
fn mirrored_list(renderer: &Renderer) -> DrawList {
    // A wedge: a box whose top is sloped, higher towards +x.
    let (mut positions, triangles) = box_mesh(Vec3::new(0.2, 0.0, -0.4), Vec3::new(1.2, 1.0, 0.4));
    for p in &mut positions {
        if p.y > 0.5 && p.x < 0.5 {
            p.y = 0.3;
        }
    }
    let wedge = upload(renderer, &(positions, triangles));
    let (positions, mut triangles) = box_mesh(Vec3::new(-0.4, 0.0, -0.4), Vec3::new(0.4, 0.6, 0.4));
    // Drop the +Y face (triangles 6 and 7).
    triangles.drain(6..8);
    let open_box = upload(renderer, &(positions, triangles));
    let mirror = DAffine3::from_scale(DVec3::new(-1.0, 1.0, 1.0));
    DrawList {
        items: vec![
            item(&wedge, DAffine3::IDENTITY, SAND, 0),
            item(&wedge, mirror, SAND, 1),
            item(
                &open_box,
                DAffine3::from_translation(DVec3::new(0.0, 0.0, 1.2)),
                GREY,
                2,
            ),
        ],
        picked_point: None,
    }
}

#[test]
fn mirrored_node() {
    let mut renderer = renderer();
    let list = mirrored_list(&renderer);
    check_golden(
        "mirrored",
        &render(&mut renderer, "mirrored", &list, RenderMode::Shaded).image,
    );
}
