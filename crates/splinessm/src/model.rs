//! The statistical shape model of a population (eq. 6 and 9), as an object that is fitted,
//! used, saved and loaded back.
//!
//! The model file is JSON: how the model was computed (`formulation`, `method`, `points`,
//! `n_shapes`, `aligned`, `align_iterations`, `splinessm_version`), the `eigenvalues` and
//! `explained_variance`, the `mean` and every mode (`modes`) in the population file's shape
//! format (a mode's control points are displacements), and the `scores` of the population's
//! shapes in standard deviations (empty for a model built from moments, [`crate::Moments`]). A shape of the model is
//! `mean + sum_m b_m sqrt(eigenvalues[m]) modes[m]` (control points); see
//! docs/population-format.md. [`ShapeModel::load`] reads back exactly what
//! [`ShapeModel::save`] wrote, bit for bit.

use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::Value;
use splinessm_covariance::closed_model;
pub use splinessm_covariance::model::ModelOptions;
use splinessm_covariance::model::{curve_model, point_model, surface_model, ModelGeometry};
use splinessm_geometry::number::Shown;
use splinessm_geometry::{BSplineCurve, BSplineSurface, ClosedCurve};

use crate::covariance::{check_options, formulation_name, method_name};
use crate::error::{Error, Result};
use crate::population::{
    shapes, ClosedShape, CurveShape, PointShape, Population, Shapes, SurfaceShape,
};

/// What the synthesis rule of a model file says, in words.
const SYNTHESIS: &str = "shape = mean + sum_m b_m sqrt(eigenvalues[m]) modes[m] (control points); b_m in standard deviations";

/// How a model was computed: the record that travels with it in the model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// `I` or `II`.
    pub formulation: String,
    /// `analytic`, `gauss`, `midpoint`, or `discrete` for point populations.
    pub method: String,
    /// Gauss points per span, mid-points per direction, or landmarks (`null` for the
    /// closed form and the error-controlled rule).
    pub points: Option<usize>,
    /// The error-controlled rule's estimate of the relative error of the covariance
    /// (Frobenius norm, a conservative bound); `null` for the other methods.
    #[serde(default)]
    pub quadrature_error_estimate: Option<f64>,
    /// The tolerance the error-controlled rule was asked for (`null` without it).
    #[serde(default)]
    pub quadrature_tolerance: Option<f64>,
    /// What the reader should know about the numbers (a tolerance that was not met).
    #[serde(default)]
    pub warnings: Vec<String>,
    /// Shapes the model was built from.
    pub n_shapes: usize,
    /// Whether the shapes were aligned first (generalized Procrustes).
    pub aligned: bool,
    /// Procrustes iterations, when aligned.
    pub align_iterations: Option<usize>,
    /// Whether the alignment also scaled the shapes (`--scale`): new shapes are then
    /// scaled too when they are moved into the model's frame ([`ShapeModel::to_frame`]).
    /// `false` in model files written before it was recorded.
    #[serde(default)]
    pub scaled: bool,
    /// A model of reparameterized closed outlines (the optimizer's output) reads every
    /// outline from this origin: its mean and modes are `F(v) = C(R(v + o))`, the closed
    /// B-splines of degree `p d` that hold `C_i(R_i)` exactly
    /// ([`splinessm_geometry::compose_closed`]; a common shift of the parameter changes no
    /// integral over the period). Shapes projected on it are read from the same origin.
    /// `null` for every other model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closed_origin: Option<f64>,
    /// Whether the alignment chose each closed outline's start point
    /// ([`crate::AlignOptions::free_start`] on plain closed outlines): new outlines are then
    /// started at their best point too when they are moved into the model's frame.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub free_start: bool,
    /// The version of splinessm that built the model.
    pub splinessm_version: String,
}

