//! Searches of the correspondence of open curves from several starts, each optimized to
//! convergence, the lowest description length kept.
//!
//! The description length (eq. 47a) of curves whose features lie far apart along the
//! parameter has many local minima, and one BFGS run from the identity
//! ([`Search::Local`]) stops in the nearest. An elastic registration of the shapes onto
//! their central shape ([`crate::register`]) puts matching features side by side wherever
//! they lie, and a run from there finds the valley the identity's run misses.
//!
//! - [`Search::Elastic`] runs, in parallel, from the identity and from the registration by
//!   square-root velocity, both at `lambda_cut`. Where the population is small
//!   ([`searches_wide`]: one evaluation samples at most [`WIDE_SAMPLES`] coordinates), it
//!   also runs from the tangent registrations onto the central and the first shape, from
//!   [`WIDE_RESTARTS`] seeded random warp, and from both registrations onto the central
//!   shape after a continuation from [`CONTINUATION_FACTOR`] `lambda_cut`: seven runs
//!   (nine of the optimizer) instead of two. Where these end more than [`RUGGED_SPREAD`]
//!   apart (the description length has separate valleys there), a second round runs
//!   every one of those starts, [`RUGGED_RESTARTS`] random warps in all and the two-piece
//!   fits of both registrations onto the central shape
//!   ([`crate::register::two_piece_start`]) under every schedule of [`RUGGED_FACTORS`] by
//!   L-BFGS of [`RUGGED_PAIRS`] pairs, and the identity, the registrations and the fits
//!   also by the options' minimizer (up to 73 runs), a fit's run kept only where a finer
//!   rule confirms it ([`HOP_CHECK_FACTOR`]). A third round,
//!   a basin hopping, follows: [`HOP_BATCHES`] batches, each of [`HOP_STARTS`] random
//!   perturbations of the lowest run so far ([`HOP_SPREAD`]), each run at `lambda_cut` by
//!   both minimizers, a hop kept only where a finer rule confirms it
//!   ([`HOP_CHECK_FACTOR`]): up to 169 runs in all. Each round and batch beyond the first
//!   starts only where a time limit has time left. The progress callback sees the
//!   identity's run as it goes, then the first run of each later round and batch (on one
//!   thread, all runs one after the other), so its records need not be the returned
//!   history when another run is kept.
//! - [`Search::Global`] runs, in parallel, from the identity, from both registrations
//!   onto the central shape (square-root velocity and tangent), from the tangent
//!   registration onto the first shape, and from `restarts` seeded random warps
//!   (log-increments of spread [`RESTART_SPREAD`]), each at `lambda_cut` and after a
//!   continuation from `100 lambda_cut` (one run at the larger value, then one at
//!   `lambda_cut` from its end): about ten times the work of one run.
//!
//! Both keep the run of lowest description length at `lambda_cut` (the first of equal
//! ones). Every run has the options' stopping rules. [`Search::Global`] gives the progress
//! callback the winning run's history at the end. The outcome's `initial` is the
//! objective at the identity, its history that of the winning run's last stage, and
//! [`crate::Optimization::start`] names the winning start.
//!
//! On the far-apart line-bump family (`splinessm_paper::LineBumpFamily`; the study in
//! `docs/optimization.md`) either lowers the description length reached on most members;
//! the wide default comes within 1 % of the best found by an expensive search (14 starts
//! under six schedules and two memories, 168 runs, or the default itself where lower) on
//! all of its first 120 members.

use std::panic::{self, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use splinessm_geometry::{BSplineCurve, CurveReparam, KnotVector};

use crate::curve_objective::Integration;
use crate::lbfgs::{Memory, Record, Stopping};
use crate::optimize::{optimize_curves_from, CurveOptimization, CurveOptions, OptimizeError};
use crate::register::{elastic_start_onto, reference_shape, two_piece_start, ElasticCost};

/// How the optimizer searches. `Search::default()` is [`Search::Local`], this engine's
/// default; the library facade (`splinessm::OptimizeOptions`) and the command line default
/// to [`Search::Elastic`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Search {
    /// One BFGS run from the start (the identity or a warm start).
    #[default]
    Local,
    /// Runs from the identity and from the elastic registration by square-root velocity
    /// onto the central shape and, for small populations ([`searches_wide`]), from the
    /// tangent registrations, a seeded random warp and after continuations, with a second
    /// round of more starts and schedules and a third of random hops from the lowest run
    /// where those end more than [`RUGGED_SPREAD`] apart; the lowest description length
    /// kept (open curves from the identity; see [`crate::search`]).
    Elastic,
    /// Several starts and two `lambda_cut` schedules, the lowest description length kept
    /// (open curves from the identity; see [`crate::search`]).
    Global {
        /// Seeded random starts besides the identity and the elastic ones.
        restarts: usize,
    },
}

/// The spread of the log-increments of the random starts of [`Search::Global`].
pub const RESTART_SPREAD: f64 = 0.6;

/// The factor of the continuation's first `lambda_cut` in [`Search::Global`] and
/// [`Search::Elastic`].
pub const CONTINUATION_FACTOR: f64 = 100.0;

/// The most sample coordinates of one evaluation (shapes x landmarks x dimension) for
/// which [`Search::Elastic`] runs wide ([`searches_wide`]; 32 planar curves of 64
/// landmarks). On the hands (40 curves of 126 landmarks, 10080 coordinates) a run from the
/// identity takes 514 iterations, from the tangent registration 1184 and after a
/// continuation about 3600: the wide search would take four times the hands' budget of
/// 2 s, and end no lower.
pub const WIDE_SAMPLES: usize = 4096;

/// The unwinding payload that stops the elastic run of [`Search::Elastic`] when the
/// identity's run was interrupted.
struct Cancelled;

/// The seed of the random starts.
const SEED: u64 = 0x5eed;

/// Seeded random starts of the wide [`Search::Elastic`] (at `lambda_cut`): on the
/// far-apart family the first brings members 16 and 23 within 1 % of the best found.
pub const WIDE_RESTARTS: usize = 1;

