//! The library facade as a Rust program uses it: every default valid, models saved and
//! loaded bit for bit, every format read back, and the command line giving the same
//! numbers and bytes as the library on the same files.

mod common;

use common::splinessm;
use splinessm::{
    align, covariance, evaluate, example, fit, optimize, read, sample, write, AlignOptions,
    CovarianceOptions, CovarianceSummary, EvaluateOptions, ExampleName, FitOptions, Formulation,
    Method, ModelOptions, OptimizeOptions, Par, Population, SamplingScheme, Scheme, ShapeModel,
};

fn populations() -> Vec<(&'static str, Population)> {
    vec![
        ("line-bump", example("line-bump", None).unwrap()),
        ("plane-bump", example("plane-bump", Some(3)).unwrap()),
        (
            "quarter-circles",
            splinessm::example_population(
                ExampleName::QuarterCircles,
                Some(40),
                SamplingScheme::Chord,
            )
            .unwrap(),
        ),
    ]
}

#[test]
fn default_options_are_valid_for_every_formulation_and_kind() {
    for (name, pop) in populations() {
        for formulation in [Formulation::I, Formulation::II] {
            let options = CovarianceOptions {
                formulation,
                ..Default::default()
            };
            let c = covariance(&pop, &options).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(c.frobenius(Par::Seq) > 0.0, "{name} {formulation:?}");
            let model = ShapeModel::fit(
                &pop,
                &ModelOptions {
                    covariance: options,
                    ..Default::default()
                },
            )
            .unwrap_or_else(|e| panic!("{name}: {e}"));
            let expected = match (&pop, formulation) {
                (Population::Points(_), _) => "discrete",
                (_, Formulation::I) => "analytic",
                (_, Formulation::II) => "gauss",
            };
            assert_eq!(model.provenance.method, expected, "{name}");
        }
    }
}

#[test]
fn models_round_trip_through_their_file_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    for (name, pop) in populations() {
        for formulation in [Formulation::I, Formulation::II] {
            for align in [None, Some(AlignOptions::default())] {
                let options = ModelOptions {
                    covariance: CovarianceOptions {
                        formulation,
                        ..Default::default()
                    },
                    align,
                    max_modes: None,
                };
                let model = ShapeModel::fit(&pop, &options).unwrap();
                let path = dir.path().join(format!("{name}.json"));
                model.save(&path).unwrap();
                let back = ShapeModel::load(&path).unwrap();
                assert_eq!(back, model, "{name} {formulation:?} {align:?}");
                // Bit for bit, every number: compare the bits, not only ==.
                for (a, b) in model.eigenvalues.iter().zip(&back.eigenvalues) {
                    assert_eq!(a.to_bits(), b.to_bits());
                }
                assert_eq!(
                    model.synthesize_flat(&[0.5, -1.0]),
                    back.synthesize_flat(&[0.5, -1.0])
                );
                assert_eq!(back.provenance.splinessm_version, env!("CARGO_PKG_VERSION"));
            }
        }
    }
}

#[test]
fn a_broken_model_file_is_refused_with_its_name() {
    let dir = tempfile::tempdir().unwrap();
    let pop = example("line-bump", None).unwrap();
    let model = ShapeModel::fit(&pop, &ModelOptions::default()).unwrap();
    let mut value = model.to_json().unwrap();
    value["scores"][1] = serde_json::json!([1.0]);
    let path = dir.path().join("bad.json");
    std::fs::write(&path, value.to_string()).unwrap();
    let err = ShapeModel::load(&path).unwrap_err().to_string();
    assert!(
        err.contains("bad.json") && err.contains("scores of shape 1"),
        "{err}"
    );
    std::fs::write(&path, "{").unwrap();
    let err = ShapeModel::load(&path).unwrap_err().to_string();
    assert!(
        err.contains("bad.json") && err.contains("not valid JSON"),
        "{err}"
    );
}

#[test]
fn the_scores_reproduce_every_shape_of_the_population() {
    let pop = example("line-bump", None).unwrap();
    let model = ShapeModel::fit(&pop, &ModelOptions::default()).unwrap();
    let Population::Curves(shapes) = &pop else {
        unreachable!()
    };
    for (i, s) in shapes.iter().enumerate() {
        let again = model.synthesize_flat(&model.scores[i]);
        let error = again
            .iter()
            .zip(s.curve.control_flat())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(error < 1e-9, "shape {i}: {error}");
    }
}

#[test]
fn points_are_written_and_read_back_in_every_format() {
    let dir = tempfile::tempdir().unwrap();
    let curves = example("line-bump", None).unwrap();
    let points = sample(&curves, Scheme::Midpoint, 17).unwrap();
    for ext in ["json", "npy", "csv"] {
        let path = dir.path().join(format!("points.{ext}"));
        write(&points, &path).unwrap();
        let back = read(&path).unwrap();
        let (Population::Points(a), Population::Points(b)) = (&points, &back) else {
            panic!("{ext}: not points")
        };
        assert_eq!(a.len(), b.len(), "{ext}");
        for (x, y) in a.iter().zip(b) {
            assert_eq!(x.points, y.points, "{ext}: coordinates change");
            if ext != "npy" {
                assert_eq!(x.name, y.name, "{ext}: names change");
            }
        }
    }
    let grid = sample(&example("plane-bump", None).unwrap(), Scheme::Uniform, 5).unwrap();
    let path = dir.path().join("grid.npy");
    write(&grid, &path).unwrap();
    let back = read(&path).unwrap();
    assert_eq!(back.len(), 4);
    let Population::Points(b) = &back else {
        unreachable!()
    };
    assert_eq!(b[0].grid, Some((5, 5)));
    // Curves are not point data: refused, nothing written.
    let path = dir.path().join("curves.npy");
    let err = write(&curves, &path).unwrap_err().to_string();
    assert!(err.contains("sample the shapes first"), "{err}");
    assert!(!path.exists());
    assert!(write(&grid, dir.path().join("grid.csv")).is_err());
}

