//! The eigenproblem of a weighted Gram of centered samples and the kernel of its eigenvalue
//! derivatives.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par, Side};

/// The mean over shapes of per-shape samples `x` (summed in shape order) and the samples
/// less it: `Xbar` and `Xc` of eq. 7a.
pub fn centered(x: &[Vec<f64>]) -> (Vec<f64>, Vec<Vec<f64>>) {
    let ns = x.len() as f64;
    let mean: Vec<f64> = (0..x.first().map_or(0, Vec::len))
        .map(|k| x.iter().map(|r| r[k]).sum::<f64>() / ns)
        .collect();
    let xc = x
        .iter()
        .map(|r| r.iter().zip(&mean).map(|(a, m)| a - m).collect())
        .collect();
    (mean, xc)
}

/// Eigenvalues (descending, negative rounding clamped to 0) and unit eigenvectors (column `m`
/// for eigenvalue `m`) of `C = 1/(nS-1) sum_g omega_g Xc_g Xc_g^T`, for the centered samples
/// stored one shape per column, `xt` (`(nG dim) x nS`), and `yt` the same scaled by
/// `omega_g` row by row. The Gram is one matrix product.
pub fn eigen_descending(xt: MatRef<'_, f64>, yt: MatRef<'_, f64>) -> (Vec<f64>, Mat<f64>) {
    let ns = xt.ncols();
    let scale = 1.0 / (ns - 1) as f64;
    let mut c = Mat::<f64>::zeros(ns, ns);
    matmul(
        c.as_mut(),
        Accum::Replace,
        yt.transpose(),
        xt,
        scale,
        Par::Seq,
    );
    match c.self_adjoint_eigen(Side::Lower) {
        Ok(evd) => {
            let s = evd.S().column_vector();
            let u = evd.U();
            let lambda = (0..ns).rev().map(|k| s[k].max(0.0)).collect();
            let v = Mat::from_fn(ns, ns, |i, m| u[(i, ns - 1 - m)]);
            (lambda, v)
        }
        Err(_) => (vec![f64::NAN; ns], Mat::zeros(ns, ns)),
    }
}

/// `Z = P G Xc` with `G = sum_m phi_m v_m v_m^T` and `P` the removal of the mean over
/// shapes: `dDL = 2/(nS-1) sum_g omega_g Z_g . dX_g` for a change `dX` of the samples.
/// Returned transposed like `xt`: column `i` is shape `i`'s `Z_i`.
pub fn gradient_kernel(xt: MatRef<'_, f64>, v: MatRef<'_, f64>, phi: &[f64]) -> Mat<f64> {
    let ns = xt.ncols();
    let vphi = Mat::from_fn(ns, ns, |i, m| v[(i, m)] * phi[m]);
    let mut g = Mat::<f64>::zeros(ns, ns);
    matmul(
        g.as_mut(),
        Accum::Replace,
        vphi.as_ref(),
        v.transpose(),
        1.0,
        Par::Seq,
    );
    // P G = G - 1 (1^T G) / nS: centering G's columns once is cheaper than centering Z.
    for b in 0..ns {
        let mean = (0..ns).map(|a| g[(a, b)]).sum::<f64>() / ns as f64;
        (0..ns).for_each(|a| g[(a, b)] -= mean);
    }
    // Z^T = Xc^T (P G)^T.
    let mut zt = Mat::<f64>::zeros(xt.nrows(), ns);
    matmul(
        zt.as_mut(),
        Accum::Replace,
        xt,
        g.transpose(),
        1.0,
        Par::Seq,
    );
    zt
}

/// What the eigenvalue derivatives give every objective, curves and surfaces alike.
pub struct SpectralGradient {
    /// `dDL/dx_ig` from the samples: `2 omega_g Z_ig / (nS - 1)`.
    pub dx: Vec<Vec<f64>>,
    /// `q_g = sum_i Xc_ig . Z_ig`, so that `dDL/domega_g = q_g / (nS - 1)`.
    pub q: Vec<f64>,
    /// `sum_g omega_g q_g`, which the normalizer of formulation II's weights subtracts.
    pub qbar: f64,
    /// `1 / (nS - 1)`.
    pub scale: f64,
}

/// The eigenvalues (descending), the description length of eq. 47a and, when asked for, the
/// gradient's sample and weight parts, for centered samples `xc` with weights `omega`.
pub fn spectral(
    xc: &[Vec<f64>],
    omega: &[f64],
    dim: usize,
    lambda_cut: f64,
    with_gradient: bool,
) -> (Vec<f64>, f64, Option<SpectralGradient>) {
    let ns = xc.len();
    let width = xc[0].len();
    let wexp: Vec<f64> = (0..width).map(|k| omega[k / dim]).collect();
    // One shape per column: each is a contiguous copy of the shape's samples.
    let mut xt = Mat::<f64>::zeros(width, ns);
    let mut yt = Mat::<f64>::zeros(width, ns);
    for (i, x) in xc.iter().enumerate() {
        xt.col_as_slice_mut(i).copy_from_slice(x);
        for ((y, x), w) in yt.col_as_slice_mut(i).iter_mut().zip(x).zip(&wexp) {
            *y = x * w;
        }
    }
    let (lambda, v) = eigen_descending(xt.as_ref(), yt.as_ref());
    let dl = crate::objective::description_length(&lambda, lambda_cut);
    if !with_gradient {
        return (lambda, dl, None);
    }
    let phi = crate::objective::description_length_derivative(&lambda, lambda_cut);
    let zt = gradient_kernel(xt.as_ref(), v.as_ref(), &phi);
    let scale = 1.0 / (ns - 1) as f64;
    let dx = (0..ns)
        .map(|i| {
            zt.col_as_slice(i)
                .iter()
                .zip(&wexp)
                .map(|(z, w)| 2.0 * scale * w * z)
                .collect()
        })
        .collect();
    let mut q = vec![0.0; omega.len()];
    for (x, i) in xc.iter().zip(0..ns) {
        for (k, (a, b)) in x.iter().zip(zt.col_as_slice(i)).enumerate() {
            q[k / dim] += a * b;
        }
    }
    let qbar = q.iter().zip(omega).map(|(a, b)| a * b).sum();
    (lambda, dl, Some(SpectralGradient { dx, q, qbar, scale }))
}
