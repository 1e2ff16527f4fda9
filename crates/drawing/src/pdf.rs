//! PDF: the sheet as vector line work on one page of its size, in millimetres (the page's
//! content is scaled from mm to points), visible lines 0.5 mm, hidden lines 0.25 mm dashed.

use glam::DVec2;
use pdf_writer::types::{LineCapStyle, LineJoinStyle};
use pdf_writer::{Content, Finish, Name, Pdf, Rect, Ref, Str, TextStr};

use crate::sheet::Sheet;
use crate::svg::{HIDDEN_DASH, HIDDEN_WIDTH, VISIBLE_WIDTH};

/// Points per millimetre.
const POINTS_PER_MM: f64 = 72.0 / 25.4;

/// The Bezier handle length of a quarter circle of radius 1.
const KAPPA: f64 = 0.552_284_749_830_793_4;

fn polyline(content: &mut Content, points: impl IntoIterator<Item = DVec2>) {
    let mut first = true;
    for p in points {
        if first {
            content.move_to(p.x as f32, p.y as f32);
            first = false;
        } else {
            content.line_to(p.x as f32, p.y as f32);
        }
    }
    content.stroke();
}

fn circle(content: &mut Content, c: DVec2, r: f64) {
    let k = KAPPA * r;
    let p = |x: f64, y: f64| ((c.x + x) as f32, (c.y + y) as f32);
    let (x0, y0) = p(r, 0.0);
    content.move_to(x0, y0);
    for [(ax, ay), (bx, by), (ex, ey)] in [
        [p(r, k), p(k, r), p(0.0, r)],
        [p(-k, r), p(-r, k), p(-r, 0.0)],
        [p(-r, -k), p(-k, -r), p(0.0, -r)],
        [p(k, -r), p(r, -k), p(r, 0.0)],
    ] {
        content.cubic_to(ax, ay, bx, by, ex, ey);
    }
    content.close_and_stroke();
}

/// Text in the standard Helvetica font: characters outside printable ASCII become `?`.
fn ascii(text: &str) -> Vec<u8> {
    text.chars()
        .map(|c| {
            if (' '..='~').contains(&c) {
                c as u8
            } else {
                b'?'
            }
        })
        .collect()
}

/// The PDF document of a sheet.
pub fn to_pdf(sheet: &Sheet) -> Vec<u8> {
    let catalog_id = Ref::new(1);
    let page_tree_id = Ref::new(2);
    let page_id = Ref::new(3);
    let font_id = Ref::new(4);
    let content_id = Ref::new(5);
    let info_id = Ref::new(6);
    let font_name = Name(b"F1");

    let mut content = Content::new();
    let k = POINTS_PER_MM as f32;
    content.transform([k, 0.0, 0.0, k, 0.0, 0.0]);
    content.set_line_join(LineJoinStyle::RoundJoin);
    // Views: visible lines, then hidden lines.
    content.set_line_cap(LineCapStyle::RoundCap);
    content.set_line_width(VISIBLE_WIDTH as f32);
    for view in &sheet.views {
        for p in view.lines.polylines().filter(|p| p.is_visible()) {
            polyline(&mut content, view.sheet_points(&p));
        }
    }
    content.save_state();
    content.set_line_cap(LineCapStyle::ButtCap);
    content.set_line_width(HIDDEN_WIDTH as f32);
    content.set_dash_pattern(HIDDEN_DASH.map(|d| d as f32), 0.0);
    for view in &sheet.views {
        for p in view.lines.polylines().filter(|p| !p.is_visible()) {
            polyline(&mut content, view.sheet_points(&p));
        }
    }
    content.restore_state();
    // The border, title block and symbol.
    let decor = sheet.decor();
    content.set_line_width(0.5);
    for line in &decor.lines {
        polyline(&mut content, line.iter().copied());
    }
    for c in &decor.circles {
        circle(&mut content, c.centre, c.radius);
    }
    content.save_state();
    content.set_line_width(0.25);
    content.set_dash_pattern([6.0, 1.0, 1.0, 1.0], 0.0);
    for line in &decor.thin {
        polyline(&mut content, line.iter().copied());
    }
    content.restore_state();
    for t in &decor.texts {
        let text = ascii(&t.text);
        content
            .begin_text()
            .set_font(font_name, t.height as f32)
            .next_line(t.at.x as f32, t.at.y as f32)
            .show(Str(&text))
            .end_text();
    }
    let stream = content.finish();

    let mut pdf = Pdf::new();
    pdf.catalog(catalog_id).pages(page_tree_id);
    pdf.pages(page_tree_id).kids([page_id]).count(1);
    let mut page = pdf.page(page_id);
    page.media_box(Rect::new(
        0.0,
        0.0,
        (sheet.width * POINTS_PER_MM) as f32,
        (sheet.height * POINTS_PER_MM) as f32,
    ));
    page.parent(page_tree_id);
    page.contents(content_id);
    page.resources().fonts().pair(font_name, font_id);
    page.finish();
    pdf.type1_font(font_id).base_font(Name(b"Helvetica"));
    pdf.stream(content_id, &stream);
    let title = ascii(&sheet.title);
    pdf.document_info(info_id)
        .title(TextStr(std::str::from_utf8(&title).unwrap_or("drawing")))
        .creator(TextStr("riss"));
    pdf.finish()
}
