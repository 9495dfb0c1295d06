//! Reparameterizations (`CurveReparam`, eq. 31-32; `SurfaceReparam`, eq. 33-34):
//! validation errors, the identity, evaluation, the inverse, Bezier pieces, and the
//! certificate `det J > 0` against finite differences.

#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use proptest::prelude::*;
use splinessm_geometry::{
    bernstein, CurveReparam, GeometryError, KnotError, KnotVector, ReparamError, SurfaceReparam,
};

/// `reparam::END_TOLERANCE` (documented as public, but its module is private and the crate
/// does not re-export it).
const END_TOLERANCE: f64 = 1e-12;

fn knots(p: usize, k: &[f64]) -> KnotVector {
    KnotVector::try_new(p, k.to_vec()).unwrap()
}

/// Random strictly increasing coefficients `0 = b_0 < ... < b_n = 1` on random unit knots.
fn curve_reparam() -> impl Strategy<Value = CurveReparam> {
    unit_knots(1..=5, 5)
        .prop_flat_map(|k| {
            let n = k.n_basis();
            (Just(k), prop::collection::vec(0.1f64..1.0, n - 1))
        })
        .prop_map(|(k, gaps)| {
            let total: f64 = gaps.iter().sum();
            let mut b = vec![0.0];
            let mut x = 0.0;
            for g in &gaps[..gaps.len() - 1] {
                x += g;
                b.push(x / total);
            }
            b.push(1.0);
            CurveReparam::try_new(k, b).unwrap()
        })
}

// ---------------------------------------------------------------------------------------
// Curves
// ---------------------------------------------------------------------------------------

#[test]
fn curve_reparam_errors() {
    let k = knots(2, &[0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]);
    assert_eq!(
        CurveReparam::try_new(k.clone(), vec![0.0, 0.5, 1.0]),
        Err(ReparamError::Geometry(GeometryError::Knots {
            direction: "",
            source: KnotError::CountMismatch {
                len: 7,
                n_control: 3,
                degree: 2,
                expected: 6
            }
        }))
    );
    assert_eq!(
        CurveReparam::try_new(k.clone(), vec![0.0, 0.2, f64::INFINITY, 1.0]),
        Err(ReparamError::NotFinite {
            index: 2,
            value: f64::INFINITY
        })
    );
    match CurveReparam::try_new(k.clone(), vec![0.0, f64::NAN, 0.5, 1.0]) {
        Err(ReparamError::NotFinite { index: 1, value }) => assert!(value.is_nan()),
        other => panic!("expected NotFinite at 1, got {other:?}"),
    }
    assert_eq!(
        CurveReparam::try_new(k.clone(), vec![0.1, 0.2, 0.5, 1.0]),
        Err(ReparamError::Ends {
            first: 0.1,
            last: 1.0
        })
    );
    assert_eq!(
        CurveReparam::try_new(k.clone(), vec![0.0, 0.2, 0.5, 0.9]),
        Err(ReparamError::Ends {
            first: 0.0,
            last: 0.9
        })
    );
    // Within END_TOLERANCE of the ends is accepted as given; beyond it is not.
    let r = CurveReparam::try_new(
        k.clone(),
        vec![-0.5 * END_TOLERANCE, 0.2, 0.5, 1.0 + 0.5 * END_TOLERANCE],
    )
    .unwrap();
    assert_eq!(r.coefficients()[0], -0.5 * END_TOLERANCE);
    assert!(matches!(
        CurveReparam::try_new(k.clone(), vec![2.0 * END_TOLERANCE, 0.2, 0.5, 1.0]),
        Err(ReparamError::Ends { .. })
    ));
    assert_eq!(
        CurveReparam::try_new(k.clone(), vec![0.0, 0.6, 0.5, 1.0]),
        Err(ReparamError::NotIncreasing {
            index: 1,
            value: 0.6,
            next: 0.5
        })
    );
    // Equal neighbours make R' vanish: refused (strictly increasing, eq. 32).
    assert_eq!(
        CurveReparam::try_new(k, vec![0.0, 0.5, 0.5, 1.0]),
        Err(ReparamError::NotIncreasing {
            index: 1,
            value: 0.5,
            next: 0.5
        })
    );
    assert!(matches!(
        CurveReparam::identity(3, 3),
        Err(ReparamError::Geometry(_))
    ));
    assert!(matches!(
        CurveReparam::identity(0, 3),
        Err(ReparamError::Geometry(_))
    ));
}

