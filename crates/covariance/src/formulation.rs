//! One entry point per kind of population: the covariance features `F` (with `C = F F^T`)
//! of a formulation (I or II) by a method (analytic, Gauss, mid-point; discrete for point
//! populations). Everything below is the pipeline rule -> samples -> weights -> Gram.

use faer::{Mat, Par};
use splinessm_stats::{frobenius_norm, Features, Spectrum, WeightedSamples};

use crate::error::CovarianceError;
use crate::options::{
    default_gauss_points_ii, exact_gauss_points_i, CovarianceOptions, Formulation, Method,
    DEFAULT_MIDPOINT_POINTS,
};
use crate::population::{CurvePopulation, PointPopulation, SurfacePopulation};
use crate::rule::{gauss_on_breaks, midpoint, union_breaks, TensorRule};
use crate::sampling::{sample_curves, sample_surfaces};
use crate::weights::{
    curve_jacobian, grid_area_weights, polyline_weights, surface_jacobian, surface_jacobian_on_grid,
};
use crate::{analytic, coefficient};
use splinessm_geometry::quadrature::Rule;
use splinessm_geometry::{
    common_basis_curves, common_basis_surfaces, BSplineCurve, BSplineSurface,
};

/// The covariance of a population in factored form, with what produced it.
#[derive(Debug, Clone)]
pub struct Covariance {
    /// `F` with `C = F F^T` (rows: shapes).
    pub features: Features,
    /// The formulation used.
    pub formulation: Formulation,
    /// The method used (`None` for the discrete forms of point populations).
    pub method: Option<Method>,
    /// Gauss points per span or mid-point points per direction actually used.
    pub points: Option<usize>,
}

impl Covariance {
    /// Number of shapes.
    pub fn n_shapes(&self) -> usize {
        self.features.matrix.nrows()
    }

    /// The nS x nS covariance matrix.
    pub fn matrix(&self, par: Par) -> Mat<f64> {
        self.features.covariance(par)
    }

    /// The Frobenius norm (eq. 48), from the smaller of `F F^T` and `F^T F` (equal norms:
    /// both are `sqrt(sum lambda^2)`).
    pub fn frobenius(&self, par: Par) -> f64 {
        let f = &self.features.matrix;
        if f.nrows() <= f.ncols() {
            frobenius_norm(self.features.covariance(par).as_ref())
        } else {
            frobenius_norm(self.features.feature_covariance(par).as_ref())
        }
    }

    /// Eigenvalues and eigenvectors (eq. 6, 9).
    ///
    /// # Errors
    /// [`CovarianceError::Stats`] if the eigensolver fails.
    pub fn spectrum(&self, par: Par) -> Result<Spectrum, CovarianceError> {
        Ok(Spectrum::of_features(&self.features, par)?)
    }
}

/// Packs per-shape samples into the samples matrix.
fn samples_matrix(values: &[Vec<f64>]) -> Mat<f64> {
    Mat::from_fn(values.len(), values[0].len(), |i, k| values[i][k])
}

/// Column means of per-shape samples.
fn mean_samples(values: &[Vec<f64>]) -> Vec<f64> {
    let mut m = vec![0.0; values[0].len()];
    for v in values {
        for (a, b) in m.iter_mut().zip(v) {
            *a += b;
        }
    }
    let inv = 1.0 / values.len() as f64;
    m.iter_mut().for_each(|x| *x *= inv);
    m
}

fn weighted(
    values: &[Vec<f64>],
    dim: usize,
    weights: Vec<f64>,
) -> Result<Features, CovarianceError> {
    let total: f64 = weights.iter().sum();
    if total.is_nan() || total <= 0.0 {
        return Err(CovarianceError::DegenerateMean(total));
    }
    Ok(WeightedSamples::try_new(samples_matrix(values), dim, weights, total)?.features())
}

