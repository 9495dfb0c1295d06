//! Formulation I of reparameterized curves in closed form (eq. 38-45).
//!
//! On the spans of the union of the reparameterizations' breakpoints and the shapes'
//! breakpoints mapped back by `R_i^{-1}` (eq. 45), each `R_i` is one degree-`d` Bernstein
//! form (eq. 39) whose image lies in one Bezier piece of `S_i` (eq. 38). Their composition
//! is a degree-`p d` Bezier (eq. 40-41); mean removal (eq. 42-43) and the Bernstein Gram
//! matrix give each span's contribution `(t1 - t0) sum_jk Z_j . Z_k M^B_jk / (nS - 1)`
//! (eq. 44). Features are `sqrt(h_s / (nS - 1)) Z L_B` with `M^B = L_B L_B^T` (the Cholesky
//! factor, or at high degree `Q sqrt(Lambda)` of the eigendecomposition).

use faer::{Mat, Side};
use rayon::prelude::*;
use splinessm_geometry::{bernstein, BezierCurve, CurveReparam};
use splinessm_stats::Features;

use crate::error::CovarianceError;
use crate::formulation::curve_breaks;
use crate::population::CurvePopulation;

/// A reparameterization with its Bezier pieces `(start, end, coefficients)`.
type ReparamPieces = (CurveReparam, Vec<(f64, f64, Vec<f64>)>);

/// The Bernstein form of `R` (or of the identity) on `[t0, t1]`, as local parameters of
/// the Bezier piece `[a, b]` of the shape.
fn local_map(r: Option<&ReparamPieces>, t0: f64, t1: f64) -> Vec<f64> {
    match r {
        None => vec![t0, t1],
        Some((_, pieces)) => {
            let mid = 0.5 * (t0 + t1);
            let (a, b, c) = pieces
                .iter()
                .find(|(a, b, _)| mid >= *a && mid <= *b)
                .unwrap_or(&pieces[pieces.len() - 1]);
            bernstein::restrict(c, 1, (t0 - a) / (b - a), (t1 - a) / (b - a))
        }
    }
}

/// Analytic formulation I features under reparameterization.
///
/// # Errors
/// [`CovarianceError::Stats`] when the eigensolver that factors a Bernstein Gram matrix of
/// high degree fails.
pub fn curve_features(pop: &CurvePopulation) -> Result<Features, CovarianceError> {
    let breaks = curve_breaks(pop);
    let dim = pop.dim();
    let ns = pop.len();
    let degree =
        |i: usize| pop.curves()[i].degree() * pop.reparams()[i].as_ref().map_or(1, |r| r.degree());
    let top = (0..ns).map(degree).max().unwrap_or(1);
    let mb = Mat::from_fn(top + 1, top + 1, |i, j| {
        bernstein::mass_matrix(top)[i * (top + 1) + j]
    });
    // From degree 30 on a Cholesky pivot of M^B rounds to zero or below (its condition
    // number grows like 4^p): a factor by eigendecomposition needs no positive pivot.
    let lb = match mb.llt(Side::Lower) {
        Ok(llt) => llt.L().to_owned(),
        Err(_) => crate::coefficient::psd_factor(mb.as_ref())?,
    };
    let spans: Vec<(f64, f64)> = breaks
        .windows(2)
        .filter(|w| w[1] > w[0])
        .map(|w| (w[0], w[1]))
        .collect();
    let width = (top + 1) * dim;
    // Per shape: for each span, the composed Bezier elevated to degree `top`.
    let composed: Vec<Vec<f64>> = (0..ns)
        .into_par_iter()
        .map(|i| {
            let curve = &pop.curves()[i];
            let pieces: Vec<BezierCurve> = curve.bezier_pieces();
            let r = pop.reparams()[i]
                .as_ref()
                .map(|r| (r.clone(), r.bezier_pieces()));
            let mut out = Vec::with_capacity(spans.len() * width);
            for &(t0, t1) in &spans {
                let map = local_map(r.as_ref(), t0, t1);
                let mid = bernstein::de_casteljau(&map, 1, 0.5)[0];
                let piece = pieces
                    .iter()
                    .find(|p| mid >= p.start && mid <= p.end)
                    .unwrap_or(&pieces[pieces.len() - 1]);
                let local: Vec<f64> = map
                    .iter()
                    .map(|x| (x - piece.start) / (piece.end - piece.start))
                    .collect();
                let y = bernstein::compose(&piece.control, dim, &local);
                let deg = y.len() / dim - 1;
                out.extend(bernstein::elevate(&y, dim, top - deg));
            }
            out
        })
        .collect();
    let cols = spans.len() * width;
    let mean = splinessm_stats::mean_of_shapes(&composed);
    let mut features = Mat::zeros(ns, cols);
    for (s, &(t0, t1)) in spans.iter().enumerate() {
        let scale = ((t1 - t0) / (ns - 1) as f64).sqrt();
        for i in 0..ns {
            for k in 0..=top {
                for c in 0..dim {
                    let mut acc = 0.0;
                    for j in 0..=top {
                        let idx = s * width + j * dim + c;
                        acc += (composed[i][idx] - mean[idx]) * lb[(j, k)];
                    }
                    features[(i, s * width + k * dim + c)] = acc * scale;
                }
            }
        }
    }
    Ok(Features::new(features))
}
