//! `splinessm fit`: least-squares B-spline fits of point data (Li & Qian, Sec. 6.1;
//! `splinessm-fit`), written as a curve population (a surface population for point grids).
//!
//! The input is point data in any format `splinessm` reads: a points population file, a
//! numpy `.npy` array `(nS, nP, d)` / `(nS, nu, nv, d)`, or a `.csv` landmark table. The
//! defaults (`--parameterization chord --knots uniform`, free ends) solve exactly the
//! textbook problem `min sum_j |Q_j - S(t_j)|^2`, with no smoothing term.
//!
//! With `--closed` every point list is an outline gone round once and gets a closed
//! B-spline on periodic uniform knots (a closed-curve population): the data parameters
//! count the closing chord from the last point back to the first, and a last point that
//! repeats the first is dropped, with a note.
//!
//! The fitting error of every shape (RMS and maximum of `|Q_j - S(t_j)|`, in the data's
//! units) goes to standard error as a table, or as a summary for more than
//! [`TABLE_UP_TO`] shapes; `--report FILE.json` writes all of it.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::ValueEnum;
use splinessm::{
    fit, FitOptions, Fitted, Format, KnotPlacement, MeshOptions, Parameterization, ShapeId,
};

use crate::convert::ThreadsArgs;
use crate::input::{self, LayoutArgs};
use crate::output::{distinct_outputs, format_of, OutputArgs, Staged};

/// Shapes up to which the fitting errors are printed one line per shape.
pub const TABLE_UP_TO: usize = 20;

/// Arguments of `splinessm fit`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Point data: a points population file (.json), a numpy array (.npy) of shape
    /// (shapes, points, dim) or (shapes, nu, nv, dim), or a CSV table (.csv) of rows
    /// shape,x,y[,z].
    #[arg(value_name = "POINTS")]
    points: PathBuf,
    #[command(flatten)]
    layout: LayoutArgs,
    /// Degree of the fitted B-splines (both directions for grids).
    #[arg(long, default_value_t = 3, value_name = "P")]
    degree: usize,
    /// Control points of each fitted B-spline (per direction for grids).
    #[arg(long = "control-points", default_value_t = 10, value_name = "N")]
    control_points: usize,
    /// Data parameters: equidistant, chord length (Fig. 4(c)), or centripetal (Fig. 4(d)).
    #[arg(long, value_enum, default_value_t = ParameterizationArg::Chord)]
    parameterization: ParameterizationArg,
    /// Interior knots: uniform j/(n-p), or averaged from the data parameters (The NURBS
    /// Book eq. 9.68-9.69).
    #[arg(long, value_enum, default_value_t = KnotsArg::Uniform)]
    knots: KnotsArg,
    /// Pass exactly through the first and the last point of every shape (the corners of a
    /// grid).
    #[arg(long)]
    interpolate_ends: bool,
    /// Fit closed curves: every point list is an outline gone round once, fitted by a
    /// periodic B-spline on uniform knots (smooth where the last point joins the first). A
    /// last point that repeats the first is dropped. Not for grids, --knots average or
    /// --interpolate-ends.
    #[arg(long)]
    closed: bool,
    /// With --closed, planar outlines that run both ways (clockwise and
    /// counter-clockwise): `unify` reverses those against the rest, with a warning;
    /// `keep` refuses them.
    #[arg(long, value_enum, default_value = "unify", requires = "closed")]
    orientation: crate::convert::OrientationArg,
    /// Also write every shape's fitting error (RMS, max, worst point) to this JSON file.
    #[arg(long, value_name = "FILE.json")]
    report: Option<PathBuf>,
    #[command(flatten)]
    threads: ThreadsArgs,
    #[command(flatten)]
    output: OutputArgs,
}

/// `--parameterization`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ParameterizationArg {
    /// Equidistant: t_j = j / m.
    Uniform,
    /// Chord length: Δt_j ∝ |Q_j - Q_{j-1}|.
    Chord,
    /// Centripetal: Δt_j ∝ sqrt|Q_j - Q_{j-1}|.
    Centripetal,
}

impl From<ParameterizationArg> for Parameterization {
    fn from(p: ParameterizationArg) -> Self {
        match p {
            ParameterizationArg::Uniform => Parameterization::Uniform,
            ParameterizationArg::Chord => Parameterization::ChordLength,
            ParameterizationArg::Centripetal => Parameterization::Centripetal,
        }
    }
}

/// `--knots`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum KnotsArg {
    /// Uniformly spaced interior knots.
    Uniform,
    /// Averaged from the data parameters.
    Average,
}

impl From<KnotsArg> for KnotPlacement {
    fn from(k: KnotsArg) -> Self {
        match k {
            KnotsArg::Uniform => KnotPlacement::Uniform,
            KnotsArg::Average => KnotPlacement::Average,
        }
    }
}

