//! The error-controlled Gauss rule against independent references: a population whose mean
//! nearly stops, composite Gauss on many sub-pieces written here from the curves' own
//! evaluation, and the property that the estimate bounds the true error.

mod common;

use common::{random_curve, random_reparam, Rng};
use proptest::prelude::*;
use splinessm_covariance::rule::{gauss_on_breaks, gauss_pieces};
use splinessm_covariance::{
    curve_covariance, CovarianceOptions, CurvePopulation, Formulation, Method, Par,
    DEFAULT_TOLERANCE,
};
use splinessm_geometry::quadrature::gauss_legendre_on;
use splinessm_geometry::{BSplineCurve, CurveReparam, KnotVector};

/// Bezier control points of the cubic `a0 + a1 u + a2 u^2 + a3 u^3` on `[0, 1]`.
fn bezier_of(a: [f64; 4]) -> [f64; 4] {
    [
        a[0],
        a[0] + a[1] / 3.0,
        a[0] + 2.0 * a[1] / 3.0 + a[2] / 3.0,
        a[0] + a[1] + a[2] + a[3],
    ]
}

/// Cubic Bezier curves whose mean is `x = (u - 1/2)^3 + eps u`, `y = 0.3 (u - 1/2)^2`, so
/// that `|J|` of the mean is `eps` at `u = 1/2` and larger elsewhere; the shapes are the mean
/// plus seeded cubic displacements that sum to zero, refined at `refine` (the same curves on
/// more spans).
fn near_stop(eps: f64, shapes: usize, seed: u64, refine: &[f64]) -> Vec<BSplineCurve> {
    let x = bezier_of([-0.125, 0.75 + eps, -1.5, 1.0]);
    let y = bezier_of([0.075, -0.3, 0.3, 0.0]);
    let mut rng = Rng(seed);
    let mut offsets: Vec<Vec<[f64; 2]>> = (0..shapes)
        .map(|_| {
            (0..4)
                .map(|_| [0.1 * (rng.uniform() - 0.5), 0.1 * (rng.uniform() - 0.5)])
                .collect()
        })
        .collect();
    for k in 0..4 {
        for c in 0..2 {
            let mean: f64 = offsets.iter().map(|o| o[k][c]).sum::<f64>() / shapes as f64;
            offsets.iter_mut().for_each(|o| o[k][c] -= mean);
        }
    }
    let knots = KnotVector::try_new(3, vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0]).unwrap();
    offsets
        .iter()
        .map(|o| {
            let pts: Vec<Vec<f64>> = (0..4)
                .map(|k| vec![x[k] + o[k][0], y[k] + o[k][1]])
                .collect();
            let c = BSplineCurve::try_new(knots.clone(), &pts).unwrap();
            if refine.is_empty() {
                c
            } else {
                c.refine(refine).unwrap()
            }
        })
        .collect()
}

