//! The covariance of a population of any kind (Sec. 2-4 of the paper), and its summary as
//! the command line prints and writes it.

use serde::{Deserialize, Serialize};
use splinessm_covariance::{
    closed_covariance, curve_covariance, point_covariance, surface_covariance,
    DEFAULT_MIDPOINT_POINTS,
};
pub use splinessm_covariance::{
    Covariance, CovarianceOptions, Formulation, Method, Par, QuadratureEstimate, DEFAULT_TOLERANCE,
};

use crate::error::{Error, Result};
use crate::population::{shapes, Population, Shapes};

/// The most shapes whose `nS x nS` matrix a summary holds (3.2 GB of float64 at 20 000).
pub const MATRIX_UP_TO: usize = splinessm_geometry::limits::MAX_SHAPES;

/// The covariance of `population` by `options`: formulation I or II, analytic (eq. 20, 22,
/// 44), Gauss on the union of all knot spans (exact with the counts of Table 2 for
/// formulation I) or mid-point; points populations use the discrete forms (eq. 7a, 28-30)
/// and ignore the method. The result is held in factored form `C = F F^T`.
///
/// # Errors
/// [`Error::Covariance`] for a population the formulation cannot take (a mean shape of
/// zero length for formulation II), [`Error::Invalid`] for a method or point count that
/// does not apply (the closed form of formulation II, or of formulation I for
/// reparameterized surfaces, which the analytic default of formulation I asks for: choose
/// [`Method::Gauss`] for them).
///
/// ```
/// use splinessm::{covariance, CovarianceOptions, Formulation, Par};
/// let pop = splinessm::example("line-bump", None)?;
/// let c1 = covariance(&pop, &CovarianceOptions::default())?;
/// let c2 = covariance(&pop, &CovarianceOptions { formulation: Formulation::II, ..Default::default() })?;
/// assert_eq!(c1.n_shapes(), 4);
/// assert!(c1.frobenius(Par::Seq) > 0.0 && c2.frobenius(Par::Seq) > 0.0);
/// # Ok::<(), splinessm::Error>(())
/// ```
pub fn covariance(population: &Population, options: &CovarianceOptions) -> Result<Covariance> {
    let shapes = shapes(population)?;
    crate::population::check_range(population)?;
    check_options(&shapes, options)?;
    if let Shapes::Surfaces(p) = &shapes {
        if p.is_reparameterized()
            && options.formulation == Formulation::I
            && options.resolved_method() == Method::Analytic
        {
            return Err(Error::Invalid(
                "formulation I of reparameterized surfaces has no closed form (the image of a \
                 knot span is not a rectangle, Sec. 4.2.1): choose the Gauss or the mid-point \
                 method"
                    .into(),
            ));
        }
    }
    if let Shapes::Closed(p) = &shapes {
        if p.is_reparameterized()
            && options.formulation == Formulation::I
            && options.resolved_method() == Method::Analytic
        {
            return Err(Error::Invalid(
                "formulation I of reparameterized closed curves is computed by quadrature: \
                 choose the Gauss method (exact with the counts of Table 2) or the mid-point \
                 method"
                    .into(),
            ));
        }
    }
    Ok(match &shapes {
        Shapes::Curves(p) => curve_covariance(p, options)?,
        Shapes::Closed(p) => closed_covariance(p, options)?,
        Shapes::Surfaces(p) => surface_covariance(p, options)?,
        Shapes::Points(p) => point_covariance(p, options.formulation)?,
    })
}

/// Refuses options that do not apply to `shapes`, before any work: a method or point
/// count for points, 0 points, a point count for the closed form, the closed form of
/// formulation II, more Gauss points than the rules have, and a mid-point rule
/// that would sample more than the library's limit of coordinates.
pub(crate) fn check_options(shapes: &Shapes, options: &CovarianceOptions) -> Result<()> {
    if matches!(shapes, Shapes::Points(_)) {
        if options.method.is_some() || options.points.is_some() {
            return Err(Error::Invalid(
                "a points population uses the discrete forms (eq. 7a, 28-30): a method and a \
                 number of points do not apply"
                    .into(),
            ));
        }
        return Ok(());
    }
    check_spline_options(options)?;
    let method = options.resolved_method();
    if method == Method::Midpoint {
        let n = options.points.unwrap_or(DEFAULT_MIDPOINT_POINTS);
        let (grid, len, dim) = match shapes {
            Shapes::Curves(p) => (false, p.len(), p.dim()),
            Shapes::Closed(p) => (false, p.len(), p.dim()),
            Shapes::Surfaces(p) => (true, p.len(), p.dim()),
            Shapes::Points(_) => return Ok(()),
        };
        let max = splinessm_geometry::limits::MAX_COORDINATES;
        if !splinessm_geometry::limits::samples_fit(n, grid, len, dim) {
            return Err(Error::Invalid(format!(
                "{n} points per direction: the mid-point rule would sample more than {max} \
                 coordinates in all ({len} shapes of dimension {dim}): choose fewer points"
            )));
        }
    }
    Ok(())
}

