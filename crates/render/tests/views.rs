//! What the views show, checked by reading pixels of the colour image and of the select
//! buffer: orientation of every view, ids and depth, highlights, back faces and mirrors,
//! sections, culling, precision far from the origin, and the renderer's constructors.

mod common;

use std::sync::Arc;

use common::*;
use glam::{DAffine3, DVec3, Vec3};
use riss_math::{DAabb, Plane, Projection};
use riss_render::{
    DrawList, Frame, HeadlessOptions, PixelRect, RenderError, RenderMode, Renderer, TriangleBits,
    View,
};

const GREY: [f32; 4] = [0.6, 0.6, 0.62, 1.0];

/// Mean position (x, y) and bounding box of the pixels with node id `node` inside `rect`.
fn pixels_of(frame: &Frame, rect: PixelRect, node: u32) -> Option<(f64, f64, u32, u32)> {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0u64);
    let (mut min_x, mut max_x, mut min_y, mut max_y) = (u32::MAX, 0, u32::MAX, 0);
    for y in rect.y..rect.y + rect.height {
        for x in rect.x..rect.x + rect.width {
            if frame.picks.id(x, y).is_some_and(|id| id.node == node) {
                sx += f64::from(x);
                sy += f64::from(y);
                n += 1;
                min_x = min_x.min(x);
                max_x = max_x.max(x);
                min_y = min_y.min(y);
                max_y = max_y.max(y);
            }
        }
    }
    (n > 0).then(|| {
        (
            sx / n as f64,
            sy / n as f64,
            max_x - min_x + 1,
            max_y - min_y + 1,
        )
    })
}

/// The asymmetric L (a corner with three arms of different lengths): node 0 the +X arm
/// (long leg, 3), node 1 the -Z arm (foot, 2), node 2 the +Y arm (post, 1.5), all 0.5
/// thick from the origin corner.
fn l_shape(renderer: &Renderer) -> DrawList {
    let x_arm = upload(
        renderer,
        &box_mesh(Vec3::new(0.0, 0.0, 0.0), Vec3::new(3.0, 0.5, 0.5)),
    );
    let z_arm = upload(
        renderer,
        &box_mesh(Vec3::new(0.0, 0.0, -2.0), Vec3::new(0.5, 0.5, 0.0)),
    );
    let y_arm = upload(
        renderer,
        &box_mesh(Vec3::new(0.0, 0.5, 0.0), Vec3::new(0.5, 1.5, 0.5)),
    );
    DrawList {
        items: vec![
            item(&x_arm, DAffine3::IDENTITY, [0.8, 0.2, 0.2, 1.0], 0),
            item(&z_arm, DAffine3::IDENTITY, [0.2, 0.3, 0.8, 1.0], 1),
            item(&y_arm, DAffine3::IDENTITY, [0.2, 0.7, 0.2, 1.0], 2),
        ],
        picked_point: None,
    }
}

