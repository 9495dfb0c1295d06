//! The workflow on the command line: optimize, then model, align and evaluate the
//! optimized (reparameterized) population; `align --reference`; `evaluate --align`;
//! `optimize --warm-start`, `--max-seconds` and `--align`.

mod common;

use common::splinessm;
use predicates::prelude::*;
use serde_json::Value;
use splinessm_io::{read_population, Population};

fn json(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Line-bump optimized for a few iterations into `dir/opt`.
fn optimized(dir: &std::path::Path) {
    splinessm(dir)
        .args(["example", "line-bump", "-o", "lb.json"])
        .assert()
        .success();
    splinessm(dir)
        .args([
            "optimize",
            "lb.json",
            "--max-iterations",
            "8",
            "--landmarks",
            "19",
            "--reparam-coefficients",
            "8",
            "--quiet",
            "-o",
            "opt",
        ])
        .assert()
        .success();
}

#[test]
fn the_optimized_population_is_modelled_aligned_and_evaluated() {
    let dir = tempfile::tempdir().unwrap();
    optimized(dir.path());
    // The continuous model of the optimized shapes, in both formulations.
    splinessm(dir.path())
        .args(["model", "opt/optimized.json", "-o", "model.json"])
        .assert()
        .success();
    let model = json(&dir.path().join("model.json"));
    assert_eq!(model["method"], "analytic");
    // The mean is a B-spline of degree p d = 2 * 2.
    assert_eq!(model["mean"]["degree"], 4, "{}", model["mean"]);
    splinessm(dir.path())
        .args([
            "model",
            "opt/optimized.json",
            "--formulation",
            "II",
            "-o",
            "model2.json",
        ])
        .assert()
        .success();
    assert_eq!(json(&dir.path().join("model2.json"))["formulation"], "II");
    // Aligned through the composition, the reparameterizations kept.
    for reference in ["mean", "first"] {
        let out = format!("aligned-{reference}.json");
        splinessm(dir.path())
            .args([
                "align",
                "opt/optimized.json",
                "--reference",
                reference,
                "-o",
                &out,
            ])
            .assert()
            .success()
            .stderr(predicate::str::contains(if reference == "mean" {
                "to their mean"
            } else {
                "to the first shape"
            }));
        let Population::Curves(shapes) = read_population(dir.path().join(&out)).unwrap() else {
            panic!("curves expected")
        };
        assert!(shapes[1..].iter().all(|s| s.reparam.is_some()));
    }
    // evaluate --align: aligned shapes of an aligned population evaluate alike.
    let eval = |file: &str, align: bool| -> Value {
        let mut cmd = splinessm(dir.path());
        cmd.args(["evaluate", file, "--landmarks", "16", "--json"]);
        if align {
            cmd.arg("--align");
        }
        let out = cmd.assert().success();
        serde_json::from_slice(&out.get_output().stdout).unwrap()
    };
    let a = eval("opt/optimized.json", true);
    let b = eval("aligned-mean.json", false);
    assert_eq!(a["aligned"], true);
    let (x, y) = (
        a["compactness"][0]["value"].as_f64().unwrap(),
        b["compactness"][0]["value"].as_f64().unwrap(),
    );
    assert!((x - y).abs() <= 1e-9 * x.abs(), "{x} vs {y}");
    // --scale needs --align.
    splinessm(dir.path())
        .args(["evaluate", "lb.json", "--scale"])
        .assert()
        .failure();
}

#[test]
fn optimize_continues_with_a_warm_start_and_stops_at_a_time_limit() {
    let dir = tempfile::tempdir().unwrap();
    optimized(dir.path());
    let first = json(&dir.path().join("opt/report.json"));
    splinessm(dir.path())
        .args([
            "optimize",
            "opt/optimized.json",
            "--warm-start",
            "--max-seconds",
            "0",
            "--landmarks",
            "19",
            "--reparam-coefficients",
            "8",
            "--quiet",
            "-o",
            "again",
        ])
        .assert()
        .success()
        .stdout(
            predicate::str::contains("time limit reached")
                .and(predicate::str::contains("warm start")),
        );
    let again = json(&dir.path().join("again/report.json"));
    let (a, b) = (
        first["final_description_length"].as_f64().unwrap(),
        again["initial_description_length"].as_f64().unwrap(),
    );
    assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0), "{a} vs {b}");
    assert_eq!(again["warm_start"], true);
    assert_eq!(again["max_seconds"], 0.0);
    // Other reparameterization knots: refused, naming the shape, no folder written.
    splinessm(dir.path())
        .args([
            "optimize",
            "opt/optimized.json",
            "--warm-start",
            "--landmarks",
            "19",
            "-o",
            "other",
        ])
        .assert()
        .failure()
        .stderr(predicate::str::contains("shape 0"));
    assert!(!dir.path().join("other/report.json").exists());
    // A negative time limit is refused.
    splinessm(dir.path())
        .args(["optimize", "lb.json", "--max-seconds", "-1", "-o", "neg"])
        .assert()
        .failure()
        .stderr(predicate::str::contains("--max-seconds"));
}

#[test]
fn optimize_with_alignment_writes_the_aligned_shapes_and_records_the_rounds() {
    let dir = tempfile::tempdir().unwrap();
    splinessm(dir.path())
        .args(["example", "line-bump", "-o", "lb.json"])
        .assert()
        .success();
    splinessm(dir.path())
        .args([
            "optimize",
            "lb.json",
            "--align",
            "--max-iterations",
            "30",
            "--landmarks",
            "19",
            "--reparam-coefficients",
            "8",
            "--quiet",
            "-o",
            "opt",
        ])
        .assert()
        .success()
        .stdout(predicate::str::contains("aligned"));
    let report = json(&dir.path().join("opt/report.json"));
    let a = &report["alignment"];
    assert_eq!(a["reference"], "mean");
    assert_eq!(a["iterations_per_round"], 25);
    assert!(a["rounds"].as_u64().unwrap() >= 2, "{a}");
    assert_eq!(
        a["motions"].as_array().unwrap().len() as u64,
        a["rounds"].as_u64().unwrap()
    );
}
