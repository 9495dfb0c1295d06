//! Degree elevation of curves (`elevate`): the geometry is unchanged, the degree grows by
//! `t`, and every knot's multiplicity grows by exactly `t`.

mod common;

use common::*;
use proptest::prelude::*;
use splinessm_geometry::{bernstein, BSplineCurve, KnotVector};

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn elevation_keeps_the_curve(c2 in curve(2, 1..=5), c3 in curve(3, 1..=5), t in 1usize..=3) {
        for c in [c2, c3] {
            let e = c.elevate(t);
            let (k, ke) = (c.knots(), e.knots());
            prop_assert_eq!(e.degree(), c.degree() + t);
            prop_assert_eq!(e.dim(), c.dim());
            // Same breakpoints, each with multiplicity + t (ends: p + 1 + t).
            prop_assert_eq!(ke.breakpoints(), k.breakpoints());
            for x in k.breakpoints() {
                prop_assert_eq!(ke.multiplicity(x), k.multiplicity(x) + t, "knot {}", x);
            }
            // One more control point per span per degree.
            let spans = k.breakpoints().len() - 1;
            prop_assert_eq!(e.n_control(), c.n_control() + t * spans);
            let scale = max_abs(c.control_flat());
            for u in samples(k) {
                let d = dist(&c.point(u), &e.point(u));
                prop_assert!(d <= SAME_GEOMETRY * scale, "t = {}, u = {}: moved by {:e} (scale {:e})", t, u, d, scale);
            }
        }
    }

    /// Elevating by `s` then by `t` gives the curve elevated by `s + t`.
    #[test]
    fn elevation_composes(c in curve(2, 1..=4), s in 1usize..=2, t in 1usize..=2) {
        let a = c.elevate(s).elevate(t);
        let b = c.elevate(s + t);
        prop_assert_eq!(a.knots(), b.knots());
        let scale = max_abs(c.control_flat());
        prop_assert!(dist(a.control_flat(), b.control_flat()) <= SAME_GEOMETRY * scale);
    }

    /// On one Bezier span, B-spline degree elevation is Bernstein degree elevation.
    #[test]
    fn bezier_elevation_matches_bernstein(p in 1usize..=6, t in 1usize..=3, pts in prop::collection::vec(-1.0f64..1.0, 14)) {
        let k = KnotVector::try_new(p, [vec![0.0; p + 1], vec![1.0; p + 1]].concat()).unwrap();
        let control = pts[..2 * (p + 1)].to_vec();
        let c = BSplineCurve::from_flat(k, 2, control.clone()).unwrap();
        let e = c.elevate(t);
        let want = bernstein::elevate(&control, 2, t);
        prop_assert!(dist(e.control_flat(), &want) <= 16.0 * (p + t) as f64 * EPS);
    }

    /// Elevating by zero is the identity.
    #[test]
    fn elevation_by_zero(c in curve(3, 1..=5)) {
        prop_assert_eq!(&c.elevate(0), &c);
    }
}

/// A line elevated to a quadratic: `P = (0,0), (2,2)` on `[0,0,1,1]` becomes
/// `(0,0), (1,1), (2,2)` on `[0,0,0,1,1,1]`; with an interior knot the new knot vector is
/// `[0,0,0,0.5,0.5,1,1,1]` and the new control points lie on the polyline.
#[test]
fn line_elevation_by_hand() {
    let k = KnotVector::try_new(1, vec![0.0, 0.0, 1.0, 1.0]).unwrap();
    let c = BSplineCurve::try_new(k, &[vec![0.0, 0.0], vec![2.0, 2.0]]).unwrap();
    let e = c.elevate(1);
    assert_eq!(e.knots().knots(), &[0.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
    assert_eq!(
        e.control_points(),
        vec![vec![0.0, 0.0], vec![1.0, 1.0], vec![2.0, 2.0]]
    );

    let k = KnotVector::try_new(1, vec![0.0, 0.0, 0.5, 1.0, 1.0]).unwrap();
    let c = BSplineCurve::try_new(k, &[vec![0.0, 0.0], vec![1.0, 2.0], vec![2.0, 0.0]]).unwrap();
    let e = c.elevate(1);
    assert_eq!(e.knots().knots(), &[0.0, 0.0, 0.0, 0.5, 0.5, 1.0, 1.0, 1.0]);
    let want = [[0.0, 0.0], [0.5, 1.0], [1.0, 2.0], [1.5, 1.0], [2.0, 0.0]];
    assert_eq!(e.n_control(), 5);
    for (i, w) in want.iter().enumerate() {
        assert!(
            dist(e.control_point(i), w) <= 4.0 * EPS,
            "{:?}",
            e.control_points()
        );
    }
}