/// A statistical shape model: mean shape, modes and eigenvalues (eq. 6, 9b), with the
/// scores of the shapes it was built from.
///
/// ```
/// use splinessm::{ModelOptions, ShapeModel};
/// let pop = splinessm::example("line-bump", None)?;
/// let model = ShapeModel::fit(&pop, &ModelOptions::default())?;
/// assert_eq!(model.n_modes(), 3); // four shapes: three nonzero eigenvalues
/// let total: f64 = model.explained_variance.iter().sum();
/// assert!((total - 1.0).abs() < 1e-12);
/// // The scores reproduce the first shape.
/// let first = model.synthesize(&model.scores[0], "again")?;
/// assert_eq!(first.len(), 1);
/// # Ok::<(), splinessm::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeModel {
    /// How the model was computed.
    pub provenance: Provenance,
    /// All eigenvalues of the covariance, descending (eq. 6).
    pub eigenvalues: Vec<f64>,
    /// `lambda_m / sum lambda`, descending.
    pub explained_variance: Vec<f64>,
    /// Scores `b[i][m]` of the shapes the model was built from, in standard deviations.
    pub scores: Vec<Vec<f64>>,
    pub(crate) geometry: ModelGeometry,
}

impl ShapeModel {
    /// The model of `population` by `options` (the covariance's formulation and method,
    /// optional Procrustes alignment, at most `max_modes` modes). Curves and surfaces are
    /// brought to one basis exactly; the modes are B-splines on it.
    ///
    /// # Errors
    /// [`Error::Covariance`] as [`crate::covariance`], and for reparameterized shapes.
    pub fn fit(population: &Population, options: &ModelOptions) -> Result<Self> {
        // Reparameterized closed outlines are modelled as their exact compositions, read
        // from one origin; their starts are their R_i's.
        let (composed, origin) = crate::frame::closed_composed(population)?;
        let population = composed.as_ref().unwrap_or(population);
        let mut options = *options;
        if let (Some(a), true) = (options.align.as_mut(), origin.is_some()) {
            a.free_start = false;
        }
        let options = &options;
        let shapes = shapes(population)?;
        crate::population::check_range(population)?;
        check_options(&shapes, &options.covariance)?;
        // Closed outlines that the alignment reverses to one orientation are named.
        let reversed = match (&shapes, &options.align) {
            (Shapes::Closed(p), Some(a)) if !p.is_reparameterized() => {
                splinessm_covariance::closed_start::orient(p.curves().to_vec(), a.orientation)?.1
            }
            _ => Vec::new(),
        };
        let inner = match &shapes {
            Shapes::Curves(p) => curve_model(p, options)?,
            Shapes::Closed(p) => closed_model(p, options)?,
            Shapes::Surfaces(p) => surface_model(p, options)?,
            Shapes::Points(p) => point_model(p, options)?,
        };
        Ok(Self {
            provenance: Provenance {
                formulation: formulation_name(inner.covariance.formulation).into(),
                method: method_name(inner.covariance.method).into(),
                points: inner.covariance.points,
                quadrature_error_estimate: inner.covariance.quadrature.map(|q| q.relative_error),
                quadrature_tolerance: inner.covariance.quadrature.map(|q| q.tolerance),
                warnings: inner
                    .covariance
                    .quadrature
                    .and_then(|q| q.warning())
                    .into_iter()
                    .chain(crate::align::reversal_note(population, &reversed))
                    .collect(),
                n_shapes: inner.covariance.n_shapes(),
                aligned: inner.align_iterations.is_some(),
                align_iterations: inner.align_iterations,
                scaled: inner.align_iterations.is_some() && options.align.is_some_and(|a| a.scale),
                closed_origin: origin,
                free_start: matches!(population, Population::Closed(_))
                    && inner.align_iterations.is_some()
                    && options.align.is_some_and(|a| a.free_start),
                splinessm_version: env!("CARGO_PKG_VERSION").into(),
            },
            eigenvalues: inner.eigenvalues,
            explained_variance: inner.explained_variance,
            scores: inner.scores,
            geometry: inner.geometry,
        })
    }

