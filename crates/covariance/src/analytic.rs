//! Formulation I in closed form (eq. 20 for curves and 22 for surfaces, summed over the
//! Bezier pieces of a B-spline, Sec. 3.1): after bringing all shapes to one basis, the
//! covariance is `C = Xc (M (x) I) Xc^T / (nS - 1)` with `Xc` the mean-removed control
//! points (eq. 17) and `M` the exact mass matrix ([`crate::mass`]). With `M = L L^T`, the
//! features `F = Xc (L (x) I) / sqrt(nS - 1)` give `C = F F^T`, the same Gram engine as the
//! quadrature roads.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};
use rayon::prelude::*;
use splinessm_geometry::common_basis_surfaces;
use splinessm_stats::Features;

use crate::error::CovarianceError;
use crate::mass::mass_factor;
use crate::population::{CurvePopulation, SurfacePopulation};

/// Mean-removed flat control vectors of shapes that share a basis.
pub(crate) fn centered(rows: &[&[f64]]) -> (Vec<f64>, Vec<Vec<f64>>) {
    splinessm_stats::centered(rows)
}

/// Analytic formulation I features of a curve population without reparameterization.
///
/// # Errors
/// [`CovarianceError::Geometry`] when the curves do not share a parameter domain,
/// [`CovarianceError::Size`] when the mass matrix of a high degree needs a dense factor
/// beyond the library's limit.
pub fn curve_features(pop: &CurvePopulation, par: Par) -> Result<Features, CovarianceError> {
    let common = crate::formulation::on_common_basis(pop.curves())?;
    let l = mass_factor(common[0].knots())?;
    let rows: Vec<&[f64]> = common.iter().map(|c| c.control_flat()).collect();
    Ok(crate::coefficient::features(&rows, pop.dim(), &l, par))
}

/// Analytic formulation I features of a surface population without reparameterization:
/// `F_i = Lu^T (P_i - Pbar) Lv` per coordinate, the factor of `Mu (x) Mv`.
///
/// # Errors
/// [`CovarianceError::Geometry`] when the surfaces do not share a parameter domain,
/// [`CovarianceError::Size`] when a direction's factor exceeds the library's limit.
pub fn surface_features(pop: &SurfacePopulation, par: Par) -> Result<Features, CovarianceError> {
    let common = common_basis_surfaces(pop.surfaces())?;
    let dim = pop.dim();
    let (nu, nv) = common[0].n_control();
    let ns = common.len();
    let lu = mass_factor(common[0].knots_u())?.to_dense("the factor of the mass matrix in u")?;
    let lv = mass_factor(common[0].knots_v())?.to_dense("the factor of the mass matrix in v")?;
    let rows: Vec<&[f64]> = common.iter().map(|c| c.control_flat()).collect();
    let (_, xc) = centered(&rows);
    let scale = 1.0 / ((ns - 1) as f64).sqrt();
    let per_shape: Vec<Vec<f64>> = xc
        .par_iter()
        .map(|x| {
            let mut out = vec![0.0; nu * nv * dim];
            for c in 0..dim {
                let p = Mat::from_fn(nu, nv, |a, b| x[(a * nv + b) * dim + c]);
                let mut t = Mat::zeros(nu, nv);
                matmul(
                    t.as_mut(),
                    Accum::Replace,
                    lu.transpose(),
                    p.as_ref(),
                    1.0,
                    Par::Seq,
                );
                let mut f = Mat::zeros(nu, nv);
                matmul(
                    f.as_mut(),
                    Accum::Replace,
                    t.as_ref(),
                    lv.as_ref(),
                    scale,
                    Par::Seq,
                );
                for a in 0..nu {
                    for b in 0..nv {
                        out[(a * nv + b) * dim + c] = f[(a, b)];
                    }
                }
            }
            out
        })
        .collect();
    let _ = par;
    Ok(Features::new(Mat::from_fn(ns, nu * nv * dim, |i, k| {
        per_shape[i][k]
    })))
}