proptest! {
    #![proptest_config(config(128))]

    /// The identity is `R(u) = u` with `R' = 1` (linear precision of the Greville
    /// abscissae), and its inverse is the identity too.
    #[test]
    fn identity_is_the_identity(p in 1usize..=5, extra in 0usize..=6, fs in prop::collection::vec(0.0f64..=1.0, 8)) {
        let r = CurveReparam::identity(p, p + 1 + extra).unwrap();
        prop_assert_eq!(r.degree(), p);
        prop_assert_eq!(r.coefficients().len(), p + 1 + extra);
        for u in fs.into_iter().chain([0.0, 1.0]).chain(r.knots().breakpoints()) {
            // Sums of p + 1 convex weights times values <= 1.
            let tol = 8.0 * (p + 1) as f64 * EPS;
            prop_assert!((r.eval(u) - u).abs() <= tol, "R({}) = {}", u, r.eval(u));
            let (v, d) = r.eval_with_derivative(u);
            prop_assert!((v - u).abs() <= tol);
            prop_assert!((d - 1.0).abs() <= 64.0 * (p + 1) as f64 * EPS * (extra + 1) as f64, "R'({}) = {}", u, d);
            prop_assert!((r.inverse(u) - u).abs() <= 4.0 * tol);
        }
    }

    /// `R` maps `[0, 1]` onto itself, increases, and `inverse(R(u)) = u`.
    ///
    /// Tolerance: `R(u)` carries an error of `8 (p + 1) eps`; the inverse's Newton iteration
    /// ends at rounding of `R`, which moves `u` by that error over `R'(u)`, plus a few eps.
    #[test]
    fn inverse_inverts(r in curve_reparam(), fs in prop::collection::vec(0.0f64..=1.0, 10)) {
        let p = r.degree();
        prop_assert_eq!(r.eval(0.0), r.coefficients()[0]);
        prop_assert_eq!(r.eval(1.0), *r.coefficients().last().unwrap());
        let mut us: Vec<f64> = fs.into_iter().chain(r.knots().breakpoints()).collect();
        us.sort_by(f64::total_cmp);
        for w in us.windows(2) {
            if w[0] < w[1] {
                prop_assert!(r.eval(w[0]) <= r.eval(w[1]), "R decreases on [{}, {}]", w[0], w[1]);
            }
        }
        for &u in &us {
            let (x, d) = r.eval_with_derivative(u);
            prop_assert!(d > 0.0, "R'({}) = {}", u, d);
            prop_assert!((x - r.eval(u)).abs() <= 8.0 * (p + 1) as f64 * EPS);
            let back = r.inverse(x);
            let tol = 8.0 * (p + 1) as f64 * EPS / d + 4.0 * EPS;
            prop_assert!((back - u).abs() <= tol, "inverse(R({})) = {} (error {:e} > {:e})", u, back, (back - u).abs(), tol);
            prop_assert!((r.eval(back) - x).abs() <= 16.0 * (p + 1) as f64 * EPS);
        }
        prop_assert_eq!(r.inverse(0.0), 0.0);
        prop_assert_eq!(r.inverse(1.0), 1.0);
        prop_assert_eq!(r.inverse(-0.5), 0.0);
        prop_assert_eq!(r.inverse(1.5), 1.0);
    }

    /// `R'` against a central difference of `R` inside spans (`h = 1e-5` of the span;
    /// truncation `h^2/6 max|R'''|`, rounding `8 (p + 1) eps / h`).
    #[test]
    fn derivative_matches_finite_difference(r in curve_reparam()) {
        let p = r.degree();
        let control: Vec<f64> = r.coefficients().to_vec();
        let m3 = max_abs(&derivative_net(r.knots(), 1, &control, 3));
        for (u, (a, b)) in interior_samples(r.knots()) {
            let h = 1e-5 * (b - a);
            let fd = (r.eval(u + h) - r.eval(u - h)) / (2.0 * h);
            let tol = central_difference_tolerance(h, m3, 8.0 * (p + 1) as f64 * EPS);
            let d = r.eval_with_derivative(u).1;
            prop_assert!((fd - d).abs() <= tol, "u = {}: {} vs {}", u, d, fd);
        }
    }

    /// The Bezier pieces of `R` reproduce it on their spans.
    #[test]
    fn bezier_pieces_reproduce_r(r in curve_reparam()) {
        let p = r.degree();
        let pieces = r.bezier_pieces();
        prop_assert_eq!(pieces.len(), r.knots().breakpoints().len() - 1);
        for ((a, b, c), (sa, sb)) in pieces.iter().zip(spans(r.knots())) {
            prop_assert_eq!((*a, *b), (sa, sb));
            prop_assert_eq!(c.len(), p + 1);
            for f in FRACTIONS.iter().chain(&[1.0]) {
                let got = bernstein::de_casteljau(c, 1, *f)[0];
                prop_assert!((got - r.eval(a + f * (b - a))).abs() <= SAME_GEOMETRY);
            }
        }
    }
}

