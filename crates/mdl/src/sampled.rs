//! The description length of a reparameterized population and its analytic gradient
//! (Sec. 5 of the paper), once for every shape family of the engine
//! ([`splinessm_covariance::family`]).
//!
//! The covariance is a weighted Gram of samples `x_ig = S_i(R_i(u_g))` (eq. 35-37),
//! `C = 1/(nS-1) sum_g omega_g Xc_g Xc_g^T` ([`Weighting`]). For an eigenpair `C v = lambda v`
//! with `|v| = 1`, `dlambda = v^T dC v` (eigenvalues distinct), so with
//! `G = V diag(DL'(lambda)) V^T` and `Z = P G Xc` (`P` removes the mean over shapes,
//! [`splinessm_stats::WeightedGram::gradient`]):
//!
//! * the samples give `dDL/dx_ig = 2 omega_g Z_ig / (nS - 1)`, pulled back to the
//!   coefficients by the family (`dx_ig / db_ik = S_i'(R_i(u_g)) N_k(u_g)` for curves);
//! * the weights give `dDL/domega_g = q_g / (nS - 1)` with `q_g = sum_i Xc_ig . Z_ig`, and
//!   `omega` depends on `b` through the mean shape: its landmarks (mid-point, eq. 29-30,
//!   [`splinessm_covariance::weights::DiscreteWeights`]) or its tangents, whose `|J|`
//!   weights the Gauss points (eq. 13-14, [`JacobianTerm`]).
//!
//! The spectrum and `Z` come from the smaller side of eq. 9 ([`splinessm_stats::Road`]):
//! the `nS x nS` Gram when shapes are fewer than the sample coordinates `nG dim`, else the
//! `nG dim x nG dim` matrix of the coordinates, so that an evaluation costs
//! `O(nS (nG dim)^2)` and not `O(nS^3)` for many shapes.

use splinessm_covariance::family::{JacobianTerm, Needs, ShapeFamily, Weighting};
use splinessm_stats::{centered, mean_of_shapes, Road, SampleGradient, WeightedGram};

use crate::curve_objective::Evaluation;
use crate::objective::{description_length, description_length_derivative};
use crate::parallel::per_shape;

/// The description length of `family` under `reparams` at the points of `rule`, with the
/// gradient in every reparameterization's coefficients when asked for.
pub(crate) fn evaluate<F: ShapeFamily>(
    family: &F,
    rule: &F::Rule,
    reparams: &[F::Reparam],
    weighting: Weighting,
    lambda_cut: f64,
    with_gradient: bool,
    road: Option<Road>,
) -> Evaluation {
    let ns = family.n_shapes();
    let dim = family.dim();
    let ng = family.n_points(rule);
    let work = ns * ng * F::POINT_COST;
    let needs = Needs {
        tangents: weighting == Weighting::Jacobian,
        gradient: with_gradient,
    };
    // Samples and their derivatives, shape by shape (in parallel when there is enough work).
    let jets = per_shape(ns, work, |i| {
        family.sample(i, Some(&reparams[i]), rule, needs)
    });
    let values: Vec<&[f64]> = jets.iter().map(F::values).collect();
    let (mean, xc) = centered(&values);
    // Weights omega_g and what their gradient needs.
    let w = family.rule_weights(rule);
    let mut jacobian = None;
    let mut discrete = None;
    let omega = match weighting {
        Weighting::Plain => w.clone(),
        Weighting::Jacobian => {
            let tangents: Vec<&[f64]> = jets.iter().map(F::tangents).collect();
            let mean_tangents = mean_of_shapes(&tangents);
            let j = family.jacobian(&mean_tangents);
            let total: f64 = w.iter().zip(&j).map(|(a, b)| a * b).sum();
            let omega = w.iter().zip(&j).map(|(a, b)| a * b / total).collect();
            jacobian = Some((mean_tangents, j, total));
            omega
        }
        Weighting::Discrete => {
            let d = family.discrete_weights(&mean, rule);
            let omega = d.omega().to_vec();
            discrete = Some(d);
            omega
        }
    };
    // The smaller matrix of eq. 9 unless told: nS x nS for few shapes, the sample
    // coordinates' for many, so the cost grows linearly in nS.
    let gram = match road {
        Some(road) => WeightedGram::with_road(&xc, &omega, dim, road),
        None => WeightedGram::new(&xc, &omega, dim),
    };
    let lambda = gram.eigenvalues().to_vec();
    let dl = description_length(&lambda, lambda_cut);
    if !with_gradient {
        return Evaluation {
            description_length: dl,
            eigenvalues: lambda,
            gradient: None,
        };
    }
    let phi = description_length_derivative(&lambda, lambda_cut);
    let SampleGradient {
        mut dx,
        q,
        qbar,
        scale,
    } = gram.gradient(&phi, &omega);
    if let Some(d) = &discrete {
        d.add_landmark_gradient(&q, qbar, scale / ns as f64, &mut dx);
    }
    let coefficient: Vec<f64> = match &jacobian {
        Some((_, _, total)) => (0..ng)
            .map(|g| scale * w[g] / total * (q[g] - qbar) / ns as f64)
            .collect(),
        None => Vec::new(),
    };
    let term = jacobian.as_ref().map(|(mean_tangents, j, _)| JacobianTerm {
        coefficient: &coefficient,
        mean_tangents,
        jacobian: j,
    });
    let gradient = per_shape(ns, work, |i| {
        family.pull_back(&reparams[i], rule, &jets[i], &dx[i], term)
    });
    Evaluation {
        description_length: dl,
        eigenvalues: lambda,
        gradient: Some(gradient),
    }
}
