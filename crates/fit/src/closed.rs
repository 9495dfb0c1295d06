//! Least-squares fit of a closed (periodic) B-spline curve to an ordered point set that
//! goes once around a closed outline, in any dimension:
//!
//! ```text
//! min_{P_0..P_{n-1}} sum_j |Q_j - C(t_j)|^2,    C(u) = sum_i P_{i mod n} N_i(u)
//! ```
//!
//! on the uniform periodic knots `i / n` ([`PeriodicKnots::uniform`]), so that the fit is
//! `C^(p-1)` everywhere, across the seam `u = 0` included. The three steps are those of an
//! open fit ([`crate::curve`]):
//!
//! * data parameters ([`closed_parameters`]): uniform, chord length or centripetal, with
//!   the closing chord `|Q_0 - Q_{N-1}|` counted in the total, so that `t_0 = 0` and
//!   `t_{N-1} < 1` (the point after `Q_{N-1}` is `Q_0` again, at `u = 1`);
//! * knots: uniform periodic ones only (averaged knots and end interpolation are refused:
//!   [`FitError::ClosedKnots`], [`FitError::ClosedEnds`]);
//! * control points: the periodic collocation matrix `A[j][i] = sum_{k = i mod n} N_k(t_j)`
//!   ([`PeriodicKnots::basis`]), solved by QR with the rank check and condition number of
//!   an open fit.
//!
//! Outlines are often stored with the first point repeated at the end. [`fit_closed_curve`]
//! drops such a last point (one within `1e-12` of the bounding box's diagonal of the first)
//! and says so in [`ClosedCurveFit::dropped_last`]: the closed curve joins the ends itself.

use faer::linalg::solvers::SolveLstsq;
use faer::Mat;
use splinessm_geometry::{ClosedCurve, PeriodicKnots};

use crate::curve::{between, CurveFitOptions, Residuals};
use crate::data::{check_points, distance};
use crate::error::FitError;
use crate::knots::KnotPlacement;
use crate::parameterize::Parameterization;
use crate::solve::{check_rank, condition};

/// A last point within this share of the bounding box's diagonal of the first point is the
/// first point repeated, and [`fit_closed_curve`] drops it.
pub const REPEATED_LAST: f64 = 1e-12;

/// A fitted closed curve with its data parameters and its fitting error.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedCurveFit {
    /// The fitted closed B-spline, on the uniform periodic knots of one period `[0, 1]`.
    pub curve: ClosedCurve,
    /// The data parameter `t_j` of each point fitted (the dropped last point has none),
    /// `0 = t_0 < ... < t_{N-1} < 1`.
    pub parameters: Vec<f64>,
    /// The fitting error at the points fitted.
    pub residuals: Residuals,
    /// The condition number `sigma_max / sigma_min` of the periodic collocation matrix (see
    /// [`CurveFit::condition`](crate::CurveFit::condition)).
    pub condition: f64,
    /// The largest distance from the curve between two consecutive data parameters to the
    /// segment of their points, the closing segment `Q_{N-1} Q_0` (for `t_{N-1} < u < 1`)
    /// included (see [`CurveFit::between`](crate::CurveFit::between)).
    pub between: f64,
    /// Whether the last point given repeated the first and was dropped before fitting.
    pub dropped_last: bool,
}

/// The data parameters `0 = t_0 < t_1 < ... < t_{N-1} < 1` of the `N` points of a closed
/// outline, the closing chord `|Q_0 - Q_{N-1}|` included: with `Δ_k = |Q_k - Q_{k-1}|^e`
/// (`e` = 0, 1 or 1/2 as in [`crate::parameterize`]) and `Δ_N = |Q_0 - Q_{N-1}|^e`,
///
/// ```text
/// t_j = (Δ_1 + ... + Δ_j) / (Δ_1 + ... + Δ_N)
/// ```
///
/// (uniform: `t_j = j / N`; a single point gets `[0]`).
///
/// ```
/// use splinessm_fit::{closed_parameters, Parameterization};
/// // The corners of a square: four equal chords, the closing one included.
/// let square = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![1.0, 1.0], vec![0.0, 1.0]];
/// let t = closed_parameters(&square, Parameterization::ChordLength).unwrap();
/// assert_eq!(t, vec![0.0, 0.25, 0.5, 0.75]);
/// // A last point that repeats the first has a zero closing chord.
/// let mut again = square.clone();
/// again.push(vec![0.0, 0.0]);
/// assert!(closed_parameters(&again, Parameterization::ChordLength).is_err());
/// ```
///
/// # Errors
/// [`FitError::Empty`], [`FitError::Ragged`] or [`FitError::NotFinite`] for bad points;
/// for chord length and centripetal, [`FitError::RepeatedPoint`] when two consecutive
/// points are equal, the last and the first included (then `previous` is the last point and
/// `index` is 0), and [`FitError::Parameter`] when points are so close that their
/// parameters round to one. Uniform parameters do not look at the points.
pub fn closed_parameters(
    points: &[Vec<f64>],
    method: Parameterization,
) -> Result<Vec<f64>, FitError> {
    check_points(points)?;
    let n = points.len();
    if n == 1 {
        return Ok(vec![0.0]);
    }
    if method == Parameterization::Uniform {
        return Ok((0..n).map(|j| j as f64 / n as f64).collect());
    }
    let mut t = Vec::with_capacity(n);
    t.push(0.0);
    let mut sum = 0.0;
    for j in 1..=n {
        let (previous, index) = (j - 1, j % n);
        let chord = distance(&points[previous], &points[index]);
        if chord == 0.0 {
            return Err(FitError::RepeatedPoint {
                previous,
                index,
                point: points[index].clone(),
            });
        }
        sum += method.step(chord);
        if j < n {
            t.push(sum);
        }
    }
    for value in t.iter_mut() {
        *value /= sum;
    }
    let too_close = (1..n)
        .find(|&j| t[j] <= t[j - 1])
        .or((t[n - 1] >= 1.0).then_some(n - 1));
    if let Some(index) = too_close {
        return Err(FitError::Parameter {
            index,
            value: t[index],
            why: "equal to its neighbour: points this close are not told apart by their \
                  chord lengths against the whole length",
        });
    }
    Ok(t)
}

