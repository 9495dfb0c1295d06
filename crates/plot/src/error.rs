//! Why a plot could not be written.

use std::path::PathBuf;

use thiserror::Error;

/// Why a plot could not be written.
#[derive(Debug, Error)]
pub enum PlotError {
    /// The plot could not be written to its file.
    #[error("cannot write plot {}: {source}", path.display())]
    Io {
        /// The destination.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The drawing library refused the figure.
    #[error("cannot draw plot {}: {message}", path.display())]
    Draw {
        /// The destination.
        path: PathBuf,
        /// What plotters said.
        message: String,
    },
}
