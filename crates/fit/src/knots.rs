//! Knot placement for a fit of `n + 1` control points of degree `p` to `m + 1` data
//! parameters `t_0 = 0 < ... < t_m = 1`: the clamped knot vector
//! `{0 (p + 1 times), u_{p+1}, ..., u_n, 1 (p + 1 times)}` with interior knots
//!
//! * [`KnotPlacement::Uniform`]: `u_{p+j} = j / (n - p + 1)`, `j = 1 .. n - p`, whatever the
//!   data (the paper's choice in Sec. 6.1, and the default);
//! * [`KnotPlacement::Average`]: from the data parameters, so that every knot span holds
//!   data. With `n < m` (approximation, The NURBS Book eq. 9.68-9.69):
//!   `d = (m + 1) / (n - p + 1)`, `i = floor(j d)`, `α = j d - i`,
//!   `u_{p+j} = (1 - α) t_{i-1} + α t_i`; with `n = m` (interpolation, eq. 9.8):
//!   `u_{j+p} = (t_j + ... + t_{j+p-1}) / p`.
//!
//! Uniform knots need data in every span's neighbourhood: where the data parameters leave
//! a basis function without data the fit refuses with
//! [`FitError::Underdetermined`]. Averaged knots satisfy the
//! Schoenberg-Whitney condition by construction (The NURBS Book, Sec. 9.4.1).

use splinessm_geometry::KnotVector;

use crate::error::FitError;

/// Where the interior knots of a fitted B-spline go.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum KnotPlacement {
    /// Uniformly spaced interior knots `j / (n - p + 1)`. The default.
    #[default]
    Uniform,
    /// Averaged from the data parameters (The NURBS Book eq. 9.68-9.69; eq. 9.8 when there
    /// are as many points as control points).
    Average,
}

impl KnotPlacement {
    /// Both placements.
    pub const ALL: [KnotPlacement; 2] = [Self::Uniform, Self::Average];

    /// The command-line name: `"uniform"` or `"average"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Uniform => "uniform",
            Self::Average => "average",
        }
    }
}

/// Checks that `degree` and `n_control` make a clamped B-spline: `degree >= 1` and
/// `n_control >= degree + 1`.
pub(crate) fn check_degree(degree: usize, n_control: usize) -> Result<(), FitError> {
    if degree == 0 {
        return Err(FitError::ZeroDegree);
    }
    if n_control < degree + 1 {
        return Err(FitError::DegreeTooHigh { degree, n_control });
    }
    Ok(())
}

/// The clamped knot vector on `[0, 1]` of `n_control` basis functions of degree `degree`
/// for the data parameters `params` (increasing, from 0 to 1; only
/// [`KnotPlacement::Average`] reads them).
///
/// ```
/// use splinessm_fit::{fit_knots, KnotPlacement};
/// let t = [0.0, 0.1, 0.2, 0.6, 0.8, 1.0];
/// let uniform = fit_knots(2, 4, &t, KnotPlacement::Uniform).unwrap();
/// assert_eq!(uniform.knots(), &[0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]);
/// // m = 5, n = 3: d = 6 / 2 = 3, so u_3 = t_2 (i = 3, alpha = 0).
/// let average = fit_knots(2, 4, &t, KnotPlacement::Average).unwrap();
/// assert_eq!(average.knots(), &[0.0, 0.0, 0.0, 0.2, 1.0, 1.0, 1.0]);
/// ```
///
/// # Errors
/// [`FitError::ZeroDegree`], [`FitError::DegreeTooHigh`]; for `Average`,
/// [`FitError::TooFewPoints`] when there are fewer parameters than control points and
/// [`FitError::Knots`] if the averaged knots are not a valid knot vector.
pub fn fit_knots(
    degree: usize,
    n_control: usize,
    params: &[f64],
    placement: KnotPlacement,
) -> Result<KnotVector, FitError> {
    check_degree(degree, n_control)?;
    let p = degree;
    let n = n_control - 1;
    let interior: Vec<f64> = match placement {
        KnotPlacement::Uniform => {
            let spans = (n - p + 1) as f64;
            (1..=n - p).map(|j| j as f64 / spans).collect()
        }
        KnotPlacement::Average => {
            if params.len() < n_control {
                return Err(FitError::TooFewPoints {
                    n_points: params.len(),
                    n_control,
                });
            }
            let m = params.len() - 1;
            let t = params;
            if n == m {
                (1..=n - p)
                    .map(|j| t[j..j + p].iter().sum::<f64>() / p as f64)
                    .collect()
            } else {
                let d = (m + 1) as f64 / (n - p + 1) as f64;
                (1..=n - p)
                    .map(|j| {
                        let jd = j as f64 * d;
                        let i = (jd.floor() as usize).clamp(1, m);
                        let alpha = jd - i as f64;
                        (1.0 - alpha) * t[i - 1] + alpha * t[i]
                    })
                    .collect()
            }
        }
    };
    let mut knots = vec![0.0; p + 1];
    knots.extend(interior);
    knots.extend(std::iter::repeat_n(1.0, p + 1));
    Ok(KnotVector::try_new(p, knots)?)
}
