//! `BSplineSurface`: construction errors, evaluation against the tensor-product basis,
//! partial derivatives against finite differences, the normal, `transposed`, refinement
//! and elevation along u and v, and Bezier patches.

#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use proptest::prelude::*;
use splinessm_geometry::{BSplineSurface, Direction, GeometryError, KnotError, KnotVector};

/// Sample parameter pairs: the grid of curve samples in each direction.
fn grid(s: &BSplineSurface) -> Vec<(f64, f64)> {
    let (us, vs) = (samples(s.knots_u()), samples(s.knots_v()));
    us.iter()
        .flat_map(|&u| vs.iter().map(move |&v| (u, v)))
        .collect()
}

/// `a` and `b` trace the same points on the grid of `a`'s samples, to `SAME_GEOMETRY`
/// times the control point scale.
fn assert_same_surface(a: &BSplineSurface, b: &BSplineSurface) -> Result<(), TestCaseError> {
    let scale = max_abs(a.control_flat());
    for (u, v) in grid(a) {
        let d = dist(&a.point(u, v), &b.point(u, v));
        prop_assert!(
            d <= SAME_GEOMETRY * scale,
            "(u, v) = ({}, {}): moved by {:e} (scale {:e})",
            u,
            v,
            d,
            scale
        );
    }
    Ok(())
}

fn bilinear() -> (KnotVector, KnotVector) {
    (
        KnotVector::try_new(1, vec![0.0, 0.0, 1.0, 1.0]).unwrap(),
        KnotVector::try_new(1, vec![0.0, 0.0, 1.0, 1.0]).unwrap(),
    )
}

#[test]
fn construction_errors_carry_the_offending_values() {
    let (ku, kv) = bilinear();
    let p = |x: f64, y: f64| vec![x, y, 0.0];
    assert!(matches!(
        BSplineSurface::try_new(ku.clone(), kv.clone(), &[]),
        Err(GeometryError::Empty(_))
    ));
    assert!(matches!(
        BSplineSurface::try_new(ku.clone(), kv.clone(), &[vec![], vec![]]),
        Err(GeometryError::Empty(_))
    ));
    assert_eq!(
        BSplineSurface::try_new(
            ku.clone(),
            kv.clone(),
            &[vec![p(0.0, 0.0), p(0.0, 1.0)], vec![p(1.0, 0.0)]]
        ),
        Err(GeometryError::Ragged {
            index: 1,
            len: 1,
            expected: 2
        })
    );
    assert_eq!(
        BSplineSurface::try_new(
            ku.clone(),
            kv.clone(),
            &[
                vec![p(0.0, 0.0), p(0.0, 1.0)],
                vec![p(1.0, 0.0), vec![1.0, 1.0]]
            ]
        ),
        Err(GeometryError::Ragged {
            index: 3,
            len: 2,
            expected: 3
        })
    );
    assert_eq!(
        BSplineSurface::try_new(
            ku.clone(),
            kv.clone(),
            &[
                vec![p(0.0, 0.0), p(0.0, 1.0)],
                vec![p(1.0, f64::INFINITY), p(1.0, 1.0)]
            ]
        ),
        Err(GeometryError::NotFinite {
            index: 2,
            coordinate: 1,
            value: f64::INFINITY
        })
    );
    let three_rows = [
        vec![p(0.0, 0.0), p(0.0, 1.0)],
        vec![p(0.5, 0.0), p(0.5, 1.0)],
        vec![p(1.0, 0.0), p(1.0, 1.0)],
    ];
    assert_eq!(
        BSplineSurface::try_new(ku.clone(), kv.clone(), &three_rows),
        Err(GeometryError::Knots {
            direction: "u ",
            source: KnotError::CountMismatch {
                len: 4,
                n_control: 3,
                degree: 1,
                expected: 5
            }
        })
    );
    let kv3 = KnotVector::uniform(2, 3).unwrap();
    assert_eq!(
        BSplineSurface::try_new(
            ku.clone(),
            kv3,
            &[
                vec![p(0.0, 0.0), p(0.0, 1.0)],
                vec![p(1.0, 0.0), p(1.0, 1.0)]
            ]
        ),
        Err(GeometryError::Knots {
            direction: "v ",
            source: KnotError::CountMismatch {
                len: 6,
                n_control: 2,
                degree: 2,
                expected: 5
            }
        })
    );
    assert!(matches!(
        BSplineSurface::from_flat(ku, kv, 3, 2, 2, vec![0.0; 11]),
        Err(GeometryError::Empty(_))
    ));
}

