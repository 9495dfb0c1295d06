//! Closed curves in a population file: `{"type": "curve", "closed": true, ...}` on the
//! knots of one period, with an optional periodic reparameterization that has a `"shift"`.
//!
//! ```text
//! {"type": "curve", "closed": true, "degree": p, "knots": [0, ..., 1],
//!  "control_points": [P_0, ..., P_{n-1}],
//!  "reparam": {"degree": d, "knots": [0, ..., 1], "coefficients": [c_0, ...], "shift": s}}
//! ```
//!
//! The knots are those of one period (`0 = t_0 < t_1 <= ... < t_n = 1`), there are as many
//! control points as knot intervals, and the reparameterization is
//! `R(u) = u + s + sum_j c_j M_j(u)`, certified increasing
//! ([`splinessm_geometry::ClosedReparam`]).

use serde_json::Value;
use splinessm_geometry::{ClosedCurve, ClosedReparam, PeriodicError};

use crate::error::ShapeProblem;
use crate::json;

/// One closed curve of a population, with its optional periodic reparameterization.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedShape {
    /// The shape's `"name"`, if any.
    pub name: Option<String>,
    /// The closed curve `C` on the knots of one period `[0, 1]`.
    pub curve: ClosedCurve,
    /// `R`, if the shape has one: then the shape is `C(R(u) mod 1)`.
    pub reparam: Option<ClosedReparam>,
}

impl ClosedShape {
    /// Spatial dimension of the curve.
    pub fn dim(&self) -> usize {
        self.curve.dim()
    }

    /// The point `C(R(u) mod 1)` (`C(u)` without a reparameterization), any real `u`.
    pub fn point(&self, u: f64) -> Vec<f64> {
        let t = self.reparam.as_ref().map_or(u, |r| r.eval(u));
        self.curve.point(t)
    }
}

/// The field a [`PeriodicError`] of a closed curve (or of its reparameterization) belongs to.
pub(crate) fn field_of(err: &PeriodicError) -> &'static str {
    match err {
        PeriodicError::ZeroDegree => "degree",
        PeriodicError::TooFew { .. }
        | PeriodicError::NotFinite { .. }
        | PeriodicError::NotUnitPeriod { .. }
        | PeriodicError::Decreasing { .. }
        | PeriodicError::RepeatedStart
        | PeriodicError::Multiplicity { .. }
        | PeriodicError::OutsidePeriod(_)
        | PeriodicError::TooManyInsertions { .. } => "knots",
        PeriodicError::Shift(_) => "shift",
        PeriodicError::NotFiniteCoefficient { .. } | PeriodicError::NotMonotone { .. } => {
            "coefficients"
        }
        PeriodicError::TooFewControl { .. }
        | PeriodicError::CountMismatch { .. }
        | PeriodicError::Geometry(_) => "control_points",
    }
}

/// Reads the `"closed"` flag of a curve: absent, `null` or `false` is open.
pub(crate) fn is_closed(value: Option<&Value>) -> Result<bool, ShapeProblem> {
    match value {
        None | Some(Value::Null) => Ok(false),
        Some(Value::Bool(b)) => Ok(*b),
        Some(other) => Err(json::wrong("closed", "true or false", other)),
    }
}

/// The field of a closed shape a [`PeriodicError`] blames, and the problem to report there.
pub(crate) fn problem(err: PeriodicError) -> (&'static str, ShapeProblem) {
    (field_of(&err), ShapeProblem::Periodic(err))
}