/// The relative spread of the first round's description lengths (largest over smallest,
/// less one) above which the wide [`Search::Elastic`] runs a second round: runs that end
/// that far apart lie in separate valleys, and a deeper one may lie where none of them
/// went. On the paper's line-bump (Sec. 6.4.1) the first round's runs end within 0.3 % of
/// each other and no second round runs; on the far-apart family they spread by more on
/// 108 of its first 120 members (on the other twelve the first round is within 1 % of the
/// best found).
pub const RUGGED_SPREAD: f64 = 0.01;

/// Seeded random warps of the second round of the wide [`Search::Elastic`], the first
/// round's [`WIDE_RESTARTS`] included (the global search's first ones).
pub const RUGGED_RESTARTS: usize = 6;

/// The schedules of the second round of the wide [`Search::Elastic`]: at `lambda_cut`, and
/// after a continuation from 10, 100 and 1000 times it. Every start of the round runs under
/// each (the runs of the first round are not repeated).
pub const RUGGED_FACTORS: [Option<f64>; 4] = [None, Some(10.0), Some(100.0), Some(1000.0)];

/// The pairs of L-BFGS by which the second round of the wide [`Search::Elastic`] runs
/// every start (the identity and the registrations also by the options' minimizer, the
/// random warps by L-BFGS only). From the same start the limited memory often descends
/// into another valley than the full inverse Hessian (on member 34 of the far-apart
/// family only runs by L-BFGS came within 1 % of the best found).
pub const RUGGED_PAIRS: usize = 10;

/// Batches of the third round of the wide [`Search::Elastic`], a basin hopping: each batch
/// perturbs the run of lowest description length so far [`HOP_STARTS`] ways (every shape
/// but the first through its own random warp of spread [`HOP_SPREAD`]) and runs each
/// perturbation at `lambda_cut` by the options' minimizer and by L-BFGS of
/// [`RUGGED_PAIRS`] pairs; a hop replaces the lowest run where a finer rule confirms it
/// ([`HOP_CHECK_FACTOR`]), and the next batch starts from the lowest run then. It runs
/// where the second round does, after it. On the far-apart family it and the second
/// round's two-piece fits lower the description length on 100 of the 108 members where
/// they run, and bring the four that the first two rounds left more than 1 % above the
/// best found within 1 % (all 120).
pub const HOP_BATCHES: usize = 12;

/// The perturbations of one batch of the third round of the wide [`Search::Elastic`]
/// ([`HOP_BATCHES`]).
pub const HOP_STARTS: usize = 4;

/// The spread of the log-increments of the random warps ([`random_reparam`]) by which the
/// third round of the wide [`Search::Elastic`] perturbs the lowest run: larger than the
/// random starts' [`RESTART_SPREAD`], as a hop must leave the valley it starts in (on the
/// hard members of the far-apart family 0.6 brought fewer within 1 % than 1.0).
pub const HOP_SPREAD: f64 = 1.0;

/// The share of the identity's coefficients (the Greville abscissae) in a hop's start
/// ([`hop_starts`]): it keeps the coefficients strictly increasing where the lowest run's
/// have nearly equal neighbours.
const HOP_IDENTITY_SHARE: f64 = 1e-3;

/// A random increasing reparameterization on `knots`: increments `exp(sigma N(0, 1))`,
/// normalized, from `rng`.
pub fn random_reparam(rng: &mut ChaCha8Rng, knots: &KnotVector, sigma: f64) -> CurveReparam {
    let mut normal = || {
        // Box-Muller from two uniform numbers in (0, 1] and [0, 1).
        let u1 = ((rng.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64;
        let u2 = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    };
    let increments: Vec<f64> = (1..knots.n_basis())
        .map(|_| (sigma * normal()).exp())
        .collect();
    let total: f64 = increments.iter().sum();
    let mut b = Vec::with_capacity(knots.n_basis());
    let mut acc = 0.0;
    b.push(0.0);
    for d in &increments[..increments.len() - 1] {
        acc += d / total;
        b.push(acc);
    }
    b.push(1.0);
    CurveReparam::try_new(knots.clone(), b).expect("positive increments")
}

/// One run from `start` at `lambda_cut`, after a first run at `factor lambda_cut` when a
/// factor is given; `report` sees the records of both.
fn run_schedule(
    curves: &[BSplineCurve],
    start: &[Option<CurveReparam>],
    local: &CurveOptions,
    lambda_cut: f64,
    factor: Option<f64>,
    report: &mut dyn FnMut(&Record),
) -> Result<CurveOptimization, OptimizeError> {
    let at = |l: f64| CurveOptions {
        lambda_cut: Some(l),
        ..local.clone()
    };
    let mut from = start.to_vec();
    if let Some(f) = factor {
        let first = optimize_curves_from(curves.to_vec(), &from, &at(f * lambda_cut), report)?;
        from = first.reparams.into_iter().map(Some).collect();
    }
    optimize_curves_from(curves.to_vec(), &from, &at(lambda_cut), report)
}

/// The name of a run of a search from the start named `start` under `factor` (and
/// `memory`, where it is not the options' own).
fn scheduled(start: &str, factor: Option<f64>, memory: Option<Memory>) -> String {
    let at = match factor {
        None => format!("{start}, at lambda_cut"),
        Some(f) => format!("{start}, after {f} lambda_cut"),
    };
    match memory {
        Some(Memory::Limited { pairs }) => format!("{at}, by L-BFGS of {pairs} pairs"),
        _ => at,
    }
}

/// The objective at the identity and the `lambda_cut` every run of a search shares: a run
/// of no iteration.
fn probe(
    curves: &[BSplineCurve],
    local: &CurveOptions,
) -> Result<CurveOptimization, OptimizeError> {
    optimize_curves_from(
        curves.to_vec(),
        &[],
        &CurveOptions {
            stopping: Stopping {
                max_iterations: 0,
                ..local.stopping
            },
            ..local.clone()
        },
        &mut |_| {},
    )
}

/// The elastic start of `curves` by `cost` onto their central shape, and its name.
fn elastic(
    curves: &[BSplineCurve],
    knots: &KnotVector,
    cost: ElasticCost,
) -> Result<(String, Vec<Option<CurveReparam>>), OptimizeError> {
    elastic_onto(curves, knots, cost, reference_shape(curves, cost))
}

/// The elastic start of `curves` by `cost` onto shape `reference`, and its name.
fn elastic_onto(
    curves: &[BSplineCurve],
    knots: &KnotVector,
    cost: ElasticCost,
    reference: usize,
) -> Result<(String, Vec<Option<CurveReparam>>), OptimizeError> {
    let start = elastic_start_onto(curves, knots, cost, reference)?;
    let by = match cost {
        ElasticCost::SquareRootVelocity => "square-root velocity",
        ElasticCost::Tangent => "tangent",
    };
    Ok((
        format!("the elastic registration by {by} onto shape {reference}"),
        start.into_iter().map(Some).collect(),
    ))
}

/// The options' reparameterization knots.
fn reparam_knots(options: &CurveOptions) -> Result<KnotVector, OptimizeError> {
    KnotVector::uniform(options.reparam_degree, options.reparam_coefficients)
        .map_err(|e| OptimizeError::Options(e.to_string()))
}

/// The options of one run of a search.
fn local_options(options: &CurveOptions) -> CurveOptions {
    CurveOptions {
        search: Search::Local,
        ..options.clone()
    }
}

/// The lower description length of `a` and `b` (`a` when equal, `b` when only `b`'s is a
/// number).
fn lower(a: CurveOptimization, b: CurveOptimization) -> CurveOptimization {
    let (da, db) = (a.last.description_length, b.last.description_length);
    if db.is_finite() && (db < da || da.is_nan()) {
        b
    } else {
        a
    }
}

/// Sets the flag when dropped armed: the identity's run of [`Search::Elastic`] ended by an
/// error or a panic (an interrupt of `progress`), and the elastic run should stop too.
struct CancelOnExit<'a> {
    flag: &'a AtomicBool,
    armed: bool,
}

impl Drop for CancelOnExit<'_> {
    fn drop(&mut self) {
        if self.armed {
            self.flag.store(true, Ordering::Relaxed);
        }
    }
}

