//! Point data from a CSV table with one row per landmark (read with the `csv` crate):
//!
//! ```text
//! shape,x,y
//! hand-01,1.0035,0.46187
//! hand-01,0.93228,0.39066
//! ...
//! hand-02,0.98,0.47
//! ```
//!
//! * The first column names the shape (any text: a name or an index); the others are the
//!   coordinates, as many as the first row has (`x,y` or `x,y,z`), the same in every row.
//! * The header is optional: the first row is a header when its second field is not a
//!   number. Its names are used in messages only; the columns are read by position, so the
//!   shape must come first (a header whose first column is `x`, `y` or `z` is refused).
//! * Shapes come in the order of their first row, their points in the order of their rows.
//!   The shapes may have different numbers of points.
//! * Fields are trimmed; lines starting with `#` are comments; empty lines are skipped.
//! * Point grids (surfaces) are not expressible here: use `.npy` of shape
//!   `(nS, nu, nv, d)` or a population file.
//!
//! Every error names the row (its line in the file, from 1) and the column:
//! `row 17: column "y": not a number: "0.3x"`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::population::{PointShape, Population};

/// Why a CSV file could not be read as point data.
#[derive(Debug, Error)]
pub enum CsvError {
    /// The file could not be opened or read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// The CSV itself is malformed (bad quoting, invalid UTF-8).
    #[error("row {row}: {message}")]
    Syntax {
        /// The line, from 1 (0 when unknown).
        row: u64,
        /// The CSV reader's message.
        message: String,
    },
    /// No landmark rows.
    #[error("no landmark rows: the file needs rows shape,x,y[,z]")]
    Empty,
    /// A row with fewer than two columns.
    #[error("row {row}: {found} column(s): a landmark row is shape,x,y[,z]")]
    TooFewColumns {
        /// The line, from 1.
        row: u64,
        /// The number of columns found.
        found: usize,
    },
    /// A row with another number of columns than the first.
    #[error("row {row}: {found} columns, but row {first_row} has {expected}")]
    Ragged {
        /// The line, from 1.
        row: u64,
        /// The number of columns found.
        found: usize,
        /// The first landmark row.
        first_row: u64,
        /// Its number of columns.
        expected: usize,
    },
    /// A header whose first column is a coordinate, so the shape column is missing or not
    /// first.
    #[error(
        "row {row}: the header's first column is {name:?}: the first column must name the \
         shape (shape,x,y[,z])"
    )]
    ShapeColumn {
        /// The header's line.
        row: u64,
        /// The name found.
        name: String,
    },
    /// An empty shape field.
    #[error("row {row}: column {column:?}: empty: every row names its shape")]
    EmptyShape {
        /// The line, from 1.
        row: u64,
        /// The column's name.
        column: String,
    },
    /// A coordinate that does not parse as a number.
    #[error("row {row}: column {column:?}: not a number: {value:?}")]
    NotANumber {
        /// The line, from 1.
        row: u64,
        /// The column's name (from the header, or `x`, `y`, `z`, `c4`, ...).
        column: String,
        /// The text found.
        value: String,
    },
    /// A coordinate that is NaN or infinite.
    #[error("row {row}: column {column:?}: {value:?} is not a finite number")]
    NotFinite {
        /// The line, from 1.
        row: u64,
        /// The column's name.
        column: String,
        /// The text found.
        value: String,
    },
    /// A coordinate larger in magnitude than [`crate::MAX_COORDINATE`].
    #[error(
        "row {row}: column {column:?}: {value:?} is too large: coordinates must be at most {:e} in magnitude",
        crate::MAX_COORDINATE
    )]
    TooLarge {
        /// The line, from 1.
        row: u64,
        /// The column's name.
        column: String,
        /// The text found.
        value: String,
    },
}

/// Reads the CSV file at `path` as a points population (see the module docs).
///
/// # Errors
/// [`CsvError::Read`] when the file cannot be read, and every error of
/// [`parse_csv_points`].
pub fn read_csv_points(path: impl AsRef<Path>) -> Result<Population, CsvError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| CsvError::Read {
        path: path.to_owned(),
        source,
    })?;
    parse_csv_points(&bytes)
}

/// The default name of coordinate column `k` (from 0): `x`, `y`, `z`, then `c4`, `c5`, ...
fn coordinate_name(k: usize) -> String {
    match k {
        0 => "x".into(),
        1 => "y".into(),
        2 => "z".into(),
        _ => format!("c{}", k + 1),
    }
}

