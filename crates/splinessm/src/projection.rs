//! Using a shape model: the scores of new shapes and their residual distance to the model
//! ([`ShapeModel::project`]), shapes from scores ([`ShapeModel::reconstruct`]), and the
//! scores file (`.json`, `.npy`, `.csv`; docs/population-format.md).
//!
//! The projection is taken in the metric of the model's own covariance
//! ([`splinessm_covariance::projection`]): the exact integrated squared distance for
//! formulation I, the Jacobian-weighted one of the model's mean for formulation II, the
//! rule's for a model computed by quadrature, the discrete forms for landmarks. On the
//! model's span it is the exact inverse of the reconstruction, and the shapes the model was
//! built from get back their scores.

use std::io::Write;
use std::path::Path;

use npyz::WriterBuilder;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use splinessm_covariance::model::ModelGeometry;
use splinessm_covariance::projection::{
    curve_metric, point_metric, surface_metric, ModelMetric, Projected, Projector,
};
use splinessm_covariance::{Formulation, Method};
use splinessm_geometry::{
    common_basis_curves, common_basis_surfaces, compose_curve, compose_surface,
};

use crate::error::{Error, Result};
use crate::model::{merge, ShapeModel};
use crate::population::{check, Direction, Format, Population, ShapeId};

/// The scores of shapes on a model: `scores[i][m]` in standard deviations (eq. 9b: shape
/// `i` is `mean + sum_m scores[i][m] sqrt(lambda_m) phi_m` plus its residual), with each
/// shape's name and its residual distance to the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scores {
    /// The shapes' names (`null` for a shape without one).
    #[serde(default)]
    pub names: Vec<Option<String>>,
    /// `scores[i][m]`: shape `i` on mode `m`, in standard deviations.
    pub scores: Vec<Vec<f64>>,
    /// The distance of each shape from the model's span, `|x - mean - sum_m c_m phi_m|` in
    /// the model's metric (empty when not known, as for scores read from `.npy`).
    #[serde(default)]
    pub residuals: Vec<f64>,
}

impl ShapeModel {
    /// The formulation and method of the model, from its provenance.
    fn roads(&self) -> Result<(Formulation, Option<Method>)> {
        let p = &self.provenance;
        let formulation = match p.formulation.as_str() {
            "I" => Formulation::I,
            "II" => Formulation::II,
            f => {
                return Err(Error::ModelFile(format!(
                    "formulation: {f:?} is not I or II"
                )))
            }
        };
        let method = match p.method.as_str() {
            "analytic" => Some(Method::Analytic),
            "gauss" => Some(Method::Gauss),
            "midpoint" => Some(Method::Midpoint),
            "discrete" => None,
            m => return Err(Error::ModelFile(format!("method: {m:?} is not a method"))),
        };
        Ok((formulation, method))
    }

    /// The metric of the model's covariance on the basis of its mean.
    fn metric(&self) -> Result<ModelMetric> {
        let (formulation, method) = self.roads()?;
        let points = self.provenance.points;
        Ok(match (&self.geometry, method) {
            (ModelGeometry::Curves { mean, modes }, Some(m)) => {
                let spread = self.spread_curves(mean, modes)?;
                curve_metric(
                    mean,
                    formulation,
                    m,
                    points,
                    self.provenance.quadrature_tolerance,
                    &spread,
                )?
            }
            (ModelGeometry::Closed { mean, modes }, Some(m)) => {
                // On one period a closed curve is its open form, and a closed mode's open
                // form is the open form of the displacement: the closed model's metric is
                // the open one of the mean's open form.
                let open: Vec<_> = modes.iter().map(|c| c.to_open().clone()).collect();
                let spread = self.spread_curves(mean.to_open(), &open)?;
                curve_metric(
                    mean.to_open(),
                    formulation,
                    m,
                    points,
                    self.provenance.quadrature_tolerance,
                    &spread,
                )?
            }
            (ModelGeometry::Surfaces { mean, .. }, Some(m)) => {
                surface_metric(mean, formulation, m, points)?
            }
            (
                ModelGeometry::Points {
                    dim, grid, mean, ..
                },
                None,
            ) => point_metric(mean, *dim, *grid, formulation)?,
            _ => {
                return Err(Error::ModelFile(format!(
                    "method: {:?} is not a method of a model of {}s",
                    self.provenance.method,
                    self.kind_name()
                )))
            }
        })
    }