/// The covariance (eq. 10 or 12, matrix) by composite Gauss: `points` Gauss-Legendre points
/// on each of `pieces` equal sub-pieces of every span between `breaks`, from the curves'
/// own evaluation (`S_i(R_i(u))`, its derivative by the chain rule).
fn reference(
    curves: &[BSplineCurve],
    reparams: &[Option<CurveReparam>],
    breaks: &[f64],
    formulation: Formulation,
    pieces: usize,
    points: usize,
) -> Vec<Vec<f64>> {
    let ns = curves.len();
    let dim = curves[0].dim();
    let mut c = vec![vec![0.0; ns]; ns];
    let mut total = 0.0;
    for w in breaks.windows(2) {
        let h = (w[1] - w[0]) / pieces as f64;
        for k in 0..pieces {
            let (a, b) = (w[0] + k as f64 * h, w[0] + (k + 1) as f64 * h);
            let rule = gauss_legendre_on(points, a, b).unwrap();
            for (&u, &wt) in rule.nodes.iter().zip(&rule.weights) {
                let mut x = vec![vec![0.0; dim]; ns];
                let mut tangent = vec![0.0; dim];
                for i in 0..ns {
                    let (r, rp) = match &reparams.get(i).cloned().flatten() {
                        Some(r) => r.eval_with_derivative(u),
                        None => (u, 1.0),
                    };
                    let d = curves[i].derivatives(r, 1);
                    x[i].copy_from_slice(&d[0]);
                    for q in 0..dim {
                        tangent[q] += d[1][q] * rp / ns as f64;
                    }
                }
                let omega = match formulation {
                    Formulation::I => wt,
                    Formulation::II => wt * tangent.iter().map(|t| t * t).sum::<f64>().sqrt(),
                };
                total += omega;
                let mean: Vec<f64> = (0..dim)
                    .map(|q| x.iter().map(|p| p[q]).sum::<f64>() / ns as f64)
                    .collect();
                for i in 0..ns {
                    for j in 0..ns {
                        let dot: f64 = (0..dim)
                            .map(|q| (x[i][q] - mean[q]) * (x[j][q] - mean[q]))
                            .sum();
                        c[i][j] += omega * dot;
                    }
                }
            }
        }
    }
    let norm = match formulation {
        Formulation::I => 1.0,
        Formulation::II => total,
    } * (ns - 1) as f64;
    c.iter()
        .map(|r| r.iter().map(|x| x / norm).collect())
        .collect()
}

/// `|A - B|_F / |B|_F`.
fn relative(a: &faer::Mat<f64>, b: &[Vec<f64>]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (i, row) in b.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            num += (a[(i, j)] - x).powi(2);
            den += x * x;
        }
    }
    (num / den).sqrt()
}

fn options(formulation: Formulation, points: Option<usize>, tolerance: f64) -> CovarianceOptions {
    CovarianceOptions {
        formulation,
        method: Some(Method::Gauss),
        points,
        tolerance,
        ..Default::default()
    }
}

#[test]
fn a_mean_that_nearly_stops_is_integrated_to_the_tolerance() {
    let eps = 1e-3;
    for refine in [vec![], vec![0.25, 0.45, 0.7]] {
        let curves = near_stop(eps, 6, 11, &refine);
        let pop = CurvePopulation::try_new(curves.clone(), vec![]).unwrap();
        // The mean nearly stops: |J| <= 1e-3 (at u = 1/2).
        let mean_j = (0..=2000)
            .map(|k| {
                let u = k as f64 / 2000.0;
                let t: Vec<f64> = (0..2)
                    .map(|q| {
                        curves
                            .iter()
                            .map(|c| c.derivatives(u, 1)[1][q])
                            .sum::<f64>()
                            / 6.0
                    })
                    .collect();
                t.iter().map(|x| x * x).sum::<f64>().sqrt()
            })
            .fold(f64::INFINITY, f64::min);
        assert!(mean_j <= 1e-3 * (1.0 + 1e-9), "min |J| {mean_j}");
        let mut breaks = vec![0.0];
        breaks.extend(&refine);
        breaks.push(1.0);
        // The reference, and its own convergence (4096 and 8192 pieces of 24 points).
        let fine = reference(&curves, &[], &breaks, Formulation::II, 4096, 24);
        let finer = reference(&curves, &[], &breaks, Formulation::II, 8192, 24);
        let m = faer::Mat::from_fn(6, 6, |i, j| finer[i][j]);
        assert!(
            relative(&m, &fine) < 1e-13,
            "reference {}",
            relative(&m, &fine)
        );

        let cov =
            curve_covariance(&pop, &options(Formulation::II, None, DEFAULT_TOLERANCE)).unwrap();
        let estimate = cov
            .quadrature
            .expect("the error-controlled rule is the default");
        let error = relative(&cov.matrix(Par::Seq), &fine);
        assert!(estimate.met(), "{estimate:?}");
        assert!(error <= DEFAULT_TOLERANCE, "error {error:e}, {estimate:?}");
        assert!(
            error <= estimate.relative_error.max(1e-13),
            "error {error:e}, {estimate:?}"
        );
        // The fixed count the rule replaces misses by far more than the tolerance.
        let fixed = curve_covariance(&pop, &options(Formulation::II, Some(12), 1e-10)).unwrap();
        let fixed_error = relative(&fixed.matrix(Par::Seq), &fine);
        assert!(
            fixed_error > 1e3 * DEFAULT_TOLERANCE,
            "fixed {fixed_error:e}"
        );
        // Formulation I is exact with the counts of Table 2 and stays so.
        let i = curve_covariance(&pop, &options(Formulation::I, None, 1e-10)).unwrap();
        assert!(i.quadrature.is_none());
        let exact = reference(&curves, &[], &breaks, Formulation::I, 1, 4);
        assert!(relative(&i.matrix(Par::Seq), &exact) < 1e-13);
    }
}