/// Reads CSV text (bytes, UTF-8) as a points population (see the module docs).
///
/// ```
/// let text = "shape,x,y\na,0,0\na,1,0\nb,0,1\nb,1,1.5\n";
/// let population = splinessm_io::parse_csv_points(text.as_bytes()).unwrap();
/// let splinessm_io::Population::Points(shapes) = population else { unreachable!() };
/// assert_eq!(shapes[1].name.as_deref(), Some("b"));
/// assert_eq!(shapes[1].points, vec![vec![0.0, 1.0], vec![1.0, 1.5]]);
/// let err = splinessm_io::parse_csv_points(b"shape,x,y\na,0,0\na,1,zero\n").unwrap_err();
/// assert_eq!(err.to_string(), "row 3: column \"y\": not a number: \"zero\"");
/// ```
///
/// # Errors
/// [`CsvError`]: malformed CSV, no rows, rows of too few or of differing columns, an empty
/// shape field, or a coordinate that is not a finite number.
pub fn parse_csv_points(bytes: &[u8]) -> Result<Population, CsvError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let mut reader = ::csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(::csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(bytes);
    let mut names: Option<Vec<String>> = None;
    let mut first: Option<(u64, usize)> = None;
    let mut index: HashMap<String, usize> = HashMap::new();
    let mut shapes: Vec<PointShape> = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let record = record.map_err(|e| CsvError::Syntax {
            row: e.position().map_or(0, |p| record_line(bytes, p)),
            message: e.to_string(),
        })?;
        let row = record
            .position()
            .map_or(k as u64 + 1, |p| record_line(bytes, p));
        if record.iter().all(str::is_empty) {
            continue;
        }
        if record.len() < 2 {
            return Err(CsvError::TooFewColumns {
                row,
                found: record.len(),
            });
        }
        let Some((first_row, expected)) = first else {
            first = Some((row, record.len()));
            if record[1].parse::<f64>().is_err() {
                let header: Vec<String> = record.iter().map(str::to_owned).collect();
                if ["x", "y", "z"].contains(&header[0].to_ascii_lowercase().as_str()) {
                    let name = header[0].clone();
                    return Err(CsvError::ShapeColumn { row, name });
                }
                names = Some(header);
                continue;
            }
            names = Some(
                std::iter::once("shape".to_owned())
                    .chain((0..record.len() - 1).map(coordinate_name))
                    .collect(),
            );
            push_row(&record, row, names.as_deref(), &mut index, &mut shapes)?;
            continue;
        };
        if record.len() != expected {
            return Err(CsvError::Ragged {
                row,
                found: record.len(),
                first_row,
                expected,
            });
        }
        push_row(&record, row, names.as_deref(), &mut index, &mut shapes)?;
    }
    if shapes.is_empty() {
        return Err(CsvError::Empty);
    }
    Ok(Population::Points(shapes))
}

/// The line (from 1) a record starts on. The reader's position is where it started to look
/// for the record, before the blank and comment lines it skipped: skip them here too.
fn record_line(bytes: &[u8], position: &::csv::Position) -> u64 {
    let (mut line, mut at) = (position.line(), position.byte() as usize);
    while let Some(rest) = bytes.get(at..) {
        let Some(end) = rest.iter().position(|&b| b == b'\n') else {
            break;
        };
        let text = &rest[..end];
        let blank = text.iter().all(|&b| b == b'\r');
        if !(blank || text.first() == Some(&b'#')) {
            break;
        }
        at += end + 1;
        line += 1;
    }
    line
}

/// Adds one landmark row to its shape.
fn push_row(
    record: &::csv::StringRecord,
    row: u64,
    names: Option<&[String]>,
    index: &mut HashMap<String, usize>,
    shapes: &mut Vec<PointShape>,
) -> Result<(), CsvError> {
    let column = |k: usize| -> String {
        names
            .and_then(|n| n.get(k).cloned())
            .filter(|n| !n.is_empty())
            .unwrap_or_else(|| {
                if k == 0 {
                    "shape".into()
                } else {
                    coordinate_name(k - 1)
                }
            })
    };
    let shape = &record[0];
    if shape.is_empty() {
        return Err(CsvError::EmptyShape {
            row,
            column: column(0),
        });
    }
    let mut point = Vec::with_capacity(record.len() - 1);
    for (k, field) in record.iter().enumerate().skip(1) {
        let value = field.parse::<f64>().map_err(|_| CsvError::NotANumber {
            row,
            column: column(k),
            value: field.to_owned(),
        })?;
        if !value.is_finite() {
            return Err(CsvError::NotFinite {
                row,
                column: column(k),
                value: field.to_owned(),
            });
        }
        if value.abs() > crate::MAX_COORDINATE {
            return Err(CsvError::TooLarge {
                row,
                column: column(k),
                value: field.to_owned(),
            });
        }
        point.push(value);
    }
    let next = shapes.len();
    let at = *index.entry(shape.to_owned()).or_insert(next);
    if at == next {
        shapes.push(PointShape {
            name: Some(shape.to_owned()),
            points: Vec::new(),
            grid: None,
        });
    }
    shapes[at].points.push(point);
    Ok(())
}