/// Whether [`Search::Elastic`] runs wide (also from the tangent registrations and a random
/// warp, and both registrations onto the central shape after a continuation from
/// [`CONTINUATION_FACTOR`] `lambda_cut`): where one evaluation samples at most
/// [`WIDE_SAMPLES`] coordinates in all (mid-point rules only).
pub fn searches_wide(n_shapes: usize, dim: usize, integration: Integration) -> bool {
    match integration {
        Integration::Midpoint(n) => n_shapes
            .checked_mul(n)
            .and_then(|v| v.checked_mul(dim))
            .is_some_and(|v| v <= WIDE_SAMPLES),
        Integration::Gauss(_) | Integration::Adaptive { .. } => false,
    }
}

/// A run of a search: its start (an index), the factor of its continuation, and the
/// memory of its minimizer where it is not the options' own.
type Task = (usize, Option<f64>, Option<Memory>);

/// A named start of a search, or why it could not be made.
type Start = Result<(String, Vec<Option<CurveReparam>>), OptimizeError>;

/// The starts of a search besides the identity, each with whether [`Search::Elastic`] also
/// runs it after a continuation: the registration by square-root velocity onto the central
/// shape (continued when `wide`) and, when `wide`, the tangent registration onto the
/// central shape (continued) and onto the first shape (where the central shape is
/// another), and `restarts` seeded random warps ([`random_starts`]). The registrations run
/// in parallel. [`Search::Elastic`] takes them narrow or wide with [`WIDE_RESTARTS`],
/// [`Search::Global`] wide with its own restarts.
fn registered_starts(
    curves: &[BSplineCurve],
    knots: &KnotVector,
    wide: bool,
    restarts: usize,
) -> Vec<(Start, bool)> {
    let srv = || elastic(curves, knots, ElasticCost::SquareRootVelocity);
    if !wide {
        return vec![(srv(), false)];
    }
    let tangent = || {
        let reference = reference_shape(curves, ElasticCost::Tangent);
        let onto = |r| elastic_onto(curves, knots, ElasticCost::Tangent, r);
        if reference == 0 {
            vec![(onto(0), true)]
        } else {
            let (central, first) = rayon::join(|| onto(reference), || onto(0));
            vec![(central, true), (first, false)]
        }
    };
    let (first, tangents) = rayon::join(srv, tangent);
    let mut starts = vec![(first, true)];
    starts.extend(tangents);
    starts.extend(
        random_starts(curves.len(), knots, restarts)
            .into_iter()
            .map(|start| (Ok(start), false)),
    );
    starts
}

/// The runs of [`Search::Elastic`] besides the identity's, as (start, continuation
/// factor): every start at `lambda_cut`, and those marked also after a continuation.
fn elastic_tasks(starts: &[(Start, bool)]) -> Vec<(usize, Option<f64>)> {
    starts
        .iter()
        .enumerate()
        .flat_map(|(k, &(_, continued))| {
            std::iter::once((k, None)).chain(continued.then_some((k, Some(CONTINUATION_FACTOR))))
        })
        .collect()
}

/// `count` seeded random starts ([`random_reparam`] of spread [`RESTART_SPREAD`] for every
/// shape but the first), named "random start 1", "random start 2", ...: the same for
/// [`Search::Elastic`] and [`Search::Global`].
fn random_starts(
    n_shapes: usize,
    knots: &KnotVector,
    count: usize,
) -> Vec<(String, Vec<Option<CurveReparam>>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    (0..count)
        .map(|r| {
            let start = (0..n_shapes)
                .map(|i| (i > 0).then(|| random_reparam(&mut rng, knots, RESTART_SPREAD)))
                .collect();
            (format!("random start {}", r + 1), start)
        })
        .collect()
}

