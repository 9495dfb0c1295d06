//! Using a shape model: projection of shapes onto it and reconstruction from scores.
//! The shapes a model was built from get their own scores back with no residual; project
//! and reconstruct are inverse on the model's span; the residual of a shape off the span
//! satisfies Pythagoras against an independent integral of its distance from the mean; a
//! shape written on a finer basis is the same shape; the scores file reads back bit for bit
//! in every format; and the command line writes what the library computes.

mod common;

use common::splinessm;
use splinessm::layers::geometry::BSplineCurve;
use splinessm::{
    example, CovarianceOptions, CurveShape, ExampleName, Format, Formulation, Method, ModelOptions,
    Population, SamplingScheme, Scores, ShapeModel,
};

fn options(
    formulation: Formulation,
    method: Option<Method>,
    points: Option<usize>,
) -> ModelOptions {
    ModelOptions {
        covariance: CovarianceOptions {
            formulation,
            method,
            points,
            ..Default::default()
        },
        ..Default::default()
    }
}

/// Every kind of population with every road of its covariance.
fn cases() -> Vec<(String, Population, ModelOptions)> {
    let curves = example("line-bump", None).unwrap();
    let surfaces = example("plane-bump", Some(3)).unwrap();
    let points =
        splinessm::example_population(ExampleName::QuarterCircles, Some(40), SamplingScheme::Chord)
            .unwrap();
    let mut out = Vec::new();
    for (name, pop) in [("line-bump", &curves), ("plane-bump", &surfaces)] {
        for (f, m, n) in [
            (Formulation::I, Some(Method::Analytic), None),
            (Formulation::I, Some(Method::Gauss), None),
            (Formulation::II, Some(Method::Gauss), None),
            (Formulation::II, Some(Method::Midpoint), Some(40)),
        ] {
            out.push((format!("{name} {f:?} {m:?}"), pop.clone(), options(f, m, n)));
        }
    }
    for f in [Formulation::I, Formulation::II] {
        out.push((
            format!("quarter-circles {f:?}"),
            points.clone(),
            options(f, None, None),
        ));
    }
    out
}

/// The size of a population's coordinates, for relative tolerances.
fn size(model: &ShapeModel) -> f64 {
    model.eigenvalues[0].sqrt()
}

#[test]
fn the_shapes_of_a_model_get_their_own_scores_back_with_no_residual() {
    for (name, pop, opts) in cases() {
        let model = ShapeModel::fit(&pop, &opts).unwrap();
        let projected = model.project(&pop).unwrap();
        assert_eq!(projected.scores.len(), pop.len(), "{name}");
        assert_eq!(projected.names, splinessm::names(&pop), "{name}");
        for (i, (a, b)) in projected.scores.iter().zip(&model.scores).enumerate() {
            assert_eq!(a.len(), model.n_modes(), "{name}");
            for (x, y) in a.iter().zip(b) {
                assert!((x - y).abs() < 1e-9, "{name}: shape {i}: {x} against {y}");
            }
        }
        // Every mode with a nonzero eigenvalue is kept (the default): the shapes lie on the span.
        for r in &projected.residuals {
            assert!(*r < 1e-9 * size(&model), "{name}: residual {r}");
        }
    }
}

#[test]
fn project_and_reconstruct_are_inverse_on_the_span() {
    for (name, pop, opts) in cases() {
        let model = ShapeModel::fit(&pop, &opts).unwrap();
        let m = model.n_modes();
        // Seeded scores in standard deviations, three shapes.
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 4.0 - 2.0
        };
        let scores = Scores {
            names: vec![Some("a".into()), None, Some("c".into())],
            scores: (0..3).map(|_| (0..m).map(|_| next()).collect()).collect(),
            residuals: Vec::new(),
        };
        let shapes = model.reconstruct(&scores).unwrap();
        assert_eq!(splinessm::names(&shapes), scores.names, "{name}");
        let back = model.project(&shapes).unwrap();
        for (a, b) in back.scores.iter().zip(&scores.scores) {
            for (x, y) in a.iter().zip(b) {
                assert!((x - y).abs() < 1e-10, "{name}: {x} against {y}");
            }
        }
        for r in &back.residuals {
            assert!(*r < 1e-10 * size(&model), "{name}: residual {r}");
        }
        // And the training shapes are their reconstructions: the same points.
        let again = model.reconstruct(&model.project(&pop).unwrap()).unwrap();
        let (a, b) = (sampled(&pop), sampled(&again));
        let worst = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-10, "{name}: reconstruction differs by {worst}");
    }
}

