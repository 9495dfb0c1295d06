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
