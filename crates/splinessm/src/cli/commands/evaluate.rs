//! `splinessm evaluate`: the quality of the shape model of a population (Davies et al.,
//! IEEE TMI 2002): compactness, generalization (leave one out) and specificity (seeded
//! random shapes), each for `M = 1 .. nS - 1` modes with its standard error, on landmarks
//! (see `splinessm_covariance::quality` and docs/quality.md).
//!
//! * points: the population's own landmarks;
//! * curves: `N` landmarks per curve at `u_j = (j + 1/2) / N`, through each shape's
//!   reparameterization (`S_i(R_i(u_j))`);
//! * surfaces: an `N x N` grid of them per surface.
//!
//! `--plot FILE.svg` draws the three measures against the number of modes.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::sync::Mutex;

use anyhow::{bail, Context, Result};
use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;
use splinessm::{
    evaluate_with_progress, EvaluateOptions, Format, Measure, Population, QualityOptions,
    Weighting, DEFAULT_SAMPLES, DEFAULT_SEED,
};

use crate::convert::ThreadsArgs;
use crate::input::{self, LayoutArgs};
use crate::output::{distinct_outputs, format_of, OutputArgs, Staged};

/// Arguments of `splinessm evaluate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Population file (curves, surfaces or points).
    #[arg(value_name = "POP.json")]
    population: PathBuf,
    #[command(flatten)]
    layout: LayoutArgs,
    /// N: landmarks per curve, or an N x N grid per surface, at the mid-points
    /// u_j = (j + 1/2)/N through each shape's reparameterization (default 64). Not for
    /// a points population, whose own landmarks are used.
    #[arg(long, value_name = "N")]
    landmarks: Option<usize>,
    /// K: random shapes drawn from the model for the specificity.
    #[arg(long, value_name = "K", default_value_t = DEFAULT_SAMPLES)]
    samples: usize,
    /// Seed of the random shapes (ChaCha8): the same seed gives the same numbers.
    #[arg(long, value_name = "S", default_value_t = DEFAULT_SEED)]
    seed: u64,
    /// Weight of each landmark in the distances: uniform 1/nP (the plain discrete
    /// covariance, eq. 7a), or arclength around each landmark of the mean shape (eq. 29;
    /// area, eq. 30, for surfaces), as formulation II.
    #[arg(long, value_enum, default_value_t = WeightsArg::Uniform)]
    weights: WeightsArg,
    /// Evaluate M = 1 .. min(nS - 1, this) modes (default: all nS - 1).
    #[arg(long, value_name = "M")]
    modes: Option<usize>,
    /// Print one JSON object (population, kind, n_shapes, dim, landmarks, grid, weights,
    /// samples, seed, compactness, generalization, specificity) instead of a table.
    #[arg(long)]
    json: bool,
    /// Align the continuous shapes first (Procrustes to their mean: translation and
    /// rotation; reparameterized shapes S_i(R_i) through their samples on an exact rule; closed outlines with their start points and one orientation).
    #[arg(long)]
    align: bool,
    /// With --align, also scale the shapes (the mean is kept at size 1).
    #[arg(long, requires = "align")]
    scale: bool,
    #[command(flatten)]
    outlines: crate::convert::OutlineArgs,
    /// Also draw the three measures against the number of modes as an SVG here.
    #[arg(long, value_name = "QUALITY.svg")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    threads: ThreadsArgs,
    #[command(flatten)]
    output: OutputArgs,
}

/// `--weights`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum WeightsArg {
    /// 1/nP: distances are mean squared landmark distances.
    Uniform,
    /// Arc length (curves, eq. 29) or area (surfaces, eq. 30) around each landmark of the
    /// mean shape, normalized.
    Arclength,
}

impl WeightsArg {
    fn weighting(self) -> Weighting {
        match self {
            WeightsArg::Uniform => Weighting::Uniform,
            WeightsArg::Arclength => Weighting::ArcLength,
        }
    }
}

/// A projected leave-one-out time (seconds) beyond which a warning says how long it takes.
const WARN_AFTER: f64 = 120.0;

/// Seconds between two log lines when standard error is not a terminal.
const LOG_EVERY: f64 = 5.0;

/// The progress of the leave-one-out models: a bar with an ETA on a terminal, a line every
/// [`LOG_EVERY`] seconds elsewhere, and one warning, from the rate of the first models,
/// when the whole would take more than [`WARN_AFTER`] seconds.
struct LeaveOneOut {
    start: std::time::Instant,
    bar: Option<ProgressBar>,
    state: Mutex<(f64, bool)>,
}

