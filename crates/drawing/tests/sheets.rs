//! Sheets and their files: the three-view layout's alignment, true scale, determinism
//! across runs and thread counts, empty scenes, and every writer read back by a second
//! reader: SVG by librsvg (rsvg-convert) and headless Chromium, PDF by poppler (pdftoppm),
//! DXF by the dxf crate; JSON pieces whose world points project onto their sheet points.

use std::path::Path;
use std::process::Command;

use glam::{DVec2, DVec3};
use riss_drawing::{
    DrawingView, ProjectionMethod, Scale, Sheet, SheetOptions, ViewSet, draw_view, make_sheet,
    pieces_json, to_dxf, to_pdf, to_svg,
};
use riss_scene::Scene;

fn default_scene() -> Scene {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/default_scene.gltf"
    );
    let imported = riss_scene::import::import_file(Path::new(path)).unwrap();
    Scene::from_imported(imported).unwrap()
}

fn sheet(method: ProjectionMethod, scale: Option<Scale>) -> Sheet {
    make_sheet(
        &default_scene(),
        &SheetOptions {
            method,
            scale,
            title: "default scene".into(),
            ..SheetOptions::default()
        },
    )
}

#[test]
fn the_three_risse_share_x_and_heights_at_true_scale() {
    for method in [ProjectionMethod::FirstAngle, ProjectionMethod::ThirdAngle] {
        let s = sheet(method, Some("1:2".parse().unwrap()));
        assert_eq!(s.scale.factor(), 0.5);
        let [front, top, side] = &s.views[..] else {
            panic!("three views");
        };
        assert_eq!(front.lines.view, DrawingView::Front);
        assert_eq!(top.lines.view, DrawingView::Top);
        let expected_side = match method {
            ProjectionMethod::FirstAngle => DrawingView::Left,
            ProjectionMethod::ThirdAngle => DrawingView::Right,
        };
        assert_eq!(side.lines.view, expected_side);
        let on = |v: &riss_drawing::PlacedView, p: DVec3| {
            v.to_sheet(v.lines.view.parallel().unwrap().project(p).truncate())
        };
        for p in [
            DVec3::new(0.3, 1.2, -0.7),
            DVec3::new(-1.5, 0.0, 1.0),
            DVec3::new(2.1, 1.8, 0.4),
        ] {
            let (f, t, sd) = (on(front, p), on(top, p), on(side, p));
            assert!((f.x - t.x).abs() < 1e-9, "front and top share X: {f} {t}");
            assert!(
                (f.y - sd.y).abs() < 1e-9,
                "front and side share heights: {f} {sd}"
            );
            // True scale: 1 model unit is half a millimetre at 1:2.
            let q = on(front, p + DVec3::X);
            assert!(((q - f).length() - 0.5).abs() < 1e-12);
        }
        // Top below the front for first angle, above for third; side to the right.
        let (fy, ty) = (front.frame()[0].y, top.frame()[0].y);
        match method {
            ProjectionMethod::FirstAngle => assert!(ty < fy),
            ProjectionMethod::ThirdAngle => assert!(ty > fy),
        }
        assert!(side.frame()[0].x > front.frame()[1].x);
        // Everything on the sheet, clear of the title block.
        let (title_at, _) = s.title_block();
        for v in &s.views {
            let [lo, hi] = v.frame();
            assert!(lo.x >= 0.0 && lo.y >= 0.0 && hi.x <= s.width && hi.y <= s.height);
            assert!(lo.y > title_at.y + riss_drawing::TITLE_HEIGHT || hi.x < title_at.x);
        }
    }
}

#[test]
fn each_view_of_a_sheet_is_the_view_drawn_alone() {
    // A sheet draws its views one after another, sharing the meshes' edges between them
    // and letting go of them during the last view: what each view draws must not depend
    // on that (its closed parts' back faces and outline come from those edges).
    let scene = default_scene();
    for views in [
        ViewSet::ThreeViews,
        ViewSet::ThreeViewsWith(vec![DrawingView::Isometric]),
    ] {
        let options = SheetOptions {
            views,
            ..SheetOptions::default()
        };
        let sheet = make_sheet(&scene, &options);
        for placed in &sheet.views {
            let view = placed.lines.view;
            let alone = draw_view(&scene, view, &options.drawing);
            assert!(
                placed.lines == alone,
                "{view:?}: the sheet's {} polylines differ from the {} drawn alone",
                placed.lines.polyline_count(),
                alone.polyline_count()
            );
        }
    }
}

