//! `splinessm fit`: curves from point lists and surfaces from grids, from every input
//! format; the same control points as the library; the error table, summary and report;
//! and the refusals, one line each naming the shape.

mod common;

use std::path::Path;

use common::{splinessm, write_population, write_text};
use predicates::prelude::*;
use serde_json::{json, Value};
use splinessm_fit::{fit_curve, fit_surface, CurveFitOptions, KnotPlacement, Parameterization};
use splinessm_io::{read_population, CurveShape, Population, SurfaceShape};

/// Point `j` of arc `s` (`s = 0..`): a quarter circle of radius `1 + s / 10`, sampled
/// unevenly.
fn arc(s: usize, n: usize) -> Vec<Vec<f64>> {
    let r = 1.0 + s as f64 / 10.0;
    (0..n)
        .map(|j| {
            let t = (j as f64 / (n - 1) as f64).powf(1.3) * std::f64::consts::FRAC_PI_2;
            vec![r * t.cos(), r * t.sin()]
        })
        .collect()
}

/// A points population of `count` arcs of `n` points, named `arc-0`, ...
fn arcs(count: usize, n: usize) -> Vec<Value> {
    (0..count)
        .map(|s| json!({"type": "points", "name": format!("arc-{s}"), "points": arc(s, n)}))
        .collect()
}

/// A version 1.0 little-endian float64 `.npy` file of the given shape.
fn npy(shape: &[usize], values: &[f64]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
    let header = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({}), }}",
        dims.join(", ")
    );
    let pad = 64 - (10 + header.len() + 1) % 64;
    let text = format!("{header}{}\n", " ".repeat(pad % 64));
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((text.len() as u16).to_le_bytes());
    bytes.extend(text.as_bytes());
    bytes.extend(values.iter().flat_map(|v| v.to_le_bytes()));
    bytes
}

fn curves(path: &Path) -> Vec<CurveShape> {
    match read_population(path).unwrap() {
        Population::Curves(c) => c,
        other => panic!("not curves: {other:?}"),
    }
}

fn surfaces(path: &Path) -> Vec<SurfaceShape> {
    match read_population(path).unwrap() {
        Population::Surfaces(s) => s,
        other => panic!("not surfaces: {other:?}"),
    }
}

fn stderr_of(assert: &assert_cmd::assert::Assert) -> String {
    String::from_utf8(assert.get_output().stderr.clone()).unwrap()
}

