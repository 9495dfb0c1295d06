//! Closed (periodic) curves as one more [`ShapeFamily`], and the covariance of a closed
//! population.
//!
//! A closed curve `C_i` is sampled at `C_i(R_i(u) mod 1)` with the periodic
//! reparameterization `R_i(u) = u + sigma_i + sum_j c_ij M_j(u)`
//! ([`splinessm_geometry::ClosedReparam`]); the domain is one period `[0, 1]`. On one period
//! a closed curve equals its clamped open form ([`ClosedCurve::to_open`]), so without
//! reparameterizations the analytic (eq. 20, 22) and the coefficient-space quadrature roads
//! of open curves give the closed population's covariance exactly; the discrete weights of
//! formulation II (eq. 29) add the segment from the last mid-point landmark to the first,
//! and reparameterizations (with the shift that moves the start point) are sampled by
//! [`ClosedFamily`].
//!
//! The coefficients of a reparameterization, for [`ShapeFamily::pull_back`], are
//! `[c_0, ..., c_{m-1}, sigma]`: `dR/dc_j = M_j`, `dR/dsigma = 1`.

use splinessm_geometry::{ClosedCurve, ClosedReparam, PeriodicKnots, Piecewise};

use crate::error::CovarianceError;
use crate::family::{Integration, JacobianTerm, Needs, ShapeFamily, Weighting};
use crate::formulation::{integration_of, sampled_features, Covariance, Extent};
use crate::options::{CovarianceOptions, Formulation, Method};
use crate::population::CurvePopulation;
use crate::rule::{gauss_on_breaks, midpoint_on_domain, union_breaks};
use crate::weights::{curve_jacobian, ArcLengthWeights, DiscreteWeights};
use splinessm_geometry::quadrature::Rule;

/// A population of closed curves, each with an optional periodic reparameterization: at
/// least two curves of one dimension.
#[derive(Debug, Clone)]
pub struct ClosedPopulation {
    curves: Vec<ClosedCurve>,
    reparams: Vec<Option<ClosedReparam>>,
}

impl ClosedPopulation {
    /// Checks and wraps closed curves; `reparams` is empty or has one entry per curve.
    ///
    /// # Errors
    /// [`CovarianceError`] for fewer than two curves, mixed dimensions or a reparam count
    /// that does not match.
    pub fn try_new(
        curves: Vec<ClosedCurve>,
        reparams: Vec<Option<ClosedReparam>>,
    ) -> Result<Self, CovarianceError> {
        if curves.len() < 2 {
            return Err(CovarianceError::TooFewShapes(curves.len()));
        }
        let dim = curves[0].dim();
        if let Some(i) = curves.iter().position(|c| c.dim() != dim) {
            return Err(CovarianceError::MixedDimensions {
                shape: i,
                dim: curves[i].dim(),
                expected: dim,
            });
        }
        let reparams = if reparams.is_empty() {
            vec![None; curves.len()]
        } else {
            reparams
        };
        if reparams.len() != curves.len() {
            return Err(CovarianceError::ReparamCount {
                reparams: reparams.len(),
                shapes: curves.len(),
            });
        }
        Ok(Self { curves, reparams })
    }

    /// The closed curves.
    pub fn curves(&self) -> &[ClosedCurve] {
        &self.curves
    }

    /// The reparameterizations (one `Option` per curve).
    pub fn reparams(&self) -> &[Option<ClosedReparam>] {
        &self.reparams
    }

    /// Number of shapes.
    pub fn len(&self) -> usize {
        self.curves.len()
    }

    /// Always false (a population has at least two shapes).
    pub fn is_empty(&self) -> bool {
        self.curves.is_empty()
    }

    /// Spatial dimension.
    pub fn dim(&self) -> usize {
        self.curves[0].dim()
    }

    /// Whether any shape has a reparameterization.
    pub fn is_reparameterized(&self) -> bool {
        self.reparams.iter().any(Option::is_some)
    }

