//! Generalized Procrustes alignment in the continuous sense.
//!
//! Each shape is moved by `x -> s R x + t` (rotation `R`, optional scale `s`, translation
//! `t`) to minimize the integrated squared distance to the mean shape,
//! `int |s R S_i(u) + t - Sbar(u)|^2 du`. For B-splines on one basis the integral is the
//! quadratic form of the mass matrix `M` ([`crate::mass`]) in the control points, and a
//! similarity applied to the control points applies to the whole shape (partition of unity),
//! so the alignment is an orthogonal Procrustes problem of the control points weighted by
//! `M` (`int S = w^T P` with `w_j = int N_j` gives the centroid). Landmarks use the
//! identity metric. The loop is the classical GPA: align all to the current mean,
//! recompute the mean, until the mean moves less than [`AlignOptions::tolerance`]
//! ([`Reference::Mean`]), or one ordinary Procrustes fit of every shape onto the first
//! ([`Reference::First`]). Every shape's motion is returned as a [`Similarity`], so that
//! the same motion can be applied to another representation of the shape (a
//! reparameterized shape `S_i(R_i)` moves with its `S_i`: `T(S_i(R_i(u))) = (T S_i)(R_i(u))`).

use faer::{Mat, MatRef};

use crate::error::CovarianceError;

/// What the shapes are aligned to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Reference {
    /// Generalized Procrustes: to the mean of the aligned shapes, iterated (the default).
    /// The mean takes the first shape's orientation; with scale it has size 1.
    #[default]
    Mean,
    /// Ordinary Procrustes of every shape onto the first shape, which is only translated
    /// (its centroid to the origin) and keeps its size; one pass, no iteration.
    First,
}

/// What the alignment may change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlignOptions {
    /// Also scale the shapes (to the size of the mean, which is fixed to size 1; to the
    /// first shape's size with [`Reference::First`]).
    pub scale: bool,
    /// What the shapes are aligned to (default [`Reference::Mean`]).
    pub reference: Reference,
    /// Stop when the mean's control points move less than this, relative to its size.
    pub tolerance: f64,
    /// Stop after this many iterations at most.
    pub max_iterations: usize,
    /// Closed outlines: choose each outline's start point together with its rotation
    /// ([`crate::closed_start`]), so that the alignment does not depend on where each
    /// outline starts (default `true`). Open curves, surfaces and points have no start to
    /// choose.
    pub free_start: bool,
    /// Closed planar outlines that run the other way round: reversed to one orientation
    /// (the default) or refused ([`crate::closed_start::Orientation`]).
    pub orientation: crate::closed_start::Orientation,
}

impl Default for AlignOptions {
    fn default() -> Self {
        Self {
            scale: false,
            reference: Reference::Mean,
            tolerance: 1e-12,
            max_iterations: 100,
            free_start: true,
            orientation: crate::closed_start::Orientation::Unify,
        }
    }
}

/// The metric in which shapes are compared: `<P, Q> = tr(P^T G Q)` on `n x dim` control
/// arrays, with `G` the identity (landmarks), the mass matrix `M` (curves) or `Mu (x) Mv`
/// (surfaces), and `centroid_weights` = `int N_j` (or `1 / n` for landmarks).
pub struct Metric {
    kind: MetricKind,
    centroid_weights: Vec<f64>,
}

enum MetricKind {
    Identity,
    Diagonal(Vec<f64>),
    Band(crate::banded::SymmetricBand),
    Curve(Mat<f64>),
    Surface(Mat<f64>, Mat<f64>),
}

impl Metric {
    /// Equal weights for `n` landmarks.
    pub fn landmarks(n: usize) -> Self {
        Self {
            kind: MetricKind::Identity,
            centroid_weights: vec![1.0 / n as f64; n],
        }
    }

    /// A weight per point: the samples of a quadrature rule with the rule's weights, so
    /// that `<P, Q> = sum_g w_g P_g . Q_g` is the rule's integral of `P . Q`.
    pub fn weighted(weights: Vec<f64>) -> Self {
        Self {
            kind: MetricKind::Diagonal(weights.clone()),
            centroid_weights: weights,
        }
    }

