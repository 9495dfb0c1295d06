//! `common_basis_curves` / `common_basis_surfaces`: shapes of different degrees and knots
//! written in one basis (the highest degree, the union of the knots), geometry unchanged.

mod common;

use common::*;
use proptest::prelude::*;
use splinessm_geometry::{
    common_basis_curves, common_basis_surfaces, BSplineCurve, BSplineSurface, GeometryError,
    KnotVector,
};

proptest! {
    #![proptest_config(config(128))]

    #[test]
    fn curves_share_one_basis(curves in prop::collection::vec(curve_with(2, unit_knots(1..=4, 4)), 1..=4)) {
        let out = common_basis_curves(&curves).unwrap();
        prop_assert_eq!(out.len(), curves.len());
        let p = curves.iter().map(BSplineCurve::degree).max().unwrap();
        let k0 = out[0].knots().clone();
        prop_assert_eq!(k0.degree(), p);
        for (c, o) in curves.iter().zip(&out) {
            prop_assert_eq!(o.knots(), &k0);
            // The union holds each curve's breakpoints with at least its elevated multiplicity.
            for x in c.knots().breakpoints() {
                prop_assert!(k0.multiplicity(x) >= c.knots().multiplicity(x) + (p - c.degree()));
            }
            let scale = max_abs(c.control_flat());
            for u in samples(c.knots()).into_iter().chain(k0.breakpoints()) {
                let d = dist(&c.point(u), &o.point(u));
                prop_assert!(d <= SAME_GEOMETRY * scale, "u = {}: moved by {:e}", u, d);
            }
        }
        // And it is the smallest such basis: every breakpoint's multiplicity is attained by one
        // of the curves after elevation.
        for x in k0.breakpoints() {
            let need = curves.iter().map(|c| c.knots().multiplicity(x) + if c.knots().multiplicity(x) > 0 { p - c.degree() } else { 0 }).max().unwrap();
            prop_assert_eq!(k0.multiplicity(x), need, "knot {}", x);
        }
    }

    #[test]
    fn surfaces_share_one_basis(
        surfaces in prop::collection::vec(surface_with(3, unit_knots(1..=3, 2), unit_knots(1..=3, 2)), 1..=3)
    ) {
        let out = common_basis_surfaces(&surfaces).unwrap();
        prop_assert_eq!(out.len(), surfaces.len());
        let p = surfaces.iter().map(|s| s.degree().0).max().unwrap();
        let q = surfaces.iter().map(|s| s.degree().1).max().unwrap();
        let (ku, kv) = (out[0].knots_u().clone(), out[0].knots_v().clone());
        prop_assert_eq!((ku.degree(), kv.degree()), (p, q));
        for (s, o) in surfaces.iter().zip(&out) {
            prop_assert_eq!(o.knots_u(), &ku);
            prop_assert_eq!(o.knots_v(), &kv);
            let scale = max_abs(s.control_flat());
            for u in samples(s.knots_u()) {
                for v in samples(s.knots_v()) {
                    let d = dist(&s.point(u, v), &o.point(u, v));
                    prop_assert!(d <= SAME_GEOMETRY * scale, "({}, {}): moved by {:e}", u, v, d);
                }
            }
        }
    }
}

#[test]
fn empty_populations() {
    assert_eq!(common_basis_curves(&[]), Ok(vec![]));
    assert_eq!(common_basis_surfaces(&[]), Ok(vec![]));
}

#[test]
fn different_domains_are_refused() {
    let a = BSplineCurve::try_new(
        KnotVector::uniform(2, 4).unwrap(),
        &[vec![0.0], vec![1.0], vec![2.0], vec![3.0]],
    )
    .unwrap();
    let k = KnotVector::try_new(1, vec![0.0, 0.0, 2.0, 2.0]).unwrap();
    let b = BSplineCurve::try_new(k.clone(), &[vec![0.0], vec![1.0]]).unwrap();
    assert_eq!(
        common_basis_curves(&[a.clone(), b]),
        Err(GeometryError::OutsideDomain {
            value: 2.0,
            start: 0.0,
            end: 1.0
        })
    );

    let unit = KnotVector::uniform(1, 2).unwrap();
    let s = BSplineSurface::from_flat(unit.clone(), unit.clone(), 1, 2, 2, vec![0.0; 4]).unwrap();
    let t = BSplineSurface::from_flat(unit, k, 1, 2, 2, vec![0.0; 4]).unwrap();
    assert_eq!(
        common_basis_surfaces(&[s, t]),
        Err(GeometryError::OutsideDomain {
            value: 2.0,
            start: 0.0,
            end: 1.0
        })
    );
}

/// A hand example: a line on `[0, 1]` and a quadratic with a knot at 0.5 end up quadratic on
/// `[0,0,0,0.5,1,1,1]`.
#[test]
fn line_and_quadratic() {
    let line =
        BSplineCurve::try_new(KnotVector::uniform(1, 2).unwrap(), &[vec![0.0], vec![2.0]]).unwrap();
    let quad = BSplineCurve::try_new(
        KnotVector::uniform(2, 4).unwrap(),
        &[vec![0.0], vec![1.0], vec![0.0], vec![1.0]],
    )
    .unwrap();
    let out = common_basis_curves(&[line, quad]).unwrap();
    for c in &out {
        assert_eq!(c.knots().knots(), &[0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]);
    }
    // The line's control points stay on the line: 0, 0.5, 1.5, 2 (Greville abscissae times 2).
    let want = [0.0, 0.5, 1.5, 2.0];
    assert!(
        dist(out[0].control_flat(), &want) <= 4.0 * EPS,
        "{:?}",
        out[0].control_flat()
    );
}
