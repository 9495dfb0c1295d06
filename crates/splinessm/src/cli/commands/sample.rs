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
use rayon::prelude::*;
use splinessm_io::{write_population_to, PointShape, Population};

use crate::convert::ThreadsArgs;
use crate::input;
use crate::output::OutputArgs;

pub use splinessm_geometry::limits::MAX_COORDINATES;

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
    #[arg(long, value_enum, default_value_t = Scheme::Uniform)]
    scheme: Scheme,
    #[command(flatten)]
    threads: ThreadsArgs,
    #[command(flatten)]
    output: OutputArgs,
}

/// How the `N` parameter values are placed in `[0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Scheme {
    /// u_j = j / (N - 1), j = 0 .. N - 1: both ends included; needs N >= 2.
    Uniform,
    /// u_j = (j + 1/2) / N: the mid-points of N equal cells.
    Midpoint,
}

impl Scheme {
    /// The `count` parameter values of the scheme.
    ///
    /// # Errors
    /// When `count` is too small for the scheme.
    pub fn parameters(self, count: usize) -> Result<Vec<f64>> {
        match self {
            Scheme::Uniform if count < 2 => bail!(
                "--count must be at least 2 for --scheme uniform (u_j = j / (N - 1) includes \
                 both ends), got {count}"
            ),
            Scheme::Uniform => {
                let last = (count - 1) as f64;
                Ok((0..count).map(|j| j as f64 / last).collect())
            }
            Scheme::Midpoint if count < 1 => {
                bail!("--count must be at least 1 for --scheme midpoint, got 0")
            }
            Scheme::Midpoint => {
                let n = count as f64;
                Ok((0..count).map(|j| (j as f64 + 0.5) / n).collect())
            }
        }
    }
}

/// Runs `splinessm sample`.
pub fn run(args: Args) -> Result<()> {
    args.threads.apply()?;
    let output = args.output.open()?;
    let population = input::load(&args.population)?;
    let samples = sample(&population, args.scheme, args.count)?;
    output.write_with(|out| Ok(write_population_to(out, &samples)?))
}

/// The points population of `population` sampled at the `count` parameters of `scheme`
/// (see the module docs).
///
/// # Errors
/// When `population` is a points population, `count` is too small for `scheme`, or the
/// samples would be too many.
pub fn sample(population: &Population, scheme: Scheme, count: usize) -> Result<Population> {
    let n = count;
    let shapes = match population {
        Population::Curves(curves) => {
            check_size(Some(n), population)?;
            let parameters = scheme.parameters(n)?;
            curves
                .par_iter()
                .map(|c| PointShape {
                    name: c.name.clone(),
                    points: parameters.iter().map(|&u| c.point(u)).collect(),
                    grid: None,
                })
                .collect()
        }
        Population::Surfaces(surfaces) => {
            check_size(n.checked_mul(n), population)?;
            let parameters = scheme.parameters(n)?;
            surfaces
                .par_iter()
                .map(|s| PointShape {
                    name: s.name.clone(),
                    points: parameters
                        .iter()
                        .flat_map(|&u| parameters.iter().map(move |&v| s.point(u, v)))
                        .collect(),
                    grid: Some((n, n)),
                })
                .collect()
        }
        Population::Points(_) => {
            bail!("sample needs curves or surfaces, but the population holds points")
        }
    };
    Ok(Population::Points(shapes))
}

/// Refuses more than [`MAX_COORDINATES`] coordinates for `per_shape` points per shape
/// (`None` when that count overflowed).
fn check_size(per_shape: Option<usize>, population: &Population) -> Result<()> {
    let total = per_shape
        .and_then(|p| p.checked_mul(population.len()))
        .and_then(|p| p.checked_mul(population.dim()));
    match total {
        Some(total) if total <= MAX_COORDINATES => Ok(()),
        _ => bail!(
            "--count would sample more than {MAX_COORDINATES} coordinates in all ({} shapes \
             of dimension {}): choose a smaller --count",
            population.len(),
            population.dim()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_includes_both_ends_and_midpoint_neither() {
        assert_eq!(Scheme::Uniform.parameters(3).unwrap(), vec![0.0, 0.5, 1.0]);
        assert_eq!(Scheme::Midpoint.parameters(2).unwrap(), vec![0.25, 0.75]);
        assert_eq!(Scheme::Midpoint.parameters(1).unwrap(), vec![0.5]);
        assert!(Scheme::Uniform.parameters(1).is_err());
        assert!(Scheme::Midpoint.parameters(0).is_err());
    }
}
