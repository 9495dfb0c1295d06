//! One entry point per kind of population: the covariance features `F` (with `C = F F^T`)
//! of a formulation (I or II) by a method (analytic, Gauss, mid-point; discrete for point
//! populations). The sampled roads run on the engine of [`crate::family`]: the family's rule,
//! samples and weights, then the weighted Gram of `splinessm-stats`.

use std::borrow::Cow;

use faer::{Mat, Par};
use rayon::prelude::*;
use splinessm_stats::{frobenius_norm, mean_of_shapes, Features, Spectrum, WeightedSamples};

use crate::adaptive::{adaptive_rule, QuadratureEstimate};
use crate::adaptive_surface::{surface_adaptive_fits, surface_adaptive_rule};
use crate::banded::SymmetricBand;
use crate::error::CovarianceError;
use crate::family::{
    curve_breaks_of, curve_domain, curve_rule_of, surface_rule_of, CurveFamily, Integration, Needs,
    ShapeFamily, SurfaceFamily, Weighting,
};
use crate::options::{
    default_gauss_points_ii, exact_gauss_points_i, CovarianceOptions, Formulation, Method,
    DEFAULT_MIDPOINT_POINTS,
};
use crate::population::{CurvePopulation, PointPopulation, SurfacePopulation};
use crate::weights::{grid_area_weights, polyline_weights, surface_jacobian_on_grid};
use crate::{analytic, coefficient};
use splinessm_geometry::quadrature::MAX_GAUSS_POINTS;
use splinessm_geometry::{
    common_basis_curves, common_basis_surfaces, curves_share_basis, BSplineCurve, BSplineSurface,
    CurveReparam, KnotVector, SurfaceReparam,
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
    /// Gauss points per span or mid-point points per direction actually used (`None` for
    /// the closed form and the error-controlled rule, whose pieces are in `quadrature`).
    pub points: Option<usize>,
    /// What the error-controlled rule achieved ([`crate::adaptive`]; `None` for the other
    /// methods).
    pub quadrature: Option<QuadratureEstimate>,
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
fn samples_matrix<R: AsRef<[f64]>>(values: &[R]) -> Mat<f64> {
    Mat::from_fn(values.len(), values[0].as_ref().len(), |i, k| {
        values[i].as_ref()[k]
    })
}

/// What the Jacobian of formulation II measures: the length of a curve (or polyline) or the
/// area of a surface (or grid).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Extent {
    /// Curves and polylines.
    Length,
    /// Surfaces and grids.
    Area,
}

impl Extent {
    fn name(self) -> &'static str {
        match self {
            Extent::Length => "length",
            Extent::Area => "area",
        }
    }
}

/// The size of shapes given as flat points (`dim` numbers each, one array per shape): the
/// RMS distance of all their points from the common centroid. Computed on points divided by
/// their largest magnitude, so that neither 1e-200 nor 1e100 under- or overflows.
pub(crate) fn size_of<R: AsRef<[f64]>>(shapes: &[R], dim: usize) -> f64 {
    let top = shapes
        .iter()
        .flat_map(|s| s.as_ref().iter())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    if !(top > 0.0 && top.is_finite()) {
        return 0.0;
    }
    let count = shapes.iter().map(|s| s.as_ref().len() / dim).sum::<usize>() as f64;
    let centroid: Vec<f64> = (0..dim)
        .map(|c| {
            shapes
                .iter()
                .flat_map(|s| s.as_ref().chunks(dim).map(move |p| p[c] / top))
                .sum::<f64>()
                / count
        })
        .collect();
    let ms = shapes
        .iter()
        .flat_map(|s| s.as_ref().chunks(dim))
        .map(|p| {
            p.iter()
                .zip(&centroid)
                .map(|(x, m)| (x / top - m).powi(2))
                .sum::<f64>()
        })
        .sum::<f64>()
        / count;
    ms.sqrt() * top
}

