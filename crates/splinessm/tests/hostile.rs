//! Bad but valid input that gave a silent wrong number, a panic, a file the tool could not
//! read back, or a message with the wrong cause: each is a right answer or a refusal with
//! the real reason now, exit code 1 and no output.

mod common;

use std::path::Path;

use common::{curve, curves, refused, splinessm, write_population};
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

/// Files in `dir` other than the inputs named.
fn left(dir: &Path, inputs: &[&str]) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !inputs.contains(&n.as_str()))
        .collect()
}

fn segment(name: &str, from: [f64; 2], to: [f64; 2]) -> Value {
    json!({"type": "curve", "name": name, "degree": 1, "knots": [0, 0, 1, 1],
           "control_points": [from, to]})
}

#[test]
fn formulation_ii_refuses_a_mean_of_zero_length_whatever_the_points() {
    // A segment and its reverse: the mean is a point, its length rounding; the covariance
    // was that rounding's noise and changed with --points.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_population(
        d,
        "cancel.json",
        &[
            segment("there", [0.0, 0.0], [1.0, 0.5]),
            segment("back", [1.0, 0.5], [0.0, 0.0]),
        ],
    );
    for extra in [&[][..], &["--points", "7"], &["--points", "40"]] {
        let args = [
            &["covariance", "cancel.json", "--formulation", "II"][..],
            extra,
        ]
        .concat();
        refused(d, &args, "the mean is degenerate");
    }
    let args = [
        "covariance",
        "cancel.json",
        "--formulation",
        "II",
        "--method",
        "midpoint",
    ];
    refused(d, &args, "the mean is degenerate");
    // Sampled as landmarks: the discrete form refuses it too.
    splinessm(d)
        .args(["sample", "cancel.json", "--count", "9", "-o", "pts.json"])
        .assert()
        .success();
    refused(
        d,
        &["covariance", "pts.json", "--formulation", "II"],
        "the mean is degenerate",
    );
    // The optimizer names the mean, not lambda_cut.
    let args = [
        "optimize",
        "cancel.json",
        "--max-iterations",
        "2",
        "--quiet",
        "-o",
        "out",
    ];
    refused(d, &args, "the mean is degenerate");
    assert_eq!(left(d, &["cancel.json", "pts.json"]), Vec::<String>::new());
    // Formulation I has no mean weight and takes it.
    splinessm(d)
        .args(["covariance", "cancel.json"])
        .assert()
        .success();
}

#[test]
fn a_differing_grid_or_point_count_is_refused_wherever_the_shape_is() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let set = |name: &str, n: usize, grid: Option<[usize; 2]>| {
        let pts: Vec<[f64; 2]> = (0..n)
            .map(|i| [i as f64, (i * i % 5) as f64 + name.len() as f64 * 0.1])
            .collect();
        let mut v = json!({"type": "points", "name": name, "points": pts});
        if let Some(g) = grid {
            v["grid"] = json!(g);
        }
        v
    };
    // The grid was read from shape 0 only: reordering the shapes changed the covariance.
    write_population(
        d,
        "grids.json",
        &[
            set("a", 6, Some([2, 3])),
            set("bb", 6, Some([2, 3])),
            set("ccc", 6, Some([3, 2])),
        ],
    );
    refused(
        d,
        &["covariance", "grids.json", "--formulation", "II"],
        r#"shape 2 ("ccc"): field "grid": a 3 x 2 grid, but shape 0 ("a") is a 2 x 3 grid"#,
    );
    write_population(
        d,
        "first.json",
        &[
            set("ccc", 6, Some([3, 2])),
            set("a", 6, Some([2, 3])),
            set("bb", 6, Some([2, 3])),
        ],
    );
    refused(
        d,
        &["evaluate", "first.json"],
        r#"shape 1 ("a"): field "grid": a 2 x 3 grid, but shape 0 ("ccc") is a 3 x 2 grid"#,
    );
    // Unequal landmark counts name the file and both shapes.
    write_population(
        d,
        "counts.json",
        &[set("a", 4, None), set("bb", 4, None), set("ccc", 5, None)],
    );
    for command in [
        &["covariance", "counts.json"][..],
        &["model", "counts.json", "-o", "m.json"],
        &["align", "counts.json"],
        &["evaluate", "counts.json"],
    ] {
        refused(
            d,
            command,
            r#"counts.json: shape 2 ("ccc") has 5 points, but shape 0 ("a") has 4"#,
        );
    }
    assert_eq!(
        left(d, &["grids.json", "first.json", "counts.json"]),
        Vec::<String>::new()
    );
}