#[test]
fn every_view_shows_the_l_the_right_way_round() {
    let mut renderer = renderer();
    let list = l_shape(&renderer);
    let (width, height) = (400, 300);
    let views = four_views(bounds(&list), width, height, RenderMode::Shaded);
    let frame = renderer
        .render_offscreen(&list, &views, width, height)
        .unwrap();
    let [front, side, top, persp] = [0, 1, 2, 3].map(|i| views[i].rect);
    let arm = |rect, node| {
        pixels_of(&frame, rect, node)
            .unwrap_or_else(|| panic!("node {node} not visible in {rect:?}"))
    };

    // Top (looks along -Y; right +X, up -Z): the long leg lies horizontally to the right
    // of the corner (the post seen from above), the foot vertically above it.
    let (x, z, post) = (arm(top, 0), arm(top, 1), arm(top, 2));
    assert!(
        x.0 > post.0 && (x.1 - post.1).abs() < 8.0,
        "top: leg {x:?} post {post:?}"
    );
    assert!(
        z.1 < post.1 && (z.0 - post.0).abs() < 8.0,
        "top: foot {z:?} post {post:?}"
    );
    assert!(x.2 > x.3 && z.3 > z.2, "top: leg horizontal, foot vertical");
    assert!(x.2 > z.3, "top: the leg is longer than the foot");

    // Front (looks along -Z; right +X, up +Y): the leg to the right, the post on top; the
    // foot is hidden behind the corner.
    let (x, post) = (arm(front, 0), arm(front, 2));
    assert!(
        x.0 > post.0 && post.1 < x.1,
        "front: leg {x:?} post {post:?}"
    );
    assert!(
        pixels_of(&frame, front, 1).is_none(),
        "front: the foot is behind the corner"
    );

    // Side (looks along -X; right -Z, up +Y): the foot to the right, the post on top; the
    // leg points at the viewer (its end face covers the corner).
    let (x, z, post) = (arm(side, 0), arm(side, 1), arm(side, 2));
    assert!(
        z.0 > post.0 && post.1 < z.1,
        "side: foot {z:?} post {post:?}"
    );
    assert!(x.2 < 60 && x.3 < 60, "side: the leg is seen end-on: {x:?}");

    // Perspective, from (+X, +Y, +Z): the leg goes right and down, the foot right and up,
    // the post up.
    let (x, z, post) = (arm(persp, 0), arm(persp, 1), arm(persp, 2));
    assert!(x.1 > z.1, "persp: leg {x:?} below foot {z:?}");
    assert!(post.1 < x.1 && post.1 < z.1, "persp: post {post:?} on top");
    assert!(
        x.0 > post.0 && z.0 > post.0,
        "persp: leg and foot right of the post"
    );

    // The colour image agrees with the ids: the leg's pixels are red.
    let (cx, cy, _, _) = arm(top, 0);
    let [r, g, b, _] = frame.image.pixel(cx as u32, cy as u32);
    assert!(r > g + 60 && r > b + 60, "top: leg pixel {r} {g} {b}");
}

fn front_view_of_cube(renderer: &mut Renderer, list: &DrawList, size: u32) -> (Frame, View) {
    let bounds = DAabb::new(DVec3::splat(-0.5), DVec3::splat(0.5));
    let view = View::new(camera(0, bounds, size, size), PixelRect::full(size, size));
    let frame = renderer
        .render_offscreen(list, &[view], size, size)
        .unwrap();
    (frame, view)
}

#[test]
fn the_select_buffer_names_node_and_triangle_and_its_depth_unprojects_onto_the_surface() {
    let mut renderer = renderer();
    let cube = unit_cube(&renderer);
    let list = DrawList {
        items: vec![item(&cube, DAffine3::IDENTITY, GREY, 41)],
        picked_point: None,
    };
    let (frame, _) = front_view_of_cube(&mut renderer, &list, 128);
    // Background.
    assert_eq!(frame.picks.raw(2, 2), Some([0, 0]));
    assert_eq!(frame.pick(2, 2), None);
    // The front face (+Z, triangles 10 and 11): lower right of its diagonal is 10.
    let lower_right = frame.pick(80, 80).unwrap();
    assert_eq!((lower_right.id.node, lower_right.id.triangle), (41, 10));
    let upper_left = frame.pick(48, 48).unwrap();
    assert_eq!((upper_left.id.node, upper_left.id.triangle), (41, 11));
    for pick in [lower_right, upper_left] {
        assert!((pick.point_in_world.z - 0.5).abs() < 1e-5, "{pick:?}");
        assert!(pick.point_in_world.x.abs() < 0.5 && pick.point_in_world.y.abs() < 0.5);
    }
    // The same pixel read alone.
    let target = renderer.create_target(128, 128).unwrap();
    let bounds = DAabb::new(DVec3::splat(-0.5), DVec3::splat(0.5));
    let view = View::new(camera(0, bounds, 128, 128), PixelRect::full(128, 128));
    renderer.render(&target, &list, &[view]).unwrap();
    let (raw, depth) = renderer.read_pick_pixel(&target, 80, 80).unwrap();
    assert_eq!(raw, [42, 10]);
    assert_eq!(depth, lower_right.depth);
}

