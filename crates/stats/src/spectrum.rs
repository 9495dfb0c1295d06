//! Eigenvalues and eigenvectors of the covariance (eq. 6), through whichever of the
//! nS x nS matrix `C = F F^T` (eq. 7a) or the feature-space matrix `F^T F` (eq. 2) is
//! smaller. The two share their nonzero eigenvalues and their eigenvectors convert by
//! `v = F w / sqrt(lambda)`, `w = F^T v / sqrt(lambda)` (eq. 9), so for thousands of shapes
//! with few coefficients the cost grows linearly in nS.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};

use crate::error::StatsError;
use crate::gram::Features;

/// Eigenpairs of a covariance, eigenvalues in descending order.
#[derive(Debug, Clone)]
pub struct Spectrum {
    /// Eigenvalues `lambda_1 >= lambda_2 >= ...`, `min(nS, columns)` of them (`nS` from
    /// [`Spectrum::of_matrix`]). Values at or below rounding, `lambda <= 16 eps |lambda_1|
    /// size` (`size` the larger side of `F`, or `nS` from [`Spectrum::of_matrix`]), negative
    /// ones included, are set to 0.
    pub eigenvalues: Vec<f64>,
    /// Unit eigenvectors of the nS x nS covariance, one column per eigenvalue (zero
    /// columns where the eigenvalue is 0 and the feature road was taken).
    pub shape_vectors: Mat<f64>,
    /// Unit eigenvectors in feature space (`F^T F w = lambda w`), one column per eigenvalue.
    pub feature_vectors: Mat<f64>,
}

/// The eigendecomposition `m = U diag(s) U^T` of a symmetric matrix (its lower triangle is
/// read), eigenvalues ascending, on exactly the threads of `par`.
///
/// faer's `Mat::self_adjoint_eigen` runs on its global parallelism, every thread of the
/// process by default, and its blocked reductions then round differently with the number of
/// threads; this one takes the parallelism from the caller, so a `Par::Seq` result is the
/// same to the last bit whatever `--threads` is.
///
/// ```
/// use faer::Mat;
/// use splinessm_stats::{symmetric_eigen, Par};
/// let m = Mat::from_fn(2, 2, |i, j| if i == j { 2.0 } else { 1.0 });
/// let (s, u) = symmetric_eigen(m.as_ref(), Par::Seq).unwrap();
/// assert!((s[0] - 1.0).abs() < 1e-15 && (s[1] - 3.0).abs() < 1e-15);
/// assert!((u[(0, 1)] - u[(1, 1)]).abs() < 1e-15);
/// ```
///
/// # Errors
/// [`StatsError::Eigen`] if the eigensolver does not converge.
pub fn symmetric_eigen(m: MatRef<'_, f64>, par: Par) -> Result<(Vec<f64>, Mat<f64>), StatsError> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd;
    let n = m.nrows();
    let mut u = Mat::<f64>::zeros(n, n);
    let mut s = faer::diag::Diag::<f64>::zeros(n);
    let scratch = evd::self_adjoint_evd_scratch::<f64>(
        n,
        evd::ComputeEigenvectors::Yes,
        par,
        Default::default(),
    );
    evd::self_adjoint_evd(
        m,
        s.as_mut(),
        Some(u.as_mut()),
        par,
        MemStack::new(&mut MemBuffer::new(scratch)),
        Default::default(),
    )
    .map_err(|_| StatsError::Eigen)?;
    let values = (0..n).map(|k| s.column_vector()[k]).collect();
    Ok((values, u))
}

/// Eigenpairs of a symmetric matrix, descending.
fn descending(m: MatRef<'_, f64>, par: Par) -> Result<(Vec<f64>, Mat<f64>), StatsError> {
    let (s, u) = symmetric_eigen(m, par)?;
    let n = m.nrows();
    let values: Vec<f64> = (0..n).rev().map(|k| s[k]).collect();
    let vectors = Mat::from_fn(n, n, |i, k| u[(i, n - 1 - k)]);
    Ok((values, vectors))
}

/// The eigenvectors on the other side (eq. 9): column `k` of `a x / sqrt(lambda_k)`, one
/// matrix product; eigenvalues at or below `cut` are set to 0 and keep a zero column.
fn convert(
    a: MatRef<'_, f64>,
    x: MatRef<'_, f64>,
    values: &mut [f64],
    cut: f64,
    par: Par,
) -> Mat<f64> {
    let mut out = Mat::zeros(a.nrows(), x.ncols());
    matmul(out.as_mut(), Accum::Replace, a, x, 1.0, par);
    for (k, value) in values.iter_mut().enumerate() {
        let s = if *value <= cut {
            *value = 0.0;
            0.0
        } else {
            1.0 / value.sqrt()
        };
        out.col_mut(k).iter_mut().for_each(|e| *e *= s);
    }
    out
}

