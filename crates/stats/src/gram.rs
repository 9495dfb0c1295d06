//! The weighted Gram matrix of mean-removed samples (every covariance of the paper:
//! eq. 7a, 10, 12, 20, 22, 26-30 are all of this form).

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};

use crate::error::StatsError;

/// Samples of a population at shared points, with a weight per point.
///
/// `values` has one row per shape and `n_points * dim` columns, point after point
/// (`values[(i, g * dim + c)]` is coordinate `c` of point `g` on shape `i`).
#[derive(Debug, Clone)]
pub struct WeightedSamples {
    values: Mat<f64>,
    dim: usize,
    weights: Vec<f64>,
    normalizer: f64,
}

impl WeightedSamples {
    /// Wraps samples with per-point weights `w_g` and the normalizer `W`.
    ///
    /// ```
    /// use faer::Mat;
    /// use splinessm_stats::{StatsError, WeightedSamples};
    /// // Three shapes of two 2-D points: 3 rows, 2 * 2 columns.
    /// let values = Mat::from_fn(3, 4, |i, k| (i * 4 + k) as f64);
    /// let s = WeightedSamples::try_new(values.clone(), 2, vec![0.25, 0.75], 1.0).unwrap();
    /// assert_eq!((s.n_shapes(), s.n_points(), s.dim()), (3, 2, 2));
    /// assert_eq!(s.mean(), vec![4.0, 5.0, 6.0, 7.0]);
    /// // Three weights do not fit 4 columns of 2-D points.
    /// let err = WeightedSamples::try_new(values, 2, vec![1.0; 3], 1.0).unwrap_err();
    /// assert_eq!(err, StatsError::Layout { columns: 4, n_points: 3, dim: 2 });
    /// ```
    ///
    /// # Errors
    /// [`StatsError`] for fewer than two shapes, a layout mismatch, negative or non-finite
    /// weights, or a normalizer that is not positive.
    pub fn try_new(
        values: Mat<f64>,
        dim: usize,
        weights: Vec<f64>,
        normalizer: f64,
    ) -> Result<Self, StatsError> {
        if values.nrows() < 2 {
            return Err(StatsError::TooFewShapes(values.nrows()));
        }
        if dim == 0 || values.ncols() != weights.len() * dim {
            return Err(StatsError::Layout {
                columns: values.ncols(),
                n_points: weights.len(),
                dim,
            });
        }
        if let Some(w) = weights.iter().find(|w| !w.is_finite() || **w < 0.0) {
            return Err(StatsError::Weights(format!("weight {w}")));
        }
        if !(normalizer.is_finite() && normalizer > 0.0) {
            return Err(StatsError::Weights(format!("normalizer {normalizer}")));
        }
        Ok(Self {
            values,
            dim,
            weights,
            normalizer,
        })
    }

    /// Number of shapes `nS`.
    pub fn n_shapes(&self) -> usize {
        self.values.nrows()
    }

    /// Number of sample points per shape.
    pub fn n_points(&self) -> usize {
        self.weights.len()
    }

    /// Coordinates per point.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The raw samples.
    pub fn values(&self) -> MatRef<'_, f64> {
        self.values.as_ref()
    }

    /// The mean shape's samples `Xbar(g)` (eq. 3, 11), one value per column.
    pub fn mean(&self) -> Vec<f64> {
        column_means(self.values.as_ref())
    }

    /// The features `F[i][(g, c)] = sqrt(w_g / (W (nS - 1))) (X_i(g) - Xbar(g))_c`, so that
    /// the covariance is `C = F F^T`.
    ///
    /// ```
    /// use faer::Mat;
    /// use splinessm_stats::{Par, WeightedSamples};
    /// // Two shapes of one 2-D point, (0, 0) and (2, 4), weight 3, normalizer 6.
    /// let values = Mat::from_fn(2, 2, |i, k| [[0.0, 0.0], [2.0, 4.0]][i][k]);
    /// let s = WeightedSamples::try_new(values, 2, vec![3.0], 6.0).unwrap();
    /// let f = s.features();
    /// // sqrt(w / (W (nS - 1))) = sqrt(1/2) times the offsets from the mean (1, 2).
    /// let h = 0.5f64.sqrt();
    /// assert!((f.matrix[(0, 0)] + h).abs() < 1e-15 && (f.matrix[(1, 1)] - 2.0 * h).abs() < 1e-15);
    /// // C_12 = (1/2) (-1, -2) . (1, 2) = -5/2.
    /// let c = f.covariance(Par::Seq);
    /// assert!((c[(0, 1)] + 2.5).abs() < 1e-14 && (c[(0, 0)] - 2.5).abs() < 1e-14);
    /// ```
    pub fn features(&self) -> Features {
        let n = self.n_shapes();
        let mean = self.mean();
        let scale: Vec<f64> = self
            .weights
            .iter()
            .map(|w| (w / (self.normalizer * (n - 1) as f64)).sqrt())
            .collect();
        let dim = self.dim;
        let matrix = Mat::from_fn(n, self.values.ncols(), |i, k| {
            (self.values[(i, k)] - mean[k]) * scale[k / dim]
        });
        Features { matrix }
    }
}

