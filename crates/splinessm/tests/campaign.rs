//! A hostile campaign through the command line, run for a bounded time: generated
//! populations (curves and point sets of any degree and size, coordinates from 0 and
//! 1e-300 to 1e100, shapes that cancel, identical shapes) under generated commands and flag
//! values (extreme counts, negative and huge `k`, every formulation and method). Every run
//! must end with exit code 0 or 1; a refusal prints one `error:` line and leaves no file;
//! a success prints and writes only finite numbers, and every population it writes reads
//! back.
//!
//! `SPLINESSM_CAMPAIGN_CASES` sets the number of cases (default 48) and
//! `SPLINESSM_CAMPAIGN_SECONDS` the time after which the remaining cases are skipped
//! (default 40), so that the suite stays fast on two cores.

mod common;

use std::path::Path;
use std::time::Instant;

use common::{splinessm, write_population};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use serde_json::{json, Value};

/// A magnitude of the coordinates: each case scales its shapes by one of these.
const SCALES: [f64; 9] = [0.0, 1e-300, 1e-200, 1e-150, 1e-20, 1.0, 1e20, 1e78, 1e100];

#[derive(Debug, Clone)]
enum Kind {
    Curves { degree: usize, control: usize },
    Points { points: usize },
}

#[derive(Debug, Clone)]
struct Case {
    kind: Kind,
    shapes: usize,
    scale: f64,
    /// Shapes that cancel: shape 2k + 1 is shape 2k reversed (a zero-length mean for two).
    reversed: bool,
    /// Every shape the same.
    identical: bool,
    seed: u64,
    command: usize,
    number: usize,
    k: f64,
}

fn case() -> impl Strategy<Value = Case> {
    let kind = prop_oneof![
        (1usize..=5, 0usize..=5).prop_map(|(degree, extra)| Kind::Curves {
            degree,
            control: degree + 1 + extra
        }),
        (1usize..=6).prop_map(|points| Kind::Points { points }),
    ];
    (
        kind,
        1usize..=5,
        0usize..SCALES.len(),
        any::<bool>(),
        prop::bool::weighted(0.15),
        any::<u64>(),
        0usize..12,
        prop_oneof![
            Just(0usize),
            Just(1),
            Just(2),
            Just(3),
            Just(17),
            Just(100_000_000),
            0usize..40
        ],
        prop_oneof![
            Just(2.0),
            Just(-3.0),
            Just(0.0),
            Just(1e300),
            Just(1e-300),
            -10.0f64..10.0
        ],
    )
        .prop_map(
            |(kind, shapes, scale, reversed, identical, seed, command, number, k)| Case {
                kind,
                shapes,
                scale: SCALES[scale],
                reversed,
                identical,
                seed,
                command,
                number,
                k,
            },
        )
}

/// Deterministic numbers in [-1, 1) from a seed.
fn noise(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64) / ((1u64 << 52) as f64) - 1.0
}

/// The population of a case, as JSON shapes.
fn population(c: &Case) -> Vec<Value> {
    let mut seed = c.seed;
    let mut first: Option<Vec<Vec<f64>>> = None;
    (0..c.shapes)
        .map(|s| {
            let n = match c.kind {
                Kind::Curves { control, .. } => control,
                Kind::Points { points } => points,
            };
            let mut pts: Vec<Vec<f64>> = (0..n)
                .map(|j| {
                    vec![
                        c.scale * (j as f64 + 0.3 * noise(&mut seed)),
                        c.scale * noise(&mut seed),
                    ]
                })
                .collect();
            if c.identical {
                pts = first.get_or_insert(pts).clone();
            } else if c.reversed && s % 2 == 1 {
                pts = first.clone().unwrap_or(pts);
                pts.reverse();
            }
            if s % 2 == 0 {
                first = Some(pts.clone());
            }
            match c.kind {
                Kind::Curves { degree, control } => {
                    let inner = control - degree - 1;
                    let mut knots = vec![0.0; degree + 1];
                    knots.extend((1..=inner).map(|i| i as f64 / (inner + 1) as f64));
                    knots.extend(vec![1.0; degree + 1]);
                    json!({"type": "curve", "name": format!("s{s}"), "degree": degree,
                           "knots": knots, "control_points": pts})
                }
                Kind::Points { .. } => {
                    json!({"type": "points", "name": format!("s{s}"), "points": pts})
                }
            }
        })
        .collect()
}

