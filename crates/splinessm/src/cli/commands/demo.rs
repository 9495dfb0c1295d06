//! `splinessm demo`: the pipeline on a built-in population (the paper's line-bump, Fig. 9):
//! the population file, its covariance in formulation I (analytic, eq. 20) and II (Gauss,
//! eq. 12), the shape model with its mean +- 2 sd variations and their plot, and the correspondence
//! optimization by minimum description length (eq. 47, formulation II), into one folder.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Result;
use splinessm::{ExampleName, SamplingScheme};
use splinessm_io::write_population_to;

use crate::convert::{ComputeArgs, FormulationArg};
use crate::output::{check_dir, OutputArgs, StagedDir};

/// Arguments of `splinessm demo`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Folder for the results (created; refused if it exists and is not empty, unless
    /// --force).
    #[arg(long, default_value = "splinessm-demo", value_name = "DIR")]
    dir: PathBuf,
    /// Replace files of an earlier demo in DIR.
    #[arg(long)]
    force: bool,
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    check_dir(&args.dir, args.force, "--dir")?;
    // Locked from here; the files are staged and moved into place together.
    let stage = StagedDir::new(&args.dir, args.force)?;
    let staged = stage.path().to_path_buf();
    let file = |name: &str| OutputArgs::to(staged.join(name), true);
    let pop = splinessm::example_population(ExampleName::LineBump, None, SamplingScheme::Angle)?;
    let pop_path = args.dir.join("line-bump.json");
    file("line-bump.json")
        .open()?
        .write_with(|w: &mut dyn Write| Ok(write_population_to(w, &pop)?))?;
    let mut report = String::new();
    report.push_str(&format!(
        "population  {} (4 quadratic B-spline curves, 12 control points each)\n",
        pop_path.display()
    ));
    for (formulation, label) in [
        (FormulationArg::I, "I (analytic, eq. 20)"),
        (FormulationArg::II, "II (Gauss, eq. 12)"),
    ] {
        let compute = ComputeArgs {
            formulation,
            method: None,
            points: None,
            tolerance: splinessm_covariance::DEFAULT_TOLERANCE,
            threads: None,
        };
        let options = compute.options(false)?;
        let cov = splinessm::covariance(&pop, &options)?;
        let spectrum = cov.spectrum(options.par)?;
        let tag = if formulation == FormulationArg::I {
            "I"
        } else {
            "II"
        };
        let model = super::model::build(&pop, &compute, None, None)?;
        let model_name = format!("model-{tag}.json");
        let variations_name = format!("variations-{tag}.json");
        let mut files = crate::output::Staged::new();
        super::model::write_model(&model, &mut files, &file(&model_name).open()?)?;
        super::model::write_variations(
            &model,
            2.0,
            3,
            &mut files,
            &file(&variations_name).open()?,
            splinessm::Format::Json,
        )?;
        files.commit()?;
        let plot_name = format!("model-{tag}.svg");
        super::model::write_plot(
            &model,
            (2.0, 3),
            &format!("shape model of line-bump (4 shapes, formulation {tag})"),
            (&staged.join(&plot_name), &args.dir.join(&plot_name)),
            &splinessm::FigureStyle::default(),
        )?;
        report.push_str(&format!(
            "formulation {label}: |C| = {:.6}, lambda_1 = {:.6} ({:.1} % of the variance)\n  model       {}\n  variations  {} (mean, mean +- 2 sd of modes 1-3)\n  plot        {} (spectrum and modes 1-3)\n",
            spectrum.frobenius(),
            spectrum.eigenvalues[0],
            100.0 * spectrum.explained_variance()[0],
            args.dir.join(&model_name).display(),
            args.dir.join(&variations_name).display(),
            args.dir.join(&plot_name).display(),
        ));
    }
    report.push_str("Formulation II does not depend on the parameterization (Sec. 6.3); see docs/examples.md.\n");
    file("summary.txt")
        .open()?
        .write_with(|w: &mut dyn Write| Ok(w.write_all(report.as_bytes())?))?;
    // Held while the optimization writes into its own folder inside.
    let _lock = stage.commit()?;
    say(&report)?;
    say("correspondence optimization (formulation II, eq. 47):\n")?;
    super::optimize::run(super::optimize::Args::defaults(
        pop_path.clone(),
        args.dir.join("optimize"),
        args.force,
    ))?;
    writeln!(
        std::io::stdout(),
        "all results in {}/ (summary.txt, line-bump.json, model-*.json, variations-*.json, model-*.svg, optimize/)",
        args.dir.display()
    )?;
    Ok(())
}

/// Prints `text` on standard output; a reader that went away (`splinessm demo | head`) does
/// not stop the demo, whose results are its files.
fn say(text: &str) -> Result<()> {
    match std::io::stdout().write_all(text.as_bytes()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        written => Ok(written?),
    }
}