#[test]
fn selection_hover_and_node_highlights_change_only_their_pixels() {
    let mut renderer = renderer();
    let cube = unit_cube(&renderer);
    let plain = DrawList {
        items: vec![item(&cube, DAffine3::IDENTITY, GREY, 0)],
        picked_point: None,
    };
    let (base, _) = front_view_of_cube(&mut renderer, &plain, 128);
    let mut selected = plain.clone();
    selected.items[0].selected_triangles = Some(Arc::new(TriangleBits::from_indices([10])));
    let (with_selection, _) = front_view_of_cube(&mut renderer, &selected, 128);
    // Triangle 10 turns red; triangle 11 stays.
    let [r, g, b, _] = with_selection.image.pixel(80, 80);
    assert!(r > 200 && r > g + 80 && r > b + 80, "selected {r} {g} {b}");
    assert_eq!(with_selection.image.pixel(48, 48), base.image.pixel(48, 48));

    let mut hovered = plain.clone();
    hovered.items[0].hovered_triangle = Some(11);
    let (with_hover, _) = front_view_of_cube(&mut renderer, &hovered, 128);
    let [r, g, b, _] = with_hover.image.pixel(48, 48);
    assert!(r > b + 40 && g > b + 30, "hovered {r} {g} {b}");
    assert_eq!(with_hover.image.pixel(80, 80), base.image.pixel(80, 80));

    let mut node = plain.clone();
    node.items[0].selected = true;
    let (with_node, _) = front_view_of_cube(&mut renderer, &node, 128);
    // The tint goes towards magenta: more red, less green.
    let [r, g, _, _] = with_node.image.pixel(64, 70);
    let [r0, g0, _, _] = base.image.pixel(64, 70);
    assert!(
        r > r0 + 10 && g + 10 < g0,
        "node tint: {r} {g} vs {r0} {g0}"
    );
    // Its outline: some edge pixel turns magenta.
    let magenta = (0..128).any(|x| {
        let [r, g, b, _] = with_node.image.pixel(x, 64);
        r > 230 && (120..180).contains(&g) && b > 200
    });
    assert!(magenta, "selected node's edges in the highlight colour");
    // Ids do not change with highlights.
    assert_eq!(with_node.picks.ids, base.picks.ids);
}

