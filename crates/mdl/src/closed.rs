//! Correspondence optimization of closed curves with a free start point: the first shape
//! keeps its parameterization, every other shape `i` gets a periodic
//! `R_i(u) = u + sigma_i + sum_j c_ij M_j(u)` on common periodic knots, and the softmax
//! variables and the shift of all `R_i` ([`ClosedParam`]) minimize the description length
//! (eq. 47a) with the analytic gradient, by [`crate::lbfgs`].
//!
//! The description length is not convex in the shifts: a start point off by more than
//! about half a feature (a lobe, a corner) lies in another basin. A cold start therefore
//! begins at the shift that matches each shape best to the first one: the mean squared
//! distance between `C_i(u + sigma)` and `C_0(u)` over [`SHIFT_SAMPLES`] mid-point samples,
//! for [`SHIFT_CANDIDATES`] shifts `sigma = k / SHIFT_CANDIDATES`, the best one refined by a
//! parabola through it and its neighbours.

use std::time::Instant;

use splinessm_covariance::closed::ClosedRule;
use splinessm_covariance::family::Weighting;
use splinessm_covariance::{ClosedFamily, CovarianceError, Formulation};
use splinessm_geometry::{ClosedCurve, ClosedReparam, PeriodicKnots};
use splinessm_stats::{mean_of_shapes, Road};

use crate::curve_objective::{Evaluation, Integration, ObjectiveError};
use crate::lbfgs::{Objective, Record};
use crate::objective::default_lambda_cut;
use crate::optimize::{
    check_shape_count, check_size, check_start, checked_lambda_cut, checked_mean_radius, run,
    union_spans, CurveOptions, Optimization, OptimizeError,
};
use crate::param::ClosedParam;

/// Shifts tried per shape by the start-point search of a cold start.
pub const SHIFT_CANDIDATES: usize = 128;

/// Mid-point samples per curve of the start-point search.
pub const SHIFT_SAMPLES: usize = 128;

/// The outcome of a closed-curve optimization.
pub type ClosedOptimization = Optimization<ClosedReparam>;

/// The description length of a closed-curve population as a function of its periodic
/// reparameterizations, on the engine's closed-curve family ([`ClosedFamily`]).
#[derive(Debug, Clone)]
pub struct ClosedObjective {
    family: ClosedFamily,
    knots: PeriodicKnots,
    weighting: Weighting,
    integration: Integration,
    /// The mid-point rule, which does not depend on the reparameterizations.
    fixed_rule: Option<ClosedRule>,
    lambda_cut: f64,
    road: Option<Road>,
}

impl ClosedObjective {
    /// The objective of `curves` under periodic reparameterizations on `knots`.
    ///
    /// # Errors
    /// [`ObjectiveError`] for a Gauss count outside `1..=MAX_GAUSS_POINTS`, an empty
    /// mid-point rule, the error-controlled rule (not available for closed curves), or
    /// curves of mixed dimensions.
    pub fn new(
        curves: Vec<ClosedCurve>,
        knots: PeriodicKnots,
        formulation: Formulation,
        integration: Integration,
        lambda_cut: f64,
    ) -> Result<Self, ObjectiveError> {
        integration.check().map_err(CovarianceError::from)?;
        let family = ClosedFamily::new(curves)?;
        // Refuses the rules closed curves do not have, whatever the reparameterizations.
        let probe = family.rule_for_knots(integration, &[], &knots)?;
        let fixed_rule = match integration {
            Integration::Midpoint(_) => Some(probe),
            Integration::Gauss(_) | Integration::Adaptive { .. } => None,
        };
        Ok(Self {
            family,
            knots,
            weighting: Weighting::of(formulation, integration),
            integration,
            fixed_rule,
            lambda_cut,
            road: None,
        })
    }

    /// The objective with every evaluation taken by `road` (eq. 9) instead of the cheaper
    /// one; for tests and timings.
    pub fn with_road(mut self, road: Road) -> Self {
        self.road = Some(road);
        self
    }

    /// The periodic reparameterization knots.
    pub fn knots(&self) -> &PeriodicKnots {
        &self.knots
    }

    /// The curves.
    pub fn curves(&self) -> &[ClosedCurve] {
        self.family.curves()
    }

    /// `lambda_cut`.
    pub fn lambda_cut(&self) -> f64 {
        self.lambda_cut
    }

