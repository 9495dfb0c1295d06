//! Closed outlines whose start points and orientations are arbitrary: one orientation for
//! a population ([`orient`]), and each outline's start point chosen with its rotation
//! ([`start_shifts`]), so that alignment does not depend on where each outline starts.
//!
//! A closed curve `C_i` started at `s_i` is `C_i(u + s_i)`; the shift is exact
//! ([`ClosedCurve::shifted`]). The shifts minimize, together with a rotation (and a scale),
//! the squared distance to a reference outline,
//! `min_{s, R, c} int |c R (C_i(u + s) - g_i) - Y(u)|^2 du`, with `g_i` the centroid. Over
//! the `K` shifts `s = j / K` of `K` uniform samples the best rotation's fit is
//! `max_R tr(R A_j)`, `A_j = sum_k x_{k+j} y_k^T` (the centred samples `x`, `y`): the
//! centroid and the size do not depend on the shift, so the largest trace is the best fit
//! with and without scale. The best `j` is refined by the parabola through its
//! neighbours. Like generalized Procrustes, the reference is the first outline, then the
//! mean of the shifted and rotated outlines, until the shifts stop changing; the first
//! outline keeps its start, as it keeps its orientation in [`crate::align`].

use faer::Mat;
use splinessm_geometry::{ClosedCurve, PeriodicKnots};

use crate::error::CovarianceError;

/// The uniform samples of one period on which start points are searched.
pub const START_SAMPLES: usize = 512;

/// Most rounds of the start-point search (reference, shifts, mean).
pub const START_ROUNDS: usize = 20;

/// Shifts on a grid of this many steps per knot span, where every outline has the same
/// uniform knots: the shifted outlines then share the knots of that grid, so their common
/// basis has at most this many times the knot spans of one outline, whatever the count of
/// outlines.
pub const SHIFT_STEPS_PER_SPAN: usize = 32;

/// What alignment does with closed planar outlines that run the other way round.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Orientation {
    /// Reverse the outlines that run against the others (by the sign of their enclosed
    /// area; the first outline's way where the counts tie) and say which (the default).
    #[default]
    Unify,
    /// Take the outlines as they run, and refuse a population whose outlines run both ways.
    Keep,
}

/// The outlines of one orientation: for planar outlines, those whose signed area
/// ([`ClosedCurve::signed_area`]) has the sign of the fewer (of the first outline's sign
/// on a tie) are reversed exactly ([`ClosedCurve::reversed`]). Returns the outlines and the
/// indices of those reversed. Outlines that are not planar, or enclose no area, are left
/// as they are.
///
/// # Errors
/// [`CovarianceError::Orientation`] under [`Orientation::Keep`] for outlines that run both
/// ways, naming the first of the minority.
pub fn orient(
    curves: Vec<ClosedCurve>,
    orientation: Orientation,
) -> Result<(Vec<ClosedCurve>, Vec<usize>), CovarianceError> {
    let signs: Vec<f64> = curves
        .iter()
        .map(|c| c.signed_area().map_or(0.0, f64::signum))
        .collect();
    let positive = signs.iter().filter(|s| **s > 0.0).count();
    let negative = signs.iter().filter(|s| **s < 0.0).count();
    if positive == 0 || negative == 0 {
        return Ok((curves, Vec::new()));
    }
    let first = signs.iter().copied().find(|s| *s != 0.0).unwrap_or(1.0);
    let keep = match positive.cmp(&negative) {
        std::cmp::Ordering::Greater => 1.0,
        std::cmp::Ordering::Less => -1.0,
        std::cmp::Ordering::Equal => first,
    };
    let against: Vec<usize> = (0..curves.len()).filter(|&i| signs[i] == -keep).collect();
    if orientation == Orientation::Keep {
        return Err(CovarianceError::Orientation {
            shape: against[0],
            against: against.len(),
            shapes: curves.len(),
        });
    }
    let curves = curves
        .into_iter()
        .enumerate()
        .map(|(i, c)| if signs[i] == -keep { c.reversed() } else { c })
        .collect();
    Ok((curves, against))
}

