//! The analytic gradient of the description length against central finite differences,
//! for both formulations and both rules, on the paper's line-bump population.

use splinessm_covariance::Formulation;
use splinessm_geometry::KnotVector;
use splinessm_mdl::{CurveObjective, CurveParam, Integration};

fn check(formulation: Formulation, integration: Integration, tol: f64) {
    let curves = splinessm_paper::line_bump(4).unwrap();
    let knots = KnotVector::uniform(2, 8).unwrap();
    let param = CurveParam::new(knots.clone());
    let obj = CurveObjective::new(curves, knots, formulation, integration, 0.05).unwrap();
    // Seeded, non-trivial reparameterizations (shape 0 stays the identity).
    let mut seed = 5u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.6
    };
    let zs: Vec<Vec<f64>> = (0..4)
        .map(|i| {
            (0..param.n_free())
                .map(|_| if i == 0 { 0.0 } else { rnd() })
                .collect()
        })
        .collect();
    let dl = |zs: &[Vec<f64>]| {
        let r: Vec<_> = zs.iter().map(|z| param.reparam(z).unwrap()).collect();
        obj.evaluate(&r, false).description_length
    };
    let reparams: Vec<_> = zs.iter().map(|z| param.reparam(z).unwrap()).collect();
    let ev = obj.evaluate(&reparams, true);
    let grad_b = ev.gradient.unwrap();
    let mut worst: f64 = 0.0;
    let mut norm: f64 = 0.0;
    for i in 1..4 {
        let gz = param.pull_back(&zs[i], &grad_b[i]);
        for j in 0..param.n_free() {
            let h = 1e-6;
            let mut a = zs.clone();
            let mut b = zs.clone();
            a[i][j] += h;
            b[i][j] -= h;
            let fd = (dl(&a) - dl(&b)) / (2.0 * h);
            worst = worst.max((fd - gz[j]).abs());
            norm = norm.max(fd.abs());
        }
    }
    assert!(norm > 1e-3, "the gradient is not trivially zero");
    assert!(
        worst <= tol * norm,
        "{formulation:?} {integration:?}: max error {worst:e} vs gradient size {norm:e}"
    );
}

#[test]
fn formulation_i_midpoint() {
    check(Formulation::I, Integration::Midpoint(19), 1e-6);
}

#[test]
fn formulation_ii_midpoint() {
    check(Formulation::II, Integration::Midpoint(19), 1e-6);
}

#[test]
fn formulation_i_gauss() {
    // Exact quadrature (Table 2: p d + 1 points): the moving rule changes nothing.
    check(Formulation::I, Integration::Gauss(5), 1e-6);
}

#[test]
fn formulation_ii_gauss() {
    // The rule's nodes move with the inverse-mapped knots; with enough points the integral,
    // and so its derivative, is resolved to well below the tolerance.
    check(Formulation::II, Integration::Gauss(12), 1e-5);
}
