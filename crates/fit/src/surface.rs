//! Least-squares fit of a clamped tensor-product B-spline surface to an `nu x nv` grid of
//! points `Q_kl` (The NURBS Book, Sec. 9.4.1 and 9.2.5):
//!
//! ```text
//! min_P sum_k sum_l |Q_kl - S(u_k, v_l)|^2,    S(u, v) = sum_i sum_j N_i(u) N_j(v) P_ij
//! ```
//!
//! With the collocation matrices `A_u`, `A_v` this is `min |A_u P A_v^T - Q|_F`, whose
//! solution is `P = A_u^+ Q (A_v^+)^T`: fit every column of the grid along `u` (one QR of
//! `A_u` for all of them), then every row of the result along `v`. The two passes of curve
//! fits are the exact tensor-product least-squares solution, not an approximation of it.
//!
//! The data parameters are averaged across the grid lines ([`crate::grid_parameters`]), so
//! that every column shares the `u_k` and every row the `v_l`, as a tensor product needs.
//!
//! With end interpolation both passes eliminate their end control points: the four corner
//! points are interpolated exactly, and each boundary curve is the end-interpolating
//! least-squares fit of its boundary row or column of points.

use faer::Mat;
use splinessm_geometry::{BSplineSurface, KnotVector};

use crate::curve::{CurveFitOptions, Residuals};
use crate::data::check_points;
use crate::error::FitError;
use crate::knots::{check_degree, fit_knots, KnotPlacement};
use crate::parameterize::{grid_parameters, Parameterization};
use crate::solve::{check_parameters, least_squares};

/// What to fit along each direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SurfaceFitOptions {
    /// Degrees `(p, q)` along `u` and `v` (default `(3, 3)`).
    pub degree: (usize, usize),
    /// Control points `(nu, nv)` along `u` and `v` (default `(10, 10)`).
    pub n_control: (usize, usize),
    /// How data parameters are spaced (default chord length, averaged across lines).
    pub parameterization: Parameterization,
    /// Where the interior knots go (default uniform).
    pub knots: KnotPlacement,
    /// Interpolate the corners (and fit the boundaries with interpolated ends).
    pub interpolate_ends: bool,
}

impl Default for SurfaceFitOptions {
    fn default() -> Self {
        Self::from(CurveFitOptions::default())
    }
}

impl From<CurveFitOptions> for SurfaceFitOptions {
    /// The curve options in both directions.
    fn from(c: CurveFitOptions) -> Self {
        Self {
            degree: (c.degree, c.degree),
            n_control: (c.n_control, c.n_control),
            parameterization: c.parameterization,
            knots: c.knots,
            interpolate_ends: c.interpolate_ends,
        }
    }
}

/// A fitted surface with its data parameters and its fitting error.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceFit {
    /// The fitted surface, on `[0, 1]^2`.
    pub surface: BSplineSurface,
    /// The data parameters `u_k` of the grid's rows.
    pub u: Vec<f64>,
    /// The data parameters `v_l` of the grid's columns.
    pub v: Vec<f64>,
    /// The fitting error over all `nu * nv` points.
    pub residuals: Residuals,
    /// The condition number of the tensor-product least-squares matrix `A_u (x) A_v`, the
    /// product of the two directions' (see [`crate::CurveFit::condition`]).
    pub condition: f64,
    /// The largest distance, inside the grid's cells, from the surface to the bilinear
    /// interpolant of the cell's four points (at `(a, b)` in `{1/4, 1/2, 3/4}^2` of every
    /// cell): the surface's [`crate::CurveFit::between`].
    pub between: f64,
}

