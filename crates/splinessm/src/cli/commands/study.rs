//! `splinessm study`: the paper's numerical studies as commands that write their tables
//! (CSV) and plots (SVG) into a folder and print a summary.
//!
//! * `study reparam`: Fig. 11-12 (Sec. 6.3), the line-bump under the identity and the two
//!   reparameterizations of Fig. 10(b): `|C|` and `λ1` of the mid-point forms of
//!   formulations I and II against the number of landmarks, with their limits.
//! * `study surface`: Gauss quadrature of reparameterized surfaces (Sec. 4.2.1: no closed
//!   form), the error against the number of points per span on the plane-bump.
//!
//! Both refuse to write into a folder that is not empty unless `--force` is given; every
//! file is written atomically. docs/reparameterization.md shows the results.

mod reparam;
mod surface;

use anyhow::Result;

/// Arguments of `splinessm study`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Which study.
    #[command(subcommand)]
    study: Study,
}

/// The studies.
#[derive(clap::Subcommand, Debug)]
enum Study {
    /// Fig. 11-12: line-bump under the identity, Ra and Rb (Fig. 10(b)); |C| and lambda_1 of
    /// mid-point formulations I and II for nP = 10 .. N, with the limits (FI analytic,
    /// eq. 44; FII Gauss, 20 points per span).
    Reparam(reparam::Args),
    /// Plane-bump with one reparameterization per shape: error of Gauss formulations I and
    /// II with 1 .. N points per span against a finer reference.
    Surface(surface::Args),
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    match args.study {
        Study::Reparam(a) => reparam::run(a),
        Study::Surface(a) => surface::run(a),
    }
}
