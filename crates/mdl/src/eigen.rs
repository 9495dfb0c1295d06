//! The eigenproblem of a weighted Gram of centered samples and the kernel of its eigenvalue
//! derivatives.

use faer::{Mat, Side};

/// Eigenvalues (descending) and unit eigenvectors (columns, one per eigenvalue, as rows of
/// the returned `Vec`: `v[m][i]`) of `C = 1/(nS-1) sum_g omega_g Xc_g Xc_g^T`.
pub fn eigen_descending(
    xc: &[Vec<f64>],
    omega: &[f64],
    dim: usize,
    ns: usize,
) -> (Vec<f64>, Vec<Vec<f64>>) {
    let mut c = Mat::<f64>::zeros(ns, ns);
    let scale = 1.0 / (ns - 1) as f64;
    for a in 0..ns {
        for b in 0..=a {
            let s: f64 = xc[a]
                .iter()
                .zip(&xc[b])
                .enumerate()
                .map(|(k, (x, y))| omega[k / dim] * x * y)
                .sum::<f64>()
                * scale;
            c[(a, b)] = s;
            c[(b, a)] = s;
        }
    }
    match c.self_adjoint_eigen(Side::Lower) {
        Ok(evd) => {
            let s = evd.S().column_vector();
            let u = evd.U();
            let lambda = (0..ns).rev().map(|k| s[k].max(0.0)).collect();
            let v = (0..ns)
                .rev()
                .map(|k| (0..ns).map(|i| u[(i, k)]).collect())
                .collect();
            (lambda, v)
        }
        Err(_) => (vec![f64::NAN; ns], vec![vec![0.0; ns]; ns]),
    }
}

/// `Z = P G Xc` with `G = sum_m phi_m v_m v_m^T` and `P` the removal of the mean over
/// shapes: `dDL = 2/(nS-1) sum_g omega_g Z_g . dX_g` for a change `dX` of the samples.
pub fn gradient_kernel(xc: &[Vec<f64>], v: &[Vec<f64>], phi: &[f64]) -> Vec<Vec<f64>> {
    let ns = xc.len();
    let width = xc[0].len();
    let mut g = vec![vec![0.0; ns]; ns];
    for (m, vm) in v.iter().enumerate() {
        for a in 0..ns {
            for b in 0..ns {
                g[a][b] += phi[m] * vm[a] * vm[b];
            }
        }
    }
    let mut z = vec![vec![0.0; width]; ns];
    for a in 0..ns {
        for b in 0..ns {
            let w = g[a][b];
            for (o, x) in z[a].iter_mut().zip(&xc[b]) {
                *o += w * x;
            }
        }
    }
    let mean: Vec<f64> = (0..width)
        .map(|k| z.iter().map(|r| r[k]).sum::<f64>() / ns as f64)
        .collect();
    for r in z.iter_mut() {
        r.iter_mut().zip(&mean).for_each(|(x, m)| *x -= m);
    }
    z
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
    let (lambda, v) = eigen_descending(xc, omega, dim, ns);
    let dl = crate::objective::description_length(&lambda, lambda_cut);
    if !with_gradient {
        return (lambda, dl, None);
    }
    let phi = crate::objective::description_length_derivative(&lambda, lambda_cut);
    let z = gradient_kernel(xc, &v, &phi);
    let scale = 1.0 / (ns - 1) as f64;
    let dx = z
        .iter()
        .map(|zi| {
            zi.iter()
                .enumerate()
                .map(|(k, v)| 2.0 * scale * omega[k / dim] * v)
                .collect()
        })
        .collect();
    let q: Vec<f64> = (0..omega.len())
        .map(|g| {
            (0..ns)
                .map(|i| {
                    (0..dim)
                        .map(|c| xc[i][g * dim + c] * z[i][g * dim + c])
                        .sum::<f64>()
                })
                .sum()
        })
        .collect();
    let qbar = q.iter().zip(omega).map(|(a, b)| a * b).sum();
    (lambda, dl, Some(SpectralGradient { dx, q, qbar, scale }))
}
