//! Mergeable moments of a population (count, mean and scatter of the control points on one
//! basis): built shard by shard, merged, saved in a small binary file, and turned into the
//! same [`ShapeModel`] as the shapes themselves give (eigenvalues, mean, modes; no scores).
//! The mathematics is in [`splinessm_covariance::moments`]; the file format in
//! docs/moments-format.md.
//!
//! ```
//! use splinessm::{ModelOptions, Moments, ShapeModel};
//! let pop = splinessm::example("line-bump", Some(12))?;
//! let whole = ShapeModel::fit(&pop, &ModelOptions::default())?;
//! // Two shards, merged.
//! let splinessm::Population::Curves(curves) = &pop else { unreachable!() };
//! let a = splinessm::Population::Curves(curves[..5].to_vec());
//! let b = splinessm::Population::Curves(curves[5..].to_vec());
//! let mut moments = Moments::of(&a)?;
//! moments.merge(&Moments::of(&b)?)?;
//! let model = moments.model(&ModelOptions::default())?;
//! for (x, y) in whole.eigenvalues.iter().zip(&model.eigenvalues) {
//!     assert!((x - y).abs() <= 1e-12 * whole.eigenvalues[0]);
//! }
//! assert!(model.scores.is_empty()); // scores need the shapes
//! # Ok::<(), splinessm::Error>(())
//! ```

use std::path::Path;

use faer::Mat;
use splinessm_covariance::{Basis, Moments as Inner};
use splinessm_geometry::KnotVector;

use crate::covariance::{check_spline_options, formulation_name, method_name, Par};
use crate::error::{Error, Result};
use crate::model::{ModelOptions, Provenance, ShapeModel};
use crate::population::{shapes, Population, Shapes};

/// The first bytes of a moments file.
pub const MOMENTS_MAGIC: &[u8; 8] = b"SSMMOMTS";
/// The version of the moments file this library writes (and the only one it reads).
pub const MOMENTS_VERSION: u32 = 1;

/// Count, mean and scatter of the control points of a population of curves or surfaces on
/// one basis (eq. 9 on the coefficient road): enough for the spectrum and the model, and
/// mergeable without the shapes.
#[derive(Debug, Clone, PartialEq)]
pub struct Moments {
    inner: Inner,
}

impl Moments {
    /// The moments of a population of curves or surfaces (brought to their common basis),
    /// with all cores.
    ///
    /// # Errors
    /// [`Error::Invalid`] for points populations and reparameterized shapes (their
    /// covariance is not a function of the control points' moments); [`Error::Covariance`]
    /// for shapes without a common basis.
    pub fn of(population: &Population) -> Result<Self> {
        Self::of_with(population, Par::rayon(0))
    }

    /// As [`Moments::of`], with the given parallelism.
    ///
    /// # Errors
    /// As [`Moments::of`].
    pub fn of_with(population: &Population, par: Par) -> Result<Self> {
        let inner = match shapes(population)? {
            Shapes::Curves(p) => {
                refuse_reparam(p.is_reparameterized())?;
                Inner::of_curves(p.curves(), par)?
            }
            Shapes::Surfaces(p) => {
                refuse_reparam(p.is_reparameterized())?;
                Inner::of_surfaces(p.surfaces(), par)?
            }
            Shapes::Points(_) => {
                return Err(Error::Invalid(
                    "moments are taken of curves or surfaces on one basis, not of points".into(),
                ))
            }
            Shapes::Closed(_) => {
                return Err(Error::Invalid(
                    "moments are taken of open curves or surfaces on one basis, not of closed \
                     curves"
                        .into(),
                ))
            }
        };
        Ok(Self { inner })
    }

    /// The moments of the population file at `path`: a `.npz` archive is streamed chunk by
    /// chunk ([`splinessm_io::NpzReader`], memory bounded by a chunk of
    /// [`splinessm_io::NPZ_CHUNK_BYTES`], not by the number of shapes); any other format is
    /// read whole ([`crate::read`]).
    ///
    /// # Errors
    /// [`Error::File`] naming the file, the shape and the field; as [`Moments::of`].
    pub fn of_file(path: impl AsRef<Path>, par: Par) -> Result<Self> {
        let path = path.as_ref();
        if crate::Format::of_extension(path) != Some(crate::Format::Npz) {
            return Self::of_with(&crate::read(path)?, par);
        }
        Self::of_npz(path, par).map_err(|e| e.in_file(path))
    }

    /// The moments of a `.npz` population, streamed.
    fn of_npz(path: &Path, par: Par) -> Result<Self> {
        let mut reader = splinessm_io::NpzReader::open(path)?;
        let layout = reader.layout().clone();
        let basis = match &layout.basis {
            splinessm_io::NpzBasis::Curve(k) => Basis::Curve(k.clone()),
            splinessm_io::NpzBasis::Surface(u, v) => Basis::Surface(u.clone(), v.clone()),
        };
        let width = layout.width();
        let mut total: Option<Inner> = None;
        reader.for_each_chunk(splinessm_io::npz_chunk_shapes(width), |_, rows| {
            let rows: Vec<&[f64]> = rows.chunks_exact(width).collect();
            let m = Inner::of_rows(basis.clone(), layout.dim, &rows, par)?;
            match &mut total {
                None => total = Some(m),
                Some(t) => t.merge(&m)?,
            }
            Ok::<(), Error>(())
        })?;
        let inner = total.ok_or_else(|| Error::Invalid("the population has no shapes".into()))?;
        Ok(Self { inner })
    }