#[test]
fn mirrored_items_are_lit_as_front_faces_and_open_meshes_show_tinted_back_faces() {
    let mut renderer = renderer();
    // A box off the origin and its mirror image in x.
    let mesh = upload(
        &renderer,
        &box_mesh(Vec3::new(0.3, -0.3, -0.3), Vec3::new(0.9, 0.3, 0.3)),
    );
    let mirror = DAffine3::from_scale(DVec3::new(-1.0, 1.0, 1.0));
    let list = DrawList {
        items: vec![
            item(&mesh, DAffine3::IDENTITY, GREY, 0),
            item(&mesh, mirror, GREY, 1),
        ],
        picked_point: None,
    };
    let bounds = DAabb::new(DVec3::new(-1.0, -0.5, -0.5), DVec3::new(1.0, 0.5, 0.5));
    let size = (160, 120);
    let view = View::new(
        camera(0, bounds, size.0, size.1),
        PixelRect::full(size.0, size.1),
    );
    let frame = renderer
        .render_offscreen(&list, &[view], size.0, size.1)
        .unwrap();
    // Mirror-symmetric pixels of the two front faces: same colour (front, not tinted).
    let (right, left) = (frame.pick(110, 60).unwrap(), frame.pick(49, 60).unwrap());
    assert_eq!((right.id.node, left.id.node), (0, 1));
    assert_eq!(frame.image.pixel(110, 60), frame.image.pixel(49, 60));
    let [r, g, b, _] = frame.image.pixel(49, 60);
    assert!(
        r.abs_diff(g) < 8 && g.abs_diff(b) < 12,
        "mirror not tinted: {r} {g} {b}"
    );

    // One quad facing +Z, seen from the front and from behind.
    let quad = upload(
        &renderer,
        &(
            vec![
                Vec3::new(-0.5, -0.5, 0.0),
                Vec3::new(0.5, -0.5, 0.0),
                Vec3::new(0.5, 0.5, 0.0),
                Vec3::new(-0.5, 0.5, 0.0),
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        ),
    );
    let list = DrawList {
        items: vec![item(&quad, DAffine3::IDENTITY, GREY, 0)],
        picked_point: None,
    };
    let quad_bounds = DAabb::new(DVec3::new(-0.5, -0.5, -0.1), DVec3::new(0.5, 0.5, 0.1));
    let front = View::new(camera(0, quad_bounds, 64, 64), PixelRect::full(64, 64));
    let mut back = front;
    back.camera.eye.z = -back.camera.eye.z;
    let seen_front = renderer.render_offscreen(&list, &[front], 64, 64).unwrap();
    let seen_back = renderer.render_offscreen(&list, &[back], 64, 64).unwrap();
    // (The quad lies in the grid plane; the grid stays behind it.)
    for (x, y) in [(32, 32), (24, 40)] {
        let [r, g, b, _] = seen_front.image.pixel(x, y);
        assert!(
            r.abs_diff(g) < 8 && g.abs_diff(b) < 12,
            "front face {r} {g} {b}"
        );
        let [r, g, b, _] = seen_back.image.pixel(x, y);
        assert!(r > g + 40 && r > b + 20, "back face tinted: {r} {g} {b}");
        assert!(
            seen_back.pick(x, y).is_some(),
            "back faces are drawn and pickable"
        );
    }
}

#[test]
fn a_section_removes_the_positive_side() {
    let mut renderer = renderer();
    let cube = unit_cube(&renderer);
    let list = DrawList {
        items: vec![item(&cube, DAffine3::IDENTITY, GREY, 0)],
        picked_point: None,
    };
    let bounds = DAabb::new(DVec3::splat(-0.5), DVec3::splat(0.5));
    // Cut away x > 0.1 in the perspective view: the left part stays, and through the cut
    // the inside (tinted back faces) shows.
    let mut view = View::new(camera(3, bounds, 128, 128), PixelRect::full(128, 128));
    view.section = Some(Plane::from_normal_point(DVec3::X, DVec3::new(0.1, 0.0, 0.0)).unwrap());
    let frame = renderer.render_offscreen(&list, &[view], 128, 128).unwrap();
    let mut kept = 0;
    for y in 0..128 {
        for x in 0..128 {
            if let Some(pick) = frame.pick(x, y) {
                assert!(pick.point_in_world.x <= 0.1 + 1e-4, "{x},{y}: {pick:?}");
                kept += 1;
            }
        }
    }
    assert!(kept > 500);
    let tinted = (0..128)
        .flat_map(|y| (0..128).map(move |x| (x, y)))
        .any(|(x, y)| {
            let [r, g, b, _] = frame.image.pixel(x, y);
            r > g + 40 && r > b + 20
        });
    assert!(tinted, "the inside of the cut shows back faces");
}

#[test]
fn items_outside_a_view_are_culled() {
    let mut renderer = renderer();
    let cube = unit_cube(&renderer);
    let list = DrawList {
        items: vec![
            item(&cube, DAffine3::IDENTITY, GREY, 0),
            item(
                &cube,
                DAffine3::from_translation(DVec3::new(50.0, 0.0, 0.0)),
                GREY,
                1,
            ),
            item(
                &cube,
                DAffine3::from_translation(DVec3::new(0.0, 0.0, -50.0)),
                GREY,
                2,
            ),
        ],
        picked_point: None,
    };
    let bounds = DAabb::new(DVec3::splat(-0.5), DVec3::splat(0.5));
    let views = four_views(bounds, 256, 192, RenderMode::Shaded);
    let frame = renderer.render_offscreen(&list, &views, 256, 192).unwrap();
    for (i, stats) in frame.stats.views.iter().enumerate() {
        // The cube at z = -50 lies behind the front view's far plane and far outside the
        // others; the cube at x = 50 is outside every view.
        assert_eq!(stats.drawn_items, 1, "view {i}: {stats:?}");
        assert_eq!(stats.culled_items, 2, "view {i}: {stats:?}");
        assert_eq!(stats.triangles, 12);
    }
}

#[test]
fn far_from_the_origin_the_image_is_the_same() {
    let mut renderer = renderer();
    let cube = unit_cube(&renderer);
    let render_at = |renderer: &mut Renderer, offset: DVec3| {
        let list = DrawList {
            items: vec![item(
                &cube,
                trs(offset, DVec3::new(1.0, 2.0, 3.0), 0.4, DVec3::ONE),
                GREY,
                0,
            )],
            picked_point: None,
        };
        let bounds = DAabb::new(offset - 0.9, offset + 0.9);
        let mut views = four_views(bounds, 256, 192, RenderMode::Shaded);
        for v in &mut views {
            // The grid and axes differ (the origin is elsewhere); compare the object.
            v.overlays.grid = false;
            v.overlays.axes = false;
        }
        renderer.render_offscreen(&list, &views, 256, 192).unwrap()
    };
    let near = render_at(&mut renderer, DVec3::ZERO);
    // f32 spacing at 1e6 is 0.0625: composed in f32 the cube would jump by pixels.
    let far = render_at(&mut renderer, DVec3::new(1e6, -2e6, 3e6));
    let diff = near.image.diff(&far.image, 24).unwrap();
    assert!(diff.differing_pixels < 40, "{diff:?}");
    let same_ids = near
        .picks
        .ids
        .iter()
        .zip(&far.picks.ids)
        .filter(|(a, b)| a == b)
        .count();
    assert!(same_ids as f64 > 0.995 * near.picks.ids.len() as f64);
}

#[test]
fn the_picked_point_is_marked_in_every_view() {
    let mut renderer = renderer();
    let cube = unit_cube(&renderer);
    let point = DVec3::new(0.5, 0.2, 0.1);
    let list = DrawList {
        items: vec![item(&cube, DAffine3::IDENTITY, GREY, 0)],
        picked_point: Some(point),
    };
    let bounds = DAabb::new(DVec3::splat(-0.5), DVec3::splat(0.5));
    let views = four_views(bounds, 256, 192, RenderMode::Shaded);
    let frame = renderer.render_offscreen(&list, &views, 256, 192).unwrap();
    for view in &frame.views {
        let p = riss_math::project(
            point,
            &view.clip_from_world,
            &view.rect.viewport(),
            riss_math::DepthRange::ZeroToOne,
        )
        .unwrap();
        let [r, g, b, _] = frame.image.pixel(p.x as u32, p.y as u32);
        assert!(
            r > 200 && g > 170 && b < 130,
            "{:?}: marker {r} {g} {b}",
            view.rect
        );
    }
}

#[test]
fn wireframe_draws_every_edge_and_xray_shows_hidden_ones() {
    let mut renderer = renderer();
    let cube = unit_cube(&renderer);
    assert_eq!((cube.feature_edge_count(), cube.edge_count()), (12, 18));
    let list = DrawList {
        items: vec![item(&cube, DAffine3::IDENTITY, GREY, 0)],
        picked_point: None,
    };
    let bounds = DAabb::new(DVec3::splat(-0.5), DVec3::splat(0.5));
    let mut view = View::new(camera(0, bounds, 128, 128), PixelRect::full(128, 128));
    view.overlays.grid = false;
    view.overlays.axes = false;
    view.mode = RenderMode::Wireframe;
    let wire = renderer.render_offscreen(&list, &[view], 128, 128).unwrap();
    // The face diagonal through the centre is drawn; inside a face, away from edges,
    // there is background colour.
    let background = wire.image.pixel(2, 2);
    assert_ne!(wire.image.pixel(64, 64), background);
    assert_eq!(wire.image.pixel(64, 48), background);
    // Picking still works in wireframe.
    assert!(wire.pick(64, 48).is_some());
    view.mode = RenderMode::XRay;
    let xray = renderer.render_offscreen(&list, &[view], 128, 128).unwrap();
    assert_ne!(xray.image.pixel(64, 48), background, "see-through faces");
    assert_eq!(xray.picks.ids, wire.picks.ids);
}

#[test]
fn flat_and_smooth_shading_differ_on_curved_meshes() {
    let mut renderer = renderer();
    // A coarse cylinder-like prism with shared vertices: smooth normals vary across a
    // face, flat ones do not.
    let segments = 8;
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for i in 0..segments {
        let angle = i as f32 / segments as f32 * std::f32::consts::TAU;
        positions.push(Vec3::new(angle.cos(), -0.5, angle.sin()));
        positions.push(Vec3::new(angle.cos(), 0.5, angle.sin()));
    }
    for i in 0..segments {
        let j = (i + 1) % segments;
        let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * j, 2 * j + 1);
        triangles.push([a as u32, b as u32, c as u32]);
        triangles.push([c as u32, b as u32, d as u32]);
    }
    let mesh = upload(&renderer, &(positions, triangles));
    let list = DrawList {
        items: vec![item(&mesh, DAffine3::IDENTITY, GREY, 0)],
        picked_point: None,
    };
    let bounds = DAabb::new(DVec3::splat(-1.0), DVec3::splat(1.0));
    let mut view = View::new(camera(3, bounds, 128, 128), PixelRect::full(128, 128));
    view.overlays.triad = false;
    let smooth = renderer.render_offscreen(&list, &[view], 128, 128).unwrap();
    view.shading = riss_render::Shading::Flat;
    let flat = renderer.render_offscreen(&list, &[view], 128, 128).unwrap();
    let diff = smooth.image.diff(&flat.image, 6).unwrap();
    assert!(diff.differing_pixels > 200, "{diff:?}");
    assert_eq!(smooth.picks.ids, flat.picks.ids);
}

