//! A population in and out of files, sampled at parameters, and brought to the layer that
//! computes on it.

use std::path::Path;

use rayon::prelude::*;
use splinessm_covariance::{ClosedPopulation, CurvePopulation, PointPopulation, SurfacePopulation};
use splinessm_geometry::limits::{samples_fit, MAX_COORDINATES};
pub use splinessm_io::{
    ClosedShape, CurveShape, Direction, Format, FormatError, Layout, MeshOptions, Order,
    PointShape, Population, ReadOptions, ShapeId, ShapeKind, SurfaceShape,
};

use crate::error::{Error, Result};

/// Reads a population from `path`, in the format of its extension: a population file of
/// curves, surfaces or points (`.json`), or point data as a numpy array (`.npy`,
/// `(nS, nP, d)` or `(nS, nu, nv, d)`) or a table of landmarks (`.csv`, or `.txt` with
/// fields separated by white space: rows `shape,x,y[,z]`, columns by the header's names).
/// Any other extension is refused with the list of these. Every population returned is
/// valid (at least one shape, one kind, one dimension, finite numbers). Tables of one row
/// or one column per shape are read by [`read_with`].
///
/// # Errors
/// [`Error::File`] naming the file, with the shape and field at fault inside; the list of
/// formats for an extension that names none.
///
/// ```
/// # let dir = tempfile::tempdir().unwrap();
/// # let path = dir.path().join("pop.json");
/// let pop = splinessm::example("line-bump", None)?;
/// splinessm::write(&pop, &path)?;
/// let back = splinessm::read(&path)?;
/// assert_eq!(back.len(), 4);
/// assert_eq!(back.kind().as_str(), "curve");
/// # Ok::<(), splinessm::Error>(())
/// ```
pub fn read(path: impl AsRef<Path>) -> Result<Population> {
    read_with(path, &ReadOptions::default())
}

/// Reads a population from `path` as [`read`] does, a `.csv` or `.txt` table in the layout
/// of `options`: one row per landmark ([`Layout::Long`], the default), one row per shape
/// ([`Layout::Wide`]) or one column per shape ([`Layout::Columns`]), the coordinates of a
/// shape's points in blocks (`x1 .. xn, y1 .. yn`) or interleaved ([`Order`]).
///
/// ```
/// # let dir = tempfile::tempdir().unwrap();
/// use splinessm::{read_with, Layout, Order, ReadOptions};
/// // The hands' raw file: one column per shape, the x rows then the y rows.
/// let path = dir.path().join("shapes.txt");
/// std::fs::write(&path, "1 2 3\n4 5 6\n7 8 9\n10 11 12\n")?;
/// let layout = Layout::Columns { dim: 2, order: Order::Blocks };
/// let pop = read_with(&path, &ReadOptions { layout, ..Default::default() })?;
/// let splinessm::Population::Points(s) = &pop else { unreachable!() };
/// assert_eq!(s.len(), 3);
/// assert_eq!(s[0].points, vec![vec![1.0, 7.0], vec![4.0, 10.0]]);
/// # Ok::<(), splinessm::Error>(())
/// ```
///
/// # Errors
/// As [`read`]; a wide layout for a file that is not a table.
pub fn read_with(path: impl AsRef<Path>, options: &ReadOptions) -> Result<Population> {
    Ok(read_noted(path, options)?.0)
}

/// [`read_with`], with the notes the reader should see: the columns of a table that were
/// ignored (a long table reads its shape column, by default the one named `shape`,
/// `specimen`, `id`, `subject` or `name` or the one [`ReadOptions::shape_column`] names, the
/// coordinates, and a `landmark`, `point` or `index` column that orders each shape's
/// points).
///
/// ```
/// # let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("export.csv");
/// std::fs::write(&path, "specimen,landmark,x,y,sex\na,2,1,0,f\na,1,0,0,f\nb,1,0,1,m\nb,2,1,1,m\n")?;
/// let (pop, notes) = splinessm::read_noted(&path, &splinessm::ReadOptions::default())?;
/// assert_eq!(pop.len(), 2);
/// assert!(notes[0].contains("\"sex\" ignored"), "{notes:?}");
/// # Ok::<(), splinessm::Error>(())
/// ```
///
/// # Errors
/// As [`read_with`].
pub fn read_noted(
    path: impl AsRef<Path>,
    options: &ReadOptions,
) -> Result<(Population, Vec<String>)> {
    let path = path.as_ref();
    splinessm_io::read_input_noted(path, options).map_err(|e| Error::from(e).in_file(path))
}

