//! The shape model reproduces its population, its modes are orthonormal in the metric of
//! the covariance, and alignment removes rigid motions.

mod common;

use common::*;
use splinessm_covariance::align::AlignOptions;
use splinessm_covariance::mass::mass_matrix;
use splinessm_covariance::model::{curve_model, ModelGeometry, ModelOptions};
use splinessm_covariance::*;

fn analytic() -> ModelOptions {
    ModelOptions {
        covariance: CovarianceOptions {
            formulation: Formulation::I,
            method: Some(Method::Analytic),
            points: None,
            tolerance: splinessm_covariance::DEFAULT_TOLERANCE,
            par: Par::Seq,
        },
        align: None,
        max_modes: None,
    }
}

#[test]
fn model_reproduces_each_shape_and_modes_are_orthonormal() {
    let mut rng = Rng(21);
    let first = random_curve(&mut rng, 2, 6, 2);
    let curves: Vec<_> = (0..5)
        .map(|_| {
            first
                .map_control(2, |s, d| {
                    d.iter_mut()
                        .zip(s)
                        .for_each(|(d, s)| *d = s + rng.uniform() - 0.5)
                })
                .unwrap()
        })
        .collect();
    let pop = CurvePopulation::try_new(curves.clone(), vec![]).unwrap();
    let model = curve_model(&pop, &analytic()).unwrap();
    assert_eq!(model.n_modes(), 4, "nS - 1 nonzero modes");
    for (i, c) in curves.iter().enumerate() {
        let rebuilt = model.synthesize_flat(&model.scores[i]);
        for (a, b) in rebuilt.iter().zip(c.control_flat()) {
            assert!((a - b).abs() < 1e-12, "shape {i}: {a} vs {b}");
        }
    }
    let ModelGeometry::Curves { mean, modes } = &model.geometry else {
        panic!("curves")
    };
    let m = mass_matrix(mean.knots()).unwrap();
    let n = mean.n_control();
    for (a, pa) in modes.iter().enumerate() {
        for (b, pb) in modes.iter().enumerate() {
            let mut g = 0.0;
            for j in 0..n {
                for k in 0..n {
                    for c in 0..2 {
                        g +=
                            pa.control_flat()[j * 2 + c] * m[(j, k)] * pb.control_flat()[k * 2 + c];
                    }
                }
            }
            let want = if a == b { 1.0 } else { 0.0 };
            assert!((g - want).abs() < 1e-10, "<phi_{a}, phi_{b}> = {g}");
        }
    }
}

#[test]
fn alignment_removes_rotation_and_translation() {
    let mut rng = Rng(22);
    let base = random_curve(&mut rng, 3, 7, 2);
    let moved: Vec<_> = (0..4)
        .map(|k| {
            let (c, s) = ((k as f64 * 0.9).cos(), (k as f64 * 0.9).sin());
            base.map_control(2, |p, d| {
                d[0] = c * p[0] - s * p[1] + k as f64;
                d[1] = s * p[0] + c * p[1] - 3.0;
            })
            .unwrap()
        })
        .collect();
    let pop = CurvePopulation::try_new(moved, vec![]).unwrap();
    let plain = curve_model(&pop, &analytic()).unwrap();
    assert!(plain.eigenvalues[0] > 1e-3);
    let aligned = curve_model(
        &pop,
        &ModelOptions {
            align: Some(AlignOptions::default()),
            ..analytic()
        },
    )
    .unwrap();
    let total: f64 = aligned.eigenvalues.iter().sum();
    assert!(
        total < 1e-20,
        "rigid copies leave no variance after alignment: {total:e}"
    );
}
