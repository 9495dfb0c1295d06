//! `splinessm fit`: least-squares B-spline fits of point data (Li & Qian, Sec. 6.1;
//! `splinessm-fit`), written as a curve population (a surface population for point grids).
//!
//! The input is point data in any format `splinessm` reads: a points population file, a
//! numpy `.npy` array `(nS, nP, d)` / `(nS, nu, nv, d)`, or a `.csv` landmark table. The
//! defaults (`--parameterization chord --knots uniform`, free ends) solve exactly the
//! textbook problem `min sum_j |Q_j - S(t_j)|^2`, with no smoothing term.
//!
//! The fitting error of every shape (RMS and maximum of `|Q_j - S(t_j)|`, in the data's
//! units) goes to standard error as a table, or as a summary for more than
//! [`TABLE_UP_TO`] shapes; `--report FILE.json` writes all of it.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::ValueEnum;
use rayon::prelude::*;
use serde_json::{json, Value};
use splinessm_fit::{
    fit_curve, fit_surface, CurveFitOptions, KnotPlacement, Parameterization, Residuals,
    SurfaceFitOptions,
};
use splinessm_io::{
    write_population_to, CurveShape, PointShape, Population, ShapeId, SurfaceShape,
};

use crate::convert::ThreadsArgs;
use crate::input;
use crate::output::OutputArgs;

/// Shapes up to which the fitting errors are printed one line per shape.
pub const TABLE_UP_TO: usize = 20;

/// Arguments of `splinessm fit`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Point data: a points population file (.json), a numpy array (.npy) of shape
    /// (shapes, points, dim) or (shapes, nu, nv, dim), or a CSV table (.csv) of rows
    /// shape,x,y[,z].
    #[arg(value_name = "POINTS")]
    points: PathBuf,
    /// Degree of the fitted B-splines (both directions for grids).
    #[arg(long, default_value_t = 3, value_name = "P")]
    degree: usize,
    /// Control points of each fitted B-spline (per direction for grids).
    #[arg(long = "control-points", default_value_t = 10, value_name = "N")]
    control_points: usize,
    /// Data parameters: equidistant, chord length (Fig. 4(c)), or centripetal (Fig. 4(d)).
    #[arg(long, value_enum, default_value_t = ParameterizationArg::Chord)]
    parameterization: ParameterizationArg,
    /// Interior knots: uniform j/(n-p), or averaged from the data parameters (The NURBS
    /// Book eq. 9.68-9.69).
    #[arg(long, value_enum, default_value_t = KnotsArg::Uniform)]
    knots: KnotsArg,
    /// Pass exactly through the first and the last point of every shape (the corners of a
    /// grid).
    #[arg(long)]
    interpolate_ends: bool,
    /// Also write every shape's fitting error (RMS, max, worst point) to this JSON file.
    #[arg(long, value_name = "FILE.json")]
    report: Option<PathBuf>,
    #[command(flatten)]
    threads: ThreadsArgs,
    #[command(flatten)]
    output: OutputArgs,
}

/// `--parameterization`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ParameterizationArg {
    /// Equidistant: t_j = j / m.
    Uniform,
    /// Chord length: Δt_j ∝ |Q_j - Q_{j-1}|.
    Chord,
    /// Centripetal: Δt_j ∝ sqrt|Q_j - Q_{j-1}|.
    Centripetal,
}

impl From<ParameterizationArg> for Parameterization {
    fn from(p: ParameterizationArg) -> Self {
        match p {
            ParameterizationArg::Uniform => Parameterization::Uniform,
            ParameterizationArg::Chord => Parameterization::ChordLength,
            ParameterizationArg::Centripetal => Parameterization::Centripetal,
        }
    }
}

/// `--knots`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum KnotsArg {
    /// Uniformly spaced interior knots.
    Uniform,
    /// Averaged from the data parameters.
    Average,
}

impl From<KnotsArg> for KnotPlacement {
    fn from(k: KnotsArg) -> Self {
        match k {
            KnotsArg::Uniform => KnotPlacement::Uniform,
            KnotsArg::Average => KnotPlacement::Average,
        }
    }
}

/// A fit swings between the points when its distance from the data polygon between the
/// points ([`splinessm_fit::CurveFit::between`]) exceeds this share of the shape's size
/// (the diagonal of the points' bounding box) and [`SWING_OVER_MAX`] times its largest
/// residual; such fits get a warning.
pub const SWING_SHARE: f64 = 0.05;

/// See [`SWING_SHARE`].
pub const SWING_OVER_MAX: f64 = 2.0;

/// The fit of one shape: its residuals, where its worst point is (`17` or `[2, 5]`), the
/// condition number of its least-squares problem, its largest distance from the data
/// between the points, and the size of its data.
struct Fitted {
    residuals: Residuals,
    worst: Value,
    condition: f64,
    between: f64,
    size: f64,
}

