//! Correspondence of closed curves with a free start point: copies of one closed shape
//! traced from different start points at different speeds come to coincide, and a
//! population of differing closed shapes gets a more compact, better generalizing and more
//! specific model.

mod common;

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
    // Closed curves have their own start-point search: the default search is one run.
    assert!(
        report
            .strategy
            .starts_with("one BFGS run from the start-point search"),
        "{}",
        report.strategy
    );
    assert_eq!(report.search_winner, None);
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

#[test]
fn shifted_copies_coincide_by_gauss() {
    copies_coincide(&OptimizeOptions {
        method: Some(OptimizeMethod::Gauss),
        ..OptimizeOptions::default()
    });
}

/// Five rounded triangles `r = 1 + a cos 3t` as closed cubics on 12 uniform knots, each
/// from another start point (control points rotated by 0, 1 or 2 places).
fn triangles() -> Vec<serde_json::Value> {
    (0..5)
        .map(|i| {
            let a = 0.1 + 0.04 * i as f64;
            let n = 12;
            let pts: Vec<Vec<f64>> = (0..n)
                .map(|j| {
                    let t = std::f64::consts::TAU * ((j + i % 3) % n) as f64 / n as f64;
                    let r = 1.0 + a * (3.0 * t).cos();
                    vec![r * t.cos(), r * t.sin()]
                })
                .collect();
            let knots: Vec<f64> = (0..=n).map(|k| k as f64 / n as f64).collect();
            serde_json::json!({"type": "curve", "name": format!("tri-{i}"), "closed": true,
                               "degree": 3, "knots": knots, "control_points": pts})
        })
        .collect()
}

#[test]
fn optimize_writes_shifted_periodic_reparameterizations() {
    let dir = tempfile::tempdir().unwrap();
    common::write_population(dir.path(), "tri.json", &triangles());
    common::splinessm(dir.path())
        .args([
            "optimize",
            "tri.json",
            "-o",
            "out",
            "--landmarks",
            "32",
            "--quiet",
        ])
        .assert()
        .success();
    let out = splinessm::read(dir.path().join("out/optimized.json")).unwrap();
    let Population::Closed(shapes) = &out else {
        panic!("not closed")
    };
    // The start points were one or two control points (1/12, 2/12) apart: the shifts find
    // them (up to the speed the periodic part takes up).
    for (i, s) in shapes.iter().enumerate() {
        let r = s.reparam.as_ref().expect("every shape has its R");
        let expected = [0.0, -1.0 / 12.0, -2.0 / 12.0][i % 3];
        let moved = (r.eval(0.0) - expected + 0.5).rem_euclid(1.0) - 0.5;
        assert!(moved.abs() < 0.02, "shape {i}: R(0) = {}", r.eval(0.0));
    }
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("out/report.json")).unwrap())
            .unwrap();
    let (before, after) = (
        report["initial_description_length"].as_f64().unwrap(),
        report["final_description_length"].as_f64().unwrap(),
    );
    assert!(after < 0.5 * before, "{before} -> {after}");
    for f in [
        "landmarks.svg",
        "reparams.svg",
        "landmarks.json",
        "history.csv",
    ] {
        assert!(dir.path().join("out").join(f).exists(), "{f}");
    }
    // Interleaved alignment: the outlines started and turned, then aligned in rounds.
    let out = common::splinessm(dir.path())
        .args([
            "optimize",
            "tri.json",
            "-o",
            "aligned",
            "--align",
            "--max-iterations",
            "60",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("aligned/report.json")).unwrap())
            .unwrap();
    assert!(report["alignment"]["rounds"].as_u64().unwrap() >= 2);
    assert!(
        report["final_description_length"].as_f64().unwrap()
            <= report["initial_description_length"].as_f64().unwrap()
    );
    // Landmarks that no file could hold are refused before any work.
    common::refused(
        dir.path(),
        &[
            "optimize",
            "tri.json",
            "-o",
            "big",
            "--landmarks",
            "100000000",
        ],
        "choose fewer points",
    );
    assert!(!dir.path().join("big").exists());
}

#[test]
fn differing_closed_outlines_get_a_better_model() {
    // The shipped synthetic outlines: twelve bumped superellipses traced from random start
    // points at varying speeds, fitted by `fit --closed --control-points 24`.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/outlines/bumped-superellipses.bspline.json");
    let pop = splinessm::read(&path).unwrap();
    assert!(pop.is_closed() && pop.len() == 12);
    let options = OptimizeOptions {
        method: Some(OptimizeMethod::Midpoint),
        landmarks: 128,
        ..OptimizeOptions::default()
    };
    let done = optimize(&pop, &options, &mut |_| {}).unwrap();
    let r = &done.report;
    assert!(r.final_description_length < 0.5 * r.initial_description_length);
    for (name, measure) in [
        ("compactness", &r.compactness),
        ("generalization", &r.generalization),
        ("specificity", &r.specificity),
    ] {
        for m in [1, 3, 5] {
            let at = |v: &[splinessm::Measure]| v.iter().find(|x| x.modes == m).unwrap().value;
            let (before, after) = (at(&measure.before), at(&measure.after));
            assert!(
                after < 0.1 * before,
                "{name} at {m} modes: {before} -> {after}"
            );
        }
    }
}