/// Every coordinate of a population, sampled on a 7 x 7 grid of parameters (curves: 7).
fn sampled(pop: &Population) -> Vec<f64> {
    match pop {
        Population::Points(p) => p.iter().flat_map(|s| s.points.concat()).collect(),
        _ => splinessm::sample(pop, splinessm::Scheme::Uniform, 7)
            .map(|p| sampled(&p))
            .unwrap(),
    }
}

#[test]
fn the_residual_of_a_new_shape_is_its_distance_off_the_span() {
    // A model of three line-bumps; the fourth is off their span. With the modes orthonormal,
    // |x - mean|^2 = sum_m lambda_m b_m^2 + residual^2, and |x - mean|^2 is the integral of
    // the squared distance, here by a fine mid-point sum (an independent road).
    let pop = example("line-bump", None).unwrap();
    let Population::Curves(all) = &pop else {
        panic!("curves")
    };
    let training = Population::Curves(all[..3].to_vec());
    let new = Population::Curves(all[3..].to_vec());
    let model = ShapeModel::fit(&training, &options(Formulation::I, None, None)).unwrap();
    let p = model.project(&new).unwrap();
    let mean = model.mean().unwrap();
    let Population::Curves(mean) = mean else {
        panic!("curves")
    };
    let n = 200_000;
    let integral: f64 = (0..n)
        .map(|j| {
            let u = (j as f64 + 0.5) / n as f64;
            let (x, m) = (all[3].point(u), mean[0].point(u));
            x.iter()
                .zip(&m)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                / n as f64
        })
        .sum();
    let explained: f64 = p.scores[0]
        .iter()
        .zip(&model.eigenvalues)
        .map(|(b, l)| b * b * l)
        .sum();
    let r = p.residuals[0];
    assert!(
        r > 1e-3 * integral.sqrt(),
        "the fourth shape is off the span: {r}"
    );
    let pythagoras = explained + r * r;
    assert!(
        (pythagoras - integral).abs() < 1e-8 * integral,
        "{pythagoras} against {integral}"
    );
}

#[test]
fn a_shape_written_on_a_finer_basis_is_the_same_shape() {
    for f in [Formulation::I, Formulation::II] {
        let pop = example("line-bump", None).unwrap();
        let model = ShapeModel::fit(&pop, &options(f, None, None)).unwrap();
        let Population::Curves(all) = &pop else {
            panic!("curves")
        };
        let finer: Vec<CurveShape> = all
            .iter()
            .map(|s| {
                let curve: BSplineCurve = s.curve.refine(&[0.123, 0.77]).unwrap();
                CurveShape::new(s.name.clone(), curve.elevate(1), None).unwrap()
            })
            .collect();
        let p = model.project(&Population::Curves(finer)).unwrap();
        for (a, b) in p.scores.iter().zip(&model.scores) {
            for (x, y) in a.iter().zip(b) {
                // The shape is on the span: any metric gives its coefficients exactly.
                assert!((x - y).abs() < 1e-9, "{f:?}: {x} against {y}");
            }
        }
        for r in &p.residuals {
            assert!(*r < 1e-9 * size(&model), "{f:?}: residual {r}");
        }
    }
}