#[test]
fn pictorial_views_go_beside_the_aligned_three_in_the_free_quadrant() {
    for method in [ProjectionMethod::FirstAngle, ProjectionMethod::ThirdAngle] {
        let s = make_sheet(
            &default_scene(),
            &SheetOptions {
                method,
                views: ViewSet::ThreeViewsWith(vec![
                    DrawingView::Isometric,
                    DrawingView::Trimetric,
                ]),
                ..SheetOptions::default()
            },
        );
        let [front, top, side, iso, tri] = &s.views[..] else {
            panic!("five views");
        };
        assert_eq!(
            [front, top, iso, tri].map(|v| v.lines.view),
            [
                DrawingView::Front,
                DrawingView::Top,
                DrawingView::Isometric,
                DrawingView::Trimetric
            ]
        );
        // The three stay aligned.
        let on = |v: &riss_drawing::PlacedView, p: DVec3| {
            v.to_sheet(v.lines.view.parallel().unwrap().project(p).truncate())
        };
        let p = DVec3::new(0.3, 1.2, -0.7);
        assert!((on(front, p).x - on(top, p).x).abs() < 1e-9);
        assert!((on(front, p).y - on(side, p).y).abs() < 1e-9);
        // The pictorial views: right of the front, level with the top view (which is
        // below the front in first angle, above it in third), in a row, overlapping no
        // other view and clear of the title block.
        let overlap = |a: [DVec2; 2], b: [DVec2; 2]| {
            a[0].x < b[1].x && b[0].x < a[1].x && a[0].y < b[1].y && b[0].y < a[1].y
        };
        let (title_at, _) = s.title_block();
        for (k, v) in s.views.iter().enumerate().skip(3) {
            let [lo, hi] = v.frame();
            assert!(lo.x > front.frame()[1].x, "{k}: right of the front");
            assert!(
                lo.y < top.frame()[1].y && hi.y > top.frame()[0].y,
                "{k}: level with the top"
            );
            for (j, w) in s.views.iter().enumerate() {
                assert!(j == k || !overlap(v.frame(), w.frame()), "{k} overlaps {j}");
            }
            assert!(lo.x >= 0.0 && lo.y >= 0.0 && hi.x <= s.width && hi.y <= s.height);
            assert!(lo.y > title_at.y + riss_drawing::TITLE_HEIGHT || hi.x < title_at.x);
        }
        assert!(tri.frame()[0].x > iso.frame()[1].x, "in a row");
    }
}

#[test]
fn the_same_input_gives_the_same_bytes_with_any_thread_count() {
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let s = sheet(ProjectionMethod::FirstAngle, None);
                (to_svg(&s), to_pdf(&s), to_dxf(&s).unwrap())
            })
    };
    let one = run(1);
    assert_eq!(one, run(4));
    assert_eq!(one, run(1), "and on every run");
}

