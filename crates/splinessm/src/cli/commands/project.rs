//! `splinessm project`: the scores of the shapes of a population on a shape model, and each
//! shape's residual distance to the model, as a scores file (`.json`, `.npy` or `.csv`).

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, Result};
use splinessm::{Format, ShapeModel};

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
        .project(&pop)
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
    if format == Format::Npy {
        eprintln!("the .npy holds the scores only; .json and .csv also hold the residuals");
    }
    output.write_with(|out: &mut dyn Write| Ok(scores.write_to(out, format)?))
}
