//! Errors of reading, checking and writing a population file.
//!
//! Every error that concerns one shape names it by its index in `"shapes"` and, where the
//! shape has one, by its name, and names the field that is wrong:
//!
//! ```text
//! shape 3 ("hand-04"): field "knots": knots decrease at index 4: 0.5 is followed by 0.25
//! ```

use std::fmt;
use std::path::PathBuf;

use splinessm_geometry::{GeometryError, KnotError, PeriodicError, ReparamError};
use thiserror::Error;

/// The kind of the shapes of a population: the `"type"` field of the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ShapeKind {
    /// `"curve"`: a clamped B-spline curve.
    Curve,
    /// `"surface"`: a clamped tensor-product B-spline surface.
    Surface,
    /// `"points"`: a point set (landmarks, or samples on a surface grid).
    Points,
}

impl ShapeKind {
    /// The value of the `"type"` field: `"curve"`, `"surface"` or `"points"`.
    pub fn as_str(self) -> &'static str {
        match self {
            ShapeKind::Curve => "curve",
            ShapeKind::Surface => "surface",
            ShapeKind::Points => "points",
        }
    }

    /// The kind whose `"type"` value is `name`, if any.
    pub fn from_type(name: &str) -> Option<Self> {
        match name {
            "curve" => Some(ShapeKind::Curve),
            "surface" => Some(ShapeKind::Surface),
            "points" => Some(ShapeKind::Points),
            _ => None,
        }
    }
}

impl fmt::Display for ShapeKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Which shape of a population an error concerns: its index in `"shapes"` (from 0) and its
/// `"name"`, if it has one. Displays as `shape 3 ("hand-04")` or `shape 3`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ShapeId {
    /// Position in the `"shapes"` array, from 0.
    pub index: usize,
    /// The shape's `"name"`, if it has one.
    pub name: Option<String>,
}

impl ShapeId {
    /// The id of shape `index` with name `name`.
    pub fn new(index: usize, name: Option<&str>) -> Self {
        Self {
            index,
            name: name.map(str::to_owned),
        }
    }
}

impl fmt::Display for ShapeId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "shape {}", self.index)?;
        if let Some(name) = &self.name {
            write!(f, " ({name:?})")?;
        }
        Ok(())
    }
}

/// `shape K ("name"): field "F": ` or the parts of it that are known.
struct Where<'a>(&'a Option<ShapeId>, &'a Option<String>);

impl fmt::Display for Where<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(shape) = self.0 {
            write!(f, "{shape}: ")?;
        }
        if let Some(field) = self.1 {
            write!(f, "field {field:?}: ")?;
        }
        Ok(())
    }
}