/// A reparameterization on knots other than `[0, 1]` evaluates on its own domain (it is not
/// clamped to `[0, 1]`), and its inverse lies in that domain.
#[test]
fn curve_reparam_on_another_domain() {
    // R(u) = u / 2 on [0, 2] (degree 1, Greville coefficients 0, 1/2, 1 on knots 0, 1, 2).
    let r =
        CurveReparam::try_new(knots(1, &[0.0, 0.0, 1.0, 2.0, 2.0]), vec![0.0, 0.5, 1.0]).unwrap();
    for u in [0.0, 0.3, 1.0, 1.5, 2.0] {
        assert!(
            (r.eval(u) - u / 2.0).abs() <= 2.0 * EPS,
            "R({u}) = {}",
            r.eval(u)
        );
        assert!((r.eval_with_derivative(u).1 - 0.5).abs() <= 2.0 * EPS);
        assert!(
            (r.inverse(u / 2.0) - u).abs() <= 8.0 * EPS,
            "inverse({}) = {}",
            u / 2.0,
            r.inverse(u / 2.0)
        );
    }
}

// ---------------------------------------------------------------------------------------
// Surfaces
// ---------------------------------------------------------------------------------------

/// Coefficients of the identity `R(u, v) = (u, v)` of degree `(d, e)` with `n` coefficients.
fn identity_coefficients(
    degree: (usize, usize),
    n: (usize, usize),
) -> (KnotVector, KnotVector, Vec<Vec<[f64; 2]>>) {
    let r = SurfaceReparam::identity(degree, n).unwrap();
    (r.knots_u().clone(), r.knots_v().clone(), r.coefficients())
}

/// `det J` of `R` at `(u, v)` by central differences of `R` (step `h`).
fn det_fd(r: &SurfaceReparam, u: f64, v: f64, h: f64) -> f64 {
    let (up, um) = (r.eval(u + h, v), r.eval(u - h, v));
    let (vp, vm) = (r.eval(u, v + h), r.eval(u, v - h));
    let ru = [(up[0] - um[0]) / (2.0 * h), (up[1] - um[1]) / (2.0 * h)];
    let rv = [(vp[0] - vm[0]) / (2.0 * h), (vp[1] - vm[1]) / (2.0 * h)];
    ru[0] * rv[1] - ru[1] * rv[0]
}

/// Interior grid of `(u, v)` in `(0, 1)^2`, `m` per direction.
fn interior_grid(m: usize) -> Vec<(f64, f64)> {
    let xs: Vec<f64> = (1..m).map(|i| i as f64 / m as f64).collect();
    xs.iter()
        .flat_map(|&u| xs.iter().map(move |&v| (u, v)))
        .collect()
}

