//! Using a shape model: the metric its covariance was computed in, the projection of a new
//! shape onto the model's span and the shape's residual distance to it.
//!
//! The covariance of a formulation is `C = Xc (W (x) I_dim) Xc^T / (nS - 1)` with `W` the
//! (weighted) mass matrix of the shapes' common basis: the exact one (formulation I, eq. 20
//! and 22; equal to Gauss with Table 2's counts), or the rule's, weighted by `|J|` of the
//! mean shape (formulation II, eq. 12-14) or by arc length or area around the mid-point
//! landmarks of the mean (eq. 28-30); `W = diag(w_g / W)` for landmarks (eq. 7a, 28-30).
//! The modes `phi_m` are orthonormal in `<x, y>_W = x^T (W (x) I) y` (eq. 9b), so the
//! coefficients of a shape `x` on the modes are the solution `c` of `G c = g` with
//! `G_mn = <phi_m, phi_n>_W` (the identity up to rounding) and `g_m = <x - mean, phi_m>_W`,
//! its scores in standard deviations are `b_m = c_m / sqrt(lambda_m)`, and its residual
//! distance is `|x - mean - sum_m c_m phi_m|_W`: the root of the integrated squared
//! distance (formulation I) or the Jacobian-weighted one (II) of the shape from the model's
//! span. For a shape of the population the model was built from, `b` is its score
//! `sqrt(nS - 1) v_m[i]`, and the residual is 0 when every mode is kept.

use splinessm_geometry::{BSplineCurve, BSplineSurface};

use crate::banded::SymmetricBand;
use crate::coefficient::{weighted_mass_curve, weighted_mass_surface};
use crate::error::CovarianceError;
use crate::family::{curve_rule_of, surface_rule_of, Integration, ShapeFamily, Weighting};
use crate::formulation::{check_mean, curve_rule_weights, size_of, surface_rule_weights, Extent};
use crate::options::{exact_gauss_points_i, Formulation, Method};
use crate::weights::{grid_area_weights, polyline_weights};

/// The inner product `<x, y>_W = x^T (W (x) I_dim) y` of flat control arrays (or
/// landmarks) in which a model's covariance was computed.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelMetric {
    dim: usize,
    kind: MetricKind,
}

#[derive(Debug, Clone, PartialEq)]
enum MetricKind {
    /// A (weighted) mass matrix of a B-spline basis, banded.
    Band(SymmetricBand),
    /// One weight per landmark.
    Diagonal(Vec<f64>),
}

impl ModelMetric {
    /// Coordinates per control point (or landmark).
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The number of control points (or landmarks) of the arrays it measures.
    pub fn n(&self) -> usize {
        match &self.kind {
            MetricKind::Band(m) => m.n(),
            MetricKind::Diagonal(w) => w.len(),
        }
    }

