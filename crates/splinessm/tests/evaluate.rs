//! `splinessm evaluate`: the quality measures through the command line, against the library
//! on the same landmarks and against `splinessm sample --scheme midpoint`; landmarks
//! through reparameterizations; replay by seed; the table; refused options.

mod common;

use common::{curve, points, splinessm, surface, write_population};
use serde_json::{json, Value};
use splinessm_covariance::quality::{landmark_weights, quality, QualityOptions, Weighting};
use splinessm_covariance::PointPopulation;

/// Runs `splinessm evaluate ARGS --json` in `dir` and parses its output.
fn evaluate_json(dir: &std::path::Path, args: &[&str]) -> Value {
    let out = splinessm(dir)
        .arg("evaluate")
        .args(args)
        .arg("--json")
        .assert()
        .success()
        .stderr("")
        .get_output()
        .stdout
        .clone();
    serde_json::from_slice(&out).unwrap()
}

/// A curve `c` with its control point `[k][1]` moved by `dy`.
fn moved(name: &str, k: usize, dy: f64) -> Value {
    let mut c = curve(name);
    let y = c["control_points"][k][1].as_f64().unwrap();
    c["control_points"][k][1] = json!(y + dy);
    c
}

/// Four 2-D curves, one reparameterized.
fn curves() -> Vec<Value> {
    let mut d = moved("d", 2, -0.4);
    d["reparam"] = json!({"degree": 2, "knots": [0, 0, 0, 1, 1, 1], "coefficients": [0, 0.8, 1]});
    vec![curve("a"), moved("b", 1, 0.5), moved("c", 2, 0.3), d]
}

fn values(v: &Value, key: &str) -> Vec<(u64, f64, f64)> {
    v[key]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            (
                m["modes"].as_u64().unwrap(),
                m["value"].as_f64().unwrap(),
                m["std_error"].as_f64().unwrap(),
            )
        })
        .collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-14 * a.abs().max(b.abs()).max(1e-300)
}

fn same_measures(a: &Value, b: &Value) {
    for key in ["compactness", "generalization", "specificity"] {
        let (x, y) = (values(a, key), values(b, key));
        assert_eq!(x.len(), y.len(), "{key}");
        for (p, q) in x.iter().zip(&y) {
            assert!(
                p.0 == q.0 && close(p.1, q.1) && close(p.2, q.2),
                "{key}: {p:?} vs {q:?}"
            );
        }
    }
}

#[test]
fn points_are_evaluated_on_their_landmarks_as_the_library_does() {
    let dir = tempfile::tempdir().unwrap();
    let mut shapes = vec![points("a")];
    for (k, name) in ["b", "c", "d", "e"].iter().enumerate() {
        let mut p = points(name);
        p["points"][k % 4][0] = json!(0.3 * (k + 1) as f64);
        p["points"][(k + 1) % 4][1] = json!(-0.2 * k as f64);
        shapes.push(p);
    }
    let path = write_population(dir.path(), "pts.json", &shapes);
    for (flag, weighting) in [
        ("uniform", Weighting::Uniform),
        ("arclength", Weighting::ArcLength),
    ] {
        let v = evaluate_json(
            dir.path(),
            &[
                "pts.json",
                "--samples",
                "300",
                "--seed",
                "5",
                "--weights",
                flag,
            ],
        );
        assert_eq!(v["kind"], "points");
        assert_eq!(v["n_shapes"], 5);
        assert_eq!(v["landmarks"], 4);
        assert_eq!(v["weights"], flag);
        assert_eq!(v["samples"], 300);
        assert_eq!(v["seed"], 5);
        assert_eq!(values(&v, "compactness").len(), 4);
        // The library on the same landmarks.
        let pop = match splinessm_io::read_population(&path).unwrap() {
            splinessm_io::Population::Points(p) => {
                PointPopulation::try_new(2, p.iter().map(|s| s.points.concat()).collect(), None)
                    .unwrap()
            }
            _ => unreachable!(),
        };
        let opts = QualityOptions {
            samples: 300,
            seed: 5,
            max_modes: None,
        };
        let q = quality(&pop, &landmark_weights(&pop, weighting), &opts).unwrap();
        same_measures(&v, &serde_json::to_value(&q).unwrap());
    }
}

#[test]
fn curves_are_evaluated_on_midpoint_landmarks_through_their_reparameterizations() {
    let dir = tempfile::tempdir().unwrap();
    write_population(dir.path(), "curves.json", &curves());
    let v = evaluate_json(dir.path(), &["curves.json", "--samples", "200"]);
    assert_eq!(v["kind"], "curve");
    assert_eq!(v["landmarks"], 64);
    assert_eq!(v["grid"], Value::Null);
    assert_eq!(v["seed"], 0);
    assert_eq!(values(&v, "specificity").len(), 3);
    // The same landmarks written by `sample --scheme midpoint`, evaluated as points.
    splinessm(dir.path())
        .args([
            "sample",
            "curves.json",
            "--count",
            "64",
            "--scheme",
            "midpoint",
        ])
        .args(["-o", "landmarks.json"])
        .assert()
        .success();
    let p = evaluate_json(dir.path(), &["landmarks.json", "--samples", "200"]);
    same_measures(&v, &p);
    // Without the reparameterization the landmarks, and so the measures, differ.
    let mut plain = curves();
    plain[3].as_object_mut().unwrap().remove("reparam");
    write_population(dir.path(), "plain.json", &plain);
    let w = evaluate_json(dir.path(), &["plain.json", "--samples", "200"]);
    assert!(values(&w, "compactness")[0].1 != values(&v, "compactness")[0].1);
}

