//! The study of the paper's Fig. 5, shared by `tests/fig5.rs` and `examples/fig5.rs`: the
//! four quarter circles of eq. 49 sampled by each scheme of Fig. 3 at 100 points, fitted
//! with quadratic B-splines of 4 to 20 control points on uniform knots, and the Frobenius
//! norm of the covariance of the fitted curves in formulation I (analytic, eq. 20) and II
//! (Gauss, eq. 12).

#![allow(dead_code)] // Each user takes a part.

use splinessm_covariance::{
    curve_covariance, CovarianceOptions, CurvePopulation, Formulation, Method, Par,
};
use splinessm_fit::{fit_curve, CurveFitOptions, KnotPlacement, Parameterization};
use splinessm_paper::{quarter_circles, SamplingScheme};

/// Points per arc (Sec. 6.1: "we choose nP = 100 sampled points").
pub const N_POINTS: usize = 100;

/// Degree of the fitted B-splines (quadratic, Fig. 5).
pub const DEGREE: usize = 2;

/// The control point counts of Fig. 5's x axis.
pub const CONTROL_POINTS: std::ops::RangeInclusive<usize> = 4..=20;

/// One point of Fig. 5.
#[derive(Debug, Clone, Copy)]
pub struct Norms {
    /// `|C|` in formulation I (analytic).
    pub fi: f64,
    /// `|C|` in formulation II (Gauss, default count).
    pub fii: f64,
    /// The largest RMS fitting error of the four arcs.
    pub rms: f64,
}

/// The four arcs sampled by `scheme`, fitted with `n_control` control points.
pub fn fitted(
    scheme: SamplingScheme,
    parameterization: Parameterization,
    n_control: usize,
) -> (CurvePopulation, f64) {
    let options = CurveFitOptions {
        degree: DEGREE,
        n_control,
        parameterization,
        knots: KnotPlacement::Uniform,
        interpolate_ends: false,
    };
    let mut rms: f64 = 0.0;
    let curves = quarter_circles(scheme, N_POINTS)
        .unwrap()
        .into_iter()
        .map(|arc| {
            let points: Vec<Vec<f64>> = arc.iter().map(|p| p.to_vec()).collect();
            let fit = fit_curve(&points, &options).unwrap();
            rms = rms.max(fit.residuals.rms);
            fit.curve
        })
        .collect();
    (CurvePopulation::try_new(curves, vec![]).unwrap(), rms)
}

/// `|C_I|` and `|C_II|` of the fitted arcs.
pub fn norms(
    scheme: SamplingScheme,
    parameterization: Parameterization,
    n_control: usize,
) -> Norms {
    let (pop, rms) = fitted(scheme, parameterization, n_control);
    let options = |formulation, method| CovarianceOptions {
        formulation,
        method,
        points: None,
        tolerance: splinessm_covariance::DEFAULT_TOLERANCE,
        par: Par::Seq,
    };
    let fi = curve_covariance(&pop, &options(Formulation::I, Some(Method::Analytic)))
        .unwrap()
        .frobenius(Par::Seq);
    let fii = curve_covariance(&pop, &options(Formulation::II, Some(Method::Gauss)))
        .unwrap()
        .frobenius(Par::Seq);
    Norms { fi, fii, rms }
}
