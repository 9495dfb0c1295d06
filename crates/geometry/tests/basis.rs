//! The B-spline basis of a knot vector: `find_span`, `basis`, `basis_derivatives`.
//!
//! References: the Cox-de Boor recursion evaluated straight from its definition
//! (`common::cox_de_boor`), the Bernstein polynomials for Bezier knots, and finite
//! differences.

#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use proptest::prelude::*;
use splinessm_geometry::{bernstein, KnotVector};

/// Values of the Cox-de Boor recursion are convex combinations, `p` levels deep: each
/// level adds a few eps, so `8 (p + 1) eps` bounds the difference of two evaluations.
fn value_tolerance(p: usize) -> f64 {
    8.0 * (p + 1) as f64 * EPS
}

proptest! {
    #![proptest_config(config(256))]

    /// Partition of unity, non-negativity, and agreement with the Cox-de Boor definition.
    #[test]
    fn partition_of_unity_and_non_negativity(k in knots(1..=6, 6)) {
        let p = k.degree();
        for u in samples(&k) {
            let (span, values) = k.basis(u);
            prop_assert_eq!(values.len(), p + 1);
            let sum: f64 = values.iter().sum();
            prop_assert!((sum - 1.0).abs() <= value_tolerance(p), "sum {} at u = {}", sum, u);
            // Every factor of the triangular scheme is >= 0 on the span: no rounding can make
            // a value negative.
            prop_assert!(values.iter().all(|&v| v >= 0.0), "negative basis value at u = {}: {:?}", u, values);
            prop_assert!(span >= p && span < k.n_basis());
        }
    }

    /// Local support: on span `s` only `N_{s-p}, ..., N_s` are nonzero, and they equal the
    /// recursion from the definition; all other functions vanish there.
    #[test]
    fn local_support_matches_definition(k in knots(1..=5, 5)) {
        let p = k.degree();
        let u_all = k.knots();
        for u in samples(&k) {
            let (span, values) = k.basis(u);
            for i in 0..k.n_basis() {
                let reference = cox_de_boor(u_all, i, p, u);
                if i + p < span || i > span {
                    prop_assert_eq!(reference, 0.0, "N_{} nonzero outside span {} at u = {}", i, span, u);
                } else {
                    let got = values[i + p - span];
                    prop_assert!((got - reference).abs() <= value_tolerance(p),
                        "N_{}({}) = {} but the definition gives {}", i, u, got, reference);
                }
            }
        }
    }

    /// Row 0 of `basis_derivatives` is the basis; rows 1..=p match the derivative recursion
    /// from the definition; row p + 1 is zero; every derivative row sums to zero (the
    /// derivative of the partition of unity).
    #[test]
    fn derivatives_match_definition(k in knots(1..=5, 5)) {
        let p = k.degree();
        let delta = min_span(&k);
        for u in samples(&k) {
            let span = k.find_span(u);
            let ders = k.basis_derivatives(span, u, p + 1);
            prop_assert_eq!(ders.len(), p + 2);
            let (_, values) = k.basis(u);
            for (a, b) in ders[0].iter().zip(&values) {
                prop_assert!((a - b).abs() <= value_tolerance(p));
            }
            for order in 1..=p + 1 {
                // Both sides are sums of terms bounded by the derivative bound; each carries
                // a relative error of a few eps per recursion level.
                let tol = 16.0 * (p + 1) as f64 * EPS * basis_derivative_bound(p, order, delta).max(1.0);
                let sum: f64 = ders[order].iter().sum();
                prop_assert!(sum.abs() <= tol, "order {} derivatives sum to {} at u = {}", order, sum, u);
                for r in 0..=p {
                    let reference = cox_de_boor_derivative(k.knots(), span - p + r, p, order, u);
                    let got = ders[order][r];
                    prop_assert!((got - reference).abs() <= tol,
                        "N^({})_{}({}) = {} but the definition gives {} (tol {:e})", order, span - p + r, u, got, reference, tol);
                }
            }
            prop_assert!(ders[p + 1].iter().all(|&x| x == 0.0), "order p + 1 must vanish");
        }
    }

    /// Derivatives of every order up to `p + 1` against central differences of the order
    /// below, inside spans (where the functions are polynomials).
    ///
    /// Tolerance: for `f = N^(k-1)` the central difference with step `h` errs by at most
    /// `h^2/6 |f'''| + e/h`, where `|f'''| = |N^(k+2)| <= B_{k+2}` and the evaluation error
    /// `e <= 16 (p + 1) eps B_{k-1}` (see `basis_derivative_bound`). With `h = 1e-4` times
    /// the span, both terms are about `1e-8` of the size `B_k` of the derivative itself.
    #[test]
    fn derivatives_match_finite_differences(k in knots(1..=5, 4)) {
        let p = k.degree();
        let delta = min_span(&k);
        for (u, (a, b)) in interior_samples(&k) {
            let h = 1e-4 * (b - a);
            let span = k.find_span(u);
            let at = k.basis_derivatives(span, u, p + 1);
            let plus = k.basis_derivatives(span, u + h, p + 1);
            let minus = k.basis_derivatives(span, u - h, p + 1);
            for order in 1..=p + 1 {
                let m3 = basis_derivative_bound(p, order + 2, delta);
                let round = 16.0 * (p + 1) as f64 * EPS * basis_derivative_bound(p, order - 1, delta);
                let tol = central_difference_tolerance(h, m3, round);
                for r in 0..=p {
                    let fd = (plus[order - 1][r] - minus[order - 1][r]) / (2.0 * h);
                    prop_assert!((fd - at[order][r]).abs() <= tol,
                        "order {}, function {}, u = {}: derivative {} vs difference {} (tol {:e})", order, r, u, at[order][r], fd, tol);
                }
            }
        }
    }

    /// On Bezier knots `[a]^(p+1) [b]^(p+1)` the basis is Bernstein in `t = (u - a)/(b - a)`,
    /// and its derivatives are the closed form
    /// `d^k/du^k B^p_j = p!/(p-k)! (b - a)^-k sum_i (-1)^(k-i) C(k, i) B^(p-k)_(j-i)(t)`.
    #[test]
    fn bezier_knots_give_bernstein(p in 1usize..=8, a in -3.0f64..3.0, len in 0.2f64..4.0, ts in prop::collection::vec(0.0f64..=1.0, 8)) {
        let b = a + len;
        let k = KnotVector::try_new(p, [vec![a; p + 1], vec![b; p + 1]].concat()).unwrap();
        for t in ts.into_iter().chain([0.0, 1.0]) {
            let u = a + t * len;
            let t = (u - a) / len;
            let span = k.find_span(u);
            prop_assert_eq!(span, p);
            let ders = k.basis_derivatives(span, u, p + 1);
            for (order, row) in ders.iter().enumerate() {
                // Closed form: terms of size C(k, i) p!/(p-k)! / len^k; tolerance eps times the
                // sum of their sizes and the degree.
                let size = falling(p, order) * 2f64.powi(order as i32) / len.powi(order as i32);
                let tol = 16.0 * (p + 1) as f64 * EPS * size.max(1.0);
                for (j, &got) in row.iter().enumerate() {
                    let mut closed = 0.0;
                    if order <= p {
                        for i in 0..=order {
                            if i <= j {
                                let sign = if (order - i) % 2 == 0 { 1.0 } else { -1.0 };
                                closed += sign * binomial(order, i) * bernstein::basis(p - order, j - i, t);
                            }
                        }
                        closed *= falling(p, order) / len.powi(order as i32);
                    }
                    prop_assert!((got - closed).abs() <= tol,
                        "p = {}, order {}, j = {}, t = {}: {} vs closed form {}", p, order, j, t, got, closed);
                }
            }
        }
    }
}