#[test]
fn errors_for_bad_views_sizes_and_foreign_meshes() {
    let mut renderer = renderer();
    let cube = unit_cube(&renderer);
    let list = DrawList {
        items: vec![item(&cube, DAffine3::IDENTITY, GREY, 0)],
        picked_point: None,
    };
    let bounds = DAabb::new(DVec3::splat(-0.5), DVec3::splat(0.5));
    let view = View::new(camera(0, bounds, 64, 64), PixelRect::new(32, 0, 64, 64));
    assert!(matches!(
        renderer.render_offscreen(&list, &[view], 64, 64),
        Err(RenderError::InvalidView { index: 0, .. })
    ));
    assert!(matches!(
        renderer.create_target(0, 10),
        Err(RenderError::InvalidSize { .. })
    ));
    let mut broken = View::new(camera(0, bounds, 64, 64), PixelRect::full(64, 64));
    broken.camera.center = broken.camera.eye;
    assert!(matches!(
        renderer.render_offscreen(&list, &[broken], 64, 64),
        Err(RenderError::Camera { index: 0, .. })
    ));
    let mut other = common::renderer();
    let view = View::new(camera(0, bounds, 64, 64), PixelRect::full(64, 64));
    assert!(matches!(
        other.render_offscreen(&list, &[view], 64, 64),
        Err(RenderError::ForeignMesh { index: 0 })
    ));
    // Bad mesh data.
    let bad = renderer.upload_mesh(&riss_render::MeshData {
        positions: &[Vec3::ZERO],
        triangles: &[[0, 0, 1]],
        normals: None,
    });
    assert!(matches!(bad, Err(RenderError::InvalidMesh(_))));
    // An empty list draws the background.
    let frame = renderer
        .render_offscreen(&DrawList::default(), &[view], 64, 64)
        .unwrap();
    assert!(frame.picks.ids.iter().all(|id| *id == [0, 0]));
}