#[test]
fn an_empty_scene_is_a_valid_empty_sheet_with_its_title_block() {
    let s = make_sheet(
        &Scene::new(),
        &SheetOptions {
            title: "empty".into(),
            ..SheetOptions::default()
        },
    );
    assert!(s.views.iter().all(|v| v.lines.polyline_count() == 0));
    // Nothing to fit: 1:1, not the largest enlargement.
    assert_eq!((s.scale.sheet, s.scale.model), (1.0, 1.0));
    let svg = to_svg(&s);
    assert!(svg.contains(r#"id="title-block""#) && svg.contains(">empty</text>"));
    assert!(svg.contains("Scale 1:1<"), "the title block reads 1:1");
    let dir = tempfile::tempdir().unwrap();
    let png = rasterise_svg(dir.path(), &svg);
    assert!(
        dark_pixels(&png) > 100,
        "the border and title block are drawn"
    );
    assert!(to_dxf(&s).is_ok());
    assert!(!to_pdf(&s).is_empty());
}

/// Renders an SVG with rsvg-convert; the PNG's path.
fn rasterise_svg(dir: &Path, svg: &str) -> std::path::PathBuf {
    let input = dir.join("sheet.svg");
    let output = dir.join("sheet.png");
    std::fs::write(&input, svg).unwrap();
    let status = Command::new("rsvg-convert")
        .args(["-d", "96", "-p", "96", "-b", "white", "-o"])
        .arg(&output)
        .arg(&input)
        .status()
        .expect("rsvg-convert (librsvg2-bin) is installed by scripts/test");
    assert!(status.success(), "librsvg refused the SVG");
    output
}

/// Pixels darker than mid grey in a PNG (through ImageMagick-free decoding: `png`).
fn dark_pixels(path: &Path) -> usize {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buffer = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buffer).unwrap();
    let channels = info.color_type.samples();
    buffer[..info.buffer_size()]
        .chunks(channels * (info.bit_depth as usize / 8).max(1))
        .filter(|px| {
            let rgb = &px[..3.min(px.len())];
            rgb.iter().map(|&c| c as u32).sum::<u32>() < 3 * 128
        })
        .count()
}

#[test]
fn svg_renders_in_librsvg_and_chromium_and_pdf_in_poppler() {
    let s = sheet(ProjectionMethod::FirstAngle, None);
    let dir = tempfile::tempdir().unwrap();
    let svg = to_svg(&s);
    let with_lines = dark_pixels(&rasterise_svg(dir.path(), &svg));
    let empty = make_sheet(&Scene::new(), &SheetOptions::default());
    let without = dark_pixels(&rasterise_svg(dir.path(), &to_svg(&empty)));
    assert!(
        with_lines > without + 1000,
        "the views are drawn: {with_lines} vs {without}"
    );

    // Headless Chromium screenshots the same SVG.
    let input = dir.path().join("chromium.svg");
    std::fs::write(&input, &svg).unwrap();
    let shot = dir.path().join("chromium.png");
    let status = Command::new("chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--window-size=1200,850",
        ])
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("file://{}", input.display()))
        .output()
        .expect("chromium is installed by scripts/test");
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    assert!(dark_pixels(&shot) > 1000, "Chromium drew the sheet");

    // Poppler rasterises the PDF.
    let pdf = dir.path().join("sheet.pdf");
    std::fs::write(&pdf, to_pdf(&s)).unwrap();
    let prefix = dir.path().join("page");
    let status = Command::new("pdftoppm")
        .args(["-r", "72", "-png", "-singlefile"])
        .arg(&pdf)
        .arg(&prefix)
        .status()
        .expect("pdftoppm (poppler-utils) is installed by scripts/test");
    assert!(status.success(), "poppler refused the PDF");
    let page = dir.path().join("page.png");
    assert!(dark_pixels(&page) > 1000, "poppler drew the sheet");
    let reader = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&page).unwrap()));
    let info = reader.read_info().unwrap().info().clone();
    // The page is the sheet's size: A4 landscape is 842 x 595.3 points (poppler rounds up).
    let points = |mm: f64| mm / 25.4 * 72.0;
    assert!((f64::from(info.width) - points(s.width)).abs() <= 1.0);
    assert!((f64::from(info.height) - points(s.height)).abs() <= 1.0);
}

