//! # splinessm-stats
//!
//! The statistics of a shape population, knowing nothing of B-splines (statismo's
//! "representer" idea): a population is a matrix of *samples* (one row per shape) with a
//! *weight* per sample point. Every covariance of the paper is a weighted Gram matrix of
//! the mean-removed samples,
//!
//! `C[i1][i2] = 1 / (nS - 1) * sum_g w_g (X_i1(g) - Xbar(g)) . (X_i2(g) - Xbar(g)) / W`,
//!
//! where the points `g`, weights `w_g` and normalizer `W` come from the formulation:
//! landmarks with `1 / nP` (eq. 7a, 26-27), landmarks with arc-length or area weights
//! (eq. 28-30), quadrature points (eq. 10, 12) or, for the analytic formulation I, the
//! control points with the factor of the B-spline mass matrix (eq. 20, 22).
//!
//! [`Features`] holds the centered, weighted samples `F` with `C = F F^T`; [`Spectrum`]
//! finds the eigenpairs of `C` through the smaller of `F F^T` (nS x nS, eq. 7a) and
//! `F^T F` (the big covariance of eq. 2), which share their nonzero spectrum (eq. 9).
//! [`kernel`] holds what an objective of the spectrum needs (the description length of
//! Sec. 5): the Gram of centered samples stored one shape per column, its eigenpairs, and the
//! kernel of the eigenvalue derivatives; [`mean_of_shapes`] is the one mean over shapes.
//!
//! ```
//! use faer::Mat;
//! use splinessm_stats::{Par, Spectrum, WeightedSamples};
//! // Four 1-D shapes of two landmarks each, already centred: (1, 0), (-1, 0), (0, 2), (0, -2).
//! let rows = [[1.0, 0.0], [-1.0, 0.0], [0.0, 2.0], [0.0, -2.0]];
//! let values = Mat::from_fn(4, 2, |i, k| rows[i][k]);
//! // Eq. 7a: weights 1 / nP, normalizer 1.
//! let samples = WeightedSamples::try_new(values, 1, vec![0.5, 0.5], 1.0).unwrap();
//! let spectrum = Spectrum::of_features(&samples.features(), Par::Seq).unwrap();
//! // C = X X^T / (nP (nS - 1)); its nonzero eigenvalues are those of X^T X / 6 = diag(2, 8) / 6.
//! assert_eq!(spectrum.eigenvalues.len(), 2);
//! assert!((spectrum.eigenvalues[0] - 4.0 / 3.0).abs() < 1e-14);
//! assert!((spectrum.eigenvalues[1] - 1.0 / 3.0).abs() < 1e-14);
//! assert_eq!(spectrum.rank(), 2);
//! ```

#![warn(missing_docs)]

mod error;
mod gram;
pub mod kernel;
mod spectrum;

pub use error::StatsError;
pub use gram::{frobenius_norm, scaled_norm, Features, WeightedSamples};
pub use kernel::{centered, mean_of_shapes, Road, SampleGradient, WeightedGram};
pub use spectrum::{symmetric_eigen, Spectrum};

/// faer's parallelism setting, re-exported so that callers choose threads without
/// depending on faer directly.
pub use faer::Par;
