//! The computing commands end to end on small data: `covariance` (summary, `--json`,
//! `--npy`, formulations and methods, points populations), `model` (mean and modes as
//! readable shapes, `--variations`, `--align`), `example` and `demo`, and `--threads 1`
//! against the default.

mod common;

use std::path::Path;

use common::{splinessm, write_text};
use predicates::prelude::*;
use serde_json::{json, Value};
use splinessm_io::{read_population, Population};

/// Writes the built-in example `name` (with extra arguments) to `dir/file`.
fn example(dir: &Path, file: &str, name: &str, extra: &[&str]) {
    splinessm(dir)
        .args(["example", name, "-o", file])
        .args(extra)
        .assert()
        .success()
        .stdout("")
        .stderr("");
}

/// The JSON that `splinessm` prints for `args`.
fn json_of(dir: &Path, args: &[&str]) -> Value {
    let out = splinessm(dir).args(args).assert().success().stderr("");
    serde_json::from_slice(&out.get_output().stdout).expect("one JSON object")
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

/// The rows of `--json`'s `matrix`.
fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v["matrix"]
        .as_array()
        .unwrap()
        .iter()
        .map(numbers)
        .collect()
}

fn assert_descending(values: &[f64]) {
    assert!(
        values.windows(2).all(|w| w[0] >= w[1]),
        "not descending: {values:?}"
    );
}

/// The largest absolute difference of two matrices, relative to the largest entry of `b`.
fn relative_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let scale = b.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    assert_eq!(a.len(), b.len());
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

#[test]
fn covariance_summary_names_the_population_the_method_and_the_norm() {
    let dir = tempfile::tempdir().unwrap();
    example(dir.path(), "lb.json", "line-bump", &[]);
    splinessm(dir.path())
        .args(["covariance", "lb.json"])
        .assert()
        .success()
        .stderr("")
        .stdout(
            predicate::str::contains("population   lb.json (4 curves, dimension 2)")
                .and(predicate::str::contains("formulation I, analytic"))
                .and(predicate::str::contains("|C|"))
                .and(predicate::str::contains("lambda_1"))
                .and(predicate::str::contains("matrix\n")),
        );
    splinessm(dir.path())
        .args(["covariance", "lb.json", "--formulation", "II"])
        .assert()
        .success()
        .stdout(
            predicate::str::contains("formulation II, gauss\n")
                .and(predicate::str::contains("quadrature   error-controlled")),
        );
}

#[test]
fn covariance_json_holds_a_symmetric_matrix_its_norm_and_descending_eigenvalues() {
    let dir = tempfile::tempdir().unwrap();
    example(dir.path(), "lb.json", "line-bump", &[]);
    for (args, method, points) in [
        (vec![], "analytic", Value::Null),
        (vec!["--method", "gauss"], "gauss", json!(3)),
        // The error-controlled rule: pieces, not a count per span.
        (vec!["--formulation", "II"], "gauss", Value::Null),
        (
            vec!["--formulation", "II", "--points", "10"],
            "gauss",
            json!(10),
        ),
        (
            vec![
                "--formulation",
                "II",
                "--method",
                "midpoint",
                "--points",
                "50",
            ],
            "midpoint",
            json!(50),
        ),
    ] {
        let mut all = vec!["covariance", "lb.json", "--json"];
        all.extend(&args);
        let v = json_of(dir.path(), &all);
        for key in [
            "formulation",
            "method",
            "points",
            "n_shapes",
            "matrix",
            "frobenius",
            "eigenvalues",
        ] {
            assert!(v.get(key).is_some(), "{args:?}: no {key}");
        }
        let formulation = if args.contains(&"II") { "II" } else { "I" };
        assert_eq!(v["formulation"], formulation, "{args:?}");
        assert_eq!(v["method"], method, "{args:?}");
        assert_eq!(v["points"], points, "{args:?}");
        assert_eq!(v["n_shapes"], 4);
        let m = matrix(&v);
        assert_eq!(m.len(), 4);
        for (i, row) in m.iter().enumerate() {
            assert_eq!(row.len(), 4);
            for (j, x) in row.iter().enumerate() {
                assert_eq!(*x, m[j][i], "{args:?}: not symmetric at ({i}, {j})");
            }
        }
        let frobenius = v["frobenius"].as_f64().unwrap();
        let direct = m.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
        assert!(
            (direct - frobenius).abs() <= 1e-13 * frobenius,
            "{args:?}: |matrix| {direct} != frobenius {frobenius}"
        );
        let eigenvalues = numbers(&v["eigenvalues"]);
        assert_eq!(eigenvalues.len(), 4);
        assert_descending(&eigenvalues);
        // The eigenvalues are those of the matrix: their squares sum to |C|^2 (eq. 48), and
        // the mean removal leaves one of them 0.
        let from_spectrum = eigenvalues.iter().map(|l| l * l).sum::<f64>().sqrt();
        assert!((from_spectrum - frobenius).abs() <= 1e-12 * frobenius);
        assert_eq!(eigenvalues[3], 0.0);
    }
}

