//! `splinessm._core`: the splinessm library facade for Python (PyO3 and numpy).
//!
//! Every function here binds one facade function: the defaults, formats, messages and
//! numbers are the library's, so the Python package computes what the command line does.
//! Long Rust work runs with the GIL released; a Rust panic becomes a Python exception; an
//! optimization checks for Ctrl-C after every iteration and stops cleanly with
//! `KeyboardInterrupt`. The Python layer (`splinessm/__init__.py`) checks dtypes and shapes
//! and gives the scikit-learn conventions.

use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::Mutex;

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyException, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use splinessm::layers::geometry::{BSplineCurve, KnotVector};
use splinessm::{
    AlignOptions, CovarianceOptions, CovarianceSummary, CurveShape, EvaluateOptions, FitOptions,
    Formulation, KnotPlacement, Method, ModelOptions, OptimizeMethod, OptimizeOptions, Par,
    Parameterization, PointShape, Population, QualityOptions, Scheme, Scores, ShapeId, ShapeModel,
    Weighting,
};

pyo3::create_exception!(
    splinessm,
    Error,
    PyException,
    "An error of splinessm: bad input (naming the shape and the field), a computation that \
     cannot be done, or a file that cannot be read or written. The message is the command \
     line's."
);

/// The error and its causes on one line, as the command line prints them.
fn one_line(err: &(dyn std::error::Error + 'static)) -> String {
    let mut line = String::new();
    let mut cause: Option<&(dyn std::error::Error + 'static)> = Some(err);
    while let Some(c) = cause {
        let message = c.to_string();
        if !line.ends_with(&message) {
            if !line.is_empty() {
                line.push_str(": ");
            }
            line.push_str(&message);
        }
        cause = c.source();
    }
    line.replace(['\n', '\r'], " ")
}

fn to_py(err: splinessm::Error) -> PyErr {
    Error::new_err(one_line(&err))
}

/// A message as a splinessm error.
fn invalid(message: impl Into<String>) -> PyErr {
    Error::new_err(message.into())
}

/// Set by the progress callback of an optimization when Python has a signal pending.
struct Interrupted;

/// Runs `work` without the GIL, turning a panic into a Python exception (and an
/// interruption into the error Python raised).
fn run<T: Send>(py: Python<'_>, work: impl FnOnce() -> splinessm::Result<T> + Send) -> PyResult<T> {
    let outcome = py.allow_threads(|| catch_unwind(AssertUnwindSafe(work)));
    match outcome {
        Ok(result) => result.map_err(to_py),
        Err(payload) => {
            if payload.is::<Interrupted>() {
                return Err(
                    pending().unwrap_or_else(|| pyo3::exceptions::PyKeyboardInterrupt::new_err(()))
                );
            }
            let message = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in splinessm (a bug; please report it): {message}"
            )))
        }
    }
}

/// The Python error of an interrupted optimization, for [`run`] to raise (set on whichever
/// thread runs the optimizer's loop).
static PENDING: Mutex<Option<PyErr>> = Mutex::new(None);

fn pending() -> Option<PyErr> {
    PENDING.lock().map_or(None, |mut p| p.take())
}

fn par() -> Par {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    if threads > 1 {
        Par::rayon(threads)
    } else {
        Par::Seq
    }
}

