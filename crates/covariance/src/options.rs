//! Typed choices of a covariance computation, with their documented defaults.

/// Which continuous formulation of the covariance (Sec. 2.2 of the paper).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Formulation {
    /// Formulation I (eq. 10): the plain parameter integral. For point populations, the
    /// plain discrete form `D / nP` (eq. 7a, 26-27).
    #[default]
    I,
    /// Formulation II (eq. 12): weighted by the Jacobian `|J|` of the mean shape (eq. 13-14)
    /// and normalized by its integral, so it does not depend on the parameterization. For
    /// point populations, the length- or area-weighted discrete form (eq. 28-30).
    II,
}

/// How the integral of a formulation is evaluated (Sec. 3.1 and 3.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Closed form (eq. 20 and 22 summed over Bezier pieces): formulation I only.
    Analytic,
    /// Gauss-Legendre quadrature with the given number of points per knot span (per
    /// direction for surfaces) on the union of all breakpoints; `None` takes the default:
    /// for formulation I the exact count of the paper's Table 2 (`p + 1`, or `p d + 1`
    /// under a reparameterization of degree `d`) while it is at most 64, for formulation II
    /// (and formulation I above 64) the error-controlled rule of [`crate::adaptive`] for
    /// curves and of [`crate::adaptive_surface`] for surfaces without reparameterizations,
    /// [`default_gauss_points_ii`] for reparameterized surfaces.
    #[default]
    Gauss,
    /// The mid-point rule with `n` points on `[0, 1]` (per direction for surfaces), eq. 26
    /// for formulation I and eq. 28-30 for formulation II.
    Midpoint,
}

impl Method {
    /// The method a formulation uses when none is asked for: the closed form for
    /// formulation I (exact), Gauss for formulation II (which has no closed form).
    pub fn default_for(formulation: Formulation) -> Self {
        match formulation {
            Formulation::I => Method::Analytic,
            Formulation::II => Method::Gauss,
        }
    }
}

impl CovarianceOptions {
    /// The method these options resolve to ([`Method::default_for`] when `method` is
    /// `None`).
    pub fn resolved_method(&self) -> Method {
        self.method
            .unwrap_or_else(|| Method::default_for(self.formulation))
    }
}

/// Options of a covariance computation. The default (formulation I, the method of the
/// formulation, default points, one thread) is valid for every formulation: set
/// `formulation: Formulation::II` alone and the Gauss rule of formulation II is used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CovarianceOptions {
    /// The formulation.
    pub formulation: Formulation,
    /// The integration method; `None` picks the formulation's default
    /// ([`Method::default_for`]): analytic for formulation I, Gauss for formulation II.
    pub method: Option<Method>,
    /// Gauss points per span (Gauss) or points per direction (mid-point); `None` for the
    /// default. A Gauss count fixes the rule; without one, curves and surfaces without
    /// reparameterizations use the error-controlled rule ([`crate::adaptive`],
    /// [`crate::adaptive_surface`]) for formulation II and wherever Table 2's count is not
    /// exact.
    pub points: Option<usize>,
    /// The relative tolerance on the covariance of the error-controlled rule
    /// ([`crate::adaptive`]; [`crate::DEFAULT_TOLERANCE`] by default).
    pub tolerance: f64,
    /// Threads for the matrix products.
    pub par: splinessm_stats::Par,
}

impl Default for CovarianceOptions {
    fn default() -> Self {
        Self {
            formulation: Formulation::I,
            method: None,
            points: None,
            tolerance: crate::adaptive::DEFAULT_TOLERANCE,
            par: splinessm_stats::Par::Seq,
        }
    }
}

/// Default number of mid-point samples per direction.
pub const DEFAULT_MIDPOINT_POINTS: usize = 100;

/// Exact Gauss count for formulation I (Table 2): the integrand of eq. 10 has degree
/// `2 p d` on each span (`d = 1` without reparameterization), so `p d + 1` points suffice.
pub fn exact_gauss_points_i(degree: usize, reparam_degree: usize) -> usize {
    degree * reparam_degree + 1
}

/// Default Gauss count per span for formulation II: `|J|` is not a polynomial, so no count is
/// exact. `2 (p d + 1) + 4` points per span reach 1e-10 relative accuracy in the Frobenius
/// norm on the paper's examples (quarter circles, line-bump, plane-bump; measured in
/// `crates/paper/tests/paper.rs` and recorded in docs/examples.md).
pub fn default_gauss_points_ii(degree: usize, reparam_degree: usize) -> usize {
    2 * (degree * reparam_degree + 1) + 4
}
