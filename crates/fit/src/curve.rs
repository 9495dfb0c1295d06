//! Least-squares fit of a clamped B-spline curve to an ordered point set, in any dimension
//! (Li & Qian, Sec. 6.1; The NURBS Book, Sec. 9.4.1):
//!
//! ```text
//! min_{P_0..P_n} sum_j |Q_j - S(t_j)|^2,    S(u) = sum_i N_{i,p}(u) P_i
//! ```
//!
//! in three steps: data parameters `t_j` ([`crate::parameterize`]), knots
//! ([`crate::knots`]), control points (the linear least-squares problem of
//! `solve.rs`, by QR). No smoothing term is added: with the defaults (chord length,
//! uniform knots) this is exactly the textbook problem, so that a result can be
//! reproduced anywhere. The fitting error is reported as [`Residuals`] at the data
//! parameters, the quantity minimized.

use faer::Mat;
use splinessm_geometry::{BSplineCurve, KnotVector};

use crate::data::{check_points, distance};
use crate::error::FitError;
use crate::knots::{check_degree, fit_knots, KnotPlacement};
use crate::parameterize::{parameters, Parameterization};
use crate::solve::{check_parameters, least_squares};

/// What to fit: degree, number of control points, parameterization, knots, ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct CurveFitOptions {
    /// Degree `p` (default 3).
    pub degree: usize,
    /// Number of control points `n + 1` (default 10).
    pub n_control: usize,
    /// How data parameters are spaced (default chord length).
    pub parameterization: Parameterization,
    /// Where the interior knots go (default uniform).
    pub knots: KnotPlacement,
    /// Make the curve pass through the first and the last point exactly (default no).
    pub interpolate_ends: bool,
}

impl Default for CurveFitOptions {
    fn default() -> Self {
        Self {
            degree: 3,
            n_control: 10,
            parameterization: Parameterization::ChordLength,
            knots: KnotPlacement::Uniform,
            interpolate_ends: false,
        }
    }
}

/// The fitting error of one shape: distances `|Q_j - S(t_j)|` at the data parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Residuals {
    /// `sqrt(sum_j |Q_j - S(t_j)|^2 / N)`.
    pub rms: f64,
    /// `max_j |Q_j - S(t_j)|`.
    pub max: f64,
    /// The point `j` of the largest distance (the first one, on ties).
    pub worst: usize,
    /// The number of points `N`.
    pub n_points: usize,
}

impl Residuals {
    /// The residuals of `fitted[j]` against `points[j]`.
    pub(crate) fn of(points: &[Vec<f64>], fitted: impl Iterator<Item = Vec<f64>>) -> Self {
        let (mut sum, mut max, mut worst) = (0.0, 0.0, 0);
        for (j, (q, s)) in points.iter().zip(fitted).enumerate() {
            let d = distance(q, &s);
            sum += d * d;
            if d > max {
                max = d;
                worst = j;
            }
        }
        Self {
            rms: (sum / points.len() as f64).sqrt(),
            max,
            worst,
            n_points: points.len(),
        }
    }
}

/// A fitted curve with its data parameters and its fitting error.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveFit {
    /// The fitted B-spline, on `[0, 1]`.
    pub curve: BSplineCurve,
    /// The data parameter `t_j` of each point.
    pub parameters: Vec<f64>,
    /// The fitting error.
    pub residuals: Residuals,
    /// The condition number `sigma_max / sigma_min` of the collocation matrix of the free
    /// control points. Large values (say above 1e4) mean control points that the data
    /// barely determine: the curve can swing far from the data between the points, which
    /// the residuals at the points do not show. Fewer control points or averaged knots
    /// bring it down.
    pub condition: f64,
    /// The largest distance from the curve between two consecutive data parameters
    /// `t_j < u < t_{j+1}` to the segment `Q_j Q_{j+1}` ([`BETWEEN_SAMPLES`] samples per
    /// interval). Near the residuals (or the sagitta of the data polygon) for a sound
    /// fit; far above them when too many control points let the curve swing between the
    /// points, which the residuals at the points cannot show.
    pub between: f64,
}

/// Samples per interval `(t_j, t_{j+1})` of [`CurveFit::between`] (interior ones).
pub const BETWEEN_SAMPLES: usize = 8;

/// [`CurveFit::between`] of the curve `point` on `points` at `params`: the largest
/// distance from `point(u)`, `t_j < u < t_{j+1}`, to the segment `Q_j Q_{j+1}`; with
/// `closing`, also from `point(u)`, `t_{N-1} < u < closing`, to the segment `Q_{N-1} Q_0`.
pub(crate) fn between(
    point: impl Fn(f64) -> Vec<f64>,
    points: &[Vec<f64>],
    params: &[f64],
    closing: Option<f64>,
) -> f64 {
    let n = points.len();
    let mut worst: f64 = 0.0;
    let mut interval = |a: f64, b: f64, qa: &[f64], qb: &[f64]| {
        if b <= a {
            return;
        }
        for k in 1..BETWEEN_SAMPLES {
            let u = a + (b - a) * k as f64 / BETWEEN_SAMPLES as f64;
            worst = worst.max(segment_distance(&point(u), qa, qb));
        }
    };
    for j in 0..n.saturating_sub(1) {
        interval(params[j], params[j + 1], &points[j], &points[j + 1]);
    }
    if let (Some(end), true) = (closing, n > 0) {
        interval(params[n - 1], end, &points[n - 1], &points[0]);
    }
    worst
}