    /// A model from its parts (for models built without the shapes, from moments: no
    /// scores).
    pub(crate) fn from_parts(
        provenance: Provenance,
        eigenvalues: Vec<f64>,
        explained_variance: Vec<f64>,
        scores: Vec<Vec<f64>>,
        geometry: ModelGeometry,
    ) -> Self {
        Self {
            provenance,
            eigenvalues,
            explained_variance,
            scores,
            geometry,
        }
    }

    /// A one-screen summary: the shapes, how the covariance was computed, and the explained
    /// variance of the first modes (at most 8), per mode and cumulative.
    pub fn summary(&self) -> String {
        let p = &self.provenance;
        let points = match (p.points, p.quadrature_error_estimate) {
            (Some(n), _) => format!(", {n} points"),
            (None, Some(e)) => format!(
                ", error-controlled to {:.1e}: estimated relative error {e:.2e}",
                p.quadrature_tolerance.unwrap_or(f64::NAN)
            ),
            (None, None) => String::new(),
        };
        let aligned = match p.align_iterations {
            Some(k) => format!(", aligned in {k} Procrustes iterations"),
            None => String::new(),
        };
        let mut out = format!(
            "{} shapes, formulation {} ({}{points}){aligned}; {} modes\n",
            p.n_shapes,
            p.formulation,
            p.method,
            self.n_modes()
        );
        for w in &p.warnings {
            out.push_str(&format!("warning: {w}\n"));
        }
        let mut cumulative = 0.0;
        for (m, e) in self
            .explained_variance
            .iter()
            .take(self.n_modes().min(8))
            .enumerate()
        {
            cumulative += e;
            out.push_str(&format!(
                "  mode {:<2}  lambda {:<11.4e} {:5.1} %  (cumulative {:5.1} %)\n",
                m + 1,
                self.eigenvalues[m],
                100.0 * e,
                100.0 * cumulative
            ));
        }
        out
    }

    /// Number of modes kept.
    pub fn n_modes(&self) -> usize {
        self.flats().1.len()
    }

    /// Flat control points (or landmarks) of the mean and of every mode.
    fn flats(&self) -> (&[f64], Vec<&[f64]>) {
        self.geometry.flats()
    }

    /// Flat control points of `mean + sum_m b_m sqrt(lambda_m) phi_m` (missing `b_m` are 0).
    pub fn synthesize_flat(&self, b: &[f64]) -> Vec<f64> {
        self.geometry.synthesize_flat(&self.eigenvalues, b)
    }

    /// The shape `mean + sum_m b_m sqrt(lambda_m) phi_m` (`b` in standard deviations) as a
    /// population of one shape named `name`.
    ///
    /// # Errors
    /// [`Error::Invalid`] for a non-finite score or more scores than modes;
    /// [`Error::Geometry`] should the shape not be representable.
    pub fn synthesize(&self, b: &[f64], name: &str) -> Result<Population> {
        if let Some(x) = b.iter().find(|x| !x.is_finite()) {
            return Err(Error::Invalid(format!("score {x} is not a finite number")));
        }
        if b.len() > self.n_modes() {
            return Err(Error::Invalid(format!(
                "{} scores, but the model has {} modes",
                b.len(),
                self.n_modes()
            )));
        }
        self.shape_of(name, self.synthesize_flat(b))
    }

    /// The mean shape, as a population of one shape named `mean`.
    pub fn mean(&self) -> Result<Population> {
        self.shape_of("mean", self.flats().0.to_vec())
    }

