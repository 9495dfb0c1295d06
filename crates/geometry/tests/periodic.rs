//! Closed (periodic) curves against an independent road: the naive Cox-de Boor recursion on
//! the periodically extended knots, `C(u) = sum_j P_{j mod n} N_j(u)`, with the derivative
//! recursion `N'_{j,p} = p / (t_{j+p} - t_j) N_{j,p-1} - p / (t_{j+p+1} - t_{j+1}) N_{j+1,p-1}`
//! (no knot insertion, no open form).

use splinessm_geometry::{ClosedCurve, ClosedReparam, PeriodicError, PeriodicKnots};

/// The `order`-th derivative of the degree-`p` B-spline starting at extended knot `j`.
fn naive(k: &PeriodicKnots, j: isize, p: usize, order: usize, u: f64) -> f64 {
    let t = |i: isize| k.extended(i);
    if order > 0 {
        if p == 0 {
            return 0.0;
        }
        let pf = p as f64;
        let a = t(j + p as isize) - t(j);
        let b = t(j + p as isize + 1) - t(j + 1);
        let left = if a > 0.0 {
            pf / a * naive(k, j, p - 1, order - 1, u)
        } else {
            0.0
        };
        let right = if b > 0.0 {
            pf / b * naive(k, j + 1, p - 1, order - 1, u)
        } else {
            0.0
        };
        return left - right;
    }
    if p == 0 {
        return if t(j) <= u && u < t(j + 1) { 1.0 } else { 0.0 };
    }
    let pi = p as isize;
    let a = t(j + pi) - t(j);
    let b = t(j + pi + 1) - t(j + 1);
    let left = if a > 0.0 {
        (u - t(j)) / a * naive(k, j, p - 1, 0, u)
    } else {
        0.0
    };
    let right = if b > 0.0 {
        (t(j + pi + 1) - u) / b * naive(k, j + 1, p - 1, 0, u)
    } else {
        0.0
    };
    left + right
}

/// `C^(order)(u)` by the naive sum over every basis function that can be nonzero at `u`.
fn naive_curve(c: &ClosedCurve, u: f64, order: usize) -> Vec<f64> {
    let k = c.knots();
    let (n, p, dim) = (c.n_control() as isize, c.degree(), c.dim());
    let pts = c.control_points();
    let mut out = vec![0.0; dim];
    // u in [0, 1): the functions starting at t_{-p-1} .. t_{n}.
    for j in (-(p as isize) - n)..(2 * n) {
        let b = naive(k, j, p, order, u);
        if b != 0.0 {
            let pj = &pts[j.rem_euclid(n) as usize];
            for d in 0..dim {
                out[d] += b * pj[d];
            }
        }
    }
    out
}

/// A seeded pseudo-random stream (xorshift), for reproducible control points.
struct Stream(u64);
impl Stream {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

fn cases() -> Vec<ClosedCurve> {
    let mut s = Stream(0x9e37_79b9_7f4a_7c15);
    let knot_sets: Vec<(usize, Vec<f64>)> = vec![
        (1, vec![0.0, 0.3, 0.5, 1.0]),
        (2, vec![0.0, 0.25, 0.5, 0.75, 1.0]),
        (3, vec![0.0, 0.1, 0.35, 0.35, 0.6, 0.8, 1.0]),
        (3, vec![0.0, 0.25, 0.5, 0.75, 1.0]),
        (4, vec![0.0, 0.2, 0.3, 0.55, 0.7, 0.9, 1.0]),
        (2, vec![0.0, 0.4, 0.6, 1.0]),
    ];
    knot_sets
        .into_iter()
        .map(|(p, t)| {
            let k = PeriodicKnots::try_new(p, t).unwrap();
            let pts: Vec<Vec<f64>> = (0..k.n_basis())
                .map(|_| vec![s.next(), s.next(), s.next()])
                .collect();
            ClosedCurve::try_new(k, &pts).unwrap()
        })
        .collect()
}

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| (x - y).abs() <= tol * (1.0 + y.abs()))
}

