//! Least-squares B-spline fits of point data (Sec. 6.1 of the paper): a curve per point
//! list, a surface per grid, with every shape's fitting error and a diagnosis of fits that
//! swing between the points.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use splinessm_fit::{fit_curve, fit_surface, Residuals, SurfaceFitOptions};
pub use splinessm_fit::{CurveFitOptions as FitOptions, KnotPlacement, Parameterization};

use crate::error::{Error, Result};
use crate::population::{CurveShape, PointShape, Population, ShapeId, SurfaceShape};

/// A fit swings between the points when its distance from the data polygon between the
/// points exceeds this share of the shape's size (the diagonal of the points' bounding
/// box) and [`SWING_OVER_MAX`] times its largest residual.
pub const SWING_SHARE: f64 = 0.05;

/// See [`SWING_SHARE`].
pub const SWING_OVER_MAX: f64 = 2.0;

/// The fit of one shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShapeFit {
    /// Index of the shape.
    pub index: usize,
    /// Its name.
    pub name: Option<String>,
    /// Number of points fitted.
    pub points: usize,
    /// RMS of `|Q_j - S(t_j)|`, in the data's units.
    pub rms: f64,
    /// Largest `|Q_j - S(t_j)|`.
    pub max: f64,
    /// Where the largest error is: the point's index, or `[row, column]` in a grid.
    pub worst_point: serde_json::Value,
    /// Largest distance from the fit, between consecutive points, to the data polygon.
    pub between: f64,
    /// Diagonal of the bounding box of the shape's points.
    pub size: f64,
    /// Whether the fit swings between the points ([`SWING_SHARE`]).
    pub swings: bool,
    /// Condition number of the least-squares matrix of the free control points (`None`
    /// when infinite).
    pub condition: Option<f64>,
}

/// The shapes with the largest errors and condition number.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitSummary {
    /// Mean RMS error over the shapes.
    pub mean_rms: f64,
    /// Largest RMS error.
    pub max_rms: f64,
    /// Its shape.
    pub worst_rms_shape: usize,
    /// Largest error at a point.
    pub max: f64,
    /// Its shape.
    pub worst_max_shape: usize,
    /// Largest distance between the points.
    pub max_between: f64,
    /// Its shape.
    pub worst_between_shape: usize,
    /// Shapes whose fit swings.
    pub swinging_shapes: usize,
    /// Largest condition number (`None` when infinite).
    pub max_condition: Option<f64>,
    /// Its shape.
    pub worst_condition_shape: usize,
}

/// The fit of a population of point data.
#[derive(Debug, Clone, PartialEq)]
pub struct Fitted {
    /// The fitted curves or surfaces, with the names of the point sets.
    pub population: Population,
    /// Every shape's fit.
    pub shapes: Vec<ShapeFit>,
    /// The worst shapes.
    pub summary: FitSummary,
    /// The options used.
    pub options: FitOptions,
}

/// The diagonal of the bounding box of `points`.
fn size(points: &[Vec<f64>]) -> f64 {
    let dim = points.first().map_or(0, Vec::len);
    (0..dim)
        .map(|c| {
            let lo = points.iter().map(|p| p[c]).fold(f64::INFINITY, f64::min);
            let hi = points
                .iter()
                .map(|p| p[c])
                .fold(f64::NEG_INFINITY, f64::max);
            (hi - lo).powi(2)
        })
        .sum::<f64>()
        .sqrt()
}

fn shape_fit(
    index: usize,
    shape: &PointShape,
    residuals: Residuals,
    worst: serde_json::Value,
    condition: f64,
    between: f64,
) -> ShapeFit {
    let size = size(&shape.points);
    ShapeFit {
        index,
        name: shape.name.clone(),
        points: residuals.n_points,
        rms: residuals.rms,
        max: residuals.max,
        worst_point: worst,
        between,
        size,
        swings: between > SWING_SHARE * size && between > SWING_OVER_MAX * residuals.max,
        condition: condition.is_finite().then_some(condition),
    }
}

/// Index of the largest value.
fn argmax(values: impl Iterator<Item = f64>) -> usize {
    values
        .enumerate()
        .fold(
            (0, f64::MIN),
            |best, (i, v)| if v > best.1 { (i, v) } else { best },
        )
        .0
}

fn summary(fits: &[ShapeFit]) -> FitSummary {
    let condition = |f: &ShapeFit| f.condition.unwrap_or(f64::INFINITY);
    let worst_rms = argmax(fits.iter().map(|f| f.rms));
    let worst_max = argmax(fits.iter().map(|f| f.max));
    let worst_condition = argmax(fits.iter().map(condition));
    let worst_between = argmax(fits.iter().map(|f| f.between));
    FitSummary {
        mean_rms: fits.iter().map(|f| f.rms).sum::<f64>() / fits.len() as f64,
        max_rms: fits[worst_rms].rms,
        worst_rms_shape: worst_rms,
        max: fits[worst_max].max,
        worst_max_shape: worst_max,
        max_between: fits[worst_between].between,
        worst_between_shape: worst_between,
        swinging_shapes: fits.iter().filter(|f| f.swings).count(),
        max_condition: fits[worst_condition].condition,
        worst_condition_shape: worst_condition,
    }
}