#[test]
fn points_population_to_curves_with_the_library_s_control_points() {
    let dir = tempfile::tempdir().unwrap();
    write_population(dir.path(), "pts.json", &arcs(3, 40));
    let assert = splinessm(dir.path())
        .args(["fit", "pts.json", "-o", "fit.json"])
        .assert()
        .success()
        .stdout("");
    let err = stderr_of(&assert);
    assert!(err.starts_with(
        "fitted 3 curves: degree 3, 10 control points, chord parameterization, uniform knots\n"
    ));
    assert!(
        err.contains("shape  points         RMS         max     between  condition  at point"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 5, "{err}");
    let fitted = curves(&dir.path().join("fit.json"));
    assert_eq!(fitted.len(), 3);
    for (s, shape) in fitted.iter().enumerate() {
        assert_eq!(shape.name.as_deref(), Some(format!("arc-{s}").as_str()));
        let direct = fit_curve(&arc(s, 40), &CurveFitOptions::default()).unwrap();
        assert_eq!(shape.curve, direct.curve);
        let line = format!("arc-{s}      40  {:>10.3e}  ", direct.residuals.rms);
        assert!(err.contains(&line), "{line:?} in {err}");
    }
}

#[test]
fn every_option_reaches_the_fit() {
    let dir = tempfile::tempdir().unwrap();
    write_population(dir.path(), "pts.json", &arcs(2, 30));
    let cases = [
        (
            Parameterization::Uniform,
            KnotPlacement::Uniform,
            false,
            "uniform",
            "uniform",
        ),
        (
            Parameterization::Centripetal,
            KnotPlacement::Average,
            false,
            "centripetal",
            "average",
        ),
        (
            Parameterization::ChordLength,
            KnotPlacement::Average,
            true,
            "chord",
            "average",
        ),
    ];
    for (i, (parameterization, knots, ends, p, k)) in cases.into_iter().enumerate() {
        let out = format!("fit-{i}.json");
        let mut args = vec!["fit", "pts.json", "--degree", "2", "--control-points", "7"];
        args.extend(["--parameterization", p, "--knots", k, "-o", &out]);
        if ends {
            args.push("--interpolate-ends");
        }
        splinessm(dir.path()).args(&args).assert().success();
        let options = CurveFitOptions {
            degree: 2,
            n_control: 7,
            parameterization,
            knots,
            interpolate_ends: ends,
        };
        for (s, shape) in curves(&dir.path().join(&out)).iter().enumerate() {
            let direct = fit_curve(&arc(s, 30), &options).unwrap();
            assert_eq!(shape.curve, direct.curve, "{p} {k} {ends}");
            if ends {
                assert_eq!(shape.curve.point(0.0), arc(s, 30)[0]);
                assert_eq!(shape.curve.point(1.0), arc(s, 30)[29]);
            }
        }
    }
}

#[test]
fn npy_and_csv_give_the_curves_of_the_population_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_population(d, "pts.json", &arcs(2, 25));
    let flat: Vec<f64> = (0..2).flat_map(|s| arc(s, 25)).flatten().collect();
    std::fs::write(d.join("pts.npy"), npy(&[2, 25, 2], &flat)).unwrap();
    let mut csv = String::from("shape,x,y\n");
    for s in 0..2 {
        for p in arc(s, 25) {
            csv.push_str(&format!("arc-{s},{:?},{:?}\n", p[0], p[1]));
        }
    }
    write_text(d, "pts.csv", &csv);
    for input in ["pts.json", "pts.npy", "pts.csv"] {
        let out = format!("{input}.fit.json");
        splinessm(d)
            .args(["fit", input, "--control-points", "8", "-o", &out])
            .assert()
            .success();
        let fitted = curves(&d.join(&out));
        let reference = curves(&d.join("pts.json.fit.json"));
        for (a, b) in fitted.iter().zip(&reference) {
            assert_eq!(a.curve, b.curve, "{input}");
        }
        // The array has no names; the table shows indices.
        let named = input != "pts.npy";
        assert_eq!(fitted[1].name.is_some(), named, "{input}");
    }
    let assert = splinessm(d)
        .args(["fit", "pts.npy", "-o", "-"])
        .assert()
        .success();
    assert!(stderr_of(&assert).contains("\n#1   "));
}

#[test]
fn grids_give_surfaces() {
    let dir = tempfile::tempdir().unwrap();
    let (nu, nv) = (12, 9);
    let grid = |s: usize| -> Vec<Vec<f64>> {
        (0..nu)
            .flat_map(|i| (0..nv).map(move |j| (i, j)))
            .map(|(i, j)| {
                let (x, y) = (i as f64 / 11.0, j as f64 / 8.0);
                vec![x, y, (s as f64 + 1.0) * (x * y).sin()]
            })
            .collect()
    };
    let flat: Vec<f64> = (0..2).flat_map(grid).flatten().collect();
    std::fs::write(dir.path().join("grid.npy"), npy(&[2, nu, nv, 3], &flat)).unwrap();
    let assert = splinessm(dir.path())
        .args(["fit", "grid.npy", "--degree", "2", "--control-points", "5"])
        .args(["-o", "surf.json", "--report", "report.json"])
        .assert()
        .success();
    assert!(stderr_of(&assert)
        .starts_with("fitted 2 surfaces: degree 2, 5 control points per direction"));
    let fitted = surfaces(&dir.path().join("surf.json"));
    assert_eq!(fitted.len(), 2);
    let options = splinessm_fit::SurfaceFitOptions {
        degree: (2, 2),
        n_control: (5, 5),
        ..Default::default()
    };
    for (s, shape) in fitted.iter().enumerate() {
        let direct = fit_surface(&grid(s), nu, nv, &options).unwrap();
        assert_eq!(shape.surface, direct.surface);
    }
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("report.json")).unwrap())
            .unwrap();
    assert_eq!(report["kind"], "surfaces");
    assert_eq!(report["shapes"][1]["points"], nu * nv);
    assert!(report["shapes"][1]["worst_point"].as_array().unwrap().len() == 2);
}