proptest! {
    #![proptest_config(config(64))]

    /// The identity certifies, evaluates to `(u, v)`, and its det J is 1.
    #[test]
    fn surface_identity(d in 1usize..=3, e in 1usize..=3, eu in 0usize..=3, ev in 0usize..=3) {
        let r = SurfaceReparam::identity((d, e), (d + 1 + eu, e + 1 + ev)).unwrap();
        prop_assert_eq!(r.n_coefficients(), (d + 1 + eu, e + 1 + ev));
        prop_assert!(r.certify().is_ok());
        for (u, v) in interior_grid(7).into_iter().chain([(0.0, 0.0), (1.0, 1.0), (0.0, 1.0)]) {
            let x = r.eval(u, v);
            prop_assert!((x[0] - u).abs() <= 16.0 * EPS && (x[1] - v).abs() <= 16.0 * EPS, "R({}, {}) = {:?}", u, v, x);
        }
        for (u, v) in interior_grid(5) {
            // FD of a linear map: rounding only, ~ eps / h.
            prop_assert!((det_fd(&r, u, v, 1e-6) - 1.0).abs() <= 1e-8);
        }
        // as_surface is the same map.
        let s = r.as_surface();
        prop_assert!(dist(&s.point(0.3, 0.6), &r.eval(0.3, 0.6)) <= 4.0 * EPS);
    }

    /// A small random perturbation of the identity's free coefficients (interior ones in
    /// both components, boundary ones along their side) keeps `det J > 0`: it certifies,
    /// and `det J` by finite differences is positive on a grid.
    ///
    /// Size: each coefficient moves by at most a tenth of the smallest coefficient spacing
    /// `g`, so each difference quotient of `R_u` (`R_v`) stays within `[0.8, 1.2]` of the
    /// identity's and each cross term within `0.2`, and every Bernstein coefficient of
    /// `det J` is at least `0.8^2 - 0.2^2 > 0`.
    #[test]
    fn perturbed_identity_certifies(d in 1usize..=3, e in 1usize..=3, eu in 1usize..=3, ev in 1usize..=3,
                                    noise in prop::collection::vec(-1.0f64..1.0, 2 * 7 * 7)) {
        let (nu, nv) = (d + 1 + eu, e + 1 + ev);
        let (ku, kv, mut c) = identity_coefficients((d, e), (nu, nv));
        let gu = (0..nu - 1).map(|i| c[i + 1][0][0] - c[i][0][0]).fold(f64::INFINITY, f64::min);
        let gv = (0..nv - 1).map(|j| c[0][j + 1][1] - c[0][j][1]).fold(f64::INFINITY, f64::min);
        for i in 0..nu {
            for j in 0..nv {
                let n = &noise[2 * (i * 7 + j)..];
                if i > 0 && i < nu - 1 {
                    c[i][j][0] += 0.1 * gu * n[0];
                }
                if j > 0 && j < nv - 1 {
                    c[i][j][1] += 0.1 * gv * n[1];
                }
            }
        }
        let r = SurfaceReparam::try_new(ku, kv, &c);
        prop_assert!(r.is_ok(), "refused: {:?}", r);
        let r = r.unwrap();
        for (u, v) in interior_grid(9) {
            let det = det_fd(&r, u, v, 1e-6);
            prop_assert!(det > 0.0, "det J({}, {}) = {}", u, v, det);
        }
        // The boundary stays on itself.
        for t in [0.0, 0.3, 0.7, 1.0] {
            prop_assert!(r.eval(0.0, t)[0].abs() <= 4.0 * EPS && (r.eval(1.0, t)[0] - 1.0).abs() <= 4.0 * EPS);
            prop_assert!(r.eval(t, 0.0)[1].abs() <= 4.0 * EPS && (r.eval(t, 1.0)[1] - 1.0).abs() <= 4.0 * EPS);
        }
    }

    /// Pushing an interior coefficient across its neighbour (`bu_ij` three gaps beyond
    /// `bu_{i+1,j}`) folds the map: the fold is confirmed independently (det J by finite
    /// differences is negative somewhere on a grid), and `try_new` refuses it.
    #[test]
    fn folded_map_is_refused(d in 1usize..=3, e in 1usize..=3, eu in 1usize..=3, ev in 1usize..=3, pi in 0usize..10, pj in 0usize..10, along_u in any::<bool>()) {
        let (nu, nv) = (d + 1 + eu, e + 1 + ev);
        let (ku, kv, mut c) = identity_coefficients((d, e), (nu, nv));
        let (i, j) = (1 + pi % (nu - 2), 1 + pj % (nv - 2));
        if along_u {
            let g = c[i + 1][j][0] - c[i][j][0];
            c[i][j][0] = c[i + 1][j][0] + 3.0 * g;
        } else {
            let g = c[i][j + 1][1] - c[i][j][1];
            c[i][j][1] = c[i][j + 1][1] + 3.0 * g;
        }
        // Build the map unchecked to confirm the fold: a 2-D surface with these coefficients.
        let flat: Vec<f64> = c.iter().flatten().flatten().copied().collect();
        let s = splinessm_geometry::BSplineSurface::from_flat(ku.clone(), kv.clone(), 2, nu, nv, flat).unwrap();
        let min_det = interior_grid(40)
            .into_iter()
            .map(|(u, v)| {
                let p = s.partials(u, v, 1);
                p[1][0][0] * p[0][1][1] - p[1][0][1] * p[0][1][0]
            })
            .fold(f64::INFINITY, f64::min);
        prop_assert!(min_det < 0.0, "the construction did not fold (min det J = {})", min_det);
        match SurfaceReparam::try_new(ku, kv, &c) {
            Err(ReparamError::NotBijective { detail }) => prop_assert!(detail.contains("det J"), "{}", detail),
            other => prop_assert!(false, "fold accepted: {:?}", other),
        }
    }
}

