//! The quality of a statistical shape model (Davies et al., *A minimum description length
//! approach to statistical shape modeling*, IEEE TMI 21(5), 2002; Styner et al., *Evaluation
//! of 3D correspondence methods for model building*, IPMI 2003): compactness,
//! generalization and specificity, each for `M = 1 .. nS - 1` modes with its standard error.
//!
//! The shapes are landmark vectors `x_i` (`nP` points of dimension `d`, a
//! [`PointPopulation`]) and every distance is the weighted mean squared distance
//!
//! `|x - y|^2_w = sum_g w_g |x_g - y_g|^2`, with `sum_g w_g = 1`,
//!
//! with one weight per landmark: uniform `w_g = 1 / nP` (the mean of the squared landmark
//! distances, the metric of the plain discrete covariance `D / nP`, eq. 7a and 27), or the
//! arc length (eq. 29) or area (eq. 30) around each landmark of the mean shape, normalized
//! (the metric of the weighted discrete covariance, eq. 28-30, a stand-in for formulation
//! II). The weights are computed once, from the whole population, and serve all three
//! measures, so that they share one metric.
//!
//! The model is the PCA of the covariance `C = 1/(nS - 1) sum_i (x_i - xbar)(x_i - xbar)^T`
//! in that metric, through the `nS x nS` Gram matrix (eq. 7a, 9): eigenvalues
//! `lambda_1 >= lambda_2 >= ...` and modes `phi_m`, orthonormal in the metric.
//!
//! * **Compactness** `C(M) = sum_{m <= M} lambda_m`, with standard error
//!   `sigma_C(M) = sum_{m <= M} sqrt(2 / nS) lambda_m`. At `M = nS - 1` it is the total
//!   variance `1/(nS - 1) sum_i |x_i - xbar|^2_w`.
//! * **Generalization** `G(M) = 1/nS sum_i |x_i - x_i'(M)|^2_w` (leave one out): the model
//!   of the other `nS - 1` shapes reconstructs `x_i` as
//!   `x_i'(M) = xbar' + sum_{m <= M} <x_i - xbar', phi'_m>_w phi'_m`. Standard error
//!   `sigma / sqrt(nS - 1)` with `sigma` the standard deviation (divisor `nS`) of the `nS`
//!   errors, which is the standard error of their mean. A model of `nS - 1` shapes has at
//!   most `nS - 2` modes: `G(nS - 1) = G(nS - 2)`.
//! * **Specificity** `S(M) = 1/K sum_k min_i |y_k(M) - x_i|^2_w`: `K` random shapes
//!   `y_k(M) = xbar + sum_{m <= M} b_km phi_m` with `b_km = sqrt(lambda_m) z_km`, `z_km`
//!   standard normal from a seeded ChaCha8 generator, each at its distance from the nearest
//!   training shape. Standard error `sigma / sqrt(K)` (`sigma` with divisor `K`). The same
//!   `z_km` serve every `M` (the sample of `M` modes is that of `M + 1` modes cut short),
//!   so `S(M)` is a smooth curve in `M` and one seed replays it exactly.
//!
//! Davies uses the squared distance for generalization; this module uses it for all three,
//! so every measure has the units of a variance (length squared, the units of the
//! eigenvalues and of `lambda_cut` in eq. 47a). Styner et al. report distances (the square
//! root): take the square root of `value` for that.
//!
//! Cost (`D = nP d` landmark coordinates): compactness one eigendecomposition of the
//! smaller of `nS x nS` and `D x D` (eq. 9); generalization, for `nS - 1 <= D`, `nS`
//! eigendecompositions of `(nS - 1) x (nS - 1)` plus `O(nS^2 D)` each (in parallel), and for
//! more shapes than coordinates `nS` rank-one downdates of the scatter, each a `D x D`
//! eigendecomposition (`O(nS D^3)` in all, linear in `nS`); specificity `O(K nS M)` after
//! the model.
//!
//! Each mode's sign is fixed by the shapes, not by their order (a positive dot product with
//! a fixed generic vector of landmark space), so that reordering the shapes leaves the random
//! shapes, and so every measure, unchanged up to rounding.

use crate::weights::{grid_area_weights, polyline_weights};
use crate::PointPopulation;
use faer::Mat;
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use splinessm_stats::{Par, Spectrum, StatsError, WeightedSamples};

