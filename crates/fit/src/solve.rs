//! The linear least-squares problem of a fit along one parameter direction.
//!
//! With the collocation matrix `A[j][i] = N_{i,p}(t_j)` (`m + 1` data parameters, `n + 1`
//! basis functions) and the data `B` (one row per point, one column per coordinate, or per
//! coordinate of every point of a grid line), the fit is
//!
//! ```text
//! min_X |A X - B|_F^2 = sum_j |Q_j - S(t_j)|^2          (Li & Qian, Sec. 6.1)
//! ```
//!
//! solved by a Householder QR factorization of `A` (faer), never by forming the normal
//! equations `A^T A X = A^T B`, whose condition number is the square of `A`'s. The
//! solution satisfies them all the same: the residual is orthogonal to the columns of `A`.
//!
//! With end interpolation the end control points are eliminated (The NURBS Book eq.
//! 9.63-9.67): `X_0 = B_0`, `X_n = B_m`, and the interior ones solve
//! `min |A_{:,1..n} X' - (B - A_{:,0} B_0 - A_{:,n} B_m)|`. A clamped B-spline's basis is exact at
//! its ends (`N_0(0) = N_n(1) = 1`), so the fitted shape passes through the end points
//! exactly.
//!
//! Before solving, the Schoenberg-Whitney condition is checked: the problem has a unique
//! solution iff there are data parameters `t_{j_0} < t_{j_1} < ... ` with `N_i(t_{j_i}) > 0`
//! for every unknown `i`. A greedy scan finds them (the supports' ends grow with `i`), and
//! the first basis function left without data is named in the error.

use faer::linalg::solvers::SolveLstsq;
use faer::{Mat, MatRef};
use splinessm_geometry::KnotVector;

use crate::error::FitError;

/// Checks caller-given data parameters: as many as `n_points`, finite, non-decreasing, in the
/// knot domain, and (with end interpolation) starting and ending at the domain's ends.
pub(crate) fn check_parameters(
    params: &[f64],
    n_points: usize,
    knots: &KnotVector,
    interpolate_ends: bool,
) -> Result<(), FitError> {
    if params.len() != n_points {
        let index = params.len().min(n_points);
        return Err(FitError::Parameter {
            index,
            value: params.get(index).copied().unwrap_or(f64::NAN),
            why: "there must be one data parameter per point",
        });
    }
    let (a, b) = knots.domain();
    for (index, &value) in params.iter().enumerate() {
        let why = if !value.is_finite() {
            "not a finite number"
        } else if value < a || value > b {
            "outside the knot domain"
        } else if index > 0 && value < params[index - 1] {
            "smaller than the one before: data parameters must not decrease"
        } else {
            continue;
        };
        return Err(FitError::Parameter { index, value, why });
    }
    if interpolate_ends {
        let last = params.len() - 1;
        if params[0] != a {
            let why = "not the start of the knot domain, which end interpolation needs";
            return Err(FitError::Parameter {
                index: 0,
                value: params[0],
                why,
            });
        }
        if params[last] != b {
            let why = "not the end of the knot domain, which end interpolation needs";
            return Err(FitError::Parameter {
                index: last,
                value: params[last],
                why,
            });
        }
    }
    Ok(())
}

/// The collocation matrix `A[j][i] = N_{i,p}(t_j)`.
pub(crate) fn collocation(knots: &KnotVector, params: &[f64]) -> Mat<f64> {
    let p = knots.degree();
    let mut a = Mat::zeros(params.len(), knots.n_basis());
    for (j, &t) in params.iter().enumerate() {
        let (span, basis) = knots.basis(t);
        for (k, &value) in basis.iter().enumerate() {
            a[(j, span - p + k)] = value;
        }
    }
    a
}

