//! Quadrature rules on intervals (`gauss_legendre_on`, `midpoint_on`, `Rule::mapped`),
//! against closed-form integrals. (Exactness of the reference Gauss rules on `[-1, 1]` is
//! tested in the module itself.)

mod common;

use common::*;
use proptest::prelude::*;
use splinessm_geometry::quadrature::{
    gauss_legendre, gauss_legendre_on, midpoint_on, QuadratureError,
};

proptest! {
    #![proptest_config(config(128))]

    /// An `n`-point Gauss rule on `[a, b]` integrates `(x - a)^k` exactly for `k <= 2n - 1`:
    /// `(b - a)^(k+1) / (k + 1)`, to `64 n eps` relative.
    #[test]
    fn gauss_on_an_interval(n in 1usize..=20, a in -3.0f64..3.0, len in 0.1f64..4.0) {
        let b = a + len;
        let rule = gauss_legendre_on(n, a, b).unwrap();
        prop_assert_eq!(rule.len(), n);
        prop_assert!(!rule.is_empty());
        prop_assert!(rule.nodes.iter().all(|&x| x > a && x < b));
        prop_assert!(rule.weights.iter().all(|&w| w > 0.0));
        for k in 0..2 * n {
            let exact = len.powi(k as i32 + 1) / (k + 1) as f64;
            let got = rule.integrate(|x| (x - a).powi(k as i32));
            prop_assert!((got - exact).abs() <= 64.0 * n as f64 * EPS * exact, "n = {}, k = {}: {} vs {}", n, k, got, exact);
        }
    }

    /// The mid-point rule's error for `x^2` on `[0, 1]` is exactly `-1 / (12 n^2)`
    /// (`sum_j h ((j + 1/2) h)^2 = 1/3 - h^2 / 12`), and it is exact for lines.
    #[test]
    fn midpoint_error_is_second_order(n in 1usize..=200) {
        let rule = midpoint_on(n, 0.0, 1.0).unwrap();
        let h = 1.0 / n as f64;
        let got = rule.integrate(|x| x * x);
        prop_assert!((got - (1.0 / 3.0 - h * h / 12.0)).abs() <= 8.0 * n as f64 * EPS);
        prop_assert!((rule.integrate(|x| 2.0 * x - 1.0)).abs() <= 8.0 * n as f64 * EPS);
        prop_assert!(rule.weights.iter().all(|&w| w == h));
    }

    /// `mapped` moves nodes affinely and scales weights.
    #[test]
    fn mapped_rules(n in 1usize..=10, a in -2.0f64..2.0, len in 0.1f64..3.0) {
        let r = gauss_legendre(n).unwrap();
        let m = r.mapped((-1.0, 1.0), a, a + len);
        for (x, y) in r.nodes.iter().zip(&m.nodes) {
            prop_assert!((y - (a + (x + 1.0) * len / 2.0)).abs() <= 8.0 * EPS * (a.abs() + len));
        }
        let sum: f64 = m.weights.iter().sum();
        prop_assert!((sum - len).abs() <= 8.0 * n as f64 * EPS * len);
    }
}

#[test]
fn rule_errors() {
    assert_eq!(
        gauss_legendre_on(0, 0.0, 1.0),
        Err(QuadratureError::GaussOrder(0))
    );
    assert_eq!(
        gauss_legendre_on(65, 0.0, 1.0),
        Err(QuadratureError::GaussOrder(65))
    );
    assert!(gauss_legendre(64).is_ok());
    assert_eq!(midpoint_on(0, 0.0, 1.0), Err(QuadratureError::NoPoints));
}