#[test]
fn dxf_reads_back_in_model_units_on_its_layers() {
    let s = sheet(ProjectionMethod::ThirdAngle, Some("5:1".parse().unwrap()));
    let bytes = to_dxf(&s).unwrap();
    let drawing = dxf::Drawing::load(&mut std::io::Cursor::new(&bytes)).unwrap();
    let mut visible = 0;
    let mut hidden = 0;
    let mut polylines = Vec::new();
    for entity in drawing.entities() {
        if let dxf::entities::EntityType::LwPolyline(p) = &entity.specific {
            match entity.common.layer.as_str() {
                "VISIBLE" => visible += 1,
                "HIDDEN" => hidden += 1,
                _ => continue,
            }
            polylines.push(
                p.vertices
                    .iter()
                    .map(|v| DVec2::new(v.x, v.y))
                    .collect::<Vec<_>>(),
            );
        }
    }
    let expected: Vec<Vec<DVec2>> = s
        .views
        .iter()
        .flat_map(|v| {
            v.lines
                .polylines()
                .map(|p| v.sheet_points(&p).map(|q| q / 5.0).collect::<Vec<_>>())
                .collect::<Vec<_>>()
        })
        .collect();
    let count = |visible: bool| {
        s.views
            .iter()
            .flat_map(|v| v.lines.polylines())
            .filter(|p| p.is_visible() == visible)
            .count()
    };
    assert_eq!((visible, hidden), (count(true), count(false)));
    assert_eq!(polylines.len(), expected.len());
    for (got, want) in polylines.iter().zip(&expected) {
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(want) {
            assert!((*g - *w).length() < 1e-9, "model units: {g} vs {w}");
        }
    }
    let layers: Vec<String> = drawing.layers().map(|l| l.name.clone()).collect();
    assert!(layers.iter().any(|l| l == "VISIBLE") && layers.iter().any(|l| l == "HIDDEN"));
    let hidden_layer = drawing.layers().find(|l| l.name == "HIDDEN").unwrap();
    assert_eq!(hidden_layer.line_type_name, "HIDDEN");
    assert!(
        drawing
            .line_types()
            .any(|t| t.name == "HIDDEN" && t.dash_dot_space_lengths.len() == 2)
    );
}