/// A JSON value as the Python object `json.loads` makes of it.
fn json_to_py(py: Python<'_>, value: &serde_json::Value) -> PyResult<PyObject> {
    let text = serde_json::to_string(value).map_err(|e| invalid(e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

fn formulation(name: &str) -> PyResult<Formulation> {
    match name {
        "I" | "i" | "1" => Ok(Formulation::I),
        "II" | "ii" | "2" => Ok(Formulation::II),
        _ => Err(PyValueError::new_err(format!(
            "formulation {name:?}: expected \"I\" or \"II\""
        ))),
    }
}

fn method(name: Option<&str>) -> PyResult<Option<Method>> {
    Ok(match name {
        None => None,
        Some("analytic") => Some(Method::Analytic),
        Some("gauss") => Some(Method::Gauss),
        Some("midpoint") => Some(Method::Midpoint),
        Some(m) => {
            return Err(PyValueError::new_err(format!(
                "method {m:?}: expected \"analytic\", \"gauss\", \"midpoint\" or None"
            )))
        }
    })
}

fn covariance_options(
    formulation_name: &str,
    method_name: Option<&str>,
    points: Option<usize>,
) -> PyResult<CovarianceOptions> {
    Ok(CovarianceOptions {
        formulation: formulation(formulation_name)?,
        method: method(method_name)?,
        points,
        par: par(),
        ..CovarianceOptions::default()
    })
}

/// A population of curves, surfaces or point sets (landmarks).
#[pyclass(name = "Population", module = "splinessm", frozen)]
#[derive(Clone)]
pub struct PyPopulation {
    inner: Population,
    /// The fit report, for a population made by `fit`.
    report: Option<serde_json::Value>,
}

impl PyPopulation {
    fn new(inner: Population) -> Self {
        Self {
            inner,
            report: None,
        }
    }
}

/// `(nS, count, dim)` or `(nS, nu, nv, dim)` of point sets of one layout.
fn points_array<'py>(py: Python<'py>, pop: &Population) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let Population::Points(sets) = pop else {
        return Err(invalid("not a points population"));
    };
    let dim = pop.dim();
    let first = &sets[0];
    if sets
        .iter()
        .any(|s| s.grid != first.grid || s.points.len() != first.points.len())
    {
        return Err(invalid(
            "the point sets differ in size or layout: they do not make one array",
        ));
    }
    let mut shape = vec![sets.len()];
    match first.grid {
        Some((nu, nv)) => shape.extend([nu, nv]),
        None => shape.push(first.points.len()),
    }
    shape.push(dim);
    let flat: Vec<f64> = sets.iter().flat_map(|s| s.points.concat()).collect();
    PyArray1::from_vec(py, flat).reshape(shape)
}

#[pymethods]
impl PyPopulation {
    /// Number of shapes.
    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// `"curves"`, `"surfaces"` or `"points"`.
    #[getter]
    fn kind(&self) -> &'static str {
        match &self.inner {
            Population::Curves(_) => "curves",
            Population::Closed(_) => "closed",
            Population::Surfaces(_) => "surfaces",
            Population::Points(_) => "points",
        }
    }

    /// The shapes' names (`None` for a shape without one).
    #[getter]
    fn names(&self) -> Vec<Option<String>> {
        splinessm::names(&self.inner)
    }

    /// Coordinates per point (2 or 3).
    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    /// Whether any shape has a reparameterization (after `optimize`).
    #[getter]
    fn reparameterized(&self) -> bool {
        match &self.inner {
            Population::Curves(c) => c.iter().any(|s| s.reparam.is_some()),
            Population::Closed(c) => c.iter().any(|s| s.reparam.is_some()),
            Population::Surfaces(s) => s.iter().any(|s| s.reparam.is_some()),
            Population::Points(_) => false,
        }
    }

    /// The fit report (the content of `fit --report`), for a population made by `fit`.
    #[getter]
    fn fit_report(&self, py: Python<'_>) -> PyResult<Option<PyObject>> {
        self.report.as_ref().map(|r| json_to_py(py, r)).transpose()
    }

    /// Writes the population to `path` in the format of its extension (`.json`; `.npy` and
    /// `.csv` for point sets), atomically. An existing file is replaced.
    fn write(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
        let pop = self.inner.clone();
        run(py, move || splinessm::write(&pop, &path))
    }

    /// The population file's JSON text.
    fn to_json(&self, py: Python<'_>) -> PyResult<String> {
        let pop = self.inner.clone();
        run(py, move || {
            let mut out = Vec::new();
            splinessm::layers::io::write_population_as(&mut out, &pop, splinessm::Format::Json)?;
            Ok(String::from_utf8_lossy(&out).into_owned())
        })
    }

    /// `count` points per curve (a `count x count` grid per surface) at the parameters of
    /// `scheme` (`"uniform"`: `j / (count - 1)`; `"midpoint"`: `(j + 1/2) / count`),
    /// through each shape's reparameterization.
    #[pyo3(signature = (count, scheme = "uniform"))]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        count: usize,
        scheme: &str,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let scheme = match scheme {
            "uniform" => Scheme::Uniform,
            "midpoint" => Scheme::Midpoint,
            s => {
                return Err(PyValueError::new_err(format!(
                    "scheme {s:?}: expected \"uniform\" or \"midpoint\""
                )))
            }
        };
        let pop = self.inner.clone();
        let points = run(py, move || splinessm::sample(&pop, scheme, count))?;
        points_array(py, &points)
    }

    /// The sampled points as a points population (names kept); see `sample`.
    #[pyo3(signature = (count, scheme = "uniform"))]
    fn sample_population(&self, py: Python<'_>, count: usize, scheme: &str) -> PyResult<Self> {
        let scheme = if scheme == "midpoint" {
            Scheme::Midpoint
        } else if scheme == "uniform" {
            Scheme::Uniform
        } else {
            return Err(PyValueError::new_err(format!(
                "scheme {scheme:?}: expected \"uniform\" or \"midpoint\""
            )));
        };
        let pop = self.inner.clone();
        Ok(Self::new(run(py, move || {
            splinessm::sample(&pop, scheme, count)
        })?))
    }

    /// The control points: an array `(nS, n, dim)` for curves of one size, `(nS, nu, nv,
    /// dim)` for surfaces of one net size, or a list of arrays; for point sets the points.
    fn control_points<'py>(&self, py: Python<'py>) -> PyResult<PyObject> {
        let arrays: Vec<(Vec<usize>, Vec<f64>)> = match &self.inner {
            Population::Curves(c) => c
                .iter()
                .map(|s| {
                    (
                        vec![s.curve.n_control(), s.curve.dim()],
                        s.curve.control_flat().to_vec(),
                    )
                })
                .collect(),
            Population::Closed(c) => c
                .iter()
                .map(|s| {
                    (
                        vec![s.curve.n_control(), s.curve.dim()],
                        s.curve.control_flat().to_vec(),
                    )
                })
                .collect(),
            Population::Surfaces(v) => v
                .iter()
                .map(|s| {
                    let (nu, nv) = s.surface.n_control();
                    (
                        vec![nu, nv, s.surface.dim()],
                        s.surface.control_flat().to_vec(),
                    )
                })
                .collect(),
            Population::Points(_) => return Ok(points_array(py, &self.inner)?.into_any().unbind()),
        };
        if arrays.iter().all(|(s, _)| *s == arrays[0].0) {
            let mut shape = vec![arrays.len()];
            shape.extend(&arrays[0].0);
            let flat: Vec<f64> = arrays.into_iter().flat_map(|(_, v)| v).collect();
            return Ok(PyArray1::from_vec(py, flat)
                .reshape(shape)?
                .into_any()
                .unbind());
        }
        let list = PyList::empty(py);
        for (shape, v) in arrays {
            list.append(PyArray1::from_vec(py, v).reshape(shape)?)?;
        }
        Ok(list.into_any().unbind())
    }

    /// The knot vectors: per curve one array, per surface a pair `(knots_u, knots_v)`;
    /// `None` for point sets.
    fn knots<'py>(&self, py: Python<'py>) -> PyResult<PyObject> {
        let list = PyList::empty(py);
        match &self.inner {
            Population::Curves(c) => {
                for s in c {
                    list.append(PyArray1::from_slice(py, s.curve.knots().knots()))?;
                }
            }
            Population::Closed(c) => {
                for s in c {
                    list.append(PyArray1::from_slice(py, s.curve.knots().knots()))?;
                }
            }
            Population::Surfaces(v) => {
                for s in v {
                    list.append((
                        PyArray1::from_slice(py, s.surface.knots_u().knots()),
                        PyArray1::from_slice(py, s.surface.knots_v().knots()),
                    ))?;
                }
            }
            Population::Points(_) => return Ok(py.None()),
        }
        Ok(list.into_any().unbind())
    }

    /// The degree of each curve, `(p, q)` of each surface; `None` for point sets.
    fn degrees(&self, py: Python<'_>) -> PyResult<PyObject> {
        Ok(match &self.inner {
            Population::Curves(c) => c
                .iter()
                .map(|s| s.curve.degree())
                .collect::<Vec<_>>()
                .into_pyobject(py)?
                .into_any()
                .unbind(),
            Population::Closed(c) => c
                .iter()
                .map(|s| s.curve.degree())
                .collect::<Vec<_>>()
                .into_pyobject(py)?
                .into_any()
                .unbind(),
            Population::Surfaces(v) => v
                .iter()
                .map(|s| s.surface.degree())
                .collect::<Vec<_>>()
                .into_pyobject(py)?
                .into_any()
                .unbind(),
            Population::Points(_) => py.None(),
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "<splinessm.Population of {} {} in {}-D{}>",
            self.inner.len(),
            self.kind(),
            self.inner.dim(),
            if self.reparameterized() {
                ", reparameterized"
            } else {
                ""
            }
        )
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }
}

