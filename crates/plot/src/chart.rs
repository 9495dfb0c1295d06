//! Charts of named `(x, y)` series: lines, dashed lines (limits) and markers, on linear or
//! logarithmic axes.

use std::path::Path;

use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::prelude::*;

use crate::data::{range, runs, tick};
use crate::error::PlotError;
use crate::svg::{write_svg, Area};
use crate::Series;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mark {
    /// A solid line.
    #[default]
    Line,
    /// A dashed line (a limit or a reference).
    Dashed,
    /// A solid line with a marker at each point.
    LineMarkers,
    /// Markers only.
    Markers,
}

/// Where the legend sits inside the plotting area.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    /// Top left corner.
    UpperLeft,
    /// Top right corner.
    #[default]
    UpperRight,
    /// Middle of the left side.
    MiddleLeft,
    /// Middle of the right side.
    MiddleRight,
    /// Bottom left corner.
    LowerLeft,
    /// Bottom right corner.
    LowerRight,
    /// No legend.
    Hidden,
}

/// The colours of the series, in order (colour-blind friendly, after Okabe and Ito).
pub(crate) const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(150, 150, 150),
];

/// The colour of index `i` (cycling through the palette).
pub(crate) fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// One series of a chart, how it is drawn and its colour index.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// The data.
    pub series: Series,
    /// How it is drawn.
    pub mark: Mark,
    /// Index into the palette.
    pub color: usize,
}

/// A chart: title, axis labels and scales, and the series to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Title above the plot.
    pub title: String,
    /// Label of the horizontal axis.
    pub x_label: String,
    /// Label of the vertical axis.
    pub y_label: String,
    /// Logarithmic horizontal axis (non-positive `x` are skipped).
    pub log_x: bool,
    /// Logarithmic vertical axis (non-positive `y` are skipped).
    pub log_y: bool,
    /// Fixed horizontal range; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed vertical range; `None` fits the data.
    pub y_range: Option<(f64, f64)>,
    /// Size in pixels.
    pub size: (u32, u32),
    /// Where the legend goes.
    pub legend: Legend,
    /// The series, drawn in order.
    pub entries: Vec<Entry>,
}

impl Chart {
    /// An empty chart of 800 x 560 pixels on linear axes.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            log_x: false,
            log_y: false,
            x_range: None,
            y_range: None,
            size: (800, 560),
            legend: Legend::UpperRight,
            entries: Vec::new(),
        }
    }

    /// Sets the horizontal scale.
    pub fn log_x(mut self, log: bool) -> Self {
        self.log_x = log;
        self
    }

    /// Sets the vertical scale.
    pub fn log_y(mut self, log: bool) -> Self {
        self.log_y = log;
        self
    }

    /// Fixes the horizontal range.
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// Fixes the vertical range.
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    /// Sets the size in pixels.
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.size = (width, height);
        self
    }

    /// Places the legend.
    pub fn legend(mut self, legend: Legend) -> Self {
        self.legend = legend;
        self
    }

    /// Adds a series in the next colour of the palette.
    pub fn with(self, series: Series, mark: Mark) -> Self {
        let color = self.entries.len();
        self.with_color(series, mark, color)
    }

    /// Adds a series in colour `color` of the palette (to pair a line with its limit).
    pub fn with_color(mut self, series: Series, mark: Mark, color: usize) -> Self {
        self.entries.push(Entry {
            series,
            mark,
            color,
        });
        self
    }

    /// The axis ranges: fixed ones as given, the others fitted to the drawable data.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let points = || self.entries.iter().flat_map(|e| e.series.points.iter());
        let x = self.x_range.unwrap_or_else(|| {
            // Only the points whose y can be drawn count for the x range, and conversely.
            let xs = points()
                .filter(|p| crate::data::drawable(p.1, self.log_y))
                .map(|p| p.0);
            range(xs, self.log_x, 0.02)
        });
        let y = self.y_range.unwrap_or_else(|| {
            let ys = points()
                .filter(|p| crate::data::drawable(p.0, self.log_x))
                .map(|p| p.1);
            range(ys, self.log_y, 0.05)
        });
        (x, y)
    }
}

/// Draws `chart` into the SVG file `path` (written atomically).
///
/// ```
/// use splinessm_plot::{chart, Chart, Mark, PlotError, Series};
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("error.svg");
/// // An error falling on a log scale against its limit, dashed, in the same colour.
/// let error = Series::new("error", vec![(4.0, 1e-1), (8.0, 1e-3), (16.0, f64::NAN), (32.0, 1e-7)]);
/// let c = Chart::new("Gauss error", "points", "error")
///     .log_y(true)
///     .size(640, 480)
///     .with(error, Mark::LineMarkers)
///     .with_color(Series::horizontal("rounding", 1e-15, 4.0, 32.0), Mark::Dashed, 0);
/// chart(&path, &c).unwrap();
/// let svg = std::fs::read_to_string(&path).unwrap();
/// assert!(svg.contains(r#"width="640""#) && svg.contains("Gauss error") && svg.contains("rounding"));
/// // A destination in a missing folder is an I/O error naming the file; nothing is left.
/// let missing = dir.path().join("no-such-dir").join("error.svg");
/// assert!(matches!(chart(&missing, &c), Err(PlotError::Io { path, .. }) if path == missing));
/// assert!(!missing.exists());
/// ```
///
/// # Errors
/// [`PlotError`] when the file cannot be written.
pub fn chart(path: &Path, chart: &Chart) -> Result<(), PlotError> {
    let ((x0, x1), (y0, y1)) = chart.ranges();
    write_svg(path, chart.size, |root| match (chart.log_x, chart.log_y) {
        (false, false) => draw(root, chart, x0..x1, y0..y1),
        (true, false) => draw(root, chart, (x0..x1).log_scale(), y0..y1),
        (false, true) => draw(root, chart, x0..x1, (y0..y1).log_scale()),
        (true, true) => draw(root, chart, (x0..x1).log_scale(), (y0..y1).log_scale()),
    })
}