#[test]
fn shapes_that_do_not_fit_the_model_are_refused_by_name_and_field() {
    let curves = example("line-bump", None).unwrap();
    let model = ShapeModel::fit(&curves, &ModelOptions::default()).unwrap();
    let surfaces = example("plane-bump", Some(3)).unwrap();
    let e = model.project(&surfaces).unwrap_err().to_string();
    assert!(
        e.contains("the model is of curves") && e.contains("surfaces"),
        "{e}"
    );
    let points =
        splinessm::example_population(ExampleName::QuarterCircles, Some(40), SamplingScheme::Chord)
            .unwrap();
    let point_model = ShapeModel::fit(&points, &ModelOptions::default()).unwrap();
    let fewer =
        splinessm::example_population(ExampleName::QuarterCircles, Some(30), SamplingScheme::Chord)
            .unwrap();
    let e = point_model.project(&fewer).unwrap_err().to_string();
    assert!(
        e.contains("shape 0") && e.contains("\"points\"") && e.contains("30 landmarks"),
        "{e}"
    );
    let scores = Scores {
        names: Vec::new(),
        scores: vec![vec![0.0; model.n_modes() + 1]],
        residuals: Vec::new(),
    };
    let e = model.reconstruct(&scores).unwrap_err().to_string();
    assert!(e.contains("shape 0") && e.contains("modes"), "{e}");
    let scores = Scores {
        names: Vec::new(),
        scores: vec![vec![f64::NAN]],
        residuals: Vec::new(),
    };
    assert!(model
        .reconstruct(&scores)
        .unwrap_err()
        .to_string()
        .contains("mode 1"));
}

#[test]
fn the_scores_file_reads_back_bit_for_bit_in_every_format() {
    let pop = example("line-bump", None).unwrap();
    let model = ShapeModel::fit(&pop, &ModelOptions::default()).unwrap();
    let scores = model.project(&pop).unwrap();
    for format in [Format::Json, Format::Csv, Format::Npy] {
        let mut bytes = Vec::new();
        scores.write_to(&mut bytes, format).unwrap();
        let back = Scores::parse(&bytes, format).unwrap();
        assert_eq!(back.scores, scores.scores, "{format:?}");
        if format != Format::Npy {
            assert_eq!(back.residuals, scores.residuals, "{format:?}");
        }
    }
    let e = Scores::parse(b"shape,b1,b3\na,1,2\n", Format::Csv)
        .unwrap_err()
        .to_string();
    assert!(e.contains("b2"), "{e}");
    let e = Scores::parse(b"shape,b1,x\na,1,2\n", Format::Csv)
        .unwrap_err()
        .to_string();
    assert!(e.contains("\"x\""), "{e}");
    let e = Scores::parse(b"b1\nfoo\n", Format::Csv)
        .unwrap_err()
        .to_string();
    assert!(e.contains("row 1") && e.contains("b1"), "{e}");
    let e = Scores::parse(br#"{"scores": [[1, 2]], "extra": 1}"#, Format::Json)
        .unwrap_err()
        .to_string();
    assert!(e.contains("extra"), "{e}");
}

#[test]
fn the_command_line_projects_and_reconstructs_as_the_library() {
    let dir = tempfile::tempdir().unwrap();
    let pop = example("line-bump", None).unwrap();
    let pop_path = dir.path().join("pop.json");
    splinessm::write(&pop, &pop_path).unwrap();
    let model = ShapeModel::fit(&pop, &ModelOptions::default()).unwrap();
    let model_path = dir.path().join("model.json");
    model.save(&model_path).unwrap();
    let expected = model.project(&pop).unwrap();
    for ext in ["json", "csv", "npy"] {
        let out = dir.path().join(format!("scores.{ext}"));
        splinessm(dir.path())
            .args(["project", "model.json", "pop.json", "-o"])
            .arg(&out)
            .assert()
            .success();
        let back = Scores::load(&out).unwrap();
        assert_eq!(back.scores, expected.scores, "{ext}");
        // Writing again needs --force.
        splinessm(dir.path())
            .args(["project", "model.json", "pop.json", "-o"])
            .arg(&out)
            .assert()
            .failure();
        let rebuilt = dir.path().join(format!("rebuilt-{ext}.json"));
        splinessm(dir.path())
            .args(["reconstruct", "model.json"])
            .arg(&out)
            .arg("-o")
            .arg(&rebuilt)
            .assert()
            .success();
        let shapes = splinessm::read(&rebuilt).unwrap();
        assert_eq!(shapes, model.reconstruct(&back).unwrap(), "{ext}");
    }
    splinessm(dir.path())
        .args(["project", "model.json", "missing.json"])
        .assert()
        .failure()
        .stderr(predicates::str::contains("missing.json"));
}