/// Writes `population` to `path` in the format of its extension, atomically: a reader
/// never sees a partial file. An existing file is replaced.
///
/// | extension | what is written |
/// |---|---|
/// | `.json` | the population file |
/// | `.npy` | point data: a float64 array `(nS, nP, d)` or `(nS, nu, nv, d)` |
/// | `.csv` | point data: rows `shape,x,y[,z]` under that header |
/// | `.vtk`, `.vtp`, `.ply` | 3-D geometry: curves as polylines and surfaces as meshes, sampled as [`MeshOptions::default`] says; point sets as points that carry their `index` and `shape` |
///
/// Any other extension is refused with the list ([`Format::for_output`] tells before any
/// work).
///
/// ```
/// # let dir = tempfile::tempdir().unwrap();
/// let pop = splinessm::example("line-bump", None)?;
/// splinessm::write(&pop, dir.path().join("line-bump.vtp"))?;
/// let err = splinessm::write(&pop, dir.path().join("line-bump.xyz")).unwrap_err();
/// assert!(err.to_string().ends_with("one of .json, .npy, .csv, .vtk, .vtp, .ply or .npz"), "{err}");
/// # Ok::<(), splinessm::Error>(())
/// ```
///
/// # Errors
/// [`Error::File`] naming the file, with [`Error::Population`] inside: the extension names
/// no output format, the population is not valid or cannot be written in that format, or
/// writing fails.
pub fn write(population: &Population, path: impl AsRef<Path>) -> Result<()> {
    let path = path.as_ref();
    splinessm_io::save_population(population, path).map_err(|e| Error::from(e).in_file(path))
}

/// Writes `population` to `out` in `format` (see [`write`]); the 3-D formats sample
/// curves and surfaces as `mesh` says.
///
/// # Errors
/// [`Error::Population`]: the population is not valid or cannot be written in that format,
/// or writing fails.
pub fn write_to(
    population: &Population,
    out: &mut dyn std::io::Write,
    format: Format,
    mesh: &MeshOptions,
) -> Result<()> {
    if format.is_mesh() {
        splinessm_io::write_mesh(out, population, format, mesh)?;
    } else {
        splinessm_io::write_population_as(out, population, format)?;
    }
    Ok(())
}

/// Where the `N` sample parameters lie in `[0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scheme {
    /// `u_j = j / (N - 1)`, `j = 0 .. N - 1`: both ends included; needs `N >= 2`.
    #[default]
    Uniform,
    /// `u_j = (j + 1/2) / N`: the mid-points of `N` equal cells (the landmarks of the
    /// mid-point rule, eq. 26 and 28).
    Midpoint,
}

impl Scheme {
    /// The `count` parameters of the scheme.
    ///
    /// # Errors
    /// [`Error::Invalid`] when `count` is too small for the scheme.
    ///
    /// ```
    /// use splinessm::Scheme;
    /// assert_eq!(Scheme::Uniform.parameters(3)?, vec![0.0, 0.5, 1.0]);
    /// assert_eq!(Scheme::Midpoint.parameters(2)?, vec![0.25, 0.75]);
    /// assert!(Scheme::Uniform.parameters(1).is_err());
    /// # Ok::<(), splinessm::Error>(())
    /// ```
    pub fn parameters(self, count: usize) -> Result<Vec<f64>> {
        match self {
            Scheme::Uniform if count < 2 => Err(Error::Invalid(format!(
                "the uniform scheme u_j = j / (N - 1) includes both ends and needs at least 2 \
                 points, got {count}"
            ))),
            Scheme::Uniform => {
                let last = (count - 1) as f64;
                Ok((0..count).map(|j| j as f64 / last).collect())
            }
            Scheme::Midpoint if count < 1 => Err(Error::Invalid(
                "the mid-point scheme needs at least 1 point, got 0".into(),
            )),
            Scheme::Midpoint => {
                let n = count as f64;
                Ok((0..count).map(|j| (j as f64 + 0.5) / n).collect())
            }
        }
    }

