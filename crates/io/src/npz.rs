//! A population of curves or surfaces on one basis as a numpy `.npz` archive, for large
//! populations: no per-shape parsing, and [`NpzReader`] streams the control points in
//! chunks so that memory is bounded by a chunk, not by the number of shapes.
//!
//! | array | dtype | shape | what |
//! |---|---|---|---|
//! | `control_points` | float64 | `(nS, n, d)` (curves) or `(nS, nu, nv, d)` (surfaces, u-major) | the control points of every shape, C order |
//! | `knots` | float64 | `(n + p + 1,)` | curves: the one knot vector |
//! | `knots_u`, `knots_v` | float64 | `(nu + p + 1,)`, `(nv + q + 1,)` | surfaces: the knots in `u` and `v` |
//! | `degree` | any integer | `()` (curves, or both directions of a surface) or `(2,)` (surfaces: `p`, `q`) | the degree |
//! | `names` | unicode string (`<U`) | `(nS,)` | optional: the shapes' names |
//!
//! Knots on a range other than `[0, 1]` are mapped onto `[0, 1]` when read, as in the
//! population file. Errors name the array, and for a coordinate the shape (index and name)
//! and its control point: `shape 3 ("worm-4"): field "control_points": control point 7
//! coordinate 1 is not a finite number (NaN)`.
//!
//! ```python
//! np.savez("worms.npz", control_points=P, knots=t, degree=np.array(3), names=np.array(names))
//! ```

use std::fs::File;
use std::io::{BufReader, Read, Seek, Write};
use std::path::{Path, PathBuf};

use npyz::{DType, NpyFile, NpyHeader, Order, TypeChar};
use splinessm_geometry::{BSplineCurve, BSplineSurface, KnotVector};
use thiserror::Error;

use crate::error::{PopulationError, ShapeId};
use crate::population::{unit_knots, CurveShape, Population, SurfaceShape};

/// Bytes of control points a chunk of [`NpzReader::for_each_chunk`] holds at most (one
/// shape at least): 32 MiB.
pub const NPZ_CHUNK_BYTES: usize = 32 << 20;

/// Why a `.npz` file could not be read as a population.
#[derive(Debug, Error)]
pub enum NpzError {
    /// The file could not be opened or read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a zip archive, or a member cannot be read.
    #[error("not a valid .npz archive: {0}")]
    Archive(String),
    /// A required array is missing.
    #[error(
        "the archive has no array {0:?}: a population .npz holds control_points, degree and \
         knots (curves) or knots_u and knots_v (surfaces)"
    )]
    Missing(&'static str),
    /// An array of the wrong type or shape.
    #[error("array {array:?}: {problem}")]
    Array {
        /// The array.
        array: &'static str,
        /// What is wrong.
        problem: String,
    },
    /// A control point that is not finite or too large.
    #[error("{shape}: field \"control_points\": {problem}")]
    Shape {
        /// The shape.
        shape: ShapeId,
        /// What is wrong.
        problem: String,
    },
}

/// The common basis of the shapes of a `.npz` population.
#[derive(Debug, Clone, PartialEq)]
pub enum NpzBasis {
    /// Curves on one knot vector.
    Curve(KnotVector),
    /// Surfaces on the knots in `u` and in `v`.
    Surface(KnotVector, KnotVector),
}

impl NpzBasis {
    /// Control points per shape.
    pub fn n_control(&self) -> usize {
        match self {
            NpzBasis::Curve(k) => k.n_basis(),
            NpzBasis::Surface(u, v) => u.n_basis() * v.n_basis(),
        }
    }
}

/// What a `.npz` population holds, read from its small arrays and the header of
/// `control_points`.
#[derive(Debug, Clone, PartialEq)]
pub struct NpzLayout {
    /// The basis.
    pub basis: NpzBasis,
    /// Coordinates per control point.
    pub dim: usize,
    /// Number of shapes.
    pub n_shapes: usize,
}

impl NpzLayout {
    /// Control coordinates per shape (`n_control * dim`).
    pub fn width(&self) -> usize {
        self.basis.n_control() * self.dim
    }
}

