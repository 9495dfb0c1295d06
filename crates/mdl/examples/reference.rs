//! Reference numbers of the optimizer and the covariance, printed to 17 significant digits:
//! the description lengths and iteration counts that the benchmarked optimizations reach
//! (`benches/optimize.rs`), and the covariance Frobenius norms of the paper's examples. Used
//! to check that a change of the engine leaves the results where they were
//! (docs/benchmarks.md). `cargo run --release -p splinessm-mdl --example reference`

use splinessm_covariance::{
    curve_covariance, surface_covariance, CovarianceOptions, CurvePopulation, Formulation, Method,
    Par, SurfacePopulation,
};
use splinessm_mdl::{optimize_curves, optimize_surfaces, CurveOptions, Integration, Stopping};
use splinessm_paper::PlaneBumpDesign;

fn report<R>(name: &str, out: &splinessm_mdl::Optimization<R>) {
    println!(
        "{name}: DL {:.16e} -> {:.16e}, {} iterations, {:?}",
        out.initial.description_length,
        out.last.description_length,
        out.history.len() - 1,
        out.termination
    );
}

fn curve_options(formulation: Formulation, integration: Integration, max: usize) -> CurveOptions {
    CurveOptions {
        formulation,
        integration,
        stopping: Stopping {
            max_iterations: max,
            ..Stopping::default()
        },
        ..CurveOptions::default()
    }
}

fn main() {
    let curves = splinessm_paper::line_bump(4).unwrap();
    for (name, formulation, integration) in [
        (
            "line-bump FII gauss 5",
            Formulation::II,
            Integration::Gauss(5),
        ),
        (
            "line-bump FII midpoint 19",
            Formulation::II,
            Integration::Midpoint(19),
        ),
        (
            "line-bump FI midpoint 19",
            Formulation::I,
            Integration::Midpoint(19),
        ),
        (
            "line-bump FI gauss 4",
            Formulation::I,
            Integration::Gauss(4),
        ),
    ] {
        let options = curve_options(formulation, integration, 5000);
        let out = optimize_curves(curves.clone(), &options, &mut |_| {}).unwrap();
        report(name, &out);
    }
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
        let options = curve_options(Formulation::II, Integration::Midpoint(128), 5000);
        let out = optimize_curves(curves, &options, &mut |_| {}).unwrap();
        report("hands FII midpoint 128", &out);
    } else {
        println!("hands: data not found at {}", hands.display());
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
    for (name, formulation, integration, max) in [
        (
            "plane-bump FII midpoint 31",
            Formulation::II,
            Integration::Midpoint(31),
            1000,
        ),
        (
            "plane-bump FII gauss 3",
            Formulation::II,
            Integration::Gauss(3),
            30,
        ),
        (
            "plane-bump FI gauss 3",
            Formulation::I,
            Integration::Gauss(3),
            30,
        ),
    ] {
        let options = CurveOptions {
            reparam_coefficients: 8,
            ..curve_options(formulation, integration, max)
        };
        let out = optimize_surfaces(surfaces.clone(), &options, &mut |_| {}).unwrap();
        report(name, &out);
    }
    // Covariance norms of the paper's examples.
    let opts = |formulation, method, points| CovarianceOptions {
        formulation,
        method: Some(method),
        points,
        tolerance: splinessm_covariance::DEFAULT_TOLERANCE,
        par: Par::Seq,
    };
    let r = splinessm_paper::line_bump_reparams();
    for (name, reparam) in [("identity", None), ("Ra", Some(r.ra)), ("Rb", Some(r.rb))] {
        let pop = CurvePopulation::try_new(curves.clone(), vec![reparam; 4]).unwrap();
        for (f, m, p) in [
            (Formulation::I, Method::Analytic, None),
            (Formulation::I, Method::Gauss, None),
            (Formulation::I, Method::Midpoint, Some(50)),
            (Formulation::II, Method::Gauss, Some(20)),
            (Formulation::II, Method::Gauss, None),
            (Formulation::II, Method::Midpoint, Some(50)),
        ] {
            let c = curve_covariance(&pop, &opts(f, m, p)).unwrap();
            println!(
                "line-bump {name} {f:?} {m:?} {p:?}: |C| = {:.16e}",
                c.frobenius(Par::Seq)
            );
        }
    }
    let quarter =
        CurvePopulation::try_new(splinessm_paper::quarter_circle_curves(), vec![]).unwrap();
    for (f, m, p) in [
        (Formulation::I, Method::Analytic, None),
        (Formulation::II, Method::Gauss, Some(20)),
        (Formulation::II, Method::Midpoint, Some(50)),
    ] {
        let c = curve_covariance(&quarter, &opts(f, m, p)).unwrap();
        println!(
            "quarter-circle cubics {f:?} {m:?} {p:?}: |C| = {:.16e}",
            c.frobenius(Par::Seq)
        );
    }
    let plane =
        SurfacePopulation::try_new(splinessm_paper::plane_bump(4).unwrap(), vec![]).unwrap();
    for (f, m, p) in [
        (Formulation::I, Method::Analytic, None),
        (Formulation::I, Method::Gauss, None),
        (Formulation::II, Method::Gauss, Some(20)),
        (Formulation::II, Method::Midpoint, Some(40)),
    ] {
        let c = surface_covariance(&plane, &opts(f, m, p)).unwrap();
        println!(
            "plane-bump {f:?} {m:?} {p:?}: |C| = {:.16e}",
            c.frobenius(Par::Seq)
        );
    }
    let reparams: Vec<_> = (0..4)
        .map(|k| Some(splinessm_paper::smooth_reparam(k, 6, 0.05).unwrap()))
        .collect();
    let pop =
        SurfacePopulation::try_new(splinessm_paper::plane_bump(4).unwrap(), reparams).unwrap();
    for (f, m, p) in [
        (Formulation::I, Method::Gauss, Some(6)),
        (Formulation::II, Method::Gauss, Some(6)),
        (Formulation::II, Method::Midpoint, Some(40)),
    ] {
        let c = surface_covariance(&pop, &opts(f, m, p)).unwrap();
        println!(
            "plane-bump reparameterized {f:?} {m:?} {p:?}: |C| = {:.16e}",
            c.frobenius(Par::Seq)
        );
    }
}