#[test]
fn many_shapes_get_a_summary_and_the_report_has_every_shape() {
    let dir = tempfile::tempdir().unwrap();
    write_population(dir.path(), "pts.json", &arcs(25, 30));
    let assert = splinessm(dir.path())
        .args(["fit", "pts.json", "--control-points", "6", "-o", "fit.json"])
        .args(["--report", "report.json"])
        .assert()
        .success();
    let err = stderr_of(&assert);
    assert_eq!(err.lines().count(), 2, "{err}");
    assert!(err.contains("RMS error: mean "), "{err}");
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("report.json")).unwrap())
            .unwrap();
    let shapes = report["shapes"].as_array().unwrap();
    assert_eq!(shapes.len(), 25);
    let options = CurveFitOptions {
        n_control: 6,
        ..CurveFitOptions::default()
    };
    let rms: Vec<f64> = (0..25)
        .map(|s| fit_curve(&arc(s, 30), &options).unwrap().residuals.rms)
        .collect();
    for (s, shape) in shapes.iter().enumerate() {
        assert_eq!(shape["name"], format!("arc-{s}"));
        assert_eq!(shape["rms"].as_f64().unwrap(), rms[s]);
    }
    let mean = rms.iter().sum::<f64>() / 25.0;
    let summary = &report["summary"];
    assert!((summary["mean_rms"].as_f64().unwrap() - mean).abs() < 1e-15);
    let worst = summary["worst_rms_shape"].as_u64().unwrap() as usize;
    assert_eq!(summary["max_rms"].as_f64().unwrap(), rms[worst]);
    assert!(rms.iter().all(|&r| r <= rms[worst]));
    assert!(
        err.contains(&format!("shape {worst} (\"arc-{worst}\")")),
        "{err}"
    );
    assert_eq!(report["parameterization"], "chord");
    assert_eq!(report["knots"], "uniform");
    assert_eq!(report["control_points"], 6);
}

/// Twenty points along a unit segment with noise of 0.01, then a gap with two points: nine
/// cubic control points on uniform knots leave the curve free to swing in the gap.
fn gapped() -> Vec<Vec<f64>> {
    let mut pts: Vec<Vec<f64>> = (0..20)
        .map(|j| vec![0.5 * j as f64 / 19.0, if j % 2 == 0 { 0.01 } else { -0.01 }])
        .collect();
    pts.extend([vec![0.75, 0.0], vec![1.0, 0.0]]);
    pts
}

#[test]
fn fits_that_swing_between_the_points_are_written_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let p = json!({"type": "points", "name": "p", "points": gapped()});
    write_population(dir.path(), "pts.json", &[p]);
    let options = CurveFitOptions {
        n_control: 9,
        ..CurveFitOptions::default()
    };
    let direct = fit_curve(&gapped(), &options).unwrap();
    // Small residuals at the points, a swing of several times the shape's size between.
    assert!(direct.residuals.max < 0.02, "{:?}", direct.residuals);
    assert!(direct.between > 2.0, "{}", direct.between);
    let assert = splinessm(dir.path())
        .args(["fit", "pts.json", "--control-points", "9", "-o", "fit.json"])
        .args(["--report", "report.json"])
        .assert()
        .success();
    let err = stderr_of(&assert);
    assert!(
        err.contains("warning: 1 shape(s) swing between the points, the worst shape 0 (\"p\")"),
        "{err}"
    );
    assert!(dir.path().join("fit.json").exists());
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("report.json")).unwrap())
            .unwrap();
    assert_eq!(report["shapes"][0]["swings"], true);
    assert_eq!(report["summary"]["swinging_shapes"], 1);
    assert_eq!(
        report["shapes"][0]["between"].as_f64().unwrap(),
        direct.between
    );
    // Averaged knots, or fewer control points: no swing, no warning.
    for args in [
        ["--control-points", "9", "--knots", "average"],
        ["--control-points", "6", "--knots", "uniform"],
    ] {
        let assert = splinessm(dir.path())
            .args(["fit", "pts.json", "-o", "-"])
            .args(args)
            .assert()
            .success();
        assert!(!stderr_of(&assert).contains("warning"), "{args:?}");
    }
}

#[test]
fn other_commands_read_npy_and_csv_too() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_population(d, "pts.json", &arcs(3, 20));
    let mut csv = String::new();
    for s in 0..3 {
        for p in arc(s, 20) {
            csv.push_str(&format!("arc-{s},{:?},{:?}\n", p[0], p[1]));
        }
    }
    write_text(d, "pts.csv", &csv);
    let json = splinessm(d)
        .args(["covariance", "pts.json", "--json"])
        .assert()
        .success();
    let from_csv = splinessm(d)
        .args(["covariance", "pts.csv", "--json"])
        .assert()
        .success();
    let a: Value = serde_json::from_slice(&json.get_output().stdout).unwrap();
    let b: Value = serde_json::from_slice(&from_csv.get_output().stdout).unwrap();
    assert_eq!(a["frobenius"], b["frobenius"]);
    assert!(a["frobenius"].as_f64().unwrap() > 0.0);
}