#[test]
fn evaluation_and_derivatives_match_the_naive_sum() {
    for c in cases() {
        for i in 0..97 {
            let u = (i as f64 + 0.123) / 97.0;
            let d = c.derivatives(u, c.degree() + 1);
            for (order, row) in d.iter().enumerate() {
                let want = naive_curve(&c, u, order);
                assert!(
                    close(row, &want, 1e-10),
                    "p {} order {order} u {u}: {row:?} vs {want:?}",
                    c.degree()
                );
            }
            // Periodic in u.
            assert!(close(&c.point(u + 2.0), &c.point(u), 1e-13));
            assert!(close(&c.point(u - 1.0), &c.point(u), 1e-13));
        }
    }
}

#[test]
fn continuity_at_the_seam_is_p_minus_one() {
    for c in cases() {
        let p = c.degree();
        let right = c.derivatives(0.0, p);
        let left = c.derivatives(1.0, p);
        for order in 0..p {
            assert!(
                close(&right[order], &left[order], 1e-10),
                "p {p} order {order}"
            );
        }
    }
}

#[test]
fn knot_insertion_keeps_the_curve() {
    for c in cases() {
        let p = c.degree();
        let fine = c.refine(&[0.05, 0.55, 0.97]).unwrap();
        assert_eq!(fine.n_control(), c.n_control() + 3);
        let twice = c.insert_knot(0.61, p.min(2)).unwrap();
        for i in 0..50 {
            let u = i as f64 / 50.0 + 0.003;
            assert!(close(&fine.point(u), &c.point(u), 1e-13));
            assert!(close(&twice.point(u), &c.point(u), 1e-13));
            assert!(close(
                &fine.derivatives(u, 1)[1],
                &c.derivatives(u, 1)[1],
                1e-11
            ));
        }
    }
    let c = &cases()[2];
    // 0.35 has multiplicity 2 of degree 3: one more is fine, two more are not.
    assert!(c.insert_knot(0.35, 1).is_ok());
    assert!(matches!(
        c.insert_knot(0.35, 2),
        Err(PeriodicError::TooManyInsertions { .. })
    ));
    assert_eq!(
        c.refine(&[0.0]).unwrap_err(),
        PeriodicError::OutsidePeriod(0.0)
    );
    assert_eq!(
        c.refine(&[1.2]).unwrap_err(),
        PeriodicError::OutsidePeriod(1.2)
    );
}

#[test]
fn the_open_form_and_its_bezier_pieces_are_the_curve() {
    for c in cases() {
        let open = c.to_open();
        assert_eq!(open.n_control(), c.n_control() + c.degree());
        let first = open.control_point(0).to_vec();
        let last = open.control_point(open.n_control() - 1).to_vec();
        assert!(close(&first, &last, 1e-13));
        let pieces = c.bezier_pieces();
        assert_eq!(pieces.len(), c.knots().breakpoints().len() - 1);
        for piece in &pieces {
            let u = 0.3 * piece.start + 0.7 * piece.end;
            assert!(close(&piece.point(u), &naive_curve(&c, u, 0), 1e-12));
        }
        // Back from the open form: the same control points.
        let back = ClosedCurve::from_open(c.knots().clone(), open).unwrap();
        assert!(close(back.control_flat(), c.control_flat(), 1e-10));
    }
}

