//! Correspondence optimization by minimum description length (Sec. 5 of the paper,
//! eq. 47), with its defaults, landmarks and report.
//!
//! Every shape but the first gets a B-spline reparameterization `R_i` (eq. 31-34) chosen to
//! minimize the description length of the covariance of the shapes `S_i(R_i(u))`.

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use splinessm_covariance::Formulation;
use splinessm_geometry::{BSplineCurve, BSplineSurface, CurveReparam, SurfaceReparam};
use splinessm_mdl::{optimize_curves, optimize_surfaces, CurveOptions, Stopping};
pub use splinessm_mdl::{CurveOptimization, Integration, Record, SurfaceOptimization, Termination};

use crate::error::{Error, Result};
use crate::evaluate::{quality_of, weighting_name, Quality, QualityOptions, Weighting};
use crate::population::{CurveShape, PointShape, Population, SurfaceShape};
use splinessm_covariance::PointPopulation;

/// Most landmarks per direction on a surface (`N x N` per shape).
pub const MAX_SURFACE_LANDMARKS: usize = 64;

/// How the covariance's integral is evaluated during the optimization.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OptimizeMethod {
    /// Gauss-Legendre on the spans of the reparameterized shapes (eq. 45).
    Gauss,
    /// The landmarks at the mid-points (eq. 26, 28), as in the paper's Sec. 6.4.
    Midpoint,
}

/// Options of [`optimize`], with the library's defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimizeOptions {
    /// The formulation (default II, eq. 12, which resists the collapse of landmarks).
    pub formulation: Formulation,
    /// The rule; `None` for Gauss on curves, mid-point landmarks on surfaces.
    pub method: Option<OptimizeMethod>,
    /// Gauss points per span; `None` for `p d + 1` (exact for formulation I, Table 2).
    pub points: Option<usize>,
    /// Landmarks per shape: the mid-point rule's `nP` and the landmarks reported (an
    /// `N x N` grid for surfaces, `N` at most [`MAX_SURFACE_LANDMARKS`]). Default 64.
    pub landmarks: usize,
    /// Coefficients `nb` of each reparameterization (per direction for surfaces). Default
    /// 16, as the paper's line-bump example.
    pub reparam_coefficients: usize,
    /// Degree `d` of the reparameterizations. Default 2.
    pub reparam_degree: usize,
    /// `lambda_cut` of eq. 47a in the shapes' units squared; `None` for
    /// `(0.002 s)^2`, `s` the RMS radius of the mean shape.
    pub lambda_cut: Option<f64>,
    /// Most iterations. Default 3000.
    pub max_iterations: usize,
}

impl Default for OptimizeOptions {
    fn default() -> Self {
        Self {
            formulation: Formulation::II,
            method: None,
            points: None,
            landmarks: 64,
            reparam_coefficients: 16,
            reparam_degree: 2,
            lambda_cut: None,
            max_iterations: 3000,
        }
    }
}

impl OptimizeOptions {
    /// The optimizer's options for shapes of degree `p` (surfaces: `surfaces`).
    fn curve_options(&self, p: usize, surfaces: bool) -> CurveOptions {
        let method = self.method.unwrap_or(if surfaces {
            OptimizeMethod::Midpoint
        } else {
            OptimizeMethod::Gauss
        });
        let integration = match method {
            // The default is kept in 1..=64; a count given outside is refused by the
            // optimizer.
            OptimizeMethod::Gauss => Integration::Gauss(self.points.unwrap_or_else(|| {
                p.saturating_mul(self.reparam_degree)
                    .saturating_add(1)
                    .clamp(1, splinessm_geometry::quadrature::MAX_GAUSS_POINTS)
            })),
            OptimizeMethod::Midpoint => Integration::Midpoint(self.landmarks),
        };
        CurveOptions {
            formulation: self.formulation,
            integration,
            reparam_degree: self.reparam_degree,
            reparam_coefficients: self.reparam_coefficients,
            lambda_cut: self.lambda_cut,
            stopping: Stopping {
                max_iterations: self.max_iterations,
                ..Stopping::default()
            },
            memory: 10,
        }
    }
}

/// The optimizer's own outcome, by kind of shape.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// Curves.
    Curves(CurveOptimization),
    /// Surfaces.
    Surfaces(SurfaceOptimization),
}

/// The quality measures of a model before and after.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BeforeAfter<T> {
    /// At the initial correspondence.
    pub before: T,
    /// At the optimized one.
    pub after: T,
}

