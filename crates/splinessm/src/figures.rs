//! The figures of the workflow, as SVG files (pure Rust, no system library): a model's
//! spectrum and modes, the quality measures against the number of modes, and what an
//! optimization did (description length, reparameterizations, landmarks).

use std::path::Path;

use splinessm_geometry::{BSplineCurve, BSplineSurface};
use splinessm_plot::{
    curves_plot, functions_plot, line_chart, model_plot, quality_plot, MeasureCurve, MeasurePanel,
    ModeShapes, Series,
};

use crate::error::Result;
use crate::evaluate::{Measure, Quality};
use crate::model::ShapeModel;
use crate::optimize::{Optimized, Outcome};
use crate::population::Population;

/// Draws compactness, generalization and specificity of each named model against the
/// number of modes, with standard-error bars, into the SVG file `path`.
pub fn quality_figure(path: &Path, title: &str, models: &[(&str, &Quality)]) -> Result<()> {
    let panel = |title: &str, measure: fn(&Quality) -> &[Measure]| MeasurePanel {
        title: title.to_string(),
        y_label: "weighted mean squared distance".to_string(),
        curves: models
            .iter()
            .map(|(name, q)| MeasureCurve {
                name: name.to_string(),
                points: measure(q)
                    .iter()
                    .map(|m| (m.modes as f64, m.value, m.std_error))
                    .collect(),
            })
            .collect(),
    };
    let panels = [
        panel("compactness C(M)", |q| &q.compactness),
        panel("generalization G(M)", |q| &q.generalization),
        panel("specificity S(M)", |q| &q.specificity),
    ];
    Ok(quality_plot(path, title, &panels)?)
}

/// Points of a one-shape population to draw in the plane: the curve sampled at 200
/// parameters, or the landmarks in order; `None` unless 2-D curves or 2-D point sets
/// without a grid.
fn drawable(shape: &Population) -> Option<Vec<[f64; 2]>> {
    match shape {
        Population::Curves(c) if c[0].dim() == 2 => Some(
            (0..=PLOT_SAMPLES)
                .map(|j| {
                    let p = c[0].point(j as f64 / PLOT_SAMPLES as f64);
                    [p[0], p[1]]
                })
                .collect(),
        ),
        // One period and back to the start: the drawing closes.
        Population::Closed(c) if c[0].dim() == 2 => Some(
            (0..=PLOT_SAMPLES)
                .map(|j| {
                    let p = c[0].point(j as f64 / PLOT_SAMPLES as f64);
                    [p[0], p[1]]
                })
                .collect(),
        ),
        Population::Points(p) if p[0].grid.is_none() && p[0].points[0].len() == 2 => {
            Some(p[0].points.iter().map(|q| [q[0], q[1]]).collect())
        }
        _ => None,
    }
}

/// Parameters at which a mode's curves are drawn, less one.
const PLOT_SAMPLES: usize = 200;

/// Draws the model into the SVG file `path`: the explained variance per mode and
/// cumulative, and, for 2-D curves and 2-D point sets, the first `n_modes` modes as mean and
/// mean -/+ `k` sd on shared equal axes. Returns whether the modes were drawn (the spectrum
/// only, otherwise).
///
/// # Errors
/// [`crate::Error::Plot`] when the file cannot be drawn.
pub fn model_figure(
    model: &ShapeModel,
    k: f64,
    n_modes: usize,
    title: &str,
    path: &Path,
) -> Result<bool> {
    let mean_pts = drawable(&model.mean()?);
    let mut panels = Vec::new();
    if let Some(mean_pts) = &mean_pts {
        for m in 0..n_modes.min(model.n_modes()) {
            let mut b = vec![0.0; m + 1];
            let mut side = |sign: f64| -> Result<Vec<[f64; 2]>> {
                b[m] = sign * k;
                Ok(drawable(&model.synthesize(&b, "side")?).unwrap_or_default())
            };
            let (minus, plus) = (side(-1.0)?, side(1.0)?);
            panels.push(ModeShapes {
                mode: m + 1,
                explained: model.explained_variance.get(m).copied().unwrap_or(0.0),
                minus,
                mean: mean_pts.clone(),
                plus,
            });
        }
    }
    model_plot(path, title, &model.explained_variance, &panels, k)?;
    Ok(mean_pts.is_some())
}

/// The figures of an optimization of `population` into `dir`: `dl.svg` (Fig. 13b),
/// `quality.svg` (the measures before and after), `reparams.svg` (Fig. 13c-d, or the
/// parameter grids of Fig. 15(d-e) for surfaces) and the landmark plots (Fig. 14). Returns
/// the names of the landmark plots.
///
/// # Errors
/// [`crate::Error::Plot`] when a file cannot be drawn.
pub fn optimization_figures(
    dir: &Path,
    population: &Population,
    result: &Optimized,
) -> Result<&'static str> {
    let dl = Series::new(
        "description length",
        result
            .history
            .iter()
            .map(|r| (r.iteration as f64, r.value))
            .collect(),
    );
    line_chart(
        &dir.join("dl.svg"),
        "Description length (eq. 47a)",
        "iteration",
        "DL",
        &[dl],
        false,
    )?;
    quality_figure(
        &dir.join("quality.svg"),
        "quality of the landmark models",
        &[
            ("initial correspondence", &result.quality.before),
            ("optimized", &result.quality.after),
        ],
    )?;
    Ok(match (population, &result.outcome) {
        (Population::Curves(shapes), Outcome::Curves(o)) => {
            let curves: Vec<BSplineCurve> = shapes.iter().map(|s| s.curve.clone()).collect();
            plots(
                dir,
                o,
                &curves,
                &result.landmarks_before,
                &result.landmarks_after,
            )?;
            "landmarks.svg, landmarks-initial.svg"
        }
        (Population::Surfaces(shapes), Outcome::Surfaces(o)) => {
            let surfaces: Vec<BSplineSurface> = shapes.iter().map(|s| s.surface.clone()).collect();
            surface_plots(dir, o, &surfaces, &result.landmarks_after)?;
            "landmarks.svg"
        }
        _ => {
            return Err(crate::Error::Invalid(
                "the optimization is not of the population's kind".into(),
            ))
        }
    })
}