/// The smallest length (area) of the mean shape, relative to the shapes' size (squared),
/// that formulation II takes: a mean built of shapes that cancel has a length of rounding,
/// about `1e-16` of their size.
const DEGENERATE_MEAN: f64 = 1e-9;

/// Refuses a mean shape whose length or area `measure` is not positive, or is rounding
/// relative to `size` ([`DEGENERATE_MEAN`]).
pub(crate) fn check_mean(measure: f64, size: f64, extent: Extent) -> Result<(), CovarianceError> {
    // 1e-9 s for a length, 1e-9 s^2 for an area.
    let floor = DEGENERATE_MEAN * size * if extent == Extent::Area { size } else { 1.0 };
    if measure.is_nan() || measure <= 0.0 || measure <= floor {
        return Err(CovarianceError::DegenerateMean {
            what: extent.name(),
            measure,
            size,
        });
    }
    Ok(())
}

fn weighted<R: AsRef<[f64]>>(
    values: &[R],
    dim: usize,
    weights: Vec<f64>,
    extent: Extent,
) -> Result<Features, CovarianceError> {
    let total: f64 = weights.iter().sum();
    check_mean(total, size_of(values, dim), extent)?;
    Ok(WeightedSamples::try_new(samples_matrix(values), dim, weights, total)?.features())
}

fn plain<R: AsRef<[f64]>>(
    values: &[R],
    dim: usize,
    weights: Vec<f64>,
) -> Result<Features, CovarianceError> {
    Ok(WeightedSamples::try_new(samples_matrix(values), dim, weights, 1.0)?.features())
}

pub(crate) fn analytic_refused(formulation: Formulation) -> Result<(), CovarianceError> {
    match formulation {
        Formulation::II => Err(CovarianceError::Unsupported(
            "formulation II has no closed form (its weight |J| is the square root of a polynomial, Sec. 3.2 of the paper); use Method::Gauss or Method::Midpoint".into(),
        )),
        Formulation::I => Ok(()),
    }
}

/// Normalizes weights by their sum, refusing a degenerate mean shape ([`check_mean`]) for
/// shapes of `size`.
fn normalized(mut w: Vec<f64>, size: f64, extent: Extent) -> Result<Vec<f64>, CovarianceError> {
    let total: f64 = w.iter().sum();
    check_mean(total, size, extent)?;
    w.iter_mut().for_each(|x| *x /= total);
    Ok(w)
}

/// The weighted mass matrix `M_w` of a rule on the basis of `mean` ([`coefficient`]): the
/// rule of `integration` on the breaks of `rule_curves` (their error-controlled rule when
/// `integration` is adaptive), weighted by `weighting`, whose Jacobian (eq. 12-14) or
/// arc-length (eq. 28-29) weights depend on the mean shape only, judged against shapes of
/// `size`. This is what makes the covariance of shapes on one basis a function of their
/// mean and scatter ([`crate::moments`]).
///
/// # Errors
/// [`CovarianceError`] for a rule that cannot be built or a degenerate mean shape.
pub(crate) fn curve_metric(
    rule_curves: &[BSplineCurve],
    mean: &BSplineCurve,
    integration: Integration,
    weighting: Weighting,
    size: f64,
) -> Result<SymmetricBand, CovarianceError> {
    let rule = match integration {
        Integration::Adaptive { .. } => {
            CurveFamily::new(rule_curves.to_vec())?
                .rule(integration, &[])?
                .quadrature
        }
        _ => curve_rule_of(rule_curves, &[], integration)?,
    };
    let weights = curve_rule_weights(mean, &rule, weighting, size)?;
    Ok(coefficient::weighted_mass_curve(
        mean.knots(),
        &rule.nodes,
        &weights,
    ))
}

