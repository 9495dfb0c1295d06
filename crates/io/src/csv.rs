//! Point data from a table: `.csv` (comma-separated, read with the `csv` crate) or `.txt`
//! (fields separated by white space), in one of three layouts ([`Layout`]).
//!
//! **Long** (the default): one row per landmark.
//!
//! ```text
//! shape,x,y
//! hand-01,1.0035,0.46187
//! hand-01,0.93228,0.39066
//! ...
//! hand-02,0.98,0.47
//! ```
//!
//! * With a header (a first row in which no field is a number), the columns are read by
//!   name, in any order, case-insensitive: the shape column ([`SHAPE_COLUMNS`]: `shape`,
//!   `specimen`, `id`, `subject` or `name`, or the column the caller names), `x`, `y`, `z`
//!   (then `c4`, `c5`, ... for more dimensions), and optionally a landmark index
//!   ([`INDEX_COLUMNS`]: `landmark`, `point` or `index`) that orders each shape's points.
//!   Any other column is ignored with a note naming it ([`parse_table_noted`]). A column
//!   given twice, a missing shape column, two columns that could both name the shape
//!   (`shape` itself wins over the others), a gap (`z` without `y`) and a landmark index
//!   given twice in one shape are refused by name.
//! * Without a header the columns are `shape,x,y` or `shape,x,y,z` by position. A row of
//!   more than four fields is refused as a wide table ([`CsvError::Wide`]), with a hint to
//!   read it with a wide layout: a table of one row per shape would otherwise be read as
//!   one point of many dimensions.
//! * The shape column is any text (a name or an index). Shapes come in the order of their
//!   first row, their points in the order of their rows; shapes may have different numbers
//!   of points.
//!
//! **Wide** ([`Layout::Wide`], `--layout wide --dim D`): one row per shape. A row may
//! start with the shape's name (a field that is not a number), decided by the first row of
//! data; a first row in which no field is a number is a header and is skipped. The numbers
//! of a row are its points' coordinates, `D` per point, in one of two orders
//! ([`Order`]): `blocks` (the default: `x1 .. xn` then `y1 .. yn`, then `z1 .. zn`) or
//! `interleaved` (`x1 y1 x2 y2 ...`). Rows may have different numbers of points.
//!
//! **Columns** ([`Layout::Columns`], `--layout columns --dim D`): one column per shape
//! (the hands' `shapes.txt`: 40 columns, rows 1-56 the x coordinates of the landmarks and
//! rows 57-112 the y coordinates). A first row in which no field is a number names the
//! shapes. Every row has one field per shape; the rows are the coordinates in the same two
//! orders: `blocks` (all x rows, then all y rows) or `interleaved`.
//!
//! In every layout fields are trimmed; lines starting with `#` are comments; empty lines are
//! skipped. Point grids (surfaces) are not expressible in a table: use `.npy` of shape
//! `(nS, nu, nv, d)` or a population file.
//!
//! Every error names the row (its line in the file, from 1) and the column:
//! `row 17: column "y": not a number: "0.3x"`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::population::{PointShape, Population};

/// The names a long table's shape column may have (case-insensitive); `shape` wins where
/// several are there.
pub const SHAPE_COLUMNS: [&str; 5] = ["shape", "specimen", "id", "subject", "name"];

/// The names of a long table's landmark index column (case-insensitive): each shape's
/// points are taken in its order.
pub const INDEX_COLUMNS: [&str; 3] = ["landmark", "point", "index"];

/// How the numbers of a table make shapes (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Layout {
    /// One row per landmark: `shape,x,y[,z]`.
    #[default]
    Long,
    /// One row per shape, `dim` coordinates per point.
    Wide {
        /// The points' dimension.
        dim: usize,
        /// How the coordinates follow each other in a row.
        order: Order,
    },
    /// One column per shape, `dim` coordinates per point.
    Columns {
        /// The points' dimension.
        dim: usize,
        /// How the coordinates follow each other down a column.
        order: Order,
    },
}

