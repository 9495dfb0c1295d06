//! Reading the population file a command is given: a population file (JSON), or point
//! data as a numpy `.npy` array or a `.csv` landmark table, by extension.

use std::path::Path;

use anyhow::Result;
use splinessm_io::{read_input, read_points, read_population, PointsError, PointsFormat};
use splinessm_io::{Population, PopulationError};

/// Reads and checks the population at `path` (`.npy` and `.csv` as point data, anything
/// else as a population file). Errors about its content are prefixed with the
/// path (`pop.json: shape 3 ("hand-04"): field "knots": ...`); a file that cannot be read
/// says so with its path already.
pub fn load(path: &Path) -> Result<Population> {
    if PointsFormat::of_path(path) != PointsFormat::Json {
        return read_input(path).map_err(|err| with_path(path, err));
    }
    read_population(path).map_err(|err| match err {
        PopulationError::Read { .. } => anyhow::Error::new(err),
        other => anyhow::Error::new(other).context(path.display().to_string()),
    })
}

/// Reads point data (a points population file, `.npy` or `.csv`), refusing curves and
/// surfaces; errors as [`load`].
pub fn load_points(path: &Path) -> Result<Population> {
    read_points(path).map_err(|err| with_path(path, err))
}

/// A point-data error, prefixed with the path unless it names the path already.
fn with_path(path: &Path, err: PointsError) -> anyhow::Error {
    if err.is_read() {
        anyhow::Error::new(err)
    } else {
        anyhow::Error::new(err).context(path.display().to_string())
    }
}
