//! The study of Fig. 11-12 of the paper (Sec. 6.3).
//!
//! The line-bump population (Fig. 9) under three parameterizations, each applied to all
//! four shapes: the identity, `Ra` and `Rb` (Fig. 10(b), `splinessm_paper::
//! line_bump_reparams`). For `nP` mid-points from 10 to ``max_points`` (log-spaced, 8 per
//! decade) it computes `|C|` (eq. 48) and `λ1` of mid-point formulation I (eq. 26, with
//! `R`) and II (eq. 28-29 on the samples `S_i(R(u_j))`), and their limits: formulation I in
//! closed form (eq. 20, and eq. 44 under `R`), formulation II by Gauss with 20 points per
//! span, as the paper's dotted lines. Formulation I converges to a different value for each
//! parameterization, formulation II to one value for all three.

use std::fmt::Write as _;
use std::path::Path;

use splinessm_covariance::{
    curve_covariance, CovarianceOptions, CurvePopulation, Formulation, Method, Par,
};
use splinessm_geometry::CurveReparam;
use splinessm_plot::{chart, curves_plot, functions_plot, Chart, Legend, Mark, Series};

use super::{cell, norm_and_lambda1, write_csv, write_text};
use crate::error::{Error, Result};

/// Gauss points per span of the formulation II limit (the paper's `nG = 20`).
const LIMIT_GAUSS_POINTS: usize = 20;
/// Landmarks per shape in the landmark plots (the paper's Fig. 13 uses 19).
const LANDMARK_PLOT_POINTS: usize = 19;
/// The largest `max_points` (a hundred times the paper's; larger ran for hours or aborted
/// on a failed allocation).
const MAX_POINTS: usize = 1_000_000;

/// Mid-point counts per decade of `nP`.
const PER_DECADE: usize = 8;

/// One parameterization of the study.
struct Case {
    /// Its name in tables and legends.
    name: &'static str,
    /// `R`, or `None` for the identity.
    reparam: Option<CurveReparam>,
}

/// One row of the results.
struct Row {
    case: &'static str,
    formulation: Formulation,
    method: Method,
    points: usize,
    norm: f64,
    lambda1: f64,
}

/// `nP` from 10 to `max`, `PER_DECADE` a decade, rounded and without repeats, `max`
/// included.
fn landmark_counts(max: usize) -> Vec<usize> {
    let decades = (max as f64 / 10.0).log10();
    let steps = (decades * PER_DECADE as f64).ceil() as usize;
    let mut out: Vec<usize> = (0..=steps)
        .map(|k| (10.0 * 10f64.powf(k as f64 / PER_DECADE as f64)).round() as usize)
        .map(|n| n.min(max))
        .collect();
    out.dedup();
    out
}

fn options(formulation: Formulation, method: Method, points: Option<usize>) -> CovarianceOptions {
    CovarianceOptions {
        formulation,
        method: Some(method),
        points,
        tolerance: splinessm_covariance::DEFAULT_TOLERANCE,
        par: Par::Seq,
    }
}

fn formulation_name(f: Formulation) -> &'static str {
    crate::covariance::formulation_name(f)
}

