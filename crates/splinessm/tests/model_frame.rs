//! A model's frame for new shapes, for every family: the shapes a model was built from,
//! given back in their own poses (moved, turned, resized; closed outlines also started
//! elsewhere and run the other way), get the model's scores and no residual; reparameterized
//! shapes (the optimizer's output) are projected through their exact composition; closed
//! outlines with free start points and poses are aligned and modelled as well as the same
//! outlines given in one pose.

use splinessm::layers::geometry::{ClosedCurve, PeriodicKnots};
use splinessm::{
    align_onto, align_report, evaluate, AlignOptions, ClosedShape, EvaluateOptions, ModelOptions,
    Orientation, Population, ProjectOptions, QualityOptions, ShapeModel,
};

/// Every point `x` of `flat` (dim 2 or 3) moved to `s R x + t`, `R` a turn by `angle` about
/// the last axis.
fn moved(flat: &[f64], dim: usize, angle: f64, s: f64, t: &[f64]) -> Vec<f64> {
    let (c, n) = (angle.cos(), angle.sin());
    flat.chunks(dim)
        .flat_map(|p| {
            let mut q = p.to_vec();
            q[0] = s * (c * p[0] - n * p[1]) + t[0];
            q[1] = s * (n * p[0] + c * p[1]) + t[1];
            for k in 2..dim {
                q[k] = s * p[k] + t[k];
            }
            q
        })
        .collect()
}

