//! `splinessm model`: the statistical shape model of a population (eq. 6, 9): eigenvalues,
//! explained variance, the mean shape and every mode as B-splines, after an optional
//! continuous Procrustes alignment. `--variations FILE` also writes the mean and
//! `mean +- k sqrt(lambda_m) phi_m` of the first modes as a population file, and `--plot
//! FILE.svg` draws the spectrum and those modes. `--moments A.moments ...` builds the
//! model from merged moments files instead of a population.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use splinessm::{
    AlignOptions, FigureStyle, Format, MeshOptions, ModelOptions, Moments, Population, ShapeModel,
};

use crate::convert::ComputeArgs;
use crate::input::{self, LayoutArgs};
use crate::output::{distinct_outputs, format_of, Output, OutputArgs, Staged};

/// Arguments of `splinessm model`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Population file (curves, surfaces or points).
    #[arg(value_name = "POP.json", required_unless_present = "moments")]
    population: Option<PathBuf>,
    /// Build the model from these moments files (`splinessm moments`), merged, instead of
    /// a population: eigenvalues, mean and modes of the whole population, without scores.
    #[arg(long, value_name = "S.moments", num_args = 1.., conflicts_with_all = ["population", "align"])]
    moments: Vec<PathBuf>,
    #[command(flatten)]
    layout: LayoutArgs,
    #[command(flatten)]
    compute: ComputeArgs,
    /// Align the shapes first (generalized Procrustes: translation and rotation,
    /// minimizing the integrated squared distance).
    #[arg(long)]
    align: bool,
    /// With --align, also scale the shapes.
    #[arg(long, requires = "align")]
    scale: bool,
    #[command(flatten)]
    outlines: crate::convert::OutlineArgs,
    /// Keep at most this many modes (default: all with a nonzero eigenvalue).
    #[arg(long, value_name = "M")]
    modes: Option<usize>,
    /// Also write mean and mean +- k sqrt(lambda_m) phi_m of the first modes (see
    /// --variation-modes) here, by the extension: a population file (.json), or 3-D
    /// geometry for a viewer (.vtk, .vtp, .ply: curves as polylines, surfaces as meshes);
    /// .npy and .csv for models of point sets.
    #[arg(long, value_name = "VAR.json")]
    variations: Option<PathBuf>,
    /// k of --variations, in standard deviations.
    #[arg(
        long,
        default_value_t = 2.0,
        value_name = "K",
        allow_negative_numbers = true
    )]
    k: f64,
    /// How many modes --variations writes (and --plot draws).
    #[arg(long, default_value_t = 3, value_name = "M")]
    variation_modes: usize,
    /// Also draw the model as an SVG here: the explained variance per mode and cumulative,
    /// and the first modes as mean and mean +- k sd (2-D shapes in the plane, 3-D curves,
    /// surfaces and point sets in 3-D).
    #[arg(long, value_name = "MODEL.svg")]
    plot: Option<PathBuf>,
    /// In --plot, draw y growing downwards (image coordinates, as outlines traced on
    /// pictures are given).
    #[arg(long)]
    flip_y: bool,
    #[command(flatten)]
    output: OutputArgs,
}

/// Builds the model of any population.
pub fn build(
    pop: &Population,
    compute: &ComputeArgs,
    align: Option<AlignOptions>,
    max_modes: Option<usize>,
) -> Result<ShapeModel> {
    let covariance = compute.options(matches!(pop, Population::Points(_)))?;
    let options = ModelOptions {
        covariance,
        align,
        max_modes,
    };
    Ok(ShapeModel::fit(pop, &options)?)
}

/// The model of the merged moments files `paths`.
pub fn from_moments(
    paths: &[PathBuf],
    compute: &ComputeArgs,
    max_modes: Option<usize>,
) -> Result<ShapeModel> {
    let covariance = compute.options(false)?;
    let mut total: Option<Moments> = None;
    for path in paths {
        let m = Moments::load(path)?;
        match &mut total {
            None => total = Some(m),
            Some(t) => t
                .merge(&m)
                .with_context(|| format!("merging {}", path.display()))?,
        }
    }
    let Some(total) = total else {
        bail!("--moments needs at least one file");
    };
    let options = ModelOptions {
        covariance,
        align: None,
        max_modes,
    };
    Ok(total.model(&options)?)
}

/// Stages the model file.
pub fn write_model(model: &ShapeModel, staged: &mut Staged, out: &Output) -> Result<()> {
    staged.write(out, |w: &mut dyn Write| Ok(model.write_to(w)?))
}

/// Stages mean and `mean +- k sqrt(lambda_m) phi_m` of the first `n_modes` modes in
/// `format`.
pub fn write_variations(
    model: &ShapeModel,
    k: f64,
    n_modes: usize,
    staged: &mut Staged,
    out: &Output,
    format: Format,
) -> Result<()> {
    let variations = model.variations(k, n_modes)?;
    let mesh = MeshOptions::default();
    staged
        .write(out, |w: &mut dyn Write| {
            Ok(splinessm::write_to(&variations, w, format, &mesh)?)
        })
        .context("writing the variations")
}

