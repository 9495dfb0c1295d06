//! What a user of the library expects of the facade, checked on seeded random populations
//! and on odd input: models reproduce their shapes, files round-trip, alignment is
//! idempotent, and bad input gives an error (never a panic) that names what is wrong.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use serde_json::Value;
use splinessm::layers::geometry::{BSplineCurve, BSplineSurface, KnotVector};
use splinessm::{
    align, covariance, evaluate, fit, optimize, read, sample, write, AlignOptions,
    CovarianceOptions, CurveShape, Error, EvaluateOptions, FitOptions, Formulation, Method,
    ModelOptions, OptimizeOptions, PointShape, Population, Scheme, ShapeModel, SurfaceShape,
};

/// SplitMix64: a small seeded generator, so every run sees the same populations.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in `lo ..= hi`.
    fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as usize
    }
}

/// Clamped knots of `degree` on `[0, 1]` with `interior` random distinct interior knots.
fn random_knots(rng: &mut Rng, degree: usize, interior: usize) -> KnotVector {
    let mut inner: Vec<f64> = (0..interior).map(|_| rng.range(0.05, 0.95)).collect();
    inner.sort_by(f64::total_cmp);
    inner.dedup_by(|a, b| (*a - *b).abs() < 0.02);
    let mut knots = vec![0.0; degree + 1];
    knots.extend(inner);
    knots.extend(vec![1.0; degree + 1]);
    KnotVector::try_new(degree, knots).unwrap()
}

/// A random curve of dimension `dim`: a base shape along x plus noise, of random degree and
/// knots.
fn random_curve(rng: &mut Rng, dim: usize) -> BSplineCurve {
    let degree = rng.int(1, 4);
    let interior = rng.int(0, 4);
    let knots = random_knots(rng, degree, interior);
    let n = knots.knots().len() - degree - 1;
    let control: Vec<Vec<f64>> = (0..n)
        .map(|j| {
            let t = j as f64 / (n - 1) as f64;
            (0..dim)
                .map(|c| {
                    let base = if c == 0 {
                        3.0 * t
                    } else {
                        (t * (c as f64 + 1.0)).sin()
                    };
                    base + rng.range(-0.3, 0.3)
                })
                .collect()
        })
        .collect();
    BSplineCurve::try_new(knots, &control).unwrap()
}

/// A population of `n` random curves of dimension `dim`, named `c0`, `c1`, ...
fn random_curves(rng: &mut Rng, n: usize, dim: usize) -> Population {
    Population::Curves(
        (0..n)
            .map(|i| CurveShape::new(Some(format!("c{i}")), random_curve(rng, dim), None).unwrap())
            .collect(),
    )
}

/// A random surface in 3-D: a noisy plane of random degrees and knots.
fn random_surface(rng: &mut Rng) -> BSplineSurface {
    let (pu, pv) = (rng.int(1, 3), rng.int(1, 3));
    let (iu, iv) = (rng.int(0, 2), rng.int(0, 2));
    let ku = random_knots(rng, pu, iu);
    let kv = random_knots(rng, pv, iv);
    let nu = ku.knots().len() - pu - 1;
    let nv = kv.knots().len() - pv - 1;
    let net: Vec<Vec<Vec<f64>>> = (0..nu)
        .map(|i| {
            (0..nv)
                .map(|j| {
                    let (u, v) = (i as f64 / (nu - 1) as f64, j as f64 / (nv - 1) as f64);
                    vec![
                        u + rng.range(-0.05, 0.05),
                        v + rng.range(-0.05, 0.05),
                        rng.range(-0.3, 0.3),
                    ]
                })
                .collect()
        })
        .collect();
    BSplineSurface::try_new(ku, kv, &net).unwrap()
}

fn random_surfaces(rng: &mut Rng, n: usize) -> Population {
    Population::Surfaces(
        (0..n)
            .map(|i| SurfaceShape::new(Some(format!("s{i}")), random_surface(rng), None).unwrap())
            .collect(),
    )
}

/// A population of `n` random landmark sets of `points` points in dimension `dim`.
fn random_points(rng: &mut Rng, n: usize, points: usize, dim: usize) -> Population {
    Population::Points(
        (0..n)
            .map(|i| PointShape {
                name: Some(format!("p{i}")),
                points: (0..points)
                    .map(|j| {
                        (0..dim)
                            .map(|c| if c == 0 { j as f64 } else { 0.0 } + rng.range(-0.4, 0.4))
                            .collect()
                    })
                    .collect(),
                grid: None,
            })
            .collect(),
    )
}

/// Largest absolute coordinate over the points of a points population.
fn scale(points: &Population) -> f64 {
    let Population::Points(p) = points else {
        panic!("not points")
    };
    p.iter()
        .flat_map(|s| s.points.iter().flatten())
        .fold(0.0_f64, |m, x| m.max(x.abs()))
}

