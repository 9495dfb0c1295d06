//! Sampling rules on the parameter domain `[0, 1]`: points and weights (Sec. 3.3).
//!
//! Gauss rules are laid on every span of the union of breakpoints (of all shapes, of all
//! reparameterizations, and of the shapes' knots mapped back through each `R_i^{-1}`,
//! eq. 45), so that on each span the integrand of formulation I is one polynomial and
//! Table 2's counts are exact. Mid-point rules use `n` equal intervals of `[0, 1]` (eq. 26).

use splinessm_geometry::quadrature::{self, QuadratureError, Rule};

/// A Gauss-Legendre rule with `n` points on every span between consecutive `breaks`.
///
/// # Errors
/// [`QuadratureError`] for `n` outside `1..=64`.
pub fn gauss_on_breaks(breaks: &[f64], n: usize) -> Result<Rule, QuadratureError> {
    let reference = quadrature::gauss_legendre(n)?;
    let mut nodes = Vec::with_capacity(n * breaks.len());
    let mut weights = Vec::with_capacity(n * breaks.len());
    for w in breaks.windows(2) {
        if w[1] > w[0] {
            let r = reference.mapped((-1.0, 1.0), w[0], w[1]);
            nodes.extend(r.nodes);
            weights.extend(r.weights);
        }
    }
    Ok(Rule { nodes, weights })
}

/// The mid-point rule with `n` points on `[0, 1]`.
///
/// # Errors
/// [`QuadratureError::NoPoints`] for `n = 0`.
pub fn midpoint(n: usize) -> Result<Rule, QuadratureError> {
    quadrature::midpoint_on(n, 0.0, 1.0)
}

/// Sorted, deduplicated union of breakpoint lists on `[0, 1]` (ends included). Values closer
/// than `1e-14` are merged so that rounding of inverse-mapped knots leaves no sliver spans.
pub fn union_breaks(lists: impl IntoIterator<Item = Vec<f64>>) -> Vec<f64> {
    let mut all: Vec<f64> = lists
        .into_iter()
        .flatten()
        .filter(|x| x.is_finite())
        .collect();
    all.push(0.0);
    all.push(1.0);
    all.sort_by(f64::total_cmp);
    let mut out: Vec<f64> = Vec::with_capacity(all.len());
    for x in all {
        let x = x.clamp(0.0, 1.0);
        match out.last() {
            Some(&last) if x - last <= 1e-14 => {}
            _ => out.push(x),
        }
    }
    if let Some(last) = out.last_mut() {
        *last = 1.0;
    }
    out
}

/// A tensor-product rule on `[0, 1]^2`: point `a * nv + b` is `(u_a, v_b)` with weight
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
