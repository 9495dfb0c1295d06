//! Sampling rules on a population's parameter domain (its shapes' common knot domain,
//! [`crate::family`]): points and weights (Sec. 3.3).
//!
//! Gauss rules are laid on every span of the union of breakpoints (of all shapes, of all
//! reparameterizations, and of the shapes' knots mapped back through each `R_i^{-1}`,
//! eq. 45), so that on each span the integrand of formulation I is one polynomial and
//! Table 2's counts are exact. Mid-point rules use `n` equal intervals of the domain
//! (eq. 26).

use splinessm_geometry::quadrature::{self, QuadratureError, Rule, MAX_GAUSS_POINTS};

pub use splinessm_geometry::quadrature::MAX_GAUSS_COUNT;

/// How a Gauss count `n` per span is served: `(pieces, points)`, `pieces` equal sub-spans
/// of `points` Gauss-Legendre points each. Up to [`MAX_GAUSS_POINTS`] it is one piece of
/// `n` points; above, `ceil(n / 64)` pieces of 64 points (so never fewer than `n` points
/// per span, and still exact for every polynomial of degree up to 127 on the span, as the
/// 64-point rule is).
pub fn gauss_pieces(n: usize) -> (usize, usize) {
    if n <= MAX_GAUSS_POINTS {
        (1, n)
    } else {
        (n.div_ceil(MAX_GAUSS_POINTS), MAX_GAUSS_POINTS)
    }
}

/// A Gauss-Legendre rule with `n` points on every span between consecutive `breaks`.
///
/// A rule never has more than [`MAX_GAUSS_POINTS`] points on one interval: a count above
/// it is served by composite subdivision ([`gauss_pieces`]): each span is cut into
/// `ceil(n / 64)` equal pieces with 64 points on each. The composite rule is exact for
/// polynomials of degree up to 127 on each span (every integrand a rule of at most 64
/// points integrates exactly stays exact), and converges like `h^128` in the piece width
/// `h` beyond. Counts above 64 therefore do not make formulation I exact for `p d >= 64`
/// (Table 2 asks `p d + 1` points there): the error-controlled rule
/// ([`crate::adaptive`]) is the default in that case.
///
/// # Errors
/// [`QuadratureError::GaussCount`] for `n = 0` or `n` above [`MAX_GAUSS_COUNT`].
pub fn gauss_on_breaks(breaks: &[f64], n: usize) -> Result<Rule, QuadratureError> {
    if n == 0 || n > MAX_GAUSS_COUNT {
        return Err(QuadratureError::GaussCount(n));
    }
    let (pieces, m) = gauss_pieces(n);
    let reference = quadrature::gauss_legendre_shared(m)?;
    let total = m * pieces * breaks.len().saturating_sub(1);
    let mut nodes = Vec::with_capacity(total);
    let mut weights = Vec::with_capacity(total);
    for w in breaks.windows(2) {
        if w[1] > w[0] {
            let h = (w[1] - w[0]) / pieces as f64;
            for k in 0..pieces {
                // The last piece ends on the break itself, not on a rounded sum.
                let a = w[0] + k as f64 * h;
                let b = if k + 1 == pieces {
                    w[1]
                } else {
                    w[0] + (k + 1) as f64 * h
                };
                // `Rule::mapped` from (-1, 1) onto the piece, without its two allocations.
                let scale = (b - a) / 2.0;
                nodes.extend(reference.nodes.iter().map(|&x| a + (x + 1.0) * scale));
                weights.extend(reference.weights.iter().map(|&v| v * scale));
            }
        }
    }
    Ok(Rule { nodes, weights })
}

/// The mid-point rule with `n` points on the domain `(a, b)`: nodes
/// `a + (j + 1/2) (b - a) / n`, weights `(b - a) / n`.
///
/// # Errors
/// [`QuadratureError::NoPoints`] for `n = 0`.
pub fn midpoint_on_domain(n: usize, domain: (f64, f64)) -> Result<Rule, QuadratureError> {
    quadrature::midpoint_on(n, domain.0, domain.1)
}

/// Sorted, deduplicated union of breakpoint lists clamped to `domain` (ends included).
/// Values closer than `1e-14` times the domain's size are merged so that rounding of
/// inverse-mapped knots leaves no sliver spans.
pub fn union_breaks(lists: impl IntoIterator<Item = Vec<f64>>, domain: (f64, f64)) -> Vec<f64> {
    splinessm_geometry::union_breaks(lists.into_iter().flatten(), domain)
}

/// A tensor-product rule on a rectangle: point `a * nv + b` is `(u_a, v_b)` with weight
/// `wu_a wv_b` (u-major, like the control nets).
#[derive(Debug, Clone, PartialEq)]
pub struct TensorRule {
    /// Rule along u.
    pub u: Rule,
    /// Rule along v.
    pub v: Rule,
}

impl TensorRule {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.u.len() * self.v.len()
    }

    /// Whether the rule has no points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Weights, u-major.
    pub fn weights(&self) -> Vec<f64> {
        self.u
            .weights
            .iter()
            .flat_map(|&a| self.v.weights.iter().map(move |&b| a * b))
            .collect()
    }
}