    /// The open population of the curves' clamped open forms on one period (equal to the
    /// closed curves on `[0, 1]`), without reparameterizations.
    ///
    /// # Errors
    /// Never for a valid population (the open forms share the domain `[0, 1]`).
    pub fn open_forms(&self) -> Result<CurvePopulation, CovarianceError> {
        CurvePopulation::try_new(
            self.curves.iter().map(|c| c.to_open().clone()).collect(),
            Vec::new(),
        )
    }

    /// The highest degree of the curves and of the reparameterizations (1 without).
    pub fn degrees(&self) -> (usize, usize) {
        let p = self
            .curves
            .iter()
            .map(ClosedCurve::degree)
            .max()
            .unwrap_or(1);
        let d = self
            .reparams
            .iter()
            .flatten()
            .map(ClosedReparam::degree)
            .max()
            .unwrap_or(1);
        (p, d)
    }
}

/// The covariance of a closed population by `options` (formulation I or II; analytic,
/// Gauss or mid-point).
///
/// Without reparameterizations, formulation I (analytic, Gauss, mid-point) and formulation
/// II by Gauss are those of the open forms on one period (the same integrals); formulation
/// II by mid-point weights each landmark by the closed mean polyline (eq. 29 with the
/// closing segment). Reparameterized populations are sampled at `C_i(R_i(u) mod 1)` on the
/// Gauss rule of the union of the shapes' knots mapped back through `R_i^{-1}` (mod 1) and
/// the reparameterizations' knots, or at mid-points.
///
/// # Errors
/// [`CovarianceError::Unsupported`] for analytic formulation II, and for analytic
/// formulation I of a reparameterized closed population (use Gauss: it is exact with the
/// counts of Table 2 on the rule above); the errors of the open road.
pub fn closed_covariance(
    pop: &ClosedPopulation,
    options: &CovarianceOptions,
) -> Result<Covariance, CovarianceError> {
    let method = options.resolved_method();
    let reparameterized = pop.is_reparameterized();
    let discrete = options.formulation == Formulation::II && method == Method::Midpoint;
    if !reparameterized && !discrete {
        return crate::curve_covariance(&pop.open_forms()?, options);
    }
    let Some(integration) = integration_of(
        options.formulation,
        method,
        options.points,
        pop.degrees(),
        options.tolerance,
        false,
    ) else {
        return Err(CovarianceError::Unsupported(
            "formulation I of reparameterized closed curves is computed by quadrature: use Method::Gauss (exact with the counts of Table 2) or Method::Midpoint".into(),
        ));
    };
    integration.check()?;
    let family = ClosedFamily::new(pop.curves.clone())?;
    let refs: Vec<Option<&ClosedReparam>> = pop.reparams.iter().map(Option::as_ref).collect();
    let weighting = Weighting::of(options.formulation, integration);
    let (features, quadrature) =
        sampled_features(&family, &refs, integration, weighting, Extent::Length)?;
    Ok(Covariance {
        features,
        formulation: options.formulation,
        method: Some(method),
        points: integration.points(),
        quadrature,
    })
}

/// Closed curves as a [`ShapeFamily`]: reparameterizations [`ClosedReparam`] (a periodic
/// `R` with a shift), samples `C_i(R_i(u) mod 1)` by the power-basis pieces of the open
/// forms, on the period `[0, 1]`.
#[derive(Debug, Clone)]
pub struct ClosedFamily {
    curves: Vec<ClosedCurve>,
    pieces: Vec<Piecewise>,
    dim: usize,
}

/// A rule of a [`ClosedFamily`]: the quadrature on one period and, for reparameterizations
/// on shared knots, the periodic basis `M_j`, `M_j'` at its nodes.
#[derive(Debug, Clone)]
pub struct ClosedRule {
    /// Nodes and weights on `[0, 1]`.
    pub quadrature: Rule,
    basis: Option<(PeriodicKnots, NodeBasis)>,
}

/// The periodic basis of one knot vector at a rule's nodes: all `m` values of `M_j` and of
/// `M_j'` per node (dense: `m` is small).
#[derive(Debug, Clone)]
struct NodeBasis {
    m: usize,
    n: Vec<f64>,
    dn: Vec<f64>,
}