impl Layout {
    /// `long`, `wide` or `columns`.
    pub fn name(self) -> &'static str {
        match self {
            Layout::Long => "long",
            Layout::Wide { .. } => "wide",
            Layout::Columns { .. } => "columns",
        }
    }
}

/// The order of the coordinates of the points of one shape in a wide table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Order {
    /// `x1 .. xn, y1 .. yn[, z1 .. zn]`: one block per coordinate.
    #[default]
    Blocks,
    /// `x1, y1[, z1], x2, y2, ...`: point after point.
    Interleaved,
}

/// How fields are separated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Separator {
    /// `.csv`: commas, with CSV quoting.
    Comma,
    /// `.txt`: runs of spaces and tabs.
    Whitespace,
}

/// Why a table could not be read as point data.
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
    /// The table itself is malformed (bad quoting, invalid UTF-8).
    #[error("row {row}: {message}")]
    Syntax {
        /// The line, from 1 (0 when unknown).
        row: u64,
        /// The reader's message.
        message: String,
    },
    /// No rows of data.
    #[error("no rows of points: the file needs rows shape,x,y[,z]")]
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
        /// The first row.
        first_row: u64,
        /// Its number of columns.
        expected: usize,
    },
    /// Two header columns that could both name the shape.
    #[error("row {row}: the columns {first:?} and {second:?} could both name the shape: choose one (--shape-column NAME)")]
    AmbiguousShape {
        /// The header's line.
        row: u64,
        /// The first candidate.
        first: String,
        /// The second.
        second: String,
    },
    /// A landmark index given twice in one shape.
    #[error("row {row}: shape {shape:?} has landmark {index} already (row {first_row}): each landmark index occurs once per shape")]
    DuplicateIndex {
        /// The line, from 1.
        row: u64,
        /// The shape.
        shape: String,
        /// The index.
        index: String,
        /// The row that gave it first.
        first_row: u64,
    },
    /// A header column given twice.
    #[error("row {row}: column {name:?} is given twice")]
    DuplicateColumn {
        /// The header's line.
        row: u64,
        /// The column's name.
        name: String,
    },
    /// A header without a column it needs.
    #[error("row {row}: the header has no column {name:?}{}", after.as_ref().map_or(String::new(), |a| format!(" but has {a:?}")))]
    MissingColumn {
        /// The header's line.
        row: u64,
        /// The column missing: `shape`, or a coordinate before one that is there.
        name: String,
        /// The coordinate column that is there though `name` is not.
        after: Option<String>,
    },
    /// A headerless row of more than four fields in the long layout: most likely a table of
    /// one row (or one column) per shape.
    #[error(
        "row {row}: {found} fields, but a table of landmarks has one row per point, \
         shape,x,y[,z]: this looks like a wide table of one shape per row (or per column); \
         read it with the wide layout (--layout wide --dim D, or --layout columns --dim D \
         for one shape per column), or give it a header shape,x,y,z,c4,... for points of \
         more than three dimensions"
    )]
    Wide {
        /// The line, from 1.
        row: u64,
        /// The number of fields found.
        found: usize,
    },
    /// A wide layout of dimension 0.
    #[error("the {layout} layout needs a dimension of at least 1")]
    NoDimension {
        /// `wide` or `columns`.
        layout: &'static str,
    },
    /// A row of a wide table whose numbers are not whole points.
    #[error(
        "row {row}: {count} numbers, which is not a whole number of points of dimension {dim}"
    )]
    NotWholePoints {
        /// The line, from 1.
        row: u64,
        /// The numbers in the row.
        count: usize,
        /// The dimension asked for.
        dim: usize,
    },
    /// A table of one column per shape whose rows are not whole points.
    #[error(
        "{count} rows of numbers, which is not a whole number of points of dimension {dim} \
         (one shape per column: the rows are the coordinates)"
    )]
    NotWholeRows {
        /// The rows of numbers.
        count: usize,
        /// The dimension asked for.
        dim: usize,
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
        /// The column's name (from the header; `x`, `y`, `z`, `c4`, ... without one; the
        /// field's position from 1 in a wide table).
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

/// Reads the CSV file at `path` as a points population in the long layout (see the module
/// docs).
///
/// # Errors
/// [`CsvError::Read`] when the file cannot be read, and every error of
/// [`parse_csv_points`].
pub fn read_csv_points(path: impl AsRef<Path>) -> Result<Population, CsvError> {
    read_table(path, Separator::Comma, Layout::Long)
}

/// Reads the table at `path`, its fields separated by `separator`, in `layout`.
///
/// # Errors
/// [`CsvError::Read`] when the file cannot be read, and every error of [`parse_table`].
pub fn read_table(
    path: impl AsRef<Path>,
    separator: Separator,
    layout: Layout,
) -> Result<Population, CsvError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| CsvError::Read {
        path: path.to_owned(),
        source,
    })?;
    parse_table(&bytes, separator, layout)
}

