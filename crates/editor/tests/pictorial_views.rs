//! The drawings' pictorial projections as pane presets: isometric, dimetric, trimetric,
//! cavalier and cabinet panes show what the drawing shows, and picking, snapping and the
//! inspector work in them, an oblique pane's pick ray running along its projector.

mod support;

use glam::{DVec2, DVec3};
use riss_editor::EditorState;
use riss_editor::state::Modifiers;
use riss_editor::views::ViewKind;

fn editor() -> EditorState {
    support::editor_on_default_scene()
}

#[test]
fn pictorial_panes_pick_along_their_drawings_projectors() {
    let mut s = editor();
    // A point on the base plate's front face (z = 1), seen in every one of these views.
    let target = DVec3::new(0.3, 0.1, 1.0);
    for kind in [
        ViewKind::Isometric,
        ViewKind::Dimetric,
        ViewKind::Trimetric,
        ViewKind::Cavalier,
        ViewKind::Cabinet,
    ] {
        s.set_view_kind(0, kind);
        let pane = s.panes[0];
        let drawing = kind.drawing_view().unwrap().parallel().unwrap();
        let pixel = pane
            .view
            .camera
            .project_to_pixel(target, &pane.viewport())
            .unwrap()
            .truncate();
        let ray = s.ray(0, pixel).unwrap();
        assert!(
            (ray.direction() - drawing.projector()).length() < 1e-9,
            "{kind}: the pick ray runs along the drawing's projector: {} vs {}",
            ray.direction(),
            drawing.projector()
        );
        // The pane draws what the drawing draws: two points the drawing puts at one
        // sheet point (along a projector) fall on one pixel.
        let behind = target + drawing.projector() * 0.7;
        let other = pane
            .view
            .camera
            .project_to_pixel(behind, &pane.viewport())
            .unwrap()
            .truncate();
        assert!(
            (other - pixel).length() < 1e-6,
            "{kind}: {other} vs {pixel}"
        );
        // A click picks the plate at the point, and the inspector reports it.
        s.click(0, pixel, Modifiers::NONE);
        let report = s.pick.clone().expect("a pick");
        assert_eq!(report.node_path, "assembly/base_plate", "{kind}");
        assert!(
            (report.point_in_world - target).length() < 1e-6,
            "{kind}: {}",
            report.point_in_world
        );
        // Object snaps find the plate's corner near its pixel.
        let corner = DVec3::new(1.5, 0.2, 1.0);
        let at = pane
            .view
            .camera
            .project_to_pixel(corner, &pane.viewport())
            .unwrap()
            .truncate();
        s.snapping.enabled = true;
        let snap = s.snap_at(0, at + DVec2::new(2.0, -1.0)).expect("a snap");
        s.snapping.enabled = false;
        assert!(
            (snap.world - corner).length() < 1e-6,
            "{kind}: snapped {}",
            snap.world
        );
    }
    // Names as the command line spells them.
    assert_eq!("cabinet".parse::<ViewKind>().unwrap(), ViewKind::Cabinet);
    assert_eq!("iso".parse::<ViewKind>().unwrap(), ViewKind::Isometric);
}

#[test]
fn the_export_dialog_offers_the_three_views_with_an_isometric_one() {
    use riss_drawing::DrawingView;
    use riss_editor::files::{DrawingRequest, DrawingViews};
    let s = editor();
    let choice = DrawingViews::CHOICES
        .into_iter()
        .find(|c| c.label() == "Three views and isometric")
        .expect("offered");
    let request = DrawingRequest {
        views: choice,
        ..DrawingRequest::default()
    };
    let sheet = request.sheet(&s.doc.scene);
    let [front, top, side, iso] = &sheet.views[..] else {
        panic!("four views")
    };
    assert_eq!(
        [front, top, side, iso].map(|v| v.lines.view),
        [
            DrawingView::Front,
            DrawingView::Top,
            DrawingView::Left,
            DrawingView::Isometric
        ]
    );
    // Beside the top view (below the front in first angle), right of the front.
    assert!(iso.frame()[0].x > front.frame()[1].x);
    assert!(iso.frame()[1].y > top.frame()[0].y && iso.frame()[0].y < top.frame()[1].y);
    assert!(iso.lines.polyline_count() > 0);
}

#[test]
fn perspective_drawings_look_through_the_perspective_pane() {
    use riss_drawing::{DrawingView, ViewProjection};
    use riss_editor::files::{DrawingRequest, DrawingViews, perspective_drawing_camera};
    let mut s = editor();
    s.set_view_kind(0, ViewKind::Perspective);
    let camera = s.panes[0].view.camera;
    let drawing_camera = perspective_drawing_camera(&camera).expect("a perspective pane");
    assert!((drawing_camera.eye() - camera.eye).length() < 1e-12);
    assert!((drawing_camera.target() - camera.center).length() < 1e-9);
    // Orthographic panes have none.
    s.set_view_kind(1, ViewKind::Front);
    assert!(perspective_drawing_camera(&s.panes[1].view.camera).is_none());
    let request = DrawingRequest {
        views: DrawingViews::One(DrawingView::Perspective(None)),
        perspective_camera: Some(drawing_camera),
        ..DrawingRequest::default()
    };
    let sheet = request.sheet(&s.doc.scene);
    let [view] = &sheet.views[..] else {
        panic!("one view")
    };
    assert_eq!(
        view.lines.view,
        DrawingView::Perspective(Some(drawing_camera))
    );
    let projection = view.lines.view.projection(&s.doc.scene);
    assert_eq!(projection, ViewProjection::Central(drawing_camera));
    // A point the pane shows at a pixel, the drawing shows at the matching place: the
    // drawing's projection of it equals the pane's, up to the sheet's scale.
    let pane = s.panes[0];
    let viewport = riss_math::Viewport::new(0.0, 0.0, pane.size.x, pane.size.y);
    let (a, b) = (DVec3::new(0.3, 0.1, 1.0), DVec3::new(-0.5, 0.8, 0.2));
    let pixel = |p: DVec3| camera.project_to_pixel(p, &viewport).unwrap().truncate();
    let sheet_of = |p: DVec3| projection.project(p).truncate();
    let (pa, pb) = (pixel(a), pixel(b));
    let (sa, sb) = (sheet_of(a), sheet_of(b));
    // Same direction (pixel y runs down) and the same ratio for a third point.
    let c = DVec3::new(0.9, 0.4, -0.6);
    let k = (sb - sa).length() / (pb - pa).length();
    let expected = sa + (pixel(c) - pa) * DVec2::new(k, -k);
    assert!(
        (sheet_of(c) - expected).length() < 1e-9 * k.max(1.0),
        "{} vs {expected}",
        sheet_of(c)
    );
}
