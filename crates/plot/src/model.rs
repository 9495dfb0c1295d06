//! A shape model at a glance: the spectrum (explained variance per mode and cumulative) and
//! the first modes of variation drawn as the mean and the mean -/+ k standard deviations:
//! 2-D shapes on equal axes shared by every mode, shapes in space in 3-D panels sharing
//! one cube, so that the modes compare.

use std::path::Path;

use plotters::prelude::*;

use crate::data::{range, runs, tick};
use crate::error::PlotError;
use crate::shapes::{flip, plane_axes, X_LABELS, Y_LABELS};
use crate::space::{cube, space_panel, ModeMeshes};
use crate::svg::{panel_figure, Area};

/// Size of one panel in pixels.
const CELL: (u32, u32) = (600, 460);
/// Modes of the spectrum panel drawn at most.
const SPECTRUM_MODES: usize = 20;

/// One mode of variation of a 2-D shape model, each shape a polyline.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModeShapes {
    /// The mode's number, from 1.
    pub mode: usize,
    /// Its fraction of the total variance (0 to 1).
    pub explained: f64,
    /// `mean - k sqrt(lambda) phi`.
    pub minus: Vec<[f64; 2]>,
    /// The mean shape.
    pub mean: Vec<[f64; 2]>,
    /// `mean + k sqrt(lambda) phi`.
    pub plus: Vec<[f64; 2]>,
}

/// The modes a model figure draws beside its spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Modes<'a> {
    /// None: the spectrum only.
    None,
    /// Shapes in the plane; `flip_y` draws `y` growing downwards (image coordinates).
    Plane {
        /// The modes.
        modes: &'a [ModeShapes],
        /// Whether `y` grows downwards.
        flip_y: bool,
    },
    /// Shapes in space, in 3-D panels.
    Space(&'a [ModeMeshes]),
}

impl Modes<'_> {
    fn len(&self) -> usize {
        match self {
            Modes::None => 0,
            Modes::Plane { modes, .. } => modes.len(),
            Modes::Space(m) => m.len(),
        }
    }
}

/// Draws the model figure into the SVG file `path`: a spectrum panel (`explained[m]`, the
/// fraction of the variance of mode `m + 1`, and its running sum, in percent, for the first
/// 20 modes) and one panel per mode of `modes` (mean in black, `-k sd` in blue, `+k sd` in
/// red), two panels a row.
///
/// ```
/// use splinessm_plot::{model_plot, ModeShapes, Modes};
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("model.svg");
/// let line = |y: f64| vec![[0.0, y], [1.0, y], [2.0, y]];
/// let mode = ModeShapes { mode: 1, explained: 0.9, minus: line(-1.0), mean: line(0.0), plus: line(1.0) };
/// let modes = Modes::Plane { modes: &[mode], flip_y: false };
/// model_plot(&path, "line model", &[0.9, 0.1], modes, 2.0).unwrap();
/// let svg = std::fs::read_to_string(&path).unwrap();
/// assert!(svg.starts_with("<svg") && svg.contains("line model"));
/// ```
///
/// # Errors
/// [`PlotError`] when the file cannot be written.
pub fn model_plot(
    path: &Path,
    title: &str,
    explained: &[f64],
    modes: Modes<'_>,
    k_sd: f64,
) -> Result<(), PlotError> {
    let panels = 1 + modes.len();
    let layout = (panels.div_ceil(2), panels.min(2));
    match modes {
        Modes::None => panel_figure(path, title, layout, CELL, |k, area| match k {
            0 => spectrum_panel(area, explained),
            _ => Ok(()),
        }),
        Modes::Plane { modes, flip_y } => {
            let flipped: Vec<ModeShapes> = modes
                .iter()
                .map(|m| ModeShapes {
                    minus: flip(&m.minus, flip_y),
                    mean: flip(&m.mean, flip_y),
                    plus: flip(&m.plus, flip_y),
                    ..m.clone()
                })
                .collect();
            // One range for every mode panel, so that their shapes are drawn at one scale.
            let all = || {
                flipped
                    .iter()
                    .flat_map(|m| m.minus.iter().chain(&m.mean).chain(&m.plus))
            };
            let xr = range(all().map(|p| p[0]), false, 0.05);
            let yr = range(all().map(|p| p[1]), false, 0.08);
            panel_figure(path, title, layout, CELL, |k, area| match k {
                0 => spectrum_panel(area, explained),
                k => flipped
                    .get(k - 1)
                    .map_or(Ok(()), |mode| mode_panel(area, mode, k_sd, xr, yr, flip_y)),
            })
        }
        Modes::Space(modes) => {
            let ranges = cube(modes.iter().flat_map(|m| {
                m.minus
                    .points
                    .iter()
                    .chain(&m.mean.points)
                    .chain(&m.plus.points)
            }));
            panel_figure(path, title, layout, CELL, |k, area| match k {
                0 => spectrum_panel(area, explained),
                k => modes.get(k - 1).map_or(Ok(()), |mode| {
                    let k_label = tick(k_sd);
                    let meshes = [
                        (
                            &mode.minus,
                            RGBColor(40, 90, 200).stroke_width(1),
                            format!("mean - {k_label} sd"),
                        ),
                        (
                            &mode.plus,
                            RGBColor(200, 50, 40).stroke_width(1),
                            format!("mean + {k_label} sd"),
                        ),
                        (&mode.mean, BLACK.stroke_width(1), "mean".to_string()),
                    ];
                    let title = format!(
                        "mode {} ({:.1} % of the variance)",
                        mode.mode,
                        100.0 * mode.explained
                    );
                    space_panel(area, &title, ranges, &meshes, &[])
                }),
            })
        }
    }
}

