//! Why a fit could not be made. Every variant carries the offending index and values, so
//! that a caller can name the point (and, one level up, the shape) that is wrong.

use splinessm_geometry::{GeometryError, KnotError, PeriodicError};
use thiserror::Error;

/// Why a B-spline could not be fitted to a point set.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FitError {
    /// No points, or points without coordinates.
    #[error("no points to fit: {0}")]
    Empty(&'static str),
    /// A point with another number of coordinates than the first.
    #[error("point {index} has {len} coordinates, but point 0 has {expected}")]
    Ragged {
        /// The point.
        index: usize,
        /// Its number of coordinates.
        len: usize,
        /// That of point 0.
        expected: usize,
    },
    /// A coordinate that is NaN or infinite.
    #[error("point {index} coordinate {coordinate} is not a finite number ({shown_value})", shown_value = splinessm_geometry::number::Shown(*value))]
    NotFinite {
        /// The point.
        index: usize,
        /// The coordinate (0 is x).
        coordinate: usize,
        /// The value.
        value: f64,
    },
    /// Degree 0: a fitted B-spline must be at least linear (the knot vectors of splinessm
    /// have degree >= 1).
    #[error("degree must be at least 1, got 0")]
    ZeroDegree,
    /// Fewer control points than `degree + 1` (or than 2 with end interpolation).
    #[error(
        "degree {degree} is too high for {n_control} control points: a clamped B-spline of \
         degree p needs at least p + 1 control points"
    )]
    DegreeTooHigh {
        /// The degree asked for.
        degree: usize,
        /// The number of control points asked for.
        n_control: usize,
    },
    /// Fewer data points than control points: the least-squares problem is
    /// under-determined.
    #[error(
        "{n_points} points are fewer than the {n_control} control points asked for: a \
         least-squares fit needs at least as many points as control points"
    )]
    TooFewPoints {
        /// Points given (along the direction, for a surface).
        n_points: usize,
        /// Control points asked for.
        n_control: usize,
    },
    /// Two consecutive points are equal, so their chord has length zero and chord-length or
    /// centripetal parameters would repeat.
    #[error(
        "points {previous} and {index} are equal ({point:?}): a zero chord gives repeated \
         parameters (remove the duplicate or use the uniform parameterization)"
    )]
    RepeatedPoint {
        /// The first of the two points.
        previous: usize,
        /// The second.
        index: usize,
        /// Their coordinates.
        point: Vec<f64>,
    },
    /// Data parameters given by the caller that are not valid (not finite, decreasing, or
    /// not of the right count).
    #[error("data parameter {index} is {shown_value}: {why}", shown_value = splinessm_geometry::number::Shown(*value))]
    Parameter {
        /// The parameter.
        index: usize,
        /// Its value.
        value: f64,
        /// What is wrong with it.
        why: &'static str,
    },
    /// The knot vector could not be built (for example averaged knots that coincide).
    #[error("knots: {0}")]
    Knots(#[from] KnotError),
    /// No data parameter lies where basis function `index` is nonzero, after the earlier
    /// basis functions took theirs (the Schoenberg-Whitney condition fails), so control
    /// point `index` is not determined by the data.
    #[error(
        "control point {index} is not determined by the data: no data parameter is left in \
         the support ({shown_start}, {shown_end}) of its basis function (the Schoenberg-Whitney condition \
         fails; use fewer control points, or averaged knots for an open curve)"
    , shown_end = splinessm_geometry::number::Shown(*end), shown_start = splinessm_geometry::number::Shown(*start))]
    Underdetermined {
        /// The control point (basis function).
        index: usize,
        /// Start of its support.
        start: f64,
        /// End of its support.
        end: f64,
    },
    /// The least-squares matrix is numerically rank deficient although every basis function
    /// has data (nearly coincident parameters).
    #[error(
        "the least-squares system is numerically singular at control point {index} \
         (|R_ii| = {shown_pivot} against {shown_largest}): the data parameters are too clustered"
    , shown_largest = splinessm_geometry::number::Shown(*largest), shown_pivot = splinessm_geometry::number::Shown(*pivot))]
    Singular {
        /// The column (control point) of the smallest pivot.
        index: usize,
        /// `|R_ii|` of the QR factor.
        pivot: f64,
        /// The largest `|R_jj|`.
        largest: f64,
    },
    /// A grid of points that does not have `nu * nv` points.
    #[error("a grid of {nu} x {nv} needs {} points, got {len}", nu * nv)]
    Grid {
        /// Points along u.
        nu: usize,
        /// Points along v.
        nv: usize,
        /// Points given.
        len: usize,
    },
    /// Every row (or column) of a grid has length zero along one direction.
    #[error(
        "every grid line along {direction} has length zero: {direction}-parameters cannot be \
         computed from the points (use the uniform parameterization)"
    )]
    DegenerateGrid {
        /// `"u"` or `"v"`.
        direction: &'static str,
    },
    /// On a grid, two consecutive lines along `direction` coincide point for point (every
    /// line has a zero chord there), so the averaged parameters repeat.
    #[error(
        "grid lines {previous} and {index} along {direction} coincide on every line: a zero \
         chord everywhere gives repeated {direction}-parameters"
    )]
    RepeatedGridLine {
        /// `"u"` or `"v"`.
        direction: &'static str,
        /// The first of the two lines.
        previous: usize,
        /// The second.
        index: usize,
    },
    /// An error of one direction of a surface fit.
    #[error("along {direction}: {source}")]
    Along {
        /// `"u"` or `"v"`.
        direction: &'static str,
        /// What went wrong along it.
        #[source]
        source: Box<FitError>,
    },
    /// The fitted shape could not be built (never expected for valid input).
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// Averaged knots asked for a closed curve.
    #[error(
        "averaged knots are for open curves: closed fits use uniform periodic knots (use the \
         uniform knot placement)"
    )]
    ClosedKnots,
    /// End interpolation asked for a closed curve.
    #[error(
        "a closed curve has no ends to interpolate: a closed fit joins the last point to the \
         first itself (leave end interpolation off)"
    )]
    ClosedEnds,
    /// The periodic knots or the closed curve of a closed fit could not be built (too few
    /// control points for the degree, for example).
    #[error(transparent)]
    Periodic(#[from] PeriodicError),
}