/// A `.npz` population opened for streaming: the small arrays are read, the control
/// points are read chunk by chunk by [`NpzReader::for_each_chunk`].
pub struct NpzReader {
    path: PathBuf,
    archive: zip::ZipArchive<BufReader<File>>,
    layout: NpzLayout,
    names: Option<Vec<String>>,
    big_endian: bool,
}

fn archive_error(e: impl std::fmt::Display) -> NpzError {
    NpzError::Archive(e.to_string())
}

fn array(array: &'static str, problem: impl Into<String>) -> NpzError {
    NpzError::Array {
        array,
        problem: problem.into(),
    }
}

/// The member `name.npy` of the archive, if there is one.
fn member<'a>(
    archive: &'a mut zip::ZipArchive<BufReader<File>>,
    name: &'static str,
) -> Result<Option<zip::read::ZipFile<'a, BufReader<File>>>, NpzError> {
    match archive.by_name(&format!("{name}.npy")) {
        Ok(f) => Ok(Some(f)),
        Err(zip::result::ZipError::FileNotFound) => Ok(None),
        Err(e) => Err(archive_error(e)),
    }
}

/// A small float64 array (knots), whole.
fn floats(
    archive: &mut zip::ZipArchive<BufReader<File>>,
    name: &'static str,
) -> Result<Vec<f64>, NpzError> {
    let file = member(archive, name)?.ok_or(NpzError::Missing(name))?;
    let npy = NpyFile::new(file).map_err(|e| array(name, format!("not a .npy array: {e}")))?;
    if npy.shape().len() != 1 {
        return Err(array(
            name,
            format!("shape {:?}: knots are one-dimensional", npy.shape()),
        ));
    }
    match npy.dtype() {
        DType::Plain(t) if t.type_char() == TypeChar::Float && t.size_field() == 8 => {}
        other => {
            return Err(array(
                name,
                format!("dtype {}: knots are float64", other.descr()),
            ))
        }
    }
    npy.into_vec::<f64>()
        .map_err(|e| array(name, format!("cannot decode: {e}")))
}

/// The `degree` array: a 0-d integer (one degree) or two integers (surfaces).
fn degrees(archive: &mut zip::ZipArchive<BufReader<File>>) -> Result<Vec<usize>, NpzError> {
    let name = "degree";
    let file = member(archive, name)?.ok_or(NpzError::Missing(name))?;
    let npy = NpyFile::new(file).map_err(|e| array(name, format!("not a .npy array: {e}")))?;
    let count: u64 = npy.shape().iter().product();
    if npy.shape().len() > 1 || !(1..=2).contains(&count) {
        return Err(array(
            name,
            format!(
                "shape {:?}: the degree is one integer, or two for a surface",
                npy.shape()
            ),
        ));
    }
    let t = match npy.dtype() {
        DType::Plain(t) if matches!(t.type_char(), TypeChar::Int | TypeChar::Uint) => t,
        other => {
            return Err(array(
                name,
                format!("dtype {}: the degree is an integer", other.descr()),
            ))
        }
    };
    let decode = |e: std::io::Error| array(name, format!("cannot decode: {e}"));
    let values: Vec<i128> = match (t.type_char(), t.size_field()) {
        (TypeChar::Int, 1) => npy
            .into_vec::<i8>()
            .map_err(decode)?
            .into_iter()
            .map(i128::from)
            .collect(),
        (TypeChar::Int, 2) => npy
            .into_vec::<i16>()
            .map_err(decode)?
            .into_iter()
            .map(i128::from)
            .collect(),
        (TypeChar::Int, 4) => npy
            .into_vec::<i32>()
            .map_err(decode)?
            .into_iter()
            .map(i128::from)
            .collect(),
        (TypeChar::Int, 8) => npy
            .into_vec::<i64>()
            .map_err(decode)?
            .into_iter()
            .map(i128::from)
            .collect(),
        (TypeChar::Uint, 1) => npy
            .into_vec::<u8>()
            .map_err(decode)?
            .into_iter()
            .map(i128::from)
            .collect(),
        (TypeChar::Uint, 2) => npy
            .into_vec::<u16>()
            .map_err(decode)?
            .into_iter()
            .map(i128::from)
            .collect(),
        (TypeChar::Uint, 4) => npy
            .into_vec::<u32>()
            .map_err(decode)?
            .into_iter()
            .map(i128::from)
            .collect(),
        (TypeChar::Uint, 8) => npy
            .into_vec::<u64>()
            .map_err(decode)?
            .into_iter()
            .map(i128::from)
            .collect(),
        _ => return Err(array(name, format!("dtype {}: not an integer type", t))),
    };
    values
        .into_iter()
        .map(|d| {
            usize::try_from(d)
                .map_err(|_| array(name, format!("{d}: a degree is a nonnegative integer")))
        })
        .collect()
}

