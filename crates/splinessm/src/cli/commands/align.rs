//! `splinessm align`: Procrustes alignment of the continuous shapes (rotation and
//! translation, and scale with `--scale`) to their mean (generalized Procrustes, the
//! default) or to the first shape (`--reference first`), written as a population with the
//! names kept. Reparameterized shapes are aligned through their exact composition
//! `S_i(R_i(u))` and keep their reparameterizations.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Result;
use splinessm::{align_counted, AlignOptions, Format, MeshOptions};

use crate::convert::ReferenceArg;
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
    /// What the shapes are aligned to: `mean` (generalized Procrustes, iterated) or `first`
    /// (every shape onto the first shape, once).
    #[arg(long, value_enum, default_value = "mean")]
    reference: ReferenceArg,
    #[command(flatten)]
    output: OutputArgs,
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    let format = format_of(args.output.path(), Format::OUTPUT, Format::Json)?;
    let output = args.output.open()?;
    let pop = input::load_population(&args.population, &args.layout)?;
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
    let mesh = MeshOptions::default();
    output.write_with(|out: &mut dyn Write| Ok(splinessm::write_to(&aligned, out, format, &mesh)?))
}
