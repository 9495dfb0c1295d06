//! One plot of each kind, to look at: `cargo run -p splinessm-plot --example gallery -- DIR`.

use std::path::PathBuf;

use splinessm_plot::*;

fn main() -> Result<(), PlotError> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    let n: Vec<f64> = (0..=12).map(|k| 10f64.powf(1.0 + k as f64 / 4.0)).collect();
    let conv = |limit: f64, c: f64| n.iter().map(|&x| (x, limit + c / x)).collect::<Vec<_>>();
    let mut c =
        Chart::new("|C| under formulation I (mid-point)", "landmarks nP", "|C|").log_x(true);
    for (k, (name, limit)) in [("identity", 18.38), ("Ra", 18.15), ("Rb", 11.35)]
        .into_iter()
        .enumerate()
    {
        c = c
            .with_color(
                Series::new(
                    format!("C_I ({name})"),
                    conv(limit, 20.0 * (k as f64 - 1.0)),
                ),
                Mark::LineMarkers,
                k,
            )
            .with_color(
                Series::horizontal(format!("limit ({name})"), limit, 10.0, 1e4),
                Mark::Dashed,
                k,
            );
    }
    chart(&dir.join("chart.svg"), &c)?;
    let e: Vec<(f64, f64)> = (1..=20)
        .map(|k| (k as f64, 10f64.powf(-0.9 * k as f64)))
        .collect();
    chart(
        &dir.join("errors.svg"),
        &Chart::new("error", "Gauss points per span", "relative error")
            .log_y(true)
            .with(Series::new("FI", e), Mark::LineMarkers),
    )?;
    let f = |name: &str, g: &dyn Fn(f64) -> f64| {
        Series::new(
            name,
            (0..=50)
                .map(|k| k as f64 / 50.0)
                .map(|u| (u, g(u)))
                .collect(),
        )
    };
    functions_plot(
        &dir.join("functions.svg"),
        "reparameterizations",
        &[
            f("identity", &|u| u),
            f("Ra", &|u| u.powf(1.1)),
            f("Rb", &|u| u.powf(0.4)),
        ],
    )?;
    let curves: Vec<Vec<[f64; 2]>> = (0..4)
        .map(|i| {
            (0..=600)
                .map(|k| {
                    let x = k as f64 / 10.0;
                    let c = 21.0 + 6.0 * i as f64;
                    [
                        x,
                        if (x - c).abs() < 3.0 {
                            14.0
                        } else if (x - c).abs() < 9.0 {
                            14.0 * (9.0 - (x - c).abs()) / 6.0
                        } else {
                            0.0
                        },
                    ]
                })
                .collect()
        })
        .collect();
    let marks: Vec<Vec<[f64; 2]>> = curves
        .iter()
        .map(|c| c.iter().step_by(33).copied().collect())
        .collect();
    curves_plot(
        &dir.join("curves.svg"),
        "line-bumps with 19 landmarks",
        &curves,
        Some(&marks),
    )
}