/// Knots of `name` for `degree`, checked and mapped onto `[0, 1]`.
fn knots_of(
    archive: &mut zip::ZipArchive<BufReader<File>>,
    name: &'static str,
    degree: usize,
) -> Result<KnotVector, NpzError> {
    let values = floats(archive, name)?;
    let k = KnotVector::try_new(degree, values).map_err(|e| array(name, e.to_string()))?;
    unit_knots(&k).map_err(|e| array(name, e.to_string()))
}

/// The optional `names` array.
fn names_of(
    archive: &mut zip::ZipArchive<BufReader<File>>,
    n_shapes: usize,
) -> Result<Option<Vec<String>>, NpzError> {
    let name = "names";
    let Some(file) = member(archive, name)? else {
        return Ok(None);
    };
    let npy = NpyFile::new(file).map_err(|e| array(name, format!("not a .npy array: {e}")))?;
    if npy.shape() != &[n_shapes as u64][..] {
        return Err(array(
            name,
            format!("shape {:?}: one name per shape ({n_shapes},)", npy.shape()),
        ));
    }
    match npy.dtype() {
        DType::Plain(t) if t.type_char() == TypeChar::UnicodeStr => {}
        other => {
            return Err(array(
                name,
                format!(
                    "dtype {}: names are a unicode string array (np.array(names), dtype '<U')",
                    other.descr()
                ),
            ))
        }
    }
    let values: Vec<Vec<char>> = npy
        .into_vec()
        .map_err(|e| array(name, format!("cannot decode: {e}")))?;
    Ok(Some(
        values
            .into_iter()
            .map(|c| c.into_iter().take_while(|&x| x != '\0').collect())
            .collect(),
    ))
}