/// Largest coordinate difference between two points populations of one layout.
fn max_difference(a: &Population, b: &Population) -> f64 {
    let (Population::Points(a), Population::Points(b)) = (a, b) else {
        panic!("not points")
    };
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .flat_map(|(s, t)| {
            assert_eq!(s.points.len(), t.points.len());
            s.points.iter().zip(&t.points)
        })
        .flat_map(|(p, q)| {
            assert_eq!(p.len(), q.len());
            p.iter().zip(q).map(|(x, y)| (x - y).abs())
        })
        .fold(0.0, f64::max)
}

/// The shape `index` of `pop` alone.
fn one_shape(pop: &Population, index: usize) -> Population {
    match pop {
        Population::Curves(c) => Population::Curves(vec![c[index].clone()]),
        Population::Closed(c) => Population::Closed(vec![c[index].clone()]),
        Population::Surfaces(s) => Population::Surfaces(vec![s[index].clone()]),
        Population::Points(p) => Population::Points(vec![p[index].clone()]),
    }
}

/// Checks that every shape of `pop` is `model.synthesize(scores[i])`, to `tol` relative to
/// the population's size, comparing samples (curves and surfaces) or landmarks.
fn assert_reproduces(pop: &Population, model: &ShapeModel, tol: f64, what: &str) {
    assert_eq!(model.scores.len(), pop.len(), "{what}");
    for (i, b) in model.scores.iter().enumerate() {
        assert_eq!(b.len(), model.n_modes(), "{what}");
        let again = model.synthesize(b, "again").unwrap();
        let (x, y) = match pop {
            Population::Points(_) => (one_shape(pop, i), again),
            _ => (
                sample(&one_shape(pop, i), Scheme::Uniform, 41).unwrap(),
                sample(&again, Scheme::Uniform, 41).unwrap(),
            ),
        };
        let err = max_difference(&x, &y);
        let size = scale(&x).max(1.0);
        assert!(
            err <= tol * size,
            "{what}: shape {i} reproduced to {err:e} (size {size})"
        );
    }
}

fn options(formulation: Formulation) -> ModelOptions {
    ModelOptions {
        covariance: CovarianceOptions {
            formulation,
            ..Default::default()
        },
        ..Default::default()
    }
}

#[test]
fn random_curve_models_reproduce_every_shape_from_its_scores() {
    let mut rng = Rng(0x5eed_0001);
    for case in 0..12 {
        let dim = 1 + case % 4;
        let n = rng.int(3, 7);
        let pop = random_curves(&mut rng, n, dim);
        for formulation in [Formulation::I, Formulation::II] {
            let what = format!("case {case} ({n} curves, {dim}-D, {formulation:?})");
            let model = ShapeModel::fit(&pop, &options(formulation))
                .unwrap_or_else(|e| panic!("{what}: {e}"));
            assert_eq!(
                model.n_modes(),
                n - 1,
                "{what}: generic shapes have nS - 1 modes"
            );
            assert_reproduces(&pop, &model, 1e-9, &what);
        }
    }
}

#[test]
fn random_surface_and_point_models_reproduce_every_shape() {
    let mut rng = Rng(0x5eed_0002);
    for case in 0..3 {
        let pop = random_surfaces(&mut rng, 3 + case);
        for formulation in [Formulation::I, Formulation::II] {
            let what = format!("surfaces {case} {formulation:?}");
            let model = ShapeModel::fit(&pop, &options(formulation))
                .unwrap_or_else(|e| panic!("{what}: {e}"));
            assert_reproduces(&pop, &model, 1e-9, &what);
        }
    }
    for dim in 1..=4 {
        let pop = random_points(&mut rng, 5, 9, dim);
        for formulation in [Formulation::I, Formulation::II] {
            let what = format!("points {dim}-D {formulation:?}");
            let model = ShapeModel::fit(&pop, &options(formulation))
                .unwrap_or_else(|e| panic!("{what}: {e}"));
            assert_eq!(model.n_modes(), 4, "{what}");
            assert_reproduces(&pop, &model, 1e-9, &what);
        }
    }
}

/// Saves, loads, and checks the model and the bytes of the file are unchanged.
fn assert_round_trip(model: &ShapeModel, dir: &Path, what: &str) {
    let path = dir.join(format!("{}.json", what.replace(' ', "_")));
    model.save(&path).unwrap_or_else(|e| panic!("{what}: {e}"));
    let back = ShapeModel::load(&path).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_eq!(&back, model, "{what}: loaded model differs");
    let again = dir.join("again.json");
    back.save(&again).unwrap();
    assert_eq!(
        std::fs::read(&path).unwrap(),
        std::fs::read(&again).unwrap(),
        "{what}: the file changed on a second save"
    );
    // The provenance travels with the model.
    assert_eq!(back.provenance.splinessm_version, env!("CARGO_PKG_VERSION"));
    assert_eq!(back.provenance.n_shapes, model.scores.len(), "{what}");
    // A loaded model still synthesizes what the fitted one does.
    let b = vec![0.7; model.n_modes()];
    assert_eq!(
        back.synthesize(&b, "x").unwrap(),
        model.synthesize(&b, "x").unwrap(),
        "{what}"
    );
}

