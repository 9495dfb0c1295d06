//! Sec. 6.4.1 of the paper: line-bump correspondence optimization under several settings.
//! `cargo run --release -p splinessm-mdl --example line_bump`

use splinessm_covariance::Formulation;
use splinessm_mdl::{optimize_curves, CurveOptions, Integration, Stopping};

fn apex(curve: &splinessm_geometry::BSplineCurve) -> f64 {
    let n = 20000;
    (0..=n)
        .map(|j| j as f64 / n as f64)
        .max_by(|a, b| curve.point(*a)[1].total_cmp(&curve.point(*b)[1]))
        .unwrap()
}

fn main() {
    let curves = splinessm_paper::line_bump(4).unwrap();
    for formulation in [Formulation::I, Formulation::II] {
        for integration in [
            Integration::Midpoint(19),
            Integration::Midpoint(50),
            Integration::Gauss(4),
        ] {
            for lambda_cut in [None] {
                for max_iterations in [1000, 5000] {
                    let options = CurveOptions {
                        formulation,
                        integration,
                        lambda_cut,
                        stopping: Stopping {
                            max_iterations,
                            ..Stopping::default()
                        },
                        ..CurveOptions::default()
                    };
                    let out = optimize_curves(curves.clone(), &options, &mut |_| {}).unwrap();
                    let ap: Vec<f64> = curves
                        .iter()
                        .zip(&out.reparams)
                        .map(|(c, r)| r.inverse(apex(c)))
                        .collect();
                    let spread = ap.iter().cloned().fold(f64::MIN, f64::max)
                        - ap.iter().cloned().fold(f64::MAX, f64::min);
                    println!(
                        "{formulation:?} {integration:?} cut {:.3e} it<={max_iterations}: DL {:.3} -> {:.3} in {} it ({:?}), {:.3} s, apex spread {spread:.4}",
                        out.lambda_cut,
                        out.initial.description_length,
                        out.last.description_length,
                        out.history.len() - 1,
                        out.termination,
                        out.seconds
                    );
                }
            }
        }
    }
}
