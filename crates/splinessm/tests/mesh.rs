//! The 3-D outputs (`.vtk`, `.vtp`, `.ply`) of the commands: `sample -o`, `align -o`,
//! `model --variations` and `optimize --mesh` write exactly what the library's 3-D writer
//! makes of the same shapes (whose files the io crate's tests read back with independent
//! readers and compare with the JSON sample); every output names its format or is refused
//! with the list.

mod common;

use std::path::Path;

use common::{curve, refused, splinessm, surface, write_population};
use splinessm_io::{write_mesh, Format, MeshOptions};

/// The bytes of the library's 3-D writer for the population file at `path`.
fn expected(path: &Path, format: Format) -> Vec<u8> {
    let pop = splinessm::read(path).unwrap();
    let mut bytes = Vec::new();
    write_mesh(&mut bytes, &pop, format, &MeshOptions::default()).unwrap();
    bytes
}

const FORMATS: [(&str, Format); 3] = [
    ("vtk", Format::Vtk),
    ("vtp", Format::Vtp),
    ("ply", Format::Ply),
];

#[test]
fn sample_align_and_example_write_the_library_s_3d_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_population(d, "pop.json", &[curve("a"), curve("b")]);
    write_population(d, "surf.json", &[surface("s"), surface("t")]);
    splinessm(d)
        .args(["sample", "pop.json", "--count", "7", "-o", "s.json"])
        .assert()
        .success();
    splinessm(d)
        .args(["align", "pop.json", "-o", "aligned.json"])
        .assert()
        .success();
    for (ext, format) in FORMATS {
        let out = format!("s.{ext}");
        splinessm(d)
            .args(["sample", "pop.json", "--count", "7", "-o", &out])
            .assert()
            .success();
        assert_eq!(
            std::fs::read(d.join(&out)).unwrap(),
            expected(&d.join("s.json"), format),
            "{out}"
        );
        let out = format!("a.{ext}");
        splinessm(d)
            .args(["align", "pop.json", "-o", &out])
            .assert()
            .success();
        assert_eq!(
            std::fs::read(d.join(&out)).unwrap(),
            expected(&d.join("aligned.json"), format),
            "{out}"
        );
        let out = format!("g.{ext}");
        splinessm(d)
            .args(["align", "surf.json", "-o", &out])
            .assert()
            .success();
        splinessm(d)
            .args(["align", "surf.json", "-o", "g.json", "--force"])
            .assert()
            .success();
        assert_eq!(
            std::fs::read(d.join(&out)).unwrap(),
            expected(&d.join("g.json"), format),
            "{out}"
        );
    }
    let text = std::fs::read_to_string(d.join("s.ply")).unwrap();
    assert!(text.contains("element vertex 14\n"), "{text}");
    assert!(text.contains("comment shape 1: b\n"), "{text}");
}

#[test]
fn model_variations_in_3d_are_the_json_variations() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    splinessm(d)
        .args(["example", "line-bump", "-o", "lb.json"])
        .assert()
        .success();
    splinessm(d)
        .args([
            "model",
            "lb.json",
            "--variations",
            "var.json",
            "-o",
            "m0.json",
        ])
        .assert()
        .success();
    for (k, (ext, format)) in FORMATS.into_iter().enumerate() {
        let out = format!("var.{ext}");
        splinessm(d)
            .args([
                "model",
                "lb.json",
                "--variations",
                &out,
                "-o",
                &format!("m{}.json", k + 1),
            ])
            .assert()
            .success();
        assert_eq!(
            std::fs::read(d.join(&out)).unwrap(),
            expected(&d.join("var.json"), format),
            "{out}"
        );
    }
    // A model of curves has no point-data variations.
    refused(
        d,
        &[
            "model",
            "lb.json",
            "--variations",
            "var.npy",
            "-o",
            "m5.json",
        ],
        "written as .json, .npz, .vtk, .vtp or .ply",
    );
}