    /// The scheme's name (`uniform`, `midpoint`).
    pub fn name(self) -> &'static str {
        match self {
            Scheme::Uniform => "uniform",
            Scheme::Midpoint => "midpoint",
        }
    }
}

/// Refuses more than [`MAX_COORDINATES`] coordinates for `n` samples per curve (an
/// `n x n` grid per surface).
pub(crate) fn check_samples(n: usize, population: &Population) -> Result<()> {
    let grid = matches!(population, Population::Surfaces(_));
    match samples_fit(n, grid, population.len(), population.dim()) {
        true => Ok(()),
        false => Err(Error::Invalid(format!(
            "the samples would have more than {MAX_COORDINATES} coordinates in all ({} \
             shapes of dimension {}): choose fewer points",
            population.len(),
            population.dim()
        ))),
    }
}

/// The largest magnitude of a coordinate (control point or landmark) of `population`.
pub(crate) fn largest_coordinate(population: &Population) -> f64 {
    let top = |xs: &mut dyn Iterator<Item = f64>| xs.fold(0.0f64, |m, x| m.max(x.abs()));
    match population {
        Population::Curves(c) => top(&mut c
            .iter()
            .flat_map(|s| s.curve.control_flat().iter().copied())),
        Population::Closed(c) => top(&mut c
            .iter()
            .flat_map(|s| s.curve.control_flat().iter().copied())),
        Population::Surfaces(c) => top(&mut c
            .iter()
            .flat_map(|s| s.surface.control_flat().iter().copied())),
        Population::Points(p) => {
            top(&mut p.iter().flat_map(|s| s.points.iter().flatten().copied()))
        }
    }
}

/// The smallest largest coordinate that the covariance, the models, the quality measures and
/// the optimizer take: their numbers are in the units squared, and below `1e-140` those
/// (`1e-280` and less) near the bottom of float64's normal range (`2.2e-308`), where
/// precision is lost and the eigensolver fails.
pub const MIN_COORDINATE_SCALE: f64 = 1e-140;

/// Refuses a population whose coordinates are all below [`MIN_COORDINATE_SCALE`] in
/// magnitude (but not all zero), naming the figure and the factor that brings them into range.
///
/// # Errors
/// [`Error::Invalid`] with the reason.
pub(crate) fn check_range(population: &Population) -> Result<()> {
    let top = largest_coordinate(population);
    if top == 0.0 || top >= MIN_COORDINATE_SCALE {
        return Ok(());
    }
    let shown = splinessm_geometry::number::Shown;
    let factor = 10f64.powi(-(top.log10().floor() as i32));
    Err(Error::Invalid(format!(
        "the largest coordinate is {} in magnitude: covariances are in the units squared \
         (about {} here), below what float64 holds to full precision (from 2.2e-308 on; \
         coordinates down to {} are taken); multiply the coordinates by {}",
        shown(top),
        shown(top * top),
        shown(MIN_COORDINATE_SCALE),
        shown(factor)
    )))
}

/// The most bytes one number takes in a JSON or CSV output, with its separator
/// (`-1.2345678901234567e-100, `).
const BYTES_PER_NUMBER: u64 = 26;

/// The most numbers an output of [`splinessm_geometry::limits::MAX_OUTPUT_BYTES`] holds at
/// [`BYTES_PER_NUMBER`] each.
pub(crate) fn output_numbers_fit() -> usize {
    (splinessm_geometry::limits::MAX_OUTPUT_BYTES / BYTES_PER_NUMBER) as usize
}

