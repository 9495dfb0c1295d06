//! Point data from a numpy `.npy` array (read with the `npyz` crate):
//!
//! | shape | what |
//! |---|---|
//! | `(nS, nP, d)` | `nS` shapes of `nP` ordered points (landmarks along a curve) in `d` dimensions |
//! | `(nS, nu, nv, d)` | `nS` grids of `nu x nv` points (samples of surfaces), u-major |
//!
//! Element type `float64` or `float32` (`<f8`, `>f8`, `<f4`, `>f4`), C or Fortran order.
//! The shapes have no names in the file; errors name them by index, from 0, and the point
//! by its index (or grid position) and coordinate:
//! `shape 3: point 17 coordinate 1 is not a finite number (NaN)`.
//!
//! ```python
//! np.save("hands.npy", landmarks.astype(np.float64))   # landmarks.shape == (40, 56, 2)
//! ```

use std::path::{Path, PathBuf};

use npyz::{DType, NpyFile, NpyHeader, TypeChar};
use thiserror::Error;

use crate::population::{PointShape, Population};

/// Why a `.npy` file could not be read as point data.
#[derive(Debug, Error)]
pub enum NpyError {
    /// The file could not be opened or read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// The file does not start with a valid `.npy` header.
    #[error("not a valid .npy file: {0}")]
    Header(String),
    /// The element type is not a float of 4 or 8 bytes.
    #[error(
        "the array holds {found} numbers, not floats: point data must be float64 or float32 \
         (write it with arr.astype(np.float64))"
    )]
    DType {
        /// The dtype as numpy writes it, e.g. `'<i8'`.
        found: String,
    },
    /// The array is not of rank 3 or 4.
    #[error(
        "the array has shape {shape:?}: point data must be (shapes, points, dimension) or \
         (shapes, nu, nv, dimension)"
    )]
    Shape {
        /// The shape found.
        shape: Vec<u64>,
    },
    /// A zero-length axis.
    #[error("the array has shape {shape:?}: axis {axis} ({what}) is empty")]
    EmptyAxis {
        /// The shape found.
        shape: Vec<u64>,
        /// The empty axis, from 0.
        axis: usize,
        /// What the axis holds, e.g. `points`.
        what: &'static str,
    },
    /// The data part is shorter than the header says.
    #[error("the array of shape {shape:?} needs {expected} bytes of data, the file has {found}")]
    Truncated {
        /// The shape from the header.
        shape: Vec<u64>,
        /// Bytes the header asks for.
        expected: u128,
        /// Bytes there are.
        found: usize,
    },
    /// The data could not be decoded.
    #[error("cannot decode the data: {0}")]
    Data(String),
    /// A coordinate that is NaN or infinite.
    #[error(
        "shape {shape}: point {point} coordinate {coordinate} is not a finite number ({shown_value})"
    , shown_value = splinessm_geometry::number::Shown(*value))]
    NotFinite {
        /// The shape, from 0.
        shape: usize,
        /// The point: `17`, or `(2, 5)` in a grid.
        point: String,
        /// The coordinate, from 0.
        coordinate: usize,
        /// The value.
        value: f64,
    },
    /// A coordinate larger in magnitude than [`crate::MAX_COORDINATE`].
    #[error(
        "shape {shape}: point {point} coordinate {coordinate} is {shown_value}: coordinates must be at most {:e} in magnitude",
        crate::MAX_COORDINATE
    , shown_value = splinessm_geometry::number::Shown(*value))]
    TooLarge {
        /// The shape, from 0.
        shape: usize,
        /// The point: `17`, or `(2, 5)` in a grid.
        point: String,
        /// The coordinate, from 0.
        coordinate: usize,
        /// The value.
        value: f64,
    },
}

/// Reads the `.npy` file at `path` as a points population (see the module docs).
///
/// # Errors
/// [`NpyError::Read`] when the file cannot be read, and every error of [`parse_npy_points`].
pub fn read_npy_points(path: impl AsRef<Path>) -> Result<Population, NpyError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| NpyError::Read {
        path: path.to_owned(),
        source,
    })?;
    parse_npy_points(&bytes)
}