/// What `report.json` holds: how the optimization ran and what it achieved, with the
/// quality of the landmark models before and after.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimizationReport {
    /// The population's file, when it came from one.
    pub population: Option<String>,
    /// Number of shapes.
    pub n_shapes: usize,
    /// `I` or `II`.
    pub formulation: String,
    /// `gauss` or `midpoint`.
    pub method: String,
    /// Gauss points per span, or mid-point landmarks.
    pub points: usize,
    /// `d` (curves) or `[d, d]` (surfaces).
    pub reparam_degree: Value,
    /// `nb` (curves) or `[nb, nb]` (surfaces).
    pub reparam_coefficients: Value,
    /// `lambda_cut` used.
    pub lambda_cut: f64,
    /// Description length at the start (eq. 47a).
    pub initial_description_length: f64,
    /// Description length at the end.
    pub final_description_length: f64,
    /// Iterations done.
    pub iterations: usize,
    /// Why it stopped.
    pub termination: String,
    /// Wall time of the optimization, in seconds.
    pub wall_seconds: f64,
    /// Eigenvalues at the start.
    pub eigenvalues_before: Vec<f64>,
    /// Eigenvalues at the end.
    pub eigenvalues_after: Vec<f64>,
    /// Landmarks per shape: `N` (curves) or `[N, N]` (surfaces).
    pub landmarks: Value,
    /// The landmark weighting of the quality measures (`uniform`, `arclength`, `area`).
    pub quality_weighting: String,
    /// Compactness before and after.
    pub compactness: BeforeAfter<Vec<crate::evaluate::Measure>>,
    /// Generalization before and after.
    pub generalization: BeforeAfter<Vec<crate::evaluate::Measure>>,
    /// Specificity before and after.
    pub specificity: BeforeAfter<Vec<crate::evaluate::Measure>>,
}

/// The result of [`optimize`].
#[derive(Debug, Clone)]
pub struct Optimized {
    /// The population with every shape's optimized reparameterization, names kept.
    pub population: Population,
    /// One record per iteration (iteration, description length, gradient norm, seconds).
    pub history: Vec<Record>,
    /// The report.
    pub report: OptimizationReport,
    /// The landmarks at the initial correspondence, per shape.
    pub landmarks_before: Vec<Vec<Vec<f64>>>,
    /// The landmarks at the optimized correspondence.
    pub landmarks_after: Vec<Vec<Vec<f64>>>,
    /// The landmark grid, for surfaces.
    pub grid: Option<(usize, usize)>,
    /// Quality of the landmark models before and after.
    pub quality: BeforeAfter<Quality>,
    /// The optimizer's outcome.
    pub outcome: Outcome,
}

impl Optimized {
    /// `history.csv`: a header `iteration,description_length,gradient_norm,seconds` and one
    /// row per iteration.
    pub fn history_csv(&self) -> String {
        let mut out = String::from("iteration,description_length,gradient_norm,seconds\n");
        for r in &self.history {
            out.push_str(&format!(
                "{},{},{},{}\n",
                r.iteration, r.value, r.gradient_norm, r.seconds
            ));
        }
        out
    }

    /// The landmarks at the optimized correspondence as a points population, with the
    /// shapes' names (a grid for surfaces).
    pub fn landmarks(&self) -> Population {
        Population::Points(
            crate::population::names(&self.population)
                .into_iter()
                .zip(&self.landmarks_after)
                .map(|(name, pts)| PointShape {
                    name,
                    points: pts.clone(),
                    grid: self.grid,
                })
                .collect(),
        )
    }

    /// Writes `optimized.json` (the population with its reparameterizations),
    /// `history.csv`, `landmarks.json` and `report.json` (pretty JSON, keys in alphabetical
    /// order) into `dir`, each atomically. The figures are
    /// [`crate::optimization_figures`].
    ///
    /// # Errors
    /// [`Error::Io`] naming the file, or [`Error::Population`], when a file cannot be
    /// written.
    pub fn write_files(&self, dir: &std::path::Path) -> Result<()> {
        let atomic = |name: &str, bytes: &[u8]| crate::error::write_file(&dir.join(name), bytes);
        atomic(
            "optimized.json",
            splinessm_io::write_population(&self.population)?.as_bytes(),
        )?;
        atomic("history.csv", self.history_csv().as_bytes())?;
        atomic(
            "landmarks.json",
            splinessm_io::write_population(&self.landmarks())?.as_bytes(),
        )?;
        let mut report = serde_json::to_string_pretty(&serde_json::to_value(&self.report)?)?;
        report.push('\n');
        atomic("report.json", report.as_bytes())?;
        Ok(())
    }
}

