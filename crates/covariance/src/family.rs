//! The engine of the sampled covariance: one kind of shape (a *family*) owns the steps
//! rule -> samples -> weights -> pull-back of the pipeline, and one generic path (the forward
//! covariance of [`crate::curve_covariance`] / [`crate::surface_covariance`], and the
//! description-length objectives of `splinessm-mdl`) runs on any family.
//!
//! For a population `S_i`, `i = 1..nS`, with reparameterizations `R_i` (eq. 31-34), the
//! sampled covariance is the weighted Gram of the samples `x_ig = S_i(R_i(u_g))` at the points
//! `u_g` of a rule (eq. 35-37),
//! `C = 1/(nS-1) sum_g omega_g Xc_g Xc_g^T`, with `omega_g` the rule's weight (formulation I,
//! eq. 10, 26), the rule's weight times `|J|` of the mean shape over its total (formulation
//! II by Gauss, eq. 12-14), or the arc length or area around the mean landmark over the total
//! (formulation II by mid-point, eq. 28-30). The Gram, its spectrum and the kernel of the
//! eigenvalue derivatives know nothing of B-splines and live in `splinessm-stats`
//! ([`splinessm_stats::kernel`]); [`splinessm_stats::mean_of_shapes`] is the one mean over
//! shapes.
//!
//! # The domain a population integrates over
//!
//! A population integrates over the *common knot domain* of its shapes (per direction for
//! surfaces): shapes whose domains differ are refused ([`CovarianceError::Domain`]). Gauss
//! rules lie on the union of the breakpoints inside that domain and mid-point rules divide
//! it into equal intervals, so the analytic, Gauss and mid-point roads integrate the same
//! integral (on knots `[0, 0, 0, 1, 2, 2, 2]` the domain is `[0, 2]`, not `[0, 1]`).
//! Reparameterizations map `[0, 1]` onto itself (eq. 32, 34), so a reparameterized shape
//! must have the unit domain ([`CovarianceError::ReparamDomain`]).

use splinessm_geometry::quadrature::{QuadratureError, Rule, MAX_GAUSS_COUNT};
use splinessm_geometry::{
    BSplineCurve, BSplineSurface, CurveReparam, KnotVector, Piecewise, SurfaceReparam,
};

use rayon::prelude::*;

use crate::adaptive::{adaptive_rule, QuadratureEstimate};
use crate::adaptive_surface::surface_adaptive_rule;
use crate::error::CovarianceError;
use crate::options::Formulation;
use crate::rule::{gauss_on_breaks, midpoint_on_domain, union_breaks, TensorRule};
use crate::weights::{
    curve_jacobian, surface_jacobian, ArcLengthWeights, AreaWeights, DiscreteWeights,
};

/// Where the sample points of a sampled covariance go (Sec. 3.3): the one choice shared by
/// the covariance options ([`crate::Method`] with a count) and the optimizer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integration {
    /// Gauss-Legendre with this many points per span of the union of the shapes' and the
    /// reparameterizations' breakpoints, the shapes' mapped back through `R_i^{-1}` (eq. 45);
    /// 1 to [`MAX_GAUSS_COUNT`] points, counts above 64 as composite
    /// pieces of 64 points ([`crate::rule::gauss_pieces`]).
    Gauss(usize),
    /// `n` landmarks at the mid-points of `n` equal intervals of the domain (eq. 26, 28), as
    /// in the paper's Sec. 6.4; at least 1.
    Midpoint(usize),
    /// The error-controlled Gauss rule of [`crate::adaptive`] on the same spans as
    /// [`Integration::Gauss`]: pieces bisected until the estimated relative error of the
    /// covariance, in formulation I and in formulation II, is below `tolerance`
    /// (in `(0, 1)`; [`crate::adaptive::DEFAULT_TOLERANCE`] by default). For surfaces the
    /// tensor counterpart of [`crate::adaptive_surface`], without reparameterizations.
    Adaptive {
        /// The relative tolerance on the covariance (Frobenius norm).
        tolerance: f64,
    },
}

impl Integration {
    /// Refuses a Gauss count outside `1..=MAX_GAUSS_COUNT`, an empty mid-point rule and a
    /// tolerance outside `(0, 1)`.
    ///
    /// # Errors
    /// [`QuadratureError`] for such a count or tolerance.
    pub fn check(self) -> Result<(), QuadratureError> {
        match self {
            Self::Gauss(n) if n == 0 || n > MAX_GAUSS_COUNT => Err(QuadratureError::GaussCount(n)),
            Self::Midpoint(0) => Err(QuadratureError::NoPoints),
            Self::Adaptive { tolerance } => crate::adaptive::check_tolerance(tolerance),
            _ => Ok(()),
        }
    }

    /// The count: Gauss points per span or mid-points per direction (`None` for the
    /// error-controlled rule, whose pieces are found on the population).
    pub fn points(self) -> Option<usize> {
        match self {
            Self::Gauss(n) | Self::Midpoint(n) => Some(n),
            Self::Adaptive { .. } => None,
        }
    }
}

/// How the points of a rule are weighted: the weights `omega_g` of the Gram.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Weighting {
    /// The rule's own weights, normalizer 1 (formulation I, eq. 10 and 26).
    Plain,
    /// Rule weight times `|J|` of the mean shape, normalized by their sum (eq. 12-14).
    Jacobian,
    /// Arc length (eq. 29) or area (eq. 30) around each point of the mean shape, normalized.
    Discrete,
}

impl Weighting {
    /// The weighting of a formulation under a rule: formulation I is plain, formulation II
    /// weights by `|J|` at Gauss points and by length or area at mid-point landmarks.
    pub fn of(formulation: Formulation, integration: Integration) -> Self {
        match (formulation, integration) {
            (Formulation::I, _) => Self::Plain,
            (Formulation::II, Integration::Gauss(_) | Integration::Adaptive { .. }) => {
                Self::Jacobian
            }
            (Formulation::II, Integration::Midpoint(_)) => Self::Discrete,
        }
    }
}

/// What a sampling must produce besides the samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Needs {
    /// The tangents `d/du S_i(R_i(u))` whose mean gives `|J|` (formulation II by Gauss).
    pub tangents: bool,
    /// What [`ShapeFamily::pull_back`] needs (first derivatives of `S_i`, and second ones
    /// when `tangents` is set too).
    pub gradient: bool,
}