    /// The modes (displacements), as a population named `mode-1`, `mode-2`, ... (of the
    /// model's kind, and empty for a model without modes).
    pub fn modes(&self) -> Result<Population> {
        let modes: Vec<Vec<f64>> = self.flats().1.iter().map(|m| m.to_vec()).collect();
        let parts = modes
            .into_iter()
            .enumerate()
            .map(|(m, phi)| self.shape_of(&format!("mode-{}", m + 1), phi))
            .collect::<Result<Vec<_>>>()?;
        if parts.is_empty() {
            return Ok(match &self.geometry {
                ModelGeometry::Curves { .. } => Population::Curves(Vec::new()),
                ModelGeometry::Closed { .. } => Population::Closed(Vec::new()),
                ModelGeometry::Surfaces { .. } => Population::Surfaces(Vec::new()),
                ModelGeometry::Points { .. } => Population::Points(Vec::new()),
            });
        }
        Ok(merge(parts))
    }

    /// The mean and `mean +- k sqrt(lambda_m) phi_m` of the first `n_modes` modes, named
    /// `mean`, `mean+2sd-mode-1`, `mean-2sd-mode-1`, ...
    ///
    /// # Errors
    /// [`Error::Invalid`] for a `k` that is not finite, or so large that a shape leaves the
    /// coordinates a population file holds (at most [`splinessm_io::MAX_COORDINATE`] in
    /// magnitude): what cannot be read back is not made.
    pub fn variations(&self, k: f64, n_modes: usize) -> Result<Population> {
        if !k.is_finite() {
            return Err(Error::Invalid(format!(
                "k = {} is not a finite number",
                Shown(k)
            )));
        }
        let mut parts = vec![self.mean()?];
        for m in 0..n_modes.min(self.n_modes()) {
            for sign in [1.0, -1.0] {
                let mut b = vec![0.0; m + 1];
                b[m] = sign * k;
                let label = format!(
                    "mean{}{}sd-mode-{}",
                    if sign > 0.0 { "+" } else { "-" },
                    Shown(k),
                    m + 1
                );
                let flat = self.synthesize_flat(&b);
                let max = splinessm_io::MAX_COORDINATE;
                if let Some(x) = flat.iter().find(|x| x.is_nan() || x.abs() > max) {
                    return Err(Error::Invalid(format!(
                        "k = {}: the variation {label} has a coordinate of {}, beyond the {} a \
                         population file holds; choose a smaller k",
                        Shown(k),
                        Shown(*x),
                        Shown(max)
                    )));
                }
                parts.push(self.shape_of(&label, flat)?);
            }
        }
        Ok(merge(parts))
    }

    /// A flat control array as a one-shape population of the model's kind.
    fn shape_of(&self, name: &str, flat: Vec<f64>) -> Result<Population> {
        self.shape_named(Some(name.to_owned()), flat)
    }

    /// A flat control array as a one-shape population of the model's kind, named `name`.
    pub(crate) fn shape_named(&self, name: Option<String>, flat: Vec<f64>) -> Result<Population> {
        Ok(match &self.geometry {
            ModelGeometry::Curves { mean, .. } => Population::Curves(vec![CurveShape::new(
                name,
                BSplineCurve::from_flat(mean.knots().clone(), mean.dim(), flat)?,
                None,
            )?]),
            ModelGeometry::Closed { mean, .. } => Population::Closed(vec![ClosedShape {
                name,
                curve: ClosedCurve::from_flat(mean.knots().clone(), mean.dim(), flat)
                    .map_err(|e| Error::Invalid(format!("closed curve: {e}")))?,
                reparam: None,
            }]),
            ModelGeometry::Surfaces { mean, .. } => {
                let (nu, nv) = mean.n_control();
                let s = BSplineSurface::from_flat(
                    mean.knots_u().clone(),
                    mean.knots_v().clone(),
                    mean.dim(),
                    nu,
                    nv,
                    flat,
                )?;
                Population::Surfaces(vec![SurfaceShape::new(name, s, None)?])
            }
            ModelGeometry::Points { dim, grid, .. } => Population::Points(vec![PointShape {
                name,
                points: flat.chunks(*dim).map(<[f64]>::to_vec).collect(),
                grid: *grid,
            }]),
        })
    }

