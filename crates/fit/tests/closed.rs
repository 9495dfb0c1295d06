//! Closed fits: a closed B-spline sampled at its own parameters is recovered (to 1e-10), a
//! circle is fitted to 1e-4 of its radius and smoothly across the seam, a repeated last
//! point is dropped, the closing chord counts in the parameters, and bad input is refused
//! with its error.

mod common;

use common::Rng;
use splinessm_fit::{
    closed_parameters, fit_closed_curve, fit_closed_curve_with, CurveFitOptions, FitError,
    KnotPlacement, Parameterization,
};
use splinessm_geometry::{ClosedCurve, PeriodicError, PeriodicKnots};

fn circle(n: usize, radius: f64) -> Vec<Vec<f64>> {
    (0..n)
        .map(|j| {
            let a = j as f64 / n as f64 * std::f64::consts::TAU;
            vec![radius * a.cos(), radius * a.sin()]
        })
        .collect()
}

fn options(degree: usize, n_control: usize) -> CurveFitOptions {
    CurveFitOptions {
        degree,
        n_control,
        ..CurveFitOptions::default()
    }
}

#[test]
fn a_closed_spline_sampled_at_its_parameters_is_recovered() {
    let mut rng = Rng::new(7);
    for p in 1..=5 {
        for n in [p + 1, p + 3, p + 10] {
            for dim in [2, 3] {
                let knots = PeriodicKnots::uniform(p, n).unwrap();
                let control: Vec<Vec<f64>> = (0..n).map(|_| rng.point(dim)).collect();
                let truth = ClosedCurve::try_new(knots.clone(), &control).unwrap();
                // Random parameters in [0, 1), a few per span, sorted.
                let mut t: Vec<f64> = (0..4 * n).map(|_| rng.range(0.0, 1.0)).collect();
                t.extend((0..n).map(|i| (i as f64 + 0.5) / n as f64));
                t.sort_by(f64::total_cmp);
                let pts: Vec<Vec<f64>> = t.iter().map(|&u| truth.point(u)).collect();
                let fit = fit_closed_curve_with(&pts, &t, &knots).unwrap();
                assert!(!fit.dropped_last);
                for (i, (a, b)) in fit.curve.control_points().iter().zip(&control).enumerate() {
                    for c in 0..dim {
                        assert!(
                            (a[c] - b[c]).abs() < 1e-10,
                            "p {p} n {n} dim {dim}: control point {i}: {a:?} vs {b:?}"
                        );
                    }
                }
                assert!(fit.residuals.max < 1e-10, "{:?}", fit.residuals);
                assert!(fit.condition >= 1.0 && fit.condition.is_finite());
            }
        }
    }
}