#[test]
fn tighter_tolerances_give_smaller_errors_and_a_missed_one_is_reported() {
    let curves = near_stop(1e-3, 5, 3, &[]);
    let pop = CurvePopulation::try_new(curves.clone(), vec![]).unwrap();
    let fine = reference(&curves, &[], &[0.0, 1.0], Formulation::II, 4096, 24);
    let mut last = 0;
    for tol in [1e-4, 1e-7, 1e-10, 1e-12] {
        let cov = curve_covariance(&pop, &options(Formulation::II, None, tol)).unwrap();
        let e = cov.quadrature.unwrap();
        let error = relative(&cov.matrix(Par::Seq), &fine);
        assert!(e.met() && e.relative_error <= tol, "{tol:e}: {e:?}");
        assert!(
            error <= e.relative_error.max(1e-13),
            "{tol:e}: error {error:e} {e:?}"
        );
        // Tighter tolerances take at least as many pieces.
        assert!(e.pieces >= last, "{tol:e}: {e:?}");
        last = e.pieces;
    }
    // Rounding: 1e-17 cannot be met; the rule says so instead of looping.
    let cov = curve_covariance(&pop, &options(Formulation::II, None, 1e-17)).unwrap();
    let e = cov.quadrature.unwrap();
    assert!(
        !e.met() && e.warning().unwrap().contains("not met"),
        "{e:?}"
    );
    assert!(relative(&cov.matrix(Par::Seq), &fine) < 1e-12);
}

#[test]
fn reparameterized_curves_take_the_rule_on_inverse_mapped_spans() {
    let mut rng = Rng(5);
    let curves: Vec<BSplineCurve> = (0..4).map(|_| random_curve(&mut rng, 3, 7, 2)).collect();
    let reparams: Vec<Option<CurveReparam>> = (0..4)
        .map(|i| (i > 0).then(|| random_reparam(&mut rng, 2, 5)))
        .collect();
    let pop = CurvePopulation::try_new(curves.clone(), reparams.clone()).unwrap();
    let breaks = splinessm_covariance::curve_breaks(&pop);
    let fine = reference(&curves, &reparams, &breaks, Formulation::II, 256, 24);
    let cov = curve_covariance(&pop, &options(Formulation::II, None, 1e-10)).unwrap();
    let e = cov.quadrature.unwrap();
    let error = relative(&cov.matrix(Par::Seq), &fine);
    assert!(
        e.met() && error <= 1e-10 && error <= e.relative_error.max(1e-13),
        "{error:e} {e:?}"
    );
}

#[test]
fn formulation_i_beyond_64_points_is_error_controlled() {
    // p d = 64 (degree 8 under reparameterizations of degree 8): Table 2 asks 65 points.
    let mut rng = Rng(9);
    let curves: Vec<BSplineCurve> = (0..3).map(|_| random_curve(&mut rng, 8, 10, 2)).collect();
    let reparams: Vec<Option<CurveReparam>> = (0..3)
        .map(|_| Some(random_reparam(&mut rng, 8, 10)))
        .collect();
    let pop = CurvePopulation::try_new(curves.clone(), reparams.clone()).unwrap();
    let cov = curve_covariance(&pop, &options(Formulation::I, None, 1e-10)).unwrap();
    let e = cov
        .quadrature
        .expect("beyond Table 2's 64 points the rule is error-controlled");
    let breaks = splinessm_covariance::curve_breaks(&pop);
    let fine = reference(&curves, &reparams, &breaks, Formulation::I, 8, 64);
    let error = relative(&cov.matrix(Par::Seq), &fine);
    assert!(e.met() && error <= 1e-10, "{error:e} {e:?}");
    // A count above 64 is served as pieces of 64 points, no longer refused.
    let composite = curve_covariance(&pop, &options(Formulation::I, Some(65), 1e-10)).unwrap();
    assert!(relative(&composite.matrix(Par::Seq), &fine) < 1e-9);
}

