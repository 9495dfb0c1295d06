//! `splinessm align`: generalized Procrustes alignment of the continuous shapes (rotation
//! and translation, and scale with `--scale`), written as a population with the names kept.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Result;
use splinessm::{align_counted, AlignOptions};
use splinessm_io::write_population_as;

use crate::input;
use crate::output::OutputArgs;

/// Arguments of `splinessm align`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Population file (curves, surfaces or points; .json, .npy or .csv).
    #[arg(value_name = "POP.json")]
    population: PathBuf,
    /// Also scale the shapes (the mean is kept at size 1).
    #[arg(long)]
    scale: bool,
    #[command(flatten)]
    output: OutputArgs,
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    let output = args.output.open()?;
    let pop = input::load_population(&args.population)?;
    let options = AlignOptions {
        scale: args.scale,
        ..AlignOptions::default()
    };
    let (aligned, iterations) = align_counted(&pop, &options)?;
    eprintln!(
        "aligned {} {}s in {iterations} Procrustes iterations{}",
        aligned.len(),
        aligned.kind().as_str(),
        if args.scale { ", with scale" } else { "" }
    );
    let format = args
        .output
        .path()
        .map_or(splinessm::Format::Json, splinessm::Format::of_path);
    output.write_with(|out: &mut dyn Write| Ok(write_population_as(out, &aligned, format)?))
}