/// As [`curve_metric`], for surfaces by a tensor rule.
///
/// # Errors
/// As [`curve_metric`].
pub(crate) fn surface_metric(
    rule_surfaces: &[BSplineSurface],
    mean: &BSplineSurface,
    integration: Integration,
    weighting: Weighting,
    size: f64,
) -> Result<SymmetricBand, CovarianceError> {
    let rule = surface_rule_of(rule_surfaces, std::iter::empty(), integration)?;
    let (nu, nv) = mean.n_control();
    coefficient::check_surface_plan(
        (nu, nv),
        (mean.knots_u().degree(), mean.knots_v().degree()),
        (rule.u.len(), rule.v.len()),
        mean.dim(),
    )?;
    let weights = surface_rule_weights(mean, &rule, weighting, size)?;
    Ok(coefficient::weighted_mass_surface(
        mean.knots_u(),
        mean.knots_v(),
        &rule,
        &weights,
    ))
}

/// The weights `omega_g / W` of a curve rule's points for `weighting`, from the `mean`
/// shape: the rule's own (formulation I), times `|J|` of the mean (eq. 12-13), or the arc
/// length around each point of the mean (eq. 29), normalized by their sum; `size` is the
/// size of the shapes ([`size_of`]) against which a degenerate mean is judged.
///
/// # Errors
/// [`CovarianceError::DegenerateMean`] when the weights of the mean are rounding against
/// `size` ([`check_mean`]).
pub(crate) fn curve_rule_weights(
    mean: &BSplineCurve,
    rule: &splinessm_geometry::quadrature::Rule,
    weighting: Weighting,
    size: f64,
) -> Result<Vec<f64>, CovarianceError> {
    let dim = mean.dim();
    Ok(match weighting {
        Weighting::Plain => rule.weights.clone(),
        Weighting::Jacobian => normalized(
            rule.nodes
                .iter()
                .zip(&rule.weights)
                .map(|(&u, &w)| {
                    w * crate::weights::curve_jacobian(&mean.derivatives(u, 1)[1], dim)[0]
                })
                .collect(),
            size,
            Extent::Length,
        )?,
        Weighting::Discrete => {
            let pts: Vec<f64> = rule.nodes.iter().flat_map(|&u| mean.point(u)).collect();
            normalized(polyline_weights(&pts, dim), size, Extent::Length)?
        }
    })
}

/// The weights of a surface tensor rule's points (u-major) for `weighting`, from the
/// `mean` shape; as [`curve_rule_weights`] with `|J|` of eq. 14 and the area of eq. 30.
///
/// # Errors
/// As [`curve_rule_weights`].
pub(crate) fn surface_rule_weights(
    mean: &BSplineSurface,
    rule: &crate::rule::TensorRule,
    weighting: Weighting,
    size: f64,
) -> Result<Vec<f64>, CovarianceError> {
    let dim = mean.dim();
    let base = rule.weights();
    Ok(match weighting {
        Weighting::Plain => base,
        Weighting::Jacobian => normalized(
            surface_jacobian_on_grid(mean, &rule.u.nodes, &rule.v.nodes)
                .iter()
                .zip(&base)
                .map(|(j, w)| w * j)
                .collect(),
            size,
            Extent::Area,
        )?,
        Weighting::Discrete => {
            let pts: Vec<f64> = rule
                .u
                .nodes
                .iter()
                .flat_map(|&u| rule.v.nodes.iter().flat_map(move |&v| mean.point(u, v)))
                .collect();
            normalized(
                grid_area_weights(&pts, dim, rule.u.len(), rule.v.len()),
                size,
                Extent::Area,
            )?
        }
    })
}

