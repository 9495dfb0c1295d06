//! Formulation I in closed form at high degree: from degree 25 to 30 on the Cholesky
//! factor of the Bernstein and B-spline mass matrices loses its pivots (their condition
//! number grows like 4^p), and the command panicked ("mass matrix is positive definite",
//! exit 101) on the optimizer's own output at `--reparam-degree 15`. Each case here is
//! checked against a closed form or against Gauss with the exact count of Table 2.

mod common;

use std::path::Path;

use common::{curves, splinessm, write_population};
use serde_json::{json, Value};

/// The JSON that `splinessm` prints for `args`.
fn json_of(dir: &Path, args: &[&str]) -> Value {
    let out = splinessm(dir).args(args).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v["matrix"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

/// The quadratics `y = a t^2 + b t`, `x = t` on `[0, 1]` as Bezier curves of degree `p`:
/// the degree-`p` Bernstein coefficients of `t` are `i / p`, of `t^2` `i (i - 1) / (p (p - 1))`.
fn quadratics(p: usize, ab: &[(f64, f64)]) -> Vec<Value> {
    let pf = p as f64;
    ab.iter()
        .enumerate()
        .map(|(s, &(a, b))| {
            let control: Vec<[f64; 2]> = (0..=p)
                .map(|i| {
                    let i = i as f64;
                    [i / pf, a * i * (i - 1.0) / (pf * (pf - 1.0)) + b * i / pf]
                })
                .collect();
            let mut knots = vec![0.0; p + 1];
            knots.extend(vec![1.0; p + 1]);
            json!({"type": "curve", "name": format!("q{s}"), "degree": p, "knots": knots,
                   "control_points": control})
        })
        .collect()
}

/// `C_ij = int (S_i - Sbar) . (S_j - Sbar) dt / (nS - 1)` for the quadratics: with
/// `da = a - abar`, `db = b - bbar`, `int (da_i t^2 + db_i t)(da_j t^2 + db_j t) =
/// da_i da_j / 5 + (da_i db_j + db_i da_j) / 4 + db_i db_j / 3`.
fn closed_form(ab: &[(f64, f64)]) -> Vec<Vec<f64>> {
    let n = ab.len() as f64;
    let (ma, mb) = (
        ab.iter().map(|x| x.0).sum::<f64>() / n,
        ab.iter().map(|x| x.1).sum::<f64>() / n,
    );
    let d: Vec<(f64, f64)> = ab.iter().map(|&(a, b)| (a - ma, b - mb)).collect();
    d.iter()
        .map(|&(ai, bi)| {
            d.iter()
                .map(|&(aj, bj)| {
                    (ai * aj / 5.0 + (ai * bj + bi * aj) / 4.0 + bi * bj / 3.0) / (n - 1.0)
                })
                .collect()
        })
        .collect()
}

fn relative_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let scale = b.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

#[test]
fn closed_form_at_degree_30_and_40_equals_the_exact_covariance() {
    let dir = tempfile::tempdir().unwrap();
    let ab = [
        (1.0, 0.5),
        (-0.5, 1.5),
        (2.0, -1.0),
        (0.25, 0.0),
        (1.5, 1.0),
    ];
    let want = closed_form(&ab);
    for p in [30, 40] {
        let file = format!("p{p}.json");
        write_population(dir.path(), &file, &quadratics(p, &ab));
        let analytic = json_of(dir.path(), &["covariance", &file, "--json"]);
        assert_eq!(analytic["method"], "analytic", "p {p}");
        let got = matrix(&analytic);
        let err = relative_difference(&got, &want);
        assert!(err < 1e-12, "degree {p}: analytic off by {err:e}");
        let gauss = json_of(
            dir.path(),
            &["covariance", &file, "--method", "gauss", "--json"],
        );
        let err = relative_difference(&matrix(&gauss), &want);
        assert!(err < 1e-12, "degree {p}: gauss off by {err:e}");
        let f = analytic["frobenius"].as_f64().unwrap();
        let fw = want.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
        assert!((f - fw).abs() < 1e-12 * fw, "degree {p}: |C| {f} vs {fw}");
    }
}

#[test]
fn the_model_of_a_degree_40_population_reproduces_its_shapes() {
    let dir = tempfile::tempdir().unwrap();
    let ab = [(1.0, 0.5), (-0.5, 1.5), (2.0, -1.0), (0.25, 0.0)];
    write_population(dir.path(), "p40.json", &quadratics(40, &ab));
    splinessm(dir.path())
        .args(["model", "p40.json", "-o", "m.json"])
        .assert()
        .success();
    let model: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("m.json")).unwrap()).unwrap();
    let eigen: Vec<f64> = model["eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    // The shapes span two directions (t^2 and t), so two nonzero eigenvalues, and their
    // sum is the trace of the closed form.
    let want = closed_form(&ab);
    let trace: f64 = (0..ab.len()).map(|i| want[i][i]).sum();
    let sum: f64 = eigen.iter().sum();
    assert!((sum - trace).abs() < 1e-12 * trace, "{sum} vs {trace}");
    assert!(
        eigen.iter().skip(2).all(|&l| l.abs() < 1e-12 * trace),
        "{eigen:?}"
    );
}

#[test]
fn the_optimizers_output_at_reparam_degree_15_has_its_closed_form() {
    // Quadratic curves under reparameterizations of degree 15: p d = 30.
    let dir = tempfile::tempdir().unwrap();
    curves(dir.path());
    splinessm(dir.path())
        .args(["optimize", "pop.json", "--reparam-degree", "15"])
        .args(["--reparam-coefficients", "16", "--max-iterations", "2"])
        .args(["--landmarks", "8", "--quiet", "-o", "out"])
        .assert()
        .success();
    let analytic = json_of(dir.path(), &["covariance", "out/optimized.json", "--json"]);
    assert_eq!(analytic["method"], "analytic");
    // Gauss with p d + 1 = 31 points per span is exact for formulation I (Table 2).
    let gauss = json_of(
        dir.path(),
        &[
            "covariance",
            "out/optimized.json",
            "--method",
            "gauss",
            "--json",
        ],
    );
    assert_eq!(gauss["points"], 31);
    let err = relative_difference(&matrix(&analytic), &matrix(&gauss));
    assert!(err < 1e-10, "analytic and exact Gauss differ by {err:e}");
    // The summary, which had panicked, prints.
    splinessm(dir.path())
        .args(["covariance", "out/optimized.json"])
        .assert()
        .success();
}
