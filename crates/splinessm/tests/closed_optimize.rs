//! Correspondence of closed curves with a free start point: copies of one closed shape
//! traced from different start points at different speeds come to coincide, and a
//! population of differing closed shapes gets a more compact, better generalizing and more
//! specific model.

use faer::linalg::solvers::SolveLstsq;
use faer::Mat;
use splinessm::{optimize, OptimizeMethod, OptimizeOptions, Population};
use splinessm_geometry::{ClosedCurve, PeriodicKnots};
use splinessm_io::ClosedShape;

/// The least-squares closed cubic with `n` uniform periodic control points through `points`
/// at the parameters `u` (a test's own fit, independent of the fitting crate).
fn closed_fit(points: &[[f64; 2]], u: &[f64], n: usize) -> ClosedCurve {
    let knots = PeriodicKnots::uniform(3, n).unwrap();
    let mut identity = vec![0.0; n * n];
    (0..n).for_each(|k| identity[k * n + k] = 1.0);
    let basis = ClosedCurve::from_flat(knots.clone(), n, identity).unwrap();
    let a = Mat::from_fn(u.len(), n, |j, k| basis.point(u[j])[k]);
    let b = Mat::from_fn(points.len(), 2, |j, c| points[j][c]);
    let x = a.qr().solve_lstsq(&b);
    let control: Vec<Vec<f64>> = (0..n).map(|k| vec![x[(k, 0)], x[(k, 1)]]).collect();
    ClosedCurve::try_new(knots, &control).unwrap()
}

/// A five-lobed outline `r(t) = 1 + 0.2 cos 5t`, at angle `2 pi t`.
fn lobes(t: f64) -> [f64; 2] {
    let a = std::f64::consts::TAU * t;
    let r = 1.0 + 0.2 * (5.0 * a).cos();
    [r * a.cos(), r * a.sin()]
}

/// Copy `i` of the five-lobed outline: start point moved by `shift`, speed changed by
/// `u + shift + speed sin(2 pi u) / (2 pi)`, as a closed cubic of 60 control points.
fn copy(shift: f64, speed: f64) -> ClosedCurve {
    let m = 600;
    let u: Vec<f64> = (0..m).map(|j| j as f64 / m as f64).collect();
    let pts: Vec<[f64; 2]> = u
        .iter()
        .map(|&u| {
            lobes(u + shift + speed * (std::f64::consts::TAU * u).sin() / std::f64::consts::TAU)
        })
        .collect();
    closed_fit(&pts, &u, 60)
}

fn population(curves: Vec<ClosedCurve>) -> Population {
    Population::Closed(
        curves
            .into_iter()
            .enumerate()
            .map(|(i, curve)| ClosedShape {
                name: Some(format!("shape-{i}")),
                curve,
                reparam: None,
            })
            .collect(),
    )
}

/// Optimizes the copies with `options` and checks that they coincide and that the
/// description length reaches its floor.
fn copies_coincide(options: &OptimizeOptions) {
    let shifts = [0.0, 0.13, 0.31, 0.47, 0.66, 0.88];
    let speeds = [0.0, 0.1, -0.12, 0.08, -0.05, 0.14];
    let curves: Vec<ClosedCurve> = shifts
        .iter()
        .zip(&speeds)
        .map(|(&s, &v)| copy(s, v))
        .collect();
    let pop = population(curves);
    let done = optimize(&pop, options, &mut |_| {}).unwrap();
    let Population::Closed(out) = &done.population else {
        panic!("not closed")
    };
    // The shape's size: the diameter of the outline, 2.4.
    let size = 2.4;
    let mut worst: f64 = 0.0;
    for s in out {
        for k in 0..400 {
            let u = (k as f64 + 0.5) / 400.0;
            let (a, b) = (s.point(u), out[0].point(u));
            worst = worst.max(((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt());
        }
    }
    let report = &done.report;
    eprintln!(
        "copies ({}): worst distance {worst:.3e} ({:.2e} of the size), DL {:.4} -> {:.4}, {} iterations, {}",
        report.method,
        worst / size,
        report.initial_description_length,
        report.final_description_length,
        report.iterations,
        report.termination
    );
    assert!(worst < 1e-3 * size, "worst distance {worst}");
    // Every eigenvalue below lambda_cut: the floor of eq. 47a's first branch.
    assert!(report
        .eigenvalues_after
        .iter()
        .all(|&l| l < report.lambda_cut));
    assert!(report.final_description_length < 1.0);
}

#[test]
fn shifted_copies_coincide_by_midpoint_landmarks() {
    copies_coincide(&OptimizeOptions {
        method: Some(OptimizeMethod::Midpoint),
        landmarks: 128,
        ..OptimizeOptions::default()
    });
}

#[test]
fn shifted_copies_coincide_by_default() {
    copies_coincide(&OptimizeOptions::default());
}