/// Runs `fit` with `args` in `dir` and checks that it fails with one line holding `needle`
/// and writes nothing.
fn refused(dir: &Path, args: &[&str], needle: &str) {
    let assert = splinessm(dir)
        .arg("fit")
        .args(args)
        .args(["-o", "out.json"])
        .assert()
        .failure()
        .code(1)
        .stdout("");
    let err = stderr_of(&assert);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(err.contains(needle), "{args:?}: {err}");
    assert!(!dir.join("out.json").exists());
}

#[test]
fn bad_input_is_refused_naming_the_shape() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_population(d, "pts.json", &arcs(3, 20));
    refused(
        d,
        &["pts.json", "--control-points", "21"],
        "pts.json: shape 0 (\"arc-0\"): 20 points are fewer than the 21 control points",
    );
    refused(
        d,
        &["pts.json", "--degree", "0"],
        "shape 0 (\"arc-0\"): degree must be at least 1",
    );
    refused(
        d,
        &["pts.json", "--degree", "4", "--control-points", "4"],
        "degree 4 is too high for 4 control points",
    );
    let mut shapes = arcs(3, 20);
    shapes[2]["points"][5] = shapes[2]["points"][4].clone();
    write_population(d, "dup.json", &shapes);
    refused(
        d,
        &["dup.json"],
        "dup.json: shape 2 (\"arc-2\"): points 4 and 5 are equal",
    );
    // The same duplicate is fine for equidistant parameters.
    splinessm(d)
        .args([
            "fit",
            "dup.json",
            "--parameterization",
            "uniform",
            "-o",
            "-",
        ])
        .assert()
        .success();
    write_text(d, "nan.csv", "shape,x,y\na,0,0\na,1,1\na,nan,2\n");
    refused(
        d,
        &["nan.csv"],
        "nan.csv: row 4: column \"x\": \"nan\" is not a finite number",
    );
    write_text(d, "bad.npy", "not numpy");
    refused(d, &["bad.npy"], "bad.npy: not a valid .npy file");
    refused(d, &["missing.csv"], "cannot read missing.csv");
    write_population(d, "curves.json", &[common::curve("c"), common::curve("d")]);
    refused(
        d,
        &["curves.json"],
        "curves.json: the population holds curves, not point sets",
    );
    let mut mixed = arcs(2, 16);
    mixed[1]["grid"] = json!([4, 4]);
    write_population(d, "mixed.json", &mixed);
    refused(
        d,
        &["mixed.json", "--degree", "2", "--control-points", "3"],
        "shape 0 (\"arc-0\") is a point list but shape 1 (\"arc-1\") is a grid",
    );
    let gap: Vec<Vec<f64>> = (0..20)
        .map(|j| vec![if j < 19 { j as f64 * 1e-3 } else { 1.0 }, 0.0])
        .collect();
    write_population(
        d,
        "gap.json",
        &[json!({"type": "points", "name": "g", "points": gap})],
    );
    refused(
        d,
        &["gap.json", "--degree", "2", "--control-points", "8"],
        "shape 0 (\"g\"): control point 3 is not determined by the data",
    );
}

#[test]
fn outputs_are_not_overwritten_and_usage_errors_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_population(d, "pts.json", &arcs(2, 20));
    write_text(d, "report.json", "keep");
    splinessm(d)
        .args([
            "fit",
            "pts.json",
            "-o",
            "fit.json",
            "--report",
            "report.json",
        ])
        .assert()
        .failure()
        .code(1)
        .stderr(predicate::str::contains("report.json exists"));
    assert!(!d.join("fit.json").exists());
    assert_eq!(
        std::fs::read_to_string(d.join("report.json")).unwrap(),
        "keep"
    );
    splinessm(d)
        .args([
            "fit",
            "pts.json",
            "-o",
            "fit.json",
            "--report",
            "report.json",
            "--force",
        ])
        .assert()
        .success();
    splinessm(d)
        .args(["fit", "pts.json", "--parameterization", "arc"])
        .assert()
        .failure()
        .code(2);
    splinessm(d)
        .args(["fit", "pts.json", "--knots", "open"])
        .assert()
        .failure()
        .code(2);
}