#[test]
fn without_an_adapter_the_error_names_the_debian_package() {
    let error = Renderer::new_headless_with(HeadlessOptions {
        backends: wgpu::Backends::empty(),
        prefer_cpu: true,
    })
    .unwrap_err();
    assert!(matches!(error, RenderError::NoAdapter { .. }));
    assert!(error.to_string().contains("mesa-vulkan-drivers"), "{error}");
}

#[test]
fn a_renderer_on_an_existing_device_with_a_bgra_unorm_target_looks_the_same() {
    // The editor hands riss-render egui-wgpu's device and target format.
    let mut headless = renderer();
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
    let adapter = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::PRIMARY))
        .into_iter()
        .find(|a| {
            a.get_info().device_type == wgpu::DeviceType::Cpu
                && a.features().contains(Renderer::REQUIRED_FEATURES)
        })
        .expect("lavapipe (mesa-vulkan-drivers)");
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        required_features: Renderer::REQUIRED_FEATURES,
        ..Default::default()
    }))
    .unwrap();
    let mut shared = Renderer::from_device(device, queue, wgpu::TextureFormat::Bgra8Unorm).unwrap();
    assert!(shared.adapter_info().is_none());
    let bounds = DAabb::new(DVec3::splat(-0.5), DVec3::splat(0.5));
    let views = four_views(bounds, 128, 96, RenderMode::Shaded);
    let frame = |renderer: &mut Renderer| {
        let cube = unit_cube(renderer);
        let list = DrawList {
            items: vec![item(&cube, DAffine3::IDENTITY, GREY, 0)],
            picked_point: None,
        };
        renderer.render_offscreen(&list, &views, 128, 96).unwrap()
    };
    let a = frame(&mut headless);
    let b = frame(&mut shared);
    // Alpha blending happens in sRGB space on the Unorm target: a few levels apart, more
    // on the faint, blended lines of the perspective floor grid (about 1.6 % of pixels).
    let diff = a.image.diff(&b.image, 6).unwrap();
    assert!(diff.differing_fraction < 0.03, "{diff:?}");
    assert_eq!(a.picks.ids, b.picks.ids);

    // A device without the primitive index is refused with a clear message.
    let (device, queue) =
        pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor::default())).unwrap();
    let error =
        Renderer::from_device(device, queue, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap_err();
    assert!(error.to_string().contains("PRIMITIVE_INDEX"), "{error}");
}