/// Default number of random shapes of the specificity (Davies et al. 2002).
pub const DEFAULT_SAMPLES: usize = 1000;

/// Default seed of the specificity's random shapes.
pub const DEFAULT_SEED: u64 = 0;

/// The weight of each landmark in the distances.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Weighting {
    /// `w_g = 1 / nP`: the mean squared landmark distance (plain discrete covariance, eq. 7a).
    #[default]
    Uniform,
    /// Arc length around each landmark of the mean polyline (eq. 29), or for a grid
    /// population the area around each landmark of the mean grid (eq. 30); normalized.
    ArcLength,
}

/// Options of [`quality`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct QualityOptions {
    /// `K`, the random shapes of the specificity (at least 1).
    pub samples: usize,
    /// Seed of their generator (ChaCha8).
    pub seed: u64,
    /// Evaluate `M = 1 .. min(nS - 1, max_modes)` (all `nS - 1` when `None`).
    pub max_modes: Option<usize>,
}

impl Default for QualityOptions {
    fn default() -> Self {
        Self {
            samples: DEFAULT_SAMPLES,
            seed: DEFAULT_SEED,
            max_modes: None,
        }
    }
}

/// One value of a measure for `modes` modes, with its standard error.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Measure {
    /// `M`, the number of modes.
    pub modes: usize,
    /// The measure (a variance: weighted mean squared distance).
    pub value: f64,
    /// Its standard error.
    pub std_error: f64,
}

/// The three measures, each for `M = 1, 2, ...` (the entry at index `M - 1` is for `M`
/// modes). Serializes as `{"compactness": [...], "generalization": [...],
/// "specificity": [...]}`, each entry `{"modes", "value", "std_error"}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quality {
    /// `C(M)` and `sigma_C(M)`.
    pub compactness: Vec<Measure>,
    /// `G(M)` and `sigma_G(M)` (leave one out).
    pub generalization: Vec<Measure>,
    /// `S(M)` and `sigma_S(M)` (random shapes).
    pub specificity: Vec<Measure>,
}

pub use splinessm_geometry::limits::MAX_DRAWS;

