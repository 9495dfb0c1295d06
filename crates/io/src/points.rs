//! Reading point data in any of the formats users have, chosen by the file's extension:
//!
//! | extension | format | reader |
//! |---|---|---|
//! | `.npy` | numpy array `(nS, nP, d)` or `(nS, nu, nv, d)`, float64/float32 | [`crate::read_npy_points`] |
//! | `.csv` | one row per landmark, `shape,x,y[,z]` | [`crate::read_csv_points`] |
//! | `.npz` | curves or surfaces on one basis (`control_points`, `knots`, `degree`) | [`crate::read_npz_population`] |
//! | anything else (`.json`) | the population file, `"type": "points"` | [`crate::read_population`] |
//!
//! [`read_points`] wants point data; [`read_input`] takes any population (curves and
//! surfaces from a population file, points from any of the three), which is what a command
//! that accepts every kind of population reads.

use std::path::Path;

use thiserror::Error;

use crate::csv::{read_csv_points, CsvError};
use crate::error::{PopulationError, ShapeKind};
use crate::npy::{read_npy_points, NpyError};
use crate::npz::{read_npz_population, NpzError};
use crate::population::Population;
use crate::read::read_population;

/// The file formats of point data, by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PointsFormat {
    /// The population file (JSON): every extension other than the two below.
    Json,
    /// A numpy `.npy` array.
    Npy,
    /// A `.csv` landmark table.
    Csv,
    /// A numpy `.npz` archive of curves or surfaces on one basis ([`crate::NpzReader`]).
    Npz,
}

impl PointsFormat {
    /// The format of `path` by its extension (case-insensitive): `.npy`, `.csv`, `.npz`,
    /// else JSON.
    pub fn of_path(path: &Path) -> Self {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("npy") => Self::Npy,
            Some("csv") => Self::Csv,
            Some("npz") => Self::Npz,
            _ => Self::Json,
        }
    }
}

/// Why point data could not be read.
#[derive(Debug, Error)]
pub enum PointsError {
    /// The population file could not be read or is not valid.
    #[error(transparent)]
    Population(#[from] PopulationError),
    /// The `.npy` file could not be read as point data.
    #[error(transparent)]
    Npy(#[from] NpyError),
    /// The `.csv` file could not be read as point data.
    #[error(transparent)]
    Csv(#[from] CsvError),
    /// The `.npz` file could not be read as a population.
    #[error(transparent)]
    Npz(#[from] NpzError),
    /// A population file of curves or surfaces where points are needed.
    #[error(
        "the population holds {}s, not point sets: this needs \"type\": \"points\"",
        kind.as_str()
    )]
    NotPoints {
        /// What the file holds.
        kind: ShapeKind,
    },
}

impl PointsError {
    /// Whether the error is that the file could not be read at all (its message then names
    /// the path already).
    pub fn is_read(&self) -> bool {
        matches!(
            self,
            Self::Population(PopulationError::Read { .. })
                | Self::Npy(NpyError::Read { .. })
                | Self::Csv(CsvError::Read { .. })
                | Self::Npz(NpzError::Read { .. })
        )
    }
}

/// Reads any population: a population file of any type, or point data from `.npy` or
/// `.csv` (see the module docs). Every population it returns passes
/// [`Population::validate`].
///
/// # Errors
/// The reader's error, as a [`PointsError`].
pub fn read_input(path: impl AsRef<Path>) -> Result<Population, PointsError> {
    let path = path.as_ref();
    let population = match PointsFormat::of_path(path) {
        PointsFormat::Json => return Ok(read_population(path)?),
        PointsFormat::Npy => read_npy_points(path)?,
        PointsFormat::Csv => read_csv_points(path)?,
        PointsFormat::Npz => read_npz_population(path)?,
    };
    population.validate()?;
    Ok(population)
}

/// Reads point data from a `.npy`, `.csv` or population file (see the module docs).
///
/// ```
/// use splinessm_io::{read_points, PointsError, Population, ShapeKind};
/// let dir = tempfile::tempdir().unwrap();
/// let csv = dir.path().join("landmarks.CSV");
/// std::fs::write(&csv, "shape,x,y\na,0,0\na,1,0\nb,0,1\nb,1,2\n").unwrap();
/// let Population::Points(shapes) = read_points(&csv).unwrap() else { unreachable!() };
/// assert_eq!((shapes.len(), shapes[0].len(), shapes[0].dim()), (2, 2, 2));
/// // A population file of curves is no point data.
/// let json = dir.path().join("curves.json");
/// std::fs::write(&json, r#"{"shapes": [{"type": "curve", "degree": 1, "knots": [0, 0, 1, 1],
///     "control_points": [[0, 0], [1, 1]]}]}"#).unwrap();
/// let err = read_points(&json).unwrap_err();
/// assert!(matches!(err, PointsError::NotPoints { kind: ShapeKind::Curve }));
/// assert!(!err.is_read());
/// ```
///
/// # Errors
/// As [`read_input`], and [`PointsError::NotPoints`] for a population file of curves or
/// surfaces.
pub fn read_points(path: impl AsRef<Path>) -> Result<Population, PointsError> {
    let population = read_input(path)?;
    match population.kind() {
        ShapeKind::Points => Ok(population),
        kind => Err(PointsError::NotPoints { kind }),
    }
}
