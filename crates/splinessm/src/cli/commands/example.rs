//! `splinessm example`: the paper's example populations as population files.
//!
//! * `quarter-circles`: the four arcs of eq. 49 as points, sampled by one scheme of
//!   Fig. 3(b) (`--scheme angle|x|chord`), `--count` points each (default 16).
//! * `line-bump`: Fig. 9, quadratic B-spline curves with 12 control points (`--count`
//!   shapes, default 4).
//! * `plane-bump`: Fig. 6, bi-quadratic B-spline surfaces with 11 x 11 control points.
//!
//! The shapes' details are in docs/examples.md.

use std::io::Write;

use anyhow::Result;
use splinessm::{example_population, ExampleName, Format, MeshOptions, SamplingScheme};

use crate::output::{format_of, OutputArgs};

/// Arguments of `splinessm example`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// quarter-circles, line-bump or plane-bump.
    #[arg(value_name = "NAME", value_parser = parse_name)]
    name: ExampleName,
    /// Points per arc (quarter-circles, default 16) or number of shapes (bumps, default 4).
    #[arg(long, value_name = "N")]
    count: Option<usize>,
    /// Sampling of the quarter circles (Fig. 3(b)): angle, x or chord.
    #[arg(long, default_value = "angle", value_parser = parse_scheme)]
    scheme: SamplingScheme,
    #[command(flatten)]
    output: OutputArgs,
}

fn parse_name(s: &str) -> Result<ExampleName, String> {
    s.parse::<ExampleName>().map_err(|e| e.to_string())
}

fn parse_scheme(s: &str) -> Result<SamplingScheme, String> {
    s.parse::<SamplingScheme>().map_err(|e| e.to_string())
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    let format = format_of(args.output.path(), Format::OUTPUT, Format::Json)?;
    let output = args.output.open()?;
    let pop = example_population(args.name, args.count, args.scheme)?;
    let mesh = MeshOptions::default();
    output.write_with(|out: &mut dyn Write| Ok(splinessm::write_to(&pop, out, format, &mesh)?))
}
