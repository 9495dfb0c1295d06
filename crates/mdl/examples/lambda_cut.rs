//! How the optimized correspondence changes with `lambda_cut` (eq. 47a): line-bump (the bump
//! apex spread, in parameter) and the IMM hands (the spread of the 56 manual landmarks, in
//! parameter), each at multiples of the default `(0.002 s)^2`.
//! `cargo run --release -p splinessm-mdl --example lambda_cut`
//!
//! The hands' spread: a hand's manual landmark `j` sits at the data parameter `t_ij` of its
//! fit; the optimized correspondence puts it at `R_i^{-1}(t_ij)`. The spread of landmark `j`
//! is the RMS deviation of `R_i^{-1}(t_ij)` from its mean over the hands, and the figure
//! printed is its mean over the landmarks (0 when the optimization puts every manual
//! landmark at one parameter on every hand).

use splinessm_covariance::Formulation;
use splinessm_mdl::{optimize_curves, CurveOptions, Integration, Stopping};

fn apex(curve: &splinessm_geometry::BSplineCurve) -> f64 {
    let n = 20000;
    (0..=n)
        .map(|j| j as f64 / n as f64)
        .max_by(|a, b| curve.point(*a)[1].total_cmp(&curve.point(*b)[1]))
        .unwrap()
}

fn options(integration: Integration, lambda_cut: Option<f64>) -> CurveOptions {
    CurveOptions {
        formulation: Formulation::II,
        integration,
        lambda_cut,
        stopping: Stopping {
            max_iterations: 5000,
            ..Stopping::default()
        },
        ..CurveOptions::default()
    }
}

const FACTORS: [f64; 6] = [0.01, 0.1, 1.0, 10.0, 100.0, 1e4];

/// The default `lambda_cut` of `curves` (a run of no iterations).
fn default_cut(curves: &[splinessm_geometry::BSplineCurve], integration: Integration) -> f64 {
    let none = CurveOptions {
        stopping: Stopping {
            max_iterations: 0,
            ..Stopping::default()
        },
        ..options(integration, None)
    };
    optimize_curves(curves.to_vec(), &none, &mut |_| {})
        .unwrap()
        .lambda_cut
}

fn main() {
    let curves = splinessm_paper::line_bump(4).unwrap();
    let default = default_cut(&curves, Integration::Gauss(4));
    println!("line-bump: default lambda_cut {default:.3e}");
    for integration in [Integration::Gauss(4), Integration::Midpoint(64)] {
        for f in FACTORS {
            let out = optimize_curves(
                curves.clone(),
                &options(integration, Some(f * default)),
                &mut |_| {},
            )
            .unwrap();
            let ap: Vec<f64> = curves
                .iter()
                .zip(&out.reparams)
                .map(|(c, r)| r.inverse(apex(c)))
                .collect();
            let spread = ap.iter().cloned().fold(f64::MIN, f64::max)
                - ap.iter().cloned().fold(f64::MAX, f64::min);
            println!(
                "| line-bump | {integration:?} | {f} x | {:.3e} | {:.3} -> {:.3} | {} | {spread:.4} |",
                out.lambda_cut,
                out.initial.description_length,
                out.last.description_length,
                out.history.len() - 1,
            );
        }
    }
    let hands =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/hands/hands.points.json");
    let Ok(splinessm_io::Population::Points(shapes)) = splinessm_io::read_population(&hands) else {
        return;
    };
    let fit = splinessm_fit::CurveFitOptions {
        degree: 3,
        n_control: 24,
        ..splinessm_fit::CurveFitOptions::default()
    };
    let fits: Vec<_> = shapes
        .iter()
        .map(|s| splinessm_fit::fit_curve(&s.points, &fit).unwrap())
        .collect();
    let curves: Vec<_> = fits.iter().map(|f| f.curve.clone()).collect();
    let spread = |reparams: &[splinessm_geometry::CurveReparam]| {
        let n = fits[0].parameters.len();
        (0..n)
            .map(|j| {
                let u: Vec<f64> = fits
                    .iter()
                    .zip(reparams)
                    .map(|(f, r)| r.inverse(f.parameters[j]))
                    .collect();
                let mean = u.iter().sum::<f64>() / u.len() as f64;
                (u.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / u.len() as f64).sqrt()
            })
            .sum::<f64>()
            / n as f64
    };
    let identity = vec![splinessm_geometry::CurveReparam::identity(2, 16).unwrap(); curves.len()];
    println!(
        "hands: manual-landmark spread at the fits' own parameters {:.4}",
        spread(&identity)
    );
    let integration = Integration::Midpoint(126);
    let first = default_cut(&curves, integration);
    for f in FACTORS {
        let out = optimize_curves(
            curves.clone(),
            &options(integration, Some(f * first)),
            &mut |_| {},
        )
        .unwrap();
        println!(
            "| hands | {integration:?} | {f} x | {:.3e} | {:.3} -> {:.3} | {} | {:.4} |",
            out.lambda_cut,
            out.initial.description_length,
            out.last.description_length,
            out.history.len() - 1,
            spread(&out.reparams)
        );
    }
}