    /// The model file's JSON (see the module docs).
    ///
    /// # Errors
    /// [`Error::Population`] should a shape not be writable (not for a fitted model).
    pub fn to_json(&self) -> Result<Value> {
        self.file_json(self.scores.clone())
    }

    /// The model file's JSON with `scores` in place of the model's.
    fn file_json(&self, scores: Vec<Vec<f64>>) -> Result<Value> {
        let shape_json = |pop: &Population| -> Result<Vec<Value>> {
            let text = splinessm_io::write_population(pop)?;
            let mut v: Value = serde_json::from_str(&text)?;
            match v["shapes"].take() {
                Value::Array(a) => Ok(a),
                _ => Err(Error::ModelFile("the shape writer wrote no shapes".into())),
            }
        };
        let mean = shape_json(&self.mean()?)?.into_iter().next();
        let modes = if self.n_modes() > 0 {
            shape_json(&self.modes()?)?
        } else {
            Vec::new()
        };
        let file = ModelFile {
            provenance: self.provenance.clone(),
            eigenvalues: self.eigenvalues.clone(),
            explained_variance: self.explained_variance.clone(),
            mean: mean.unwrap_or(Value::Null),
            modes,
            scores,
            synthesis: SYNTHESIS.into(),
        };
        Ok(serde_json::to_value(file)?)
    }

