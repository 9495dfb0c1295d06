//! The quality of shape models against the number of modes (Davies et al.): one panel per
//! measure (compactness, generalization, specificity), each model a line with its standard
//! errors as bars, so that models (before and after an optimization, say) compare at a
//! glance.

use std::path::Path;

use plotters::prelude::*;

use crate::chart::color;
use crate::data::{range, runs, tick};
use crate::error::PlotError;
use crate::svg::{panel_figure, Area};

/// Size of one panel in pixels.
const CELL: (u32, u32) = (480, 400);

/// One model's values of one measure: `(modes, value, standard error)`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MeasureCurve {
    /// The model's name in the legend.
    pub name: String,
    /// `(number of modes, value, standard error)`, by increasing number of modes.
    pub points: Vec<(f64, f64, f64)>,
}

/// One measure: its title, the label of its values, and one curve per model.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MeasurePanel {
    /// The measure's name (the panel's title).
    pub title: String,
    /// What its values are (the y axis).
    pub y_label: String,
    /// One curve per model, in legend order.
    pub curves: Vec<MeasureCurve>,
}

/// Draws the panels side by side into the SVG file `path`: each model's values against
/// the number of modes, with bars of +- one standard error. Points that are not finite are
/// skipped.
///
/// ```
/// use splinessm_plot::{quality_plot, MeasureCurve, MeasurePanel};
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("quality.svg");
/// let panel = |title: &str| MeasurePanel {
///     title: title.into(),
///     y_label: "value".into(),
///     curves: vec![MeasureCurve { name: "model A".into(), points: vec![(1.0, 2.0, 0.1), (2.0, 1.5, 0.1), (3.0, 1.2, f64::NAN)] }],
/// };
/// quality_plot(&path, "quality", &[panel("compactness"), panel("generalization")]).unwrap();
/// let svg = std::fs::read_to_string(&path).unwrap();
/// assert!(svg.contains("compactness") && svg.contains("generalization") && svg.contains("model A"));
/// ```
///
/// # Errors
/// [`PlotError`] when the file cannot be written.
pub fn quality_plot(path: &Path, title: &str, panels: &[MeasurePanel]) -> Result<(), PlotError> {
    panel_figure(path, title, (1, panels.len()), CELL, |k, area| {
        panels
            .get(k)
            .map_or(Ok(()), |panel| measure_panel(area, panel))
    })
}

fn measure_panel(area: &Area<'_>, panel: &MeasurePanel) -> Result<(), String> {
    let e = |err: DrawingAreaErrorKind<_>| err.to_string();
    let all = || panel.curves.iter().flat_map(|c| c.points.iter());
    let (x0, x1) = range(all().map(|p| p.0), false, 0.05);
    let ends = all().flat_map(|&(_, v, s)| {
        let s = if s.is_finite() { s } else { 0.0 };
        [v - s, v + s]
    });
    let (y0, y1) = range(ends, false, 0.08);
    let mut ctx = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 18))
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    // The number of modes is an integer: ticks at integers only, labelled as such.
    let integers = ((x1.floor() - x0.ceil()).max(0.0) as usize + 1).clamp(2, 12);
    ctx.configure_mesh()
        .x_desc("modes")
        .y_desc(&panel.y_label)
        .label_style(("sans-serif", 13))
        .x_labels(integers)
        .x_label_formatter(&|v| {
            if (v - v.round()).abs() < 1e-9 {
                format!("{}", v.round() as i64)
            } else {
                String::new()
            }
        })
        .y_label_formatter(&|v| tick(*v))
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(e)?;
    for (i, curve) in panel.curves.iter().enumerate() {
        let c = color(i);
        let style = c.stroke_width(2);
        let pts: Vec<(f64, f64)> = curve.points.iter().map(|p| (p.0, p.1)).collect();
        let runs = runs(&pts, false, false);
        let runs = if runs.is_empty() { vec![vec![]] } else { runs };
        for (k, run) in runs.into_iter().enumerate() {
            let drawn = ctx
                .draw_series(LineSeries::new(run.clone(), style))
                .map_err(e)?;
            if k == 0 {
                drawn
                    .label(curve.name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            }
            ctx.draw_series(run.into_iter().map(|p| Circle::new(p, 3, c.filled())))
                .map_err(e)?;
        }
        let bars = curve
            .points
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite() && p.2.is_finite() && p.2 > 0.0)
            .map(|&(x, v, s)| ErrorBar::new_vertical(x, v - s, v, v + s, c.stroke_width(1), 6));
        ctx.draw_series(bars).map_err(e)?;
    }
    // The legend goes where the first model's curve is not: below a rising one.
    let first = panel.curves.first().map(|c| {
        runs(
            &c.points.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>(),
            false,
            false,
        )
        .concat()
    });
    let rising = first.is_some_and(|p| p.len() > 1 && p[p.len() - 1].1 > p[0].1);
    ctx.configure_series_labels()
        .position(if rising {
            SeriesLabelPosition::LowerRight
        } else {
            SeriesLabelPosition::UpperRight
        })
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_every_measure_and_model() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("quality.svg");
        let curve = |name: &str, f: f64| MeasureCurve {
            name: name.into(),
            points: (1..=5)
                .map(|m| (m as f64, f / m as f64, 0.1 * f / m as f64))
                .collect(),
        };
        let panels: Vec<MeasurePanel> = ["compactness", "generalization", "specificity"]
            .iter()
            .map(|t| MeasurePanel {
                title: t.to_string(),
                y_label: "squared distance".into(),
                curves: vec![curve("before", 2.0), curve("after", 1.0)],
            })
            .collect();
        quality_plot(&path, "hands", &panels).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        for text in [
            "hands",
            "compactness",
            "generalization",
            "specificity",
            "before",
            "after",
        ] {
            assert!(svg.contains(text), "{text} missing");
        }
    }

    #[test]
    fn non_finite_values_and_empty_models_do_not_fail() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("q.svg");
        let panel = MeasurePanel {
            title: "specificity".into(),
            y_label: "d".into(),
            curves: vec![
                MeasureCurve {
                    name: "odd".into(),
                    points: vec![(1.0, f64::NAN, 1.0), (2.0, 1.0, f64::INFINITY)],
                },
                MeasureCurve::default(),
            ],
        };
        quality_plot(&path, "t", &[panel]).unwrap();
        quality_plot(&path, "nothing", &[]).unwrap();
    }
}
