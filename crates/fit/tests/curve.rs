//! Curve fits: a B-spline sampled in its own space is recovered (to 1e-10), the residual of
//! a fit is orthogonal to every basis function (the normal equations), end interpolation is
//! exact, and the knot placements and parameterizations are the book's.

// Index loops follow the book's notation (A[j][i] = N_i(t_j)).
#![allow(clippy::needless_range_loop)]

mod common;

use common::{collocation, max_diff, Rng};
use splinessm_fit::{
    fit_curve, fit_curve_with, fit_knots, parameters, CurveFitOptions, KnotPlacement,
    Parameterization,
};
use splinessm_geometry::{BSplineCurve, KnotVector};

/// Recovery tolerance: 1e-10 on coordinates of order 1.
const RECOVER: f64 = 1e-10;

fn sample(curve: &BSplineCurve, t: &[f64]) -> Vec<Vec<f64>> {
    t.iter().map(|&u| curve.point(u)).collect()
}

#[test]
fn uniform_data_on_uniform_knots_recovers_the_curve() {
    let mut rng = Rng::new(1);
    for p in 1..=5 {
        for n_control in [p + 1, p + 2, p + 5, p + 12] {
            for dim in [2, 3] {
                let knots = KnotVector::uniform(p, n_control).unwrap();
                let curve = rng.curve(knots, dim);
                for n_points in [n_control, 2 * n_control + 1, 100] {
                    let t: Vec<f64> = (0..n_points)
                        .map(|j| j as f64 / (n_points - 1) as f64)
                        .collect();
                    let options = CurveFitOptions {
                        degree: p,
                        n_control,
                        parameterization: Parameterization::Uniform,
                        knots: KnotPlacement::Uniform,
                        interpolate_ends: false,
                    };
                    let fit = fit_curve(&sample(&curve, &t), &options).unwrap();
                    assert_eq!(fit.curve.knots(), curve.knots());
                    let err = max_diff(&fit.curve.control_points(), &curve.control_points());
                    assert!(err < RECOVER, "p {p} n {n_control} m {n_points}: {err:e}");
                    assert!(fit.residuals.max < RECOVER);
                }
            }
        }
    }
}

#[test]
fn given_parameters_and_knots_recover_the_curve() {
    let mut rng = Rng::new(2);
    for p in 1..=4 {
        for n_control in [p + 1, p + 4, p + 9] {
            for dim in [1, 2, 3] {
                let knots = rng.knots(p, n_control);
                let curve = rng.curve(knots.clone(), dim);
                // Enough random parameters that every span has data.
                let t = rng.parameters(40 * n_control);
                for ends in [false, true] {
                    let fit = fit_curve_with(&sample(&curve, &t), &t, &knots, ends).unwrap();
                    let err = max_diff(&fit.curve.control_points(), &curve.control_points());
                    assert!(err < RECOVER, "p {p} n {n_control} ends {ends}: {err:e}");
                }
            }
        }
    }
}

/// A line with its control points at the Greville abscissae is `S(u) = a + b u`: points
/// sampled at any `t_j` (from 0 to 1) have chord-length parameters `t_j`, so the chord fit
/// recovers the curve however unevenly the points lie.
#[test]
fn chord_length_recovers_a_uniformly_parameterized_line() {
    let mut rng = Rng::new(3);
    for p in 1..=4 {
        for n_control in [p + 1, p + 3, p + 8] {
            let knots = KnotVector::uniform(p, n_control).unwrap();
            let u = knots.knots();
            let (a, b) = (rng.point(3), rng.point(3));
            let control: Vec<Vec<f64>> = (0..n_control)
                .map(|i| {
                    let greville = u[i + 1..=i + p].iter().sum::<f64>() / p as f64;
                    a.iter().zip(&b).map(|(a, b)| a + b * greville).collect()
                })
                .collect();
            let line = BSplineCurve::try_new(knots, &control).unwrap();
            let t = rng.parameters(10 * n_control);
            let points = sample(&line, &t);
            let chord = parameters(&points, Parameterization::ChordLength).unwrap();
            assert!(max_diff(&[chord], std::slice::from_ref(&t)) < 1e-13);
            let options = CurveFitOptions {
                degree: p,
                n_control,
                ..CurveFitOptions::default()
            };
            let fit = fit_curve(&points, &options).unwrap();
            let err = max_diff(&fit.curve.control_points(), &control);
            assert!(err < RECOVER, "p {p} n {n_control}: {err:e}");
        }
    }
}

