//! Data parameterization: the parameter `t_j` in `[0, 1]` at which the fitted B-spline
//! should pass near data point `Q_j` (the paper's Fig. 4; The NURBS Book, eq. 9.3-9.6).
//!
//! With `m + 1` points and `Δ_j = |Q_j - Q_{j-1}|^e`,
//!
//! ```text
//! t_0 = 0,   t_j = t_{j-1} + Δ_j / (Δ_1 + ... + Δ_m),   t_m = 1
//! ```
//!
//! | [`Parameterization`] | `e` | Fig. 4 |
//! |---|---|---|
//! | `Uniform` (equidistant) | 0: `t_j = j / m` | (b) |
//! | `ChordLength` | 1 (eq. 9.5) | (c) |
//! | `Centripetal` | 1/2 (eq. 9.6) | (d) |
//!
//! Chord length approximates arc length: the paper's Sec. 6.1 shows that only with it does
//! the covariance of the fitted shapes not depend on how the points were sampled.
//!
//! For a grid of points ([`grid_parameters`], The NURBS Book Sec. 9.2.5 and 9.4.1) every
//! line along `u` gets its own parameters and the `u`-parameters are their average (eq.
//! 9.18); lines of length zero (a degenerate edge, such as a pole) are left out of the
//! average, as in the book's algorithm A9.3. The same holds along `v`.

use crate::data::{check_points, distance};
use crate::error::FitError;

/// How data parameters are spaced (Fig. 4 of the paper).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Parameterization {
    /// Equidistant: `t_j = j / m`, whatever the points.
    Uniform,
    /// Chord length: `Δt_j ∝ |Q_j - Q_{j-1}|` (The NURBS Book eq. 9.5). The default.
    #[default]
    ChordLength,
    /// Centripetal: `Δt_j ∝ sqrt|Q_j - Q_{j-1}|` (Lee 1989; The NURBS Book eq. 9.6).
    Centripetal,
}

impl Parameterization {
    /// The three methods, in the paper's order (Fig. 5: equidistant, chord, centripetal).
    pub const ALL: [Parameterization; 3] = [Self::Uniform, Self::ChordLength, Self::Centripetal];

    /// The command-line name: `"uniform"`, `"chord"` or `"centripetal"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Uniform => "uniform",
            Self::ChordLength => "chord",
            Self::Centripetal => "centripetal",
        }
    }

    /// `Δ_j` for a chord of length `chord`.
    pub(crate) fn step(self, chord: f64) -> f64 {
        match self {
            Self::Uniform => 1.0,
            Self::ChordLength => chord,
            Self::Centripetal => chord.sqrt(),
        }
    }
}

/// The data parameters `t_0 = 0 < t_1 < ... < t_m = 1` of an ordered point set (a single
/// point gets `[0]`).
///
/// ```
/// use splinessm_fit::{parameters, Parameterization};
/// let pts = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![1.0, 3.0]];
/// assert_eq!(parameters(&pts, Parameterization::Uniform).unwrap(), vec![0.0, 0.5, 1.0]);
/// assert_eq!(parameters(&pts, Parameterization::ChordLength).unwrap(), vec![0.0, 0.25, 1.0]);
/// let c = parameters(&pts, Parameterization::Centripetal).unwrap();
/// assert!((c[1] - 1.0 / (1.0 + 3f64.sqrt())).abs() < 1e-15);
/// ```
///
/// # Errors
/// [`FitError::Empty`], [`FitError::Ragged`] or [`FitError::NotFinite`] for bad points;
/// [`FitError::RepeatedPoint`] when two consecutive points are equal and the method is chord
/// length or centripetal; [`FitError::Parameter`] when they are so close that their
/// parameters round to one.
pub fn parameters(points: &[Vec<f64>], method: Parameterization) -> Result<Vec<f64>, FitError> {
    check_points(points)?;
    let m = points.len() - 1;
    if m == 0 {
        return Ok(vec![0.0]);
    }
    if method == Parameterization::Uniform {
        return Ok(uniform(m + 1));
    }
    let mut t = Vec::with_capacity(m + 1);
    t.push(0.0);
    let mut sum = 0.0;
    for j in 1..=m {
        let chord = distance(&points[j - 1], &points[j]);
        if chord == 0.0 {
            return Err(repeated(points, j));
        }
        sum += method.step(chord);
        t.push(sum);
    }
    for value in t.iter_mut() {
        *value /= sum;
    }
    t[m] = 1.0;
    if let Some(index) = (1..=m).find(|&j| t[j] <= t[j - 1]) {
        return Err(FitError::Parameter {
            index,
            value: t[index],
            why: "equal to the one before: points this close are not told apart by their \
                  chord lengths against the whole length",
        });
    }
    Ok(t)
}

