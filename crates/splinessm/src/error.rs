//! The one error type of the facade: every layer's error, and the file it concerns.

use std::path::PathBuf;

use splinessm_covariance::quality::QualityError;
use splinessm_covariance::CovarianceError;
use splinessm_fit::FitError;
use splinessm_geometry::{GeometryError, ReparamError};
use splinessm_io::{PointsError, PopulationError, ShapeId, ShapeProblem};
use splinessm_mdl::OptimizeError;
use thiserror::Error;

/// Why a facade operation failed. Messages speak of the library's terms (no command-line
/// flags) and name the file, the shape (index and name) and the field where there is one.
#[derive(Debug, Error)]
pub enum Error {
    /// A file's content is not valid; `source` names the shape and field.
    #[error("{}: {source}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What is wrong in it.
        #[source]
        source: Box<Error>,
    },
    /// A population file could not be read, written or validated.
    #[error(transparent)]
    Population(Box<PopulationError>),
    /// Point data (`.npy`, `.csv`, points population) could not be read.
    #[error(transparent)]
    Points(Box<PointsError>),
    /// A shape could not be built.
    #[error(transparent)]
    Shape(#[from] ShapeProblem),
    /// The covariance, model or alignment could not be computed.
    #[error(transparent)]
    Covariance(#[from] CovarianceError),
    /// The geometry of a shape is not valid.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// A reparameterization is not valid.
    #[error(transparent)]
    Reparam(#[from] ReparamError),
    /// A shape could not be fitted.
    #[error("{shape}: {source}")]
    Fit {
        /// The shape.
        shape: Box<ShapeId>,
        /// Why.
        #[source]
        source: Box<FitError>,
    },
    /// The correspondence optimization could not run.
    #[error(transparent)]
    Optimize(#[from] OptimizeError),
    /// The quality measures could not be computed.
    #[error(transparent)]
    Quality(#[from] QualityError),
    /// An example population could not be built.
    #[error(transparent)]
    Example(#[from] splinessm_paper::ExampleError),
    /// A figure could not be drawn.
    #[error("drawing a figure: {0}")]
    Plot(#[from] splinessm_plot::PlotError),
    /// A model file is not valid.
    #[error("model file: {0}")]
    ModelFile(String),
    /// An option or an input does not fit the operation.
    #[error("{0}")]
    Invalid(String),
    /// Reading or writing failed.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// JSON could not be written or read.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
}

impl From<PopulationError> for Error {
    fn from(e: PopulationError) -> Self {
        Error::Population(Box::new(e))
    }
}

impl From<splinessm_io::NpzError> for Error {
    fn from(e: splinessm_io::NpzError) -> Self {
        Error::Points(Box::new(PointsError::Npz(e)))
    }
}

impl From<PointsError> for Error {
    fn from(e: PointsError) -> Self {
        Error::Points(Box::new(e))
    }
}

impl Error {
    /// The error, said of the file at `path` (unless its message names the file already:
    /// errors of opening or reading it).
    pub fn in_file(self, path: impl Into<PathBuf>) -> Self {
        let names_path = matches!(
            &self,
            Error::Population(e) if matches!(**e, PopulationError::Read { .. } | PopulationError::UnknownFormat(_))
        ) || matches!(&self, Error::Io(_))
            || matches!(&self, Error::Points(e) if e.is_read());
        if names_path {
            self
        } else {
            Error::File {
                path: path.into(),
                source: Box::new(self),
            }
        }
    }
}

/// Writes `bytes` to `path` atomically ([`splinessm_io::write_atomic`]); an error names the
/// file.
pub(crate) fn write_file(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    splinessm_io::write_atomic(path, bytes).map_err(|e| {
        Error::Io(std::io::Error::new(
            e.kind(),
            format!("cannot write {}: {e}", path.display()),
        ))
    })
}

/// The facade's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
