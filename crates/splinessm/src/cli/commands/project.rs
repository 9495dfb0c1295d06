//! `splinessm project`: the scores of the shapes of a population on a shape model, and each
//! shape's residual distance to the model, as a scores file (`.json`, `.npy` or `.csv`).

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, Result};
use splinessm::{Format, ProjectOptions, ShapeModel};

use crate::input;
use crate::output::{format_of, OutputArgs};

/// Arguments of `splinessm project`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Model file (written by `splinessm model -o`).
    #[arg(value_name = "MODEL.json")]
    model: PathBuf,
    /// Population to project (curves, surfaces or points of the model's kind).
    #[arg(value_name = "POP.json")]
    population: PathBuf,
    /// Move each shape into the model's frame first: rigidly onto the model's mean (with
    /// scale where the model was aligned with scale), closed outlines also to the mean's
    /// orientation and their best start point. For shapes in their own poses, projected
    /// on a model built with --align.
    #[arg(long)]
    align: bool,
    #[command(flatten)]
    output: OutputArgs,
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    let format = format_of(args.output.path(), Format::SCORES, Format::Json)?;
    let output = args.output.open()?;
    let model = ShapeModel::load(&args.model)?;
    let pop = input::load(&args.population)?;
    let scores = model
        .project_with(&pop, &ProjectOptions { align: args.align })
        .with_context(|| format!("projecting {}", args.population.display()))?;
    let worst = scores.residuals.iter().fold(0.0f64, |a, &b| a.max(b));
    let mean = scores.residuals.iter().sum::<f64>() / scores.residuals.len().max(1) as f64;
    eprintln!(
        "projected {} {}s on {} modes; residual distance to the model: mean {mean:.3e}, max \
         {worst:.3e}",
        pop.len(),
        pop.kind().as_str(),
        model.n_modes()
    );
    // A residual beyond the model's own spread (the root of its total variance) on a
    // model of aligned shapes is what shapes in another pose give.
    let spread = model
        .eigenvalues
        .iter()
        .map(|l| l.max(0.0))
        .sum::<f64>()
        .sqrt();
    if model.provenance.aligned && !args.align && mean > spread {
        eprintln!(
            "note: the mean residual is larger than the model's spread ({spread:.3e}): the \
             model was built from aligned shapes, and shapes in their own poses need --align \
             to be measured in its frame"
        );
    }
    if format == Format::Npy {
        eprintln!("the .npy holds the scores only; .json and .csv also hold the residuals");
    }
    output.write_with(|out: &mut dyn Write| Ok(scores.write_to(out, format)?))
}