#[test]
fn json_pieces_project_onto_their_sheet_points() {
    let scene = default_scene();
    let s = make_sheet(
        &scene,
        &SheetOptions {
            views: ViewSet::Views(vec![
                DrawingView::Isometric,
                DrawingView::Cabinet(30.0),
                DrawingView::Perspective(None),
            ]),
            ..SheetOptions::default()
        },
    );
    let pieces = pieces_json(&s);
    assert!(
        pieces.iter().any(|p| p.class == "visible") && pieces.iter().any(|p| p.class == "hidden")
    );
    for piece in &pieces {
        let view = s
            .views
            .iter()
            .find(|v| v.lines.view.name() == piece.view)
            .unwrap();
        let projection = view.lines.view.projection(&scene);
        assert_eq!(piece.sheet.len(), piece.world.len());
        for (sheet, world) in piece.sheet.iter().zip(&piece.world) {
            let at = view.to_sheet(projection.project(DVec3::from_array(*world)).truncate());
            assert!((at - DVec2::from_array(*sheet)).length() < 1e-9);
        }
        assert_eq!(piece.class == "hidden", piece.hidden_by > 0);
        assert!(!piece.node.is_empty());
    }
    let text = serde_json::to_string(&pieces).unwrap();
    assert!(text.contains(r#""view":"iso""#) && text.contains(r#""world":[["#));
}

#[test]
fn pictorial_frames_fit_what_is_drawn_and_principal_ones_the_scene_box() {
    let scene = default_scene();
    let s = make_sheet(
        &scene,
        &SheetOptions {
            views: ViewSet::Views(vec![
                DrawingView::Front,
                DrawingView::Isometric,
                DrawingView::Trimetric,
                DrawingView::Cavalier(45.0),
                DrawingView::Perspective(None),
            ]),
            ..SheetOptions::default()
        },
    );
    let b = scene.visible_world_aabb();
    for v in &s.views {
        let mut lo = DVec2::INFINITY;
        let mut hi = DVec2::NEG_INFINITY;
        for p in v.lines.polylines().flat_map(|p| v.sheet_points(&p)) {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let [frame_lo, frame_hi] = v.frame();
        if v.lines.view.is_principal() {
            // The world box's two axes, whether or not a line runs along its edge.
            let projection = v.lines.view.parallel().unwrap();
            let corners = [b.min, b.max].map(|c| v.to_sheet(projection.project(c).truncate()));
            let (box_lo, box_hi) = (corners[0].min(corners[1]), corners[0].max(corners[1]));
            assert!((frame_lo - box_lo).length() < 1e-9 && (frame_hi - box_hi).length() < 1e-9);
            assert!(lo.x >= frame_lo.x - 1e-9 && hi.y <= frame_hi.y + 1e-9);
        } else {
            // Tight around the lines, so the title above the frame sits on the drawing.
            let name = v.lines.view.name();
            assert!(
                (frame_lo - lo).length() < 1e-9,
                "{name}: {frame_lo} vs {lo}"
            );
            assert!(
                (frame_hi - hi).length() < 1e-9,
                "{name}: {frame_hi} vs {hi}"
            );
        }
    }
}

#[test]
fn titles_of_narrow_views_stay_clear_of_each_other() {
    // A slender post (0.2 x 30 x 0.2): its front and side views are far narrower than
    // their titles at the scale that fits its height.
    let (w, h) = (0.1f32, 15.0f32);
    let positions: Vec<glam::Vec3> = (0..8)
        .map(|i| {
            glam::Vec3::new(
                if i & 1 == 0 { -w } else { w },
                if i & 2 == 0 { -h } else { h },
                if i & 4 == 0 { -w } else { w },
            )
        })
        .collect();
    let indices = [
        0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6,
        1, 3, 5, 3, 7, 5,
    ];
    let mesh = riss_scene::Mesh::new("post", positions, &indices, None, [1.0; 4]).unwrap();
    let mut scene = Scene::new();
    let id = scene.add_mesh(mesh);
    scene
        .add_node(None, "post", riss_scene::Transform::IDENTITY, Some(id))
        .unwrap();
    for views in [
        ViewSet::ThreeViews,
        ViewSet::Views(vec![
            DrawingView::Front,
            DrawingView::Left,
            DrawingView::Isometric,
            DrawingView::Perspective(None),
        ]),
    ] {
        let s = make_sheet(
            &scene,
            &SheetOptions {
                views,
                ..SheetOptions::default()
            },
        );
        // Each title's box: from its frame's top left, VIEW_TITLE_HEIGHT high, 3 mm up.
        let boxes: Vec<(DVec2, DVec2)> = s
            .views
            .iter()
            .map(|v| {
                let [lo, hi] = v.frame();
                let at = DVec2::new(lo.x, hi.y + 3.0);
                let size = DVec2::new(
                    riss_drawing::title_width(v.lines.view),
                    riss_drawing::VIEW_TITLE_HEIGHT,
                );
                assert!(at.x + size.x <= s.width, "{} past the sheet", v.lines.view);
                (at, at + size)
            })
            .collect();
        for (i, a) in boxes.iter().enumerate() {
            for (j, b) in boxes.iter().enumerate().skip(i + 1) {
                let apart = a.1.x <= b.0.x || b.1.x <= a.0.x || a.1.y <= b.0.y || b.1.y <= a.0.y;
                assert!(apart, "titles of views {i} and {j} overlap: {a:?} {b:?}");
            }
            // Nor does a title run into another view's frame.
            for (j, v) in s.views.iter().enumerate() {
                let [lo, hi] = v.frame();
                let clear = a.1.x <= lo.x || hi.x <= a.0.x || a.1.y <= lo.y || hi.y <= a.0.y;
                assert!(i == j || clear, "title {i} over view {j}");
            }
        }
    }
}

#[test]
fn scales_and_views_parse_or_say_why() {
    assert_eq!("1:20".parse::<Scale>().unwrap().factor(), 0.05);
    assert_eq!("5:1".parse::<Scale>().unwrap().factor(), 5.0);
    for bad in ["0:1", "1:0", "-1:2", "1:inf", "2", "a:b", "1:NaN"] {
        assert!(bad.parse::<Scale>().is_err(), "{bad}");
    }
    assert!("sideways".parse::<DrawingView>().is_err());
    assert_eq!("side".parse::<DrawingView>().unwrap(), DrawingView::Right);
    assert!("fourth".parse::<ProjectionMethod>().is_err());
}