/// The command of a case, and the outputs it may write.
fn command(c: &Case) -> (Vec<String>, Vec<&'static str>) {
    let n = c.number.to_string();
    let k = format!("{:e}", c.k);
    let v = |s: &[&str]| s.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let mut args = match c.command {
        0 => v(&["covariance", "pop.json"]),
        1 => v(&["covariance", "pop.json", "--json"]),
        2 => v(&["covariance", "pop.json", "--formulation", "II", "--json"]),
        3 => v(&[
            "covariance",
            "pop.json",
            "--method",
            "gauss",
            "--points",
            &n,
        ]),
        4 => v(&[
            "covariance",
            "pop.json",
            "--formulation",
            "II",
            "--method",
            "midpoint",
        ]),
        5 => v(&["model", "pop.json", "-o", "m.json"]),
        6 => v(&[
            "model",
            "pop.json",
            "--variations",
            "v.json",
            "--k",
            &k,
            "-o",
            "m.json",
        ]),
        7 => v(&["align", "pop.json", "--scale", "-o", "a.json"]),
        8 => v(&["evaluate", "pop.json", "--json", "--samples", "20"]),
        9 => v(&["sample", "pop.json", "--count", &n, "-o", "s.json"]),
        10 => v(&[
            "covariance",
            "pop.json",
            "--formulation",
            "II",
            "--npy",
            "c.npy",
        ]),
        _ => v(&[
            "model",
            "pop.json",
            "--formulation",
            "II",
            "--align",
            "-o",
            "m.json",
        ]),
    };
    if c.command == 4 {
        args.extend(v(&["--points", &n]));
    }
    if c.command == 8 && c.number > 0 {
        args.extend(v(&["--landmarks", &n]));
    }
    let outputs = vec!["m.json", "v.json", "a.json", "s.json", "c.npy"];
    (args, outputs)
}

/// Every number of a JSON value, with where it is, and the places of its nulls.
fn walk(v: &Value, at: &str, numbers: &mut Vec<(String, f64)>, nulls: &mut Vec<String>) {
    match v {
        Value::Null => nulls.push(at.to_owned()),
        Value::Number(x) => numbers.push((at.to_owned(), x.as_f64().unwrap_or(f64::NAN))),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| walk(x, &format!("{at}[{i}]"), numbers, nulls)),
        Value::Object(o) => o
            .iter()
            .for_each(|(k, x)| walk(x, &format!("{at}.{k}"), numbers, nulls)),
        _ => {}
    }
}

/// Nulls that stand for an absent option, not for a number that could not be written.
fn legitimate_null(at: &str) -> bool {
    [
        "points",
        "grid",
        "align_iterations",
        "population",
        "name",
        "reparam",
        // Absent where no error-controlled rule ran (closed forms, fixed rules).
        "quadrature_error_estimate",
        "quadrature_pieces",
        "quadrature_points_per_piece",
        "quadrature_tolerance",
    ]
    .iter()
    .any(|k| at.ends_with(&format!(".{k}")))
}

fn check_json(text: &str, what: &str) -> Result<(), TestCaseError> {
    let value: Value = serde_json::from_str(text)
        .map_err(|e| TestCaseError::fail(format!("{what} is not JSON: {e}")))?;
    let (mut numbers, mut nulls) = (Vec::new(), Vec::new());
    walk(&value, "", &mut numbers, &mut nulls);
    if let Some((at, x)) = numbers.iter().find(|(_, x)| !x.is_finite()) {
        return Err(TestCaseError::fail(format!("{what}: {at} is {x}")));
    }
    if let Some(at) = nulls.iter().find(|at| !legitimate_null(at)) {
        return Err(TestCaseError::fail(format!(
            "{what}: {at} is null (a non-finite number?)"
        )));
    }
    Ok(())
}

