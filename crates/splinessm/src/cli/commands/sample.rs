//! `splinessm sample`: every shape of a curve or surface population evaluated at fixed
//! parameters, through its reparameterization when it has one (`S_i(R_i(u))`, the samples
//! that the discrete covariance of eq. 7a and 26-30 is built from), written as a points
//! population.
//!
//! * curves: `N` points at `u_j`;
//! * surfaces: an `N x N` grid at `(u_i, v_j)`, u-major, with `"grid": [N, N]`.
//!
//! Schemes: `uniform` `u_j = j / (N - 1)` (`N >= 2`, the ends included), `midpoint`
//! `u_j = (j + 1/2) / N` (`N >= 1`, the mid-points of `N` equal cells).

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::ValueEnum;
use splinessm::{sample, Format, MeshOptions, Population, Scheme};

use crate::convert::ThreadsArgs;
use crate::input;
use crate::output::{format_of, OutputArgs};

/// Arguments of `splinessm sample`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Population file of curves or surfaces (JSON, see docs/population-format.md).
    #[arg(value_name = "POP.json")]
    population: PathBuf,
    /// N: points per curve, or an N x N grid per surface (at most 100 million coordinates
    /// in all).
    #[arg(short = 'n', long, value_name = "N")]
    count: usize,
    /// Where the parameters lie: uniform u_j = j/(N-1) (ends included, N >= 2) or midpoint
    /// u_j = (j + 1/2)/N.
    #[arg(long, value_enum, default_value_t = SchemeArg::Uniform)]
    scheme: SchemeArg,
    #[command(flatten)]
    threads: ThreadsArgs,
    #[command(flatten)]
    output: OutputArgs,
}

/// How the `N` parameter values are placed in `[0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SchemeArg {
    /// u_j = j / (N - 1), j = 0 .. N - 1: both ends included; needs N >= 2.
    Uniform,
    /// u_j = (j + 1/2) / N: the mid-points of N equal cells.
    Midpoint,
}

impl From<SchemeArg> for Scheme {
    fn from(s: SchemeArg) -> Self {
        match s {
            SchemeArg::Uniform => Scheme::Uniform,
            SchemeArg::Midpoint => Scheme::Midpoint,
        }
    }
}

/// Runs `splinessm sample`.
pub fn run(args: Args) -> Result<()> {
    args.threads.apply()?;
    // In the format the file name asks for: .json, .npy, .csv, or a 3-D one (the samples
    // as polylines or meshes).
    let format = format_of(args.output.path(), Format::OUTPUT, Format::Json)?;
    let output = args.output.open()?;
    let population = input::load(&args.population)?;
    // The flags' own checks, so that a refusal names them; the library checks again.
    let n = args.count;
    match (&population, args.scheme) {
        (Population::Points(_), _) => {
            bail!("sample needs curves or surfaces, but the population holds points")
        }
        (_, SchemeArg::Uniform) if n < 2 => bail!(
            "--count must be at least 2 for --scheme uniform (u_j = j / (N - 1) includes \
             both ends), got {n}"
        ),
        (_, SchemeArg::Midpoint) if n < 1 => {
            bail!("--count must be at least 1 for --scheme midpoint, got 0")
        }
        _ => {}
    }
    let max = splinessm_geometry::limits::MAX_COORDINATES;
    let grid = matches!(population, Population::Surfaces(_));
    if !splinessm_geometry::limits::samples_fit(n, grid, population.len(), population.dim()) {
        bail!(
            "--count would sample more than {max} coordinates in all ({} shapes of dimension \
             {}): choose a smaller --count",
            population.len(),
            population.dim()
        );
    }
    let samples = sample(&population, args.scheme.into(), n)?;
    let mesh = MeshOptions::default();
    output.write_with(|out| Ok(splinessm::write_to(&samples, out, format, &mesh)?))
}