#[test]
fn save_then_load_is_the_identity_for_every_kind_of_model() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng(0x5eed_0003);
    let curves = random_curves(&mut rng, 5, 2);
    let surfaces = random_surfaces(&mut rng, 4);
    let points = random_points(&mut rng, 5, 7, 3);
    let grids = sample(&surfaces, Scheme::Midpoint, 5).unwrap();
    let curves_4d = random_curves(&mut rng, 4, 4);
    let pops = [
        ("curves", &curves),
        ("surfaces", &surfaces),
        ("points", &points),
        ("grids", &grids),
        ("curves 4d", &curves_4d),
    ];
    for (name, pop) in pops {
        for formulation in [Formulation::I, Formulation::II] {
            for max_modes in [None, Some(2), Some(0)] {
                for aligned in [false, true] {
                    let what = format!("{name} {formulation:?} {max_modes:?} aligned {aligned}");
                    let mut opts = options(formulation);
                    opts.max_modes = max_modes;
                    if aligned {
                        opts.align = Some(AlignOptions::default());
                    }
                    let model = match ShapeModel::fit(pop, &opts) {
                        Ok(m) => m,
                        // Alignment is defined for 2-D and 3-D shapes only.
                        Err(e) if aligned && pop.dim() == 4 => {
                            assert!(!e.to_string().contains("--"), "{what}: {e}");
                            continue;
                        }
                        Err(e) => panic!("{what}: {e}"),
                    };
                    if let Some(m) = max_modes {
                        assert_eq!(model.n_modes(), m, "{what}");
                    }
                    assert_eq!(model.provenance.aligned, aligned, "{what}");
                    assert_eq!(
                        model.provenance.align_iterations.is_some(),
                        aligned,
                        "{what}"
                    );
                    assert_round_trip(&model, dir.path(), &what);
                }
            }
        }
    }
}

#[test]
fn a_model_with_zero_modes_is_still_a_model_of_its_kind() {
    let mut rng = Rng(0x5eed_0004);
    for pop in [
        random_curves(&mut rng, 4, 2),
        random_surfaces(&mut rng, 3),
        random_points(&mut rng, 4, 6, 2),
    ] {
        let opts = ModelOptions {
            max_modes: Some(0),
            ..Default::default()
        };
        let model = ShapeModel::fit(&pop, &opts).unwrap();
        assert_eq!(model.n_modes(), 0);
        assert!(model.scores.iter().all(Vec::is_empty));
        let mean = model.mean().unwrap();
        assert_eq!(mean.kind(), pop.kind());
        // Every score is 0: the mean.
        assert_eq!(model.synthesize(&[], "m").unwrap().kind(), pop.kind());
        let modes = model.modes().unwrap();
        assert_eq!(modes.len(), 0);
        assert_eq!(
            modes.kind(),
            pop.kind(),
            "the modes of a model are of its kind"
        );
        assert_eq!(model.variations(2.0, 3).unwrap().len(), 1);
    }
}

#[test]
fn identical_shapes_give_a_model_without_modes_not_a_panic() {
    let mut rng = Rng(0x5eed_0005);
    let c = random_curve(&mut rng, 2);
    let pop = Population::Curves(
        (0..3)
            .map(|i| CurveShape::new(Some(format!("same-{i}")), c.clone(), None).unwrap())
            .collect(),
    );
    let model = ShapeModel::fit(&pop, &ModelOptions::default()).unwrap();
    assert_eq!(model.n_modes(), 0);
    assert!(model.explained_variance.iter().all(|x| x.is_finite()));
    let dir = tempfile::tempdir().unwrap();
    assert_round_trip(&model, dir.path(), "identical");
}

