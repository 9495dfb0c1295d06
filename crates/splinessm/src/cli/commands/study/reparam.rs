//! `splinessm study reparam`: Fig. 11-12 of the paper (Sec. 6.3).
//!
//! The line-bump population (Fig. 9) under three parameterizations, each applied to all
//! four shapes: the identity, `Ra` and `Rb` (Fig. 10(b), `splinessm_paper::
//! line_bump_reparams`). For `nP` mid-points from 10 to `--max-points` (log-spaced, 8 per
//! decade) it computes `|C|` (eq. 48) and `λ1` of mid-point formulation I (eq. 26, with
//! `R`) and II (eq. 28-29 on the samples `S_i(R(u_j))`), and their limits: formulation I in
//! closed form (eq. 20, and eq. 44 under `R`), formulation II by Gauss with 20 points per
//! span, as the paper's dotted lines. Formulation I converges to a different value for each
//! parameterization, formulation II to one value for all three.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{bail, Result};

use crate::output::{check_dir, StagedDir};

/// The largest `--max-points` (a hundred times the paper's; larger ran for hours or aborted
/// on a failed allocation).
const MAX_POINTS: usize = 1_000_000;

/// Arguments of `splinessm study reparam`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Largest number of mid-points nP per curve (the paper goes to 10^4).
    #[arg(long, default_value_t = 10_000, value_name = "N")]
    max_points: usize,
    /// Folder for the tables and plots (created; refused if not empty, unless --force).
    #[arg(
        short = 'o',
        long = "output",
        default_value = "study-reparam",
        value_name = "DIR"
    )]
    dir: PathBuf,
    /// Write into DIR even if it is not empty, replacing files of an earlier run.
    #[arg(long)]
    force: bool,
}

/// Runs the study.
pub fn run(args: Args) -> Result<()> {
    if args.max_points < 10 {
        bail!(
            "--max-points {}: the study starts at 10 mid-points",
            args.max_points
        );
    }
    if args.max_points > MAX_POINTS {
        bail!(
            "--max-points {}: at most {MAX_POINTS} (the paper goes to 10^4; 10^6 takes about a minute)",
            args.max_points
        );
    }
    check_dir(&args.dir, args.force, "-o")?;
    // Locked from here: a second run into the folder is refused before it does any work;
    // every file is staged and moved into place at the end: a failure leaves no part.
    let staged = StagedDir::new(&args.dir, args.force)?;
    let summary = splinessm::studies::reparam_study(args.max_points, staged.path())?;
    staged.commit()?;
    write!(std::io::stdout(), "{summary}")?;
    writeln!(
        std::io::stdout(),
        "results in {}/ (reparam.csv, summary.txt, fig10*.svg, fig11*.svg, fig12*.svg)",
        args.dir.display()
    )?;
    Ok(())
}
