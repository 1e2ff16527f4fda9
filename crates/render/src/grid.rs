//! Grid spacing that adapts to the zoom.

/// The line spacings of a grid, in world units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSpacing {
    /// Distance between minor lines: 1, 2 or 5 times a power of ten.
    pub minor: f64,
    /// Distance between major lines: ten minor spacings.
    pub major: f64,
}

/// Minor lines are at least this many pixels apart.
pub const MIN_LINE_PIXELS: f64 = 20.0;

/// The spacing for a view that shows `pixels_per_unit` pixels per world unit: the
/// smallest of 1, 2 and 5 times a power of ten whose lines are at least
/// [`MIN_LINE_PIXELS`] apart. Consecutive candidates differ by at most 2.5x, so the
/// minor lines are 20 to 50 pixels apart. Major lines are every tenth line. `None` for a
/// zoom that is not a positive finite number.
pub fn grid_spacing(pixels_per_unit: f64) -> Option<GridSpacing> {
    if !(pixels_per_unit.is_finite() && pixels_per_unit > 0.0) {
        return None;
    }
    let smallest = MIN_LINE_PIXELS / pixels_per_unit;
    let mut power = 10f64.powf(smallest.log10().floor());
    loop {
        for step in [1.0, 2.0, 5.0] {
            let minor = step * power;
            // A relative slack so that exact powers of ten are not skipped by rounding.
            if minor * (1.0 + 1e-12) >= smallest {
                return (minor.is_finite() && minor > 0.0).then_some(GridSpacing {
                    minor,
                    major: 10.0 * minor,
                });
            }
        }
        power *= 10.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_20_to_50_pixels_apart_at_every_zoom() {
        let mut zoom = 1e-9;
        while zoom < 1e12 {
            let s = grid_spacing(zoom).unwrap();
            let pixels = s.minor * zoom;
            assert!(
                (20.0 * (1.0 - 1e-9)..50.0 * (1.0 + 1e-9)).contains(&pixels),
                "{zoom}: {pixels}"
            );
            assert_eq!(s.major, 10.0 * s.minor);
            let mantissa = s.minor / 10f64.powf(s.minor.log10().floor());
            assert!(
                [1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9),
                "{zoom}: {}",
                s.minor
            );
            zoom *= 1.37;
        }
    }

    #[test]
    fn known_spacings() {
        // 100 px per unit: 0.2 units = 20 px.
        assert!((grid_spacing(100.0).unwrap().minor - 0.2).abs() < 1e-15);
        // 20 px per unit: exactly 1.
        assert_eq!(grid_spacing(20.0).unwrap().minor, 1.0);
        // 3 px per unit: 10 units = 30 px.
        assert_eq!(grid_spacing(3.0).unwrap().minor, 10.0);
        assert_eq!(grid_spacing(0.0), None);
        assert_eq!(grid_spacing(f64::NAN), None);
    }
}
