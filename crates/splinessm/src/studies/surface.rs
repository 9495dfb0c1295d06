//! The surface study: Gauss quadrature of reparameterized surfaces against the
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
//! `max_points`` Gauss points per span (per direction) against ``reference`` points.

use std::fmt::Write as _;
use std::path::Path;

use splinessm_covariance::{
    surface_covariance, Covariance, CovarianceOptions, Formulation, Method, Par, SurfacePopulation,
};
use splinessm_geometry::quadrature::MAX_GAUSS_POINTS;
use splinessm_geometry::SurfaceReparam;
use splinessm_paper::{cellwise_reparam, smooth_reparam};
use splinessm_plot::{chart, Chart, Legend, Mark, Series};

use super::{cell, norm_and_lambda1, write_csv, write_text};
use crate::error::{Error, Result};

/// Amplitude of the smooth reparameterizations (in parameter units).
const SMOOTH_AMPLITUDE: f64 = 0.06;
/// Amplitude of the cell-preserving reparameterizations (at most 0.02 inside a span of
/// 1/9; `det J > 0` holds up to about 0.055).
const CELLWISE_AMPLITUDE: f64 = 0.04;

/// One row of the results.
struct Row {
    case: &'static str,
    formulation: Formulation,
    points: usize,
    norm: f64,
    lambda1: f64,
    error: f64,
}

fn gauss(pop: &SurfacePopulation, formulation: Formulation, n: usize) -> Result<Covariance> {
    let options = CovarianceOptions {
        formulation,
        method: Some(Method::Gauss),
        points: Some(n),
        tolerance: splinessm_covariance::DEFAULT_TOLERANCE,
        par: Par::Seq,
    };
    Ok(surface_covariance(pop, &options)?)
}

/// Runs the study with 1 ..= `max_points` Gauss points per span against `reference`
/// points, and writes its files into `dir`: `surface.csv`, `summary.txt` and the plots.
/// `progress` is told each case as it starts. Returns the summary.
///
/// # Errors
/// [`Error::Invalid`] unless `1 <= max_points < reference <= 64`; the computation's or the
/// files' errors.
pub fn surface_study(
    max_points: usize,
    reference_points: usize,
    dir: &Path,
    progress: &mut dyn FnMut(&str),
) -> Result<String> {
    if max_points == 0 || reference_points > MAX_GAUSS_POINTS || reference_points <= max_points {
        return Err(Error::Invalid(format!(
            "{max_points} points per span against a reference of {reference_points}: the study needs \
             1 <= points < reference <= {MAX_GAUSS_POINTS}"
        )));
    }
    let max = max_points.min(MAX_GAUSS_POINTS);
    let surfaces = splinessm_paper::plane_bump(splinessm_paper::PAPER_N_SHAPES)?;
    let ns = surfaces.len();
    let knots = surfaces[0].knots_u().clone();
    let cases: [(&'static str, Vec<Option<SurfaceReparam>>); 2] = [
        (
            "smooth",
            (0..ns)
                .map(|k| Ok(Some(smooth_reparam(k, ns, SMOOTH_AMPLITUDE)?)))
                .collect::<Result<_>>()?,
        ),
        (
            "cell-preserving",
            (0..ns)
                .map(|k| Ok(Some(cellwise_reparam(&knots, k, ns, CELLWISE_AMPLITUDE)?)))
                .collect::<Result<_>>()?,
        ),
    ];
    let mut rows = Vec::new();
    for (name, reparams) in &cases {
        let pop = SurfacePopulation::try_new(surfaces.clone(), reparams.clone())?;
        for formulation in [Formulation::I, Formulation::II] {
            progress(&format!(
                "{name}, formulation {}: reference with {} points per span, then 1 .. {max}",
                crate::covariance::formulation_name(formulation),
                reference_points
            ));
            let reference = gauss(&pop, formulation, reference_points)?;
            let (norm, lambda1) = norm_and_lambda1(&reference)?;
            rows.push(Row {
                case: name,
                formulation,
                points: reference_points,
                norm,
                lambda1,
                error: 0.0,
            });
            for n in 1..=max {
                let c = gauss(&pop, formulation, n)?;
                let error = relative_difference(&reference, &c);
                let (norm, lambda1) = norm_and_lambda1(&c)?;
                rows.push(Row {
                    case: name,
                    formulation,
                    points: n,
                    norm,
                    lambda1,
                    error,
                });
            }
        }
    }
    let table: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.case.to_string(),
                crate::covariance::formulation_name(r.formulation).to_string(),
                r.points.to_string(),
                cell(r.norm),
                cell(r.lambda1),
                cell(r.error),
            ]
        })
        .collect();
    write_csv(
        &dir.join("surface.csv"),
        &[
            "reparameterization",
            "formulation",
            "points",
            "norm",
            "lambda1",
            "error",
        ],
        &table,
    )?;
    let mut c = Chart::new(
        &format!(
            "plane-bump, one reparameterization per shape: Gauss error against {} points",
            reference_points
        ),
        "Gauss points per span (per direction)",
        "|C_n - C_ref| / |C_ref|",
    )
    .log_y(true)
    .legend(Legend::UpperRight);
    for (k, (name, _)) in cases.iter().enumerate() {
        for (j, formulation) in [Formulation::I, Formulation::II].into_iter().enumerate() {
            let points: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.case == *name && r.formulation == formulation)
                .filter(|r| r.points != reference_points)
                .map(|r| (r.points as f64, r.error))
                .collect();
            let tag = crate::covariance::formulation_name(formulation);
            c = c.with_color(
                Series::new(format!("F{tag}, {name}"), points),
                Mark::LineMarkers,
                2 * k + j,
            );
        }
    }
    chart(&dir.join("surface-errors.svg"), &c)?;
    for (name, reparams) in &cases {
        if let Some(Some(r)) = reparams.first() {
            plot_grid(&dir.join(format!("reparam-{name}.svg")), name, r)?;
        }
    }
    let summary = summary(&rows, reference_points, max);
    write_text(&dir.join("summary.txt"), &summary)?;
    Ok(summary)
}