#[test]
fn orthographic_camera_with_a_negative_near_plane_still_draws() {
    // Orthographic views may put the near plane behind the eye.
    let mut renderer = renderer();
    let cube = unit_cube(&renderer);
    let list = DrawList {
        items: vec![item(&cube, DAffine3::IDENTITY, GREY, 0)],
        picked_point: None,
    };
    let bounds = DAabb::new(DVec3::splat(-0.5), DVec3::splat(0.5));
    let mut view = View::new(camera(2, bounds, 64, 64), PixelRect::full(64, 64));
    view.camera.eye = DVec3::new(0.0, 0.1, 0.0);
    view.camera.projection = Projection::Orthographic {
        shear: glam::DVec2::ZERO,
        height: 2.0,
        near: -2.0,
        far: 2.0,
    };
    let frame = renderer.render_offscreen(&list, &[view], 64, 64).unwrap();
    assert!(frame.pick(32, 32).is_some());
}

#[test]
fn edges_extracted_beforehand_upload_the_same_mesh_and_bad_ones_are_refused() {
    let renderer = renderer();
    let positions = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.5)];
    let triangles = [[0, 1, 2], [1, 3, 2]];
    let data = riss_render::MeshData {
        positions: &positions,
        triangles: &triangles,
        normals: None,
    };
    let edges =
        riss_render::extract_edges(&positions, &triangles, riss_render::DEFAULT_CREASE_ANGLE);
    let direct = renderer.upload_mesh(&data).unwrap();
    let given = renderer.upload_mesh_with_edges(&data, &edges).unwrap();
    assert_eq!(given.edge_count(), direct.edge_count());
    assert_eq!(given.feature_edge_count(), direct.feature_edge_count());
    assert_eq!(given.edge_count() as usize, edges.all.len());

    let mut bad = edges.clone();
    bad.all.push([0, 9]);
    let error = renderer.upload_mesh_with_edges(&data, &bad).unwrap_err();
    assert!(error.to_string().contains("vertex 9"), "{error}");
}