/// What the report needs of an optimizer's outcome, whatever the kind of shape.
struct Run<'a> {
    history: &'a [Record],
    lambda_cut: f64,
    initial: &'a splinessm_mdl::Evaluation,
    last: &'a splinessm_mdl::Evaluation,
    termination: Termination,
    seconds: f64,
    n_shapes: usize,
}

impl<'a> Run<'a> {
    fn of<R>(o: &'a splinessm_mdl::Optimization<R>) -> Self {
        Self {
            history: &o.history,
            lambda_cut: o.lambda_cut,
            initial: &o.initial,
            last: &o.last,
            termination: o.termination,
            seconds: o.seconds,
            n_shapes: o.reparams.len(),
        }
    }
}

/// `N` landmarks `S_i(R_i(u_j))`, `u_j = (j + 1/2) / N`, of each curve.
fn curve_landmarks(
    curves: &[BSplineCurve],
    reparams: &[CurveReparam],
    n: usize,
) -> Vec<Vec<Vec<f64>>> {
    curves
        .iter()
        .zip(reparams)
        .map(|(c, r)| {
            (0..n)
                .map(|j| c.point(r.eval((j as f64 + 0.5) / n as f64)))
                .collect()
        })
        .collect()
}

/// `N x N` landmarks of each surface, u-major.
fn surface_landmarks(
    surfaces: &[BSplineSurface],
    reparams: &[&SurfaceReparam],
    n: usize,
) -> Vec<Vec<Vec<f64>>> {
    let t = |j: usize| (j as f64 + 0.5) / n as f64;
    surfaces
        .iter()
        .zip(reparams)
        .map(|(s, r)| {
            (0..n)
                .flat_map(|a| (0..n).map(move |b| (t(a), t(b))))
                .map(|(u, v)| {
                    let [x, y] = r.eval(u, v);
                    s.point(x, y)
                })
                .collect()
        })
        .collect()
}

/// The quality of the landmark model of `points` (one list per shape).
fn landmark_quality(
    points: &[Vec<Vec<f64>>],
    grid: Option<(usize, usize)>,
    weighting: Weighting,
) -> Result<Quality> {
    let dim = points[0][0].len();
    let pop = PointPopulation::try_new(dim, points.iter().map(|s| s.concat()).collect(), grid)?;
    quality_of(&pop, weighting, &QualityOptions::default())
}