/// The weight part of the gradient under [`Weighting::Jacobian`], for
/// [`ShapeFamily::pull_back`]: with `omega_g = w_g J_g / W`, `W = sum_h w_h J_h`,
/// `dDL = sum_g coefficient_g dJ_g` summed with the derivative of the mean tangents
/// `T_g = 1/nS sum_i d/du S_i(R_i(u_g))`.
#[derive(Debug, Clone, Copy)]
pub struct JacobianTerm<'a> {
    /// Per point, `w_g / W (q_g - qbar) / ((nS - 1) nS)` ([`splinessm_stats::SampleGradient`];
    /// the `1 / nS` is the mean's).
    pub coefficient: &'a [f64],
    /// The mean tangents, laid out like [`ShapeFamily::tangents`].
    pub mean_tangents: &'a [f64],
    /// `J_g = |J|` of the mean shape per point.
    pub jacobian: &'a [f64],
}

/// One kind of shape (open curves, closed curves in [`crate::closed`], surfaces) as the engine of
/// the sampled covariance and of its gradient in the reparameterizations.
///
/// A family holds its shapes (all of one dimension, on one common parameter domain) and
/// answers, for reparameterizations `R_i` given at each call (they change every iteration of
/// the optimizer): where the sample points go ([`ShapeFamily::rule`]), the samples
/// `S_i(R_i(u_g))` with the derivatives the weights and the gradient need
/// ([`ShapeFamily::sample`]), the weights' shape-dependent parts (`|J|` from mean tangents,
/// [`ShapeFamily::jacobian`]; arc length or area, [`ShapeFamily::discrete_weights`]), and
/// the pull-back of sample gradients to the coefficients of `R_i`
/// ([`ShapeFamily::pull_back`]). The generic code around it (centering, Gram, spectrum,
/// the kernel `Z = P G Xc`, the normalizer's derivative) is written once.
///
/// # Adding a family (closed periodic curves, say)
///
/// Implement this trait for a struct holding the shapes (and what makes them fast to
/// evaluate, as [`CurveFamily`] holds power-basis pieces), then:
///
/// * `Reparam`: the reparameterization type (for closed curves, a periodic `R` with a
///   shift); `Rule`: the rule plus whatever per-node data of the reparameterization basis
///   the family wants to precompute (its nodes and weights must be reachable for
///   [`ShapeFamily::rule_weights`]); `Jet`: one shape's samples and derivatives.
/// * [`ShapeFamily::rule`]: Gauss per span of the union of breaks (the shapes' knots mapped
///   back through `R_i^{-1}`, eq. 45, and the reparameterizations' knots) and mid-point
///   landmarks, both on the family's domain (a closed curve's period). Refuse an
///   [`Integration`] that fails [`Integration::check`].
/// * [`ShapeFamily::sample`]: for point `g`, `dim` numbers per point in
///   [`ShapeFamily::values`]; with [`Needs::tangents`], `d/du S_i(R_i(u_g))` in
///   [`ShapeFamily::tangents`] (`dim` per point for curves, `2 dim` for surfaces: `T_u` then
///   `T_v`); with [`Needs::gradient`], what `pull_back` reads. No allocation per node: this
///   is the optimizer's hot path.
/// * [`ShapeFamily::jacobian`]: `|J|` from mean tangents (eq. 13 for curves, 14 for
///   surfaces); [`ShapeFamily::discrete_weights`]: the mean landmarks' weights (a closed
///   polyline also has the segment from the last landmark to the first).
/// * [`ShapeFamily::pull_back`]: `dDL/db_ik = sum_g dx_ig . dx_ig/db_ik` plus, with a
///   [`JacobianTerm`], `sum_g coefficient_g dJ_g/dT_g . dT_ig/db_ik`.
///
/// The forward covariance then needs the family's population type to call
/// `sampled_features` (crate-internal) as [`crate::CurvePopulation`] does, and the optimizer
/// one objective struct that holds the family; nothing else changes.
pub trait ShapeFamily: Sync {
    /// A reparameterization of one shape.
    type Reparam: Sync;
    /// A rule on the family's domain, with what the family precomputes at its nodes.
    type Rule: Sync;
    /// One shape's samples and their derivatives at the points of a rule.
    type Jet: Send + Sync;

    /// How many curve points' work one point of this family's rules is (for the decision
    /// to sample shapes in parallel).
    const POINT_COST: usize = 1;

    /// Number of shapes.
    fn n_shapes(&self) -> usize;

    /// Dimension of the shapes' points.
    fn dim(&self) -> usize;

    /// The rule of `integration` for these reparameterizations (`None`: the identity), on
    /// the family's domain.
    ///
    /// # Errors
    /// [`CovarianceError::Quadrature`] for a count that [`Integration::check`] refuses.
    fn rule(
        &self,
        integration: Integration,
        reparams: &[Option<&Self::Reparam>],
    ) -> Result<Self::Rule, CovarianceError>;

    /// Number of points of a rule.
    fn n_points(&self, rule: &Self::Rule) -> usize;

    /// The rule's own weights, one per point in the samples' order.
    fn rule_weights(&self, rule: &Self::Rule) -> Vec<f64>;

    /// What an error-controlled rule ([`Integration::Adaptive`]) achieved; `None` for the
    /// other rules.
    fn estimate(_rule: &Self::Rule) -> Option<QuadratureEstimate> {
        None
    }

    /// Shape `i` at the rule's points under `reparam` (`None`: the identity).
    fn sample(
        &self,
        i: usize,
        reparam: Option<&Self::Reparam>,
        rule: &Self::Rule,
        needs: Needs,
    ) -> Self::Jet;

    /// The samples of a jet: `dim` numbers per point, point after point.
    fn values(jet: &Self::Jet) -> &[f64];

    /// The tangents of a jet (filled under [`Needs::tangents`]).
    fn tangents(jet: &Self::Jet) -> &[f64];

    /// `|J|` of the mean shape at each point from the mean tangents (eq. 13-14).
    fn jacobian(&self, mean_tangents: &[f64]) -> Vec<f64>;