/// Why a population file could not be read or written, or a [`crate::Population`] is not
/// valid.
#[derive(Debug, Error)]
pub enum PopulationError {
    /// The file could not be opened or read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// Writing to the destination failed.
    #[error("cannot write the population: {0}")]
    Write(#[source] std::io::Error),
    /// The population cannot be written in the format asked for (curves as `.npy`, point
    /// lists of different lengths as `.npy`, grids as `.csv`).
    #[error("{0}")]
    Format(String),
    /// The file's extension names no format that can be written.
    #[error(transparent)]
    UnknownFormat(#[from] crate::format::FormatError),
    /// The file is not UTF-8 text (JSON must be).
    #[error("not UTF-8 text at line {line} column {column}: JSON files must be UTF-8")]
    Utf8 {
        /// Line of the first bad byte, from 1.
        line: usize,
        /// Column (in bytes) of the first bad byte, from 1.
        column: usize,
    },
    /// The text is not JSON. `shape` and `field` tell where in the document the error lies,
    /// when it lies inside a shape.
    #[error(
        "{}not valid JSON at line {line} column {column}: {message}",
        Where(shape, field)
    )]
    Syntax {
        /// The shape the error lies in, if any.
        shape: Option<ShapeId>,
        /// The field of that shape the error lies in, if any.
        field: Option<String>,
        /// Line, from 1.
        line: usize,
        /// Column (in bytes), from 1 (0 when the error is at a line break).
        column: usize,
        /// The JSON parser's message, without its position.
        message: String,
    },
    /// A number is NaN, infinite (`NaN`, `Infinity`, `-Infinity`, as some JSON writers put
    /// them) or out of the range of `f64` (`1e999`). JSON has no such numbers.
    #[error(
        "{}{token} at {location} (line {line} column {column}) is not a finite number \
         (NaN and Infinity are not JSON numbers)",
        Where(shape, field)
    )]
    NotFiniteNumber {
        /// The shape the number lies in, if any.
        shape: Option<ShapeId>,
        /// The field of that shape, if any.
        field: Option<String>,
        /// Where inside the document, e.g. `control_points[2][1]` or `shapes[3]`.
        location: String,
        /// The offending text, e.g. `NaN` or `1e999`.
        token: String,
        /// Line, from 1.
        line: usize,
        /// Column (in bytes), from 1.
        column: usize,
    },
    /// The document is not an object with a `"shapes"` array.
    #[error("the population file must be a JSON object {{\"shapes\": [...]}}: {problem}")]
    TopLevel {
        /// What was found instead.
        problem: String,
    },
    /// `"shapes"` is an empty array: a population has at least one shape.
    #[error("the population is empty: \"shapes\" has no entries")]
    Empty,
    /// An entry of `"shapes"` is not a JSON object.
    #[error("{shape}: must be a JSON object with a \"type\", found {found}")]
    NotAnObject {
        /// The entry.
        shape: ShapeId,
        /// What it is instead (e.g. `an array of 2 entries`).
        found: String,
    },
    /// A field of a shape is missing, of the wrong JSON type, or its value is invalid.
    #[error("{shape}: field {field:?}: {problem}")]
    Field {
        /// The shape.
        shape: ShapeId,
        /// The field: a key of the shape (`"knots"`), an element of one (`"knots[1]"` is the
        /// v knot vector of a surface) or of its reparameterization (`"reparam.knots"`).
        field: String,
        /// What is wrong with it (boxed: it can carry the offending knots).
        problem: Box<ShapeProblem>,
    },
    /// A shape is of another type than the first shape.
    #[error(
        "{shape}: field \"type\": the shape is of type {:?}, but {first} is of type {:?}: \
         a population holds shapes of one type",
        found.as_str(),
        expected.as_str()
    )]
    MixedTypes {
        /// The first shape that differs.
        shape: ShapeId,
        /// Its type.
        found: ShapeKind,
        /// The first shape of the population.
        first: ShapeId,
        /// The first shape's type.
        expected: ShapeKind,
    },
    /// A closed curve in a population of open ones, or an open one among closed ones.
    #[error(
        "{shape}: field \"closed\": the curve is {}, but {first} is {}: a population holds \
         open curves or closed curves, not both",
        if *closed { "closed" } else { "open" },
        if *closed { "open" } else { "closed" }
    )]
    MixedClosed {
        /// The first curve that differs.
        shape: ShapeId,
        /// Whether it is closed.
        closed: bool,
        /// The first shape of the population.
        first: ShapeId,
    },
    /// A shape lies in another dimension than the first shape.
    #[error(
        "{shape}: field {field:?}: points of dimension {found}, but {first} has dimension \
         {expected}: a population holds shapes of one dimension"
    )]
    MixedDimensions {
        /// The first shape that differs.
        shape: ShapeId,
        /// The field that holds its points (`"control_points"` or `"points"`).
        field: &'static str,
        /// Its dimension.
        found: usize,
        /// The first shape of the population.
        first: ShapeId,
        /// The first shape's dimension.
        expected: usize,
    },
}

