//! Quadrature rules on the parameter domain (Sec. 3.3 of the paper).
//!
//! * Gauss-Legendre with `n` points, `1 <= n <= 64`: exact for polynomials of degree up to
//!   `2n - 1`. Nodes are the roots of the Legendre polynomial `P_n`, found by Newton's method
//!   from Tricomi's asymptotic estimate and polished until the update is below rounding;
//!   weights `w_i = 2 / ((1 - x_i^2) P_n'(x_i)^2)`.
//! * Mid-point with `n` points: nodes `(j + 1/2) / n`, weights `1 / n` (eq. 26).

use thiserror::Error;

/// Largest Gauss-Legendre order offered.
pub const MAX_GAUSS_POINTS: usize = 64;

/// Largest Gauss count per span that a composite rule serves (64 pieces of
/// [`MAX_GAUSS_POINTS`] points): a guard against a count that would only exhaust memory.
pub const MAX_GAUSS_COUNT: usize = 64 * MAX_GAUSS_POINTS;

/// Why a rule could not be built.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum QuadratureError {
    /// Gauss order outside `1..=64`.
    #[error("Gauss-Legendre rules have 1 to {MAX_GAUSS_POINTS} points, got {0}")]
    GaussOrder(usize),
    /// A rule with no points.
    #[error("a quadrature rule needs at least one point")]
    NoPoints,
    /// A Gauss count per span outside `1..=MAX_GAUSS_COUNT` (counts above
    /// [`MAX_GAUSS_POINTS`] are served by composite pieces of 64 points).
    #[error("Gauss counts run from 1 to {MAX_GAUSS_COUNT} points per span (above {MAX_GAUSS_POINTS} as pieces of {MAX_GAUSS_POINTS} points), got {0}")]
    GaussCount(usize),
    /// A relative tolerance that is not a number in `(0, 1)` (the text of the number).
    #[error("the quadrature tolerance must be a number between 0 and 1 (exclusive), got {0}")]
    Tolerance(String),
}

/// Nodes and weights of a rule on an interval.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// Nodes, increasing.
    pub nodes: Vec<f64>,
    /// Weights, one per node.
    pub weights: Vec<f64>,
}

impl Rule {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the rule has no points.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The rule mapped affinely from its reference interval `[from.0, from.1]` onto `[a, b]`.
    pub fn mapped(&self, from: (f64, f64), a: f64, b: f64) -> Rule {
        let scale = (b - a) / (from.1 - from.0);
        Rule {
            nodes: self
                .nodes
                .iter()
                .map(|&x| a + (x - from.0) * scale)
                .collect(),
            weights: self.weights.iter().map(|&w| w * scale).collect(),
        }
    }

    /// `sum_i w_i f(x_i)`.
    pub fn integrate(&self, mut f: impl FnMut(f64) -> f64) -> f64 {
        self.nodes
            .iter()
            .zip(&self.weights)
            .map(|(&x, &w)| w * f(x))
            .sum()
    }
}

/// `P_n(x)` and `P_n'(x)` by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    let dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, dp)
}

/// The `n`-point Gauss-Legendre rule on `[-1, 1]`.
///
/// # Errors
/// [`QuadratureError::GaussOrder`] unless `1 <= n <= 64`.
pub fn gauss_legendre(n: usize) -> Result<Rule, QuadratureError> {
    if n == 0 || n > MAX_GAUSS_POINTS {
        return Err(QuadratureError::GaussOrder(n));
    }
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    let nf = n as f64;
    for i in 0..n.div_ceil(2) {
        // Tricomi: x_i ~ (1 - (n-1)/(8 n^3)) cos(pi (4i + 3) / (4n + 2)), i from 0.
        let theta = std::f64::consts::PI * (4.0 * i as f64 + 3.0) / (4.0 * nf + 2.0);
        let mut x = (1.0 - (nf - 1.0) / (8.0 * nf * nf * nf)) * theta.cos();
        for _ in 0..100 {
            let (p, dp) = legendre(n, x);
            let dx = p / dp;
            x -= dx;
            if dx.abs() <= 1e-16 * x.abs().max(1e-300) {
                break;
            }
        }
        let (_, dp) = legendre(n, x);
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        // The estimate runs from the largest root downwards.
        nodes[n - 1 - i] = x;
        weights[n - 1 - i] = w;
        nodes[i] = -x;
        weights[i] = w;
    }
    if n % 2 == 1 {
        nodes[n / 2] = 0.0;
    }
    Ok(Rule { nodes, weights })
}

/// The `n`-point Gauss-Legendre rule on `[a, b]`.
///
/// ```
/// use splinessm_geometry::quadrature::gauss_legendre_on;
/// // Three points integrate polynomials up to degree 2 * 3 - 1 = 5 exactly.
/// let rule = gauss_legendre_on(3, 0.0, 2.0).unwrap();
/// assert_eq!(rule.len(), 3);
/// assert!((rule.integrate(|x| x.powi(5) - 2.0 * x + 1.0) - (32.0 / 3.0 - 4.0 + 2.0)).abs() < 1e-13);
/// // Two points miss x^4: 56/9 instead of 32/5.
/// let two = gauss_legendre_on(2, 0.0, 2.0).unwrap();
/// assert!((two.integrate(|x| x.powi(4)) - 56.0 / 9.0).abs() < 1e-13);
/// assert!(gauss_legendre_on(0, 0.0, 1.0).is_err());
/// ```
///
/// # Errors
/// As [`gauss_legendre`].
pub fn gauss_legendre_on(n: usize, a: f64, b: f64) -> Result<Rule, QuadratureError> {
    Ok(gauss_legendre(n)?.mapped((-1.0, 1.0), a, b))
}