/// [`SurfaceFit::between`] of `surface` on the grid `points` at `(u, v)`.
fn between(surface: &BSplineSurface, points: &[Vec<f64>], u: &[f64], v: &[f64]) -> f64 {
    let nv = v.len();
    let q = |k: usize, l: usize| &points[k * nv + l];
    let mut worst: f64 = 0.0;
    for k in 0..u.len().saturating_sub(1) {
        for l in 0..nv.saturating_sub(1) {
            for a in [0.25, 0.5, 0.75] {
                for b in [0.25, 0.5, 0.75] {
                    let s =
                        surface.point(u[k] + a * (u[k + 1] - u[k]), v[l] + b * (v[l + 1] - v[l]));
                    let d: f64 = (0..s.len())
                        .map(|c| {
                            let bilinear = (1.0 - a) * (1.0 - b) * q(k, l)[c]
                                + (1.0 - a) * b * q(k, l + 1)[c]
                                + a * (1.0 - b) * q(k + 1, l)[c]
                                + a * b * q(k + 1, l + 1)[c];
                            (s[c] - bilinear).powi(2)
                        })
                        .sum::<f64>()
                        .sqrt();
                    worst = worst.max(d);
                }
            }
        }
    }
    worst
}

/// Tags an error with the direction it arose in.
fn along(direction: &'static str) -> impl Fn(FitError) -> FitError {
    move |e| match e {
        e @ (FitError::RepeatedGridLine { .. } | FitError::DegenerateGrid { .. }) => e,
        e => FitError::Along {
            direction,
            source: Box::new(e),
        },
    }
}

/// Fits a clamped tensor-product B-spline surface to an `nu x nv` grid of points, u-major
/// (point `k * nv + l` is `Q_kl`).
///
/// ```
/// use splinessm_fit::{fit_surface, Parameterization, SurfaceFitOptions};
/// // A 6 x 5 grid on the saddle z = x y: a bilinear patch reproduces it.
/// let pts: Vec<Vec<f64>> = (0..6)
///     .flat_map(|k| (0..5).map(move |l| {
///         let (x, y) = (k as f64 / 5.0, l as f64 / 4.0);
///         vec![x, y, x * y]
///     }))
///     .collect();
/// let options = SurfaceFitOptions {
///     degree: (1, 1),
///     n_control: (2, 2),
///     parameterization: Parameterization::Uniform,
///     ..SurfaceFitOptions::default()
/// };
/// let fit = fit_surface(&pts, 6, 5, &options).unwrap();
/// assert!(fit.residuals.max < 1e-14);
/// ```
///
/// # Errors
/// As [`crate::fit_curve`] along each direction (wrapped in [`FitError::Along`]), and
/// [`FitError::Grid`], [`FitError::DegenerateGrid`], [`FitError::RepeatedGridLine`].
pub fn fit_surface(
    points: &[Vec<f64>],
    nu: usize,
    nv: usize,
    options: &SurfaceFitOptions,
) -> Result<SurfaceFit, FitError> {
    check_points(points)?;
    let (p, q) = options.degree;
    let (cu, cv) = options.n_control;
    check_degree(p, cu).map_err(along("u"))?;
    check_degree(q, cv).map_err(along("v"))?;
    for (direction, n_points, n_control) in [("u", nu, cu), ("v", nv, cv)] {
        if n_points < n_control {
            return Err(along(direction)(FitError::TooFewPoints {
                n_points,
                n_control,
            }));
        }
    }
    let (u, v) = grid_parameters(points, nu, nv, options.parameterization)?;
    let knots_u = fit_knots(p, cu, &u, options.knots).map_err(along("u"))?;
    let knots_v = fit_knots(q, cv, &v, options.knots).map_err(along("v"))?;
    fit_surface_with(
        points,
        (nu, nv),
        [&u, &v],
        [&knots_u, &knots_v],
        options.interpolate_ends,
    )
}