    /// The discrete weights (eq. 29-30) of the mean landmarks `mean` of a mid-point rule.
    fn discrete_weights(&self, mean: &[f64], rule: &Self::Rule) -> DiscreteWeights;

    /// `dDL/db` for shape `i`'s reparameterization coefficients (the layout of the
    /// reparameterization's coefficients, flat) from the sample gradient `dx` (flat like the
    /// samples) and, under [`Weighting::Jacobian`], the weights' part.
    fn pull_back(
        &self,
        reparam: &Self::Reparam,
        rule: &Self::Rule,
        jet: &Self::Jet,
        dx: &[f64],
        jacobian: Option<JacobianTerm<'_>>,
    ) -> Vec<f64>;
}

/// The common value of per-shape domains, or the first shape that differs.
fn common<T: PartialEq + Copy>(
    domains: impl Iterator<Item = T>,
    err: impl Fn(usize, T, T) -> CovarianceError,
) -> Result<Option<T>, CovarianceError> {
    let mut first = None;
    for (i, d) in domains.enumerate() {
        match first {
            None => first = Some(d),
            Some(f) if f != d => return Err(err(i, d, f)),
            Some(_) => {}
        }
    }
    Ok(first)
}

/// The common knot domain of curves.
///
/// # Errors
/// [`CovarianceError::Domain`] for a curve whose domain is not the first's.
pub fn curve_domain(curves: &[BSplineCurve]) -> Result<(f64, f64), CovarianceError> {
    let d = common(curves.iter().map(|c| c.knots().domain()), |shape, d, e| {
        CovarianceError::Domain {
            shape,
            domain: format!("[{}, {}]", d.0, d.1),
            expected: format!("[{}, {}]", e.0, e.1),
        }
    })?;
    Ok(d.unwrap_or((0.0, 1.0)))
}

/// A surface's parameter domain, `((u0, u1), (v0, v1))`.
pub type SurfaceDomain = ((f64, f64), (f64, f64));

/// The common knot domain of surfaces, `((u0, u1), (v0, v1))`.
///
/// # Errors
/// [`CovarianceError::Domain`] for a surface whose domain is not the first's.
pub fn surface_domain(surfaces: &[BSplineSurface]) -> Result<SurfaceDomain, CovarianceError> {
    let d = common(
        surfaces
            .iter()
            .map(|s| (s.knots_u().domain(), s.knots_v().domain())),
        |shape, d, e| CovarianceError::Domain {
            shape,
            domain: format!("[{}, {}] x [{}, {}]", d.0 .0, d.0 .1, d.1 .0, d.1 .1),
            expected: format!("[{}, {}] x [{}, {}]", e.0 .0, e.0 .1, e.1 .0, e.1 .1),
        },
    )?;
    Ok(d.unwrap_or(((0.0, 1.0), (0.0, 1.0))))
}

// ---------------------------------------------------------------------------------------
// Curves
// ---------------------------------------------------------------------------------------

/// The breakpoints that make every span one polynomial piece of every `S_i(R_i(u))`: the
/// reparameterizations' knots and the shapes' knots mapped back through `R_i^{-1}` (eq. 45,
/// by [`CurveReparam::inverse`]), inside `domain`.
pub fn curve_breaks_of(
    curves: &[BSplineCurve],
    reparams: &[Option<&CurveReparam>],
    domain: (f64, f64),
) -> Vec<f64> {
    let lists = curves
        .iter()
        .enumerate()
        .map(|(i, c)| match reparams.get(i).copied().flatten() {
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
        });
    union_breaks(lists, domain)
}

/// Refuses the power-basis table of `nb` reparameterization basis functions of degree `d`
/// (the identity net, its Bezier pieces and their power forms: `nb^2 (2 d + 3)` numbers)
/// beyond [`splinessm_geometry::limits::MAX_MATRIX_NUMBERS`], with the largest count that fits.
fn check_basis_table(nb: usize, d: usize) -> Result<(), CovarianceError> {
    let max = splinessm_geometry::limits::MAX_MATRIX_NUMBERS;
    let per = 2 * d + 3;
    let numbers = nb.checked_mul(nb).and_then(|x| x.checked_mul(per));
    if numbers.is_some_and(|x| x <= max) {
        return Ok(());
    }
    let fits = ((max / per) as f64).sqrt().floor() as usize;
    Err(CovarianceError::Size(format!(
        "{nb} reparameterization coefficients: their basis table holds {nb}^2 x {per} numbers \
         ({} GB), more than the limit of {max} ({} GB); choose at most {fits} coefficients",
        crate::coefficient::gigabytes(nb as f64 * nb as f64 * per as f64),
        crate::coefficient::gigabytes(max as f64),
    )))
}

/// The rule of `integration` for curves under `reparams` (`None`: the identity) on their
/// common domain: Gauss per span of [`curve_breaks_of`], mid-points, or the
/// error-controlled rule ([`CurveFamily`]'s, without its estimate).
///
/// # Errors
/// [`CovarianceError`] for differing domains or a count [`Integration::check`] refuses.
pub fn curve_rule_of(
    curves: &[BSplineCurve],
    reparams: &[Option<&CurveReparam>],
    integration: Integration,
) -> Result<Rule, CovarianceError> {
    integration.check()?;
    let domain = curve_domain(curves)?;
    Ok(match integration {
        Integration::Midpoint(n) => midpoint_on_domain(n, domain)?,
        Integration::Gauss(n) => gauss_on_breaks(&curve_breaks_of(curves, reparams, domain), n)?,
        Integration::Adaptive { .. } => {
            CurveFamily::new(curves.to_vec())?
                .rule(integration, reparams)?
                .quadrature
        }
    })
}

/// Open B-spline curves as a [`ShapeFamily`]: reparameterizations [`CurveReparam`], samples
/// by power-basis pieces ([`Piecewise`]) with first and second derivatives.
#[derive(Debug, Clone)]
pub struct CurveFamily {
    curves: Vec<BSplineCurve>,
    pieces: Vec<Piecewise>,
    domain: (f64, f64),
    dim: usize,
    /// The reparameterization basis as one piecewise curve of dimension `nb`, for
    /// reparameterizations on these knots.
    basis: Option<(KnotVector, Piecewise)>,
}

