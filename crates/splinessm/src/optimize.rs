//! Correspondence optimization by minimum description length (Sec. 5 of the paper,
//! eq. 47), with its defaults, landmarks and report.
//!
//! Every shape but the first gets a B-spline reparameterization `R_i` (eq. 31-34) chosen to
//! minimize the description length of the covariance of the shapes `S_i(R_i(u))`.

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use splinessm_covariance::Formulation;
use splinessm_geometry::number::Shown;
use splinessm_geometry::{
    BSplineCurve, BSplineSurface, ClosedCurve, ClosedReparam, CurveReparam, SurfaceReparam,
};
use splinessm_mdl::{
    optimize_closed_from, optimize_curves_from, optimize_surfaces_from, CurveOptions, Memory,
    Stopping,
};
pub use splinessm_mdl::{
    ClosedOptimization, CurveOptimization, Integration, Record, Search, SurfaceOptimization,
    Termination,
};

use crate::align::{AlignOptions, Reference, Similarity};
use crate::error::{Error, Result};
use crate::evaluate::{quality_of, weighting_name, Quality, QualityOptions, Weighting};
use crate::population::{ClosedShape, CurveShape, PointShape, Population, SurfaceShape};
use splinessm_covariance::PointPopulation;

/// Most landmarks per direction on a surface (`N x N` per shape).
pub const MAX_SURFACE_LANDMARKS: usize = 64;

/// How the covariance's integral is evaluated during the optimization.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OptimizeMethod {
    /// Gauss-Legendre on the spans of the reparameterized shapes (eq. 45).
    Gauss,
    /// The landmarks at the mid-points (eq. 26, 28), as in the paper's Sec. 6.4.
    Midpoint,
}

/// Options of [`optimize`], with the library's defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimizeOptions {
    /// The formulation (default II, eq. 12, which resists the collapse of landmarks).
    pub formulation: Formulation,
    /// The rule; `None` for mid-point landmarks scaled to the knots on curves
    /// ([`default_rule_landmarks`]), `landmarks x landmarks` on surfaces (Gauss when
    /// `points` is given).
    pub method: Option<OptimizeMethod>,
    /// Gauss points per span; `None` for `p d + 1` (exact for formulation I, Table 2). A
    /// count without a `method` means Gauss.
    pub points: Option<usize>,
    /// Landmarks per shape: the mid-point rule's `nP` and the landmarks reported (an
    /// `N x N` grid for surfaces, `N` at most [`MAX_SURFACE_LANDMARKS`]). Default 64.
    pub landmarks: usize,
    /// Coefficients `nb` of each reparameterization (per direction for surfaces). Default
    /// 16, as the paper's line-bump example.
    pub reparam_coefficients: usize,
    /// Degree `d` of the reparameterizations. Default 2.
    pub reparam_degree: usize,
    /// `lambda_cut` of eq. 47a in the shapes' units squared; `None` for
    /// `(0.002 s)^2`, `s` the RMS radius of the mean shape.
    pub lambda_cut: Option<f64>,
    /// Most iterations. Default 3000.
    pub max_iterations: usize,
    /// Continue from the reparameterizations the population already has (a warm start)
    /// instead of the identity. Each must lie on the optimizer's knots (uniform,
    /// `reparam_degree`, `reparam_coefficients`; for surfaces with the identity's
    /// boundary), as the optimizer writes them: the optimization then starts exactly (to
    /// rounding) where they are. Shapes without one start at the identity. Default false.
    pub warm_start: bool,
    /// Stop cleanly between two iterations once this many seconds have passed; the result
    /// is the best so far and the report's termination says so. Default none.
    pub max_seconds: Option<f64>,
    /// Procrustes alignment interleaved with the correspondence (as Davies and Thodberg
    /// do): the shapes `S_i(R_i)` are aligned (closed outlines first with their start
    /// points and orientation, as [`crate::align`] does), the motion
    /// is applied to `S_i`, the optimizer runs [`ALIGN_ROUND_ITERATIONS`] iterations, and
    /// the shapes are aligned again under the new `R_i`, until the optimizer converges
    /// (its value rule is applied over the rounds) or the iterations or the time run out;
    /// a last alignment under the final `R_i` follows, and the final description length is
    /// that of the shapes as returned. One `lambda_cut` serves all rounds. Default none.
    pub align: Option<AlignOptions>,
    /// How the minimum is searched for (see `splinessm_mdl::search`):
    /// [`Search::Elastic`] (the default) runs from the identity and from the elastic
    /// registration onto the central shape, in parallel, and for small populations
    /// (`splinessm_mdl::search::searches_wide`) also from the tangent registrations, a
    /// seeded random warp and after continuations, with a second round from more random
    /// warps and schedules and a third of random hops from the lowest run
    /// (`splinessm_mdl::search::HOP_BATCHES`) where those runs end more than 1 % apart
    /// (`splinessm_mdl::search::RUGGED_SPREAD`), and keeps the lowest description length
    /// (two, up to seven, or up to 169 runs);
    /// [`Search::Global`] runs from several starts and two
    /// `lambda_cut` schedules (about ten runs); [`Search::Local`] is one run. Searches of
    /// several starts apply to open curves from the identity without `align`: the default
    /// runs once elsewhere (closed curves, surfaces, warm starts, `align`), and
    /// [`Search::Global`] is refused there.
    pub search: Search,
    /// Closed planar outlines that run both ways: reversed to one orientation (the
    /// default, with a note in the report) or refused
    /// ([`splinessm_covariance::closed_start::Orientation`]); with `align`, the alignment's
    /// orientation rules. A warm start takes the curves as they are.
    pub orientation: splinessm_covariance::closed_start::Orientation,
}

/// Iterations of the optimizer between two alignments of [`OptimizeOptions::align`].
pub const ALIGN_ROUND_ITERATIONS: usize = 25;

impl Default for OptimizeOptions {
    fn default() -> Self {
        Self {
            formulation: Formulation::II,
            method: None,
            points: None,
            landmarks: 64,
            reparam_coefficients: 16,
            reparam_degree: 2,
            lambda_cut: None,
            max_iterations: 3000,
            warm_start: false,
            max_seconds: None,
            align: None,
            search: Search::Elastic,
            orientation: splinessm_covariance::closed_start::Orientation::Unify,
        }
    }
}

/// Mid-point landmarks per knot span of the finest shape in the default rule of curves.
pub const LANDMARKS_PER_SPAN: usize = 6;

/// Most landmarks the default rule of curves takes (for populations of very fine curves;
/// `--landmarks` or `--method` choose more).
pub const MAX_DEFAULT_RULE_LANDMARKS: usize = 1024;