/// Reads the bytes of a `.npy` file as a points population (see the module docs).
///
/// ```
/// // A (2, 3, 2) float64 array in C order, as numpy writes it.
/// let header = "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3, 2), }";
/// let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
/// let pad = 64 - (10 + header.len() + 1) % 64;
/// let text = format!("{header}{}\n", " ".repeat(pad));
/// bytes.extend((text.len() as u16).to_le_bytes());
/// bytes.extend(text.as_bytes());
/// for x in 0..12 {
///     bytes.extend((x as f64).to_le_bytes());
/// }
/// let population = splinessm_io::parse_npy_points(&bytes).unwrap();
/// let splinessm_io::Population::Points(shapes) = population else { unreachable!() };
/// assert_eq!(shapes[1].points, vec![vec![6.0, 7.0], vec![8.0, 9.0], vec![10.0, 11.0]]);
/// ```
///
/// # Errors
/// [`NpyError`]: a bad header, an element type other than float32/float64, a shape of
/// another rank or with an empty axis, truncated data, or a NaN or infinite coordinate.
pub fn parse_npy_points(bytes: &[u8]) -> Result<Population, NpyError> {
    let mut data = bytes;
    let header = NpyHeader::from_reader(&mut data).map_err(|e| NpyError::Header(e.to_string()))?;
    let shape = header.shape().to_vec();
    let single = match header.dtype() {
        DType::Plain(t) if t.type_char() == TypeChar::Float && t.size_field() == 8 => false,
        DType::Plain(t) if t.type_char() == TypeChar::Float && t.size_field() == 4 => true,
        other => {
            return Err(NpyError::DType {
                found: other.descr(),
            })
        }
    };
    let whats: &[&'static str] = match shape.len() {
        3 => &["shapes", "points", "dimension"],
        4 => &["shapes", "nu", "nv", "dimension"],
        _ => return Err(NpyError::Shape { shape }),
    };
    if let Some(axis) = shape.iter().position(|&n| n == 0) {
        let what = whats[axis];
        return Err(NpyError::EmptyAxis { shape, axis, what });
    }
    let item = if single { 4u128 } else { 8 };
    let expected = shape.iter().map(|&n| n as u128).product::<u128>() * item;
    if (data.len() as u128) < expected {
        let found = data.len();
        return Err(NpyError::Truncated {
            shape,
            expected,
            found,
        });
    }
    let strides: Vec<usize> = header.strides().iter().map(|&s| s as usize).collect();
    let file = NpyFile::with_header(header, data);
    let values: Vec<f64> = if single {
        let v: Vec<f32> = file.into_vec().map_err(|e| NpyError::Data(e.to_string()))?;
        v.into_iter().map(f64::from).collect()
    } else {
        file.into_vec().map_err(|e| NpyError::Data(e.to_string()))?
    };
    let dims: Vec<usize> = shape.iter().map(|&n| n as usize).collect();
    let (n_shapes, dim) = (dims[0], dims[dims.len() - 1]);
    let grid = (dims.len() == 4).then(|| (dims[1], dims[2]));
    let n_points = grid.map_or(dims[1], |(nu, nv)| nu * nv);
    let mut shapes = Vec::with_capacity(n_shapes);
    for s in 0..n_shapes {
        let mut points = Vec::with_capacity(n_points);
        for k in 0..n_points {
            // The point's position along the middle axes (k, or (i, j) of a grid).
            let offset = match grid {
                None => s * strides[0] + k * strides[1],
                Some((_, nv)) => s * strides[0] + (k / nv) * strides[1] + (k % nv) * strides[2],
            };
            let point: Vec<f64> = (0..dim)
                .map(|c| values[offset + c * strides[dims.len() - 1]])
                .collect();
            let bad = |x: &f64| !x.is_finite() || x.abs() > crate::MAX_COORDINATE;
            if let Some(coordinate) = point.iter().position(bad) {
                let point_name = match grid {
                    None => k.to_string(),
                    Some((_, nv)) => format!("({}, {})", k / nv, k % nv),
                };
                let (shape, value) = (s, point[coordinate]);
                return Err(if value.is_finite() {
                    NpyError::TooLarge {
                        shape,
                        point: point_name,
                        coordinate,
                        value,
                    }
                } else {
                    NpyError::NotFinite {
                        shape,
                        point: point_name,
                        coordinate,
                        value,
                    }
                });
            }
            points.push(point);
        }
        shapes.push(PointShape {
            name: None,
            points,
            grid,
        });
    }
    Ok(Population::Points(shapes))
}
