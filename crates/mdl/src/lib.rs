//! # splinessm-mdl
//!
//! Correspondence optimization by minimum description length (Sec. 5 of Li & Qian): every
//! shape but the first gets a B-spline reparameterization `R_i`, and the coefficients are
//! chosen to minimize Thodberg's description length (eq. 47a) of the covariance of the
//! reparameterized shapes, with analytic gradients (eigenvalue derivatives `v^T dC v`) and
//! every iterate a valid reparameterization (eq. 32 by construction for curves, eq. 34 by a
//! certificate for surfaces).

pub mod curve_objective;
mod eigen;
pub mod lbfgs;
pub mod objective;
pub mod optimize;
mod parallel;
pub mod param;
pub mod surface_objective;

pub use curve_objective::{CurveObjective, Evaluation, Integration};
pub use lbfgs::{Record, Stopping, Termination};
pub use objective::{
    default_lambda_cut, description_length, description_length_derivative, DEFAULT_RELATIVE_NOISE,
};
pub use optimize::{
    optimize_curves, optimize_surfaces, CurveOptimization, CurveOptions, Optimization,
    OptimizeError, SurfaceOptimization,
};
pub use param::{CurveParam, SurfaceParam};
