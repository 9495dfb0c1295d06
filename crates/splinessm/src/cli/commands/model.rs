//! `splinessm model`: the statistical shape model of a population (eq. 6, 9): eigenvalues,
//! explained variance, the mean shape and every mode as B-splines, after an optional
//! continuous Procrustes alignment. `--variations FILE` also writes the mean and
//! `mean +- k sqrt(lambda_m) phi_m` of the first modes as a population file, and `--plot
//! FILE.svg` draws the spectrum and, for 2-D shapes, those modes.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use serde_json::{json, Value};
use splinessm_covariance::align::AlignOptions;
use splinessm_covariance::model::{
    curve_model, point_model, surface_model, ModelGeometry, ModelOptions, ShapeModel,
};
use splinessm_geometry::{BSplineCurve, BSplineSurface};
use splinessm_io::{write_population, CurveShape, PointShape, Population, SurfaceShape};
use splinessm_plot::{model_plot, ModeShapes};

use crate::convert::{formulation_name, method_name, shapes, ComputeArgs, Shapes};
use crate::input;
use crate::output::{distinct_outputs, Output, OutputArgs};

/// Arguments of `splinessm model`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Population file (curves, surfaces or points).
    #[arg(value_name = "POP.json")]
    population: PathBuf,
    #[command(flatten)]
    compute: ComputeArgs,
    /// Align the shapes first (generalized Procrustes: translation and rotation,
    /// minimizing the integrated squared distance).
    #[arg(long)]
    align: bool,
    /// With --align, also scale the shapes.
    #[arg(long, requires = "align")]
    scale: bool,
    /// Keep at most this many modes (default: all with a nonzero eigenvalue).
    #[arg(long, value_name = "M")]
    modes: Option<usize>,
    /// Also write mean and mean +- k sqrt(lambda_m) phi_m of the first modes (see
    /// --variation-modes) as a population file here.
    #[arg(long, value_name = "POP.json")]
    variations: Option<PathBuf>,
    /// k of --variations, in standard deviations.
    #[arg(long, default_value_t = 2.0, value_name = "K")]
    k: f64,
    /// How many modes --variations writes (and --plot draws).
    #[arg(long, default_value_t = 3, value_name = "M")]
    variation_modes: usize,
    /// Also draw the model as an SVG here: the explained variance per mode and cumulative,
    /// and, for 2-D curves and point sets, the first modes as mean and mean +- k sd.
    #[arg(long, value_name = "MODEL.svg")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    output: OutputArgs,
}

/// Builds the model of any population.
pub fn build(
    shapes: &Shapes,
    compute: &ComputeArgs,
    align: Option<AlignOptions>,
    max_modes: Option<usize>,
) -> Result<ShapeModel> {
    let covariance = compute.options_for(shapes)?;
    let opts = ModelOptions {
        covariance,
        align,
        max_modes,
    };
    Ok(match shapes {
        Shapes::Curves(p) => curve_model(p, &opts)?,
        Shapes::Surfaces(p) => surface_model(p, &opts)?,
        Shapes::Points(p) => point_model(p, &opts)?,
    })
}

/// A flat control array as a shape of the model's kind.
fn shape_of(model: &ShapeModel, name: String, flat: Vec<f64>) -> Result<Population> {
    Ok(match &model.geometry {
        ModelGeometry::Curves { mean, .. } => Population::Curves(vec![CurveShape::new(
            Some(name),
            BSplineCurve::from_flat(mean.knots().clone(), mean.dim(), flat)?,
            None,
        )?]),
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
            Population::Surfaces(vec![SurfaceShape::new(Some(name), s, None)?])
        }
        ModelGeometry::Points { dim, grid, .. } => Population::Points(vec![PointShape {
            name: Some(name),
            points: flat.chunks(*dim).map(<[f64]>::to_vec).collect(),
            grid: *grid,
        }]),
    })
}

/// The JSON of one shape, in the population file's format.
fn shape_json(pop: &Population) -> Result<Value> {
    let text = write_population(pop)?;
    let mut v: Value = serde_json::from_str(&text)?;
    Ok(v["shapes"][0].take())
}