#[test]
fn formulation_i_analytic_and_gauss_agree_to_rounding_through_the_cli() {
    let dir = tempfile::tempdir().unwrap();
    example(dir.path(), "lb.json", "line-bump", &[]);
    let analytic = json_of(dir.path(), &["covariance", "lb.json", "--json"]);
    for points in [None, Some("20")] {
        let mut args = vec!["covariance", "lb.json", "--json", "--method", "gauss"];
        if let Some(p) = points {
            args.extend(["--points", p]);
        }
        let gauss = json_of(dir.path(), &args);
        let d = relative_difference(&matrix(&gauss), &matrix(&analytic));
        assert!(d <= 1e-12, "points {points:?}: relative difference {d:e}");
        let (a, g) = (
            analytic["frobenius"].as_f64().unwrap(),
            gauss["frobenius"].as_f64().unwrap(),
        );
        assert!((a - g).abs() <= 1e-12 * a, "{a} vs {g}");
    }
}

#[test]
fn formulation_ii_analytic_is_refused_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    example(dir.path(), "lb.json", "line-bump", &[]);
    for command in ["covariance", "model"] {
        splinessm(dir.path())
            .args([
                command,
                "lb.json",
                "--formulation",
                "II",
                "--method",
                "analytic",
            ])
            .args(["-o", "out.json"])
            .assert()
            .code(1)
            .stdout("")
            .stderr(
                predicate::str::starts_with("error: ")
                    .and(predicate::str::contains(
                        "formulation II has no closed form",
                    ))
                    .and(predicate::str::contains("--method gauss")),
            );
        assert!(!dir.path().join("out.json").exists(), "{command}");
    }
}

#[test]
fn points_populations_use_the_discrete_forms_of_fig_3() {
    let dir = tempfile::tempdir().unwrap();
    example(
        dir.path(),
        "q.json",
        "quarter-circles",
        &["--scheme", "chord", "--count", "2000"],
    );
    let v = json_of(dir.path(), &["covariance", "q.json", "--json"]);
    assert_eq!(v["method"], "discrete");
    assert_eq!(v["formulation"], "I");
    assert_eq!(v["points"], 2000);
    assert_eq!(v["n_shapes"], 4);
    // Fig. 3(f): 0.1200 (the chord scheme converges to formulation II's 0.11995).
    let c = v["frobenius"].as_f64().unwrap();
    assert!((c - 0.1200).abs() < 5e-4, "|C| = {c}");
    let w = json_of(
        dir.path(),
        &["covariance", "q.json", "--json", "--formulation", "II"],
    );
    let c = w["frobenius"].as_f64().unwrap();
    assert!((c - 0.1200).abs() < 5e-4, "|C_II| = {c}");
    for extra in [
        ["--method", "gauss"],
        ["--method", "analytic"],
        ["--points", "10"],
    ] {
        splinessm(dir.path())
            .args(["covariance", "q.json"])
            .args(extra)
            .assert()
            .code(1)
            .stdout("")
            .stderr(predicate::str::contains(
                "a points population uses the discrete forms",
            ));
    }
}