    /// Wraps moments of the layer below.
    pub fn from_inner(inner: Inner) -> Self {
        Self { inner }
    }

    /// The moments of the layer below ([`splinessm_covariance::Moments`]).
    pub fn inner(&self) -> &Inner {
        &self.inner
    }

    /// Number of shapes.
    pub fn count(&self) -> u64 {
        self.inner.count()
    }

    /// Merges `other` in (Chan et al.'s pairwise update).
    ///
    /// # Errors
    /// [`Error::Covariance`] when the two are not on one basis in one dimension.
    pub fn merge(&mut self, other: &Moments) -> Result<()> {
        Ok(self.inner.merge(&other.inner)?)
    }

    /// The shape model (eigenvalues, explained variance, mean, modes) by the covariance
    /// options of `options`, at most `options.max_modes` modes; equal to
    /// [`ShapeModel::fit`] of the shapes to rounding (modes up to sign), with no scores
    /// (they need a second pass over the shapes).
    ///
    /// # Errors
    /// [`Error::Invalid`] for alignment (Procrustes needs the shapes); [`Error::Covariance`]
    /// as [`ShapeModel::fit`].
    pub fn model(&self, options: &ModelOptions) -> Result<ShapeModel> {
        if options.align.is_some() {
            return Err(Error::Invalid(
                "a model from moments cannot be aligned: Procrustes alignment needs the shapes (align each shape first, then take the moments)".into(),
            ));
        }
        let cov = &options.covariance;
        check_spline_options(cov)?;
        if cov.resolved_method() == splinessm_covariance::Method::Midpoint {
            let n = cov
                .points
                .unwrap_or(splinessm_covariance::DEFAULT_MIDPOINT_POINTS);
            let grid = matches!(self.inner.basis(), Basis::Surface(..));
            if !splinessm_geometry::limits::samples_fit(n, grid, 1, self.inner.dim()) {
                return Err(Error::Invalid(format!(
                    "{n} points per direction: the mid-point rule would sample more than {} \
                     coordinates: choose fewer points",
                    splinessm_geometry::limits::MAX_COORDINATES
                )));
            }
        }
        let m = self.inner.model(cov, options.max_modes)?;
        let n_shapes = usize::try_from(self.count())
            .map_err(|_| Error::Invalid(format!("{} shapes do not fit in memory", self.count())))?;
        Ok(ShapeModel::from_parts(
            Provenance {
                formulation: formulation_name(cov.formulation).into(),
                method: method_name(Some(m.method)).into(),
                points: m.points,
                // The error-controlled rule (Gauss without a count) was built to this
                // tolerance on the scatter's spread; its estimate is not kept.
                quadrature_error_estimate: None,
                quadrature_tolerance: (m.points.is_none()
                    && m.method == splinessm_covariance::Method::Gauss)
                    .then_some(cov.tolerance),
                warnings: Vec::new(),
                n_shapes,
                aligned: false,
                align_iterations: None,
                scaled: false,
                closed_origin: None,
                free_start: false,
                splinessm_version: env!("CARGO_PKG_VERSION").into(),
            },
            m.eigenvalues,
            m.explained_variance,
            Vec::new(),
            m.geometry,
        ))
    }

    /// The moments file's bytes (docs/moments-format.md): little-endian, the magic
    /// [`MOMENTS_MAGIC`], the version, the basis, count, largest coordinate, mean and the
    /// lower triangle of the scatter.
    pub fn to_bytes(&self) -> Vec<u8> {
        let m = &self.inner;
        let width = m.mean().len();
        let mut out = Vec::with_capacity(64 + 8 * (width + width * (width + 1) / 2));
        out.extend_from_slice(MOMENTS_MAGIC);
        out.extend_from_slice(&MOMENTS_VERSION.to_le_bytes());
        let knots: Vec<&KnotVector> = match m.basis() {
            Basis::Curve(k) => vec![k],
            Basis::Surface(u, v) => vec![u, v],
        };
        out.extend_from_slice(&(knots.len() as u32).to_le_bytes());
        out.extend_from_slice(&(m.dim() as u32).to_le_bytes());
        out.extend_from_slice(&m.count().to_le_bytes());
        out.extend_from_slice(&m.max_abs().to_le_bytes());
        for k in knots {
            out.extend_from_slice(&(k.degree() as u32).to_le_bytes());
            out.extend_from_slice(&(k.knots().len() as u64).to_le_bytes());
            for x in k.knots() {
                out.extend_from_slice(&x.to_le_bytes());
            }
        }
        for x in m.mean() {
            out.extend_from_slice(&x.to_le_bytes());
        }
        let s = m.scatter();
        for i in 0..width {
            for j in 0..=i {
                out.extend_from_slice(&s[(i, j)].to_le_bytes());
            }
        }
        out
    }

