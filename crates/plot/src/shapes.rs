//! Shapes drawn in the plane: curves as polylines, with their landmarks as dots, on axes
//! of equal scale so that the shapes are not distorted.

use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::chart::color;
use crate::data::{linear_tick, range, runs};
use crate::error::PlotError;
use crate::svg::{write_svg, Area};

/// Width of a shapes figure in pixels.
const WIDTH: u32 = 800;
/// Margin, label areas and caption in pixels (see [`curves_plot`]'s layout).
const MARGIN: u32 = 16;
pub(crate) const Y_LABELS: u32 = 56;
pub(crate) const X_LABELS: u32 = 36;
const CAPTION: u32 = 40;
/// Height of the plotting area in pixels, at least and at most.
const MIN_PLOT: f64 = 160.0;
const MAX_PLOT: f64 = 640.0;

/// The axes of a figure of shapes in the plane: `title` above in `title_size` points, tick
/// labels on both axes ([`Y_LABELS`] and [`X_LABELS`] pixels for them), a light grid, over
/// `x` x `y` (which the caller has made of equal scale).
pub(crate) fn plane_axes<'a, 'b>(
    area: &'a Area<'b>,
    title: &str,
    title_size: u32,
    margin: u32,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>, String> {
    let e = |err: DrawingAreaErrorKind<_>| err.to_string();
    let mut ctx = ChartBuilder::on(area)
        .caption(title, ("sans-serif", title_size))
        .margin(margin)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    ctx.configure_mesh()
        .label_style(("sans-serif", 14))
        .x_label_formatter(&|v| linear_tick(*v, x1 - x0))
        .y_label_formatter(&|v| linear_tick(*v, y1 - y0))
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(e)?;
    Ok(ctx)
}

/// The most points of one polyline that a figure draws: 800 pixels wide, more points only
/// make the file heavier. Longer polylines are thinned to every `k`-th point (ends kept).
pub const MAX_DRAWN_POINTS: usize = 4000;

/// The most landmarks of one shape that a figure draws as dots (thinned like polylines).
pub const MAX_DRAWN_MARKERS: usize = 1000;

/// Every `k`-th point of `points`, the last one kept, `k` the least stride that leaves at
/// most `max` points (all of them when they are few enough).
pub(crate) fn thinned<T: Copy>(points: &[T], max: usize) -> Vec<T> {
    if points.len() <= max || max < 2 {
        return points.to_vec();
    }
    let stride = (points.len() - 1).div_ceil(max - 1);
    let mut out: Vec<T> = points.iter().step_by(stride).copied().collect();
    if (points.len() - 1) % stride != 0 {
        out.push(points[points.len() - 1]);
    }
    out
}

/// 2-D curves (each a polyline of points) and, optionally, landmarks on them (`markers[i]`
/// drawn as dots in the colour of curve `i`), with equal scales on both axes, into the SVG
/// file `path`. Curves are named `shape 1, shape 2, ...` in the legend (up to 12 curves).
/// At most [`MAX_DRAWN_POINTS`] points of a curve and [`MAX_DRAWN_MARKERS`] landmarks of a
/// shape are drawn, evenly spaced, so the file stays small whatever the counts.
///
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("shapes.svg");
/// let arc = |r: f64| -> Vec<[f64; 2]> {
///     (0..=16).map(|k| k as f64 * std::f64::consts::FRAC_PI_2 / 16.0).map(|t| [r * t.cos(), r * t.sin()]).collect()
/// };
/// let landmarks = vec![vec![[1.0, 0.0], [0.0, 1.0]], vec![[2.0, 0.0], [0.0, 2.0]]];
/// splinessm_plot::curves_plot(&path, "arcs", &[arc(1.0), arc(2.0)], Some(&landmarks)).unwrap();
/// let svg = std::fs::read_to_string(&path).unwrap();
/// assert!(svg.contains("shape 2") && !svg.contains("shape 3"));
/// assert!(svg.matches("<circle").count() >= 4);
/// ```
///
/// # Errors
/// [`PlotError`] when the file cannot be written.
pub fn curves_plot(
    path: &Path,
    title: &str,
    curves: &[Vec<[f64; 2]>],
    markers: Option<&[Vec<[f64; 2]>]>,
) -> Result<(), PlotError> {
    let markers = markers.unwrap_or(&[]);
    let all = || curves.iter().chain(markers).flatten();
    let (mut x0, mut x1) = range(all().map(|p| p[0]), false, 0.04);
    let (mut y0, mut y1) = range(all().map(|p| p[1]), false, 0.08);
    // Equal scales: the plot's height follows the data's aspect within bounds, and beyond
    // them the shorter range is widened about its centre.
    let plot_w = f64::from(WIDTH - 2 * MARGIN - Y_LABELS);
    let scale = plot_w / (x1 - x0);
    let plot_h = ((y1 - y0) * scale).clamp(MIN_PLOT, MAX_PLOT);
    if plot_h > (y1 - y0) * scale {
        let half = 0.5 * plot_h / scale;
        let mid = 0.5 * (y0 + y1);
        (y0, y1) = (mid - half, mid + half);
    } else if plot_h < (y1 - y0) * scale {
        let half = 0.5 * plot_w * (y1 - y0) / plot_h;
        let mid = 0.5 * (x0 + x1);
        (x0, x1) = (mid - half, mid + half);
    }
    let height = plot_h.round() as u32 + 2 * MARGIN + X_LABELS + CAPTION;
    write_svg(path, (WIDTH, height), |root| {
        let e = |err: DrawingAreaErrorKind<_>| err.to_string();
        root.fill(&WHITE).map_err(e)?;
        let mut ctx = plane_axes(root, title, 22, MARGIN, (x0, x1), (y0, y1))?;
        let named = curves.len() <= 12;
        for (i, curve) in curves.iter().enumerate() {
            let style = color(i).stroke_width(2);
            let pts: Vec<(f64, f64)> = thinned(curve, MAX_DRAWN_POINTS)
                .iter()
                .map(|p| (p[0], p[1]))
                .collect();
            let runs = runs(&pts, false, false);
            let runs = if runs.is_empty() { vec![vec![]] } else { runs };
            for (k, run) in runs.into_iter().enumerate() {
                let anno = ctx.draw_series(LineSeries::new(run, style)).map_err(e)?;
                if k == 0 && named {
                    anno.label(format!("shape {}", i + 1))
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                }
            }
        }
        for (i, set) in markers.iter().enumerate() {
            let style = color(i).filled();
            let dots = thinned(set, MAX_DRAWN_MARKERS)
                .into_iter()
                .filter(|p| p[0].is_finite() && p[1].is_finite())
                .map(move |p| Circle::new((p[0], p[1]), 3, style));
            ctx.draw_series(dots).map_err(e)?;
        }
        if named && !curves.is_empty() {
            ctx.configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(160, 160, 160))
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(e)?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_the_ends_and_at_most_the_cap() {
        for (n, max) in [
            (10, 20),
            (10, 10),
            (11, 10),
            (1000, 7),
            (4001, 4000),
            (10_000_000, 4000),
        ] {
            let pts: Vec<usize> = (0..n).collect();
            let t = thinned(&pts, max);
            assert!(t.len() <= max, "{n} {max}: {}", t.len());
            assert_eq!(t[0], 0);
            assert_eq!(*t.last().unwrap(), n - 1);
            assert!(t.windows(2).all(|w| w[0] < w[1]));
            if n <= max {
                assert_eq!(t.len(), n);
            } else {
                assert!(t.len() * 2 > max, "{n} {max}: thinned to {}", t.len());
            }
        }
    }
}
