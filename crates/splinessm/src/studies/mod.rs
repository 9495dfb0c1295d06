//! The paper's numerical studies, as functions that write their tables (CSV) and plots
//! (SVG) into a folder and return a summary:
//!
//! * [`reparam_study`]: Fig. 11-12 (Sec. 6.3), the line-bump under the identity and the
//!   two reparameterizations of Fig. 10(b): `|C|` and `λ1` of the mid-point forms of
//!   formulations I and II against the number of landmarks, with their limits.
//! * [`surface_study`]: Gauss quadrature of reparameterized surfaces (Sec. 4.2.1: no closed
//!   form), the error against the number of points per span on the plane-bump.
//!
//! docs/reparameterization.md shows the results.

mod reparam;
mod surface;

use std::path::Path;

use splinessm_covariance::{Covariance, Par};

pub use reparam::reparam_study;
pub use surface::surface_study;

use crate::error::{write_file as write_bytes, Error, Result};

/// Writes a CSV table (header, then rows) atomically.
fn write_csv(path: &Path, header: &[&str], rows: &[Vec<String>]) -> Result<()> {
    let mut csv = csv::Writer::from_writer(Vec::new());
    let csv_error = |e: csv::Error| Error::Io(std::io::Error::other(e));
    csv.write_record(header).map_err(csv_error)?;
    for row in rows {
        csv.write_record(row).map_err(csv_error)?;
    }
    let bytes = csv
        .into_inner()
        .map_err(|e| Error::Io(std::io::Error::other(e.to_string())))?;
    write_bytes(path, &bytes)
}

/// Writes text atomically.
fn write_text(path: &Path, text: &str) -> Result<()> {
    write_bytes(path, text.as_bytes())
}

/// `|C|` (eq. 48) and `λ1` of a covariance.
fn norm_and_lambda1(c: &Covariance) -> Result<(f64, f64)> {
    let lambda1 = c
        .spectrum(Par::Seq)?
        .eigenvalues
        .first()
        .copied()
        .unwrap_or(0.0);
    Ok((c.frobenius(Par::Seq), lambda1))
}

/// A number for a CSV cell: every digit that round-trips.
fn cell(x: f64) -> String {
    format!("{x:e}")
}
