//! `splinessm fit --closed`: closed curves from outlines, read back as a closed population
//! that fits the points; the note for a repeated last point; the refusals (averaged knots,
//! end interpolation, grids) with no output; and `model` on the result.

mod common;

use common::{refused, splinessm, write_population};
use serde_json::{json, Value};
use splinessm::Population;

/// Outline `s`: an ellipse with semi-axes `1 + s / 10` and `0.8`, `n` points from angle 0,
/// unevenly spaced, the first point repeated at the end when `repeat`.
fn outline(s: usize, n: usize, repeat: bool) -> Vec<Vec<f64>> {
    let a = 1.0 + s as f64 / 10.0;
    let mut pts: Vec<Vec<f64>> = (0..n)
        .map(|j| {
            let x = j as f64 / n as f64;
            let t = (x + 0.05 * (std::f64::consts::TAU * x).sin()) * std::f64::consts::TAU;
            vec![a * t.cos(), 0.8 * t.sin()]
        })
        .collect();
    if repeat {
        pts.push(pts[0].clone());
    }
    pts
}

/// `count` outlines of `n` points, named `leaf-0`, ...; those in `repeated` end with their
/// first point.
fn outlines(count: usize, n: usize, repeated: &[usize]) -> Vec<Value> {
    (0..count)
        .map(|s| {
            json!({"type": "points", "name": format!("leaf-{s}"),
                   "points": outline(s, n, repeated.contains(&s))})
        })
        .collect()
}