proptest! {
    #![proptest_config(config(64))]

    /// Soundness of the certificate under large perturbations (up to 0.9 of the smallest
    /// coefficient spacing, where some maps fold and some do not): a map that certifies has
    /// `det J > 0` on a 40 x 40 grid (evaluated from the exact partials of the 2-D surface),
    /// and a map with `det J < 0` somewhere on that grid is refused.
    #[test]
    fn certificate_is_sound(d in 1usize..=3, e in 1usize..=3, eu in 1usize..=3, ev in 1usize..=3, size in 0.3f64..0.9,
                            noise in prop::collection::vec(-1.0f64..1.0, 2 * 7 * 7)) {
        let (nu, nv) = (d + 1 + eu, e + 1 + ev);
        let (ku, kv, mut c) = identity_coefficients((d, e), (nu, nv));
        let gu = (0..nu - 1).map(|i| c[i + 1][0][0] - c[i][0][0]).fold(f64::INFINITY, f64::min);
        let gv = (0..nv - 1).map(|j| c[0][j + 1][1] - c[0][j][1]).fold(f64::INFINITY, f64::min);
        for i in 1..nu - 1 {
            for j in 1..nv - 1 {
                let n = &noise[2 * (i * 7 + j)..];
                c[i][j][0] += size * gu * n[0];
                c[i][j][1] += size * gv * n[1];
            }
        }
        let flat: Vec<f64> = c.iter().flatten().flatten().copied().collect();
        let s = splinessm_geometry::BSplineSurface::from_flat(ku.clone(), kv.clone(), 2, nu, nv, flat).unwrap();
        let min_det = interior_grid(40)
            .into_iter()
            .map(|(u, v)| {
                let p = s.partials(u, v, 1);
                p[1][0][0] * p[0][1][1] - p[1][0][1] * p[0][1][0]
            })
            .fold(f64::INFINITY, f64::min);
        match SurfaceReparam::try_new(ku, kv, &c) {
            Ok(_) => prop_assert!(min_det > 0.0, "certified, but det J = {} on the grid", min_det),
            Err(ReparamError::NotBijective { .. }) => {}
            Err(other) => prop_assert!(false, "unexpected error {:?}", other),
        }
        if min_det < 0.0 {
            prop_assert!(SurfaceReparam::try_new(s.knots_u().clone(), s.knots_v().clone(), &c).is_err());
        }
    }
}

