//! The file formats, chosen by the file's extension (case-insensitive), both ways:
//!
//! | extension | read | written |
//! |---|---|---|
//! | `.json` | the population file (any kind of shape) | the population file |
//! | `.npy` | point data `(nS, nP, d)` or `(nS, nu, nv, d)` | point data, float64 |
//! | `.csv` | a table of points (rows `shape,x,y[,z]`; wide tables with a layout) | rows `shape,x,y[,z]` |
//! | `.txt` | the same tables, fields separated by white space | — |
//! | `.vtk` | — | legacy VTK polydata (ASCII), for ParaView and other viewers |
//! | `.vtp` | — | VTK XML polydata (ASCII) |
//! | `.ply` | — | PLY (ASCII) |
//!
//! An extension that is not in the table (or none) is refused with the list of those that
//! are ([`FormatError`]): a file is never read or written in a format it does not name.

use std::fmt;
use std::path::{Path, PathBuf};

use thiserror::Error;

/// A file format, named by its extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// `.json`: the population file (docs/population-format.md).
    Json,
    /// `.npy`: a numpy array of point data.
    Npy,
    /// `.csv`: a comma-separated table of points.
    Csv,
    /// `.txt`: a table of points with fields separated by white space (read only).
    Txt,
    /// `.vtk`: legacy VTK polydata (written only).
    Vtk,
    /// `.vtp`: VTK XML polydata (written only).
    Vtp,
    /// `.ply`: the polygon file format (written only).
    Ply,
    /// `.npz`: a numpy archive of curves or surfaces on one basis, streamed in chunks
    /// ([`crate::NpzReader`]).
    Npz,
}

impl Format {
    /// The formats a population is read from, in the order messages list them.
    pub const INPUT: &'static [Format] = &[
        Format::Json,
        Format::Npy,
        Format::Csv,
        Format::Txt,
        Format::Npz,
    ];
    /// The formats a population is written to, in the order messages list them.
    pub const OUTPUT: &'static [Format] = &[
        Format::Json,
        Format::Npy,
        Format::Csv,
        Format::Vtk,
        Format::Vtp,
        Format::Ply,
        Format::Npz,
    ];
    /// The formats curves and surfaces are written in (`.npy` and `.csv` hold points only).
    pub const SHAPES: &'static [Format] = &[
        Format::Json,
        Format::Npz,
        Format::Vtk,
        Format::Vtp,
        Format::Ply,
    ];
    /// The formats of a table of scores (`splinessm project`).
    pub const SCORES: &'static [Format] = &[Format::Json, Format::Npy, Format::Csv];
    /// The 3-D formats: curves are written as polylines, surfaces as meshes, both sampled,
    /// and point sets as points that carry their index.
    pub const MESH: &'static [Format] = &[Format::Vtk, Format::Vtp, Format::Ply];

    /// The extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Json => "json",
            Format::Npy => "npy",
            Format::Csv => "csv",
            Format::Txt => "txt",
            Format::Vtk => "vtk",
            Format::Vtp => "vtp",
            Format::Ply => "ply",
            Format::Npz => "npz",
        }
    }

    /// The format whose extension `path` has (case-insensitive), if any.
    ///
    /// ```
    /// use std::path::Path;
    /// use splinessm_io::Format;
    /// assert_eq!(Format::of_extension(Path::new("a/b.NPY")), Some(Format::Npy));
    /// assert_eq!(Format::of_extension(Path::new("b.points")), None);
    /// assert_eq!(Format::of_extension(Path::new("b")), None);
    /// ```
    pub fn of_extension(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        [
            Format::Json,
            Format::Npy,
            Format::Csv,
            Format::Txt,
            Format::Vtk,
            Format::Vtp,
            Format::Ply,
            Format::Npz,
        ]
        .into_iter()
        .find(|f| f.extension() == ext)
    }

    /// Whether this is one of the 3-D formats ([`Format::MESH`]).
    pub fn is_mesh(self) -> bool {
        Format::MESH.contains(&self)
    }

    /// The format `path` is read in.
    ///
    /// # Errors
    /// [`FormatError`] naming the path and listing [`Format::INPUT`] for any other extension.
    pub fn for_input(path: &Path) -> Result<Format, FormatError> {
        Self::among(path, Format::INPUT, Direction::Read)
    }

    /// The format `path` is written in, among every output format ([`Format::OUTPUT`]).
    ///
    /// # Errors
    /// [`FormatError`] naming the path and listing [`Format::OUTPUT`] for any other extension.
    pub fn for_output(path: &Path) -> Result<Format, FormatError> {
        Self::among(path, Format::OUTPUT, Direction::Write)
    }

    /// The format of `path` when it must be one of `supported`.
    ///
    /// # Errors
    /// [`FormatError`] naming the path and listing `supported`.
    pub fn among(
        path: &Path,
        supported: &'static [Format],
        direction: Direction,
    ) -> Result<Format, FormatError> {
        match Self::of_extension(path) {
            Some(f) if supported.contains(&f) => Ok(f),
            _ => Err(FormatError {
                path: path.to_owned(),
                direction,
                supported,
            }),
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, ".{}", self.extension())
    }
}

/// Whether a file is read or written (for messages).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// An input.
    Read,
    /// An output.
    Write,
}

/// A file whose extension names no format that can be read (or written) there.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error(
    "{}: {}: the format is chosen by the extension, one of {}",
    path.display(),
    match Format::of_extension(path) {
        Some(f) => format!("{f} files cannot be {}", match direction {
            Direction::Read => "read here",
            Direction::Write => "written here",
        }),
        None => match path.extension() {
            Some(e) => format!("unknown extension .{}", e.to_string_lossy()),
            None => "no extension".to_owned(),
        },
    },
    list(supported)
)]
pub struct FormatError {
    /// The file.
    pub path: PathBuf,
    /// Whether it was to be read or written.
    pub direction: Direction,
    /// The formats that are supported there.
    pub supported: &'static [Format],
}

/// `.json, .npy or .csv`.
pub fn list(formats: &[Format]) -> String {
    let names: Vec<String> = formats.iter().map(Format::to_string).collect();
    match names.as_slice() {
        [] => String::new(),
        [one] => one.clone(),
        [rest @ .., last] => format!("{} or {last}", rest.join(", ")),
    }
}