/// The runs of a round of a search: each the name of its start and schedule, and its
/// outcome.
type Runs = Vec<Result<(String, CurveOptimization), OptimizeError>>;

/// A progress callback for the runs beside the one on this thread: `None` when they run
/// on the thread pool (where only the cancel flag is seen), the caller's own on one thread.
type Beside<'a> = Option<&'a mut dyn FnMut(&Record)>;

/// Runs `first` on this thread with `progress`, and `rest` beside it on the thread pool
/// (given `None`); on one thread, `first` and then `rest`, both with `progress` (`rest`
/// only when `first` succeeded). When `first` panics (an interrupt raised by `progress`),
/// or fails and `cancel_on_error` is set, `cancel` is raised and `rest`'s runs stop at
/// their next step.
fn beside<A, B: Send>(
    cancel: &AtomicBool,
    cancel_on_error: bool,
    progress: &mut dyn FnMut(&Record),
    first: impl FnOnce(&mut dyn FnMut(&Record)) -> Result<A, OptimizeError>,
    rest: impl FnOnce(Beside) -> B + Send,
) -> (Result<A, OptimizeError>, Option<std::thread::Result<B>>) {
    if rayon::current_num_threads() < 2 {
        let a = first(progress);
        if a.is_err() && cancel_on_error {
            return (a, None);
        }
        let b = panic::catch_unwind(AssertUnwindSafe(|| rest(Some(progress))));
        return (a, Some(b));
    }
    let mut b = None;
    let a = rayon::in_place_scope(|scope| {
        scope.spawn(|_| b = Some(panic::catch_unwind(AssertUnwindSafe(|| rest(None)))));
        let mut guard = CancelOnExit {
            flag: cancel,
            armed: true,
        };
        let a = first(progress);
        guard.armed = a.is_err() && cancel_on_error;
        a
    });
    (a, b)
}

/// The relative spread of the description lengths of `runs` (largest over smallest, less
/// one; 0 when fewer than two are numbers).
fn spread(runs: impl IntoIterator<Item = f64>) -> f64 {
    let (lo, hi) = runs
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo < hi && lo > 0.0 {
        hi / lo - 1.0
    } else {
        0.0
    }
}

/// The two-piece fit ([`two_piece_start`]) of the registration start `start` named `name`,
/// and its name.
fn two_piece(name: &str, start: &[Option<CurveReparam>], knots: &KnotVector) -> Start {
    let maps: Vec<CurveReparam> = start
        .iter()
        .cloned()
        .collect::<Option<_>>()
        .ok_or_else(|| OptimizeError::Options(format!("{name} leaves a shape without a map")))?;
    let fit = two_piece_start(&maps, knots).map_err(|e| OptimizeError::Options(e.to_string()))?;
    Ok((
        format!("the two-piece fit of {name}"),
        fit.into_iter().map(Some).collect(),
    ))
}

/// The runs of the second round of the wide [`Search::Elastic`]: every start (of
/// `n_starts`) under every schedule of [`RUGGED_FACTORS`] by L-BFGS of [`RUGGED_PAIRS`]
/// pairs, and the starts not in `random` (the identity, the registrations and their
/// fits) also by the options' minimizer, less the runs in `done`.
fn second_round_tasks(
    n_starts: usize,
    random: &[usize],
    done: &[(usize, Option<f64>)],
) -> Vec<Task> {
    let limited = Some(Memory::Limited {
        pairs: RUGGED_PAIRS,
    });
    (0..n_starts)
        .flat_map(|s| RUGGED_FACTORS.iter().map(move |&f| (s, f)))
        .flat_map(|(s, f)| {
            let own = (!random.contains(&s) && !done.contains(&(s, f))).then_some((s, f, None));
            own.into_iter().chain([(s, f, limited)])
        })
        .collect()
}

/// The `count` starts of batch `batch` of the third round of the wide [`Search::Elastic`]
/// ([`HOP_BATCHES`]) from `from`, the reparameterizations of the lowest run so far: every
/// shape but the first gets the coefficients `b_k` of its `R_i` mapped through its own
/// random warp `w` ([`random_reparam`] of spread [`HOP_SPREAD`], drawn from `rng`), as
/// `(1 - s) w(b_k) + s g_k` with `g_k` the Greville abscissae and `s` a thousandth, which
/// keeps them strictly increasing from 0 to 1 (eq. 32). Named "hop B.K" (from 1).
fn hop_starts(
    from: &[CurveReparam],
    knots: &KnotVector,
    rng: &mut ChaCha8Rng,
    batch: usize,
    count: usize,
) -> Vec<Start> {
    (0..count)
        .map(|k| {
            let start = from
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    if i == 0 {
                        return Ok(Some(r.clone()));
                    }
                    let warp = random_reparam(rng, knots, HOP_SPREAD);
                    let coefficients: Vec<f64> = r
                        .coefficients()
                        .iter()
                        .zip(r.knots().greville())
                        .map(|(&b, g)| {
                            (1.0 - HOP_IDENTITY_SHARE) * warp.eval(b) + HOP_IDENTITY_SHARE * g
                        })
                        .collect();
                    CurveReparam::try_new(r.knots().clone(), coefficients)
                        .map(Some)
                        .map_err(|e| OptimizeError::Options(e.to_string()))
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok((
                format!(
                    "hop {}.{} (a random warp of the lowest run so far)",
                    batch + 1,
                    k + 1
                ),
                start,
            ))
        })
        .collect()
}

/// The runs of a batch of the third round of the wide [`Search::Elastic`]: each of
/// `count` starts at `lambda_cut`, by the options' minimizer and by L-BFGS of
/// [`RUGGED_PAIRS`] pairs.
fn hop_tasks(count: usize) -> Vec<Task> {
    let limited = Some(Memory::Limited {
        pairs: RUGGED_PAIRS,
    });
    (0..count)
        .flat_map(|k| [(k, None, None), (k, None, limited)])
        .collect()
}