#[test]
fn write_then_read_of_points_is_the_identity_in_every_format() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng(0x5eed_0006);
    for dim in 1..=4 {
        let mut pop = random_points(&mut rng, 4, 6, dim);
        // Awkward numbers survive too.
        if let Population::Points(p) = &mut pop {
            p[0].points[0][0] = 0.1 + 0.2;
            p[1].points[1][0] = -1e-300;
            p[2].points[2][0] = 1.0 / 3.0;
            p[3].points[3][dim - 1] = -0.0;
        }
        for ext in ["json", "npy", "csv"] {
            let what = format!("{dim}-D .{ext}");
            let path = dir.path().join(format!("points-{dim}.{ext}"));
            write(&pop, &path).unwrap_or_else(|e| panic!("{what}: {e}"));
            let back = read(&path).unwrap_or_else(|e| panic!("{what}: {e}"));
            assert_eq!(back.kind(), pop.kind(), "{what}");
            assert_eq!(back.len(), pop.len(), "{what}");
            assert_eq!(back.dim(), dim, "{what}");
            let (Population::Points(a), Population::Points(b)) = (&pop, &back) else {
                unreachable!()
            };
            for (s, t) in a.iter().zip(b) {
                assert_eq!(
                    s.points
                        .iter()
                        .flatten()
                        .map(|x| x.to_bits())
                        .collect::<Vec<_>>(),
                    t.points
                        .iter()
                        .flatten()
                        .map(|x| x.to_bits())
                        .collect::<Vec<_>>(),
                    "{what}: coordinates changed"
                );
                assert_eq!(s.grid, t.grid, "{what}");
            }
            if ext != "npy" {
                assert_eq!(splinessm::names(&back), splinessm::names(&pop), "{what}");
            }
        }
    }
}

#[test]
fn grids_round_trip_through_json_and_npy() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng(0x5eed_0007);
    let grids = sample(&random_surfaces(&mut rng, 3), Scheme::Uniform, 4).unwrap();
    for ext in ["json", "npy"] {
        let path = dir.path().join(format!("grids.{ext}"));
        write(&grids, &path).unwrap();
        let back = read(&path).unwrap();
        assert_eq!(max_difference(&grids, &back), 0.0, ".{ext}");
        let Population::Points(p) = &back else {
            panic!(".{ext}: not points")
        };
        assert!(p.iter().all(|s| s.grid == Some((4, 4))), ".{ext}");
    }
    // A grid has no .csv form: refused, not flattened.
    let err = write(&grids, dir.path().join("grids.csv")).unwrap_err();
    assert!(!err.to_string().contains("--"), "{err}");
}

#[test]
fn curves_and_surfaces_round_trip_through_their_file() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng(0x5eed_0008);
    for pop in [random_curves(&mut rng, 3, 3), random_surfaces(&mut rng, 2)] {
        let path = dir.path().join("shapes.json");
        write(&pop, &path).unwrap();
        assert_eq!(read(&path).unwrap(), pop);
        // Curves and surfaces have no point-data format: refused with a reason.
        for ext in ["npy", "csv"] {
            let err = write(&pop, dir.path().join(format!("shapes.{ext}"))).unwrap_err();
            assert!(!err.to_string().contains("--"), "{err}");
        }
    }
}

#[test]
fn align_is_idempotent_and_keeps_names() {
    let mut rng = Rng(0x5eed_0009);
    let pops = [
        random_curves(&mut rng, 5, 2),
        random_curves(&mut rng, 4, 3),
        random_surfaces(&mut rng, 3),
        random_points(&mut rng, 5, 8, 2),
        random_points(&mut rng, 4, 8, 3),
    ];
    for (k, pop) in pops.iter().enumerate() {
        let once = align(pop, &AlignOptions::default()).unwrap_or_else(|e| panic!("{k}: {e}"));
        assert_eq!(once.kind(), pop.kind(), "{k}");
        assert_eq!(once.len(), pop.len(), "{k}");
        assert_eq!(splinessm::names(&once), splinessm::names(pop), "{k}");
        let twice = align(&once, &AlignOptions::default()).unwrap();
        assert_eq!(splinessm::names(&twice), splinessm::names(pop), "{k}");
        let (a, b) = match pop {
            Population::Points(_) => (once.clone(), twice),
            _ => (
                sample(&once, Scheme::Uniform, 21).unwrap(),
                sample(&twice, Scheme::Uniform, 21).unwrap(),
            ),
        };
        let err = max_difference(&a, &b);
        assert!(
            err <= 1e-9 * scale(&a).max(1.0),
            "{k}: align moved aligned shapes by {err:e}"
        );
        // The first shape keeps its orientation: it is only translated.
        let (before, after) = match pop {
            Population::Points(_) => (one_shape(pop, 0), one_shape(&once, 0)),
            _ => (
                sample(&one_shape(pop, 0), Scheme::Uniform, 21).unwrap(),
                sample(&one_shape(&once, 0), Scheme::Uniform, 21).unwrap(),
            ),
        };
        let (Population::Points(x), Population::Points(y)) = (&before, &after) else {
            unreachable!()
        };
        let shift: Vec<f64> = (0..pop.dim())
            .map(|c| y[0].points[0][c] - x[0].points[0][c])
            .collect();
        for (p, q) in x[0].points.iter().zip(&y[0].points) {
            for c in 0..pop.dim() {
                let d = (q[c] - p[c] - shift[c]).abs();
                assert!(
                    d <= 1e-9 * scale(&before).max(1.0),
                    "{k}: the first shape turned"
                );
            }
        }
    }
}

