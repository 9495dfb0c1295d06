//! `splinessm align`: Procrustes alignment of the continuous shapes (rotation and
//! translation, and scale with `--scale`) to their mean (generalized Procrustes, the
//! default) or to the first shape (`--reference first`), written as a population with the
//! names kept, or onto a given shape or model (`--reference MODEL.json`). Closed outlines
//! are brought to one orientation and each started at the point that fits best.
//! Reparameterized shapes are aligned through the samples of `S_i(R_i(u))` on an exact
//! rule and keep their reparameterizations.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Result;
use splinessm::{align_onto, align_report, AlignOptions, Format, MeshOptions, ShapeModel};

use crate::convert::{OutlineArgs, ReferenceArg};
use crate::input::{self, LayoutArgs};
use crate::output::{format_of, OutputArgs};

/// Arguments of `splinessm align`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Population file (curves, surfaces or points; .json, .npy, .csv or .txt).
    #[arg(value_name = "POP.json")]
    population: PathBuf,
    #[command(flatten)]
    layout: LayoutArgs,
    /// Also scale the shapes (the mean is kept at size 1; with --reference first, every
    /// shape takes the first shape's size).
    #[arg(long)]
    scale: bool,
    /// What the shapes are aligned to: `mean` (generalized Procrustes, iterated), `first`
    /// (every shape onto the first shape, once), or a file: a model (`splinessm model
    /// -o`; every shape into its frame, scaled where the model was) or a population file
    /// whose first shape is the reference (it does not move).
    #[arg(long, default_value = "mean", value_name = "mean|first|FILE")]
    reference: String,
    #[command(flatten)]
    outlines: OutlineArgs,
    #[command(flatten)]
    output: OutputArgs,
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    let format = format_of(args.output.path(), Format::OUTPUT, Format::Json)?;
    let output = args.output.open()?;
    let pop = input::load_population(&args.population, &args.layout)?;
    let builtin = match args.reference.as_str() {
        "mean" => Some(ReferenceArg::Mean),
        "first" => Some(ReferenceArg::First),
        _ => None,
    };
    let aligned = match builtin {
        Some(reference) => {
            let options = args.outlines.apply(AlignOptions {
                scale: args.scale,
                reference: reference.reference(),
                ..AlignOptions::default()
            });
            let report = align_report(&pop, &options)?;
            for note in report.notes() {
                eprintln!("note: {note}");
            }
            let how = match reference {
                ReferenceArg::Mean => {
                    format!(
                        "to their mean in {} Procrustes iterations",
                        report.iterations
                    )
                }
                ReferenceArg::First => "to the first shape".into(),
            };
            eprintln!(
                "aligned {} {}s {how}{}",
                report.population.len(),
                report.population.kind().as_str(),
                if args.scale { ", with scale" } else { "" }
            );
            report.population
        }
        None => {
            let path = std::path::Path::new(&args.reference);
            let aligned = if is_model_file(path) {
                let model = ShapeModel::load(path)?;
                if args.scale && !model.provenance.scaled {
                    anyhow::bail!(
                        "--scale: the model {} was aligned without scale, and its frame has \
                         none; leave out --scale",
                        path.display()
                    );
                }
                let moved = model.to_frame(&pop)?;
                eprintln!(
                    "aligned {} {}s into the frame of the model {}{}",
                    moved.len(),
                    moved.kind().as_str(),
                    path.display(),
                    if model.provenance.scaled {
                        ", with scale"
                    } else {
                        ""
                    }
                );
                moved
            } else {
                let reference = input::load(path)?;
                let moved = align_onto(&pop, &reference, args.scale)?;
                eprintln!(
                    "aligned {} {}s onto the first shape of {}{}",
                    moved.len(),
                    moved.kind().as_str(),
                    path.display(),
                    if args.scale { ", with scale" } else { "" }
                );
                moved
            };
            aligned
        }
    };
    let mesh = MeshOptions::default();
    output.write_with(|out: &mut dyn Write| Ok(splinessm::write_to(&aligned, out, format, &mesh)?))
}

/// Whether `path` holds a model file (a JSON object with `eigenvalues`), not a
/// population.
fn is_model_file(path: &std::path::Path) -> bool {
    std::fs::read(path)
        .ok()
        .and_then(|bytes| serde_json::from_slice::<serde_json::Value>(&bytes).ok())
        .is_some_and(|v| v.get("eigenvalues").is_some() && v.get("mean").is_some())
}
