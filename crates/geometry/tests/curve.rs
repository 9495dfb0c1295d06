//! `BSplineCurve`: construction errors, evaluation against the basis definition,
//! derivatives against finite differences, `map_control`.

mod common;

use common::*;
use proptest::prelude::*;
use splinessm_geometry::{BSplineCurve, GeometryError, KnotError, KnotVector};

fn quadratic_knots() -> KnotVector {
    KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]).unwrap()
}

#[test]
fn construction_errors_carry_the_offending_values() {
    let k = quadratic_knots();
    assert!(matches!(
        BSplineCurve::try_new(k.clone(), &[]),
        Err(GeometryError::Empty(_))
    ));
    assert!(matches!(
        BSplineCurve::try_new(k.clone(), &[vec![], vec![], vec![], vec![]]),
        Err(GeometryError::Empty(_))
    ));
    assert!(matches!(
        BSplineCurve::from_flat(k.clone(), 0, vec![]),
        Err(GeometryError::Empty(_))
    ));
    assert_eq!(
        BSplineCurve::try_new(
            k.clone(),
            &[vec![0.0, 0.0], vec![1.0, 0.0], vec![2.0], vec![3.0, 0.0]]
        ),
        Err(GeometryError::Ragged {
            index: 2,
            len: 1,
            expected: 2
        })
    );
    assert_eq!(
        BSplineCurve::try_new(
            k.clone(),
            &[
                vec![0.0, 0.0],
                vec![1.0, 0.0],
                vec![2.0, 1.0],
                vec![3.0, f64::INFINITY]
            ]
        ),
        Err(GeometryError::NotFinite {
            index: 3,
            coordinate: 1,
            value: f64::INFINITY
        })
    );
    match BSplineCurve::try_new(
        k.clone(),
        &[
            vec![0.0, 0.0],
            vec![f64::NAN, 0.0],
            vec![2.0, 1.0],
            vec![3.0, 0.0],
        ],
    ) {
        Err(GeometryError::NotFinite {
            index: 1,
            coordinate: 0,
            value,
        }) => assert!(value.is_nan()),
        other => panic!("expected NotFinite at point 1, got {other:?}"),
    }
    assert_eq!(
        BSplineCurve::try_new(k, &[vec![0.0], vec![1.0], vec![2.0]]),
        Err(GeometryError::Knots {
            direction: "",
            source: KnotError::CountMismatch {
                len: 7,
                n_control: 3,
                degree: 2,
                expected: 6
            }
        })
    );
}

#[test]
fn accessors() {
    let pts = vec![
        vec![0.0, 0.0, 1.0],
        vec![1.0, 2.0, 1.0],
        vec![2.0, 2.0, 0.0],
        vec![3.0, 0.0, -1.0],
    ];
    let c = BSplineCurve::try_new(quadratic_knots(), &pts).unwrap();
    assert_eq!((c.degree(), c.dim(), c.n_control()), (2, 3, 4));
    assert_eq!(c.control_points(), pts);
    assert_eq!(c.control_point(2), &[2.0, 2.0, 0.0]);
    assert_eq!(c.control_flat().len(), 12);
    // Clamped: the curve interpolates its end points (and clamps parameters outside).
    assert_eq!(c.point(0.0), pts[0]);
    assert_eq!(c.point(1.0), pts[3]);
    assert_eq!(c.point(-5.0), pts[0]);
    assert_eq!(c.point(5.0), pts[3]);
}