/// Reads a population in the format of the extension of `path`.
#[pyfunction]
fn read(py: Python<'_>, path: std::path::PathBuf) -> PyResult<PyPopulation> {
    Ok(PyPopulation::new(run(py, move || splinessm::read(&path))?))
}

/// Curves from control points `(n, dim)` per shape, knot vectors and degrees.
#[pyfunction]
#[pyo3(signature = (control_points, knots, degree, names = None))]
fn curves(
    py: Python<'_>,
    control_points: Vec<PyReadonlyArrayDyn<'_, f64>>,
    knots: Vec<PyReadonlyArrayDyn<'_, f64>>,
    degree: Vec<usize>,
    names: Option<Vec<Option<String>>>,
) -> PyResult<PyPopulation> {
    let mut shapes = Vec::with_capacity(control_points.len());
    for (i, cp) in control_points.iter().enumerate() {
        let name = names.as_ref().and_then(|n| n[i].clone());
        let id = ShapeId::new(i, name.as_deref());
        let shape = cp.shape().to_vec();
        let flat = cp.as_slice()?.to_vec();
        let k = knots[i].as_slice()?.to_vec();
        let kv = KnotVector::try_new(degree[i], k)
            .map_err(|e| invalid(format!("{id}: field \"knots\": {e}")))?;
        let curve = BSplineCurve::from_flat(kv, shape[1], flat)
            .map_err(|e| invalid(format!("{id}: field \"control_points\": {e}")))?;
        let s = CurveShape::new(name, curve, None).map_err(|e| invalid(format!("{id}: {e}")))?;
        shapes.push(s);
    }
    let pop = Population::Curves(shapes);
    py.allow_threads(|| pop.validate())
        .map_err(|e| to_py(e.into()))?;
    Ok(PyPopulation::new(pop))
}