impl NodeBasis {
    fn new(knots: &PeriodicKnots, nodes: &[f64]) -> Self {
        let m = knots.n_basis();
        let mut identity = vec![0.0; m * m];
        (0..m).for_each(|k| identity[k * m + k] = 1.0);
        let basis = ClosedCurve::from_flat(knots.clone(), m, identity)
            .expect("the identity on valid periodic knots is a valid closed curve");
        let mut n = Vec::with_capacity(nodes.len() * m);
        let mut dn = Vec::with_capacity(nodes.len() * m);
        for &u in nodes {
            let d = basis.derivatives(u, 1);
            n.extend_from_slice(&d[0]);
            dn.extend_from_slice(&d[1]);
        }
        Self { m, n, dn }
    }

    fn row(&self, g: usize) -> (&[f64], &[f64]) {
        let m = self.m;
        (&self.n[g * m..(g + 1) * m], &self.dn[g * m..(g + 1) * m])
    }
}

/// One closed curve's samples and derivatives at a rule's nodes (`dim` numbers per node).
#[derive(Debug, Clone)]
pub struct ClosedJet {
    x: Vec<f64>,
    s1: Vec<f64>,
    s2: Vec<f64>,
    /// `R'(u_g)`.
    rp: Vec<f64>,
    tangent: Vec<f64>,
}

impl ClosedFamily {
    /// The family of `curves` (at least one, one dimension).
    ///
    /// # Errors
    /// [`CovarianceError`] for no curves or mixed dimensions.
    pub fn new(curves: Vec<ClosedCurve>) -> Result<Self, CovarianceError> {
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
        let pieces = curves.iter().map(|c| Piecewise::new(c.to_open())).collect();
        Ok(Self {
            curves,
            pieces,
            dim,
        })
    }

    /// The curves.
    pub fn curves(&self) -> &[ClosedCurve] {
        &self.curves
    }

    /// The breakpoints on `[0, 1]` that make every span one polynomial piece of every
    /// `C_i(R_i(u) mod 1)`: the shapes' knots mapped back through `R_i^{-1}` modulo 1
    /// (eq. 45) and the reparameterizations' knots.
    pub fn breaks(&self, reparams: &[Option<&ClosedReparam>]) -> Vec<f64> {
        let lists =
            self.curves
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
        union_breaks(lists, (0.0, 1.0))
    }

    /// The rule of `integration` with the periodic basis of reparameterizations on `knots`
    /// precomputed at its nodes (the optimizer's reparameterizations share one knot vector).
    ///
    /// # Errors
    /// As [`ShapeFamily::rule`].
    pub fn rule_for_knots(
        &self,
        integration: Integration,
        reparams: &[Option<&ClosedReparam>],
        knots: &PeriodicKnots,
    ) -> Result<ClosedRule, CovarianceError> {
        let mut rule = self.rule(integration, reparams)?;
        rule.basis = Some((knots.clone(), NodeBasis::new(knots, &rule.quadrature.nodes)));
        Ok(rule)
    }
}

impl ShapeFamily for ClosedFamily {
    type Reparam = ClosedReparam;
    type Rule = ClosedRule;
    type Jet = ClosedJet;

    fn n_shapes(&self) -> usize {
        self.curves.len()
    }

    fn dim(&self) -> usize {
        self.dim
    }

    fn rule(
        &self,
        integration: Integration,
        reparams: &[Option<&ClosedReparam>],
    ) -> Result<ClosedRule, CovarianceError> {
        integration.check()?;
        let quadrature = match integration {
            Integration::Midpoint(n) => midpoint_on_domain(n, (0.0, 1.0))?,
            Integration::Gauss(n) => gauss_on_breaks(&self.breaks(reparams), n)?,
            Integration::Adaptive { .. } => {
                return Err(CovarianceError::Unsupported(
                    "closed curves have no error-controlled rule yet: give a Gauss count \
                     (Table 2's is exact for formulation I) or use the mid-point rule"
                        .into(),
                ))
            }
        };
        Ok(ClosedRule {
            quadrature,
            basis: None,
        })
    }

    fn n_points(&self, rule: &ClosedRule) -> usize {
        rule.quadrature.len()
    }