/// Mean of every column.
pub(crate) fn column_means(m: MatRef<'_, f64>) -> Vec<f64> {
    let n = m.nrows() as f64;
    (0..m.ncols())
        .map(|k| m.col(k).iter().sum::<f64>() / n)
        .collect()
}

/// Centered, weighted samples `F` with `C = F F^T` (nS rows, one column per weighted
/// coordinate). Built by [`WeightedSamples::features`], or directly by callers whose
/// metric is not diagonal (the analytic formulation I: `F = Xbar-removed control points
/// times the Cholesky factor of the mass matrix`).
#[derive(Debug, Clone)]
pub struct Features {
    /// The matrix `F`.
    pub matrix: Mat<f64>,
}

impl Features {
    /// Wraps a features matrix (rows: shapes).
    pub fn new(matrix: Mat<f64>) -> Self {
        Self { matrix }
    }

    /// The covariance `C = F F^T` (nS x nS), one matrix product.
    pub fn covariance(&self, par: Par) -> Mat<f64> {
        let f = self.matrix.as_ref();
        let mut c = Mat::zeros(f.nrows(), f.nrows());
        matmul(c.as_mut(), Accum::Replace, f, f.transpose(), 1.0, par);
        // Symmetrize exactly (the product is symmetric up to rounding of the blocks).
        for i in 0..c.nrows() {
            for j in 0..i {
                let v = 0.5 * (c[(i, j)] + c[(j, i)]);
                c[(i, j)] = v;
                c[(j, i)] = v;
            }
        }
        c
    }

    /// The big covariance `F^T F` of eq. 2 in feature space (columns x columns).
    pub fn feature_covariance(&self, par: Par) -> Mat<f64> {
        let f = self.matrix.as_ref();
        let mut c = Mat::zeros(f.ncols(), f.ncols());
        matmul(c.as_mut(), Accum::Replace, f.transpose(), f, 1.0, par);
        c
    }
}

/// The Frobenius norm `|C| = sqrt(sum_ij C_ij^2)` (eq. 48).
///
/// ```
/// use faer::Mat;
/// let c = Mat::from_fn(2, 2, |i, j| [[1.0, 2.0], [2.0, 4.0]][i][j]);
/// assert_eq!(splinessm_stats::frobenius_norm(c.as_ref()), 5.0);
/// ```
pub fn frobenius_norm(c: MatRef<'_, f64>) -> f64 {
    scaled_norm((0..c.ncols()).flat_map(|j| (0..c.nrows()).map(move |i| c[(i, j)])))
}

/// `sqrt(sum x^2)` of `values`, summed on `x / max |x|` and scaled back, so that it neither
/// overflows (entries of 1e200, whose squares are beyond float64) nor underflows (1e-200);
/// NaN when a value is NaN.
///
/// ```
/// let big = splinessm_stats::scaled_norm([3e200, 4e200].into_iter());
/// assert!((big / 5e200 - 1.0).abs() < 1e-15);
/// let tiny = splinessm_stats::scaled_norm([3e-200, 4e-200].into_iter());
/// assert!((tiny / 5e-200 - 1.0).abs() < 1e-15);
/// ```
pub fn scaled_norm(values: impl Iterator<Item = f64> + Clone) -> f64 {
    let top = values.clone().fold(0.0f64, |m, x| {
        if x.is_nan() || m.is_nan() {
            f64::NAN
        } else {
            m.max(x.abs())
        }
    });
    if top == 0.0 || !top.is_finite() {
        return top;
    }
    values.map(|x| (x / top) * (x / top)).sum::<f64>().sqrt() * top
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_weights_give_the_discrete_covariance_over_np() {
        // Two shapes, two 1-D points: X1 = (0, 0), X2 = (2, 4); mean (1, 2).
        let values = Mat::from_fn(2, 2, |i, k| if i == 0 { 0.0 } else { [2.0, 4.0][k] });
        let s = WeightedSamples::try_new(values, 1, vec![0.5, 0.5], 1.0).unwrap();
        let c = s.features().covariance(Par::Seq);
        // D_11 = (1 + 4) / 1 = 5; C = D / nP = 2.5.
        assert!((c[(0, 0)] - 2.5).abs() < 1e-15);
        assert!((c[(0, 1)] + 2.5).abs() < 1e-15);
    }

    #[test]
    fn bad_inputs_are_refused() {
        let one = Mat::<f64>::zeros(1, 2);
        assert_eq!(
            WeightedSamples::try_new(one, 1, vec![1.0; 2], 1.0).unwrap_err(),
            StatsError::TooFewShapes(1)
        );
        let two = Mat::<f64>::zeros(2, 3);
        assert!(matches!(
            WeightedSamples::try_new(two.clone(), 2, vec![1.0; 2], 1.0),
            Err(StatsError::Layout { .. })
        ));
        assert!(matches!(
            WeightedSamples::try_new(two.clone(), 1, vec![1.0, -1.0, 1.0], 1.0),
            Err(StatsError::Weights(_))
        ));
        assert!(matches!(
            WeightedSamples::try_new(two, 1, vec![1.0; 3], 0.0),
            Err(StatsError::Weights(_))
        ));
    }
}
