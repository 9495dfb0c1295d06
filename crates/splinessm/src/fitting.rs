//! Least-squares B-spline fits of point data (Sec. 6.1 of the paper): a curve per point
//! list, a surface per grid, or a closed curve per outline ([`fit_closed`]), with every
//! shape's fitting error and a diagnosis of fits that swing between the points.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use splinessm_fit::{
    fit_closed_curve, fit_curve, fit_surface, FitError, Residuals, SurfaceFitOptions,
};
pub use splinessm_fit::{CurveFitOptions as FitOptions, KnotPlacement, Parameterization};

use crate::error::{Error, Result};
use crate::population::{ClosedShape, CurveShape, PointShape, Population, ShapeId, SurfaceShape};
use crate::Orientation;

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
    /// Whether the shape's last point repeated its first and was dropped before a closed
    /// fit (`points` does not count it). Always false for open curves and surfaces.
    #[serde(default)]
    pub dropped_last_point: bool,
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
    /// Whether the shapes were fitted as closed curves ([`fit_closed`]).
    pub closed: bool,
    /// The closed outlines reversed to the others' orientation ([`fit_closed_with`]).
    pub reversed: Vec<usize>,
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

/// What one shape's fit reports, whatever was fitted.
struct Measured {
    residuals: Residuals,
    worst: serde_json::Value,
    condition: f64,
    between: f64,
    dropped_last_point: bool,
}

fn shape_fit(index: usize, shape: &PointShape, m: Measured) -> ShapeFit {
    let Measured {
        residuals,
        worst,
        condition,
        between,
        dropped_last_point,
    } = m;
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
        dropped_last_point,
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
    fit_points(points, options, false)
}

/// Least-squares fits of closed B-spline curves on periodic uniform knots (no smoothing
/// term) to every point list of a points population, each an outline gone round once, in
/// parallel: a [`Population::Closed`] (`splinessm fit --closed`).
///
/// The data parameters count the closing chord from the last point back to the first
/// ([`splinessm_fit::closed_parameters`]); a last point that repeats the first is dropped
/// and reported ([`ShapeFit::dropped_last_point`]). `options.knots` must be
/// [`KnotPlacement::Uniform`] and `options.interpolate_ends` false.
///
/// # Errors
/// As [`fit`], and [`Error::Invalid`] for grids (a closed fit makes curves);
/// [`Error::Fit`] for averaged knots or end interpolation, naming the first shape.
///
/// ```
/// use splinessm::{fit_closed, FitOptions, PointShape, Population};
/// // Two ellipses of 60 points each.
/// let outline = |r: f64| -> Vec<Vec<f64>> {
///     (0..60)
///         .map(|j| { let a = j as f64 / 60.0 * std::f64::consts::TAU; vec![r * a.cos(), a.sin()] })
///         .collect()
/// };
/// let shape = |name: &str, r: f64| PointShape { name: Some(name.into()), points: outline(r), grid: None };
/// let points = Population::Points(vec![shape("a", 1.0), shape("b", 1.5)]);
/// let fitted = fit_closed(&points, &FitOptions { n_control: 12, ..FitOptions::default() })?;
/// assert!(matches!(fitted.population, Population::Closed(_)) && fitted.closed);
/// // Within 0.5 % of the shape's size at every point.
/// assert!(fitted.shapes.iter().all(|s| s.max < 0.005 * s.size), "{:?}", fitted.summary);
/// # Ok::<(), splinessm::Error>(())
/// ```
pub fn fit_closed(points: &Population, options: &FitOptions) -> Result<Fitted> {
    fit_closed_with(points, options, Orientation::Unify)
}

/// [`fit_closed`], with the outlines that run the other way round from the rest reversed
/// to one orientation ([`Orientation::Unify`], exact: [`splinessm_geometry::ClosedCurve::reversed`];
/// named in [`Fitted::reversed`] and [`Fitted::warnings`]) or refused
/// ([`Orientation::Keep`]).
///
/// # Errors
/// As [`fit_closed`]; [`Error::Covariance`] for outlines of both orientations under
/// [`Orientation::Keep`].
pub fn fit_closed_with(
    points: &Population,
    options: &FitOptions,
    orientation: Orientation,
) -> Result<Fitted> {
    let mut fitted = fit_points(points, options, true)?;
    if let Population::Closed(shapes) = &fitted.population {
        let curves = shapes.iter().map(|s| s.curve.clone()).collect();
        let (curves, reversed) = splinessm_covariance::closed_start::orient(curves, orientation)?;
        let shapes = shapes
            .iter()
            .zip(curves)
            .map(|(s, curve)| ClosedShape {
                name: s.name.clone(),
                curve,
                reparam: None,
            })
            .collect();
        fitted.population = Population::Closed(shapes);
        fitted.reversed = reversed;
    }
    Ok(fitted)
}

/// Fits every shape of `shapes` by `fit_one` in parallel; the error is that of the first
/// shape (in shape order) that fails, every run.
fn fit_each<T: Send>(
    shapes: &[PointShape],
    fit_one: impl Fn(&PointShape) -> Result<T, FitError> + Sync,
) -> Result<Vec<T>> {
    let id = |i: usize| ShapeId::new(i, shapes[i].name.as_deref());
    shapes
        .par_iter()
        .enumerate()
        .map(|(i, s)| {
            fit_one(s).map_err(|source| Error::Fit {
                shape: Box::new(id(i)),
                source: Box::new(source),
            })
        })
        .collect::<Vec<_>>()
        .into_iter()
        .collect()
}