#[test]
fn bad_knots_and_counts_are_refused() {
    let e = |p, t: Vec<f64>| PeriodicKnots::try_new(p, t).unwrap_err();
    assert_eq!(e(0, vec![0.0, 1.0]), PeriodicError::ZeroDegree);
    assert_eq!(e(2, vec![0.0]), PeriodicError::TooFew { len: 1 });
    assert_eq!(
        e(2, vec![0.1, 0.5, 1.0]),
        PeriodicError::NotUnitPeriod {
            start: 0.1,
            end: 1.0
        }
    );
    assert_eq!(
        e(2, vec![0.0, 0.6, 0.4, 1.0]),
        PeriodicError::Decreasing {
            index: 2,
            previous: 0.6,
            value: 0.4
        }
    );
    assert_eq!(e(2, vec![0.0, 0.0, 0.5, 1.0]), PeriodicError::RepeatedStart);
    assert_eq!(e(2, vec![0.0, 0.5, 1.0, 1.0]), PeriodicError::RepeatedStart);
    assert!(matches!(
        e(2, vec![0.0, 0.5, f64::NAN, 1.0]),
        PeriodicError::NotFinite { index: 2, .. }
    ));
    assert_eq!(
        e(1, vec![0.0, 0.5, 0.5, 1.0]),
        PeriodicError::Multiplicity {
            value: 0.5,
            multiplicity: 2,
            max: 1
        }
    );
    let k = PeriodicKnots::try_new(3, vec![0.0, 0.5, 1.0]).unwrap();
    let two = [vec![0.0, 0.0], vec![1.0, 0.0]];
    assert_eq!(
        ClosedCurve::try_new(k, &two).unwrap_err(),
        PeriodicError::TooFewControl {
            n_control: 2,
            degree: 3
        }
    );
    let k = PeriodicKnots::uniform(2, 4).unwrap();
    let five: Vec<Vec<f64>> = (0..5).map(|i| vec![i as f64, 1.0]).collect();
    assert!(matches!(
        ClosedCurve::try_new(k.clone(), &five),
        Err(PeriodicError::CountMismatch { n_control: 5, .. })
    ));
    let nan = [
        vec![0.0, 0.0],
        vec![1.0, f64::INFINITY],
        vec![1.0, 1.0],
        vec![0.0, 1.0],
    ];
    assert!(matches!(
        ClosedCurve::try_new(k, &nan),
        Err(PeriodicError::Geometry(_))
    ));
}

#[test]
fn a_reparam_is_a_shifted_increasing_map_of_the_circle() {
    let k = PeriodicKnots::try_new(3, vec![0.0, 0.2, 0.45, 0.7, 0.85, 1.0]).unwrap();
    let c = vec![0.02, -0.03, 0.04, 0.01, -0.02];
    let r = ClosedReparam::try_new(k.clone(), c, 0.37).unwrap();
    assert!((r.eval(0.0) - 0.37 - r.periodic_part().point(0.0)[0]).abs() < 1e-15);
    for i in 0..=200 {
        let u = i as f64 / 200.0;
        let (x, dx) = r.eval_with_derivative(u);
        assert!(dx > 0.0);
        assert!((r.eval(u + 1.0) - x - 1.0).abs() < 1e-13);
        // R' against a central difference.
        let h = 1e-6;
        let fd = (r.eval(u + h) - r.eval(u - h)) / (2.0 * h);
        assert!((fd - dx).abs() < 1e-6);
        // The inverse modulo 1.
        let back = r.inverse(x.rem_euclid(1.0));
        let d = (back - u).rem_euclid(1.0);
        assert!(d.min(1.0 - d) < 1e-12, "u {u} back {back}");
    }
    // The Bezier pieces of R are R.
    for (a, b, coeffs) in r.bezier_pieces() {
        let u = 0.4 * a + 0.6 * b;
        let t = (u - a) / (b - a);
        let v = splinessm_geometry::bernstein::de_casteljau(&coeffs, 1, t)[0];
        assert!((v - r.eval(u)).abs() < 1e-13);
    }
    // Shift not finite; R' negative somewhere; coefficient not finite.
    assert_eq!(
        ClosedReparam::try_new(k.clone(), vec![0.0; 5], f64::NAN)
            .unwrap_err()
            .to_string(),
        "the shift is not a finite number (NaN)"
    );
    let err = ClosedReparam::try_new(k.clone(), vec![0.0, 0.3, -0.3, 0.0, 0.0], 0.0).unwrap_err();
    assert!(matches!(err, PeriodicError::NotMonotone { value, .. } if value < 0.0));
    assert!(matches!(
        ClosedReparam::try_new(k, vec![0.0, f64::NAN, 0.0, 0.0, 0.0], 0.0),
        Err(PeriodicError::NotFiniteCoefficient { index: 1, .. })
    ));
}

