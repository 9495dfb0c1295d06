//! Populations at scale: mergeable moments (library and `moments` / `model --moments`),
//! equal to the model of the whole population; the binary moments file and its refusals;
//! the `.npz` population written, read back, streamed, and its refusals.

mod common;

use common::{refused, splinessm};
use serde_json::Value;
use splinessm::{ModelOptions, Moments, Population, ShapeModel};

/// The worms shipped in data/ (200 cubic outlines on one basis).
fn worms() -> Population {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/worms/worms-200.bspline.json"
    );
    splinessm::read(path).unwrap()
}

fn part(pop: &Population, range: std::ops::Range<usize>) -> Population {
    match pop {
        Population::Curves(c) => Population::Curves(c[range].to_vec()),
        Population::Closed(c) => Population::Closed(c[range].to_vec()),
        Population::Surfaces(s) => Population::Surfaces(s[range].to_vec()),
        Population::Points(p) => Population::Points(p[range].to_vec()),
    }
}

/// Eigenvalues and mean equal, and modes up to sign, to `tol` relative.
fn assert_same_model(a: &ShapeModel, b: &ShapeModel, tol: f64) {
    assert_eq!(a.eigenvalues.len(), b.eigenvalues.len());
    let top = a.eigenvalues[0];
    for (x, y) in a.eigenvalues.iter().zip(&b.eigenvalues) {
        assert!((x - y).abs() <= tol * top, "eigenvalue {x} vs {y}");
    }
    let flat = |p: &Population| -> Vec<Vec<f64>> {
        match p {
            Population::Curves(c) => c.iter().map(|s| s.curve.control_flat().to_vec()).collect(),
            Population::Surfaces(s) => s
                .iter()
                .map(|s| s.surface.control_flat().to_vec())
                .collect(),
            Population::Closed(_) | Population::Points(_) => unreachable!(),
        }
    };
    let (ma, mb) = (flat(&a.mean().unwrap()), flat(&b.mean().unwrap()));
    let scale = ma[0].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (x, y) in ma[0].iter().zip(&mb[0]) {
        assert!((x - y).abs() <= tol * scale, "mean {x} vs {y}");
    }
    assert_eq!(a.n_modes(), b.n_modes());
    let lambda = &a.eigenvalues;
    for (m, (pa, pb)) in flat(&a.modes().unwrap())
        .iter()
        .zip(&flat(&b.modes().unwrap()))
        .enumerate()
    {
        let sign = pa.iter().zip(pb).map(|(x, y)| x * y).sum::<f64>().signum();
        let s = pa.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        // A mode is known to rounding over its eigenvalue's gap (Davis-Kahan).
        let gap = [m.checked_sub(1), Some(m + 1)]
            .into_iter()
            .flatten()
            .filter_map(|k| lambda.get(k))
            .map(|l| (l - lambda[m]).abs())
            .fold(f64::INFINITY, f64::min);
        let mode_tol = tol * (top / gap).max(1.0);
        for (x, y) in pa.iter().zip(pb) {
            assert!(
                (x - sign * y).abs() <= mode_tol * s,
                "mode {m}: {x} vs {}",
                sign * y
            );
        }
    }
}

#[test]
fn eight_shards_of_the_worms_give_the_model_of_all_of_them() {
    let pop = worms();
    for formulation in ["I", "II"] {
        let options = ModelOptions {
            covariance: splinessm::CovarianceOptions {
                formulation: if formulation == "I" {
                    splinessm::Formulation::I
                } else {
                    splinessm::Formulation::II
                },
                ..Default::default()
            },
            ..Default::default()
        };
        let whole = ShapeModel::fit(&pop, &options).unwrap();
        let mut total: Option<Moments> = None;
        for k in 0..8 {
            let shard = Moments::of(&part(&pop, k * 25..(k + 1) * 25)).unwrap();
            // Through the file and back, bit for bit.
            let again = Moments::from_bytes(&shard.to_bytes()).unwrap();
            assert_eq!(again, shard);
            match &mut total {
                None => total = Some(again),
                Some(t) => t.merge(&again).unwrap(),
            }
        }
        let total = total.unwrap();
        assert_eq!(total.count(), 200);
        let model = total.model(&options).unwrap();
        assert_same_model(&whole, &model, 1e-12);
        assert!(model.scores.is_empty());
        assert_eq!(model.provenance.n_shapes, 200);
        assert_eq!(model.provenance.formulation, formulation);
        // A model without scores saves and loads.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.json");
        model.save(&path).unwrap();
        assert_eq!(ShapeModel::load(&path).unwrap(), model);
    }
}