/// The landmarks of the default rule of curves whose finest shape has `spans` knot spans:
/// [`LANDMARKS_PER_SPAN`] per span, at least `landmarks` and at most
/// [`MAX_DEFAULT_RULE_LANDMARKS`] (unless `landmarks` is more).
///
/// ```
/// // The hands fitted with 24 cubic control points have 21 spans.
/// assert_eq!(splinessm::default_rule_landmarks(21, 64), 126);
/// assert_eq!(splinessm::default_rule_landmarks(9, 64), 64);
/// ```
pub fn default_rule_landmarks(spans: usize, landmarks: usize) -> usize {
    LANDMARKS_PER_SPAN
        .saturating_mul(spans)
        .min(MAX_DEFAULT_RULE_LANDMARKS)
        .max(landmarks)
}

impl OptimizeOptions {
    /// The optimizer's options for shapes of degree `p` whose finest has `spans` knot
    /// spans (surfaces: `surfaces`). Without a method, curves take mid-point landmarks
    /// scaled to the spans ([`default_rule_landmarks`]): the correspondence of the Gauss
    /// rule on the union of the inverse-mapped knots at the cost of a fixed rule, whose
    /// samples do not grow with the number of shapes. Surfaces take `landmarks x
    /// landmarks`.
    fn curve_options(&self, p: usize, surfaces: bool, spans: usize) -> CurveOptions {
        // A Gauss count without a method asks for Gauss.
        let method = self.method.or(self.points.map(|_| OptimizeMethod::Gauss));
        let integration = match method {
            // The default is kept in 1..=64; a count given outside is refused by the
            // optimizer.
            Some(OptimizeMethod::Gauss) => Integration::Gauss(self.points.unwrap_or_else(|| {
                p.saturating_mul(self.reparam_degree)
                    .saturating_add(1)
                    .clamp(1, splinessm_geometry::quadrature::MAX_GAUSS_POINTS)
            })),
            Some(OptimizeMethod::Midpoint) => Integration::Midpoint(self.landmarks),
            None if surfaces => Integration::Midpoint(self.landmarks),
            None => Integration::Midpoint(default_rule_landmarks(spans, self.landmarks)),
        };
        CurveOptions {
            formulation: self.formulation,
            integration,
            reparam_degree: self.reparam_degree,
            reparam_coefficients: self.reparam_coefficients,
            lambda_cut: self.lambda_cut,
            stopping: Stopping {
                max_iterations: self.max_iterations,
                max_seconds: self.max_seconds,
                ..Stopping::default()
            },
            memory: Memory::default(),
            search: self.search,
        }
    }

    /// What the report says of the rule `integration` (see [`Self::curve_options`]).
    fn rule_description(&self, integration: Integration, surfaces: bool) -> String {
        match (integration, self.method) {
            (Integration::Gauss(k), _) => format!(
                "Gauss, {k} points per span of the union of the shapes' inverse-mapped knots (eq. 45)"
            ),
            (Integration::Midpoint(n), None) if !surfaces => format!(
                "{n} mid-point landmarks per shape (the default for curves: {LANDMARKS_PER_SPAN} per knot span of the finest shape, at least --landmarks, at most {MAX_DEFAULT_RULE_LANDMARKS})"
            ),
            (Integration::Midpoint(n), _) if surfaces => {
                format!("{n} x {n} mid-point landmarks per shape")
            }
            (Integration::Midpoint(n), _) => format!("{n} mid-point landmarks per shape"),
            (Integration::Adaptive { .. }, _) => "error-controlled Gauss".into(),
        }
    }
}

impl OptimizeOptions {
    /// The search that runs on `population`: the options' one, except that the default
    /// [`Search::Elastic`] is one run ([`Search::Local`]) where a search of several starts
    /// does not apply (closed curves, surfaces, warm starts, `align`).
    pub fn search_for(&self, population: &Population) -> Search {
        let applies =
            matches!(population, Population::Curves(_)) && self.align.is_none() && !self.warm_start;
        match self.search {
            Search::Elastic if !applies => Search::Local,
            search => search,
        }
    }
}

/// Refuses the global search ([`Search::Global`]) where it does not apply: shapes other
/// than open curves, interleaved alignment and warm starts.
fn check_global(population: &Population, options: &OptimizeOptions) -> Result<()> {
    let why = if !matches!(population, Population::Curves(_)) {
        "is for open curves (closed curves start from their start-point search, surfaces from \
         the identity): choose the local search"
    } else if options.align.is_some() {
        "runs without interleaved alignment: align the shapes first (splinessm align), then \
         optimize the aligned shapes"
    } else if options.warm_start {
        "starts from the identity and its own starts; a warm start continues one run: choose \
         the local search"
    } else {
        return Ok(());
    };
    Err(Error::Invalid(format!("the global search {why}")))
}

/// Refuses `n` landmarks per curve that the samples or `landmarks.json` could not hold.
fn check_curve_landmarks(n: usize, population: &Population) -> Result<()> {
    crate::population::check_samples(n, population)?;
    let per_landmark = population.len() * population.dim();
    crate::population::check_output(
        n.saturating_mul(per_landmark),
        &format!("{n} landmarks per shape: landmarks.json"),
        &format!(
            "choose at most {} landmarks",
            crate::population::output_numbers_fit() / per_landmark.max(1)
        ),
    )
}

