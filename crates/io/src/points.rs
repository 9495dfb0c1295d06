//! Reading a population in any of the formats users have, chosen by the file's extension:
//!
//! | extension | format | reader |
//! |---|---|---|
//! | `.json` | the population file (curves, surfaces or points) | [`crate::read_population`] |
//! | `.npy` | numpy array `(nS, nP, d)` or `(nS, nu, nv, d)`, float64/float32 | [`crate::read_npy_points`] |
//! | `.csv` | a table of points, by default one row per landmark `shape,x,y[,z]` | [`crate::parse_table`] |
//! | `.txt` | the same tables with fields separated by white space | [`crate::parse_table`] |
//! | `.npz` | curves or surfaces on one basis (`control_points`, `knots`, `degree`) | [`crate::read_npz_population`] |
//!
//! Any other extension (or none) is refused with that list ([`crate::FormatError`]).
//! [`read_points`] wants point data; [`read_input`] takes any population (curves and
//! surfaces from a population file, points from any of the four), which is what a command
//! that accepts every kind of population reads. [`ReadOptions::layout`] says how a table
//! makes shapes (one row per landmark, per shape, or one column per shape).

use std::path::Path;

use thiserror::Error;

use crate::csv::{parse_table_noted, CsvError, Layout, Separator};
use crate::error::{PopulationError, ShapeKind};
use crate::format::{Format, FormatError};
use crate::npy::{read_npy_points, NpyError};
use crate::npz::{read_npz_population, NpzError};
use crate::population::Population;
use crate::read::read_population;

/// How a file is read.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ReadOptions {
    /// How the numbers of a `.csv` or `.txt` table make shapes (see [`crate::parse_table`]);
    /// only [`Layout::Long`] for the other formats.
    pub layout: Layout,
    /// The header name of a long table's shape column (case-insensitive); `None` for one of
    /// [`crate::SHAPE_COLUMNS`].
    pub shape_column: Option<String>,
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
    /// The `.csv` or `.txt` file could not be read as point data.
    #[error(transparent)]
    Csv(#[from] CsvError),
    /// The `.npz` file could not be read as a population.
    #[error(transparent)]
    Npz(#[from] NpzError),
    /// The file's extension names no format that is read.
    #[error(transparent)]
    Format(#[from] FormatError),
    /// A table layout for a file that is not a table.
    #[error(
        "the {layout} layout is for tables (.csv, .txt), not for {format} files",
        layout = layout.name()
    )]
    LayoutNotTable {
        /// The layout asked for.
        layout: Layout,
        /// The file's format.
        format: Format,
    },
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
    /// Whether the error is that the file could not be read at all, or not in the format
    /// its extension names (its message then names the path already).
    pub fn is_read(&self) -> bool {
        matches!(
            self,
            Self::Population(PopulationError::Read { .. })
                | Self::Npy(NpyError::Read { .. })
                | Self::Csv(CsvError::Read { .. })
                | Self::Npz(NpzError::Read { .. })
                | Self::Format(_)
        )
    }
}

/// Reads any population: a population file of any type, or point data from `.npy`, `.csv`
/// or `.txt` (see the module docs), tables in the long layout. Every population it returns
/// passes [`Population::validate`].
///
/// # Errors
/// As [`read_input_with`].
pub fn read_input(path: impl AsRef<Path>) -> Result<Population, PointsError> {
    read_input_with(path, &ReadOptions::default())
}

/// Reads any population as [`read_input`] does, tables in the layout of `options`.
///
/// ```
/// use splinessm_io::{read_input_with, Layout, Order, Population, ReadOptions};
/// let dir = tempfile::tempdir().unwrap();
/// // One shape per row, x block then y block: a long-layout reader refuses it.
/// let path = dir.path().join("wide.csv");
/// std::fs::write(&path, "0,1,2,10,11,12\n5,6,7,15,16,17\n").unwrap();
/// let err = splinessm_io::read_input(&path).unwrap_err().to_string();
/// assert!(err.contains("looks like a wide table"), "{err}");
/// let layout = Layout::Wide { dim: 2, order: Order::Blocks };
/// let pop = read_input_with(&path, &ReadOptions { layout, ..Default::default() }).unwrap();
/// let Population::Points(s) = pop else { unreachable!() };
/// assert_eq!(s[1].points, vec![vec![5.0, 15.0], vec![6.0, 16.0], vec![7.0, 17.0]]);
/// // An extension that names no format is refused with the list of those that are.
/// let err = splinessm_io::read_input(dir.path().join("pop.dat")).unwrap_err().to_string();
/// assert!(err.ends_with("one of .json, .npy, .csv, .txt or .npz"), "{err}");
/// ```
///
/// # Errors
/// [`PointsError::Format`] for an extension that names no format that is read,
/// [`PointsError::LayoutNotTable`] for a wide layout asked of a `.json` or `.npy` file, and
/// the reader's error.
pub fn read_input_with(
    path: impl AsRef<Path>,
    options: &ReadOptions,
) -> Result<Population, PointsError> {
    Ok(read_input_noted(path, options)?.0)
}

/// [`read_input_with`], with the notes the reader should see (a table's columns that were
/// ignored).
///
/// # Errors
/// As [`read_input_with`].
pub fn read_input_noted(
    path: impl AsRef<Path>,
    options: &ReadOptions,
) -> Result<(Population, Vec<String>), PointsError> {
    let path = path.as_ref();
    let format = Format::for_input(path)?;
    if options.layout != Layout::Long && !matches!(format, Format::Csv | Format::Txt) {
        return Err(PointsError::LayoutNotTable {
            layout: options.layout,
            format,
        });
    }
    let table = |separator: Separator| -> Result<(Population, Vec<String>), PointsError> {
        let bytes = std::fs::read(path).map_err(|source| CsvError::Read {
            path: path.to_owned(),
            source,
        })?;
        Ok(parse_table_noted(
            &bytes,
            separator,
            options.layout,
            options.shape_column.as_deref(),
        )?)
    };
    let (population, notes) = match format {
        Format::Npy => (read_npy_points(path)?, Vec::new()),
        Format::Csv => table(Separator::Comma)?,
        Format::Txt => table(Separator::Whitespace)?,
        Format::Npz => (read_npz_population(path)?, Vec::new()),
        _ => return Ok((read_population(path)?, Vec::new())),
    };
    population.validate()?;
    Ok((population, notes))
}

/// Reads point data from a `.npy`, `.csv`, `.txt` or population file (see the module docs).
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