    /// The mean plus and minus one standard deviation of each mode: shapes whose
    /// covariance is the model's, on which an error-controlled rule is built again.
    fn spread_curves(
        &self,
        mean: &splinessm_geometry::BSplineCurve,
        modes: &[splinessm_geometry::BSplineCurve],
    ) -> Result<Vec<splinessm_geometry::BSplineCurve>> {
        let mut out = Vec::with_capacity(2 * modes.len());
        for (mode, lambda) in modes.iter().zip(&self.eigenvalues) {
            let sd = lambda.max(0.0).sqrt();
            for sign in [1.0, -1.0] {
                let control = mean
                    .control_flat()
                    .iter()
                    .zip(mode.control_flat())
                    .map(|(m, d)| m + sign * sd * d)
                    .collect();
                out.push(splinessm_geometry::BSplineCurve::from_flat(
                    mean.knots().clone(),
                    mean.dim(),
                    control,
                )?);
            }
        }
        Ok(out)
    }

    /// `curve`, `surface`, `closed curve` or `points`: the model's kind in messages.
    pub(crate) fn kind_name(&self) -> &'static str {
        match &self.geometry {
            ModelGeometry::Curves { .. } => "curve",
            ModelGeometry::Surfaces { .. } => "surface",
            ModelGeometry::Points { .. } => "points",
            ModelGeometry::Closed { .. } => "closed curve",
        }
    }

    /// The scores of the shapes of `population` on the model (in standard deviations, one
    /// row of [`ShapeModel::n_modes`] per shape) and each shape's residual distance to the
    /// model: `x = mean + sum_m b_m sqrt(lambda_m) phi_m + r`, with `b` minimizing `|r|` in
    /// the metric of the model's covariance (formulation I: the integrated squared distance;
    /// II: weighted by the Jacobian of the model's mean; the rule's for quadrature; the
    /// discrete forms for landmarks), and `residual = |r|`.
    ///
    /// A curve or surface is brought to one basis with the mean exactly (degree elevation,
    /// knot refinement); a shape on a finer basis than the model's gets a residual for what
    /// lies outside it. Landmarks must match the model's count and layout. The shapes are
    /// taken as they are: a model of aligned shapes measures shapes in its own frame.
    ///
    /// ```
    /// use splinessm::{ModelOptions, ShapeModel};
    /// let pop = splinessm::example("line-bump", None)?;
    /// let model = ShapeModel::fit(&pop, &ModelOptions::default())?;
    /// let projected = model.project(&pop)?;
    /// // The shapes of the model get their own scores back, with no residual.
    /// for (a, b) in projected.scores.iter().zip(&model.scores) {
    ///     assert!(a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9));
    /// }
    /// assert!(projected.residuals.iter().all(|r| *r < 1e-9));
    /// # Ok::<(), splinessm::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the shape (index and name) and the field for a shape of
    /// another kind, dimension, parameter domain or landmark layout than the model's, or a
    /// reparameterized shape; [`Error::Population`] for a population that is not valid.
    pub fn project(&self, population: &Population) -> Result<Scores> {
        check(population)?;
        let metric = self.metric()?;
        // A closed model is measured on the open forms of its mean and modes.
        let open_forms = match &self.geometry {
            ModelGeometry::Closed { mean, modes } => Some((
                mean.to_open().clone(),
                modes
                    .iter()
                    .map(|m| m.to_open().clone())
                    .collect::<Vec<_>>(),
            )),
            _ => None,
        };
        let (mean, modes) = match &open_forms {
            Some((mean, modes)) => (
                mean.control_flat(),
                modes.iter().map(|m| m.control_flat()).collect(),
            ),
            None => self.geometry.flats(),
        };
        let projector = Projector::new(&metric, mean, modes)?;
        let (formulation, method) = self.roads()?;
        let points = self.provenance.points;
        let model_dim = metric.dim();
        let wrong_kind = || {
            Error::Invalid(format!(
                "the model is of {}s, but the population holds {}s",
                self.kind_name(),
                population.kind().as_str()
            ))
        };
        let dim_of = |i: usize, name: Option<&str>, dim: usize, field: &str| -> Result<()> {
            if dim != model_dim {
                return Err(Error::Invalid(format!(
                    "{}: field \"{field}\": points of dimension {dim}, but the model's shapes \
                     have dimension {model_dim}",
                    ShapeId::new(i, name)
                )));
            }
            Ok(())
        };
        let composition = |i: usize, name: Option<&str>, e: splinessm_geometry::ComposeError| {
            Error::Invalid(format!(
                "{}: field \"reparameterization\": {e}",
                ShapeId::new(i, name)
            ))
        };
        let on_domain = |i: usize, name: Option<&str>, e: splinessm_geometry::GeometryError| {
            Error::Invalid(format!(
                "{}: field \"knots\": {e}: a shape is projected on the model's parameter domain",
                ShapeId::new(i, name)
            ))
        };
        // Each shape's result is kept in order before the errors are looked at, so that the
        // error reported is the first bad shape's (a parallel collect into a `Result` stops
        // at whichever fails first in time).
        let rows: Vec<Projected> = match (&self.geometry, population) {
            (ModelGeometry::Curves { mean, modes }, Population::Curves(curves)) => curves
                .par_iter()
                .enumerate()
                .map(|(i, s)| {
                    let name = s.name.as_deref();
                    dim_of(i, name, s.curve.dim(), "control_points")?;
                    // A reparameterized shape is the B-spline S_i(R_i(u)), composed exactly.
                    let curve = match &s.reparam {
                        None => s.curve.clone(),
                        Some(r) => {
                            compose_curve(&s.curve, r).map_err(|e| composition(i, name, e))?
                        }
                    };
                    let pair = common_basis_curves(&[mean.clone(), curve])
                        .map_err(|e| on_domain(i, name, e))?;
                    if pair[0].knots() == mean.knots() {
                        return Ok(projector.project(pair[1].control_flat()));
                    }
                    // A finer basis than the model's: the modes and the metric on it.
                    let fine = &pair[0];
                    let modes = modes
                        .iter()
                        .map(|m| Ok(common_basis_curves(&[fine.clone(), m.clone()])?.remove(1)))
                        .collect::<Result<Vec<_>>>()?;
                    let spread = self.spread_curves(fine, &modes)?;
                    let metric = curve_metric(
                        fine,
                        formulation,
                        method_or(method)?,
                        points,
                        self.provenance.quadrature_tolerance,
                        &spread,
                    )?;
                    let flats = modes.iter().map(|m| m.control_flat()).collect();
                    let p = Projector::new(&metric, fine.control_flat(), flats)?;
                    Ok(p.project(pair[1].control_flat()))
                })
                .collect::<Vec<Result<_>>>()
                .into_iter()
                .collect::<Result<_>>()?,
            (ModelGeometry::Surfaces { mean, modes }, Population::Surfaces(surfaces)) => surfaces
                .par_iter()
                .enumerate()
                .map(|(i, s)| {
                    let name = s.name.as_deref();
                    dim_of(i, name, s.surface.dim(), "control_points")?;
                    let surface = match &s.reparam {
                        None => s.surface.clone(),
                        Some(r) => {
                            compose_surface(&s.surface, r).map_err(|e| composition(i, name, e))?
                        }
                    };
                    let pair = common_basis_surfaces(&[mean.clone(), surface])
                        .map_err(|e| on_domain(i, name, e))?;
                    if pair[0].knots_u() == mean.knots_u() && pair[0].knots_v() == mean.knots_v() {
                        return Ok(projector.project(pair[1].control_flat()));
                    }
                    let fine = &pair[0];
                    let modes = modes
                        .iter()
                        .map(|m| Ok(common_basis_surfaces(&[fine.clone(), m.clone()])?.remove(1)))
                        .collect::<Result<Vec<_>>>()?;
                    let metric = surface_metric(fine, formulation, method_or(method)?, points)?;
                    let flats = modes.iter().map(|m| m.control_flat()).collect();
                    let p = Projector::new(&metric, fine.control_flat(), flats)?;
                    Ok(p.project(pair[1].control_flat()))
                })
                .collect::<Vec<Result<_>>>()
                .into_iter()
                .collect::<Result<_>>()?,
            (ModelGeometry::Closed { mean, modes }, Population::Closed(curves)) => curves
                .par_iter()
                .enumerate()
                .map(|(i, s)| {
                    let name = s.name.as_deref();
                    dim_of(i, name, s.curve.dim(), "control_points")?;
                    // Read from the model's origin (a model of reparameterized outlines).
                    let origin = self.provenance.closed_origin.unwrap_or(0.0);
                    let curve = crate::frame::closed_at(
                        &s.curve,
                        s.reparam.as_ref(),
                        origin,
                        mean.degree(),
                    )
                    .map_err(|e| Error::Invalid(format!("{}: {e}", ShapeId::new(i, name))))?;
                    let pair = splinessm_covariance::common_closed_basis(&[mean.clone(), curve])
                        .map_err(|e| Error::Invalid(format!("{}: {e}", ShapeId::new(i, name))))?;
                    if pair[0].knots() == mean.knots() {
                        return Ok(projector.project(pair[1].to_open().control_flat()));
                    }
                    // A finer periodic basis than the model's: the modes and metric on it.
                    let fine = &pair[0];
                    let modes = modes
                        .iter()
                        .map(|m| {
                            Ok(splinessm_covariance::common_closed_basis(&[
                                fine.clone(),
                                m.clone(),
                            ])?
                            .remove(1)
                            .to_open()
                            .clone())
                        })
                        .collect::<Result<Vec<_>>>()?;
                    let spread = self.spread_curves(fine.to_open(), &modes)?;
                    let metric = curve_metric(
                        fine.to_open(),
                        formulation,
                        method_or(method)?,
                        points,
                        self.provenance.quadrature_tolerance,
                        &spread,
                    )?;
                    let flats = modes.iter().map(|m| m.control_flat()).collect();
                    let p = Projector::new(&metric, fine.to_open().control_flat(), flats)?;
                    Ok(p.project(pair[1].to_open().control_flat()))
                })
                .collect::<Vec<Result<_>>>()
                .into_iter()
                .collect::<Result<_>>()?,
            (
                ModelGeometry::Points {
                    dim, grid, mean, ..
                },
                Population::Points(sets),
            ) => {
                let n = mean.len() / dim;
                sets.par_iter()
                    .enumerate()
                    .map(|(i, s)| {
                        let name = s.name.as_deref();
                        dim_of(i, name, s.dim(), "points")?;
                        if s.points.len() != n || s.grid != *grid {
                            let layout = |g: Option<(usize, usize)>| match g {
                                Some((nu, nv)) => format!(" (a {nu} x {nv} grid)"),
                                None => String::new(),
                            };
                            return Err(Error::Invalid(format!(
                                "{}: field \"points\": {} landmarks{}, but the model has {n}{}: \
                                 landmarks correspond one to one",
                                ShapeId::new(i, name),
                                s.points.len(),
                                layout(s.grid),
                                layout(*grid)
                            )));
                        }
                        Ok(projector.project(&s.points.concat()))
                    })
                    .collect::<Vec<Result<_>>>()
                    .into_iter()
                    .collect::<Result<_>>()?
            }
            _ => return Err(wrong_kind()),
        };
        let roots: Vec<f64> = self.eigenvalues[..self.n_modes()]
            .iter()
            .map(|l| l.sqrt())
            .collect();
        Ok(Scores {
            names: crate::population::names(population),
            scores: rows
                .iter()
                .map(|r| {
                    r.coefficients
                        .iter()
                        .zip(&roots)
                        .map(|(c, s)| c / s)
                        .collect()
                })
                .collect(),
            residuals: rows.iter().map(|r| r.residual).collect(),
        })
    }

    /// The shapes `mean + sum_m b_m sqrt(lambda_m) phi_m` of the rows `b` of `scores` (in
    /// standard deviations; a row shorter than [`ShapeModel::n_modes`] leaves the remaining
    /// modes at 0), named by `scores.names` where given: the inverse of
    /// [`ShapeModel::project`] on the model's span (eq. 9b).
    ///
    /// ```
    /// use splinessm::{ModelOptions, ShapeModel};
    /// let pop = splinessm::example("line-bump", None)?;
    /// let model = ShapeModel::fit(&pop, &ModelOptions::default())?;
    /// let scores = model.project(&pop)?;
    /// let again = model.reconstruct(&scores)?;
    /// assert_eq!(again.len(), 4);
    /// # Ok::<(), splinessm::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::Invalid`] for no rows, a row of more scores than the model has modes, a
    /// score that is not finite, or names that do not match the rows.
    pub fn reconstruct(&self, scores: &Scores) -> Result<Population> {
        let rows = &scores.scores;
        if rows.is_empty() {
            return Err(Error::Invalid(
                "no scores: a population needs at least one shape".into(),
            ));
        }
        if !scores.names.is_empty() && scores.names.len() != rows.len() {
            return Err(Error::Invalid(format!(
                "{} names for {} rows of scores",
                scores.names.len(),
                rows.len()
            )));
        }
        let modes = self.n_modes();
        for (i, row) in rows.iter().enumerate() {
            let id = ShapeId::new(i, scores.names.get(i).and_then(|n| n.as_deref()));
            if row.len() > modes {
                return Err(Error::Invalid(format!(
                    "{id}: {} scores, but the model has {modes} modes",
                    row.len()
                )));
            }
            if let Some(m) = row.iter().position(|x| !x.is_finite()) {
                return Err(Error::Invalid(format!(
                    "{id}: the score of mode {} is not a finite number ({})",
                    m + 1,
                    row[m]
                )));
            }
        }
        let parts = rows
            .iter()
            .enumerate()
            .map(|(i, b)| {
                let name = scores.names.get(i).cloned().flatten();
                self.shape_named(name, self.synthesize_flat(b))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(merge(parts))
    }
}

fn method_or(method: Option<Method>) -> Result<Method> {
    method.ok_or_else(|| Error::ModelFile("a model of curves or surfaces needs a method".into()))
}

impl Scores {
    /// Number of modes of the widest row.
    pub fn n_modes(&self) -> usize {
        self.scores.iter().map(Vec::len).max().unwrap_or(0)
    }

    /// Writes the scores in `format`: JSON `{"names", "scores", "residuals"}`, a float64
    /// `.npy` array `(nS, n_modes)` of the scores alone, or a `.csv` table with the header
    /// `shape,b1,...,bM,residual` (a shape without a name is written as its index).
    ///
    /// # Errors
    /// [`Error::Invalid`] for rows of different lengths (`.npy`, `.csv`) or a name that
    /// would not read back as itself (`.csv`); [`Error::Io`] when writing fails.
    pub fn write_to(&self, mut out: impl Write, format: Format) -> Result<()> {
        let m = self.n_modes();
        let square = self.scores.iter().all(|r| r.len() == m);
        match format {
            Format::Json => {
                serde_json::to_writer_pretty(&mut out, self)?;
                writeln!(out)?;
            }
            Format::Npy => {
                if !square {
                    return Err(Error::Invalid(
                        "rows of scores of different lengths cannot be written as .npy".into(),
                    ));
                }
                let mut npy = npyz::WriteOptions::<f64>::new()
                    .default_dtype()
                    .shape(&[self.scores.len() as u64, m as u64])
                    .writer(&mut out)
                    .begin_nd()?;
                npy.extend(self.scores.iter().flatten().copied())?;
                npy.finish()?;
            }
            Format::Csv => {
                if !square {
                    return Err(Error::Invalid(
                        "rows of scores of different lengths cannot be written as .csv".into(),
                    ));
                }
                let mut w = csv::Writer::from_writer(&mut out);
                let mut header = vec!["shape".to_string()];
                header.extend((1..=m).map(|k| format!("b{k}")));
                let residuals = self.residuals.len() == self.scores.len();
                if residuals {
                    header.push("residual".into());
                }
                w.write_record(&header).map_err(csv_io)?;
                for (i, row) in self.scores.iter().enumerate() {
                    let name = match self.names.get(i).cloned().flatten() {
                        Some(n) if n.trim() != n || n.is_empty() => {
                            return Err(Error::Invalid(format!(
                                "{}: a name with leading or trailing blanks does not read back \
                                 from .csv: use .json",
                                ShapeId::new(i, Some(&n))
                            )))
                        }
                        Some(n) => n,
                        None => i.to_string(),
                    };
                    let mut record = vec![name];
                    record.extend(row.iter().map(|x| format!("{x:?}")));
                    if residuals {
                        record.push(format!("{:?}", self.residuals[i]));
                    }
                    w.write_record(&record).map_err(csv_io)?;
                }
                w.flush()?;
            }
            other => {
                return Err(Error::Invalid(format!(
                    "scores are written as .json, .npy or .csv, not {other}"
                )))
            }
        }
        Ok(())
    }

    /// Writes the scores file at `path`, in the format of its extension, atomically.
    ///
    /// # Errors
    /// As [`Scores::write_to`], naming the file.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let mut bytes = Vec::new();
        let format = Format::among(path, Format::SCORES, Direction::Write)
            .map_err(|e| Error::Invalid(e.to_string()))?;
        self.write_to(&mut bytes, format)
            .map_err(|e| e.in_file(path))?;
        crate::error::write_file(path, &bytes)
    }

    /// Reads a scores file (`.json`, `.npy` or `.csv` by the extension): what
    /// [`Scores::save`] writes, or any float64/float32 `.npy` of shape `(nS, M)`, or a
    /// `.csv` table with the columns `b1..bM`, optionally `shape` and `residual`, in any
    /// order.
    ///
    /// # Errors
    /// [`Error::Io`] when it cannot be read; [`Error::File`] naming the file, the row and
    /// the column (or field) for content that is not a scores table.
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| {
            Error::Io(std::io::Error::new(
                e.kind(),
                format!("cannot read {}: {e}", path.display()),
            ))
        })?;
        let format = Format::among(path, Format::SCORES, Direction::Read)
            .map_err(|e| Error::Invalid(e.to_string()))?;
        Self::parse(&bytes, format).map_err(|e| e.in_file(path))
    }

    /// Parses a scores file's content in `format` (see [`Scores::load`]).
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the row and column or field at fault.
    pub fn parse(bytes: &[u8], format: Format) -> Result<Self> {
        let scores = match format {
            Format::Json => serde_json::from_slice::<Scores>(bytes)
                .map_err(|e| Error::Invalid(format!("not a scores file: {e}")))?,
            Format::Npy => parse_npy(bytes)?,
            Format::Csv => parse_csv(bytes)?,
            other => {
                return Err(Error::Invalid(format!(
                    "scores are read from .json, .npy or .csv, not {other}"
                )))
            }
        };
        scores.check()?;
        Ok(scores)
    }

    /// Refuses non-finite numbers and lists that do not match the rows.
    fn check(&self) -> Result<()> {
        let n = self.scores.len();
        if !self.names.is_empty() && self.names.len() != n {
            return Err(Error::Invalid(format!(
                "field \"names\": {} names for {n} rows of scores",
                self.names.len()
            )));
        }
        if !self.residuals.is_empty() && self.residuals.len() != n {
            return Err(Error::Invalid(format!(
                "field \"residuals\": {} residuals for {n} rows of scores",
                self.residuals.len()
            )));
        }
        for (i, row) in self.scores.iter().enumerate() {
            if let Some(m) = row.iter().position(|x| !x.is_finite()) {
                return Err(Error::Invalid(format!(
                    "row {i}: field \"scores\": the score of mode {} is not a finite number",
                    m + 1
                )));
            }
        }
        if let Some(i) = self
            .residuals
            .iter()
            .position(|r| !(r.is_finite() && *r >= 0.0))
        {
            return Err(Error::Invalid(format!(
                "row {i}: field \"residuals\": {} is not a distance",
                self.residuals[i]
            )));
        }
        Ok(())
    }
}

