//! # splinessm-fit
//!
//! Least-squares B-spline fitting of point data, the step that turns landmarks or scans
//! into the B-spline shapes whose covariance splinessm computes (Li & Qian, *Covariance
//! Matrix of A Shape Population: A Tale on Spline Setting*, Sec. 6.1, Fig. 4-5; The NURBS
//! Book, Sec. 9.2 and 9.4.1):
//!
//! ```text
//! min_{P_i} sum_j |Q_j - S(t_j)|^2
//! ```
//!
//! | step | module | choices |
//! |---|---|---|
//! | data parameters `t_j` | [`parameterize`] | [`Parameterization::Uniform`], [`ChordLength`](Parameterization::ChordLength) (default), [`Centripetal`](Parameterization::Centripetal) |
//! | knots | [`knots`] | [`KnotPlacement::Uniform`] (default), [`Average`](KnotPlacement::Average) |
//! | control points | [`curve`], [`surface`] | QR least squares; end points free or interpolated |
//! | closed outlines | [`closed`] | periodic uniform knots, closing chord in the parameters, QR least squares |
//!
//! No smoothing term is added: the defaults solve exactly the textbook problem.
//!
//! ```
//! use splinessm_fit::{fit_curve, CurveFitOptions};
//! // 50 points on a quarter circle, a cubic with 8 control points, chord length.
//! let pts: Vec<Vec<f64>> = (0..50)
//!     .map(|j| { let a = j as f64 / 49.0 * std::f64::consts::FRAC_PI_2; vec![a.cos(), a.sin()] })
//!     .collect();
//! let options = CurveFitOptions { n_control: 8, ..CurveFitOptions::default() };
//! let fit = fit_curve(&pts, &options).unwrap();
//! assert_eq!(fit.curve.n_control(), 8);
//! assert!(fit.residuals.max < 1e-4);
//! ```

// The algorithms follow The NURBS Book's index notation.
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

pub mod closed;
pub mod curve;
mod data;
mod error;
pub mod knots;
pub mod parameterize;
mod solve;
pub mod surface;

pub use closed::{
    closed_parameters, fit_closed_curve, fit_closed_curve_with, ClosedCurveFit, REPEATED_LAST,
};
pub use curve::{fit_curve, fit_curve_with, CurveFit, CurveFitOptions, Residuals, BETWEEN_SAMPLES};
pub use error::FitError;
pub use knots::{fit_knots, KnotPlacement};
pub use parameterize::{grid_parameters, parameters, Parameterization};
pub use surface::{fit_surface, fit_surface_with, SurfaceFit, SurfaceFitOptions};
