//! Models, alignment and warm starts of reparameterized populations through the exact
//! composition `S_i(R_i(u))` (eq. 38-41): the model's eigenvalues are those of the
//! reparameterized population by other roads (exact Gauss quadrature of `S_i(R_i(u))`,
//! dense landmarks), its mean and shapes are `S_i(R_i(u))` pointwise.

use splinessm::layers::geometry::{BSplineSurface, CurveReparam, KnotVector, SurfaceReparam};
use splinessm::{
    align, covariance, optimize, sample, AlignOptions, CovarianceOptions, CurveShape, Formulation,
    Method, ModelOptions, OptimizeOptions, Par, Population, Reference, Scheme, ShapeModel,
    SurfaceShape, Termination,
};

/// A strictly increasing reparameterization of degree `d` with `n` coefficients on uniform
/// knots, its increments drawn from a fixed sequence (`seed`).
fn reparam(seed: usize, d: usize, n: usize) -> CurveReparam {
    let inc: Vec<f64> = (0..n - 1)
        .map(|k| 0.3 + ((seed * 7 + k * 3 + 1) as f64 * 0.618_033_988_749_895).fract())
        .collect();
    let total: f64 = inc.iter().sum();
    let mut b = vec![0.0];
    let mut acc = 0.0;
    for x in &inc[..n - 2] {
        acc += x / total;
        b.push(acc);
    }
    b.push(1.0);
    CurveReparam::try_new(KnotVector::uniform(d, n).unwrap(), b).unwrap()
}

/// Line-bump (Fig. 9) with every shape but the first reparameterized (degree 2, 6
/// coefficients): shapes of degree `p d = 4` after composition.
fn reparameterized_line_bump() -> Population {
    let Population::Curves(shapes) = splinessm::example("line-bump", None).unwrap() else {
        unreachable!()
    };
    Population::Curves(
        shapes
            .into_iter()
            .enumerate()
            .map(|(i, s)| CurveShape::new(s.name, s.curve, (i > 0).then(|| reparam(i, 2, 6))))
            .collect::<Result<_, _>>()
            .unwrap(),
    )
}

fn eigenvalues(
    pop: &Population,
    formulation: Formulation,
    method: Method,
    points: Option<usize>,
) -> Vec<f64> {
    let options = CovarianceOptions {
        formulation,
        method: Some(method),
        points,
        ..Default::default()
    };
    covariance(pop, &options)
        .unwrap()
        .spectrum(Par::Seq)
        .unwrap()
        .eigenvalues
}

fn model(pop: &Population, formulation: Formulation, method: Method) -> ShapeModel {
    let options = ModelOptions {
        covariance: CovarianceOptions {
            formulation,
            method: Some(method),
            ..Default::default()
        },
        ..Default::default()
    };
    ShapeModel::fit(pop, &options).unwrap()
}

fn assert_relative(got: &[f64], want: &[f64], tol: f64, what: &str) {
    let top = want[0];
    for (m, (a, b)) in got.iter().zip(want).enumerate() {
        assert!(
            (a - b).abs() <= tol * top,
            "{what}: eigenvalue {m}: {a} vs {b} (relative to the largest {top})"
        );
    }
}

