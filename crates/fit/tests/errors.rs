//! Every refusal of the fit, with the offending index and values in the error and in its
//! message.

// Index loops follow the book's notation (A[j][i] = N_i(t_j)).
#![allow(clippy::needless_range_loop)]

use splinessm_fit::{
    fit_curve, fit_curve_with, fit_knots, fit_surface, grid_parameters, parameters,
    CurveFitOptions, FitError, KnotPlacement, Parameterization, SurfaceFitOptions,
};
use splinessm_geometry::{KnotError, KnotVector};

fn line(n: usize) -> Vec<Vec<f64>> {
    (0..n).map(|j| vec![j as f64, (j * j) as f64]).collect()
}

fn options(degree: usize, n_control: usize) -> CurveFitOptions {
    CurveFitOptions {
        degree,
        n_control,
        ..CurveFitOptions::default()
    }
}

#[test]
fn empty_ragged_and_non_finite_points() {
    let err = fit_curve(&[], &options(2, 3)).unwrap_err();
    assert!(matches!(err, FitError::Empty(_)), "{err}");
    let err = fit_curve(&[vec![]], &options(2, 3)).unwrap_err();
    assert!(matches!(err, FitError::Empty(_)), "{err}");
    let mut pts = line(10);
    pts[4] = vec![1.0];
    let err = fit_curve(&pts, &options(2, 3)).unwrap_err();
    assert_eq!(
        err,
        FitError::Ragged {
            index: 4,
            len: 1,
            expected: 2
        }
    );
    assert_eq!(
        err.to_string(),
        "point 4 has 1 coordinates, but point 0 has 2"
    );
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut pts = line(10);
        pts[7][1] = bad;
        let err = fit_curve(&pts, &options(2, 3)).unwrap_err();
        assert!(
            matches!(err, FitError::NotFinite { index: 7, coordinate: 1, value } if value.to_bits() == bad.to_bits()),
            "{err}"
        );
        assert!(err
            .to_string()
            .starts_with("point 7 coordinate 1 is not a finite number"));
    }
}

#[test]
fn degree_zero_and_too_high() {
    assert_eq!(
        fit_curve(&line(10), &options(0, 3)).unwrap_err(),
        FitError::ZeroDegree
    );
    let err = fit_curve(&line(10), &options(4, 4)).unwrap_err();
    assert_eq!(
        err,
        FitError::DegreeTooHigh {
            degree: 4,
            n_control: 4
        }
    );
    assert!(err
        .to_string()
        .contains("degree 4 is too high for 4 control points"));
    assert!(fit_knots(3, 3, &[], KnotPlacement::Uniform).is_err());
}

#[test]
fn fewer_points_than_control_points() {
    let err = fit_curve(&line(5), &options(2, 6)).unwrap_err();
    assert_eq!(
        err,
        FitError::TooFewPoints {
            n_points: 5,
            n_control: 6
        }
    );
    assert!(err
        .to_string()
        .starts_with("5 points are fewer than the 6 control points"));
    let err = fit_knots(2, 6, &[0.0, 0.5, 1.0], KnotPlacement::Average).unwrap_err();
    assert!(matches!(
        err,
        FitError::TooFewPoints {
            n_points: 3,
            n_control: 6
        }
    ));
}

#[test]
fn repeated_consecutive_points() {
    let mut pts = line(10);
    pts[6] = pts[5].clone();
    for method in [Parameterization::ChordLength, Parameterization::Centripetal] {
        let err = parameters(&pts, method).unwrap_err();
        assert_eq!(
            err,
            FitError::RepeatedPoint {
                previous: 5,
                index: 6,
                point: vec![5.0, 25.0]
            }
        );
        assert!(err
            .to_string()
            .starts_with("points 5 and 6 are equal ([5.0, 25.0])"));
        let o = CurveFitOptions {
            parameterization: method,
            ..options(2, 4)
        };
        assert_eq!(fit_curve(&pts, &o).unwrap_err(), err);
    }
    // Equidistant parameters do not look at the points: a repeated point is no problem.
    let o = CurveFitOptions {
        parameterization: Parameterization::Uniform,
        ..options(2, 4)
    };
    assert!(fit_curve(&pts, &o).is_ok());
    // Points that differ by less than the parameters can tell apart.
    let mut pts = line(10);
    pts[3] = vec![1e20, 0.0];
    pts[4] = vec![1e20, 1.0];
    let err = parameters(&pts, Parameterization::ChordLength).unwrap_err();
    assert!(matches!(err, FitError::Parameter { index: 4, .. }), "{err}");
    assert!(err.to_string().contains("not told apart"), "{err}");
}

#[test]
fn uniform_knots_without_data_in_a_span() {
    // Nineteen points crowded near x = 0 and one at x = 1: their chord-length parameters
    // leave the middle spans of uniform knots without data.
    let pts: Vec<Vec<f64>> = (0..20)
        .map(|j| {
            let x = if j < 19 { j as f64 * 1e-3 } else { 1.0 };
            vec![x, 0.0]
        })
        .collect();
    let o = CurveFitOptions {
        degree: 2,
        n_control: 8,
        ..CurveFitOptions::default()
    };
    let err = fit_curve(&pts, &o).unwrap_err();
    let FitError::Underdetermined { index, start, end } = err.clone() else {
        panic!("{err}");
    };
    assert!(index >= 3 && start > 0.018 && end <= 1.0, "{err}");
    assert!(err
        .to_string()
        .contains(&format!("control point {index} is not determined")));
    // Averaged knots always have data in every span.
    let o = CurveFitOptions {
        knots: KnotPlacement::Average,
        ..o
    };
    assert!(fit_curve(&pts, &o).is_ok());
}