/// What is wrong with one field of a shape (see [`PopulationError::Field`]).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ShapeProblem {
    /// A required field is absent.
    #[error("missing ({needs})")]
    Missing {
        /// What the shape needs, e.g. `a curve needs "degree", "knots" and "control_points"`.
        needs: &'static str,
    },
    /// A field that the shape's type does not have (the format is closed, so that a typo or
    /// an unsupported extension such as NURBS weights is not silently ignored).
    #[error("unknown field ({allowed})")]
    UnknownField {
        /// The fields that are allowed, e.g. `a curve has "type", "name", ...`.
        allowed: &'static str,
    },
    /// `"type"` is none of the known shape types.
    #[error("unknown shape type {found:?} (expected \"curve\", \"surface\" or \"points\")")]
    UnknownType {
        /// The value found.
        found: String,
    },
    /// A key given twice in one object: JSON parsers keep one of them silently, so the file
    /// is refused rather than read with either.
    #[error("given twice (a JSON object holds each key once: remove one of them)")]
    DuplicateKey,
    /// A value of the wrong JSON type.
    #[error("{at} must be {expected}, found {found}")]
    WrongType {
        /// Where, e.g. `control_points[3][1]`.
        at: String,
        /// What is expected, e.g. `a number`.
        expected: &'static str,
        /// What was found, e.g. `a string`.
        found: String,
    },
    /// A degree that is not a whole number of at least 1.
    #[error("{at} must be a whole number of at least 1, got {value}")]
    Degree {
        /// Where, e.g. `degree` or `degree[1]`.
        at: String,
        /// The value as written.
        value: String,
    },
    /// A degree too high for the number of knots.
    #[error(
        "degree {degree} is too high for {n_knots} knots: a clamped knot vector of degree p \
         needs at least 2 (p + 1) knots"
    )]
    DegreeTooHigh {
        /// The degree.
        degree: usize,
        /// The number of knots.
        n_knots: usize,
    },
    /// The knots are not a valid clamped knot vector.
    #[error(transparent)]
    Knots(#[from] KnotError),
    /// Knots that are valid on their range but no longer after mapping onto `[0, 1]` (two
    /// knots merged by rounding).
    #[error("mapping the knots from [{shown_start}, {shown_end}] onto [0, 1] breaks them: {source}", shown_end = splinessm_geometry::number::Shown(*end), shown_start = splinessm_geometry::number::Shown(*start))]
    UnitDomain {
        /// First knot as given.
        start: f64,
        /// Last knot as given.
        end: f64,
        /// What is wrong after the mapping.
        #[source]
        source: KnotError,
    },
    /// Knots on a range other than `[0, 1]` in a shape built in memory (files are mapped onto
    /// `[0, 1]` when read; see [`crate::unit_knots`]).
    #[error("knots span [{shown_start}, {shown_end}], not [0, 1] (map them with splinessm_io::unit_knots)", shown_end = splinessm_geometry::number::Shown(*end), shown_start = splinessm_geometry::number::Shown(*start))]
    NotUnitDomain {
        /// First knot.
        start: f64,
        /// Last knot.
        end: f64,
    },
    /// The curve or surface could not be built from its knots and control points.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// The reparameterization is invalid (eq. 32 for curves, 34 for surfaces).
    #[error(transparent)]
    Reparam(#[from] ReparamError),
    /// The periodic knots, control points or reparameterization of a closed curve are
    /// invalid.
    #[error(transparent)]
    Periodic(#[from] PeriodicError),
    /// An array that needs at least one entry is empty.
    #[error("{0}")]
    Empty(&'static str),
    /// A point or control point with another number of coordinates than the first.
    #[error("{what} {at} has {len} coordinates, but {what} {first} has {expected}")]
    Ragged {
        /// `point` or `control point`.
        what: &'static str,
        /// Its index, e.g. `3` or `[1][2]`.
        at: String,
        /// Its number of coordinates.
        len: usize,
        /// The index of the first point, `0` or `[0][0]`.
        first: &'static str,
        /// The number of coordinates of the first point.
        expected: usize,
    },
    /// A row of a control net (or of reparameterization coefficients) with another number of
    /// entries than the first row.
    #[error("row {row} has {len} entries, but row 0 has {expected}: the net must be rectangular")]
    RaggedRow {
        /// Row index (along u).
        row: usize,
        /// Its length.
        len: usize,
        /// The length of row 0.
        expected: usize,
    },
    /// Points without coordinates.
    #[error("{what} 0 has no coordinates: points need dimension 1 or more")]
    ZeroDimension {
        /// `point` or `control point`.
        what: &'static str,
    },
    /// A `"grid": [nu, nv]` that does not match the number of points.
    #[error("grid {nu} x {nv} needs {} points, but \"points\" has {len}", *nu as u128 * *nv as u128)]
    Grid {
        /// Points along u.
        nu: usize,
        /// Points along v.
        nv: usize,
        /// Number of points given.
        len: usize,
    },
    /// A coordinate that is NaN or infinite (possible only in shapes built in memory: the
    /// reader refuses such numbers as [`PopulationError::NotFiniteNumber`]).
    #[error("{at} is not a finite number ({shown_value})", shown_value = splinessm_geometry::number::Shown(*value))]
    NotFinite {
        /// Where, e.g. `points[3][1]`.
        at: String,
        /// The value.
        value: f64,
    },
    /// A coordinate larger in magnitude than [`crate::MAX_COORDINATE`].
    #[error(
        "{at} is {shown_value}: coordinates must be at most {:e} in magnitude (larger ones overflow the products of the covariance)",
        crate::MAX_COORDINATE,
        shown_value = splinessm_geometry::number::Shown(*value)
    )]
    TooLarge {
        /// Where, e.g. `control_points[3][1]`.
        at: String,
        /// The value.
        value: f64,
    },
}