/// The description length and the reparameterizations of the run of lowest description
/// length in `runs` (the first of equal ones; numbers only).
fn lowest_run(runs: &Runs) -> Option<(f64, Vec<CurveReparam>)> {
    let mut best: Option<&CurveOptimization> = None;
    for (_, run) in runs.iter().filter_map(|r| r.as_ref().ok()) {
        let dl = run.last.description_length;
        if dl.is_finite() && best.is_none_or(|b| dl < b.last.description_length) {
            best = Some(run);
        }
    }
    best.map(|b| (b.last.description_length, b.reparams.clone()))
}

/// The hop of `runs` that replaces the lowest run so far (of description length `dl`, and
/// `checked` by the finer rule of [`HOP_CHECK_FACTOR`]), with its own description length
/// by `check`: the lowest of those below `dl` that `check` also puts below `checked` (the
/// first of equal ones); `check` is evaluated in that order until one passes.
fn confirmed_hop(
    runs: Vec<(String, CurveOptimization)>,
    dl: f64,
    checked: f64,
    check: impl Fn(&[CurveReparam]) -> f64,
) -> Option<((String, CurveOptimization), f64)> {
    let mut lower: Vec<(String, CurveOptimization)> = runs
        .into_iter()
        .filter(|(_, run)| run.last.description_length < dl)
        .collect();
    lower.sort_by(|a, b| {
        a.1.last
            .description_length
            .total_cmp(&b.1.last.description_length)
    });
    lower
        .into_iter()
        .map(|run| {
            let confirmed = check(&run.1.reparams);
            (run, confirmed)
        })
        .find(|(_, confirmed)| *confirmed < checked)
}

/// The lowest run so far of the wide [`Search::Elastic`]: its description length, its
/// reparameterizations, and its description length by the finer rule of
/// [`HOP_CHECK_FACTOR`].
type Lowest = (f64, Vec<CurveReparam>, f64);

/// Keeps the run of `candidates` (the runs of the two-piece fits, or of a batch of hops)
/// that [`confirmed_hop`] picks against `lowest`: it joins `all` and becomes the lowest.
/// Nothing is kept where `lowest` is unknown or the finer rule could not evaluate it.
/// Returns how many candidates were left out (compared, but not among `all`).
fn keep_confirmed(
    lowest: &mut Option<Lowest>,
    candidates: Vec<(String, CurveOptimization)>,
    check: impl Fn(&[CurveReparam]) -> f64,
    all: &mut Runs,
) -> usize {
    let count = candidates.len();
    let Some(&(dl, _, checked)) = lowest.as_ref().filter(|(_, _, c)| c.is_finite()) else {
        return count;
    };
    let Some((run, confirmed)) = confirmed_hop(candidates, dl, checked, check) else {
        return count;
    };
    *lowest = Some((
        run.1.last.description_length,
        run.1.reparams.clone(),
        confirmed,
    ));
    all.push(Ok(run));
    count - 1
}

/// The finer rule by which a hop of the third round of the wide [`Search::Elastic`] is
/// confirmed: the options' mid-point rule with this many times its landmarks. A hop can
/// squeeze a feature of a shape between the rule's landmarks, where the rule no longer
/// sees it, and its description length falls for that reason alone: on member 43 of the
/// far-apart family such a run ended 4 % below the first two rounds' result by the
/// default 64 landmarks and 10 % above it by the error-controlled covariance. A hop is
/// kept only where the finer rule also ranks it below the lowest run so far.
pub const HOP_CHECK_FACTOR: usize = 16;

/// The description length of `curves` under `reparams` at `at`'s `lambda_cut` by the
/// finer rule of [`HOP_CHECK_FACTOR`] (`at`'s own rule where it is not a mid-point rule);
/// NaN where it cannot be evaluated.
fn checked_description_length(
    curves: &[BSplineCurve],
    reparams: &[CurveReparam],
    at: &CurveOptions,
) -> f64 {
    let integration = match at.integration {
        Integration::Midpoint(n) => Integration::Midpoint(n.saturating_mul(HOP_CHECK_FACTOR)),
        other => other,
    };
    let from: Vec<Option<CurveReparam>> = reparams.iter().cloned().map(Some).collect();
    let options = CurveOptions {
        integration,
        stopping: Stopping {
            max_iterations: 0,
            ..at.stopping
        },
        ..at.clone()
    };
    optimize_curves_from(curves.to_vec(), &from, &options, &mut |_| {})
        .map_or(f64::NAN, |run| run.last.description_length)
}