    /// `(W (x) I_dim) x` for a flat array `x` of `n * dim` numbers.
    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        let dim = self.dim;
        let mut out = vec![0.0; x.len()];
        match &self.kind {
            MetricKind::Diagonal(w) => {
                for (j, wj) in w.iter().enumerate() {
                    for c in 0..dim {
                        out[j * dim + c] = wj * x[j * dim + c];
                    }
                }
            }
            MetricKind::Band(m) => {
                let (n, b) = (m.n(), m.bandwidth());
                for j in 0..n {
                    for k in j.saturating_sub(b)..(j + b + 1).min(n) {
                        let w = m.get(j, k);
                        if w == 0.0 {
                            continue;
                        }
                        for c in 0..dim {
                            out[j * dim + c] += w * x[k * dim + c];
                        }
                    }
                }
            }
        }
        out
    }

    /// `<x, y>_W`.
    pub fn inner(&self, x: &[f64], y: &[f64]) -> f64 {
        dot(&self.apply(x), y)
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The rule of a model's method (`None` for the closed form, which is Gauss with the exact
/// count of Table 2 for formulation I).
fn integration(
    formulation: Formulation,
    method: Method,
    points: Option<usize>,
    degree: usize,
) -> Result<Integration, CovarianceError> {
    let integration = match (method, points) {
        (Method::Analytic, _) => match formulation {
            Formulation::I => Integration::Gauss(exact_gauss_points_i(degree, 1)),
            Formulation::II => {
                return Err(CovarianceError::Unsupported(
                    "formulation II has no closed form; a model of it names Gauss or mid-point"
                        .into(),
                ))
            }
        },
        (Method::Gauss, Some(n)) => Integration::Gauss(n),
        (Method::Midpoint, Some(n)) => Integration::Midpoint(n),
        (_, None) => {
            return Err(CovarianceError::Unsupported(
                "a model computed by quadrature needs its number of points".into(),
            ))
        }
    };
    integration.check()?;
    Ok(integration)
}

/// The metric of a curve model whose mean is `mean` (the modes on its basis), for the
/// model's formulation, method and number of points (eq. 10, 12-13, 20, 26-29).
///
/// # Errors
/// [`CovarianceError`] for a count the rule refuses, or a mean of zero length (II).
///
/// A model computed by the error-controlled rule (Gauss without a count, `tolerance`
/// given) gets that rule again, built on `spread`: shapes whose covariance is the model's
/// (the mean plus and minus one standard deviation of each mode, whose mean is the
/// model's), so that the metric is integrated to the model's tolerance.
pub fn curve_metric(
    mean: &BSplineCurve,
    formulation: Formulation,
    method: Method,
    points: Option<usize>,
    tolerance: Option<f64>,
    spread: &[BSplineCurve],
) -> Result<ModelMetric, CovarianceError> {
    let rule = match (method, points, tolerance) {
        (Method::Gauss, None, Some(tolerance)) if spread.len() >= 2 => {
            let integration = Integration::Adaptive { tolerance };
            integration.check()?;
            crate::family::CurveFamily::new(spread.to_vec())?
                .rule(integration, &[])?
                .quadrature
        }
        _ => {
            let integration = integration(formulation, method, points, mean.degree())?;
            curve_rule_of(std::slice::from_ref(mean), &[], integration)?
        }
    };
    // The weighting of the rule's kind: mid-point landmarks or Gauss points.
    let weighting = match method {
        Method::Midpoint => Weighting::of(formulation, Integration::Midpoint(2)),
        _ => Weighting::of(formulation, Integration::Gauss(1)),
    };
    let size = size_of(&[mean.control_flat()], mean.dim());
    let weights = curve_rule_weights(mean, &rule, weighting, size)?;
    Ok(ModelMetric {
        dim: mean.dim(),
        kind: MetricKind::Band(weighted_mass_curve(mean.knots(), &rule.nodes, &weights)),
    })
}

/// The metric of a surface model whose mean is `mean`; as [`curve_metric`] (eq. 14, 22, 30).
///
/// # Errors
/// As [`curve_metric`].
pub fn surface_metric(
    mean: &BSplineSurface,
    formulation: Formulation,
    method: Method,
    points: Option<usize>,
) -> Result<ModelMetric, CovarianceError> {
    let (p, q) = mean.degree();
    // A model by the error-controlled rule (Gauss without a count) gets the metric of the
    // fixed count of formulation II, `2 (p + 1) + 4` per span (docs/covariance.md: 1e-10 on
    // the paper's surfaces): the metric weights the mean alone, and the error-controlled
    // rule measures its error on a population.
    let points = match (method, points) {
        (Method::Gauss, None) => Some(crate::options::default_gauss_points_ii(p.max(q), 1)),
        _ => points,
    };
    let integration = integration(formulation, method, points, p.max(q))?;
    let rule = surface_rule_of(std::slice::from_ref(mean), std::iter::empty(), integration)?;
    let size = size_of(&[mean.control_flat()], mean.dim());
    let weights = surface_rule_weights(mean, &rule, Weighting::of(formulation, integration), size)?;
    Ok(ModelMetric {
        dim: mean.dim(),
        kind: MetricKind::Band(weighted_mass_surface(
            mean.knots_u(),
            mean.knots_v(),
            &rule,
            &weights,
        )),
    })
}

/// The metric of a landmark model whose mean landmarks are `mean` (flat, `dim` per point):
/// `1 / nP` per landmark (formulation I, eq. 7a) or the arc length (eq. 29) or area (eq. 30,
/// for a `grid`) around each landmark of the mean, normalized by their sum (II).
///
/// # Errors
/// [`CovarianceError::DegenerateMean`] when the mean has zero length or area (II).
pub fn point_metric(
    mean: &[f64],
    dim: usize,
    grid: Option<(usize, usize)>,
    formulation: Formulation,
) -> Result<ModelMetric, CovarianceError> {
    let np = mean.len() / dim;
    let weights = match formulation {
        Formulation::I => vec![1.0 / np as f64; np],
        Formulation::II => {
            let (w, extent) = match grid {
                Some((nu, nv)) => (grid_area_weights(mean, dim, nu, nv), Extent::Area),
                None => (polyline_weights(mean, dim), Extent::Length),
            };
            let total: f64 = w.iter().sum();
            check_mean(total, size_of(&[mean], dim), extent)?;
            w.into_iter().map(|x| x / total).collect()
        }
    };
    Ok(ModelMetric {
        dim,
        kind: MetricKind::Diagonal(weights),
    })
}

/// A shape projected onto a model.
#[derive(Debug, Clone, PartialEq)]
pub struct Projected {
    /// Coefficients `c_m` of the shape's offset from the mean on the modes (not divided by
    /// `sqrt(lambda_m)`).
    pub coefficients: Vec<f64>,
    /// `|x - mean - sum_m c_m phi_m|_W`.
    pub residual: f64,
}

/// The modes of a model with their Gram matrix in a metric, ready to project shapes.
#[derive(Debug, Clone)]
pub struct Projector<'a> {
    metric: &'a ModelMetric,
    mean: &'a [f64],
    modes: Vec<&'a [f64]>,
    /// `W phi_m`.
    weighted_modes: Vec<Vec<f64>>,
    /// The Cholesky factor of `G_mn = <phi_m, phi_n>_W`, row-major lower triangle.
    factor: Vec<f64>,
}

