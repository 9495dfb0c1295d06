//! Mergeable moments: the model from the moments of shards, merged, equals the model of
//! the whole population (eigenvalues, mean, modes up to sign) to 1e-12, for curves and
//! surfaces, formulations I and II, analytic, Gauss and mid-point.

mod common;

use common::*;
use splinessm_covariance::model::{curve_model, surface_model, ModelGeometry, ModelOptions};
use splinessm_covariance::*;
use splinessm_geometry::{BSplineCurve, BSplineSurface};

fn opts(formulation: Formulation, method: Method, points: Option<usize>) -> CovarianceOptions {
    CovarianceOptions {
        formulation,
        method: Some(method),
        points,
        par: Par::Seq,
        ..CovarianceOptions::default()
    }
}

/// Every option of the coefficient road.
fn all_options() -> Vec<CovarianceOptions> {
    vec![
        opts(Formulation::I, Method::Analytic, None),
        opts(Formulation::I, Method::Gauss, None),
        opts(Formulation::I, Method::Midpoint, Some(37)),
        opts(Formulation::II, Method::Gauss, None),
        opts(Formulation::II, Method::Midpoint, Some(41)),
    ]
}

/// Curves on one random basis with random control points around a ramp.
fn curves_on_one_basis(rng: &mut Rng, ns: usize, p: usize, n: usize) -> Vec<BSplineCurve> {
    let knots = random_knots(rng, p, n);
    (0..ns)
        .map(|_| {
            let pts: Vec<Vec<f64>> = (0..n)
                .map(|i| vec![i as f64 * 0.5 + 0.3 * rng.uniform(), rng.uniform() - 0.5])
                .collect();
            BSplineCurve::try_new(knots.clone(), &pts).unwrap()
        })
        .collect()
}

fn surfaces_on_one_basis(rng: &mut Rng, ns: usize) -> Vec<BSplineSurface> {
    let first = random_surface(rng, 2, 3, 4, 5);
    (0..ns)
        .map(|_| {
            let net: Vec<Vec<Vec<f64>>> = (0..4)
                .map(|a| {
                    (0..5)
                        .map(|b| {
                            vec![
                                a as f64 * 0.4 + 0.2 * rng.uniform(),
                                b as f64 * 0.3 + 0.2 * rng.uniform(),
                                rng.uniform(),
                            ]
                        })
                        .collect()
                })
                .collect();
            BSplineSurface::try_new(first.knots_u().clone(), first.knots_v().clone(), &net).unwrap()
        })
        .collect()
}

/// The shards' moments, merged left to right.
fn merged<T>(shapes: &[T], cuts: &[usize], of: impl Fn(&[T]) -> Moments) -> Moments {
    let mut bounds = vec![0];
    bounds.extend_from_slice(cuts);
    bounds.push(shapes.len());
    let mut total: Option<Moments> = None;
    for w in bounds.windows(2) {
        let m = of(&shapes[w[0]..w[1]]);
        match &mut total {
            None => total = Some(m),
            Some(t) => t.merge(&m).unwrap(),
        }
    }
    total.unwrap()
}

/// Largest absolute entry.
fn size(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |a, v| a.max(v.abs()))
}

/// Eigenvalues, mean and modes (up to sign) of the two models agree to `tol` relative.
fn assert_same(whole: &model::ShapeModel, from: &MomentModel, tol: f64, what: &str) {
    let top = whole.eigenvalues[0];
    assert_eq!(whole.eigenvalues.len(), from.eigenvalues.len(), "{what}");
    for (a, b) in whole.eigenvalues.iter().zip(&from.eigenvalues) {
        assert!((a - b).abs() <= tol * top, "{what}: eigenvalue {a} vs {b}");
    }
    let (ma, modes_a) = whole.geometry.flats();
    let (mb, modes_b) = from.geometry.flats();
    let scale = size(ma);
    for (a, b) in ma.iter().zip(mb) {
        assert!((a - b).abs() <= tol * scale, "{what}: mean {a} vs {b}");
    }
    assert_eq!(modes_a.len(), modes_b.len(), "{what}: modes");
    assert!(!modes_a.is_empty());
    let lambda = &whole.eigenvalues;
    for (m, (a, b)) in modes_a.iter().zip(&modes_b).enumerate() {
        let dot: f64 = a.iter().zip(b.iter()).map(|(x, y)| x * y).sum();
        let sign = dot.signum();
        let s = size(a);
        // A mode is determined to rounding over its eigenvalue's gap (Davis-Kahan): a
        // perturbation of relative size tol moves it by about tol lambda_1 / gap.
        let gap = [m.checked_sub(1), Some(m + 1)]
            .into_iter()
            .flatten()
            .filter_map(|k| lambda.get(k))
            .map(|l| (l - lambda[m]).abs())
            .fold(f64::INFINITY, f64::min);
        let mode_tol = tol * (top / gap).max(1.0);
        for (x, y) in a.iter().zip(b.iter()) {
            assert!(
                (x - sign * y).abs() <= mode_tol * s,
                "{what}: mode {m}: {x} vs {}",
                sign * y
            );
        }
    }
    let total: f64 = from.explained_variance.iter().sum();
    assert!((total - 1.0).abs() < 1e-12);
}

