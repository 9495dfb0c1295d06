//! Speed targets on this machine: line-bump FII to convergence (< 0.5 s), the
//! surface case (< 120 s). `cargo bench -p splinessm-mdl`.

use criterion::{criterion_group, criterion_main, Criterion};
use splinessm_covariance::Formulation;
use splinessm_mdl::{optimize_curves, optimize_surfaces, CurveOptions, Integration, Stopping};
use splinessm_paper::PlaneBumpDesign;

fn line_bump(c: &mut Criterion) {
    let curves = splinessm_paper::line_bump(4).unwrap();
    let mut group = c.benchmark_group("optimize");
    group.sample_size(10);
    for (name, integration) in [
        ("line-bump FII gauss", Integration::Gauss(5)),
        ("line-bump FII midpoint nP=19", Integration::Midpoint(19)),
    ] {
        let options = CurveOptions {
            formulation: Formulation::II,
            integration,
            stopping: Stopping {
                max_iterations: 5000,
                ..Stopping::default()
            },
            ..CurveOptions::default()
        };
        group.bench_function(name, |b| {
            b.iter(|| optimize_curves(curves.clone(), &options, &mut |_| {}).unwrap())
        });
    }
    let design = PlaneBumpDesign {
        n_control: 20,
        top_u: 6,
        top_v: 5,
        first_u: 3,
        first_v: 7,
        travel: 6.0,
        ..PlaneBumpDesign::PAPER
    };
    let surfaces = design.build(6).unwrap();
    let options = CurveOptions {
        formulation: Formulation::II,
        integration: Integration::Midpoint(31),
        reparam_coefficients: 8,
        stopping: Stopping {
            max_iterations: 1000,
            ..Stopping::default()
        },
        ..CurveOptions::default()
    };
    // The hands (data/), fitted as in docs/optimization.md, when the data is there.
    let hands =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/hands/hands.points.json");
    if let Ok(splinessm_io::Population::Points(shapes)) = splinessm_io::read_population(&hands) {
        let fit = splinessm_fit::CurveFitOptions {
            degree: 3,
            n_control: 24,
            ..splinessm_fit::CurveFitOptions::default()
        };
        let curves: Vec<_> = shapes
            .iter()
            .map(|s| splinessm_fit::fit_curve(&s.points, &fit).unwrap().curve)
            .collect();
        let options = CurveOptions {
            formulation: Formulation::II,
            integration: Integration::Midpoint(128),
            stopping: Stopping {
                max_iterations: 5000,
                ..Stopping::default()
            },
            ..CurveOptions::default()
        };
        group.bench_function("hands 40 x cubic 24, FII nP=128", |b| {
            b.iter(|| optimize_curves(curves.clone(), &options, &mut |_| {}).unwrap())
        });
    }
    group.bench_function("plane-bump 6 x 20x20, 8x8 reparam, FII nP=31x31", |b| {
        b.iter(|| optimize_surfaces(surfaces.clone(), &options, &mut |_| {}).unwrap())
    });
    group.finish();
}

criterion_group!(benches, line_bump);
criterion_main!(benches);
