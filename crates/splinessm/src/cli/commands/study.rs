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

use std::io::Write;
use std::path::Path;

use anyhow::Result;
use splinessm_covariance::{Covariance, Par};

use crate::output::OutputArgs;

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

/// Writes a CSV table (header, then rows) atomically.
fn write_csv(path: &Path, header: &[&str], rows: &[Vec<String>]) -> Result<()> {
    OutputArgs::to(path.to_path_buf(), true)
        .open()?
        .write_with(|w: &mut dyn Write| {
            let mut csv = csv::Writer::from_writer(w);
            csv.write_record(header)?;
            for row in rows {
                csv.write_record(row)?;
            }
            csv.flush()?;
            Ok(())
        })
}

/// Writes text atomically.
fn write_text(path: &Path, text: &str) -> Result<()> {
    OutputArgs::to(path.to_path_buf(), true)
        .open()?
        .write_with(|w: &mut dyn Write| Ok(w.write_all(text.as_bytes())?))
}

/// `|C|` (eq. 48) and `λ1` of a covariance.
fn norm_and_lambda1(c: &Covariance) -> Result<(f64, f64)> {
    let lambda1 = c
        .spectrum(Par::Seq)?
        .eigenvalues
        .first()
        .copied()
        .unwrap_or(0.0);
    Ok((c.frobenius(Par::Seq), lambda1))
}

/// A number for a CSV cell: every digit that round-trips.
fn cell(x: f64) -> String {
    format!("{x:e}")
}
