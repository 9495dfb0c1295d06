//! Reading the population a command is given, through the library's reader (any format, by
//! extension); its errors name the file, the shape and the field.

use std::path::Path;

use anyhow::{bail, Result};
use splinessm::Population;

/// Reads and checks the population at `path`.
pub fn load(path: &Path) -> Result<Population> {
    Ok(splinessm::read(path)?)
}

/// Reads the population at `path` for a computation on the whole population (covariance,
/// model, alignment, quality, optimization): checked as well for point sets that do not
/// correspond ([`splinessm::check_population`]), with the file named in the message.
pub fn load_population(path: &Path) -> Result<Population> {
    let population = load(path)?;
    if let Err(e) = splinessm::check_population(&population) {
        bail!("{}: {e}", path.display());
    }
    Ok(population)
}

/// Reads point data, refusing curves and surfaces.
pub fn load_points(path: &Path) -> Result<Population> {
    let population = load(path)?;
    if !matches!(population, Population::Points(_)) {
        bail!(
            "{}: the population holds {}s, not point sets: this needs \"type\": \"points\"",
            path.display(),
            population.kind().as_str()
        );
    }
    Ok(population)
}