#[test]
fn averaged_knots_of_the_data_recover_a_curve_on_them() {
    let mut rng = Rng::new(4);
    for p in 1..=4 {
        for n_control in [p + 1, p + 3, p + 10, 60] {
            let t: Vec<f64> = (0..60).map(|j| j as f64 / 59.0).collect();
            let knots = fit_knots(p, n_control, &t, KnotPlacement::Average).unwrap();
            let curve = rng.curve(knots, 2);
            let options = CurveFitOptions {
                degree: p,
                n_control,
                parameterization: Parameterization::Uniform,
                knots: KnotPlacement::Average,
                interpolate_ends: false,
            };
            let fit = fit_curve(&sample(&curve, &t), &options).unwrap();
            let err = max_diff(&fit.curve.control_points(), &curve.control_points());
            assert!(err < RECOVER, "p {p} n {n_control}: {err:e}");
        }
    }
}

/// The residual `r_j = Q_j - S(t_j)` of a least-squares fit is orthogonal to every free
/// basis function: `sum_j N_i(t_j) r_j = 0` (the normal equations `A^T A X = A^T Q`), to
/// rounding: `eps * m` times the size of the terms.
#[test]
fn residuals_are_orthogonal_to_the_free_basis_functions() {
    let mut rng = Rng::new(5);
    for p in 1..=4 {
        for n_control in [p + 1, p + 6] {
            for method in Parameterization::ALL {
                for placement in KnotPlacement::ALL {
                    for ends in [false, true] {
                        // Noisy points on a circle: the fit cannot be exact.
                        let m = 50;
                        let points: Vec<Vec<f64>> = (0..m)
                            .map(|j| {
                                let a = 5.0 * j as f64 / m as f64;
                                vec![
                                    a.cos() + 0.1 * rng.next(),
                                    a.sin() + 0.1 * rng.next(),
                                    0.1 * rng.next(),
                                ]
                            })
                            .collect();
                        let options = CurveFitOptions {
                            degree: p,
                            n_control,
                            parameterization: method,
                            knots: placement,
                            interpolate_ends: ends,
                        };
                        let fit = fit_curve(&points, &options).unwrap();
                        assert!(fit.residuals.rms > 1e-3, "the fit is not exact");
                        let a = collocation(fit.curve.knots(), &fit.parameters);
                        let free = if ends { 1..n_control - 1 } else { 0..n_control };
                        for i in free {
                            for c in 0..3 {
                                let dot: f64 = (0..m)
                                    .map(|j| {
                                        let s = fit.curve.point(fit.parameters[j]);
                                        a[j][i] * (points[j][c] - s[c])
                                    })
                                    .sum();
                                assert!(
                                    dot.abs() < 1e-13 * m as f64,
                                    "p {p} n {n_control} {method:?} {placement:?} ends {ends} \
                                     basis {i}: {dot:e}"
                                );
                            }
                        }
                    }
                }
            }
        }
    }
}

/// The fit without end interpolation is the least-squares minimum: moving any control point
/// in any direction does not lower the sum of squares.
#[test]
fn the_fit_minimizes_the_sum_of_squares() {
    let mut rng = Rng::new(6);
    let points: Vec<Vec<f64>> = (0..30).map(|_| rng.point(2)).collect();
    let fit = fit_curve(&points, &CurveFitOptions::default()).unwrap();
    let sum = |c: &BSplineCurve| -> f64 {
        points
            .iter()
            .zip(&fit.parameters)
            .map(|(q, &t)| {
                let s = c.point(t);
                (q[0] - s[0]).powi(2) + (q[1] - s[1]).powi(2)
            })
            .sum()
    };
    let best = sum(&fit.curve);
    let rms = (best / 30.0).sqrt();
    assert!((rms - fit.residuals.rms).abs() < 1e-14);
    for i in 0..fit.curve.n_control() {
        for c in 0..2 {
            for h in [1e-3, -1e-3] {
                let mut control = fit.curve.control_flat().to_vec();
                control[i * 2 + c] += h;
                let moved = BSplineCurve::from_flat(fit.curve.knots().clone(), 2, control);
                assert!(sum(&moved.unwrap()) > best);
            }
        }
    }
}

