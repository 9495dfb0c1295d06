//! `splinessm optimize`: correspondence optimization by minimum description length (Sec. 5
//! of the paper, eq. 47): every shape but the first gets a B-spline reparameterization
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
//!   `quality.svg` (the three measures against the number of modes, before and after);
//! * with `--mesh vtk|vtp|ply`, `landmarks.EXT` and `optimized.EXT` for a 3-D viewer.
//!
//! `--warm-start` continues from the reparameterizations in the file, `--max-seconds`
//! stops cleanly with the best result so far, and `--align` interleaves Procrustes
//! alignment of the shapes `S_i(R_i)` with the optimization (docs/optimization.md).

use std::io::{IsTerminal, Write};
use std::path::PathBuf;

use anyhow::{bail, Result};
use indicatif::{ProgressBar, ProgressStyle};
use splinessm::progress::Convergence;
use splinessm::{
    optimize, FigureStyle, Formulation, OptimizeMethod, OptimizeOptions, Optimized, Population,
    Record,
};

use crate::convert::{FormulationArg, ThreadsArgs};
use crate::input;
use crate::output::{check_dir, StagedDir};

/// `--method` of the optimization.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum OptMethod {
    /// Gauss-Legendre on the spans of the reparameterized shapes (eq. 45).
    Gauss,
    /// N landmarks at the mid-points (eq. 26, 28), as in the paper's Sec. 6.4.
    Midpoint,
}

/// `--search` of the optimization.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SearchArg {
    /// One BFGS run.
    Local,
    /// Runs from the identity and from the elastic registration onto the central shape (for
    /// small populations also from the tangent registrations, a random warp and after
    /// continuations, and where those end more than 1 % apart a second round of more starts
    /// and schedules and a third of random hops from the lowest run), the lowest
    /// description length kept.
    Elastic,
    /// Several starts and two lambda_cut schedules, the lowest description length kept.
    Global,
}

/// `--mesh`: a 3-D format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MeshArg {
    /// Legacy VTK polydata.
    Vtk,
    /// VTK XML polydata.
    Vtp,
    /// PLY.
    Ply,
}

impl From<MeshArg> for splinessm::Format {
    fn from(m: MeshArg) -> Self {
        match m {
            MeshArg::Vtk => splinessm::Format::Vtk,
            MeshArg::Vtp => splinessm::Format::Vtp,
            MeshArg::Ply => splinessm::Format::Ply,
        }
    }
}