    /// The mass matrix of a curve basis as its band ([`crate::mass::mass_band`]): the
    /// metric of [`Metric::curve`] in memory and time linear in the control points.
    pub fn band(m: crate::banded::SymmetricBand) -> Self {
        let n = m.n();
        let b = m.bandwidth();
        let w = (0..n)
            .map(|j| {
                (j.saturating_sub(b)..(j + b + 1).min(n))
                    .map(|k| m.get(j, k))
                    .sum()
            })
            .collect();
        Self {
            kind: MetricKind::Band(m),
            centroid_weights: w,
        }
    }

    /// The mass matrix of a curve basis.
    pub fn curve(m: Mat<f64>) -> Self {
        let w = (0..m.nrows())
            .map(|j| (0..m.ncols()).map(|k| m[(j, k)]).sum())
            .collect();
        Self {
            kind: MetricKind::Curve(m),
            centroid_weights: w,
        }
    }

    /// The mass matrices of a surface basis (`Mu (x) Mv`, control points u-major).
    pub fn surface(mu: Mat<f64>, mv: Mat<f64>) -> Self {
        let row = |m: &Mat<f64>| {
            (0..m.nrows())
                .map(|j| (0..m.ncols()).map(|k| m[(j, k)]).sum::<f64>())
                .collect::<Vec<_>>()
        };
        let (wu, wv) = (row(&mu), row(&mv));
        let w = wu
            .iter()
            .flat_map(|a| wv.iter().map(move |b| a * b))
            .collect();
        Self {
            kind: MetricKind::Surface(mu, mv),
            centroid_weights: w,
        }
    }

    /// `G P` for a flat `n x dim` array.
    fn apply(&self, p: &[f64], dim: usize) -> Vec<f64> {
        let n = p.len() / dim;
        match &self.kind {
            MetricKind::Identity => p.to_vec(),
            MetricKind::Band(m) => {
                let b = m.bandwidth();
                let mut out = vec![0.0; p.len()];
                for j in 0..n {
                    for k in j.saturating_sub(b)..(j + b + 1).min(n) {
                        let w = m.get(j, k);
                        for c in 0..dim {
                            out[j * dim + c] += w * p[k * dim + c];
                        }
                    }
                }
                out
            }
            MetricKind::Diagonal(w) => p
                .chunks(dim)
                .zip(w)
                .flat_map(|(x, w)| x.iter().map(move |v| v * w))
                .collect(),
            MetricKind::Curve(m) => {
                let mut out = vec![0.0; p.len()];
                for j in 0..n {
                    for k in 0..n {
                        let w = m[(j, k)];
                        if w != 0.0 {
                            for c in 0..dim {
                                out[j * dim + c] += w * p[k * dim + c];
                            }
                        }
                    }
                }
                out
            }
            MetricKind::Surface(mu, mv) => {
                let (nu, nv) = (mu.nrows(), mv.nrows());
                let mut tmp = vec![0.0; p.len()];
                for a in 0..nu {
                    for b in 0..nv {
                        for bb in 0..nv {
                            let w = mv[(b, bb)];
                            if w != 0.0 {
                                for c in 0..dim {
                                    tmp[(a * nv + b) * dim + c] += w * p[(a * nv + bb) * dim + c];
                                }
                            }
                        }
                    }
                }
                let mut out = vec![0.0; p.len()];
                for a in 0..nu {
                    for aa in 0..nu {
                        let w = mu[(a, aa)];
                        if w != 0.0 {
                            for b in 0..nv {
                                for c in 0..dim {
                                    out[(a * nv + b) * dim + c] += w * tmp[(aa * nv + b) * dim + c];
                                }
                            }
                        }
                    }
                }
                out
            }
        }
    }

    fn centroid(&self, p: &[f64], dim: usize) -> Vec<f64> {
        let total: f64 = self.centroid_weights.iter().sum();
        let mut c = vec![0.0; dim];
        for (j, w) in self.centroid_weights.iter().enumerate() {
            for k in 0..dim {
                c[k] += w * p[j * dim + k];
            }
        }
        c.iter_mut().for_each(|x| *x /= total);
        c
    }

    /// `A = P^T G Q` (dim x dim).
    fn cross(&self, p: &[f64], q: &[f64], dim: usize) -> Mat<f64> {
        let gq = self.apply(q, dim);
        let n = p.len() / dim;
        Mat::from_fn(dim, dim, |a, b| {
            (0..n).map(|j| p[j * dim + a] * gq[j * dim + b]).sum()
        })
    }
}