/// Distance from `q` to the ellipse of outline `s` (by a fine polygon, good to 1e-6).
fn off_ellipse(s: usize, q: &[f64]) -> f64 {
    let a = 1.0 + s as f64 / 10.0;
    (0..20000)
        .map(|k| {
            let t = k as f64 / 20000.0 * std::f64::consts::TAU;
            ((a * t.cos() - q[0]).powi(2) + (0.8 * t.sin() - q[1]).powi(2)).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

fn stderr_of(out: &std::process::Output) -> String {
    String::from_utf8(out.stderr.clone()).unwrap()
}

#[test]
fn outlines_become_closed_curves_that_fit_them() {
    let dir = tempfile::tempdir().unwrap();
    write_population(dir.path(), "pts.json", &outlines(5, 120, &[1, 3]));
    let out = splinessm(dir.path())
        .args([
            "fit",
            "pts.json",
            "--closed",
            "--control-points",
            "16",
            "--report",
            "report.json",
            "-o",
            "out.json",
        ])
        .output()
        .unwrap();
    let err = stderr_of(&out);
    assert!(out.status.success(), "{err}");
    assert!(out.stdout.is_empty());
    assert!(
        err.contains(
            "fitted 5 closed curves: degree 3, 16 control points, chord parameterization \
             (the closing chord included), periodic uniform knots"
        ),
        "{err}"
    );
    for s in [1, 3] {
        let note = format!(
            "note: shape {s} (\"leaf-{s}\"): its last point repeats the first; dropped (a \
             closed fit joins the ends itself)"
        );
        assert!(err.contains(&note), "{note}\n{err}");
    }
    assert_eq!(err.matches("note:").count(), 2, "{err}");
    let Population::Closed(shapes) = splinessm::read(dir.path().join("out.json")).unwrap() else {
        panic!("not closed curves");
    };
    assert_eq!(shapes.len(), 5);
    for (s, shape) in shapes.iter().enumerate() {
        assert_eq!(shape.name.as_deref(), Some(format!("leaf-{s}").as_str()));
        assert_eq!((shape.curve.degree(), shape.curve.n_control()), (3, 16));
        assert!(shape.reparam.is_none());
        // Within 5e-3 of the ellipse (semi-axes up to 1.4 and 0.8) all the way round, the
        // seam included: 16 cubic spans are within 3.5e-3 at the points.
        for k in 0..50 {
            let q = shape.curve.point(k as f64 / 50.0);
            let d = off_ellipse(s, &q);
            assert!(d < 5e-3, "shape {s} u {}: {d:e}", k as f64 / 50.0);
        }
    }
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("report.json")).unwrap())
            .unwrap();
    assert_eq!(report["kind"], "closed");
    assert_eq!(report["closed"], true);
    assert_eq!(report["knots"], "uniform");
    let dropped: Vec<bool> = report["shapes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["dropped_last_point"].as_bool().unwrap())
        .collect();
    assert_eq!(dropped, [false, true, false, true, false]);
    // The dropped point is not counted.
    assert!(report["shapes"]
        .as_array()
        .unwrap()
        .iter()
        .all(|s| s["points"] == 120));
    assert!(report["summary"]["max"].as_f64().unwrap() < 5e-3);

    // Closed models exist: `model` takes the result as it is.
    let out = splinessm(dir.path())
        .args(["model", "out.json", "-o", "m.json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr_of(&out));
    assert!(dir.path().join("m.json").exists());
}

#[test]
fn many_dropped_points_are_one_note() {
    let dir = tempfile::tempdir().unwrap();
    let all: Vec<usize> = (0..25).collect();
    write_population(dir.path(), "pts.json", &outlines(25, 40, &all));
    let out = splinessm(dir.path())
        .args(["fit", "pts.json", "--closed", "-o", "out.json"])
        .output()
        .unwrap();
    let err = stderr_of(&out);
    assert!(out.status.success(), "{err}");
    let notes: Vec<&str> = err.lines().filter(|l| l.starts_with("note:")).collect();
    assert_eq!(notes.len(), 1, "{err}");
    assert!(
        notes[0].contains("25 shapes") && notes[0].contains("shape 0 (\"leaf-0\")"),
        "{err}"
    );
}

#[test]
fn the_open_fit_is_unchanged_and_reports_no_drop() {
    let dir = tempfile::tempdir().unwrap();
    write_population(dir.path(), "pts.json", &outlines(2, 60, &[]));
    splinessm(dir.path())
        .args(["fit", "pts.json", "--report", "r.json", "-o", "out.json"])
        .assert()
        .success();
    assert!(matches!(
        splinessm::read(dir.path().join("out.json")).unwrap(),
        Population::Curves(_)
    ));
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("r.json")).unwrap()).unwrap();
    assert_eq!(report["kind"], "curves");
    assert_eq!(report["closed"], false);
    assert_eq!(report["shapes"][0]["dropped_last_point"], false);
}

#[test]
fn closed_fits_refuse_averaged_knots_end_interpolation_and_grids() {
    let dir = tempfile::tempdir().unwrap();
    write_population(dir.path(), "pts.json", &outlines(2, 40, &[]));
    for (args, expected) in [
        (
            &["--knots", "average"][..],
            "closed fits use uniform periodic knots",
        ),
        (&["--interpolate-ends"][..], "a closed curve has no ends"),
        (
            &["--control-points", "3"][..],
            "too few for a closed curve of degree 3",
        ),
    ] {
        let mut all = vec!["fit", "pts.json", "--closed", "-o", "out.json"];
        all.extend_from_slice(args);
        refused(dir.path(), &all, expected);
        assert!(!dir.path().join("out.json").exists(), "{args:?}");
    }
    // The error names the shape.
    refused(
        dir.path(),
        &[
            "fit", "pts.json", "--closed", "--knots", "average", "-o", "out.json",
        ],
        "shape 0 (\"leaf-0\")",
    );
    let grid: Vec<Vec<f64>> = (0..12)
        .map(|k| vec![(k / 4) as f64, (k % 4) as f64, 0.0])
        .collect();
    write_population(
        dir.path(),
        "grid.json",
        &[json!({"type": "points", "name": "sheet", "grid": [3, 4], "points": grid})],
    );
    refused(
        dir.path(),
        &["fit", "grid.json", "--closed", "-o", "out.json"],
        "shape 0 (\"sheet\") is a grid",
    );
    assert!(!dir.path().join("out.json").exists());
}
