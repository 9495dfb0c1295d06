//! # splinessm-covariance
//!
//! The covariance of a population of B-spline curves or surfaces in every form of Li &
//! Qian's paper, and the statistical shape model built from it:
//!
//! | formulation | method | equations |
//! |---|---|---|
//! | I | analytic | 20, 22 (summed over Bezier pieces), 44 under reparameterization |
//! | I | Gauss | 10, exact with Table 2's counts (error-controlled where they are not exact, [`adaptive`]) |
//! | I | mid-point | 26-27 |
//! | II | Gauss | 12-14, error-controlled by default for curves ([`adaptive`]) and surfaces without reparameterizations ([`adaptive_surface`]) |
//! | II | mid-point | 28-30 |
//! | discrete (points) | plain / weighted | 7a, 26-27 / 28-30 |
//!
//! The pipeline is rule ([`rule`]) -> samples -> weights ([`weights`]) -> Gram and spectrum
//! (`splinessm-stats`), run by one engine ([`family`]): a [`ShapeFamily`] (curves,
//! surfaces) owns the rule on its breaks, the samples `S_i(R_i(u))` with their derivatives,
//! the weights and the pull-back of gradients to reparameterization coefficients, and both
//! the forward covariance and the optimizer of `splinessm-mdl` run on it. Without
//! reparameterizations the quadrature is folded into a weighted mass matrix
//! ([`coefficient`]); the analytic road replaces rule, samples and weights by the exact mass
//! matrix ([`mass`]). On one basis, count, mean and scatter of the control points determine
//! the spectrum and the model, and merge shard by shard ([`moments`]).
//!
//! A population integrates over its shapes' common knot domain (shapes whose domains differ
//! are refused), so analytic, Gauss and mid-point roads integrate the same integral.
//!
//! The closed form and Gauss with the counts of Table 2 give the same covariance, and
//! formulation II does not change when one reparameterization is applied to every shape:
//!
//! ```
//! use splinessm_covariance::{
//!     curve_covariance, CovarianceOptions, CurvePopulation, Formulation, Method, Par,
//! };
//! let curves = splinessm_paper::line_bump(4).unwrap();
//! let pop = CurvePopulation::try_new(curves.clone(), vec![]).unwrap();
//! let exact = curve_covariance(&pop, &CovarianceOptions::default()).unwrap();
//! let gauss = CovarianceOptions { method: Some(Method::Gauss), ..Default::default() };
//! let gauss = curve_covariance(&pop, &gauss).unwrap();
//! let (a, b) = (exact.frobenius(Par::Seq), gauss.frobenius(Par::Seq));
//! assert!((a - b).abs() < 1e-12 * a, "{a} {b}");
//!
//! let ii = CovarianceOptions { formulation: Formulation::II, ..Default::default() };
//! let r = splinessm_paper::line_bump_reparams().ra;
//! let moved = CurvePopulation::try_new(curves, vec![Some(r); 4]).unwrap();
//! let (c, d) = (
//!     curve_covariance(&pop, &ii).unwrap().frobenius(Par::Seq),
//!     curve_covariance(&moved, &ii).unwrap().frobenius(Par::Seq),
//! );
//! assert!((c - d).abs() < 1e-6 * c, "{c} {d}");
//! ```

#![warn(missing_docs)]

pub mod adaptive;
pub mod adaptive_surface;
pub mod align;
pub mod analytic;
pub mod banded;
pub mod closed;
pub mod closed_start;
pub mod coefficient;
mod error;
pub mod family;
mod formulation;
pub mod mass;
pub mod model;
pub mod moments;
mod options;
mod population;
pub mod projection;
pub mod quality;
mod reparam_analytic;
pub mod rule;
pub mod sampled_align;
pub mod weights;

pub use adaptive::{QuadratureEstimate, DEFAULT_TOLERANCE};
pub use closed::{
    align_closed, closed_covariance, closed_model, common_closed_basis, ClosedFamily,
    ClosedPopulation,
};
pub use error::CovarianceError;
pub use family::{
    CurveFamily, Integration, JacobianTerm, Needs, ShapeFamily, SurfaceFamily, Weighting,
};
pub use formulation::{
    curve_breaks, curve_covariance, integration_of, point_covariance, surface_covariance,
    Covariance,
};
pub use moments::{Basis, MomentModel, Moments};
pub use options::{
    default_gauss_points_ii, exact_gauss_points_i, CovarianceOptions, Formulation, Method,
    DEFAULT_MIDPOINT_POINTS,
};
pub use population::{CurvePopulation, PointPopulation, SurfacePopulation};
pub use splinessm_stats::{Par, Spectrum};
