//! The description length of a reparameterized surface population and its analytic
//! gradient (Sec. 5 with the surface reparameterizations of eq. 33-34).
//!
//! Samples `x_ig = S_i(R_i(u_g, v_g))` on a tensor rule: Gauss on the spans of the union of
//! the reparameterizations' and the shapes' breakpoints (no exactness is claimed for
//! surfaces, Sec. 4.2.1), or `n x n` mid-point landmarks. Weights `omega_g`: the rule's
//! (formulation I), or the area around each mean landmark over the total (formulation II,
//! mid-point, eq. 30). With `Z = P G Xc` as for curves ([`crate::curve_objective`]):
//!
//! * `dDL/dx_ig = 2 omega_g Z_ig / (nS - 1)` and
//!   `dx_ig / d(b_ik)_c = dS_i/dx_c (R_i(u_g, v_g)) N_k(u_g, v_g)`;
//! * formulation II, mid-point: `dDL/domega_g = q_g / (nS - 1)` through the quadrangle areas
//!   of the mean grid, each split into two triangles, differentiated in their corners;
//! * formulation II, Gauss: `omega_g = w_g J_g / sum_h w_h J_h` with `J = |T_u x T_v|` of the
//!   mean tangents `T_u = 1/nS sum_i (S_x X_u + S_y Y_u)` (and `T_v`), `R_i = (X, Y)`;
//!   `dJ = alpha . dT_u + beta . dT_v` with `alpha = (|T_v|^2 T_u - (T_u.T_v) T_v) / J`,
//!   `beta = (|T_u|^2 T_v - (T_u.T_v) T_u) / J`, and `dT_u` needs the second partials of `S_i`
//!   and the derivatives `N_k,u`, `N_k,v` of the reparameterization basis.

use splinessm_covariance::family::{ShapeFamily, SurfaceFamily, SurfaceRule, Weighting};
use splinessm_covariance::rule::TensorRule;
use splinessm_covariance::{CovarianceError, Formulation};
use splinessm_geometry::{BSplineSurface, KnotVector, SurfaceReparam};

use crate::curve_objective::{Evaluation, Integration, ObjectiveError};

/// Why a surface objective cannot be built (the one error of the objectives).
pub type SurfaceObjectiveError = ObjectiveError;

/// The description length of a surface population as a function of its reparameterizations,
/// on the surface family of the engine ([`SurfaceFamily`]).
#[derive(Debug, Clone)]
pub struct SurfaceObjective {
    family: SurfaceFamily,
    rule: SurfaceRule,
    weighting: Weighting,
    lambda_cut: f64,
}

impl SurfaceObjective {
    /// The objective of `surfaces` under reparameterizations on `knots` (u and v).
    ///
    /// # Errors
    /// [`SurfaceObjectiveError`] for a Gauss count outside `1..=MAX_GAUSS_POINTS`, an empty
    /// rule, or surfaces that are not on the unit square.
    pub fn new(
        surfaces: Vec<BSplineSurface>,
        knots: (KnotVector, KnotVector),
        formulation: Formulation,
        integration: Integration,
        lambda_cut: f64,
    ) -> Result<Self, SurfaceObjectiveError> {
        integration.check().map_err(CovarianceError::from)?;
        let family = SurfaceFamily::new(surfaces)?;
        let rule = family.rule_for_knots(integration, &knots)?;
        Ok(Self {
            family,
            rule,
            weighting: Weighting::of(formulation, integration),
            lambda_cut,
        })
    }

    /// The rule.
    pub fn rule(&self) -> &TensorRule {
        &self.rule.quadrature
    }

    /// `lambda_cut`.
    pub fn lambda_cut(&self) -> f64 {
        self.lambda_cut
    }

    /// The samples `S_i(R_i(u_g, v_g))` of every shape, flat (u-major points).
    pub fn samples(&self, reparams: &[SurfaceReparam]) -> Vec<Vec<f64>> {
        reparams
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let jet = self
                    .family
                    .sample(i, Some(r), &self.rule, Default::default());
                SurfaceFamily::values(&jet).to_vec()
            })
            .collect()
    }

    /// The description length, eigenvalues and (optionally) the gradient in the
    /// coefficients: `gradient[i][(a * nv + b) * 2 + c]` for coefficient `b_ab`, component `c`.
    pub fn evaluate(&self, reparams: &[SurfaceReparam], with_gradient: bool) -> Evaluation {
        crate::sampled::evaluate(
            &self.family,
            &self.rule,
            reparams,
            self.weighting,
            self.lambda_cut,
            with_gradient,
            None,
        )
    }
}