/// Point sets from an array `(nS, nP, dim)` or `(nS, nu, nv, dim)`.
#[pyfunction]
#[pyo3(signature = (array, names = None))]
fn points(
    array: PyReadonlyArrayDyn<'_, f64>,
    names: Option<Vec<Option<String>>>,
) -> PyResult<PyPopulation> {
    let shape = array.shape().to_vec();
    let flat = array.as_slice()?;
    let (ns, dim) = (shape[0], shape[shape.len() - 1]);
    let grid = (shape.len() == 4).then(|| (shape[1], shape[2]));
    let np = grid.map_or(shape[1], |(a, b)| a * b);
    let sets = (0..ns)
        .map(|i| PointShape {
            name: names.as_ref().and_then(|n| n[i].clone()),
            points: (0..np)
                .map(|k| flat[(i * np + k) * dim..(i * np + k + 1) * dim].to_vec())
                .collect(),
            grid,
        })
        .collect();
    let pop = Population::Points(sets);
    pop.validate().map_err(|e| to_py(e.into()))?;
    Ok(PyPopulation::new(pop))
}

/// Least-squares B-spline fits of point sets (closed curves on periodic uniform knots
/// with `closed`).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn fit(
    py: Python<'_>,
    points: &PyPopulation,
    degree: usize,
    control_points: usize,
    parameterization: &str,
    knots: &str,
    interpolate_ends: bool,
    closed: bool,
) -> PyResult<PyPopulation> {
    let parameterization = match parameterization {
        "uniform" => Parameterization::Uniform,
        "chord" => Parameterization::ChordLength,
        "centripetal" => Parameterization::Centripetal,
        p => {
            return Err(PyValueError::new_err(format!(
                "parameterization {p:?}: expected \"uniform\", \"chord\" or \"centripetal\""
            )))
        }
    };
    let knots = match knots {
        "uniform" => KnotPlacement::Uniform,
        "average" => KnotPlacement::Average,
        k => {
            return Err(PyValueError::new_err(format!(
                "knots {k:?}: expected \"uniform\" or \"average\""
            )))
        }
    };
    let options = FitOptions {
        degree,
        n_control: control_points,
        parameterization,
        knots,
        interpolate_ends,
    };
    let pop = points.inner.clone();
    let fitted = run(py, move || {
        if closed {
            splinessm::fit_closed(&pop, &options)
        } else {
            splinessm::fit(&pop, &options)
        }
    })?;
    let mut report = fitted.report_json();
    report["warnings"] = serde_json::json!(fitted.warnings());
    Ok(PyPopulation {
        report: Some(report),
        inner: fitted.population,
    })
}

