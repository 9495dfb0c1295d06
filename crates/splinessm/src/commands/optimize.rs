//! `splinessm optimize`: correspondence optimization by minimum description length (Sec. 5
//! of the paper, eq. 47): every curve but the first gets a B-spline reparameterization
//! `R_i` (eq. 31-32) chosen to minimize the description length of the covariance of the
//! shapes `S_i(R_i(u))`. Writes into DIR:
//!
//! * `optimized.json`: the population with each shape's `reparam`;
//! * `history.csv`: iteration, description length, gradient norm, seconds;
//! * `landmarks.json`: N landmarks per shape at the optimized correspondence
//!   (`S_i(R_i(u_j))`, `u_j = (j + 1/2) / N`);
//! * `report.json`: initial and final description length, iterations, wall time,
//!   eigenvalues before and after, `compactness`, `generalization`, `specificity` of the
//!   landmark models before and after;
//! * `dl.svg` (Fig. 13b), `reparams.svg` (Fig. 13c-d), `landmarks.svg` (Fig. 14),
//!   `quality.svg` (the three measures against the number of modes, before and after).

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

use anyhow::{bail, Result};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;
use splinessm_covariance::quality::{
    landmark_weights, quality, Quality, QualityOptions, Weighting,
};
use splinessm_covariance::{Formulation, PointPopulation};
use splinessm_geometry::{BSplineCurve, BSplineSurface, CurveReparam, SurfaceReparam};
use splinessm_io::{write_population_to, CurveShape, PointShape, Population, SurfaceShape};
use splinessm_mdl::{
    optimize_curves, optimize_surfaces, CurveOptions, Integration, Optimization, OptimizeError,
    Record, Stopping,
};
use splinessm_plot::{curves_plot, functions_plot, line_chart, Series};

use crate::convert::{FormulationArg, ThreadsArgs};
use crate::figures::write_quality_plot;
use crate::input;
use crate::output::{check_dir, OutputArgs, StagedDir};

/// `--method` of the optimization.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum OptMethod {
    /// Gauss-Legendre on the spans of the reparameterized shapes (eq. 45).
    Gauss,
    /// N landmarks at the mid-points (eq. 26, 28), as in the paper's Sec. 6.4.
    Midpoint,
}

/// Arguments of `splinessm optimize`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Population file of curves.
    #[arg(value_name = "POP.json")]
    population: PathBuf,
    /// Formulation of the covariance (II, eq. 12, resists the collapse of landmarks).
    #[arg(long, value_enum, default_value = "II")]
    formulation: FormulationArg,
    /// How the covariance's integral is evaluated. Default: gauss for curves, midpoint
    /// (the landmarks of --landmarks, as the paper's Sec. 6.4) for surfaces.
    #[arg(long, value_enum)]
    method: Option<OptMethod>,
    /// Gauss points per span (default p d + 1, exact for formulation I by Table 2).
    #[arg(long, value_name = "N")]
    points: Option<usize>,
    /// Landmarks per shape: the mid-point rule's nP, and the landmarks written (for
    /// surfaces an N x N grid, N at most 64).
    #[arg(long, default_value_t = 64, value_name = "N")]
    landmarks: usize,
    /// Coefficients nb of each reparameterization.
    #[arg(long, default_value_t = 16, value_name = "NB")]
    reparam_coefficients: usize,
    /// Degree d of the reparameterizations.
    #[arg(long, default_value_t = 2, value_name = "D")]
    reparam_degree: usize,
    /// lambda_cut of eq. 47a, a variance in the shapes' units squared. Default
    /// (0.002 s)^2, s the RMS radius of the mean shape (a noise of 0.2 % of its size).
    #[arg(long, value_name = "X")]
    lambda_cut: Option<f64>,
    /// Most iterations.
    #[arg(long, default_value_t = 3000, value_name = "K")]
    max_iterations: usize,
    /// Output folder (created; refused if not empty, unless --force).
    #[arg(short = 'o', long = "output", value_name = "DIR")]
    dir: PathBuf,
    /// Replace the files of an earlier run in DIR.
    #[arg(long)]
    force: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    threads: ThreadsArgs,
}

impl Args {
    /// The defaults for `population`, writing into `dir` (the demo's optimization step).
    pub fn defaults(population: PathBuf, dir: PathBuf) -> Self {
        Self {
            population,
            formulation: FormulationArg::II,
            method: None,
            points: None,
            landmarks: 19,
            reparam_coefficients: 16,
            reparam_degree: 2,
            lambda_cut: None,
            max_iterations: 3000,
            dir,
            force: true,
            quiet: false,
            threads: ThreadsArgs::default(),
        }
    }
}

