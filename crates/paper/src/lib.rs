//! # splinessm-paper
//!
//! The example populations of Li & Qian, *Covariance Matrix of A Shape Population: A Tale
//! on Spline Setting* (Sec. 6), built in so that the paper's numbers can be reproduced and
//! the command line can write them as population files:
//!
//! | example | paper | shapes | here |
//! |---|---|---|---|
//! | quarter circles | eq. 49, Fig. 3 | 4 exact arcs, sampled by angle, `x` or chord | [`quarter_circle_functions`], [`quarter_circles`], [`quarter_circle_points_population`], [`quarter_circle_curves`] |
//! | line-bump | Sec. 6.3, Fig. 9-12 | 4 quadratic B-spline curves, 12 control points | [`line_bump`], [`line_bump_reparams`] (Fig. 10(b)) |
//! | plane-bump | Sec. 6.2, Fig. 6-8 | 4 bi-quadratic B-spline surfaces, 11 x 11 control points | [`plane_bump`] |
//!
//! The paper does not give the bump benchmarks' coordinates; the ones chosen here are
//! documented on [`LineBumpDesign::PAPER`] and [`PlaneBumpDesign::PAPER`], and the values
//! they give next to the paper's in `docs/examples.md`.
//!
//! ```
//! use splinessm_paper::{ExampleName, SamplingScheme};
//! let name: ExampleName = "line-bump".parse().unwrap();
//! assert_eq!(name, ExampleName::LineBump);
//! let points = splinessm_paper::quarter_circle_points_population(SamplingScheme::Angle, 16).unwrap();
//! assert_eq!((points.len(), points.dim, points.n_points()), (4, 2, 16));
//! ```

#![warn(missing_docs)]

use std::fmt;
use std::str::FromStr;

use splinessm_geometry::GeometryError;
use thiserror::Error;

mod bump;
mod bump_family;
mod quarter;
mod surface_reparams;

pub use bump::{
    line_bump, line_bump_reparams, plane_bump, LineBumpDesign, LineBumpReparams, PlaneBumpDesign,
};
pub use bump_family::{bump_centre, LineBumpFamily, FAMILY_START_RANGE};
pub use quarter::{
    quarter_circle_curves, quarter_circle_derivatives, quarter_circle_functions,
    quarter_circle_parameters, quarter_circle_points_population, quarter_circles, PlaneCurveFn,
    PointSets, SamplingScheme, CUBIC_ARC_ARM,
};
pub use surface_reparams::{cellwise_reparam, smooth_reparam};

/// Number of shapes of every example of the paper (`nS = 4` in Fig. 3, 6 and 9).
pub const PAPER_N_SHAPES: usize = 4;

pub use splinessm_geometry::limits::MAX_COORDINATES;

/// [`ExampleError::TooLarge`] unless `count` items of `per_item` coordinates fit in
/// [`MAX_COORDINATES`].
fn check_size(count: usize, per_item: usize, what: &'static str) -> Result<(), ExampleError> {
    match count.checked_mul(per_item) {
        Some(total) if total <= MAX_COORDINATES => Ok(()),
        _ => Err(ExampleError::TooLarge { count, what }),
    }
}

/// Why an example could not be built or named.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ExampleError {
    /// A sampling scheme needs at least the two end points of each arc.
    #[error("a sampled arc needs at least 2 points, got {0}")]
    TooFewPoints(usize),
    /// A population of no shapes was asked for.
    #[error("an example population needs at least one shape, got 0")]
    NoShapes,
    /// So many shapes or points that the population would exceed [`MAX_COORDINATES`].
    #[error("{count} {what} would make more than {MAX_COORDINATES} coordinates in all: choose a smaller count")]
    TooLarge {
        /// The count asked for.
        count: usize,
        /// `"shapes"` or `"points per arc"`.
        what: &'static str,
    },
    /// A bump design whose bump does not fit its control net.
    #[error("bump design: {0}")]
    Design(String),
    /// The geometry kernel refused a shape (a design with non-finite numbers).
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// Not one of [`ExampleName::ALL`]'s names.
    #[error("unknown example {0:?}: expected one of quarter-circles, line-bump, plane-bump")]
    UnknownExample(String),
    /// Not one of [`SamplingScheme::ALL`]'s names.
    #[error("unknown sampling scheme {0:?}: expected one of angle, x, chord, chord-radial")]
    UnknownScheme(String),
}

/// The built-in examples, by their command-line names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ExampleName {
    /// `"quarter-circles"`: the four arcs of eq. 49 (Fig. 3), as landmarks
    /// ([`quarter_circle_points_population`]) or cubic curves ([`quarter_circle_curves`]).
    QuarterCircles,
    /// `"line-bump"`: the curves of Fig. 9 ([`line_bump`]).
    LineBump,
    /// `"plane-bump"`: the surfaces of Fig. 6 ([`plane_bump`]).
    PlaneBump,
}

impl ExampleName {
    /// Every example.
    pub const ALL: [ExampleName; 3] = [Self::QuarterCircles, Self::LineBump, Self::PlaneBump];

    /// The command-line name: `"quarter-circles"`, `"line-bump"` or `"plane-bump"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::QuarterCircles => "quarter-circles",
            Self::LineBump => "line-bump",
            Self::PlaneBump => "plane-bump",
        }
    }

    /// Parses a command-line name (case-insensitive, `_` taken for `-`).
    ///
    /// # Errors
    /// [`ExampleError::UnknownExample`] for any other name.
    #[allow(clippy::should_implement_trait)] // `FromStr` is implemented too; this reads better.
    pub fn from_str(s: &str) -> Result<Self, ExampleError> {
        let key = s.to_ascii_lowercase().replace('_', "-");
        Self::ALL
            .into_iter()
            .find(|e| e.name() == key)
            .ok_or_else(|| ExampleError::UnknownExample(s.to_string()))
    }

    /// One line on what the example is, for command-line help.
    pub fn description(self) -> &'static str {
        match self {
            Self::QuarterCircles => "the four quarter circles of eq. 49 (Fig. 3)",
            Self::LineBump => {
                "4 quadratic B-spline line-bumps, 12 control points (Fig. 9, Sec. 6.3)"
            }
            Self::PlaneBump => {
                "4 bi-quadratic B-spline plane-bumps, 11 x 11 control points (Fig. 6, Sec. 6.2)"
            }
        }
    }
}

impl fmt::Display for ExampleName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ExampleName {
    type Err = ExampleError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ExampleName::from_str(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for e in ExampleName::ALL {
            assert_eq!(e.name().parse::<ExampleName>().unwrap(), e);
            assert_eq!(e.to_string(), e.name());
        }
        assert_eq!(
            ExampleName::from_str("Plane_Bump").unwrap(),
            ExampleName::PlaneBump
        );
        assert!(matches!(
            "circle".parse::<ExampleName>(),
            Err(ExampleError::UnknownExample(_))
        ));
        for s in SamplingScheme::ALL {
            assert_eq!(s.name().parse::<SamplingScheme>().unwrap(), s);
        }
        assert!("y".parse::<SamplingScheme>().is_err());
    }
}
