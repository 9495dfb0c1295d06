//! Typed errors of the geometry kernel. Each variant carries the offending values.

use thiserror::Error;

/// Why a knot vector was refused by [`crate::KnotVector::try_new`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum KnotError {
    /// Degree 0 (piecewise constant) is not a shape representation splinessm accepts.
    #[error("degree must be at least 1, got 0")]
    ZeroDegree,
    /// Fewer than `2 (p + 1)` knots.
    #[error(
        "{len} knots are too few for degree {degree}: a clamped knot vector needs at least {min}"
    )]
    TooFew {
        /// Number of knots given.
        len: usize,
        /// Degree.
        degree: usize,
        /// Least number of knots.
        min: usize,
    },
    /// A knot is NaN or infinite.
    #[error("knot {index} is not a finite number ({shown_value})", shown_value = crate::number::Shown(*value))]
    NotFinite {
        /// Position in the knot vector.
        index: usize,
        /// The value.
        value: f64,
    },
    /// `u_index < u_{index-1}`.
    #[error("knots decrease at index {index}: {shown_previous} is followed by {shown_value}", shown_previous = crate::number::Shown(*previous), shown_value = crate::number::Shown(*value))]
    Decreasing {
        /// Position of the smaller knot.
        index: usize,
        /// The knot before it.
        previous: f64,
        /// The knot itself.
        value: f64,
    },
    /// A knot value repeated more than `p + 1` times at an end, or more than `p` times inside
    /// (which would let the shape jump there).
    #[error("knot {shown_value} is repeated {multiplicity} times, more than {max} allowed for {} knot", if *interior { "an interior (degree)" } else { "an end (degree + 1)" }, shown_value = crate::number::Shown(*value))]
    Multiplicity {
        /// The repeated value.
        value: f64,
        /// How often it occurs.
        multiplicity: usize,
        /// `p` inside, `p + 1` at the ends.
        max: usize,
        /// Whether the value is an interior knot.
        interior: bool,
    },
    /// The first or last `p + 1` knots are not all equal.
    #[error("knots are not clamped: the first and the last degree + 1 = {} knots must be equal, got {start:?} ... {end:?}", degree + 1)]
    NotClamped {
        /// Degree.
        degree: usize,
        /// The first `p + 1` knots.
        start: Vec<f64>,
        /// The last `p + 1` knots.
        end: Vec<f64>,
    },
    /// First knot equals last knot.
    #[error("the knot domain is empty: first knot {shown_start}, last knot {shown_end}", shown_end = crate::number::Shown(*end), shown_start = crate::number::Shown(*start))]
    EmptyDomain {
        /// First knot.
        start: f64,
        /// Last knot.
        end: f64,
    },
    /// The knot vector does not fit the number of control points.
    #[error("{len} knots do not fit {n_control} control points of degree {degree}: expected {expected} knots (control points + degree + 1)")]
    CountMismatch {
        /// Number of knots given.
        len: usize,
        /// Number of control points.
        n_control: usize,
        /// Degree.
        degree: usize,
        /// `n_control + degree + 1`.
        expected: usize,
    },
}

/// Why a curve, surface or reparameterization could not be built or changed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GeometryError {
    /// The knot vector (of direction `direction` for surfaces: "u" or "v") is invalid.
    #[error("{direction}knots: {source}")]
    Knots {
        /// "" for curves, "u " or "v " for surfaces.
        direction: &'static str,
        /// What is wrong with them.
        #[source]
        source: KnotError,
    },
    /// No control points, or points of dimension 0.
    #[error("control points: {0}")]
    Empty(&'static str),
    /// A control point has a different dimension than the first.
    #[error("control point {index} has {len} coordinates, expected {expected}")]
    Ragged {
        /// Flat index of the control point.
        index: usize,
        /// Its number of coordinates.
        len: usize,
        /// The dimension of the first control point.
        expected: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("control point {index} coordinate {coordinate} is not a finite number ({shown_value})", shown_value = crate::number::Shown(*value))]
    NotFinite {
        /// Flat index of the control point.
        index: usize,
        /// Coordinate index.
        coordinate: usize,
        /// The value.
        value: f64,
    },
    /// A knot to insert lies outside the domain.
    #[error("knot {shown_value} lies outside the parameter domain [{shown_start}, {shown_end}]", shown_end = crate::number::Shown(*end), shown_start = crate::number::Shown(*start), shown_value = crate::number::Shown(*value))]
    OutsideDomain {
        /// The knot.
        value: f64,
        /// Domain start.
        start: f64,
        /// Domain end.
        end: f64,
    },
    /// Inserting the knot would exceed multiplicity `p` (interior) and break continuity.
    #[error("inserting knot {shown_value} {times} more time(s) would exceed multiplicity {max}", shown_value = crate::number::Shown(*value))]
    TooManyInsertions {
        /// The knot.
        value: f64,
        /// Insertions requested.
        times: usize,
        /// Largest multiplicity allowed.
        max: usize,
    },
    /// An operation that needs a given spatial dimension (e.g. a normal needs 3).
    #[error("this needs points of dimension {expected}, got {got}")]
    Dimension {
        /// Needed dimension.
        expected: usize,
        /// Actual dimension.
        got: usize,
    },
}