/// `pop.json` of [`curves`] with every coordinate times `scale`, as `name`.
fn scaled(dir: &Path, name: &str, scale: f64) {
    let text = std::fs::read_to_string(dir.join("pop.json")).unwrap();
    let mut pop: Value = serde_json::from_str(&text).unwrap();
    for shape in pop["shapes"].as_array_mut().unwrap() {
        for p in shape["control_points"].as_array_mut().unwrap() {
            for x in p.as_array_mut().unwrap() {
                *x = json!(x.as_f64().unwrap() * scale);
            }
        }
    }
    std::fs::write(dir.join(name), pop.to_string()).unwrap();
}

fn control_points(dir: &Path, file: &str) -> Vec<f64> {
    let pop: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(file)).unwrap()).unwrap();
    pop["shapes"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|s| s["control_points"].as_array().unwrap().clone())
        .flat_map(|p| p.as_array().unwrap().clone())
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn coordinates_from_1e_200_to_1e100_give_the_scaled_answer_or_the_real_reason() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    curves(d);
    let unit = json_of(d, &["covariance", "pop.json", "--json"]);
    let f1 = unit["frobenius"].as_f64().unwrap();
    // Eigenvalues are in units squared: 1e100 coordinates give 1e200 times the numbers
    // (the Frobenius norm overflowed from 1e78 on), 1e-140 give 1e-280 times them.
    for (scale, file) in [
        // The largest coordinate, 3 x 3e99, stays under the reader's limit of 1e100.
        (3e99, "big.json"),
        (1e78, "78.json"),
        (1e-140, "small.json"),
    ] {
        scaled(d, file, scale);
        for formulation in ["I", "II"] {
            let reference = if formulation == "I" {
                unit.clone()
            } else {
                json_of(
                    d,
                    &["covariance", "pop.json", "--formulation", "II", "--json"],
                )
            };
            let got = json_of(
                d,
                &["covariance", file, "--formulation", formulation, "--json"],
            );
            let (a, b) = (
                got["frobenius"].as_f64().expect("a finite norm"),
                reference["frobenius"].as_f64().unwrap() * scale * scale,
            );
            assert!(
                (a / b - 1.0).abs() < 1e-12,
                "{scale:e} {formulation}: {a:e} vs {b:e}"
            );
            let (l, r) = (&got["eigenvalues"][0], &reference["eigenvalues"][0]);
            let (l, r) = (l.as_f64().unwrap(), r.as_f64().unwrap() * scale * scale);
            assert!(
                (l / r - 1.0).abs() < 1e-12,
                "{scale:e} {formulation}: {l:e} vs {r:e}"
            );
        }
    }
    assert!(f1 > 0.0);
    // 1e-200: the covariance (1e-400) is below float64: refused with the reason.
    scaled(d, "tiny.json", 1e-200);
    for args in [
        &["covariance", "tiny.json"][..],
        &["model", "tiny.json", "-o", "m.json"],
        &["evaluate", "tiny.json"],
        &["optimize", "tiny.json", "--quiet", "-o", "out"],
    ] {
        refused(d, args, "multiply the coordinates by 1e200");
    }
    // Alignment works at any size: the aligned shapes of 1e-200 are those of 1 times
    // 1e-200, and with --scale (the mean brought to size 1) those of 1 (they came back as
    // zeros).
    for (scale, factor) in [(false, 1e-200), (true, 1.0)] {
        let with = |file: &str, out: &str| {
            let mut args = vec!["align", file, "-o", out, "--force"];
            if scale {
                args.push("--scale");
            }
            splinessm(d).args(&args).assert().success();
        };
        with("pop.json", "a1.json");
        with("tiny.json", "a2.json");
        let (a, b) = (control_points(d, "a1.json"), control_points(d, "a2.json"));
        let top = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(top > 0.0);
        for (x, y) in a.iter().zip(&b) {
            assert!(
                (y / factor - x).abs() <= 1e-12 * top,
                "scale {scale}: {x:e} vs {y:e}"
            );
        }
    }
}

