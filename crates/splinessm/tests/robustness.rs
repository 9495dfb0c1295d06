//! Inputs found by mutating valid population files and flag values: each must end in one
//! line `error: ...` on stderr with exit code 1 (never a panic, an abort on a failed
//! allocation, or a hang), and leave no output behind.

mod common;

use std::path::Path;

use common::{curve, curves, refused, splinessm, surface, write_population, write_text};
use serde_json::{json, Value};

/// Three surfaces, as `surfaces.json` in `dir`.
fn surfaces(dir: &Path) {
    let mut shapes: Vec<Value> = (0..3).map(|i| surface(&format!("s{i}"))).collect();
    for (i, s) in shapes.iter_mut().enumerate() {
        s["control_points"][1][1][2] = json!(2.0 + 0.5 * i as f64);
    }
    write_population(dir, "surfaces.json", &shapes);
}

/// Files in `dir` other than the inputs named.
fn left(dir: &Path, inputs: &[&str]) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !inputs.contains(&n.as_str()))
        .collect()
}

#[test]
fn optimize_refusing_huge_coordinates_leaves_no_files() {
    // Coordinates of 1e308 are finite, and the landmark weights of the quality measures
    // overflowed after optimized.json, history.csv and landmarks.json had been written.
    // They are refused when the file is read now (at most 1e100); the staging that keeps a
    // later failure from leaving files is tested in output.rs.
    let dir = tempfile::tempdir().unwrap();
    curves(dir.path());
    let text = std::fs::read_to_string(dir.path().join("pop.json")).unwrap();
    let mut pop: Value = serde_json::from_str(&text).unwrap();
    pop["shapes"][1]["control_points"][2][0] = json!(1e308);
    write_text(dir.path(), "huge.json", &pop.to_string());
    let args = [
        "optimize",
        "huge.json",
        "--max-iterations",
        "3",
        "--quiet",
        "-o",
        "out",
    ];
    refused(dir.path(), &args, "error: ");
    assert!(
        !dir.path().join("out").exists(),
        "the folder it created stays"
    );

    // Into an earlier folder with --force: the folder keeps what it had, nothing more.
    std::fs::create_dir(dir.path().join("old")).unwrap();
    std::fs::write(dir.path().join("old/report.json"), "earlier").unwrap();
    let args = [
        "optimize",
        "huge.json",
        "--max-iterations",
        "3",
        "--quiet",
        "--force",
        "-o",
        "old",
    ];
    refused(dir.path(), &args, "error: ");
    assert_eq!(left(&dir.path().join("old"), &[]), ["report.json"]);
    let kept = std::fs::read_to_string(dir.path().join("old/report.json")).unwrap();
    assert_eq!(kept, "earlier");
}

#[test]
fn optimize_still_writes_its_folder() {
    let dir = tempfile::tempdir().unwrap();
    curves(dir.path());
    splinessm(dir.path())
        .args([
            "optimize",
            "pop.json",
            "--max-iterations",
            "3",
            "--landmarks",
            "8",
        ])
        .args(["--quiet", "-o", "out"])
        .assert()
        .success();
    let mut files = left(&dir.path().join("out"), &[]);
    files.sort();
    assert!(files.iter().all(|f| !f.starts_with('.')), "{files:?}");
    for f in [
        "optimized.json",
        "history.csv",
        "landmarks.json",
        "report.json",
    ] {
        assert!(files.iter().any(|x| x == f), "{f} missing: {files:?}");
    }
}