impl NpzReader {
    /// Opens the `.npz` population at `path`: reads `degree`, the knots and `names`, and the
    /// header of `control_points` (see the module docs).
    ///
    /// # Errors
    /// [`NpzError`] naming the array that is missing or wrong.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, NpzError> {
        let path = path.as_ref().to_owned();
        let file = File::open(&path).map_err(|source| NpzError::Read {
            path: path.clone(),
            source,
        })?;
        let mut archive = zip::ZipArchive::new(BufReader::new(file)).map_err(archive_error)?;
        let degree = degrees(&mut archive)?;
        let (shape, big_endian) = {
            let file = member(&mut archive, "control_points")?
                .ok_or(NpzError::Missing("control_points"))?;
            let header = NpyHeader::from_reader(file)
                .map_err(|e| array("control_points", format!("not a .npy array: {e}")))?;
            let big = match header.dtype() {
                DType::Plain(t) if t.type_char() == TypeChar::Float && t.size_field() == 8 => {
                    t.endianness() == npyz::Endianness::Big
                }
                other => {
                    return Err(array(
                        "control_points",
                        format!(
                            "dtype {}: control points are float64 (arr.astype(np.float64))",
                            other.descr()
                        ),
                    ))
                }
            };
            if header.order() != Order::C {
                return Err(array(
                    "control_points",
                    "Fortran order: write the array in C order (np.ascontiguousarray)",
                ));
            }
            (header.shape().to_vec(), big)
        };
        let to_usize = |n: u64| {
            usize::try_from(n).map_err(|_| {
                array(
                    "control_points",
                    format!("shape {shape:?} does not fit in memory"),
                )
            })
        };
        let dims: Vec<usize> = shape
            .iter()
            .map(|&n| to_usize(n))
            .collect::<Result<_, _>>()?;
        if let Some(axis) = dims.iter().position(|&n| n == 0) {
            return Err(array(
                "control_points",
                format!("shape {shape:?}: axis {axis} is empty"),
            ));
        }
        let basis = match dims.len() {
            3 => {
                if degree.len() != 1 {
                    return Err(array("degree", "curves have one degree (a 0-d integer)"));
                }
                let k = knots_of(&mut archive, "knots", degree[0])?;
                if k.n_basis() != dims[1] {
                    return Err(array(
                        "knots",
                        format!(
                            "{} knots of degree {} make {} basis functions, but control_points \
                             has {} control points per curve (n + p + 1 knots for n control points)",
                            k.knots().len(),
                            k.degree(),
                            k.n_basis(),
                            dims[1]
                        ),
                    ));
                }
                NpzBasis::Curve(k)
            }
            4 => {
                let (p, q) = (degree[0], *degree.last().unwrap_or(&degree[0]));
                let ku = knots_of(&mut archive, "knots_u", p)?;
                let kv = knots_of(&mut archive, "knots_v", q)?;
                for (name, k, n) in [("knots_u", &ku, dims[1]), ("knots_v", &kv, dims[2])] {
                    if k.n_basis() != n {
                        return Err(array(
                            name,
                            format!(
                                "{} knots of degree {} make {} basis functions, but \
                                 control_points has {n} control points in that direction",
                                k.knots().len(),
                                k.degree(),
                                k.n_basis()
                            ),
                        ));
                    }
                }
                NpzBasis::Surface(ku, kv)
            }
            _ => {
                return Err(array(
                    "control_points",
                    format!(
                        "shape {shape:?}: control points are (shapes, n, dim) for curves or \
                         (shapes, nu, nv, dim) for surfaces"
                    ),
                ))
            }
        };
        let layout = NpzLayout {
            basis,
            dim: dims[dims.len() - 1],
            n_shapes: dims[0],
        };
        let names = names_of(&mut archive, layout.n_shapes)?;
        Ok(Self {
            path,
            archive,
            layout,
            names,
            big_endian,
        })
    }

    /// What the file holds.
    pub fn layout(&self) -> &NpzLayout {
        &self.layout
    }

    /// The shapes' names, if the file has them.
    pub fn names(&self) -> Option<&[String]> {
        self.names.as_deref()
    }

    /// Streams the control points: `f(first, rows)` for chunks of at most `max_shapes`
    /// shapes (at least 1), `rows` holding `rows.len() / width` shapes from shape `first`
    /// on, `width` control coordinates each (control point after control point, u-major
    /// for surfaces). Every coordinate is checked (finite, at most
    /// [`crate::MAX_COORDINATE`] in magnitude) before `f` sees it.
    ///
    /// # Errors
    /// [`NpzError`] (as `E`) for data that is short or not valid, and `f`'s errors.
    pub fn for_each_chunk<E: From<NpzError>>(
        &mut self,
        max_shapes: usize,
        mut f: impl FnMut(usize, &[f64]) -> Result<(), E>,
    ) -> Result<(), E> {
        let width = self.layout.width();
        let n_shapes = self.layout.n_shapes;
        let per = max_shapes.clamp(1, n_shapes.max(1));
        let names = self.names.clone();
        let big = self.big_endian;
        let path = self.path.clone();
        let mut file = member(&mut self.archive, "control_points")?
            .ok_or(NpzError::Missing("control_points"))?;
        NpyHeader::from_reader(&mut file)
            .map_err(|e| array("control_points", format!("not a .npy array: {e}")))?;
        let mut bytes = vec![0u8; per * width * 8];
        let mut values = vec![0.0f64; per * width];
        let mut first = 0;
        while first < n_shapes {
            let count = per.min(n_shapes - first);
            let b = &mut bytes[..count * width * 8];
            file.read_exact(b).map_err(|e| {
                array(
                    "control_points",
                    format!(
                        "the data ends before shape {} of {n_shapes} ({e}) in {}",
                        first + count,
                        path.display()
                    ),
                )
            })?;
            let v = &mut values[..count * width];
            for (x, c) in v.iter_mut().zip(b.chunks_exact(8)) {
                let a = [c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]];
                *x = if big {
                    f64::from_be_bytes(a)
                } else {
                    f64::from_le_bytes(a)
                };
            }
            if let Some(k) = v
                .iter()
                .position(|x| !x.is_finite() || x.abs() > crate::MAX_COORDINATE)
            {
                let shape = first + k / width;
                let within = k % width;
                let dim = self.layout.dim;
                let value = v[k];
                let what = if value.is_finite() {
                    format!(
                        "is {value:e}: coordinates must be at most {:e} in magnitude",
                        crate::MAX_COORDINATE
                    )
                } else {
                    format!("is not a finite number ({value})")
                };
                return Err(NpzError::Shape {
                    shape: ShapeId::new(
                        shape,
                        names
                            .as_ref()
                            .and_then(|n| n.get(shape))
                            .map(String::as_str),
                    ),
                    problem: format!(
                        "control point {} coordinate {} {what}",
                        within / dim,
                        within % dim
                    ),
                }
                .into());
            }
            f(first, v)?;
            first += count;
        }
        Ok(())
    }
}