/// `K` uniform samples `C(k / K + s)` of one period, flat (`dim` a sample), centred.
fn centred_samples(curve: &ClosedCurve, k: usize, s: f64) -> Vec<f64> {
    let dim = curve.dim();
    let mut out = Vec::with_capacity(k * dim);
    for j in 0..k {
        out.extend(curve.point(j as f64 / k as f64 + s));
    }
    let mut centroid = vec![0.0; dim];
    for x in out.chunks(dim) {
        centroid.iter_mut().zip(x).for_each(|(c, v)| *c += v);
    }
    centroid.iter_mut().for_each(|c| *c /= k as f64);
    for x in out.chunks_mut(dim) {
        x.iter_mut().zip(&centroid).for_each(|(v, c)| *v -= c);
    }
    out
}

/// `max_R tr(R A)` over rotations `R` for the `dim x dim` matrix `A` (row-major), and the
/// maximizing `R`.
fn best_rotation(a: &[f64], dim: usize) -> Result<(f64, Vec<f64>), CovarianceError> {
    match dim {
        1 => Ok((a[0], vec![1.0])),
        2 => {
            // R = [[c, -s], [s, c]]: tr(R A) = c (a11 + a22) + s (a12 - a21).
            let (x, y) = (a[0] + a[3], a[1] - a[2]);
            let r = x.hypot(y);
            let (c, s) = if r > 0.0 { (x / r, y / r) } else { (1.0, 0.0) };
            Ok((r, vec![c, -s, s, c]))
        }
        _ => {
            let m = Mat::from_fn(dim, dim, |i, j| a[i * dim + j]);
            let svd = m.svd().map_err(|_| {
                CovarianceError::Unsupported("the SVD of a start point's fit failed".into())
            })?;
            let (u, v, s) = (svd.U(), svd.V(), svd.S().column_vector());
            // tr(R U S V^T) is largest at R = V D U^T, D = diag(1, .., det(V U^T)).
            let vu = v * u.transpose();
            let det = vu.determinant().signum();
            let mut d = vec![1.0; dim];
            d[dim - 1] = det;
            let trace = (0..dim).map(|k| s[k] * d[k]).sum();
            let r = (0..dim * dim)
                .map(|k| {
                    let (i, j) = (k / dim, k % dim);
                    (0..dim).map(|m| v[(i, m)] * d[m] * u[(j, m)]).sum()
                })
                .collect();
            Ok((trace, r))
        }
    }
}

