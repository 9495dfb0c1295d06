//! Knot insertion and knot refinement of curves (`insert_knot`, `refine`): the curve is
//! unchanged, the knot vector gains exactly the inserted values, and insertions that would
//! leave the domain or break continuity are refused.

mod common;

use common::*;
use proptest::prelude::*;
use splinessm_geometry::{BSplineCurve, GeometryError, KnotVector};

/// Every sample point of `a` (and every knot of `b`) is traced by `b` too, to
/// `SAME_GEOMETRY` times the control point scale.
fn assert_same_curve(a: &BSplineCurve, b: &BSplineCurve) -> Result<(), TestCaseError> {
    let scale = max_abs(a.control_flat());
    prop_assert_eq!(a.knots().domain(), b.knots().domain());
    for u in samples(a.knots())
        .into_iter()
        .chain(b.knots().breakpoints())
    {
        let d = dist(&a.point(u), &b.point(u));
        prop_assert!(
            d <= SAME_GEOMETRY * scale,
            "u = {}: moved by {:e} (scale {:e})",
            u,
            d,
            scale
        );
    }
    Ok(())
}

/// The knots of `fine` are those of `coarse` plus `added`, as a multiset.
fn assert_knots_added(
    coarse: &KnotVector,
    fine: &KnotVector,
    added: &[f64],
) -> Result<(), TestCaseError> {
    let mut want: Vec<f64> = coarse.knots().iter().chain(added).copied().collect();
    want.sort_by(f64::total_cmp);
    prop_assert_eq!(fine.knots(), &want[..]);
    prop_assert_eq!(fine.degree(), coarse.degree());
    Ok(())
}

/// Parameters strictly inside the domain at the given fractions.
fn inside(k: &KnotVector, fractions: &[f64]) -> Vec<f64> {
    let (a, b) = k.domain();
    fractions
        .iter()
        .map(|f| a + f * (b - a))
        .filter(|&u| u > a && u < b)
        .collect()
}

proptest! {
    #![proptest_config(config(256))]

    /// Inserting one new value up to `p` times leaves every point in place.
    #[test]
    fn insertion_keeps_the_curve(c in curve(2, 1..=5), f in 0.001f64..0.999, times in 1usize..=5) {
        let p = c.degree();
        let times = times.min(p);
        let Some(&u) = inside(c.knots(), &[f]).first() else { return Ok(()) };
        let m = c.knots().multiplicity(u);
        prop_assume!(m + times <= p);
        let fine = c.insert_knot(u, times).unwrap();
        prop_assert_eq!(fine.n_control(), c.n_control() + times);
        prop_assert_eq!(fine.knots().multiplicity(u), m + times);
        assert_knots_added(c.knots(), fine.knots(), &vec![u; times])?;
        assert_same_curve(&c, &fine)?;
    }

    /// Inserting an existing interior knot raises its multiplicity (up to p).
    #[test]
    fn insertion_at_an_existing_knot(c in curve(3, 1..=5), pick in 0usize..100) {
        let b = c.knots().breakpoints();
        prop_assume!(b.len() > 2);
        let u = b[1 + pick % (b.len() - 2)];
        let p = c.degree();
        let m = c.knots().multiplicity(u);
        if m < p {
            let fine = c.insert_knot(u, p - m).unwrap();
            prop_assert_eq!(fine.knots().multiplicity(u), p);
            assert_same_curve(&c, &fine)?;
            // At multiplicity p the curve passes through a control point at u.
            let idx = fine.knots().knots().iter().position(|&x| x == u).unwrap() - 1;
            let scale = max_abs(c.control_flat());
            prop_assert!(dist(fine.control_point(idx), &c.point(u)) <= SAME_GEOMETRY * scale);
        }
        prop_assert_eq!(
            c.insert_knot(u, p - m + 1),
            Err(GeometryError::TooManyInsertions { value: u, times: p - m + 1, max: p })
        );
    }

    /// Refinement with many values at once (unsorted, repeated, at existing knots) equals
    /// the same curve, and the knot vector gains exactly those values.
    #[test]
    fn refinement_keeps_the_curve(c in curve(3, 1..=5), fs in prop::collection::vec(0.001f64..0.999, 0..12), dup in 0usize..3) {
        let p = c.degree();
        let mut x = inside(c.knots(), &fs);
        // Repeat some values (as long as the multiplicities allow it).
        let extra: Vec<f64> = x.iter().take(dup).copied().collect();
        x.extend(extra);
        // Insert each existing interior knot once more where allowed.
        let b = c.knots().breakpoints();
        x.extend(b[1..b.len() - 1].iter().filter(|&&v| c.knots().multiplicity(v) < p));
        let ok = x.iter().all(|v| c.knots().multiplicity(*v) + x.iter().filter(|w| *w == v).count() <= p);
        prop_assume!(ok);
        let fine = c.refine(&x).unwrap();
        prop_assert_eq!(fine.n_control(), c.n_control() + x.len());
        assert_knots_added(c.knots(), fine.knots(), &x)?;
        assert_same_curve(&c, &fine)?;
    }

    /// Refining with everything at once equals inserting one value after another.
    #[test]
    fn refinement_equals_repeated_insertion(c in curve(2, 1..=5), fs in prop::collection::vec(0.001f64..0.999, 1..6)) {
        let x = inside(c.knots(), &fs);
        let ok = x.iter().all(|v| c.knots().multiplicity(*v) + x.iter().filter(|w| *w == v).count() <= c.degree());
        prop_assume!(ok && !x.is_empty());
        let all = c.refine(&x).unwrap();
        let mut one = c.clone();
        for &u in &x {
            one = one.insert_knot(u, 1).unwrap();
        }
        prop_assert_eq!(all.knots(), one.knots());
        let scale = max_abs(c.control_flat());
        let d = dist(all.control_flat(), one.control_flat());
        prop_assert!(d <= SAME_GEOMETRY * scale, "control points differ by {:e}", d);
    }

    /// Values on or outside the domain boundary are refused with the value and the domain;
    /// so are NaNs; nothing is inserted silently.
    #[test]
    fn insertion_outside_the_domain_is_refused(c in curve(2, 1..=4), out in 0.0f64..2.0) {
        let (a, b) = c.knots().domain();
        for v in [a, b, a - out - 1e-3, b + out + 1e-3] {
            prop_assert_eq!(c.insert_knot(v, 1), Err(GeometryError::OutsideDomain { value: v, start: a, end: b }));
            let mid = 0.5 * (a + b);
            prop_assert_eq!(c.refine(&[mid, v]), Err(GeometryError::OutsideDomain { value: v, start: a, end: b }));
        }
        match c.insert_knot(f64::NAN, 1) {
            Err(GeometryError::OutsideDomain { value, start, end }) => prop_assert!(value.is_nan() && start == a && end == b),
            other => prop_assert!(false, "NaN insertion gave {:?}", other),
        }
    }

    /// Zero insertions return the curve unchanged.
    #[test]
    fn nothing_to_insert(c in curve(2, 1..=4)) {
        let (a, b) = c.knots().domain();
        prop_assert_eq!(&c.insert_knot(0.5 * (a + b), 0).unwrap(), &c);
        prop_assert_eq!(&c.refine(&[]).unwrap(), &c);
    }
}