/// A similarity `x -> A x + b` (`A = s R`, a rotation `R` times a scale `s`) of points of
/// dimension `dim`.
#[derive(Debug, Clone, PartialEq)]
pub struct Similarity {
    /// `A`, row-major `dim x dim`.
    pub linear: Vec<f64>,
    /// `b`.
    pub translation: Vec<f64>,
}

impl Similarity {
    /// The identity of dimension `dim`.
    pub fn identity(dim: usize) -> Self {
        let mut linear = vec![0.0; dim * dim];
        (0..dim).for_each(|i| linear[i * dim + i] = 1.0);
        Self {
            linear,
            translation: vec![0.0; dim],
        }
    }

    /// Dimension of the points it moves.
    pub fn dim(&self) -> usize {
        self.translation.len()
    }

    /// The scale `s` (`A^T A = s^2 I`).
    pub fn scale(&self) -> f64 {
        let d = self.dim();
        (0..d)
            .map(|i| self.linear[i * d] * self.linear[i * d])
            .sum::<f64>()
            .sqrt()
    }

    /// `A x + b` for every point of a flat array (`dim` numbers a point). Applied to the
    /// control points of a B-spline it moves the whole shape (partition of unity).
    pub fn apply(&self, flat: &[f64]) -> Vec<f64> {
        let d = self.dim();
        let mut out = vec![0.0; flat.len()];
        for (src, dst) in flat.chunks(d).zip(out.chunks_mut(d)) {
            for (i, x) in dst.iter_mut().enumerate() {
                *x = self.translation[i]
                    + (0..d).map(|k| self.linear[i * d + k] * src[k]).sum::<f64>();
            }
        }
        out
    }

    /// `x -> s R x` after `self`.
    fn then(&self, r: MatRef<'_, f64>, s: f64) -> Self {
        let d = self.dim();
        let linear = (0..d * d)
            .map(|k| {
                let (i, j) = (k / d, k % d);
                s * (0..d)
                    .map(|m| r[(i, m)] * self.linear[m * d + j])
                    .sum::<f64>()
            })
            .collect();
        let translation = (0..d)
            .map(|i| s * (0..d).map(|m| r[(i, m)] * self.translation[m]).sum::<f64>())
            .collect();
        Self {
            linear,
            translation,
        }
    }
}

/// The outcome of an alignment.
#[derive(Debug, Clone)]
pub struct Aligned {
    /// The aligned shapes (flat control arrays).
    pub shapes: Vec<Vec<f64>>,
    /// The motion of every shape: `shapes[i] = transforms[i].apply(input[i])`.
    pub transforms: Vec<Similarity>,
    /// Iterations done.
    pub iterations: usize,
    /// Whether the tolerance was reached.
    pub converged: bool,
}

fn translate(p: &mut [f64], t: &[f64]) {
    let dim = t.len();
    for (k, x) in p.iter_mut().enumerate() {
        *x -= t[k % dim];
    }
}

/// Rotation (and scale) that best maps `p` onto `q` (both centered) in the metric.
fn procrustes(
    metric: &Metric,
    p: &[f64],
    q: &[f64],
    dim: usize,
    scale: bool,
) -> Result<(Mat<f64>, f64), CovarianceError> {
    let a = metric.cross(p, q, dim);
    let svd = a.svd().map_err(|_| {
        CovarianceError::Unsupported("the SVD of the Procrustes cross-covariance failed".into())
    })?;
    let (u, v, s) = (svd.U(), svd.V(), svd.S().column_vector());
    // R = V D U^T with D = diag(1, ..., det(V U^T)) so that R is a rotation.
    let vu = v * u.transpose();
    let det = determinant(vu.as_ref());
    let mut d = vec![1.0; dim];
    d[dim - 1] = det.signum();
    let r = Mat::from_fn(dim, dim, |i, j| {
        (0..dim).map(|k| v[(i, k)] * d[k] * u[(j, k)]).sum()
    });
    let s_val = if scale {
        let trace: f64 = (0..dim).map(|k| s[k] * d[k]).sum();
        let size = inner(metric, p, p, dim);
        if size > 0.0 {
            trace / size
        } else {
            1.0
        }
    } else {
        1.0
    };
    Ok((r, s_val))
}