/// The search strategy of an optimization of `population` with `options`, in words.
fn strategy(population: &Population, options: &OptimizeOptions, run: &CurveOptions) -> String {
    let stop = &run.stopping;
    let wide =
        splinessm_mdl::search::searches_wide(population.len(), population.dim(), run.integration);
    let start = match (options.warm_start, population) {
        (true, _) => "from the population's reparameterizations (warm start)".to_string(),
        (false, Population::Closed(_)) => format!(
            "from the start-point search (each closed curve's shift, of {}, that matches it \
             best to the first curve)",
            splinessm_mdl::closed::SHIFT_CANDIDATES
        ),
        (false, _) => "from the identity".to_string(),
    };
    let rounds = if options.align.is_some() {
        format!(", aligned every {ALIGN_ROUND_ITERATIONS} iterations")
    } else {
        String::new()
    };
    let until = format!(
        "until the description length decreases by less than {} (1 + DL) over {} iterations, \
         its largest gradient component falls below {}, or {} iterations",
        Shown(stop.value_tolerance),
        stop.patience,
        Shown(stop.gradient_tolerance),
        stop.max_iterations
    );
    match options.search_for(population) {
        Search::Local => format!("one BFGS run {start}{rounds}, at one lambda_cut, {until}"),
        Search::Elastic if wide => format!(
            "elastic search: BFGS runs from the identity, from the elastic registrations \
             onto the central shape by square-root velocity and by tangent, each at \
             lambda_cut and after a continuation from {} lambda_cut, from the registration \
             by tangent onto the first shape and from {} seeded random warp, at lambda_cut; \
             where these end more than {} % apart, a second round from the same starts, \
             {} more random warps and the two-piece fits of both registrations onto the \
             central shape, each at lambda_cut and after a continuation from {} \
             lambda_cut, by L-BFGS of {} pairs (the identity, the registrations and the \
             fits also by BFGS), then {} batches of {} random warps of the lowest run so far \
             (spread {}), each at lambda_cut by BFGS and by L-BFGS, a fit's run or a hop \
             kept where it is lower also by {} times the landmarks; each run {until}; the \
             lowest description length is kept",
            splinessm_mdl::search::CONTINUATION_FACTOR,
            splinessm_mdl::search::WIDE_RESTARTS,
            100.0 * splinessm_mdl::search::RUGGED_SPREAD,
            splinessm_mdl::search::RUGGED_RESTARTS - splinessm_mdl::search::WIDE_RESTARTS,
            splinessm_mdl::search::RUGGED_FACTORS
                .iter()
                .flatten()
                .map(|f| f.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            splinessm_mdl::search::RUGGED_PAIRS,
            splinessm_mdl::search::HOP_BATCHES,
            splinessm_mdl::search::HOP_STARTS,
            splinessm_mdl::search::HOP_SPREAD,
            splinessm_mdl::search::HOP_CHECK_FACTOR
        ),
        Search::Elastic => format!(
            "elastic search: two BFGS runs, from the identity and from the elastic \
             registration by square-root velocity onto the central shape, at one lambda_cut, \
             each {until}; the lower description length is kept"
        ),
        Search::Global { restarts } => format!(
            "global search: BFGS runs from the identity, the elastic registrations onto the \
             central shape by square-root velocity and by tangent, the registration by tangent \
             onto the first shape, and {restarts} seeded random warps, each at lambda_cut and \
             after a continuation from {} lambda_cut, each {until}; the lowest description \
             length is kept",
            splinessm_mdl::search::CONTINUATION_FACTOR
        ),
    }
}

/// The most knot spans of any curve (distinct breakpoints of `[0, 1]` less one).
fn finest_spans(breakpoints: impl Iterator<Item = Vec<f64>>) -> usize {
    breakpoints
        .map(|b| b.len().saturating_sub(1))
        .max()
        .unwrap_or(1)
}

/// The optimizer's own outcome, by kind of shape.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// Curves.
    Curves(CurveOptimization),
    /// Closed curves (periodic reparameterizations with a free shift).
    Closed(ClosedOptimization),
    /// Surfaces.
    Surfaces(SurfaceOptimization),
}

/// The quality measures of a model before and after.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BeforeAfter<T> {
    /// At the initial correspondence.
    pub before: T,
    /// At the optimized one.
    pub after: T,
}

/// What `report.json` holds: how the optimization ran and what it achieved, with the
/// quality of the landmark models before and after.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimizationReport {
    /// The population's file, when it came from one.
    pub population: Option<String>,
    /// Number of shapes.
    pub n_shapes: usize,
    /// `I` or `II`.
    pub formulation: String,
    /// `gauss` or `midpoint`.
    pub method: String,
    /// Gauss points per span, or mid-point landmarks.
    pub points: usize,
    /// `d` (curves) or `[d, d]` (surfaces).
    pub reparam_degree: Value,
    /// `nb` (curves) or `[nb, nb]` (surfaces).
    pub reparam_coefficients: Value,
    /// `lambda_cut` used.
    pub lambda_cut: f64,
    /// Description length at the start (eq. 47a).
    pub initial_description_length: f64,
    /// Description length at the end.
    pub final_description_length: f64,
    /// Iterations done.
    pub iterations: usize,
    /// Why it stopped.
    pub termination: String,
    /// Wall time of the optimization, in seconds.
    pub wall_seconds: f64,
    /// Eigenvalues at the start.
    pub eigenvalues_before: Vec<f64>,
    /// Eigenvalues at the end.
    pub eigenvalues_after: Vec<f64>,
    /// Landmarks per shape: `N` (curves) or `[N, N]` (surfaces).
    pub landmarks: Value,
    /// The landmark weighting of the quality measures (`uniform`, `arclength`, `area`).
    pub quality_weighting: String,
    /// Compactness before and after.
    pub compactness: BeforeAfter<Vec<crate::evaluate::Measure>>,
    /// Generalization before and after.
    pub generalization: BeforeAfter<Vec<crate::evaluate::Measure>>,
    /// Specificity before and after.
    pub specificity: BeforeAfter<Vec<crate::evaluate::Measure>>,
    /// Whether the optimization continued from the population's reparameterizations.
    #[serde(default)]
    pub warm_start: bool,
    /// The time limit, in seconds, if one was set.
    #[serde(default)]
    pub max_seconds: Option<f64>,
    /// The interleaved alignment, if one was asked for.
    #[serde(default)]
    pub alignment: Option<AlignmentReport>,
    /// The rule of the covariance's integral, in words (which one the defaults chose).
    #[serde(default)]
    pub rule: String,
    /// How the minimum was searched for, in words: the start (identity, warm start, the
    /// start-point search of closed curves), the optimizer and its stopping rule.
    #[serde(default)]
    pub strategy: String,
    /// How `lambda_cut` was set: given, or the default `(0.002 s)^2`.
    #[serde(default)]
    pub lambda_cut_rule: String,
    /// The start (and, for the global search, the schedule) of the run that a search of
    /// several starts kept, elastic or global (`null` for one run).
    #[serde(default)]
    pub search_winner: Option<String>,
    /// The runs that a search of several starts compared (a run after a continuation
    /// counts once; `null` for one run): where the wide elastic search ran its second and
    /// third rounds, more than its first round's seven (the third round's hops included,
    /// kept or not).
    #[serde(default)]
    pub search_runs: Option<usize>,
    /// What the reader should know about the input as it was taken (closed outlines
    /// reversed to one orientation), one line each.
    #[serde(default)]
    pub notes: Vec<String>,
}