fn plain(values: &[Vec<f64>], dim: usize, weights: Vec<f64>) -> Result<Features, CovarianceError> {
    Ok(WeightedSamples::try_new(samples_matrix(values), dim, weights, 1.0)?.features())
}

fn analytic_refused(formulation: Formulation) -> Result<(), CovarianceError> {
    match formulation {
        Formulation::II => Err(CovarianceError::Unsupported(
            "formulation II has no closed form (its weight |J| is the square root of a polynomial, Sec. 3.2 of the paper); use --method gauss or --method midpoint".into(),
        )),
        Formulation::I => Ok(()),
    }
}

/// How the points of a rule are weighted.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Weighting {
    /// The rule's own weights, normalizer 1 (formulation I, eq. 10 and 26).
    Plain,
    /// Rule weight times `|J|` of the mean shape, normalized by their sum (eq. 12-14).
    Jacobian,
    /// Arc length (eq. 29) or area (eq. 30) around each point of the mean shape, normalized.
    Discrete,
}

/// Normalizes weights by their sum, refusing a degenerate mean shape.
fn normalized(mut w: Vec<f64>) -> Result<Vec<f64>, CovarianceError> {
    let total: f64 = w.iter().sum();
    if total.is_nan() || total <= 0.0 {
        return Err(CovarianceError::DegenerateMean(total));
    }
    w.iter_mut().for_each(|x| *x /= total);
    Ok(w)
}

/// Features of curves on one basis by a rule, in coefficient space ([`crate::coefficient`]).
fn curve_coefficient_road(
    pop: &CurvePopulation,
    rule: &Rule,
    weighting: Weighting,
    par: Par,
) -> Result<Features, CovarianceError> {
    let common = common_basis_curves(pop.curves())?;
    let dim = pop.dim();
    let knots = common[0].knots().clone();
    let rows: Vec<&[f64]> = common.iter().map(|c| c.control_flat()).collect();
    let mean = BSplineCurve::from_flat(knots.clone(), dim, mean_samples_slices(&rows))?;
    let weights = match weighting {
        Weighting::Plain => rule.weights.clone(),
        Weighting::Jacobian => normalized(
            rule.nodes
                .iter()
                .zip(&rule.weights)
                .map(|(&u, &w)| w * curve_jacobian(&mean.derivatives(u, 1)[1], dim)[0])
                .collect(),
        )?,
        Weighting::Discrete => {
            let pts: Vec<f64> = rule.nodes.iter().flat_map(|&u| mean.point(u)).collect();
            normalized(polyline_weights(&pts, dim))?
        }
    };
    let m = coefficient::weighted_mass_curve(&knots, &rule.nodes, &weights);
    Ok(coefficient::features(
        &rows,
        dim,
        &coefficient::factor(&m),
        par,
    ))
}

/// Features of surfaces on one basis by a tensor rule, in coefficient space.
fn surface_coefficient_road(
    pop: &SurfacePopulation,
    rule: &TensorRule,
    weighting: Weighting,
    par: Par,
) -> Result<Features, CovarianceError> {
    let common = common_basis_surfaces(pop.surfaces())?;
    let dim = pop.dim();
    let (ku, kv) = (common[0].knots_u().clone(), common[0].knots_v().clone());
    let (nu, nv) = common[0].n_control();
    let rows: Vec<&[f64]> = common.iter().map(|c| c.control_flat()).collect();
    let mean = BSplineSurface::from_flat(
        ku.clone(),
        kv.clone(),
        dim,
        nu,
        nv,
        mean_samples_slices(&rows),
    )?;
    let base = rule.weights();
    let weights = match weighting {
        Weighting::Plain => base,
        Weighting::Jacobian => normalized(
            surface_jacobian_on_grid(&mean, &rule.u.nodes, &rule.v.nodes)
                .iter()
                .zip(&base)
                .map(|(j, w)| w * j)
                .collect(),
        )?,
        Weighting::Discrete => {
            let mean = &mean;
            let pts: Vec<f64> = rule
                .u
                .nodes
                .iter()
                .flat_map(|&u| rule.v.nodes.iter().flat_map(move |&v| mean.point(u, v)))
                .collect();
            normalized(grid_area_weights(&pts, dim, rule.u.len(), rule.v.len()))?
        }
    };
    let m = coefficient::weighted_mass_surface(&ku, &kv, rule, &weights);
    Ok(coefficient::features(
        &rows,
        dim,
        &coefficient::factor(&m),
        par,
    ))
}