/// The checks of covariance options for curves and surfaces that do not depend on the
/// population's size: a count of at least 1, no closed form of formulation II, no count for
/// the closed form, Gauss counts in range.
pub(crate) fn check_spline_options(options: &CovarianceOptions) -> Result<()> {
    if options.points == Some(0) {
        return Err(Error::Invalid(
            "the number of points must be at least 1".into(),
        ));
    }
    let method = options.resolved_method();
    if method == Method::Analytic && options.formulation == Formulation::II {
        return Err(Error::Invalid(
            "formulation II has no closed form (its weight |J| is the square root of a \
             polynomial, Sec. 3.2 of the paper): choose the Gauss or the mid-point method"
                .into(),
        ));
    }
    if let (Method::Analytic, Some(n)) = (method, options.points) {
        return Err(Error::Invalid(format!(
            "{n} points: the closed form (the analytic method{}) takes no number of points; \
             choose the Gauss or the mid-point method to set one",
            if options.method.is_none() {
                ", the default of formulation I"
            } else {
                ""
            }
        )));
    }
    if let (Method::Gauss, Some(n)) = (method, options.points) {
        let max = splinessm_geometry::quadrature::MAX_GAUSS_COUNT;
        if n > max {
            return Err(Error::Invalid(format!(
                "{n} Gauss points per span: Gauss counts run from 1 to {max} points per span \
                 (above 64 as pieces of 64 points)"
            )));
        }
    }
    if splinessm_covariance::adaptive::check_tolerance(options.tolerance).is_err() {
        return Err(Error::Invalid(format!(
            "quadrature tolerance {:.6e}: the tolerance is relative, a number between 0 and 1 \
             (exclusive); the default is {DEFAULT_TOLERANCE:e}",
            options.tolerance
        )));
    }
    Ok(())
}

/// The name of a formulation (`I`, `II`).
pub fn formulation_name(f: Formulation) -> &'static str {
    match f {
        Formulation::I => "I",
        Formulation::II => "II",
    }
}

/// The name of a method (`analytic`, `gauss`, `midpoint`; `discrete` for the discrete
/// forms of point populations).
pub fn method_name(m: Option<Method>) -> &'static str {
    match m {
        Some(Method::Analytic) => "analytic",
        Some(Method::Gauss) => "gauss",
        Some(Method::Midpoint) => "midpoint",
        None => "discrete",
    }
}

/// What a covariance computation gives a reader: how it was computed, its Frobenius norm
/// (eq. 48), the eigenvalues (eq. 6) with their share of the total, and the matrix when
/// asked for. This is the object that `splinessm covariance --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CovarianceSummary {
    /// `I` or `II`.
    pub formulation: String,
    /// `analytic`, `gauss`, `midpoint` or `discrete`.
    pub method: String,
    /// Gauss points per span, mid-points per direction, or landmarks (discrete); `null`
    /// for the closed form and the error-controlled rule.
    pub points: Option<usize>,
    /// The error-controlled rule's estimate of the relative error of the covariance in
    /// the Frobenius norm (a conservative bound); `null` for the other methods (the closed
    /// form and Table 2's Gauss counts are exact, a fixed count carries no estimate).
    #[serde(default)]
    pub quadrature_error_estimate: Option<f64>,
    /// The tolerance the error-controlled rule was asked for (`null` without it).
    #[serde(default)]
    pub quadrature_tolerance: Option<f64>,
    /// Pieces of the error-controlled rule (`null` without it).
    #[serde(default)]
    pub quadrature_pieces: Option<usize>,
    /// Gauss points on each piece of the error-controlled rule (`null` without it).
    #[serde(default)]
    pub quadrature_points_per_piece: Option<usize>,
    /// What the reader should know about the numbers (a tolerance that was not met).
    #[serde(default)]
    pub warnings: Vec<String>,
    /// Number of shapes.
    pub n_shapes: usize,
    /// `curve`, `surface` or `points`.
    pub kind: String,
    /// Spatial dimension.
    pub dim: usize,
    /// `|C|`, the Frobenius norm (eq. 48), from the eigenvalues.
    pub frobenius: f64,
    /// Eigenvalues, descending.
    pub eigenvalues: Vec<f64>,
    /// `lambda_m / sum lambda`.
    pub explained_variance: Vec<f64>,
    /// The `nS x nS` matrix, row by row (empty unless asked for).
    pub matrix: Vec<Vec<f64>>,
}

impl CovarianceSummary {
    /// The summary of `cov` of `population`, with the matrix when `with_matrix`.
    ///
    /// # Errors
    /// [`Error::Covariance`] when the eigensolver fails; [`Error::Invalid`] for a matrix of
    /// more than [`MATRIX_UP_TO`] shapes.
    pub fn of(
        population: &Population,
        cov: &Covariance,
        with_matrix: bool,
        par: Par,
    ) -> Result<Self> {
        let spectrum = cov.spectrum(par)?;
        let n = cov.n_shapes();
        let matrix = if with_matrix {
            if n > MATRIX_UP_TO {
                return Err(Error::Invalid(format!(
                    "{n} shapes: the nS x nS matrix is refused beyond {MATRIX_UP_TO} shapes \
                     ({:.1e} numbers)",
                    (n as f64).powi(2)
                )));
            }
            let m = cov.matrix(par);
            (0..n)
                .map(|i| (0..n).map(|j| m[(i, j)]).collect())
                .collect()
        } else {
            Vec::new()
        };
        Ok(Self {
            formulation: formulation_name(cov.formulation).into(),
            method: method_name(cov.method).into(),
            points: cov.points,
            quadrature_error_estimate: cov.quadrature.map(|q| q.relative_error),
            quadrature_tolerance: cov.quadrature.map(|q| q.tolerance),
            quadrature_pieces: cov.quadrature.map(|q| q.pieces),
            quadrature_points_per_piece: cov.quadrature.map(|q| q.points_per_piece),
            warnings: cov
                .quadrature
                .and_then(|q| q.warning())
                .into_iter()
                .collect(),
            n_shapes: n,
            kind: population.kind().as_str().into(),
            dim: population.dim(),
            // From the eigenvalues (`sqrt(sum lambda^2)`): the Gram product is formed once.
            frobenius: spectrum.frobenius(),
            explained_variance: spectrum.explained_variance(),
            eigenvalues: spectrum.eigenvalues,
            matrix,
        })
    }
}