#[test]
fn moments_refuse_alignment_points_and_bad_files() {
    let pop = worms();
    let m = Moments::of(&part(&pop, 0..10)).unwrap();
    let aligned = ModelOptions {
        align: Some(Default::default()),
        ..Default::default()
    };
    assert!(m
        .model(&aligned)
        .unwrap_err()
        .to_string()
        .contains("Procrustes"));
    let points = splinessm::example("quarter-circles", None).unwrap();
    assert!(Moments::of(&points)
        .unwrap_err()
        .to_string()
        .contains("not of points"));
    let bytes = m.to_bytes();
    let bad = |b: &[u8], what: &str| {
        let e = Moments::from_bytes(b).unwrap_err().to_string();
        assert!(e.contains(what), "{e}");
    };
    bad(b"not a moments file", "not a moments file");
    let mut v2 = bytes.clone();
    v2[8] = 2;
    bad(&v2, "version 2");
    bad(&bytes[..bytes.len() - 3], "length");
    bad(&bytes[..20], "ends after 20 bytes");
    let mut nan = bytes.clone();
    let at = bytes.len() - 8;
    nan[at..].copy_from_slice(&f64::NAN.to_le_bytes());
    bad(&nan, "scatter");
}

#[test]
fn npz_populations_read_back_stream_and_model_like_json() {
    let dir = tempfile::tempdir().unwrap();
    let pop = worms();
    let npz = dir.path().join("worms.npz");
    splinessm::write(&pop, &npz).unwrap();
    let back = splinessm::read(&npz).unwrap();
    assert_eq!(
        back, pop,
        "names, knots and control points read back as written"
    );
    let streamed = Moments::of_file(&npz, splinessm::Par::Seq).unwrap();
    let read = Moments::of(&pop).unwrap();
    let opts = ModelOptions::default();
    assert_same_model(
        &read.model(&opts).unwrap(),
        &streamed.model(&opts).unwrap(),
        1e-13,
    );
    // Surfaces too.
    let surfaces = splinessm::example("plane-bump", Some(6)).unwrap();
    let path = dir.path().join("bumps.npz");
    splinessm::write(&surfaces, &path).unwrap();
    let again = splinessm::read(&path).unwrap();
    let whole = ShapeModel::fit(&surfaces, &opts).unwrap();
    assert_same_model(&whole, &ShapeModel::fit(&again, &opts).unwrap(), 1e-12);
    // Point sets have no basis: refused, naming the format to use.
    let points = splinessm::example("quarter-circles", None).unwrap();
    let e = splinessm::write(&points, dir.path().join("p.npz")).unwrap_err();
    assert!(e.to_string().contains(".npy"), "{e}");
}

#[test]
fn moments_and_model_from_moments_on_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let pop = worms();
    splinessm::write(&part(&pop, 0..70), d.join("a.json")).unwrap();
    splinessm::write(&part(&pop, 70..200), d.join("b.npz")).unwrap();
    splinessm::write(&pop, d.join("all.json")).unwrap();
    for (shard, out) in [("a.json", "a.moments"), ("b.npz", "b.moments")] {
        splinessm(d)
            .args(["moments", shard, "-o", out])
            .assert()
            .success();
    }
    splinessm(d)
        .args([
            "model",
            "--moments",
            "a.moments",
            "b.moments",
            "--formulation",
            "II",
            "-o",
            "m.json",
        ])
        .assert()
        .success();
    splinessm(d)
        .args([
            "model",
            "all.json",
            "--formulation",
            "II",
            "-o",
            "whole.json",
        ])
        .assert()
        .success();
    let read = |f: &str| -> Value {
        serde_json::from_str(&std::fs::read_to_string(d.join(f)).unwrap()).unwrap()
    };
    let (m, whole) = (read("m.json"), read("whole.json"));
    let ev = |v: &Value| -> Vec<f64> {
        v["eigenvalues"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let (a, b) = (ev(&m), ev(&whole));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-12 * b[0]);
    }
    assert_eq!(m["n_shapes"], 200);
    // Existing output refused without --force; stdout refused for binary moments.
    refused(d, &["moments", "a.json", "-o", "a.moments"], "exists");
    refused(d, &["moments", "a.json"], "binary");
    // A file that is no moments file names itself and the field.
    std::fs::write(d.join("bad.moments"), b"SSMMOMTS\x07\x00\x00\x00").unwrap();
    refused(
        d,
        &[
            "model",
            "--moments",
            "a.moments",
            "bad.moments",
            "-o",
            "x.json",
        ],
        "bad.moments: moments file: version 7",
    );
    assert!(!d.join("x.json").exists());
}