/// The name of coordinate column `k` (from 0): `x`, `y`, `z`, then `c4`, `c5`, ...
pub fn coordinate_name(k: usize) -> String {
    match k {
        0 => "x".into(),
        1 => "y".into(),
        2 => "z".into(),
        _ => format!("c{}", k + 1),
    }
}

/// The coordinate (from 0) a header column names, if it names one.
fn coordinate_of(name: &str) -> Option<usize> {
    match name {
        "x" => Some(0),
        "y" => Some(1),
        "z" => Some(2),
        _ => {
            let k: usize = name.strip_prefix('c')?.parse().ok()?;
            (k >= 4 && name[1..] == k.to_string()).then(|| k - 1)
        }
    }
}

/// Reads CSV text (bytes, UTF-8) as a points population in the long layout (see the module
/// docs).
///
/// ```
/// let text = "shape,x,y\na,0,0\na,1,0\nb,0,1\nb,1,1.5\n";
/// let population = splinessm_io::parse_csv_points(text.as_bytes()).unwrap();
/// let splinessm_io::Population::Points(shapes) = population else { unreachable!() };
/// assert_eq!(shapes[1].name.as_deref(), Some("b"));
/// assert_eq!(shapes[1].points, vec![vec![0.0, 1.0], vec![1.0, 1.5]]);
/// // Columns are read by name: y before x is the same table.
/// let swapped = splinessm_io::parse_csv_points(b"y,shape,x\n0,a,0\n0,a,1\n1,b,0\n1.5,b,1\n");
/// assert_eq!(swapped.unwrap(), splinessm_io::parse_csv_points(text.as_bytes()).unwrap());
/// let err = splinessm_io::parse_csv_points(b"shape,x,y\na,0,0\na,1,zero\n").unwrap_err();
/// assert_eq!(err.to_string(), "row 3: column \"y\": not a number: \"zero\"");
/// ```
///
/// # Errors
/// As [`parse_table`].
pub fn parse_csv_points(bytes: &[u8]) -> Result<Population, CsvError> {
    parse_table(bytes, Separator::Comma, Layout::Long)
}

