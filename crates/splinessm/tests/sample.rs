//! `splinessm sample` on good input: counts and values against direct evaluation, through
//! reparameterizations, to a file and to stdout, and the overwrite rules.

mod common;

use common::{curve, points, splinessm, surface, write_population};
use predicates::prelude::*;
use serde_json::json;
use splinessm_geometry::{BSplineCurve, BSplineSurface, CurveReparam, KnotVector, SurfaceReparam};
use splinessm_io::{read_population, PointShape, Population};

/// The point sets of a sampled population file.
fn sampled(path: &std::path::Path) -> Vec<PointShape> {
    match read_population(path).unwrap() {
        Population::Points(p) => p,
        other => panic!("not points: {other:?}"),
    }
}

fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= 1e-14 * (1.0 + y.abs()))
}

fn knots(degree: usize, k: &[f64]) -> KnotVector {
    KnotVector::try_new(degree, k.to_vec()).unwrap()
}

#[test]
fn curves_are_sampled_at_uniform_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let mut cubic = curve("cubic");
    cubic["degree"] = json!(3);
    cubic["knots"] = json!([0, 0, 0, 0, 1, 1, 1, 1]);
    write_population(dir.path(), "pop.json", &[curve("quad"), cubic]);
    splinessm(dir.path())
        .args(["sample", "pop.json", "--count", "5", "-o", "out.json"])
        .assert()
        .success()
        .stdout("")
        .stderr("");
    let shapes = sampled(&dir.path().join("out.json"));
    assert_eq!(shapes.len(), 2);
    let control = [
        vec![0.0, 0.0],
        vec![1.0, 2.0],
        vec![2.0, 2.0],
        vec![3.0, 0.0],
    ];
    let direct = [
        BSplineCurve::try_new(knots(2, &[0., 0., 0., 0.5, 1., 1., 1.]), &control).unwrap(),
        BSplineCurve::try_new(knots(3, &[0., 0., 0., 0., 1., 1., 1., 1.]), &control).unwrap(),
    ];
    for (shape, (name, curve)) in shapes
        .iter()
        .zip([("quad", &direct[0]), ("cubic", &direct[1])])
    {
        assert_eq!(shape.name.as_deref(), Some(name));
        assert_eq!((shape.len(), shape.dim(), shape.grid), (5, 2, None));
        // A clamped curve starts at its first control point and ends at its last.
        assert_eq!(shape.points[0], control[0]);
        assert_eq!(shape.points[4], control[3]);
        for (j, p) in shape.points.iter().enumerate() {
            assert!(
                close(p, &curve.point(j as f64 / 4.0)),
                "{name} point {j}: {p:?}"
            );
        }
    }
}