/// Column means of flat rows.
fn mean_samples_slices(rows: &[&[f64]]) -> Vec<f64> {
    let mut m = vec![0.0; rows[0].len()];
    for r in rows {
        m.iter_mut()
            .zip(r.iter())
            .for_each(|(a, b)| *a += b / rows.len() as f64);
    }
    m
}

/// The breakpoints that make every span one polynomial piece of every `S_i(R_i(u))`: the
/// reparameterizations' knots and the shapes' knots mapped back through `R_i^{-1}` (eq. 45).
pub fn curve_breaks(pop: &CurvePopulation) -> Vec<f64> {
    union_breaks(
        pop.curves()
            .iter()
            .zip(pop.reparams())
            .map(|(c, r)| match r {
                None => c.knots().breakpoints(),
                Some(r) => {
                    let mut b: Vec<f64> = c
                        .knots()
                        .breakpoints()
                        .iter()
                        .map(|&x| r.inverse(x))
                        .collect();
                    b.extend(r.knots().breakpoints());
                    b
                }
            }),
    )
}

/// Covariance of a curve population.
///
/// # Errors
/// [`CovarianceError::Unsupported`] for analytic formulation II, [`CovarianceError`] for a
/// degenerate mean shape (II) or an invalid number of points.
pub fn curve_covariance(
    pop: &CurvePopulation,
    options: &CovarianceOptions,
) -> Result<Covariance, CovarianceError> {
    covariance(pop, options)
}

/// Covariance of a surface population.
///
/// # Errors
/// As [`curve_covariance`]; analytic formulation I under reparameterization is refused
/// (no closed form: the reparameterized domain of a knot span is not a rectangle, Sec. 4.2.1).
pub fn surface_covariance(
    pop: &SurfacePopulation,
    options: &CovarianceOptions,
) -> Result<Covariance, CovarianceError> {
    covariance(pop, options)
}

/// What the formulations need of a population of curves or of surfaces, so that one
/// function ([`covariance`]) chooses the road for both: analytic, quadrature in coefficient
/// space (no reparameterization: every sample is linear in the control points), or
/// quadrature on the samples `S_i(R_i(u_g))`.
trait Domain {
    /// A quadrature rule on the parameter domain.
    type Rule;
    /// Whether any shape has a reparameterization.
    fn is_reparameterized(&self) -> bool;
    /// The highest degree `p` of the shapes and `d` of the reparameterizations (1 without),
    /// which size the Gauss rules (Table 2).
    fn degrees(&self) -> (usize, usize);
    /// Analytic formulation I (eq. 20, 22; eq. 44 under reparameterization).
    fn analytic(&self, par: Par) -> Result<Features, CovarianceError>;
    /// `n` Gauss points per span of every span that is one polynomial piece of every
    /// `S_i(R_i)` (eq. 45), in each direction.
    fn gauss_rule(&self, n: usize) -> Result<Self::Rule, CovarianceError>;
    /// `n` mid-points in each direction.
    fn midpoint_rule(n: usize) -> Result<Self::Rule, CovarianceError>;
    /// The rule folded into a weighted mass matrix (shapes without reparameterization).
    fn coefficient_road(
        &self,
        rule: &Self::Rule,
        weighting: Weighting,
        par: Par,
    ) -> Result<Features, CovarianceError>;
    /// The weighted Gram of the samples at the rule's points.
    fn sample_road(
        &self,
        rule: &Self::Rule,
        weighting: Weighting,
    ) -> Result<Features, CovarianceError>;
}