#[test]
fn npy_holds_the_json_matrix_and_is_not_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    // 20 shapes: more than the summary prints, so the matrix is built for the .npy alone.
    example(dir.path(), "lb.json", "line-bump", &["--count", "20"]);
    let v = json_of(
        dir.path(),
        &["covariance", "lb.json", "--formulation", "II", "--json"],
    );
    splinessm(dir.path())
        .args([
            "covariance",
            "lb.json",
            "--formulation",
            "II",
            "--npy",
            "C.npy",
        ])
        .assert()
        .success()
        .stderr("")
        .stdout(predicate::str::contains("20 x 20"));
    let read = |path: &Path| {
        let bytes = std::fs::read(path).unwrap();
        let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
        assert_eq!(npy.shape(), &[20, 20]);
        assert_eq!(npy.order(), npyz::Order::C);
        assert_eq!(npy.dtype(), npyz::DType::new_scalar("<f8".parse().unwrap()));
        npy.into_vec::<f64>().unwrap()
    };
    let expected: Vec<f64> = matrix(&v).concat();
    assert_eq!(read(&dir.path().join("C.npy")), expected);
    // No overwrite without --force: nothing written, the old file intact.
    write_text(dir.path(), "C.npy", "old");
    splinessm(dir.path())
        .args([
            "covariance",
            "lb.json",
            "--npy",
            "C.npy",
            "-o",
            "summary.txt",
        ])
        .assert()
        .code(1)
        .stderr(predicate::str::contains(
            "C.npy exists: refusing to overwrite",
        ));
    assert_eq!(std::fs::read(dir.path().join("C.npy")).unwrap(), b"old");
    assert!(!dir.path().join("summary.txt").exists());
    splinessm(dir.path())
        .args(["covariance", "lb.json", "--formulation", "II"])
        .args(["--npy", "C.npy", "--force"])
        .assert()
        .success();
    assert_eq!(read(&dir.path().join("C.npy")), expected);
    splinessm(dir.path())
        .args(["covariance", "lb.json", "--npy", "-"])
        .assert()
        .code(1)
        .stdout("")
        .stderr(predicate::str::contains("--npy needs a file name"));
}

/// The shapes of a JSON array of shapes, read back by the population reader.
fn shapes_of(dir: &Path, name: &str, shapes: &Value) -> Population {
    let path = write_text(dir, name, &json!({ "shapes": shapes }).to_string());
    read_population(path).expect("readable shapes")
}

#[test]
fn model_writes_descending_eigenvalues_and_mean_and_modes_as_curves() {
    let dir = tempfile::tempdir().unwrap();
    example(dir.path(), "lb.json", "line-bump", &[]);
    for formulation in ["I", "II"] {
        let out = format!("model-{formulation}.json");
        let var = format!("var-{formulation}.json");
        splinessm(dir.path())
            .args(["model", "lb.json", "--formulation", formulation])
            .args(["-o", &out, "--variations", &var])
            .assert()
            .success()
            .stdout(predicate::str::contains("cumulative"))
            .stderr("");
        let text = std::fs::read_to_string(dir.path().join(&out)).unwrap();
        let m: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(m["formulation"], formulation);
        assert_eq!(m["n_shapes"], 4);
        assert_eq!(m["aligned"], false);
        let eigenvalues = numbers(&m["eigenvalues"]);
        assert_eq!(eigenvalues.len(), 4);
        assert_descending(&eigenvalues);
        assert!(eigenvalues[2] > 0.0 && eigenvalues[3] == 0.0);
        let explained: f64 = numbers(&m["explained_variance"]).iter().sum();
        assert!((explained - 1.0).abs() < 1e-12);
        // Mean and the 3 modes (the nonzero eigenvalues) are curves of the input's basis.
        let mut shapes = vec![m["mean"].clone()];
        shapes.extend(m["modes"].as_array().unwrap().iter().cloned());
        let Population::Curves(curves) = shapes_of(dir.path(), "shapes.json", &json!(shapes))
        else {
            panic!("mean and modes are not curves");
        };
        assert_eq!(curves.len(), 4);
        assert_eq!(curves[0].name.as_deref(), Some("mean"));
        assert_eq!(curves[3].name.as_deref(), Some("mode-3"));
        for c in &curves {
            assert_eq!((c.curve.degree(), c.curve.n_control()), (2, 12));
        }
        assert_eq!(m["scores"].as_array().unwrap().len(), 4);
        // Variations: the mean, then mean +- 2 sd of modes 1 to 3.
        let Population::Curves(v) = read_population(dir.path().join(&var)).unwrap() else {
            panic!("variations are not curves");
        };
        assert_eq!(v.len(), 1 + 2 * 3);
        assert_eq!(v[0].curve, curves[0].curve);
        assert_eq!(v[1].name.as_deref(), Some("mean+2sd-mode-1"));
        assert_eq!(v[6].name.as_deref(), Some("mean-2sd-mode-3"));
    }
}

