//! An independent oracle: the `curvo` NURBS library (all weights 1, i.e. B-splines).
//! Points, derivatives, knot refinement, degree elevation and Bezier decomposition of
//! random curves, and points, partials and normals of random surfaces, to `1e-12` times
//! the control point scale (times the derivative size for derivatives).
//!
//! Degree elevation is not compared: curvo 0.3's `try_elevate_degree` returns knot vectors
//! with stale trailing entries (e.g. `[0,0,0,.5,.5,.5,0,0,0]` for a line on `[0, .5]`) and
//! overflows on some inputs, so it is no oracle; `elevate.rs` checks elevation by geometry.

mod common;

use common::*;
use curvo::prelude::{Decompose, NurbsCurve2D, NurbsCurve3D, NurbsSurface3D};
use nalgebra::{Point3, Point4};
use proptest::prelude::*;
use splinessm_geometry::{BSplineCurve, BSplineSurface};

fn to_curvo_2d(c: &BSplineCurve) -> NurbsCurve2D<f64> {
    let pts = c
        .control_points()
        .iter()
        .map(|p| Point3::new(p[0], p[1], 1.0))
        .collect();
    NurbsCurve2D::try_new(c.degree(), pts, c.knots().knots().to_vec()).unwrap()
}

fn to_curvo_3d(c: &BSplineCurve) -> NurbsCurve3D<f64> {
    let pts = c
        .control_points()
        .iter()
        .map(|p| Point4::new(p[0], p[1], p[2], 1.0))
        .collect();
    NurbsCurve3D::try_new(c.degree(), pts, c.knots().knots().to_vec()).unwrap()
}

fn to_curvo_surface(s: &BSplineSurface) -> NurbsSurface3D<f64> {
    let net = s
        .control_net()
        .iter()
        .map(|row| {
            row.iter()
                .map(|p| Point4::new(p[0], p[1], p[2], 1.0))
                .collect()
        })
        .collect();
    let (p, q) = s.degree();
    NurbsSurface3D::new(
        p,
        q,
        s.knots_u().knots().to_vec(),
        s.knots_v().knots().to_vec(),
        net,
    )
}

/// Homogeneous control points of a curvo curve, dehomogenized (weights are 1).
fn curvo_control<const D: usize>(pts: impl Iterator<Item = Vec<f64>>) -> Vec<f64> {
    pts.flat_map(|p| {
        assert_eq!(p[D], 1.0, "weights stay 1");
        p[..D].to_vec()
    })
    .collect()
}

proptest! {
    #![proptest_config(config(128))]

    /// Points of random 2-D and 3-D curves.
    #[test]
    fn curve_points(c2 in curve(2, 1..=5), c3 in curve(3, 1..=5)) {
        let (o2, o3) = (to_curvo_2d(&c2), to_curvo_3d(&c3));
        let s2 = max_abs(c2.control_flat());
        for u in samples(c2.knots()) {
            let q = o2.point_at(u);
            prop_assert!(dist(&c2.point(u), &[q.x, q.y]) <= SAME_GEOMETRY * s2, "u = {}", u);
        }
        let s3 = max_abs(c3.control_flat());
        for u in samples(c3.knots()) {
            let q = o3.point_at(u);
            prop_assert!(dist(&c3.point(u), &[q.x, q.y, q.z]) <= SAME_GEOMETRY * s3, "u = {}", u);
        }
    }

    /// Derivatives of orders 1..=p (curvo's rational derivatives with unit weights), to
    /// `1e-12` times the derivative net bound of each order.
    #[test]
    fn curve_derivatives(c in curve(3, 1..=5)) {
        let o = to_curvo_3d(&c);
        let p = c.degree();
        for (u, _) in interior_samples(c.knots()) {
            let ours = c.derivatives(u, p);
            let theirs = o.rational_derivatives(u, p);
            for k in 0..=p {
                let t = &theirs[k];
                let tol = SAME_GEOMETRY * derivative_bound(&c, k).max(max_abs(c.control_flat()));
                prop_assert!(dist(&ours[k], &[t.x, t.y, t.z]) <= tol, "order {} at u = {}", k, u);
            }
        }
    }

    /// Knot refinement gives curvo's knots and control points.
    #[test]
    fn curve_refinement(c in curve(2, 1..=5), fs in prop::collection::vec(0.01f64..0.99, 1..8)) {
        let (a, b) = c.knots().domain();
        let mut x: Vec<f64> = fs.iter().map(|f| a + f * (b - a)).collect();
        x.sort_by(f64::total_cmp);
        let ok = x.iter().all(|v| c.knots().multiplicity(*v) + x.iter().filter(|w| *w == v).count() <= c.degree());
        prop_assume!(ok);
        let ours = c.refine(&x).unwrap();
        let mut theirs = to_curvo_2d(&c);
        theirs.try_refine_knot(x.clone()).unwrap();
        prop_assert_eq!(ours.knots().knots(), theirs.knots().as_slice());
        let tc = curvo_control::<2>(theirs.control_points().iter().map(|p| vec![p.x, p.y, p.z]));
        let scale = max_abs(c.control_flat());
        prop_assert!(dist(ours.control_flat(), &tc) <= SAME_GEOMETRY * scale);
    }

    /// Bezier pieces have curvo's Bezier segments' control points.
    #[test]
    fn curve_bezier_decomposition(c in curve(3, 1..=5)) {
        let ours = c.bezier_pieces();
        let theirs = to_curvo_3d(&c).try_decompose().unwrap();
        prop_assert_eq!(ours.len(), theirs.len());
        let scale = max_abs(c.control_flat());
        for (piece, seg) in ours.iter().zip(&theirs) {
            let tc = curvo_control::<3>(seg.control_points().iter().map(|p| vec![p.x, p.y, p.z, p.w]));
            prop_assert!(dist(&piece.control, &tc) <= SAME_GEOMETRY * scale);
            prop_assert_eq!(seg.knots_domain(), (piece.start, piece.end));
        }
    }

    /// Points, first partials and normals of random 3-D surfaces.
    #[test]
    fn surface_points_partials_normals(s in surface(3, 1..=4)) {
        let o = to_curvo_surface(&s);
        let scale = max_abs(s.control_flat());
        let (su, sv) = (samples(s.knots_u()), samples(s.knots_v()));
        for &u in &su {
            for &v in &sv {
                let q = o.point_at(u, v);
                prop_assert!(dist(&s.point(u, v), &[q.x, q.y, q.z]) <= SAME_GEOMETRY * scale, "({}, {})", u, v);
            }
        }
        let (bu, bv) = (partial_bound(&s, 1, 0), partial_bound(&s, 0, 1));
        for (u, _) in interior_samples(s.knots_u()) {
            for (v, _) in interior_samples(s.knots_v()) {
                let ours = s.partials(u, v, 1);
                let theirs = o.rational_derivatives(u, v, 1);
                let (tu, tv) = (&theirs[1][0], &theirs[0][1]);
                prop_assert!(dist(&ours[1][0], &[tu.x, tu.y, tu.z]) <= SAME_GEOMETRY * bu.max(scale));
                prop_assert!(dist(&ours[0][1], &[tv.x, tv.y, tv.z]) <= SAME_GEOMETRY * bv.max(scale));
                let n = o.normal_at(u, v);
                prop_assert!(dist(&s.normal(u, v).unwrap(), &[n.x, n.y, n.z]) <= 2.0 * SAME_GEOMETRY * bu.max(scale) * bv.max(scale));
            }
        }
    }
}
