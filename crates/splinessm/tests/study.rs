//! `splinessm study`: the tables, plots and summary it writes, the numbers of Fig. 11-12
//! (formulation II the same under every parameterization, formulation I not), and the rule
//! that a folder with files in it is not written into without --force.

mod common;

use common::splinessm;
use predicates::prelude::*;

/// The rows of a CSV file, header first.
fn csv_rows(path: &std::path::Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn study_reparam_writes_fig_11_12_and_refuses_to_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    splinessm(dir.path())
        .args(["study", "reparam", "--max-points", "100", "-o", "out"])
        .assert()
        .success()
        .stdout(predicate::str::contains("spread of the limits"));
    let out = dir.path().join("out");
    for f in [
        "reparam.csv",
        "summary.txt",
        "fig10b-reparams.svg",
        "fig10d-landmarks-rb.svg",
        "fig11a-norm-I.svg",
        "fig11b-norm-II.svg",
        "fig12a-lambda1-I.svg",
        "fig12b-lambda1-II.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let svg = std::fs::read_to_string(out.join("fig11a-norm-I.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("C_I (Rb)") && svg.contains("limit (Ra)"));
    let rows = csv_rows(&out.join("reparam.csv"));
    assert_eq!(
        rows[0],
        [
            "parameterization",
            "formulation",
            "method",
            "points",
            "norm",
            "lambda1"
        ]
    );
    // 3 parameterizations x 2 formulations x (1 limit + 9 counts from 10 to 100).
    assert_eq!(rows.len(), 1 + 3 * 2 * 10);
    let limit = |case: &str, f: &str| -> f64 {
        rows.iter()
            .find(|r| r[0] == case && r[1] == f && r[2] != "midpoint")
            .unwrap()[4]
            .parse()
            .unwrap()
    };
    let ii = limit("identity", "II");
    for case in ["Ra", "Rb"] {
        assert!(
            (limit(case, "II") - ii).abs() < 1e-10 * ii,
            "{case}: FII changed"
        );
        assert!(
            (limit(case, "I") - limit("identity", "I")).abs() > 1e-2,
            "{case}: FI"
        );
    }
    // docs/examples.md: |C_I| 18.3821 (identity), 18.1496 (Ra), 11.3525 (Rb); |C_II| 19.3166.
    for (case, value) in [("identity", 18.3821), ("Ra", 18.1496), ("Rb", 11.3525)] {
        assert!((limit(case, "I") - value).abs() < 1e-4, "{case}");
    }
    assert!((ii - 19.3166).abs() < 1e-4);

    splinessm(dir.path())
        .args(["study", "reparam", "--max-points", "100", "-o", "out"])
        .assert()
        .failure()
        .code(1)
        .stderr(predicate::str::contains("not empty").and(predicate::str::contains("--force")));
    splinessm(dir.path())
        .args([
            "study",
            "reparam",
            "--max-points",
            "20",
            "-o",
            "out",
            "--force",
        ])
        .assert()
        .success();
    // nP = 10, 13, 18, 20 and the limit.
    assert_eq!(csv_rows(&out.join("reparam.csv")).len(), 1 + 3 * 2 * 5);
    splinessm(dir.path())
        .args(["study", "reparam", "--max-points", "5", "-o", "other"])
        .assert()
        .failure()
        .stderr(predicate::str::contains("--max-points 5"));
    assert!(!dir.path().join("other").exists());
}

#[test]
fn study_surface_writes_the_error_table() {
    let dir = tempfile::tempdir().unwrap();
    splinessm(dir.path())
        .args([
            "study",
            "surface",
            "--max-points",
            "3",
            "--reference",
            "6",
            "-o",
            "s",
        ])
        .assert()
        .success()
        .stdout(predicate::str::contains("cell-preserving FII"));
    let out = dir.path().join("s");
    for f in [
        "surface.csv",
        "summary.txt",
        "surface-errors.svg",
        "reparam-smooth.svg",
        "reparam-cell-preserving.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let rows = csv_rows(&out.join("surface.csv"));
    assert_eq!(rows[0][5], "error");
    // 2 kinds x 2 formulations x (reference + 3 counts).
    assert_eq!(rows.len(), 1 + 2 * 2 * 4);
    let error = |case: &str, f: &str, n: &str| -> f64 {
        rows.iter()
            .find(|r| r[0] == case && r[1] == f && r[2] == n)
            .unwrap()[5]
            .parse()
            .unwrap()
    };
    for case in ["smooth", "cell-preserving"] {
        for f in ["I", "II"] {
            assert_eq!(error(case, f, "6"), 0.0);
            assert!(error(case, f, "3") < error(case, f, "1"), "{case} {f}");
        }
    }
    splinessm(dir.path())
        .args([
            "study",
            "surface",
            "--max-points",
            "4",
            "--reference",
            "4",
            "-o",
            "t",
        ])
        .assert()
        .failure()
        .stderr(predicate::str::contains("must exceed"));
}
