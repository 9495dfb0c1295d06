//! Surfaces under reparameterization: Gauss quadrature on the spans of the reparameterization
//! and of the shapes (Sec. 4.2.1: no closed form, and no count is exact in general), as the
//! number of points per span grows, on the plane-bump population (Fig. 6) with one
//! reparameterization per shape. Errors are `|C_n - C_ref|_F / |C_ref|_F`.
//!
//! Two kinds of reparameterization, because they converge in two different ways
//! (`splinessm study surface` prints the whole tables; docs/reparameterization.md):
//!
//! * *cell-preserving* ([`splinessm_paper::cellwise_reparam`]): `R_i` has the shapes' knots and maps every knot
//!   rectangle onto itself, so `S_i(R_i(u, v))` is one polynomial on each cell of the rule.
//!   Formulation I is then exact with `(p + q) d + 1` points per direction (the integrand
//!   has degree `2 (p + q) d` in each variable, because both components of `R` depend on
//!   both variables); Table 2's `p d + 1` is not enough. Formulation II converges
//!   geometrically. Measured: FI error 1e-15 from 6 points (it is exact at 9), FII 1.5e-8
//!   at 6, 3.4e-11 at 8 and 7e-14 from 11 points; the test requires FI < 1e-12 at 9, FII
//!   < 1e-8 at 8 and < 1e-11 at 12.
//! * *smooth* ([`splinessm_paper::smooth_reparam`]): a smooth perturbation of the identity on its own 4 x 4 spans.
//!   The shapes' knot lines, mapped back through `R_i`, are curves that cut the rule's
//!   cells, and `S_i` is only C^1 across them: Gauss converges algebraically (about `n^-3`
//!   for FI, `n^-2` for FII), not geometrically. Measured against 24 points, at 2, 4, 8 and
//!   12 points: FI 3.0e-3, 1.2e-4, 8.9e-6, 3.2e-6; FII 3.4e-3, 1.1e-4, 8.9e-5, 1.9e-5. The
//!   test requires the error to fall along these counts and to be below 1e-5 (FI) and
//!   6e-5 (FII) at 12 points, a margin of 3. An error of 1e-8 by about 12 points is out of reach
//!   for this kind: only the cell-preserving kind gets there.
//!
//! A reparameterization common to every shape leaves formulation II unchanged for surfaces
//! too (measured 1.3e-14 with 16 points and the cell-preserving kind; required 1e-10),
//! while formulation I changes (measured 1.9e-2; required 1e-3).

use splinessm_covariance::*;
use splinessm_paper::{cellwise_reparam, smooth_reparam};
use splinessm_stats::frobenius_norm;

fn gauss(formulation: Formulation, points: usize) -> CovarianceOptions {
    CovarianceOptions {
        formulation,
        method: Some(Method::Gauss),
        points: Some(points),
        tolerance: splinessm_covariance::DEFAULT_TOLERANCE,
        par: Par::Seq,
    }
}

/// `|A - B|_F / |A|_F`.
fn rel(a: &faer::Mat<f64>, b: &faer::Mat<f64>) -> f64 {
    frobenius_norm((a - b).as_ref()) / frobenius_norm(a.as_ref())
}

fn plane_bump() -> Vec<splinessm_geometry::BSplineSurface> {
    splinessm_paper::plane_bump(4).unwrap()
}

#[test]
fn cell_preserving_reparameterizations_converge_geometrically() {
    let surfaces = plane_bump();
    let knots = surfaces[0].knots_u().clone();
    let reparams: Vec<_> = (0..4)
        .map(|k| cellwise_reparam(&knots, k, 4, 0.04).unwrap())
        .collect();
    // Every knot line is kept on itself (to rounding).
    for r in &reparams {
        for &t in &knots.breakpoints() {
            for x in [0.1, 0.37, 0.8] {
                assert!((r.eval(t, x)[0] - t).abs() < 1e-15);
                assert!((r.eval(x, t)[1] - t).abs() < 1e-15);
            }
        }
    }
    let pop =
        SurfacePopulation::try_new(surfaces, reparams.into_iter().map(Some).collect()).unwrap();
    let at = |f, n| {
        surface_covariance(&pop, &gauss(f, n))
            .unwrap()
            .matrix(Par::Seq)
    };

    let reference = at(Formulation::I, 24);
    let (p, q, d) = (2, 2, 2);
    let exact = rel(&reference, &at(Formulation::I, (p + q) * d + 1));
    assert!(exact < 1e-12, "FI with (p + q) d + 1 points: {exact:e}");
    let table2 = rel(&reference, &at(Formulation::I, p * d + 1));
    assert!(
        table2 > 1e-12,
        "FI with p d + 1 points should not be exact: {table2:e}"
    );

    let reference = at(Formulation::II, 24);
    let errors: Vec<f64> = (3..=9)
        .map(|n| rel(&reference, &at(Formulation::II, n)))
        .collect();
    for w in errors.windows(2) {
        assert!(
            w[1] < w[0],
            "FII errors should fall with the points: {errors:?}"
        );
    }
    assert!(errors[5] < 1e-8, "FII with 8 points: {errors:?}");
    let twelve = rel(&reference, &at(Formulation::II, 12));
    assert!(twelve < 1e-11, "FII with 12 points: {twelve:e}");
}

#[test]
fn smooth_reparameterizations_converge_algebraically() {
    let reparams = (0..4)
        .map(|k| Some(smooth_reparam(k, 4, 0.06).unwrap()))
        .collect();
    let pop = SurfacePopulation::try_new(plane_bump(), reparams).unwrap();
    for f in [Formulation::I, Formulation::II] {
        let at = |n| {
            surface_covariance(&pop, &gauss(f, n))
                .unwrap()
                .matrix(Par::Seq)
        };
        let reference = at(24);
        let errors: Vec<f64> = [2, 4, 8, 12]
            .iter()
            .map(|&n| rel(&reference, &at(n)))
            .collect();
        println!("{f:?}: errors at 2, 4, 8, 12 points {errors:?}");
        for w in errors.windows(2) {
            assert!(
                w[1] < w[0],
                "{f:?} errors should fall with the points: {errors:?}"
            );
        }
        let bound = if f == Formulation::I { 1e-5 } else { 6e-5 };
        assert!(errors[3] < bound, "{f:?} with 12 points: {errors:?}");
    }
}

#[test]
fn a_common_reparameterization_leaves_formulation_ii_of_surfaces() {
    let surfaces = plane_bump();
    let knots = surfaces[0].knots_u().clone();
    let r = cellwise_reparam(&knots, 1, 4, 0.04).unwrap();
    let plain = SurfacePopulation::try_new(surfaces.clone(), vec![]).unwrap();
    let moved = SurfacePopulation::try_new(surfaces, vec![Some(r); 4]).unwrap();
    let ii = gauss(Formulation::II, 16);
    let a = surface_covariance(&plain, &ii).unwrap().matrix(Par::Seq);
    let b = surface_covariance(&moved, &ii).unwrap().matrix(Par::Seq);
    let e = rel(&a, &b);
    let i = gauss(Formulation::I, 9);
    let change = rel(
        &surface_covariance(&plain, &i).unwrap().matrix(Par::Seq),
        &surface_covariance(&moved, &i).unwrap().matrix(Par::Seq),
    );
    println!("common reparameterization: FII changed by {e:e}, FI by {change:e}");
    assert!(e < 1e-10, "FII changed by {e:e}");
    assert!(change > 1e-3, "FI changed by only {change:e}");
}
