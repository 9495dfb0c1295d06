//! `splinessm moments`: the mergeable moments (count, mean and scatter of the control
//! points on one basis) of a population shard, as a binary moments file
//! (docs/moments-format.md). `splinessm model --moments A.moments B.moments ...` merges
//! them and builds the model of the whole population.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{bail, Result};
use splinessm::Moments;

use crate::convert::ThreadsArgs;
use crate::output::OutputArgs;

/// Arguments of `splinessm moments`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Population file of curves or surfaces (one shard of a population; a .npz is
    /// streamed in chunks).
    #[arg(value_name = "SHARD")]
    population: PathBuf,
    #[command(flatten)]
    threads: ThreadsArgs,
    #[command(flatten)]
    output: OutputArgs,
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    if args.output.path().is_none_or(|p| p.as_os_str() == "-") {
        bail!("moments are binary: give the file to write with -o S.moments");
    }
    let output = args.output.open()?;
    let threads = args.threads.apply()?;
    let par = if threads > 1 {
        splinessm::Par::rayon(threads)
    } else {
        splinessm::Par::Seq
    };
    // A .npz is streamed chunk by chunk; other formats are read whole.
    let moments = Moments::of_file(&args.population, par)?;
    output.write_with(|out: &mut dyn Write| Ok(out.write_all(&moments.to_bytes())?))?;
    eprintln!(
        "moments of {} shapes of {}",
        moments.count(),
        args.population.display()
    );
    Ok(())
}