/// Shapes per chunk of [`NPZ_CHUNK_BYTES`] for shapes of `width` coordinates (at least 1).
pub fn npz_chunk_shapes(width: usize) -> usize {
    (NPZ_CHUNK_BYTES / (8 * width.max(1))).max(1)
}

/// Reads the `.npz` population at `path` into memory (see the module docs): curves or
/// surfaces on the file's basis, named by `names` when it is there.
///
/// # Errors
/// [`NpzError`] naming the array, or the shape and field.
pub fn read_npz_population(path: impl AsRef<Path>) -> Result<Population, NpzError> {
    let mut reader = NpzReader::open(path)?;
    let layout = reader.layout().clone();
    let names = reader.names().map(<[String]>::to_vec);
    let width = layout.width();
    let name = |i: usize| names.as_ref().map(|n| n[i].clone());
    let shape_error = |i: usize, e: &dyn std::fmt::Display| NpzError::Shape {
        shape: ShapeId::new(i, names.as_ref().map(|n| n[i].as_str())),
        problem: e.to_string(),
    };
    let mut out = match layout.basis {
        NpzBasis::Curve(_) => Population::Curves(Vec::with_capacity(layout.n_shapes)),
        NpzBasis::Surface(..) => Population::Surfaces(Vec::with_capacity(layout.n_shapes)),
    };
    reader.for_each_chunk(npz_chunk_shapes(width), |first, rows| {
        for (k, row) in rows.chunks_exact(width).enumerate() {
            let i = first + k;
            match (&layout.basis, &mut out) {
                (NpzBasis::Curve(knots), Population::Curves(c)) => {
                    let curve = BSplineCurve::from_flat(knots.clone(), layout.dim, row.to_vec())
                        .map_err(|e| shape_error(i, &e))?;
                    c.push(CurveShape {
                        name: name(i),
                        curve,
                        reparam: None,
                    });
                }
                (NpzBasis::Surface(ku, kv), Population::Surfaces(s)) => {
                    let surface = BSplineSurface::from_flat(
                        ku.clone(),
                        kv.clone(),
                        layout.dim,
                        ku.n_basis(),
                        kv.n_basis(),
                        row.to_vec(),
                    )
                    .map_err(|e| shape_error(i, &e))?;
                    s.push(SurfaceShape {
                        name: name(i),
                        surface,
                        reparam: None,
                    });
                }
                _ => unreachable!("the population is of the basis' kind"),
            }
        }
        Ok::<(), NpzError>(())
    })?;
    Ok(out)
}