/// Named series as solid lines (the paper's convergence plots), `log_x` for a logarithmic
/// horizontal axis, into the SVG file `path`.
///
/// # Errors
/// [`PlotError`] when the file cannot be written.
pub fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_x: bool,
) -> Result<(), PlotError> {
    let c = series
        .iter()
        .fold(Chart::new(title, x_label, y_label).log_x(log_x), |c, s| {
            c.with(s.clone(), Mark::Line)
        });
    chart(path, &c)
}

/// Functions of `u` in `[0, 1]` with values in `[0, 1]` (reparameterizations `R_i(u)`,
/// Fig. 10(b)) on a square chart with both axes fixed to `[0, 1]`.
///
/// ```
/// use splinessm_plot::{functions_plot, Series};
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("reparams.svg");
/// let r = |name: &str, f: fn(f64) -> f64| {
///     Series::new(name, (0..=20).map(|k| k as f64 / 20.0).map(|u| (u, f(u))).collect())
/// };
/// functions_plot(&path, "R(u)", &[r("identity", |u| u), r("Ra", |u| u * u)]).unwrap();
/// let svg = std::fs::read_to_string(&path).unwrap();
/// assert!(svg.contains(r#"width="600" height="600""#) && svg.contains("Ra"));
/// ```
///
/// # Errors
/// [`PlotError`] when the file cannot be written.
pub fn functions_plot(path: &Path, title: &str, functions: &[Series]) -> Result<(), PlotError> {
    let c = functions.iter().fold(
        Chart::new(title, "u", "R(u)")
            .x_range(0.0, 1.0)
            .y_range(0.0, 1.0)
            .size(600, 600)
            .legend(Legend::LowerRight),
        |c, s| c.with(s.clone(), Mark::Line),
    );
    chart(path, &c)
}

fn draw<X, Y>(root: &Area<'_>, c: &Chart, x: X, y: Y) -> Result<(), String>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let e = |err: DrawingAreaErrorKind<_>| err.to_string();
    root.fill(&WHITE).map_err(e)?;
    let mut ctx = ChartBuilder::on(root)
        .caption(&c.title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(x, y)
        .map_err(e)?;
    ctx.configure_mesh()
        .x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(205, 205, 205))
        .draw()
        .map_err(e)?;
    for entry in &c.entries {
        let style = color(entry.color).stroke_width(2);
        let runs = runs(&entry.series.points, c.log_x, c.log_y);
        // An entry with no drawable point is drawn as an empty line, so that it keeps its
        // legend entry.
        let runs = if runs.is_empty() { vec![vec![]] } else { runs };
        for (k, run) in runs.into_iter().enumerate() {
            let anno = match entry.mark {
                Mark::Line | Mark::LineMarkers => ctx
                    .draw_series(LineSeries::new(run.iter().copied(), style))
                    .map_err(e)?,
                Mark::Dashed => ctx
                    .draw_series(DashedLineSeries::new(run.iter().copied(), 8, 5, style))
                    .map_err(e)?,
                Mark::Markers => ctx
                    .draw_series(run.iter().map(|&p| Circle::new(p, 3, style.filled())))
                    .map_err(e)?,
            };
            if k == 0 {
                let (line, gap, dot) = legend_styles(entry.mark, style);
                anno.label(entry.series.name.as_str())
                    .legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (9, 0)], line)
                            + PathElement::new(vec![(gap, 0), (20, 0)], line)
                            + Circle::new((10, 0), 3, dot)
                    });
            }
            if entry.mark == Mark::LineMarkers {
                ctx.draw_series(run.iter().map(|&p| Circle::new(p, 3, style.filled())))
                    .map_err(e)?;
            }
        }
    }
    let position = match c.legend {
        Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
        Legend::UpperRight => SeriesLabelPosition::UpperRight,
        Legend::MiddleLeft => SeriesLabelPosition::MiddleLeft,
        Legend::MiddleRight => SeriesLabelPosition::MiddleRight,
        Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
        Legend::LowerRight => SeriesLabelPosition::LowerRight,
        Legend::Hidden => return Ok(()),
    };
    if c.entries.iter().any(|en| !en.series.name.is_empty()) {
        ctx.configure_series_labels()
            .position(position)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(e)?;
    }
    Ok(())
}

/// The legend's sample of a series: the styles of its short line (dashed for a limit, left
/// and right halves), and of the dot where the series has markers.
fn legend_styles(mark: Mark, style: ShapeStyle) -> (ShapeStyle, i32, ShapeStyle) {
    let clear = ShapeStyle::from(&TRANSPARENT);
    let line = if mark == Mark::Markers { clear } else { style };
    let dot = if matches!(mark, Mark::Markers | Mark::LineMarkers) {
        style.filled()
    } else {
        clear
    };
    let gap = if mark == Mark::Dashed { 12 } else { 9 };
    (line, gap, dot)
}
