//! What a sheet has besides the views, as plain line work and text that every writer draws
//! the same way: the border, the title block with the scene's name, the scale and the
//! projection symbol (ISO 5456-2), and the view titles.

use glam::DVec2;

use crate::sheet::{MARGIN, ProjectionMethod, Sheet};

/// A text on the sheet.
#[derive(Debug, Clone, PartialEq)]
pub struct Text {
    /// The baseline's left end (mm, y up).
    pub at: DVec2,
    /// Character height (mm).
    pub height: f64,
    /// The text.
    pub text: String,
}

/// A circle on the sheet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// Centre (mm, y up).
    pub centre: DVec2,
    /// Radius (mm).
    pub radius: f64,
}

/// The sheet's decoration.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Decor {
    /// Border and title block lines (0.5 mm), as polylines.
    pub lines: Vec<Vec<DVec2>>,
    /// Thin lines (0.25 mm): the symbol's centre lines.
    pub thin: Vec<Vec<DVec2>>,
    /// The symbol's circles (0.5 mm).
    pub circles: Vec<Circle>,
    /// Texts.
    pub texts: Vec<Text>,
}

fn rectangle(lo: DVec2, hi: DVec2) -> Vec<DVec2> {
    vec![lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y), lo]
}

impl Sheet {
    /// The border, title block, projection symbol and view titles.
    pub fn decor(&self) -> Decor {
        let mut d = Decor::default();
        d.lines.push(rectangle(
            DVec2::splat(MARGIN),
            DVec2::new(self.width - MARGIN, self.height - MARGIN),
        ));
        let (at, size) = self.title_block();
        d.lines.push(rectangle(at, at + size));
        // Two rows: the title above; scale, symbol and method below.
        let row = at.y + size.y * 0.5;
        d.lines
            .push(vec![DVec2::new(at.x, row), DVec2::new(at.x + size.x, row)]);
        let split = at.x + size.x * 0.4;
        let symbol_split = at.x + size.x * 0.75;
        d.lines
            .push(vec![DVec2::new(split, at.y), DVec2::new(split, row)]);
        d.lines.push(vec![
            DVec2::new(symbol_split, at.y),
            DVec2::new(symbol_split, row),
        ]);
        let title = if self.title.is_empty() {
            "untitled".to_owned()
        } else {
            self.title.clone()
        };
        d.texts.push(Text {
            at: DVec2::new(at.x + 3.0, row + 4.5),
            height: 6.0,
            text: title,
        });
        d.texts.push(Text {
            at: DVec2::new(at.x + 3.0, at.y + 4.5),
            height: 5.0,
            text: format!("Scale {}", self.scale),
        });
        let method = match self.method {
            ProjectionMethod::FirstAngle => "ISO E (first angle)",
            ProjectionMethod::ThirdAngle => "ISO A (third angle)",
        };
        d.texts.push(Text {
            at: DVec2::new(split + 3.0, at.y + 4.5),
            height: 3.5,
            text: method.to_owned(),
        });
        self.projection_symbol(
            &mut d,
            DVec2::new((symbol_split + at.x + size.x) * 0.5, (at.y + row) * 0.5),
        );
        for view in &self.views {
            let [lo, hi] = view.frame();
            d.texts.push(Text {
                at: DVec2::new(lo.x, hi.y + 3.0),
                height: crate::sheet::VIEW_TITLE_HEIGHT,
                text: view.lines.view.title().to_owned(),
            });
        }
        d
    }

    /// The truncated cone of ISO 5456-2 around `centre`: its side view (a trapezoid, the
    /// small end to the left) and its end view (two circles), the circles to the right
    /// for first angle and to the left for third angle.
    fn projection_symbol(&self, d: &mut Decor, centre: DVec2) {
        let (small, large, length) = (2.5, 5.0, 7.0);
        let spacing = 5.0;
        let (cone_x, circle_x) = match self.method {
            ProjectionMethod::FirstAngle => (centre.x - spacing - length * 0.5, centre.x + spacing),
            ProjectionMethod::ThirdAngle => (centre.x + spacing - length * 0.5, centre.x - spacing),
        };
        let y = centre.y;
        d.lines.push(vec![
            DVec2::new(cone_x, y - small),
            DVec2::new(cone_x + length, y - large),
            DVec2::new(cone_x + length, y + large),
            DVec2::new(cone_x, y + small),
            DVec2::new(cone_x, y - small),
        ]);
        for radius in [small, large] {
            d.circles.push(Circle {
                centre: DVec2::new(circle_x, y),
                radius,
            });
        }
        d.thin.push(vec![
            DVec2::new(cone_x - 1.5, y),
            DVec2::new(cone_x + length + 1.5, y),
        ]);
        d.thin.push(vec![
            DVec2::new(circle_x - large - 1.5, y),
            DVec2::new(circle_x + large + 1.5, y),
        ]);
        d.thin.push(vec![
            DVec2::new(circle_x, y - large - 1.5),
            DVec2::new(circle_x, y + large + 1.5),
        ]);
    }
}