impl CurveFamily {
    /// The family of `curves` (at least one, one dimension, one domain).
    ///
    /// # Errors
    /// [`CovarianceError`] for no curves, mixed dimensions or differing domains.
    pub fn new(curves: Vec<BSplineCurve>) -> Result<Self, CovarianceError> {
        if curves.is_empty() {
            return Err(CovarianceError::TooFewShapes(0));
        }
        let dim = curves[0].dim();
        if let Some(i) = curves.iter().position(|c| c.dim() != dim) {
            return Err(CovarianceError::MixedDimensions {
                shape: i,
                dim: curves[i].dim(),
                expected: dim,
            });
        }
        let domain = curve_domain(&curves)?;
        let pieces = curves.iter().map(Piecewise::new).collect();
        Ok(Self {
            curves,
            pieces,
            domain,
            dim,
            basis: None,
        })
    }

    /// Prepares the evaluation of reparameterizations on `knots` without allocation per
    /// node (the optimizer's reparameterizations share one knot vector).
    ///
    /// # Errors
    /// [`CovarianceError::ReparamDomain`] when the curves' domain is not `[0, 1]`,
    /// [`CovarianceError::Size`] when the table of the `nb` basis functions (about
    /// `nb^2 (2 d + 3)` numbers) exceeds [`splinessm_geometry::limits::MAX_MATRIX_NUMBERS`].
    pub fn with_reparam_knots(mut self, knots: &KnotVector) -> Result<Self, CovarianceError> {
        if self.domain != (0.0, 1.0) {
            return Err(CovarianceError::ReparamDomain(format!(
                "[{}, {}]",
                self.domain.0, self.domain.1
            )));
        }
        let nb = knots.n_basis();
        check_basis_table(nb, knots.degree())?;
        let mut identity = vec![0.0; nb * nb];
        (0..nb).for_each(|k| identity[k * nb + k] = 1.0);
        let curve = BSplineCurve::from_flat(knots.clone(), nb, identity)?;
        self.basis = Some((knots.clone(), Piecewise::new(&curve)));
        Ok(self)
    }

    /// The curves.
    pub fn curves(&self) -> &[BSplineCurve] {
        &self.curves
    }

    /// The common parameter domain.
    pub fn domain(&self) -> (f64, f64) {
        self.domain
    }

    /// The breakpoints of the Gauss rule ([`curve_breaks_of`]).
    pub fn breaks(&self, reparams: &[Option<&CurveReparam>]) -> Vec<f64> {
        curve_breaks_of(&self.curves, reparams, self.domain)
    }

    /// The error-controlled rule ([`crate::adaptive`]) for these reparameterizations: on
    /// the spans of [`CurveFamily::breaks`], where every `S_i(R_i(u))` is a polynomial of
    /// degree `p d`.
    fn adaptive(
        &self,
        tolerance: f64,
        reparams: &[Option<&CurveReparam>],
    ) -> Result<(Rule, QuadratureEstimate), CovarianceError> {
        let p = self
            .curves
            .iter()
            .map(BSplineCurve::degree)
            .max()
            .unwrap_or(1);
        let d = reparams
            .iter()
            .flatten()
            .map(|r| r.degree())
            .max()
            .unwrap_or(1);
        let reparam = |i: usize| reparams.get(i).copied().flatten();
        adaptive_rule(
            &self.breaks(reparams),
            p * d,
            self.dim,
            tolerance,
            |nodes| {
                let at = CurveRule {
                    quadrature: Rule {
                        nodes: nodes.to_vec(),
                        weights: vec![0.0; nodes.len()],
                    },
                    estimate: None,
                    basis: None,
                };
                Ok((0..self.curves.len())
                    .into_par_iter()
                    .map(|i| self.sample(i, reparam(i), &at, Needs::default()).x)
                    .collect())
            },
        )
    }

    fn node_basis(&self, knots: &KnotVector, nodes: &[f64]) -> NodeBasis {
        let d = knots.degree();
        let w = d + 1;
        let mut out = NodeBasis {
            first: vec![0; nodes.len()],
            n: vec![0.0; nodes.len() * w],
            dn: vec![0.0; nodes.len() * w],
            width: w,
        };
        match &self.basis {
            Some((k, pieces)) if k == knots => {
                let mut buf = vec![0.0; 3 * w];
                for (g, &u) in nodes.iter().enumerate() {
                    let first = knots.find_span(u) - d;
                    pieces.eval2_coordinates(u, first, w, &mut buf);
                    out.first[g] = first;
                    // Element by element: `copy_from_slice` of d + 1 numbers is a call to
                    // memmove, which cost an eighth of an optimizer's evaluation.
                    for k in 0..w {
                        out.n[g * w + k] = buf[k];
                        out.dn[g * w + k] = buf[w + k];
                    }
                }
            }
            _ => {
                let (a, b) = knots.domain();
                for (g, &u) in nodes.iter().enumerate() {
                    let u = u.clamp(a, b);
                    let span = knots.find_span(u);
                    let ders = knots.basis_derivatives(span, u, 1);
                    out.first[g] = span - d;
                    out.n[g * w..(g + 1) * w].copy_from_slice(&ders[0]);
                    out.dn[g * w..(g + 1) * w].copy_from_slice(&ders[1]);
                }
            }
        }
        out
    }
}

/// Per node: first nonzero reparameterization basis function, `N_k` and `N_k'` there
/// (`d + 1` values each per node, flat).
#[derive(Debug, Clone)]
struct NodeBasis {
    first: Vec<usize>,
    n: Vec<f64>,
    dn: Vec<f64>,
    width: usize,
}

impl NodeBasis {
    fn row(&self, g: usize) -> (usize, &[f64], &[f64]) {
        let w = self.width;
        (
            self.first[g],
            &self.n[g * w..(g + 1) * w],
            &self.dn[g * w..(g + 1) * w],
        )
    }
}

/// A rule of a [`CurveFamily`]: the quadrature and, when the reparameterizations share the
/// family's prepared knots, their basis at the nodes.
#[derive(Debug, Clone)]
pub struct CurveRule {
    /// Nodes and weights.
    pub quadrature: Rule,
    /// What the error-controlled rule achieved ([`Integration::Adaptive`]; `None` for the
    /// other rules).
    pub estimate: Option<QuadratureEstimate>,
    basis: Option<(KnotVector, NodeBasis)>,
}