/// Why the measures could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum QualityError {
    /// The weights are not one per landmark.
    #[error("{weights} weights for {points} landmarks: give one weight per landmark")]
    WeightCount {
        /// Weights given.
        weights: usize,
        /// Landmarks per shape.
        points: usize,
    },
    /// A weight is negative or not finite.
    #[error("weight {index} is {shown_value}: weights must be finite and non-negative", shown_value = splinessm_geometry::number::Shown(*value))]
    Weight {
        /// Its landmark.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The weights sum to zero (a mean shape collapsed to a point, for arc-length weights).
    #[error("the weights sum to {0}: they need a positive total (is the mean shape a point?)")]
    WeightTotal(f64),
    /// A coordinate is not finite.
    #[error("shape {shape}, coordinate {coordinate} is {shown_value}: coordinates must be finite", shown_value = splinessm_geometry::number::Shown(*value))]
    Coordinate {
        /// The shape.
        shape: usize,
        /// The coordinate (flat index).
        coordinate: usize,
        /// Its value.
        value: f64,
    },
    /// No random shapes were asked for.
    #[error("specificity needs at least 1 random shape, got 0")]
    NoSamples,
    /// More random numbers than [`MAX_DRAWS`] (`samples x (nS - 1)`).
    #[error("{samples} random shapes of {shapes} shapes are too many: the specificity draws at most {MAX_DRAWS} random numbers (samples x (shapes - 1)); choose fewer samples")]
    TooLarge {
        /// Random shapes asked for.
        samples: usize,
        /// Shapes of the population.
        shapes: usize,
    },
    /// More shapes than [`splinessm_geometry::limits::MAX_SHAPES`]: every measure decomposes
    /// `nS x nS` matrices.
    #[error("{0} shapes are too many: the quality measures take at most {max} shapes (they decompose nS x nS matrices, 3.2 GB at {max})", max = splinessm_geometry::limits::MAX_SHAPES)]
    TooManyShapes(usize),
    /// No modes were asked for.
    #[error("the measures need at least 1 mode, got 0")]
    NoModes,
    /// The eigensolver failed.
    #[error(transparent)]
    Stats(#[from] StatsError),
}

/// The weight of each landmark of `pop` for `weighting` (not normalized: [`quality`]
/// divides by their sum).
pub fn landmark_weights(pop: &PointPopulation, weighting: Weighting) -> Vec<f64> {
    let np = pop.n_points();
    match weighting {
        Weighting::Uniform => vec![1.0 / np as f64; np],
        Weighting::ArcLength => {
            let refs: Vec<&[f64]> = pop.shapes().iter().map(Vec::as_slice).collect();
            let mean = mean_of(&refs);
            match pop.grid() {
                Some((nu, nv)) => grid_area_weights(&mean, pop.dim(), nu, nv),
                None => polyline_weights(&mean, pop.dim()),
            }
        }
    }
}

/// Compactness, generalization and specificity of the model of `pop` with landmark
/// `weights` (any positive scale: they are normalized to sum 1), see the module docs.
///
/// # Errors
/// [`QualityError`] for weights that are not one finite non-negative number per landmark
/// with a positive total, a coordinate that is not finite, `samples` or `max_modes` 0, or
/// an eigensolver failure.
pub fn quality(
    pop: &PointPopulation,
    weights: &[f64],
    options: &QualityOptions,
) -> Result<Quality, QualityError> {
    quality_with_progress(pop, weights, options, &|_, _| {})
}

/// [`quality`], calling `progress(done, total)` (from any thread) as the leave-one-out
/// models of the generalization are fitted: the long part of the work, `nS` models of
/// `nS - 1` shapes each.
///
/// # Errors
/// As [`quality`].
pub fn quality_with_progress(
    pop: &PointPopulation,
    weights: &[f64],
    options: &QualityOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Quality, QualityError> {
    if options.samples == 0 {
        return Err(QualityError::NoSamples);
    }
    if pop.len() > splinessm_geometry::limits::MAX_SHAPES {
        return Err(QualityError::TooManyShapes(pop.len()));
    }
    let draws = options.samples.checked_mul(pop.len().saturating_sub(1));
    if draws.is_none_or(|d| d > MAX_DRAWS) {
        return Err(QualityError::TooLarge {
            samples: options.samples,
            shapes: pop.len(),
        });
    }
    let modes = mode_count(pop, options.max_modes)?;
    let weights = normalized(weights, pop.n_points())?;
    check_finite(pop)?;
    let shapes: Vec<&[f64]> = pop.shapes().iter().map(Vec::as_slice).collect();
    let model = Model::fit(&shapes, pop.dim(), &weights)?;
    Ok(Quality {
        compactness: compactness(&model.eigenvalues, shapes.len(), modes),
        generalization: generalization(&shapes, pop.dim(), &weights, modes, progress)?,
        specificity: specificity(&model, modes, options.samples, options.seed),
    })
}

/// `min(nS - 1, max_modes)`.
fn mode_count(pop: &PointPopulation, max_modes: Option<usize>) -> Result<usize, QualityError> {
    let all = pop.len() - 1;
    match max_modes {
        Some(0) => Err(QualityError::NoModes),
        Some(m) => Ok(m.min(all)),
        None => Ok(all),
    }
}

/// The weights divided by their sum, checked.
fn normalized(weights: &[f64], points: usize) -> Result<Vec<f64>, QualityError> {
    if weights.len() != points {
        return Err(QualityError::WeightCount {
            weights: weights.len(),
            points,
        });
    }
    if let Some((index, &value)) = weights
        .iter()
        .enumerate()
        .find(|(_, w)| !w.is_finite() || **w < 0.0)
    {
        return Err(QualityError::Weight { index, value });
    }
    let total: f64 = weights.iter().sum();
    if !(total > 0.0 && total.is_finite()) {
        return Err(QualityError::WeightTotal(total));
    }
    Ok(weights.iter().map(|w| w / total).collect())
}

fn check_finite(pop: &PointPopulation) -> Result<(), QualityError> {
    for (shape, x) in pop.shapes().iter().enumerate() {
        if let Some((coordinate, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(QualityError::Coordinate {
                shape,
                coordinate,
                value,
            });
        }
    }
    Ok(())
}

/// `C(M)` and `sigma_C(M)` for `M = 1 ..= modes` from the eigenvalues of `n` shapes.
fn compactness(eigenvalues: &[f64], n: usize, modes: usize) -> Vec<Measure> {
    let factor = (2.0 / n as f64).sqrt();
    let mut value = 0.0;
    (1..=modes)
        .map(|m| {
            value += eigenvalues.get(m - 1).copied().unwrap_or(0.0);
            Measure {
                modes: m,
                value,
                std_error: factor * value,
            }
        })
        .collect()
}

/// `G(M)` and `sigma_G(M)` for `M = 1 ..= modes`, leaving each shape out in turn.
fn generalization(
    shapes: &[&[f64]],
    dim: usize,
    weights: &[f64],
    modes: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<Measure>, QualityError> {
    let n = shapes.len();
    let errors: Vec<Vec<f64>> = if n > 2 && n - 1 > shapes[0].len() {
        let errors = downdated_errors(shapes, dim, weights, modes)?;
        progress(n, n);
        errors
    } else {
        let done = std::sync::atomic::AtomicUsize::new(0);
        (0..n)
            .into_par_iter()
            .map(|i| {
                let others: Vec<&[f64]> = (0..n).filter(|&j| j != i).map(|j| shapes[j]).collect();
                let model = Model::fit(&others, dim, weights)?;
                let errors = model.reconstruction_errors(shapes[i], modes);
                progress(
                    done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                    n,
                );
                Ok(errors)
            })
            .collect::<Result<_, QualityError>>()?
    };
    // An error list stops where its model has no more modes: later errors repeat its last.
    let at = |e: &Vec<f64>, m: usize| e.get(m - 1).or(e.last()).copied().unwrap_or(0.0);
    Ok((1..=modes)
        .map(|m| {
            let values: Vec<f64> = errors.iter().map(|e| at(e, m)).collect();
            let (mean, sigma) = mean_and_deviation(&values);
            Measure {
                modes: m,
                value: mean,
                std_error: sigma / ((n - 1) as f64).sqrt(),
            }
        })
        .collect())
}

/// The leave-one-out reconstruction errors `|x_i - x_i'(M)|^2_w`, `M = 1 ..= modes`, by
/// rank-one downdates of the scatter, for more shapes than landmark coordinates
/// (`n - 1 > D`). Without shape `i` the mean is `xbar - d_i / (n - 1)` and the scatter
/// `S - n / (n - 1) d_i d_i^T` (`d_i = x_i - xbar`), so the model of the other shapes is the
/// eigendecomposition of the `D x D` matrix `K_i = W^(1/2) S_-i W^(1/2) / (n - 2)` (eq. 9),
/// with modes `phi_m` proportional to `S_-i W^(1/2) w_m`: no pass over the other shapes,
/// `O(D^3)` per shape instead of `O(n D^2)`, so the whole measure is linear in `n`. The
/// spectrum's rounding cut, the modes and the reconstruction are those of [`Model`].
fn downdated_errors(
    shapes: &[&[f64]],
    dim: usize,
    weights: &[f64],
    modes: usize,
) -> Result<Vec<Vec<f64>>, QualityError> {
    use faer::linalg::matmul::matmul;
    use faer::{Accum, Side};
    let n = shapes.len();
    let width = shapes[0].len();
    let mean = mean_of(shapes);
    let xc = Mat::from_fn(n, width, |i, k| shapes[i][k] - mean[k]);
    let mut scatter = Mat::<f64>::zeros(width, width);
    matmul(
        scatter.as_mut(),
        Accum::Replace,
        xc.transpose(),
        xc.as_ref(),
        1.0,
        Par::Seq,
    );
    let wexp: Vec<f64> = (0..width).map(|k| weights[k / dim]).collect();
    let root: Vec<f64> = wexp.iter().map(|w| w.sqrt()).collect();
    let c = n as f64 / (n - 1) as f64;
    let denom = (n - 2) as f64;
    let dot = |a: &[f64], b: &[f64]| -> f64 {
        a.iter()
            .zip(b)
            .zip(&wexp)
            .map(|((x, y), w)| w * x * y)
            .sum()
    };
    (0..n)
        .into_par_iter()
        .map(|i| {
            let d: Vec<f64> = (0..width).map(|k| xc[(i, k)]).collect();
            // S_-i y = S y - c d (d . y).
            let downdated = |y: &[f64]| -> Vec<f64> {
                let dy: f64 = d.iter().zip(y).map(|(a, b)| a * b).sum();
                (0..width)
                    .map(|r| {
                        (0..width).map(|k| scatter[(r, k)] * y[k]).sum::<f64>() - c * d[r] * dy
                    })
                    .collect()
            };
            let k = Mat::from_fn(width, width, |r, q| {
                root[r] * (scatter[(r, q)] - c * d[r] * d[q]) * root[q] / denom
            });
            let evd = k
                .self_adjoint_eigen(Side::Lower)
                .map_err(|_| QualityError::Stats(StatsError::Eigen))?;
            let values = evd.S().column_vector();
            let u = evd.U();
            let top = values[width - 1].abs();
            let cut = top * f64::EPSILON * ((n - 1).max(width) as f64) * 16.0;
            let rank = (0..width)
                .rev()
                .take_while(|&m| values[m] > cut && values[m] > 0.0)
                .count();
            // x_i - xbar' = d + d / (n - 1) = c d.
            let mut residual: Vec<f64> = d.iter().map(|x| c * x).collect();
            let mut error = dot(&residual, &residual);
            // Past the rank the error stays: the list stops there (see `generalization`).
            Ok((0..modes.min(rank.max(1)))
                .map(|m| {
                    if m < rank {
                        let col = width - 1 - m;
                        let y: Vec<f64> = (0..width).map(|r| root[r] * u[(r, col)]).collect();
                        let mut phi = downdated(&y);
                        let norm = dot(&phi, &phi).sqrt();
                        phi.iter_mut().for_each(|p| *p /= norm);
                        let b = dot(&residual, &phi);
                        residual.iter_mut().zip(&phi).for_each(|(r, p)| *r -= b * p);
                        error = dot(&residual, &residual);
                    }
                    error
                })
                .collect())
        })
        .collect()
}

/// `S(M)` and `sigma_S(M)` for `M = 1 ..= modes` from `samples` random shapes of `model`.
fn specificity(model: &Model, modes: usize, samples: usize, seed: u64) -> Vec<Measure> {
    let n = model.len();
    let scores = model.scores();
    // tail[i][M] = sum_{m > M} s_im^2: the part of shape i outside the first M modes.
    let tail: Vec<Vec<f64>> = scores
        .iter()
        .map(|s| {
            let mut t = vec![0.0; s.len() + 1];
            for m in (0..s.len()).rev() {
                t[m] = t[m + 1] + s[m] * s[m];
            }
            t
        })
        .collect();
    // Every random shape draws nS - 1 numbers whatever `modes` is, so that S(M) does not
    // depend on how many modes are evaluated.
    let sd: Vec<f64> = (0..n - 1).map(|m| model.eigenvalue(m).sqrt()).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let draws: Vec<Vec<f64>> = (0..samples)
        .map(|_| {
            sd.iter()
                .map(|s| {
                    let z: f64 = StandardNormal.sample(&mut rng);
                    s * z
                })
                .collect()
        })
        .collect();
    // nearest[k][M - 1] = min_i |y_k(M) - x_i|^2_w
    //                   = min_i sum_{m <= M} (b_km - s_im)^2 + tail[i][M].
    // Past the model's rank the random shapes and the scores have no more terms, so the
    // distances stay: the lists stop there and the last value serves the later `M`.
    let active = modes.min(model.rank().max(1));
    let nearest: Vec<Vec<f64>> = draws
        .par_iter()
        .map(|b| {
            let mut head = vec![0.0; n];
            (0..active)
                .map(|m| {
                    let mut best = f64::INFINITY;
                    for (i, h) in head.iter_mut().enumerate() {
                        let s = scores[i].get(m).copied().unwrap_or(0.0);
                        *h += (b[m] - s) * (b[m] - s);
                        let t = tail[i].get(m + 1).copied().unwrap_or(0.0);
                        best = best.min(*h + t);
                    }
                    best
                })
                .collect()
        })
        .collect();
    (1..=modes)
        .map(|m| {
            let values: Vec<f64> = nearest.iter().map(|d| d[(m - 1).min(active - 1)]).collect();
            let (mean, sigma) = mean_and_deviation(&values);
            Measure {
                modes: m,
                value: mean,
                std_error: sigma / (samples as f64).sqrt(),
            }
        })
        .collect()
}

/// Mean and standard deviation (divisor the count) of `values`.
fn mean_and_deviation(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    (mean, var.sqrt())
}

/// Mean of flat shapes.
fn mean_of(shapes: &[&[f64]]) -> Vec<f64> {
    splinessm_stats::mean_of_shapes(shapes)
}

/// The PCA model of some shapes in the weighted metric, through the `n x n` Gram matrix.
struct Model {
    /// Landmark weights (sum 1), one per point.
    weights: Vec<f64>,
    dim: usize,
    /// `xbar`.
    mean: Vec<f64>,
    /// `x_i - xbar`.
    centered: Vec<Vec<f64>>,
    /// Eigenvalues, descending, rounding noise set to 0.
    eigenvalues: Vec<f64>,
    /// Unit eigenvectors `v_m` of the `n x n` covariance (columns), with the sign that
    /// fixes `phi_m`'s.
    vectors: Mat<f64>,
}

impl Model {
    fn fit(shapes: &[&[f64]], dim: usize, weights: &[f64]) -> Result<Self, QualityError> {
        let n = shapes.len();
        let width = shapes[0].len();
        if n < 2 {
            // One shape: the mean and no mode.
            return Ok(Self {
                weights: weights.to_vec(),
                dim,
                mean: shapes[0].to_vec(),
                centered: vec![vec![0.0; width]],
                eigenvalues: Vec::new(),
                vectors: Mat::zeros(1, 0),
            });
        }
        let values = Mat::from_fn(n, width, |i, k| shapes[i][k]);
        let samples = WeightedSamples::try_new(values, dim, weights.to_vec(), 1.0)?;
        let spectrum = Spectrum::of_features(&samples.features(), Par::Seq)?;
        let mean = samples.mean();
        let centered: Vec<Vec<f64>> = shapes
            .iter()
            .map(|x| x.iter().zip(&mean).map(|(a, b)| a - b).collect())
            .collect();
        let mut vectors = spectrum.shape_vectors;
        // The sign of phi_m = sum_i v_mi (x_i - xbar) / sqrt((n - 1) lambda_m): make its
        // dot product with a fixed generic vector positive.
        let probe: Vec<f64> = centered
            .iter()
            .map(|x| {
                x.iter()
                    .enumerate()
                    .map(|(k, v)| v * generic(k))
                    .sum::<f64>()
            })
            .collect();
        for m in 0..vectors.ncols() {
            let dot: f64 = (0..n).map(|i| vectors[(i, m)] * probe[i]).sum();
            if dot < 0.0 {
                for i in 0..n {
                    vectors[(i, m)] = -vectors[(i, m)];
                }
            }
        }
        Ok(Self {
            weights: weights.to_vec(),
            dim,
            mean,
            centered,
            eigenvalues: spectrum.eigenvalues,
            vectors,
        })
    }

    fn len(&self) -> usize {
        self.centered.len()
    }

    /// `lambda_m` (0-based; 0 past the spectrum).
    fn eigenvalue(&self, m: usize) -> f64 {
        self.eigenvalues.get(m).copied().unwrap_or(0.0)
    }

    /// The modes with a nonzero eigenvalue.
    fn rank(&self) -> usize {
        self.eigenvalues.iter().take_while(|&&l| l > 0.0).count()
    }

    /// `<a, b>_w`.
    fn dot(&self, a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .enumerate()
            .map(|(k, (x, y))| self.weights[k / self.dim] * x * y)
            .sum()
    }

    /// `s_im = <x_i - xbar, phi_m>_w = sqrt((n - 1) lambda_m) v_mi` for the modes of
    /// nonzero eigenvalue, one row per shape.
    fn scores(&self) -> Vec<Vec<f64>> {
        let n = self.len();
        let rank = self.rank();
        (0..n)
            .map(|i| {
                (0..rank)
                    .map(|m| ((n - 1) as f64 * self.eigenvalues[m]).sqrt() * self.vectors[(i, m)])
                    .collect()
            })
            .collect()
    }

    /// `phi_m` in landmark space, normalized in the metric (it is a unit vector but for
    /// rounding).
    fn mode(&self, m: usize) -> Vec<f64> {
        let mut phi = vec![0.0; self.mean.len()];
        for (i, x) in self.centered.iter().enumerate() {
            let v = self.vectors[(i, m)];
            phi.iter_mut().zip(x).for_each(|(p, c)| *p += v * c);
        }
        let norm = self.dot(&phi, &phi).sqrt();
        phi.iter_mut().for_each(|p| *p /= norm);
        phi
    }

    /// `|x - x'(M)|^2_w` for `M = 1 ..= modes`, `x'(M)` the projection of `x` on the mean
    /// plus the first `M` modes (the modes past the rank add nothing).
    fn reconstruction_errors(&self, x: &[f64], modes: usize) -> Vec<f64> {
        let mut residual: Vec<f64> = x.iter().zip(&self.mean).map(|(a, b)| a - b).collect();
        let rank = self.rank();
        let mut error = self.dot(&residual, &residual);
        (0..modes)
            .map(|m| {
                if m < rank {
                    // Modified Gram-Schmidt: project the residual, not x.
                    let phi = self.mode(m);
                    let b = self.dot(&residual, &phi);
                    residual.iter_mut().zip(&phi).for_each(|(r, p)| *r -= b * p);
                    error = self.dot(&residual, &residual);
                }
                error
            })
            .collect()
    }
}

/// A fixed vector of landmark space with no structure (fractional parts of multiples of the
/// golden ratio, in `[0.5, 1.5)`): a mode orthogonal to it to rounding is not expected.
fn generic(k: usize) -> f64 {
    let golden = 0.618_033_988_749_894_9;
    0.5 + ((k + 1) as f64 * golden).fract()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The leave-one-out errors by refitting the model of the other shapes, shape by shape
    /// (the road for fewer shapes than coordinates).
    fn by_refits(shapes: &[&[f64]], dim: usize, weights: &[f64], modes: usize) -> Vec<Vec<f64>> {
        let n = shapes.len();
        (0..n)
            .map(|i| {
                let others: Vec<&[f64]> = (0..n).filter(|&j| j != i).map(|j| shapes[j]).collect();
                Model::fit(&others, dim, weights)
                    .unwrap()
                    .reconstruction_errors(shapes[i], modes)
            })
            .collect()
    }

    /// The hands (40 outlines), every fourth landmark: 14 points, 28 coordinates < 39.
    fn hands() -> Vec<Vec<f64>> {
        let text = include_str!("../../../data/hands/hands.points.json");
        let v: serde_json::Value = serde_json::from_str(text).unwrap();
        v["shapes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| {
                s["points"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .step_by(4)
                    .flat_map(|p| p.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
                    .collect()
            })
            .collect()
    }

    #[test]
    fn downdates_of_the_scatter_equal_refits_on_the_hands() {
        let rows = hands();
        let shapes: Vec<&[f64]> = rows.iter().map(Vec::as_slice).collect();
        assert_eq!((shapes.len(), shapes[0].len()), (40, 28));
        let np = 14;
        let uniform = vec![1.0 / np as f64; np];
        let arc = {
            let w = polyline_weights(&mean_of(&shapes), 2);
            let t: f64 = w.iter().sum();
            w.iter().map(|x| x / t).collect::<Vec<_>>()
        };
        for weights in [uniform, arc] {
            let modes = 39;
            let fast = downdated_errors(&shapes, 2, &weights, modes).unwrap();
            let slow = by_refits(&shapes, 2, &weights, modes);
            let mut worst: f64 = 0.0;
            for (a, b) in fast.iter().zip(&slow) {
                // Relative to the error without modes, the scale of every later error.
                let scale = b[0];
                for (x, y) in a.iter().zip(b) {
                    worst = worst.max((x - y).abs() / scale);
                }
            }
            assert!(worst <= 1e-10, "largest relative difference {worst:e}");
            // The measure itself, through `quality`, takes the downdates here.
            let pop = PointPopulation::try_new(2, rows.clone(), None).unwrap();
            let q = quality(&pop, &weights, &QualityOptions::default()).unwrap();
            let g3 = fast.iter().map(|e| e[2]).sum::<f64>() / 40.0;
            assert!((q.generalization[2].value - g3).abs() <= 1e-14 * g3);
        }
    }
}
