//! # splinessm-geometry
//!
//! The B-spline geometry kernel of splinessm (Li & Qian, *Covariance Matrix of A Shape
//! Population: A Tale on Spline Setting*): validated clamped knot vectors and their basis
//! functions, B-spline curves in any dimension (open and closed, on periodic knots) and
//! tensor-product surfaces, knot insertion
//! and refinement, degree elevation, Bezier extraction, the Bernstein algebra of the paper
//! (eq. 18-19 and 40-41), and Gauss-Legendre and mid-point quadrature rules.
//!
//! This crate knows nothing of statistics or files.
//!
//! ```
//! use splinessm_geometry::{BSplineCurve, KnotVector};
//! let knots = KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]).unwrap();
//! let curve = BSplineCurve::try_new(knots, &[vec![0.0, 0.0], vec![1.0, 2.0], vec![2.0, 2.0], vec![3.0, 0.0]]).unwrap();
//! let fine = curve.insert_knot(0.25, 1).unwrap();
//! let (a, b) = (curve.point(0.3), fine.point(0.3));
//! assert!((a[0] - b[0]).abs() < 1e-14 && (a[1] - b[1]).abs() < 1e-14);
//! ```

// The algorithms follow The NURBS Book's index notation; index loops keep them checkable
// line by line against the book.
#![allow(clippy::needless_range_loop, clippy::explicit_counter_loop)]
#![warn(missing_docs)]

pub mod bernstein;
mod bezier;
mod common;
mod compose;
mod compose_closed;
mod curve;
mod error;
mod knot;
pub mod limits;
mod net;
pub mod number;
mod periodic;
mod piecewise;
pub mod quadrature;
mod reparam;
mod start;
mod surface;

pub use bezier::{BezierCurve, BezierSurface};
pub use common::{common_basis_curves, common_basis_surfaces, curves_share_basis};
pub use compose::{compose_curve, compose_surface, composed_breaks, union_breaks, ComposeError};
pub use compose_closed::{closed_composed_breaks, closed_origin, compose_closed};
pub use curve::BSplineCurve;
pub use error::{GeometryError, KnotError};
pub use knot::{BasisWork, KnotVector};
pub use periodic::{ClosedCurve, ClosedReparam, PeriodicError, PeriodicKnots};
pub use piecewise::Piecewise;
pub use reparam::{CurveReparam, ReparamError, SurfaceReparam};
pub use surface::{BSplineSurface, Direction, SurfaceWork};