/// Arguments of `splinessm optimize`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Population file of curves or surfaces.
    #[arg(value_name = "POP.json")]
    population: PathBuf,
    /// Formulation of the covariance (II, eq. 12, resists the collapse of landmarks).
    #[arg(long, value_enum, default_value = "II")]
    formulation: FormulationArg,
    /// How the covariance's integral is evaluated: gauss (on the union of the shapes'
    /// inverse-mapped knots, eq. 45) or midpoint (the landmarks of --landmarks, as the
    /// paper's Sec. 6.4). Default: for curves mid-point landmarks scaled to the knots, 6
    /// per span of the finest shape (at least --landmarks, at most 1024); for surfaces the
    /// N x N landmarks of --landmarks.
    #[arg(long, value_enum)]
    method: Option<OptMethod>,
    /// Gauss points per span (default p d + 1, exact for formulation I by Table 2); given
    /// without --method, it asks for gauss.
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
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    lambda_cut: Option<f64>,
    /// Most iterations.
    #[arg(long, default_value_t = 3000, value_name = "K")]
    max_iterations: usize,
    /// Continue from the reparameterizations the shapes already have (an earlier run's
    /// optimized.json, on the same --reparam-degree and --reparam-coefficients) instead of
    /// the identity.
    #[arg(long)]
    warm_start: bool,
    /// Stop cleanly between two iterations after this many seconds, with the best result
    /// so far (the summary and report.json say so).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    max_seconds: Option<f64>,
    /// How the minimum is searched for: elastic (open curves from the identity: runs in
    /// parallel from the identity and from the elastic registration by square-root
    /// velocity onto the central shape, and where shapes x landmarks x dimension is at most
    /// 4096 also from the tangent registrations onto the central and the first shape, from a
    /// seeded random warp, and from both registrations onto the central shape after a
    /// continuation from 100 lambda_cut; where these end more than 1 % apart, a second
    /// round from the same starts, 5 more random warps and the two-piece fits of both
    /// registrations onto the central shape, each at lambda_cut and after continuations
    /// from 10, 100 and 1000 lambda_cut, by L-BFGS (the identity, the registrations and
    /// the fits also by BFGS; a fit's run kept where the finer rule below confirms it), then 12 batches of 4 random perturbations of the
    /// lowest run so far, each at lambda_cut by BFGS and L-BFGS, a hop kept where a rule of
    /// 16 times the landmarks confirms it (up to 169 runs in all); the lowest
    /// description length kept; one run elsewhere), local (one BFGS run from the identity
    /// or the warm start) or global
    /// (open curves: runs from the identity, both elastic registrations onto the central shape,
    /// the tangent registration onto the first shape and --restarts random warps, each at
    /// lambda_cut and after a continuation from 100 lambda_cut, the lowest description
    /// length kept; about ten to fifteen times the work of one run).
    #[arg(long, value_enum, default_value = "elastic")]
    search: SearchArg,
    /// Seeded random starts of --search global, besides the identity and the elastic
    /// ones.
    #[arg(long, default_value_t = 2, value_name = "K")]
    restarts: usize,
    /// Align the shapes S_i(R_i) (Procrustes to their mean, from their samples on an exact
    /// rule; closed outlines first started at their best points) before the optimization
    /// and again every 25 iterations as the R_i change; the shapes in optimized.json are
    /// the aligned ones.
    #[arg(long)]
    align: bool,
    /// With --align, also scale the shapes (the mean is kept at size 1).
    #[arg(long, requires = "align")]
    scale: bool,
    #[command(flatten)]
    outlines: crate::convert::OutlineArgs,
    /// Output folder (created; refused if not empty, unless --force).
    #[arg(short = 'o', long = "output", value_name = "DIR")]
    dir: PathBuf,
    /// Replace the files of an earlier run in DIR.
    #[arg(long)]
    force: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Also write landmarks.EXT (each landmark carrying its index and shape, for a viewer
    /// to colour the correspondence) and optimized.EXT (the optimized shapes sampled) in
    /// this 3-D format.
    #[arg(long, value_enum, value_name = "FORMAT")]
    mesh: Option<MeshArg>,
    /// In the 2-D figures, draw y growing downwards (image coordinates).
    #[arg(long)]
    flip_y: bool,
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
            warm_start: false,
            max_seconds: None,
            search: SearchArg::Elastic,
            restarts: 2,
            align: false,
            scale: false,
            outlines: crate::convert::OutlineArgs::default(),
            dir,
            force,
            quiet: false,
            mesh: None,
            flip_y: false,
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
            warm_start: self.warm_start,
            max_seconds: self.max_seconds,
            align: self
                .align
                .then_some(self.outlines.apply(splinessm::AlignOptions {
                    scale: self.scale,
                    ..splinessm::AlignOptions::default()
                })),
            orientation: self.outlines.orientation.orientation(),
            search: match self.search {
                SearchArg::Local => splinessm::Search::Local,
                SearchArg::Elastic => splinessm::Search::Elastic,
                SearchArg::Global => splinessm::Search::Global {
                    restarts: self.restarts,
                },
            },
        }
    }
}

/// Seconds between two log lines when standard error is not a terminal.
const LOG_EVERY: f64 = 5.0;

/// What the run shows while it works: on a terminal a bar whose length follows the
/// estimate of the iterations left ([`Convergence`]), so that its ETA follows convergence;
/// elsewhere (a log file) a line every [`LOG_EVERY`] seconds, the first after as many;
/// nothing with `--quiet`.
struct Progress {
    bar: Option<ProgressBar>,
    log: bool,
    convergence: Convergence,
    max_iterations: usize,
    last_log: Option<f64>,
}