/// The reports of `fits` (one per shape) by `measure`.
fn reports<T>(
    shapes: &[PointShape],
    fits: &[T],
    measure: impl Fn(&PointShape, &T) -> Measured,
) -> Vec<ShapeFit> {
    fits.iter()
        .zip(shapes)
        .enumerate()
        .map(|(i, (f, s))| shape_fit(i, s, measure(s, f)))
        .collect()
}

/// [`fit`] (`closed` false) and [`fit_closed`].
fn fit_points(points: &Population, options: &FitOptions, closed: bool) -> Result<Fitted> {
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
    if closed && grids != 0 {
        let i = shapes.iter().position(|s| s.grid.is_some()).unwrap_or(0);
        return Err(Error::Invalid(format!(
            "{} is a grid: a closed fit makes closed curves of point lists (fit grids \
             without --closed)",
            id(i)
        )));
    }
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
    let (population, fits) = if closed {
        let fits = fit_each(shapes, |s| fit_closed_curve(&s.points, options))?;
        let report = reports(shapes, &fits, |_, f| Measured {
            residuals: f.residuals,
            worst: serde_json::json!(f.residuals.worst),
            condition: f.condition,
            between: f.between,
            dropped_last_point: f.dropped_last,
        });
        let curves = fits
            .into_iter()
            .zip(shapes)
            .map(|(f, s)| ClosedShape {
                name: s.name.clone(),
                curve: f.curve,
                reparam: None,
            })
            .collect();
        (Population::Closed(curves), report)
    } else if grids == 0 {
        let fits = fit_each(shapes, |s| fit_curve(&s.points, options))?;
        let report = reports(shapes, &fits, |_, f| Measured {
            residuals: f.residuals,
            worst: serde_json::json!(f.residuals.worst),
            condition: f.condition,
            between: f.between,
            dropped_last_point: false,
        });
        let curves = fits
            .into_iter()
            .zip(shapes)
            .map(|(f, s)| CurveShape::new(s.name.clone(), f.curve, None))
            .collect::<Result<_, _>>()?;
        (Population::Curves(curves), report)
    } else {
        let surface_options = SurfaceFitOptions::from(*options);
        let fits = fit_each(shapes, |s| {
            let (nu, nv) = s.grid.expect("all shapes are grids");
            fit_surface(&s.points, nu, nv, &surface_options)
        })?;
        let report = reports(shapes, &fits, |s, f| {
            let nv = s.grid.map_or(1, |g| g.1);
            let k = f.residuals.worst;
            Measured {
                residuals: f.residuals,
                worst: serde_json::json!([k / nv, k % nv]),
                condition: f.condition,
                between: f.between,
                dropped_last_point: false,
            }
        });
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
        closed,
        reversed: Vec::new(),
    })
}

impl Fitted {
    /// The fit report as JSON: the options, what each number means, the summary and every
    /// shape's fit (what `splinessm fit --report` writes).
    pub fn report_json(&self) -> serde_json::Value {
        let o = &self.options;
        serde_json::json!({
            "kind": self.kind(),
            "closed": self.closed,
            "degree": o.degree,
            "control_points": o.n_control,
            "parameterization": o.parameterization.name(),
            "knots": o.knots.name(),
            "interpolate_ends": o.interpolate_ends,
            "error": "distance |Q_j - S(t_j)| at the data parameters, in the data's units",
            "between": "largest distance from the fit, between consecutive points, to the data polygon (bilinear cells for grids; the closing segment from the last point to the first included for closed curves)",
            "size": "diagonal of the bounding box of the shape's points",
            "condition": "sigma_max / sigma_min of the least-squares matrix of the free control points",
            "summary": self.summary,
            "shapes": self.shapes,
        })
    }

    /// What the user should be told of the fit, one line each: fits that swing between the
    /// points (too many control points for them), and closed outlines reversed to one
    /// orientation.
    pub fn warnings(&self) -> Vec<String> {
        let fits = &self.shapes;
        let id = |i: usize| ShapeId::new(i, fits[i].name.as_deref());
        let condition = |c: Option<f64>| c.unwrap_or(f64::INFINITY);
        let mut out = Vec::new();
        let worst = fits
            .iter()
            .filter(|f| f.swings)
            .max_by(|a, b| (a.between / a.size).total_cmp(&(b.between / b.size)));
        if let Some(f) = worst {
            out.push(format!(
                "{} shape(s) swing between the points, the worst {}: {:.3e} from the data \
                 polygon (max error at the points {:.3e}, shape size {:.3e}, condition number \
                 {:.1e}): too many control points for the points; use fewer control points \
                 (--control-points, or --knots average)",
                self.summary.swinging_shapes,
                id(f.index),
                f.between,
                f.max,
                f.size,
                condition(f.condition)
            ));
        }
        out.extend(crate::align::reversal_note(
            &self.population,
            &self.reversed,
        ));
        out
    }

    /// `"curves"`, `"surfaces"` or `"closed"`.
    fn kind(&self) -> &'static str {
        match self.population {
            Population::Surfaces(_) => "surfaces",
            Population::Closed(_) => "closed",
            _ => "curves",
        }
    }

    /// One line on what was fitted.
    pub fn description(&self) -> String {
        let o = &self.options;
        if self.closed {
            return format!(
                "fitted {} closed curves: degree {}, {} control points, {} parameterization \
                 (the closing chord included), periodic uniform knots",
                self.population.len(),
                o.degree,
                o.n_control,
                o.parameterization.name(),
            );
        }
        let kind = self.kind();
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
