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
use std::path::Path;
use std::path::PathBuf;

use anyhow::{bail, Result};
use indicatif::{ProgressBar, ProgressStyle};
use splinessm::{
    optimize, Formulation, OptimizeMethod, OptimizeOptions, Optimized, Outcome, PointShape,
    Population, Record,
};
use splinessm_geometry::BSplineCurve;
use splinessm_io::write_population_to;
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
    /// The defaults for `population`, writing into `dir` (the demo's optimization step);
    /// files of an earlier run are replaced only when `force`.
    pub fn defaults(population: PathBuf, dir: PathBuf, force: bool) -> Self {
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
            force,
            quiet: false,
            threads: ThreadsArgs::default(),
        }
    }
}

impl Args {
    /// The library's options from the flags.
    fn options(&self) -> OptimizeOptions {
        OptimizeOptions {
            formulation: match self.formulation {
                FormulationArg::I => Formulation::I,
                FormulationArg::II => Formulation::II,
            },
            method: self.method.map(|m| match m {
                OptMethod::Gauss => OptimizeMethod::Gauss,
                OptMethod::Midpoint => OptimizeMethod::Midpoint,
            }),
            points: self.points,
            landmarks: self.landmarks,
            reparam_coefficients: self.reparam_coefficients,
            reparam_degree: self.reparam_degree,
            lambda_cut: self.lambda_cut,
            max_iterations: self.max_iterations,
        }
    }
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
    let pop = input::load(&args.population)?;
    if args.landmarks < 2 {
        bail!("--landmarks must be at least 2");
    }
    if matches!(pop, Population::Curves(_)) {
        crate::convert::check_landmarks(args.landmarks, &pop)?;
    }
    let reparameterized = match &pop {
        Population::Curves(s) => s.iter().any(|s| s.reparam.is_some()),
        Population::Surfaces(s) => s.iter().any(|s| s.reparam.is_some()),
        Population::Points(_) => false,
    };
    if reparameterized {
        eprintln!("note: the shapes' reparameterizations in the file are replaced; the optimization starts from the identity");
    }
    // Locked from here: a second run into the folder is refused before it does any work.
    let stage = StagedDir::new(&args.dir, args.force)?;
    let options = args.options();
    let bar = progress_bar(&args);
    let result = optimize(&pop, &options, &mut |r: &Record| {
        bar.set_position(r.iteration as u64);
        bar.set_message(format!("DL {:.6}  |grad| {:.2e}", r.value, r.gradient_norm));
    });
    bar.finish_and_clear();
    let mut result = result?;
    result.report.population = args.population.display().to_string();
    write_common(stage.path(), &result)?;
    let landmark_plots = match (&pop, &result.outcome) {
        (Population::Curves(shapes), Outcome::Curves(o)) => {
            let curves: Vec<BSplineCurve> = shapes.iter().map(|s| s.curve.clone()).collect();
            plots(
                stage.path(),
                o,
                &curves,
                &result.landmarks_before,
                &result.landmarks_after,
            )?;
            "landmarks.svg, landmarks-initial.svg"
        }
        (Population::Surfaces(shapes), Outcome::Surfaces(o)) => {
            let surfaces: Vec<_> = shapes.iter().map(|s| s.surface.clone()).collect();
            surface_plots(stage.path(), o, &surfaces, &result.landmarks_after)?;
            "landmarks.svg"
        }
        _ => unreachable!("the outcome is of the population's kind"),
    };
    drop(stage.commit()?);
    print_summary(&args, &result, landmark_plots)?;
    Ok(())
}

/// The files written alike for curves and surfaces: `optimized.json`, `history.csv`,
/// `landmarks.json` (the landmarks after, with the shapes' names; `grid` for surfaces),
/// `report.json`, `dl.svg` (Fig. 13b) and `quality.svg`.
fn write_common(dir: &Path, result: &Optimized) -> Result<()> {
    let file = |name: &str| OutputArgs::to(dir.join(name), true);
    file("optimized.json")
        .open()?
        .write_with(|w: &mut dyn Write| Ok(write_population_to(w, &result.population)?))?;
    write_history(&file("history.csv").open()?, &result.history)?;
    let landmarks = Population::Points(
        splinessm::names(&result.population)
            .into_iter()
            .zip(&result.landmarks_after)
            .map(|(name, pts)| PointShape {
                name,
                points: pts.clone(),
                grid: result.grid,
            })
            .collect(),
    );
    file("landmarks.json")
        .open()?
        .write_with(|w: &mut dyn Write| Ok(write_population_to(w, &landmarks)?))?;
    let report = serde_json::to_value(&result.report)?;
    file("report.json")
        .open()?
        .write_with(|w: &mut dyn Write| {
            serde_json::to_writer_pretty(&mut *w, &report)?;
            writeln!(w)?;
            Ok(())
        })?;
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
            ("initial correspondence", &result.quality.before),
            ("optimized", &result.quality.after),
        ],
    )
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

/// The surface plots: the parameter grids of the `R_i` (Fig. 15(d-e)) and the landmarks.
fn surface_plots(
    dir: &Path,
    result: &splinessm::SurfaceOptimization,
    surfaces: &[splinessm_geometry::BSplineSurface],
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

/// The two lines printed at the end; `plots` names the landmark plots written.
fn print_summary(args: &Args, o: &Optimized, plots: &str) -> Result<()> {
    let r = &o.report;
    let mut out = std::io::stdout();
    writeln!(
        out,
        "description length {:.6} -> {:.6} in {} iterations ({}), {:.2} s",
        r.initial_description_length,
        r.final_description_length,
        r.iterations,
        r.termination,
        r.wall_seconds
    )?;
    writeln!(out, "results in {}/ (optimized.json, history.csv, landmarks.json, report.json, dl.svg, reparams.svg, quality.svg, {plots})", args.dir.display())?;
    Ok(())
}