#[test]
fn midpoint_scheme_and_stdout() {
    let dir = tempfile::tempdir().unwrap();
    write_population(dir.path(), "pop.json", &[curve("a")]);
    let out = splinessm(dir.path())
        .args(["sample", "pop.json", "-n", "2", "--scheme", "midpoint"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let Population::Points(shapes) =
        splinessm_io::parse_population(std::str::from_utf8(&out).unwrap()).unwrap()
    else {
        panic!("not points")
    };
    let control = [
        vec![0.0, 0.0],
        vec![1.0, 2.0],
        vec![2.0, 2.0],
        vec![3.0, 0.0],
    ];
    let c = BSplineCurve::try_new(knots(2, &[0., 0., 0., 0.5, 1., 1., 1.]), &control).unwrap();
    assert!(close(&shapes[0].points[0], &c.point(0.25)));
    assert!(close(&shapes[0].points[1], &c.point(0.75)));
    assert!(!dir.path().join("out.json").exists());
}

#[test]
fn surfaces_are_sampled_on_a_grid() {
    let dir = tempfile::tempdir().unwrap();
    write_population(dir.path(), "pop.json", &[surface("s0"), surface("s1")]);
    splinessm(dir.path())
        .args([
            "sample",
            "pop.json",
            "--count",
            "4",
            "--output",
            "grid.json",
        ])
        .assert()
        .success();
    let text = std::fs::read_to_string(dir.path().join("grid.json")).unwrap();
    assert!(text.contains(r#""grid":[4,4]"#), "{text}");
    let shapes = sampled(&dir.path().join("grid.json"));
    let net = vec![
        vec![vec![0., 0., 0.], vec![0., 1., 1.], vec![0., 2., 0.]],
        vec![vec![1., 0., 0.], vec![1., 1., 2.], vec![1., 2., 0.5]],
    ];
    let s = BSplineSurface::try_new(
        knots(1, &[0., 0., 1., 1.]),
        knots(2, &[0., 0., 0., 1., 1., 1.]),
        &net,
    )
    .unwrap();
    for shape in &shapes {
        assert_eq!(
            (shape.len(), shape.dim(), shape.grid),
            (16, 3, Some((4, 4)))
        );
        // Corners of the grid are the corner control points; the grid is u-major.
        assert_eq!(shape.points[0], net[0][0]);
        assert_eq!(shape.points[3], net[0][2]);
        assert_eq!(shape.points[12], net[1][0]);
        assert_eq!(shape.points[15], net[1][2]);
        for i in 0..4 {
            for j in 0..4 {
                let direct = s.point(i as f64 / 3.0, j as f64 / 3.0);
                assert!(close(&shape.points[i * 4 + j], &direct), "({i}, {j})");
            }
        }
    }
}

#[test]
fn samples_go_through_the_reparameterization() {
    let dir = tempfile::tempdir().unwrap();
    let mut c = curve("warped");
    c["reparam"] = json!({"degree": 2, "knots": [0, 0, 0, 1, 1, 1], "coefficients": [0, 0.9, 1]});
    let mut s = surface("warped");
    let coefficients = json!([
        [[0, 0], [0, 0.2], [0, 1]],
        [[0.8, 0], [0.8, 0.2], [0.8, 1]],
        [[1, 0], [1, 0.2], [1, 1]]
    ]);
    s["reparam"] = json!({"degree": [2, 2], "knots": [[0, 0, 0, 1, 1, 1], [0, 0, 0, 1, 1, 1]], "coefficients": coefficients});
    write_population(dir.path(), "curves.json", &[c, curve("plain")]);
    write_population(dir.path(), "surfaces.json", &[s]);
    for (input, output) in [("curves.json", "c.json"), ("surfaces.json", "s.json")] {
        splinessm(dir.path())
            .args(["sample", input, "-n", "5", "-o", output])
            .assert()
            .success();
    }

    let control = [
        vec![0.0, 0.0],
        vec![1.0, 2.0],
        vec![2.0, 2.0],
        vec![3.0, 0.0],
    ];
    let curve = BSplineCurve::try_new(knots(2, &[0., 0., 0., 0.5, 1., 1., 1.]), &control).unwrap();
    let r =
        CurveReparam::try_new(knots(2, &[0., 0., 0., 1., 1., 1.]), vec![0.0, 0.9, 1.0]).unwrap();
    let shapes = sampled(&dir.path().join("c.json"));
    for j in 0..5 {
        let u = j as f64 / 4.0;
        assert!(
            close(&shapes[0].points[j], &curve.point(r.eval(u))),
            "point {j}"
        );
        assert!(close(&shapes[1].points[j], &curve.point(u)), "point {j}");
    }
    assert!(
        !close(&shapes[0].points[2], &shapes[1].points[2]),
        "R must move the samples"
    );

    let net = vec![
        vec![vec![0., 0., 0.], vec![0., 1., 1.], vec![0., 2., 0.]],
        vec![vec![1., 0., 0.], vec![1., 1., 2.], vec![1., 2., 0.5]],
    ];
    let surface = BSplineSurface::try_new(
        knots(1, &[0., 0., 1., 1.]),
        knots(2, &[0., 0., 0., 1., 1., 1.]),
        &net,
    )
    .unwrap();
    let b: Vec<Vec<[f64; 2]>> = serde_json::from_value(coefficients).unwrap();
    let k = knots(2, &[0., 0., 0., 1., 1., 1.]);
    let r = SurfaceReparam::try_new(k.clone(), k, &b).unwrap();
    let shapes = sampled(&dir.path().join("s.json"));
    for i in 0..5 {
        for j in 0..5 {
            let [a, b] = r.eval(i as f64 / 4.0, j as f64 / 4.0);
            assert!(
                close(&shapes[0].points[i * 5 + j], &surface.point(a, b)),
                "({i}, {j})"
            );
        }
    }
}

#[test]
fn existing_output_is_kept_without_force() {
    let dir = tempfile::tempdir().unwrap();
    write_population(dir.path(), "pop.json", &[curve("a")]);
    std::fs::write(dir.path().join("out.json"), "precious").unwrap();
    splinessm(dir.path())
        .args(["sample", "pop.json", "-n", "3", "-o", "out.json"])
        .assert()
        .code(1)
        .stdout("")
        .stderr(
            "error: output out.json exists: refusing to overwrite it (use --force to replace it)\n",
        );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("out.json")).unwrap(),
        "precious"
    );
    splinessm(dir.path())
        .args(["sample", "pop.json", "-n", "3", "-o", "out.json", "--force"])
        .assert()
        .success();
    assert_eq!(sampled(&dir.path().join("out.json"))[0].len(), 3);
    // Nothing but the input and the output is left in the directory (no temporary file).
    let mut names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    names.sort();
    assert_eq!(names, ["out.json", "pop.json"]);
}

#[test]
fn refusals_that_are_not_about_the_file() {
    let dir = tempfile::tempdir().unwrap();
    write_population(dir.path(), "pop.json", &[curve("a")]);
    write_population(dir.path(), "points.json", &[points("p")]);
    let cases: [(&[&str], &str); 5] = [
        (
            &["sample", "points.json", "-n", "3", "-o", "out.json"],
            "error: sample needs curves or surfaces",
        ),
        (
            &["sample", "pop.json", "-n", "1", "-o", "out.json"],
            "error: --count must be at least 2 for --scheme uniform",
        ),
        (
            &[
                "sample", "pop.json", "-n", "0", "--scheme", "midpoint", "-o", "out.json",
            ],
            "error: --count must be at least 1",
        ),
        (
            &["sample", "pop.json", "-n", "100000000000", "-o", "out.json"],
            "error: --count would sample more than",
        ),
        (
            &["sample", "missing.json", "-n", "3", "-o", "out.json"],
            "error: cannot read missing.json: ",
        ),
    ];
    for (args, expected) in cases {
        splinessm(dir.path())
            .args(args)
            .assert()
            .code(1)
            .stdout("")
            .stderr(predicate::str::starts_with(expected).and(predicate::str::ends_with("\n")));
        assert!(!dir.path().join("out.json").exists());
    }
    splinessm(dir.path())
        .args(["sample", "pop.json", "-n", "3", "-o", "."])
        .assert()
        .code(1)
        .stderr("error: output . is a directory\n");
    splinessm(dir.path())
        .args([
            "sample",
            "pop.json",
            "-n",
            "3",
            "-o",
            "no/such/dir/out.json",
        ])
        .assert()
        .code(1)
        .stderr("error: output no/such/dir/out.json: the folder no/such/dir does not exist\n");
}

#[test]
fn help_version_and_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    splinessm(dir.path())
        .arg("--help")
        .assert()
        .success()
        .stdout(predicate::str::contains("sample"));
    splinessm(dir.path())
        .args(["sample", "--help"])
        .assert()
        .success()
        .stdout(predicate::str::contains("--scheme"));
    splinessm(dir.path())
        .arg("--version")
        .assert()
        .success()
        .stdout(format!("splinessm {}\n", env!("CARGO_PKG_VERSION")));
    splinessm(dir.path())
        .args(["sample", "pop.json"])
        .assert()
        .code(2);
    splinessm(dir.path())
        .args(["sample", "pop.json", "-n", "-3"])
        .assert()
        .code(2);
    splinessm(dir.path())
        .args(["sample", "pop.json", "-n", "3", "--scheme", "gauss"])
        .assert()
        .code(2);
    splinessm(dir.path()).arg("frobnicate").assert().code(2);
}