/// Checks the Schoenberg-Whitney condition for the unknowns `first..=last` of `A`.
fn check_schoenberg_whitney(
    a: MatRef<'_, f64>,
    knots: &KnotVector,
    params: &[f64],
    first: usize,
    last: usize,
) -> Result<(), FitError> {
    let p = knots.degree();
    let mut j = 0;
    let mut previous: Option<f64> = None;
    for i in first..=last {
        while j < params.len() && !(a[(j, i)] > 0.0 && previous.is_none_or(|t| params[j] > t)) {
            j += 1;
        }
        if j == params.len() {
            let u = knots.knots();
            return Err(FitError::Underdetermined {
                index: i,
                start: u[i],
                end: u[i + p + 1],
            });
        }
        previous = Some(params[j]);
        j += 1;
    }
    Ok(())
}

/// The solution of a least-squares problem: the control rows and the condition number
/// `sigma_max / sigma_min` of the matrix of the free unknowns (1 when there are none).
pub(crate) struct Solution {
    pub(crate) x: Mat<f64>,
    pub(crate) condition: f64,
}

/// Solves `min |A X - B|_F` (`B`: one row per data parameter) for the control rows `X`
/// (one row per basis function), eliminating the end rows when `interpolate_ends`.
///
/// # Errors
/// [`FitError::TooFewPoints`], [`FitError::Underdetermined`] or [`FitError::Singular`].
pub(crate) fn least_squares(
    knots: &KnotVector,
    params: &[f64],
    b: MatRef<'_, f64>,
    interpolate_ends: bool,
) -> Result<Solution, FitError> {
    let n_control = knots.n_basis();
    let m1 = params.len();
    if m1 < n_control {
        return Err(FitError::TooFewPoints {
            n_points: m1,
            n_control,
        });
    }
    let a = collocation(knots, params);
    let n = n_control - 1;
    let (first, last) = if interpolate_ends { (1, n - 1) } else { (0, n) };
    let mut x = Mat::zeros(n_control, b.ncols());
    let mut rhs = b.to_owned();
    if interpolate_ends {
        for c in 0..b.ncols() {
            x[(0, c)] = b[(0, c)];
            x[(n, c)] = b[(m1 - 1, c)];
        }
        for j in 0..m1 {
            for c in 0..b.ncols() {
                rhs[(j, c)] -= a[(j, 0)] * x[(0, c)] + a[(j, n)] * x[(n, c)];
            }
        }
        if n < 2 {
            return Ok(Solution { x, condition: 1.0 });
        }
    }
    check_schoenberg_whitney(a.as_ref(), knots, params, first, last)?;
    let unknowns = a.get(.., first..last + 1);
    let qr = unknowns.qr();
    check_rank(qr.thin_R(), first, m1)?;
    let solved = qr.solve_lstsq(&rhs);
    for i in 0..solved.nrows() {
        for c in 0..b.ncols() {
            x[(first + i, c)] = solved[(i, c)];
        }
    }
    Ok(Solution {
        x,
        condition: condition(unknowns),
    })
}

/// `sigma_max / sigma_min` of `a` (infinite if the SVD fails or `sigma_min` is 0).
pub(crate) fn condition(a: MatRef<'_, f64>) -> f64 {
    match a.singular_values() {
        Ok(s) if !s.is_empty() => {
            let max = s.iter().copied().fold(0.0, f64::max);
            let min = s.iter().copied().fold(f64::INFINITY, f64::min);
            if min > 0.0 {
                max / min
            } else {
                f64::INFINITY
            }
        }
        _ => f64::INFINITY,
    }
}

/// Refuses a numerically rank-deficient `R`: `|R_ii| <= eps * rows * max |R_jj|`.
pub(crate) fn check_rank(r: MatRef<'_, f64>, first: usize, rows: usize) -> Result<(), FitError> {
    let size = r.nrows().min(r.ncols());
    let diag: Vec<f64> = (0..size).map(|i| r[(i, i)].abs()).collect();
    let largest = diag.iter().copied().fold(0.0, f64::max);
    let tol = f64::EPSILON * rows.max(size) as f64 * largest;
    match diag.iter().position(|&d| d.is_nan() || d <= tol) {
        Some(i) => Err(FitError::Singular {
            index: first + i,
            pivot: diag[i],
            largest,
        }),
        None => Ok(()),
    }
}