/// The covariance of a population of curves or surfaces by `options`.
fn covariance<D: Domain>(
    pop: &D,
    options: &CovarianceOptions,
) -> Result<Covariance, CovarianceError> {
    let ii = options.formulation == Formulation::II;
    let method = options.resolved_method();
    let (features, points) = match method {
        Method::Analytic => {
            analytic_refused(options.formulation)?;
            (pop.analytic(options.par)?, None)
        }
        method => {
            let (n, rule, weighting) = if method == Method::Gauss {
                let (p, d) = pop.degrees();
                let n = options.points.unwrap_or(if ii {
                    default_gauss_points_ii(p, d)
                } else {
                    exact_gauss_points_i(p, d)
                });
                let weighting = if ii {
                    Weighting::Jacobian
                } else {
                    Weighting::Plain
                };
                (n, pop.gauss_rule(n)?, weighting)
            } else {
                let n = options.points.unwrap_or(DEFAULT_MIDPOINT_POINTS);
                let weighting = if ii {
                    Weighting::Discrete
                } else {
                    Weighting::Plain
                };
                (n, D::midpoint_rule(n)?, weighting)
            };
            let features = if pop.is_reparameterized() {
                pop.sample_road(&rule, weighting)?
            } else {
                pop.coefficient_road(&rule, weighting, options.par)?
            };
            (features, Some(n))
        }
    };
    Ok(Covariance {
        features,
        formulation: options.formulation,
        method: Some(method),
        points,
    })
}

impl Domain for CurvePopulation {
    type Rule = Rule;

    fn is_reparameterized(&self) -> bool {
        CurvePopulation::is_reparameterized(self)
    }

    fn degrees(&self) -> (usize, usize) {
        let p = self.curves().iter().map(|c| c.degree()).max().unwrap_or(1);
        let d = self
            .reparams()
            .iter()
            .flatten()
            .map(|r| r.degree())
            .max()
            .unwrap_or(1);
        (p, d)
    }

    fn analytic(&self, par: Par) -> Result<Features, CovarianceError> {
        if CurvePopulation::is_reparameterized(self) {
            crate::reparam_analytic::curve_features(self)
        } else {
            analytic::curve_features(self, par)
        }
    }

    fn gauss_rule(&self, n: usize) -> Result<Rule, CovarianceError> {
        Ok(gauss_on_breaks(&curve_breaks(self), n)?)
    }

    fn midpoint_rule(n: usize) -> Result<Rule, CovarianceError> {
        Ok(midpoint(n)?)
    }

    fn coefficient_road(
        &self,
        rule: &Rule,
        weighting: Weighting,
        par: Par,
    ) -> Result<Features, CovarianceError> {
        curve_coefficient_road(self, rule, weighting, par)
    }

    fn sample_road(&self, rule: &Rule, weighting: Weighting) -> Result<Features, CovarianceError> {
        let dim = self.dim();
        let s = sample_curves(self, &rule.nodes, weighting == Weighting::Jacobian);
        match weighting {
            Weighting::Plain => plain(&s.values, dim, rule.weights.clone()),
            Weighting::Jacobian => {
                let j = curve_jacobian(s.mean_derivatives.as_deref().unwrap_or_default(), dim);
                let w = rule.weights.iter().zip(&j).map(|(a, b)| a * b).collect();
                weighted(&s.values, dim, w)
            }
            Weighting::Discrete => {
                let w = polyline_weights(&mean_samples(&s.values), dim);
                weighted(&s.values, dim, w)
            }
        }
    }
}

impl Domain for SurfacePopulation {
    type Rule = TensorRule;

    fn is_reparameterized(&self) -> bool {
        SurfacePopulation::is_reparameterized(self)
    }

