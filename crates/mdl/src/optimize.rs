//! Correspondence optimization of curve populations (eq. 47): the first shape keeps its
//! parameterization, every other shape `i` gets `R_i` on common reparameterization knots,
//! and the softmax variables of all `R_i` minimize the description length with the
//! analytic gradient, by [`crate::lbfgs`].

use std::time::Instant;

use splinessm_covariance::Formulation;
use splinessm_geometry::quadrature::MAX_GAUSS_POINTS;
use splinessm_geometry::{
    BSplineCurve, BSplineSurface, CurveReparam, KnotVector, ReparamError, SurfaceReparam,
};

/// How far a warm start's boundary coefficient may lie from the identity's (the tolerance
/// of a reparameterization's end values).
const END_TOLERANCE: f64 = 1e-12;

use crate::curve_objective::{CurveObjective, Evaluation, Integration};
use crate::lbfgs::{minimize, Memory, Objective, Record, Stopping, Termination};
use crate::objective::default_lambda_cut;
use crate::param::{CurveParam, SurfaceParam};
use crate::search::{elastic_curves, global_curves, Search};
use crate::surface_objective::SurfaceObjective;
use splinessm_stats::mean_of_shapes;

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
    /// What the minimizer keeps of the curvature (default: the full inverse Hessian up to
    /// [`crate::DENSE_VARIABLES`] variables, 30 pairs of L-BFGS above).
    pub memory: Memory,
    /// One run (the default of this engine) or a search of several starts ([`Search`]; open
    /// curves only).
    pub search: Search,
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
            memory: Memory::default(),
            search: Search::Local,
        }
    }
}

/// The outcome of an optimization, with `R` the reparameterization type.
#[derive(Debug, Clone)]
pub struct Optimization<R> {
    /// The optimized reparameterization of every shape (the first one unchanged).
    pub reparams: Vec<R>,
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
    /// The start that won a search of several starts ([`Search::Elastic`],
    /// [`Search::Global`]); `None` for one run.
    pub start: Option<String>,
    /// The runs a search compared (a run after a continuation counts once; 1 for one run).
    pub runs: usize,
}

/// The outcome of a curve optimization.
pub type CurveOptimization = Optimization<CurveReparam>;

/// The outcome of a surface optimization.
pub type SurfaceOptimization = Optimization<SurfaceReparam>;

/// `lambda_cut` as given (checked) or, when absent, by the default rule.
pub(crate) fn checked_lambda_cut(
    given: Option<f64>,
    default: impl FnOnce() -> Result<f64, OptimizeError>,
) -> Result<f64, OptimizeError> {
    match given {
        Some(l) if l.is_finite() && l > 0.0 => Ok(l),
        Some(l) => Err(OptimizeError::Options(format!(
            "lambda_cut must be a positive number (a variance in the shapes' units squared), \
             got {}; leave it out for the default (0.002 s)^2, s the RMS radius of the mean \
             shape",
            Shown(l)
        ))),
        None => default(),
    }
}

pub use splinessm_geometry::limits::{
    MAX_COORDINATES, MAX_MATRIX_NUMBERS, MAX_SHAPES, MAX_VARIABLES,
};
use splinessm_geometry::number::Shown;