/// [`Search::Elastic`] of `curves` from the identity (see [`crate::search`]).
///
/// With two threads or more, the identity's run goes on this thread with `progress`, and
/// the registrations and their runs beside it on the thread pool; when the identity's run
/// ends by an error or a panic (an interrupt raised by `progress`), the others stop at
/// their next step. A second round (wide, where the first round's runs end more than
/// [`RUGGED_SPREAD`] apart) and each batch of the third run their first run on this
/// thread with `progress` and the others beside it. On one thread they run one after the
/// other, all seen by `progress`. Either way the outcome is the same. When a
/// registration's runs fail, the others' are compared, and where the identity's run is
/// kept its name says why.
pub(crate) fn elastic_curves(
    curves: Vec<BSplineCurve>,
    options: &CurveOptions,
    progress: &mut dyn FnMut(&Record),
) -> Result<CurveOptimization, OptimizeError> {
    let begun = std::time::Instant::now();
    let local = local_options(options);
    let probe = probe(&curves, &local)?;
    let lambda_cut = probe.lambda_cut;
    let at = CurveOptions {
        lambda_cut: Some(lambda_cut),
        ..local
    };
    let knots = reparam_knots(options)?;
    let dim = curves.first().map_or(1, BSplineCurve::dim);
    let wide = searches_wide(curves.len(), dim, options.integration);
    let cancel = AtomicBool::new(false);
    let stop_if_cancelled = || {
        if cancel.load(Ordering::Relaxed) {
            panic::resume_unwind(Box::new(Cancelled));
        }
    };
    // What is left of the time limit.
    let left = || CurveOptions {
        stopping: Stopping {
            max_seconds: at
                .stopping
                .max_seconds
                .map(|t| (t - begun.elapsed().as_secs_f64()).max(0.0)),
            ..at.stopping
        },
        ..at.clone()
    };
    let run_task =
        |starts: &[Start], (s, factor, memory): Task, report: &mut dyn FnMut(&Record)| {
            stop_if_cancelled();
            let (name, start) = starts[s].as_ref().map_err(Clone::clone)?;
            let options = CurveOptions {
                memory: memory.unwrap_or(at.memory),
                ..left()
            };
            run_schedule(&curves, start, &options, lambda_cut, factor, report)
                .map(|run| (scheduled(name, factor, memory), run))
        };
    let run_tasks = |starts: &[Start], tasks: &[Task], report: Beside| -> Runs {
        match report {
            Some(report) => tasks
                .iter()
                .map(|&task| run_task(starts, task, report))
                .collect(),
            None => tasks
                .par_iter()
                .map(|&task| run_task(starts, task, &mut |_| stop_if_cancelled()))
                .collect(),
        }
    };
    // The first round: the identity here, the registrations and their runs beside it.
    let (identity, others) = beside(
        &cancel,
        true,
        progress,
        |report| optimize_curves_from(curves.clone(), &[], &at, report),
        |report| {
            stop_if_cancelled();
            let starts = registered_starts(&curves, &knots, wide, WIDE_RESTARTS);
            let tasks: Vec<Task> = elastic_tasks(&starts)
                .into_iter()
                .map(|(s, f)| (s, f, None))
                .collect();
            let starts: Vec<Start> = starts.into_iter().map(|(start, _)| start).collect();
            let runs = run_tasks(&starts, &tasks, report);
            (starts, tasks, runs)
        },
    );
    let identity = identity?;
    let (starts, tasks, runs) = match others.expect("the first round ran beside the identity") {
        Ok(done) => done,
        Err(payload) => panic::resume_unwind(payload),
    };
    let mut all: Runs = vec![Ok(("the identity".to_string(), identity))];
    all.extend(runs);
    let first_round = spread(
        all.iter()
            .filter_map(|r| r.as_ref().ok())
            .map(|(_, run)| run.last.description_length),
    );
    let time_left = || {
        at.stopping
            .max_seconds
            .is_none_or(|t| begun.elapsed().as_secs_f64() < t)
    };
    // A round beyond the first: its first run here with `progress`, the others beside it.
    let round = |starts: &[Start], tasks: &[Task], progress: &mut dyn FnMut(&Record)| {
        let Some((&head, tail)) = tasks.split_first() else {
            return Ok(Vec::new());
        };
        let (first, others) = beside(
            &cancel,
            false,
            progress,
            |report| Ok(run_task(starts, head, report)),
            |report| run_tasks(starts, tail, report),
        );
        let mut runs: Runs = vec![first?];
        match others.expect("the round ran beside its first run") {
            Ok(rest) => runs.extend(rest),
            Err(payload) => panic::resume_unwind(payload),
        }
        Ok::<Runs, OptimizeError>(runs)
    };
    let rugged = wide && first_round > RUGGED_SPREAD;
    // The third round's runs that were compared but not kept among `all`, and the first
    // error of its runs.
    let mut unlisted = 0;
    let mut failure = None;
    if rugged && time_left() {
        // The second round: the identity (start 0), the first round's starts, more random
        // warps and the two-piece fits of the registrations onto the central shape (those
        // the first round continued), under every schedule of `RUGGED_FACTORS`.
        let mut starts2: Vec<Start> = vec![Ok(("the identity".into(), vec![None; curves.len()]))];
        let fits: Vec<Start> = tasks
            .iter()
            .filter(|&&(_, factor, _)| factor.is_some())
            .filter_map(|&(s, _, _)| starts[s].as_ref().ok())
            .map(|(name, start)| two_piece(name, start, &knots))
            .collect();
        starts2.extend(starts);
        let done: Vec<(usize, Option<f64>)> = std::iter::once((0, None))
            .chain(tasks.iter().map(|&(s, f, _)| (s + 1, f)))
            .collect();
        let mut random: Vec<usize> = vec![starts2.len() - WIDE_RESTARTS];
        let fitted = starts2.len()..starts2.len() + fits.len();
        starts2.extend(fits);
        random.extend(starts2.len()..starts2.len() + RUGGED_RESTARTS - WIDE_RESTARTS);
        starts2.extend(
            random_starts(curves.len(), &knots, RUGGED_RESTARTS)
                .into_iter()
                .skip(WIDE_RESTARTS)
                .map(Ok),
        );
        let tasks2 = second_round_tasks(starts2.len(), &random, &done);
        let runs = round(&starts2, &tasks2, progress)?;
        // The fits' runs are kept, as the third round's hops, only where the finer rule
        // confirms them.
        let mut fit_runs = Vec::new();
        for (task, run) in tasks2.iter().zip(runs) {
            match run {
                Ok(run) if fitted.contains(&task.0) => fit_runs.push(run),
                run => all.push(run),
            }
        }
        let check = |reparams: &[CurveReparam]| checked_description_length(&curves, reparams, &at);
        let mut lowest = lowest_run(&all).map(|(dl, reparams)| {
            let checked = check(&reparams);
            (dl, reparams, checked)
        });
        unlisted += keep_confirmed(&mut lowest, fit_runs, check, &mut all);
        // The third round: batches of hops from the lowest run so far, a hop kept only where
        // the finer rule confirms it.
        let mut rng = ChaCha8Rng::seed_from_u64(SEED + 1);
        for batch in 0..HOP_BATCHES {
            // (No hop can be confirmed where the finer rule cannot evaluate the lowest run.)
            let Some((_, from, _)) = lowest
                .as_ref()
                .filter(|(_, _, checked)| checked.is_finite() && time_left())
            else {
                break;
            };
            let starts3 = hop_starts(from, &knots, &mut rng, batch, HOP_STARTS);
            let runs = round(&starts3, &hop_tasks(HOP_STARTS), progress)?;
            let finished: Vec<(String, CurveOptimization)> = runs
                .into_iter()
                .filter_map(|run| match run {
                    Ok(run) => Some(run),
                    Err(e) => {
                        failure = failure.take().or(Some(e));
                        None
                    }
                })
                .collect();
            unlisted += keep_confirmed(&mut lowest, finished, check, &mut all);
        }
    }
    let mut best: Option<CurveOptimization> = None;
    let mut compared = unlisted;
    for run in all {
        match run {
            Ok((name, run)) => {
                compared += 1;
                let run = CurveOptimization {
                    start: Some(name),
                    ..run
                };
                best = Some(match best {
                    None => run,
                    Some(b) => lower(b, run),
                });
            }
            Err(e) => failure = failure.or(Some(e)),
        }
    }
    let mut best = best.expect("the identity's run is among the runs");
    if let (Some(e), Some("the identity")) = (&failure, best.start.as_deref()) {
        best.start = Some(format!(
            "the identity (a run from an elastic registration could not be made: {e})"
        ));
    }
    best.initial = probe.initial;
    best.seconds = begun.elapsed().as_secs_f64();
    best.runs = compared;
    Ok(best)
}