/// Generalized Procrustes alignment (`reference`: `"mean"` or `"first"`), or onto the first
/// shape of `onto`; closed outlines with their start points (`start`: `"free"` or
/// `"keep"`) and one orientation (`orientation`: `"unify"` or `"keep"`). Returns the
/// population and the notes.
#[pyfunction]
#[pyo3(signature = (population, scale, reference = "mean", onto = None, start = "free", orientation = "unify"))]
fn align(
    py: Python<'_>,
    population: &PyPopulation,
    scale: bool,
    reference: &str,
    onto: Option<&PyPopulation>,
    start: &str,
    orientation: &str,
) -> PyResult<(PyPopulation, Vec<String>)> {
    let pop = population.inner.clone();
    let reference = match reference {
        "mean" => splinessm::Reference::Mean,
        "first" => splinessm::Reference::First,
        r => {
            return Err(PyValueError::new_err(format!(
                "reference {r:?}: expected \"mean\", \"first\", a Population or a ShapeModel"
            )))
        }
    };
    let free_start = match start {
        "free" => true,
        "keep" => false,
        s => {
            return Err(PyValueError::new_err(format!(
                "start {s:?}: expected \"free\" or \"keep\""
            )))
        }
    };
    let orientation = match orientation {
        "unify" => splinessm::Orientation::Unify,
        "keep" => splinessm::Orientation::Keep,
        o => {
            return Err(PyValueError::new_err(format!(
                "orientation {o:?}: expected \"unify\" or \"keep\""
            )))
        }
    };
    let options = AlignOptions {
        scale,
        reference,
        free_start,
        orientation,
        ..AlignOptions::default()
    };
    if let Some(onto) = onto {
        let target = onto.inner.clone();
        let moved = run(py, move || splinessm::align_onto(&pop, &target, scale))?;
        return Ok((PyPopulation::new(moved), Vec::new()));
    }
    let report = run(py, move || splinessm::align_report(&pop, &options))?;
    let notes = report.notes();
    Ok((PyPopulation::new(report.population), notes))
}

/// The covariance summary (as `splinessm covariance --json`) with the matrix.
#[pyfunction]
#[pyo3(signature = (population, formulation, method = None, points = None))]
fn covariance(
    py: Python<'_>,
    population: &PyPopulation,
    formulation: &str,
    method: Option<&str>,
    points: Option<usize>,
) -> PyResult<PyObject> {
    let options = covariance_options(formulation, method, points)?;
    let pop = population.inner.clone();
    let summary = run(py, move || {
        let cov = splinessm::covariance(&pop, &options)?;
        CovarianceSummary::of(
            &pop,
            &cov,
            pop.len() <= splinessm::MATRIX_UP_TO,
            options.par,
        )
    })?;
    let value = serde_json::to_value(&summary).map_err(|e| invalid(e.to_string()))?;
    json_to_py(py, &value)
}

/// A fitted shape model.
#[pyclass(name = "_Model", module = "splinessm", frozen)]
pub struct PyModel {
    inner: ShapeModel,
}

#[pymethods]
impl PyModel {
    /// The model of `population`.
    #[staticmethod]
    #[pyo3(signature = (population, formulation, method, points, align, scale, n_modes))]
    #[allow(clippy::too_many_arguments)]
    fn fit(
        py: Python<'_>,
        population: &PyPopulation,
        formulation: &str,
        method: Option<&str>,
        points: Option<usize>,
        align: bool,
        scale: bool,
        n_modes: Option<usize>,
    ) -> PyResult<Self> {
        let options = ModelOptions {
            covariance: covariance_options(formulation, method, points)?,
            align: align.then_some(AlignOptions {
                scale,
                ..AlignOptions::default()
            }),
            max_modes: n_modes,
        };
        let pop = population.inner.clone();
        Ok(Self {
            inner: run(py, move || ShapeModel::fit(&pop, &options))?,
        })
    }