/// Features of curves on one basis by a rule, in coefficient space ([`crate::coefficient`]).
fn curve_coefficient_road(
    pop: &CurvePopulation,
    integration: Integration,
    weighting: Weighting,
    par: Par,
) -> Result<(Features, Option<QuadratureEstimate>), CovarianceError> {
    let common = on_common_basis(pop.curves())?;
    let dim = pop.dim();
    let knots = common[0].knots().clone();
    let rows: Vec<&[f64]> = common.iter().map(|c| c.control_flat()).collect();
    let (rule, estimate) = match integration {
        Integration::Adaptive { tolerance } => {
            // The rule of the curves' family (`CurveFamily::rule`), whose samples are here
            // those of the curves on the common basis: no evaluator per curve is built.
            // The breaks of the curves are those of the common basis, whose knots hold every
            // knot value of every curve.
            let breaks = curve_breaks_of(&common[..1], &[], knots.domain());
            let degree = pop.curves().iter().map(BSplineCurve::degree).max();
            let (rule, estimate) =
                adaptive_rule(&breaks, degree.unwrap_or(1), dim, tolerance, |nodes| {
                    Ok(samples_on_basis(&knots, &rows, dim, nodes))
                })?;
            (rule, Some(estimate))
        }
        _ => (curve_rule_of(pop.curves(), &[], integration)?, None),
    };
    let mean = BSplineCurve::from_flat(knots.clone(), dim, mean_of_shapes(&rows))?;
    let weights = curve_rule_weights(&mean, &rule, weighting, size_of(&rows, dim))?;
    let m = coefficient::weighted_mass_curve(&knots, &rule.nodes, &weights);
    let features = coefficient::features(&rows, dim, &coefficient::factor(&m)?, par);
    Ok((features, estimate))
}

/// The curves on their common basis ([`common_basis_curves`]): the curves themselves,
/// borrowed, when they are on one knot vector already.
///
/// # Errors
/// As [`common_basis_curves`].
pub(crate) fn on_common_basis(
    curves: &[BSplineCurve],
) -> Result<Cow<'_, [BSplineCurve]>, CovarianceError> {
    Ok(if curves_share_basis(curves) {
        Cow::Borrowed(curves)
    } else {
        Cow::Owned(common_basis_curves(curves)?)
    })
}

/// The points at `nodes` of the curves of control points `rows` (`dim` numbers per point)
/// on `knots`: per curve, `dim` numbers per node.
fn samples_on_basis(
    knots: &KnotVector,
    rows: &[&[f64]],
    dim: usize,
    nodes: &[f64],
) -> Vec<Vec<f64>> {
    let (a, b) = knots.domain();
    let basis: Vec<(usize, Vec<f64>)> = nodes
        .iter()
        .map(|&u| {
            let (span, n) = knots.basis(u.clamp(a, b));
            (span - knots.degree(), n)
        })
        .collect();
    rows.par_iter()
        .map(|row| {
            let mut out = vec![0.0; nodes.len() * dim];
            for (point, (first, n)) in out.chunks_exact_mut(dim).zip(&basis) {
                for (k, &nk) in n.iter().enumerate() {
                    let p = &row[(first + k) * dim..(first + k + 1) * dim];
                    for (x, &pc) in point.iter_mut().zip(p) {
                        *x += nk * pc;
                    }
                }
            }
            out
        })
        .collect()
}

/// Features of surfaces on one basis by a tensor rule, in coefficient space.
fn surface_coefficient_road(
    pop: &SurfacePopulation,
    integration: Integration,
    weighting: Weighting,
    par: Par,
) -> Result<(Features, Option<QuadratureEstimate>), CovarianceError> {
    let common = common_basis_surfaces(pop.surfaces())?;
    let dim = pop.dim();
    let (ku, kv) = (common[0].knots_u().clone(), common[0].knots_v().clone());
    let (nu, nv) = common[0].n_control();
    let (rule, estimate) = match integration {
        Integration::Adaptive { tolerance } => {
            let (rule, estimate) = surface_adaptive_rule(pop.surfaces(), tolerance)?;
            (rule, Some(estimate))
        }
        _ => (
            surface_rule_of(pop.surfaces(), std::iter::empty(), integration)?,
            None,
        ),
    };
    coefficient::check_surface_plan(
        (nu, nv),
        (ku.degree(), kv.degree()),
        (rule.u.len(), rule.v.len()),
        dim,
    )?;
    let rows: Vec<&[f64]> = common.iter().map(|c| c.control_flat()).collect();
    let mean =
        BSplineSurface::from_flat(ku.clone(), kv.clone(), dim, nu, nv, mean_of_shapes(&rows))?;
    let weights = surface_rule_weights(&mean, &rule, weighting, size_of(&rows, dim))?;
    let m = coefficient::weighted_mass_surface(&ku, &kv, &rule, &weights);
    let features = coefficient::features(&rows, dim, &coefficient::factor(&m)?, par);
    Ok((features, estimate))
}