/// Least-squares B-spline fits (no smoothing term) of every shape of a points population:
/// curves to point lists, surfaces to grids (`options` in both directions), in parallel.
///
/// # Errors
/// [`Error::Invalid`] for curves or surfaces, or a mix of lists and grids;
/// [`Error::Population`] for point sets that are not valid ([`Population::validate`]);
/// [`Error::Fit`] naming the first shape (in shape order) that cannot be fitted.
///
/// ```
/// use splinessm::{fit, sample, FitOptions, Scheme};
/// let curves = splinessm::example("line-bump", None)?;
/// let points = sample(&curves, Scheme::Uniform, 60)?;
/// let fitted = fit(&points, &FitOptions { n_control: 24, ..FitOptions::default() })?;
/// assert_eq!(fitted.population.len(), 4);
/// // Within 2 % of the shape's size at every point.
/// assert!(fitted.shapes.iter().all(|s| s.max < 0.02 * s.size), "{:?}", fitted.summary);
/// # Ok::<(), splinessm::Error>(())
/// ```
pub fn fit(points: &Population, options: &FitOptions) -> Result<Fitted> {
    let Population::Points(shapes) = points else {
        return Err(Error::Invalid(format!(
            "fitting needs point data, but the population holds {}s",
            points.kind().as_str()
        )));
    };
    // Each shape is fitted alone: grids of different layouts are fine.
    points.validate()?;
    let id = |i: usize| ShapeId::new(i, shapes[i].name.as_deref());
    let grids = shapes.iter().filter(|s| s.grid.is_some()).count();
    if grids != 0 && grids != shapes.len() {
        let i = shapes.iter().position(|s| s.grid.is_none()).unwrap_or(0);
        let j = shapes.iter().position(|s| s.grid.is_some()).unwrap_or(0);
        return Err(Error::Invalid(format!(
            "{} is a point list but {} is a grid: a fit needs all lists (curves) or all \
             grids (surfaces)",
            id(i),
            id(j)
        )));
    }
    let fail = |i: usize| {
        move |source: splinessm_fit::FitError| Error::Fit {
            shape: Box::new(id(i)),
            source: Box::new(source),
        }
    };
    let (population, fits) = if grids == 0 {
        let fits: Vec<_> = shapes
            .par_iter()
            .enumerate()
            .map(|(i, s)| fit_curve(&s.points, options).map_err(fail(i)))
            .collect::<Vec<_>>()
            .into_iter()
            // In shape order, so that the error reported is the first shape's, every run.
            .collect::<Result<_>>()?;
        let report: Vec<ShapeFit> = fits
            .iter()
            .zip(shapes)
            .enumerate()
            .map(|(i, (f, s))| {
                let worst = serde_json::json!(f.residuals.worst);
                shape_fit(i, s, f.residuals, worst, f.condition, f.between)
            })
            .collect();
        let curves = fits
            .into_iter()
            .zip(shapes)
            .map(|(f, s)| CurveShape::new(s.name.clone(), f.curve, None))
            .collect::<Result<_, _>>()?;
        (Population::Curves(curves), report)
    } else {
        let surface_options = SurfaceFitOptions::from(*options);
        let fits: Vec<_> = shapes
            .par_iter()
            .enumerate()
            .map(|(i, s)| {
                let (nu, nv) = s.grid.expect("all shapes are grids");
                fit_surface(&s.points, nu, nv, &surface_options).map_err(fail(i))
            })
            .collect::<Vec<_>>()
            .into_iter()
            .collect::<Result<_>>()?;
        let report: Vec<ShapeFit> = fits
            .iter()
            .zip(shapes)
            .enumerate()
            .map(|(i, (f, s))| {
                let nv = s.grid.map_or(1, |g| g.1);
                let k = f.residuals.worst;
                let worst = serde_json::json!([k / nv, k % nv]);
                shape_fit(i, s, f.residuals, worst, f.condition, f.between)
            })
            .collect();
        let surfaces = fits
            .into_iter()
            .zip(shapes)
            .map(|(f, s)| SurfaceShape::new(s.name.clone(), f.surface, None))
            .collect::<Result<_, _>>()?;
        (Population::Surfaces(surfaces), report)
    };
    Ok(Fitted {
        summary: summary(&fits),
        population,
        shapes: fits,
        options: *options,
    })
}

impl Fitted {
    /// The fit report as JSON: the options, what each number means, the summary and every
    /// shape's fit (what `splinessm fit --report` writes).
    pub fn report_json(&self) -> serde_json::Value {
        let o = &self.options;
        serde_json::json!({
            "kind": match self.population { Population::Surfaces(_) => "surfaces", _ => "curves" },
            "degree": o.degree,
            "control_points": o.n_control,
            "parameterization": o.parameterization.name(),
            "knots": o.knots.name(),
            "interpolate_ends": o.interpolate_ends,
            "error": "distance |Q_j - S(t_j)| at the data parameters, in the data's units",
            "between": "largest distance from the fit, between consecutive points, to the data polygon (bilinear cells for grids)",
            "size": "diagonal of the bounding box of the shape's points",
            "condition": "sigma_max / sigma_min of the least-squares matrix of the free control points",
            "summary": self.summary,
            "shapes": self.shapes,
        })
    }

    /// One line on what was fitted.
    pub fn description(&self) -> String {
        let o = &self.options;
        let kind = match self.population {
            Population::Surfaces(_) => "surfaces",
            _ => "curves",
        };
        let per = if kind == "surfaces" {
            " per direction"
        } else {
            ""
        };
        format!(
            "fitted {} {kind}: degree {}, {} control points{per}, {} parameterization, {} knots{}",
            self.population.len(),
            o.degree,
            o.n_control,
            o.parameterization.name(),
            o.knots.name(),
            if o.interpolate_ends {
                ", ends interpolated"
            } else {
                ""
            }
        )
    }
}