/// Fits the control net of a surface on the given knots `[knots_u, knots_v]` to an
/// `nu x nv` grid of points at the given data parameters `[u, v]`.
///
/// ```
/// use splinessm_fit::fit_surface_with;
/// use splinessm_geometry::{BSplineSurface, KnotVector};
/// // A bi-quadratic surface of 4 x 3 control points, sampled on a 9 x 7 grid.
/// let (ku, kv) = (KnotVector::uniform(2, 4).unwrap(), KnotVector::uniform(2, 3).unwrap());
/// let net: Vec<Vec<Vec<f64>>> = (0..4)
///     .map(|i| (0..3).map(|j| vec![i as f64, j as f64, ((i + 2 * j) % 3) as f64]).collect())
///     .collect();
/// let truth = BSplineSurface::try_new(ku.clone(), kv.clone(), &net).unwrap();
/// let u: Vec<f64> = (0..9).map(|k| k as f64 / 8.0).collect();
/// let v: Vec<f64> = (0..7).map(|l| l as f64 / 6.0).collect();
/// let pts: Vec<Vec<f64>> = u.iter().flat_map(|&a| v.iter().map(move |&b| (a, b))).map(|(a, b)| truth.point(a, b)).collect();
/// let fit = fit_surface_with(&pts, (9, 7), [&u, &v], [&ku, &kv], false).unwrap();
/// assert_eq!(fit.surface.n_control(), (4, 3));
/// assert!(fit.residuals.max < 1e-12);
/// let (a, b) = (fit.surface.control_point(2, 1), truth.control_point(2, 1));
/// assert!(a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12));
/// ```
///
/// # Errors
/// As [`fit_surface`], and [`FitError::Parameter`] (wrapped in [`FitError::Along`]) for
/// bad parameters.
pub fn fit_surface_with(
    points: &[Vec<f64>],
    (nu, nv): (usize, usize),
    [u, v]: [&[f64]; 2],
    [knots_u, knots_v]: [&KnotVector; 2],
    interpolate_ends: bool,
) -> Result<SurfaceFit, FitError> {
    let dim = check_points(points)?;
    if nu.checked_mul(nv) != Some(points.len()) {
        return Err(FitError::Grid {
            nu,
            nv,
            len: points.len(),
        });
    }
    check_parameters(u, nu, knots_u, interpolate_ends).map_err(along("u"))?;
    check_parameters(v, nv, knots_v, interpolate_ends).map_err(along("v"))?;
    let (cu, cv) = (knots_u.n_basis(), knots_v.n_basis());
    // Pass 1, along u: column (l, c) of B holds coordinate c of the points Q_kl, k = 0..nu.
    let b = Mat::from_fn(nu, nv * dim, |k, lc| points[k * nv + lc / dim][lc % dim]);
    let pass_u = least_squares(knots_u, u, b.as_ref(), interpolate_ends).map_err(along("u"))?;
    let r = pass_u.x;
    // Pass 2, along v: column (i, c) holds coordinate c of R_il, l = 0..nv.
    let b2 = Mat::from_fn(nv, cu * dim, |l, ic| r[(ic / dim, l * dim + ic % dim)]);
    let pass_v = least_squares(knots_v, v, b2.as_ref(), interpolate_ends).map_err(along("v"))?;
    let x = pass_v.x;
    let control: Vec<f64> = (0..cu * cv * dim)
        .map(|flat| {
            let (i, j, c) = (flat / (cv * dim), (flat / dim) % cv, flat % dim);
            x[(j, i * dim + c)]
        })
        .collect();
    let surface =
        BSplineSurface::from_flat(knots_u.clone(), knots_v.clone(), dim, cu, cv, control)?;
    let fitted = (0..nu).flat_map(|k| {
        let surface = &surface;
        v.iter().map(move |&vl| surface.point(u[k], vl))
    });
    let residuals = Residuals::of(points, fitted);
    let between = between(&surface, points, u, v);
    Ok(SurfaceFit {
        between,
        surface,
        u: u.to_vec(),
        v: v.to_vec(),
        residuals,
        condition: pass_u.condition * pass_v.condition,
    })
}