/// The features of the weighted Gram of the samples `S_i(R_i(u_g))` at the points of a
/// family's rule (eq. 35-37): the forward covariance on the engine of [`crate::family`],
/// the same rule, samples and weights as the optimizer's objectives.
pub(crate) fn sampled_features<F: ShapeFamily>(
    family: &F,
    reparams: &[Option<&F::Reparam>],
    integration: Integration,
    weighting: Weighting,
    extent: Extent,
) -> Result<(Features, Option<QuadratureEstimate>), CovarianceError> {
    let dim = family.dim();
    let rule = family.rule(integration, reparams)?;
    let estimate = F::estimate(&rule);
    let needs = Needs {
        tangents: weighting == Weighting::Jacobian,
        gradient: false,
    };
    let jets: Vec<F::Jet> = (0..family.n_shapes())
        .into_par_iter()
        .map(|i| family.sample(i, reparams[i], &rule, needs))
        .collect();
    let values: Vec<&[f64]> = jets.iter().map(F::values).collect();
    let w = family.rule_weights(&rule);
    let features = match weighting {
        Weighting::Plain => plain(&values, dim, w),
        Weighting::Jacobian => {
            let tangents: Vec<&[f64]> = jets.iter().map(F::tangents).collect();
            let j = family.jacobian(&mean_of_shapes(&tangents));
            let w = w.iter().zip(&j).map(|(a, b)| a * b).collect();
            weighted(&values, dim, w, extent)
        }
        Weighting::Discrete => {
            let dw = family.discrete_weights(&mean_of_shapes(&values), &rule);
            weighted(&values, dim, dw.raw().to_vec(), extent)
        }
    }?;
    Ok((features, estimate))
}

/// The breakpoints that make every span one polynomial piece of every `S_i(R_i(u))`: the
/// reparameterizations' knots and the shapes' knots mapped back through `R_i^{-1}` (eq. 45),
/// inside the population's domain ([`CurveFamily::breaks`]).
///
pub fn curve_breaks(pop: &CurvePopulation) -> Vec<f64> {
    let domain = curve_domain(pop.curves()).expect("a population's curves share one domain");
    curve_breaks_of(pop.curves(), &reparam_refs(pop.reparams()), domain)
}

fn reparam_refs<R>(reparams: &[Option<R>]) -> Vec<Option<&R>> {
    reparams.iter().map(Option::as_ref).collect()
}

/// Covariance of a curve population.
///
/// # Errors
/// [`CovarianceError::Unsupported`] for analytic formulation II, [`CovarianceError`] for a
/// degenerate mean shape (II) or an invalid number of points (a Gauss count above
/// [`splinessm_geometry::quadrature::MAX_GAUSS_POINTS`] included).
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

/// What the forward covariance needs of a population besides its [`ShapeFamily`]: the
/// roads that do not sample `S_i(R_i)` (analytic, and quadrature folded into a weighted
/// mass matrix when no shape is reparameterized), so that one function ([`covariance`])
/// chooses the road for curves and surfaces.
trait Roads {
    /// The population's shape family.
    type Family: ShapeFamily;
    /// Whether any shape has a reparameterization.
    fn is_reparameterized(&self) -> bool;
    /// The highest degree `p` of the shapes and `d` of the reparameterizations (1 without),
    /// which size the Gauss rules (Table 2).
    fn degrees(&self) -> (usize, usize);
    /// Analytic formulation I (eq. 20, 22; eq. 44 under reparameterization).
    fn analytic(&self, par: Par) -> Result<Features, CovarianceError>;
    /// Whether the error-controlled rule ([`Integration::Adaptive`]) is offered for this
    /// population: always for curves; for surfaces without reparameterizations whose cell
    /// Gram fits ([`surface_adaptive_fits`]).
    fn adaptive(&self) -> bool;
    /// The rule folded into a weighted mass matrix (shapes without reparameterization).
    fn coefficient_road(
        &self,
        integration: Integration,
        weighting: Weighting,
        par: Par,
    ) -> Result<(Features, Option<QuadratureEstimate>), CovarianceError>;
    /// The weighted Gram of the samples at the rule's points, by the family.
    fn sample_road(
        &self,
        integration: Integration,
        weighting: Weighting,
    ) -> Result<(Features, Option<QuadratureEstimate>), CovarianceError>;
}