#[test]
fn sharded_curves_give_the_model_of_the_whole_population() {
    let mut rng = Rng(41);
    // 60 shapes of 7 control points in 2-D (14 coefficients): more shapes than coefficients.
    let curves = curves_on_one_basis(&mut rng, 60, 3, 7);
    for options in all_options() {
        let pop = CurvePopulation::try_new(curves.clone(), vec![]).unwrap();
        let model_options = ModelOptions {
            covariance: options,
            ..Default::default()
        };
        let whole = curve_model(&pop, &model_options).unwrap();
        let shards = merged(&curves, &[1, 9, 30, 31], |s| {
            Moments::of_curves(s, Par::Seq).unwrap()
        });
        assert_eq!(shards.count(), 60);
        let from = shards.model(&options, None).unwrap();
        assert_same(&whole, &from, 1e-12, &format!("{options:?}"));
        assert_eq!(from.points, whole.covariance.points);
    }
}

#[test]
fn fewer_shapes_than_coefficients_keep_ns_eigenvalues() {
    let mut rng = Rng(5);
    let curves = curves_on_one_basis(&mut rng, 6, 2, 9);
    let options = opts(Formulation::II, Method::Gauss, None);
    let pop = CurvePopulation::try_new(curves.clone(), vec![]).unwrap();
    let whole = curve_model(
        &pop,
        &ModelOptions {
            covariance: options,
            ..Default::default()
        },
    )
    .unwrap();
    let from = merged(&curves, &[2, 3], |s| {
        Moments::of_curves(s, Par::Seq).unwrap()
    })
    .model(&options, Some(3))
    .unwrap();
    assert_eq!(from.eigenvalues.len(), 6);
    assert_eq!(from.geometry.flats().1.len(), 3);
    let whole_three = curve_model(
        &pop,
        &ModelOptions {
            covariance: options,
            max_modes: Some(3),
            ..Default::default()
        },
    )
    .unwrap();
    assert_same(&whole_three, &from, 1e-12, "6 shapes, 3 modes");
    assert_eq!(whole.eigenvalues.len(), 6);
}

#[test]
fn sharded_surfaces_give_the_model_of_the_whole_population() {
    let mut rng = Rng(17);
    // 70 surfaces of 4 x 5 control points in 3-D (60 coefficients).
    let surfaces = surfaces_on_one_basis(&mut rng, 70);
    for options in all_options() {
        let pop = SurfacePopulation::try_new(surfaces.clone(), vec![]).unwrap();
        let model_options = ModelOptions {
            covariance: options,
            ..Default::default()
        };
        let whole = surface_model(&pop, &model_options).unwrap();
        let shards = merged(&surfaces, &[20, 21, 50], |s| {
            Moments::of_surfaces(s, Par::Seq).unwrap()
        });
        let from = shards.model(&options, None).unwrap();
        assert_same(&whole, &from, 1e-12, &format!("surfaces {options:?}"));
        assert!(matches!(from.geometry, ModelGeometry::Surfaces { .. }));
    }
}

#[test]
fn mixed_bases_are_brought_to_one_and_the_merge_order_does_not_matter() {
    let mut rng = Rng(3);
    let curves: Vec<BSplineCurve> = (0..30)
        .map(|i| random_curve(&mut rng, 2 + i % 2, 6 + i % 3, 2))
        .collect();
    let options = CovarianceOptions::default();
    let pop = CurvePopulation::try_new(curves.clone(), vec![]).unwrap();
    let whole = curve_model(&pop, &Default::default()).unwrap();
    let from = Moments::of_curves(&curves, Par::Seq)
        .unwrap()
        .model(&options, None)
        .unwrap();
    assert_same(&whole, &from, 1e-12, "mixed knots and degrees");
    // On one basis, a + b and b + a agree to rounding.
    let one = curves_on_one_basis(&mut rng, 40, 3, 6);
    let a = Moments::of_curves(&one[..13], Par::Seq).unwrap();
    let b = Moments::of_curves(&one[13..], Par::Seq).unwrap();
    let (mut ab, mut ba) = (a.clone(), b.clone());
    ab.merge(&b).unwrap();
    ba.merge(&a).unwrap();
    let all = Moments::of_curves(&one, Par::Seq).unwrap();
    let s = size(all.mean());
    for ((x, y), z) in ab.mean().iter().zip(ba.mean()).zip(all.mean()) {
        assert!((x - y).abs() <= 1e-14 * s && (x - z).abs() <= 1e-14 * s);
    }
    let top = all.scatter()[(0, 0)].abs().max(1.0);
    for j in 0..all.scatter().ncols() {
        for i in 0..all.scatter().nrows() {
            assert!((ab.scatter()[(i, j)] - all.scatter()[(i, j)]).abs() <= 1e-12 * top);
        }
    }
}

#[test]
fn moments_on_different_bases_or_too_few_shapes_are_refused() {
    let mut rng = Rng(9);
    let a = Moments::of_curves(&curves_on_one_basis(&mut rng, 3, 2, 5), Par::Seq).unwrap();
    let b = Moments::of_curves(&curves_on_one_basis(&mut rng, 3, 3, 6), Par::Seq).unwrap();
    let err = a.clone().merge(&b).unwrap_err().to_string();
    assert!(err.contains("different bases"), "{err}");
    let one = Moments::of_curves(&curves_on_one_basis(&mut rng, 1, 2, 5), Par::Seq).unwrap();
    assert_eq!(
        one.model(&CovarianceOptions::default(), None).unwrap_err(),
        CovarianceError::TooFewShapes(1)
    );
    let analytic_ii = opts(Formulation::II, Method::Analytic, None);
    assert!(matches!(
        a.model(&analytic_ii, None),
        Err(CovarianceError::Unsupported(_))
    ));
    let bad = Moments::from_parts(
        a.basis().clone(),
        2,
        3,
        vec![0.0; 3],
        faer::Mat::zeros(10, 10),
        1.0,
    );
    assert!(bad
        .unwrap_err()
        .to_string()
        .contains("the mean has 3 numbers"));
}