impl<'a> Projector<'a> {
    /// The projector onto `mean + span(modes)` (flat arrays on the metric's basis).
    ///
    /// # Errors
    /// [`CovarianceError::Unsupported`] when the modes are not independent in the metric (a
    /// rule too coarse for the basis).
    pub fn new(
        metric: &'a ModelMetric,
        mean: &'a [f64],
        modes: Vec<&'a [f64]>,
    ) -> Result<Self, CovarianceError> {
        let weighted_modes: Vec<Vec<f64>> = modes.iter().map(|m| metric.apply(m)).collect();
        let k = modes.len();
        let mut g = vec![0.0; k * k];
        for a in 0..k {
            for b in 0..=a {
                g[a * k + b] = dot(&weighted_modes[a], modes[b]);
            }
        }
        // Cholesky in place (lower triangle).
        for j in 0..k {
            let mut d = g[j * k + j];
            for t in 0..j {
                d -= g[j * k + t] * g[j * k + t];
            }
            if d.is_nan() || d <= 1e-12 * g[j * k + j].abs().max(f64::MIN_POSITIVE) {
                return Err(CovarianceError::Unsupported(format!(
                    "mode {} of the model is not independent of the modes before it in the \
                     model's metric",
                    j + 1
                )));
            }
            let d = d.sqrt();
            g[j * k + j] = d;
            for i in j + 1..k {
                let mut x = g[i * k + j];
                for t in 0..j {
                    x -= g[i * k + t] * g[j * k + t];
                }
                g[i * k + j] = x / d;
            }
        }
        Ok(Self {
            metric,
            mean,
            modes,
            weighted_modes,
            factor: g,
        })
    }

    /// The projection of the flat array `x` (on the metric's basis).
    pub fn project(&self, x: &[f64]) -> Projected {
        let k = self.modes.len();
        let d: Vec<f64> = x.iter().zip(self.mean).map(|(a, m)| a - m).collect();
        let mut c: Vec<f64> = self.weighted_modes.iter().map(|w| dot(w, &d)).collect();
        // Solve L L^T c = g.
        let l = &self.factor;
        for i in 0..k {
            let mut s = c[i];
            for t in 0..i {
                s -= l[i * k + t] * c[t];
            }
            c[i] = s / l[i * k + i];
        }
        for i in (0..k).rev() {
            let mut s = c[i];
            for t in i + 1..k {
                s -= l[t * k + i] * c[t];
            }
            c[i] = s / l[i * k + i];
        }
        let mut r = d;
        for (cm, phi) in c.iter().zip(&self.modes) {
            for (ri, p) in r.iter_mut().zip(phi.iter()) {
                *ri -= cm * p;
            }
        }
        let residual = self.metric.inner(&r, &r).max(0.0).sqrt();
        Projected {
            coefficients: c,
            residual,
        }
    }
}