    fn closed_rule(&self, reparams: &[ClosedReparam]) -> std::borrow::Cow<'_, ClosedRule> {
        match &self.fixed_rule {
            Some(rule) => std::borrow::Cow::Borrowed(rule),
            None => {
                let refs: Vec<Option<&ClosedReparam>> = reparams.iter().map(Some).collect();
                std::borrow::Cow::Owned(
                    self.family
                        .rule_for_knots(self.integration, &refs, &self.knots)
                        .expect("the rule was checked when the objective was built"),
                )
            }
        }
    }

    /// Nodes and weights of the rule for these reparameterizations.
    pub fn rule(&self, reparams: &[ClosedReparam]) -> (Vec<f64>, Vec<f64>) {
        let rule = self.closed_rule(reparams);
        (
            rule.quadrature.nodes.clone(),
            rule.quadrature.weights.clone(),
        )
    }

    /// The description length, eigenvalues and (optionally) the gradient in every
    /// reparameterization's `[c_0, ..., c_{m-1}, sigma]`.
    pub fn evaluate(&self, reparams: &[ClosedReparam], with_gradient: bool) -> Evaluation {
        let rule = self.closed_rule(reparams);
        crate::sampled::evaluate(
            &self.family,
            &rule,
            reparams,
            self.weighting,
            self.lambda_cut,
            with_gradient,
            self.road,
        )
    }
}

/// The free variables of all shapes but the first, and the objective in them.
struct ClosedProblem<'a> {
    objective: &'a ClosedObjective,
    param: &'a ClosedParam,
    first: ClosedReparam,
}

impl ClosedProblem<'_> {
    fn reparams(&self, x: &[f64]) -> Option<Vec<ClosedReparam>> {
        let mut out = vec![self.first.clone()];
        for xi in x.chunks(self.param.n_free()) {
            out.push(self.param.reparam(xi).ok()?);
        }
        Some(out)
    }
}

impl Objective for ClosedProblem<'_> {
    fn value_gradient(&self, x: &[f64]) -> Option<(f64, Vec<f64>)> {
        let reparams = self.reparams(x)?;
        let ev = self.objective.evaluate(&reparams, true);
        if !ev.description_length.is_finite() {
            return None;
        }
        let grad = ev.gradient?;
        let mut g = Vec::with_capacity(x.len());
        for (i, xi) in x.chunks(self.param.n_free()).enumerate() {
            g.extend(self.param.pull_back(xi, &grad[i + 1]));
        }
        Some((ev.description_length, g))
    }
}