#[test]
fn a_circle_is_fitted_closely_and_smoothly_across_the_seam() {
    let radius = 2.5;
    let pts = circle(200, radius);
    let fit = fit_closed_curve(&pts, &options(3, 16)).unwrap();
    assert_eq!(fit.curve.n_control(), 16);
    assert_eq!(fit.parameters.len(), 200);
    assert!(!fit.dropped_last);
    // Radial error on a fine sampling of the whole period, not only at the points.
    let worst = (0..2000)
        .map(|i| {
            let q = fit.curve.point(i as f64 / 2000.0);
            ((q[0] * q[0] + q[1] * q[1]).sqrt() - radius).abs()
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-4 * radius, "radial error {worst:e}");
    assert!(fit.residuals.max < 1e-4 * radius, "{:?}", fit.residuals);
    assert!(fit.between < 1e-2 * radius, "between {}", fit.between);
    // C^2 at the seam: the open form's left-hand derivatives at 1 are those at 0.
    let open = fit.curve.to_open();
    let (at0, at1) = (open.derivatives(0.0, 2), open.derivatives(1.0, 2));
    for order in 0..=2 {
        for c in 0..2 {
            let scale = 1.0 + at0[order][c].abs();
            assert!(
                (at0[order][c] - at1[order][c]).abs() < 1e-9 * scale,
                "order {order}: {:?} vs {:?}",
                at0[order],
                at1[order]
            );
        }
    }
}

#[test]
fn the_closing_segment_counts_between_the_points() {
    // Points on three quarters of a circle only: the closing segment is a long chord the
    // fitted curve bulges away from.
    let pts: Vec<Vec<f64>> = (0..60)
        .map(|j| {
            let a = j as f64 / 60.0 * 1.5 * std::f64::consts::PI;
            vec![a.cos(), a.sin()]
        })
        .collect();
    let fit = fit_closed_curve(&pts, &options(3, 12)).unwrap();
    let last = pts.len() - 1;
    // The curve between t_{N-1} and 1 is measured against the segment Q_{N-1} Q_0.
    let mid = fit.curve.point(0.5 * (fit.parameters[last] + 1.0));
    let d = segment(&mid, &pts[last], &pts[0]);
    assert!(fit.between >= d - 1e-12, "between {} < {d}", fit.between);
}

fn segment(x: &[f64], a: &[f64], b: &[f64]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let s = (((x[0] - a[0]) * ab[0] + (x[1] - a[1]) * ab[1]) / (ab[0] * ab[0] + ab[1] * ab[1]))
        .clamp(0.0, 1.0);
    ((x[0] - a[0] - s * ab[0]).powi(2) + (x[1] - a[1] - s * ab[1]).powi(2)).sqrt()
}

#[test]
fn a_repeated_last_point_is_dropped_and_reported() {
    let pts = circle(80, 1.0);
    let mut again = pts.clone();
    again.push(pts[0].clone());
    let fit = fit_closed_curve(&again, &options(3, 10)).unwrap();
    assert!(fit.dropped_last);
    assert_eq!(fit.parameters.len(), 80);
    assert_eq!(fit.residuals.n_points, 80);
    let plain = fit_closed_curve(&pts, &options(3, 10)).unwrap();
    assert!(!plain.dropped_last);
    assert_eq!(fit.curve, plain.curve);
    // Within 1e-12 of the size it still counts as the first point.
    let mut near = pts.clone();
    near.push(vec![1.0 + 1e-14, 1e-14]);
    assert!(
        fit_closed_curve(&near, &options(3, 10))
            .unwrap()
            .dropped_last
    );
    // Not a repeat: kept.
    let mut other = pts.clone();
    other.push(vec![1.0, -1e-3]);
    assert!(
        !fit_closed_curve(&other, &options(3, 10))
            .unwrap()
            .dropped_last
    );
}

#[test]
fn the_closing_chord_counts_in_the_parameters() {
    let square = vec![
        vec![0.0, 0.0],
        vec![1.0, 0.0],
        vec![1.0, 1.0],
        vec![0.0, 1.0],
    ];
    for method in Parameterization::ALL {
        assert_eq!(
            closed_parameters(&square, method).unwrap(),
            vec![0.0, 0.25, 0.5, 0.75],
            "{method:?}"
        );
    }
    // Chords 1, 2, 1 and the closing 2 (a 1 x 2 rectangle from (0, 0)).
    let rect = vec![
        vec![0.0, 0.0],
        vec![1.0, 0.0],
        vec![1.0, 2.0],
        vec![0.0, 2.0],
    ];
    let t = closed_parameters(&rect, Parameterization::ChordLength).unwrap();
    assert_eq!(t, vec![0.0, 1.0 / 6.0, 0.5, 4.0 / 6.0]);
    let c = closed_parameters(&rect, Parameterization::Centripetal).unwrap();
    let total = 2.0 + 2.0 * 2f64.sqrt();
    assert!(
        (c[1] - 1.0 / total).abs() < 1e-15 && (c[3] - (2.0 + 2f64.sqrt()) / total).abs() < 1e-15
    );
    // Repeated points, the closing pair included.
    let mut twice = square.clone();
    twice.insert(2, square[1].clone());
    assert!(matches!(
        closed_parameters(&twice, Parameterization::ChordLength),
        Err(FitError::RepeatedPoint {
            previous: 1,
            index: 2,
            ..
        })
    ));
    let mut closed = square.clone();
    closed.push(square[0].clone());
    assert!(matches!(
        closed_parameters(&closed, Parameterization::Centripetal),
        Err(FitError::RepeatedPoint {
            previous: 4,
            index: 0,
            ..
        })
    ));
    assert_eq!(
        closed_parameters(&[vec![1.0, 2.0]], Parameterization::ChordLength).unwrap(),
        vec![0.0]
    );
}

#[test]
fn bad_input_is_refused() {
    let pts = circle(12, 1.0);
    // Too few points (after the drop of a repeated last point, too).
    assert_eq!(
        fit_closed_curve(&pts, &options(3, 13)).unwrap_err(),
        FitError::TooFewPoints {
            n_points: 12,
            n_control: 13
        }
    );
    let mut again = pts.clone();
    again.push(pts[0].clone());
    assert_eq!(
        fit_closed_curve(&again, &options(3, 13)).unwrap_err(),
        FitError::TooFewPoints {
            n_points: 12,
            n_control: 13
        }
    );
    // Bad degrees.
    assert_eq!(
        fit_closed_curve(&pts, &options(0, 8)).unwrap_err(),
        FitError::ZeroDegree
    );
    assert_eq!(
        fit_closed_curve(&pts, &options(4, 4)).unwrap_err(),
        FitError::Periodic(PeriodicError::TooFewControl {
            n_control: 4,
            degree: 4
        })
    );
    // Averaged knots and end interpolation have no closed meaning.
    let average = CurveFitOptions {
        knots: KnotPlacement::Average,
        ..options(3, 8)
    };
    let err = fit_closed_curve(&pts, &average).unwrap_err();
    assert_eq!(err, FitError::ClosedKnots);
    assert!(err.to_string().contains("uniform periodic knots"), "{err}");
    let ends = CurveFitOptions {
        interpolate_ends: true,
        ..options(3, 8)
    };
    let err = fit_closed_curve(&pts, &ends).unwrap_err();
    assert_eq!(err, FitError::ClosedEnds);
    assert!(err.to_string().contains("no ends"), "{err}");
    // Bad points.
    assert!(matches!(
        fit_closed_curve(&[], &options(3, 8)),
        Err(FitError::Empty(_))
    ));
    let mut nan = pts.clone();
    nan[3][1] = f64::NAN;
    assert!(matches!(
        fit_closed_curve(&nan, &options(3, 8)),
        Err(FitError::NotFinite {
            index: 3,
            coordinate: 1,
            ..
        })
    ));
    let mut dup = pts.clone();
    dup.insert(5, pts[5].clone());
    assert!(matches!(
        fit_closed_curve(&dup, &options(3, 8)),
        Err(FitError::RepeatedPoint {
            previous: 5,
            index: 6,
            ..
        })
    ));
}

#[test]
fn parameters_given_by_the_caller_are_checked() {
    let knots = PeriodicKnots::uniform(3, 6).unwrap();
    let pts = circle(20, 1.0);
    let t: Vec<f64> = (0..20).map(|j| j as f64 / 20.0).collect();
    assert!(fit_closed_curve_with(&pts, &t, &knots).is_ok());
    for (index, value) in [(0, -0.1), (19, 1.0), (7, f64::NAN), (4, 0.01)] {
        let mut bad = t.clone();
        bad[index] = value;
        assert!(
            matches!(
                fit_closed_curve_with(&pts, &bad, &knots),
                Err(FitError::Parameter { index: i, .. }) if i == index
            ),
            "{index} {value}"
        );
    }
    assert!(matches!(
        fit_closed_curve_with(&pts, &t[1..], &knots),
        Err(FitError::Parameter { .. })
    ));
}

#[test]
fn a_basis_function_without_data_is_named() {
    // All the data in the first quarter of the period: control points whose basis
    // functions live elsewhere are not determined.
    let knots = PeriodicKnots::uniform(2, 8).unwrap();
    let t: Vec<f64> = (0..30).map(|j| 0.2 * j as f64 / 30.0).collect();
    let pts: Vec<Vec<f64>> = t.iter().map(|&u| vec![u, u * u]).collect();
    match fit_closed_curve_with(&pts, &t, &knots) {
        Err(FitError::Underdetermined { index, start, end }) => {
            assert!(
                start >= 0.2 - 1e-12 && end > start,
                "{index}: ({start}, {end})"
            );
            assert!((end - start - 3.0 / 8.0).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
}
