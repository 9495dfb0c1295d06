//! Perturbations of the best run (an iterated local search): the reparameterizations of
//! every shape, the first's included (which the runs keep fixed, so that a perturbation
//! also moves the warp all shapes share), are perturbed at random, a run descends from
//! there, and the result is kept where its description length is lower.
//!
//! The description length (eq. 47a) of curves whose features lie far apart has many local
//! minima close to each other: where one run stops, a perturbation of spread
//! [`PERTURBATION_SPREAD`] (each increment of every `R_i` scaled by `exp(0.3 N(0, 1))`)
//! and a second run often reach a lower one nearby. On the far-apart line-bump family
//! (`splinessm_paper::LineBumpFamily`; the study in `docs/optimization.md`) six of them
//! lower the best of the nine starts of the wide search by up to 9 %.
//!
//! The perturbations run in pairs, side by side where the pool has two threads; each pair
//! starts from the best so far, and the lower of its two results replaces it where lower.
//! The perturbations come from a fixed seed, so the outcome does not depend on the thread
//! count.

use std::panic::{self, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use splinessm_geometry::{BSplineCurve, CurveReparam};

use crate::lbfgs::Record;
use crate::optimize::{optimize_curves_from, CurveOptimization, CurveOptions};

/// The spread of the log-scale of each increment of a perturbation ([`perturbed`]).
pub const PERTURBATION_SPREAD: f64 = 0.3;

/// The perturbations of the best run that the wide [`crate::Search::Elastic`] tries (four
/// pairs).
pub const WIDE_PERTURBATIONS: usize = 8;

/// The smallest increment of a perturbed reparameterization, relative to their sum: it
/// keeps the coefficients strictly increasing in floating point (eq. 32).
const SMALLEST_INCREMENT: f64 = 1e-9;

/// The seed of the perturbations.
const SEED: u64 = 0x9e27;

/// The unwinding payload that stops the second run of a pair when the first was
/// interrupted.
struct Cancelled;

/// `r` perturbed: each increment of its coefficients (at least [`SMALLEST_INCREMENT`])
/// scaled by `exp(sigma N(0, 1))` from `rng`, then all of them normalized to sum to 1.
/// The ends stay at 0 and 1 and the coefficients increase (eq. 32).
pub fn perturbed(rng: &mut ChaCha8Rng, r: &CurveReparam, sigma: f64) -> CurveReparam {
    let mut normal = || {
        // Box-Muller from two uniform numbers in (0, 1] and [0, 1).
        let u1 = ((rng.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64;
        let u2 = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    };
    let b = r.coefficients();
    let increments: Vec<f64> = b
        .windows(2)
        .map(|w| (w[1] - w[0]).max(SMALLEST_INCREMENT) * (sigma * normal()).exp())
        .collect();
    let total: f64 = increments.iter().sum();
    let increments: Vec<f64> = increments
        .iter()
        .map(|d| (d / total).max(SMALLEST_INCREMENT))
        .collect();
    let total: f64 = increments.iter().sum();
    let mut out = Vec::with_capacity(b.len());
    out.push(0.0);
    let mut acc = 0.0;
    for d in &increments[..increments.len() - 1] {
        acc += d / total;
        out.push(acc);
    }
    out.push(1.0);
    // Every increment is at least about 1e-9 of the unit, far above rounding: the
    // coefficients increase; `r` itself where they would not.
    CurveReparam::try_new(r.knots().clone(), out).unwrap_or_else(|_| r.clone())
}

/// `count` perturbations of `best` (see [`crate::perturb`]), each followed by a run with
/// the options `at()` gives at its start; the lowest description length kept, named after
/// `best`'s start and the perturbations that lowered it. `progress` sees the first run of
/// each pair (every run on one thread); when it interrupts a run (a panic), the second
/// run of the pair stops at its next step and the panic goes on. A run that fails is
/// passed over.
pub(crate) fn perturb_best(
    curves: &[BSplineCurve],
    best: CurveOptimization,
    count: usize,
    at: &(dyn Fn() -> CurveOptions + Sync),
    progress: &mut dyn FnMut(&Record),
) -> CurveOptimization {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let mut best = best;
    let mut lowered = 0;
    let mut done = 0;
    while done < count {
        let pair = (count - done).min(2);
        done += pair;
        let starts: Vec<Vec<Option<CurveReparam>>> = (0..pair)
            .map(|_| {
                best.reparams
                    .iter()
                    .map(|r| Some(perturbed(&mut rng, r, PERTURBATION_SPREAD)))
                    .collect()
            })
            .collect();
        let run = |start: &[Option<CurveReparam>], report: &mut dyn FnMut(&Record)| {
            optimize_curves_from(curves.to_vec(), start, &at(), report).ok()
        };
        let runs: Vec<Option<CurveOptimization>> = if pair < 2 || rayon::current_num_threads() < 2 {
            starts.iter().map(|s| run(s, progress)).collect()
        } else {
            let cancel = AtomicBool::new(false);
            let mut second = None;
            let first = rayon::in_place_scope(|scope| {
                scope.spawn(|_| {
                    let mut stop = |_: &Record| {
                        if cancel.load(Ordering::Relaxed) {
                            panic::resume_unwind(Box::new(Cancelled));
                        }
                    };
                    second = panic::catch_unwind(AssertUnwindSafe(|| run(&starts[1], &mut stop)))
                        .ok()
                        .flatten();
                });
                let first = panic::catch_unwind(AssertUnwindSafe(|| run(&starts[0], progress)));
                if first.is_err() {
                    cancel.store(true, Ordering::Relaxed);
                }
                first
            });
            match first {
                Ok(first) => vec![first, second],
                Err(payload) => panic::resume_unwind(payload),
            }
        };
        let lowest = runs
            .into_iter()
            .flatten()
            .filter(|r| r.last.description_length.is_finite())
            .reduce(|a, b| {
                if b.last.description_length < a.last.description_length {
                    b
                } else {
                    a
                }
            });
        if let Some(run) = lowest {
            if run.last.description_length < best.last.description_length {
                lowered += 1;
                best = CurveOptimization {
                    start: best.start.clone(),
                    ..run
                };
            }
        }
    }
    if lowered > 0 {
        let from = best.start.take().unwrap_or_else(|| "the identity".into());
        best.start = Some(format!(
            "{from}, then {lowered} of {} pairs of perturbations",
            count.div_ceil(2)
        ));
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use splinessm_geometry::KnotVector;

    #[test]
    fn a_perturbation_is_an_increasing_reparameterization_with_fixed_ends() {
        let knots = KnotVector::uniform(2, 16).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut r = CurveReparam::identity(2, 16).unwrap();
        for _ in 0..200 {
            // Large spreads squeeze increments towards rounding; the floor keeps them.
            r = perturbed(&mut rng, &r, 3.0);
            let b = r.coefficients();
            assert_eq!((b[0], b[b.len() - 1]), (0.0, 1.0));
            assert!(b.windows(2).all(|w| w[0] < w[1]), "{b:?}");
            assert_eq!(r.knots(), &knots);
        }
        // The same seed gives the same perturbation.
        let id = CurveReparam::identity(2, 16).unwrap();
        let a = perturbed(&mut ChaCha8Rng::seed_from_u64(9), &id, PERTURBATION_SPREAD);
        let b = perturbed(&mut ChaCha8Rng::seed_from_u64(9), &id, PERTURBATION_SPREAD);
        assert_eq!(a, b);
        assert_ne!(a, id);
    }
}