    /// Reads a model file.
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        Ok(Self {
            inner: run(py, move || ShapeModel::load(&path))?,
        })
    }

    /// Writes the model file (atomically; an existing file is replaced).
    fn save(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
        let model = self.inner.clone();
        run(py, move || model.save(&path))
    }

    /// The model file's JSON text.
    fn to_json(&self) -> PyResult<String> {
        let mut out = Vec::new();
        self.inner.write_to(&mut out).map_err(to_py)?;
        Ok(String::from_utf8_lossy(&out).into_owned())
    }

    #[getter]
    fn eigenvalues<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.eigenvalues)
    }

    #[getter]
    fn explained_variance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.explained_variance)
    }

    #[getter]
    fn scores<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let m = self.inner.n_modes();
        let flat: Vec<f64> = self.inner.scores.iter().flatten().copied().collect();
        PyArray1::from_vec(py, flat).reshape(vec![self.inner.scores.len(), m])
    }

    #[getter]
    fn n_modes(&self) -> usize {
        self.inner.n_modes()
    }

    #[getter]
    fn provenance(&self, py: Python<'_>) -> PyResult<PyObject> {
        let value =
            serde_json::to_value(&self.inner.provenance).map_err(|e| invalid(e.to_string()))?;
        json_to_py(py, &value)
    }

    fn summary(&self) -> String {
        self.inner.summary()
    }

    fn mean(&self) -> PyResult<PyPopulation> {
        Ok(PyPopulation::new(self.inner.mean().map_err(to_py)?))
    }

    fn modes(&self) -> PyResult<PyPopulation> {
        Ok(PyPopulation::new(self.inner.modes().map_err(to_py)?))
    }

    fn variations(&self, k: f64, n_modes: usize) -> PyResult<PyPopulation> {
        Ok(PyPopulation::new(
            self.inner.variations(k, n_modes).map_err(to_py)?,
        ))
    }

    /// `(scores (nS, n_modes), residuals (nS,))` of the shapes of `population`, moved
    /// into the model's frame first with `align`.
    #[pyo3(signature = (population, align = false))]
    fn project<'py>(
        &self,
        py: Python<'py>,
        population: &PyPopulation,
        align: bool,
    ) -> PyResult<(Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArray1<f64>>)> {
        let pop = population.inner.clone();
        let model = &self.inner;
        let options = splinessm::ProjectOptions { align };
        let scores = run(py, move || model.project_with(&pop, &options))?;
        let m = model.n_modes();
        let flat: Vec<f64> = scores.scores.iter().flatten().copied().collect();
        Ok((
            PyArray1::from_vec(py, flat).reshape(vec![scores.scores.len(), m])?,
            PyArray1::from_vec(py, scores.residuals),
        ))
    }

    /// The shapes of `population` moved into the model's frame.
    fn to_frame(&self, py: Python<'_>, population: &PyPopulation) -> PyResult<PyPopulation> {
        let pop = population.inner.clone();
        let model = &self.inner;
        Ok(PyPopulation::new(run(py, move || model.to_frame(&pop))?))
    }

    /// The shapes of the rows of `scores` (nS, k), k at most n_modes.
    #[pyo3(signature = (scores, names = None))]
    fn reconstruct(
        &self,
        py: Python<'_>,
        scores: PyReadonlyArrayDyn<'_, f64>,
        names: Option<Vec<Option<String>>>,
    ) -> PyResult<PyPopulation> {
        let shape = scores.shape().to_vec();
        let flat = scores.as_slice()?;
        let rows: Vec<Vec<f64>> = flat.chunks(shape[1].max(1)).map(<[f64]>::to_vec).collect();
        let rows = if shape[1] == 0 {
            vec![Vec::new(); shape[0]]
        } else {
            rows
        };
        let scores = Scores {
            names: names.unwrap_or_default(),
            scores: rows,
            residuals: Vec::new(),
        };
        let model = &self.inner;
        Ok(PyPopulation::new(run(py, move || {
            model.reconstruct(&scores)
        })?))
    }
}

/// Mergeable moments of curves or surfaces on one basis: count, mean and scatter of the
/// control points (the facade's `Moments`).
#[pyclass(name = "_Moments", module = "splinessm", frozen)]
pub struct PyMoments {
    inner: splinessm::Moments,
}

#[pymethods]
impl PyMoments {
    /// The moments of `population` (curves or surfaces, no reparameterization).
    #[staticmethod]
    fn of(py: Python<'_>, population: &PyPopulation) -> PyResult<Self> {
        let pop = population.inner.clone();
        Ok(Self {
            inner: run(py, move || splinessm::Moments::of(&pop))?,
        })
    }

    /// The moments of the file at `path`, a `.npz` streamed in chunks.
    #[staticmethod]
    fn of_file(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        Ok(Self {
            inner: run(py, move || splinessm::Moments::of_file(&path, par()))?,
        })
    }