impl OptimizationReport {
    /// The quality of the landmark models before and after, as a table of text:
    /// compactness, generalization and specificity (Davies et al. 2002; smaller is better)
    /// at each number of modes in `modes` that the population has, with the change in per
    /// cent. A number of modes the models do not reach is left out.
    ///
    /// ```
    /// # use splinessm::{example, optimize, OptimizeOptions};
    /// let pop = example("line-bump", None)?;
    /// let options = OptimizeOptions { max_iterations: 5, ..OptimizeOptions::default() };
    /// let report = optimize(&pop, &options, &mut |_| {})?.report;
    /// let table = report.quality_table(&[1, 3, 5]);
    /// assert!(table.contains("compactness") && table.contains("specificity"));
    /// # Ok::<(), splinessm::Error>(())
    /// ```
    pub fn quality_table(&self, modes: &[usize]) -> String {
        let rows = [
            ("compactness", &self.compactness),
            ("generalization", &self.generalization),
            ("specificity", &self.specificity),
        ];
        let at =
            |v: &[crate::evaluate::Measure], m: usize| v.iter().find(|x| x.modes == m).copied();
        let shown: Vec<usize> = modes
            .iter()
            .copied()
            .filter(|&m| {
                rows.iter()
                    .all(|(_, b)| at(&b.before, m).is_some() && at(&b.after, m).is_some())
            })
            .collect();
        if shown.is_empty() {
            return String::new();
        }
        let mut out = format!(
            "{:<16}{:>6}{:>13}{:>13}{:>9}\n",
            "quality", "modes", "before", "after", "change"
        );
        for (name, b) in rows {
            for &m in &shown {
                let (x, y) = (
                    at(&b.before, m).map_or(f64::NAN, |x| x.value),
                    at(&b.after, m).map_or(f64::NAN, |x| x.value),
                );
                let change = if x != 0.0 {
                    format!("{:+.1} %", 100.0 * (y - x) / x)
                } else {
                    "-".into()
                };
                out.push_str(&format!(
                    "{name:<16}{m:>6}{x:>13.4e}{y:>13.4e}{change:>9}\n"
                ));
            }
        }
        // Smaller is better for all three; say why one can rise.
        let rises = |b: &BeforeAfter<Vec<crate::evaluate::Measure>>| {
            shown.iter().any(|&m| {
                matches!((at(&b.before, m), at(&b.after, m)), (Some(x), Some(y)) if y.value > x.value)
            })
        };
        if rises(&self.compactness) {
            out.push_str(
                "note: compactness (the variance the first modes hold) can rise: the description \
                 length rewards fewer modes above lambda_cut, and moving landmarks to corresponding \
                 places can spread the variance of the modes that remain over a larger total\n",
            );
        }
        if rises(&self.generalization) || rises(&self.specificity) {
            out.push_str(
                "note: a measure that rises after the optimization is measured on landmarks at \
                 uniform parameters, which the optimized R_i move along the shapes; the \
                 description length and these measures need not agree\n",
            );
        }
        out
    }
}

/// How the alignment interleaved with the optimization ran ([`OptimizeOptions::align`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AlignmentReport {
    /// Whether the shapes were scaled too.
    pub scale: bool,
    /// `mean` or `first`.
    pub reference: String,
    /// Optimizer iterations between two alignments.
    pub iterations_per_round: usize,
    /// Alignments done: one before each round of the optimizer, and a last one under the
    /// final `R_i`.
    pub rounds: usize,
    /// Procrustes iterations of each alignment.
    pub procrustes_iterations: Vec<usize>,
    /// The largest control point motion of each alignment, relative to the largest
    /// coordinate.
    pub motions: Vec<f64>,
}

/// The result of [`optimize`].
#[derive(Debug, Clone)]
pub struct Optimized {
    /// The population with every shape's optimized reparameterization, names kept.
    pub population: Population,
    /// One record per iteration (iteration, description length, gradient norm, seconds).
    pub history: Vec<Record>,
    /// The report.
    pub report: OptimizationReport,
    /// The landmarks at the initial correspondence, per shape.
    pub landmarks_before: Vec<Vec<Vec<f64>>>,
    /// The landmarks at the optimized correspondence.
    pub landmarks_after: Vec<Vec<Vec<f64>>>,
    /// The landmark grid, for surfaces.
    pub grid: Option<(usize, usize)>,
    /// Quality of the landmark models before and after.
    pub quality: BeforeAfter<Quality>,
    /// The optimizer's outcome.
    pub outcome: Outcome,
}

impl Optimized {
    /// Where the history (`history.csv`, `dl.svg`) does not start from the shapes as given:
    /// the run kept by a search started elsewhere (a registration, a random warp, a
    /// continuation), so its first value is not the report's initial description length.
    /// `None` where it starts there.
    pub fn history_note(&self) -> Option<String> {
        let first = self.history.first()?.value;
        let initial = self.report.initial_description_length;
        if (first - initial).abs() <= 1e-9 * (1.0 + initial.abs()) {
            return None;
        }
        let from = match (&self.report.search_winner, &self.outcome) {
            (Some(w), _) => w.clone(),
            (None, Outcome::Closed(_)) => {
                "the start-point search (each closed outline at its best shift)".into()
            }
            (None, _) => "another start".into(),
        };
        Some(format!(
            "the history shows the run kept, from {from}: it starts at {} where the shapes as \
             given have {}",
            Shown(first),
            Shown(initial)
        ))
    }

    /// `history.csv`: a header `iteration,description_length,gradient_norm,seconds` and one
    /// row per iteration.
    pub fn history_csv(&self) -> String {
        let mut out = String::from("iteration,description_length,gradient_norm,seconds\n");
        for r in &self.history {
            out.push_str(&format!(
                "{},{},{},{}\n",
                r.iteration, r.value, r.gradient_norm, r.seconds
            ));
        }
        out
    }

    /// The landmarks at the optimized correspondence as a points population, with the
    /// shapes' names (a grid for surfaces).
    pub fn landmarks(&self) -> Population {
        Population::Points(
            crate::population::names(&self.population)
                .into_iter()
                .zip(&self.landmarks_after)
                .map(|(name, pts)| PointShape {
                    name,
                    points: pts.clone(),
                    grid: self.grid,
                })
                .collect(),
        )
    }