fn csv_io(e: csv::Error) -> Error {
    Error::Io(std::io::Error::other(e.to_string()))
}

/// A float `.npy` array `(nS, M)` (C or Fortran order) as scores.
fn parse_npy(bytes: &[u8]) -> Result<Scores> {
    use npyz::{DType, NpyFile, NpyHeader, TypeChar};
    let mut data = bytes;
    let header = NpyHeader::from_reader(&mut data)
        .map_err(|e| Error::Invalid(format!("not a .npy file: {e}")))?;
    let shape: Vec<usize> = header.shape().iter().map(|&n| n as usize).collect();
    let single = match header.dtype() {
        DType::Plain(t) if t.type_char() == TypeChar::Float && t.size_field() == 8 => false,
        DType::Plain(t) if t.type_char() == TypeChar::Float && t.size_field() == 4 => true,
        other => {
            return Err(Error::Invalid(format!(
                "the .npy holds {}, but scores are float64 (or float32)",
                other.descr()
            )))
        }
    };
    if shape.len() != 2 {
        return Err(Error::Invalid(format!(
            "the .npy array has shape {shape:?}, but scores are (shapes, modes)"
        )));
    }
    let item = if single { 4u128 } else { 8 };
    let expected = shape.iter().map(|&n| n as u128).product::<u128>() * item;
    if (data.len() as u128) < expected {
        return Err(Error::Invalid(format!(
            "the .npy array of shape {shape:?} needs {expected} bytes of data, the file has {}",
            data.len()
        )));
    }
    let strides: Vec<usize> = header.strides().iter().map(|&s| s as usize).collect();
    let file = NpyFile::with_header(header, data);
    let values: Vec<f64> = if single {
        let v: Vec<f32> = file
            .into_vec()
            .map_err(|e| Error::Invalid(format!("cannot decode the .npy data: {e}")))?;
        v.into_iter().map(f64::from).collect()
    } else {
        file.into_vec()
            .map_err(|e| Error::Invalid(format!("cannot decode the .npy data: {e}")))?
    };
    let scores = (0..shape[0])
        .map(|i| {
            (0..shape[1])
                .map(|m| values[i * strides[0] + m * strides[1]])
                .collect()
        })
        .collect();
    Ok(Scores {
        names: Vec::new(),
        scores,
        residuals: Vec::new(),
    })
}

