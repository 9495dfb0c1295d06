//! How far reparameterizations move the parameter: `R_i(u) - u` against `u`, for any
//! number of shapes.

use std::path::Path;

use plotters::prelude::*;

use crate::chart::color;
use crate::colormap::{color_bar, of_index};
use crate::data::{range, runs, tick};
use crate::error::PlotError;
use crate::svg::write_svg;
use crate::Series;

/// Series named in a legend at most; beyond, a colour scale by shape and a colour bar.
const NAMED: usize = 10;

/// Functions of `u` in `[0, 1]` (reparameterizations as `R_i(u) - u`, which shows small
/// moves that a plot of `R_i(u)` hides) on a chart whose `y` range fits the data and holds
/// 0, with a dashed line at 0. Up to 10 functions are named in a legend; past 10, each
/// gets the colour of its index on a sequential scale, explained by a colour bar from the
/// first function's name to the last's. Into the SVG file `path`.
///
/// ```
/// use splinessm_plot::{offsets_plot, Series};
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("offsets.svg");
/// let f = |i: usize| Series::new(format!("R_{i}(u) - u"),
///     (0..=20).map(|k| k as f64 / 20.0).map(|u| (u, 0.01 * i as f64 * u * (1.0 - u))).collect());
/// offsets_plot(&path, "few", &(2..5).map(f).collect::<Vec<_>>()).unwrap();
/// assert!(std::fs::read_to_string(&path).unwrap().contains("R_4(u) - u"));
/// offsets_plot(&path, "many", &(2..41).map(f).collect::<Vec<_>>()).unwrap();
/// let svg = std::fs::read_to_string(&path).unwrap();
/// assert!(!svg.contains("R_4(u) - u") && svg.contains("R_40(u) - u") && svg.contains("shape"));
/// ```
///
/// # Errors
/// [`PlotError`] when the file cannot be written.
pub fn offsets_plot(path: &Path, title: &str, functions: &[Series]) -> Result<(), PlotError> {
    const SIZE: (u32, u32) = (800, 520);
    const STRIP: u32 = 48;
    let scale = functions.len() > NAMED;
    let ys = functions
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .chain([0.0]);
    let (y0, y1) = range(ys, false, 0.08);
    let height = SIZE.1 + if scale { STRIP } else { 0 };
    write_svg(path, (SIZE.0, height), |root| {
        let e = |err: DrawingAreaErrorKind<_>| err.to_string();
        root.fill(&WHITE).map_err(e)?;
        let (top, strip) = root.split_vertically(SIZE.1);
        let mut ctx = ChartBuilder::on(&top)
            .caption(title, ("sans-serif", 22))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..1.0, y0..y1)
            .map_err(e)?;
        ctx.configure_mesh()
            .x_desc("u")
            .y_desc("R(u) - u")
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .light_line_style(RGBColor(240, 240, 240))
            .bold_line_style(RGBColor(205, 205, 205))
            .draw()
            .map_err(e)?;
        ctx.draw_series(DashedLineSeries::new(
            [(0.0, 0.0), (1.0, 0.0)],
            6,
            4,
            RGBColor(120, 120, 120).stroke_width(1),
        ))
        .map_err(e)?;
        for (i, f) in functions.iter().enumerate() {
            let c = if scale {
                of_index(i, functions.len())
            } else {
                color(i)
            };
            let style = c.stroke_width(if scale { 1 } else { 2 });
            let pts = runs(&f.points, false, false);
            let pts = if pts.is_empty() { vec![vec![]] } else { pts };
            for (k, run) in pts.into_iter().enumerate() {
                let drawn = ctx.draw_series(LineSeries::new(run, style)).map_err(e)?;
                if k == 0 && !scale {
                    drawn
                        .label(f.name.as_str())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                }
            }
        }
        if scale {
            let first = functions.first().map_or("", |f| f.name.as_str());
            let last = functions.last().map_or("", |f| f.name.as_str());
            color_bar(
                &strip,
                (86, 4),
                360,
                "shape (in the population's order)",
                first,
                last,
            )?;
        } else if !functions.is_empty() {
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