    fn rule_weights(&self, rule: &ClosedRule) -> Vec<f64> {
        rule.quadrature.weights.clone()
    }

    fn sample(
        &self,
        i: usize,
        reparam: Option<&ClosedReparam>,
        rule: &ClosedRule,
        needs: Needs,
    ) -> ClosedJet {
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
            (Some((k, basis)), Some(r)) if r.knots() == k => Some((basis, r)),
            _ => None,
        };
        for g in 0..ng {
            let u = nodes[g];
            let r = match (shared, reparam) {
                (Some((basis, r)), _) => {
                    let (n, dn) = basis.row(g);
                    let c = r.coefficients();
                    rp[g] = 1.0 + dn.iter().zip(c).map(|(a, b)| a * b).sum::<f64>();
                    u + r.shift() + n.iter().zip(c).map(|(a, b)| a * b).sum::<f64>()
                }
                (None, Some(r)) => {
                    let (value, slope) = r.eval_with_derivative(u);
                    rp[g] = slope;
                    value
                }
                (None, None) => {
                    rp[g] = 1.0;
                    u
                }
            };
            self.pieces[i].eval2(r.rem_euclid(1.0), &mut ders);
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
        ClosedJet {
            x,
            s1,
            s2,
            rp,
            tangent,
        }
    }

    fn values(jet: &ClosedJet) -> &[f64] {
        &jet.x
    }

    fn tangents(jet: &ClosedJet) -> &[f64] {
        &jet.tangent
    }

    fn jacobian(&self, mean_tangents: &[f64]) -> Vec<f64> {
        curve_jacobian(mean_tangents, self.dim)
    }

    fn discrete_weights(&self, mean: &[f64], _rule: &ClosedRule) -> DiscreteWeights {
        DiscreteWeights::ArcLength(ArcLengthWeights::closed(mean, self.dim))
    }

    fn pull_back(
        &self,
        reparam: &ClosedReparam,
        rule: &ClosedRule,
        jet: &ClosedJet,
        dx: &[f64],
        jacobian: Option<JacobianTerm<'_>>,
    ) -> Vec<f64> {
        let dim = self.dim;
        let ng = jet.rp.len();
        let own;
        let basis = match &rule.basis {
            Some((k, basis)) if k == reparam.knots() => basis,
            _ => {
                own = NodeBasis::new(reparam.knots(), &rule.quadrature.nodes);
                &own
            }
        };
        let m = basis.m;
        // [c_0 .. c_{m-1}, sigma]: dR/dc_k = M_k, dR'/dc_k = M_k'; dR/dsigma = 1, dR'/dsigma = 0.
        let mut grad = vec![0.0; m + 1];
        if let Some(term) = jacobian {
            for g in 0..ng {
                if term.jacobian[g] == 0.0 {
                    continue;
                }
                let (n, dn) = basis.row(g);
                let coef = term.coefficient[g] / term.jacobian[g];
                let t = &term.mean_tangents[g * dim..(g + 1) * dim];
                let a: f64 = (0..dim).map(|c| t[c] * jet.s2[g * dim + c]).sum::<f64>() * jet.rp[g];
                let b: f64 = (0..dim).map(|c| t[c] * jet.s1[g * dim + c]).sum();
                for ((gk, nk), dk) in grad.iter_mut().zip(n).zip(dn) {
                    *gk += coef * (a * nk + b * dk);
                }
                grad[m] += coef * a;
            }
        }
        for g in 0..ng {
            let (n, _) = basis.row(g);
            let dot: f64 = (0..dim)
                .map(|c| dx[g * dim + c] * jet.s1[g * dim + c])
                .sum();
            for (gk, nk) in grad.iter_mut().zip(n) {
                *gk += dot * nk;
            }
            grad[m] += dot;
        }
        grad
    }
}