fn xy(points: &[Vec<f64>]) -> Vec<[f64; 2]> {
    points
        .iter()
        .map(|p| [p[0], p.get(1).copied().unwrap_or(0.0)])
        .collect()
}

fn plots(
    dir: &Path,
    result: &crate::CurveOptimization,
    curves: &[BSplineCurve],
    before: &[Vec<Vec<f64>>],
    after: &[Vec<Vec<f64>>],
) -> Result<()> {
    let fns: Vec<Series> = result
        .reparams
        .iter()
        .enumerate()
        .map(|(i, r)| {
            Series::new(
                format!("R_{}(u)", i + 1),
                (0..=200)
                    .map(|k| k as f64 / 200.0)
                    .map(|u| (u, r.eval(u)))
                    .collect(),
            )
        })
        .collect();
    functions_plot(
        &dir.join("reparams.svg"),
        "Optimized reparameterizations",
        &fns,
    )?;
    let dense: Vec<Vec<[f64; 2]>> = curves
        .iter()
        .map(|c| {
            xy(&(0..=400)
                .map(|k| c.point(k as f64 / 400.0))
                .collect::<Vec<_>>())
        })
        .collect();
    // The first shapes side by side, three to a row, so that their landmarks can be compared.
    let shown = dense.len().min(6);
    let extent = |k: usize| {
        let v = || dense.iter().take(shown).flatten().map(move |p| p[k]);
        v().fold(f64::MIN, f64::max) - v().fold(f64::MAX, f64::min)
    };
    let (width, height) = (extent(0), extent(1));
    let cols = if width > 2.0 * height { 1 } else { 3 };
    let shift = |pts: &[[f64; 2]], i: usize| {
        pts.iter()
            .map(|p| {
                [
                    p[0] + 1.2 * width * (i % cols) as f64,
                    p[1] - 1.3 * height * (i / cols) as f64,
                ]
            })
            .collect::<Vec<_>>()
    };
    let stacked: Vec<Vec<[f64; 2]>> = dense
        .iter()
        .take(shown)
        .enumerate()
        .map(|(i, c)| shift(c, i))
        .collect();
    let marks = |lm: &[Vec<Vec<f64>>]| -> Vec<Vec<[f64; 2]>> {
        lm.iter()
            .take(shown)
            .enumerate()
            .map(|(i, l)| shift(&xy(l), i))
            .collect()
    };
    curves_plot(
        &dir.join("landmarks.svg"),
        "Landmarks at the optimized correspondence (first shapes)",
        &stacked,
        Some(&marks(after)),
    )?;
    curves_plot(
        &dir.join("landmarks-initial.svg"),
        "Landmarks before the optimization (first shapes)",
        &stacked,
        Some(&marks(before)),
    )?;
    Ok(())
}

/// The surface plots: the parameter grids of the `R_i` (Fig. 15(d-e)) and the landmarks.
fn surface_plots(
    dir: &Path,
    result: &crate::SurfaceOptimization,
    surfaces: &[BSplineSurface],
    after: &[Vec<Vec<f64>>],
) -> Result<()> {
    // Fig. 15(d-e): the parameter grid of each R_i (shape 2's and on), iso-lines side by side.
    let mut lines: Vec<Vec<[f64; 2]>> = Vec::new();
    for (i, r) in result.reparams.iter().enumerate().skip(1).take(4) {
        let off = 1.2 * (i - 1) as f64;
        for k in 0..=10 {
            let c = k as f64 / 10.0;
            lines.push(
                (0..=50)
                    .map(|j| r.eval(c, j as f64 / 50.0))
                    .map(|[x, y]| [x + off, y])
                    .collect(),
            );
            lines.push(
                (0..=50)
                    .map(|j| r.eval(j as f64 / 50.0, c))
                    .map(|[x, y]| [x + off, y])
                    .collect(),
            );
        }
    }
    curves_plot(
        &dir.join("reparams.svg"),
        "Optimized reparameterizations R_i (shapes 2-5), iso-parameter lines",
        &lines,
        None,
    )?;
    let span = surfaces[0]
        .control_flat()
        .chunks(surfaces[0].dim())
        .map(|p| p[0])
        .fold(f64::MIN, f64::max)
        - surfaces[0]
            .control_flat()
            .chunks(surfaces[0].dim())
            .map(|p| p[0])
            .fold(f64::MAX, f64::min);
    let marks: Vec<Vec<[f64; 2]>> = after
        .iter()
        .take(4)
        .enumerate()
        .map(|(i, l)| {
            l.iter()
                .map(|p| [p[0] + 1.15 * span * i as f64, p[1]])
                .collect()
        })
        .collect();
    curves_plot(
        &dir.join("landmarks.svg"),
        "Landmarks at the optimized correspondence (x-y, shapes 1-4)",
        &[],
        Some(&marks),
    )?;
    Ok(())
}
