//! Helpers of the command-line tests: population files in a temporary directory and the
//! `splinessm` command.

#![allow(dead_code)] // Each test file uses a part.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use serde_json::{json, Value};

/// The `splinessm` binary, run in `dir`.
pub fn splinessm(dir: &Path) -> Command {
    let mut cmd = assert_cmd::cargo::cargo_bin_cmd!("splinessm");
    cmd.current_dir(dir);
    cmd
}

/// Writes `{"shapes": shapes}` to `dir/name` and returns the path.
pub fn write_population(dir: &Path, name: &str, shapes: &[Value]) -> PathBuf {
    write_text(dir, name, &json!({ "shapes": shapes }).to_string())
}

/// Writes `text` to `dir/name` and returns the path.
pub fn write_text(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// A clamped quadratic 2-D curve with 4 control points.
pub fn curve(name: &str) -> Value {
    json!({"type": "curve", "name": name, "degree": 2, "knots": [0, 0, 0, 0.5, 1, 1, 1],
           "control_points": [[0, 0], [1, 2], [2, 2], [3, 0]]})
}

/// A clamped 3-D surface of degree (1, 2) with a 2 x 3 control net.
pub fn surface(name: &str) -> Value {
    json!({"type": "surface", "name": name, "degree": [1, 2],
           "knots": [[0, 0, 1, 1], [0, 0, 0, 1, 1, 1]],
           "control_points": [[[0, 0, 0], [0, 1, 1], [0, 2, 0]],
                              [[1, 0, 0], [1, 1, 2], [1, 2, 0.5]]]})
}

/// A 2-D point set of 4 points.
pub fn points(name: &str) -> Value {
    json!({"type": "points", "name": name, "points": [[0, 0], [1, 0], [1, 1], [0, 1]]})
}

/// Runs `args` in `dir` and checks the refusal: exit code 1, one line on stderr that
/// starts with `error:` and holds `expected` (notes aside), nothing on stdout.
pub fn refused(dir: &Path, args: &[&str], expected: &str) {
    let out = splinessm(dir).args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| !l.starts_with("note:")).collect();
    assert_eq!(errors.len(), 1, "{args:?}: {stderr}");
    assert!(errors[0].starts_with("error: "), "{args:?}: {stderr}");
    assert!(stderr.contains(expected), "{args:?}: {stderr}");
    assert!(out.stdout.is_empty(), "{args:?}");
}

/// Four 2-D curves (the second control point a little higher in each), as `pop.json`.
pub fn curves(dir: &Path) {
    let mut shapes: Vec<Value> = (0..4).map(|i| curve(&format!("c{i}"))).collect();
    for (i, s) in shapes.iter_mut().enumerate() {
        s["control_points"][1][1] = json!(2.0 + 0.3 * i as f64);
    }
    write_population(dir, "pop.json", &shapes);
}