#[test]
fn read_names_the_file_and_the_shape() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pop.json");
    std::fs::write(
        &path,
        r#"{"shapes": [{"type": "curve", "name": "a", "degree": 2, "knots": [0, 0, 0, 1, 1, 1], "control_points": [[0, 0], [1, 1], [2, 0]]},
                       {"type": "curve", "name": "b", "degree": 2, "knots": [0, 0, 0, 1, 1], "control_points": [[0, 0], [1, 1], [2, 0]]}]}"#,
    )
    .unwrap();
    let err = read(&path).unwrap_err().to_string();
    assert!(
        err.starts_with(&path.display().to_string())
            && err.contains("shape 1")
            && err.contains("\"b\""),
        "{err}"
    );
}

#[test]
fn align_keeps_names_and_reduces_the_spread() {
    let pop = example("line-bump", None).unwrap();
    let aligned = align(&pop, &AlignOptions::default()).unwrap();
    for i in 0..pop.len() {
        assert_eq!(aligned.name(i), pop.name(i));
    }
    let total = |p: &Population| -> f64 {
        covariance(p, &CovarianceOptions::default())
            .unwrap()
            .spectrum(Par::Seq)
            .unwrap()
            .eigenvalues
            .iter()
            .sum()
    };
    assert!(total(&aligned) <= total(&pop) * (1.0 + 1e-12));
}

#[test]
fn fit_sample_and_evaluate_chain_without_glue() {
    let curves = example("line-bump", None).unwrap();
    let points = sample(&curves, Scheme::Uniform, 80).unwrap();
    let fitted = fit(
        &points,
        &FitOptions {
            n_control: 20,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(fitted.shapes.len(), 4);
    assert_eq!(fitted.population.name(2), Some("line-bump-3"));
    let e = evaluate(&fitted.population, &EvaluateOptions::default()).unwrap();
    assert_eq!(e.landmarks, splinessm::DEFAULT_LANDMARKS);
    assert_eq!(e.generalization.len(), 3);
    // Fitting curves is refused with a reason.
    assert!(fit(&curves, &FitOptions::default())
        .unwrap_err()
        .to_string()
        .contains("point data"));
}

#[test]
fn optimize_reports_what_it_did_through_the_callback() {
    let pop = example("line-bump", None).unwrap();
    let mut seen = 0;
    let options = OptimizeOptions {
        landmarks: 19,
        max_iterations: 20,
        ..Default::default()
    };
    let done = optimize(&pop, &options, &mut |_| seen += 1).unwrap();
    assert!(seen >= 1);
    assert_eq!(done.history.len(), done.report.iterations + 1);
    // The default rule of curves: mid-point landmarks scaled to the knots (10 spans: 60,
    // at least the 19 asked for).
    assert_eq!(done.report.method, "midpoint");
    assert_eq!(done.report.points, 60);
    assert!(
        done.report.rule.contains("6 per knot span"),
        "{}",
        done.report.rule
    );
    assert!(done.report.strategy.contains("from the identity"));
    assert_eq!(done.report.formulation, "II");
    let Population::Curves(shapes) = &done.population else {
        unreachable!()
    };
    assert!(shapes.iter().all(|s| s.reparam.is_some()));
    let json = serde_json::to_value(&done.report).unwrap();
    assert!(json["compactness"]["after"].is_array());
}

/// The command line prints and writes what the library computes, to the byte.
#[test]
fn the_command_line_gives_the_library_s_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let pop = example("line-bump", None).unwrap();
    let path = dir.path().join("lb.json");
    write(&pop, &path).unwrap();
    // Covariance --json.
    for (formulation, flag) in [(Formulation::I, "I"), (Formulation::II, "II")] {
        let options = CovarianceOptions {
            formulation,
            ..Default::default()
        };
        let c = covariance(&pop, &options).unwrap();
        let summary = CovarianceSummary::of(&pop, &c, true, Par::Seq).unwrap();
        let out = splinessm(dir.path())
            .args(["covariance", "lb.json", "--json", "--threads", "1"])
            .args(["--formulation", flag])
            .output()
            .unwrap();
        assert!(out.status.success());
        let cli: CovarianceSummary = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(cli, summary, "formulation {flag}");
    }
    // The model file, byte for byte.
    let model = ShapeModel::fit(
        &pop,
        &ModelOptions {
            covariance: CovarianceOptions {
                formulation: Formulation::II,
                method: Some(Method::Gauss),
                ..Default::default()
            },
            ..Default::default()
        },
    )
    .unwrap();
    let mut bytes = Vec::new();
    model.write_to(&mut bytes).unwrap();
    splinessm(dir.path())
        .args(["model", "lb.json", "--formulation", "II", "--threads", "1"])
        .args(["-o", "m.json"])
        .assert()
        .success();
    assert_eq!(std::fs::read(dir.path().join("m.json")).unwrap(), bytes);
    assert_eq!(ShapeModel::load(dir.path().join("m.json")).unwrap(), model);
}