/// The explained variance per mode and cumulative, in percent.
fn spectrum_panel(area: &Area<'_>, explained: &[f64]) -> Result<(), String> {
    let e = |err: DrawingAreaErrorKind<_>| err.to_string();
    let n = explained.len().min(SPECTRUM_MODES);
    let mut total = 0.0;
    let cumulative: Vec<(f64, f64)> = explained[..n]
        .iter()
        .enumerate()
        .map(|(m, v)| {
            total += v;
            ((m + 1) as f64, 100.0 * total)
        })
        .collect();
    let each: Vec<(f64, f64)> = explained[..n]
        .iter()
        .enumerate()
        .map(|(m, v)| ((m + 1) as f64, 100.0 * v))
        .collect();
    let mut ctx = ChartBuilder::on(area)
        .caption("explained variance", ("sans-serif", 18))
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0.5..(n.max(1) as f64 + 0.5), 0.0..105.0)
        .map_err(e)?;
    ctx.configure_mesh()
        .x_desc("mode")
        .y_desc("% of the variance")
        .label_style(("sans-serif", 13))
        .x_labels(n.clamp(1, 10))
        .x_label_formatter(&|v| format!("{}", v.round()))
        .y_label_formatter(&|v| tick(*v))
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(e)?;
    let bar = RGBColor(70, 110, 180);
    ctx.draw_series(
        each.iter().filter(|p| p.1.is_finite()).map(|&(x, y)| {
            Rectangle::new([(x - 0.35, 0.0), (x + 0.35, y)], bar.mix(0.75).filled())
        }),
    )
    .map_err(e)?
    .label("each mode")
    .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 16, y + 5)], bar.filled()));
    let line = RGBColor(200, 80, 40);
    for (i, run) in runs(&cumulative, false, false).into_iter().enumerate() {
        let drawn = ctx
            .draw_series(LineSeries::new(run.clone(), line.stroke_width(2)))
            .map_err(e)?;
        if i == 0 {
            drawn.label("cumulative").legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], line.stroke_width(2))
            });
        }
        ctx.draw_series(run.into_iter().map(|p| Circle::new(p, 3, line.filled())))
            .map_err(e)?;
    }
    ctx.configure_series_labels()
        .position(SeriesLabelPosition::MiddleRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(e)
}

