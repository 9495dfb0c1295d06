//! The error-controlled Gauss rule through the library and the command line: the shipped
//! worms converge under the defaults, the estimate and the tolerance travel with every
//! output, a tolerance that cannot be met is a warning, and counts above 64 are composite.

mod common;

use std::path::{Path, PathBuf};

use common::{refused, splinessm};
use serde_json::Value;
use splinessm::{covariance, CovarianceOptions, Formulation, Method, Par};

fn worms() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/worms/worms-6376.bspline.json")
}

fn example(dir: &Path) {
    splinessm(dir)
        .args(["example", "line-bump", "-o", "lb.json"])
        .assert()
        .success();
}

#[test]
fn the_worms_formulation_ii_converges_to_1e_9_of_lambda_1_by_default() {
    let pop = splinessm::read(worms()).unwrap();
    let ii = CovarianceOptions {
        formulation: Formulation::II,
        ..Default::default()
    };
    let cov = covariance(&pop, &ii).unwrap();
    let estimate = cov
        .quadrature
        .expect("formulation II of curves is error-controlled");
    assert!(estimate.met(), "{estimate:?}");
    let got = cov.spectrum(Par::Seq).unwrap().eigenvalues;
    // The reference: 4096 points on every span (64 pieces of 64 points).
    let fine = CovarianceOptions {
        method: Some(Method::Gauss),
        points: Some(4096),
        ..ii
    };
    let reference = covariance(&pop, &fine)
        .unwrap()
        .spectrum(Par::Seq)
        .unwrap()
        .eigenvalues;
    let worst = (0..10)
        .map(|m| (got[m] - reference[m]).abs() / reference[0])
        .fold(0.0, f64::max);
    assert!(worst <= 1e-9, "lambda_1..10 off by {worst:e} of lambda_1");
    // The count of 10 points per span that is not error-controlled misses by far more.
    let fixed = CovarianceOptions {
        method: Some(Method::Gauss),
        points: Some(10),
        ..ii
    };
    let fixed = covariance(&pop, &fixed)
        .unwrap()
        .spectrum(Par::Seq)
        .unwrap()
        .eigenvalues;
    assert!((fixed[0] - reference[0]).abs() / reference[0] > 1e-6);
}

