//! # splinessm
//!
//! Statistical shape models of populations of curves and surfaces represented as
//! B-splines, after Li & Qian, *Covariance Matrix of A Shape Population: A Tale on Spline
//! Setting*. Instead of sampling landmarks and running PCA on the points, splinessm
//! computes the covariance of the *continuous* shapes, exactly (formulation I in closed
//! form, eq. 20/22/44) or by quadrature (formulation II, eq. 12, weighted by the Jacobian of
//! the mean shape and independent of the parameterization), and optimizes the
//! correspondence between shapes by minimum description length (eq. 47).
//!
//! This crate is the one dependency a program needs: every command of the `splinessm`
//! command line is a thin front on the functions below, which choose every default.
//!
//! ## The pipeline
//!
//! ```text
//! file ──read──▶ Population ──(align)──▶ shapes S_i(R_i(u))
//!   ──quadrature rule──▶ samples ──weights──▶ Gram matrix ──▶ spectrum ──▶ ShapeModel
//!                                               └──▶ description length ──▶ optimize (R_i)
//! ```
//!
//! | step | function |
//! |---|---|
//! | read and write every format by extension (`.json`, `.npy`, `.csv`, `.txt`; `.vtk`, `.vtp`, `.ply` for 3-D viewers) | [`read`], [`read_with`], [`write`], [`write_to`] |
//! | fit B-splines to point data | [`fit`] |
//! | Procrustes alignment of the continuous shapes | [`align`] |
//! | the covariance, its norm (eq. 48) and spectrum | [`covariance`], [`CovarianceSummary`] |
//! | the shape model: mean, modes, scores; saved and loaded | [`ShapeModel`] |
//! | scores of new shapes and their residuals; shapes from scores | [`ShapeModel::project`], [`ShapeModel::reconstruct`], [`Scores`] |
//! | mergeable moments (count, mean, scatter) of shards, and the model from them | [`Moments`] |
//! | correspondence by minimum description length | [`optimize`] |
//! | compactness, generalization, specificity | [`evaluate`] |
//!
//! ## From a file to a model
//!
//! ```
//! # let dir = tempfile::tempdir().unwrap();
//! # let path = dir.path().join("line-bump.json");
//! # splinessm::write(&splinessm::example("line-bump", None)?, &path)?;
//! use splinessm::{ModelOptions, ShapeModel};
//! let population = splinessm::read(&path)?;
//! let model = ShapeModel::fit(&population, &ModelOptions::default())?;
//! println!("first mode explains {:.1} %", 100.0 * model.explained_variance[0]);
//! model.save(dir.path().join("model.json"))?;
//! # assert!(model.explained_variance[0] > 0.5);
//! # Ok::<(), splinessm::Error>(())
//! ```
//!
//! The layers below the facade (geometry, statistics, covariance, files, fitting, MDL,
//! the paper's populations and plots) are re-exported in [`layers`] for work the facade
//! does not cover.

#![warn(missing_docs)]

mod align;
mod covariance;
mod error;
mod evaluate;
mod examples;
mod figures;
mod fitting;
mod frame;
mod model;
mod moments;
mod optimize;
mod population;
mod pretty;
pub mod progress;
mod projection;
pub mod studies;

pub use align::{
    align, align_counted, align_report, AlignOptions, Alignment, Reference, Similarity,
};
pub use covariance::{
    covariance, formulation_name, method_name, Covariance, CovarianceOptions, CovarianceSummary,
    Formulation, Method, Par, QuadratureEstimate, DEFAULT_TOLERANCE, MATRIX_UP_TO,
};
pub use error::{Error, Result};
pub use evaluate::{
    evaluate, evaluate_with_progress, landmarks, quality_of, weighting_name, EvaluateOptions,
    Evaluation, Measure, Quality, QualityOptions, Weighting, DEFAULT_LANDMARKS, DEFAULT_SAMPLES,
    DEFAULT_SEED,
};
pub use examples::{example_population, ExampleName, SamplingScheme};
pub use figures::{model_figure, optimization_figures, quality_figure, FigureStyle};
pub use fitting::{
    fit, fit_closed, fit_closed_with, FitOptions, FitSummary, Fitted, KnotPlacement,
    Parameterization, ShapeFit, SWING_OVER_MAX, SWING_SHARE,
};
pub use frame::{align_onto, ProjectOptions};
pub use model::{ModelOptions, Provenance, ShapeModel};
pub use moments::{Moments, MOMENTS_MAGIC, MOMENTS_VERSION};
pub use optimize::{
    default_rule_landmarks, optimize, AlignmentReport, BeforeAfter, ClosedOptimization,
    CurveOptimization, Integration, OptimizationReport, OptimizeMethod, OptimizeOptions, Optimized,
    Outcome, Record, Search, SurfaceOptimization, Termination, ALIGN_ROUND_ITERATIONS,
    LANDMARKS_PER_SPAN, MAX_DEFAULT_RULE_LANDMARKS, MAX_SURFACE_LANDMARKS,
};
pub use population::{
    check_population, example, names, read, read_noted, read_with, sample, write, write_to,
    ClosedShape, CurveShape, Direction, Format, FormatError, Layout, MeshOptions, Order,
    PointShape, Population, ReadOptions, Scheme, ShapeId, ShapeKind, SurfaceShape,
};
pub use projection::Scores;
pub use splinessm_covariance::closed_start::Orientation;

/// The layers below the facade.
pub mod layers {
    pub use splinessm_covariance as covariance;
    pub use splinessm_fit as fit;
    pub use splinessm_geometry as geometry;
    pub use splinessm_io as io;
    pub use splinessm_mdl as mdl;
    pub use splinessm_paper as paper;
    pub use splinessm_plot as plot;
    pub use splinessm_stats as stats;
}