/// The best start `s` in `[0, 1)` of the outline with centred samples `x` (taken at
/// `k / K`) onto the centred reference samples `y`, with the rotation's trace there.
fn best_shift(x: &[f64], y: &[f64], dim: usize) -> Result<f64, CovarianceError> {
    let k = y.len() / dim;
    let traces: Vec<f64> = (0..k)
        .map(|j| {
            let mut a = vec![0.0; dim * dim];
            for (m, yk) in y.chunks(dim).enumerate() {
                let xk = &x[((m + j) % k) * dim..((m + j) % k + 1) * dim];
                for r in 0..dim {
                    for c in 0..dim {
                        a[r * dim + c] += xk[r] * yk[c];
                    }
                }
            }
            best_rotation(&a, dim).map(|(t, _)| t)
        })
        .collect::<Result<_, _>>()?;
    let (j, _) = traces
        .iter()
        .enumerate()
        .fold((0, f64::NEG_INFINITY), |best, (j, &t)| {
            if t > best.1 {
                (j, t)
            } else {
                best
            }
        });
    let (l, c, r) = (traces[(j + k - 1) % k], traces[j], traces[(j + 1) % k]);
    let curvature = l - 2.0 * c + r;
    let delta = if curvature < 0.0 {
        (0.5 * (l - r) / curvature).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    Ok(((j as f64 + delta) / k as f64).rem_euclid(1.0))
}

/// `x` (centred, flat) rotated by `R` (row-major).
fn rotated(x: &[f64], r: &[f64], dim: usize) -> Vec<f64> {
    let mut out = vec![0.0; x.len()];
    for (src, dst) in x.chunks(dim).zip(out.chunks_mut(dim)) {
        for i in 0..dim {
            dst[i] = (0..dim).map(|k| r[i * dim + k] * src[k]).sum();
        }
    }
    out
}

/// `sum_k x_k y_k^T` for flat sample arrays.
fn cross(x: &[f64], y: &[f64], dim: usize) -> Vec<f64> {
    let mut a = vec![0.0; dim * dim];
    for (xk, yk) in x.chunks(dim).zip(y.chunks(dim)) {
        for r in 0..dim {
            for c in 0..dim {
                a[r * dim + c] += xk[r] * yk[c];
            }
        }
    }
    a
}

/// The grid that shifts are rounded to: `SHIFT_STEPS_PER_SPAN` steps per span where every
/// outline has the same uniform knots, none otherwise.
fn shift_grid(curves: &[ClosedCurve]) -> Option<usize> {
    let n = curves.first()?.knots().n_basis();
    // Uniform to rounding: a reversed outline's knots `1 - t` are the uniform ones to an
    // ulp.
    let uniform = |c: &ClosedCurve| {
        c.knots().n_basis() == n
            && c.knots()
                .knots()
                .iter()
                .enumerate()
                .all(|(i, &t)| (t - i as f64 / n as f64).abs() <= 1e-12)
    };
    curves
        .iter()
        .all(uniform)
        .then_some(n * SHIFT_STEPS_PER_SPAN)
}

/// `curve` with every knot within `1e-9` of the grid `k / g` put on it exactly (knots
/// that moved by rounding only), so that outlines started on one grid share their knots
/// bit for bit.
fn on_grid(curve: ClosedCurve, g: usize) -> Result<ClosedCurve, CovarianceError> {
    let knots: Vec<f64> = curve
        .knots()
        .knots()
        .iter()
        .map(|&t| {
            let x = t * g as f64;
            if (x - x.round()).abs() <= 1e-9 {
                x.round() / g as f64
            } else {
                t
            }
        })
        .collect();
    if knots == curve.knots().knots() {
        return Ok(curve);
    }
    let unsupported = |e: splinessm_geometry::PeriodicError| {
        CovarianceError::Unsupported(format!("closed curves: {e}"))
    };
    let knots = PeriodicKnots::try_new(curve.degree(), knots).map_err(unsupported)?;
    ClosedCurve::from_flat(knots, curve.dim(), curve.control_flat().to_vec()).map_err(unsupported)
}

/// The start shift of every outline (the first's is 0) that best fits the outlines to
/// their mean with a rotation each (see the module docs), and the rounds done. Where every
/// outline has the same uniform knots, the shifts lie on a grid of
/// [`SHIFT_STEPS_PER_SPAN`] steps per span.
///
/// # Errors
/// [`CovarianceError::Unsupported`] should an SVD fail (not for finite outlines).
pub fn start_shifts(curves: &[ClosedCurve]) -> Result<(Vec<f64>, usize), CovarianceError> {
    let n = curves.len();
    if n == 0 {
        return Ok((Vec::new(), 0));
    }
    let dim = curves[0].dim();
    let k = START_SAMPLES;
    let grid = shift_grid(curves);
    let snap = |s: f64| match grid {
        Some(g) => ((s * g as f64).round() / g as f64).rem_euclid(1.0),
        None => s,
    };
    let base: Vec<Vec<f64>> = curves.iter().map(|c| centred_samples(c, k, 0.0)).collect();
    let mut reference = base[0].clone();
    let mut shifts = vec![0.0; n];
    let mut rounds = 0;
    for round in 0..START_ROUNDS {
        rounds = round + 1;
        let next: Vec<f64> = (0..n)
            .map(|i| {
                if i == 0 {
                    Ok(0.0)
                } else {
                    best_shift(&base[i], &reference, dim).map(snap)
                }
            })
            .collect::<Result<_, _>>()?;
        let moved = next
            .iter()
            .zip(&shifts)
            .map(|(a, b)| {
                let d = (a - b).rem_euclid(1.0);
                d.min(1.0 - d)
            })
            .fold(0.0f64, f64::max);
        shifts = next;
        // The mean of the outlines, each started at its shift and turned onto the
        // reference, turned back onto the first outline (no drift of the reference).
        let mut mean = vec![0.0; k * dim];
        for (curve, &s) in curves.iter().zip(&shifts) {
            let x = centred_samples(curve, k, s);
            let (_, r) = best_rotation(&cross(&x, &reference, dim), dim)?;
            let x = rotated(&x, &r, dim);
            mean.iter_mut()
                .zip(&x)
                .for_each(|(m, v)| *m += v / n as f64);
        }
        let (_, r) = best_rotation(&cross(&mean, &base[0], dim), dim)?;
        reference = rotated(&mean, &r, dim);
        if round > 0 && moved <= 1e-12 {
            break;
        }
    }
    Ok((shifts, rounds))
}

/// `curve` started at the point that best fits it, turned, onto `target`: a new outline
/// in a model's frame: the best of the uniform samples' starts, refined between them by a
/// golden-section search. Where the outline has uniform knots whose grid of
/// [`SHIFT_STEPS_PER_SPAN`] steps per span holds the target's knots (as a model's mean of
/// outlines started on that grid does), the start is rounded to that grid, as the model's
/// outlines' were; otherwise the outline gets one knot the target may lack, and a
/// projection measures it on the finer basis, exactly. Where the start as given fits as
/// well to rounding (a shape of the model), it is kept, and with it the outline's knots.
///
/// # Errors
/// [`CovarianceError::Unsupported`] should an SVD fail (not for finite outlines).
pub fn started_onto(
    curve: &ClosedCurve,
    target: &ClosedCurve,
) -> Result<ClosedCurve, CovarianceError> {
    let k = START_SAMPLES;
    let x = centred_samples(curve, k, 0.0);
    let y = centred_samples(target, k, 0.0);
    let s = best_shift(&x, &y, curve.dim())?;
    let trace = |s: f64| -> Result<f64, CovarianceError> {
        let x = centred_samples(curve, k, s);
        Ok(best_rotation(&cross(&x, &y, curve.dim()), curve.dim())?.0)
    };
    // The start between the samples: golden-section search of the best fit within one
    // sample of the grid's best.
    let (mut lo, mut hi) = (s - 1.0 / k as f64, s + 1.0 / k as f64);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut fa, mut fb) = (trace(a)?, trace(b)?);
    for _ in 0..40 {
        if fa > fb {
            hi = b;
            (b, fb) = (a, fa);
            a = hi - g * (hi - lo);
            fa = trace(a)?;
        } else {
            lo = a;
            (a, fa) = (b, fb);
            b = lo + g * (hi - lo);
            fb = trace(b)?;
        }
    }
    let s = (0.5 * (lo + hi)).rem_euclid(1.0);
    let s = if s >= 1.0 { 0.0 } else { s };
    // On the grid of the outline's uniform knots where the target's knots lie on it (as a
    // model's mean of outlines started on that grid does): started as the model's own
    // outlines were, the outline has no knot the target lacks.
    let grid = shift_grid(std::slice::from_ref(curve)).filter(|&g| {
        target.knots().knots().iter().all(|&t| {
            let x = t * g as f64;
            (x - x.round()).abs() <= 1e-9
        })
    });
    let s = match grid {
        Some(g) => ((s * g as f64).round() / g as f64).rem_euclid(1.0),
        None => s,
    };
    let s = if s != 0.0 && trace(0.0)? >= trace(s)? * (1.0 - 1e-12) {
        0.0
    } else {
        s
    };
    let s = if curve.knots().multiplicity(s) > 1 {
        s + 1e-6
    } else {
        s
    };
    let moved = curve
        .shifted(s)
        .map_err(|e| CovarianceError::Unsupported(format!("closed curves: {e}")))?;
    match grid {
        Some(g) => on_grid(moved, g),
        None => Ok(moved),
    }
}