/// The diagonal of the bounding box of `points`.
fn diagonal(points: &[Vec<f64>]) -> f64 {
    let dim = points.first().map_or(0, Vec::len);
    let mut lo = vec![f64::INFINITY; dim];
    let mut hi = vec![f64::NEG_INFINITY; dim];
    for p in points {
        for c in 0..dim {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
        }
    }
    distance(&lo, &hi)
}

/// Whether the last of `points` (at least two) repeats the first: within
/// [`REPEATED_LAST`] times the bounding box's diagonal.
fn repeats_first(points: &[Vec<f64>]) -> bool {
    match (points.first(), points.last()) {
        (Some(first), Some(last)) if points.len() >= 2 => {
            distance(first, last) <= REPEATED_LAST * diagonal(points)
        }
        _ => false,
    }
}

/// Fits a closed B-spline curve on uniform periodic knots to the ordered points of a
/// closed outline (each a slice of `dim` coordinates); a last point that repeats the first
/// is dropped first ([`ClosedCurveFit::dropped_last`]).
///
/// `options.degree` and `options.n_control` (`n >= p + 1`) give the periodic basis,
/// `options.parameterization` the data parameters ([`closed_parameters`]); the knots must
/// be [`KnotPlacement::Uniform`] and `interpolate_ends` false.
///
/// ```
/// use splinessm_fit::{fit_closed_curve, CurveFitOptions};
/// // 100 points on the unit circle, the first repeated at the end.
/// let mut pts: Vec<Vec<f64>> = (0..100)
///     .map(|j| { let a = j as f64 / 100.0 * std::f64::consts::TAU; vec![a.cos(), a.sin()] })
///     .collect();
/// pts.push(pts[0].clone());
/// let fit = fit_closed_curve(&pts, &CurveFitOptions { n_control: 12, ..CurveFitOptions::default() }).unwrap();
/// assert!(fit.dropped_last && fit.residuals.n_points == 100);
/// assert_eq!(fit.curve.n_control(), 12);
/// assert!(fit.residuals.max < 1e-3);
/// ```
///
/// # Errors
/// [`FitError`] for bad points (empty, ragged, NaN), [`FitError::ClosedKnots`] for averaged
/// knots, [`FitError::ClosedEnds`] for end interpolation, [`FitError::ZeroDegree`],
/// [`FitError::Periodic`] for fewer than `p + 1` control points,
/// [`FitError::TooFewPoints`] for fewer points (after the drop) than control points,
/// [`FitError::RepeatedPoint`] for repeated consecutive points (chord length and
/// centripetal), and [`FitError::Underdetermined`] or [`FitError::Singular`] when the data
/// leave a control point undetermined.
pub fn fit_closed_curve(
    points: &[Vec<f64>],
    options: &CurveFitOptions,
) -> Result<ClosedCurveFit, FitError> {
    check_points(points)?;
    if options.knots != KnotPlacement::Uniform {
        return Err(FitError::ClosedKnots);
    }
    if options.interpolate_ends {
        return Err(FitError::ClosedEnds);
    }
    if options.degree == 0 {
        return Err(FitError::ZeroDegree);
    }
    let knots = PeriodicKnots::uniform(options.degree, options.n_control)?;
    let dropped_last = repeats_first(points);
    let points = if dropped_last {
        &points[..points.len() - 1]
    } else {
        points
    };
    if points.len() < options.n_control {
        return Err(FitError::TooFewPoints {
            n_points: points.len(),
            n_control: options.n_control,
        });
    }
    let t = closed_parameters(points, options.parameterization)?;
    let mut fit = fit_closed_curve_with(points, &t, &knots)?;
    fit.dropped_last = dropped_last;
    Ok(fit)
}

