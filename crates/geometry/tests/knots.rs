//! `KnotVector`: validation (every error variant with the offending values), the uniform
//! constructor, accessors, and `to_unit_domain`.

mod common;

use common::*;
use proptest::prelude::*;
use splinessm_geometry::{BSplineCurve, KnotError, KnotVector};

#[test]
fn zero_degree_is_refused() {
    assert_eq!(
        KnotVector::try_new(0, vec![0.0, 1.0]),
        Err(KnotError::ZeroDegree)
    );
    assert_eq!(KnotVector::uniform(0, 3), Err(KnotError::ZeroDegree));
}

#[test]
fn too_few_knots_are_refused() {
    assert_eq!(
        KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 1.0, 1.0]),
        Err(KnotError::TooFew {
            len: 5,
            degree: 2,
            min: 6
        })
    );
    assert_eq!(
        KnotVector::try_new(1, vec![]),
        Err(KnotError::TooFew {
            len: 0,
            degree: 1,
            min: 4
        })
    );
    // Exactly 2 (p + 1) knots is enough.
    assert!(KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0]).is_ok());
}

#[test]
fn non_finite_knots_are_refused_with_index_and_value() {
    let err = KnotVector::try_new(1, vec![0.0, 0.0, f64::NAN, 1.0, 1.0]).unwrap_err();
    match err {
        KnotError::NotFinite { index: 2, value } => assert!(value.is_nan()),
        other => panic!("expected NotFinite at 2, got {other:?}"),
    }
    assert_eq!(
        KnotVector::try_new(1, vec![0.0, 0.0, 0.5, 1.0, f64::INFINITY]),
        Err(KnotError::NotFinite {
            index: 4,
            value: f64::INFINITY
        })
    );
    assert_eq!(
        KnotVector::try_new(1, vec![f64::NEG_INFINITY, 0.0, 0.5, 1.0, 1.0]),
        Err(KnotError::NotFinite {
            index: 0,
            value: f64::NEG_INFINITY
        })
    );
}

#[test]
fn decreasing_knots_are_refused_not_sorted() {
    assert_eq!(
        KnotVector::try_new(1, vec![0.0, 0.0, 0.7, 0.3, 1.0, 1.0]),
        Err(KnotError::Decreasing {
            index: 3,
            previous: 0.7,
            value: 0.3
        })
    );
    assert_eq!(
        KnotVector::try_new(1, vec![1.0, 1.0, 0.5, 0.0, 0.0]),
        Err(KnotError::Decreasing {
            index: 2,
            previous: 1.0,
            value: 0.5
        })
    );
}

#[test]
fn interior_multiplicity_above_degree_is_refused() {
    // p = 2: an interior knot may appear twice, not three times.
    assert!(KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 0.5, 0.5, 1.0, 1.0, 1.0]).is_ok());
    assert_eq!(
        KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 1.0, 1.0, 1.0]),
        Err(KnotError::Multiplicity {
            value: 0.5,
            multiplicity: 3,
            max: 2,
            interior: true
        })
    );
}

#[test]
fn end_multiplicity_above_degree_plus_one_is_refused() {
    assert_eq!(
        KnotVector::try_new(1, vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0]),
        Err(KnotError::Multiplicity {
            value: 0.0,
            multiplicity: 3,
            max: 2,
            interior: false
        })
    );
    assert_eq!(
        KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0, 1.0]),
        Err(KnotError::Multiplicity {
            value: 1.0,
            multiplicity: 4,
            max: 3,
            interior: false
        })
    );
}

#[test]
fn unclamped_knots_are_refused_with_both_ends() {
    assert_eq!(
        KnotVector::try_new(2, vec![0.0, 0.0, 0.1, 0.5, 1.0, 1.0, 1.0]),
        Err(KnotError::NotClamped {
            degree: 2,
            start: vec![0.0, 0.0, 0.1],
            end: vec![1.0, 1.0, 1.0]
        })
    );
    assert_eq!(
        KnotVector::try_new(1, vec![0.0, 0.0, 0.5, 0.9, 1.0]),
        Err(KnotError::NotClamped {
            degree: 1,
            start: vec![0.0, 0.0],
            end: vec![0.9, 1.0]
        })
    );
    // Uniform (unclamped) knots.
    assert!(matches!(
        KnotVector::try_new(2, (0..8).map(f64::from).collect()),
        Err(KnotError::NotClamped { degree: 2, .. })
    ));
}

#[test]
fn empty_domain_is_refused() {
    // Non-decreasing and clamped with u_0 = u_last means every knot is equal.
    assert_eq!(
        KnotVector::try_new(1, vec![0.5; 4]),
        Err(KnotError::EmptyDomain {
            start: 0.5,
            end: 0.5
        })
    );
    assert_eq!(
        KnotVector::try_new(3, vec![-2.0; 11]),
        Err(KnotError::EmptyDomain {
            start: -2.0,
            end: -2.0
        })
    );
}