#[test]
fn sample_gives_count_names_and_grid() {
    let mut rng = Rng(0x5eed_000a);
    let curves = random_curves(&mut rng, 3, 2);
    for (scheme, n) in [
        (Scheme::Uniform, 2),
        (Scheme::Uniform, 17),
        (Scheme::Midpoint, 1),
    ] {
        let p = sample(&curves, scheme, n).unwrap();
        let Population::Points(s) = &p else { panic!() };
        assert_eq!(splinessm::names(&p), splinessm::names(&curves));
        assert!(s.iter().all(|s| s.points.len() == n && s.grid.is_none()));
    }
    // The uniform scheme includes both ends.
    let p = sample(&curves, Scheme::Uniform, 5).unwrap();
    let (Population::Points(s), Population::Curves(c)) = (&p, &curves) else {
        panic!()
    };
    assert_eq!(s[1].points[0], c[1].point(0.0));
    assert_eq!(s[1].points[4], c[1].point(1.0));
    let surfaces = random_surfaces(&mut rng, 2);
    let p = sample(&surfaces, Scheme::Midpoint, 3).unwrap();
    let Population::Points(s) = &p else { panic!() };
    assert_eq!(splinessm::names(&p), splinessm::names(&surfaces));
    assert!(s
        .iter()
        .all(|s| s.points.len() == 9 && s.grid == Some((3, 3))));
    // u-major: point i * nv + j is (u_i, v_j).
    let (i, j, nv) = (1, 2, 3);
    let Population::Surfaces(f) = &surfaces else {
        panic!()
    };
    assert_eq!(s[0].points[i * nv + j], f[0].point(0.5, 5.0 / 6.0));
    // Odd counts are errors, not panics.
    assert!(sample(&curves, Scheme::Uniform, 1).is_err());
    assert!(sample(&curves, Scheme::Midpoint, 0).is_err());
    assert!(sample(&curves, Scheme::Uniform, usize::MAX).is_err());
    assert!(sample(&surfaces, Scheme::Uniform, usize::MAX).is_err());
    assert!(sample(&p, Scheme::Uniform, 4).is_err());
}

/// A saved model file of the line-bump example, as JSON.
fn model_json(dir: &Path) -> Value {
    let pop = splinessm::example("line-bump", None).unwrap();
    let model = ShapeModel::fit(&pop, &ModelOptions::default()).unwrap();
    let path = dir.join("good.json");
    model.save(&path).unwrap();
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Loads `text` from a file and expects [`Error::File`] naming it, with `needle` in the
/// message.
fn assert_broken(dir: &Path, name: &str, text: &str, needle: &str) {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    let err = match catch_unwind(|| ShapeModel::load(&path)) {
        Ok(Ok(_)) => panic!("{name}: a broken model file was loaded"),
        Ok(Err(e)) => e,
        Err(_) => panic!("{name}: loading a broken model file panicked"),
    };
    assert!(matches!(err, Error::File { .. }), "{name}: {err:?}");
    let message = err.to_string();
    assert!(message.contains(name), "{name}: {message}");
    assert!(
        message.contains(needle),
        "{name}: {message} (expected {needle:?})"
    );
    assert!(!message.contains("--"), "{name}: {message}");
}

#[test]
fn hand_broken_model_files_are_refused_naming_the_file_and_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let good = model_json(dir.path());
    let edit = |f: &dyn Fn(&mut Value)| {
        let mut v = good.clone();
        f(&mut v);
        serde_json::to_string_pretty(&v).unwrap()
    };
    let d = dir.path();
    assert_broken(d, "truncated.json", &good.to_string()[..200], "JSON");
    assert_broken(d, "not-json.json", "model", "JSON");
    for key in ["eigenvalues", "mean", "modes", "scores", "formulation"] {
        let text = edit(&|v| {
            v.as_object_mut().unwrap().remove(key);
        });
        assert_broken(d, &format!("no-{key}.json"), &text, key);
    }
    assert_broken(
        d,
        "eigenvalues-text.json",
        &edit(&|v| v["eigenvalues"] = Value::from("many")),
        "eigenvalues",
    );
    assert_broken(
        d,
        "short-scores.json",
        &edit(&|v| {
            v["scores"][1].as_array_mut().unwrap().pop();
        }),
        "scores",
    );
    assert_broken(
        d,
        "few-eigenvalues.json",
        &edit(&|v| v["eigenvalues"] = serde_json::json!([1.0])),
        "eigenvalues",
    );
    assert_broken(
        d,
        "mode-kind.json",
        &edit(&|v| v["modes"][0] = serde_json::json!({"points": [[0.0, 0.0]]})),
        "modes",
    );
    assert_broken(
        d,
        "mode-knots.json",
        &edit(&|v| v["modes"][0]["knots"] = serde_json::json!([0, 0, 0.5, 1, 1])),
        "mode",
    );
    assert_broken(
        d,
        "mean-nan.json",
        &edit(&|v| v["mean"]["control_points"][0][0] = Value::from("NaN")),
        "mean",
    );
    assert_broken(
        d,
        "missing-shapes.json",
        &edit(&|v| {
            v["scores"].as_array_mut().unwrap().pop();
        }),
        "scores",
    );
    assert_broken(
        d,
        "negative-eigenvalue.json",
        &edit(&|v| v["eigenvalues"][0] = Value::from(-1.0)),
        "eigenvalue",
    );
    assert_broken(
        d,
        "formulation.json",
        &edit(&|v| v["formulation"] = Value::from("III")),
        "formulation",
    );
    assert_broken(
        d,
        "method.json",
        &edit(&|v| v["method"] = Value::from("discrete")),
        "method",
    );
    assert_broken(
        d,
        "explained.json",
        &edit(&|v| {
            v["explained_variance"].as_array_mut().unwrap().pop();
        }),
        "explained_variance",
    );
    // An unreadable file names the file too.
    let missing = d.join("nowhere.json");
    let err = ShapeModel::load(&missing).unwrap_err();
    assert!(err.to_string().contains("nowhere.json"), "{err}");
}