/// Draws the model into `path`; says on standard error when the modes cannot be drawn,
/// naming the plot `shown` (where `path` is a staged file for it).
pub fn write_plot(
    model: &ShapeModel,
    (k, n_modes): (f64, usize),
    title: &str,
    (path, shown): (&Path, &Path),
    style: &FigureStyle,
) -> Result<()> {
    let drawn = splinessm::model_figure(model, k, n_modes, title, path, style)
        .context("writing the model plot")?;
    if !drawn {
        eprintln!(
            "note: {} shows the spectrum only: modes are drawn for shapes in 2-D and 3-D",
            shown.display()
        );
    }
    Ok(())
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    distinct_outputs(&[
        ("-o", args.output.path()),
        ("--variations", args.variations.as_deref()),
        ("--plot", args.plot.as_deref()),
    ])?;
    // The model file is JSON; the variations are written by their extension.
    format_of(args.output.path(), &[Format::Json], Format::Json)?;
    let variations_format = format_of(args.variations.as_deref(), Format::OUTPUT, Format::Json)?;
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
        Some(p) => Some(OutputArgs::to(p.clone(), args.output.force()).open()?),
        None => None,
    };
    if !args.k.is_finite() {
        bail!("--k must be a finite number");
    }
    // The variations of curves and surfaces are shapes: .npy and .csv hold point data.
    let check_variations = |points: bool, kind: &str| -> Result<()> {
        if variations.is_some() && !points && !Format::SHAPES.contains(&variations_format) {
            bail!(
                "--variations {}: the variations of a model of {kind}s are {kind}s, written \
                 as {} (.npy and .csv hold point data)",
                args.variations
                    .as_deref()
                    .map(|p| p.display().to_string())
                    .unwrap_or_default(),
                splinessm::layers::io::list_formats(Format::SHAPES)
            );
        }
        Ok(())
    };
    args.compute.pool();
    let (model, source) = if args.moments.is_empty() {
        let Some(path) = &args.population else {
            bail!("give a population file or --moments");
        };
        if Format::of_extension(path) == Some(Format::Npz) && !args.align {
            // A .npz is streamed: its moments, chunk by chunk, give the model.
            check_variations(false, "curve or surface")?;
            let covariance = args.compute.options(false)?;
            let moments = Moments::of_file(path, covariance.par)?;
            let options = ModelOptions {
                covariance,
                align: None,
                max_modes: args.modes,
            };
            eprintln!(
                "note: {} is streamed through its moments: the model has no scores",
                path.display()
            );
            (moments.model(&options)?, path.clone())
        } else {
            let pop = input::load_population(path, &args.layout)?;
            check_variations(matches!(pop, Population::Points(_)), pop.kind().as_str())?;
            let align = args.align.then_some(args.outlines.apply(AlignOptions {
                scale: args.scale,
                ..AlignOptions::default()
            }));
            (build(&pop, &args.compute, align, args.modes)?, path.clone())
        }
    } else {
        check_variations(false, "curve or surface")?;
        (
            from_moments(&args.moments, &args.compute, args.modes)?,
            args.moments[0].clone(),
        )
    };
    // All files are staged and moved into place together: a failure leaves none.
    let mut staged = Staged::new();
    write_model(&model, &mut staged, &output)?;
    if let Some(out) = &variations {
        write_variations(
            &model,
            args.k,
            args.variation_modes,
            &mut staged,
            out,
            variations_format,
        )?;
    }
    if let Some(out) = &plot {
        let title = format!(
            "shape model of {} ({} shapes, formulation {})",
            source.file_name().map_or_else(
                || source.display().to_string(),
                |n| n.to_string_lossy().into_owned()
            ),
            model.provenance.n_shapes,
            model.provenance.formulation
        );
        let at = staged.file(out)?;
        let shown = out.path().unwrap_or(&at).to_path_buf();
        let style = FigureStyle {
            flip_y: args.flip_y,
        };
        write_plot(
            &model,
            (args.k, args.variation_modes),
            &title,
            (&at, &shown),
            &style,
        )?;
    }
    staged.commit()?;
    // The summary when standard output is free (the model went to a file).
    if let Some(path) = output.path() {
        write!(
            std::io::stdout(),
            "model of {}{} -> {}: {}",
            source.display(),
            if args.moments.len() > 1 {
                format!(" and {} more moments files", args.moments.len() - 1)
            } else {
                String::new()
            },
            path.display(),
            model.summary()
        )?;
    } else {
        // The summary (which holds them) is not printed: the warnings go to the terminal.
        for w in &model.provenance.warnings {
            eprintln!("warning: {w}");
        }
    }
    Ok(())
}
