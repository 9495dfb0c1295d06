//! `splinessm align`: generalized Procrustes alignment of the continuous shapes (rotation
//! and translation, and scale with `--scale`), written as a population with the names kept.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Result;
use splinessm::{align_counted, AlignOptions, Format, MeshOptions};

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
    /// Also scale the shapes (the mean is kept at size 1).
    #[arg(long)]
    scale: bool,
    #[command(flatten)]
    output: OutputArgs,
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    let format = format_of(args.output.path(), Format::OUTPUT, Format::Json)?;
    let output = args.output.open()?;
    let pop = input::load_with(&args.population, &args.layout)?;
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
    let mesh = MeshOptions::default();
    output.write_with(|out: &mut dyn Write| Ok(splinessm::write_to(&aligned, out, format, &mesh)?))
}