/// Refuses sizes that would exhaust memory before any is allocated: more than
/// [`MAX_SHAPES`] shapes, more than [`MAX_VARIABLES`] variables (`per_shape` coefficients
/// each, `None` when that count overflowed), a Gauss rule outside `1..=64` points per span,
/// or mid-point landmarks (`n`, `n x n` for surfaces) of more than [`MAX_COORDINATES`]
/// coordinates; and, for curves by Gauss on the union of the inverse-mapped knots
/// (`spans`, an upper bound on that union's spans), a plan whose samples would hold more
/// than [`MAX_MATRIX_NUMBERS`] numbers.
pub(crate) fn check_size(
    ns: usize,
    dim: usize,
    per_shape: Option<usize>,
    integration: Integration,
    surfaces: bool,
    formulation: Formulation,
    spans: Option<usize>,
) -> Result<(), OptimizeError> {
    let too_large = |what: String| Err(OptimizeError::Options(what));
    if ns > MAX_SHAPES {
        return too_large(format!(
            "optimization takes at most {MAX_SHAPES} shapes (each evaluation decomposes an nS x nS matrix), got {ns}"
        ));
    }
    if per_shape
        .and_then(|n| n.checked_mul(ns - 1))
        .is_none_or(|v| v > MAX_VARIABLES)
    {
        return too_large(format!(
            "the reparameterizations would have more than {MAX_VARIABLES} variables in all ({ns} shapes): choose fewer coefficients"
        ));
    }
    match integration {
        Integration::Gauss(k) if k == 0 || k > MAX_GAUSS_POINTS => too_large(format!(
            "Gauss rules have 1 to {MAX_GAUSS_POINTS} points per span, got {k}"
        )),
        Integration::Midpoint(0) => too_large("the mid-point rule needs at least 1 point".into()),
        Integration::Midpoint(1) if formulation == Formulation::II => too_large(
            "formulation II by the mid-point rule weights each landmark by the length (area) of \
             the mean shape around it, which needs at least 2 landmarks per direction, got 1"
                .into(),
        ),
        Integration::Midpoint(n) => {
            if !splinessm_geometry::limits::samples_fit(n, surfaces, ns, dim) {
                return too_large(format!(
                    "{n} mid-point landmarks would sample more than {MAX_COORDINATES} coordinates in all ({ns} shapes of dimension {dim}): choose fewer"
                ));
            }
            Ok(())
        }
        Integration::Gauss(k) => match spans {
            Some(spans) => {
                // Values, tangents and their weighted copies of every shape at every node.
                let numbers =
                    (spans as f64) * (k as f64) * (ns as f64) * (dim as f64) * SAMPLE_COPIES as f64;
                if numbers > MAX_MATRIX_NUMBERS as f64 {
                    return too_large(format!(
                        "the Gauss rule on the union of the {ns} shapes' inverse-mapped knots \
                         may reach {} spans of {k} points, and its samples {} GB ({} numbers, \
                         more than {MAX_MATRIX_NUMBERS}): choose --method midpoint (a fixed \
                         number of landmarks), or fewer shapes",
                        Shown(spans as f64),
                        Shown(numbers * 8.0 / 1e9),
                        Shown(numbers),
                    ));
                }
                Ok(())
            }
            None => Ok(()),
        },
        Integration::Adaptive { .. } => Ok(()),
    }
}

/// Copies of the samples a curve evaluation keeps per node and shape (values, tangents,
/// and the weighted features of both), for [`check_size`].
const SAMPLE_COPIES: usize = 4;

/// An upper bound on the spans of the union of the curves' breakpoints, mapped back
/// through any reparameterizations, with the `reparam_breaks` interior knots of the
/// reparameterizations: the spans a Gauss rule of the optimization may reach.
pub(crate) fn union_spans(curves: &[BSplineCurve], reparam_breaks: usize) -> usize {
    curves
        .iter()
        .map(|c| {
            let k = c.knots().knots();
            let p = c.degree();
            let inner = &k[p + 1..k.len() - p - 1];
            let mut distinct = 0usize;
            let mut last = f64::NAN;
            for &t in inner {
                if t != last {
                    distinct += 1;
                    last = t;
                }
            }
            distinct
        })
        .fold(1 + reparam_breaks, usize::saturating_add)
}

/// Refuses fewer than two shapes: a population's correspondence needs at least two.
pub(crate) fn check_shape_count(ns: usize) -> Result<(), OptimizeError> {
    if ns < 2 {
        return Err(OptimizeError::Options(format!(
            "optimization needs at least 2 shapes, got {ns}"
        )));
    }
    Ok(())
}