fn determinant(m: MatRef<'_, f64>) -> f64 {
    match m.nrows() {
        1 => m[(0, 0)],
        2 => m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)],
        3 => {
            m[(0, 0)] * (m[(1, 1)] * m[(2, 2)] - m[(1, 2)] * m[(2, 1)])
                - m[(0, 1)] * (m[(1, 0)] * m[(2, 2)] - m[(1, 2)] * m[(2, 0)])
                + m[(0, 2)] * (m[(1, 0)] * m[(2, 1)] - m[(1, 1)] * m[(2, 0)])
        }
        _ => m.determinant(),
    }
}

fn inner(metric: &Metric, p: &[f64], q: &[f64], dim: usize) -> f64 {
    let gq = metric.apply(q, dim);
    p.iter().zip(&gq).map(|(a, b)| a * b).sum()
}

fn transform(p: &[f64], r: MatRef<'_, f64>, s: f64, dim: usize) -> Vec<f64> {
    let mut out = vec![0.0; p.len()];
    for (src, dst) in p.chunks(dim).zip(out.chunks_mut(dim)) {
        for i in 0..dim {
            dst[i] = s * (0..dim).map(|k| r[(i, k)] * src[k]).sum::<f64>();
        }
    }
    out
}

fn mean(shapes: &[Vec<f64>]) -> Vec<f64> {
    splinessm_stats::mean_of_shapes(shapes)
}

/// The similarity that best maps `shape` onto `target` (flat `n x dim` arrays on one
/// basis, or landmark sets) in the metric: the centroid onto the target's, then the
/// rotation (and, with `scale`, the scale) of least distance, as one ordinary Procrustes
/// step of [`align`]. The target stays where it is.
///
/// # Errors
/// [`CovarianceError::Unsupported`] if the SVD fails (not expected for finite input).
pub fn fit_onto(
    shape: &[f64],
    target: &[f64],
    dim: usize,
    metric: &Metric,
    scale: bool,
) -> Result<Similarity, CovarianceError> {
    let (cs, ct) = (metric.centroid(shape, dim), metric.centroid(target, dim));
    let (mut p, mut q) = (shape.to_vec(), target.to_vec());
    translate(&mut p, &cs);
    translate(&mut q, &ct);
    let (r, s) = procrustes(metric, &p, &q, dim, scale)?;
    let mut m = Similarity::identity(dim);
    m.translation = cs.iter().map(|c| -c).collect();
    let mut m = m.then(r.as_ref(), s);
    m.translation.iter_mut().zip(&ct).for_each(|(t, c)| *t += c);
    Ok(m)
}

/// The size `|P - centroid|` of a flat array in the metric (the size that generalized
/// Procrustes with scale brings its reference to, 1).
pub fn size(shape: &[f64], dim: usize, metric: &Metric) -> f64 {
    let mut p = shape.to_vec();
    translate(&mut p, &metric.centroid(shape, dim));
    inner(metric, &p, &p, dim).sqrt()
}