/// Runs `optimize` with a progress bar on a terminal (none with --quiet or when standard
/// error is not a terminal).
fn with_progress<T>(
    args: &Args,
    optimize: impl FnOnce(&mut dyn FnMut(&Record)) -> Result<T, OptimizeError>,
) -> Result<T> {
    let bar = progress_bar(args);
    let result = optimize(&mut |r| {
        bar.set_position(r.iteration as u64);
        bar.set_message(format!("DL {:.6}  |grad| {:.2e}", r.value, r.gradient_norm));
    });
    bar.finish_and_clear();
    Ok(result?)
}

/// Landmarks of a population: per shape, its points.
type Landmarks = [Vec<Vec<f64>>];

/// How the reparameterizations and landmarks were sized, for `report.json` (`d`, `nb` and
/// `N` for curves, `[d, d]`, `[nb, nb]` and `[N, N]` for surfaces).
struct Sizes {
    degree: serde_json::Value,
    coefficients: serde_json::Value,
    landmarks: serde_json::Value,
}

/// The files both branches write alike into `dir`: `optimized.json`, `history.csv`,
/// `landmarks.json` (the landmarks `after`, each with its shape's name; `grid` for
/// surfaces), `report.json` with the quality of the landmark models before and after,
/// `dl.svg` (Fig. 13b) and `quality.svg`.
#[allow(clippy::too_many_arguments)]
fn write_common<R>(
    args: &Args,
    dir: &Path,
    options: &CurveOptions,
    result: &Optimization<R>,
    optimized: &Population,
    names: impl Iterator<Item = Option<String>>,
    (before, after): (&Landmarks, &Landmarks),
    grid: Option<(usize, usize)>,
    sizes: Sizes,
) -> Result<()> {
    let file = |name: &str| OutputArgs::to(dir.join(name), true);
    file("optimized.json")
        .open()?
        .write_with(|w: &mut dyn Write| Ok(write_population_to(w, optimized)?))?;
    write_history(&file("history.csv").open()?, &result.history)?;
    let landmarks = Population::Points(
        names
            .zip(after)
            .map(|(name, pts)| PointShape {
                name,
                points: pts.clone(),
                grid,
            })
            .collect(),
    );
    file("landmarks.json")
        .open()?
        .write_with(|w: &mut dyn Write| Ok(write_population_to(w, &landmarks)?))?;
    let (weighting, weighting_name) = match (options.formulation, grid) {
        (Formulation::I, _) => (Weighting::Uniform, "uniform"),
        (Formulation::II, None) => (Weighting::ArcLength, "arclength"),
        (Formulation::II, Some(_)) => (Weighting::ArcLength, "area"),
    };
    let quality_before = model_quality(before, grid, weighting)?;
    let quality_after = model_quality(after, grid, weighting)?;
    write_report(
        args,
        dir,
        options,
        result,
        sizes,
        weighting_name,
        &quality_before,
        &quality_after,
    )?;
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
    write_quality_plot(
        &dir.join("quality.svg"),
        "quality of the landmark models",
        &[
            ("initial correspondence", &quality_before),
            ("optimized", &quality_after),
        ],
    )
}

fn progress_bar(args: &Args) -> ProgressBar {
    if args.quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new(args.max_iterations as u64);
    b.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} iterations  {msg}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    b
}

fn options_of(args: &Args, p: usize, surfaces: bool) -> CurveOptions {
    let formulation = match args.formulation {
        FormulationArg::I => Formulation::I,
        FormulationArg::II => Formulation::II,
    };
    let method = args.method.unwrap_or(if surfaces {
        OptMethod::Midpoint
    } else {
        OptMethod::Gauss
    });
    let integration = match method {
        // The default is kept in 1..=64; a --points outside is refused by the optimizer.
        OptMethod::Gauss => Integration::Gauss(args.points.unwrap_or_else(|| {
            p.saturating_mul(args.reparam_degree)
                .saturating_add(1)
                .clamp(1, 64)
        })),
        // run_surfaces has refused more than MAX_SURFACE_LANDMARKS.
        OptMethod::Midpoint => Integration::Midpoint(args.landmarks),
    };
    CurveOptions {
        formulation,
        integration,
        reparam_degree: args.reparam_degree,
        reparam_coefficients: args.reparam_coefficients,
        lambda_cut: args.lambda_cut,
        stopping: Stopping {
            max_iterations: args.max_iterations,
            ..Stopping::default()
        },
        memory: 10,
    }
}

fn landmarks_of(
    curves: &[BSplineCurve],
    reparams: &[CurveReparam],
    n: usize,
) -> Vec<Vec<Vec<f64>>> {
    curves
        .iter()
        .zip(reparams)
        .map(|(c, r)| {
            (0..n)
                .map(|j| c.point(r.eval((j as f64 + 0.5) / n as f64)))
                .collect()
        })
        .collect()
}