/// One curve's samples and derivatives at a rule's nodes (`dim` numbers per node each).
#[derive(Debug, Clone)]
pub struct CurveJet {
    x: Vec<f64>,
    s1: Vec<f64>,
    s2: Vec<f64>,
    /// `R'(u_g)`.
    rp: Vec<f64>,
    tangent: Vec<f64>,
}

impl ShapeFamily for CurveFamily {
    type Reparam = CurveReparam;
    type Rule = CurveRule;
    type Jet = CurveJet;

    fn n_shapes(&self) -> usize {
        self.curves.len()
    }

    fn dim(&self) -> usize {
        self.dim
    }

    fn rule(
        &self,
        integration: Integration,
        reparams: &[Option<&CurveReparam>],
    ) -> Result<CurveRule, CovarianceError> {
        integration.check()?;
        let mut estimate = None;
        let quadrature = match integration {
            Integration::Midpoint(n) => midpoint_on_domain(n, self.domain)?,
            Integration::Gauss(n) => gauss_on_breaks(&self.breaks(reparams), n)?,
            Integration::Adaptive { tolerance } => {
                let (rule, e) = self.adaptive(tolerance, reparams)?;
                estimate = Some(e);
                rule
            }
        };
        let knots = self
            .basis
            .as_ref()
            .map(|(k, _)| k)
            .filter(|k| reparams.iter().flatten().all(|r| r.knots() == *k));
        let basis = knots.map(|k| (k.clone(), self.node_basis(k, &quadrature.nodes)));
        Ok(CurveRule {
            quadrature,
            estimate,
            basis,
        })
    }

    fn n_points(&self, rule: &CurveRule) -> usize {
        rule.quadrature.len()
    }

    fn rule_weights(&self, rule: &CurveRule) -> Vec<f64> {
        rule.quadrature.weights.clone()
    }

    fn estimate(rule: &CurveRule) -> Option<QuadratureEstimate> {
        rule.estimate
    }

    fn sample(
        &self,
        i: usize,
        reparam: Option<&CurveReparam>,
        rule: &CurveRule,
        needs: Needs,
    ) -> CurveJet {
        let dim = self.dim;
        let nodes = &rule.quadrature.nodes;
        let ng = nodes.len();
        let (mut x, mut s1, mut s2) = (
            vec![0.0; ng * dim],
            vec![0.0; ng * dim],
            vec![0.0; ng * dim],
        );
        let mut rp = vec![0.0; ng];
        let mut ders = vec![0.0; 3 * dim];
        let shared = match (&rule.basis, reparam) {
            (Some((k, basis)), Some(r)) if r.knots() == k => Some((basis, r.coefficients())),
            _ => None,
        };
        for g in 0..ng {
            let r = match (shared, reparam) {
                (Some((basis, b)), _) => {
                    let (first, n, dn) = basis.row(g);
                    rp[g] = dn.iter().zip(&b[first..]).map(|(n, b)| n * b).sum();
                    n.iter().zip(&b[first..]).map(|(n, b)| n * b).sum()
                }
                (None, Some(r)) => {
                    let (value, slope) = r.eval_with_derivative(nodes[g]);
                    rp[g] = slope;
                    value
                }
                (None, None) => {
                    rp[g] = 1.0;
                    nodes[g]
                }
            };
            self.pieces[i].eval2(r, &mut ders);
            // Element by element: `copy_from_slice` of 2 or 3 numbers is a call to memmove,
            // which took a fifth of the time of an evaluation.
            for c in 0..dim {
                x[g * dim + c] = ders[c];
                s1[g * dim + c] = ders[dim + c];
                s2[g * dim + c] = ders[2 * dim + c];
            }
        }
        let tangent = if needs.tangents {
            (0..ng * dim).map(|k| s1[k] * rp[k / dim]).collect()
        } else {
            Vec::new()
        };
        CurveJet {
            x,
            s1,
            s2,
            rp,
            tangent,
        }
    }

    fn values(jet: &CurveJet) -> &[f64] {
        &jet.x
    }

    fn tangents(jet: &CurveJet) -> &[f64] {
        &jet.tangent
    }

    fn jacobian(&self, mean_tangents: &[f64]) -> Vec<f64> {
        curve_jacobian(mean_tangents, self.dim)
    }

    fn discrete_weights(&self, mean: &[f64], _rule: &CurveRule) -> DiscreteWeights {
        DiscreteWeights::ArcLength(ArcLengthWeights::new(mean, self.dim))
    }

    fn pull_back(
        &self,
        reparam: &CurveReparam,
        rule: &CurveRule,
        jet: &CurveJet,
        dx: &[f64],
        jacobian: Option<JacobianTerm<'_>>,
    ) -> Vec<f64> {
        let dim = self.dim;
        let d = reparam.degree();
        let ng = jet.rp.len();
        let own;
        let basis = match &rule.basis {
            Some((k, basis)) if k == reparam.knots() => basis,
            _ => {
                own = self.node_basis(reparam.knots(), &rule.quadrature.nodes);
                &own
            }
        };
        let mut grad = vec![0.0; reparam.coefficients().len()];
        if let Some(term) = jacobian {
            // d|J| = T . dT / |J|, dT_g/db_k = (S''(R) R' N_k + S'(R) N_k') / nS.
            for g in 0..ng {
                let (first, n, dn) = basis.row(g);
                if term.jacobian[g] == 0.0 {
                    continue;
                }
                let coef = term.coefficient[g] / term.jacobian[g];
                let t = &term.mean_tangents[g * dim..(g + 1) * dim];
                let a: f64 = (0..dim).map(|c| t[c] * jet.s2[g * dim + c]).sum::<f64>() * jet.rp[g];
                let bterm: f64 = (0..dim).map(|c| t[c] * jet.s1[g * dim + c]).sum();
                for k in 0..=d {
                    grad[first + k] += coef * (a * n[k] + bterm * dn[k]);
                }
            }
        }
        // dx_g/db_k = S'(R(u_g)) N_k(u_g).
        for g in 0..ng {
            let (first, n, _) = basis.row(g);
            let dot: f64 = (0..dim)
                .map(|c| dx[g * dim + c] * jet.s1[g * dim + c])
                .sum();
            for k in 0..=d {
                grad[first + k] += dot * n[k];
            }
        }
        grad
    }
}