#[test]
fn end_interpolation_holds_exactly() {
    let mut rng = Rng::new(7);
    for p in 1..=5 {
        for n_control in [p + 1, p + 4] {
            for method in Parameterization::ALL {
                for placement in KnotPlacement::ALL {
                    let points: Vec<Vec<f64>> = (0..25).map(|_| rng.point(3)).collect();
                    let options = CurveFitOptions {
                        degree: p,
                        n_control,
                        parameterization: method,
                        knots: placement,
                        interpolate_ends: true,
                    };
                    let fit = fit_curve(&points, &options).unwrap();
                    assert_eq!(fit.curve.point(0.0), points[0]);
                    assert_eq!(fit.curve.point(1.0), points[24]);
                    assert_eq!(fit.curve.control_point(0), &points[0][..]);
                    assert_eq!(fit.curve.control_point(n_control - 1), &points[24][..]);
                }
            }
        }
    }
    // Two control points of degree 1 with interpolated ends: the chord, whatever the data.
    let points = vec![vec![0.0, 0.0], vec![5.0, 9.0], vec![1.0, 1.0]];
    let options = CurveFitOptions {
        degree: 1,
        n_control: 2,
        interpolate_ends: true,
        ..CurveFitOptions::default()
    };
    let fit = fit_curve(&points, &options).unwrap();
    assert_eq!(
        fit.curve.control_points(),
        vec![points[0].clone(), points[2].clone()]
    );
}

#[test]
fn residuals_report_rms_max_and_the_worst_point() {
    // A line fitted to (0, 0), (1, 3), (2, 0) at t = 0, 1/2, 1.
    let points = vec![vec![0.0, 0.0], vec![1.0, 3.0], vec![2.0, 0.0]];
    let options = CurveFitOptions {
        degree: 1,
        n_control: 2,
        parameterization: Parameterization::Uniform,
        ..CurveFitOptions::default()
    };
    let fit = fit_curve(&points, &options).unwrap();
    // x is linear in t and fitted exactly. By symmetry both control ys are one c, which
    // minimizes c^2 + (c - 3)^2 + c^2: c = 1, so the distances are 1, 2, 1.
    let expected = [1.0, 2.0, 1.0];
    let rms = ((1.0 + 4.0 + 1.0) / 3.0_f64).sqrt();
    assert!(
        (fit.residuals.rms - rms).abs() < 1e-14,
        "{:?}",
        fit.residuals
    );
    assert!((fit.residuals.max - expected[1]).abs() < 1e-14);
    assert_eq!((fit.residuals.worst, fit.residuals.n_points), (1, 3));
}

#[test]
fn knot_placements_follow_the_book() {
    // Uniform: j / (n - p + 1).
    let k = fit_knots(3, 7, &[], KnotPlacement::Uniform).unwrap();
    assert_eq!(k.knots(), KnotVector::uniform(3, 7).unwrap().knots());
    // Average, n = m (eq. 9.8): u_{j+p} = (t_j + ... + t_{j+p-1}) / p.
    let t = [0.0, 0.1, 0.3, 0.6, 1.0];
    let k = fit_knots(2, 5, &t, KnotPlacement::Average).unwrap();
    let u = k.knots();
    assert!((u[3] - 0.2).abs() < 1e-15 && (u[4] - 0.45).abs() < 1e-15);
    // Average, n < m (eq. 9.68-9.69): m = 6, n = 3, p = 1: d = 7 / 3.
    let t = [0.0, 0.1, 0.2, 0.4, 0.7, 0.8, 1.0];
    let k = fit_knots(1, 4, &t, KnotPlacement::Average).unwrap();
    let d = 7.0 / 3.0;
    let expected = |j: f64| {
        let i = (j * d).floor() as usize;
        let alpha = j * d - i as f64;
        (1.0 - alpha) * t[i - 1] + alpha * t[i]
    };
    assert!((k.knots()[2] - expected(1.0)).abs() < 1e-15);
    assert!((k.knots()[3] - expected(2.0)).abs() < 1e-15);
    // Every span of averaged knots holds a data parameter.
    let mut rng = Rng::new(8);
    for p in 1..=4 {
        for n_control in p + 1..40 {
            let t = rng.parameters(40);
            let k = fit_knots(p, n_control, &t, KnotPlacement::Average).unwrap();
            let b = k.breakpoints();
            for w in b.windows(2) {
                assert!(t.iter().any(|&x| x >= w[0] && x <= w[1]));
            }
        }
    }
}