/// Refuses a start where the description length is not finite (a `lambda_cut` so small
/// that `lambda / lambda_cut` overflows).
pub(crate) fn check_start(initial: &Evaluation, lambda_cut: f64) -> Result<(), OptimizeError> {
    if initial.description_length.is_finite() {
        return Ok(());
    }
    let largest = initial.eigenvalues.first().copied().unwrap_or(f64::NAN);
    Err(OptimizeError::Options(format!(
        "the description length at the start is {} (lambda_cut {}, largest eigenvalue {}): \
         lambda_cut is too small for these shapes, or their coordinates too large",
        initial.description_length,
        Shown(lambda_cut),
        Shown(largest)
    )))
}

/// Minimizes `problem` from `x0` and assembles the outcome: the reparameterizations of the
/// last iterate (`reparams`), the objective there (`evaluate`), and `initial`,
/// `lambda_cut` and the clock of the run (`begun`).
pub(crate) fn run<R>(
    problem: &dyn Objective,
    x0: Vec<f64>,
    options: &CurveOptions,
    progress: &mut dyn FnMut(&Record),
    reparams: impl Fn(&[f64]) -> Option<Vec<R>>,
    evaluate: impl Fn(&[R]) -> Evaluation,
    begun: (Evaluation, f64, Instant),
) -> Result<Optimization<R>, OptimizeError> {
    let (initial, lambda_cut, start) = begun;
    let result = minimize(problem, x0, &options.stopping, options.memory, progress);
    let reparams = reparams(&result.x)
        .ok_or_else(|| OptimizeError::Options("the optimizer left the valid region".into()))?;
    let last = evaluate(&reparams);
    Ok(Optimization {
        reparams,
        initial,
        last,
        history: result.history,
        termination: result.termination,
        lambda_cut,
        seconds: start.elapsed().as_secs_f64(),
        start: None,
        runs: 1,
    })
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

/// The mean of the curves' points at `u`.
fn mean_point(curves: &[BSplineCurve], u: f64) -> Vec<f64> {
    let points: Vec<Vec<f64>> = curves.iter().map(|c| c.point(u)).collect();
    mean_of_shapes(&points)
}

/// RMS distance of points (flat, `dim` each) from their centroid, with weights: the size
/// `s` of the mean shape in [`default_lambda_cut`].
fn rms_radius(points: &[f64], dim: usize, weights: &[f64]) -> f64 {
    let total: f64 = weights.iter().sum();
    let centroid: Vec<f64> = (0..dim)
        .map(|c| {
            points
                .chunks(dim)
                .zip(weights)
                .map(|(p, w)| p[c] * w)
                .sum::<f64>()
                / total
        })
        .collect();
    let ms: f64 = points
        .chunks(dim)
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

/// The RMS radius of the mean shape's samples ([`rms_radius`]), refused when it is rounding
/// against the radius of all the shapes' samples about their common centroid: shapes that
/// cancel (a segment and its reverse) have a mean of no size, and the default
/// `lambda_cut = (0.002 s)^2` would be rounding too.
pub(crate) fn checked_mean_radius(
    mean: &[f64],
    samples: &[Vec<f64>],
    dim: usize,
    weights: &[f64],
) -> Result<f64, OptimizeError> {
    let radius = rms_radius(mean, dim, weights);
    let all: Vec<f64> = samples.concat();
    let repeated: Vec<f64> = samples
        .iter()
        .flat_map(|_| weights.iter().copied())
        .collect();
    let size = rms_radius(&all, dim, &repeated);
    if radius.is_nan() || radius <= 1e-9 * size || radius == 0.0 {
        return Err(OptimizeError::Options(format!(
            "the mean shape has an RMS radius of {} while the shapes have {}: the mean is \
             degenerate (of zero length or area), as for shapes that cancel (a segment and its \
             reverse); the default lambda_cut (0.002 s)^2 and formulation II need a mean shape \
             of positive size",
            Shown(radius),
            Shown(size)
        )));
    }
    Ok(radius)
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
    optimize_curves_from(curves, &[], options, progress)
}

/// The reparameterizations a warm start continues from: `start[i]`, or the identity where
/// it is `None` (or `start` is empty). Each given one must lie on the optimizer's knots
/// (uniform, `options.reparam_degree`, `options.reparam_coefficients`), so that the
/// optimizer's variables represent it: `z_k = log(b_{k+1} - b_k)` gives back `b` to
/// rounding. The first shape's is kept fixed, as the identity is otherwise.
fn curve_start(
    start: &[Option<CurveReparam>],
    ns: usize,
    knots: &KnotVector,
    identity: &CurveReparam,
) -> Result<Vec<CurveReparam>, OptimizeError> {
    if !start.is_empty() && start.len() != ns {
        return Err(OptimizeError::Options(format!(
            "{} starting reparameterizations for {ns} shapes",
            start.len()
        )));
    }
    (0..ns)
        .map(|i| match start.get(i).cloned().flatten() {
            None => Ok(identity.clone()),
            Some(r) if r.knots() == knots => Ok(r),
            Some(r) => Err(OptimizeError::Options(format!(
                "shape {i}: a warm start needs reparameterizations on the optimizer's knots \
                 (degree {}, {} coefficients, uniform), but this one has degree {} and {} \
                 coefficients{}",
                knots.degree(),
                knots.n_basis(),
                r.degree(),
                r.coefficients().len(),
                if r.degree() == knots.degree() && r.coefficients().len() == knots.n_basis() {
                    " on other knots"
                } else {
                    ""
                }
            ))),
        })
        .collect()
}

/// [`optimize_curves`] from the reparameterizations `start` (a warm start: see
/// [`curve_start`]; empty for the identity).
///
/// # Errors
/// As [`optimize_curves`], and for a starting reparameterization off the optimizer's knots.
pub fn optimize_curves_from(
    curves: Vec<BSplineCurve>,
    start_reparams: &[Option<CurveReparam>],
    options: &CurveOptions,
    progress: &mut dyn FnMut(&Record),
) -> Result<CurveOptimization, OptimizeError> {
    let start = Instant::now();
    check_shape_count(curves.len())?;
    if options.search != Search::Local {
        if start_reparams.iter().any(Option::is_some) {
            return Err(OptimizeError::Options(
                "a search of several starts starts from the identity and its own starts; a \
                 warm start continues one run (choose the local search)"
                    .into(),
            ));
        }
        return match options.search {
            Search::Global { restarts } => global_curves(curves, options, restarts, progress),
            _ => elastic_curves(curves, options, progress),
        };
    }
    if options.reparam_coefficients < options.reparam_degree.saturating_add(1)
        || options.reparam_degree == 0
    {
        return Err(OptimizeError::Options(format!(
            "a reparameterization of degree {} needs at least {} coefficients, got {}",
            options.reparam_degree,
            options.reparam_degree.saturating_add(1),
            options.reparam_coefficients
        )));
    }
    check_size(
        curves.len(),
        curves[0].dim(),
        Some(options.reparam_coefficients),
        options.integration,
        false,
        options.formulation,
        Some(union_spans(
            &curves,
            options
                .reparam_coefficients
                .saturating_sub(options.reparam_degree + 1),
        )),
    )?;
    let knots = KnotVector::uniform(options.reparam_degree, options.reparam_coefficients)
        .map_err(|e| OptimizeError::Options(e.to_string()))?;
    let param = CurveParam::new(knots.clone());
    let identity = CurveReparam::identity(options.reparam_degree, options.reparam_coefficients)?;
    let ns = curves.len();
    let lambda_cut = checked_lambda_cut(options.lambda_cut, || {
        let probe = CurveObjective::new(
            curves.clone(),
            knots.clone(),
            options.formulation,
            options.integration,
            1.0,
        )
        .map_err(|e| OptimizeError::Options(e.to_string()))?;
        let (nodes, weights) = probe.rule(&vec![identity.clone(); ns]);
        let mean: Vec<f64> = nodes.iter().flat_map(|&u| mean_point(&curves, u)).collect();
        let samples: Vec<Vec<f64>> = curves
            .iter()
            .map(|c| nodes.iter().flat_map(|&u| c.point(u)).collect())
            .collect();
        let dim = curves[0].dim();
        let radius = checked_mean_radius(&mean, &samples, dim, &weights)?;
        Ok(default_lambda_cut(radius))
    })?;
    let objective = CurveObjective::new(
        curves,
        knots,
        options.formulation,
        options.integration,
        lambda_cut,
    )
    .map_err(|e| OptimizeError::Options(e.to_string()))?;
    let n = param.n_free();
    let from = curve_start(start_reparams, ns, param.knots(), &identity)?;
    let problem = Problem {
        objective: &objective,
        param: &param,
        first: from[0].clone(),
        n,
    };
    let x0: Vec<f64> = from[1..].iter().flat_map(|r| param.free_of(r)).collect();
    let initial = objective.evaluate(&from, false);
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

struct SurfaceProblem<'a> {
    objective: &'a SurfaceObjective,
    param: &'a SurfaceParam,
    first: SurfaceReparam,
    n: usize,
}

impl SurfaceProblem<'_> {
    fn reparams(&self, x: &[f64]) -> Option<Vec<SurfaceReparam>> {
        let mut out = vec![self.first.clone()];
        for xi in x.chunks(self.n) {
            out.push(self.param.reparam(xi).ok()?);
        }
        Some(out)
    }
}

impl Objective for SurfaceProblem<'_> {
    fn value_gradient(&self, x: &[f64]) -> Option<(f64, Vec<f64>)> {
        // An uncertified (possibly folded) reparameterization is not a valid point.
        let reparams = self.reparams(x)?;
        let ev = self.objective.evaluate(&reparams, true);
        if !ev.description_length.is_finite() {
            return None;
        }
        let grad = ev.gradient?;
        let (nu, nv) = self.param.identity().n_coefficients();
        let mut g = vec![0.0; x.len()];
        for (s, gi) in grad.iter().enumerate().skip(1) {
            for a in 0..nu {
                for b in 0..nv {
                    for c in 0..2 {
                        if let Some(k) = self.param.free_index(a, b, c) {
                            g[(s - 1) * self.n + k] = gi[(a * nv + b) * 2 + c];
                        }
                    }
                }
            }
        }
        Some((ev.description_length, g))
    }
}

