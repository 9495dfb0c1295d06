//! The README's route for closed outlines, run as a user runs it: a table exported with
//! `specimen,landmark,x,y` columns (and one more), outlines traced from anywhere, in any
//! pose and either way round, fitted, optimized with alignment, modelled, and new outlines
//! in their own poses projected in the model's frame; `align --reference` onto a model.

mod common;

use std::fmt::Write as _;

use common::splinessm;

/// Lobed outlines with 40 landmarks: outline `i` traced from its own start, turned, moved,
/// and every third run clockwise (`messy`), or all alike from one start (`!messy`); the
/// landmarks listed out of order, with their index.
fn table(messy: bool, count: usize) -> String {
    let mut out = String::from("specimen,landmark,x,y,weight\n");
    let n = 40;
    for i in 0..count {
        let a = 0.12 + 0.015 * i as f64 + 0.01 * ((i * 7) % 4) as f64;
        let (start, turn, reverse) = if messy {
            ((i * 13) % n, 0.6 * i as f64, i % 3 == 1)
        } else {
            (0, 0.0, false)
        };
        for j in (0..n).rev() {
            let k = (j + start) % n;
            let mut t = std::f64::consts::TAU * k as f64 / n as f64;
            if reverse {
                t = -t;
            }
            let r = 1.0 + a * (5.0 * t).cos() + 0.1 * (2.0 * t).sin();
            let (x, y) = (r * t.cos(), r * t.sin());
            let (c, s) = (turn.cos(), turn.sin());
            writeln!(
                out,
                "s{i},{},{},{},1",
                j + 1,
                c * x - s * y + 0.3 * i as f64,
                s * x + c * y - 0.2 * i as f64
            )
            .unwrap();
        }
    }
    out
}

fn run(dir: &std::path::Path, args: &[&str]) -> String {
    let out = splinessm(dir).args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{args:?}: {stderr}");
    stderr
}

fn scores(path: &std::path::Path) -> (Vec<Vec<f64>>, Vec<f64>) {
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    let rows = v["scores"]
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
        .collect();
    let res = v["residuals"]
        .as_array()
        .map(|r| r.iter().map(|x| x.as_f64().unwrap()).collect())
        .unwrap_or_default();
    (rows, res)
}

#[test]
fn the_readmes_closed_outline_route_runs_and_measures_new_outlines_in_the_frame() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("outlines.csv"), table(true, 10)).unwrap();
    let fit = run(
        d,
        &[
            "fit",
            "outlines.csv",
            "--closed",
            "--control-points",
            "16",
            "-o",
            "closed.json",
        ],
    );
    assert!(fit.contains("\"weight\" ignored"), "{fit}");
    assert!(fit.contains("reversed"), "{fit}");
    run(
        d,
        &[
            "optimize",
            "closed.json",
            "--align",
            "--max-iterations",
            "60",
            "-o",
            "opt",
        ],
    );
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("opt/report.json")).unwrap()).unwrap();
    assert!(report["alignment"]["rounds"].as_u64().unwrap() >= 2);
    run(
        d,
        &["model", "opt/optimized.json", "--align", "-o", "model.json"],
    );
    // The optimized outlines get their scores back.
    run(
        d,
        &[
            "project",
            "model.json",
            "opt/optimized.json",
            "--align",
            "-o",
            "own.json",
        ],
    );
    let model: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("model.json")).unwrap()).unwrap();
    let (own, residuals) = scores(&d.join("own.json"));
    for (a, b) in own.iter().zip(model["scores"].as_array().unwrap()) {
        for (x, y) in a.iter().zip(b.as_array().unwrap()) {
            assert!((x - y.as_f64().unwrap()).abs() < 1e-7);
        }
    }
    assert!(residuals.iter().all(|r| *r < 1e-7), "{residuals:?}");
    // New outlines (the same outlines, traced alike from one start, in one pose): in the
    // model's frame they are near the model; as given, far from it.
    std::fs::write(d.join("new.csv"), table(false, 10)).unwrap();
    run(
        d,
        &[
            "fit",
            "new.csv",
            "--closed",
            "--control-points",
            "16",
            "-o",
            "new.json",
        ],
    );
    run(
        d,
        &[
            "project",
            "model.json",
            "new.json",
            "--align",
            "-o",
            "framed.json",
        ],
    );
    let plain = run(
        d,
        &["project", "model.json", "new.json", "-o", "plain.json"],
    );
    let (_, framed) = scores(&d.join("framed.json"));
    let (_, unframed) = scores(&d.join("plain.json"));
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!(
        mean(&framed) < 0.2 * mean(&unframed),
        "{framed:?} vs {unframed:?}"
    );
    assert!(plain.contains("need --align"), "{plain}");
    // align --reference MODEL: the new outlines moved into the model's frame.
    run(
        d,
        &[
            "align",
            "new.json",
            "--reference",
            "model.json",
            "-o",
            "in-frame.json",
        ],
    );
    assert!(d.join("in-frame.json").exists());
    // Mixed orientations refused where asked.
    common::refused(
        d,
        &[
            "fit",
            "outlines.csv",
            "--closed",
            "--orientation",
            "keep",
            "-o",
            "kept.json",
        ],
        "runs the other way round",
    );
    assert!(!d.join("kept.json").exists());
}
