//! SVG: visible lines solid (0.5 mm), hidden lines dashed (0.25 mm) after ISO 128, in a
//! group per view and class, at true size (the document's units are millimetres).

use std::fmt::Write as _;

use glam::DVec2;

use crate::sheet::Sheet;

/// Hidden line dashes after ISO 128-20 for a 0.25 mm line: 12 d dash, 3 d gap.
pub const HIDDEN_DASH: [f64; 2] = [3.0, 0.75];
/// Visible line width (mm).
pub const VISIBLE_WIDTH: f64 = 0.5;
/// Hidden line width (mm).
pub const HIDDEN_WIDTH: f64 = 0.25;

/// Escapes text for XML.
fn escape(text: &str) -> String {
    text.chars()
        .map(|c| match c {
            '&' => "&amp;".to_owned(),
            '<' => "&lt;".to_owned(),
            '>' => "&gt;".to_owned(),
            '"' => "&quot;".to_owned(),
            '\'' => "&apos;".to_owned(),
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' => "\u{FFFD}".to_owned(),
            c => c.to_string(),
        })
        .collect()
}

/// A number as the SVG writes it: 4 decimals (0.1 um), no trailing zeros, no -0.
fn number(v: f64) -> String {
    let text = format!("{:.4}", v);
    let text = text.trim_end_matches('0').trim_end_matches('.');
    match text {
        "-0" | "" => "0".to_owned(),
        t => t.to_owned(),
    }
}

/// The SVG document of a sheet.
pub fn to_svg(sheet: &Sheet) -> String {
    let (w, h) = (sheet.width, sheet.height);
    let flip = |p: DVec2| format!("{},{}", number(p.x), number(h - p.y));
    let mut s = String::new();
    let _ = writeln!(s, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}mm" height="{}mm" viewBox="0 0 {} {}">"#,
        number(w),
        number(h),
        number(w),
        number(h)
    );
    let _ = writeln!(s, "<title>{}</title>", escape(&sheet.title));
    let _ = writeln!(
        s,
        "<style>\n.visible {{ fill: none; stroke: #000; stroke-width: {}; stroke-linecap: round; stroke-linejoin: round }}\n.hidden {{ fill: none; stroke: #000; stroke-width: {}; stroke-dasharray: {} {}; stroke-linecap: butt; stroke-linejoin: round }}\n.frame {{ fill: none; stroke: #000; stroke-width: 0.5 }}\n.thin {{ fill: none; stroke: #000; stroke-width: 0.25; stroke-dasharray: 6 1 1 1 }}\ntext {{ font-family: sans-serif; fill: #000 }}\n</style>",
        VISIBLE_WIDTH, HIDDEN_WIDTH, HIDDEN_DASH[0], HIDDEN_DASH[1]
    );
    let _ = writeln!(
        s,
        r##"<rect width="{}" height="{}" fill="#fff"/>"##,
        number(w),
        number(h)
    );
    for view in &sheet.views {
        let name = view.lines.view.name();
        let _ = writeln!(s, r#"<g id="view-{name}" class="view">"#);
        for (class, visible) in [("visible", true), ("hidden", false)] {
            let _ = writeln!(s, r#"<g id="view-{name}-{class}" class="{class}">"#);
            for polyline in view.lines.polylines().filter(|p| p.is_visible() == visible) {
                let points: Vec<String> = view.sheet_points(&polyline).map(flip).collect();
                let _ = writeln!(
                    s,
                    r#"<polyline data-node="{}" points="{}"/>"#,
                    escape(polyline.path),
                    points.join(" ")
                );
            }
            let _ = writeln!(s, "</g>");
        }
        let _ = writeln!(s, "</g>");
    }
    let decor = sheet.decor();
    let _ = writeln!(s, r#"<g id="title-block" class="frame">"#);
    for line in &decor.lines {
        let points: Vec<String> = line.iter().map(|&p| flip(p)).collect();
        let _ = writeln!(s, r#"<polyline points="{}"/>"#, points.join(" "));
    }
    for c in &decor.circles {
        let _ = writeln!(
            s,
            r#"<circle cx="{}" cy="{}" r="{}"/>"#,
            number(c.centre.x),
            number(h - c.centre.y),
            number(c.radius)
        );
    }
    let _ = writeln!(s, "</g>");
    let _ = writeln!(s, r#"<g id="centre-lines" class="thin">"#);
    for line in &decor.thin {
        let points: Vec<String> = line.iter().map(|&p| flip(p)).collect();
        let _ = writeln!(s, r#"<polyline points="{}"/>"#, points.join(" "));
    }
    let _ = writeln!(s, "</g>");
    let _ = writeln!(s, r#"<g id="texts">"#);
    for t in &decor.texts {
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" font-size="{}">{}</text>"#,
            number(t.at.x),
            number(h - t.at.y),
            number(t.height),
            escape(&t.text)
        );
    }
    let _ = writeln!(s, "</g>");
    let _ = writeln!(s, "</svg>");
    s
}