impl LeaveOneOut {
    fn new() -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = ProgressBar::new(0);
            b.set_style(
                ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:30}] {pos}/{len} leave-one-out models (ETA {eta})",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            b
        });
        Self {
            start: std::time::Instant::now(),
            bar,
            state: Mutex::new((0.0, false)),
        }
    }

    fn update(&self, done: usize, total: usize) {
        let t = self.start.elapsed().as_secs_f64();
        if let Some(bar) = &self.bar {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        }
        let Ok(mut state) = self.state.lock() else {
            return;
        };
        let (last_log, warned) = &mut *state;
        // The rate is read after a few models (or a few seconds), not the first alone.
        if !*warned && (done >= 4.min(total) || t > 2.0) {
            *warned = true;
            let projected = t * total as f64 / done as f64;
            if projected > WARN_AFTER {
                let message = format!(
                    "warning: the generalization fits {total} leave-one-out models, about {} in all at this rate (fewer shapes, fewer --landmarks or more --threads shorten it)",
                    duration(projected)
                );
                match &self.bar {
                    Some(bar) => bar.println(message),
                    None => eprintln!("{message}"),
                }
            }
        }
        if self.bar.is_none() && t - *last_log >= LOG_EVERY && done < total {
            *last_log = t;
            eprintln!("evaluate: {done}/{total} leave-one-out models, {t:.0} s");
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// Seconds as the user reads them: seconds, minutes or hours.
fn duration(seconds: f64) -> String {
    if seconds < 120.0 {
        format!("{seconds:.0} s")
    } else if seconds < 7200.0 {
        format!("{:.0} min", seconds / 60.0)
    } else {
        format!("{:.1} h", seconds / 3600.0)
    }
}

/// Runs `splinessm evaluate`.
pub fn run(args: Args) -> Result<()> {
    args.threads.apply()?;
    distinct_outputs(&[("-o", args.output.path()), ("--plot", args.plot.as_deref())])?;
    // -o writes the table (.txt) or the JSON object (.json), by its extension.
    let default = if args.json { Format::Json } else { Format::Txt };
    let format = format_of(args.output.path(), &[Format::Txt, Format::Json], default)?;
    if args.json && format != Format::Json {
        bail!("--json writes JSON, but -o names a {format} file (name it .json)");
    }
    let json = format == Format::Json;
    let output = args.output.open()?;
    let plot = match &args.plot {
        Some(p) if p.as_os_str() == "-" => {
            bail!("--plot needs a file name (the SVG is not written to standard output)")
        }
        // Checked like every output, before any work: an existing file needs --force.
        Some(p) => Some(OutputArgs::to(p.clone(), args.output.force()).open()?),
        None => None,
    };
    let pop = input::load_population(&args.population, &args.layout)?;
    if let (Some(n), false) = (args.landmarks, matches!(pop, Population::Points(_))) {
        if n == 0 {
            bail!("--landmarks must be at least 1");
        }
        crate::convert::check_landmarks(n, &pop)?;
    }
    let options = EvaluateOptions {
        landmarks: args.landmarks,
        weighting: args.weights.weighting(),
        quality: QualityOptions {
            samples: args.samples,
            seed: args.seed,
            max_modes: args.modes,
        },
        align: args
            .align
            .then_some(args.outlines.apply(splinessm::AlignOptions {
                scale: args.scale,
                ..splinessm::AlignOptions::default()
            })),
    };
    let watch = LeaveOneOut::new();
    let q = evaluate_with_progress(&pop, &options, &|done, total| watch.update(done, total));
    watch.finish();
    let q = q?;
    // Both files are staged and moved into place together: a failure leaves neither.
    let mut staged = Staged::new();
    staged.write(&output, |out: &mut dyn Write| {
        if json {
            let mut value = serde_json::to_value(&q)?;
            value["population"] = json!(args.population.display().to_string());
            serde_json::to_writer(&mut *out, &value)?;
            writeln!(out)?;
            return Ok(());
        }
        let kind = match pop {
            Population::Curves(_) => "curves",
            Population::Closed(_) => "closed curves",
            Population::Surfaces(_) => "surfaces",
            Population::Points(_) => "point sets",
        };
        writeln!(
            out,
            "population   {} ({} {kind}, dimension {})",
            args.population.display(),
            q.n_shapes,
            q.dim
        )?;
        let landmarks = match (&pop, q.grid) {
            (Population::Points(_), _) => {
                format!("{} per shape (the population's own)", q.landmarks)
            }
            (_, Some([n, _])) => format!(
                "{n} x {n} per surface at (u_i, v_j), u_j = (j + 1/2)/{n}, through each \
                 shape's reparameterization"
            ),
            _ => format!(
                "{n} per curve at u_j = (j + 1/2)/{n}, through each shape's reparameterization",
                n = q.landmarks
            ),
        };
        writeln!(out, "landmarks    {landmarks}")?;
        let weights = match args.weights {
            WeightsArg::Uniform => "uniform 1/nP",
            WeightsArg::Arclength if q.grid.is_some() => {
                "area around each landmark of the mean (eq. 30)"
            }
            WeightsArg::Arclength => "arc length around each landmark of the mean (eq. 29)",
        };
        writeln!(out, "distances    weighted mean squared, weights {weights}")?;
        writeln!(
            out,
            "specificity  {} random shapes, seed {}",
            args.samples, args.seed
        )?;
        writeln!(
            out,
            "modes  {:<27} {:<27} specificity S(M)",
            "compactness C(M)", "generalization G(M)"
        )?;
        for ((c, g), s) in q
            .compactness
            .iter()
            .zip(&q.generalization)
            .zip(&q.specificity)
        {
            let row = format!("{:>5}  {} {} {}", c.modes, cell(c), cell(g), cell(s));
            writeln!(out, "{}", row.trim_end())?;
        }
        Ok(())
    })?;
    // The plot after the table or JSON: it is their companion.
    if let Some(plot) = &plot {
        let path = &staged.file(plot)?;
        let name = args.population.file_name().map_or_else(
            || args.population.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        splinessm::quality_figure(
            path,
            &format!("quality of the model of {name} ({} shapes)", q.n_shapes),
            &[("model", &q.quality())],
        )
        .context("writing the quality plot")?;
    }
    staged.commit()
}

/// `value ± std_error`, 27 characters.
fn cell(m: &Measure) -> String {
    format!("{:<27}", format!("{:.6e} ± {:.2e}", m.value, m.std_error))
}
