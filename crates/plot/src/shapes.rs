//! Shapes drawn in the plane: curves as polylines, with their landmarks as dots, on axes
//! of equal scale so that the shapes are not distorted.

use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::chart::color;
use crate::colormap::{color_bar, of_index};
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
/// `x` x `y` (which the caller has made of equal scale). With `flip_y` the data's `y` has
/// been negated by the caller ([`flip`]) and the labels show the original values, so that
/// `y` grows downwards (image coordinates).
pub(crate) fn plane_axes<'a, 'b>(
    area: &'a Area<'b>,
    title: &str,
    title_size: u32,
    margin: u32,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    flip_y: bool,
) -> Result<ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>, String> {
    let e = |err: DrawingAreaErrorKind<_>| err.to_string();
    let sign = if flip_y { -1.0 } else { 1.0 };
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
        .y_label_formatter(&|v| linear_tick(sign * *v + 0.0, y1 - y0))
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
    if !(points.len() - 1).is_multiple_of(stride) {
        out.push(points[points.len() - 1]);
    }
    out
}

/// The ranges of equal scale for the points of `all` on a figure [`WIDTH`] pixels wide, and
/// the height of its plotting area: the height follows the data's aspect within
/// [`MIN_PLOT`] and [`MAX_PLOT`], and beyond them the shorter range is widened about its
/// centre.
fn equal_axes<'p, I: Iterator<Item = &'p [f64; 2]>>(
    all: impl Fn() -> I,
) -> ((f64, f64), (f64, f64), u32) {
    let (mut x0, mut x1) = range(all().map(|p| p[0]), false, 0.04);
    let (mut y0, mut y1) = range(all().map(|p| p[1]), false, 0.08);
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
    ((x0, x1), (y0, y1), plot_h.round() as u32)
}

/// `points` with `y` negated when `flip_y` (see [`plane_axes`]).
pub(crate) fn flip(points: &[[f64; 2]], flip_y: bool) -> Vec<[f64; 2]> {
    let sign = if flip_y { -1.0 } else { 1.0 };
    points.iter().map(|p| [p[0], sign * p[1]]).collect()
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
    let ((x0, x1), (y0, y1), plot_h) = equal_axes(all);
    let height = plot_h + 2 * MARGIN + X_LABELS + CAPTION;
    write_svg(path, (WIDTH, height), |root| {
        let e = |err: DrawingAreaErrorKind<_>| err.to_string();
        root.fill(&WHITE).map_err(e)?;
        let mut ctx = plane_axes(root, title, 22, MARGIN, (x0, x1), (y0, y1), false)?;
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

/// Height of the strip below a correspondence figure that holds its colour bar.
const BAR_STRIP: u32 = 48;

/// The correspondence of a population in the plane: every shape of `shapes` drawn thin and
/// grey, overlaid (the caller has aligned them), and over them the landmarks of
/// `landmarks[i]` (those of shape `i`, in order along it) as dots coloured by their index
/// on a sequential scale, explained by a colour bar below. Corresponding landmarks have
/// one colour, so where the correspondence is good the colours form tight clusters along
/// the shapes, and where it slides they smear. `flip_y` draws `y` growing downwards (image
/// coordinates). Equal scales on both axes, into the SVG file `path`.
///
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("correspondence.svg");
/// let arc = |r: f64, n: usize| -> Vec<[f64; 2]> {
///     (0..n).map(|k| k as f64 * std::f64::consts::PI / (n - 1) as f64).map(|t| [r * t.cos(), r * t.sin()]).collect()
/// };
/// let shapes = [arc(1.0, 50), arc(1.1, 50)];
/// let landmarks = [arc(1.0, 8), arc(1.1, 8)];
/// splinessm_plot::correspondence_plot(&path, "arcs", &shapes, &landmarks, false).unwrap();
/// let svg = std::fs::read_to_string(&path).unwrap();
/// assert_eq!(svg.matches("<circle").count(), 16);
/// assert!(svg.contains("landmark index"));
/// ```
///
/// # Errors
/// [`PlotError`] when the file cannot be written.
pub fn correspondence_plot(
    path: &Path,
    title: &str,
    shapes: &[Vec<[f64; 2]>],
    landmarks: &[Vec<[f64; 2]>],
    flip_y: bool,
) -> Result<(), PlotError> {
    let shapes: Vec<Vec<[f64; 2]>> = shapes.iter().map(|s| flip(s, flip_y)).collect();
    let landmarks: Vec<Vec<[f64; 2]>> = landmarks.iter().map(|s| flip(s, flip_y)).collect();
    let all = || shapes.iter().chain(&landmarks).flatten();
    let ((x0, x1), (y0, y1), plot_h) = equal_axes(all);
    let height = plot_h + 2 * MARGIN + X_LABELS + CAPTION + BAR_STRIP;
    let n_landmarks = landmarks.iter().map(Vec::len).max().unwrap_or(0);
    write_svg(path, (WIDTH, height), |root| {
        let e = |err: DrawingAreaErrorKind<_>| err.to_string();
        root.fill(&WHITE).map_err(e)?;
        let (top, strip) = root.split_vertically(height - BAR_STRIP);
        let mut ctx = plane_axes(&top, title, 22, MARGIN, (x0, x1), (y0, y1), flip_y)?;
        // Thin and translucent, so that hundreds of overlaid shapes read as a band.
        let grey = RGBColor(110, 110, 110).mix(if shapes.len() > 20 { 0.25 } else { 0.6 });
        for shape in &shapes {
            let pts: Vec<(f64, f64)> = shape.iter().map(|p| (p[0], p[1])).collect();
            for run in runs(&pts, false, false) {
                ctx.draw_series(LineSeries::new(run, grey.stroke_width(1)))
                    .map_err(e)?;
            }
        }
        let radius = if shapes.len() * n_landmarks > 4000 {
            2
        } else {
            3
        };
        for set in &landmarks {
            let dots = set
                .iter()
                .enumerate()
                .filter(|(_, p)| p[0].is_finite() && p[1].is_finite())
                .map(|(j, p)| Circle::new((p[0], p[1]), radius, of_index(j, n_landmarks).filled()));
            ctx.draw_series(dots).map_err(e)?;
        }
        if n_landmarks > 0 {
            let left = (MARGIN + Y_LABELS) as i32;
            color_bar(
                &strip,
                (left, 4),
                (WIDTH - 2 * MARGIN - Y_LABELS) as i32 / 2,
                "landmark index (along each shape)",
                "1",
                &n_landmarks.to_string(),
            )?;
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
