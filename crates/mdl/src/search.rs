//! The global search of the correspondence of open curves: several starts, each optimized
//! to convergence, and the lowest description length kept.
//!
//! The description length (eq. 47a) of curves whose features lie far apart along the
//! parameter has many local minima, and one L-BFGS run from the identity stops in the
//! nearest ([`Search::Local`], the default). [`Search::Global`] runs, in parallel:
//!
//! - from the identity, from the two elastic registrations onto the first shape
//!   ([`crate::register`], by square-root velocity and by tangent), and from `restarts`
//!   seeded random warps (log-increments of spread [`RESTART_SPREAD`]);
//! - each at `lambda_cut`, and after a continuation from `100 lambda_cut` (one run at the
//!   larger value, then one at `lambda_cut` from its end);
//!
//! and keeps the run of lowest description length at `lambda_cut` (the first of equal
//! ones). Every run has the options' stopping rules. The outcome's `initial` is the
//! objective at the identity, its history that of the winning run's last stage, and
//! [`crate::Optimization::start`] names the winning start.
//!
//! On the far-apart line-bump family (`splinessm_paper::LineBumpFamily`; the study in
//! `docs/optimization.md`) this lowers the description length reached on most members, at
//! about ten times the work of one run.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use splinessm_geometry::{BSplineCurve, CurveReparam, KnotVector};

use crate::lbfgs::{Record, Stopping};
use crate::optimize::{optimize_curves_from, CurveOptimization, CurveOptions, OptimizeError};
use crate::register::{elastic_start, ElasticCost};

/// How the optimizer searches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Search {
    /// One L-BFGS run from the start (the identity or a warm start).
    #[default]
    Local,
    /// Several starts and two `lambda_cut` schedules, the lowest description length kept
    /// (open curves from the identity; see [`crate::search`]).
    Global {
        /// Seeded random starts besides the identity and the two elastic ones.
        restarts: usize,
    },
}

/// The spread of the log-increments of the random starts of [`Search::Global`].
pub const RESTART_SPREAD: f64 = 0.6;

/// The factor of the continuation's first `lambda_cut` in [`Search::Global`].
pub const CONTINUATION_FACTOR: f64 = 100.0;

/// The seed of the random starts.
const SEED: u64 = 0x5eed;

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
/// factor is given.
fn run_schedule(
    curves: &[BSplineCurve],
    start: &[Option<CurveReparam>],
    local: &CurveOptions,
    lambda_cut: f64,
    factor: Option<f64>,
) -> Result<CurveOptimization, OptimizeError> {
    let at = |l: f64| CurveOptions {
        lambda_cut: Some(l),
        ..local.clone()
    };
    let mut from = start.to_vec();
    if let Some(f) = factor {
        let first = optimize_curves_from(curves.to_vec(), &from, &at(f * lambda_cut), &mut |_| {})?;
        from = first.reparams.into_iter().map(Some).collect();
    }
    optimize_curves_from(curves.to_vec(), &from, &at(lambda_cut), &mut |_| {})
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
    let local = CurveOptions {
        search: Search::Local,
        ..options.clone()
    };
    // The objective at the identity and the lambda_cut every run shares.
    let probe = optimize_curves_from(
        curves.clone(),
        &[],
        &CurveOptions {
            stopping: Stopping {
                max_iterations: 0,
                ..options.stopping
            },
            ..local.clone()
        },
        &mut |_| {},
    )?;
    let lambda_cut = probe.lambda_cut;
    let knots = KnotVector::uniform(options.reparam_degree, options.reparam_coefficients)
        .map_err(|e| OptimizeError::Options(e.to_string()))?;
    let elastic = |cost| -> Result<Vec<Option<CurveReparam>>, OptimizeError> {
        Ok(elastic_start(&curves, &knots, cost)?
            .into_iter()
            .map(Some)
            .collect())
    };
    let mut starts: Vec<(String, Vec<Option<CurveReparam>>)> = vec![
        ("the identity".into(), vec![None; curves.len()]),
        (
            "the elastic registration by square-root velocity".into(),
            elastic(ElasticCost::SquareRootVelocity)?,
        ),
        (
            "the elastic registration by tangent".into(),
            elastic(ElasticCost::Tangent)?,
        ),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    for r in 0..restarts {
        let start = (0..curves.len())
            .map(|i| (i > 0).then(|| random_reparam(&mut rng, &knots, RESTART_SPREAD)))
            .collect();
        starts.push((format!("random start {}", r + 1), start));
    }
    let tasks: Vec<(usize, Option<f64>)> = (0..starts.len())
        .flat_map(|s| [(s, None), (s, Some(CONTINUATION_FACTOR))])
        .collect();
    let runs: Vec<Result<CurveOptimization, OptimizeError>> = tasks
        .par_iter()
        .map(|&(s, factor)| run_schedule(&curves, &starts[s].1, &local, lambda_cut, factor))
        .collect();
    let mut best: Option<(usize, CurveOptimization)> = None;
    let mut error = None;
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
    best.start = Some(match factor {
        None => format!("{}, at lambda_cut", starts[s].0),
        Some(f) => format!("{}, after {f} lambda_cut", starts[s].0),
    });
    best.initial = probe.initial;
    best.seconds = begun.elapsed().as_secs_f64();
    for record in &best.history {
        progress(record);
    }
    Ok(best)
}
