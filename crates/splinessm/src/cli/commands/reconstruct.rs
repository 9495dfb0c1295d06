//! `splinessm reconstruct`: the shapes `mean + sum_m b_m sqrt(lambda_m) phi_m` of a shape
//! model for the rows `b` of a scores file, as a population (the inverse of `project`).

use std::io::Write;
use std::path::PathBuf;

use anyhow::Result;
use splinessm::{Format, Scores, ShapeModel};
use splinessm_io::write_population_as;

use crate::output::{format_of, OutputArgs};

/// Arguments of `splinessm reconstruct`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Model file (written by `splinessm model -o`).
    #[arg(value_name = "MODEL.json")]
    model: PathBuf,
    /// Scores file (.json, .npy or .csv, as `splinessm project` writes), one row per shape,
    /// in standard deviations.
    #[arg(value_name = "SCORES")]
    scores: PathBuf,
    #[command(flatten)]
    output: OutputArgs,
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    let format = format_of(args.output.path(), Format::OUTPUT, Format::Json)?;
    let output = args.output.open()?;
    let model = ShapeModel::load(&args.model)?;
    let scores = Scores::load(&args.scores)?;
    let pop = model.reconstruct(&scores)?;
    eprintln!(
        "reconstructed {} {}s from {} modes",
        pop.len(),
        pop.kind().as_str(),
        scores.n_modes()
    );
    output.write_with(|out: &mut dyn Write| Ok(write_population_as(out, &pop, format)?))
}
