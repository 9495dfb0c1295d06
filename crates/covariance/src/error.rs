//! Errors of the covariance layer.

use splinessm_geometry::number::Shown;
use thiserror::Error;

/// Why a covariance or a shape model could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CovarianceError {
    /// Fewer than two shapes.
    #[error("a covariance needs at least 2 shapes, got {0}")]
    TooFewShapes(usize),
    /// A shape of another dimension than the first.
    #[error("shape {shape} has dimension {dim}, but shape 0 has {expected}")]
    MixedDimensions {
        /// Index of the shape.
        shape: usize,
        /// Its dimension.
        dim: usize,
        /// The first shape's.
        expected: usize,
    },
    /// Reparameterizations do not match the shapes.
    #[error("{reparams} reparameterizations for {shapes} shapes")]
    ReparamCount {
        /// Number given.
        reparams: usize,
        /// Number of shapes.
        shapes: usize,
    },
    /// Landmark sets of different sizes.
    #[error("shape {shape} has {points} landmarks, but shape 0 has {expected}; landmarks must correspond one to one")]
    PointCount {
        /// Index of the shape.
        shape: usize,
        /// Its number of points.
        points: usize,
        /// The first shape's.
        expected: usize,
    },
    /// A grid that does not fit the landmarks.
    #[error("a grid of {nu} x {nv} does not hold {points} landmarks (each side needs at least 2)")]
    Grid {
        /// Grid rows.
        nu: usize,
        /// Grid columns.
        nv: usize,
        /// Landmarks per shape.
        points: usize,
    },
    /// A shape whose parameter domain is not the first shape's: a population integrates
    /// over its shapes' common knot domain.
    #[error("shape {shape} has the parameter domain {domain}, but shape 0 has {expected}; a population integrates over one common domain (normalize the knots to one domain first)")]
    Domain {
        /// Index of the shape.
        shape: usize,
        /// Its domain.
        domain: String,
        /// The first shape's.
        expected: String,
    },
    /// A reparameterized shape whose domain is not the unit interval or square, which
    /// reparameterizations map onto itself (eq. 32, 34).
    #[error("reparameterizations map [0, 1] onto itself, but the shapes' domain is {0}; normalize the knots to [0, 1] first")]
    ReparamDomain(String),
    /// The requested method does not exist for this formulation or input.
    #[error("{0}")]
    Unsupported(String),
    /// The mean shape is degenerate where formulation II needs its Jacobian: its length
    /// (curves, polylines) or area (surfaces, grids) is rounding relative to the size of the
    /// shapes, as for shapes that cancel (a segment and its reverse).
    #[error("formulation II weights by the {what} of the mean shape, but the mean shape has {what} {} while the shapes have size {} (the RMS distance of their points from the centroid): the mean is degenerate, as for shapes that cancel (a segment and its reverse); use formulation I", Shown(*measure), Shown(*size))]
    DegenerateMean {
        /// `length` or `area`.
        what: &'static str,
        /// The mean shape's length or area (the integral of its Jacobian).
        measure: f64,
        /// The shapes' size.
        size: f64,
    },
    /// A plan whose memory exceeds the library's limits
    /// ([`splinessm_geometry::limits`]); the message names the figure and what to change.
    #[error("{0}")]
    Size(String),
    /// A quadrature rule could not be built.
    #[error(transparent)]
    Quadrature(#[from] splinessm_geometry::quadrature::QuadratureError),
    /// Bringing shapes to one basis failed.
    #[error(transparent)]
    Geometry(#[from] splinessm_geometry::GeometryError),
    /// A shape could not be composed with its reparameterization into one B-spline.
    #[error("shape {shape}: {source}")]
    Compose {
        /// Index of the shape.
        shape: usize,
        /// Why.
        #[source]
        source: splinessm_geometry::ComposeError,
    },
    /// Closed outlines that run both ways, where their orientation was to be kept.
    #[error("shape {shape} runs the other way round from the rest ({against} of {shapes} outlines do): closed outlines of one model run one way; reverse them, or let the alignment unify the orientation (--orientation unify)")]
    Orientation {
        /// The first outline of the smaller orientation.
        shape: usize,
        /// How many outlines run that way.
        against: usize,
        /// Outlines in all.
        shapes: usize,
    },
    /// The statistics layer failed.
    #[error(transparent)]
    Stats(#[from] splinessm_stats::StatsError),
}