proptest! {
    #![proptest_config(config(128))]

    /// `S(u) = sum_i N_{i,p}(u) P_i` with `N` from the Cox-de Boor definition.
    #[test]
    fn point_is_the_basis_sum(c in curve(3, 1..=5)) {
        let k = c.knots();
        let scale = max_abs(c.control_flat());
        for u in samples(k) {
            let mut want = vec![0.0; 3];
            for i in 0..c.n_control() {
                let n = cox_de_boor(k.knots(), i, k.degree(), u);
                for (w, x) in want.iter_mut().zip(c.control_point(i)) {
                    *w += n * x;
                }
            }
            // Two sums of p + 1 convex weights times points: 16 (p + 1) eps * scale.
            let tol = 16.0 * (k.degree() + 1) as f64 * EPS * scale;
            let got = c.point(u);
            prop_assert!(dist(&got, &want) <= tol, "u = {}: {:?} vs {:?}", u, got, want);
            let mut into = vec![7.0; 3];
            c.point_into(u, &mut into);
            prop_assert_eq!(&into, &got);
        }
    }

    /// A clamped curve interpolates its end control points exactly (the basis at a knot
    /// is exact: one ratio is 0 and the other 1), so do derivatives' row 0.
    #[test]
    fn ends_are_interpolated_exactly(c in curve(3, 1..=6)) {
        let (a, b) = c.knots().domain();
        let n = c.n_control() - 1;
        prop_assert_eq!(c.point(a), c.control_point(0).to_vec());
        prop_assert_eq!(c.point(b), c.control_point(n).to_vec());
        prop_assert_eq!(&c.derivatives(a, 1)[0], &c.control_point(0).to_vec());
        prop_assert_eq!(&c.derivatives(b, 1)[0], &c.control_point(n).to_vec());
    }

    /// Row 0 of `derivatives` is the point; rows beyond `p` are zero.
    #[test]
    fn derivative_rows(c in curve(2, 1..=5)) {
        let p = c.degree();
        for u in samples(c.knots()) {
            let d = c.derivatives(u, p + 2);
            prop_assert_eq!(d.len(), p + 3);
            prop_assert!(dist(&d[0], &c.point(u)) <= 16.0 * (p + 1) as f64 * EPS * max_abs(c.control_flat()));
            prop_assert!(d[p + 1].iter().chain(&d[p + 2]).all(|&x| x == 0.0));
        }
    }

    /// Derivatives of orders 1..=p+1 against central differences of the order below, at
    /// points inside spans, in 2-D and 3-D.
    ///
    /// Tolerance (`central_difference_tolerance`): with `f = S^(k-1)`, truncation is
    /// `h^2/6 max|S^(k+2)|`, bounded by the derivative control net of order `k + 2`; the
    /// evaluation error of `f` is at most `16 (p + 1) eps` times the sum of the terms'
    /// sizes, `(p + 1) B_{k-1} scale` (`basis_derivative_bound`). The step is `1e-4` of the
    /// span, inside it.
    #[test]
    fn derivatives_match_finite_differences(c2 in curve(2, 1..=5), c3 in curve(3, 1..=5)) {
        for c in [c2, c3] {
            let p = c.degree();
            let delta = min_span(c.knots());
            let scale = max_abs(c.control_flat());
            for (u, (a, b)) in interior_samples(c.knots()) {
                let h = 1e-4 * (b - a);
                let at = c.derivatives(u, p + 1);
                let plus = c.derivatives(u + h, p + 1);
                let minus = c.derivatives(u - h, p + 1);
                for k in 1..=p + 1 {
                    let m3 = derivative_bound(&c, k + 2);
                    let round = 16.0 * ((p + 1) * (p + 1)) as f64 * EPS * basis_derivative_bound(p, k - 1, delta) * scale;
                    let tol = central_difference_tolerance(h, m3, round);
                    let fd: Vec<f64> = plus[k - 1].iter().zip(&minus[k - 1]).map(|(x, y)| (x - y) / (2.0 * h)).collect();
                    let err = dist(&fd, &at[k]);
                    prop_assert!(err <= tol, "order {} at u = {}: {:?} vs difference {:?} (error {:e} > tol {:e})", k, u, at[k], fd, err, tol);
                }
            }
        }
    }

    /// Derivatives are bounded by the derivative control nets (convex hull of the
    /// hodograph), a check that is independent of finite differences. The bound is exact
    /// at the ends, where `S'(a) = p / (u_{p+1} - u_1) (P_1 - P_0)`.
    #[test]
    fn end_derivatives_are_control_differences(c in curve(2, 1..=5)) {
        let p = c.degree();
        let k = c.knots().knots();
        let (a, b) = c.knots().domain();
        let n = c.n_control() - 1;
        let scale = max_abs(c.control_flat());
        let d0 = &c.derivatives(a, 1)[1];
        let d1 = &c.derivatives(b, 1)[1];
        let f0 = p as f64 / (k[p + 1] - k[1]);
        let f1 = p as f64 / (k[n + p] - k[n]);
        let want0: Vec<f64> = c.control_point(1).iter().zip(c.control_point(0)).map(|(x, y)| f0 * (x - y)).collect();
        let want1: Vec<f64> = c.control_point(n).iter().zip(c.control_point(n - 1)).map(|(x, y)| f1 * (x - y)).collect();
        let tol = 32.0 * (p + 1) as f64 * EPS * scale * f0.max(f1);
        prop_assert!(dist(d0, &want0) <= tol, "{:?} vs {:?}", d0, want0);
        prop_assert!(dist(d1, &want1) <= tol, "{:?} vs {:?}", d1, want1);
        for u in samples(c.knots()) {
            let d = c.derivatives(u, p);
            for (order, row) in d.iter().enumerate() {
                let bound = derivative_bound(&c, order);
                prop_assert!(max_abs(row) <= bound * (1.0 + 1e-12) + 1e-300, "order {}: {:?} above {}", order, row, bound);
            }
        }
    }

    /// `map_control` applies an affine map to the control points, and so to the curve
    /// (affine invariance), and may change the dimension.
    #[test]
    fn map_control_is_affine_invariant(c in curve(2, 1..=4)) {
        let f = |x: &[f64], y: &mut [f64]| {
            y[0] = 2.0 * x[0] - x[1] + 1.0;
            y[1] = 0.5 * x[1];
            y[2] = x[0] + x[1];
        };
        let m = c.map_control(3, f).unwrap();
        prop_assert_eq!((m.dim(), m.n_control()), (3, c.n_control()));
        let scale = max_abs(c.control_flat()).max(1.0);
        for u in samples(c.knots()) {
            let mut want = vec![0.0; 3];
            f(&c.point(u), &mut want);
            prop_assert!(dist(&m.point(u), &want) <= 64.0 * EPS * scale * (c.degree() + 1) as f64);
        }
    }
}