/// Fits the control points of a closed B-spline on the given periodic knots to points at
/// the given data parameters (one per point, finite, non-decreasing, in `[0, 1)`). Every
/// point is fitted: nothing is dropped (`dropped_last` is false).
///
/// ```
/// use splinessm_fit::fit_closed_curve_with;
/// use splinessm_geometry::{ClosedCurve, PeriodicKnots};
/// // Samples of a known closed quadratic at known parameters give back its control points.
/// let knots = PeriodicKnots::uniform(2, 5).unwrap();
/// let control: Vec<Vec<f64>> = (0..5).map(|i| vec![i as f64, ((i * 3) % 5) as f64]).collect();
/// let truth = ClosedCurve::try_new(knots.clone(), &control).unwrap();
/// let t: Vec<f64> = (0..20).map(|j| j as f64 / 20.0).collect();
/// let pts: Vec<Vec<f64>> = t.iter().map(|&u| truth.point(u)).collect();
/// let fit = fit_closed_curve_with(&pts, &t, &knots).unwrap();
/// for (a, b) in fit.curve.control_points().iter().zip(&control) {
///     assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12);
/// }
/// // 1 is the start of the next period, not a parameter of this one.
/// let mut bad = t.clone();
/// bad[19] = 1.0;
/// assert!(fit_closed_curve_with(&pts, &bad, &knots).is_err());
/// ```
///
/// # Errors
/// [`FitError`] for bad points, [`FitError::Parameter`] for bad parameters,
/// [`FitError::TooFewPoints`], [`FitError::Underdetermined`] (a basis function whose
/// support, given on the extended knots and so possibly past 1, holds no parameter) or
/// [`FitError::Singular`].
pub fn fit_closed_curve_with(
    points: &[Vec<f64>],
    params: &[f64],
    knots: &PeriodicKnots,
) -> Result<ClosedCurveFit, FitError> {
    let dim = check_points(points)?;
    check_closed_parameters(params, points.len())?;
    let n = knots.n_basis();
    let p = knots.degree();
    if points.len() < n {
        return Err(FitError::TooFewPoints {
            n_points: points.len(),
            n_control: n,
        });
    }
    // A[j][i] = sum of N_k(t_j) over k = i mod n.
    let mut a = Mat::<f64>::zeros(points.len(), n);
    for (j, &t) in params.iter().enumerate() {
        let (span, values) = knots.basis(t);
        for (r, &value) in values.iter().enumerate() {
            let i = (span as isize - p as isize + r as isize).rem_euclid(n as isize) as usize;
            a[(j, i)] += value;
        }
    }
    if let Some(i) = (0..n).find(|&i| (0..points.len()).all(|j| a[(j, i)] <= 0.0)) {
        return Err(FitError::Underdetermined {
            index: i,
            start: knots.extended(i as isize),
            end: knots.extended((i + p + 1) as isize),
        });
    }
    let b = Mat::from_fn(points.len(), dim, |j, c| points[j][c]);
    let qr = a.as_ref().qr();
    check_rank(qr.thin_R(), 0, points.len())?;
    let x = qr.solve_lstsq(&b);
    let control: Vec<f64> = (0..n)
        .flat_map(|i| (0..dim).map(move |c| (i, c)))
        .map(|(i, c)| x[(i, c)])
        .collect();
    let curve = ClosedCurve::from_flat(knots.clone(), dim, control)?;
    let residuals = Residuals::of(points, params.iter().map(|&t| curve.point(t)));
    let between = between(|u| curve.point(u), points, params, Some(1.0));
    Ok(ClosedCurveFit {
        condition: condition(a.as_ref()),
        curve,
        parameters: params.to_vec(),
        residuals,
        between,
        dropped_last: false,
    })
}

/// Checks caller-given closed data parameters: one per point, finite, in `[0, 1)`,
/// non-decreasing.
fn check_closed_parameters(params: &[f64], n_points: usize) -> Result<(), FitError> {
    if params.len() != n_points {
        let index = params.len().min(n_points);
        return Err(FitError::Parameter {
            index,
            value: params.get(index).copied().unwrap_or(f64::NAN),
            why: "there must be one data parameter per point",
        });
    }
    for (index, &value) in params.iter().enumerate() {
        let why = if !value.is_finite() {
            "not a finite number"
        } else if !(0.0..1.0).contains(&value) {
            "outside one period [0, 1) of the closed curve"
        } else if index > 0 && value < params[index - 1] {
            "smaller than the one before: data parameters must not decrease"
        } else {
            continue;
        };
        return Err(FitError::Parameter { index, value, why });
    }
    Ok(())
}