/// [`gauss_legendre`] computed once per `n` and kept for the life of the process (the
/// optimizer rebuilds its Gauss rule in every evaluation).
///
/// # Errors
/// As [`gauss_legendre`].
pub fn gauss_legendre_shared(n: usize) -> Result<&'static Rule, QuadratureError> {
    static RULES: [std::sync::OnceLock<Rule>; MAX_GAUSS_POINTS] =
        [const { std::sync::OnceLock::new() }; MAX_GAUSS_POINTS];
    if n == 0 || n > MAX_GAUSS_POINTS {
        return Err(QuadratureError::GaussOrder(n));
    }
    Ok(RULES[n - 1].get_or_init(|| gauss_legendre(n).expect("n was checked")))
}

/// The `n`-point mid-point rule on `[a, b]`: nodes `a + (j + 1/2) (b - a) / n`, equal weights.
///
/// ```
/// let rule = splinessm_geometry::quadrature::midpoint_on(4, 0.0, 1.0).unwrap();
/// assert_eq!(rule.nodes, vec![0.125, 0.375, 0.625, 0.875]);
/// assert_eq!(rule.weights, vec![0.25; 4]);
/// // Exact for lines, not for x^2: the error is (b - a) h^2 f'' / 24 = 1/192 with h = 1/4.
/// assert_eq!(rule.integrate(|x| 2.0 * x), 1.0);
/// assert!((rule.integrate(|x| x * x) - (1.0 / 3.0 - 1.0 / 192.0)).abs() < 1e-15);
/// ```
///
/// # Errors
/// [`QuadratureError::NoPoints`] for `n = 0`.
pub fn midpoint_on(n: usize, a: f64, b: f64) -> Result<Rule, QuadratureError> {
    if n == 0 {
        return Err(QuadratureError::NoPoints);
    }
    let (len, nf) = (b - a, n as f64);
    // `(j + 1/2) (b - a) / n` divides last, so that on `[0, 1]` the nodes are exactly the
    // `(j + 1/2) / n` of the paper's landmarks.
    Ok(Rule {
        nodes: (0..n).map(|j| a + (j as f64 + 0.5) * len / nf).collect(),
        weights: vec![len / nf; n],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_rules_match_closed_forms() {
        // The reference values are themselves rounded (1 / sqrt(3) in f64 is one ulp above the
        // correctly rounded root), so nodes are compared to 2 ulp: 2 eps |x|.
        let r = gauss_legendre(2).unwrap();
        let x = 1.0 / 3f64.sqrt();
        let tol = 2.0 * f64::EPSILON * x;
        assert!((r.nodes[0] + x).abs() <= tol && (r.nodes[1] - x).abs() <= tol);
        assert!((r.weights[0] - 1.0).abs() < 1e-15);
        let r = gauss_legendre(3).unwrap();
        let x = (0.6f64).sqrt();
        let tol = 2.0 * f64::EPSILON * x;
        assert!((r.nodes[2] - x).abs() <= tol && r.nodes[1] == 0.0);
        assert!(
            (r.weights[1] - 8.0 / 9.0).abs() < 1e-15 && (r.weights[0] - 5.0 / 9.0).abs() < 1e-15
        );
    }

    #[test]
    fn every_order_is_exact_to_degree_2n_minus_1() {
        for n in 1..=MAX_GAUSS_POINTS {
            let r = gauss_legendre(n).unwrap();
            assert!(
                (r.weights.iter().sum::<f64>() - 2.0).abs() < 4e-15 * n as f64,
                "n = {n}"
            );
            assert!(
                r.nodes.windows(2).all(|w| w[0] < w[1]),
                "nodes increase, n = {n}"
            );
            // Integrate x^k on [0, 1] (better conditioned than [-1, 1] for high k).
            let r01 = r.mapped((-1.0, 1.0), 0.0, 1.0);
            for k in 0..2 * n {
                let exact = 1.0 / (k as f64 + 1.0);
                let got = r01.integrate(|x| x.powi(k as i32));
                assert!(
                    (got - exact).abs() <= 1e-14 * (1.0 + n as f64 / 8.0),
                    "n = {n}, k = {k}: {got} vs {exact}"
                );
            }
            // And degree 2n is not integrated exactly (so the test can fail).
            let k = 2 * n;
            let got = r01.integrate(|x| (x - 0.5).powi(k as i32));
            let exact = 0.5f64.powi(k as i32) / (k as f64 + 1.0);
            assert!((got - exact).abs() > 0.0, "n = {n}");
        }
    }

    #[test]
    fn orders_outside_range_are_refused() {
        assert_eq!(gauss_legendre(0), Err(QuadratureError::GaussOrder(0)));
        assert_eq!(gauss_legendre(65), Err(QuadratureError::GaussOrder(65)));
        assert_eq!(midpoint_on(0, 0.0, 1.0), Err(QuadratureError::NoPoints));
    }

    #[test]
    fn midpoint_is_exact_for_lines() {
        let r = midpoint_on(7, 0.0, 2.0).unwrap();
        assert!((r.integrate(|x| 3.0 * x + 1.0) - 8.0).abs() < 1e-14);
    }
}