/// Optimizes the correspondence of `surfaces` with `nb x nb` reparameterization
/// coefficients of degree `d x d` (boundary fixed, interior free, every iterate certified
/// bijective).
///
/// # Errors
/// [`OptimizeError`] for fewer than two surfaces, invalid options, or formulation II by Gauss.
pub fn optimize_surfaces(
    surfaces: Vec<BSplineSurface>,
    options: &CurveOptions,
    progress: &mut dyn FnMut(&Record),
) -> Result<SurfaceOptimization, OptimizeError> {
    optimize_surfaces_from(surfaces, &[], options, progress)
}

/// The surface reparameterizations a warm start continues from, as [`curve_start`]: each
/// given one on the optimizer's knots with the identity's boundary coefficients (to
/// [`END_TOLERANCE`]), which the optimizer keeps fixed.
fn surface_start(
    start: &[Option<SurfaceReparam>],
    ns: usize,
    param: &SurfaceParam,
) -> Result<Vec<SurfaceReparam>, OptimizeError> {
    if !start.is_empty() && start.len() != ns {
        return Err(OptimizeError::Options(format!(
            "{} starting reparameterizations for {ns} surfaces",
            start.len()
        )));
    }
    let id = param.identity();
    let (nu, nv) = id.n_coefficients();
    (0..ns)
        .map(|i| match start.get(i).cloned().flatten() {
            None => Ok(id.clone()),
            Some(r) => {
                if r.knots_u() != id.knots_u() || r.knots_v() != id.knots_v() {
                    return Err(OptimizeError::Options(format!(
                        "surface {i}: a warm start needs reparameterizations on the optimizer's \
                         knots (degree {}, {nu} x {nv} coefficients, uniform)",
                        id.knots_u().degree()
                    )));
                }
                let boundary = (0..nu).flat_map(|a| (0..nv).map(move |b| (a, b)));
                let off = boundary
                    .filter(|&(a, b)| a == 0 || b == 0 || a == nu - 1 || b == nv - 1)
                    .find(|&(a, b)| {
                        let (x, y) = (r.coefficient(a, b), id.coefficient(a, b));
                        (x[0] - y[0]).abs().max((x[1] - y[1]).abs()) > END_TOLERANCE
                    });
                match off {
                    Some((a, b)) => Err(OptimizeError::Options(format!(
                        "surface {i}: a warm start keeps the boundary of the identity, but \
                         coefficient b[{a}][{b}] = {:?} is not the identity's {:?}",
                        r.coefficient(a, b),
                        id.coefficient(a, b)
                    ))),
                    None => Ok(r),
                }
            }
        })
        .collect()
}