#[test]
fn accessors_and_corners() {
    let (ku, kv) = bilinear();
    let net = vec![
        vec![vec![0.0, 0.0, 1.0], vec![0.0, 1.0, 2.0]],
        vec![vec![1.0, 0.0, 3.0], vec![1.0, 1.0, 4.0]],
    ];
    let s = BSplineSurface::try_new(ku, kv, &net).unwrap();
    assert_eq!((s.degree(), s.n_control(), s.dim()), ((1, 1), (2, 2), 3));
    assert_eq!(s.control_net(), net);
    assert_eq!(s.control_point(1, 0), &[1.0, 0.0, 3.0]);
    // Clamped in both directions: corners are interpolated.
    assert_eq!(s.point(0.0, 0.0), net[0][0]);
    assert_eq!(s.point(0.0, 1.0), net[0][1]);
    assert_eq!(s.point(1.0, 0.0), net[1][0]);
    assert_eq!(s.point(1.0, 1.0), net[1][1]);
    // Bilinear: the centre is the mean of the corners.
    assert_eq!(s.point(0.5, 0.5), vec![0.5, 0.5, 2.5]);
}

proptest! {
    #![proptest_config(config(64))]

    /// `S(u, v) = sum_ij N_i(u) N_j(v) P_ij`, with the bases from the Cox-de Boor definition.
    #[test]
    fn point_is_the_tensor_basis_sum(s in surface(3, 1..=4)) {
        let (nu, nv) = s.n_control();
        let (p, q) = s.degree();
        let scale = max_abs(s.control_flat());
        for (u, v) in grid(&s) {
            let mut want = vec![0.0; 3];
            for i in 0..nu {
                let a = cox_de_boor(s.knots_u().knots(), i, p, u);
                for j in 0..nv {
                    let b = cox_de_boor(s.knots_v().knots(), j, q, v);
                    for (w, x) in want.iter_mut().zip(s.control_point(i, j)) {
                        *w += a * b * x;
                    }
                }
            }
            let tol = 16.0 * (p + q + 2) as f64 * EPS * scale;
            prop_assert!(dist(&s.point(u, v), &want) <= tol);
        }
    }

    /// Partial derivatives `d^(k+l) S / du^k dv^l` for `k + l <= p + q` against central
    /// differences of `(k-1, l)` along u and of `(k, l-1)` along v, inside spans.
    ///
    /// Tolerance (`central_difference_tolerance`): truncation `h^2/6` times the bound of the
    /// partial three orders up in the difference direction (the derivative net of that
    /// order), rounding `16 (p+1)(q+1)` eps times the size of the terms of the lower partial,
    /// `(p+1)(q+1) B^u_k B^v_l scale`, over `h`. Steps are `1e-4` of the span.
    #[test]
    fn partials_match_finite_differences(s in surface(3, 1..=3)) {
        let (p, q) = s.degree();
        let order = p + q;
        let (du, dv) = (min_span(s.knots_u()), min_span(s.knots_v()));
        let scale = max_abs(s.control_flat());
        let size = |k: usize, l: usize| {
            ((p + 1) * (q + 1)) as f64 * basis_derivative_bound(p, k, du) * basis_derivative_bound(q, l, dv) * scale
        };
        let terms = 16.0 * ((p + 1) * (q + 1)) as f64 * EPS;
        for (u, (ua, ub)) in interior_samples(s.knots_u()) {
            for (v, (va, vb)) in interior_samples(s.knots_v()) {
                let (hu, hv) = (1e-4 * (ub - ua), 1e-4 * (vb - va));
                let at = s.partials(u, v, order);
                let (up, um) = (s.partials(u + hu, v, order), s.partials(u - hu, v, order));
                let (vp, vm) = (s.partials(u, v + hv, order), s.partials(u, v - hv, order));
                for k in 0..=order {
                    for l in 0..=order - k {
                        if k > 0 {
                            let fd: Vec<f64> = up[k - 1][l].iter().zip(&um[k - 1][l]).map(|(a, b)| (a - b) / (2.0 * hu)).collect();
                            let tol = central_difference_tolerance(hu, partial_bound(&s, k + 2, l), terms * size(k - 1, l));
                            let err = dist(&fd, &at[k][l]);
                            prop_assert!(err <= tol, "d/du of ({}, {}) at ({}, {}): error {:e} > {:e}", k - 1, l, u, v, err, tol);
                        }
                        if l > 0 {
                            let fd: Vec<f64> = vp[k][l - 1].iter().zip(&vm[k][l - 1]).map(|(a, b)| (a - b) / (2.0 * hv)).collect();
                            let tol = central_difference_tolerance(hv, partial_bound(&s, k, l + 2), terms * size(k, l - 1));
                            let err = dist(&fd, &at[k][l]);
                            prop_assert!(err <= tol, "d/dv of ({}, {}) at ({}, {}): error {:e} > {:e}", k, l - 1, u, v, err, tol);
                        }
                    }
                }
                // Entries with k + l > order are zero, and so are partials beyond the degrees.
                let high = s.partials(u, v, order + 1);
                prop_assert!(high[p + 1][0].iter().chain(&high[0][q + 1]).all(|&x| x == 0.0));
                prop_assert!(at.len() == order + 1 && at.iter().all(|r| r.len() == order + 1));
            }
        }
    }

    /// `partials(., ., 0)[0][0]` is the point; entries above the order are zero.
    #[test]
    fn partials_layout(s in surface(2, 1..=3), fu in 0.0f64..=1.0, fv in 0.0f64..=1.0) {
        let (ua, ub) = s.knots_u().domain();
        let (va, vb) = s.knots_v().domain();
        let (u, v) = (ua + fu * (ub - ua), va + fv * (vb - va));
        let d = s.partials(u, v, 2);
        prop_assert_eq!(&d[0][0], &s.point(u, v));
        for k in 0..=2 {
            for l in 0..=2 {
                if k + l > 2 {
                    prop_assert!(d[k][l].iter().all(|&x| x == 0.0));
                }
            }
        }
    }

    /// The normal is `S_u x S_v` (from `partials`), the unit normal its direction.
    #[test]
    fn normal_is_the_cross_product(s in surface(3, 1..=4)) {
        let scale = max_abs(s.control_flat());
        for (u, v) in grid(&s) {
            let d = s.partials(u, v, 1);
            let (a, b) = (&d[1][0], &d[0][1]);
            let want = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
            let n = s.normal(u, v).unwrap();
            // Same products of the same partials: rounding of one cross product.
            let tol = 4.0 * EPS * max_abs(a) * max_abs(b);
            prop_assert!(dist(&n, &want) <= tol);
            // The normal is orthogonal to both partials.
            let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>();
            let len = dot(&n, &n).sqrt();
            prop_assert!(dot(&n, a).abs() <= 16.0 * EPS * len * max_abs(a) + 1e-300);
            prop_assert!(dot(&n, b).abs() <= 16.0 * EPS * len * max_abs(b) + 1e-300);
            match s.unit_normal(u, v).unwrap() {
                Some(m) => {
                    prop_assert!((dot(&m, &m) - 1.0).abs() <= 8.0 * EPS);
                    prop_assert!(dist(&m, &n.map(|x| x / len)) <= 8.0 * EPS);
                }
                None => prop_assert_eq!(len, 0.0),
            }
            let _ = scale;
        }
    }

    /// `transposed` swaps the parameters: `T(v, u) = S(u, v)`, partials swap indices,
    /// transposing twice gives the surface back exactly.
    #[test]
    fn transposed_swaps_u_and_v(s in surface(3, 1..=4)) {
        let t = s.transposed();
        prop_assert_eq!(&t.transposed(), &s);
        prop_assert_eq!(t.knots_u(), s.knots_v());
        prop_assert_eq!(t.knots_v(), s.knots_u());
        let (nu, nv) = s.n_control();
        prop_assert_eq!(t.n_control(), (nv, nu));
        prop_assert_eq!(t.degree(), (s.degree().1, s.degree().0));
        for i in 0..nu {
            for j in 0..nv {
                prop_assert_eq!(t.control_point(j, i), s.control_point(i, j));
            }
        }
        let scale = max_abs(s.control_flat());
        let (p, q) = s.degree();
        for (u, v) in grid(&s) {
            // The sums run in another order: 16 (p + q + 2) eps scale.
            prop_assert!(dist(&t.point(v, u), &s.point(u, v)) <= 16.0 * (p + q + 2) as f64 * EPS * scale);
            let (ds, dt) = (s.partials(u, v, 1), t.partials(v, u, 1));
            let tol = SAME_GEOMETRY * scale * basis_derivative_bound(p.max(q), 1, min_span(s.knots_u()).min(min_span(s.knots_v())));
            prop_assert!(dist(&ds[1][0], &dt[0][1]) <= tol);
            prop_assert!(dist(&ds[0][1], &dt[1][0]) <= tol);
        }
    }

    /// Refinement along u or v leaves the surface unchanged and the other knot vector alone.
    #[test]
    fn refinement_keeps_the_surface(s in surface(3, 1..=4), fs in prop::collection::vec(0.01f64..0.99, 1..5), along_u in any::<bool>()) {
        let (dir, k, other) = if along_u { (Direction::U, s.knots_u(), s.knots_v()) } else { (Direction::V, s.knots_v(), s.knots_u()) };
        let (a, b) = k.domain();
        let x: Vec<f64> = fs.iter().map(|f| a + f * (b - a)).collect();
        let ok = x.iter().all(|v| k.multiplicity(*v) + x.iter().filter(|w| *w == v).count() <= k.degree());
        prop_assume!(ok);
        let r = s.refine(dir, &x).unwrap();
        let (rk, rother) = if along_u { (r.knots_u(), r.knots_v()) } else { (r.knots_v(), r.knots_u()) };
        prop_assert_eq!(rother, other);
        prop_assert_eq!(rk.knots().len(), k.knots().len() + x.len());
        let (nu, nv) = s.n_control();
        let want = if along_u { (nu + x.len(), nv) } else { (nu, nv + x.len()) };
        prop_assert_eq!(r.n_control(), want);
        assert_same_surface(&s, &r)?;
        // Errors are those of curves.
        prop_assert_eq!(s.refine(dir, &[b]), Err(GeometryError::OutsideDomain { value: b, start: a, end: b }));
    }

    /// Elevation by t along u or v: unchanged surface, multiplicities + t in that direction.
    #[test]
    fn elevation_keeps_the_surface(s in surface(3, 1..=3), t in 1usize..=3, along_u in any::<bool>()) {
        let dir = if along_u { Direction::U } else { Direction::V };
        let e = s.elevate(dir, t);
        let (k, ek, other, eother) = if along_u {
            (s.knots_u(), e.knots_u(), s.knots_v(), e.knots_v())
        } else {
            (s.knots_v(), e.knots_v(), s.knots_u(), e.knots_u())
        };
        prop_assert_eq!(eother, other);
        prop_assert_eq!(ek.degree(), k.degree() + t);
        prop_assert_eq!(ek.breakpoints(), k.breakpoints());
        for x in k.breakpoints() {
            prop_assert_eq!(ek.multiplicity(x), k.multiplicity(x) + t);
        }
        assert_same_surface(&s, &e)?;
    }

    /// One Bezier patch per pair of non-empty spans, u-major, each reproducing the surface.
    #[test]
    fn bezier_patches_reproduce_the_surface(s in surface(3, 1..=4)) {
        let (p, q) = s.degree();
        let patches = s.bezier_patches();
        let (su, sv) = (spans(s.knots_u()), spans(s.knots_v()));
        prop_assert_eq!(patches.len(), su.len() * sv.len());
        let scale = max_abs(s.control_flat());
        for (n, patch) in patches.iter().enumerate() {
            prop_assert_eq!(patch.u, su[n / sv.len()]);
            prop_assert_eq!(patch.v, sv[n % sv.len()]);
            prop_assert_eq!(patch.degree, (p, q));
            prop_assert_eq!(patch.control.len(), (p + 1) * (q + 1) * 3);
            for fu in FRACTIONS.iter().chain(&[1.0]) {
                for fv in FRACTIONS.iter().chain(&[1.0]) {
                    let u = patch.u.0 + fu * (patch.u.1 - patch.u.0);
                    let v = patch.v.0 + fv * (patch.v.1 - patch.v.0);
                    let d = dist(&patch.point(u, v), &s.point(u, v));
                    prop_assert!(d <= SAME_GEOMETRY * scale, "({}, {}): {:e}", u, v, d);
                    prop_assert!(dist(&patch.point_local(*fu, *fv), &s.point(u, v)) <= SAME_GEOMETRY * scale);
                }
            }
            // Corner control points are corner points.
            prop_assert!(dist(patch.control_point(0, 0), &s.point(patch.u.0, patch.v.0)) <= SAME_GEOMETRY * scale);
            prop_assert!(dist(patch.control_point(p, 0), &s.point(patch.u.1, patch.v.0)) <= SAME_GEOMETRY * scale);
            prop_assert!(dist(patch.control_point(0, q), &s.point(patch.u.0, patch.v.1)) <= SAME_GEOMETRY * scale);
        }
    }
}