/// Optimizes the correspondence of a curve or surface population by minimum description
/// length, calling `progress` after every iteration. Reparameterizations already in the
/// population are replaced: the optimization starts from the identity.
///
/// # Errors
/// [`Error::Invalid`] for points or sizes beyond the library's limits;
/// [`Error::Optimize`] for options the optimizer refuses.
///
/// ```
/// use splinessm::{optimize, OptimizeOptions};
/// let pop = splinessm::example("line-bump", None)?;
/// let options = OptimizeOptions { landmarks: 19, max_iterations: 30, ..Default::default() };
/// let done = optimize(&pop, &options, &mut |_| {})?;
/// assert!(done.report.final_description_length <= done.report.initial_description_length);
/// assert_eq!(done.population.len(), 4);
/// # Ok::<(), splinessm::Error>(())
/// ```
pub fn optimize(
    population: &Population,
    options: &OptimizeOptions,
    progress: &mut dyn FnMut(&Record),
) -> Result<Optimized> {
    if options.landmarks < 2 {
        return Err(Error::Invalid(
            "the number of landmarks must be at least 2".into(),
        ));
    }
    crate::population::check(population)?;
    let n = options.landmarks;
    let (optimized, before, after, grid, outcome, curve_options, sizes) = match population {
        Population::Points(_) => {
            return Err(Error::Invalid(
                "the optimization needs curves or surfaces: fit the points first".into(),
            ))
        }
        Population::Closed(_) => {
            return Err(Error::Invalid(
                "the optimization of closed curves (a free start point per shape) is not \
                 available: sample them with a common start point and build the model of the \
                 points"
                    .into(),
            ))
        }
        Population::Curves(shapes) => {
            crate::population::check_samples(n, population)?;
            let curves: Vec<BSplineCurve> = shapes.iter().map(|s| s.curve.clone()).collect();
            let p = curves.iter().map(BSplineCurve::degree).max().unwrap_or(1);
            let curve_options = options.curve_options(p, false);
            let result = optimize_curves(curves.clone(), &curve_options, progress)?;
            let optimized = Population::Curves(
                shapes
                    .iter()
                    .zip(&result.reparams)
                    .map(|(s, r)| CurveShape::new(s.name.clone(), s.curve.clone(), Some(r.clone())))
                    .collect::<Result<_, _>>()?,
            );
            let identity = vec![CurveReparam::identity(1, 2)?; curves.len()];
            let before = curve_landmarks(&curves, &identity, n);
            let after = curve_landmarks(&curves, &result.reparams, n);
            let (d, nb) = (options.reparam_degree, options.reparam_coefficients);
            let sizes = (json!(d), json!(nb), json!(n));
            (
                optimized,
                before,
                after,
                None,
                Outcome::Curves(result),
                curve_options,
                sizes,
            )
        }
        Population::Surfaces(shapes) => {
            if n > MAX_SURFACE_LANDMARKS {
                return Err(Error::Invalid(format!(
                    "{n} landmarks: surfaces take at most {MAX_SURFACE_LANDMARKS} (an N x N \
                     grid of landmarks per surface)"
                )));
            }
            let surfaces: Vec<BSplineSurface> = shapes.iter().map(|s| s.surface.clone()).collect();
            let p = surfaces
                .iter()
                .map(|s| s.degree().0.max(s.degree().1))
                .max()
                .unwrap_or(1);
            let curve_options = options.curve_options(p, true);
            let result = optimize_surfaces(surfaces.clone(), &curve_options, progress)?;
            let optimized = Population::Surfaces(
                shapes
                    .iter()
                    .zip(&result.reparams)
                    .map(|(s, r)| {
                        SurfaceShape::new(s.name.clone(), s.surface.clone(), Some(r.clone()))
                    })
                    .collect::<Result<_, _>>()?,
            );
            let identity = vec![&result.reparams[0]; surfaces.len()];
            let before = surface_landmarks(&surfaces, &identity, n);
            let after =
                surface_landmarks(&surfaces, &result.reparams.iter().collect::<Vec<_>>(), n);
            let (d, nb) = (options.reparam_degree, options.reparam_coefficients);
            let sizes = (json!([d, d]), json!([nb, nb]), json!([n, n]));
            (
                optimized,
                before,
                after,
                Some((n, n)),
                Outcome::Surfaces(result),
                curve_options,
                sizes,
            )
        }
    };
    let (weighting, weighting_label) = match (options.formulation, grid) {
        (Formulation::I, _) => (Weighting::Uniform, "uniform"),
        (Formulation::II, None) => (Weighting::ArcLength, weighting_name(Weighting::ArcLength)),
        (Formulation::II, Some(_)) => (Weighting::ArcLength, "area"),
    };
    let quality = BeforeAfter {
        before: landmark_quality(&before, grid, weighting)?,
        after: landmark_quality(&after, grid, weighting)?,
    };
    let run = match &outcome {
        Outcome::Curves(o) => Run::of(o),
        Outcome::Surfaces(o) => Run::of(o),
    };
    let (history, lambda_cut, initial, last, termination, seconds, n_shapes) = (
        run.history.to_vec(),
        run.lambda_cut,
        run.initial,
        run.last,
        run.termination,
        run.seconds,
        run.n_shapes,
    );
    let report = OptimizationReport {
        population: None,
        n_shapes,
        formulation: crate::covariance::formulation_name(options.formulation).into(),
        method: match curve_options.integration {
            Integration::Gauss(_) => "gauss",
            Integration::Midpoint(_) => "midpoint",
            Integration::Adaptive { .. } => "gauss-adaptive",
        }
        .into(),
        // The error-controlled rule has pieces, not a count per span: 0.
        points: curve_options.integration.points().unwrap_or(0),
        reparam_degree: sizes.0,
        reparam_coefficients: sizes.1,
        lambda_cut,
        initial_description_length: initial.description_length,
        final_description_length: last.description_length,
        iterations: history.len().saturating_sub(1),
        termination: termination.describe().into(),
        wall_seconds: seconds,
        eigenvalues_before: initial.eigenvalues.clone(),
        eigenvalues_after: last.eigenvalues.clone(),
        landmarks: sizes.2,
        quality_weighting: weighting_label.into(),
        compactness: BeforeAfter {
            before: quality.before.compactness.clone(),
            after: quality.after.compactness.clone(),
        },
        generalization: BeforeAfter {
            before: quality.before.generalization.clone(),
            after: quality.after.generalization.clone(),
        },
        specificity: BeforeAfter {
            before: quality.before.specificity.clone(),
            after: quality.after.specificity.clone(),
        },
    };
    Ok(Optimized {
        population: optimized,
        history,
        report,
        landmarks_before: before,
        landmarks_after: after,
        grid,
        quality,
        outcome,
    })
}