fn run_case(c: &Case, dir: &Path) -> Result<(), TestCaseError> {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            std::fs::remove_dir_all(&p).unwrap();
        } else {
            std::fs::remove_file(&p).unwrap();
        }
    }
    write_population(dir, "pop.json", &population(c));
    let (args, outputs) = command(c);
    let out = splinessm(dir).args(&args).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let code = out.status.code();
    prop_assert!(
        code == Some(0) || code == Some(1),
        "{args:?} on {c:?}: exit {code:?}\n{stderr}"
    );
    let written: Vec<&str> = outputs
        .iter()
        .copied()
        .filter(|f| dir.join(f).exists())
        .collect();
    let mut left: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "pop.json" && !outputs.contains(&n.as_str()))
        .collect();
    left.sort();
    prop_assert!(left.is_empty(), "{args:?}: stray files {left:?}");
    if code == Some(1) {
        prop_assert!(stdout.is_empty(), "{args:?}: a refusal printed {stdout}");
        prop_assert!(written.is_empty(), "{args:?}: a refusal wrote {written:?}");
        let errors: Vec<&str> = stderr.lines().filter(|l| !l.starts_with("note:")).collect();
        prop_assert!(
            errors.len() == 1 && errors[0].starts_with("error: "),
            "{args:?}: not one error line: {stderr}"
        );
        return Ok(());
    }
    if args.iter().any(|a| a == "--json") {
        check_json(&stdout, &format!("{args:?} stdout"))?;
    } else {
        for token in
            stdout.split(|ch: char| ch.is_whitespace() || ch == ',' || ch == '(' || ch == ')')
        {
            let t = token.trim_end_matches('%').to_ascii_lowercase();
            prop_assert!(
                !(t == "nan" || t == "inf" || t == "-inf" || t == "null"),
                "{args:?}: prints {token}:\n{stdout}"
            );
        }
    }
    for f in &written {
        if f.ends_with(".json") {
            let text = std::fs::read_to_string(dir.join(f)).unwrap();
            check_json(&text, f)?;
        }
        if ["v.json", "a.json", "s.json"].contains(f) {
            let back = splinessm(dir).args(["covariance", f]).output().unwrap();
            let back_err = String::from_utf8_lossy(&back.stderr).into_owned();
            prop_assert!(
                back.status.code() == Some(0)
                    || (back.status.code() == Some(1) && !back_err.contains(&format!("{f}:"))),
                "{args:?} wrote {f}, which does not read back: {back_err}"
            );
        }
    }
    Ok(())
}

#[test]
fn hostile_campaign_ends_in_a_result_or_a_refusal() {
    let cases = std::env::var("SPLINESSM_CAMPAIGN_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(48);
    let seconds: u64 = std::env::var("SPLINESSM_CAMPAIGN_SECONDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(40);
    let start = Instant::now();
    let dir = tempfile::tempdir().unwrap();
    let config = Config {
        cases,
        failure_persistence: None,
        // One seed: the campaign replays the same cases on every run.
        rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha,
        ..Config::default()
    };
    let mut runner = TestRunner::new_with_rng(
        config,
        proptest::test_runner::TestRng::from_seed(
            proptest::test_runner::RngAlgorithm::ChaCha,
            &[7; 32],
        ),
    );
    let done = std::cell::Cell::new(0usize);
    let result = runner.run(&case(), |c| {
        if start.elapsed().as_secs() >= seconds {
            return Ok(());
        }
        done.set(done.get() + 1);
        run_case(&c, dir.path())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    eprintln!(
        "{} hostile cases in {:.1} s",
        done.get(),
        start.elapsed().as_secs_f64()
    );
}
