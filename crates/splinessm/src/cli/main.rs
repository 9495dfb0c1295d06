//! `splinessm`: statistical shape models of populations of B-spline curves and surfaces
//! (Li & Qian, *Covariance Matrix of A Shape Population: A Tale on Spline Setting*).
//!
//! This file holds the command line (clap) and the dispatch to one module per subcommand
//! in `commands/`. To add a command `foo`: write `commands/foo.rs` with a clap
//! `pub struct Args` and `pub fn run(args: Args) -> anyhow::Result<()>`, declare it in
//! `commands/mod.rs`, and add a variant `Foo(commands::foo::Args)` to [`Command`] and its arm
//! to [`Command::run`]. Read populations with [`input::load`] and write results with
//! [`output::OutputArgs`] (several outputs through [`output::Staged`], checked with
//! [`output::distinct_outputs`]; a folder through [`output::check_dir`] and
//! [`output::StagedDir`]), so that every command refuses to overwrite without `--force`,
//! writes atomically and leaves no part of its outputs when it fails.
//!
//! Errors print as one line `error: ...` on stderr with exit code 1; usage errors keep
//! clap's exit code 2.

mod commands;
mod convert;
mod input;
mod output;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Statistical shape models of populations of B-spline curves and surfaces.
#[derive(Parser)]
#[command(name = "splinessm", version, about, long_about = None)]
struct Cli {
    /// What to do.
    #[command(subcommand)]
    command: Command,
}

/// The subcommands, one module of `commands/` each.
#[derive(Subcommand)]
enum Command {
    /// Sample every curve (N points) or surface (N x N grid) of a population, through its
    /// reparameterization when it has one, into a points population.
    Sample(commands::sample::Args),
    /// Least-squares B-spline fits of point data (.json, .npy or .csv): a curve per point
    /// list, a surface per grid; prints the fitting error of every shape.
    Fit(commands::fit::Args),
    /// The nS x nS covariance of a population (formulation I or II; analytic, Gauss or
    /// mid-point; discrete forms for points), its Frobenius norm and eigenvalues.
    Covariance(commands::covariance::Args),
    /// The statistical shape model: eigenvalues, mean and modes as B-splines, optionally
    /// after Procrustes alignment.
    Model(commands::model::Args),
    /// The mergeable moments (count, mean, scatter of the control points on one basis) of a
    /// population shard, as a binary file for `model --moments`.
    Moments(commands::moments::Args),
    /// Generalized Procrustes alignment of the continuous shapes (rotation, translation,
    /// optionally scale), written as a population with the names kept.
    Align(commands::align::Args),
    /// The scores of the shapes of a population on a shape model (in standard deviations)
    /// and each shape's residual distance to the model, as .json, .npy or .csv.
    Project(commands::project::Args),
    /// The shapes of a shape model for the rows of a scores file (the inverse of project),
    /// as a population.
    Reconstruct(commands::reconstruct::Args),
    /// The paper's example populations as population files: quarter-circles (points,
    /// eq. 49), line-bump (Fig. 9), plane-bump (Fig. 6).
    Example(commands::example::Args),
    /// The pipeline on the built-in line-bump population: population, covariance in both
    /// formulations, shape models, into one folder.
    Demo(commands::demo::Args),
    /// The paper's studies, tables (CSV) and plots (SVG) into a folder: `reparam` (Fig.
    /// 11-12, line-bump under three parameterizations), `surface` (Gauss error of
    /// reparameterized surfaces against the points per span).
    Study(commands::study::Args),
    /// Quality of the shape model on landmarks (Davies et al. 2002): compactness,
    /// generalization (leave one out) and specificity against the number of modes.
    Evaluate(commands::evaluate::Args),
    /// Correspondence optimization by minimum description length (eq. 47): reparameterize
    /// every curve or surface but the first; writes the optimized population, history, landmarks,
    /// report and plots into a folder.
    Optimize(commands::optimize::Args),
}

impl Command {
    /// Runs the subcommand.
    fn run(self) -> anyhow::Result<()> {
        match self {
            Command::Sample(args) => commands::sample::run(args),
            Command::Fit(args) => commands::fit::run(args),
            Command::Covariance(args) => commands::covariance::run(args),
            Command::Model(args) => commands::model::run(args),
            Command::Moments(args) => commands::moments::run(args),
            Command::Align(args) => commands::align::run(args),
            Command::Project(args) => commands::project::run(args),
            Command::Reconstruct(args) => commands::reconstruct::run(args),
            Command::Example(args) => commands::example::run(args),
            Command::Demo(args) => commands::demo::run(args),
            Command::Study(args) => commands::study::run(args),
            Command::Evaluate(args) => commands::evaluate::run(args),
            Command::Optimize(args) => commands::optimize::run(args),
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command.run() {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of standard output went away (`splinessm ... | head`): not an error.
        Err(err) if is_broken_pipe(&err) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {}", one_line(&err));
            ExitCode::FAILURE
        }
    }
}

/// Whether the error comes from writing to a closed pipe.
fn is_broken_pipe(err: &anyhow::Error) -> bool {
    let pipe = Some(std::io::ErrorKind::BrokenPipe);
    err.chain().any(|c| {
        c.downcast_ref::<std::io::Error>().map(std::io::Error::kind) == pipe
            // serde_json's own error hides the I/O error it wraps from the chain.
            || c.downcast_ref::<serde_json::Error>()
                .and_then(serde_json::Error::io_error_kind)
                == pipe
    })
}

/// The error and its causes joined by `": "` on one line. A cause whose message the line
/// already ends with is left out (errors that print their source in their own message).
fn one_line(err: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in err.chain() {
        let message = cause.to_string();
        if line.ends_with(&message) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&message);
    }
    line.replace(['\n', '\r'], " ")
}