    /// Writes `optimized.json` (the population with its reparameterizations),
    /// `history.csv`, `landmarks.json` and `report.json` (pretty JSON, keys in alphabetical
    /// order) into `dir`, each atomically. The figures are
    /// [`crate::optimization_figures`].
    ///
    /// # Errors
    /// [`Error::Io`] naming the file, or [`Error::Population`], when a file cannot be
    /// written.
    pub fn write_files(&self, dir: &std::path::Path) -> Result<()> {
        let atomic = |name: &str, bytes: &[u8]| crate::error::write_file(&dir.join(name), bytes);
        atomic(
            "optimized.json",
            splinessm_io::write_population(&self.population)?.as_bytes(),
        )?;
        atomic("history.csv", self.history_csv().as_bytes())?;
        atomic(
            "landmarks.json",
            splinessm_io::write_population(&self.landmarks())?.as_bytes(),
        )?;
        let mut report = serde_json::to_string_pretty(&serde_json::to_value(&self.report)?)?;
        report.push('\n');
        atomic("report.json", report.as_bytes())?;
        Ok(())
    }

    /// Writes `landmarks.EXT` (the landmarks, each carrying its `index` and `shape`, so a
    /// viewer colours corresponding landmarks alike) and `optimized.EXT` (the optimized
    /// shapes `S_i(R_i(u))`, sampled as polylines or meshes) into `dir` in the 3-D
    /// `format` (`.vtk`, `.vtp` or `.ply`), each atomically. Returns the two names.
    ///
    /// # Errors
    /// [`Error::Invalid`] for a format that is not a 3-D one; [`Error::Population`] or
    /// [`Error::Io`] naming the file when a file cannot be written.
    pub fn write_meshes(
        &self,
        dir: &std::path::Path,
        format: crate::Format,
    ) -> Result<[String; 2]> {
        if !format.is_mesh() {
            return Err(Error::Invalid(format!(
                "{format} is not a 3-D format: the meshes are written as {}",
                splinessm_io::list_formats(crate::Format::MESH)
            )));
        }
        let mesh = splinessm_io::MeshOptions::default();
        let names = [
            format!("landmarks.{}", format.extension()),
            format!("optimized.{}", format.extension()),
        ];
        for (name, pop) in names.iter().zip([&self.landmarks(), &self.population]) {
            let mut bytes = Vec::new();
            splinessm_io::write_mesh(&mut bytes, pop, format, &mesh)?;
            crate::error::write_file(&dir.join(name), &bytes)?;
        }
        Ok(names)
    }
}

/// What the report needs of an optimizer's outcome, whatever the kind of shape.
struct Run<'a> {
    history: &'a [Record],
    lambda_cut: f64,
    initial: &'a splinessm_mdl::Evaluation,
    last: &'a splinessm_mdl::Evaluation,
    termination: Termination,
    seconds: f64,
    n_shapes: usize,
}

impl<'a> Run<'a> {
    fn of<R>(o: &'a splinessm_mdl::Optimization<R>) -> Self {
        Self {
            history: &o.history,
            lambda_cut: o.lambda_cut,
            initial: &o.initial,
            last: &o.last,
            termination: o.termination,
            seconds: o.seconds,
            n_shapes: o.reparams.len(),
        }
    }
}

/// `N` landmarks `S_i(R_i(u_j))`, `u_j = (j + 1/2) / N`, of each curve (`R_i` the identity
/// where `None`).
fn curve_landmarks(
    curves: &[BSplineCurve],
    reparams: &[Option<CurveReparam>],
    n: usize,
) -> Vec<Vec<Vec<f64>>> {
    curves
        .iter()
        .zip(reparams)
        .map(|(c, r)| {
            (0..n)
                .map(|j| {
                    let u = (j as f64 + 0.5) / n as f64;
                    c.point(r.as_ref().map_or(u, |r| r.eval(u)))
                })
                .collect()
        })
        .collect()
}

/// `N` landmarks `C_i(R_i(u_j) mod 1)`, `u_j = (j + 1/2) / N`, of each closed curve (`R_i`
/// the identity where `None`).
fn closed_landmarks(
    curves: &[ClosedCurve],
    reparams: &[Option<ClosedReparam>],
    n: usize,
) -> Vec<Vec<Vec<f64>>> {
    curves
        .iter()
        .zip(reparams)
        .map(|(c, r)| {
            (0..n)
                .map(|j| {
                    let u = (j as f64 + 0.5) / n as f64;
                    c.point(r.as_ref().map_or(u, |r| r.eval(u)).rem_euclid(1.0))
                })
                .collect()
        })
        .collect()
}

/// `N x N` landmarks of each surface, u-major (`R_i` the identity where `None`).
fn surface_landmarks(
    surfaces: &[BSplineSurface],
    reparams: &[Option<SurfaceReparam>],
    n: usize,
) -> Vec<Vec<Vec<f64>>> {
    let t = |j: usize| (j as f64 + 0.5) / n as f64;
    surfaces
        .iter()
        .zip(reparams)
        .map(|(s, r)| {
            (0..n)
                .flat_map(|a| (0..n).map(move |b| (t(a), t(b))))
                .map(|(u, v)| {
                    let [x, y] = r.as_ref().map_or([u, v], |r| r.eval(u, v));
                    s.point(x, y)
                })
                .collect()
        })
        .collect()
}

/// The quality of the landmark model of `points` (one list per shape).
fn landmark_quality(
    points: &[Vec<Vec<f64>>],
    grid: Option<(usize, usize)>,
    weighting: Weighting,
) -> Result<Quality> {
    let dim = points[0][0].len();
    let pop = PointPopulation::try_new(dim, points.iter().map(|s| s.concat()).collect(), grid)?;
    quality_of(&pop, weighting, &QualityOptions::default())
}

/// The shapes and reparameterizations an optimization started and ended with, and the
/// optimizer's outcome over all rounds.
struct Rounds<S, R> {
    /// The shapes at the start (after the first alignment, when aligned).
    shapes_start: Vec<S>,
    /// The shapes at the end (as last aligned).
    shapes_end: Vec<S>,
    /// The reparameterizations at the start (`None`: the identity).
    start: Vec<Option<R>>,
    /// The optimizer's outcome, its rounds merged.
    result: splinessm_mdl::Optimization<R>,
    /// The interleaved alignment.
    alignment: Option<AlignmentReport>,
}

/// The Procrustes motions of the shapes `S_i(R_i)` and the iterations done.
type Motions<'a, S, R> =
    &'a dyn Fn(&[S], &[Option<R>], &AlignOptions) -> Result<(Vec<Similarity>, usize)>;

/// The optimizer from the given reparameterizations.
type Runner<'a, S, R> = &'a dyn Fn(
    Vec<S>,
    &[Option<R>],
    &CurveOptions,
    &mut dyn FnMut(&Record),
) -> Result<splinessm_mdl::Optimization<R>>;

