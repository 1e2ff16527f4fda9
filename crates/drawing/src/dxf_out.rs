//! DXF (AutoCAD 2000) through the `dxf` crate: the sheet in model units (the views as
//! placed on the sheet, divided by the scale, so that a CAD program measures model sizes),
//! polylines as LWPOLYLINE on layers VISIBLE and HIDDEN (linetype HIDDEN), the border and
//! title block on layer SHEET.

use dxf::entities::{Circle, Entity, EntityType, LwPolyline, Text};
use dxf::enums::AcadVersion;
use dxf::tables::{Layer, LineType};
use dxf::{Color, Drawing, LwPolylineVertex, Point};
use glam::DVec2;

use crate::sheet::Sheet;
use crate::svg::HIDDEN_DASH;

fn lwpolyline(layer: &str, points: impl IntoIterator<Item = DVec2>) -> Entity {
    let polyline = LwPolyline {
        vertices: points
            .into_iter()
            .map(|p| LwPolylineVertex {
                x: p.x,
                y: p.y,
                ..Default::default()
            })
            .collect(),
        ..Default::default()
    };
    let mut entity = Entity::new(EntityType::LwPolyline(polyline));
    entity.common.layer = layer.to_owned();
    entity
}

/// A 64-bit FNV-1a digest of the sheet's line work and title.
fn content_digest(sheet: &Sheet) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            hash ^= u64::from(b);
            hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    eat(sheet.title.as_bytes());
    for view in &sheet.views {
        for p in view.lines.polylines() {
            for q in view.sheet_points(&p) {
                eat(&q.x.to_le_bytes());
                eat(&q.y.to_le_bytes());
            }
        }
    }
    hash
}

/// The DXF document of a sheet, as bytes (ASCII DXF).
pub fn to_dxf(sheet: &Sheet) -> Result<Vec<u8>, dxf::DxfError> {
    let mut drawing = Drawing::new();
    drawing.header.version = AcadVersion::R2000;
    // Reproducible files: the same sheet gives the same bytes. The dates are the Unix
    // epoch (the drawing has no creation time of its own) and the GUIDs come from the
    // sheet's content.
    let epoch = chrono::DateTime::<chrono::Utc>::UNIX_EPOCH;
    drawing.header.creation_date = epoch.with_timezone(&chrono::Local);
    drawing.header.update_date = epoch.with_timezone(&chrono::Local);
    drawing.header.creation_date_universal = epoch;
    drawing.header.update_date_universal = epoch;
    drawing.header.time_in_drawing = std::time::Duration::ZERO;
    drawing.header.user_elapsed_timer = std::time::Duration::ZERO;
    let digest = content_digest(sheet);
    drawing.header.fingerprint_guid = uuid::Uuid::from_u64_pair(digest, digest.rotate_left(17));
    drawing.header.version_guid = uuid::Uuid::from_u64_pair(digest.rotate_left(31), digest);
    let model = 1.0 / sheet.scale.factor();
    // Dashes of the HIDDEN linetype in model units, as on the sheet.
    let (dash, gap) = (HIDDEN_DASH[0] * model, HIDDEN_DASH[1] * model);
    drawing.add_line_type(LineType {
        name: "HIDDEN".to_owned(),
        description: "Hidden __ __ __".to_owned(),
        alignment_code: 'A' as i32,
        element_count: 2,
        total_pattern_length: dash + gap,
        dash_dot_space_lengths: vec![dash, -gap],
        complex_line_type_element_types: vec![0, 0],
        shape_numbers: vec![0, 0],
        scale_values: vec![1.0, 1.0],
        rotation_angles: vec![0.0, 0.0],
        x_offsets: vec![0.0, 0.0],
        y_offsets: vec![0.0, 0.0],
        text_strings: vec![String::new(), String::new()],
        ..Default::default()
    });
    for (name, line_type, color) in [
        ("VISIBLE", "CONTINUOUS", 7u8),
        ("HIDDEN", "HIDDEN", 7u8),
        ("SHEET", "CONTINUOUS", 8u8),
    ] {
        drawing.add_layer(Layer {
            name: name.to_owned(),
            line_type_name: line_type.to_owned(),
            color: Color::from_index(color),
            ..Default::default()
        });
    }
    for view in &sheet.views {
        for p in view.lines.polylines() {
            let layer = if p.is_visible() { "VISIBLE" } else { "HIDDEN" };
            drawing.add_entity(lwpolyline(layer, view.sheet_points(&p).map(|q| q * model)));
        }
    }
    let decor = sheet.decor();
    for line in decor.lines.iter().chain(&decor.thin) {
        drawing.add_entity(lwpolyline("SHEET", line.iter().map(|&q| q * model)));
    }
    for c in &decor.circles {
        let mut entity = Entity::new(EntityType::Circle(Circle {
            center: Point::new(c.centre.x * model, c.centre.y * model, 0.0),
            radius: c.radius * model,
            ..Default::default()
        }));
        entity.common.layer = "SHEET".to_owned();
        drawing.add_entity(entity);
    }
    for t in &decor.texts {
        let mut entity = Entity::new(EntityType::Text(Text {
            location: Point::new(t.at.x * model, t.at.y * model, 0.0),
            text_height: t.height * model,
            value: t.text.clone(),
            ..Default::default()
        }));
        entity.common.layer = "SHEET".to_owned();
        drawing.add_entity(entity);
    }
    let mut bytes = Vec::new();
    drawing.save(&mut bytes)?;
    Ok(bytes)
}