#[test]
fn map_control_refuses_non_finite_results() {
    let c = BSplineCurve::try_new(
        quadratic_knots(),
        &[vec![0.0], vec![1.0], vec![2.0], vec![3.0]],
    )
    .unwrap();
    let r = c.map_control(1, |x, y| y[0] = 1.0 / (x[0] - 2.0));
    assert_eq!(
        r,
        Err(GeometryError::NotFinite {
            index: 2,
            coordinate: 0,
            value: f64::INFINITY
        })
    );
}

#[test]
fn flat_control_must_be_whole_points() {
    assert_eq!(
        BSplineCurve::from_flat(quadratic_knots(), 2, vec![0.0; 9]),
        Err(GeometryError::Ragged {
            index: 4,
            len: 1,
            expected: 2
        })
    );
}

/// A NaN parameter is not a panic: it gives NaN points and derivatives.
#[test]
fn nan_parameter_gives_nan() {
    let c = BSplineCurve::try_new(
        quadratic_knots(),
        &[
            vec![0.0, 0.0],
            vec![1.0, 2.0],
            vec![2.0, 2.0],
            vec![3.0, 0.0],
        ],
    )
    .unwrap();
    assert_eq!(c.knots().find_span(f64::NAN), 2);
    assert!(c.point(f64::NAN).iter().all(|x| x.is_nan()));
    assert!(c
        .derivatives(f64::NAN, 2)
        .iter()
        .flatten()
        .all(|x| x.is_nan()));
    assert!(c.knots().basis(f64::NAN).1.iter().all(|x| x.is_nan()));
}