    /// The moments of both populations (Chan et al.'s pairwise merge).
    fn merge(&self, py: Python<'_>, other: &PyMoments) -> PyResult<Self> {
        let (mut a, b) = (self.inner.clone(), other.inner.clone());
        run(py, move || {
            a.merge(&b)?;
            Ok(Self { inner: a })
        })
    }

    /// The number of shapes.
    #[getter]
    fn count(&self) -> u64 {
        self.inner.count()
    }

    /// The moments file's bytes (docs/moments-format.md).
    fn to_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, pyo3::types::PyBytes> {
        pyo3::types::PyBytes::new(py, &self.inner.to_bytes())
    }

    /// Moments from the bytes of a moments file.
    #[staticmethod]
    fn from_bytes(py: Python<'_>, bytes: Vec<u8>) -> PyResult<Self> {
        Ok(Self {
            inner: run(py, move || splinessm::Moments::from_bytes(&bytes))?,
        })
    }

    /// Writes the moments file.
    fn save(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
        let m = self.inner.clone();
        run(py, move || m.save(&path))
    }

    /// Reads a moments file.
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        Ok(Self {
            inner: run(py, move || splinessm::Moments::load(&path))?,
        })
    }

    /// The shape model from the moments (no scores: those need the shapes).
    #[pyo3(signature = (formulation, method, points, n_modes))]
    fn model(
        &self,
        py: Python<'_>,
        formulation: &str,
        method: Option<&str>,
        points: Option<usize>,
        n_modes: Option<usize>,
    ) -> PyResult<PyModel> {
        let options = ModelOptions {
            covariance: covariance_options(formulation, method, points)?,
            align: None,
            max_modes: n_modes,
        };
        let m = self.inner.clone();
        Ok(PyModel {
            inner: run(py, move || m.model(&options))?,
        })
    }
}

/// The correspondence optimization by minimum description length.
#[pyfunction]
#[pyo3(signature = (population, formulation, method, points, landmarks, reparam_coefficients, reparam_degree, lambda_cut, max_iterations, progress, search, restarts))]
#[allow(clippy::too_many_arguments)]
fn optimize(
    py: Python<'_>,
    population: &PyPopulation,
    formulation: &str,
    method: Option<&str>,
    points: Option<usize>,
    landmarks: Option<usize>,
    reparam_coefficients: usize,
    reparam_degree: usize,
    lambda_cut: Option<f64>,
    max_iterations: Option<usize>,
    progress: bool,
    search: &str,
    restarts: usize,
) -> PyResult<PyObject> {
    let defaults = OptimizeOptions::default();
    let search = match search {
        "local" => splinessm::Search::Local,
        "elastic" => splinessm::Search::Elastic,
        "global" => splinessm::Search::Global { restarts },
        s => {
            return Err(PyValueError::new_err(format!(
                "search {s:?}: expected \"elastic\", \"local\" or \"global\""
            )))
        }
    };
    let options = OptimizeOptions {
        formulation: self::formulation(formulation)?,
        method: match method {
            None => None,
            Some("gauss") => Some(OptimizeMethod::Gauss),
            Some("midpoint") => Some(OptimizeMethod::Midpoint),
            Some(m) => {
                return Err(PyValueError::new_err(format!(
                    "method {m:?}: expected \"gauss\", \"midpoint\" or None"
                )))
            }
        },
        points,
        landmarks: landmarks.unwrap_or(defaults.landmarks),
        reparam_coefficients,
        reparam_degree,
        lambda_cut,
        max_iterations: max_iterations.unwrap_or(defaults.max_iterations),
        search,
        ..defaults
    };
    let pop = population.inner.clone();
    let done = run(py, move || {
        let mut last = std::time::Instant::now();
        let mut callback = |r: &splinessm::Record| {
            // Between iterations: a pending signal (Ctrl-C) stops the optimization.
            let signal = Python::with_gil(|py| py.check_signals());
            if let Err(e) = signal {
                if let Ok(mut p) = PENDING.lock() {
                    *p = Some(e);
                }
                if progress {
                    eprintln!();
                }
                resume_unwind(Box::new(Interrupted));
            }
            if progress && (r.iteration == 0 || last.elapsed().as_secs_f64() >= 0.5) {
                last = std::time::Instant::now();
                eprint!(
                    "\roptimize: iteration {:>5}  description length {:.6e}  |gradient| {:.3e}  {:.1} s",
                    r.iteration, r.value, r.gradient_norm, r.seconds
                );
            }
        };
        let result = splinessm::optimize(&pop, &options, &mut callback);
        if progress {
            eprintln!();
        }
        result
    })?;
    let out = PyDict::new(py);
    out.set_item("population", PyPopulation::new(done.population.clone()))?;
    let history = PyDict::new(py);
    let column = |f: &dyn Fn(&splinessm::Record) -> f64| -> Vec<f64> {
        done.history.iter().map(f).collect()
    };
    history.set_item(
        "iteration",
        PyArray1::from_vec(
            py,
            done.history
                .iter()
                .map(|r| r.iteration as i64)
                .collect::<Vec<_>>(),
        ),
    )?;
    history.set_item(
        "description_length",
        PyArray1::from_vec(py, column(&|r| r.value)),
    )?;
    history.set_item(
        "gradient_norm",
        PyArray1::from_vec(py, column(&|r| r.gradient_norm)),
    )?;
    history.set_item("seconds", PyArray1::from_vec(py, column(&|r| r.seconds)))?;
    out.set_item("history", history)?;
    let report = serde_json::to_value(&done.report).map_err(|e| invalid(e.to_string()))?;
    out.set_item("report", json_to_py(py, &report)?)?;
    Ok(out.into_any().unbind())
}