#[test]
fn counts_above_64_are_composite_and_keep_exactness() {
    assert_eq!(gauss_pieces(64), (1, 64));
    assert_eq!(gauss_pieces(65), (2, 64));
    assert_eq!(gauss_pieces(130), (3, 64));
    let breaks = [0.0, 0.25, 1.0];
    for n in [64, 66, 100, 200] {
        let rule = gauss_on_breaks(&breaks, n).unwrap();
        let (pieces, m) = gauss_pieces(n);
        assert_eq!(rule.len(), 2 * pieces * m);
        assert!(rule.len() >= 2 * n && rule.nodes.windows(2).all(|w| w[0] < w[1]));
        // Exact for every degree up to 127 on [0, 1] (2 * 64 - 1).
        for k in [0, 1, 17, 63, 127] {
            let got = rule.integrate(|x| (k as f64 + 1.0) * x.powi(k));
            assert!((got - 1.0).abs() < 1e-13, "n = {n}, k = {k}: {got}");
        }
    }
    assert!(gauss_on_breaks(&breaks, 0).is_err());
    assert!(gauss_on_breaks(&breaks, splinessm_covariance::rule::MAX_GAUSS_COUNT + 1).is_err());
}

#[test]
fn a_tolerance_outside_zero_one_is_refused() {
    let curves = near_stop(1e-2, 3, 1, &[]);
    let pop = CurvePopulation::try_new(curves, vec![]).unwrap();
    for t in [0.0, 1.0, -1.0, f64::NAN] {
        let err = curve_covariance(&pop, &options(Formulation::II, None, t)).unwrap_err();
        assert!(err.to_string().contains("tolerance"), "{err}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// On random populations (degrees 1 to 4, 3 to 6 shapes, with or without
    /// reparameterizations) and tolerances from 1e-3 to 1e-11, the estimate bounds the
    /// true error of formulation II against composite Gauss on the same spans.
    #[test]
    fn the_estimate_bounds_the_true_error(
        seed in 0u64..1_000_000,
        p in 1usize..=4,
        shapes in 3usize..=6,
        reparameterized in any::<bool>(),
        exponent in 3i32..=11,
    ) {
        let mut rng = Rng(seed);
        let n = p + 1 + rng.range(0, 4);
        let curves: Vec<BSplineCurve> = (0..shapes).map(|_| random_curve(&mut rng, p, n, 2)).collect();
        let reparams: Vec<Option<CurveReparam>> = (0..shapes)
            .map(|_| reparameterized.then(|| random_reparam(&mut rng, 2, 4)))
            .collect();
        let pop = CurvePopulation::try_new(curves.clone(), reparams.clone()).unwrap();
        let tol = 10f64.powi(-exponent);
        let cov = curve_covariance(&pop, &options(Formulation::II, None, tol)).unwrap();
        let e = cov.quadrature.unwrap();
        let breaks = splinessm_covariance::curve_breaks(&pop);
        let fine = reference(&curves, &reparams, &breaks, Formulation::II, 64, 32);
        let error = relative(&cov.matrix(Par::Seq), &fine);
        prop_assert!(e.met(), "{:?}", e);
        // Below 1e-12 the two sides differ by rounding (the reference sums some thousand
        // points per span), which no estimate of the quadrature's error can bound.
        prop_assert!(error <= e.relative_error.max(1e-12), "error {:e} above the estimate {:?}", error, e);
    }
}
