//! A sequential colour scale (for an index running over many values: landmarks along a
//! shape, shapes of a large population) and the colour bar that explains it.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::svg::Area;

/// Anchors of the scale at `t = 0, 1/8, ..., 1` (viridis, sampled): perceptually ordered,
/// readable by colour-blind viewers and in grey.
const ANCHORS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 45, 123),
    (59, 82, 139),
    (44, 114, 142),
    (33, 145, 140),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// The colour at `t` in `[0, 1]` (clamped; a value that is not finite gives the start).
pub(crate) fn sequential(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (ANCHORS.len() - 1) as f64;
    let k = (x.floor() as usize).min(ANCHORS.len() - 2);
    let f = x - k as f64;
    let (a, b) = (ANCHORS[k], ANCHORS[k + 1]);
    let mix = |p: u8, q: u8| (f64::from(p) + f * (f64::from(q) - f64::from(p))).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The colour of item `i` of `n` on the scale (`n = 1` gives the start).
pub(crate) fn of_index(i: usize, n: usize) -> RGBColor {
    sequential(if n > 1 {
        i as f64 / (n - 1) as f64
    } else {
        0.0
    })
}

/// A horizontal colour bar `width` pixels wide with its top left corner at `at` on `area`:
/// the scale in 64 steps, `label` above it and the values of its ends (`first`, `last`)
/// below.
pub(crate) fn color_bar(
    area: &Area<'_>,
    at: (i32, i32),
    width: i32,
    label: &str,
    first: &str,
    last: &str,
) -> Result<(), String> {
    let e = |err: DrawingAreaErrorKind<_>| err.to_string();
    const STEPS: i32 = 64;
    const HEIGHT: i32 = 10;
    let (x0, y0) = (at.0, at.1 + 16);
    area.draw(&Text::new(label.to_string(), at, ("sans-serif", 13)))
        .map_err(e)?;
    for s in 0..STEPS {
        let a = x0 + s * width / STEPS;
        let b = x0 + (s + 1) * width / STEPS;
        let c = sequential(f64::from(s) / f64::from(STEPS - 1));
        area.draw(&Rectangle::new([(a, y0), (b, y0 + HEIGHT)], c.filled()))
            .map_err(e)?;
    }
    area.draw(&Rectangle::new(
        [(x0, y0), (x0 + width, y0 + HEIGHT)],
        RGBColor(120, 120, 120).stroke_width(1),
    ))
    .map_err(e)?;
    let below = y0 + HEIGHT + 3;
    area.draw(&Text::new(
        first.to_string(),
        (x0, below),
        ("sans-serif", 12),
    ))
    .map_err(e)?;
    let right =
        TextStyle::from(("sans-serif", 12).into_font()).pos(Pos::new(HPos::Right, VPos::Top));
    area.draw(&Text::new(last.to_string(), (x0 + width, below), right))
        .map_err(e)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_runs_from_its_first_anchor_to_its_last_and_clamps() {
        assert_eq!(sequential(0.0), RGBColor(68, 1, 84));
        assert_eq!(sequential(1.0), RGBColor(253, 231, 37));
        assert_eq!(sequential(-3.0), sequential(0.0));
        assert_eq!(sequential(7.0), sequential(1.0));
        assert_eq!(sequential(f64::NAN), sequential(0.0));
        assert_eq!(sequential(0.5), RGBColor(33, 145, 140));
        assert_eq!(of_index(0, 1), sequential(0.0));
        assert_eq!(of_index(9, 10), sequential(1.0));
    }

    #[test]
    fn the_scale_brightens_monotonically() {
        // Viridis' lightness grows along the scale: neighbours differ and the sum of the
        // channels (a proxy for lightness) never falls by much.
        let light = |c: RGBColor| u32::from(c.0) + u32::from(c.1) + u32::from(c.2);
        let mut last = 0;
        for k in 0..=100 {
            let l = light(sequential(f64::from(k) / 100.0));
            assert!(l + 6 >= last, "lightness falls at {k}");
            last = l;
        }
        assert!(light(sequential(1.0)) > 3 * light(sequential(0.0)));
    }
}