fn flats(model: &ShapeModel) -> (Vec<f64>, Vec<Vec<f64>>) {
    match &model.geometry {
        ModelGeometry::Curves { mean, modes } => (
            mean.control_flat().to_vec(),
            modes.iter().map(|m| m.control_flat().to_vec()).collect(),
        ),
        ModelGeometry::Surfaces { mean, modes } => (
            mean.control_flat().to_vec(),
            modes.iter().map(|m| m.control_flat().to_vec()).collect(),
        ),
        ModelGeometry::Points { mean, modes, .. } => (mean.clone(), modes.clone()),
    }
}

/// The model as JSON: eigenvalues, explained variance, mean and modes in the population
/// file's shape format, scores.
pub fn model_json(model: &ShapeModel) -> Result<Value> {
    let (mean, modes) = flats(model);
    let mean_json = shape_json(&shape_of(model, "mean".into(), mean)?)?;
    let modes_json: Vec<Value> = modes
        .iter()
        .enumerate()
        .map(|(m, phi)| shape_json(&shape_of(model, format!("mode-{}", m + 1), phi.clone())?))
        .collect::<Result<_>>()?;
    Ok(json!({
        "formulation": formulation_name(model.covariance.formulation),
        "method": method_name(model.covariance.method),
        "points": model.covariance.points,
        "n_shapes": model.covariance.n_shapes(),
        "aligned": model.align_iterations.is_some(),
        "align_iterations": model.align_iterations,
        "eigenvalues": model.eigenvalues,
        "explained_variance": model.explained_variance,
        "mean": mean_json,
        "modes": modes_json,
        "scores": model.scores,
        "synthesis": "shape = mean + sum_m b_m sqrt(eigenvalues[m]) modes[m] (control points); b_m in standard deviations",
    }))
}

/// Writes the model JSON.
pub fn write_model(model: &ShapeModel, out: &Output) -> Result<()> {
    let value = model_json(model)?;
    out.write_with(|w: &mut dyn Write| {
        serde_json::to_writer_pretty(&mut *w, &value)?;
        writeln!(w)?;
        Ok(())
    })
}

/// Writes mean and `mean +- k sqrt(lambda_m) phi_m` of the first `n_modes` modes as a
/// population file.
pub fn write_variations(model: &ShapeModel, k: f64, n_modes: usize, out: &Output) -> Result<()> {
    let (mean, modes) = flats(model);
    let mut parts: Vec<Population> = vec![shape_of(model, "mean".into(), mean)?];
    for m in 0..n_modes.min(modes.len()) {
        for sign in [1.0, -1.0] {
            let mut b = vec![0.0; m + 1];
            b[m] = sign * k;
            let label = format!(
                "mean{}{}sd-mode-{}",
                if sign > 0.0 { "+" } else { "-" },
                k,
                m + 1
            );
            parts.push(shape_of(model, label, model.synthesize_flat(&b))?);
        }
    }
    let merged = merge(parts);
    out.write_with(|w: &mut dyn Write| Ok(splinessm_io::write_population_to(w, &merged)?))
        .context("writing the variations")
}

/// Points of `flat` (a control array of the model's kind) to draw in the plane: the curve
/// sampled at 200 parameters, or the landmarks in order; `None` unless 2-D curves or 2-D
/// point sets without a grid.
fn drawable(model: &ShapeModel, flat: Vec<f64>) -> Option<Vec<[f64; 2]>> {
    match &model.geometry {
        ModelGeometry::Curves { mean, .. } if mean.dim() == 2 => {
            let c = BSplineCurve::from_flat(mean.knots().clone(), 2, flat).ok()?;
            Some(
                (0..=PLOT_SAMPLES)
                    .map(|j| {
                        let p = c.point(j as f64 / PLOT_SAMPLES as f64);
                        [p[0], p[1]]
                    })
                    .collect(),
            )
        }
        ModelGeometry::Points {
            dim: 2, grid: None, ..
        } => Some(flat.chunks(2).map(|p| [p[0], p[1]]).collect()),
        _ => None,
    }
}

