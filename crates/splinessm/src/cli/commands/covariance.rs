//! `splinessm covariance`: the nS x nS covariance of a population (Sec. 2-4 of the paper)
//! with its Frobenius norm (eq. 48) and eigenvalues, as a readable summary or JSON, and
//! optionally the matrix as a NumPy `.npy` file (`--npy`, float64, C order, nS x nS).
//! `-o` writes by its extension: `.txt` the summary, `.json` the JSON object, `.npy` the
//! matrix.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use npyz::WriterBuilder;
use splinessm::{covariance, CovarianceSummary, Format, Population, MATRIX_UP_TO};

use crate::convert::ComputeArgs;
use crate::input::{self, LayoutArgs};
use crate::output::{distinct_outputs, format_of, Output, OutputArgs, Staged};

/// What `-o` writes: the summary (`.txt`), the JSON object (`.json`) or the matrix (`.npy`).
const OUTPUTS: &[Format] = &[Format::Txt, Format::Json, Format::Npy];

/// Shapes up to which the summary prints the whole matrix.
const PRINT_MATRIX_UP_TO: usize = 12;

/// Arguments of `splinessm covariance`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Population file (curves, surfaces or points).
    #[arg(value_name = "POP.json")]
    population: PathBuf,
    #[command(flatten)]
    layout: LayoutArgs,
    #[command(flatten)]
    compute: ComputeArgs,
    /// Print one JSON object (formulation, method, points, quadrature_error_estimate,
    /// quadrature_tolerance, quadrature_pieces, quadrature_points_per_piece, warnings,
    /// n_shapes, matrix, frobenius, eigenvalues, explained_variance) instead of a summary.
    #[arg(long)]
    json: bool,
    /// Also write the nS x nS matrix to this NumPy file (float64, C order; refused if it
    /// exists, unless --force).
    #[arg(long, value_name = "C.npy")]
    npy: Option<PathBuf>,
    #[command(flatten)]
    output: OutputArgs,
}

/// Stages the rows of a square matrix as a float64 `.npy` (NPY format, C order).
fn write_npy(rows: &[Vec<f64>], staged: &mut Staged, out: &Output) -> Result<()> {
    let n = rows.len() as u64;
    staged
        .write(out, |w: &mut dyn Write| {
            let mut npy = npyz::WriteOptions::<f64>::new()
                .default_dtype()
                .shape(&[n, n])
                .writer(w)
                .begin_nd()?;
            npy.extend(rows.iter().flatten().copied())?;
            npy.finish()?;
            Ok(())
        })
        .context("writing the .npy matrix")
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    distinct_outputs(&[("-o", args.output.path()), ("--npy", args.npy.as_deref())])?;
    let default = if args.json { Format::Json } else { Format::Txt };
    let format = format_of(args.output.path(), OUTPUTS, default)?;
    if args.json && format != Format::Json {
        bail!("--json writes JSON, but -o names a {format} file (name it .json)");
    }
    format_of(args.npy.as_deref(), &[Format::Npy], Format::Npy)?;
    let json = format == Format::Json;
    let output = args.output.open()?;
    let npy = match &args.npy {
        Some(p) if p.as_os_str() == "-" => {
            bail!("--npy needs a file name (the .npy is binary, not for standard output)")
        }
        Some(p) => Some(OutputArgs::to(p.clone(), args.output.force()).open()?),
        None => None,
    };
    args.compute.pool();
    let pop = input::load_population(&args.population, &args.layout)?;
    if (json || npy.is_some() || format == Format::Npy) && pop.len() > MATRIX_UP_TO {
        bail!(
            "{} shapes: JSON and .npy outputs hold the nS x nS matrix, which is refused beyond {MATRIX_UP_TO} shapes ({:.1e} numbers); write the summary (.txt) instead",
            pop.len(),
            (pop.len() as f64).powi(2)
        );
    }
    let options = args.compute.options(matches!(pop, Population::Points(_)))?;
    let cov = covariance(&pop, &options)?;
    let n = cov.n_shapes();
    // The nS x nS matrix only when it is printed (thousands of shapes make it large).
    let with_matrix = json || n <= PRINT_MATRIX_UP_TO || npy.is_some() || format == Format::Npy;
    let summary = CovarianceSummary::of(&pop, &cov, with_matrix, options.par)?;
    let rows = &summary.matrix;
    // Both files are staged and moved into place together: a failure leaves neither.
    let mut staged = Staged::new();
    if let Some(out) = &npy {
        write_npy(rows, &mut staged, out)?;
    }
    if format == Format::Npy {
        write_npy(rows, &mut staged, &output)?;
        return staged.commit();
    }
    staged.write(&output, |out: &mut dyn Write| {
        if json {
            // Through a JSON value, whose keys are sorted.
            serde_json::to_writer(&mut *out, &serde_json::to_value(&summary)?)?;
            writeln!(out)?;
        } else {
            writeln!(
                out,
                "population   {} ({} {}, dimension {})",
                args.population.display(),
                n,
                match pop.kind() {
                    splinessm::ShapeKind::Curve => "curves",
                    splinessm::ShapeKind::Surface => "surfaces",
                    splinessm::ShapeKind::Points => "point sets",
                },
                pop.dim()
            )?;
            let points = summary
                .points
                .map_or(String::new(), |p| format!(", {p} points"));
            writeln!(
                out,
                "covariance   formulation {}, {}{points}",
                summary.formulation, summary.method
            )?;
            if let (Some(e), Some(t), Some(pieces), Some(m)) = (
                summary.quadrature_error_estimate,
                summary.quadrature_tolerance,
                summary.quadrature_pieces,
                summary.quadrature_points_per_piece,
            ) {
                writeln!(
                    out,
                    "quadrature   error-controlled: {pieces} pieces of {m} points, estimated \
                     relative error {e:.2e} (tolerance {t:.1e})"
                )?;
            }
            for w in &summary.warnings {
                writeln!(out, "warning      {w}")?;
            }
            writeln!(
                out,
                "|C|          {:.10e}  (Frobenius norm, eq. 48)",
                summary.frobenius
            )?;
            writeln!(
                out,
                "eigenvalues  (descending; share of the total variance)"
            )?;
            for (m, (l, e)) in summary
                .eigenvalues
                .iter()
                .zip(&summary.explained_variance)
                .enumerate()
                .take(10)
            {
                writeln!(out, "  lambda_{:<3} {l:.10e}  {:5.1} %", m + 1, 100.0 * e)?;
            }
            if n <= PRINT_MATRIX_UP_TO {
                writeln!(out, "matrix")?;
                for r in rows {
                    let line: Vec<String> = r.iter().map(|x| format!("{x:>14.6e}")).collect();
                    writeln!(out, "  {}", line.join(" "))?;
                }
            } else {
                writeln!(out, "matrix       {n} x {n} (use --json to print it)")?;
            }
        }
        Ok(())
    })?;
    staged.commit()?;
    // The JSON carries its warnings; they are repeated where a reader sees them.
    if args.json || args.output.path().is_some() {
        for w in &summary.warnings {
            eprintln!("warning: {w}");
        }
    }
    Ok(())
}
