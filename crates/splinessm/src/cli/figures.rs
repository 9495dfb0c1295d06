//! Figures that several commands draw: the quality measures of models (`evaluate --plot`,
//! `optimize`'s `quality.svg`).

use std::path::Path;

use anyhow::{Context, Result};
use splinessm_covariance::quality::{Measure, Quality};
use splinessm_plot::{quality_plot, MeasureCurve, MeasurePanel};

/// Draws compactness, generalization and specificity of each named model against the
/// number of modes, with standard-error bars, into the SVG file `path`.
pub fn write_quality_plot(path: &Path, title: &str, models: &[(&str, &Quality)]) -> Result<()> {
    let panel = |title: &str, measure: fn(&Quality) -> &[Measure]| MeasurePanel {
        title: title.to_string(),
        y_label: "weighted mean squared distance".to_string(),
        curves: models
            .iter()
            .map(|(name, q)| MeasureCurve {
                name: name.to_string(),
                points: measure(q)
                    .iter()
                    .map(|m| (m.modes as f64, m.value, m.std_error))
                    .collect(),
            })
            .collect(),
    };
    let panels = [
        panel("compactness C(M)", |q| &q.compactness),
        panel("generalization G(M)", |q| &q.generalization),
        panel("specificity S(M)", |q| &q.specificity),
    ];
    quality_plot(path, title, &panels).context("writing the quality plot")
}