/// Parameters at which a mode's curves are drawn, less one.
const PLOT_SAMPLES: usize = 200;

/// Draws the model (spectrum, and the first `n_modes` modes of 2-D shapes as mean -/+ k sd)
/// into `path`; says on standard error when the modes cannot be drawn.
pub fn write_plot(
    model: &ShapeModel,
    k: f64,
    n_modes: usize,
    title: &str,
    path: &Path,
) -> Result<()> {
    let (mean, modes) = flats(model);
    let mean_pts = drawable(model, mean.clone());
    let mut panels = Vec::new();
    if let Some(mean_pts) = &mean_pts {
        for m in 0..n_modes.min(modes.len()) {
            let mut b = vec![0.0; m + 1];
            let mut side = |sign: f64| {
                b[m] = sign * k;
                drawable(model, model.synthesize_flat(&b)).unwrap_or_default()
            };
            let (minus, plus) = (side(-1.0), side(1.0));
            panels.push(ModeShapes {
                mode: m + 1,
                explained: model.explained_variance.get(m).copied().unwrap_or(0.0),
                minus,
                mean: mean_pts.clone(),
                plus,
            });
        }
    } else {
        eprintln!(
            "note: {} shows the spectrum only: modes are drawn for 2-D curves and 2-D point sets",
            path.display()
        );
    }
    model_plot(path, title, &model.explained_variance, &panels, k).context("writing the model plot")
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    distinct_outputs(&[
        ("-o", args.output.path()),
        ("--variations", args.variations.as_deref()),
        ("--plot", args.plot.as_deref()),
    ])?;
    let output = args.output.open()?;
    let variations = match &args.variations {
        Some(p) => Some(OutputArgs::to(p.clone(), args.output.force()).open()?),
        None => None,
    };
    let plot = match &args.plot {
        Some(p) if p.as_os_str() == "-" => {
            bail!("--plot needs a file name (the SVG is not written to standard output)")
        }
        // Checked like every output: an existing file is refused without --force.
        Some(p) => {
            OutputArgs::to(p.clone(), args.output.force()).open()?;
            Some(p.clone())
        }
        None => None,
    };
    if !args.k.is_finite() {
        bail!("--k must be a finite number");
    }
    let pop = input::load(&args.population)?;
    let shapes = shapes(&pop)?;
    let align = args.align.then_some(AlignOptions {
        scale: args.scale,
        ..AlignOptions::default()
    });
    let model = build(&shapes, &args.compute, align, args.modes)?;
    let value = model_json(&model)?;
    // The model first: the other files are its companions.
    output.write_with(|out: &mut dyn Write| {
        serde_json::to_writer_pretty(&mut *out, &value)?;
        writeln!(out)?;
        Ok(())
    })?;
    if let Some(out) = variations {
        write_variations(&model, args.k, args.variation_modes, &out)?;
    }
    if let Some(path) = &plot {
        let title = format!(
            "shape model of {} ({} shapes, formulation {})",
            args.population.file_name().map_or_else(
                || args.population.display().to_string(),
                |n| n.to_string_lossy().into_owned()
            ),
            model.covariance.n_shapes(),
            formulation_name(model.covariance.formulation)
        );
        write_plot(&model, args.k, args.variation_modes, &title, path)?;
    }
    Ok(())
}

/// One population of the shapes of several one-shape populations of one kind.
fn merge(parts: Vec<Population>) -> Population {
    let mut it = parts.into_iter();
    let mut first = it.next().expect("at least the mean");
    for p in it {
        match (&mut first, p) {
            (Population::Curves(a), Population::Curves(b)) => a.extend(b),
            (Population::Surfaces(a), Population::Surfaces(b)) => a.extend(b),
            (Population::Points(a), Population::Points(b)) => a.extend(b),
            _ => unreachable!("one model has one kind"),
        }
    }
    first
}