/// [`Search::Global`] of `curves` from the identity (see [`crate::search`]); `progress`
/// gets the winning run's history at the end.
pub(crate) fn global_curves(
    curves: Vec<BSplineCurve>,
    options: &CurveOptions,
    restarts: usize,
    progress: &mut dyn FnMut(&Record),
) -> Result<CurveOptimization, OptimizeError> {
    let begun = std::time::Instant::now();
    let local = local_options(options);
    let probe = probe(&curves, &local)?;
    let lambda_cut = probe.lambda_cut;
    let knots = reparam_knots(options)?;
    // The identity, the wide search's registrations and `restarts` random warps; the first
    // registration that could not be made is the search's error.
    let mut starts: Vec<(String, Vec<Option<CurveReparam>>)> =
        vec![("the identity".into(), vec![None; curves.len()])];
    for (start, _) in registered_starts(&curves, &knots, true, restarts) {
        starts.push(start?);
    }
    let tasks: Vec<(usize, Option<f64>)> = (0..starts.len())
        .flat_map(|s| [(s, None), (s, Some(CONTINUATION_FACTOR))])
        .collect();
    let runs: Vec<Result<CurveOptimization, OptimizeError>> = tasks
        .par_iter()
        .map(|&(s, factor)| {
            run_schedule(
                &curves,
                &starts[s].1,
                &local,
                lambda_cut,
                factor,
                &mut |_| {},
            )
        })
        .collect();
    let mut best: Option<(usize, CurveOptimization)> = None;
    let mut error = None;
    let compared = runs.iter().filter(|r| r.is_ok()).count();
    for (k, run) in runs.into_iter().enumerate() {
        match run {
            Ok(run) => {
                let better = best
                    .as_ref()
                    .is_none_or(|(_, b)| run.last.description_length < b.last.description_length);
                if better && run.last.description_length.is_finite() {
                    best = Some((k, run));
                }
            }
            Err(e) => error = error.or(Some(e)),
        }
    }
    let Some((k, mut best)) = best else {
        return Err(error.unwrap_or_else(|| {
            OptimizeError::Options("no run of the global search finished".into())
        }));
    };
    let (s, factor) = tasks[k];
    best.start = Some(scheduled(&starts[s].0, factor, None));
    best.initial = probe.initial;
    best.seconds = begun.elapsed().as_secs_f64();
    best.runs = compared;
    for record in &best.history {
        progress(record);
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_search_is_wide_up_to_its_sample_count_by_mid_points_only() {
        // 32 planar curves of 64 landmarks: 4096 coordinates.
        assert!(searches_wide(32, 2, Integration::Midpoint(64)));
        assert!(!searches_wide(33, 2, Integration::Midpoint(64)));
        assert!(!searches_wide(4, 2, Integration::Gauss(4)));
        assert!(!searches_wide(usize::MAX, 2, Integration::Midpoint(64)));
        let knots = KnotVector::uniform(2, 16).unwrap();
        let start = |continued| (Ok(("a start".to_string(), Vec::new())), continued);
        assert_eq!(elastic_tasks(&[start(false)]), vec![(0, None)]);
        let c = Some(CONTINUATION_FACTOR);
        assert_eq!(
            elastic_tasks(&[start(true), start(false), start(true)]),
            vec![(0, None), (0, c), (1, None), (2, None), (2, c)]
        );
        // The second round: every start under every schedule, the first round's runs not
        // repeated, the random warps (from start 2 on) by L-BFGS under all four.
        let done = [(0, None), (1, None), (1, c)];
        let second = second_round_tasks(3, &[2], &done);
        let limited = Some(Memory::Limited {
            pairs: RUGGED_PAIRS,
        });
        // By the options' minimizer: 3 + 2 runs of the first two starts; by L-BFGS: every
        // start under every schedule.
        assert_eq!(second.len(), 3 + 2 + 3 * 4);
        for &(s, f, memory) in &second {
            assert!(memory.is_some() || s < 2, "{s} {f:?}");
            assert!(
                memory.is_some() || !done.contains(&(s, f)),
                "{s} {f:?} ran twice"
            );
        }
        assert!(second.contains(&(2, None, limited)));
        assert!(second.contains(&(0, None, limited)));
        assert!(second.contains(&(0, Some(1000.0), None)));
        assert!(!second.contains(&(2, None, None)));
        // The spread of the first round: largest over smallest less one, numbers only.
        assert!((spread([2.0, 2.04, f64::NAN, 2.01]) - 0.02).abs() < 1e-12);
        assert_eq!(spread([3.0]), 0.0);
        assert_eq!(spread([f64::NAN, f64::INFINITY]), 0.0);
        assert_eq!(
            scheduled("random start 2", Some(10.0), limited),
            "random start 2, after 10 lambda_cut, by L-BFGS of 10 pairs"
        );
        // The third round: every hop start at lambda_cut by both memories.
        assert_eq!(
            hop_tasks(2),
            vec![
                (0, None, None),
                (0, None, limited),
                (1, None, None),
                (1, None, limited)
            ]
        );
        // The wide search's random start is the global search's first.
        let wide = random_starts(4, &knots, WIDE_RESTARTS);
        let global = random_starts(4, &knots, 2);
        assert_eq!(wide[0], global[0]);
        assert_eq!(wide[0].0, "random start 1");
    }

    #[test]
    fn hops_perturb_every_shape_but_the_first_into_increasing_maps_by_the_seed() {
        let knots = KnotVector::uniform(2, 16).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        // A lowest run with nearly equal neighbouring coefficients.
        let mut b = knots.greville();
        b[5] = b[4] + 1e-15;
        let squeezed = CurveReparam::try_new(knots.clone(), b).unwrap();
        let from = vec![
            CurveReparam::identity(2, 16).unwrap(),
            squeezed.clone(),
            squeezed,
        ];
        let starts = hop_starts(&from, &knots, &mut rng, 2, 3);
        assert_eq!(starts.len(), 3);
        let mut seen = Vec::new();
        for (k, start) in starts.iter().enumerate() {
            let (name, start) = start.as_ref().unwrap();
            assert!(name.starts_with(&format!("hop 3.{}", k + 1)), "{name}");
            assert_eq!(start.len(), 3);
            assert_eq!(
                start[0].as_ref(),
                Some(&from[0]),
                "the first shape keeps its map"
            );
            for r in start.iter().skip(1) {
                let c = r.as_ref().unwrap().coefficients();
                assert_eq!((c[0], c[c.len() - 1]), (0.0, 1.0));
                let least = c
                    .windows(2)
                    .map(|w| w[1] - w[0])
                    .fold(f64::INFINITY, f64::min);
                // At least a thousandth of the identity's increments (1 / 14 here).
                assert!(least >= 0.999e-3 / 14.0, "{least}");
                seen.push(c.to_vec());
            }
        }
        // Every shape of every start has its own warp.
        for (i, a) in seen.iter().enumerate() {
            for b in &seen[i + 1..] {
                assert_ne!(a, b);
            }
        }
        // The same seed, the same starts.
        let again = hop_starts(&from, &knots, &mut ChaCha8Rng::seed_from_u64(7), 2, 3);
        assert_eq!(format!("{again:?}"), format!("{starts:?}"));
        // The lowest run: the first of equal ones, numbers only.
        let run = |dl: f64, r: &CurveReparam| Ok(("a run".to_string(), outcome(dl, r)));
        let runs: Runs = vec![
            run(f64::NAN, &from[0]),
            run(2.0, &from[1]),
            Err(OptimizeError::Options("no".into())),
            run(2.0, &from[0]),
            run(3.0, &from[0]),
        ];
        assert_eq!(lowest_run(&runs), Some((2.0, vec![from[1].clone()])));
        assert_eq!(lowest_run(&Vec::new()), None);
    }

    /// A run that ended at `dl` with `r` for its one shape.
    fn outcome(dl: f64, r: &CurveReparam) -> CurveOptimization {
        let at = crate::curve_objective::Evaluation {
            description_length: dl,
            eigenvalues: Vec::new(),
            gradient: None,
        };
        CurveOptimization {
            reparams: vec![r.clone()],
            initial: at.clone(),
            last: at,
            history: Vec::new(),
            termination: crate::lbfgs::Termination::Gradient,
            lambda_cut: 1.0,
            seconds: 0.0,
            start: None,
            runs: 1,
        }
    }

    #[test]
    fn a_hop_is_kept_only_where_the_finer_rule_confirms_it() {
        // Each run's finer description length is ten times its first shape's second
        // coefficient (the test's stand-in for the finer rule), counted as evaluated.
        let knots = KnotVector::uniform(2, 4).unwrap();
        let with =
            |fine: f64| CurveReparam::try_new(knots.clone(), vec![0.0, fine / 10.0, 0.5, 1.0]);
        let evaluated = std::cell::Cell::new(0);
        let check = |reparams: &[CurveReparam]| {
            evaluated.set(evaluated.get() + 1);
            10.0 * reparams[0].coefficients()[1]
        };
        let runs = |list: &[(f64, f64)]| -> Vec<(String, CurveOptimization)> {
            list.iter()
                .enumerate()
                .map(|(k, &(dl, fine))| (format!("hop {k}"), outcome(dl, &with(fine).unwrap())))
                .collect()
        };
        // The lowest (1.0) squeezes a feature past the rule: 1.4 by the finer rule, above
        // the lowest run's 1.2. The next (1.5, confirmed at 1.1) replaces it; the one above
        // the lowest run's 2.0 is not looked at.
        let list = [(2.5, 0.1), (1.0, 1.4), (1.5, 1.1), (1.5, 1.05)];
        let (kept, fine) = confirmed_hop(runs(&list), 2.0, 1.2, check).unwrap();
        assert_eq!(kept.0, "hop 2");
        assert!((fine - 1.1).abs() < 1e-12, "{fine}");
        assert_eq!(evaluated.get(), 2);
        // None lower by the rule, or none confirmed: the lowest run stays.
        assert!(confirmed_hop(runs(&[(2.0, 0.1), (3.0, 0.1)]), 2.0, 1.2, check).is_none());
        assert!(confirmed_hop(runs(&[(1.0, 1.3), (1.9, 1.2)]), 2.0, 1.2, check).is_none());
        // A check that cannot be evaluated (NaN) confirms nothing.
        assert!(confirmed_hop(runs(&[(1.0, 0.5)]), 2.0, f64::NAN, check).is_none());
    }
}