/// The distance from `x` to the segment `a b`.
fn segment_distance(x: &[f64], a: &[f64], b: &[f64]) -> f64 {
    let ab: Vec<f64> = a.iter().zip(b).map(|(a, b)| b - a).collect();
    let len2: f64 = ab.iter().map(|v| v * v).sum();
    let s = if len2 > 0.0 {
        let dot: f64 = x
            .iter()
            .zip(a)
            .zip(&ab)
            .map(|((x, a), d)| (x - a) * d)
            .sum();
        (dot / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let closest: Vec<f64> = a.iter().zip(&ab).map(|(a, d)| a + s * d).collect();
    distance(x, &closest)
}

/// Fits a clamped B-spline curve to ordered points (each a slice of `dim` coordinates).
///
/// ```
/// use splinessm_fit::{fit_curve, CurveFitOptions, Parameterization};
/// // Eleven points on the parabola y = x^2: a quadratic reproduces it.
/// let pts: Vec<Vec<f64>> = (0..=10).map(|j| { let x = j as f64 / 10.0; vec![x, x * x] }).collect();
/// let options = CurveFitOptions {
///     degree: 2,
///     n_control: 4,
///     parameterization: Parameterization::Uniform,
///     ..CurveFitOptions::default()
/// };
/// let fit = fit_curve(&pts, &options).unwrap();
/// assert!(fit.residuals.max < 1e-14);
/// assert_eq!(fit.residuals.n_points, 11);
/// // A repeated point has a zero chord: refused, naming both points.
/// let mut twice = pts.clone();
/// twice.insert(3, pts[3].clone());
/// let err = fit_curve(&twice, &CurveFitOptions { degree: 2, n_control: 4, ..CurveFitOptions::default() });
/// assert!(matches!(err, Err(splinessm_fit::FitError::RepeatedPoint { previous: 3, index: 4, .. })));
/// ```
///
/// # Errors
/// [`FitError`] for bad points (empty, ragged, NaN), a degree of 0 or too high for the
/// control points, fewer points than control points, repeated consecutive points (chord
/// length and centripetal), or data that leave a control point undetermined.
pub fn fit_curve(points: &[Vec<f64>], options: &CurveFitOptions) -> Result<CurveFit, FitError> {
    check_points(points)?;
    check_degree(options.degree, options.n_control)?;
    if points.len() < options.n_control {
        return Err(FitError::TooFewPoints {
            n_points: points.len(),
            n_control: options.n_control,
        });
    }
    let t = parameters(points, options.parameterization)?;
    let knots = fit_knots(options.degree, options.n_control, &t, options.knots)?;
    fit_curve_with(points, &t, &knots, options.interpolate_ends)
}

/// Fits the control points of a B-spline on the given knots to points at the given data
/// parameters (one per point, non-decreasing, in the knot domain; with `interpolate_ends`,
/// the first and last at the domain's ends).
///
/// ```
/// use splinessm_fit::fit_curve_with;
/// use splinessm_geometry::{BSplineCurve, KnotVector};
/// // Samples of a known cubic B-spline at known parameters give back its control points.
/// let knots = KnotVector::uniform(3, 6).unwrap();
/// let control: Vec<Vec<f64>> = (0..6).map(|i| vec![i as f64, ((i * 7) % 4) as f64]).collect();
/// let truth = BSplineCurve::try_new(knots.clone(), &control).unwrap();
/// let t: Vec<f64> = (0..25).map(|j| j as f64 / 24.0).collect();
/// let pts: Vec<Vec<f64>> = t.iter().map(|&u| truth.point(u)).collect();
/// let fit = fit_curve_with(&pts, &t, &knots, false).unwrap();
/// for (a, b) in fit.curve.control_points().iter().zip(&control) {
///     assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12);
/// }
/// assert!(fit.residuals.rms < 1e-13 && fit.condition >= 1.0);
/// // One parameter per point.
/// assert!(fit_curve_with(&pts, &t[1..], &knots, false).is_err());
/// ```
///
/// # Errors
/// As [`fit_curve`], and [`FitError::Parameter`] for bad parameters.
pub fn fit_curve_with(
    points: &[Vec<f64>],
    params: &[f64],
    knots: &KnotVector,
    interpolate_ends: bool,
) -> Result<CurveFit, FitError> {
    let dim = check_points(points)?;
    check_parameters(params, points.len(), knots, interpolate_ends)?;
    let b = Mat::from_fn(points.len(), dim, |j, c| points[j][c]);
    let solution = least_squares(knots, params, b.as_ref(), interpolate_ends)?;
    let x = solution.x;
    let control: Vec<f64> = (0..x.nrows())
        .flat_map(|i| (0..dim).map(move |c| (i, c)))
        .map(|(i, c)| x[(i, c)])
        .collect();
    let curve = BSplineCurve::from_flat(knots.clone(), dim, control)?;
    let residuals = Residuals::of(points, params.iter().map(|&t| curve.point(t)));
    let between = between(|u| curve.point(u), points, params, None);
    Ok(CurveFit {
        between,
        curve,
        parameters: params.to_vec(),
        residuals,
        condition: solution.condition,
    })
}