// ---------------------------------------------------------------------------------------
// Surfaces
// ---------------------------------------------------------------------------------------

/// B-spline surfaces as a [`ShapeFamily`]: reparameterizations [`SurfaceReparam`] (eq. 33),
/// tensor-product rules, samples with partials up to the second order.
#[derive(Debug, Clone)]
pub struct SurfaceFamily {
    surfaces: Vec<BSplineSurface>,
    domain: SurfaceDomain,
    dim: usize,
}

/// Basis of one knot vector at a rule's nodes along one direction: `(span, N, N')` per node.
type DirectionBasis = Vec<(usize, Vec<f64>, Vec<f64>)>;

/// A rule of a [`SurfaceFamily`]: the tensor quadrature and the reparameterization basis
/// along u and v at its nodes.
#[derive(Debug, Clone)]
pub struct SurfaceRule {
    /// The tensor rule (point `a * nv + b` is `(u_a, v_b)`).
    pub quadrature: TensorRule,
    /// What the error-controlled rule achieved ([`Integration::Adaptive`]; `None` for the
    /// other rules).
    pub estimate: Option<QuadratureEstimate>,
    basis: Option<((KnotVector, KnotVector), DirectionBasis, DirectionBasis)>,
}

/// One surface's samples and derivatives at a rule's points (u-major).
#[derive(Debug, Clone)]
pub struct SurfaceJet {
    x: Vec<f64>,
    /// `S_x`, `S_y` at `R(u, v)`, `dim` per point.
    sx: Vec<f64>,
    sy: Vec<f64>,
    /// `d/du S(R)`, `d/dv S(R)`: `2 dim` per point.
    tan: Vec<f64>,
    /// `S_xx, S_xy, S_yy`: `3 dim` per point.
    second: Vec<f64>,
    /// `X_u, Y_u, X_v, Y_v` of `R = (X, Y)`: 4 per point.
    rjac: Vec<f64>,
}

impl SurfaceFamily {
    /// The family of `surfaces` (at least one, one dimension, one domain).
    ///
    /// # Errors
    /// [`CovarianceError`] for no surfaces, mixed dimensions or differing domains.
    pub fn new(surfaces: Vec<BSplineSurface>) -> Result<Self, CovarianceError> {
        if surfaces.is_empty() {
            return Err(CovarianceError::TooFewShapes(0));
        }
        let dim = surfaces[0].dim();
        if let Some(i) = surfaces.iter().position(|s| s.dim() != dim) {
            return Err(CovarianceError::MixedDimensions {
                shape: i,
                dim: surfaces[i].dim(),
                expected: dim,
            });
        }
        let domain = surface_domain(&surfaces)?;
        Ok(Self {
            surfaces,
            domain,
            dim,
        })
    }

    /// The surfaces.
    pub fn surfaces(&self) -> &[BSplineSurface] {
        &self.surfaces
    }

    /// The common parameter domain, `((u0, u1), (v0, v1))`.
    pub fn domain(&self) -> SurfaceDomain {
        self.domain
    }

    /// The rule of `integration` with the basis of reparameterizations on `knots`
    /// (u and v) precomputed at its nodes. Gauss spans: the union of the surfaces' and the
    /// knots' breakpoints (no inverse mapping: the image of a knot line under `R^{-1}` is
    /// not a knot line, Sec. 4.2.1, so no exactness is claimed for surfaces).
    ///
    /// # Errors
    /// As [`ShapeFamily::rule`]; [`CovarianceError::ReparamDomain`] when the surfaces'
    /// domain is not the unit square.
    pub fn rule_for_knots(
        &self,
        integration: Integration,
        knots: &(KnotVector, KnotVector),
    ) -> Result<SurfaceRule, CovarianceError> {
        if self.domain != ((0.0, 1.0), (0.0, 1.0)) {
            let ((a, b), (c, d)) = self.domain;
            return Err(CovarianceError::ReparamDomain(format!(
                "[{a}, {b}] x [{c}, {d}]"
            )));
        }
        let quadrature = self.tensor_rule(integration, [(&knots.0, &knots.1)].into_iter())?;
        let bu = direction_basis(&knots.0, &quadrature.u.nodes);
        let bv = direction_basis(&knots.1, &quadrature.v.nodes);
        Ok(SurfaceRule {
            quadrature,
            estimate: None,
            basis: Some((knots.clone(), bu, bv)),
        })
    }

    fn tensor_rule<'a>(
        &self,
        integration: Integration,
        reparam_knots: impl Iterator<Item = (&'a KnotVector, &'a KnotVector)>,
    ) -> Result<TensorRule, CovarianceError> {
        surface_rule_of(&self.surfaces, reparam_knots, integration)
    }
}

/// The tensor rule of `integration` for surfaces on their common domain, with the knots of
/// their reparameterizations: Gauss per span of the union of the surfaces' and the
/// reparameterizations' breakpoints in each direction, `n x n` mid-points, or the
/// error-controlled rule of [`crate::adaptive_surface`] (without its estimate; surfaces
/// without reparameterizations only).
///
/// # Errors
/// [`CovarianceError`] for differing domains or a count [`Integration::check`] refuses.
pub fn surface_rule_of<'a>(
    surfaces: &[BSplineSurface],
    reparam_knots: impl Iterator<Item = (&'a KnotVector, &'a KnotVector)>,
    integration: Integration,
) -> Result<TensorRule, CovarianceError> {
    integration.check()?;
    let ((u0, u1), (v0, v1)) = surface_domain(surfaces)?;
    let reparam_knots: Vec<_> = reparam_knots.collect();
    Ok(match integration {
        Integration::Adaptive { tolerance } => {
            if !reparam_knots.is_empty() {
                return Err(CovarianceError::Unsupported(
                    "the error-controlled rule of surfaces is for surfaces without \
                     reparameterizations (under one the image of a knot line is not a knot \
                     line, Sec. 4.2.1); reparameterized surfaces take Gauss with a count of \
                     points per span or the mid-point rule"
                        .into(),
                ));
            }
            surface_adaptive_rule(surfaces, tolerance)?.0
        }
        Integration::Midpoint(n) => TensorRule {
            u: midpoint_on_domain(n, (u0, u1))?,
            v: midpoint_on_domain(n, (v0, v1))?,
        },
        Integration::Gauss(n) => {
            let (mut bu, mut bv): (Vec<Vec<f64>>, Vec<Vec<f64>>) = surfaces
                .iter()
                .map(|s| (s.knots_u().breakpoints(), s.knots_v().breakpoints()))
                .unzip();
            for (ku, kv) in reparam_knots {
                bu.push(ku.breakpoints());
                bv.push(kv.breakpoints());
            }
            TensorRule {
                u: gauss_on_breaks(&union_breaks(bu, (u0, u1)), n)?,
                v: gauss_on_breaks(&union_breaks(bv, (v0, v1)), n)?,
            }
        }
    })
}