/// What [`run_rounds`] needs of a kind of shape.
struct Kind<'a, S, R> {
    /// The Procrustes motions of the shapes `S_i(R_i)` and the iterations done.
    motions: Motions<'a, S, R>,
    /// A shape moved by a similarity (its control points).
    apply: &'a dyn Fn(&S, &Similarity) -> Result<S>,
    /// The control points of a shape.
    flat: &'a dyn Fn(&S) -> &[f64],
    /// The optimizer from the given reparameterizations.
    run: Runner<'a, S, R>,
}

/// The optimization of `shapes` from `start`, in one run, or in rounds of
/// [`ALIGN_ROUND_ITERATIONS`] iterations each after an alignment (`options.align`).
fn run_rounds<S: Clone, R: Clone>(
    mut shapes: Vec<S>,
    mut start: Vec<Option<R>>,
    options: &OptimizeOptions,
    curve_options: &CurveOptions,
    kind: &Kind<'_, S, R>,
    progress: &mut dyn FnMut(&Record),
) -> Result<Rounds<S, R>> {
    let Some(align) = options.align else {
        let result = (kind.run)(shapes.clone(), &start, curve_options, progress)?;
        return Ok(Rounds {
            shapes_start: shapes.clone(),
            shapes_end: shapes,
            start,
            result,
            alignment: None,
        });
    };
    let clock = std::time::Instant::now();
    let mut report = AlignmentReport {
        scale: align.scale,
        reference: match align.reference {
            Reference::Mean => "mean",
            Reference::First => "first",
        }
        .into(),
        iterations_per_round: ALIGN_ROUND_ITERATIONS,
        rounds: 0,
        procrustes_iterations: Vec::new(),
        motions: Vec::new(),
    };
    let mut copt = curve_options.clone();
    let mut merged: Option<splinessm_mdl::Optimization<R>> = None;
    let mut shapes_start = None;
    let mut start_reparams = None;
    let mut done = 0usize;
    // Aligns the shapes under the current R_i, returning the motion relative to the
    // largest coordinate.
    let align_now =
        |shapes: &mut Vec<S>, start: &[Option<R>], report: &mut AlignmentReport| -> Result<()> {
            let (motions, iterations) = (kind.motions)(shapes, start, &align)?;
            let moved: Vec<S> = shapes
                .iter()
                .zip(&motions)
                .map(|(s, m)| (kind.apply)(s, m))
                .collect::<Result<_>>()?;
            let scale = shapes
                .iter()
                .flat_map(|s| (kind.flat)(s).iter())
                .fold(0.0f64, |a, x| a.max(x.abs()))
                .max(f64::MIN_POSITIVE);
            let motion = shapes
                .iter()
                .zip(&moved)
                .flat_map(|(a, b)| (kind.flat)(a).iter().zip((kind.flat)(b)))
                .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()))
                / scale;
            *shapes = moved;
            report.rounds += 1;
            report.procrustes_iterations.push(iterations);
            report.motions.push(motion);
            Ok(())
        };
    let stop = curve_options.stopping;
    let plateau = loop {
        align_now(&mut shapes, &start, &mut report)?;
        if shapes_start.is_none() {
            shapes_start = Some(shapes.clone());
            start_reparams = Some(start.clone());
        }
        copt.stopping.max_iterations = ALIGN_ROUND_ITERATIONS.min(options.max_iterations - done);
        copt.stopping.max_seconds = options
            .max_seconds
            .map(|t| (t - clock.elapsed().as_secs_f64()).max(0.0));
        let offset = (done, clock.elapsed().as_secs_f64());
        let first_round = merged.is_none();
        let round = (kind.run)(shapes.clone(), &start, &copt, &mut |r: &Record| {
            if first_round || r.iteration > 0 {
                progress(&Record {
                    iteration: r.iteration + offset.0,
                    seconds: r.seconds + offset.1,
                    ..*r
                });
            }
        })?;
        // Later rounds share the first round's lambda_cut: one objective throughout.
        copt.lambda_cut = Some(round.lambda_cut);
        done += round.history.len().saturating_sub(1);
        start = round.reparams.iter().cloned().map(Some).collect();
        let termination = round.termination;
        let m = match merged.take() {
            None => round,
            Some(mut m) => {
                m.history
                    .extend(round.history.iter().skip(1).map(|r| Record {
                        iteration: r.iteration + offset.0,
                        seconds: r.seconds + offset.1,
                        ..*r
                    }));
                m.reparams = round.reparams;
                m.last = round.last;
                m.termination = round.termination;
                m
            }
        };
        // The optimizer's own value rule, over the rounds: a round is shorter than its
        // window.
        let h = &m.history;
        let plateau = h.len() > stop.patience && {
            let (before, now) = (h[h.len() - 1 - stop.patience].value, h[h.len() - 1].value);
            before - now <= stop.value_tolerance * (1.0 + now.abs())
        };
        merged = Some(m);
        let converged = !matches!(
            termination,
            Termination::MaxIterations | Termination::TimeLimit
        );
        if converged
            || plateau
            || done >= options.max_iterations
            || termination == Termination::TimeLimit
        {
            break plateau;
        }
    };
    // A last alignment under the final R_i, and the description length of the shapes as
    // they are returned.
    align_now(&mut shapes, &start, &mut report)?;
    copt.stopping.max_iterations = 0;
    copt.stopping.max_seconds = None;
    let end = (kind.run)(shapes.clone(), &start, &copt, &mut |_| {})?;
    let mut result = merged.expect("at least one round ran");
    result.last = end.last;
    if plateau && result.termination == Termination::MaxIterations {
        result.termination = Termination::Value;
    }
    result.seconds = clock.elapsed().as_secs_f64();
    Ok(Rounds {
        shapes_start: shapes_start.expect("at least one round ran"),
        shapes_end: shapes,
        start: start_reparams.expect("at least one round ran"),
        result,
        alignment: Some(report),
    })
}

