//! The exact composition `S(R(u))` as one B-spline (eq. 38-41, 45): it equals the shape
//! evaluated through its reparameterization, pointwise to rounding, for random curves and
//! reparameterizations, and for surfaces where it exists; it is refused where it does not.

mod common;

use common::{config, curve_with, max_abs, unit_knots, SAME_GEOMETRY};
use proptest::prelude::*;
use splinessm_geometry::{
    compose_curve, compose_surface, BSplineCurve, BSplineSurface, ComposeError, CurveReparam,
    KnotVector, SurfaceReparam,
};

/// A strictly increasing reparameterization of degree `1..=3` on random unit knots, from
/// positive increments (eq. 32).
fn reparam() -> impl Strategy<Value = CurveReparam> {
    unit_knots(1..=3, 6)
        .prop_flat_map(|k| {
            let n = k.n_basis();
            (Just(k), prop::collection::vec(0.05f64..1.0, n - 1))
        })
        .prop_map(|(k, inc)| {
            let total: f64 = inc.iter().sum();
            let mut b = vec![0.0];
            let mut acc = 0.0;
            for x in &inc[..inc.len() - 1] {
                acc += x / total;
                b.push(acc);
            }
            b.push(1.0);
            CurveReparam::try_new(k, b).expect("increasing coefficients are valid")
        })
}

/// 41 parameters in `[0, 1]`, the ends and irrational steps included.
fn parameters() -> Vec<f64> {
    (0..=40)
        .map(|k| ((k as f64) * 0.618_033_988_749_895).fract())
        .chain([0.0, 1.0])
        .collect()
}

proptest! {
    #![proptest_config(config(64))]

    /// `compose_curve(S, R)(u) = S(R(u))` to rounding (relative to the control points'
    /// scale), with degree `p d`, for random curves (degree 1-4, up to 5 interior knots of
    /// any multiplicity) and random reparameterizations.
    #[test]
    fn composed_curve_is_the_shape_through_its_reparameterization(
        c in (1usize..=3).prop_flat_map(|dim| curve_with(dim, unit_knots(1..=4, 5))),
        r in reparam(),
    ) {
        let composed = compose_curve(&c, &r).unwrap();
        prop_assert_eq!(composed.degree(), c.degree() * r.degree());
        prop_assert_eq!(composed.knots().domain(), (0.0, 1.0));
        let scale = max_abs(c.control_flat()).max(f64::MIN_POSITIVE);
        for u in parameters() {
            let want = c.point(r.eval(u));
            let got = composed.point(u);
            for (a, b) in got.iter().zip(&want) {
                prop_assert!((a - b).abs() <= SAME_GEOMETRY * scale, "u = {}: {:?} vs {:?}", u, got, want);
            }
        }
    }
}

/// A 3-D surface of degree `(p, q)` on the given knots with pseudo-random control points.
fn surface(ku: KnotVector, kv: KnotVector) -> BSplineSurface {
    let (nu, nv) = (ku.n_basis(), kv.n_basis());
    let c: Vec<f64> = (0..nu * nv * 3)
        .map(|k| ((k as f64 + 1.0) * 0.754_877_666_246_692_7).fract() * 10.0 - 5.0)
        .collect();
    BSplineSurface::from_flat(ku, kv, 3, nu, nv, c).unwrap()
}

fn check_surface(s: &BSplineSurface, r: &SurfaceReparam) {
    let composed = compose_surface(s, r).unwrap();
    let (p, q) = s.degree();
    let (d, e) = (r.knots_u().degree(), r.knots_v().degree());
    assert_eq!(composed.degree(), ((p + q) * d, (p + q) * e));
    let scale = max_abs(s.control_flat());
    for u in parameters() {
        for v in parameters().iter().step_by(3) {
            let [x, y] = r.eval(u, *v);
            let want = s.point(x, y);
            let got = composed.point(u, *v);
            for (a, b) in got.iter().zip(&want) {
                assert!(
                    (a - b).abs() <= SAME_GEOMETRY * scale,
                    "(u, v) = ({u}, {v}): {got:?} vs {want:?}"
                );
            }
        }
    }
}

/// A surface of one Bezier patch composes with any valid reparameterization.
#[test]
fn one_patch_surface_composes_with_a_bent_reparameterization() {
    let identity = SurfaceReparam::identity((2, 2), (5, 5)).unwrap();
    let mut c = identity.coefficients();
    for (i, row) in c.iter_mut().enumerate().take(4).skip(1) {
        for (j, b) in row.iter_mut().enumerate().take(4).skip(1) {
            b[0] += 0.04 * ((i * 7 + j * 3) as f64).sin();
            b[1] += 0.04 * ((i * 5 + j * 11) as f64).cos();
        }
    }
    let knots = identity.knots_u().clone();
    let r = SurfaceReparam::try_new(knots.clone(), knots, &c).unwrap();
    for (p, q) in [(1, 1), (2, 3), (3, 2)] {
        let s = surface(
            KnotVector::uniform(p, p + 1).unwrap(),
            KnotVector::uniform(q, q + 1).unwrap(),
        );
        check_surface(&s, &r);
    }
}

/// A surface with interior knots composes with a reparameterization that keeps its knot
/// lines on knot lines: `R(u, v) = (f(u), g(v))` with `f(1/2) = g(1/2) = 1/2` and a
/// breakpoint of `f` and `g` there.
#[test]
fn knot_lines_kept_on_knot_lines_compose() {
    let k = KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 0.5, 0.5, 1.0, 1.0, 1.0]).unwrap();
    let f = [0.0, 0.15, 0.5, 0.8, 1.0];
    let g = [0.0, 0.35, 0.5, 0.6, 1.0];
    let c: Vec<Vec<[f64; 2]>> = f
        .iter()
        .map(|&a| g.iter().map(|&b| [a, b]).collect())
        .collect();
    let r = SurfaceReparam::try_new(k.clone(), k, &c).unwrap();
    let s = surface(
        KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]).unwrap(),
        KnotVector::try_new(3, vec![0.0, 0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0, 1.0]).unwrap(),
    );
    check_surface(&s, &r);
}

/// Where a patch of `R` is mapped across a knot line of `S`, no tensor-product B-spline is
/// `S(R)`, and the composition is refused naming the patch and the line.
#[test]
fn a_patch_mapped_across_a_knot_line_is_refused() {
    let identity = SurfaceReparam::identity((2, 2), (4, 4)).unwrap();
    let s = surface(
        KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]).unwrap(),
        KnotVector::uniform(2, 3).unwrap(),
    );
    // The identity keeps the knot line u = 1/2 (a breakpoint of R): composable.
    check_surface(&s, &identity);
    let mut c = identity.coefficients();
    c[1][1] = [0.4, 0.3];
    let knots = identity.knots_u().clone();
    let moved = SurfaceReparam::try_new(knots.clone(), knots, &c).unwrap();
    let err = compose_surface(&s, &moved).unwrap_err();
    assert!(
        matches!(&err, ComposeError::AcrossKnotLine { line, .. } if line == "u = 0.5"),
        "{err}"
    );
}

/// A curve off the unit domain is refused (a reparameterization maps onto `[0, 1]`).
#[test]
fn a_curve_off_the_unit_domain_is_refused() {
    let k = KnotVector::try_new(1, vec![0.0, 0.0, 2.0, 2.0]).unwrap();
    let c = BSplineCurve::try_new(k, &[vec![0.0], vec![1.0]]).unwrap();
    let r = CurveReparam::identity(1, 2).unwrap();
    assert!(matches!(
        compose_curve(&c, &r),
        Err(ComposeError::Domain { .. })
    ));
}