/// The quality measures of the landmark model of `points` (one list of landmarks per
/// shape; `grid` for surfaces).
fn model_quality(
    points: &[Vec<Vec<f64>>],
    grid: Option<(usize, usize)>,
    weighting: Weighting,
) -> Result<Quality> {
    let dim = points[0][0].len();
    let pop = PointPopulation::try_new(dim, points.iter().map(|s| s.concat()).collect(), grid)?;
    let w = landmark_weights(&pop, weighting);
    Ok(quality(&pop, &w, &QualityOptions::default())?)
}

fn xy(points: &[Vec<f64>]) -> Vec<[f64; 2]> {
    points
        .iter()
        .map(|p| [p[0], p.get(1).copied().unwrap_or(0.0)])
        .collect()
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    args.threads.apply()?;
    check_dir(&args.dir, args.force, "-o")?;
    if args.landmarks < 2 {
        bail!("--landmarks must be at least 2");
    }
    let pop = input::load(&args.population)?;
    if matches!(pop, Population::Curves(_)) {
        let max = crate::commands::sample::MAX_COORDINATES;
        let total = args
            .landmarks
            .checked_mul(pop.len())
            .and_then(|t| t.checked_mul(pop.dim()));
        if total.is_none_or(|t| t > max) {
            bail!(
                "--landmarks {}: the landmarks would have more than {max} coordinates in all ({} shapes of dimension {}): choose fewer",
                args.landmarks,
                pop.len(),
                pop.dim()
            );
        }
    }
    let shapes = match &pop {
        Population::Curves(shapes) => shapes,
        Population::Surfaces(shapes) => return run_surfaces(&args, shapes),
        Population::Points(_) => {
            bail!("optimize needs curves or surfaces: fit the points first with `splinessm fit`")
        }
    };
    let curves: Vec<BSplineCurve> = shapes.iter().map(|s| s.curve.clone()).collect();
    if shapes.iter().any(|s| s.reparam.is_some()) {
        eprintln!("note: the shapes' reparameterizations in the file are replaced; the optimization starts from the identity");
    }
    let p = curves.iter().map(BSplineCurve::degree).max().unwrap_or(1);
    let options = options_of(&args, p, false);
    let result = with_progress(&args, |progress| {
        optimize_curves(curves.clone(), &options, progress)
    })?;
    let stage = StagedDir::new(&args.dir)?;
    let optimized = Population::Curves(
        shapes
            .iter()
            .zip(&result.reparams)
            .map(|(s, r)| CurveShape::new(s.name.clone(), s.curve.clone(), Some(r.clone())))
            .collect::<Result<_, _>>()?,
    );
    let n = args.landmarks;
    let identity: Vec<CurveReparam> = vec![CurveReparam::identity(1, 2)?; curves.len()];
    let before = landmarks_of(&curves, &identity, n);
    let after = landmarks_of(&curves, &result.reparams, n);
    write_common(
        &args,
        stage.path(),
        &options,
        &result,
        &optimized,
        shapes.iter().map(|s| s.name.clone()),
        (&before, &after),
        None,
        Sizes {
            degree: json!(args.reparam_degree),
            coefficients: json!(args.reparam_coefficients),
            landmarks: json!(n),
        },
    )?;
    plots(stage.path(), &result, &curves, &before, &after)?;
    stage.commit()?;
    print_summary(&args, &result, "landmarks.svg, landmarks-initial.svg")?;
    Ok(())
}