/// Runs `splinessm fit`.
pub fn run(args: Args) -> Result<()> {
    args.threads.apply()?;
    distinct_outputs(&[
        ("-o", args.output.path()),
        ("--report", args.report.as_deref()),
    ])?;
    let format = format_of(args.output.path(), Format::SHAPES, Format::Json)?;
    format_of(args.report.as_deref(), &[Format::Json], Format::Json)?;
    let output = args.output.open()?;
    let report = match &args.report {
        Some(p) => Some(OutputArgs::to(p.clone(), args.output.force()).open()?),
        None => None,
    };
    let options = FitOptions {
        degree: args.degree,
        n_control: args.control_points,
        parameterization: args.parameterization.into(),
        knots: args.knots.into(),
        interpolate_ends: args.interpolate_ends,
    };
    let points = input::load_points(&args.points, &args.layout)?;
    let fitted = if args.closed {
        splinessm::fit_closed_with(&points, &options, args.orientation.orientation())
    } else {
        fit(&points, &options)
    }
    .map_err(|e| e.in_file(&args.points))?;
    print_dropped(&fitted);
    print_errors(&fitted);
    // Both files are staged and moved into place together: a failure leaves neither.
    let mut staged = Staged::new();
    if let Some(report) = &report {
        let value = fitted.report_json();
        staged
            .write(report, |w: &mut dyn Write| {
                serde_json::to_writer_pretty(&mut *w, &value)?;
                writeln!(w)?;
                Ok(())
            })
            .context("writing the report")?;
    }
    let mesh = MeshOptions::default();
    staged.write(&output, |out: &mut dyn Write| {
        Ok(splinessm::write_to(&fitted.population, out, format, &mesh)?)
    })?;
    staged.commit()
}

/// A note on standard error for every shape whose repeated last point a closed fit
/// dropped (one line for more than [`TABLE_UP_TO`] of them).
fn print_dropped(fitted: &Fitted) {
    let fits = &fitted.shapes;
    let dropped: Vec<usize> = (0..fits.len())
        .filter(|&i| fits[i].dropped_last_point)
        .collect();
    let id = |i: usize| ShapeId::new(i, fits[i].name.as_deref());
    if dropped.len() <= TABLE_UP_TO {
        for &i in &dropped {
            eprintln!(
                "note: {}: its last point repeats the first; dropped (a closed fit joins the \
                 ends itself)",
                id(i)
            );
        }
    } else {
        eprintln!(
            "note: {} shapes, the first {}, have a last point that repeats the first; dropped \
             (a closed fit joins the ends itself)",
            dropped.len(),
            id(dropped[0])
        );
    }
}

/// The shape's label in the table: its name, or `#index`.
fn label(fitted: &Fitted, i: usize) -> String {
    fitted.shapes[i]
        .name
        .clone()
        .unwrap_or_else(|| format!("#{i}"))
}

/// The fitting errors on standard error: a table, or a summary for many shapes, and a
/// warning for fits that swing between the points.
fn print_errors(fitted: &Fitted) {
    let fits = &fitted.shapes;
    let id = |i: usize| ShapeId::new(i, fits[i].name.as_deref());
    let condition = |c: Option<f64>| c.unwrap_or(f64::INFINITY);
    eprintln!("{}", fitted.description());
    if fits.len() <= TABLE_UP_TO {
        let width = (0..fits.len())
            .map(|i| label(fitted, i).chars().count())
            .max()
            .unwrap_or(5)
            .max(5);
        eprintln!(
            "{:<width$}  {:>6}  {:>10}  {:>10}  {:>10}  {:>9}  at point",
            "shape", "points", "RMS", "max", "between", "condition"
        );
        for (i, f) in fits.iter().enumerate() {
            eprintln!(
                "{:<width$}  {:>6}  {:>10.3e}  {:>10.3e}  {:>10.3e}  {:>9.1e}  {}",
                label(fitted, i),
                f.points,
                f.rms,
                f.max,
                f.between,
                condition(f.condition),
                f.worst_point
            );
        }
    } else {
        let s = &fitted.summary;
        eprintln!(
            "RMS error: mean {:.3e}, max {:.3e} ({}); max error {:.3e} ({}, point {}); \
             between the points {:.3e} ({}); largest condition number {:.1e} ({})",
            s.mean_rms,
            s.max_rms,
            id(s.worst_rms_shape),
            s.max,
            id(s.worst_max_shape),
            fits[s.worst_max_shape].worst_point,
            s.max_between,
            id(s.worst_between_shape),
            condition(s.max_condition),
            id(s.worst_condition_shape),
        );
    }
    for warning in fitted.warnings() {
        eprintln!("warning: {warning}");
    }
}