impl ShapeFamily for SurfaceFamily {
    type Reparam = SurfaceReparam;
    type Rule = SurfaceRule;
    type Jet = SurfaceJet;

    /// A surface point costs several curve points (two maps, allocated partials).
    const POINT_COST: usize = 4;

    fn n_shapes(&self) -> usize {
        self.surfaces.len()
    }

    fn dim(&self) -> usize {
        self.dim
    }

    fn rule(
        &self,
        integration: Integration,
        reparams: &[Option<&SurfaceReparam>],
    ) -> Result<SurfaceRule, CovarianceError> {
        if let (Integration::Adaptive { tolerance }, true) =
            (integration, reparams.iter().all(Option::is_none))
        {
            integration.check()?;
            let (quadrature, estimate) = surface_adaptive_rule(&self.surfaces, tolerance)?;
            return Ok(SurfaceRule {
                quadrature,
                estimate: Some(estimate),
                basis: None,
            });
        }
        let quadrature = self.tensor_rule(
            integration,
            reparams
                .iter()
                .flatten()
                .map(|r| (r.knots_u(), r.knots_v())),
        )?;
        Ok(SurfaceRule {
            quadrature,
            estimate: None,
            basis: None,
        })
    }

    fn estimate(rule: &SurfaceRule) -> Option<QuadratureEstimate> {
        rule.estimate
    }

    fn n_points(&self, rule: &SurfaceRule) -> usize {
        rule.quadrature.len()
    }

    fn rule_weights(&self, rule: &SurfaceRule) -> Vec<f64> {
        rule.quadrature.weights()
    }

    fn sample(
        &self,
        i: usize,
        reparam: Option<&SurfaceReparam>,
        rule: &SurfaceRule,
        needs: Needs,
    ) -> SurfaceJet {
        let dim = self.dim;
        let (us, vs) = (&rule.quadrature.u.nodes, &rule.quadrature.v.nodes);
        let (nu, nv) = (us.len(), vs.len());
        let ng = nu * nv;
        let jac = needs.tangents;
        let with_second = jac && needs.gradient;
        let order = if with_second {
            2
        } else {
            usize::from(needs.gradient || jac)
        };
        let map = reparam.map(SurfaceReparam::as_surface);
        let mut x = vec![0.0; ng * dim];
        let mut sx = vec![0.0; if order >= 1 { ng * dim } else { 0 }];
        let mut sy = vec![0.0; if order >= 1 { ng * dim } else { 0 }];
        let mut tan = vec![0.0; if jac { ng * 2 * dim } else { 0 }];
        let mut second = vec![0.0; if with_second { ng * 3 * dim } else { 0 }];
        let mut rjac = vec![0.0; if jac { ng * 4 } else { 0 }];
        // Partials into flat buffers with reused scratch: no allocation per point.
        let mut work = splinessm_geometry::SurfaceWork::default();
        let map_order = usize::from(jac);
        let mut rp = vec![0.0; (map_order + 1) * (map_order + 1) * 2];
        let side = order + 1;
        let mut p = vec![0.0; side * side * dim];
        for (a, &u) in us.iter().enumerate() {
            for (b, &v) in vs.iter().enumerate() {
                let (rx, ry, [xu, yu, xv, yv]) = match &map {
                    Some(map) => {
                        map.partials_into(u, v, map_order, &mut work, &mut rp);
                        // rp[(k (map_order + 1) + l) 2 + c] = d^(k+l) R_c / du^k dv^l.
                        let d = if jac {
                            [rp[4], rp[5], rp[2], rp[3]]
                        } else {
                            [1.0, 0.0, 0.0, 1.0]
                        };
                        (rp[0], rp[1], d)
                    }
                    None => (u, v, [1.0, 0.0, 0.0, 1.0]),
                };
                self.surfaces[i].partials_into(rx, ry, order, &mut work, &mut p);
                let at = |k: usize, l: usize| &p[(k * side + l) * dim..(k * side + l + 1) * dim];
                let g = a * nv + b;
                x[g * dim..(g + 1) * dim].copy_from_slice(at(0, 0));
                if order >= 1 {
                    sx[g * dim..(g + 1) * dim].copy_from_slice(at(1, 0));
                    sy[g * dim..(g + 1) * dim].copy_from_slice(at(0, 1));
                }
                if jac {
                    rjac[g * 4..g * 4 + 4].copy_from_slice(&[xu, yu, xv, yv]);
                    let (pu, pv) = (at(1, 0), at(0, 1));
                    for c in 0..dim {
                        tan[g * 2 * dim + c] = pu[c] * xu + pv[c] * yu;
                        tan[g * 2 * dim + dim + c] = pu[c] * xv + pv[c] * yv;
                    }
                    if with_second {
                        let (puu, puv, pvv) = (at(2, 0), at(1, 1), at(0, 2));
                        for c in 0..dim {
                            second[g * 3 * dim + c] = puu[c];
                            second[g * 3 * dim + dim + c] = puv[c];
                            second[g * 3 * dim + 2 * dim + c] = pvv[c];
                        }
                    }
                }
            }
        }
        SurfaceJet {
            x,
            sx,
            sy,
            tan,
            second,
            rjac,
        }
    }

    fn values(jet: &SurfaceJet) -> &[f64] {
        &jet.x
    }