fn json(dir: &Path, args: &[&str]) -> (Value, String) {
    let out = splinessm(dir).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    (
        serde_json::from_slice(&out.stdout).unwrap(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn covariance_and_model_carry_the_estimate_and_the_tolerance() {
    let dir = tempfile::tempdir().unwrap();
    example(dir.path());
    let (v, stderr) = json(
        dir.path(),
        &["covariance", "lb.json", "--formulation", "II", "--json"],
    );
    let e = v["quadrature_error_estimate"].as_f64().unwrap();
    assert!(e > 0.0 && e <= 1e-10, "{v}");
    assert_eq!(v["quadrature_tolerance"].as_f64(), Some(1e-10));
    assert!(v["quadrature_pieces"].as_u64().unwrap() >= 3);
    assert_eq!(v["warnings"], serde_json::json!([]));
    assert!(stderr.is_empty(), "{stderr}");
    // A looser tolerance is met with fewer pieces and a larger estimate.
    let (loose, _) = json(
        dir.path(),
        &[
            "covariance",
            "lb.json",
            "--formulation",
            "II",
            "--json",
            "--tolerance",
            "1e-4",
        ],
    );
    assert!(loose["quadrature_error_estimate"].as_f64().unwrap() <= 1e-4);
    assert!(loose["quadrature_pieces"].as_u64() <= v["quadrature_pieces"].as_u64());
    // Formulation I keeps Table 2's exact count, a fixed count has no estimate.
    let (i, _) = json(
        dir.path(),
        &["covariance", "lb.json", "--method", "gauss", "--json"],
    );
    assert_eq!(i["quadrature_error_estimate"], Value::Null);
    assert_eq!(i["points"], 3);
    let text = splinessm(dir.path())
        .args(["covariance", "lb.json", "--formulation", "II"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&text.stdout).into_owned();
    assert!(
        text.contains("error-controlled") && text.contains("estimated relative error"),
        "{text}"
    );
    // The model file and its summary.
    let out = splinessm(dir.path())
        .args(["model", "lb.json", "--formulation", "II", "-o", "m.json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let summary = String::from_utf8_lossy(&out.stdout);
    assert!(summary.contains("estimated relative error"), "{summary}");
    let m: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("m.json")).unwrap()).unwrap();
    assert!(m["quadrature_error_estimate"].as_f64().unwrap() <= 1e-10);
    assert_eq!(m["quadrature_tolerance"].as_f64(), Some(1e-10));
    // It reads back.
    let back = splinessm::ShapeModel::load(dir.path().join("m.json")).unwrap();
    assert_eq!(back.provenance.quadrature_tolerance, Some(1e-10));
}

#[test]
fn a_tolerance_that_cannot_be_met_is_a_warning_and_a_bad_one_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    example(dir.path());
    let (v, stderr) = json(
        dir.path(),
        &[
            "covariance",
            "lb.json",
            "--formulation",
            "II",
            "--json",
            "--tolerance",
            "1e-17",
        ],
    );
    let warnings = v["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 1, "{v}");
    assert!(warnings[0].as_str().unwrap().contains("not met"));
    assert!(
        stderr.starts_with("warning: ") && stderr.contains("not met"),
        "{stderr}"
    );
    for bad in [
        "--tolerance=0",
        "--tolerance=1",
        "--tolerance=-1e-3",
        "--tolerance=nan",
    ] {
        refused(
            dir.path(),
            &["covariance", "lb.json", "--formulation", "II", bad],
            "--tolerance",
        );
    }
    refused(
        dir.path(),
        &[
            "model",
            "lb.json",
            "--formulation",
            "II",
            "--tolerance",
            "2",
            "-o",
            "m.json",
        ],
        "--tolerance",
    );
    assert!(!dir.path().join("m.json").exists());
}

#[test]
fn counts_above_64_points_are_composite_not_refused() {
    let dir = tempfile::tempdir().unwrap();
    example(dir.path());
    let (a, _) = json(
        dir.path(),
        &[
            "covariance",
            "lb.json",
            "--method",
            "gauss",
            "--points",
            "66",
            "--json",
        ],
    );
    let (b, _) = json(dir.path(), &["covariance", "lb.json", "--json"]);
    let (fa, fb) = (
        a["frobenius"].as_f64().unwrap(),
        b["frobenius"].as_f64().unwrap(),
    );
    assert!((fa - fb).abs() <= 1e-12 * fb, "{fa} {fb}");
    assert_eq!(a["points"], 66);
    refused(
        dir.path(),
        &[
            "covariance",
            "lb.json",
            "--method",
            "gauss",
            "--points",
            "5000",
        ],
        "1 to 4096 points per span",
    );
}

#[test]
fn surface_models_carry_the_estimate_of_their_error_controlled_rule() {
    let dir = tempfile::tempdir().unwrap();
    splinessm(dir.path())
        .args(["example", "plane-bump", "-o", "pb.json"])
        .assert()
        .success();
    let (v, stderr) = json(
        dir.path(),
        &["covariance", "pb.json", "--formulation", "II", "--json"],
    );
    let e = v["quadrature_error_estimate"].as_f64().unwrap();
    assert!(e > 0.0 && e <= 1e-10, "{v}");
    assert_eq!(v["quadrature_tolerance"].as_f64(), Some(1e-10));
    assert!(v["quadrature_pieces"].as_u64().unwrap() >= 81, "{v}");
    assert_eq!(v["points"], Value::Null);
    assert!(stderr.is_empty(), "{stderr}");
    // --points fixes the rule: no estimate.
    let (fixed, _) = json(
        dir.path(),
        &[
            "covariance",
            "pb.json",
            "--formulation",
            "II",
            "--points",
            "10",
            "--json",
        ],
    );
    assert_eq!(fixed["quadrature_error_estimate"], Value::Null);
    assert_eq!(fixed["points"], 10);
    // The model file and its summary.
    let out = splinessm(dir.path())
        .args(["model", "pb.json", "--formulation", "II", "-o", "m.json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary = String::from_utf8_lossy(&out.stdout);
    assert!(summary.contains("estimated relative error"), "{summary}");
    let m: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("m.json")).unwrap()).unwrap();
    let e = m["quadrature_error_estimate"].as_f64().unwrap();
    assert!(e > 0.0 && e <= 1e-10, "{m}");
    // A tolerance below rounding is a warning, on stderr and in the output.
    let (v, stderr) = json(
        dir.path(),
        &[
            "covariance",
            "pb.json",
            "--formulation",
            "II",
            "--json",
            "--tolerance",
            "1e-17",
        ],
    );
    assert_eq!(v["warnings"].as_array().unwrap().len(), 1, "{v}");
    assert!(stderr.contains("not met"), "{stderr}");
}