#[test]
fn normal_needs_three_dimensions() {
    let (ku, kv) = bilinear();
    for dim in [1, 2, 4] {
        let s = BSplineSurface::from_flat(
            ku.clone(),
            kv.clone(),
            dim,
            2,
            2,
            (0..4 * dim).map(|x| x as f64).collect(),
        )
        .unwrap();
        assert_eq!(
            s.normal(0.5, 0.5),
            Err(GeometryError::Dimension {
                expected: 3,
                got: dim
            })
        );
        assert_eq!(
            s.unit_normal(0.5, 0.5),
            Err(GeometryError::Dimension {
                expected: 3,
                got: dim
            })
        );
    }
}

#[test]
fn normal_of_a_plane_and_of_a_degenerate_surface() {
    let (ku, kv) = bilinear();
    // z = 0 plane spanned by 2x along u and 3y along v: S_u = (2, 0, 0), S_v = (0, 3, 0).
    let net = vec![
        vec![vec![0.0, 0.0, 0.0], vec![0.0, 3.0, 0.0]],
        vec![vec![2.0, 0.0, 0.0], vec![2.0, 3.0, 0.0]],
    ];
    let s = BSplineSurface::try_new(ku.clone(), kv.clone(), &net).unwrap();
    // The partials are sums of basis derivatives times points: a few eps of their size.
    let n = s.normal(0.3, 0.8).unwrap();
    assert!(dist(&n, &[0.0, 0.0, 6.0]) <= 16.0 * EPS * 6.0, "{n:?}");
    let m = s.unit_normal(0.3, 0.8).unwrap().unwrap();
    assert!(dist(&m, &[0.0, 0.0, 1.0]) <= 4.0 * EPS, "{m:?}");
    // All control points equal: S_u = S_v = 0, no unit normal.
    let flat = BSplineSurface::from_flat(ku, kv, 3, 2, 2, vec![1.0; 12]).unwrap();
    assert_eq!(flat.normal(0.5, 0.5).unwrap(), [0.0, 0.0, 0.0]);
    assert_eq!(flat.unit_normal(0.5, 0.5).unwrap(), None);
}

/// A NaN parameter is not a panic: it gives NaN points, partials and normals.
#[test]
fn nan_parameter_gives_nan() {
    let (ku, kv) = bilinear();
    let s = BSplineSurface::from_flat(ku, kv, 3, 2, 2, (0..12).map(f64::from).collect()).unwrap();
    assert!(s.point(f64::NAN, 0.5).iter().all(|x| x.is_nan()));
    assert!(s.point(0.5, f64::NAN).iter().all(|x| x.is_nan()));
    assert!(s.partials(f64::NAN, f64::NAN, 1)[1][0]
        .iter()
        .all(|x| x.is_nan()));
    assert!(s.normal(f64::NAN, 0.5).unwrap().iter().all(|x| x.is_nan()));
}