/// The image under `R` of the lines `u = k/18` and `v = k/18` (the shapes' knot lines are
/// those of even `k`).
fn plot_grid(path: &std::path::Path, name: &str, r: &SurfaceReparam) -> Result<()> {
    let t: Vec<f64> = (0..=200).map(|k| k as f64 / 200.0).collect();
    let mut c = Chart::new(
        &format!("R of shape 1 ({name}): images of u, v = k/18"),
        "R_u",
        "R_v",
    )
    .x_range(0.0, 1.0)
    .y_range(0.0, 1.0)
    .size(640, 640)
    .legend(Legend::Hidden);
    for k in 0..=18 {
        let a = k as f64 / 18.0;
        let line = |f: &dyn Fn(f64) -> [f64; 2]| {
            Series::new("", t.iter().map(|&x| f(x)).map(|p| (p[0], p[1])).collect())
        };
        c = c
            .with_color(line(&|x| r.eval(a, x)), Mark::Line, 0)
            .with_color(line(&|x| r.eval(x, a)), Mark::Line, 1);
    }
    Ok(chart(path, &c)?)
}

/// `|A - B|_F / |A|_F` of two covariance matrices.
fn relative_difference(a: &Covariance, b: &Covariance) -> f64 {
    let (a, b) = (a.matrix(Par::Seq), b.matrix(Par::Seq));
    let (mut diff, mut norm) = (0.0f64, 0.0f64);
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            diff += (a[(i, j)] - b[(i, j)]).powi(2);
            norm += a[(i, j)].powi(2);
        }
    }
    (diff / norm).sqrt()
}

/// The error table printed at the end.
fn summary(rows: &[Row], reference: usize, max: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "plane-bump (Fig. 6), one reparameterization per shape: relative Frobenius error of Gauss with n points per span against {reference} points"
    );
    let keys = [
        ("smooth", Formulation::I),
        ("smooth", Formulation::II),
        ("cell-preserving", Formulation::I),
        ("cell-preserving", Formulation::II),
    ];
    let _ = write!(s, "{:>3}", "n");
    for (case, f) in keys {
        let _ = write!(
            s,
            " {:>22}",
            format!("{case} F{}", crate::covariance::formulation_name(f))
        );
    }
    let _ = writeln!(s);
    let find = |case: &str, f: Formulation, n: usize| {
        rows.iter()
            .find(|r| r.case == case && r.formulation == f && r.points == n)
    };
    for n in 1..=max {
        let _ = write!(s, "{n:>3}");
        for (case, f) in keys {
            let e = find(case, f, n).map_or(f64::NAN, |r| r.error);
            let _ = write!(s, " {e:>22.2e}");
        }
        let _ = writeln!(s);
    }
    let _ = write!(s, "ref");
    for (case, f) in keys {
        let v = find(case, f, reference).map_or(f64::NAN, |r| r.norm);
        let _ = write!(s, " {:>22}", format!("|C| = {v:.6}"));
    }
    let _ = writeln!(s);
    s
}