#[test]
fn variations_that_could_not_be_read_back_are_not_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    curves(d);
    let args = [
        "model",
        "pop.json",
        "--variations",
        "v.json",
        "--k",
        "1e300",
        "-o",
        "m.json",
    ];
    refused(
        d,
        &args,
        "beyond the 1e100 a population file holds; choose a smaller k",
    );
    assert_eq!(left(d, &["pop.json"]), Vec::<String>::new());
    // A negative k is a number, not a flag; the labels show k with 6 digits at most.
    splinessm(d)
        .args([
            "model",
            "pop.json",
            "--variations",
            "v.json",
            "--k",
            "-1.2345678",
        ])
        .args(["-o", "m.json"])
        .assert()
        .success();
    let text = std::fs::read_to_string(d.join("v.json")).unwrap();
    assert!(text.contains("mean+-1.23457sd-mode-1"), "{text}");
    splinessm(d)
        .args(["covariance", "v.json"])
        .assert()
        .success();
}

#[test]
fn messages_give_the_real_cause() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    curves(d);
    refused(
        d,
        &["optimize", "pop.json", "--lambda-cut", "-1", "--quiet", "-o", "out"],
        "lambda_cut must be a positive number (a variance in the shapes' units squared), got -1; leave it out for the default",
    );
    refused(
        d,
        &[
            "covariance",
            "pop.json",
            "--formulation",
            "II",
            "--method",
            "midpoint",
            "--points",
            "1",
        ],
        "needs at least 2 points per direction, got 1",
    );
    refused(
        d,
        &[
            "optimize",
            "pop.json",
            "--method",
            "midpoint",
            "--landmarks",
            "1",
            "--quiet",
            "-o",
            "out",
        ],
        "landmarks",
    );
    // A chord of 1e-200 is not two equal points: chord-length fitting works on it.
    let pts: Vec<[f64; 2]> = (0..8)
        .map(|i| [i as f64 * 1e-200, ((i * 3) % 5) as f64 * 1e-200])
        .collect();
    write_population(
        d,
        "tiny-points.json",
        &[json!({"type": "points", "name": "p", "points": pts})],
    );
    splinessm(d)
        .args(["fit", "tiny-points.json", "--parameterization", "chord"])
        .args(["--degree", "2", "--control-points", "4", "-o", "fit.json"])
        .assert()
        .success();
    assert_eq!(
        left(d, &["pop.json", "tiny-points.json", "fit.json"]),
        Vec::<String>::new()
    );
}

#[test]
fn huge_reparameterization_and_landmark_counts_are_refused_with_the_figure() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    curves(d);
    let opt = ["--max-iterations", "1", "--quiet", "-o", "out"];
    refused(
        d,
        &[&["optimize", "pop.json", "--reparam-coefficients", "100000"][..], &opt].concat(),
        "100000 reparameterization coefficients: their basis table holds 100000^2 x 7 numbers (560 GB), more than the limit of 400000000 (3.2 GB); choose at most 7559 coefficients",
    );
    refused(
        d,
        &[&["optimize", "pop.json", "--landmarks", "10000000"][..], &opt].concat(),
        "10000000 landmarks per shape: landmarks.json would hold 80000000 numbers, up to 2.08 GB, more than the 1.07 GB an output may weigh: choose at most 5162220 landmarks",
    );
    assert_eq!(left(d, &["pop.json"]), Vec::<String>::new());
    // 40 000 control points: the exact covariance keeps the mass matrix in band storage
    // (the dense one would take 12.8 GB).
    let n = 40_000;
    let shapes: Vec<Value> = (0..3)
        .map(|s| {
            let mut c = curve(&format!("long{s}"));
            let mut knots = vec![0.0; 3];
            knots.extend((1..n - 2).map(|i| i as f64 / (n - 2) as f64));
            knots.extend(vec![1.0; 3]);
            let pts: Vec<[f64; 2]> = (0..n)
                .map(|i| [i as f64, ((i * (s + 2)) % 7) as f64])
                .collect();
            c["knots"] = json!(knots);
            c["control_points"] = json!(pts);
            c
        })
        .collect();
    write_population(d, "long.json", &shapes);
    let got = json_of(d, &["covariance", "long.json", "--json"]);
    assert!(got["frobenius"].as_f64().unwrap() > 0.0);
}