#[test]
fn error_messages_name_the_values() {
    let msg = KnotError::Decreasing {
        index: 3,
        previous: 0.7,
        value: 0.3,
    }
    .to_string();
    assert!(
        msg.contains('3') && msg.contains("0.7") && msg.contains("0.3"),
        "{msg}"
    );
    let msg = KnotError::Multiplicity {
        value: 0.5,
        multiplicity: 3,
        max: 2,
        interior: true,
    }
    .to_string();
    assert!(msg.contains("0.5") && msg.contains("interior"), "{msg}");
}

#[test]
fn uniform_knots() {
    let k = KnotVector::uniform(3, 7).unwrap();
    assert_eq!(k.degree(), 3);
    assert_eq!(k.n_basis(), 7);
    assert_eq!(
        k.knots(),
        &[0.0, 0.0, 0.0, 0.0, 0.25, 0.5, 0.75, 1.0, 1.0, 1.0, 1.0]
    );
    assert_eq!(k.domain(), (0.0, 1.0));
    assert_eq!(k.breakpoints(), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
    assert_eq!(k.multiplicity(0.0), 4);
    assert_eq!(k.multiplicity(0.5), 1);
    assert_eq!(k.multiplicity(0.3), 0);
    // n_basis = degree + 1: a single Bezier span.
    assert_eq!(
        KnotVector::uniform(2, 3).unwrap().knots(),
        &[0.0, 0.0, 0.0, 1.0, 1.0, 1.0]
    );
    assert_eq!(
        KnotVector::uniform(2, 2),
        Err(KnotError::TooFew {
            len: 5,
            degree: 2,
            min: 6
        })
    );
}

proptest! {
    #![proptest_config(config(128))]

    /// `uniform` is valid, has the requested size, and equally spaced simple interior knots.
    #[test]
    fn uniform_is_uniform(p in 1usize..=6, extra in 0usize..=10) {
        let n = p + 1 + extra;
        let k = KnotVector::uniform(p, n).unwrap();
        prop_assert_eq!(k.n_basis(), n);
        let b = k.breakpoints();
        prop_assert_eq!(b.len(), extra + 2);
        for (i, x) in b.iter().enumerate() {
            prop_assert!((x - i as f64 / (extra + 1) as f64).abs() <= EPS);
        }
        for &x in &b[1..b.len() - 1] {
            prop_assert_eq!(k.multiplicity(x), 1);
        }
    }

    /// Any strictly increasing knot list padded to a clamped vector is accepted; the
    /// accessors agree with it.
    #[test]
    fn generated_knots_round_trip(k in knots(1..=5, 6)) {
        let again = KnotVector::try_new(k.degree(), k.knots().to_vec()).unwrap();
        prop_assert_eq!(&again, &k);
        prop_assert_eq!(k.n_basis(), k.knots().len() - k.degree() - 1);
        let total: usize = k.breakpoints().iter().map(|&x| k.multiplicity(x)).sum();
        prop_assert_eq!(total, k.knots().len());
    }

    /// `to_unit_domain` maps the knots affinely onto [0, 1] and a curve on the new knots with
    /// the same control points traces the same points: `S'((u - a) / (b - a)) = S(u)`.
    /// Tolerance: the knots move by rounding (eps relative), which moves the points by eps
    /// times the derivative bound times the domain length, plus `SAME_GEOMETRY * scale`.
    #[test]
    fn to_unit_domain_keeps_geometry(c in curve(2, 1..=5)) {
        let k = c.knots();
        let (a, b) = k.domain();
        let unit = k.to_unit_domain();
        prop_assert_eq!(unit.domain(), (0.0, 1.0));
        prop_assert_eq!(unit.degree(), k.degree());
        prop_assert_eq!(unit.knots().len(), k.knots().len());
        for (x, y) in k.knots().iter().zip(unit.knots()) {
            prop_assert!((y - (x - a) / (b - a)).abs() <= 4.0 * EPS);
        }
        // It is a valid knot vector.
        let checked = KnotVector::try_new(unit.degree(), unit.knots().to_vec());
        prop_assert_eq!(checked, Ok(unit.clone()));
        let moved = BSplineCurve::from_flat(unit, 2, c.control_flat().to_vec()).unwrap();
        let scale = max_abs(c.control_flat());
        let tol = SAME_GEOMETRY * scale + 8.0 * EPS * (b - a).max(1.0) * derivative_bound(&c, 1);
        for u in samples(k) {
            let s = (u - a) / (b - a);
            let d = dist(&c.point(u), &moved.point(s));
            prop_assert!(d <= tol, "u = {}: moved by {:e} > {:e}", u, d, tol);
        }
    }
}

#[test]
fn to_unit_domain_of_unit_knots_is_identity() {
    let k = KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 0.3, 1.0, 1.0, 1.0]).unwrap();
    assert_eq!(k.to_unit_domain(), k);
    let k = KnotVector::try_new(1, vec![2.0, 2.0, 3.0, 6.0, 6.0]).unwrap();
    assert_eq!(k.to_unit_domain().knots(), &[0.0, 0.0, 0.25, 1.0, 1.0]);
}
