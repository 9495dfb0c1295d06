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
use splinessm_io::{write_population_to, CurveShape, PointShape, Population, SurfaceShape};
use splinessm_paper::{
    line_bump, plane_bump, quarter_circle_points_population, ExampleName, SamplingScheme,
};

use crate::output::OutputArgs;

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

/// The example as a population.
pub fn population(
    name: ExampleName,
    count: Option<usize>,
    scheme: SamplingScheme,
) -> Result<Population> {
    Ok(match name {
        ExampleName::QuarterCircles => {
            let sets = quarter_circle_points_population(scheme, count.unwrap_or(16))?;
            Population::Points(
                sets.shapes
                    .iter()
                    .enumerate()
                    .map(|(i, s)| PointShape {
                        name: Some(format!("arc-{}-{}", i + 1, scheme.name())),
                        points: s.chunks(sets.dim).map(<[f64]>::to_vec).collect(),
                        grid: None,
                    })
                    .collect(),
            )
        }
        ExampleName::LineBump => Population::Curves(
            line_bump(count.unwrap_or(4))?
                .into_iter()
                .enumerate()
                .map(|(i, c)| CurveShape::new(Some(format!("line-bump-{}", i + 1)), c, None))
                .collect::<Result<_, _>>()?,
        ),
        ExampleName::PlaneBump => Population::Surfaces(
            plane_bump(count.unwrap_or(4))?
                .into_iter()
                .enumerate()
                .map(|(i, s)| SurfaceShape::new(Some(format!("plane-bump-{}", i + 1)), s, None))
                .collect::<Result<_, _>>()?,
        ),
    })
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    let output = args.output.open()?;
    let pop = population(args.name, args.count, args.scheme)?;
    output.write_with(|out: &mut dyn Write| Ok(write_population_to(out, &pop)?))
}