#[test]
fn a_model_file_with_extra_keys_loads_as_the_same_model() {
    let dir = tempfile::tempdir().unwrap();
    let mut v = model_json(dir.path());
    let model = ShapeModel::load(dir.path().join("good.json")).unwrap();
    v["comment"] = Value::from("edited by hand");
    let path = dir.path().join("extra.json");
    std::fs::write(&path, v.to_string()).unwrap();
    assert_eq!(ShapeModel::load(&path).unwrap(), model);
}

#[test]
fn a_points_population_refuses_a_method_or_point_count_without_naming_a_flag() {
    let mut rng = Rng(0x5eed_000b);
    let pop = random_points(&mut rng, 4, 5, 2);
    for (method, points) in [
        (Some(Method::Gauss), None),
        (Some(Method::Analytic), None),
        (Some(Method::Midpoint), Some(10)),
        (None, Some(3)),
    ] {
        let opts = CovarianceOptions {
            method,
            points,
            ..Default::default()
        };
        let err = covariance(&pop, &opts).unwrap_err();
        assert!(matches!(err, Error::Invalid(_)), "{err:?}");
        let message = err.to_string();
        assert!(!message.contains("--"), "{message}");
        assert!(message.contains("method"), "{message}");
        let err = ShapeModel::fit(
            &pop,
            &ModelOptions {
                covariance: opts,
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(!err.to_string().contains("--"), "{err}");
    }
    // Without them it is the discrete form.
    let c = covariance(&pop, &CovarianceOptions::default()).unwrap();
    assert_eq!(c.n_shapes(), 4);
}

/// Runs `f` and expects an error, not a panic nor a result.
fn assert_refused<T>(what: &str, f: impl FnOnce() -> splinessm::Result<T>) {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(_)) => panic!("{what}: accepted"),
        Ok(Err(e)) => assert!(!e.to_string().contains("--"), "{what}: {e}"),
        Err(_) => panic!("{what}: panicked"),
    }
}

/// Populations built in memory that no file would give: every operation refuses them.
fn invalid_populations() -> Vec<(&'static str, Population)> {
    let shape = |points: Vec<Vec<f64>>, grid| PointShape {
        name: None,
        points,
        grid,
    };
    let good = vec![vec![0.0, 0.0], vec![1.0, 0.5], vec![2.0, 0.0]];
    vec![
        ("no points shapes", Population::Points(vec![])),
        ("no curves", Population::Curves(vec![])),
        ("no surfaces", Population::Surfaces(vec![])),
        (
            "a shape without points",
            Population::Points(vec![shape(good.clone(), None), shape(vec![], None)]),
        ),
        (
            "a NaN coordinate",
            Population::Points(vec![
                shape(good.clone(), None),
                shape(
                    vec![vec![0.0, 0.0], vec![f64::NAN, 0.5], vec![2.0, 0.0]],
                    None,
                ),
                shape(good.clone(), None),
            ]),
        ),
        (
            "ragged points",
            Population::Points(vec![
                shape(good.clone(), None),
                shape(vec![vec![0.0, 0.0, 1.0], vec![1.0], vec![2.0, 0.0]], None),
            ]),
        ),
        (
            "mixed dimensions",
            Population::Points(vec![
                shape(good.clone(), None),
                shape(vec![vec![0.0, 0.0, 0.0], vec![1.0, 0.5, 0.0]], None),
            ]),
        ),
        (
            "a wrong grid",
            Population::Points(vec![
                shape(good.clone(), Some((2, 2))),
                shape(good.clone(), Some((2, 2))),
            ]),
        ),
        (
            "grids of different layouts",
            Population::Points(vec![
                shape(vec![vec![0.0, 0.0]; 6], Some((2, 3))),
                shape(vec![vec![1.0, 0.0]; 6], Some((3, 2))),
            ]),
        ),
    ]
}

