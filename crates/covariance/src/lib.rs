//! # splinessm-covariance
//!
//! The covariance of a population of B-spline curves or surfaces in every form of Li &
//! Qian's paper, and the statistical shape model built from it:
//!
//! | formulation | method | equations |
//! |---|---|---|
//! | I | analytic | 20, 22 (summed over Bezier pieces), 44 under reparameterization |
//! | I | Gauss | 10, exact with Table 2's counts |
//! | I | mid-point | 26-27 |
//! | II | Gauss | 12-14 |
//! | II | mid-point | 28-30 |
//! | discrete (points) | plain / weighted | 7a, 26-27 / 28-30 |
//!
//! The pipeline is rule ([`rule`]) -> samples ([`sampling`]) -> weights ([`weights`]) ->
//! Gram and spectrum (`splinessm-stats`); the analytic road replaces the first three by the
//! exact mass matrix ([`mass`]).

pub mod align;
pub mod analytic;
pub mod banded;
pub mod coefficient;
mod error;
mod formulation;
pub mod mass;
pub mod model;
mod options;
mod population;
pub mod quality;
mod reparam_analytic;
pub mod rule;
pub mod sampling;
pub mod weights;

pub use error::CovarianceError;
pub use formulation::{
    curve_breaks, curve_covariance, point_covariance, surface_covariance, Covariance,
};
pub use options::{
    default_gauss_points_ii, exact_gauss_points_i, CovarianceOptions, Formulation, Method,
    DEFAULT_MIDPOINT_POINTS,
};
pub use population::{CurvePopulation, PointPopulation, SurfacePopulation};
pub use splinessm_stats::{Par, Spectrum};