/// A `.csv` table with columns `b1..bM`, optionally `shape` and `residual`.
fn parse_csv(bytes: &[u8]) -> Result<Scores> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(bytes);
    let header = reader
        .headers()
        .map_err(|e| Error::Invalid(format!("the .csv header: {e}")))?
        .clone();
    let (mut shape_col, mut residual_col) = (None, None);
    let mut modes: Vec<(usize, usize)> = Vec::new();
    for (c, name) in header.iter().enumerate() {
        let lower = name.to_ascii_lowercase();
        match lower.as_str() {
            "shape" if shape_col.is_none() => shape_col = Some(c),
            "residual" if residual_col.is_none() => residual_col = Some(c),
            b if b.starts_with('b')
                && b[1..].parse::<usize>().is_ok_and(|m| m >= 1)
                && !modes
                    .iter()
                    .any(|&(m, _)| Some(m + 1) == b[1..].parse().ok()) =>
            {
                modes.push((b[1..].parse::<usize>().unwrap_or(1) - 1, c));
            }
            _ => {
                return Err(Error::Invalid(format!(
                    "the .csv column {name:?} (column {}) is not one of shape, b1..bM, \
                     residual (each at most once)",
                    c + 1
                )))
            }
        }
    }
    modes.sort_unstable();
    if let Some((k, _)) = modes.iter().enumerate().find(|(k, (m, _))| k != m) {
        return Err(Error::Invalid(format!(
            "the .csv has no column b{}: the scores are b1..bM without a gap",
            k + 1
        )));
    }
    let mut out = Scores {
        names: Vec::new(),
        scores: Vec::new(),
        residuals: Vec::new(),
    };
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(|e| Error::Invalid(format!("the .csv row {}: {e}", i + 1)))?;
        let number = |c: usize, what: &str| -> Result<f64> {
            let text = record.get(c).unwrap_or("");
            text.parse::<f64>().map_err(|_| {
                Error::Invalid(format!(
                    "the .csv row {} column {what}: {text:?} is not a number",
                    i + 1
                ))
            })
        };
        out.scores.push(
            modes
                .iter()
                .map(|&(m, c)| number(c, &format!("b{}", m + 1)))
                .collect::<Result<_>>()?,
        );
        if let Some(c) = shape_col {
            out.names.push(Some(record.get(c).unwrap_or("").to_owned()));
        }
        if let Some(c) = residual_col {
            out.residuals.push(number(c, "residual")?);
        }
    }
    if out.scores.is_empty() {
        return Err(Error::Invalid("the .csv has no rows of scores".into()));
    }
    Ok(out)
}