/// The shift `sigma` in `[0, 1)` that brings `curve(u + sigma)` nearest to `reference(u)`
/// (mean squared distance at the mid-point samples; see the module's documentation).
pub fn best_shift(reference: &ClosedCurve, curve: &ClosedCurve) -> f64 {
    let n = SHIFT_SAMPLES;
    let k = SHIFT_CANDIDATES;
    let target: Vec<Vec<f64>> = (0..n)
        .map(|g| reference.point((g as f64 + 0.5) / n as f64))
        .collect();
    // Samples of the curve on the finer lattice of both the samples and the shifts.
    let lattice = n * k;
    let fine: Vec<Vec<f64>> = (0..lattice)
        .map(|j| curve.point((j as f64 + 0.5 * k as f64) / lattice as f64))
        .collect();
    // Sample g shifted by j / k is at ((g + 1/2) k + j n) / (n k): lattice index g k + j n.
    let cost = |j: usize| -> f64 {
        (0..n)
            .map(|g| {
                let at = (g * k + j * n) % lattice;
                target[g]
                    .iter()
                    .zip(&fine[at])
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
            })
            .sum::<f64>()
    };
    let costs: Vec<f64> = (0..k).map(cost).collect();
    let best = (0..k)
        .min_by(|&a, &b| costs[a].total_cmp(&costs[b]))
        .unwrap_or(0);
    let (l, c, r) = (
        costs[(best + k - 1) % k],
        costs[best],
        costs[(best + 1) % k],
    );
    let curvature = l - 2.0 * c + r;
    let step = if curvature > 0.0 {
        (0.5 * (l - r) / curvature).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    ((best as f64 + step) / k as f64).rem_euclid(1.0)
}

/// Optimizes the correspondence of closed `curves` with a free start point per shape (all
/// starting at the shift of [`best_shift`] against the first curve).
///
/// # Errors
/// As [`optimize_closed_from`].
pub fn optimize_closed(
    curves: Vec<ClosedCurve>,
    options: &CurveOptions,
    progress: &mut dyn FnMut(&Record),
) -> Result<ClosedOptimization, OptimizeError> {
    optimize_closed_from(curves, &[], options, progress)
}

/// The reparameterizations a closed optimization starts from: `start[i]` where given (it
/// must lie on the optimizer's knots and be representable, [`ClosedParam::free_of`]), else
/// the best shift against the first curve (the first shape keeps the identity unless
/// given).
fn closed_start(
    curves: &[ClosedCurve],
    start: &[Option<ClosedReparam>],
    param: &ClosedParam,
) -> Result<Vec<ClosedReparam>, OptimizeError> {
    let ns = curves.len();
    if !start.is_empty() && start.len() != ns {
        return Err(OptimizeError::Options(format!(
            "{} starting reparameterizations for {ns} shapes",
            start.len()
        )));
    }
    let knots = param.knots();
    let (d, m) = (knots.degree(), knots.n_basis());
    let shifted = |sigma: f64| {
        ClosedReparam::try_new(knots.clone(), vec![0.0; m], sigma)
            .map_err(|e| OptimizeError::Options(e.to_string()))
    };
    (0..ns)
        .map(|i| match start.get(i).cloned().flatten() {
            None if i == 0 => shifted(0.0),
            None => shifted(best_shift(&curves[0], &curves[i])),
            Some(r) if r.knots() != knots => Err(OptimizeError::Options(format!(
                "shape {i}: a warm start needs periodic reparameterizations on the optimizer's \
                 knots (degree {d}, {m} coefficients, uniform), but this one has degree {} and \
                 {} coefficients",
                r.degree(),
                r.coefficients().len()
            ))),
            Some(r) => match param.free_of(&r) {
                Some(_) => Ok(r),
                None => Err(OptimizeError::Options(format!(
                    "shape {i}: the optimizer keeps the coefficients of R increasing (after its \
                     identity part), which this warm start's are not; start from the identity"
                ))),
            },
        })
        .collect()
}

/// [`optimize_closed`] from the reparameterizations `start` (a warm start; empty for the
/// start-point search).
///
/// # Errors
/// [`OptimizeError`] for fewer than two curves, invalid options (the error-controlled rule,
/// a reparameterization of fewer than `d + 1` coefficients), sizes beyond the library's
/// limits, or a warm start off the optimizer's knots.
pub fn optimize_closed_from(
    curves: Vec<ClosedCurve>,
    start_reparams: &[Option<ClosedReparam>],
    options: &CurveOptions,
    progress: &mut dyn FnMut(&Record),
) -> Result<ClosedOptimization, OptimizeError> {
    let start = Instant::now();
    check_shape_count(curves.len())?;
    let (d, m) = (options.reparam_degree, options.reparam_coefficients);
    if m < d.saturating_add(1) || d == 0 {
        return Err(OptimizeError::Options(format!(
            "a periodic reparameterization of degree {d} needs at least {} coefficients, got {m}",
            d.saturating_add(1)
        )));
    }
    let open: Vec<_> = curves.iter().map(|c| c.to_open().clone()).collect();
    check_size(
        curves.len(),
        curves[0].dim(),
        Some(m + 1),
        options.integration,
        false,
        options.formulation,
        // The start point of every shape maps back too.
        Some(union_spans(&open, m).saturating_add(curves.len())),
    )?;
    let knots = PeriodicKnots::uniform(d, m).map_err(|e| OptimizeError::Options(e.to_string()))?;
    let param = ClosedParam::new(knots.clone());
    let ns = curves.len();
    let from = closed_start(&curves, start_reparams, &param)?;
    let engine = |e: ObjectiveError| OptimizeError::Options(e.to_string());
    let lambda_cut = checked_lambda_cut(options.lambda_cut, || {
        let probe = ClosedObjective::new(
            curves.clone(),
            knots.clone(),
            options.formulation,
            options.integration,
            1.0,
        )
        .map_err(engine)?;
        let (nodes, weights) = probe.rule(&from);
        let samples: Vec<Vec<f64>> = curves
            .iter()
            .zip(&from)
            .map(|(c, r)| nodes.iter().flat_map(|&u| c.point(r.eval(u))).collect())
            .collect();
        let mean = mean_of_shapes(&samples);
        let radius = checked_mean_radius(&mean, &samples, curves[0].dim(), &weights)?;
        Ok(default_lambda_cut(radius))
    })?;
    let objective = ClosedObjective::new(
        curves,
        knots,
        options.formulation,
        options.integration,
        lambda_cut,
    )
    .map_err(engine)?;
    let problem = ClosedProblem {
        objective: &objective,
        param: &param,
        first: from[0].clone(),
    };
    let x0: Vec<f64> = from[1..]
        .iter()
        .flat_map(|r| param.free_of(r).expect("checked by closed_start"))
        .collect();
    // The initial correspondence is that of the shapes as given (every curve from its own
    // start point, or the warm start); the start-point search is the optimization's first
    // step.
    let initial = if start_reparams.iter().any(Option::is_some) {
        objective.evaluate(&from, false)
    } else {
        let identity = ClosedReparam::try_new(param.knots().clone(), vec![0.0; m], 0.0)
            .map_err(|e| OptimizeError::Options(e.to_string()))?;
        objective.evaluate(&vec![identity; ns], false)
    };
    check_start(&initial, lambda_cut)?;
    run(
        &problem,
        x0,
        options,
        progress,
        |x| problem.reparams(x),
        |r| objective.evaluate(r, false),
        (initial, lambda_cut, start),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Perturbed circles: closed cubics on uneven periodic knots.
    fn curves() -> Vec<ClosedCurve> {
        let knots = PeriodicKnots::try_new(3, vec![0.0, 0.1, 0.22, 0.4, 0.5, 0.63, 0.75, 0.9, 1.0])
            .unwrap();
        (0..5)
            .map(|i| {
                let pts: Vec<Vec<f64>> = (0..8)
                    .map(|j| {
                        let a = std::f64::consts::TAU * j as f64 / 8.0;
                        let r = 1.0 + 0.2 * ((i * 7 + j * 3) % 5) as f64 / 5.0;
                        vec![r * a.cos(), r * a.sin()]
                    })
                    .collect();
                ClosedCurve::try_new(knots.clone(), &pts).unwrap()
            })
            .collect()
    }

    fn check_gradient(formulation: Formulation, integration: Integration) {
        let param = ClosedParam::new(PeriodicKnots::uniform(2, 6).unwrap());
        let objective = ClosedObjective::new(
            curves(),
            param.knots().clone(),
            formulation,
            integration,
            1e-3,
        )
        .unwrap();
        let problem = ClosedProblem {
            objective: &objective,
            param: &param,
            first: ClosedReparam::shifted(2, 6, 0.0).unwrap(),
        };
        // Four shapes of 7 variables: softmax variables and a shift each.
        let x: Vec<f64> = (0..28)
            .map(|k| {
                if k % 7 == 6 {
                    0.05 * (k as f64 / 7.0 - 1.5)
                } else {
                    0.3 * ((k * 13 % 7) as f64 / 7.0 - 0.5)
                }
            })
            .collect();
        let (_, g) = problem.value_gradient(&x).unwrap();
        let h = 1e-6;
        for k in 0..x.len() {
            let (mut a, mut b) = (x.clone(), x.clone());
            a[k] += h;
            b[k] -= h;
            let fa = problem.value_gradient(&a).unwrap().0;
            let fb = problem.value_gradient(&b).unwrap().0;
            let fd = (fa - fb) / (2.0 * h);
            let scale = 1.0 + g.iter().map(|v| v.abs()).fold(0.0, f64::max);
            assert!(
                (fd - g[k]).abs() < 1e-5 * scale,
                "{formulation:?} {integration:?} variable {k}{}: {fd} vs {}",
                if k % 7 == 6 { " (shift)" } else { "" },
                g[k]
            );
        }
    }

    #[test]
    fn gradient_with_shift_matches_finite_differences() {
        check_gradient(Formulation::I, Integration::Gauss(7));
        check_gradient(Formulation::II, Integration::Gauss(7));
        check_gradient(Formulation::I, Integration::Midpoint(40));
        check_gradient(Formulation::II, Integration::Midpoint(40));
    }

    #[test]
    fn start_point_search_finds_the_shift() {
        let c = &curves()[1];
        // The same curve with its start point moved by 0.3: C(u + 0.3) sampled and refitted
        // exactly by knot shift (uniform knots move onto themselves by multiples of 1/8).
        let knots = PeriodicKnots::uniform(3, 8).unwrap();
        let pts: Vec<Vec<f64>> = (0..8)
            .map(|j| {
                vec![
                    (j as f64).cos(),
                    (2.0 * j as f64).sin() + 0.3 * j as f64 % 1.0,
                ]
            })
            .collect();
        let a = ClosedCurve::try_new(knots.clone(), &pts).unwrap();
        let mut rotated = pts.clone();
        rotated.rotate_left(3);
        let b = ClosedCurve::try_new(knots, &rotated).unwrap();
        // b(u) = a(u + 3/8), so b(u + sigma) = a(u) at sigma = 5/8.
        let s = best_shift(&a, &b);
        assert!((s - 0.625).abs() < 1e-3, "{s}");
        assert!(best_shift(c, c) < 1e-3 || best_shift(c, c) > 1.0 - 1e-3);
    }
}