/// The [`Integration`] of a method with an optional count: Gauss by default with the
/// exact count of Table 2 for formulation I while it is at most
/// [`MAX_GAUSS_POINTS`], and otherwise (formulation II, or formulation I above 64 points)
/// the error-controlled rule with `tolerance` where the population has it (`adaptive`:
/// curves, surfaces without reparameterizations) or [`default_gauss_points_ii`] points;
/// mid-point with [`DEFAULT_MIDPOINT_POINTS`]. A count fixes the rule. `None` for the
/// analytic method.
pub fn integration_of(
    formulation: Formulation,
    method: Method,
    points: Option<usize>,
    degrees: (usize, usize),
    tolerance: f64,
    adaptive: bool,
) -> Option<Integration> {
    let (p, d) = degrees;
    match method {
        Method::Analytic => None,
        Method::Gauss => Some(match points {
            Some(n) => Integration::Gauss(n),
            None => {
                let exact = exact_gauss_points_i(p, d);
                match formulation {
                    Formulation::I if exact <= MAX_GAUSS_POINTS => Integration::Gauss(exact),
                    _ if adaptive => Integration::Adaptive { tolerance },
                    Formulation::I => Integration::Gauss(exact),
                    Formulation::II => Integration::Gauss(default_gauss_points_ii(p, d)),
                }
            }
        }),
        Method::Midpoint => Some(Integration::Midpoint(
            points.unwrap_or(DEFAULT_MIDPOINT_POINTS),
        )),
    }
}

/// The covariance of a population of curves or surfaces by `options`.
fn covariance<D: Roads>(
    pop: &D,
    options: &CovarianceOptions,
) -> Result<Covariance, CovarianceError> {
    let method = options.resolved_method();
    let integration = integration_of(
        options.formulation,
        method,
        options.points,
        pop.degrees(),
        options.tolerance,
        pop.adaptive(),
    );
    let (features, points, quadrature) = match integration {
        None => {
            analytic_refused(options.formulation)?;
            (pop.analytic(options.par)?, None, None)
        }
        Some(integration) => {
            integration.check()?;
            let weighting = Weighting::of(options.formulation, integration);
            if weighting == Weighting::Discrete && integration.points().is_some_and(|n| n < 2) {
                return Err(CovarianceError::Unsupported(format!(
                    "formulation II by the mid-point rule weights each point by the length \
                     (area) of the mean shape around it, which needs at least 2 points per \
                     direction, got {}",
                    integration.points().unwrap_or(0)
                )));
            }
            let (features, estimate) = if pop.is_reparameterized() {
                pop.sample_road(integration, weighting)?
            } else {
                pop.coefficient_road(integration, weighting, options.par)?
            };
            (features, integration.points(), estimate)
        }
    };
    Ok(Covariance {
        features,
        formulation: options.formulation,
        method: Some(method),
        points,
        quadrature,
    })
}

impl Roads for CurvePopulation {
    type Family = CurveFamily;

    fn adaptive(&self) -> bool {
        true
    }

    fn is_reparameterized(&self) -> bool {
        CurvePopulation::is_reparameterized(self)
    }