/// Formulation I, analytic, of the composed shapes equals exact Gauss quadrature of the
/// reparameterized shapes `S_i(R_i(u))` (the rule on the union of the breakpoints of eq. 45,
/// `p d + 1` points per span integrate the degree-`2 p d` products exactly) to rounding, and
/// dense landmarks (mid-point, Richardson-extrapolated from 4000 and 8000) to 1e-8.
#[test]
fn the_model_of_reparameterized_curves_has_the_eigenvalues_of_their_landmarks() {
    let pop = reparameterized_line_bump();
    let m = model(&pop, Formulation::I, Method::Analytic);
    assert_eq!(m.provenance.method, "analytic");
    let gauss = eigenvalues(&pop, Formulation::I, Method::Gauss, Some(5));
    assert_relative(&m.eigenvalues, &gauss, 1e-11, "analytic vs Gauss");
    // Dense landmarks of the shapes through their reparameterizations, discrete form 7a.
    let dense = |n: usize| {
        let points = sample(&pop, Scheme::Midpoint, n).unwrap();
        let options = CovarianceOptions::default();
        covariance(&points, &options)
            .unwrap()
            .spectrum(Par::Seq)
            .unwrap()
            .eigenvalues
    };
    let (coarse, fine) = (dense(4000), dense(8000));
    let extrapolated: Vec<f64> = coarse
        .iter()
        .zip(&fine)
        .map(|(c, f)| f + (f - c) / 3.0)
        .collect();
    assert_relative(
        &m.eigenvalues,
        &extrapolated,
        1e-8,
        "analytic vs dense landmarks",
    );
    // A negative control: the shapes without their reparameterizations differ.
    let plain = model(
        &splinessm::example("line-bump", None).unwrap(),
        Formulation::I,
        Method::Analytic,
    );
    assert!((plain.eigenvalues[0] - m.eigenvalues[0]).abs() > 1e-6 * m.eigenvalues[0]);
    // Formulation II by Gauss: the composed shapes and the reparameterized ones share the
    // rule (the same breakpoints, the same default count), so the numbers agree to rounding.
    let ii = model(&pop, Formulation::II, Method::Gauss);
    let ii_reparam = eigenvalues(&pop, Formulation::II, Method::Gauss, None);
    assert_relative(
        &ii.eigenvalues,
        &ii_reparam,
        1e-10,
        "II of composed vs reparameterized",
    );
}

/// The model's mean is the mean of `S_i(R_i(u))`, and the scores of shape `i` give back
/// `S_i(R_i(u))`, pointwise to 1e-12 of the size.
#[test]
fn the_model_of_reparameterized_curves_reproduces_the_shapes_pointwise() {
    let pop = reparameterized_line_bump();
    let Population::Curves(shapes) = &pop else {
        unreachable!()
    };
    let m = model(&pop, Formulation::I, Method::Analytic);
    let Population::Curves(mean) = m.mean().unwrap() else {
        unreachable!()
    };
    let at = |s: &CurveShape, u: f64| s.curve.point(s.reparam.as_ref().map_or(u, |r| r.eval(u)));
    let scale = 100.0;
    for k in 0..=50 {
        let u = (k as f64 * 0.618_033_988_749_895).fract();
        let want: Vec<f64> = (0..2)
            .map(|c| shapes.iter().map(|s| at(s, u)[c]).sum::<f64>() / shapes.len() as f64)
            .collect();
        let got = mean[0].curve.point(u);
        for c in 0..2 {
            assert!(
                (got[c] - want[c]).abs() <= 1e-12 * scale,
                "mean at {u}: {got:?} vs {want:?}"
            );
        }
        for (i, s) in shapes.iter().enumerate() {
            let Population::Curves(again) = m.synthesize(&m.scores[i], "again").unwrap() else {
                unreachable!()
            };
            let (got, want) = (again[0].curve.point(u), at(s, u));
            for c in 0..2 {
                assert!(
                    (got[c] - want[c]).abs() <= 1e-10 * scale,
                    "shape {i} at {u}: {got:?} vs {want:?}"
                );
            }
        }
    }
}