#[test]
fn model_plot_draws_the_spectrum_and_the_modes_and_is_not_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    example(dir.path(), "lb.json", "line-bump", &[]);
    splinessm(dir.path())
        .args(["model", "lb.json", "-o", "m.json", "--plot", "m.svg"])
        .args(["--k", "3", "--variation-modes", "5"])
        .assert()
        .success()
        // The model went to a file: its summary goes to standard output.
        .stdout(
            predicate::str::starts_with("model of lb.json -> m.json: 4 shapes, formulation I")
                .and(predicate::str::contains("mode 1 ")),
        )
        .stderr("");
    let svg = std::fs::read_to_string(dir.path().join("m.svg")).unwrap();
    assert!(svg.starts_with("<svg"));
    let m: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("m.json")).unwrap()).unwrap();
    let explained = numbers(&m["explained_variance"]);
    for (k, share) in explained.iter().take(3).enumerate() {
        let caption = format!("mode {} ({:.1} % of the variance)", k + 1, 100.0 * share);
        assert!(svg.contains(&caption), "{caption} missing");
    }
    assert!(svg.contains("mean + 3 sd") && svg.contains("explained variance"));
    // Five modes asked for, three nonzero: no fourth panel.
    assert!(!svg.contains("mode 4 ("));
    // Two outputs naming one file are refused before any work; so is a missing folder,
    // and then no companion file is left.
    splinessm(dir.path())
        .args([
            "model",
            "lb.json",
            "--variations",
            "v.json",
            "--plot",
            "v.json",
        ])
        .assert()
        .code(1)
        .stderr(predicate::str::contains(
            "--variations and --plot name the same file",
        ));
    splinessm(dir.path())
        .args([
            "model",
            "lb.json",
            "--variations",
            "v.json",
            "--plot",
            "p.svg",
        ])
        .args(["-o", "no-folder/m.json"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("does not exist"));
    assert!(!dir.path().join("v.json").exists() && !dir.path().join("p.svg").exists());
    // An existing plot is refused before any work, and kept; --force replaces it.
    write_text(dir.path(), "old.svg", "mine");
    splinessm(dir.path())
        .args(["model", "lb.json", "--plot", "old.svg"])
        .assert()
        .code(1)
        .stdout("")
        .stderr(predicate::str::contains("old.svg exists"));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("old.svg")).unwrap(),
        "mine"
    );
    splinessm(dir.path())
        .args([
            "model", "lb.json", "--plot", "old.svg", "--force", "-o", "m2.json",
        ])
        .assert()
        .success();
    assert!(std::fs::read_to_string(dir.path().join("old.svg"))
        .unwrap()
        .starts_with("<svg"));
    splinessm(dir.path())
        .args(["model", "lb.json", "--plot", "-"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("--plot needs a file name"));
    // Surfaces: the modes in 3-D panels, mean and mean -/+ k sd as wireframes.
    example(dir.path(), "pb.json", "plane-bump", &["--count", "3"]);
    splinessm(dir.path())
        .args(["model", "pb.json", "-o", "pm.json", "--plot", "pm.svg"])
        .assert()
        .success()
        .stderr("");
    let svg = std::fs::read_to_string(dir.path().join("pm.svg")).unwrap();
    assert!(svg.contains("explained variance") && svg.contains("mode 1 ("));
    assert!(svg.contains("mean + 2 sd") && svg.contains("mean - 2 sd"));
    // 21 x 21 wireframes: 42 iso-lines per shape, three shapes per mode panel.
    assert!(svg.matches("<polyline").count() >= 2 * 3 * 42);
    // --flip-y draws image coordinates: the same figure with y labels negated.
    splinessm(dir.path())
        .args([
            "model", "lb.json", "-o", "m3.json", "--plot", "flip.svg", "--flip-y",
        ])
        .assert()
        .success();
    assert!(std::fs::read_to_string(dir.path().join("flip.svg"))
        .unwrap()
        .contains("mode 1 ("));
}