impl Progress {
    fn new(args: &Args) -> Self {
        let terminal = std::io::stderr().is_terminal();
        let bar = (!args.quiet && terminal).then(|| {
            let b = ProgressBar::new(args.max_iterations as u64);
            b.set_style(
                ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:30}] {pos}/{len} iterations (ETA {eta})  {msg}",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            b
        });
        Self {
            bar,
            log: !args.quiet && !terminal,
            convergence: Convergence::for_run(args.max_iterations),
            max_iterations: args.max_iterations,
            last_log: Some(0.0),
        }
    }

    /// The iterations the run is expected to take, by the estimate (the limit without one).
    fn expected(&self, iteration: usize) -> usize {
        self.convergence
            .remaining()
            .map_or(self.max_iterations, |left| iteration + left.max(1))
    }

    fn update(&mut self, r: &Record) {
        self.convergence.push(r);
        if let Some(bar) = &self.bar {
            bar.set_length(self.expected(r.iteration) as u64);
            bar.set_position(r.iteration as u64);
            bar.set_message(format!("DL {:.6}  |grad| {:.2e}", r.value, r.gradient_norm));
        }
        if self.log && self.last_log.is_none_or(|t| r.seconds - t >= LOG_EVERY) {
            self.last_log = Some(r.seconds);
            let left = match self.convergence.remaining() {
                Some(k) => format!(", about {k} iterations left"),
                None => String::new(),
            };
            eprintln!(
                "optimize: iteration {}, description length {:.6}, |grad| {:.2e}, {:.1} s{left}",
                r.iteration, r.value, r.gradient_norm, r.seconds
            );
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    args.threads.apply()?;
    check_dir(&args.dir, args.force, "-o")?;
    let pop = input::load_shapes(&args.population)?;
    if args.landmarks < 2 {
        bail!("--landmarks must be at least 2");
    }
    if matches!(pop, Population::Curves(_)) {
        crate::convert::check_landmarks(args.landmarks, &pop)?;
    }
    let reparameterized = match &pop {
        Population::Curves(s) => s.iter().any(|s| s.reparam.is_some()),
        Population::Closed(s) => s.iter().any(|s| s.reparam.is_some()),
        Population::Surfaces(s) => s.iter().any(|s| s.reparam.is_some()),
        Population::Points(_) => false,
    };
    if reparameterized && !args.warm_start {
        eprintln!("note: the shapes' reparameterizations in the file are replaced; the optimization starts from the identity (--warm-start continues from them)");
    }
    if let Some(t) = args.max_seconds {
        if !(t >= 0.0 && t.is_finite()) {
            bail!("--max-seconds must be a number of seconds of at least 0, got {t}");
        }
    }
    // Locked from here: a second run into the folder is refused before it does any work.
    let stage = StagedDir::new(&args.dir, args.force)?;
    let options = args.options();
    let mut progress = Progress::new(&args);
    let result = optimize(&pop, &options, &mut |r: &Record| progress.update(r));
    progress.finish();
    let mut result = result?;
    for note in &result.report.notes {
        eprintln!("note: {note}");
    }
    result.report.population = Some(args.population.display().to_string());
    result.write_files(stage.path())?;
    let meshes = match args.mesh {
        Some(format) => result.write_meshes(stage.path(), format.into())?.join(", ") + ", ",
        None => String::new(),
    };
    let style = FigureStyle {
        flip_y: args.flip_y,
    };
    let landmark_plots = splinessm::optimization_figures(stage.path(), &pop, &result, &style)?;
    drop(stage.commit()?);
    print_summary(&args, &result, &meshes, landmark_plots)?;
    Ok(())
}

/// The numbers of modes at which the summary compares the quality before and after.
const QUALITY_TABLE_MODES: [usize; 3] = [1, 3, 5];

/// The lines printed at the end; `meshes` and `plots` name the 3-D files and the
/// landmark plots written.
fn print_summary(args: &Args, o: &Optimized, meshes: &str, plots: &str) -> Result<()> {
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
    writeln!(out, "rule: {}", r.rule)?;
    if let Some(note) = o.history_note() {
        writeln!(out, "history: {note}")?;
    }
    if let Some(w) = &r.search_winner {
        let of = r
            .search_runs
            .map_or(String::new(), |n| format!(" (of {n} runs)"));
        writeln!(
            out,
            "search: the lowest description length came from {w}{of}"
        )?;
    }
    if let Some(a) = &r.alignment {
        writeln!(
            out,
            "aligned {} times (every {} iterations{}), the last alignment moved the shapes by {:.1e} of their size",
            a.rounds,
            a.iterations_per_round,
            if a.scale { ", with scale" } else { "" },
            a.motions.last().copied().unwrap_or(0.0)
        )?;
    }
    if r.warm_start {
        writeln!(
            out,
            "continued from the population's reparameterizations (warm start)"
        )?;
    }
    write!(out, "{}", r.quality_table(&QUALITY_TABLE_MODES))?;
    writeln!(out, "results in {}/ (optimized.json, history.csv, landmarks.json, report.json, {meshes}dl.svg, reparams.svg, quality.svg, {plots})", args.dir.display())?;
    Ok(())
}