impl Spectrum {
    /// The spectrum of the covariance `F F^T`, computed on the smaller side.
    ///
    /// ```
    /// use faer::Mat;
    /// use splinessm_stats::{Features, Par, Spectrum};
    /// // Two shapes whose feature rows are orthogonal, each of squared length 3.
    /// let s = 1.5f64.sqrt();
    /// let f = Features::new(Mat::from_fn(2, 3, |i, k| [[s, s, 0.0], [s, -s, 0.0]][i][k]));
    /// let spectrum = Spectrum::of_features(&f, Par::Seq).unwrap();
    /// // C = F F^T = 3 I: both eigenvalues 3, two modes sharing the variance equally.
    /// assert!(spectrum.eigenvalues.iter().all(|l| (l - 3.0).abs() < 1e-14));
    /// assert!(spectrum.explained_variance().iter().all(|e| (e - 0.5).abs() < 1e-14));
    /// assert!((spectrum.frobenius() - 18f64.sqrt()).abs() < 1e-14);
    /// // Feature vectors w solve F^T F w = lambda w and are unit vectors (eq. 9).
    /// let w = spectrum.feature_vectors.col(0);
    /// assert!((w.norm_l2() - 1.0).abs() < 1e-14 && w[2].abs() < 1e-14);
    /// ```
    ///
    /// # Errors
    /// [`StatsError::Eigen`] if the eigensolver fails.
    pub fn of_features(features: &Features, par: Par) -> Result<Self, StatsError> {
        // Features far from 1 in magnitude are scaled by a power of two (exact) so that the
        // Gram product neither under- nor overflows (features of 1e-160 have a Gram of
        // 1e-320, below the normal range, where the eigensolver fails); the eigenvalues are
        // scaled back, the unit eigenvectors do not change.
        let top = features
            .matrix
            .col_iter()
            .flat_map(|c| c.iter().copied())
            .fold(0.0f64, |m, x| m.max(x.abs()));
        if top.is_finite() && top > 0.0 && !(1e-50..=1e50).contains(&top) {
            let e = top.log2().round() as i32;
            let down = 2f64.powi(-e);
            let scaled = Features::new(Mat::from_fn(
                features.matrix.nrows(),
                features.matrix.ncols(),
                |i, k| features.matrix[(i, k)] * down,
            ));
            let mut out = Self::of_unscaled(&scaled, par)?;
            let up = 2f64.powi(e);
            out.eigenvalues.iter_mut().for_each(|l| *l = *l * up * up);
            return Ok(out);
        }
        Self::of_unscaled(features, par)
    }

    /// [`Spectrum::of_features`] without the scaling.
    fn of_unscaled(features: &Features, par: Par) -> Result<Self, StatsError> {
        let f = features.matrix.as_ref();
        let (n, m) = (f.nrows(), f.ncols());
        if n <= m {
            let (mut values, v) = descending(features.covariance(par).as_ref(), par)?;
            let cut = cutoff(&values, n.max(m));
            let w = convert(f.transpose(), v.as_ref(), &mut values, cut, par);
            Ok(Self {
                eigenvalues: values,
                shape_vectors: v,
                feature_vectors: w,
            })
        } else {
            let (mut values, w) = descending(features.feature_covariance(par).as_ref(), par)?;
            let cut = cutoff(&values, n.max(m));
            let v = convert(f, w.as_ref(), &mut values, cut, par);
            Ok(Self {
                eigenvalues: values,
                shape_vectors: v,
                feature_vectors: w,
            })
        }
    }

    /// The spectrum of a given symmetric covariance matrix (nS x nS).
    ///
    /// ```
    /// use faer::Mat;
    /// use splinessm_stats::Spectrum;
    /// // [2 1; 1 2] has eigenvalues 3 and 1, eigenvectors (1, 1) / sqrt(2) and (1, -1) / sqrt(2).
    /// let c = Mat::from_fn(2, 2, |i, j| if i == j { 2.0 } else { 1.0 });
    /// let spectrum = Spectrum::of_matrix(c.as_ref()).unwrap();
    /// assert!((spectrum.eigenvalues[0] - 3.0).abs() < 1e-14 && (spectrum.eigenvalues[1] - 1.0).abs() < 1e-14);
    /// let v = spectrum.shape_vectors.col(0);
    /// assert!((v[0] - v[1]).abs() < 1e-14 && (v[0].abs() - 0.5f64.sqrt()).abs() < 1e-14);
    /// assert!((spectrum.explained_variance()[0] - 0.75).abs() < 1e-15);
    /// ```
    ///
    /// # Errors
    /// [`StatsError::Eigen`] if the eigensolver fails.
    pub fn of_matrix(c: MatRef<'_, f64>) -> Result<Self, StatsError> {
        let (mut values, v) = descending(c, Par::Seq)?;
        let cut = cutoff(&values, c.nrows());
        for x in values.iter_mut() {
            if *x <= cut {
                *x = 0.0;
            }
        }
        let n = c.nrows();
        Ok(Self {
            eigenvalues: values,
            shape_vectors: v,
            feature_vectors: Mat::zeros(0, n),
        })
    }