/// Optimizes the correspondence of a curve or surface population by minimum description
/// length, calling `progress` after every iteration. Reparameterizations already in the
/// population are replaced, and the optimization starts from the identity, unless
/// `options.warm_start` continues from them. With `options.align`, alignment is interleaved
/// with the optimization and the population comes back aligned (the motions applied to
/// `S_i`).
///
/// # Errors
/// [`Error::Invalid`] for points or sizes beyond the library's limits;
/// [`Error::Optimize`] for options the optimizer refuses.
///
/// ```
/// use splinessm::{optimize, OptimizeOptions};
/// let pop = splinessm::example("line-bump", None)?;
/// let options = OptimizeOptions { landmarks: 19, max_iterations: 30, ..Default::default() };
/// let done = optimize(&pop, &options, &mut |_| {})?;
/// assert!(done.report.final_description_length <= done.report.initial_description_length);
/// assert_eq!(done.population.len(), 4);
/// # Ok::<(), splinessm::Error>(())
/// ```
pub fn optimize(
    population: &Population,
    options: &OptimizeOptions,
    progress: &mut dyn FnMut(&Record),
) -> Result<Optimized> {
    if options.landmarks < 2 {
        return Err(Error::Invalid(
            "the number of landmarks must be at least 2".into(),
        ));
    }
    if let Some(t) = options.max_seconds {
        if !(t >= 0.0 && t.is_finite()) {
            return Err(Error::Invalid(format!(
                "the time limit must be a number of seconds of at least 0, got {t}"
            )));
        }
    }
    if let Search::Global { .. } = options.search {
        check_global(population, options)?;
    }
    crate::population::check(population)?;
    crate::population::check_range(population)?;
    let n = options.landmarks;
    let mut notes = Vec::new();
    let (optimized, before, after, grid, outcome, curve_options, sizes, alignment) =
        match population {
            Population::Points(_) => {
                return Err(Error::Invalid(
                    "the optimization needs curves or surfaces: fit the points first".into(),
                ))
            }
            Population::Closed(shapes) => {
                check_curve_landmarks(n, population)?;
                let given: Vec<ClosedCurve> = shapes.iter().map(|s| s.curve.clone()).collect();
                // One orientation, and with alignment the starts and poses of the outlines
                // as `align` chooses them; a warm start keeps the curves its R_i belong to.
                let (curves, reversed) = if options.warm_start {
                    (given, Vec::new())
                } else {
                    let orientation = options.align.map_or(options.orientation, |a| a.orientation);
                    splinessm_covariance::closed_start::orient(given, orientation)?
                };
                if let Some(note) = crate::align::reversal_note(population, &reversed) {
                    notes.push(note);
                }
                // With alignment, each outline started where it fits the others best (on
                // its own knots); the rounds below turn them.
                let curves = match options.align {
                    Some(a) if !options.warm_start && a.free_start => {
                        use splinessm_covariance::closed_start::{start_shifts, started};
                        started(&curves, &start_shifts(&curves)?.0)?
                    }
                    _ => curves,
                };
                let p = curves.iter().map(ClosedCurve::degree).max().unwrap_or(1);
                let spans = finest_spans(curves.iter().map(|c| c.knots().breakpoints()));
                let curve_options = options.curve_options(p, false, spans);
                let start: Vec<Option<ClosedReparam>> = if options.warm_start {
                    shapes.iter().map(|s| s.reparam.clone()).collect()
                } else {
                    vec![None; shapes.len()]
                };
                let kind = Kind {
                    motions: &|c: &[ClosedCurve], r: &[Option<ClosedReparam>], a: &AlignOptions| {
                        Ok(splinessm_covariance::sampled_align::closed_motions(
                            c, r, a,
                        )?)
                    },
                    apply: &|c: &ClosedCurve, m: &Similarity| {
                        ClosedCurve::from_flat(
                            c.knots().clone(),
                            c.dim(),
                            m.apply(c.control_flat()),
                        )
                        .map_err(|e| Error::Invalid(e.to_string()))
                    },
                    flat: &|c: &ClosedCurve| c.control_flat(),
                    run: &|c, r, o, progress| Ok(optimize_closed_from(c, r, o, progress)?),
                };
                let rounds = run_rounds(curves, start, options, &curve_options, &kind, progress)?;
                let result = rounds.result;
                let curves = rounds.shapes_end;
                let optimized = Population::Closed(
                    shapes
                        .iter()
                        .zip(&curves)
                        .zip(&result.reparams)
                        .map(|((s, c), r)| ClosedShape {
                            name: s.name.clone(),
                            curve: c.clone(),
                            reparam: Some(r.clone()),
                        })
                        .collect(),
                );
                // The initial correspondence: every curve from its own start point (the
                // search for the best start point is part of the optimization).
                let before = closed_landmarks(&rounds.shapes_start, &vec![None; curves.len()], n);
                let after = closed_landmarks(
                    &curves,
                    &result
                        .reparams
                        .iter()
                        .cloned()
                        .map(Some)
                        .collect::<Vec<_>>(),
                    n,
                );
                let (d, nb) = (options.reparam_degree, options.reparam_coefficients);
                let sizes = (json!(d), json!(nb), json!(n));
                (
                    optimized,
                    before,
                    after,
                    None,
                    Outcome::Closed(result),
                    curve_options,
                    sizes,
                    rounds.alignment,
                )
            }
            Population::Curves(shapes) => {
                check_curve_landmarks(n, population)?;
                let curves: Vec<BSplineCurve> = shapes.iter().map(|s| s.curve.clone()).collect();
                let p = curves.iter().map(BSplineCurve::degree).max().unwrap_or(1);
                let spans = finest_spans(curves.iter().map(|c| c.knots().breakpoints()));
                let curve_options = CurveOptions {
                    search: options.search_for(population),
                    ..options.curve_options(p, false, spans)
                };
                let start: Vec<Option<CurveReparam>> = if options.warm_start {
                    shapes.iter().map(|s| s.reparam.clone()).collect()
                } else {
                    vec![None; shapes.len()]
                };
                let kind = Kind {
                    motions: &|c: &[BSplineCurve], r: &[Option<CurveReparam>], a: &AlignOptions| {
                        Ok(splinessm_covariance::sampled_align::curve_motions(c, r, a)?)
                    },
                    apply: &|c: &BSplineCurve, m: &Similarity| {
                        Ok(BSplineCurve::from_flat(
                            c.knots().clone(),
                            c.dim(),
                            m.apply(c.control_flat()),
                        )?)
                    },
                    flat: &|c: &BSplineCurve| c.control_flat(),
                    run: &|c, r, o, progress| Ok(optimize_curves_from(c, r, o, progress)?),
                };
                let rounds = run_rounds(curves, start, options, &curve_options, &kind, progress)?;
                let result = rounds.result;
                let optimized = Population::Curves(
                    shapes
                        .iter()
                        .zip(&rounds.shapes_end)
                        .zip(&result.reparams)
                        .map(|((s, c), r)| {
                            CurveShape::new(s.name.clone(), c.clone(), Some(r.clone()))
                        })
                        .collect::<Result<_, _>>()?,
                );
                let before = curve_landmarks(&rounds.shapes_start, &rounds.start, n);
                let after = curve_landmarks(
                    &rounds.shapes_end,
                    &result
                        .reparams
                        .iter()
                        .cloned()
                        .map(Some)
                        .collect::<Vec<_>>(),
                    n,
                );
                let (d, nb) = (options.reparam_degree, options.reparam_coefficients);
                let sizes = (json!(d), json!(nb), json!(n));
                (
                    optimized,
                    before,
                    after,
                    None,
                    Outcome::Curves(result),
                    curve_options,
                    sizes,
                    rounds.alignment,
                )
            }
            Population::Surfaces(shapes) => {
                if n > MAX_SURFACE_LANDMARKS {
                    return Err(Error::Invalid(format!(
                        "{n} landmarks: surfaces take at most {MAX_SURFACE_LANDMARKS} (an N x N \
                     grid of landmarks per surface)"
                    )));
                }
                let surfaces: Vec<BSplineSurface> =
                    shapes.iter().map(|s| s.surface.clone()).collect();
                let p = surfaces
                    .iter()
                    .map(|s| s.degree().0.max(s.degree().1))
                    .max()
                    .unwrap_or(1);
                let curve_options = options.curve_options(p, true, 0);
                let start: Vec<Option<SurfaceReparam>> = if options.warm_start {
                    shapes.iter().map(|s| s.reparam.clone()).collect()
                } else {
                    vec![None; shapes.len()]
                };
                let kind = Kind {
                    motions: &|c: &[BSplineSurface],
                               r: &[Option<SurfaceReparam>],
                               a: &AlignOptions| {
                        let pop = splinessm_covariance::SurfacePopulation::try_new(
                            c.to_vec(),
                            r.to_vec(),
                        )?;
                        Ok(splinessm_covariance::model::surface_motions(&pop, a)?)
                    },
                    apply: &|s: &BSplineSurface, m: &Similarity| {
                        let (nu, nv) = s.n_control();
                        Ok(BSplineSurface::from_flat(
                            s.knots_u().clone(),
                            s.knots_v().clone(),
                            s.dim(),
                            nu,
                            nv,
                            m.apply(s.control_flat()),
                        )?)
                    },
                    flat: &|s: &BSplineSurface| s.control_flat(),
                    run: &|c, r, o, progress| Ok(optimize_surfaces_from(c, r, o, progress)?),
                };
                let rounds = run_rounds(surfaces, start, options, &curve_options, &kind, progress)?;
                let result = rounds.result;
                let optimized = Population::Surfaces(
                    shapes
                        .iter()
                        .zip(&rounds.shapes_end)
                        .zip(&result.reparams)
                        .map(|((s, f), r)| {
                            SurfaceShape::new(s.name.clone(), f.clone(), Some(r.clone()))
                        })
                        .collect::<Result<_, _>>()?,
                );
                let before = surface_landmarks(&rounds.shapes_start, &rounds.start, n);
                let after = surface_landmarks(
                    &rounds.shapes_end,
                    &result
                        .reparams
                        .iter()
                        .cloned()
                        .map(Some)
                        .collect::<Vec<_>>(),
                    n,
                );
                let (d, nb) = (options.reparam_degree, options.reparam_coefficients);
                let sizes = (json!([d, d]), json!([nb, nb]), json!([n, n]));
                (
                    optimized,
                    before,
                    after,
                    Some((n, n)),
                    Outcome::Surfaces(result),
                    curve_options,
                    sizes,
                    rounds.alignment,
                )
            }
        };
    let (weighting, weighting_label) = match (options.formulation, grid) {
        (Formulation::I, _) => (Weighting::Uniform, "uniform"),
        (Formulation::II, None) => (Weighting::ArcLength, weighting_name(Weighting::ArcLength)),
        (Formulation::II, Some(_)) => (Weighting::ArcLength, "area"),
    };
    let quality = BeforeAfter {
        before: landmark_quality(&before, grid, weighting)?,
        after: landmark_quality(&after, grid, weighting)?,
    };
    let run = match &outcome {
        Outcome::Curves(o) => Run::of(o),
        Outcome::Closed(o) => Run::of(o),
        Outcome::Surfaces(o) => Run::of(o),
    };
    let (history, lambda_cut, initial, last, termination, seconds, n_shapes) = (
        run.history.to_vec(),
        run.lambda_cut,
        run.initial,
        run.last,
        run.termination,
        run.seconds,
        run.n_shapes,
    );
    let report = OptimizationReport {
        population: None,
        n_shapes,
        formulation: crate::covariance::formulation_name(options.formulation).into(),
        method: match curve_options.integration {
            Integration::Gauss(_) => "gauss",
            Integration::Midpoint(_) => "midpoint",
            Integration::Adaptive { .. } => "gauss-adaptive",
        }
        .into(),
        // The error-controlled rule has pieces, not a count per span: 0.
        points: curve_options.integration.points().unwrap_or(0),
        reparam_degree: sizes.0,
        reparam_coefficients: sizes.1,
        lambda_cut,
        initial_description_length: initial.description_length,
        final_description_length: last.description_length,
        iterations: history.len().saturating_sub(1),
        termination: termination.describe().into(),
        wall_seconds: seconds,
        eigenvalues_before: initial.eigenvalues.clone(),
        eigenvalues_after: last.eigenvalues.clone(),
        landmarks: sizes.2,
        quality_weighting: weighting_label.into(),
        compactness: BeforeAfter {
            before: quality.before.compactness.clone(),
            after: quality.after.compactness.clone(),
        },
        generalization: BeforeAfter {
            before: quality.before.generalization.clone(),
            after: quality.after.generalization.clone(),
        },
        specificity: BeforeAfter {
            before: quality.before.specificity.clone(),
            after: quality.after.specificity.clone(),
        },
        warm_start: options.warm_start,
        max_seconds: options.max_seconds,
        rule: options.rule_description(curve_options.integration, grid.is_some()),
        strategy: strategy(population, options, &curve_options),
        search_winner: match &outcome {
            Outcome::Curves(run) => run.start.clone(),
            _ => None,
        },
        search_runs: match &outcome {
            Outcome::Curves(run) if run.start.is_some() => Some(run.runs),
            _ => None,
        },
        lambda_cut_rule: match options.lambda_cut {
            Some(_) => "given (--lambda-cut)".into(),
            None => format!(
                "default (0.002 s)^2 = {}, s the RMS radius of the initial mean shape",
                Shown(lambda_cut)
            ),
        },
        alignment,
        notes,
    };
    Ok(Optimized {
        population: optimized,
        history,
        report,
        landmarks_before: before,
        landmarks_after: after,
        grid,
        quality,
        outcome,
    })
}
