//! Correspondence optimization of curve populations (eq. 47): the first shape keeps its
//! parameterization, every other shape `i` gets `R_i` on common reparameterization knots,
//! and the softmax variables of all `R_i` minimize the description length with the
//! analytic gradient, by [`crate::lbfgs`].

use std::time::Instant;

use splinessm_covariance::Formulation;
use splinessm_geometry::{BSplineCurve, CurveReparam, KnotVector, ReparamError};

use crate::curve_objective::{CurveObjective, Evaluation, Integration};
use crate::lbfgs::{minimize, Objective, Record, Stopping, Termination};
use crate::objective::default_lambda_cut;
use crate::param::CurveParam;

/// Options of a curve optimization.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveOptions {
    /// Formulation of the covariance.
    pub formulation: Formulation,
    /// How its integral is evaluated.
    pub integration: Integration,
    /// Degree `d` of the reparameterizations (default 2).
    pub reparam_degree: usize,
    /// Number of coefficients `nb` of each reparameterization (default 16, as the paper's
    /// line-bump example).
    pub reparam_coefficients: usize,
    /// `lambda_cut` in the shapes' units squared; `None` for [`default_lambda_cut`].
    pub lambda_cut: Option<f64>,
    /// Stopping rules.
    pub stopping: Stopping,
    /// L-BFGS memory.
    pub memory: usize,
}

impl Default for CurveOptions {
    fn default() -> Self {
        Self {
            formulation: Formulation::II,
            integration: Integration::Midpoint(64),
            reparam_degree: 2,
            reparam_coefficients: 16,
            lambda_cut: None,
            stopping: Stopping::default(),
            memory: 10,
        }
    }
}

/// The outcome of a curve optimization.
#[derive(Debug, Clone)]
pub struct CurveOptimization {
    /// The optimized reparameterization of every shape (the first one unchanged).
    pub reparams: Vec<CurveReparam>,
    /// The objective at the start (identity reparameterizations).
    pub initial: Evaluation,
    /// The objective at the end.
    pub last: Evaluation,
    /// One record per iteration.
    pub history: Vec<Record>,
    /// Why it stopped.
    pub termination: Termination,
    /// `lambda_cut` used.
    pub lambda_cut: f64,
    /// Wall time in seconds.
    pub seconds: f64,
}

/// Why an optimization could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptimizeError {
    /// The reparameterization knots or coefficients are invalid.
    #[error("reparameterization: {0}")]
    Reparam(#[from] ReparamError),
    /// Fewer than two shapes, or a bad option.
    #[error("{0}")]
    Options(String),
}

struct Problem<'a> {
    objective: &'a CurveObjective,
    param: &'a CurveParam,
    first: CurveReparam,
    n: usize,
}

impl Problem<'_> {
    fn reparams(&self, x: &[f64]) -> Option<Vec<CurveReparam>> {
        let mut out = vec![self.first.clone()];
        for z in x.chunks(self.n) {
            out.push(self.param.reparam(z).ok()?);
        }
        Some(out)
    }
}

impl Objective for Problem<'_> {
    fn value_gradient(&self, x: &[f64]) -> Option<(f64, Vec<f64>)> {
        let reparams = self.reparams(x)?;
        let ev = self.objective.evaluate(&reparams, true);
        if !ev.description_length.is_finite() {
            return None;
        }
        let grad_b = ev.gradient?;
        let mut g = Vec::with_capacity(x.len());
        for (i, z) in x.chunks(self.n).enumerate() {
            g.extend(self.param.pull_back(z, &grad_b[i + 1]));
        }
        Some((ev.description_length, g))
    }
}

/// RMS distance of the mean shape's samples from their centroid, with the rule's weights.
fn mean_rms_radius(curves: &[BSplineCurve], nodes: &[f64], weights: &[f64]) -> f64 {
    let dim = curves[0].dim();
    let ns = curves.len() as f64;
    let pts: Vec<Vec<f64>> = nodes
        .iter()
        .map(|&u| {
            let mut p = vec![0.0; dim];
            for c in curves {
                p.iter_mut().zip(c.point(u)).for_each(|(a, b)| *a += b / ns);
            }
            p
        })
        .collect();
    let total: f64 = weights.iter().sum();
    let centroid: Vec<f64> = (0..dim)
        .map(|k| pts.iter().zip(weights).map(|(p, w)| p[k] * w).sum::<f64>() / total)
        .collect();
    let ms: f64 = pts
        .iter()
        .zip(weights)
        .map(|(p, w)| {
            w * p
                .iter()
                .zip(&centroid)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
        })
        .sum::<f64>()
        / total;
    ms.sqrt()
}

/// Optimizes the correspondence of `curves` (all starting at the identity parameterization).
///
/// # Errors
/// [`OptimizeError`] for fewer than two curves or invalid reparameterization options.
pub fn optimize_curves(
    curves: Vec<BSplineCurve>,
    options: &CurveOptions,
    progress: &mut dyn FnMut(&Record),
) -> Result<CurveOptimization, OptimizeError> {
    let start = Instant::now();
    if curves.len() < 2 {
        return Err(OptimizeError::Options(format!(
            "optimization needs at least 2 shapes, got {}",
            curves.len()
        )));
    }
    if options.reparam_coefficients < options.reparam_degree + 1 || options.reparam_degree == 0 {
        return Err(OptimizeError::Options(format!(
            "a reparameterization of degree {} needs at least {} coefficients, got {}",
            options.reparam_degree,
            options.reparam_degree + 1,
            options.reparam_coefficients
        )));
    }
    let knots = KnotVector::uniform(options.reparam_degree, options.reparam_coefficients)
        .map_err(|e| OptimizeError::Options(e.to_string()))?;
    let param = CurveParam::new(knots.clone());
    let identity = CurveReparam::identity(options.reparam_degree, options.reparam_coefficients)?;
    let ns = curves.len();
    let lambda_cut = match options.lambda_cut {
        Some(l) if l.is_finite() && l > 0.0 => l,
        Some(l) => {
            return Err(OptimizeError::Options(format!(
                "lambda_cut must be a positive number, got {l}"
            )))
        }
        None => {
            let probe = CurveObjective::new(
                curves.clone(),
                knots.clone(),
                options.formulation,
                options.integration,
                1.0,
            );
            let (nodes, weights) = probe.rule(&vec![identity.clone(); ns]);
            default_lambda_cut(mean_rms_radius(&curves, &nodes, &weights))
        }
    };
    let objective = CurveObjective::new(
        curves,
        knots,
        options.formulation,
        options.integration,
        lambda_cut,
    );
    let n = param.n_free();
    let problem = Problem {
        objective: &objective,
        param: &param,
        first: identity.clone(),
        n,
    };
    let x0: Vec<f64> = (1..ns).flat_map(|_| param.free_of(&identity)).collect();
    let initial = objective.evaluate(&vec![identity.clone(); ns], false);
    let result = minimize(&problem, x0, &options.stopping, options.memory, progress);
    let reparams = problem
        .reparams(&result.x)
        .ok_or_else(|| OptimizeError::Options("the optimizer left the valid region".into()))?;
    let last = objective.evaluate(&reparams, false);
    Ok(CurveOptimization {
        reparams,
        initial,
        last,
        history: result.history,
        termination: result.termination,
        lambda_cut,
        seconds: start.elapsed().as_secs_f64(),
    })
}
