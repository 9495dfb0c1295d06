//! One reparameterization common to every shape (eq. 35-37 with `R_i = R`): formulation II
//! does not change, formulation I does (Sec. 6.3, Fig. 11-12), on seeded random curve
//! populations with random reparameterizations.
//!
//! Formulation II: the substitution `s = R(u)` turns eq. 46 into eq. 12 of the original
//! shapes, because the Jacobian of the mean of `S_i(R(u))` is `|J(R(u))| R'(u)` and both
//! integrals gain the same `R'`. Here both sides are Gauss quadratures (on the original
//! knots, and on the union of `R`'s knots and the inverse-mapped shape knots, eq. 45) with
//! 30 points per span, so they agree to the quadrature's accuracy. Measured: at most
//! 1.2e-14 relative over the 12 populations; the test requires 1e-10.
//!
//! Formulation I integrates over the parameter, so `R'` stays in it as a weight: the
//! covariance changes. Measured: by 3.2e-2 relative at least; the test requires 1e-3. It
//! also checks the reparameterized value against Gauss with Table 2's exact count, so that
//! the change is the closed form's (eq. 44) and not an artefact of it.

mod common;

use common::*;
use splinessm_covariance::*;
use splinessm_stats::frobenius_norm;

fn opts(formulation: Formulation, method: Method, points: Option<usize>) -> CovarianceOptions {
    CovarianceOptions {
        formulation,
        method: Some(method),
        points,
        tolerance: splinessm_covariance::DEFAULT_TOLERANCE,
        par: Par::Seq,
    }
}

/// `|A - B|_F / |A|_F`.
fn rel(a: &faer::Mat<f64>, b: &faer::Mat<f64>) -> f64 {
    frobenius_norm((a - b).as_ref()) / frobenius_norm(a.as_ref())
}

#[test]
fn common_reparameterization_leaves_formulation_ii_and_changes_formulation_i() {
    let mut rng = Rng(51);
    let mut smallest_change = f64::INFINITY;
    let mut largest_ii = 0.0f64;
    for trial in 0..12 {
        let ns = rng.range(3, 6);
        let dim = 2 + trial % 2;
        // One degree per population, random knots per curve; control points scattered
        // around a line keep the mean's speed away from 0.
        let p = rng.range(1, 3);
        let n = rng.range(p + 2, p + 6);
        let curves: Vec<_> = (0..ns).map(|_| random_curve(&mut rng, p, n, dim)).collect();
        let d = rng.range(1, 3);
        let nr = rng.range(d + 1, d + 4);
        let r = random_reparam(&mut rng, d, nr);
        let plain = CurvePopulation::try_new(curves.clone(), vec![]).unwrap();
        let moved = CurvePopulation::try_new(curves, vec![Some(r); ns]).unwrap();

        let gauss_ii = opts(Formulation::II, Method::Gauss, Some(30));
        let a = curve_covariance(&plain, &gauss_ii)
            .unwrap()
            .matrix(Par::Seq);
        let b = curve_covariance(&moved, &gauss_ii)
            .unwrap()
            .matrix(Par::Seq);
        let e = rel(&a, &b);
        largest_ii = largest_ii.max(e);
        assert!(e < 1e-10, "trial {trial}: formulation II changed by {e:e}");

        let analytic = opts(Formulation::I, Method::Analytic, None);
        let a = curve_covariance(&plain, &analytic)
            .unwrap()
            .matrix(Par::Seq);
        let b = curve_covariance(&moved, &analytic)
            .unwrap()
            .matrix(Par::Seq);
        let change = rel(&a, &b);
        smallest_change = smallest_change.min(change);
        assert!(
            change > 1e-3,
            "trial {trial}: formulation I changed by only {change:e}"
        );
        // The reparameterized value is the closed form's (eq. 44), not an artefact of it.
        let g = curve_covariance(&moved, &opts(Formulation::I, Method::Gauss, None))
            .unwrap()
            .matrix(Par::Seq);
        assert!(rel(&b, &g) < 1e-12, "trial {trial}: eq. 44 vs Gauss");
    }
    println!("largest FII change {largest_ii:e}, smallest FI change {smallest_change:e}");
}
