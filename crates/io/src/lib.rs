//! # splinessm-io
//!
//! The population file of splinessm: a JSON document `{"shapes": [SHAPE, ...]}` whose
//! shapes are all B-spline curves, all tensor-product B-spline surfaces, or all point sets,
//! of one spatial dimension; curves are all open (clamped) or all closed (periodic, with
//! `"closed": true`). Curves and surfaces may carry a reparameterization `R` of their
//! parameter domain (eq. 31-34 of Li & Qian); such a shape stands for `S(R(u))`.
//! The format, its rules and its error messages are documented in
//! `docs/population-format.md`.
//!
//! * [`read_population`] / [`parse_population`] read and check a file into a typed
//!   [`Population`]; every error names the shape (index and name) and the field:
//!   `shape 3 ("hand-04"): field "knots": knots decrease at index 4: 0.5 is followed by 0.25`.
//! * [`write_population`] / [`write_population_to`] write one that reads back equal.
//! * [`read_points`] / [`read_input`] / [`read_input_with`] read by extension
//!   ([`Format`]): a population file, a numpy `.npy` array ([`read_npy_points`]), or a
//!   table of points, `.csv` or `.txt`, one row per landmark, per shape or one column per
//!   shape ([`parse_table`], [`Layout`]); any other extension is refused with the list.
//! * [`write_population_as`] / [`save_population`] write by extension: the population
//!   file, `.npy`, `.csv`, and the 3-D formats `.vtk`, `.vtp` and `.ply` ([`write_mesh`]).
//! * [`NpzReader`] / [`NpzWriter`] read and write a large population of curves or surfaces
//!   on one basis as a numpy `.npz` archive, streamed in chunks ([`read_npz_population`]
//!   reads it whole).
//!
//! Knots given on a range other than `[0, 1]` are mapped affinely onto `[0, 1]` when read
//! ([`unit_knots`]): the geometry is unchanged, only the parameter is rescaled, and a file
//! written back has `[0, 1]` knots.
//!
//! ```
//! use splinessm_io::{parse_population, write_population, Population};
//! let text = r#"{"shapes": [
//!   {"type": "points", "name": "a", "points": [[0, 0], [1, 0], [1, 1]]},
//!   {"type": "points", "name": "b", "points": [[0, 0], [2, 0], [2, 2]]}
//! ]}"#;
//! let population = parse_population(text).unwrap();
//! assert!(matches!(&population, Population::Points(p) if p.len() == 2));
//! let again = parse_population(&write_population(&population).unwrap()).unwrap();
//! assert_eq!(again, population);
//! ```

#![warn(missing_docs)]

mod closed;
mod csv;
mod duplicates;
mod error;
mod format;
mod json;
mod locate;
mod mesh;
mod npy;
mod npz;
mod parallel;
mod points;
mod population;
mod read;
mod save;
mod write;

/// The largest magnitude a coordinate (a point, a control point) may have. Beyond it the
/// squares and products that every covariance sums overflow `f64` (about 1.8e308) long
/// before a result is printed; no physical unit needs more. Knots and reparameterization
/// coefficients are mapped onto `[0, 1]` and are not bound by it.
pub const MAX_COORDINATE: f64 = 1e100;

pub use closed::ClosedShape;
pub use csv::{
    coordinate_name, parse_csv_points, parse_table, parse_table_noted, read_csv_points, read_table,
    CsvError, Layout, Order, Separator, INDEX_COLUMNS, SHAPE_COLUMNS,
};
pub use error::{PopulationError, ShapeId, ShapeKind, ShapeProblem};
pub use format::{list as list_formats, Direction, Format, FormatError};
pub use mesh::{write_mesh, MeshOptions};
pub use npy::{parse_npy_points, read_npy_points, NpyError};
pub use npz::{
    npz_chunk_shapes, read_npz_population, write_npz, NpzBasis, NpzError, NpzLayout, NpzReader,
    NpzWriter, NPZ_CHUNK_BYTES,
};
pub use points::{
    read_input, read_input_noted, read_input_with, read_points, PointsError, ReadOptions,
};
pub use population::{unit_knots, CurveShape, PointShape, Population, SurfaceShape};
pub use read::{parse_population, population_from_json, read_population};
pub use save::{save_population, write_atomic, write_population_as};
pub use write::{write_population, write_population_to};

#[cfg(test)]
mod tests;