/// Runs the study with mid-point counts from 10 to `max_points` and writes its files into
/// `dir`: `reparam.csv` (parameterization, formulation, method, points, norm, lambda1),
/// `summary.txt`, and the plots `fig10*.svg`, `fig11*.svg`, `fig12*.svg`. Returns the
/// summary.
///
/// # Errors
/// [`Error::Invalid`] for `max_points` outside 10 ..= 1 000 000; the computation's or the
/// files' errors.
pub fn reparam_study(max_points: usize, dir: &Path) -> Result<String> {
    if !(10..=MAX_POINTS).contains(&max_points) {
        return Err(Error::Invalid(format!(
            "{max_points} mid-points: the study takes 10 to {MAX_POINTS} (the paper goes to \
             10^4; 10^6 takes about a minute)"
        )));
    }
    let curves = splinessm_paper::line_bump(splinessm_paper::PAPER_N_SHAPES)?;
    let r = splinessm_paper::line_bump_reparams();
    let cases = [
        Case {
            name: "identity",
            reparam: None,
        },
        Case {
            name: "Ra",
            reparam: Some(r.ra),
        },
        Case {
            name: "Rb",
            reparam: Some(r.rb),
        },
    ];
    let counts = landmark_counts(max_points);
    let mut rows = Vec::new();
    for case in &cases {
        let pop = CurvePopulation::try_new(curves.clone(), vec![case.reparam.clone(); 4])?;
        for formulation in [Formulation::I, Formulation::II] {
            let (method, points) = match formulation {
                Formulation::I => (Method::Analytic, None),
                Formulation::II => (Method::Gauss, Some(LIMIT_GAUSS_POINTS)),
            };
            let limit = curve_covariance(&pop, &options(formulation, method, points))?;
            let (norm, lambda1) = norm_and_lambda1(&limit)?;
            rows.push(Row {
                case: case.name,
                formulation,
                method,
                points: points.unwrap_or(0),
                norm,
                lambda1,
            });
            for &n in &counts {
                let c = curve_covariance(&pop, &options(formulation, Method::Midpoint, Some(n)))?;
                let (norm, lambda1) = norm_and_lambda1(&c)?;
                rows.push(Row {
                    case: case.name,
                    formulation,
                    method: Method::Midpoint,
                    points: n,
                    norm,
                    lambda1,
                });
            }
        }
    }
    let table: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.case.to_string(),
                formulation_name(r.formulation).to_string(),
                crate::covariance::method_name(Some(r.method)).to_string(),
                r.points.to_string(),
                cell(r.norm),
                cell(r.lambda1),
            ]
        })
        .collect();
    write_csv(
        &dir.join("reparam.csv"),
        &[
            "parameterization",
            "formulation",
            "method",
            "points",
            "norm",
            "lambda1",
        ],
        &table,
    )?;
    let (x0, x1) = (10.0, max_points as f64);
    let plots = [
        ("fig11a-norm-I.svg", Formulation::I, false),
        ("fig11b-norm-II.svg", Formulation::II, false),
        ("fig12a-lambda1-I.svg", Formulation::I, true),
        ("fig12b-lambda1-II.svg", Formulation::II, true),
    ];
    for (file, formulation, lambda) in plots {
        let tag = formulation_name(formulation);
        let quantity = if lambda { "λ1" } else { "|C|" };
        let (figure, limit_kind, legend) = match formulation {
            Formulation::I => ("a", "analytic, eq. 44", Legend::MiddleRight),
            Formulation::II => ("b", "Gauss, 20 points/span", Legend::UpperRight),
        };
        let title = format!(
            "{quantity}, mid-point formulation {tag} (Fig. 1{}({figure})); dashed: limits ({limit_kind})",
            if lambda { 2 } else { 1 }
        );
        let mut c = Chart::new(&title, "landmarks per curve nP", quantity)
            .log_x(true)
            .legend(legend);
        for (k, case) in cases.iter().enumerate() {
            let value = |r: &Row| if lambda { r.lambda1 } else { r.norm };
            let mine = || {
                rows.iter()
                    .filter(move |r| r.case == case.name && r.formulation == formulation)
            };
            let points: Vec<(f64, f64)> = mine()
                .filter(|r| r.method == Method::Midpoint)
                .map(|r| (r.points as f64, value(r)))
                .collect();
            let limit = mine()
                .find(|r| r.method != Method::Midpoint)
                .map_or(f64::NAN, value);
            c = c
                .with_color(
                    Series::new(format!("C_{tag} ({})", case.name), points),
                    Mark::LineMarkers,
                    k,
                )
                .with_color(
                    Series::horizontal(format!("limit ({})", case.name), limit, x0, x1),
                    Mark::Dashed,
                    k,
                );
        }
        chart(&dir.join(file), &c)?;
    }
    plot_reparams(dir, &cases)?;
    let summary = summary(&rows, &counts);
    write_text(&dir.join("summary.txt"), &summary)?;
    Ok(summary)
}