/// Compactness, generalization and specificity (as `splinessm evaluate --json`).
#[pyfunction]
#[pyo3(signature = (population, landmarks, samples, seed, weights, modes))]
fn evaluate(
    py: Python<'_>,
    population: &PyPopulation,
    landmarks: Option<usize>,
    samples: usize,
    seed: u64,
    weights: &str,
    modes: Option<usize>,
) -> PyResult<PyObject> {
    let weighting = match weights {
        "uniform" => Weighting::Uniform,
        "arclength" => Weighting::ArcLength,
        w => {
            return Err(PyValueError::new_err(format!(
                "weights {w:?}: expected \"uniform\" or \"arclength\""
            )))
        }
    };
    let options = EvaluateOptions {
        landmarks,
        weighting,
        quality: QualityOptions {
            samples,
            seed,
            max_modes: modes,
        },
        align: None,
    };
    let pop = population.inner.clone();
    let evaluation = run(py, move || splinessm::evaluate(&pop, &options))?;
    let value = serde_json::to_value(&evaluation).map_err(|e| invalid(e.to_string()))?;
    json_to_py(py, &value)
}

/// The defaults of the library, for the Python layer's signatures and tests.
#[pyfunction]
fn defaults(py: Python<'_>) -> PyResult<PyObject> {
    let d = PyDict::new(py);
    let o = OptimizeOptions::default();
    d.set_item("landmarks", o.landmarks)?;
    d.set_item("reparam_coefficients", o.reparam_coefficients)?;
    d.set_item("reparam_degree", o.reparam_degree)?;
    d.set_item("max_iterations", o.max_iterations)?;
    d.set_item("evaluate_landmarks", splinessm::DEFAULT_LANDMARKS)?;
    d.set_item("evaluate_samples", splinessm::DEFAULT_SAMPLES)?;
    d.set_item("evaluate_seed", splinessm::DEFAULT_SEED)?;
    let f = FitOptions::default();
    d.set_item("fit_degree", f.degree)?;
    d.set_item("fit_control_points", f.n_control)?;
    d.set_item(
        "fit_parameterization",
        match f.parameterization {
            Parameterization::Uniform => "uniform",
            Parameterization::ChordLength => "chord",
            Parameterization::Centripetal => "centripetal",
        },
    )?;
    d.set_item(
        "fit_knots",
        match f.knots {
            KnotPlacement::Uniform => "uniform",
            KnotPlacement::Average => "average",
        },
    )?;
    d.set_item("version", env!("CARGO_PKG_VERSION"))?;
    Ok(d.into_any().unbind())
}

/// The compiled part of the `splinessm` package.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("Error", m.py().get_type::<Error>())?;
    m.add_class::<PyPopulation>()?;
    m.add_class::<PyModel>()?;
    m.add_class::<PyMoments>()?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(curves, m)?)?;
    m.add_function(wrap_pyfunction!(points, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(align, m)?)?;
    m.add_function(wrap_pyfunction!(covariance, m)?)?;
    m.add_function(wrap_pyfunction!(optimize, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(defaults, m)?)?;
    Ok(())
}
