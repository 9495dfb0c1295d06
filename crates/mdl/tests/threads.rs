//! The objective's per-shape loops run on rayon's pool for large problems: the value and
//! the gradient must not depend on the number of threads (each shape is computed alone and
//! the shapes are combined in order).

use splinessm_covariance::Formulation;
use splinessm_geometry::KnotVector;
use splinessm_mdl::{CurveObjective, CurveParam, Integration};

#[test]
fn one_thread_and_two_give_the_same_bits() {
    // 12 shapes x 2000 landmarks: above the work from which the loops go parallel.
    let curves = splinessm_paper::line_bump(12).unwrap();
    let knots = KnotVector::uniform(2, 8).unwrap();
    let param = CurveParam::new(knots.clone());
    let reparams: Vec<_> = (0..curves.len())
        .map(|i| {
            let z: Vec<f64> = (0..param.n_free())
                .map(|j| {
                    if i == 0 {
                        0.0
                    } else {
                        0.1 * ((i * 7 + j * 3) % 5) as f64 - 0.2
                    }
                })
                .collect();
            param.reparam(&z).unwrap()
        })
        .collect();
    for (formulation, integration) in [
        (Formulation::II, Integration::Midpoint(2000)),
        (Formulation::II, Integration::Gauss(40)),
        (Formulation::I, Integration::Gauss(40)),
    ] {
        let obj = CurveObjective::new(
            curves.clone(),
            knots.clone(),
            formulation,
            integration,
            0.05,
        )
        .unwrap();
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| obj.evaluate(&reparams, true))
        };
        let (a, b) = (run(1), run(2));
        assert_eq!(
            a.description_length, b.description_length,
            "{integration:?}"
        );
        assert_eq!(a.gradient, b.gradient, "{integration:?}");
        assert!(a.description_length.is_finite());
    }
}

#[test]
fn surfaces_too() {
    use splinessm_mdl::{optimize_surfaces, CurveOptions, Stopping};
    // 4 plane-bumps x 40 x 40 landmarks: above the work from which the loops go parallel.
    let surfaces = splinessm_paper::plane_bump(4).unwrap();
    let options = CurveOptions {
        formulation: Formulation::II,
        integration: Integration::Midpoint(40),
        reparam_coefficients: 5,
        stopping: Stopping {
            max_iterations: 3,
            ..Stopping::default()
        },
        ..CurveOptions::default()
    };
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| optimize_surfaces(surfaces.clone(), &options, &mut |_| {}).unwrap())
    };
    let (a, b) = (run(1), run(2));
    let values = |o: &splinessm_mdl::Optimization<_>| -> Vec<f64> {
        o.history.iter().map(|r| r.value).collect()
    };
    assert_eq!(values(&a), values(&b));
    assert_eq!(a.reparams, b.reparams);
    assert!(a.last.description_length < a.initial.description_length);
}