#[test]
fn optimize_writes_its_landmarks_and_shapes_in_3d() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    splinessm(d)
        .args(["example", "line-bump", "-o", "lb.json"])
        .assert()
        .success();
    splinessm(d)
        .args([
            "optimize",
            "lb.json",
            "--landmarks",
            "16",
            "--reparam-coefficients",
            "6",
            "--max-iterations",
            "3",
            "--mesh",
            "vtp",
            "--quiet",
            "-o",
            "opt",
        ])
        .assert()
        .success()
        .stdout(predicates::str::contains("landmarks.vtp, optimized.vtp"));
    assert_eq!(
        std::fs::read(d.join("opt/landmarks.vtp")).unwrap(),
        expected(&d.join("opt/landmarks.json"), Format::Vtp)
    );
    assert_eq!(
        std::fs::read(d.join("opt/optimized.vtp")).unwrap(),
        expected(&d.join("opt/optimized.json"), Format::Vtp)
    );
}

#[test]
fn points_of_more_than_three_dimensions_are_refused_in_3d() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    common::write_text(d, "p.csv", "shape,x,y,z,c4\na,0,0,0,0\na,1,1,1,1\n");
    let pop = splinessm::read(d.join("p.csv")).unwrap();
    assert_eq!(pop.dim(), 4);
    for name in ["p.vtk", "p.vtp", "p.ply"] {
        let err = splinessm::write(&pop, d.join(name))
            .unwrap_err()
            .to_string();
        assert!(
            err.ends_with(
                "the shapes have 4 dimensions: .vtk, .vtp and .ply hold points of 1 to 3 \
                 dimensions (use .json, .npy or .csv)"
            ),
            "{err}"
        );
        assert!(!d.join(name).exists());
    }
    // The 4-D points themselves go to .csv and back.
    splinessm::write(&pop, d.join("q.csv")).unwrap();
    assert_eq!(splinessm::read(d.join("q.csv")).unwrap(), pop);
}

#[test]
fn every_output_names_its_format_or_is_refused_with_the_list() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_population(d, "pop.json", &[curve("a"), curve("b"), curve("c")]);
    let all = "one of .json, .npy, .csv, .vtk, .vtp, .ply or .npz";
    refused(d, &["sample", "pop.json", "-n", "5", "-o", "s.txt"], all);
    refused(d, &["align", "pop.json", "-o", "a.dat"], all);
    refused(d, &["example", "line-bump", "-o", "lb"], all);
    refused(d, &["model", "pop.json", "-o", "m.vtk"], "one of .json");
    refused(
        d,
        &["covariance", "pop.json", "-o", "c.csv"],
        "one of .txt, .json or .npy",
    );
    refused(
        d,
        &["evaluate", "pop.json", "-o", "q.npy"],
        "one of .txt or .json",
    );
    refused(
        d,
        &["fit", "pop.json", "-o", "f.npy"],
        "one of .json, .npz, .vtk, .vtp or .ply",
    );
    refused(
        d,
        &["covariance", "pop.dat"],
        "one of .json, .npy, .csv, .txt or .npz",
    );
    let files: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(files, ["pop.json"], "nothing written");
    // -o by extension: the covariance as text, JSON or its matrix.
    for name in ["c.txt", "c.json", "c.npy"] {
        splinessm(d)
            .args(["covariance", "pop.json", "-o", name])
            .assert()
            .success();
    }
    assert!(std::fs::read_to_string(d.join("c.txt"))
        .unwrap()
        .starts_with("population"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("c.json")).unwrap()).unwrap();
    let matrix = &json["matrix"];
    let npy = std::fs::read(d.join("c.npy")).unwrap();
    let npy = npyz::NpyFile::new(&npy[..]).unwrap();
    assert_eq!(npy.shape(), &[3, 3]);
    let values: Vec<f64> = npy.into_vec().unwrap();
    for i in 0..3 {
        for j in 0..3 {
            assert_eq!(values[3 * i + j], matrix[i][j].as_f64().unwrap());
        }
    }
    refused(
        d,
        &["covariance", "pop.json", "--json", "-o", "d.txt"],
        "--json writes JSON, but -o names a .txt file",
    );
}