#[test]
fn report_json_is_bit_identical_on_one_and_two_threads() {
    // The quality measures' eigendecompositions ran on faer's global parallelism (every
    // thread of the pool) and rounded differently with the thread count.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let hands = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/hands/hands.points.json");
    splinessm(d)
        .arg("fit")
        .arg(&hands)
        .args([
            "--degree",
            "3",
            "--control-points",
            "12",
            "-o",
            "hands.json",
        ])
        .assert()
        .success();
    let report = |threads: &str| -> String {
        let out = format!("out{threads}");
        splinessm(d)
            .args([
                "optimize",
                "hands.json",
                "--method",
                "midpoint",
                "--landmarks",
                "48",
            ])
            .args([
                "--max-iterations",
                "2",
                "--threads",
                threads,
                "--quiet",
                "-o",
                &out,
            ])
            .assert()
            .success();
        let text = std::fs::read_to_string(d.join(&out).join("report.json")).unwrap();
        // Everything but the wall time.
        text.lines()
            .filter(|l| !l.contains("\"wall_seconds\""))
            .collect::<Vec<_>>()
            .join("\n")
    };
    let (one, two) = (report("1"), report("2"));
    assert!(one.contains("\"generalization\""), "{one}");
    assert_eq!(one, two);
}

/// `count` clamped cubic 2-D curves of `n` control points on uniform knots.
fn long_curves(count: usize, n: usize) -> Vec<Value> {
    let mut knots = vec![0.0; 4];
    knots.extend((1..n - 3).map(|i| i as f64 / (n - 3) as f64));
    knots.extend([1.0; 4]);
    (0..count)
        .map(|s| {
            let pts: Vec<[f64; 2]> = (0..n)
                .map(|i| [i as f64, ((i * (s + 2)) % 5) as f64])
                .collect();
            json!({"type": "curve", "name": format!("c{s}"), "degree": 3, "knots": knots,
                   "control_points": pts})
        })
        .collect()
}

#[test]
fn gauss_plans_that_would_not_fit_are_refused_before_they_allocate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The optimizer's Gauss rule follows the union of every shape's inverse-mapped knots:
    // 300 curves of 400 control points may reach some 119 000 spans, and the samples of
    // all shapes on them far more than memory holds.
    write_population(d, "long.json", &long_curves(300, 400));
    refused(
        d,
        &[
            "optimize",
            "long.json",
            "--method",
            "gauss",
            "--max-iterations",
            "1",
            "--quiet",
            "-o",
            "out",
        ],
        "choose --method midpoint",
    );
    // Surfaces of 200 x 200 control points by Gauss with 64 points per span: the tensor
    // rule alone would hold 12 608 x 12 608 points.
    let n = 200;
    let mut knots = vec![0.0; 4];
    knots.extend((1..n - 3).map(|i| i as f64 / (n - 3) as f64));
    knots.extend([1.0; 4]);
    let shapes: Vec<Value> = (0..2)
        .map(|s| {
            let net: Vec<Vec<[f64; 3]>> = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| [i as f64, j as f64, ((i + j * (s + 1)) % 3) as f64])
                        .collect()
                })
                .collect();
            json!({"type": "surface", "name": format!("s{s}"), "degree": [3, 3],
                   "knots": [knots, knots], "control_points": net})
        })
        .collect();
    write_population(d, "big.json", &shapes);
    refused(
        d,
        &[
            "covariance",
            "big.json",
            "--method",
            "gauss",
            "--points",
            "64",
        ],
        "the tensor rule has 12608 x 12608 points",
    );
    assert_eq!(left(d, &["long.json", "big.json"]), Vec::<String>::new());
}