/// One mode: mean, mean - k sd and mean + k sd on equal axes within `xr` x `yr` (widened
/// about its centre to the panel's aspect).
fn mode_panel(
    area: &Area<'_>,
    mode: &ModeShapes,
    k: f64,
    xr: (f64, f64),
    yr: (f64, f64),
    flip_y: bool,
) -> Result<(), String> {
    let e = |err: DrawingAreaErrorKind<_>| err.to_string();
    let margin = 14.0;
    let (y_labels, x_labels, caption) = (f64::from(Y_LABELS), f64::from(X_LABELS), 30.0);
    let (w, h) = area.dim_in_pixel();
    let plot_w = (f64::from(w) - 2.0 * margin - y_labels).max(1.0);
    let plot_h = (f64::from(h) - 2.0 * margin - x_labels - caption).max(1.0);
    let ((mut x0, mut x1), (mut y0, mut y1)) = (xr, yr);
    let scale = (plot_w / (x1 - x0)).min(plot_h / (y1 - y0));
    let (half_x, half_y) = (0.5 * plot_w / scale, 0.5 * plot_h / scale);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    (x0, x1, y0, y1) = (cx - half_x, cx + half_x, cy - half_y, cy + half_y);
    let title = format!(
        "mode {} ({:.1} % of the variance)",
        mode.mode,
        100.0 * mode.explained
    );
    let mut ctx = plane_axes(area, &title, 18, margin as u32, (x0, x1), (y0, y1), flip_y)?;
    let k_label = tick(k);
    for (shape, name, color, width) in [
        (
            &mode.minus,
            format!("mean - {k_label} sd"),
            RGBColor(40, 90, 200),
            2,
        ),
        (
            &mode.plus,
            format!("mean + {k_label} sd"),
            RGBColor(200, 50, 40),
            2,
        ),
        (&mode.mean, "mean".to_string(), BLACK, 2),
    ] {
        let style = color.stroke_width(width);
        let pts: Vec<(f64, f64)> = shape.iter().map(|p| (p[0], p[1])).collect();
        for (i, run) in runs(&pts, false, false).into_iter().enumerate() {
            let drawn = ctx.draw_series(LineSeries::new(run, style)).map_err(e)?;
            if i == 0 {
                drawn
                    .label(name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            }
        }
    }
    ctx.configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle(r: f64, squash: f64) -> Vec<[f64; 2]> {
        (0..=64)
            .map(|j| {
                let t = j as f64 / 64.0 * std::f64::consts::TAU;
                [r * t.cos(), squash * r * t.sin()]
            })
            .collect()
    }

    #[test]
    fn draws_the_spectrum_and_every_mode() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("model.svg");
        let modes: Vec<ModeShapes> = (1..=3)
            .map(|m| ModeShapes {
                mode: m,
                explained: 0.5 / m as f64,
                minus: circle(1.0, 1.0 - 0.1 * m as f64),
                mean: circle(1.0, 1.0),
                plus: circle(1.0, 1.0 + 0.1 * m as f64),
            })
            .collect();
        let plane = Modes::Plane {
            modes: &modes,
            flip_y: false,
        };
        model_plot(&path, "hands", &[0.5, 0.25, 0.15, 0.1], plane, 2.0).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.starts_with("<svg"));
        for text in [
            "hands",
            "explained variance",
            "cumulative",
            "mode 1 (50.0 % of the variance)",
            "mode 3 (16.7 % of the variance)",
            "mean + 2 sd",
            "mean - 2 sd",
        ] {
            assert!(svg.contains(text), "{text} missing");
        }
    }

    #[test]
    fn a_model_without_drawable_modes_still_gets_its_spectrum() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("spectrum.svg");
        model_plot(&path, "surfaces", &[1.0, f64::NAN], Modes::None, 3.0).unwrap();
        let nan = ModeShapes {
            mode: 1,
            explained: f64::NAN,
            minus: vec![[f64::NAN, 0.0]],
            mean: vec![],
            plus: vec![[1.0, 1.0], [1.0, 1.0]],
        };
        let nan = [nan];
        let plane = Modes::Plane {
            modes: &nan,
            flip_y: true,
        };
        model_plot(&path, "degenerate", &[], plane, 3.0).unwrap();
        assert!(std::fs::read_to_string(&path)
            .unwrap()
            .contains("degenerate"));
    }
}
