//! The description length of a reparameterized curve population and its analytic gradient
//! (Sec. 5 of the paper), on the engine's curve family (the generic path is
//! [`crate::sampled`]).
//!
//! The covariance is a weighted Gram of samples `x_ig = S_i(R_i(u_g))` (eq. 35-37),
//! `C = 1/(nS-1) sum_g omega_g Xc_g Xc_g^T`, with `omega_g` the rule's weight (formulation I),
//! the rule's weight times `|J|` of the mean shape over its total (formulation II, Gauss), or
//! the arc length around the mean landmark over the total (formulation II, mid-point,
//! eq. 28-29). For an eigenpair `C v = lambda v` with `|v| = 1`,
//! `dlambda = v^T dC v` (eigenvalues distinct), so with `G = V diag(DL'(lambda)) V^T` and
//! `Z = P G Xc` (`P` removes the mean over shapes):
//!
//! * the samples give `dDL/dx_ig = 2 omega_g Z_ig / (nS - 1)`, and
//!   `dx_ig / db_ik = S_i'(R_i(u_g)) N_k(u_g)`;
//! * the weights give `dDL/domega_g = q_g / (nS - 1)` with `q_g = sum_i Xc_ig . Z_ig`, and
//!   `omega` depends on `b` through the mean shape: its tangent
//!   `T_g = 1/nS sum_i S_i'(R_i) R_i'` (Gauss, with
//!   `dT_g/db_ik = (S_i''(R_i) R_i' N_k + S_i'(R_i) N_k') / nS`) or its landmarks (mid-point).

use splinessm_covariance::family::{CurveFamily, CurveRule, ShapeFamily, Weighting};
use splinessm_covariance::{CovarianceError, Formulation};
use splinessm_geometry::{BSplineCurve, CurveReparam, KnotVector};
pub use splinessm_stats::Road;

pub use splinessm_covariance::Integration;

/// The objective's value at one set of reparameterizations.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// Description length (eq. 47a).
    pub description_length: f64,
    /// Eigenvalues of the covariance, descending.
    pub eigenvalues: Vec<f64>,
    /// `dDL/db_ik` per shape `i` and coefficient `k` (when asked for).
    pub gradient: Option<Vec<Vec<f64>>>,
}

/// Why an objective cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ObjectiveError {
    /// The engine refused the shapes or the rule (a Gauss count above
    /// [`splinessm_geometry::quadrature::MAX_GAUSS_POINTS`], an empty mid-point rule, shapes
    /// off one common domain).
    #[error(transparent)]
    Engine(#[from] CovarianceError),
}

/// The description length of a curve population as a function of its reparameterizations,
/// on the curve family of the engine ([`CurveFamily`]).
#[derive(Debug, Clone)]
pub struct CurveObjective {
    family: CurveFamily,
    knots: KnotVector,
    weighting: Weighting,
    integration: Integration,
    /// The mid-point rule, which does not depend on the reparameterizations.
    fixed_rule: Option<CurveRule>,
    lambda_cut: f64,
    /// The road of eq. 9 every evaluation takes (`None`: the cheaper one).
    road: Option<Road>,
}

impl CurveObjective {
    /// The objective of `curves` under reparameterizations on `knots`.
    ///
    /// # Errors
    /// [`ObjectiveError`] for a Gauss count outside `1..=MAX_GAUSS_POINTS`, an empty
    /// mid-point rule, or curves that are not on the one domain `[0, 1]` the
    /// reparameterizations map onto itself.
    pub fn new(
        curves: Vec<BSplineCurve>,
        knots: KnotVector,
        formulation: Formulation,
        integration: Integration,
        lambda_cut: f64,
    ) -> Result<Self, ObjectiveError> {
        integration.check().map_err(CovarianceError::from)?;
        let family = CurveFamily::new(curves)?.with_reparam_knots(&knots)?;
        let fixed_rule = match integration {
            Integration::Midpoint(_) => Some(family.rule(integration, &[])?),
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

    /// The objective with every evaluation's spectrum and gradient taken by `road` (eq. 9:
    /// the `nS x nS` Gram or the matrix of the sample coordinates) instead of the cheaper
    /// one ([`Road::cheaper`]). Both give one value and one gradient to rounding; this is
    /// for tests and timings.
    pub fn with_road(mut self, road: Road) -> Self {
        self.road = Some(road);
        self
    }

    /// The reparameterization knots.
    pub fn knots(&self) -> &KnotVector {
        &self.knots
    }

    /// The curves.
    pub fn curves(&self) -> &[BSplineCurve] {
        self.family.curves()
    }

    /// `lambda_cut`.
    pub fn lambda_cut(&self) -> f64 {
        self.lambda_cut
    }

    fn curve_rule(&self, reparams: &[CurveReparam]) -> std::borrow::Cow<'_, CurveRule> {
        match &self.fixed_rule {
            Some(rule) => std::borrow::Cow::Borrowed(rule),
            None => {
                let refs: Vec<Option<&CurveReparam>> = reparams.iter().map(Some).collect();
                std::borrow::Cow::Owned(
                    self.family
                        .rule(self.integration, &refs)
                        .expect("the rule's count was checked when the objective was built"),
                )
            }
        }
    }

    /// Nodes and weights of the rule for these reparameterizations.
    pub fn rule(&self, reparams: &[CurveReparam]) -> (Vec<f64>, Vec<f64>) {
        let rule = self.curve_rule(reparams);
        (
            rule.quadrature.nodes.clone(),
            rule.quadrature.weights.clone(),
        )
    }

    /// The description length, eigenvalues and (optionally) the gradient in the coefficients.
    pub fn evaluate(&self, reparams: &[CurveReparam], with_gradient: bool) -> Evaluation {
        let rule = self.curve_rule(reparams);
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