#[test]
fn invalid_populations_in_memory_are_refused_not_panicked_on() {
    for (what, pop) in invalid_populations() {
        let defaults = CovarianceOptions::default();
        assert_refused(&format!("covariance of {what}"), || {
            covariance(&pop, &defaults)
        });
        assert_refused(&format!("model of {what}"), || {
            ShapeModel::fit(&pop, &ModelOptions::default())
        });
        assert_refused(&format!("align of {what}"), || {
            align(&pop, &AlignOptions::default())
        });
        assert_refused(&format!("evaluate of {what}"), || {
            evaluate(&pop, &EvaluateOptions::default())
        });
        assert_refused(&format!("optimize of {what}"), || {
            optimize(&pop, &OptimizeOptions::default(), &mut |_| {})
        });
        if matches!(pop, Population::Points(_)) {
            assert_refused(&format!("fit of {what}"), || {
                fit(&pop, &FitOptions::default())
            });
        }
        let dir = tempfile::tempdir().unwrap();
        for ext in ["json", "npy", "csv"] {
            if what == "grids of different layouts" && ext == "json" {
                // A population file can hold one grid per shape; only computing on them is
                // refused.
                continue;
            }
            assert_refused(&format!("write .{ext} of {what}"), || {
                write(&pop, dir.path().join(format!("x.{ext}")))
            });
        }
    }
}

#[test]
fn one_shape_is_refused_with_a_reason() {
    let mut rng = Rng(0x5eed_000c);
    for pop in [
        random_curves(&mut rng, 1, 2),
        random_surfaces(&mut rng, 1),
        random_points(&mut rng, 1, 5, 2),
    ] {
        let kind = pop.kind().as_str();
        assert_refused(&format!("covariance of one {kind}"), || {
            covariance(&pop, &CovarianceOptions::default())
        });
        assert_refused(&format!("model of one {kind}"), || {
            ShapeModel::fit(&pop, &ModelOptions::default())
        });
        assert_refused(&format!("evaluate of one {kind}"), || {
            evaluate(&pop, &EvaluateOptions::default())
        });
    }
}

#[test]
fn synthesize_refuses_non_finite_or_too_many_scores() {
    let pop = splinessm::example("line-bump", None).unwrap();
    let model = ShapeModel::fit(&pop, &ModelOptions::default()).unwrap();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(matches!(
            model.synthesize(&[bad], "x"),
            Err(Error::Invalid(_))
        ));
    }
    assert!(model.variations(f64::NAN, 2).is_err());
    // More scores than modes is a mistake, not something to drop silently.
    let too_many = vec![1.0; model.n_modes() + 1];
    assert!(matches!(
        model.synthesize(&too_many, "x"),
        Err(Error::Invalid(_))
    ));
    // Fewer are completed with zeros.
    let mean = model.mean().unwrap();
    let Population::Curves(m) = &mean else {
        panic!()
    };
    let Population::Curves(s) = model.synthesize(&[], "x").unwrap() else {
        panic!()
    };
    assert_eq!(s[0].curve, m[0].curve);
}

#[test]
fn a_read_error_names_the_file_shape_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken-pop.json");
    std::fs::write(
        &path,
        r#"{"shapes": [
            {"name": "a", "points": [[0, 0], [1, 1]]},
            {"name": "b", "points": [[0, 0], [1, "x"]]}
        ]}"#,
    )
    .unwrap();
    let err = read(&path).unwrap_err();
    assert!(matches!(err, Error::File { .. }), "{err:?}");
    let message = err.to_string();
    assert!(message.contains("broken-pop.json"), "{message}");
    assert!(message.contains("points"), "{message}");
    assert!(message.contains('b') || message.contains('1'), "{message}");
}

#[test]
fn csv_refuses_names_that_would_not_read_back_as_the_same_shapes() {
    let dir = tempfile::tempdir().unwrap();
    let shape = |name: Option<&str>, y: f64| PointShape {
        name: name.map(str::to_owned),
        points: vec![vec![0.0, y], vec![1.0, y], vec![2.0, 0.5 * y]],
        grid: None,
    };
    let path = dir.path().join("names.csv");
    for names in [
        [Some("a"), Some("a"), Some("b")],
        [None, Some("0"), Some("b")],
        [Some("#a"), Some("b"), Some("c")],
        [Some(" a"), Some("b"), Some("c")],
        [Some(""), Some("b"), Some("c")],
    ] {
        let pop = Population::Points(
            names
                .iter()
                .enumerate()
                .map(|(i, n)| shape(*n, i as f64))
                .collect(),
        );
        // Either refused, or read back as the same shapes.
        match write(&pop, &path) {
            Err(e) => {
                let message = e.to_string();
                assert!(message.contains("names.csv"), "{message}");
                assert!(!message.contains("--"), "{message}");
            }
            Ok(()) => {
                let back = read(&path).unwrap();
                assert_eq!(back.len(), pop.len(), "{names:?}");
                assert_eq!(max_difference(&back, &pop), 0.0, "{names:?}");
            }
        }
    }
    // Unnamed shapes are written under their index, and names with spaces inside are fine.
    let pop = Population::Points(vec![shape(None, 1.0), shape(Some("left hand, 2"), 2.0)]);
    write(&pop, &path).unwrap();
    let back = read(&path).unwrap();
    assert_eq!(back.name(0), Some("0"));
    assert_eq!(back.name(1), Some("left hand, 2"));
    assert_eq!(max_difference(&back, &pop), 0.0);
}