/// The closed curves on one periodic basis: every curve refined (periodic knot insertion)
/// to the union of the knots of one period, each knot with the largest multiplicity it has
/// in any curve. The geometry is unchanged.
///
/// # Errors
/// [`CovarianceError::Unsupported`] for curves of different degrees (raising the degree of
/// a closed curve would double its knot at the start `u = 0`, which the periodic contract
/// keeps simple).
pub fn common_closed_basis(curves: &[ClosedCurve]) -> Result<Vec<ClosedCurve>, CovarianceError> {
    let p = curves.first().map_or(1, ClosedCurve::degree);
    if let Some(i) = curves.iter().position(|c| c.degree() != p) {
        return Err(CovarianceError::Unsupported(format!(
            "closed curve {i} has degree {}, but curve 0 has degree {p}: a model of closed curves needs one degree (fit them with one --degree)",
            curves[i].degree()
        )));
    }
    // Union with multiplicities: the largest count of each interior value.
    let mut all: Vec<(f64, usize)> = Vec::new();
    for c in curves {
        let k = c.knots().knots();
        let mut i = 1;
        while i + 1 < k.len() {
            let mut j = i;
            while j + 1 < k.len() - 1 && k[j + 1] == k[i] {
                j += 1;
            }
            all.push((k[i], j + 1 - i));
            i = j + 1;
        }
    }
    all.sort_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)));
    let mut union: Vec<(f64, usize)> = Vec::new();
    for (v, m) in all {
        match union.last_mut() {
            Some((w, have)) if *w == v => *have = (*have).max(m),
            _ => union.push((v, m)),
        }
    }
    // The union knots of one period, then every curve on them at once (blossoms; a
    // refinement knot by knot costs the square of the knots).
    let mut knots = vec![0.0];
    for &(v, m) in &union {
        knots.extend(std::iter::repeat_n(v, m));
    }
    knots.push(1.0);
    let target = PeriodicKnots::try_new(p, knots)
        .map_err(|e| CovarianceError::Unsupported(format!("closed curves: {e}")))?;
    curves
        .iter()
        .map(|c| {
            c.on_knots(&target)
                .map_err(|e| CovarianceError::Unsupported(format!("closed curves: {e}")))
        })
        .collect()
}

/// Closed outlines after [`align_closed`].
#[derive(Debug, Clone)]
pub struct ClosedAlignment {
    /// The aligned outlines, on one periodic basis.
    pub curves: Vec<ClosedCurve>,
    /// Procrustes iterations done.
    pub iterations: usize,
    /// The outlines that were reversed to the population's orientation
    /// ([`crate::closed_start::orient`]).
    pub reversed: Vec<usize>,
    /// Each outline's new start, as a parameter of the outline as given (after reversal):
    /// the aligned outline is `C_i(u + shifts[i])`, moved.
    pub shifts: Vec<f64>,
}

/// Generalized Procrustes alignment of closed curves in the metric of the integrated
/// squared distance over one period. Planar outlines are first brought to one orientation
/// (`options.orientation`, [`crate::closed_start::orient`]) and, with `options.free_start`,
/// each outline's start point is chosen with its rotation
/// ([`crate::closed_start::start_shifts`]); then the outlines, on one periodic basis
/// ([`common_closed_basis`]), are aligned by their open forms (a similarity moves control
/// points, so each motion found on an open form moves the closed curve's control points
/// alike).
///
/// # Errors
/// As [`common_closed_basis`] and [`crate::model::align_curves`];
/// [`CovarianceError::Orientation`] for outlines of both orientations that were to be
/// kept; [`CovarianceError::Size`] for a common basis of the started outlines beyond
/// [`splinessm_geometry::limits::MAX_COORDINATES`] numbers.
pub fn align_closed(
    curves: Vec<ClosedCurve>,
    options: &crate::align::AlignOptions,
) -> Result<ClosedAlignment, CovarianceError> {
    use crate::closed_start::{orient, start_shifts, started};
    let n = curves.len();
    let (curves, reversed) = orient(curves, options.orientation)?;
    let (curves, shifts) = if options.free_start && n > 1 {
        let (shifts, _) = start_shifts(&curves)?;
        (started(&curves, &shifts)?, shifts)
    } else {
        (curves, vec![0.0; n])
    };
    check_closed_basis(&curves)?;
    let common = common_closed_basis(&curves)?;
    // The motions from the open forms (whose integrals over [0, 1] are the period's), in
    // the band of their mass matrix, applied to the closed control points.
    let dim = common[0].dim();
    let open: Vec<Vec<f64>> = common
        .iter()
        .map(|c| c.to_open().control_flat().to_vec())
        .collect();
    let metric = crate::align::Metric::band(crate::mass::mass_band(common[0].to_open().knots()));
    let out = crate::align::align(&open, dim, &metric, options)?;
    let iterations = out.iterations;
    let closed = common
        .iter()
        .zip(&out.transforms)
        .map(|(c, m)| ClosedCurve::from_flat(c.knots().clone(), dim, m.apply(c.control_flat())))
        .collect::<Result<_, _>>()
        .map_err(|e| CovarianceError::Unsupported(format!("closed curves: {e}")))?;
    Ok(ClosedAlignment {
        curves: closed,
        iterations,
        reversed,
        shifts,
    })
}