    /// The model from a model file's JSON.
    ///
    /// # Errors
    /// [`Error::ModelFile`] naming what is missing or inconsistent.
    pub fn from_json(value: Value) -> Result<Self> {
        let file: ModelFile =
            serde_json::from_value(value).map_err(|e| Error::ModelFile(e.to_string()))?;
        let shapes_of = |shapes: Vec<Value>, what: &str| -> Result<Population> {
            splinessm_io::population_from_json(&serde_json::json!({ "shapes": shapes }))
                .map_err(|e| Error::ModelFile(format!("{what}: {e}")))
        };
        let mean = shapes_of(vec![file.mean], "mean")?;
        let n_modes = file.modes.len();
        let modes = if n_modes > 0 {
            Some(shapes_of(file.modes, "modes")?)
        } else {
            None
        };
        if modes
            .as_ref()
            .is_some_and(|m| m.kind() != mean.kind() || m.is_closed() != mean.is_closed())
        {
            return Err(Error::ModelFile(
                "the modes are not of the mean's kind".into(),
            ));
        }
        let p = &file.provenance;
        if !["I", "II"].contains(&p.formulation.as_str()) {
            return Err(Error::ModelFile(format!(
                "formulation: {:?} is not a formulation (I or II)",
                p.formulation
            )));
        }
        let points = matches!(mean, Population::Points(_));
        let methods: &[&str] = if points {
            &["discrete"]
        } else {
            &["analytic", "gauss", "midpoint"]
        };
        if !methods.contains(&p.method.as_str()) {
            return Err(Error::ModelFile(format!(
                "method: {:?} is not a method of a model of {} ({})",
                p.method,
                if points {
                    "points"
                } else {
                    "curves or surfaces"
                },
                methods.join(", ")
            )));
        }
        if file.explained_variance.len() != file.eigenvalues.len() {
            return Err(Error::ModelFile(format!(
                "explained_variance: {} entries for {} eigenvalues",
                file.explained_variance.len(),
                file.eigenvalues.len()
            )));
        }
        if file.eigenvalues.len() < n_modes {
            return Err(Error::ModelFile(format!(
                "eigenvalues: {} eigenvalues for {n_modes} modes",
                file.eigenvalues.len()
            )));
        }
        if let Some(m) = file.eigenvalues[..n_modes].iter().position(|l| *l < 0.0) {
            return Err(Error::ModelFile(format!(
                "eigenvalues: eigenvalue {m} of mode {} is negative ({})",
                m + 1,
                file.eigenvalues[m]
            )));
        }
        // A model built from moments has no scores (they need the shapes).
        if !file.scores.is_empty() && file.scores.len() != file.provenance.n_shapes {
            return Err(Error::ModelFile(format!(
                "scores: {} rows of scores, but the model was built from n_shapes = {} shapes",
                file.scores.len(),
                file.provenance.n_shapes
            )));
        }
        if let Some(i) = file.scores.iter().position(|s| s.len() != n_modes) {
            return Err(Error::ModelFile(format!(
                "scores: the scores of shape {i} have {} entries, but the model has {n_modes} \
                 modes",
                file.scores[i].len()
            )));
        }
        let geometry = match (mean, modes) {
            (Population::Curves(mut m), modes) => {
                let mean = m.remove(0).curve;
                let modes: Vec<BSplineCurve> = match modes {
                    Some(Population::Curves(v)) => v.into_iter().map(|s| s.curve).collect(),
                    _ => Vec::new(),
                };
                if modes
                    .iter()
                    .any(|c| c.knots() != mean.knots() || c.dim() != mean.dim())
                {
                    return Err(Error::ModelFile(
                        "every mode must be on the mean's knots, in its dimension".into(),
                    ));
                }
                ModelGeometry::Curves { mean, modes }
            }
            (Population::Closed(mut m), modes) => {
                let mean = m.remove(0).curve;
                let modes: Vec<ClosedCurve> = match modes {
                    Some(Population::Closed(v)) => v.into_iter().map(|s| s.curve).collect(),
                    _ => Vec::new(),
                };
                if modes
                    .iter()
                    .any(|c| c.knots() != mean.knots() || c.dim() != mean.dim())
                {
                    return Err(Error::ModelFile(
                        "every mode must be on the mean's knots, in its dimension".into(),
                    ));
                }
                ModelGeometry::Closed { mean, modes }
            }
            (Population::Surfaces(mut m), modes) => {
                let mean = m.remove(0).surface;
                let modes: Vec<BSplineSurface> = match modes {
                    Some(Population::Surfaces(v)) => v.into_iter().map(|s| s.surface).collect(),
                    _ => Vec::new(),
                };
                if modes.iter().any(|s| {
                    s.knots_u() != mean.knots_u()
                        || s.knots_v() != mean.knots_v()
                        || s.dim() != mean.dim()
                }) {
                    return Err(Error::ModelFile(
                        "every mode must be on the mean's knots, in its dimension".into(),
                    ));
                }
                ModelGeometry::Surfaces { mean, modes }
            }
            (Population::Points(mut m), modes) => {
                let mean = m.remove(0);
                let dim = mean.points.first().map_or(0, Vec::len);
                let modes = match modes {
                    Some(Population::Points(v)) => v,
                    _ => Vec::new(),
                };
                if let Some(m) = modes
                    .iter()
                    .position(|m| m.points.len() != mean.points.len() || m.dim() != dim)
                {
                    return Err(Error::ModelFile(format!(
                        "modes: mode {} has {} points of dimension {}, but the mean has {} of \
                         dimension {dim}: every mode must have the mean's landmarks",
                        m + 1,
                        modes[m].points.len(),
                        modes[m].dim(),
                        mean.points.len()
                    )));
                }
                let modes: Vec<Vec<f64>> = modes.into_iter().map(|s| s.points.concat()).collect();
                let flat = mean.points.concat();
                ModelGeometry::Points {
                    dim,
                    grid: mean.grid,
                    mean: flat,
                    modes,
                }
            }
        };
        Ok(Self {
            provenance: file.provenance,
            eigenvalues: file.eigenvalues,
            explained_variance: file.explained_variance,
            scores: file.scores,
            geometry,
        })
    }