#[test]
fn surface_reparam_boundary_errors() {
    let (ku, kv, c) = identity_coefficients((2, 2), (4, 4));
    let with = |i: usize, j: usize, b: [f64; 2]| {
        let mut c = c.clone();
        c[i][j] = b;
        SurfaceReparam::try_new(ku.clone(), kv.clone(), &c)
    };
    let bv = c[0][1][1];
    assert_eq!(
        with(0, 1, [0.1, bv]),
        Err(ReparamError::Boundary {
            i: 0,
            j: 1,
            bu: 0.1,
            bv,
            side: "first u row needs bu = 0"
        })
    );
    assert_eq!(
        with(3, 1, [0.9, bv]),
        Err(ReparamError::Boundary {
            i: 3,
            j: 1,
            bu: 0.9,
            bv,
            side: "last u row needs bu = 1"
        })
    );
    let bu = c[2][0][0];
    assert_eq!(
        with(2, 0, [bu, -0.2]),
        Err(ReparamError::Boundary {
            i: 2,
            j: 0,
            bu,
            bv: -0.2,
            side: "first v column needs bv = 0"
        })
    );
    assert_eq!(
        with(2, 3, [bu, 0.5]),
        Err(ReparamError::Boundary {
            i: 2,
            j: 3,
            bu,
            bv: 0.5,
            side: "last v column needs bv = 1"
        })
    );
    // A side that is not monotone: bv on u = 0 goes back.
    let b2 = c[0][2][1];
    assert!(matches!(
        with(0, 1, [0.0, b2 + 0.01]),
        Err(ReparamError::Boundary { i: 0, j: 2, side, .. }) if side.contains("bv must strictly increase")
    ));
    // bu on v = 1 goes back.
    let b1 = c[1][3][0];
    assert!(matches!(
        with(2, 3, [b1 - 0.01, 1.0]),
        Err(ReparamError::Boundary { i: 2, j: 3, side, .. }) if side.contains("bu must strictly increase")
    ));
    // Non-finite: the index is that of the coefficient pair, i * nv + j.
    match with(2, 1, [0.5, f64::NAN]) {
        Err(ReparamError::NotFinite { index: 9, value }) => assert!(value.is_nan()),
        other => panic!("expected NotFinite at 9, got {other:?}"),
    }
    // Counts.
    assert!(matches!(
        SurfaceReparam::try_new(ku.clone(), kv.clone(), &c[..3]),
        Err(ReparamError::Geometry(GeometryError::Knots {
            direction: "u ",
            ..
        }))
    ));
    let short: Vec<Vec<[f64; 2]>> = c.iter().map(|r| r[..3].to_vec()).collect();
    assert!(matches!(
        SurfaceReparam::try_new(ku.clone(), kv.clone(), &short),
        Err(ReparamError::Geometry(GeometryError::Knots {
            direction: "v ",
            ..
        }))
    ));
    let mut ragged = c.clone();
    ragged[2].pop();
    assert_eq!(
        SurfaceReparam::try_new(ku.clone(), kv.clone(), &ragged),
        Err(ReparamError::Geometry(GeometryError::Ragged {
            index: 2,
            len: 3,
            expected: 4
        }))
    );
    assert!(matches!(
        SurfaceReparam::try_new(ku, kv, &[]),
        Err(ReparamError::Geometry(_))
    ));
}

/// An orientation-reversing map, `R(u, v) = (v, u)`, is refused by the boundary rules
/// (its first u row has `bu = v`, not 0).
#[test]
fn swapped_map_is_refused() {
    let (ku, kv, c) = identity_coefficients((1, 1), (3, 3));
    let swapped: Vec<Vec<[f64; 2]>> = c
        .iter()
        .map(|row| row.iter().map(|b| [b[1], b[0]]).collect())
        .collect();
    assert!(matches!(
        SurfaceReparam::try_new(ku, kv, &swapped),
        Err(ReparamError::Boundary {
            i: 0,
            j: 1,
            side: "first u row needs bu = 0",
            ..
        })
    ));
}

/// NaN parameters are not a panic.
#[test]
fn nan_parameters_give_nan() {
    let r = CurveReparam::identity(2, 5).unwrap();
    assert!(r.eval(f64::NAN).is_nan());
    assert!(r.eval_with_derivative(f64::NAN).0.is_nan());
    assert!(r.inverse(f64::NAN).is_nan());
    let s = SurfaceReparam::identity((2, 2), (4, 4)).unwrap();
    assert!(s.eval(f64::NAN, 0.5)[0].is_nan());
}

#[test]
fn inverse_reaches_rounding_on_uneven_knots() {
    use splinessm_geometry::{CurveReparam, KnotVector};
    for degree in 1..=4 {
        let n = degree + 6;
        let mut k = vec![0.0; degree + 1];
        let inner: Vec<f64> = (1..n - degree)
            .map(|j| (j as f64 / (n - degree) as f64).powf(1.7))
            .collect();
        k.extend(&inner);
        k.extend(vec![1.0; degree + 1]);
        let knots = KnotVector::try_new(degree, k).unwrap();
        let b: Vec<f64> = (0..n)
            .map(|i| (i as f64 / (n - 1) as f64).powi(2))
            .collect();
        let r = CurveReparam::try_new(knots, b).unwrap();
        for j in 0..=200 {
            let u = j as f64 / 200.0;
            let x = r.eval(u);
            let back = r.inverse(x);
            // Newton stops at a step of 4 ulps of u: the residual is that times R'.
            let (_, slope) = r.eval_with_derivative(u);
            let residual = (r.eval(back) - x).abs();
            assert!(
                residual <= 8.0 * f64::EPSILON * slope.max(1.0),
                "degree {degree}, u {u}: {residual:e}"
            );
            assert!(
                (back - u).abs() <= 16.0 * f64::EPSILON / slope.max(1e-3),
                "degree {degree}, u {u}: {back}"
            );
        }
    }
}