impl Fitted {
    /// Whether the fit swings between the points (see [`SWING_SHARE`]).
    fn swings(&self) -> bool {
        self.between > SWING_SHARE * self.size && self.between > SWING_OVER_MAX * self.residuals.max
    }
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

/// Runs `splinessm fit`.
pub fn run(args: Args) -> Result<()> {
    args.threads.apply()?;
    let output = args.output.open()?;
    let report = match &args.report {
        Some(p) => Some(OutputArgs::to(p.clone(), args.output.force()).open()?),
        None => None,
    };
    let options = CurveFitOptions {
        degree: args.degree,
        n_control: args.control_points,
        parameterization: args.parameterization.into(),
        knots: args.knots.into(),
        interpolate_ends: args.interpolate_ends,
    };
    let Population::Points(shapes) = input::load_points(&args.points)? else {
        unreachable!("load_points returns point data only");
    };
    let (population, fits) = fit(&shapes, &options, &args.points.display().to_string())?;
    print_errors(&shapes, &fits, &population, &options);
    if let Some(report) = report {
        let value = report_json(&shapes, &fits, &population, &options);
        report
            .write_with(|w: &mut dyn Write| {
                serde_json::to_writer_pretty(&mut *w, &value)?;
                writeln!(w)?;
                Ok(())
            })
            .context("writing the report")?;
    }
    output.write_with(|out: &mut dyn Write| Ok(write_population_to(out, &population)?))
}

/// Fits every shape: curves to point lists, surfaces to grids. Errors are prefixed with
/// `source` (the input's path) and the shape.
fn fit(
    shapes: &[PointShape],
    options: &CurveFitOptions,
    source: &str,
) -> Result<(Population, Vec<Fitted>)> {
    let id = |i: usize| ShapeId::new(i, shapes[i].name.as_deref());
    let at = |i: usize| format!("{source}: {}", id(i));
    let grids = shapes.iter().filter(|s| s.grid.is_some()).count();
    if grids != 0 && grids != shapes.len() {
        let i = shapes.iter().position(|s| s.grid.is_none()).unwrap_or(0);
        let j = shapes.iter().position(|s| s.grid.is_some()).unwrap_or(0);
        bail!(
            "{source}: {} is a point list but {} is a grid: fit needs all lists (curves) or all \
             grids (surfaces)",
            id(i),
            id(j)
        );
    }
    if grids == 0 {
        let fits: Vec<_> = shapes
            .par_iter()
            .enumerate()
            .map(|(i, s)| fit_curve(&s.points, options).with_context(|| at(i)))
            .collect::<Vec<_>>()
            .into_iter()
            // In shape order, so that the error reported is the first shape's, every run.
            .collect::<Result<_>>()?;
        let report = fits
            .iter()
            .zip(shapes)
            .map(|(f, s)| Fitted {
                residuals: f.residuals,
                worst: json!(f.residuals.worst),
                condition: f.condition,
                between: f.between,
                size: size(&s.points),
            })
            .collect();
        let curves = fits
            .into_iter()
            .zip(shapes)
            .map(|(f, s)| CurveShape::new(s.name.clone(), f.curve, None))
            .collect::<Result<_, _>>()?;
        return Ok((Population::Curves(curves), report));
    }
    let surface_options = SurfaceFitOptions::from(*options);
    let fits: Vec<_> = shapes
        .par_iter()
        .enumerate()
        .map(|(i, s)| {
            let (nu, nv) = s.grid.expect("all shapes are grids");
            fit_surface(&s.points, nu, nv, &surface_options).with_context(|| at(i))
        })
        .collect::<Vec<_>>()
        .into_iter()
        .collect::<Result<_>>()?;
    let report = fits
        .iter()
        .zip(shapes)
        .map(|(f, s)| {
            let nv = s.grid.map_or(1, |g| g.1);
            let k = f.residuals.worst;
            Fitted {
                residuals: f.residuals,
                worst: json!([k / nv, k % nv]),
                condition: f.condition,
                between: f.between,
                size: size(&s.points),
            }
        })
        .collect();
    let surfaces = fits
        .into_iter()
        .zip(shapes)
        .map(|(f, s)| SurfaceShape::new(s.name.clone(), f.surface, None))
        .collect::<Result<_, _>>()?;
    Ok((Population::Surfaces(surfaces), report))
}

/// The shape's label in the table: its name, or `#index`.
fn label(shapes: &[PointShape], i: usize) -> String {
    shapes[i].name.clone().unwrap_or_else(|| format!("#{i}"))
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

/// One line on what was fitted.
fn what(population: &Population, options: &CurveFitOptions) -> String {
    let kind = match population {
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
        population.len(),
        options.degree,
        options.n_control,
        options.parameterization.name(),
        options.knots.name(),
        if options.interpolate_ends {
            ", ends interpolated"
        } else {
            ""
        }
    )
}

/// The fitting errors on standard error: a table, or a summary for many shapes, and a
/// warning for ill-conditioned fits.
fn print_errors(
    shapes: &[PointShape],
    fits: &[Fitted],
    population: &Population,
    options: &CurveFitOptions,
) {
    let id = |i: usize| ShapeId::new(i, shapes[i].name.as_deref());
    eprintln!("{}", what(population, options));
    if fits.len() <= TABLE_UP_TO {
        let width = (0..shapes.len())
            .map(|i| label(shapes, i).chars().count())
            .max()
            .unwrap_or(5)
            .max(5);
        eprintln!(
            "{:<width$}  {:>6}  {:>10}  {:>10}  {:>10}  {:>9}  at point",
            "shape", "points", "RMS", "max", "between", "condition"
        );
        for (i, f) in fits.iter().enumerate() {
            let r = &f.residuals;
            eprintln!(
                "{:<width$}  {:>6}  {:>10.3e}  {:>10.3e}  {:>10.3e}  {:>9.1e}  {}",
                label(shapes, i),
                r.n_points,
                r.rms,
                r.max,
                f.between,
                f.condition,
                f.worst
            );
        }
    } else {
        let s = summary(fits);
        eprintln!(
            "RMS error: mean {:.3e}, max {:.3e} ({}); max error {:.3e} ({}, point {}); \
             between the points {:.3e} ({}); largest condition number {:.1e} ({})",
            s.mean_rms,
            s.max_rms,
            id(s.worst_rms),
            s.max,
            id(s.worst_max),
            fits[s.worst_max].worst,
            s.between,
            id(s.worst_between),
            s.condition,
            id(s.worst_condition),
        );
    }
    let swinging: Vec<usize> = (0..fits.len()).filter(|&i| fits[i].swings()).collect();
    let worst = swinging.iter().copied().max_by(|&a, &b| {
        (fits[a].between / fits[a].size).total_cmp(&(fits[b].between / fits[b].size))
    });
    if let Some(i) = worst {
        eprintln!(
            "warning: {} shape(s) swing between the points, the worst {}: {:.3e} from the \
             data polygon (max error at the points {:.3e}, shape size {:.3e}, condition \
             number {:.1e}): too many control points for the points; use fewer \
             --control-points (or --knots average)",
            swinging.len(),
            id(i),
            fits[i].between,
            fits[i].residuals.max,
            fits[i].size,
            fits[i].condition
        );
    }
}

/// Mean and largest RMS, largest error and condition number, and the shapes they belong
/// to.
struct Summary {
    mean_rms: f64,
    max_rms: f64,
    worst_rms: usize,
    max: f64,
    worst_max: usize,
    condition: f64,
    worst_condition: usize,
    between: f64,
    worst_between: usize,
}

fn summary(fits: &[Fitted]) -> Summary {
    let worst_rms = argmax(fits.iter().map(|f| f.residuals.rms));
    let worst_max = argmax(fits.iter().map(|f| f.residuals.max));
    let worst_condition = argmax(fits.iter().map(|f| f.condition));
    let worst_between = argmax(fits.iter().map(|f| f.between));
    Summary {
        mean_rms: fits.iter().map(|f| f.residuals.rms).sum::<f64>() / fits.len() as f64,
        max_rms: fits[worst_rms].residuals.rms,
        worst_rms,
        max: fits[worst_max].residuals.max,
        worst_max,
        condition: fits[worst_condition].condition,
        worst_condition,
        between: fits[worst_between].between,
        worst_between,
    }
}

/// The `--report` JSON.
fn report_json(
    shapes: &[PointShape],
    fits: &[Fitted],
    population: &Population,
    options: &CurveFitOptions,
) -> Value {
    let s = summary(fits);
    let per_shape: Vec<Value> = fits
        .iter()
        .enumerate()
        .map(|(i, f)| {
            json!({
                "index": i,
                "name": shapes[i].name,
                "points": f.residuals.n_points,
                "rms": f.residuals.rms,
                "max": f.residuals.max,
                "worst_point": f.worst,
                "between": f.between,
                "size": f.size,
                "swings": f.swings(),
                "condition": finite_or_null(f.condition),
            })
        })
        .collect();
    json!({
        "kind": match population { Population::Surfaces(_) => "surfaces", _ => "curves" },
        "degree": options.degree,
        "control_points": options.n_control,
        "parameterization": options.parameterization.name(),
        "knots": options.knots.name(),
        "interpolate_ends": options.interpolate_ends,
        "error": "distance |Q_j - S(t_j)| at the data parameters, in the data's units",
        "between": "largest distance from the fit, between consecutive points, to the data polygon (bilinear cells for grids)",
        "size": "diagonal of the bounding box of the shape's points",
        "condition": "sigma_max / sigma_min of the least-squares matrix of the free control points",
        "summary": {
            "mean_rms": s.mean_rms,
            "max_rms": s.max_rms,
            "worst_rms_shape": s.worst_rms,
            "max": s.max,
            "worst_max_shape": s.worst_max,
            "max_between": s.between,
            "worst_between_shape": s.worst_between,
            "swinging_shapes": fits.iter().filter(|f| f.swings()).count(),
            "max_condition": finite_or_null(s.condition),
            "worst_condition_shape": s.worst_condition,
        },
        "shapes": per_shape,
    })
}

/// A number for JSON, which has no infinity: `null` for a non-finite one.
fn finite_or_null(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}
