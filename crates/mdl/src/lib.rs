//! # splinessm-mdl
//!
//! Correspondence optimization by minimum description length (Sec. 5 of Li & Qian): every
//! shape but the first gets a B-spline reparameterization `R_i`, and the coefficients are
//! chosen to minimize Thodberg's description length (eq. 47a) of the covariance of the
//! reparameterized shapes, with analytic gradients (eigenvalue derivatives `v^T dC v`) and
//! every iterate a valid reparameterization (eq. 32 by construction for curves, eq. 34 by a
//! certificate for surfaces).
//!
//! The objectives run on the engine of `splinessm-covariance` ([`splinessm_covariance::family`]):
//! the same rule, samples and weights as the forward covariance, one generic evaluation for
//! curves and surfaces, and the Gram, spectrum and gradient kernel of `splinessm-stats`.
//!
//! ```
//! use splinessm_mdl::lbfgs::Stopping;
//! use splinessm_mdl::{description_length, optimize_curves, CurveOptions, Integration};
//! // Both branches of eq. 47a meet at lambda_cut.
//! assert_eq!(description_length(&[2.0], 2.0), 1.0);
//! let curves = splinessm_paper::line_bump(4).unwrap();
//! let options = CurveOptions {
//!     integration: Integration::Midpoint(19),
//!     stopping: Stopping { max_iterations: 40, ..Stopping::default() },
//!     ..CurveOptions::default()
//! };
//! let result = optimize_curves(curves, &options, &mut |_| {}).unwrap();
//! assert!(result.last.description_length < result.initial.description_length);
//! assert_eq!(result.reparams.len(), 4);
//! ```

#![warn(missing_docs)]

pub mod closed;
pub mod curve_objective;
pub mod lbfgs;
pub mod objective;
pub mod optimize;
mod parallel;
pub mod param;
pub mod register;
mod sampled;
pub mod search;
pub mod surface_objective;

pub use closed::{
    best_shift, optimize_closed, optimize_closed_from, ClosedObjective, ClosedOptimization,
};
pub use curve_objective::{CurveObjective, Evaluation, Integration, ObjectiveError, Road};
pub use lbfgs::{Memory, Record, Stopping, Termination, DENSE_VARIABLES};
pub use objective::{
    default_lambda_cut, description_length, description_length_derivative, DEFAULT_RELATIVE_NOISE,
};
pub use optimize::{
    optimize_curves, optimize_curves_from, optimize_surfaces, optimize_surfaces_from,
    CurveOptimization, CurveOptions, Optimization, OptimizeError, SurfaceOptimization,
};
pub use param::{ClosedParam, CurveParam, SurfaceParam};
pub use search::Search;
