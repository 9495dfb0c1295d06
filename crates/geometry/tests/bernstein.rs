//! The Bernstein algebra (`bernstein`): every operation against evaluation at points, the
//! integral and mass matrix against Gauss-Legendre quadrature and closed forms.
//!
//! Tolerances: Bernstein coefficients of products, elevations and compositions are convex
//! combinations of products of the inputs' coefficients, so they are bounded by the
//! products of the inputs' largest coefficients, `A`; each operation and each de Casteljau
//! evaluation adds a few eps per degree. The bounds used are `c (degree + 1) eps A` with
//! `c` between 8 and 64, stated at each test.

#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use proptest::prelude::*;
use splinessm_geometry::bernstein;
use splinessm_geometry::quadrature::{gauss_legendre, gauss_legendre_on};

/// Scalar Bernstein form of degree `p` with coefficients in `[-1, 1]`.
fn form(p: std::ops::RangeInclusive<usize>) -> impl Strategy<Value = Vec<f64>> {
    p.prop_flat_map(|p| prop::collection::vec(-1.0f64..1.0, p + 1))
}

/// Evaluation of a scalar form by the definition `sum_j c_j B^p_j(t)`.
fn eval(c: &[f64], t: f64) -> f64 {
    let p = c.len() - 1;
    c.iter()
        .enumerate()
        .map(|(j, x)| x * bernstein::basis(p, j, t))
        .sum()
}

/// Evaluation of a u-major tensor form of degree `(p, q)` by the definition.
fn eval_2d(c: &[f64], (p, q): (usize, usize), s: f64, t: f64) -> f64 {
    let mut sum = 0.0;
    for i in 0..=p {
        for j in 0..=q {
            sum += c[i * (q + 1) + j] * bernstein::basis(p, i, s) * bernstein::basis(q, j, t);
        }
    }
    sum
}

const TS: [f64; 7] = [0.0, 0.05, 0.3, 0.5, 0.61, 0.9, 1.0];

#[test]
fn basis_closed_form_values() {
    assert_eq!(bernstein::basis(3, 4, 0.5), 0.0);
    assert_eq!(bernstein::basis(3, 0, 0.0), 1.0);
    assert_eq!(bernstein::basis(3, 3, 1.0), 1.0);
    assert_eq!(bernstein::basis(3, 1, 1.0), 0.0);
    // B^3_1(1/2) = 3/8, B^4_2(1/2) = 6/16.
    assert_eq!(bernstein::basis(3, 1, 0.5), 0.375);
    assert_eq!(bernstein::basis(4, 2, 0.5), 0.375);
    assert!((bernstein::basis(2, 1, 0.25) - 2.0 * 0.25 * 0.75).abs() <= EPS);
}