    fn degrees(&self) -> (usize, usize) {
        let p = self.curves().iter().map(|c| c.degree()).max().unwrap_or(1);
        let d = self
            .reparams()
            .iter()
            .flatten()
            .map(CurveReparam::degree)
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

    fn coefficient_road(
        &self,
        integration: Integration,
        weighting: Weighting,
        par: Par,
    ) -> Result<(Features, Option<QuadratureEstimate>), CovarianceError> {
        curve_coefficient_road(self, integration, weighting, par)
    }

    fn sample_road(
        &self,
        integration: Integration,
        weighting: Weighting,
    ) -> Result<(Features, Option<QuadratureEstimate>), CovarianceError> {
        let family = CurveFamily::new(self.curves().to_vec())?;
        sampled_features(
            &family,
            &reparam_refs(self.reparams()),
            integration,
            weighting,
            Extent::Length,
        )
    }
}

impl Roads for SurfacePopulation {
    type Family = SurfaceFamily;

    fn adaptive(&self) -> bool {
        let degrees = self.surfaces().iter().fold((1, 1), |(p, q), s| {
            (p.max(s.degree().0), q.max(s.degree().1))
        });
        !SurfacePopulation::is_reparameterized(self) && surface_adaptive_fits(degrees, self.dim())
    }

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
            .map(|r: &SurfaceReparam| r.knots_u().degree().max(r.knots_v().degree()))
            .max()
            .unwrap_or(1);
        (p, d)
    }

    fn analytic(&self, par: Par) -> Result<Features, CovarianceError> {
        if SurfacePopulation::is_reparameterized(self) {
            return Err(CovarianceError::Unsupported(
                "formulation I of reparameterized surfaces has no closed form (the image of a knot span is not a rectangle, Sec. 4.2.1); use Method::Gauss or Method::Midpoint".into(),
            ));
        }
        analytic::surface_features(self, par)
    }

    fn coefficient_road(
        &self,
        integration: Integration,
        weighting: Weighting,
        par: Par,
    ) -> Result<(Features, Option<QuadratureEstimate>), CovarianceError> {
        surface_coefficient_road(self, integration, weighting, par)
    }

    fn sample_road(
        &self,
        integration: Integration,
        weighting: Weighting,
    ) -> Result<(Features, Option<QuadratureEstimate>), CovarianceError> {
        let family = SurfaceFamily::new(self.surfaces().to_vec())?;
        sampled_features(
            &family,
            &reparam_refs(self.reparams()),
            integration,
            weighting,
            Extent::Area,
        )
    }
}

/// Covariance of landmark sets by the discrete forms: formulation I is the plain
/// `D / nP` (eq. 7a, 26-27); formulation II weights each landmark by the arc length
/// (eq. 28-29) or area (eq. 30) around it on the mean shape.
///
/// # Errors
/// [`CovarianceError::DegenerateMean`] when the mean shape has a length (area) of zero or of
/// rounding relative to the shapes' size (II).
pub fn point_covariance(
    pop: &PointPopulation,
    formulation: Formulation,
) -> Result<Covariance, CovarianceError> {
    let dim = pop.dim();
    let np = pop.n_points();
    let features = match formulation {
        Formulation::I => plain(pop.shapes(), dim, vec![1.0 / np as f64; np])?,
        Formulation::II => {
            if np < 2 {
                return Err(CovarianceError::Unsupported(format!(
                    "formulation II weights each landmark by the length of the mean shape \
                     around it, which needs at least 2 landmarks per shape, got {np}"
                )));
            }
            let mean = mean_of_shapes(pop.shapes());
            let (w, extent) = match pop.grid() {
                Some((nu, nv)) => (grid_area_weights(&mean, dim, nu, nv), Extent::Area),
                None => (polyline_weights(&mean, dim), Extent::Length),
            };
            weighted(pop.shapes(), dim, w, extent)?
        }
    };
    Ok(Covariance {
        features,
        formulation,
        method: None,
        points: Some(np),
        quadrature: None,
    })
}
