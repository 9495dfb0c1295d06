//! Errors of the statistics layer.

use thiserror::Error;

/// Why a covariance or spectrum could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StatsError {
    /// A covariance needs at least two shapes (its divisor is `nS - 1`).
    #[error("a covariance needs at least 2 shapes, got {0}")]
    TooFewShapes(usize),
    /// The samples matrix does not have `n_points * dim` columns or weights do not fit.
    #[error("samples have {columns} columns, which is not {n_points} points x {dim} coordinates")]
    Layout {
        /// Columns of the samples matrix.
        columns: usize,
        /// Number of weights (points).
        n_points: usize,
        /// Coordinates per point.
        dim: usize,
    },
    /// A weight is negative or not finite, or the normalizer is not positive.
    #[error("weights must be finite and non-negative with a positive total; got {0}")]
    Weights(String),
    /// The eigensolver did not converge.
    #[error("the symmetric eigensolver did not converge")]
    Eigen,
}