    /// The fraction of the total variance carried by each mode, `lambda_m / sum lambda`.
    pub fn explained_variance(&self) -> Vec<f64> {
        let total: f64 = self.eigenvalues.iter().sum();
        self.eigenvalues
            .iter()
            .map(|l| if total > 0.0 { l / total } else { 0.0 })
            .collect()
    }

    /// The Frobenius norm of the covariance (eq. 48), `sqrt(sum lambda^2)`: equal to the
    /// entrywise norm of the symmetric matrix, without forming it.
    pub fn frobenius(&self) -> f64 {
        crate::gram::scaled_norm(self.eigenvalues.iter().copied())
    }

    /// The number of nonzero eigenvalues.
    pub fn rank(&self) -> usize {
        self.eigenvalues.iter().filter(|&&l| l > 0.0).count()
    }
}

/// Eigenvalues at or below this are rounding noise of a rank-deficient Gram matrix.
fn cutoff(values: &[f64], size: usize) -> f64 {
    let top = values.first().copied().unwrap_or(0.0).abs();
    top * f64::EPSILON * (size as f64) * 16.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::WeightedSamples;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
    }

    #[test]
    fn both_roads_share_the_nonzero_spectrum_eq_9() {
        let mut seed = 7;
        for &(n, pts) in &[(5usize, 20usize), (30, 4), (12, 12)] {
            let values = Mat::from_fn(n, pts * 2, |_, _| lcg(&mut seed));
            let weights: Vec<f64> = (0..pts).map(|_| lcg(&mut seed) + 0.6).collect();
            let f = WeightedSamples::try_new(values, 2, weights, 3.0)
                .unwrap()
                .features();
            let small = Spectrum::of_matrix(f.covariance(Par::Seq).as_ref()).unwrap();
            let picked = Spectrum::of_features(&f, Par::Seq).unwrap();
            let big = Spectrum::of_matrix(f.feature_covariance(Par::Seq).as_ref()).unwrap();
            let k = n.min(pts * 2);
            for m in 0..k {
                let scale = small.eigenvalues[0];
                assert!(
                    (small.eigenvalues[m] - big.eigenvalues[m]).abs() <= 1e-13 * scale,
                    "{n}x{pts} mode {m}"
                );
                assert!((small.eigenvalues[m] - picked.eigenvalues[m]).abs() <= 1e-13 * scale);
            }
            // C v = lambda v for the returned shape vectors.
            let c = f.covariance(Par::Seq);
            for m in 0..picked.rank() {
                for i in 0..n {
                    let cv: f64 = (0..n)
                        .map(|j| c[(i, j)] * picked.shape_vectors[(j, m)])
                        .sum();
                    assert!(
                        (cv - picked.eigenvalues[m] * picked.shape_vectors[(i, m)]).abs()
                            <= 1e-12 * picked.eigenvalues[0]
                    );
                }
            }
            // F^T F w = lambda w for the feature vectors, which are unit vectors.
            let g = f.feature_covariance(Par::Seq);
            let cols = g.nrows();
            for m in 0..picked.rank() {
                let norm: f64 = (0..cols)
                    .map(|j| picked.feature_vectors[(j, m)].powi(2))
                    .sum();
                assert!(
                    (norm - 1.0).abs() <= 1e-12,
                    "{n}x{pts} mode {m}: |w| = {norm}"
                );
                for i in 0..cols {
                    let gw: f64 = (0..cols)
                        .map(|j| g[(i, j)] * picked.feature_vectors[(j, m)])
                        .sum();
                    assert!(
                        (gw - picked.eigenvalues[m] * picked.feature_vectors[(i, m)]).abs()
                            <= 1e-12 * picked.eigenvalues[0]
                    );
                }
            }
            // Eq. 48 from the eigenvalues equals the entrywise norm of C.
            let direct = crate::frobenius_norm(c.as_ref());
            assert!((picked.frobenius() - direct).abs() <= 1e-13 * direct);
        }
    }
}

#[cfg(test)]
mod range_tests {
    use super::*;

    #[test]
    fn features_of_1e_150_and_1e150_have_the_scaled_spectrum() {
        let base = Mat::from_fn(4, 3, |i, k| ((i * 3 + k) as f64 * 0.7).sin());
        let reference = Spectrum::of_features(&Features::new(base.clone()), Par::Seq).unwrap();
        for scale in [1e-150, 1e-100, 1e100, 1e150] {
            let f = Features::new(Mat::from_fn(4, 3, |i, k| base[(i, k)] * scale));
            let s = Spectrum::of_features(&f, Par::Seq).unwrap();
            for (a, b) in s.eigenvalues.iter().zip(&reference.eigenvalues) {
                let want = b * scale * scale;
                assert!(
                    (a - want).abs() <= 1e-13 * reference.eigenvalues[0] * scale * scale,
                    "{scale:e}: {a:e} vs {want:e}"
                );
            }
            let f = s.frobenius();
            let want = reference.frobenius() * scale * scale;
            assert!(
                (f / want - 1.0).abs() < 1e-13,
                "{scale:e}: |C| {f:e} vs {want:e}"
            );
        }
    }
}