    /// Writes the model file to `out` (pretty JSON, keys in alphabetical order, a final
    /// newline).
    ///
    /// # Errors
    /// [`Error::Io`] or [`Error::Json`] when writing fails.
    pub fn write_to(&self, mut out: impl Write) -> Result<()> {
        // The JSON of `to_json`, written with the scores (most of the file) taken from the
        // model as they are, not copied into a JSON value first.
        let file = self.file_json(Vec::new())?;
        let Value::Object(entries) = &file else {
            unreachable!("the model file is an object");
        };
        let scores = &self.scores;
        crate::pretty::write(&mut out, &WithScores { entries, scores }, b"\n")?;
        Ok(())
    }

    /// Saves the model file at `path`, atomically (an existing file is replaced).
    ///
    /// ```
    /// # let dir = tempfile::tempdir().unwrap();
    /// # let path = dir.path().join("model.json");
    /// use splinessm::{ModelOptions, ShapeModel};
    /// let pop = splinessm::example("line-bump", None)?;
    /// let model = ShapeModel::fit(&pop, &ModelOptions::default())?;
    /// model.save(&path)?;
    /// assert_eq!(ShapeModel::load(&path)?, model); // bit for bit
    /// # Ok::<(), splinessm::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::Io`] naming the file when it cannot be written.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let mut bytes = Vec::new();
        self.write_to(&mut bytes)?;
        crate::error::write_file(path, &bytes)
    }

    /// Loads a model file.
    ///
    /// # Errors
    /// [`Error::Io`] when it cannot be read, [`Error::File`] with [`Error::ModelFile`] when
    /// it is not a valid model file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| {
            Error::Io(std::io::Error::new(
                e.kind(),
                format!("cannot read {}: {e}", path.display()),
            ))
        })?;
        let value: Value = serde_json::from_str(&text)
            .map_err(|e| Error::ModelFile(format!("not valid JSON: {e}")).in_file(path))?;
        Self::from_json(value).map_err(|e| e.in_file(path))
    }
}

/// The model file's layout.
#[derive(Serialize, Deserialize)]
struct ModelFile {
    #[serde(flatten)]
    provenance: Provenance,
    eigenvalues: Vec<f64>,
    explained_variance: Vec<f64>,
    mean: Value,
    modes: Vec<Value>,
    scores: Vec<Vec<f64>>,
    #[serde(default)]
    synthesis: String,
}

/// The entries of a model file's JSON in their order, `"scores"` written from `scores`.
struct WithScores<'a> {
    entries: &'a serde_json::Map<String, Value>,
    scores: &'a [Vec<f64>],
}

impl Serialize for WithScores<'_> {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(self.entries.len()))?;
        for (key, value) in self.entries {
            if key == "scores" {
                map.serialize_entry(key, self.scores)?;
            } else {
                map.serialize_entry(key, value)?;
            }
        }
        map.end()
    }
}

/// One population of the shapes of several one-shape populations of one kind.
pub(crate) fn merge(parts: Vec<Population>) -> Population {
    let mut it = parts.into_iter();
    let Some(mut first) = it.next() else {
        return Population::Points(Vec::new());
    };
    for p in it {
        match (&mut first, p) {
            (Population::Curves(a), Population::Curves(b)) => a.extend(b),
            (Population::Closed(a), Population::Closed(b)) => a.extend(b),
            (Population::Surfaces(a), Population::Surfaces(b)) => a.extend(b),
            (Population::Points(a), Population::Points(b)) => a.extend(b),
            _ => unreachable!("one model has one kind"),
        }
    }
    first
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_model_file_is_the_pretty_json_of_to_json() {
        let pop = crate::example("line-bump", None).unwrap();
        let model = ShapeModel::fit(&pop, &ModelOptions::default()).unwrap();
        assert!(!model.scores.is_empty());
        let mut written = Vec::new();
        model.write_to(&mut written).unwrap();
        let expected = serde_json::to_string_pretty(&model.to_json().unwrap()).unwrap() + "\n";
        assert_eq!(String::from_utf8(written).unwrap(), expected);
    }
}