#[test]
fn bad_given_parameters() {
    let knots = KnotVector::uniform(2, 4).unwrap();
    let pts = line(6);
    let good = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0];
    let cases: [(&[f64], usize, &str); 5] = [
        (&good[..5], 5, "one data parameter per point"),
        (
            &[0.0, 0.2, f64::NAN, 0.6, 0.8, 1.0],
            2,
            "not a finite number",
        ),
        (&[0.0, 0.2, 0.4, 0.3, 0.8, 1.0], 3, "must not decrease"),
        (
            &[0.0, 0.2, 0.4, 0.6, 0.8, 1.5],
            5,
            "outside the knot domain",
        ),
        (&[0.1, 0.2, 0.4, 0.6, 0.8, 1.0], 0, "end interpolation"),
    ];
    for (t, index, why) in cases {
        let err = fit_curve_with(&pts, t, &knots, true).unwrap_err();
        match &err {
            FitError::Parameter { index: i, .. } => assert_eq!(*i, index, "{err}"),
            _ => panic!("{err}"),
        }
        assert!(err.to_string().contains(why), "{err}");
    }
    // Without end interpolation, parameters need not reach the ends.
    let t = [0.1, 0.2, 0.4, 0.6, 0.8, 0.9];
    assert!(fit_curve_with(&pts, &t, &knots, false).is_ok());
}

#[test]
fn coincident_parameters_are_refused() {
    // Four basis functions, but only three distinct parameters.
    let knots = KnotVector::uniform(1, 4).unwrap();
    let pts = line(6);
    let t = [0.0, 0.0, 0.5, 0.5, 1.0, 1.0];
    let err = fit_curve_with(&pts, &t, &knots, false).unwrap_err();
    assert!(
        matches!(err, FitError::Underdetermined { index: 2, .. }),
        "{err}"
    );
    // Distinct parameters that give nearly equal rows pass the exact condition but not the
    // numerical one: N_1(1e-20) = 2e-20.
    let knots = KnotVector::uniform(1, 3).unwrap();
    let t = [0.0, 1e-20, 1.0];
    let err = fit_curve_with(&pts[..3], &t, &knots, false).unwrap_err();
    assert!(matches!(err, FitError::Singular { index: 1, .. }), "{err}");
    assert!(err
        .to_string()
        .contains("numerically singular at control point 1"));
}

#[test]
fn averaged_knots_that_coincide() {
    // Repeated data parameters (given by a caller) make averaged knots repeat: knots at one
    // value more than p times are refused, not merged.
    let t = [0.0, 0.5, 0.5, 0.5, 0.5, 0.5, 1.0];
    let err = fit_knots(1, 6, &t, KnotPlacement::Average).unwrap_err();
    assert!(
        matches!(err, FitError::Knots(KnotError::Multiplicity { .. })),
        "{err}"
    );
}

#[test]
fn grid_errors() {
    let grid: Vec<Vec<f64>> = (0..4)
        .flat_map(|i| (0..3).map(move |j| vec![i as f64, j as f64, 0.0]))
        .collect();
    let err = grid_parameters(&grid, 5, 3, Parameterization::ChordLength).unwrap_err();
    assert_eq!(
        err,
        FitError::Grid {
            nu: 5,
            nv: 3,
            len: 12
        }
    );
    assert_eq!(err.to_string(), "a grid of 5 x 3 needs 15 points, got 12");
    let o = SurfaceFitOptions {
        degree: (2, 2),
        n_control: (3, 4),
        ..SurfaceFitOptions::default()
    };
    let err = fit_surface(&grid, 4, 3, &o).unwrap_err();
    assert!(
        matches!(&err, FitError::Along { direction: "v", source } if matches!(**source, FitError::TooFewPoints { n_points: 3, n_control: 4 })),
        "{err}"
    );
    assert!(err.to_string().starts_with("along v: 3 points are fewer"));
    let o = SurfaceFitOptions {
        degree: (3, 1),
        n_control: (3, 2),
        ..SurfaceFitOptions::default()
    };
    let err = fit_surface(&grid, 4, 3, &o).unwrap_err();
    assert!(
        err.to_string().starts_with("along u: degree 3 is too high"),
        "{err}"
    );
    // All rows collapse to one point along v: no v-parameters.
    let collapsed: Vec<Vec<f64>> = (0..4)
        .flat_map(|i| (0..3).map(move |_| vec![i as f64, 0.0, 0.0]))
        .collect();
    let err = grid_parameters(&collapsed, 4, 3, Parameterization::ChordLength).unwrap_err();
    assert_eq!(err, FitError::DegenerateGrid { direction: "v" });
    // Two grid columns coincide on every row.
    let mut doubled = grid.clone();
    for i in 0..4 {
        doubled[i * 3 + 2] = doubled[i * 3 + 1].clone();
    }
    let err = grid_parameters(&doubled, 4, 3, Parameterization::Centripetal).unwrap_err();
    assert_eq!(
        err,
        FitError::RepeatedGridLine {
            direction: "v",
            previous: 1,
            index: 2
        }
    );
    // A NaN names its point in the grid's order.
    let mut bad = grid.clone();
    bad[7][2] = f64::NAN;
    let err = fit_surface(&bad, 4, 3, &SurfaceFitOptions::default()).unwrap_err();
    assert!(
        matches!(
            err,
            FitError::NotFinite {
                index: 7,
                coordinate: 2,
                ..
            }
        ),
        "{err}"
    );
}