/// Reads a table (bytes, UTF-8) as a points population (see the module docs).
///
/// ```
/// use splinessm_io::{parse_table, Layout, Order, Population, Separator};
/// // Two shapes of two 2-D points, one shape per row, x block then y block.
/// let wide = Layout::Wide { dim: 2, order: Order::Blocks };
/// let pop = parse_table(b"a 0 1 10 11\nb 2 3 12 13\n", Separator::Whitespace, wide).unwrap();
/// let Population::Points(s) = &pop else { unreachable!() };
/// assert_eq!(s[1].name.as_deref(), Some("b"));
/// assert_eq!(s[1].points, vec![vec![2.0, 12.0], vec![3.0, 13.0]]);
/// // The same shapes, one per column.
/// let columns = Layout::Columns { dim: 2, order: Order::Blocks };
/// let text = b"a,b\n0,2\n1,3\n10,12\n11,13\n";
/// assert_eq!(parse_table(text, Separator::Comma, columns).unwrap(), pop);
/// ```
///
/// # Errors
/// [`CsvError`]: a malformed table, no rows, rows of too few or of differing columns, an
/// unknown, repeated or missing header column, a headerless row of more than four fields in
/// the long layout, rows that are not whole points, an empty shape field, or a coordinate
/// that is not a finite number.
pub fn parse_table(
    bytes: &[u8],
    separator: Separator,
    layout: Layout,
) -> Result<Population, CsvError> {
    Ok(parse_table_noted(bytes, separator, layout, None)?.0)
}

/// [`parse_table`], with the shape column of a long table named by `shape_column` (any
/// header name, case-insensitive; `None`: one of [`SHAPE_COLUMNS`]), and the notes the
/// reader should see (the columns that were ignored).
///
/// ```
/// use splinessm_io::{parse_table_noted, Layout, Population, Separator};
/// let text = b"specimen,landmark,x,y,weight\nb,2,5,5,1\nb,1,4,4,1\na,1,0,0,1\n";
/// let (pop, notes) = parse_table_noted(text, Separator::Comma, Layout::Long, None).unwrap();
/// let Population::Points(s) = pop else { unreachable!() };
/// assert_eq!(s[0].name.as_deref(), Some("b"));
/// assert_eq!(s[0].points, vec![vec![4.0, 4.0], vec![5.0, 5.0]]); // by landmark
/// assert_eq!(notes.len(), 1);
/// assert!(notes[0].contains("\"weight\""), "{}", notes[0]);
/// ```
///
/// # Errors
/// As [`parse_table`]; [`CsvError::MissingColumn`] for a `shape_column` the header lacks.
pub fn parse_table_noted(
    bytes: &[u8],
    separator: Separator,
    layout: Layout,
    shape_column: Option<&str>,
) -> Result<(Population, Vec<String>), CsvError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let records = match separator {
        Separator::Comma => comma_records(bytes)?,
        Separator::Whitespace => whitespace_records(bytes)?,
    };
    let mut notes = Vec::new();
    let shapes = match layout {
        Layout::Long => long(&records, shape_column, &mut notes)?,
        Layout::Wide { dim, order } => wide(&records, dim, order)?,
        Layout::Columns { dim, order } => columns(&records, dim, order)?,
    };
    if shapes.is_empty() {
        return Err(CsvError::Empty);
    }
    Ok((Population::Points(shapes), notes))
}

/// One row of a table: its line (from 1) and its trimmed fields.
struct Record {
    row: u64,
    fields: Vec<String>,
}

/// The non-empty records of CSV text.
fn comma_records(bytes: &[u8]) -> Result<Vec<Record>, CsvError> {
    let mut reader = ::csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(::csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(bytes);
    let mut out = Vec::new();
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
        out.push(Record {
            row,
            fields: record.iter().map(str::to_owned).collect(),
        });
    }
    Ok(out)
}

/// The non-empty, non-comment lines of white-space separated text.
fn whitespace_records(bytes: &[u8]) -> Result<Vec<Record>, CsvError> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let good = &bytes[..e.valid_up_to()];
        CsvError::Syntax {
            row: 1 + good.iter().filter(|&&b| b == b'\n').count() as u64,
            message: "not UTF-8 text".into(),
        }
    })?;
    Ok(text
        .lines()
        .enumerate()
        .filter_map(|(k, line)| {
            let line = line.trim();
            (!line.is_empty() && !line.starts_with('#')).then(|| Record {
                row: k as u64 + 1,
                fields: line.split_whitespace().map(str::to_owned).collect(),
            })
        })
        .collect())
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