/// Fig. 10: the reparameterizations, and the landmarks they place on the shapes.
fn plot_reparams(dir: &std::path::Path, cases: &[Case]) -> Result<()> {
    let grid: Vec<f64> = (0..=200).map(|k| k as f64 / 200.0).collect();
    let functions: Vec<Series> = cases
        .iter()
        .map(|c| {
            let r = |u: f64| c.reparam.as_ref().map_or(u, |r| r.eval(u));
            Series::new(c.name, grid.iter().map(|&u| (u, r(u))).collect())
        })
        .collect();
    functions_plot(
        &dir.join("fig10b-reparams.svg"),
        "Reparameterizations R(u) (Fig. 10(b))",
        &functions,
    )?;
    let curves = splinessm_paper::line_bump(splinessm_paper::PAPER_N_SHAPES)?;
    let shapes: Vec<Vec<[f64; 2]>> = curves
        .iter()
        .map(|s| grid.iter().map(|&u| xy(&s.point(u))).collect())
        .collect();
    for (file, case) in [
        ("fig10a-landmarks-identity.svg", &cases[0]),
        ("fig10c-landmarks-ra.svg", &cases[1]),
        ("fig10d-landmarks-rb.svg", &cases[2]),
    ] {
        let n = LANDMARK_PLOT_POINTS;
        let u: Vec<f64> = (0..n)
            .map(|j| (j as f64 + 0.5) / n as f64)
            .map(|u| case.reparam.as_ref().map_or(u, |r| r.eval(u)))
            .collect();
        let marks: Vec<Vec<[f64; 2]>> = curves
            .iter()
            .map(|s| u.iter().map(|&x| xy(&s.point(x))).collect())
            .collect();
        curves_plot(
            &dir.join(file),
            &format!("line-bump, {n} mid-point landmarks under {}", case.name),
            &shapes,
            Some(&marks),
        )?;
    }
    Ok(())
}

fn xy(p: &[f64]) -> [f64; 2] {
    [p[0], p.get(1).copied().unwrap_or(0.0)]
}

/// The table printed at the end: each parameterization and formulation at the largest
/// `nP`, against its limit.
fn summary(rows: &[Row], counts: &[usize]) -> String {
    let last = *counts.last().unwrap_or(&0);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "line-bump (Fig. 9) under a common reparameterization: mid-point nP = {} .. {last} ({} counts), limits FI analytic (eq. 44), FII Gauss 20 points/span",
        counts.first().unwrap_or(&0),
        counts.len()
    );
    let _ = writeln!(
        s,
        "{:<9} {:<4} {:>12} {:>12} {:>9} {:>12} {:>12} {:>9}",
        "param", "form", "|C| nP=max", "|C| limit", "rel.diff", "λ1 nP=max", "λ1 limit", "rel.diff"
    );
    for formulation in [Formulation::I, Formulation::II] {
        for case in ["identity", "Ra", "Rb"] {
            let find = |mid: bool| {
                rows.iter().find(|r| {
                    r.case == case
                        && r.formulation == formulation
                        && (r.method == Method::Midpoint) == mid
                        && (!mid || r.points == last)
                })
            };
            let (Some(m), Some(l)) = (find(true), find(false)) else {
                continue;
            };
            let _ = writeln!(
                s,
                "{:<9} {:<4} {:>12.6} {:>12.6} {:>9.2e} {:>12.6} {:>12.6} {:>9.2e}",
                case,
                formulation_name(formulation),
                m.norm,
                l.norm,
                (m.norm - l.norm).abs() / l.norm,
                m.lambda1,
                l.lambda1,
                (m.lambda1 - l.lambda1).abs() / l.lambda1
            );
        }
    }
    let spread = |f: Formulation| {
        let v: Vec<f64> = rows
            .iter()
            .filter(|r| r.formulation == f && r.method != Method::Midpoint)
            .map(|r| r.norm)
            .collect();
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        (hi - lo) / hi
    };
    let _ = writeln!(
        s,
        "spread of the limits |C| over the three parameterizations: formulation I {:.2e}, formulation II {:.2e} (Fig. 11: I depends on the parameterization, II does not)",
        spread(Formulation::I),
        spread(Formulation::II)
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn landmark_counts_are_log_spaced_and_end_at_max() {
        let c = landmark_counts(10_000);
        assert_eq!(c.first(), Some(&10));
        assert_eq!(c.last(), Some(&10_000));
        assert_eq!(c.len(), 3 * PER_DECADE + 1);
        assert!(c.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(landmark_counts(10), vec![10]);
        assert_eq!(*landmark_counts(150).last().unwrap(), 150);
    }
}
