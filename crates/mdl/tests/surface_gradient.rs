//! The analytic gradient of a surface population's description length against central
//! finite differences (formulation I by Gauss and mid-point, formulation II by mid-point).

use splinessm_covariance::Formulation;
use splinessm_mdl::surface_objective::SurfaceObjective;
use splinessm_mdl::{Integration, SurfaceParam};

fn check(formulation: Formulation, integration: Integration) {
    let surfaces: Vec<_> = splinessm_paper::plane_bump(4).unwrap();
    let param = SurfaceParam::new((2, 2), (5, 5)).unwrap();
    let knots = (
        param.identity().knots_u().clone(),
        param.identity().knots_v().clone(),
    );
    let obj = SurfaceObjective::new(surfaces, knots, formulation, integration, 0.5).unwrap();
    let mut seed = 9u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.06
    };
    let base = param.identity_free();
    let xs: Vec<Vec<f64>> = (0..4)
        .map(|i| {
            base.iter()
                .map(|b| if i == 0 { *b } else { b + rnd() })
                .collect()
        })
        .collect();
    let dl = |xs: &[Vec<f64>]| {
        let r: Vec<_> = xs.iter().map(|x| param.reparam(x).unwrap()).collect();
        obj.evaluate(&r, false).description_length
    };
    let r: Vec<_> = xs.iter().map(|x| param.reparam(x).unwrap()).collect();
    let grad = obj.evaluate(&r, true).gradient.unwrap();
    let (nu, nv) = param.identity().n_coefficients();
    let (mut worst, mut norm) = (0.0f64, 0.0f64);
    for i in 1..4 {
        for a in 0..nu {
            for b in 0..nv {
                for c in 0..2 {
                    let Some(k) = param.free_index(a, b, c) else {
                        continue;
                    };
                    let h = 1e-6;
                    let (mut p, mut m) = (xs.clone(), xs.clone());
                    p[i][k] += h;
                    m[i][k] -= h;
                    let fd = (dl(&p) - dl(&m)) / (2.0 * h);
                    let an = grad[i][(a * nv + b) * 2 + c];
                    worst = worst.max((fd - an).abs());
                    norm = norm.max(fd.abs());
                }
            }
        }
    }
    assert!(norm > 1e-3, "non-trivial gradient");
    assert!(
        worst < 1e-5 * norm,
        "{formulation:?} {integration:?}: error {worst:e} vs {norm:e}"
    );
}

#[test]
fn formulation_i_gauss() {
    check(Formulation::I, Integration::Gauss(3));
}

#[test]
fn formulation_i_midpoint() {
    check(Formulation::I, Integration::Midpoint(15));
}

#[test]
fn formulation_ii_midpoint() {
    check(Formulation::II, Integration::Midpoint(15));
}

#[test]
fn formulation_ii_gauss() {
    check(Formulation::II, Integration::Gauss(3));
}
