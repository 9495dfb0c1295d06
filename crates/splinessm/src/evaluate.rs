//! The quality of the shape model of a population (Davies et al., IEEE TMI 2002):
//! compactness, generalization and specificity against the number of modes, on landmarks.

use serde::{Deserialize, Serialize};
use splinessm_covariance::quality::{landmark_weights, quality, quality_with_progress};
pub use splinessm_covariance::quality::{
    Measure, Quality, QualityOptions, Weighting, DEFAULT_SAMPLES, DEFAULT_SEED,
};
use splinessm_covariance::PointPopulation;

use crate::align::AlignOptions;
use crate::error::{Error, Result};
use crate::population::{sample, shapes, Population, Scheme, Shapes};

/// Landmarks per curve (per direction on a surface) unless asked otherwise.
pub const DEFAULT_LANDMARKS: usize = 64;

/// Options of [`evaluate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvaluateOptions {
    /// Landmarks per curve, or an `N x N` grid per surface, at the mid-points
    /// `u_j = (j + 1/2) / N` through each shape's reparameterization; `None` for
    /// [`DEFAULT_LANDMARKS`]. Must be `None` for a points population, which is evaluated on
    /// its own landmarks.
    pub landmarks: Option<usize>,
    /// The weight of each landmark in the distances.
    pub weighting: Weighting,
    /// Random shapes, seed and modes of the measures.
    pub quality: QualityOptions,
    /// Procrustes alignment of the continuous shapes before the landmarks are taken
    /// ([`crate::align`]: reparameterized shapes through their samples on an exact rule),
    /// or none (the default).
    pub align: Option<AlignOptions>,
}

impl Default for EvaluateOptions {
    fn default() -> Self {
        Self {
            landmarks: None,
            weighting: Weighting::Uniform,
            quality: QualityOptions::default(),
            align: None,
        }
    }
}

/// The landmarks a population is evaluated on: its own (points), or `count` mid-point
/// landmarks per curve (`count x count` per surface; [`DEFAULT_LANDMARKS`] when `None`).
///
/// # Errors
/// [`Error::Invalid`] for a count given with a points population, a count of 0, or more
/// coordinates than the library's limit.
pub fn landmarks(population: &Population, count: Option<usize>) -> Result<PointPopulation> {
    let points = match population {
        Population::Points(_) => {
            if let Some(n) = count {
                return Err(Error::Invalid(format!(
                    "{n} landmarks: a points population is evaluated on its own landmarks"
                )));
            }
            shapes(population)?
        }
        Population::Curves(_) | Population::Closed(_) | Population::Surfaces(_) => {
            let n = count.unwrap_or(DEFAULT_LANDMARKS);
            if n == 0 {
                return Err(Error::Invalid(
                    "the number of landmarks must be at least 1".into(),
                ));
            }
            shapes(&sample(population, Scheme::Midpoint, n)?)?
        }
    };
    match points {
        Shapes::Points(p) => Ok(p),
        _ => unreachable!("landmarks are a points population"),
    }
}

/// The quality of a population's model and what it was measured on: the object that
/// `splinessm evaluate --json` prints (with the population's path added there).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// `curve`, `surface` or `points`.
    pub kind: String,
    /// Number of shapes.
    pub n_shapes: usize,
    /// Spatial dimension.
    pub dim: usize,
    /// Landmarks per shape.
    pub landmarks: usize,
    /// The landmark grid, for surfaces.
    pub grid: Option<[usize; 2]>,
    /// `uniform`, `arclength`, or `area` (the arc-length weighting of a grid), as the
    /// optimization report says.
    pub weights: String,
    /// Random shapes of the specificity.
    pub samples: usize,
    /// Their seed.
    pub seed: u64,
    /// Whether the shapes were aligned first.
    #[serde(default)]
    pub aligned: bool,
    /// Compactness `C(M)`.
    pub compactness: Vec<Measure>,
    /// Generalization `G(M)` (leave one out).
    pub generalization: Vec<Measure>,
    /// Specificity `S(M)`.
    pub specificity: Vec<Measure>,
}

impl Evaluation {
    /// The three measures alone.
    pub fn quality(&self) -> Quality {
        Quality {
            compactness: self.compactness.clone(),
            generalization: self.generalization.clone(),
            specificity: self.specificity.clone(),
        }
    }
}

/// The name of a landmark weighting (`uniform`, `arclength`).
pub fn weighting_name(w: Weighting) -> &'static str {
    match w {
        Weighting::Uniform => "uniform",
        Weighting::ArcLength => "arclength",
    }
}

/// Compactness, generalization and specificity of the model of `population` against the
/// number of modes, with their standard errors, on landmarks (see [`landmarks`]).
///
/// # Errors
/// [`Error::Invalid`] for landmark counts that do not apply, [`Error::Quality`] from the
/// measures, [`Error::Covariance`] from the alignment.
///
/// ```
/// use splinessm::{evaluate, EvaluateOptions};
/// let pop = splinessm::example("line-bump", None)?;
/// let e = evaluate(&pop, &EvaluateOptions { landmarks: Some(32), ..Default::default() })?;
/// assert_eq!(e.compactness.len(), 3); // M = 1 .. nS - 1
/// assert!(e.compactness[2].value >= e.compactness[0].value);
/// # Ok::<(), splinessm::Error>(())
/// ```
pub fn evaluate(population: &Population, options: &EvaluateOptions) -> Result<Evaluation> {
    evaluate_with_progress(population, options, &|_, _| {})
}

/// [`evaluate`], calling `progress(done, total)` (from any thread) as the leave-one-out
/// models of the generalization are fitted, the long part of the work: `nS` models of
/// `nS - 1` shapes, each an eigendecomposition of the `(nS - 1)`-square Gram of the
/// landmarks, so the time grows about as `nS^4` (about as `nS^3 nP d` while the landmark
/// coordinates `nP d` outnumber the shapes). A front end learns the rate from the first
/// calls and can say how long the rest will take.
///
/// # Errors
/// As [`evaluate`].
pub fn evaluate_with_progress(
    population: &Population,
    options: &EvaluateOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Evaluation> {
    crate::population::check(population)?;
    crate::population::check_range(population)?;
    let aligned;
    let population = match &options.align {
        Some(a) => {
            aligned = crate::align::align(population, a)?;
            &aligned
        }
        None => population,
    };
    let points = landmarks(population, options.landmarks)?;
    let w = landmark_weights(&points, options.weighting);
    let q = quality_with_progress(&points, &w, &options.quality, progress)?;
    Ok(Evaluation {
        kind: population.kind().as_str().into(),
        n_shapes: points.len(),
        dim: points.dim(),
        landmarks: points.n_points(),
        grid: points.grid().map(|(u, v)| [u, v]),
        // The weight of eq. 30 on a grid is the area around each landmark.
        weights: match (options.weighting, points.grid()) {
            (Weighting::ArcLength, Some(_)) => "area",
            (w, _) => weighting_name(w),
        }
        .into(),
        samples: options.quality.samples,
        seed: options.quality.seed,
        aligned: options.align.is_some(),
        compactness: q.compactness,
        generalization: q.generalization,
        specificity: q.specificity,
    })
}

/// The quality measures of a landmark population with the given weighting.
///
/// # Errors
/// [`Error::Quality`] from the measures.
pub fn quality_of(
    points: &PointPopulation,
    weighting: Weighting,
    options: &QualityOptions,
) -> Result<Quality> {
    let w = landmark_weights(points, weighting);
    Ok(quality(points, &w, options)?)
}