fn plots(
    dir: &Path,
    result: &splinessm_mdl::CurveOptimization,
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

/// Most landmarks per direction on a surface (`N x N` per shape).
const MAX_SURFACE_LANDMARKS: usize = 64;

/// The surface branch: interior coefficients of `nb x nb` reparameterizations, every iterate
/// certified bijective (eq. 34); landmarks are `N x N` grids.
fn run_surfaces(args: &Args, shapes: &[SurfaceShape]) -> Result<()> {
    if args.landmarks > MAX_SURFACE_LANDMARKS {
        bail!(
            "--landmarks {}: surfaces take at most {MAX_SURFACE_LANDMARKS} (an N x N grid of landmarks per surface)",
            args.landmarks
        );
    }
    let surfaces: Vec<BSplineSurface> = shapes.iter().map(|s| s.surface.clone()).collect();
    let p = surfaces
        .iter()
        .map(|s| s.degree().0.max(s.degree().1))
        .max()
        .unwrap_or(1);
    let options = options_of(args, p, true);
    let result = with_progress(args, |progress| {
        optimize_surfaces(surfaces.clone(), &options, progress)
    })?;
    let stage = StagedDir::new(&args.dir)?;
    let optimized = Population::Surfaces(
        shapes
            .iter()
            .zip(&result.reparams)
            .map(|(s, r)| SurfaceShape::new(s.name.clone(), s.surface.clone(), Some(r.clone())))
            .collect::<Result<_, _>>()?,
    );
    let n = args.landmarks;
    let grid = |r: &SurfaceReparam, s: &BSplineSurface| -> Vec<Vec<f64>> {
        let t = |j: usize| (j as f64 + 0.5) / n as f64;
        (0..n)
            .flat_map(|a| (0..n).map(move |b| (t(a), t(b))))
            .map(|(u, v)| {
                let [x, y] = r.eval(u, v);
                s.point(x, y)
            })
            .collect()
    };
    let identity = &result.reparams[0];
    let before: Vec<Vec<Vec<f64>>> = surfaces.iter().map(|s| grid(identity, s)).collect();
    let after: Vec<Vec<Vec<f64>>> = surfaces
        .iter()
        .zip(&result.reparams)
        .map(|(s, r)| grid(r, s))
        .collect();
    let (d, nb) = (args.reparam_degree, args.reparam_coefficients);
    write_common(
        args,
        stage.path(),
        &options,
        &result,
        &optimized,
        shapes.iter().map(|s| s.name.clone()),
        (&before, &after),
        Some((n, n)),
        Sizes {
            degree: json!([d, d]),
            coefficients: json!([nb, nb]),
            landmarks: json!([n, n]),
        },
    )?;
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
        &stage.path().join("reparams.svg"),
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
        &stage.path().join("landmarks.svg"),
        "Landmarks at the optimized correspondence (x-y, shapes 1-4)",
        &[],
        Some(&marks),
    )?;
    stage.commit()?;
    print_summary(args, &result, "landmarks.svg")?;
    Ok(())
}

fn write_history(out: &crate::output::Output, history: &[splinessm_mdl::Record]) -> Result<()> {
    out.write_with(|w: &mut dyn Write| {
        writeln!(w, "iteration,description_length,gradient_norm,seconds")?;
        for r in history {
            writeln!(
                w,
                "{},{},{},{}",
                r.iteration, r.value, r.gradient_norm, r.seconds
            )?;
        }
        Ok(())
    })
}

/// Writes `report.json`.
#[allow(clippy::too_many_arguments)]
fn write_report<R>(
    args: &Args,
    dir: &Path,
    options: &CurveOptions,
    o: &Optimization<R>,
    sizes: Sizes,
    weighting: &str,
    before: &Quality,
    after: &Quality,
) -> Result<()> {
    let report = json!({
        "population": args.population.display().to_string(),
        "n_shapes": o.reparams.len(),
        "formulation": if options.formulation == Formulation::I { "I" } else { "II" },
        "method": match options.integration { Integration::Gauss(_) => "gauss", Integration::Midpoint(_) => "midpoint" },
        "points": match options.integration { Integration::Gauss(k) | Integration::Midpoint(k) => k },
        "reparam_degree": sizes.degree,
        "reparam_coefficients": sizes.coefficients,
        "lambda_cut": o.lambda_cut,
        "initial_description_length": o.initial.description_length,
        "final_description_length": o.last.description_length,
        "iterations": o.history.len().saturating_sub(1),
        "termination": o.termination.describe(),
        "wall_seconds": o.seconds,
        "eigenvalues_before": o.initial.eigenvalues,
        "eigenvalues_after": o.last.eigenvalues,
        "landmarks": sizes.landmarks,
        "quality_weighting": weighting,
        "compactness": {"before": before.compactness, "after": after.compactness},
        "generalization": {"before": before.generalization, "after": after.generalization},
        "specificity": {"before": before.specificity, "after": after.specificity},
    });
    OutputArgs::to(dir.join("report.json"), true)
        .open()?
        .write_with(|w: &mut dyn Write| {
            serde_json::to_writer_pretty(&mut *w, &report)?;
            writeln!(w)?;
            Ok(())
        })
}

/// The two lines printed at the end; `plots` names the landmark plots written.
fn print_summary<R>(args: &Args, o: &Optimization<R>, plots: &str) -> Result<()> {
    let mut out = std::io::stdout();
    writeln!(
        out,
        "description length {:.6} -> {:.6} in {} iterations ({}), {:.2} s",
        o.initial.description_length,
        o.last.description_length,
        o.history.len().saturating_sub(1),
        o.termination.describe(),
        o.seconds
    )?;
    writeln!(out, "results in {}/ (optimized.json, history.csv, landmarks.json, report.json, dl.svg, reparams.svg, quality.svg, {plots})", args.dir.display())?;
    Ok(())
}