/// Refuses closed curves whose common periodic basis would hold more than
/// [`splinessm_geometry::limits::MAX_COORDINATES`] numbers for all of them, before it is
/// built.
fn check_closed_basis(curves: &[ClosedCurve]) -> Result<(), CovarianceError> {
    let max = splinessm_geometry::limits::MAX_COORDINATES;
    let spans = union_breaks(curves.iter().map(|c| c.knots().breakpoints()), (0.0, 1.0))
        .len()
        .saturating_sub(1);
    let dim = curves.first().map_or(1, ClosedCurve::dim);
    let total = spans.saturating_mul(dim).saturating_mul(curves.len());
    if total > max {
        return Err(CovarianceError::Size(format!(
            "the {} outlines, each started at its own point, have {spans} knot spans on \
             their common basis: {total} coordinates in all, more than {max}; fit them on \
             one set of uniform knots (their starts then share a grid), or keep the starts \
             (--start keep)",
            curves.len()
        )));
    }
    Ok(())
}

/// The shape model of a closed population (eq. 6, 9): the curves on one periodic basis
/// ([`common_closed_basis`]), optionally aligned by generalized Procrustes in the metric of
/// the integrated squared distance over one period, then the covariance of `opts` and the
/// modes as closed B-splines on that basis.
///
/// # Errors
/// As [`crate::model::curve_model`]; [`CovarianceError::Unsupported`] for reparameterized
/// shapes (sample them first) and for curves of different degrees.
pub fn closed_model(
    pop: &ClosedPopulation,
    opts: &crate::model::ModelOptions,
) -> Result<crate::model::ShapeModel, CovarianceError> {
    use crate::model::{explained, modes_and_scores, ModelGeometry, ShapeModel};
    if pop.is_reparameterized() {
        return Err(CovarianceError::Unsupported(
            "a shape model of reparameterized shapes needs their landmarks: sample them and build the model of the points".into(),
        ));
    }
    let dim = pop.dim();
    let mut align_iterations = None;
    let common = match &opts.align {
        Some(a) => {
            let aligned = align_closed(pop.curves().to_vec(), a)?;
            align_iterations = Some(aligned.iterations);
            aligned.curves
        }
        None => common_closed_basis(pop.curves())?,
    };
    let knots = common[0].knots().clone();
    let pop = ClosedPopulation::try_new(common, Vec::new())?;
    let cov = closed_covariance(&pop, &opts.covariance)?;
    let controls: Vec<&[f64]> = pop.curves().iter().map(ClosedCurve::control_flat).collect();
    let spectrum = cov.spectrum(opts.covariance.par)?;
    let (mean, modes, scores) = modes_and_scores(&spectrum, &controls, opts)?;
    let to_curve = |c: Vec<f64>| {
        ClosedCurve::from_flat(knots.clone(), dim, c)
            .map_err(|e| CovarianceError::Unsupported(format!("closed curves: {e}")))
    };
    Ok(ShapeModel {
        explained_variance: explained(&spectrum.eigenvalues),
        eigenvalues: spectrum.eigenvalues,
        geometry: ModelGeometry::Closed {
            mean: to_curve(mean)?,
            modes: modes.into_iter().map(to_curve).collect::<Result<_, _>>()?,
        },
        covariance: cov,
        scores,
        align_iterations,
    })
}