/// Three one-patch surfaces (bidegree 2) under bent reparameterizations (bidegree 1): the
/// composed surfaces have bidegree (4, 4); formulation I analytic of them equals Gauss
/// quadrature of `S_i(R_i(u, v))` (9 points per span, exact for the degree-8 products).
#[test]
fn the_model_of_reparameterized_surfaces_has_the_eigenvalues_of_their_quadrature() {
    let knots = KnotVector::uniform(2, 3).unwrap();
    let shapes: Vec<SurfaceShape> = (0..3)
        .map(|i| {
            let c: Vec<f64> = (0..27)
                .map(|k| {
                    let (a, b, x) = (k / 9, (k / 3) % 3, k % 3);
                    let base = [a as f64, b as f64, 0.0][x];
                    base + 0.3 * (((i * 31 + k * 7) as f64) * 0.618_033_988_749_895).fract()
                })
                .collect();
            let s = BSplineSurface::from_flat(knots.clone(), knots.clone(), 3, 3, 3, c).unwrap();
            let r = (i > 0).then(|| {
                let id = SurfaceReparam::identity((1, 1), (4, 4)).unwrap();
                let mut c = id.coefficients();
                c[1][1] = [1.0 / 3.0 + 0.05 * i as f64, 1.0 / 3.0 - 0.04];
                c[2][1] = [2.0 / 3.0 - 0.03, 1.0 / 3.0 + 0.06 * i as f64];
                SurfaceReparam::try_new(id.knots_u().clone(), id.knots_v().clone(), &c).unwrap()
            });
            SurfaceShape::new(Some(format!("s{i}")), s, r).unwrap()
        })
        .collect();
    let pop = Population::Surfaces(shapes);
    let m = model(&pop, Formulation::I, Method::Analytic);
    let gauss = eigenvalues(&pop, Formulation::I, Method::Gauss, Some(9));
    assert_relative(&m.eigenvalues, &gauss, 1e-11, "surfaces: analytic vs Gauss");
    // Aligned through the composition: the motions move S_i, the R_i stay.
    let aligned = align(&pop, &AlignOptions::default()).unwrap();
    let Population::Surfaces(a) = &aligned else {
        unreachable!()
    };
    assert!(a[1].reparam.is_some());
}

/// Reparameterized curves are aligned through their composition: rotated and moved copies
/// of one reparameterized population align onto it, the reparameterizations kept.
#[test]
fn reparameterized_curves_align_through_their_composition() {
    let pop = reparameterized_line_bump();
    let Population::Curves(shapes) = &pop else {
        unreachable!()
    };
    let moved = Population::Curves(
        shapes
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let (c, sn) = ((0.3 * i as f64).cos(), (0.3 * i as f64).sin());
                let pts: Vec<Vec<f64>> = s
                    .curve
                    .control_points()
                    .iter()
                    .map(|p| {
                        vec![
                            c * p[0] - sn * p[1] + 5.0 * i as f64,
                            sn * p[0] + c * p[1] - 2.0,
                        ]
                    })
                    .collect();
                let curve = splinessm::layers::geometry::BSplineCurve::try_new(
                    s.curve.knots().clone(),
                    &pts,
                )
                .unwrap();
                CurveShape::new(s.name.clone(), curve, s.reparam.clone()).unwrap()
            })
            .collect(),
    );
    for reference in [Reference::Mean, Reference::First] {
        let options = AlignOptions {
            reference,
            ..AlignOptions::default()
        };
        let (a, b) = (
            align(&pop, &options).unwrap(),
            align(&moved, &options).unwrap(),
        );
        let (Population::Curves(a), Population::Curves(b)) = (&a, &b) else {
            unreachable!()
        };
        for (x, y) in a.iter().zip(b) {
            assert_eq!(x.reparam, y.reparam);
            for k in 0..=20 {
                let u = k as f64 / 20.0;
                let (p, q) = (x.curve.point(u), y.curve.point(u));
                assert!(
                    (p[0] - q[0]).abs() + (p[1] - q[1]).abs() < 1e-9,
                    "{reference:?}: {p:?} vs {q:?}"
                );
            }
        }
    }
}