#[test]
fn a_perspective_view_draws_a_floor_grid_below_the_horizon_only() {
    let mut renderer = renderer();
    let camera = riss_math::Camera {
        eye: DVec3::new(0.0, 3.0, 8.0),
        center: DVec3::new(0.0, 3.0, 0.0),
        up: DVec3::Y,
        projection: Projection::Perspective {
            fovy: 60f64.to_radians(),
            near: 0.1,
            far: 100.0,
        },
    };
    let list = DrawList {
        items: Vec::new(),
        picked_point: None,
    };
    let mut view = View::new(camera, PixelRect::full(160, 120));
    view.overlays.triad = false;
    view.overlays.border = false;
    let with_grid = renderer
        .render_offscreen(&list, std::slice::from_ref(&view), 160, 120)
        .unwrap();
    view.overlays.grid = false;
    view.overlays.axes = false;
    let without = renderer
        .render_offscreen(&list, std::slice::from_ref(&view), 160, 120)
        .unwrap();
    // The eye looks level from y = 3: the horizon is the middle row. Above it nothing
    // changes; below it the floor's lines do.
    let changed = |rows: std::ops::Range<u32>| {
        rows.flat_map(|y| (0..160).map(move |x| (x, y)))
            .filter(|&(x, y)| with_grid.image.pixel(x, y) != without.image.pixel(x, y))
            .count()
    };
    assert_eq!(changed(0..58), 0, "nothing above the horizon");
    assert!(changed(70..120) > 500, "floor lines below the horizon");
    // The X axis (z = 0) crosses below the horizon in red somewhere in the lower half.
    let red = (62..120).any(|y| {
        (0..160).any(|x| {
            let [r, g, b, _] = with_grid.image.pixel(x, y);
            r > g + 60 && r > b + 60
        })
    });
    assert!(red, "the X axis on the floor");
}

#[test]
fn a_selection_shows_on_every_part_colour() {
    let mut renderer = renderer();
    let cube = unit_cube(&renderer);
    // Grey, the warm paints, blue, and magenta (the highlight's own hue).
    for color in [
        GREY,
        [0.9, 0.5, 0.1, 1.0],
        [0.9, 0.8, 0.2, 1.0],
        [0.2, 0.4, 0.9, 1.0],
        [1.0, 0.0, 1.0, 1.0],
    ] {
        let plain = DrawList {
            items: vec![item(&cube, DAffine3::IDENTITY, color, 0)],
            picked_point: None,
        };
        let mut selected = plain.clone();
        selected.items[0].selected = true;
        let (a, _) = front_view_of_cube(&mut renderer, &plain, 64);
        let (b, _) = front_view_of_cube(&mut renderer, &selected, 64);
        let [r0, g0, b0, _] = a.image.pixel(32, 36);
        let [r1, g1, b1, _] = b.image.pixel(32, 36);
        let change = (i32::from(r1) - i32::from(r0)).abs()
            + (i32::from(g1) - i32::from(g0)).abs()
            + (i32::from(b1) - i32::from(b0)).abs();
        assert!(change >= 60, "{color:?}: {r0} {g0} {b0} -> {r1} {g1} {b1}");
    }
}