/// The header of a `.npy` array of `descr` and `shape` (format 1.0, or 2.0 for a long
/// header), padded to 64 bytes as numpy writes it.
fn npy_header(descr: &str, shape: &[usize]) -> Vec<u8> {
    let dims = match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {dims}, }}");
    let long = dict.len() + 12 > u16::MAX as usize;
    let prefix = if long { 12 } else { 10 };
    let pad = 64 - (prefix + dict.len() + 1) % 64;
    let text = format!("{dict}{}\n", " ".repeat(pad % 64));
    let mut out = b"\x93NUMPY".to_vec();
    if long {
        out.extend([2u8, 0]);
        out.extend((text.len() as u32).to_le_bytes());
    } else {
        out.extend([1u8, 0]);
        out.extend((text.len() as u16).to_le_bytes());
    }
    out.extend(text.as_bytes());
    out
}

/// Writes a population `.npz` (see the module docs) shape by shape: [`NpzWriter::new`] with
/// the layout, [`NpzWriter::push`] for each shape's control points, [`NpzWriter::finish`].
/// Memory is that of one shape; the members are stored (not compressed), as `np.savez`
/// writes them.
pub struct NpzWriter<W: Write + Seek> {
    zip: zip::ZipWriter<W>,
    layout: NpzLayout,
    written: usize,
}

fn write_error(e: impl std::fmt::Display) -> PopulationError {
    PopulationError::Write(std::io::Error::other(e.to_string()))
}

impl<W: Write + Seek> NpzWriter<W> {
    /// Starts the archive: `degree`, the knots, and the header of `control_points` for
    /// `layout.n_shapes` shapes; `names`, if given, has one name per shape.
    ///
    /// # Errors
    /// [`PopulationError::Write`] when writing fails or the names do not fit the layout.
    pub fn new(
        out: W,
        layout: NpzLayout,
        names: Option<Vec<String>>,
    ) -> Result<Self, PopulationError> {
        if names.as_ref().is_some_and(|n| n.len() != layout.n_shapes) {
            return Err(PopulationError::Format(format!(
                "{} names for {} shapes",
                names.as_ref().map_or(0, Vec::len),
                layout.n_shapes
            )));
        }
        let mut zip = zip::ZipWriter::new(out);
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Stored)
            .large_file(true);
        let small =
            |zip: &mut zip::ZipWriter<W>, name: &str, descr: &str, shape: &[usize], data: &[u8]| {
                zip.start_file(format!("{name}.npy"), options)
                    .map_err(write_error)?;
                zip.write_all(&npy_header(descr, shape))
                    .map_err(write_error)?;
                zip.write_all(data).map_err(write_error)
            };
        let floats = |x: &[f64]| x.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>();
        match &layout.basis {
            NpzBasis::Curve(k) => {
                small(
                    &mut zip,
                    "degree",
                    "<i8",
                    &[],
                    &(k.degree() as i64).to_le_bytes(),
                )?;
                small(
                    &mut zip,
                    "knots",
                    "<f8",
                    &[k.knots().len()],
                    &floats(k.knots()),
                )?;
            }
            NpzBasis::Surface(u, v) => {
                let d: Vec<u8> = [u.degree() as i64, v.degree() as i64]
                    .iter()
                    .flat_map(|d| d.to_le_bytes())
                    .collect();
                small(&mut zip, "degree", "<i8", &[2], &d)?;
                small(
                    &mut zip,
                    "knots_u",
                    "<f8",
                    &[u.knots().len()],
                    &floats(u.knots()),
                )?;
                small(
                    &mut zip,
                    "knots_v",
                    "<f8",
                    &[v.knots().len()],
                    &floats(v.knots()),
                )?;
            }
        }
        if let Some(names) = &names {
            let wide = names
                .iter()
                .map(|n| n.chars().count())
                .max()
                .unwrap_or(0)
                .max(1);
            let mut data = Vec::with_capacity(names.len() * wide * 4);
            for n in names {
                let chars: Vec<char> = n.chars().collect();
                for k in 0..wide {
                    let c = chars.get(k).map_or(0u32, |&c| c as u32);
                    data.extend(c.to_le_bytes());
                }
            }
            small(
                &mut zip,
                "names",
                &format!("<U{wide}"),
                &[names.len()],
                &data,
            )?;
        }
        let mut shape = vec![layout.n_shapes];
        match &layout.basis {
            NpzBasis::Curve(k) => shape.push(k.n_basis()),
            NpzBasis::Surface(u, v) => shape.extend([u.n_basis(), v.n_basis()]),
        }
        shape.push(layout.dim);
        zip.start_file("control_points.npy", options)
            .map_err(write_error)?;
        zip.write_all(&npy_header("<f8", &shape))
            .map_err(write_error)?;
        Ok(Self {
            zip,
            layout,
            written: 0,
        })
    }

    /// Writes the control points of the next shape (`width` numbers).
    ///
    /// # Errors
    /// [`PopulationError::Format`] for a row of the wrong length or one shape too many;
    /// [`PopulationError::Write`] when writing fails.
    pub fn push(&mut self, row: &[f64]) -> Result<(), PopulationError> {
        if row.len() != self.layout.width() || self.written == self.layout.n_shapes {
            return Err(PopulationError::Format(format!(
                "shape {} of {} with {} control coordinates, but the layout has {}",
                self.written,
                self.layout.n_shapes,
                row.len(),
                self.layout.width()
            )));
        }
        let bytes: Vec<u8> = row.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.zip.write_all(&bytes).map_err(write_error)?;
        self.written += 1;
        Ok(())
    }

    /// Closes the archive and gives back the writer.
    ///
    /// # Errors
    /// [`PopulationError::Format`] when fewer shapes were written than the layout has;
    /// [`PopulationError::Write`] when writing fails.
    pub fn finish(self) -> Result<W, PopulationError> {
        if self.written != self.layout.n_shapes {
            return Err(PopulationError::Format(format!(
                "{} shapes written of the {} of the layout",
                self.written, self.layout.n_shapes
            )));
        }
        self.zip.finish().map_err(write_error)
    }
}

