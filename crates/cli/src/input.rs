//! Reading the population file a command is given.

use std::path::Path;

use anyhow::Result;
use splinessm_io::{read_population, Population, PopulationError};

/// Reads and checks the population at `path`. Errors about its content are prefixed with the
/// path (`pop.json: shape 3 ("hand-04"): field "knots": ...`); a file that cannot be read
/// says so with its path already.
pub fn load(path: &Path) -> Result<Population> {
    read_population(path).map_err(|err| match err {
        PopulationError::Read { .. } => anyhow::Error::new(err),
        other => anyhow::Error::new(other).context(path.display().to_string()),
    })
}