/// Refuses an output of `numbers` numbers that could weigh more than
/// [`splinessm_geometry::limits::MAX_OUTPUT_BYTES`], before the work that would make it:
/// `what` names the output, `fix` says what to change.
///
/// # Errors
/// [`Error::Invalid`] with the figures.
pub(crate) fn check_output(numbers: usize, what: &str, fix: &str) -> Result<()> {
    if numbers <= output_numbers_fit() {
        return Ok(());
    }
    let gb = |bytes: f64| splinessm_geometry::number::significant(bytes / 1e9, 3);
    Err(Error::Invalid(format!(
        "{what} would hold {numbers} numbers, up to {} GB, more than the {} GB an output may \
         weigh: {fix}",
        gb(numbers as f64 * BYTES_PER_NUMBER as f64),
        gb(splinessm_geometry::limits::MAX_OUTPUT_BYTES as f64)
    )))
}

/// The points population of `population` sampled at the `count` parameters of `scheme`:
/// `count` points per curve, a `count x count` grid per surface, through each shape's
/// reparameterization (`S_i(R_i(u))`), with the names kept.
///
/// # Errors
/// [`Error::Population`] for a population that is not valid ([`Population::validate`]);
/// [`Error::Invalid`] for a points population, a `count` too small for the scheme, or more
/// than [`MAX_COORDINATES`] coordinates in all.
///
/// ```
/// use splinessm::{sample, Scheme};
/// let pop = splinessm::example("line-bump", None)?;
/// let points = sample(&pop, Scheme::Midpoint, 19)?;
/// assert_eq!(points.len(), 4);
/// assert_eq!(points.kind().as_str(), "points");
/// # Ok::<(), splinessm::Error>(())
/// ```
pub fn sample(population: &Population, scheme: Scheme, count: usize) -> Result<Population> {
    check(population)?;
    let n = count;
    let shapes = match population {
        Population::Curves(curves) => {
            check_samples(n, population)?;
            let parameters = scheme.parameters(n)?;
            curves
                .par_iter()
                .map(|c| PointShape {
                    name: c.name.clone(),
                    points: parameters.iter().map(|&u| c.point(u)).collect(),
                    grid: None,
                })
                .collect()
        }
        Population::Closed(curves) => {
            check_samples(n, population)?;
            // One period: the uniform scheme's u = 1 is u = 0 again, so it takes j / N.
            let parameters = match scheme {
                Scheme::Uniform => {
                    scheme.parameters(n)?;
                    (0..n).map(|j| j as f64 / n as f64).collect()
                }
                Scheme::Midpoint => scheme.parameters(n)?,
            };
            curves
                .par_iter()
                .map(|c| PointShape {
                    name: c.name.clone(),
                    points: parameters
                        .iter()
                        .map(|&u| c.point(u))
                        .collect::<Vec<Vec<f64>>>(),
                    grid: None,
                })
                .collect()
        }
        Population::Surfaces(surfaces) => {
            check_samples(n, population)?;
            let parameters = scheme.parameters(n)?;
            surfaces
                .par_iter()
                .map(|s| PointShape {
                    name: s.name.clone(),
                    points: parameters
                        .iter()
                        .flat_map(|&u| parameters.iter().map(move |&v| s.point(u, v)))
                        .collect(),
                    grid: Some((n, n)),
                })
                .collect()
        }
        Population::Points(_) => {
            return Err(Error::Invalid(
                "sampling needs curves or surfaces, but the population holds points".into(),
            ))
        }
    };
    Ok(Population::Points(shapes))
}

/// A population as the covariance layer takes it.
pub(crate) enum Shapes {
    /// Curves.
    Curves(CurvePopulation),
    /// Closed curves.
    Closed(ClosedPopulation),
    /// Surfaces.
    Surfaces(SurfacePopulation),
    /// Landmarks.
    Points(PointPopulation),
}

