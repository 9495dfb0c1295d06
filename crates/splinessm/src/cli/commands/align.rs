//! `splinessm align`: Procrustes alignment of the continuous shapes (rotation and
//! translation, and scale with `--scale`) to their mean (generalized Procrustes, the
//! default) or to the first shape (`--reference first`), written as a population with the
//! names kept. Reparameterized shapes are aligned through their exact composition
//! `S_i(R_i(u))` and keep their reparameterizations.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Result;
use splinessm::{align_counted, AlignOptions};
use splinessm_io::write_population_as;

use crate::convert::ReferenceArg;
use crate::input;
use crate::output::OutputArgs;

/// Arguments of `splinessm align`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Population file (curves, surfaces or points; .json, .npy or .csv).
    #[arg(value_name = "POP.json")]
    population: PathBuf,
    /// Also scale the shapes (the mean is kept at size 1; with --reference first, every
    /// shape takes the first shape's size).
    #[arg(long)]
    scale: bool,
    /// What the shapes are aligned to: `mean` (generalized Procrustes, iterated) or `first`
    /// (every shape onto the first shape, once).
    #[arg(long, value_enum, default_value = "mean")]
    reference: ReferenceArg,
    #[command(flatten)]
    output: OutputArgs,
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    let output = args.output.open()?;
    let pop = input::load_population(&args.population)?;
    let options = AlignOptions {
        scale: args.scale,
        reference: args.reference.reference(),
        ..AlignOptions::default()
    };
    let (aligned, iterations) = align_counted(&pop, &options)?;
    let how = match args.reference {
        ReferenceArg::Mean => format!("to their mean in {iterations} Procrustes iterations"),
        ReferenceArg::First => "to the first shape".into(),
    };
    eprintln!(
        "aligned {} {}s {how}{}",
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