    fn tangents(jet: &SurfaceJet) -> &[f64] {
        &jet.tan
    }

    fn jacobian(&self, mean_tangents: &[f64]) -> Vec<f64> {
        surface_jacobian(mean_tangents, self.dim)
    }

    fn discrete_weights(&self, mean: &[f64], rule: &SurfaceRule) -> DiscreteWeights {
        DiscreteWeights::Area(AreaWeights::new(
            mean,
            self.dim,
            rule.quadrature.u.len(),
            rule.quadrature.v.len(),
        ))
    }

    fn pull_back(
        &self,
        reparam: &SurfaceReparam,
        rule: &SurfaceRule,
        jet: &SurfaceJet,
        dx: &[f64],
        jacobian: Option<JacobianTerm<'_>>,
    ) -> Vec<f64> {
        let dim = self.dim;
        let (ku, kv) = (reparam.knots_u(), reparam.knots_v());
        let (d, e) = (ku.degree(), kv.degree());
        let (nu_r, nv_r) = (ku.n_basis(), kv.n_basis());
        let nv = rule.quadrature.v.len();
        let own;
        let (bu, bv) = match &rule.basis {
            Some(((a, b), bu, bv)) if a == ku && b == kv => (bu, bv),
            _ => {
                own = (
                    direction_basis(ku, &rule.quadrature.u.nodes),
                    direction_basis(kv, &rule.quadrature.v.nodes),
                );
                (&own.0, &own.1)
            }
        };
        let mut grad = vec![0.0; nu_r * nv_r * 2];
        if let Some(term) = jacobian {
            for (a, (su, nu_v, nu_d)) in bu.iter().enumerate() {
                for (b, (sv, nv_v, nv_d)) in bv.iter().enumerate() {
                    let g = a * nv + b;
                    let jg = term.jacobian[g];
                    if jg == 0.0 {
                        continue;
                    }
                    let coef = term.coefficient[g];
                    // dJ = alpha . dT_u + beta . dT_v.
                    let (tu, tv) = term.mean_tangents[g * 2 * dim..(g + 1) * 2 * dim].split_at(dim);
                    let uu: f64 = tu.iter().map(|x| x * x).sum();
                    let vv: f64 = tv.iter().map(|x| x * x).sum();
                    let uv: f64 = tu.iter().zip(tv).map(|(a, b)| a * b).sum();
                    let alpha: Vec<f64> =
                        (0..dim).map(|c| (vv * tu[c] - uv * tv[c]) / jg).collect();
                    let beta: Vec<f64> = (0..dim).map(|c| (uu * tv[c] - uv * tu[c]) / jg).collect();
                    let [xu, yu, xv, yv] = [
                        jet.rjac[g * 4],
                        jet.rjac[g * 4 + 1],
                        jet.rjac[g * 4 + 2],
                        jet.rjac[g * 4 + 3],
                    ];
                    let sec = &jet.second[g * 3 * dim..(g + 1) * 3 * dim];
                    let (sxx, sxy, syy) = (&sec[..dim], &sec[dim..2 * dim], &sec[2 * dim..]);
                    let (gx, gy) = (
                        &jet.sx[g * dim..(g + 1) * dim],
                        &jet.sy[g * dim..(g + 1) * dim],
                    );
                    let dot = |w: &[f64], f: &dyn Fn(usize) -> f64| {
                        (0..dim).map(|c| w[c] * f(c)).sum::<f64>()
                    };
                    // Component 0 (the x coefficient of b_k) and 1 (the y coefficient).
                    let n0 = dot(&alpha, &|c| sxx[c] * xu + sxy[c] * yu)
                        + dot(&beta, &|c| sxx[c] * xv + sxy[c] * yv);
                    let n1 = dot(&alpha, &|c| sxy[c] * xu + syy[c] * yu)
                        + dot(&beta, &|c| sxy[c] * xv + syy[c] * yv);
                    let (u0, u1) = (dot(&alpha, &|c| gx[c]), dot(&alpha, &|c| gy[c]));
                    let (v0, v1) = (dot(&beta, &|c| gx[c]), dot(&beta, &|c| gy[c]));
                    for (r, (wu, du)) in nu_v.iter().zip(nu_d).enumerate() {
                        for (t, (wv, dv)) in nv_v.iter().zip(nv_d).enumerate() {
                            let k = (su - d + r) * nv_r + (sv - e + t);
                            let (n, nu_k, nv_k) = (wu * wv, du * wv, wu * dv);
                            grad[2 * k] += coef * (n0 * n + u0 * nu_k + v0 * nv_k);
                            grad[2 * k + 1] += coef * (n1 * n + u1 * nu_k + v1 * nv_k);
                        }
                    }
                }
            }
        }
        // dx_g/db_k = (S_x, S_y)(R(u_g, v_g)) N_k(u_g, v_g).
        for (a, (su, nbu, _)) in bu.iter().enumerate() {
            for (b, (sv, nbv, _)) in bv.iter().enumerate() {
                let g = a * nv + b;
                let gx: f64 = (0..dim)
                    .map(|c| dx[g * dim + c] * jet.sx[g * dim + c])
                    .sum();
                let gy: f64 = (0..dim)
                    .map(|c| dx[g * dim + c] * jet.sy[g * dim + c])
                    .sum();
                for (r, wu) in nbu.iter().enumerate() {
                    for (s, wv) in nbv.iter().enumerate() {
                        let k = (su - d + r) * nv_r + (sv - e + s);
                        grad[2 * k] += gx * wu * wv;
                        grad[2 * k + 1] += gy * wu * wv;
                    }
                }
            }
        }
        grad
    }
}

/// The basis of `k` and its derivative at `nodes` (clamped to its domain).
fn direction_basis(k: &KnotVector, nodes: &[f64]) -> DirectionBasis {
    let (lo, hi) = k.domain();
    nodes
        .iter()
        .map(|&t| {
            let t = t.clamp(lo, hi);
            let span = k.find_span(t);
            let mut ders = k.basis_derivatives(span, t, 1);
            let dn = ders.pop().unwrap_or_default();
            let n = ders.pop().unwrap_or_default();
            (span, n, dn)
        })
        .collect()
}