#[test]
fn model_align_reports_its_iterations_and_keeps_the_variance_of_shape() {
    let dir = tempfile::tempdir().unwrap();
    example(dir.path(), "lb.json", "line-bump", &[]);
    let plain = json_of(dir.path(), &["model", "lb.json"]);
    for extra in [vec!["--align"], vec!["--align", "--scale"]] {
        let mut args = vec!["model", "lb.json"];
        args.extend(&extra);
        let m = json_of(dir.path(), &args);
        assert_eq!(m["aligned"], true, "{extra:?}");
        assert!(m["align_iterations"].as_u64().is_some(), "{extra:?}");
        let eigenvalues = numbers(&m["eigenvalues"]);
        assert_descending(&eigenvalues);
        // Alignment only removes variance (rigid motion, scale), never adds it.
        let total: f64 = eigenvalues.iter().sum();
        let before: f64 = numbers(&plain["eigenvalues"]).iter().sum();
        assert!(
            total <= before * (1.0 + 1e-12),
            "{extra:?}: {total} > {before}"
        );
    }
    splinessm(dir.path())
        .args(["model", "lb.json", "--scale"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--align"));
}

#[test]
fn every_example_is_a_readable_population_of_the_paper() {
    let dir = tempfile::tempdir().unwrap();
    example(dir.path(), "q.json", "quarter-circles", &[]);
    example(dir.path(), "lb.json", "line-bump", &[]);
    example(dir.path(), "pb.json", "plane-bump", &[]);
    example(dir.path(), "lb6.json", "line-bump", &["--count", "6"]);
    let Population::Points(q) = read_population(dir.path().join("q.json")).unwrap() else {
        panic!("quarter circles are points");
    };
    assert_eq!(q.len(), 4);
    assert!(q.iter().all(|s| s.points.len() == 16 && s.dim() == 2));
    let Population::Curves(l) = read_population(dir.path().join("lb.json")).unwrap() else {
        panic!("line-bump is curves");
    };
    assert_eq!(l.len(), 4);
    assert!(l
        .iter()
        .all(|s| (s.curve.degree(), s.curve.n_control()) == (2, 12)));
    let Population::Surfaces(p) = read_population(dir.path().join("pb.json")).unwrap() else {
        panic!("plane-bump is surfaces");
    };
    assert_eq!(p.len(), 4);
    assert!(p
        .iter()
        .all(|s| (s.surface.degree(), s.surface.n_control(), s.dim()) == ((2, 2), (11, 11), 3)));
    assert_eq!(
        read_population(dir.path().join("lb6.json")).unwrap().len(),
        6
    );
    // To standard output: the same file.
    let out = splinessm(dir.path())
        .args(["example", "line-bump"])
        .assert()
        .success();
    assert_eq!(
        out.get_output().stdout,
        std::fs::read(dir.path().join("lb.json")).unwrap()
    );
    splinessm(dir.path())
        .args(["example", "line-bump", "-o", "lb.json"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("refusing to overwrite"));
    splinessm(dir.path())
        .args(["example", "circle"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("circle"));
}

/// The names a `results in DIR/ (a, b, c*.json, sub/)` line of the demo lists, with DIR.
fn listed(line: &str) -> Option<(String, Vec<String>)> {
    let rest = &line[line.find("results in ")? + "results in ".len()..];
    let (dir, names) = rest.split_once(" (")?;
    let names = names.strip_suffix(')')?;
    Some((
        dir.trim_end_matches('/').to_string(),
        names.split(", ").map(str::to_string).collect(),
    ))
}

#[test]
fn demo_writes_the_files_it_lists_and_refuses_a_non_empty_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = splinessm(dir.path())
        .args(["demo", "--dir", "out"])
        .assert()
        .success()
        .stderr("");
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    // Every "results in DIR/ (...)" line names what is there: files, `*` patterns, folders.
    let lists: Vec<(String, Vec<String>)> = stdout.lines().filter_map(listed).collect();
    assert!(lists.iter().any(|(d, _)| d == "out"), "{stdout}");
    for (folder, names) in &lists {
        let folder = dir.path().join(folder);
        let present: Vec<String> = std::fs::read_dir(&folder)
            .unwrap_or_else(|e| panic!("{}: {e}", folder.display()))
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        for name in names {
            let found = if let Some(sub) = name.strip_suffix('/') {
                folder.join(sub).is_dir()
            } else if let Some((head, tail)) = name.split_once('*') {
                present
                    .iter()
                    .any(|p| p.starts_with(head) && p.ends_with(tail) && folder.join(p).is_file())
            } else {
                folder.join(name).is_file()
            };
            assert!(found, "{name} is listed but not in {}", folder.display());
        }
    }
    for f in [
        "model-I.json",
        "model-II.json",
        "variations-I.json",
        "variations-II.json",
        "model-I.svg",
        "model-II.svg",
    ] {
        assert!(dir.path().join("out").join(f).is_file(), "no {f}");
        assert!(stdout.contains(&format!("out/{f}")), "{f} is not listed");
    }
    let summary = std::fs::read_to_string(dir.path().join("out/summary.txt")).unwrap();
    assert!(stdout.starts_with(&summary));
    assert_eq!(
        read_population(dir.path().join("out/line-bump.json"))
            .unwrap()
            .len(),
        4
    );
    assert_eq!(
        read_population(dir.path().join("out/variations-II.json"))
            .unwrap()
            .len(),
        7
    );
    splinessm(dir.path())
        .args(["demo", "--dir", "out"])
        .assert()
        .code(1)
        .stdout("")
        .stderr(predicate::str::contains("not empty"));
    splinessm(dir.path())
        .args(["demo", "--dir", "out", "--force"])
        .assert()
        .success();
    write_text(dir.path(), "file", "");
    splinessm(dir.path())
        .args(["demo", "--dir", "file"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("is a file"));
}

#[test]
fn one_thread_gives_the_results_of_the_default() {
    let dir = tempfile::tempdir().unwrap();
    example(dir.path(), "pb.json", "plane-bump", &[]);
    example(dir.path(), "lb.json", "line-bump", &["--count", "30"]);
    for args in [
        vec!["covariance", "pb.json", "--json"],
        vec!["covariance", "pb.json", "--json", "--formulation", "II"],
        vec!["covariance", "lb.json", "--json", "--formulation", "II"],
        vec!["model", "lb.json"],
    ] {
        let default = json_of(dir.path(), &args);
        let mut one = args.clone();
        one.extend(["--threads", "1"]);
        let one = json_of(dir.path(), &one);
        if args[0] == "covariance" {
            let d = relative_difference(&matrix(&one), &matrix(&default));
            assert!(d <= 1e-14, "{args:?}: {d:e}");
        }
        let (a, b) = (
            numbers(&one["eigenvalues"]),
            numbers(&default["eigenvalues"]),
        );
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-12 * b[0], "{args:?}: {x} vs {y}");
        }
    }
    splinessm(dir.path())
        .args(["covariance", "lb.json", "--threads", "0"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("--threads must be at least 1"));
}