/// A warm start continues exactly where the earlier run stopped: its initial description
/// length is the earlier final one, to rounding; a time limit of 0 stops before the first
/// iteration and says so; reparameterizations off the optimizer's knots are refused.
#[test]
fn a_warm_start_continues_exactly_and_a_time_limit_stops_cleanly() {
    let pop = splinessm::example("line-bump", None).unwrap();
    let options = OptimizeOptions {
        landmarks: 19,
        reparam_coefficients: 8,
        max_iterations: 6,
        ..Default::default()
    };
    let first = optimize(&pop, &options, &mut |_| {}).unwrap();
    let warm = OptimizeOptions {
        warm_start: true,
        max_seconds: Some(0.0),
        ..options.clone()
    };
    let again = optimize(&first.population, &warm, &mut |_| {}).unwrap();
    let (a, b) = (
        first.report.final_description_length,
        again.report.initial_description_length,
    );
    assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0), "{a} vs {b}");
    assert_eq!(again.report.iterations, 0);
    assert!(again.report.warm_start);
    assert_eq!(again.report.termination, Termination::TimeLimit.describe());
    let (Population::Curves(x), Population::Curves(y)) = (&first.population, &again.population)
    else {
        unreachable!()
    };
    for (s, t) in x.iter().zip(y) {
        let (r, q) = (s.reparam.as_ref().unwrap(), t.reparam.as_ref().unwrap());
        for (u, v) in r.coefficients().iter().zip(q.coefficients()) {
            assert!((u - v).abs() <= 1e-15, "{u} vs {v}");
        }
    }
    // Without the warm start the same file starts at the identity, higher up.
    let cold = optimize(
        &first.population,
        &OptimizeOptions {
            max_seconds: Some(0.0),
            ..options.clone()
        },
        &mut |_| {},
    )
    .unwrap();
    assert!(cold.report.initial_description_length > a);
    // Other knots: refused, naming the shape and the sizes.
    let other = OptimizeOptions {
        reparam_coefficients: 9,
        ..warm
    };
    let err = optimize(&first.population, &other, &mut |_| {})
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("shape 0") && err.contains("8 coefficients"),
        "{err}"
    );
}

/// Alignment interleaved with the optimization: rotated copies come back aligned, the
/// report records the rounds, and the output population is aligned under its final R_i.
#[test]
fn optimize_with_alignment_records_it_and_returns_aligned_shapes() {
    let Population::Curves(shapes) = splinessm::example("line-bump", None).unwrap() else {
        unreachable!()
    };
    let rotated = Population::Curves(
        shapes
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let (c, sn) = ((0.2 * i as f64).cos(), (0.2 * i as f64).sin());
                let pts: Vec<Vec<f64>> = s
                    .curve
                    .control_points()
                    .iter()
                    .map(|p| vec![c * p[0] - sn * p[1] + 3.0 * i as f64, sn * p[0] + c * p[1]])
                    .collect();
                let curve = splinessm::layers::geometry::BSplineCurve::try_new(
                    s.curve.knots().clone(),
                    &pts,
                )
                .unwrap();
                CurveShape::new(s.name.clone(), curve, None).unwrap()
            })
            .collect(),
    );
    let options = OptimizeOptions {
        landmarks: 19,
        reparam_coefficients: 8,
        max_iterations: 60,
        align: Some(AlignOptions::default()),
        ..Default::default()
    };
    let done = optimize(&rotated, &options, &mut |_| {}).unwrap();
    let a = done.report.alignment.as_ref().unwrap();
    assert!(a.rounds >= 2 && a.motions[0] > 1e-3, "{a:?}");
    assert_eq!(a.motions.len(), a.rounds);
    assert_eq!(done.history.len(), done.report.iterations + 1);
    assert!(done
        .history
        .windows(2)
        .all(|w| w[1].iteration == w[0].iteration + 1));
    // The unrotated population optimized with alignment reaches the same description
    // length as the rotated one (alignment removes the rotation before the model).
    let plain = optimize(&Population::Curves(shapes), &options, &mut |_| {}).unwrap();
    let (x, y) = (
        done.report.initial_description_length,
        plain.report.initial_description_length,
    );
    assert!((x - y).abs() <= 1e-8 * x.abs().max(1.0), "{x} vs {y}");
    // Aligned under its final R_i: aligning the output again leaves it in place.
    let again = align(&done.population, &AlignOptions::default()).unwrap();
    let (Population::Curves(x), Population::Curves(y)) = (&done.population, &again) else {
        unreachable!()
    };
    for (s, t) in x.iter().zip(y) {
        for (a, b) in s.curve.control_flat().iter().zip(t.curve.control_flat()) {
            assert!((a - b).abs() <= 1e-9 * 100.0, "{a} vs {b}");
        }
    }
}