/// Periodic knots of degree `p` from breakpoints in `(0, 1)` and multiplicities (each
/// clamped to `1..=p`), with enough intervals for `p + 1` control points.
fn random_knots(p: usize, breaks: &[(f64, usize)]) -> PeriodicKnots {
    let mut interior: Vec<(f64, usize)> = breaks
        .iter()
        .map(|&(x, m)| ((x * 1e6).round() / 1e6, m.clamp(1, p)))
        .filter(|&(x, _)| x > 0.0 && x < 1.0)
        .collect();
    interior.sort_by(|a, b| a.0.total_cmp(&b.0));
    interior.dedup_by(|a, b| a.0 == b.0);
    let mut t = vec![0.0];
    for &(x, m) in &interior {
        t.extend(std::iter::repeat_n(x, m));
    }
    // Pad with simple knots near 1 until there are p + 1 intervals.
    let mut extra = 1;
    while t.len() < p + 2 {
        let top = *t.last().unwrap();
        t.push(top + (1.0 - top) * 0.5_f64.powi(extra).min(0.5));
        extra += 1;
    }
    t.push(1.0);
    PeriodicKnots::try_new(p, t).unwrap()
}

proptest::proptest! {
    #[test]
    fn the_periodic_basis_sums_to_one_and_gives_the_curve(
        p in 1usize..=5,
        breaks in proptest::collection::vec((0.0f64..1.0, 1usize..=5), 0..9),
        seed in 1u64..u64::MAX,
        us in proptest::collection::vec(-2.0f64..3.0, 1..40),
    ) {
        let knots = random_knots(p, &breaks);
        let n = knots.n_basis();
        let mut s = Stream(seed);
        let pts: Vec<Vec<f64>> = (0..n).map(|_| vec![s.next(), s.next()]).collect();
        let curve = ClosedCurve::try_new(knots.clone(), &pts).unwrap();
        // Random parameters, every knot, and the seam from both sides.
        let mut at: Vec<f64> = us;
        at.extend_from_slice(knots.knots());
        at.extend([0.0, 1.0, -1e-17, 1.0 - 1e-16, 5.0]);
        for &u in &at {
            let (k, values) = knots.basis(u);
            proptest::prop_assert!(k < n);
            proptest::prop_assert_eq!(values.len(), p + 1);
            let sum: f64 = values.iter().sum();
            proptest::prop_assert!((sum - 1.0).abs() < 1e-13, "u {}: sum {}", u, sum);
            proptest::prop_assert!(values.iter().all(|&v| v >= -1e-15));
            let mut point = [0.0; 2];
            for (r, v) in values.iter().enumerate() {
                let j = (k as isize - p as isize + r as isize).rem_euclid(n as isize) as usize;
                point[0] += v * pts[j][0];
                point[1] += v * pts[j][1];
            }
            let want = curve.point(u);
            proptest::prop_assert!(
                close(&point, &want, 1e-13),
                "p {} u {} knots {:?}: {:?} vs {:?}", p, u, knots.knots(), point, want
            );
        }
    }
}

#[test]
fn the_periodic_basis_skips_empty_spans_and_handles_nan() {
    let k = PeriodicKnots::try_new(3, vec![0.0, 0.2, 0.5, 0.5, 0.5, 0.8, 1.0]).unwrap();
    // At the triple knot 0.5 the span is the last one starting there (t_4 = 0.5 < t_5).
    let (span, values) = k.basis(0.5);
    assert_eq!(span, 4);
    assert!((values[0] - 1.0).abs() < 1e-15, "{values:?}");
    assert_eq!(k.basis(0.0).0, 0);
    assert_eq!(k.basis(0.999).0, 5);
    let (span, values) = k.basis(f64::NAN);
    assert_eq!(span, 0);
    assert!(values.iter().all(|v| v.is_nan()));
}
