//! # splinessm-plot
//!
//! SVG plots for splinessm's studies and commands, drawn with `plotters` and its SVG
//! backend only: pure Rust, no system library, no font file (the text is SVG `<text>`,
//! laid out by whoever views the file).
//!
//! | function | draws | used for |
//! |---|---|---|
//! | [`line_chart`] | named series of `(x, y)`, optionally log `x` | convergence against the number of landmarks (Fig. 11-12 of the paper) |
//! | [`chart`] | the same with a [`Chart`]: log `x` and/or `y`, dashed limits, markers | limits as dashed lines, errors on a log scale |
//! | [`functions_plot`] | functions on `[0, 1]` with values in `[0, 1]`, square | reparameterizations `R_i(u)` (Fig. 10(b)) |
//! | [`curves_plot`] | 2-D curves, optionally with landmark points, equal aspect | shapes and their landmarks (Fig. 9, 13) |
//! | [`quality_plot`] | measures against the number of modes, one panel each, a line per model with standard-error bars | compactness, generalization, specificity (`evaluate --plot`, `optimize`) |
//! | [`correspondence_plot`] | 2-D shapes overlaid, landmarks coloured by their index with a colour bar | optimize's `landmarks.svg`: corresponding landmarks share a colour |
//! | [`landmarks_space_plot`] | shapes in space as wireframes ([`Mesh`]), landmarks coloured by index, in 3-D | the same for surfaces |
//! | [`offsets_plot`] | functions `R_i(u) - u` on `[0, 1]`: a legend up to 10, a colour scale by shape beyond | optimize's `reparams.svg` |
//! | [`model_plot`] | explained variance per mode and cumulative; modes as mean -/+ k sd, 2-D on shared equal axes ([`Modes::Plane`], optionally `y` down) or in 3-D ([`Modes::Space`]) | `splinessm model --plot` |
//!
//! Every file is rendered in memory and then written atomically (a temporary file beside
//! the destination, renamed onto it), so a failure leaves no partial plot. Points that are
//! not finite (or not positive on a log axis) are skipped, and a line is broken where
//! they were rather than joined across the gap; a series with no drawable point still
//! gets its legend entry. Nothing here panics on data.
//!
//! ```
//! use splinessm_plot::{line_chart, Series};
//! let dir = tempfile::tempdir().unwrap();
//! let path = dir.path().join("conv.svg");
//! let s = Series::new("|C|", vec![(10.0, 1.0), (100.0, 1.5), (1000.0, 1.6)]);
//! line_chart(&path, "convergence", "nP", "|C|", &[s], true).unwrap();
//! assert!(std::fs::read_to_string(&path).unwrap().starts_with("<svg"));
//! ```

#![warn(missing_docs)]

mod chart;
mod colormap;
mod data;
mod error;
mod model;
mod offsets;
mod quality;
mod shapes;
mod space;
mod svg;

pub use chart::{chart, functions_plot, line_chart, Chart, Entry, Legend, Mark};
pub use error::PlotError;
pub use model::{model_plot, ModeShapes, Modes};
pub use offsets::offsets_plot;
pub use quality::{quality_plot, MeasureCurve, MeasurePanel};
pub use shapes::{correspondence_plot, curves_plot, MAX_DRAWN_MARKERS, MAX_DRAWN_POINTS};
pub use space::{landmarks_space_plot, Mesh, ModeMeshes};

/// A named sequence of `(x, y)` points.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// The name shown in the legend.
    pub name: String,
    /// The points, in drawing order.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A series from its name and points.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
        }
    }

    /// The horizontal line `y = value` over `[x0, x1]` (a limit drawn across a chart).
    pub fn horizontal(name: impl Into<String>, value: f64, x0: f64, x1: f64) -> Self {
        Self::new(name, vec![(x0, value), (x1, value)])
    }
}