    fn degrees(&self) -> (usize, usize) {
        let p = self
            .surfaces()
            .iter()
            .map(|s| s.degree().0.max(s.degree().1))
            .max()
            .unwrap_or(1);
        let d = self
            .reparams()
            .iter()
            .flatten()
            .map(|r| r.knots_u().degree().max(r.knots_v().degree()))
            .max()
            .unwrap_or(1);
        (p, d)
    }

    fn analytic(&self, par: Par) -> Result<Features, CovarianceError> {
        if SurfacePopulation::is_reparameterized(self) {
            return Err(CovarianceError::Unsupported(
                "formulation I of reparameterized surfaces has no closed form (the image of a knot span is not a rectangle, Sec. 4.2.1); use --method gauss".into(),
            ));
        }
        analytic::surface_features(self, par)
    }

    fn gauss_rule(&self, n: usize) -> Result<TensorRule, CovarianceError> {
        let (bu, bv): (Vec<Vec<f64>>, Vec<Vec<f64>>) = self
            .surfaces()
            .iter()
            .zip(self.reparams())
            .map(|(s, r)| match r {
                None => (s.knots_u().breakpoints(), s.knots_v().breakpoints()),
                Some(r) => (
                    [r.knots_u().breakpoints(), s.knots_u().breakpoints()].concat(),
                    [r.knots_v().breakpoints(), s.knots_v().breakpoints()].concat(),
                ),
            })
            .unzip();
        Ok(TensorRule {
            u: gauss_on_breaks(&union_breaks(bu), n)?,
            v: gauss_on_breaks(&union_breaks(bv), n)?,
        })
    }

    fn midpoint_rule(n: usize) -> Result<TensorRule, CovarianceError> {
        Ok(TensorRule {
            u: midpoint(n)?,
            v: midpoint(n)?,
        })
    }

    fn coefficient_road(
        &self,
        rule: &TensorRule,
        weighting: Weighting,
        par: Par,
    ) -> Result<Features, CovarianceError> {
        surface_coefficient_road(self, rule, weighting, par)
    }

    fn sample_road(
        &self,
        rule: &TensorRule,
        weighting: Weighting,
    ) -> Result<Features, CovarianceError> {
        let dim = self.dim();
        let s = sample_surfaces(self, rule, weighting == Weighting::Jacobian);
        match weighting {
            Weighting::Plain => plain(&s.values, dim, rule.weights()),
            Weighting::Jacobian => {
                let j = surface_jacobian(s.mean_derivatives.as_deref().unwrap_or_default(), dim);
                let w = rule.weights().iter().zip(&j).map(|(a, b)| a * b).collect();
                weighted(&s.values, dim, w)
            }
            Weighting::Discrete => {
                let w =
                    grid_area_weights(&mean_samples(&s.values), dim, rule.u.len(), rule.v.len());
                weighted(&s.values, dim, w)
            }
        }
    }
}

/// Covariance of landmark sets by the discrete forms: formulation I is the plain
/// `D / nP` (eq. 7a, 26-27); formulation II weights each landmark by the arc length
/// (eq. 28-29) or area (eq. 30) around it on the mean shape.
///
/// # Errors
/// [`CovarianceError::DegenerateMean`] when the mean shape has zero length (II).
pub fn point_covariance(
    pop: &PointPopulation,
    formulation: Formulation,
) -> Result<Covariance, CovarianceError> {
    let dim = pop.dim();
    let np = pop.n_points();
    let features = match formulation {
        Formulation::I => plain(pop.shapes(), dim, vec![1.0 / np as f64; np])?,
        Formulation::II => {
            let mean = mean_samples(pop.shapes());
            let w = match pop.grid() {
                Some((nu, nv)) => grid_area_weights(&mean, dim, nu, nv),
                None => polyline_weights(&mean, dim),
            };
            weighted(pop.shapes(), dim, w)?
        }
    };
    Ok(Covariance {
        features,
        formulation,
        method: None,
        points: Some(np),
    })
}