#[test]
fn methods_that_do_not_apply_are_refused_without_naming_a_flag() {
    let pop = splinessm::example("line-bump", None).unwrap();
    let ii_analytic = CovarianceOptions {
        formulation: Formulation::II,
        method: Some(Method::Analytic),
        ..Default::default()
    };
    for err in [
        covariance(&pop, &ii_analytic).unwrap_err(),
        ShapeModel::fit(
            &pop,
            &ModelOptions {
                covariance: ii_analytic,
                ..Default::default()
            },
        )
        .unwrap_err(),
    ] {
        let message = err.to_string();
        assert!(message.contains("closed form"), "{message}");
        assert!(!message.contains("--"), "{message}");
    }
    // Reparameterized surfaces have no closed form for formulation I either.
    let surfaces = splinessm::example("plane-bump", Some(3)).unwrap();
    let options = OptimizeOptions {
        landmarks: 6,
        reparam_coefficients: 4,
        max_iterations: 2,
        ..Default::default()
    };
    let optimized = optimize(&surfaces, &options, &mut |_| {})
        .unwrap()
        .population;
    for method in [None, Some(Method::Analytic)] {
        let opts = CovarianceOptions {
            method,
            ..Default::default()
        };
        let message = covariance(&optimized, &opts).unwrap_err().to_string();
        assert!(message.contains("closed form"), "{message}");
        assert!(!message.contains("--"), "{message}");
    }
    let gauss = CovarianceOptions {
        method: Some(Method::Gauss),
        ..Default::default()
    };
    assert_eq!(covariance(&optimized, &gauss).unwrap().n_shapes(), 3);
}

#[test]
fn example_counts_out_of_range_are_errors() {
    for name in ["line-bump", "plane-bump", "quarter-circles"] {
        for n in [0, usize::MAX] {
            let err = splinessm::example(name, Some(n)).unwrap_err();
            assert!(!err.to_string().contains("--"), "{name} {n}: {err}");
        }
    }
    assert!(splinessm::example("no-such-example", None).is_err());
}

#[test]
fn evaluate_names_the_weighting_it_used() {
    let curves = splinessm::example("line-bump", None).unwrap();
    let grids = sample(
        &splinessm::example("plane-bump", Some(3)).unwrap(),
        Scheme::Midpoint,
        4,
    )
    .unwrap();
    let options = |weighting| EvaluateOptions {
        weighting,
        ..Default::default()
    };
    use splinessm::Weighting::{ArcLength, Uniform};
    let e = evaluate(&curves, &options(ArcLength)).unwrap();
    assert_eq!((e.weights.as_str(), e.grid), ("arclength", None));
    let e = evaluate(&grids, &options(ArcLength)).unwrap();
    assert_eq!((e.weights.as_str(), e.grid), ("area", Some([4, 4])));
    assert_eq!(
        evaluate(&grids, &options(Uniform)).unwrap().weights,
        "uniform"
    );
    // A landmark count for a points population is refused.
    let counted = EvaluateOptions {
        landmarks: Some(8),
        ..Default::default()
    };
    assert!(matches!(evaluate(&grids, &counted), Err(Error::Invalid(_))));
}

#[test]
fn a_point_count_for_the_closed_form_is_refused_not_ignored() {
    let pop = splinessm::example("line-bump", None).unwrap();
    for method in [None, Some(Method::Analytic)] {
        let opts = CovarianceOptions {
            method,
            points: Some(5),
            ..Default::default()
        };
        let err = covariance(&pop, &opts).unwrap_err();
        assert!(matches!(err, Error::Invalid(_)), "{err:?}");
        assert!(!err.to_string().contains("--"), "{err}");
    }
    // With Gauss the count is used and recorded.
    let gauss = CovarianceOptions {
        method: Some(Method::Gauss),
        points: Some(5),
        ..Default::default()
    };
    let model = ShapeModel::fit(
        &pop,
        &ModelOptions {
            covariance: gauss,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(
        (model.provenance.method.as_str(), model.provenance.points),
        ("gauss", Some(5))
    );
}