/// Checks a population as every computation on it does: as [`read`] checks a file's
/// ([`Population::validate`]), and that the point sets of a points population correspond
/// one to one: as many points in every set, and one grid layout (or none) for all, checked
/// for every shape.
///
/// # Errors
/// [`Error::Population`] naming the shape and field at fault; [`Error::Invalid`] naming the
/// two shapes for point sets of different sizes or layouts.
///
/// ```
/// use splinessm::{check_population, PointShape, Population};
/// let set = |name: &str, n: usize| PointShape {
///     name: Some(name.into()),
///     points: (0..n).map(|i| vec![i as f64, 0.0]).collect(),
///     grid: None,
/// };
/// let pop = Population::Points(vec![set("a", 3), set("b", 3), set("c", 4)]);
/// let err = check_population(&pop).unwrap_err().to_string();
/// assert!(err.contains("shape 2 (\"c\") has 4 points, but shape 0 (\"a\") has 3"), "{err}");
/// ```
pub fn check_population(pop: &Population) -> Result<()> {
    check(pop)
}

/// [`check_population`].
pub(crate) fn check(pop: &Population) -> Result<()> {
    pop.validate()?;
    if let Population::Points(p) = pop {
        let n = p[0].points.len();
        if let Some(i) = p.iter().position(|s| s.points.len() != n) {
            return Err(Error::Invalid(format!(
                "{} has {} points, but {} has {n}: the point sets of a population correspond \
                 one to one (landmark j of every shape is one point of the shape)",
                ShapeId::new(i, p[i].name.as_deref()),
                p[i].points.len(),
                ShapeId::new(0, p[0].name.as_deref()),
            )));
        }
        let grid = p[0].grid;
        if let Some(i) = p.iter().position(|s| s.grid != grid) {
            let layout = |g: Option<(usize, usize)>| match g {
                Some((nu, nv)) => format!("a {nu} x {nv} grid"),
                None => "a point list".to_string(),
            };
            return Err(Error::Invalid(format!(
                "{}: field \"grid\": {}, but {} is {}: the point sets of a population share one \
                 layout",
                ShapeId::new(i, p[i].name.as_deref()),
                layout(p[i].grid),
                ShapeId::new(0, p[0].name.as_deref()),
                layout(grid)
            )));
        }
    }
    Ok(())
}

/// Converts a population, checked first ([`check`]).
pub(crate) fn shapes(pop: &Population) -> Result<Shapes> {
    check(pop)?;
    Ok(match pop {
        Population::Curves(c) => Shapes::Curves(CurvePopulation::try_new(
            c.iter().map(|s| s.curve.clone()).collect(),
            c.iter().map(|s| s.reparam.clone()).collect(),
        )?),
        Population::Closed(c) => Shapes::Closed(ClosedPopulation::try_new(
            c.iter().map(|s| s.curve.clone()).collect(),
            c.iter().map(|s| s.reparam.clone()).collect(),
        )?),
        Population::Surfaces(s) => Shapes::Surfaces(SurfacePopulation::try_new(
            s.iter().map(|x| x.surface.clone()).collect(),
            s.iter().map(|x| x.reparam.clone()).collect(),
        )?),
        Population::Points(p) => {
            let dim = pop.dim();
            let grid = p[0].grid;
            Shapes::Points(PointPopulation::try_new(
                dim,
                p.iter().map(|s| s.points.concat()).collect(),
                grid,
            )?)
        }
    })
}

/// The names of a population's shapes.
pub fn names(population: &Population) -> Vec<Option<String>> {
    (0..population.len())
        .map(|i| population.name(i).map(str::to_owned))
        .collect()
}

/// One of the paper's example populations by name (`quarter-circles`, `line-bump`,
/// `plane-bump`), with `count` points per quarter circle where that applies.
///
/// # Errors
/// [`Error::Invalid`] for an unknown name or a bad count.
pub fn example(name: &str, count: Option<usize>) -> Result<Population> {
    crate::examples::example(name, count)
}