/// Generalized Procrustes alignment of shapes given as flat `n x dim` control arrays on one
/// basis (or landmark sets) in the given metric. The first shape fixes the orientation:
/// the mean is turned to it, so the first shape is only translated (and scaled) and the
/// alignment of an aligned population is itself. With `scale`, the mean is kept at size 1.
///
/// # Errors
/// [`CovarianceError::Unsupported`] if an SVD fails (not expected for finite input).
pub fn align(
    shapes: &[Vec<f64>],
    dim: usize,
    metric: &Metric,
    options: &AlignOptions,
) -> Result<Aligned, CovarianceError> {
    let mut cur: Vec<Vec<f64>> = shapes
        .iter()
        .map(|s| {
            let mut p = s.clone();
            translate(&mut p, &metric.centroid(s, dim));
            p
        })
        .collect();
    let mut moves: Vec<Similarity> = shapes
        .iter()
        .map(|s| {
            let mut m = Similarity::identity(dim);
            m.translation = metric.centroid(s, dim).iter().map(|c| -c).collect();
            m
        })
        .collect();
    if options.reference == Reference::First {
        let first = cur[0].clone();
        for (p, m) in cur.iter_mut().zip(moves.iter_mut()).skip(1) {
            let (r, s) = procrustes(metric, p, &first, dim, options.scale)?;
            *p = transform(p, r.as_ref(), s, dim);
            *m = m.then(r.as_ref(), s);
        }
        return Ok(Aligned {
            shapes: cur,
            transforms: moves,
            iterations: 1,
            converged: true,
        });
    }
    let normalize = |p: &mut Vec<f64>| {
        let size = inner(metric, p, p, dim).sqrt();
        if size > 0.0 {
            p.iter_mut().for_each(|x| *x /= size);
        }
    };
    let mut reference = cur[0].clone();
    if options.scale {
        normalize(&mut reference);
    }
    let step = |cur: &mut Vec<Vec<f64>>,
                moves: &mut Vec<Similarity>,
                reference: &[f64]|
     -> Result<(), CovarianceError> {
        for (p, m) in cur.iter_mut().zip(moves.iter_mut()) {
            let (r, s) = procrustes(metric, p, reference, dim, options.scale)?;
            *p = transform(p, r.as_ref(), s, dim);
            *m = m.then(r.as_ref(), s);
        }
        Ok(())
    };
    let first = reference.clone();
    let mut converged = false;
    let mut iterations = 0;
    for it in 0..options.max_iterations {
        iterations = it + 1;
        step(&mut cur, &mut moves, &reference)?;
        let mut next = mean(&cur);
        if options.scale {
            normalize(&mut next);
        }
        // Keep the mean's orientation on the previous reference's (no drift).
        let (r, _) = procrustes(metric, &next, &reference, dim, false)?;
        next = transform(&next, r.as_ref(), 1.0, dim);
        let diff: Vec<f64> = next.iter().zip(&reference).map(|(a, b)| a - b).collect();
        let change = inner(metric, &diff, &diff, dim).sqrt();
        let size = inner(metric, &next, &next, dim)
            .sqrt()
            .max(f64::MIN_POSITIVE);
        reference = next;
        if change <= options.tolerance * size {
            converged = true;
            break;
        }
    }
    // The mean takes the first shape's orientation (the best rotation between them is the
    // identity): the first shape is only translated (and scaled), and aligning an aligned
    // population changes nothing. Without this, the orientation would be that of the
    // intermediate means, and every new alignment would turn the population a little.
    let (r, _) = procrustes(metric, &reference, &first, dim, false)?;
    reference = transform(&reference, r.as_ref(), 1.0, dim);
    // A last pass onto the final reference.
    step(&mut cur, &mut moves, &reference)?;
    Ok(Aligned {
        shapes: cur,
        transforms: moves,
        iterations,
        converged,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotated_translated_copies_align_onto_each_other() {
        let base = [0.0, 0.0, 1.0, 0.2, 2.0, 1.0, 2.5, 3.0];
        let shapes: Vec<Vec<f64>> = [0.0f64, 0.7, -1.2]
            .iter()
            .enumerate()
            .map(|(k, &a)| {
                let (c, s) = (a.cos(), a.sin());
                base.chunks(2)
                    .flat_map(|p| {
                        [
                            c * p[0] - s * p[1] + k as f64,
                            s * p[0] + c * p[1] - 2.0 * k as f64,
                        ]
                    })
                    .collect()
            })
            .collect();
        for reference in [Reference::Mean, Reference::First] {
            for scale in [false, true] {
                let options = AlignOptions {
                    reference,
                    scale,
                    ..AlignOptions::default()
                };
                let out = align(&shapes, 2, &Metric::landmarks(4), &options).unwrap();
                assert!(out.converged);
                for s in &out.shapes[1..] {
                    for (a, b) in s.iter().zip(&out.shapes[0]) {
                        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
                    }
                }
                // The motions reproduce the aligned shapes from the input.
                for ((m, input), want) in out.transforms.iter().zip(&shapes).zip(&out.shapes) {
                    for (a, b) in m.apply(input).iter().zip(want) {
                        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
                    }
                }
                // Against the first shape, the first is only translated.
                if reference == Reference::First {
                    assert!((out.transforms[0].scale() - 1.0).abs() < 1e-15);
                    assert_eq!(out.iterations, 1);
                }
            }
        }
    }
}