/// A hand-computed insertion (The NURBS Book, Ex. 5.1 style): quadratic on
/// `[0,0,0,1,1,1]` (a Bezier curve) with `P = (0,0), (1,2), (2,0)`; inserting `u = 1/2`
/// gives the de Casteljau midpoints `(0,0), (0.5,1), (1.5,1), (2,0)`.
#[test]
fn bezier_insertion_is_de_casteljau() {
    let k = KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0]).unwrap();
    let c = BSplineCurve::try_new(k, &[vec![0.0, 0.0], vec![1.0, 2.0], vec![2.0, 0.0]]).unwrap();
    let fine = c.insert_knot(0.5, 1).unwrap();
    assert_eq!(fine.knots().knots(), &[0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]);
    assert_eq!(
        fine.control_points(),
        vec![
            vec![0.0, 0.0],
            vec![0.5, 1.0],
            vec![1.5, 1.0],
            vec![2.0, 0.0]
        ]
    );
}

/// A cubic with a knot in a span whose neighbouring knots are unequal: the denominators
/// `u_{i+p} - u_i` of Boehm's insertion differ for each new point, unlike on Bezier knots.
/// On `[0,0,0,0,1,2,3,4,4,4,4]` with `P_i = (i, i^2)`, inserting `u = 2.5` (span 5) changes
/// `Q_i = alpha_i P_i + (1 - alpha_i) P_{i-1}` for `i = 3, 4, 5`, with
/// `alpha_i = (u - u_i) / (u_{i+3} - u_i)`: `2.5/3`, `1.5/3`, `0.5/2`.
#[test]
fn cubic_insertion_by_hand() {
    let k = KnotVector::try_new(
        3,
        vec![0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0, 4.0, 4.0, 4.0],
    )
    .unwrap();
    let pts: Vec<Vec<f64>> = (0..7).map(|i| vec![i as f64, (i * i) as f64]).collect();
    let c = BSplineCurve::try_new(k, &pts).unwrap();
    let fine = c.insert_knot(2.5, 1).unwrap();
    let mix = |a: f64, i: usize| -> Vec<f64> {
        (0..2)
            .map(|d| a * pts[i][d] + (1.0 - a) * pts[i - 1][d])
            .collect()
    };
    let want = vec![
        pts[0].clone(),
        pts[1].clone(),
        pts[2].clone(),
        mix(2.5 / 3.0, 3),
        mix(1.5 / 3.0, 4),
        mix(0.5 / 2.0, 5),
        pts[5].clone(),
        pts[6].clone(),
    ];
    let got = fine.control_points();
    for (g, w) in got.iter().zip(&want) {
        assert!(dist(g, w) <= 8.0 * EPS * 36.0, "{got:?} vs {want:?}");
    }
    assert_eq!(got.len(), want.len());
}
