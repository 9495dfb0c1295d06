//! `splinessm study surface`: Gauss quadrature of reparameterized surfaces against the
//! number of points per span (Sec. 4.2.1: no closed form exists, and no count is exact in
//! general).
//!
//! The plane-bump population (Fig. 6) with one reparameterization per shape, of two kinds
//! (the same as in `crates/covariance/tests/reparam_surfaces.rs`, which holds the numbers):
//!
//! * `smooth`: bi-quadratic on 4 x 4 uniform spans, the identity's interior coefficients
//!   moved by `0.06 sin(pi g_i) sin(pi g_j)` along a direction that turns from shape to
//!   shape. The shapes' knot lines pulled back through `R_i` are curves across the rule's
//!   cells, where `S_i(R_i)` is only C^1: Gauss converges algebraically.
//! * `cell-preserving`: bi-quadratic on the shapes' own knots, with a perturbation
//!   (amplitude 0.04) that vanishes on every knot line, so each knot rectangle is mapped
//!   onto itself and `S_i(R_i)` is one polynomial per cell: formulation I is exact with
//!   `(p + q) d + 1` points, formulation II converges geometrically.
//!
//! For each kind and formulation, the error `|C_n - C_ref|_F / |C_ref|_F` of `n = 1 ..
//! --max-points` Gauss points per span (per direction) against `--reference` points.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{bail, Result};
use splinessm_geometry::quadrature::MAX_GAUSS_POINTS;

use crate::output::{check_dir, StagedDir};

/// Arguments of `splinessm study surface`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Largest number of Gauss points per span (per direction).
    #[arg(long, default_value_t = 20, value_name = "N")]
    max_points: usize,
    /// Gauss points per span of the reference.
    #[arg(long, default_value_t = 40, value_name = "N")]
    reference: usize,
    /// Folder for the tables and plots (created; refused if not empty, unless --force).
    #[arg(
        short = 'o',
        long = "output",
        default_value = "study-surface",
        value_name = "DIR"
    )]
    dir: PathBuf,
    /// Write into DIR even if it is not empty, replacing files of an earlier run.
    #[arg(long)]
    force: bool,
}

/// Runs the study.
pub fn run(args: Args) -> Result<()> {
    if args.max_points == 0 || args.reference > MAX_GAUSS_POINTS {
        bail!("--max-points must be at least 1 and --reference at most {MAX_GAUSS_POINTS}");
    }
    if args.reference <= args.max_points {
        bail!(
            "--reference {} must exceed --max-points {}",
            args.reference,
            args.max_points
        );
    }
    check_dir(&args.dir, args.force, "-o")?;
    // Locked from here: a second run into the folder is refused before it does any work;
    // every file is staged and moved into place at the end: a failure leaves no part.
    let staged = StagedDir::new(&args.dir, args.force)?;
    let summary = splinessm::studies::surface_study(
        args.max_points,
        args.reference,
        staged.path(),
        &mut |line| eprintln!("{line}"),
    )?;
    staged.commit()?;
    write!(std::io::stdout(), "{summary}")?;
    writeln!(
        std::io::stdout(),
        "results in {}/ (surface.csv, summary.txt, surface-errors.svg, reparam-*.svg)",
        args.dir.display()
    )?;
    Ok(())
}