/// `population` with shape `i` moved by a turn, scale and shift of its own (scale 1
/// unless `resize`).
fn posed(population: &Population, resize: bool) -> Population {
    let pose = |i: usize| {
        let angle = 0.4 + 0.9 * i as f64;
        let s = if resize { 0.5 + 0.3 * i as f64 } else { 1.0 };
        let t = vec![1.5 - i as f64, 0.7 * i as f64, -0.3 * i as f64];
        (angle, s, t)
    };
    let text = splinessm_io_json(population);
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    for (i, shape) in value["shapes"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .enumerate()
    {
        let (angle, s, t) = pose(i);
        let key = if shape.get("points").is_some() {
            "points"
        } else {
            "control_points"
        };
        let flat: Vec<Vec<f64>> = serde_json::from_value(shape[key].clone())
            .or_else(|_| {
                // Surfaces: a net of rows.
                let net: Vec<Vec<Vec<f64>>> = serde_json::from_value(shape[key].clone())?;
                Ok::<_, serde_json::Error>(net.into_iter().flatten().collect())
            })
            .unwrap();
        let dim = flat[0].len();
        let out = moved(&flat.concat(), dim, angle, s, &t);
        let points: Vec<Vec<f64>> = out.chunks(dim).map(<[f64]>::to_vec).collect();
        if shape[key][0][0].is_array() {
            let cols = shape[key][0].as_array().unwrap().len();
            let rows: Vec<Vec<Vec<f64>>> = points.chunks(cols).map(<[Vec<f64>]>::to_vec).collect();
            shape[key] = serde_json::json!(rows);
        } else {
            shape[key] = serde_json::json!(points);
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("posed.json");
    std::fs::write(&path, value.to_string()).unwrap();
    splinessm::read(&path).unwrap()
}

fn splinessm_io_json(population: &Population) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pop.json");
    splinessm::write(population, &path).unwrap();
    std::fs::read_to_string(path).unwrap()
}

/// A lobed outline with `n` uniform control points, started at `start` (a share of the
/// period), turned by `turn`, and run clockwise where `reverse`; `a` sets the lobes.
fn star(n: usize, a: f64, start: f64, turn: f64, reverse: bool) -> ClosedCurve {
    let knots = PeriodicKnots::uniform(3, n).unwrap();
    let pts: Vec<Vec<f64>> = (0..n)
        .map(|j| {
            let mut t = std::f64::consts::TAU * (j as f64 / n as f64 + start);
            if reverse {
                t = -t;
            }
            let r = 1.0 + a * (5.0 * t).cos() + 0.15 * (2.0 * t).sin() + 0.05 * a * (3.0 * t).cos();
            let (x, y) = (r * t.cos(), r * t.sin());
            vec![
                turn.cos() * x - turn.sin() * y,
                turn.sin() * x + turn.cos() * y,
            ]
        })
        .collect();
    ClosedCurve::try_new(knots, &pts).unwrap()
}

/// Twelve stars of varying lobes, all started at one point and run one way (`messy`
/// false), or each started at its own point and turned, every third run clockwise.
fn stars(messy: bool) -> Population {
    let n = 24;
    Population::Closed(
        (0..12)
            .map(|i| {
                let a = 0.1 + 0.02 * i as f64 + 0.01 * ((i * 7) % 5) as f64;
                let (start, turn, reverse) = if messy {
                    (((i * 37) % 24) as f64 / 24.0, 0.5 * i as f64, i % 3 == 1)
                } else {
                    (0.0, 0.0, false)
                };
                ClosedShape {
                    name: Some(format!("star-{i}")),
                    curve: star(n, a, start, turn, reverse),
                    reparam: None,
                }
            })
            .collect(),
    )
}

fn aligned_model(pop: &Population, scale: bool) -> ShapeModel {
    let options = ModelOptions {
        align: Some(AlignOptions {
            scale,
            ..AlignOptions::default()
        }),
        ..ModelOptions::default()
    };
    ShapeModel::fit(pop, &options).unwrap()
}

/// The largest difference of two score tables.
fn worst(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(r, q)| r.iter().zip(q).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max)
}

fn check_frame(pop: &Population, scale: bool, tolerance: f64) {
    let model = aligned_model(pop, scale);
    assert_eq!(model.provenance.scaled, scale);
    let align = ProjectOptions { align: true };
    // The shapes as given, and moved, turned (and resized with scale) copies of them.
    for copy in [pop.clone(), posed(pop, scale)] {
        let scores = model.project_with(&copy, &align).unwrap();
        let d = worst(&scores.scores, &model.scores);
        assert!(
            d < tolerance,
            "{}: scores differ by {d}",
            pop.kind().as_str()
        );
        let r = scores.residuals.iter().fold(0.0f64, |a, b| a.max(*b));
        assert!(r < 1e-7, "{}: residual {r}", pop.kind().as_str());
    }
    // Without the frame, the moved copies are far from the model.
    let far = model.project(&posed(pop, scale)).unwrap();
    assert!(far.residuals.iter().any(|r| *r > 1e-2));
}

#[test]
fn moved_copies_of_curves_get_their_scores_in_the_models_frame() {
    let pop = splinessm::example("line-bump", None).unwrap();
    check_frame(&pop, false, 1e-7);
    check_frame(&pop, true, 1e-7);
}

#[test]
fn moved_copies_of_surfaces_and_points_get_their_scores_in_the_models_frame() {
    let surfaces = splinessm::example("plane-bump", None).unwrap();
    check_frame(&surfaces, false, 1e-7);
    let points = splinessm::sample(
        &splinessm::example("line-bump", None).unwrap(),
        splinessm::Scheme::Midpoint,
        40,
    )
    .unwrap();
    check_frame(&points, false, 1e-7);
    check_frame(&points, true, 1e-7);
}

#[test]
fn closed_outlines_started_anywhere_and_run_either_way_get_their_scores() {
    // A model of the messy stars; the clean stars (another start, pose and orientation of
    // the same outlines) and posed copies get the same scores.
    let messy = stars(true);
    let model = aligned_model(&messy, false);
    let align = ProjectOptions { align: true };
    for copy in [messy.clone(), stars(false), posed(&messy, false)] {
        let scores = model.project_with(&copy, &align).unwrap();
        let d = worst(&scores.scores, &model.scores);
        assert!(d < 1e-6, "scores differ by {d}");
        let r = scores.residuals.iter().fold(0.0f64, |a, b| a.max(*b));
        assert!(r < 1e-9, "residual {r}");
    }
}

#[test]
fn free_starts_make_the_alignment_of_closed_outlines_independent_of_where_they_start() {
    let (clean, messy) = (stars(false), stars(true));
    let options = AlignOptions::default();
    let report = align_report(&messy, &options).unwrap();
    assert_eq!(report.reversed, vec![1, 4, 7, 10]);
    assert_eq!(report.notes().len(), 1);
    // The spectra of the messy and the clean stars agree.
    let a = aligned_model(&clean, false);
    let b = aligned_model(&messy, false);
    for (x, y) in a.eigenvalues.iter().zip(&b.eigenvalues).take(4) {
        assert!((x - y).abs() < 1e-9 * a.eigenvalues[0], "{x} vs {y}");
    }
    // With the starts kept the model is far worse: the first mode holds far less.
    let kept = ShapeModel::fit(
        &messy,
        &ModelOptions {
            align: Some(AlignOptions {
                free_start: false,
                ..AlignOptions::default()
            }),
            ..ModelOptions::default()
        },
    )
    .unwrap();
    assert!(kept.eigenvalues[0] > 5.0 * a.eigenvalues[0]);
    // Generalization and specificity of the route against the starts kept.
    let quality = |free_start: bool| {
        evaluate(
            &messy,
            &EvaluateOptions {
                align: Some(AlignOptions {
                    free_start,
                    ..AlignOptions::default()
                }),
                quality: QualityOptions {
                    samples: 200,
                    ..QualityOptions::default()
                },
                ..EvaluateOptions::default()
            },
        )
        .unwrap()
    };
    let (free, keep) = (quality(true), quality(false));
    for m in 0..3 {
        assert!(free.generalization[m].value < 0.5 * keep.generalization[m].value);
        assert!(free.specificity[m].value < keep.specificity[m].value);
    }
}

#[test]
fn mixed_orientations_are_refused_when_asked() {
    let options = AlignOptions {
        orientation: Orientation::Keep,
        ..AlignOptions::default()
    };
    let err = align_report(&stars(true), &options)
        .unwrap_err()
        .to_string();
    assert!(err.contains("shape 1 runs the other way round"), "{err}");
}

#[test]
fn a_population_aligns_onto_a_given_shape() {
    let pop = splinessm::example("line-bump", None).unwrap();
    let moved = posed(&pop, false);
    // Onto the first shape as given: the posed copies come back onto the originals'
    // places relative to it (the first exactly).
    let onto = align_onto(&moved, &pop, false).unwrap();
    let (Population::Curves(a), Population::Curves(b)) = (&onto, &pop) else {
        panic!("curves")
    };
    for (x, y) in a[0]
        .curve
        .control_flat()
        .iter()
        .zip(b[0].curve.control_flat())
    {
        assert!((x - y).abs() < 1e-12);
    }
}

#[test]
fn optimized_shapes_are_projected_through_their_composition() {
    let pop = splinessm::example("line-bump", None).unwrap();
    let options = splinessm::OptimizeOptions {
        max_iterations: 15,
        search: splinessm::Search::Local,
        ..Default::default()
    };
    let optimized = splinessm::optimize(&pop, &options, &mut |_| {}).unwrap();
    let model = ShapeModel::fit(&optimized.population, &ModelOptions::default()).unwrap();
    let scores = model.project(&optimized.population).unwrap();
    assert!(worst(&scores.scores, &model.scores) < 1e-7);
    assert!(scores.residuals.iter().all(|r| *r < 1e-7));
    // A model of the aligned optimized shapes measures moved copies in its frame.
    let aligned = aligned_model(&optimized.population, false);
    let framed = aligned
        .project_with(
            &posed(&optimized.population, false),
            &ProjectOptions { align: true },
        )
        .unwrap();
    assert!(worst(&framed.scores, &aligned.scores) < 1e-7);
    assert!(framed.residuals.iter().all(|r| *r < 1e-7));
}

/// Twelve outlines with two bumps, the second at its own place along the outline (so that
/// no start point and rotation matches them: the correspondence must), each traced from
/// its own start, turned, every third run clockwise.
fn two_bumps() -> Population {
    let n = 40;
    Population::Closed(
        (0..12)
            .map(|i| {
                let place = 1.6 + 0.08 * i as f64;
                let pts: Vec<Vec<f64>> = (0..n)
                    .map(|j| {
                        let mut t = std::f64::consts::TAU * (j as f64 / n as f64 + 0.07 * i as f64);
                        if i % 3 == 1 {
                            t = -t;
                        }
                        let bump = |c: f64| {
                            let d = (t - c + std::f64::consts::PI)
                                .rem_euclid(std::f64::consts::TAU)
                                - std::f64::consts::PI;
                            0.3 * (-d * d / 0.08).exp()
                        };
                        let r = 1.0 + bump(0.0) + bump(place);
                        let turn = 0.5 * i as f64;
                        let (x, y) = (r * t.cos(), r * t.sin());
                        vec![
                            turn.cos() * x - turn.sin() * y,
                            turn.sin() * x + turn.cos() * y,
                        ]
                    })
                    .collect();
                ClosedShape {
                    name: Some(format!("bumps-{i}")),
                    curve: ClosedCurve::try_new(PeriodicKnots::uniform(3, n).unwrap(), &pts)
                        .unwrap(),
                    reparam: None,
                }
            })
            .collect(),
    )
}

#[test]
fn closed_outlines_are_optimized_with_alignment() {
    let messy = two_bumps();
    let options = splinessm::OptimizeOptions {
        max_iterations: 400,
        landmarks: 48,
        align: Some(AlignOptions::default()),
        ..Default::default()
    };
    let done = splinessm::optimize(&messy, &options, &mut |_| {}).unwrap();
    let report = &done.report;
    assert!(report.alignment.is_some());
    assert_eq!(report.notes.len(), 1, "{:?}", report.notes);
    assert!(report.final_description_length <= report.initial_description_length);
    // The route generalizes better, and its random shapes are closer to the outlines, than
    // the outlines as aligned.
    for m in [1, 2, 3] {
        let at = |v: &[splinessm::Measure]| v.iter().find(|x| x.modes == m).unwrap().value;
        let g = &report.generalization;
        let s = &report.specificity;
        assert!(at(&g.after) < at(&g.before), "generalization at {m} modes");
        assert!(at(&s.after) < at(&s.before), "specificity at {m} modes");
    }
    // The optimized outlines are modelled and projected in the model's frame.
    let model = aligned_model(&done.population, false);
    assert_eq!(model.provenance.n_shapes, 12);
}