/// `t_j = j / (n - 1)`, `j = 0 .. n` (`[0]` for `n = 1`).
fn uniform(n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![0.0; n];
    }
    let last = (n - 1) as f64;
    let mut t: Vec<f64> = (0..n).map(|j| j as f64 / last).collect();
    t[n - 1] = 1.0;
    t
}

fn repeated(points: &[Vec<f64>], index: usize) -> FitError {
    FitError::RepeatedPoint {
        previous: index - 1,
        index,
        point: points[index].clone(),
    }
}

/// The `u`- and `v`-parameters of an `nu x nv` grid of points, u-major (point `i * nv + j`
/// sits at `(u_i, v_j)`), each averaged over the grid lines of that direction (see the
/// module docs).
///
/// ```
/// use splinessm_fit::{grid_parameters, Parameterization};
/// // A 3 x 2 grid, rows at x = 0, 1, 3 and columns at y = 0, 1.
/// let pts: Vec<Vec<f64>> = [0.0, 1.0, 3.0]
///     .iter()
///     .flat_map(|&x| [0.0, 1.0].map(|y| vec![x, y]))
///     .collect();
/// let (u, v) = grid_parameters(&pts, 3, 2, Parameterization::ChordLength).unwrap();
/// assert_eq!(u, vec![0.0, 1.0 / 3.0, 1.0]);
/// assert_eq!(v, vec![0.0, 1.0]);
/// ```
///
/// # Errors
/// As [`parameters`] for bad points; [`FitError::Grid`] when `nu * nv` is not the number
/// of points; [`FitError::DegenerateGrid`] when every line along a direction has length
/// zero; [`FitError::RepeatedGridLine`] when two consecutive lines coincide on every line.
pub fn grid_parameters(
    points: &[Vec<f64>],
    nu: usize,
    nv: usize,
    method: Parameterization,
) -> Result<(Vec<f64>, Vec<f64>), FitError> {
    check_points(points)?;
    if nu.checked_mul(nv) != Some(points.len()) {
        return Err(FitError::Grid {
            nu,
            nv,
            len: points.len(),
        });
    }
    if method == Parameterization::Uniform {
        return Ok((uniform(nu), uniform(nv)));
    }
    // Along u: line j holds points (i, j), i = 0 .. nu.
    let u = averaged(nu, nv, |i, j| &points[i * nv + j], method, "u")?;
    let v = averaged(nv, nu, |j, i| &points[i * nv + j], method, "v")?;
    Ok((u, v))
}

/// Parameters of `n` points along each of `lines` lines (`point(k, line)`), averaged over
/// the lines of nonzero length.
fn averaged<'a>(
    n: usize,
    lines: usize,
    point: impl Fn(usize, usize) -> &'a Vec<f64>,
    method: Parameterization,
    direction: &'static str,
) -> Result<Vec<f64>, FitError> {
    if n <= 1 {
        return Ok(vec![0.0; n]);
    }
    let mut t = vec![0.0; n];
    let mut used = 0usize;
    let mut cumulative = vec![0.0; n];
    for line in 0..lines {
        for k in 1..n {
            let chord = distance(point(k - 1, line), point(k, line));
            cumulative[k] = cumulative[k - 1] + method.step(chord);
        }
        let total = cumulative[n - 1];
        if total == 0.0 {
            continue;
        }
        used += 1;
        for k in 1..n {
            t[k] += cumulative[k] / total;
        }
    }
    if used == 0 {
        return Err(FitError::DegenerateGrid { direction });
    }
    for value in t.iter_mut() {
        *value /= used as f64;
    }
    t[0] = 0.0;
    t[n - 1] = 1.0;
    if let Some(k) = (1..n).find(|&k| t[k] <= t[k - 1]) {
        return Err(FitError::RepeatedGridLine {
            direction,
            previous: k - 1,
            index: k,
        });
    }
    Ok(t)
}