/// Each outline started at its shift ([`ClosedCurve::shifted`]); a shift onto a repeated
/// knot (which cannot be a start) is moved off it by a millionth of the period.
///
/// # Errors
/// [`CovarianceError::Unsupported`] should a shifted outline be refused.
pub fn started(
    curves: &[ClosedCurve],
    shifts: &[f64],
) -> Result<Vec<ClosedCurve>, CovarianceError> {
    let grid = shift_grid(curves);
    curves
        .iter()
        .zip(shifts)
        .map(|(c, &s)| {
            let s = if c.knots().multiplicity(s) > 1 {
                s + 1e-6
            } else {
                s
            };
            let moved = c
                .shifted(s)
                .map_err(|e| CovarianceError::Unsupported(format!("closed curves: {e}")))?;
            match grid {
                Some(g) => on_grid(moved, g),
                None => Ok(moved),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lobed outline (five lobes of unequal size) with `n` uniform control points.
    fn star(n: usize, start: f64, turn: f64, reverse: bool) -> ClosedCurve {
        let knots = PeriodicKnots::uniform(3, n).unwrap();
        let pts: Vec<Vec<f64>> = (0..n)
            .map(|j| {
                let t = 2.0 * std::f64::consts::PI * (j as f64 / n as f64 + start);
                let t = if reverse { -t } else { t };
                let r = 1.0 + 0.3 * (5.0 * t).cos() + 0.1 * (2.0 * t).sin();
                let (x, y) = (r * t.cos(), r * t.sin());
                vec![
                    turn.cos() * x - turn.sin() * y + 3.0,
                    turn.sin() * x + turn.cos() * y,
                ]
            })
            .collect();
        ClosedCurve::try_new(knots, &pts).unwrap()
    }

    #[test]
    fn the_start_points_of_rotated_copies_are_found() {
        let n = 40;
        // Starts on the grid of 32 steps per span: found exactly.
        let starts = [0.0, 0.25, 0.6125, 0.9];
        let curves: Vec<_> = starts
            .iter()
            .enumerate()
            .map(|(i, &s)| star(n, s, 0.7 * i as f64, false))
            .collect();
        let (shifts, _) = start_shifts(&curves).unwrap();
        for (s, want) in shifts.iter().zip(&starts) {
            let want = (-want).rem_euclid(1.0);
            let d = (s - want).rem_euclid(1.0);
            assert!(d.min(1.0 - d) < 1e-12, "shift {s}, want {want}");
        }
        // Started there, every copy is the first one turned.
        let moved = started(&curves, &shifts).unwrap();
        let area = moved[0].signed_area().unwrap();
        for c in &moved {
            assert!((c.signed_area().unwrap() - area).abs() < 1e-9);
        }
    }

    #[test]
    fn mixed_orientations_are_unified_or_refused() {
        let curves: Vec<_> = (0..5)
            .map(|i| star(20, 0.1 * i as f64, 0.0, i % 3 == 1))
            .collect();
        let (fixed, reversed) = orient(curves.clone(), Orientation::Unify).unwrap();
        assert_eq!(reversed, vec![1, 4]);
        assert!(fixed.iter().all(|c| c.signed_area().unwrap() > 0.0));
        let err = orient(curves, Orientation::Keep).unwrap_err();
        assert!(
            matches!(
                err,
                CovarianceError::Orientation {
                    shape: 1,
                    against: 2,
                    shapes: 5
                }
            ),
            "{err}"
        );
    }
}