fn binomial(n: usize, k: usize) -> f64 {
    falling(n, k) / falling(k, k)
}

/// `find_span` returns the `i` with `u_i <= u < u_{i+1}` and `u_i < u_{i+1}`, the last
/// non-empty span at the right end, and clamps outside the domain.
#[test]
fn find_span_at_knots_interior_and_ends() {
    // p = 2, a double interior knot at 0.5 and a simple one at 0.75.
    let k =
        KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 0.25, 0.5, 0.5, 0.75, 1.0, 1.0, 1.0]).unwrap();
    assert_eq!(k.n_basis(), 7);
    let cases = [
        (-1.0, 2), // before the domain: the first span
        (0.0, 2),  // start
        (0.1, 2),  // interior of [0, 0.25)
        (0.25, 3), // at a simple knot: the span it starts
        (0.3, 3),  //
        (0.5, 5),  // at the double knot: [u_5, u_6) = [0.5, 0.75)
        (0.6, 5),  //
        (0.75, 6), // [0.75, 1]
        (0.9, 6),  //
        (1.0, 6),  // the end belongs to the last non-empty span
        (7.0, 6),  // after the domain: the last span
    ];
    for (u, want) in cases {
        assert_eq!(k.find_span(u), want, "u = {u}");
    }
}

proptest! {
    #![proptest_config(config(256))]

    /// The span found holds `u` and is non-empty, for random knots and parameters, knots
    /// themselves included.
    #[test]
    fn find_span_holds_u(k in knots(1..=5, 6), fs in prop::collection::vec(0.0f64..=1.0, 10)) {
        let (a, b) = k.domain();
        let u_all = k.knots();
        let last = k.n_basis() - 1;
        let params: Vec<f64> = fs.iter().map(|f| a + f * (b - a)).chain(k.breakpoints()).collect();
        for u in params {
            let s = k.find_span(u);
            prop_assert!(u_all[s] < u_all[s + 1], "span {} is empty", s);
            if u < b {
                prop_assert!(u_all[s] <= u && u < u_all[s + 1], "u = {} not in span {}", u, s);
            } else {
                prop_assert_eq!(s, last);
            }
        }
        prop_assert_eq!(k.find_span(a - 1.0), k.degree());
        prop_assert_eq!(k.find_span(b + 1.0), last);
    }
}