    /// Moments from a moments file's bytes, every size checked against the length before
    /// anything is allocated.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the field that is wrong (magic, version, kind, knots,
    /// length).
    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
        let mut r = Reader { bytes, at: 0 };
        if r.take(8, "magic")? != MOMENTS_MAGIC {
            return Err(bad("not a moments file (the first bytes are not SSMMOMTS)"));
        }
        let version = r.u32("version")?;
        if version != MOMENTS_VERSION {
            return Err(bad(&format!(
                "version {version}, but this splinessm reads version {MOMENTS_VERSION}"
            )));
        }
        let directions = r.u32("directions")?;
        if !(1..=2).contains(&directions) {
            return Err(bad(&format!(
                "directions: {directions} (1 for curves, 2 for surfaces)"
            )));
        }
        let dim = r.u32("dim")? as usize;
        let count = r.u64("count")?;
        let max_abs = r.f64("max_abs")?;
        let mut knots = Vec::new();
        for d in 0..directions {
            let degree = r.u32("degree")? as usize;
            let n = r.u64("knot count")?;
            let n = usize::try_from(n)
                .ok()
                .filter(|&n| n <= r.left() / 8)
                .ok_or_else(|| {
                    bad(&format!(
                        "knots of direction {d}: {n} knots do not fit in the file"
                    ))
                })?;
            let values = (0..n).map(|_| r.f64("knots")).collect::<Result<Vec<_>>>()?;
            let k = KnotVector::try_new(degree, values)
                .map_err(|e| bad(&format!("knots of direction {d}: {e}")))?;
            knots.push(k);
        }
        let basis = if directions == 1 {
            Basis::Curve(knots.remove(0))
        } else {
            let u = knots.remove(0);
            Basis::Surface(u, knots.remove(0))
        };
        let width = basis
            .n_basis()
            .checked_mul(dim)
            .ok_or_else(|| bad("dim: the mean does not fit in memory"))?;
        let expected = width
            .checked_add(
                width
                    .checked_mul(width + 1)
                    .map(|x| x / 2)
                    .unwrap_or(usize::MAX),
            )
            .and_then(|n| n.checked_mul(8));
        if expected != Some(r.left()) {
            return Err(bad(&format!(
                "length: {} bytes follow the header, but a mean and scatter of {width} \
                 coordinates need {}",
                r.left(),
                expected.map_or("more than fits in memory".into(), |n| n.to_string())
            )));
        }
        let mean = (0..width)
            .map(|_| r.f64("mean"))
            .collect::<Result<Vec<_>>>()?;
        let mut scatter = Mat::zeros(width, width);
        for i in 0..width {
            for j in 0..=i {
                let x = r.f64("scatter")?;
                scatter[(i, j)] = x;
                scatter[(j, i)] = x;
            }
        }
        Ok(Self {
            inner: Inner::from_parts(basis, dim, count, mean, scatter, max_abs)?,
        })
    }

    /// Saves the moments file at `path`, atomically.
    ///
    /// # Errors
    /// [`Error::Io`] naming the file.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        crate::error::write_file(path.as_ref(), &self.to_bytes())
    }

    /// Loads a moments file.
    ///
    /// # Errors
    /// [`Error::Io`] when it cannot be read; [`Error::File`] naming the file and the field
    /// when it is not a valid moments file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| {
            Error::Io(std::io::Error::new(
                e.kind(),
                format!("cannot read {}: {e}", path.display()),
            ))
        })?;
        Self::from_bytes(&bytes).map_err(|e| e.in_file(path))
    }
}

fn refuse_reparam(reparameterized: bool) -> Result<()> {
    if reparameterized {
        return Err(Error::Invalid(
            "moments are taken of shapes without reparameterization (under one, the covariance is not a function of the control points): sample the shapes and model the points".into(),
        ));
    }
    Ok(())
}

fn bad(message: &str) -> Error {
    Error::Invalid(format!("moments file: {message}"))
}

/// A cursor over a moments file's bytes.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn left(&self) -> usize {
        self.bytes.len() - self.at
    }

    fn take(&mut self, n: usize, field: &str) -> Result<&'a [u8]> {
        if self.left() < n {
            return Err(bad(&format!(
                "{field}: the file ends after {} bytes",
                self.bytes.len()
            )));
        }
        let out = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(out)
    }

    fn u32(&mut self, field: &str) -> Result<u32> {
        let b = self.take(4, field)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn u64(&mut self, field: &str) -> Result<u64> {
        let b = self.take(8, field)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }

    fn f64(&mut self, field: &str) -> Result<f64> {
        Ok(f64::from_bits(self.u64(field)?))
    }
}