#[test]
fn surfaces_get_an_n_by_n_grid_and_area_weights() {
    let dir = tempfile::tempdir().unwrap();
    let mut shapes = vec![surface("a")];
    for (k, name) in ["b", "c"].iter().enumerate() {
        let mut s = surface(name);
        s["control_points"][1][1][2] = json!(1.0 + k as f64);
        s["control_points"][0][k][0] = json!(0.2);
        shapes.push(s);
    }
    write_population(dir.path(), "surf.json", &shapes);
    let args = ["surf.json", "--landmarks", "5", "--weights", "arclength"];
    let v = evaluate_json(dir.path(), &[&args[..], &["--samples", "50"]].concat());
    assert_eq!(v["kind"], "surface");
    assert_eq!(v["landmarks"], 25);
    assert_eq!(v["grid"], json!([5, 5]));
    assert_eq!(v["dim"], 3);
    splinessm(dir.path())
        .args([
            "sample",
            "surf.json",
            "--count",
            "5",
            "--scheme",
            "midpoint",
        ])
        .args(["-o", "grid.json"])
        .assert()
        .success();
    let p = evaluate_json(
        dir.path(),
        &["grid.json", "--weights", "arclength", "--samples", "50"],
    );
    same_measures(&v, &p);
}

#[test]
fn a_seed_replays_and_modes_cut_the_table() {
    let dir = tempfile::tempdir().unwrap();
    write_population(dir.path(), "curves.json", &curves());
    let run = |extra: &[&str]| {
        splinessm(dir.path())
            .args([
                "evaluate",
                "curves.json",
                "--landmarks",
                "16",
                "--samples",
                "100",
            ])
            .args(extra)
            .assert()
            .success()
            .get_output()
            .stdout
            .clone()
    };
    let a = run(&["--seed", "7"]);
    assert_eq!(a, run(&["--seed", "7"]));
    assert_ne!(a, run(&["--seed", "8"]));
    let text = String::from_utf8(a).unwrap();
    assert!(
        text.contains("16 per curve at u_j = (j + 1/2)/16"),
        "{text}"
    );
    assert!(text.contains("compactness C(M)") && text.contains("specificity S(M)"));
    let rows: Vec<&str> = text
        .lines()
        .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
        .collect();
    assert_eq!(rows.len(), 3, "{text}");
    assert_eq!(rows[0].matches('±').count(), 3);
    let two = String::from_utf8(run(&["--seed", "7", "--modes", "2"])).unwrap();
    let two_rows: Vec<&str> = two
        .lines()
        .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
        .collect();
    assert_eq!(two_rows, rows[..2]);
}

#[test]
fn writes_a_file_and_refuses_to_overwrite_it() {
    let dir = tempfile::tempdir().unwrap();
    write_population(dir.path(), "curves.json", &curves());
    let cmd = [
        "evaluate",
        "curves.json",
        "--samples",
        "20",
        "--json",
        "-o",
        "q.json",
    ];
    splinessm(dir.path())
        .args(cmd)
        .assert()
        .success()
        .stdout("");
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("q.json")).unwrap()).unwrap();
    assert_eq!(values(&v, "generalization").len(), 3);
    splinessm(dir.path())
        .args(cmd)
        .assert()
        .code(1)
        .stderr(predicates::str::contains("refusing to overwrite"));
}

#[test]
fn plot_draws_the_three_measures_and_is_not_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    write_population(dir.path(), "curves.json", &curves());
    splinessm(dir.path())
        .args([
            "evaluate",
            "curves.json",
            "--samples",
            "20",
            "--plot",
            "q.svg",
        ])
        .assert()
        .success()
        .stderr("");
    let svg = std::fs::read_to_string(dir.path().join("q.svg")).unwrap();
    for text in [
        "quality of the model of curves.json (4 shapes)",
        "compactness C(M)",
        "generalization G(M)",
        "specificity S(M)",
    ] {
        assert!(svg.contains(text), "{text} missing");
    }
    // An existing plot is refused before any work and kept.
    std::fs::write(dir.path().join("q.svg"), "mine").unwrap();
    splinessm(dir.path())
        .args(["evaluate", "curves.json", "--plot", "q.svg"])
        .assert()
        .code(1)
        .stdout("")
        .stderr(predicates::str::contains("q.svg exists"));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("q.svg")).unwrap(),
        "mine"
    );
    splinessm(dir.path())
        .args(["evaluate", "curves.json", "--plot", "-"])
        .assert()
        .code(1)
        .stderr(predicates::str::contains("--plot needs a file name"));
}

#[test]
fn bad_options_are_refused_on_one_line() {
    let dir = tempfile::tempdir().unwrap();
    write_population(dir.path(), "curves.json", &curves());
    write_population(dir.path(), "pts.json", &[points("a"), points("b")]);
    for (args, message) in [
        (
            vec!["pts.json", "--landmarks", "8"],
            "a points population is evaluated on its own landmarks",
        ),
        (
            vec!["curves.json", "--landmarks", "0"],
            "--landmarks must be at least 1",
        ),
        (
            vec!["curves.json", "--samples", "0"],
            "at least 1 random shape",
        ),
        (vec!["curves.json", "--modes", "0"], "at least 1 mode"),
        (
            vec!["curves.json", "--landmarks", "100000000"],
            "choose a smaller --landmarks",
        ),
    ] {
        let out = splinessm(dir.path())
            .arg("evaluate")
            .args(&args)
            .assert()
            .code(1)
            .stdout("")
            .get_output()
            .stderr
            .clone();
        let err = String::from_utf8(out).unwrap();
        assert!(
            err.starts_with("error: ") && err.contains(message),
            "{args:?}: {err}"
        );
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}
