//! Sampling rules on a population's parameter domain (its shapes' common knot domain,
//! [`crate::family`]): points and weights (Sec. 3.3).
//!
//! Gauss rules are laid on every span of the union of breakpoints (of all shapes, of all
//! reparameterizations, and of the shapes' knots mapped back through each `R_i^{-1}`,
//! eq. 45), so that on each span the integrand of formulation I is one polynomial and
//! Table 2's counts are exact. Mid-point rules use `n` equal intervals of the domain
//! (eq. 26).

use splinessm_geometry::quadrature::{self, QuadratureError, Rule};

/// A Gauss-Legendre rule with `n` points on every span between consecutive `breaks`.
///
/// # Errors
/// [`QuadratureError`] for `n` outside `1..=MAX_GAUSS_POINTS`
/// ([`splinessm_geometry::quadrature::MAX_GAUSS_POINTS`]).
pub fn gauss_on_breaks(breaks: &[f64], n: usize) -> Result<Rule, QuadratureError> {
    let reference = quadrature::gauss_legendre_shared(n)?;
    let mut nodes = Vec::with_capacity(n * breaks.len());
    let mut weights = Vec::with_capacity(n * breaks.len());
    for w in breaks.windows(2) {
        if w[1] > w[0] {
            // `Rule::mapped` from (-1, 1) onto the span, without its two allocations.
            let scale = (w[1] - w[0]) / 2.0;
            nodes.extend(reference.nodes.iter().map(|&x| w[0] + (x + 1.0) * scale));
            weights.extend(reference.weights.iter().map(|&v| v * scale));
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
    let (a, b) = domain;
    let tol = 1e-14 * (b - a).abs().max(a.abs()).max(b.abs()).max(1.0);
    let mut all: Vec<f64> = lists
        .into_iter()
        .flatten()
        .filter(|x| x.is_finite())
        .collect();
    all.push(a);
    all.push(b);
    all.sort_by(f64::total_cmp);
    let mut out: Vec<f64> = Vec::with_capacity(all.len());
    for x in all {
        let x = x.clamp(a, b);
        match out.last() {
            Some(&last) if x - last <= tol => {}
            _ => out.push(x),
        }
    }
    if let Some(last) = out.last_mut() {
        *last = b;
    }
    out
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