/// Whether `field` reads as a number (finite or not).
fn is_number(field: &str) -> bool {
    field.parse::<f64>().is_ok()
}

/// Whether a record is a header: none of its fields is a number.
fn is_header(record: &Record) -> bool {
    !record.fields.iter().any(|f| is_number(f))
}

/// The coordinate in `field`, checked.
fn number(field: &str, row: u64, column: impl Fn() -> String) -> Result<f64, CsvError> {
    let value = field.parse::<f64>().map_err(|_| CsvError::NotANumber {
        row,
        column: column(),
        value: field.to_owned(),
    })?;
    if !value.is_finite() {
        return Err(CsvError::NotFinite {
            row,
            column: column(),
            value: field.to_owned(),
        });
    }
    if value.abs() > crate::MAX_COORDINATE {
        return Err(CsvError::TooLarge {
            row,
            column: column(),
            value: field.to_owned(),
        });
    }
    Ok(value)
}

/// The long layout: one row per landmark.
fn long(
    records: &[Record],
    shape_column: Option<&str>,
    notes: &mut Vec<String>,
) -> Result<Vec<PointShape>, CsvError> {
    let Some(first) = records.first() else {
        return Ok(Vec::new());
    };
    if first.fields.len() < 2 {
        return Err(CsvError::TooFewColumns {
            row: first.row,
            found: first.fields.len(),
        });
    }
    // Where the shape and each coordinate are, and the columns' names.
    let (shape_at, coordinate_at, index_at, names, data) = if is_header(first) {
        let h = header_columns(first, shape_column)?;
        if !h.ignored.is_empty() {
            notes.push(format!(
                "row {}: column{} {} ignored: a table of landmarks reads the shape, x, y, z \
                 (c4, ...) and a landmark index",
                first.row,
                if h.ignored.len() > 1 { "s" } else { "" },
                h.ignored
                    .iter()
                    .map(|n| format!("{n:?}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        (
            h.shape,
            h.coordinates,
            h.index,
            first.fields.clone(),
            &records[1..],
        )
    } else {
        let n = first.fields.len();
        if n > 4 {
            return Err(CsvError::Wide {
                row: first.row,
                found: n,
            });
        }
        let names = std::iter::once("shape".to_owned())
            .chain((0..n - 1).map(coordinate_name))
            .collect();
        (0, (1..n).collect(), None, names, records)
    };
    let expected = names.len();
    let first_row = first.row;
    let mut index: HashMap<&str, usize> = HashMap::new();
    let mut shapes: Vec<PointShape> = Vec::new();
    // Per shape, the landmark index, row and text of each point (with an index column).
    let mut order: Vec<Vec<(f64, u64, String)>> = Vec::new();
    for record in data {
        let row = record.row;
        if record.fields.len() != expected {
            if record.fields.len() < 2 {
                return Err(CsvError::TooFewColumns {
                    row,
                    found: record.fields.len(),
                });
            }
            return Err(CsvError::Ragged {
                row,
                found: record.fields.len(),
                first_row,
                expected,
            });
        }
        let shape = record.fields[shape_at].as_str();
        if shape.is_empty() {
            return Err(CsvError::EmptyShape {
                row,
                column: names[shape_at].clone(),
            });
        }
        let point = coordinate_at
            .iter()
            .map(|&k| number(&record.fields[k], row, || names[k].clone()))
            .collect::<Result<Vec<f64>, _>>()?;
        let next = shapes.len();
        let at = *index.entry(shape).or_insert(next);
        if at == next {
            shapes.push(PointShape {
                name: Some(shape.to_owned()),
                points: Vec::new(),
                grid: None,
            });
            order.push(Vec::new());
        }
        if let Some(k) = index_at {
            let key = number(&record.fields[k], row, || names[k].clone())?;
            order[at].push((key, row, record.fields[k].clone()));
        }
        shapes[at].points.push(point);
    }
    if index_at.is_some() {
        for (shape, keys) in shapes.iter_mut().zip(&order) {
            let mut by: Vec<usize> = (0..keys.len()).collect();
            by.sort_by(|&a, &b| keys[a].0.total_cmp(&keys[b].0));
            for w in by.windows(2) {
                if keys[w[0]].0 == keys[w[1]].0 {
                    let (first, second) = if keys[w[0]].1 < keys[w[1]].1 {
                        (&keys[w[0]], &keys[w[1]])
                    } else {
                        (&keys[w[1]], &keys[w[0]])
                    };
                    return Err(CsvError::DuplicateIndex {
                        row: second.1,
                        shape: shape.name.clone().unwrap_or_default(),
                        index: second.2.clone(),
                        first_row: first.1,
                    });
                }
            }
            shape.points = by.iter().map(|&i| shape.points[i].clone()).collect();
        }
    }
    Ok(shapes)
}

/// The columns of a long table's header.
struct Header {
    /// The shape column.
    shape: usize,
    /// The column of each coordinate, in coordinate order.
    coordinates: Vec<usize>,
    /// The landmark index column, if any.
    index: Option<usize>,
    /// The names of the columns that are ignored.
    ignored: Vec<String>,
}

/// The shape column, the column of each coordinate (in coordinate order), the landmark
/// index column and the ignored columns of a header; the shape column named
/// `shape_column`, or one of [`SHAPE_COLUMNS`].
fn header_columns(header: &Record, shape_column: Option<&str>) -> Result<Header, CsvError> {
    let row = header.row;
    let mut shapes: Vec<usize> = Vec::new();
    let mut index_at = None;
    let mut ignored = Vec::new();
    let mut by_coordinate: HashMap<usize, usize> = HashMap::new();
    let duplicate = |name: &str| CsvError::DuplicateColumn {
        row,
        name: name.to_owned(),
    };
    for (k, name) in header.fields.iter().enumerate() {
        let lower = name.to_ascii_lowercase();
        let is_shape = match shape_column {
            Some(chosen) => lower == chosen.to_ascii_lowercase(),
            None => SHAPE_COLUMNS.contains(&lower.as_str()),
        };
        if is_shape {
            if shapes
                .iter()
                .any(|&j| header.fields[j].to_ascii_lowercase() == lower)
            {
                return Err(duplicate(name));
            }
            shapes.push(k);
        } else if let Some(c) = coordinate_of(&lower) {
            if by_coordinate.insert(c, k).is_some() {
                return Err(duplicate(name));
            }
        } else if INDEX_COLUMNS.contains(&lower.as_str()) {
            if index_at.replace(k).is_some() {
                return Err(duplicate(name));
            }
        } else {
            ignored.push(name.clone());
        }
    }
    let missing =
        |name: String, after: Option<String>| CsvError::MissingColumn { row, name, after };
    // `shape` itself wins over the other names; two others are ambiguous.
    let shape_at = match shapes.as_slice() {
        [] => return Err(missing(shape_column.unwrap_or("shape").to_owned(), None)),
        [k] => *k,
        many => match many
            .iter()
            .find(|&&k| header.fields[k].eq_ignore_ascii_case("shape"))
        {
            Some(&k) => {
                ignored.extend(
                    many.iter()
                        .filter(|&&j| j != k)
                        .map(|&j| header.fields[j].clone()),
                );
                k
            }
            None => {
                return Err(CsvError::AmbiguousShape {
                    row,
                    first: header.fields[many[0]].clone(),
                    second: header.fields[many[1]].clone(),
                })
            }
        },
    };
    let dim = by_coordinate.keys().max().map_or(0, |&c| c + 1);
    if dim == 0 {
        return Err(missing("x".into(), None));
    }
    let mut coordinate_at = Vec::with_capacity(dim);
    for c in 0..dim {
        match by_coordinate.get(&c) {
            Some(&k) => coordinate_at.push(k),
            None => {
                let last = header.fields[by_coordinate[&(dim - 1)]].clone();
                return Err(missing(coordinate_name(c), Some(last)));
            }
        }
    }
    ignored.sort_by_key(|n| header.fields.iter().position(|f| f == n));
    Ok(Header {
        shape: shape_at,
        coordinates: coordinate_at,
        index: index_at,
        ignored,
    })
}

/// Point `j` of `n` in `values` (`n * dim` of them) in `order`.
fn point_of(values: &[f64], n: usize, dim: usize, j: usize, order: Order) -> Vec<f64> {
    (0..dim)
        .map(|c| match order {
            Order::Blocks => values[c * n + j],
            Order::Interleaved => values[j * dim + c],
        })
        .collect()
}

/// The wide layout: one row per shape.
fn wide(records: &[Record], dim: usize, order: Order) -> Result<Vec<PointShape>, CsvError> {
    if dim == 0 {
        return Err(CsvError::NoDimension { layout: "wide" });
    }
    let data = match records.first() {
        Some(first) if is_header(first) => &records[1..],
        _ => records,
    };
    let named = data.first().is_some_and(|r| !is_number(&r.fields[0]));
    let skip = usize::from(named);
    let mut shapes = Vec::with_capacity(data.len());
    for record in data {
        let row = record.row;
        let fields = &record.fields[skip.min(record.fields.len())..];
        let values = fields
            .iter()
            .enumerate()
            .map(|(k, f)| number(f, row, || (k + skip + 1).to_string()))
            .collect::<Result<Vec<f64>, _>>()?;
        if values.is_empty() || values.len() % dim != 0 {
            return Err(CsvError::NotWholePoints {
                row,
                count: values.len(),
                dim,
            });
        }
        let name = named.then(|| record.fields[0].clone());
        if name.as_deref() == Some("") {
            return Err(CsvError::EmptyShape {
                row,
                column: "1".into(),
            });
        }
        let n = values.len() / dim;
        shapes.push(PointShape {
            name,
            points: (0..n)
                .map(|j| point_of(&values, n, dim, j, order))
                .collect(),
            grid: None,
        });
    }
    Ok(shapes)
}

/// The columns layout: one column per shape.
fn columns(records: &[Record], dim: usize, order: Order) -> Result<Vec<PointShape>, CsvError> {
    if dim == 0 {
        return Err(CsvError::NoDimension { layout: "columns" });
    }
    let Some(first) = records.first() else {
        return Ok(Vec::new());
    };
    let (names, data) = if is_header(first) {
        (Some(&first.fields), &records[1..])
    } else {
        (None, records)
    };
    let expected = first.fields.len();
    if let Some(r) = data.iter().find(|r| r.fields.len() != expected) {
        return Err(CsvError::Ragged {
            row: r.row,
            found: r.fields.len(),
            first_row: first.row,
            expected,
        });
    }
    if data.is_empty() {
        return Ok(Vec::new());
    }
    if data.len() % dim != 0 {
        return Err(CsvError::NotWholeRows {
            count: data.len(),
            dim,
        });
    }
    let column =
        |s: usize| -> String { names.map_or_else(|| (s + 1).to_string(), |n| n[s].clone()) };
    // Column by column: the values of shape s are data[.][s].
    let mut values = vec![Vec::with_capacity(data.len()); expected];
    for record in data {
        for (s, field) in record.fields.iter().enumerate() {
            values[s].push(number(field, record.row, || column(s))?);
        }
    }
    let n = data.len() / dim;
    Ok(values
        .iter()
        .enumerate()
        .map(|(s, v)| PointShape {
            name: names.map(|n| n[s].clone()),
            points: (0..n).map(|j| point_of(v, n, dim, j, order)).collect(),
            grid: None,
        })
        .collect())
}