#[test]
fn huge_flag_values_are_refused_before_any_allocation() {
    // Each of these aborted on a failed allocation (exit 134, "memory allocation of ...
    // failed"), spawned threads without end, or ran for hours.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    curves(d);
    surfaces(d);
    let huge = "99999999999";
    let opt = [
        "--max-iterations",
        "3",
        "--landmarks",
        "8",
        "--quiet",
        "-o",
        "out",
    ];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["covariance", "pop.json", "--threads", huge],
            "at most 1024 threads",
        ),
        (
            vec![
                "covariance",
                "pop.json",
                "--method",
                "midpoint",
                "--points",
                huge,
            ],
            "the mid-point rule would sample more than 100000000 coordinates",
        ),
        (
            vec![
                "model",
                "surfaces.json",
                "--method",
                "midpoint",
                "--points",
                "99999",
                "-o",
                "m.json",
            ],
            "the mid-point rule would sample more than 100000000 coordinates",
        ),
        (
            vec!["example", "line-bump", "--count", huge, "-o", "e.json"],
            "choose a smaller count",
        ),
        (
            vec!["study", "reparam", "--max-points", huge, "-o", "study"],
            "--max-points 99999999999: at most 1000000",
        ),
        (
            vec!["example", "plane-bump", "--count", "300000", "-o", "e.json"],
            "choose a smaller count",
        ),
        (
            vec![
                "example",
                "quarter-circles",
                "--count",
                huge,
                "-o",
                "e.json",
            ],
            "points per arc would make more than",
        ),
        (
            vec![
                "evaluate",
                "pop.json",
                "--landmarks",
                "5",
                "--samples",
                huge,
            ],
            "random shapes of 4 shapes are too many",
        ),
        (
            [
                &["optimize", "pop.json", "--landmarks", huge],
                &opt[..2],
                &opt[4..],
            ]
            .concat(),
            "--landmarks 99999999999: the landmarks would have more than",
        ),
        (
            [
                &["optimize", "pop.json", "--reparam-coefficients", huge],
                &opt[..],
            ]
            .concat(),
            "more than 10000000 variables",
        ),
        (
            [
                &["optimize", "surfaces.json", "--reparam-coefficients", huge],
                &opt[..],
            ]
            .concat(),
            "more than 10000000 variables",
        ),
        (
            [
                &[
                    "optimize",
                    "surfaces.json",
                    "--method",
                    "gauss",
                    "--points",
                    huge,
                ],
                &opt[..],
            ]
            .concat(),
            "Gauss rules have 1 to 64 points per span, got 99999999999",
        ),
        (
            [&["optimize", "pop.json", "--points", "0"], &opt[..]].concat(),
            "Gauss rules have 1 to 64 points per span, got 0",
        ),
        (
            [
                &[
                    "optimize",
                    "pop.json",
                    "--reparam-degree",
                    "18446744073709551615",
                ],
                &opt[..],
            ]
            .concat(),
            "needs at least 18446744073709551615 coefficients",
        ),
        (
            [
                &[
                    "optimize",
                    "surfaces.json",
                    "--reparam-degree",
                    "18446744073709551615",
                ],
                &opt[..],
            ]
            .concat(),
            "needs at least 18446744073709551615 coefficients",
        ),
        (
            // lambda / lambda_cut overflows: the description length was inf, and the run
            // "succeeded" with inf in history.csv and report.json.
            [
                &["optimize", "pop.json", "--lambda-cut", "5e-324"],
                &opt[..],
            ]
            .concat(),
            "the description length at the start is inf",
        ),
    ];
    for (args, expected) in &cases {
        refused(d, args, expected);
        assert_eq!(
            left(d, &["pop.json", "surfaces.json"]),
            Vec::<String>::new(),
            "{args:?}"
        );
    }
}

#[test]
fn populations_too_large_for_an_ns_by_ns_matrix_are_refused() {
    // 20 001 one-point shapes: the nS x nS matrix of --json, of the optimizer and the
    // leave-one-out of the quality measures would take 3.2 GB and more (100 000 shapes
    // panicked in faer on an 80 GB allocation).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let many = |make: &dyn Fn(usize) -> Value| -> String {
        let shapes: Vec<String> = (0..20_001).map(|i| make(i).to_string()).collect();
        format!("{{\"shapes\": [{}]}}", shapes.join(",\n"))
    };
    write_text(
        d,
        "points.json",
        &many(&|i| json!({"type": "points", "points": [[i as f64 * 1e-3, 1.0]]})),
    );
    write_text(
        d,
        "curves.json",
        &many(&|i| {
            let mut c = curve("");
            c.as_object_mut().unwrap().remove("name");
            c["control_points"][1][1] = json!(2.0 + i as f64 * 1e-4);
            c
        }),
    );
    refused(
        d,
        &["covariance", "points.json", "--json"],
        "20001 shapes: JSON and .npy outputs hold the nS x nS matrix",
    );
    refused(
        d,
        &["covariance", "points.json", "--npy", "c.npy"],
        "20001 shapes: JSON and .npy outputs hold the nS x nS matrix",
    );
    refused(d, &["evaluate", "points.json"], "20001 shapes are too many");
    refused(
        d,
        &[
            "optimize",
            "curves.json",
            "--max-iterations",
            "1",
            "--quiet",
            "-o",
            "out",
        ],
        "optimization takes at most 20000 shapes",
    );
    assert_eq!(
        left(d, &["points.json", "curves.json"]),
        Vec::<String>::new()
    );
    // The summary needs no nS x nS matrix and still works.
    splinessm(d)
        .args(["covariance", "points.json"])
        .assert()
        .success();
}

#[test]
fn a_key_given_twice_is_refused_naming_the_shape_and_the_key() {
    // serde_json keeps the last of two equal keys; the file must be refused instead.
    let dir = tempfile::tempdir().unwrap();
    curves(dir.path());
    let text = std::fs::read_to_string(dir.path().join("pop.json")).unwrap();
    let twice = text.replacen(r#""degree":2"#, r#""degree":2,"degree":1"#, 2);
    assert_ne!(twice, text, "the population names its degree as expected");
    write_text(dir.path(), "twice.json", &twice);
    refused(
        dir.path(),
        &["covariance", "twice.json"],
        r#"twice.json: shape 0 ("c0"): field "degree": given twice"#,
    );
    let inner = text.replacen(r#""knots":["#, r#""knots":[0,0,1,1],"knots":["#, 1);
    write_text(dir.path(), "knots.json", &inner);
    refused(
        dir.path(),
        &["model", "knots.json", "-o", "m.json"],
        r#"shape 0 ("c0"): field "knots": given twice"#,
    );
    assert!(!dir.path().join("m.json").exists());
}