proptest! {
    #![proptest_config(config(256))]

    /// De Casteljau equals the Bernstein sum, the basis sums to one.
    #[test]
    fn de_casteljau_is_the_bernstein_sum(c in form(0..=10), t in 0.0f64..=1.0) {
        let p = c.len() - 1;
        let sum: f64 = (0..=p).map(|j| bernstein::basis(p, j, t)).sum();
        prop_assert!((sum - 1.0).abs() <= 8.0 * (p + 1) as f64 * EPS);
        // 8 (p + 1) eps for each road.
        prop_assert!((bernstein::de_casteljau(&c, 1, t)[0] - eval(&c, t)).abs() <= 16.0 * (p + 1) as f64 * EPS);
    }

    /// `product` is the pointwise product: degree `p + q`, values `a(t) b(t)`.
    #[test]
    fn product_is_pointwise(a in form(0..=7), b in form(0..=7)) {
        let c = bernstein::product(&a, &b);
        let n = c.len() - 1;
        prop_assert_eq!(n, a.len() + b.len() - 2);
        // Coefficients are convex combinations of a_i b_j: bounded by max|a| max|b|.
        let scale = max_abs(&a) * max_abs(&b);
        prop_assert!(max_abs(&c) <= scale * (1.0 + 8.0 * (n + 1) as f64 * EPS));
        for t in TS {
            let want = eval(&a, t) * eval(&b, t);
            let got = bernstein::de_casteljau(&c, 1, t)[0];
            prop_assert!((got - want).abs() <= 32.0 * (n + 1) as f64 * EPS * scale.max(f64::MIN_POSITIVE), "t = {}: {} vs {}", t, got, want);
        }
    }

    /// `dot_product` is the pointwise scalar product of vector forms.
    #[test]
    fn dot_product_is_pointwise(dim in 1usize..=4, p in 0usize..=6, q in 0usize..=6, raw in prop::collection::vec(-1.0f64..1.0, 56)) {
        let a = &raw[..(p + 1) * dim];
        let b = &raw[28..28 + (q + 1) * dim];
        let c = bernstein::dot_product(a, b, dim);
        prop_assert_eq!(c.len(), p + q + 1);
        for t in TS {
            let (x, y) = (bernstein::de_casteljau(a, dim, t), bernstein::de_casteljau(b, dim, t));
            let want: f64 = x.iter().zip(&y).map(|(u, v)| u * v).sum();
            let got = bernstein::de_casteljau(&c, 1, t)[0];
            prop_assert!((got - want).abs() <= 32.0 * (p + q + 1) as f64 * dim as f64 * EPS, "t = {}: {} vs {}", t, got, want);
        }
        // dim = 1 is `product`.
        if dim == 1 {
            let d = bernstein::product(a, b);
            prop_assert!(dist(&c, &d) <= 4.0 * EPS);
        }
    }

    /// The integral (eq. 19) equals Gauss-Legendre quadrature with `ceil((p + 1) / 2)`
    /// points (exact for degree `p`), to `16 (p + 1) eps max|c|`.
    #[test]
    fn integral_matches_gauss(c in form(0..=20)) {
        let p = c.len() - 1;
        let rule = gauss_legendre_on(p / 2 + 1, 0.0, 1.0).unwrap();
        let quad = rule.integrate(|t| bernstein::de_casteljau(&c, 1, t)[0]);
        let got = bernstein::integral(&c);
        prop_assert!((got - quad).abs() <= 16.0 * (p + 1) as f64 * EPS * max_abs(&c).max(f64::MIN_POSITIVE), "{} vs {}", got, quad);
    }

    /// The mass matrix `M_ij = int B^p_i B^p_j` against Gauss quadrature with `p + 1`
    /// points (exact for degree `2p`); it is symmetric and its rows sum to `1 / (p + 1)`.
    #[test]
    fn mass_matrix_matches_gauss(p in 0usize..=12) {
        let m = bernstein::mass_matrix(p);
        prop_assert_eq!(m.len(), (p + 1) * (p + 1));
        let rule = gauss_legendre(p + 1).unwrap().mapped((-1.0, 1.0), 0.0, 1.0);
        for i in 0..=p {
            let mut row = 0.0;
            for j in 0..=p {
                let quad = rule.integrate(|t| bernstein::basis(p, i, t) * bernstein::basis(p, j, t));
                let got = m[i * (p + 1) + j];
                prop_assert!((got - quad).abs() <= 16.0 * (p + 1) as f64 * EPS * got.abs().max(EPS), "M[{}][{}] = {} vs {}", i, j, got, quad);
                prop_assert_eq!(got, m[j * (p + 1) + i]);
                row += got;
            }
            prop_assert!((row - 1.0 / (p + 1) as f64).abs() <= 8.0 * (p + 1) as f64 * EPS);
        }
    }

    /// Elevation keeps the polynomial: values unchanged, degree `p + t`, and Bezier end
    /// coefficients kept exactly.
    #[test]
    fn elevation_keeps_the_polynomial(dim in 1usize..=3, p in 0usize..=7, t in 0usize..=4, raw in prop::collection::vec(-1.0f64..1.0, 24)) {
        let c = &raw[..(p + 1) * dim];
        let e = bernstein::elevate(c, dim, t);
        prop_assert_eq!(e.len(), (p + t + 1) * dim);
        prop_assert_eq!(&e[..dim], &c[..dim]);
        prop_assert!(dist(&e[(p + t) * dim..], &c[p * dim..]) <= 2.0 * EPS);
        for s in TS {
            let d = dist(&bernstein::de_casteljau(&e, dim, s), &bernstein::de_casteljau(c, dim, s));
            prop_assert!(d <= 16.0 * (p + t + 1) as f64 * EPS, "s = {}: {:e}", s, d);
        }
        if t == 0 {
            prop_assert!(dist(&e, c) <= EPS);
        }
    }

    /// `compose(S, r)` is `S(r(t))`, degree `p d`, for random degrees `p <= 5`, `d <= 4`
    /// and `r` with values in `[0, 1]`. Coefficients of the powers `r^j (1-r)^(p-j)` are
    /// convex combinations, so the error is `64 (p d + 1) eps` times the point scale.
    #[test]
    fn compose_matches_evaluation(dim in 1usize..=3, p in 1usize..=5, d in 1usize..=4,
                                  pts in prop::collection::vec(-1.0f64..1.0, 18), r in prop::collection::vec(0.0f64..=1.0, 5)) {
        let bezier = &pts[..(p + 1) * dim];
        let r = &r[..d + 1];
        let c = bernstein::compose(bezier, dim, r);
        prop_assert_eq!(c.len(), (p * d + 1) * dim);
        for t in TS {
            let s = bernstein::de_casteljau(r, 1, t)[0];
            let want = bernstein::de_casteljau(bezier, dim, s);
            let got = bernstein::de_casteljau(&c, dim, t);
            prop_assert!(dist(&got, &want) <= 64.0 * (p * d + 1) as f64 * EPS, "t = {}: {:?} vs {:?}", t, got, want);
        }
    }

    /// `product_2d` is the pointwise product of tensor forms.
    #[test]
    fn product_2d_is_pointwise(p1 in 0usize..=3, q1 in 0usize..=3, p2 in 0usize..=3, q2 in 0usize..=3,
                               raw in prop::collection::vec(-1.0f64..1.0, 32)) {
        let a = &raw[..(p1 + 1) * (q1 + 1)];
        let b = &raw[16..16 + (p2 + 1) * (q2 + 1)];
        let c = bernstein::product_2d(a, (p1, q1), b, (p2, q2));
        let deg = (p1 + p2, q1 + q2);
        prop_assert_eq!(c.len(), (deg.0 + 1) * (deg.1 + 1));
        for s in TS {
            for t in TS {
                let want = eval_2d(a, (p1, q1), s, t) * eval_2d(b, (p2, q2), s, t);
                let got = eval_2d(&c, deg, s, t);
                prop_assert!((got - want).abs() <= 32.0 * ((deg.0 + 1) * (deg.1 + 1)) as f64 * EPS, "({}, {}): {} vs {}", s, t, got, want);
            }
        }
    }

    /// `split_2d` at the middle: each quarter, on its own `[0, 1]^2`, is the form on that
    /// quarter: `ll(s, t) = c(s/2, t/2)`, `lh(s, t) = c(s/2, (1+t)/2)`, and so on.
    #[test]
    fn split_2d_matches_evaluation(p in 0usize..=5, q in 0usize..=5, raw in prop::collection::vec(-1.0f64..1.0, 36)) {
        let c = &raw[..(p + 1) * (q + 1)];
        let quarters = bernstein::split_2d(c, (p, q));
        let offsets = [(0.0, 0.0), (0.0, 0.5), (0.5, 0.0), (0.5, 0.5)];
        for (quarter, (su, sv)) in quarters.iter().zip(offsets) {
            prop_assert_eq!(quarter.len(), c.len());
            for s in TS {
                for t in TS {
                    let want = eval_2d(c, (p, q), su + 0.5 * s, sv + 0.5 * t);
                    let got = eval_2d(quarter, (p, q), s, t);
                    prop_assert!((got - want).abs() <= 32.0 * (p + q + 2) as f64 * EPS, "{} vs {}", got, want);
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(config(256))]

    /// `split(c, t)` gives the same polynomial on `[0, t]` and `[t, 1]`:
    /// `left(s) = c(t s)`, `right(s) = c(t + (1 - t) s)`; the two share the point `c(t)`.
    #[test]
    fn split_matches_evaluation(dim in 1usize..=3, p in 0usize..=7, at in 0.0f64..=1.0, raw in prop::collection::vec(-1.0f64..1.0, 24)) {
        let c = &raw[..(p + 1) * dim];
        let (left, right) = bernstein::split(c, dim, at);
        prop_assert_eq!(left.len(), c.len());
        prop_assert_eq!(right.len(), c.len());
        let tol = 32.0 * (p + 1) as f64 * EPS;
        prop_assert!(dist(&left[p * dim..], &right[..dim]) <= tol);
        prop_assert!(dist(&left[p * dim..], &bernstein::de_casteljau(c, dim, at)) <= tol);
        for s in TS {
            prop_assert!(dist(&bernstein::de_casteljau(&left, dim, s), &bernstein::de_casteljau(c, dim, at * s)) <= tol);
            prop_assert!(dist(&bernstein::de_casteljau(&right, dim, s), &bernstein::de_casteljau(c, dim, at + (1.0 - at) * s)) <= tol);
        }
    }

    /// `restrict(c, s0, s1)` is the polynomial on `[s0, s1]`: `r(s) = c(s0 + (s1 - s0) s)`.
    /// Two splits, each of condition ~1 on `[0, 1]`: `64 (p + 1) eps`.
    #[test]
    fn restrict_matches_evaluation(dim in 1usize..=3, p in 0usize..=7, a in 0.0f64..1.0, len in 0.01f64..=1.0, raw in prop::collection::vec(-1.0f64..1.0, 24)) {
        let c = &raw[..(p + 1) * dim];
        let (s0, s1) = (a * (1.0 - len), a * (1.0 - len) + len);
        let r = bernstein::restrict(c, dim, s0, s1.min(1.0));
        prop_assert_eq!(r.len(), c.len());
        for s in TS {
            let want = bernstein::de_casteljau(c, dim, s0 + (s1.min(1.0) - s0) * s);
            let got = bernstein::de_casteljau(&r, dim, s);
            prop_assert!(dist(&got, &want) <= 64.0 * (p + 1) as f64 * EPS, "[{}, {}] at {}: {:?} vs {:?}", s0, s1, s, got, want);
        }
        // The whole interval is the form itself.
        prop_assert_eq!(bernstein::restrict(c, dim, 0.0, 1.0), c.to_vec());
    }
}

/// Closed forms of the integral: `int B^p_j = 1 / (p + 1)`, `int t^k = 1 / (k + 1)` with
/// `t^k = sum_j C(j, k) / C(p, k) B^p_j`.
#[test]
fn integral_closed_forms() {
    for p in 0..=15usize {
        for j in 0..=p {
            let mut e = vec![0.0; p + 1];
            e[j] = 1.0;
            assert_eq!(bernstein::integral(&e), 1.0 / (p + 1) as f64);
        }
        for k in 0..=p {
            let c: Vec<f64> = (0..=p).map(|j| binomial(j, k) / binomial(p, k)).collect();
            // t^k has these coefficients: check at a point, then integrate.
            assert!(
                (bernstein::de_casteljau(&c, 1, 0.3)[0] - 0.3f64.powi(k as i32)).abs()
                    <= 16.0 * (p + 1) as f64 * EPS
            );
            let got = bernstein::integral(&c);
            assert!(
                (got - 1.0 / (k + 1) as f64).abs() <= 8.0 * (p + 1) as f64 * EPS,
                "p = {p}, k = {k}: {got}"
            );
        }
    }
}

/// `M` for p = 1 is `[[1/3, 1/6], [1/6, 1/3]]`.
#[test]
fn mass_matrix_linear() {
    let m = bernstein::mass_matrix(1);
    let want = [1.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0, 1.0 / 3.0];
    assert!(dist(&m, &want) <= 2.0 * EPS, "{m:?}");
}

/// Composition with the identity `r(t) = t` (coefficients `j / d`) gives `S` elevated to
/// degree `p d`; composition with a constant gives the constant point.
#[test]
fn compose_with_identity_and_constant() {
    let bezier = [0.0, 0.0, 1.0, 2.0, 3.0, -1.0, 4.0, 0.5];
    for d in 1..=3usize {
        let r: Vec<f64> = (0..=d).map(|j| j as f64 / d as f64).collect();
        let c = bernstein::compose(&bezier, 2, &r);
        let e = bernstein::elevate(&bezier, 2, 3 * d - 3);
        assert!(dist(&c, &e) <= 64.0 * EPS * 4.0, "d = {d}");
    }
    let c = bernstein::compose(&bezier, 2, &[0.25, 0.25, 0.25]);
    let point = bernstein::de_casteljau(&bezier, 2, 0.25);
    for k in 0..7 {
        assert!(dist(&c[2 * k..2 * k + 2], &point) <= 64.0 * EPS * 4.0);
    }
}

fn binomial(n: usize, k: usize) -> f64 {
    if k > n {
        return 0.0;
    }
    falling(n, k) / falling(k, k)
}