/// Writes a population of curves or surfaces as a `.npz` into `out`: brought to their
/// common basis first (exact), with their names when every shape has one.
///
/// # Errors
/// [`PopulationError::Format`] for points, reparameterized shapes or shapes without a
/// common basis; [`PopulationError::Write`] when writing fails.
pub fn write_npz<W: Write + Seek>(out: W, population: &Population) -> Result<W, PopulationError> {
    let refuse = |what: &str| {
        Err(PopulationError::Format(format!(
            "{what} cannot be written as .npz, which holds B-spline curves or surfaces on one \
             basis without reparameterization (use .json)"
        )))
    };
    let names: Option<Vec<String>> = (0..population.len())
        .map(|i| population.name(i).map(str::to_owned))
        .collect();
    match population {
        Population::Points(_) => refuse("point sets (use .npy for point data)"),
        Population::Closed(_) => refuse("closed curves (periodic bases)"),
        Population::Curves(c) => {
            if c.iter().any(|s| s.reparam.is_some()) {
                return refuse("reparameterized curves");
            }
            let curves: Vec<BSplineCurve> = c.iter().map(|s| s.curve.clone()).collect();
            let common = splinessm_geometry::common_basis_curves(&curves)
                .map_err(|e| PopulationError::Format(format!("no common basis: {e}")))?;
            let layout = NpzLayout {
                basis: NpzBasis::Curve(common[0].knots().clone()),
                dim: common[0].dim(),
                n_shapes: common.len(),
            };
            let mut w = NpzWriter::new(out, layout, names)?;
            for s in &common {
                w.push(s.control_flat())?;
            }
            w.finish()
        }
        Population::Surfaces(s) => {
            if s.iter().any(|s| s.reparam.is_some()) {
                return refuse("reparameterized surfaces");
            }
            let surfaces: Vec<BSplineSurface> = s.iter().map(|s| s.surface.clone()).collect();
            let common = splinessm_geometry::common_basis_surfaces(&surfaces)
                .map_err(|e| PopulationError::Format(format!("no common basis: {e}")))?;
            let layout = NpzLayout {
                basis: NpzBasis::Surface(common[0].knots_u().clone(), common[0].knots_v().clone()),
                dim: common[0].dim(),
                n_shapes: common.len(),
            };
            let mut w = NpzWriter::new(out, layout, names)?;
            for s in &common {
                w.push(s.control_flat())?;
            }
            w.finish()
        }
    }
}