#[test]
fn parameterizations_follow_the_book() {
    let pts = vec![
        vec![0.0, 0.0],
        vec![3.0, 4.0],
        vec![3.0, 5.0],
        vec![3.0, 14.0],
    ];
    let chord = parameters(&pts, Parameterization::ChordLength).unwrap();
    assert_eq!(chord, vec![0.0, 5.0 / 15.0, 6.0 / 15.0, 1.0]);
    let centripetal = parameters(&pts, Parameterization::Centripetal).unwrap();
    let s = 5f64.sqrt() + 1.0 + 3.0;
    let expected = [0.0, 5f64.sqrt() / s, (5f64.sqrt() + 1.0) / s, 1.0];
    assert!(max_diff(&[centripetal], &[expected.to_vec()]) < 1e-15);
    let uniform = parameters(&pts, Parameterization::Uniform).unwrap();
    assert_eq!(uniform, vec![0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0]);
    assert_eq!(
        parameters(&pts[..1], Parameterization::ChordLength).unwrap(),
        vec![0.0]
    );
    // Chord length does not change under a rigid motion or a scaling of the points.
    let moved: Vec<Vec<f64>> = pts
        .iter()
        .map(|p| {
            vec![
                2.0 * (0.6 * p[0] - 0.8 * p[1]) + 7.0,
                2.0 * (0.8 * p[0] + 0.6 * p[1]),
            ]
        })
        .collect();
    let again = parameters(&moved, Parameterization::ChordLength).unwrap();
    assert!(max_diff(&[again], &[chord]) < 1e-15);
}

/// The condition number is that of the collocation matrix: small for data spread over every
/// span, large where a control point rests on data where its basis function is tiny.
#[test]
fn the_condition_number_tells_poorly_determined_control_points() {
    let t: Vec<f64> = (0..50).map(|j| j as f64 / 49.0).collect();
    let points: Vec<Vec<f64>> = t.iter().map(|&x| vec![x, x.sin()]).collect();
    let fit = fit_curve(&points, &CurveFitOptions::default()).unwrap();
    assert!(
        fit.condition >= 1.0 && fit.condition < 10.0,
        "{}",
        fit.condition
    );
    // Degree 1 on knots (0, 1/3, 2/3, 1): N_1 sees only the point at 1e-5, where it is 3e-5.
    let points: Vec<Vec<f64>> = [0.0, 1e-5, 0.9, 1.0].iter().map(|&x| vec![x]).collect();
    let options = CurveFitOptions {
        degree: 1,
        n_control: 4,
        ..CurveFitOptions::default()
    };
    let fit = fit_curve(&points, &options).unwrap();
    assert!(
        fit.condition > 1e4 && fit.condition < 1e6,
        "{}",
        fit.condition
    );
    // No free unknowns: condition 1.
    let options = CurveFitOptions {
        degree: 1,
        n_control: 2,
        interpolate_ends: true,
        ..CurveFitOptions::default()
    };
    assert_eq!(fit_curve(&points, &options).unwrap().condition, 1.0);
}

/// `between` is the distance from the curve between the points to the data polygon: zero
/// for a polygon fitted by itself, the sagitta for a circle through sparse points.
#[test]
fn between_measures_the_curve_between_the_points() {
    // Degree 1 with a control point per point and averaged knots at the points: the
    // polygon itself.
    let pts = vec![
        vec![0.0, 0.0],
        vec![1.0, 2.0],
        vec![3.0, 2.0],
        vec![4.0, 0.0],
    ];
    let options = CurveFitOptions {
        degree: 1,
        n_control: 4,
        knots: KnotPlacement::Average,
        ..CurveFitOptions::default()
    };
    let fit = fit_curve(&pts, &options).unwrap();
    assert!(
        fit.residuals.max < 1e-14 && fit.between < 1e-14,
        "{}",
        fit.between
    );
    // Nine points on a unit circle, 45 degrees apart, fitted closely: between them the
    // curve bulges out by about the sagitta 1 - cos(22.5 deg).
    let pts: Vec<Vec<f64>> = (0..9)
        .map(|j| {
            let a = j as f64 * std::f64::consts::FRAC_PI_4;
            vec![a.cos(), a.sin()]
        })
        .collect();
    let options = CurveFitOptions {
        degree: 3,
        n_control: 9,
        ..CurveFitOptions::default()
    };
    let fit = fit_curve(&pts, &options).unwrap();
    let sagitta = 1.0 - (std::f64::consts::PI / 8.0).cos();
    assert!(fit.residuals.max < 1e-12);
    assert!(
        (fit.between - sagitta).abs() < 0.1 * sagitta,
        "{} vs {sagitta}",
        fit.between
    );
}
