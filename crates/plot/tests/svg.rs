//! Every plot is a complete SVG file with its series named, whatever the data: empty
//! series, NaN, infinities and non-positive values on log axes are skipped, not fatal.

use std::fs;
use std::path::Path;

use splinessm_plot::*;

fn read(path: &Path) -> String {
    let s = fs::read_to_string(path).unwrap();
    assert!(s.starts_with("<svg"), "{}", &s[..s.len().min(80)]);
    assert!(s.trim_end().ends_with("</svg>"));
    s
}

/// Numbers in the SVG's coordinates (everything outside its texts): none may be NaN or
/// infinite.
fn assert_no_bad_numbers(svg: &str) {
    let mut markup = String::new();
    let mut rest = svg;
    while let Some(start) = rest.find("<text") {
        markup.push_str(&rest[..start]);
        let end = rest[start..]
            .find("</text>")
            .map_or(rest.len(), |e| start + e + 7);
        rest = &rest[end..];
    }
    markup.push_str(rest);
    for bad in ["NaN", "inf"] {
        assert!(!markup.contains(bad), "SVG holds {bad}");
    }
}

/// No temporary file of the atomic write is left beside the plots.
fn assert_no_temporaries(dir: &Path) {
    for entry in fs::read_dir(dir).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.ends_with(".tmp"), "left behind: {name}");
    }
}

#[test]
fn line_chart_names_every_series_on_both_scales() {
    let dir = tempfile::tempdir().unwrap();
    let a = Series::new(
        "C_I (identity)",
        (1..=4).map(|k| (10f64.powi(k), 1.0 / k as f64)).collect(),
    );
    let b = Series::new(
        "C_I (R_a)",
        (1..=4).map(|k| (10f64.powi(k), 2.0 / k as f64)).collect(),
    );
    for log_x in [false, true] {
        let path = dir.path().join(format!("chart-{log_x}.svg"));
        line_chart(
            &path,
            "|C| against nP",
            "nP",
            "|C|",
            &[a.clone(), b.clone()],
            log_x,
        )
        .unwrap();
        let svg = read(&path);
        assert!(svg.contains("C_I (identity)") && svg.contains("C_I (R_a)"));
        assert!(svg.contains("|C| against nP") && svg.contains("nP"));
        assert!(svg.contains("<polyline"), "no line drawn");
        assert_no_bad_numbers(&svg);
    }
    assert_no_temporaries(dir.path());
}

#[test]
fn empty_and_non_finite_series_are_skipped_with_their_names_kept() {
    let dir = tempfile::tempdir().unwrap();
    let series = [
        Series::new("empty", vec![]),
        Series::new("all NaN", vec![(f64::NAN, 1.0), (2.0, f64::NAN)]),
        Series::new(
            "holes",
            vec![
                (1.0, 1.0),
                (2.0, f64::NAN),
                (3.0, f64::INFINITY),
                (4.0, 2.0),
                (5.0, 3.0),
                (-1.0, 4.0),
            ],
        ),
    ];
    for log_x in [false, true] {
        let path = dir.path().join(format!("holes-{log_x}.svg"));
        line_chart(&path, "holes", "x", "y", &series, log_x).unwrap();
        let svg = read(&path);
        for s in &series {
            assert!(svg.contains(&s.name), "{} missing", s.name);
        }
        assert_no_bad_numbers(&svg);
    }
    // Nothing drawable at all, and no series at all.
    let path = dir.path().join("nothing.svg");
    line_chart(&path, "nothing", "x", "y", &series[..2], true).unwrap();
    assert_no_bad_numbers(&read(&path));
    line_chart(&path, "none", "x", "y", &[], false).unwrap();
    assert!(read(&path).contains("none"));
}

#[test]
fn chart_draws_dashed_limits_markers_and_log_errors() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("errors.svg");
    let errors = Series::new(
        "error",
        (1..=20i32)
            .map(|n| (f64::from(n), 10f64.powi(-n)))
            .collect(),
    );
    // A zero error cannot be drawn on a log axis: it is skipped.
    let mut with_zero = errors.clone();
    with_zero.name = "with zero".into();
    with_zero.points[5].1 = 0.0;
    let c = Chart::new("Gauss error", "points per span", "relative error")
        .log_y(true)
        .with(errors, Mark::LineMarkers)
        .with(with_zero, Mark::Markers)
        .with_color(Series::horizontal("1e-8", 1e-8, 1.0, 20.0), Mark::Dashed, 6);
    chart(&path, &c).unwrap();
    let svg = read(&path);
    for name in ["error", "with zero", "1e-8", "Gauss error"] {
        assert!(svg.contains(name), "{name} missing");
    }
    assert!(svg.contains("<circle"), "no markers");
    assert_no_bad_numbers(&svg);
    // Both axes logarithmic, with fixed ranges.
    let c = Chart::new("loglog", "n", "e")
        .log_x(true)
        .log_y(true)
        .x_range(1.0, 1e4)
        .y_range(1e-12, 1.0)
        .with(
            Series::new("slope -2", vec![(1.0, 1.0), (1e4, 1e-8)]),
            Mark::Line,
        );
    chart(&path, &c).unwrap();
    assert!(read(&path).contains("slope -2"));
}

#[test]
fn functions_and_curves_plots() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.svg");
    let f = |name: &str, g: fn(f64) -> f64| {
        Series::new(
            name,
            (0..=50)
                .map(|k| k as f64 / 50.0)
                .map(|u| (u, g(u)))
                .collect(),
        )
    };
    functions_plot(
        &path,
        "reparameterizations",
        &[f("identity", |u| u), f("R_a", |u| u * u)],
    )
    .unwrap();
    let svg = read(&path);
    assert!(svg.contains("identity") && svg.contains("R_a") && svg.contains("R(u)"));

    let path = dir.path().join("shapes.svg");
    let curves: Vec<Vec<[f64; 2]>> = (0..3)
        .map(|i| {
            (0..=60)
                .map(|k| {
                    [
                        k as f64,
                        if (20 + 5 * i..30 + 5 * i).contains(&k) {
                            14.0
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
        .map(|c| c.iter().step_by(6).copied().collect())
        .collect();
    curves_plot(&path, "line-bumps & landmarks", &curves, Some(&marks)).unwrap();
    let svg = read(&path);
    assert!(svg.contains("shape 1") && svg.contains("shape 3"));
    assert!(svg.contains("&amp;"), "text is escaped");
    assert!(svg.matches("<circle").count() >= 3 * 11);
    assert_no_bad_numbers(&svg);
    // Degenerate data: no curves, a single point, NaN points.
    curves_plot(&path, "empty", &[], None).unwrap();
    read(&path);
    curves_plot(
        &path,
        "dot",
        &[vec![[1.0, 1.0]]],
        Some(&[vec![[f64::NAN, 0.0]]]),
    )
    .unwrap();
    assert_no_bad_numbers(&read(&path));
    assert_no_temporaries(dir.path());
}

#[test]
fn an_unwritable_destination_is_a_typed_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("missing-folder").join("x.svg");
    let err = line_chart(&path, "t", "x", "y", &[], false).unwrap_err();
    assert!(matches!(err, PlotError::Io { .. }), "{err}");
    assert!(err.to_string().contains("missing-folder"), "{err}");
}