/// [`optimize_surfaces`] from the reparameterizations `start` (a warm start, see
/// [`surface_start`]; empty for the identity).
///
/// # Errors
/// As [`optimize_surfaces`], and for a starting reparameterization the optimizer's
/// variables cannot represent.
pub fn optimize_surfaces_from(
    surfaces: Vec<BSplineSurface>,
    start_reparams: &[Option<SurfaceReparam>],
    options: &CurveOptions,
    progress: &mut dyn FnMut(&Record),
) -> Result<SurfaceOptimization, OptimizeError> {
    let start = Instant::now();
    check_shape_count(surfaces.len())?;
    let (d, n) = (options.reparam_degree, options.reparam_coefficients);
    if n < d.saturating_add(2) || d == 0 {
        return Err(OptimizeError::Options(format!("a surface reparameterization of degree {d} needs at least {} coefficients per direction (free interior ones), got {n}", d.saturating_add(2))));
    }
    check_size(
        surfaces.len(),
        surfaces[0].dim(),
        n.checked_mul(n).and_then(|nn| nn.checked_mul(2)),
        options.integration,
        true,
        options.formulation,
        None,
    )?;
    let param = SurfaceParam::new((d, d), (n, n))?;
    let knots = (
        param.identity().knots_u().clone(),
        param.identity().knots_v().clone(),
    );
    let ns = surfaces.len();
    let lambda_cut = checked_lambda_cut(options.lambda_cut, || {
        let probe = SurfaceObjective::new(
            surfaces.clone(),
            knots.clone(),
            Formulation::I,
            options.integration,
            1.0,
        )
        .map_err(|e| OptimizeError::Options(e.to_string()))?;
        let samples = probe.samples(&vec![param.identity().clone(); ns]);
        let mean = mean_of_shapes(&samples);
        let dim = surfaces[0].dim();
        let radius = checked_mean_radius(&mean, &samples, dim, &probe.rule().weights())?;
        Ok(default_lambda_cut(radius))
    })?;
    let objective = SurfaceObjective::new(
        surfaces,
        knots,
        options.formulation,
        options.integration,
        lambda_cut,
    )
    .map_err(|e| OptimizeError::Options(e.to_string()))?;
    let nfree = param.n_free();
    let from = surface_start(start_reparams, ns, &param)?;
    let problem = SurfaceProblem {
        objective: &objective,
        param: &param,
        first: from[0].clone(),
        n: nfree,
    };
    let x0: Vec<f64> = from[1..].iter().flat_map(|r| param.free_of(r)).collect();
    let initial = objective.evaluate(&from, false);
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
