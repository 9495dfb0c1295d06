//! The weighted Gram of centered samples, its eigenpairs, and the kernel of the eigenvalue
//! derivatives, for objectives that differentiate a function of the spectrum (the
//! description length of the paper's Sec. 5) with respect to the samples and the weights.
//!
//! Samples are stored one shape per column (`(nG dim) x nS`), so that the Gram
//! `C = 1/(nS-1) sum_g omega_g Xc_g Xc_g^T` (eq. 7a, 10, 12 with the weights normalized) and
//! the kernel `Z = P G Xc` are each one matrix product.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};

/// The mean over shapes of per-shape flat arrays (samples, control points, tangents):
/// `mean[k] = (sum_i rows[i][k]) / nS`, summed in shape order. Every mean shape of the
/// pipeline (`Xbar` of eq. 7a, the mean shape whose `|J|` weights formulation II, eq. 12-14)
/// is this one function, so that curves and surfaces, forward covariance and optimizer round
/// alike. An empty population gives an empty mean.
pub fn mean_of_shapes<R: AsRef<[f64]>>(rows: &[R]) -> Vec<f64> {
    let Some(first) = rows.first() else {
        return Vec::new();
    };
    let ns = rows.len() as f64;
    let mut sum = first.as_ref().to_vec();
    for r in &rows[1..] {
        for (s, x) in sum.iter_mut().zip(r.as_ref()) {
            *s += x;
        }
    }
    sum.iter_mut().for_each(|s| *s /= ns);
    sum
}

/// The mean over shapes ([`mean_of_shapes`]) and the rows less it: `Xbar` and `Xc` of
/// eq. 7a.
pub fn centered<R: AsRef<[f64]>>(rows: &[R]) -> (Vec<f64>, Vec<Vec<f64>>) {
    let mean = mean_of_shapes(rows);
    let xc = rows
        .iter()
        .map(|r| r.as_ref().iter().zip(&mean).map(|(a, m)| a - m).collect())
        .collect();
    (mean, xc)
}

/// Eigenvalues (descending, negative rounding clamped to 0) and unit eigenvectors (column `m`
/// for eigenvalue `m`) of `C = 1/(nS-1) Y^T X` for the centered samples stored one shape per
/// column, `xt` (`(nG dim) x nS`), and `yt` the same scaled by `omega_g` row by row. A
/// failed eigensolver gives NaN eigenvalues.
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
    match crate::spectrum::symmetric_eigen(c.as_ref(), Par::Seq) {
        Ok((s, u)) => {
            let lambda = (0..ns).rev().map(|k| s[k].max(0.0)).collect();
            let v = Mat::from_fn(ns, ns, |i, m| u[(i, ns - 1 - m)]);
            (lambda, v)
        }
        Err(_) => (vec![f64::NAN; ns], Mat::zeros(ns, ns)),
    }
}

/// `Z = P G Xc` with `G = sum_m phi_m v_m v_m^T` and `P` the removal of the mean over
/// shapes: for `f(lambda)` with `df/dlambda_m = phi_m` (eigenvalues distinct),
/// `df = 2/(nS-1) sum_g omega_g Z_g . dX_g` for a change `dX` of the samples. Returned
/// transposed like `xt`: column `i` is shape `i`'s `Z_i`.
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

/// What the eigenvalue derivatives of `f(lambda)` give an objective: its derivatives in the
/// samples and in the (normalized) weights.
#[derive(Debug, Clone)]
pub struct SampleGradient {
    /// `df/dx_ig = 2 omega_g Z_ig / (nS - 1)`, per shape, flat like the samples.
    pub dx: Vec<Vec<f64>>,
    /// `q_g = sum_i Xc_ig . Z_ig`, so that `df/domega_g = q_g / (nS - 1)`.
    pub q: Vec<f64>,
    /// `sum_g omega_g q_g`, which the derivative of a normalizer `omega = w / sum w`
    /// subtracts.
    pub qbar: f64,
    /// `1 / (nS - 1)`.
    pub scale: f64,
}

/// The weighted Gram `C = 1/(nS-1) sum_g omega_g Xc_g Xc_g^T` of centered samples, with its
/// eigenpairs (eq. 6-7a), ready for the kernel of a spectral function's gradient.
#[derive(Debug, Clone)]
pub struct WeightedGram {
    xt: Mat<f64>,
    wexp: Vec<f64>,
    dim: usize,
    eigenvalues: Vec<f64>,
    eigenvectors: Mat<f64>,
}

impl WeightedGram {
    /// The Gram of centered samples `xc` (per shape, `nG dim` numbers, point after point)
    /// with per-point weights `omega` (`nG` numbers), and its eigendecomposition.
    ///
    /// # Panics
    /// For fewer than two shapes or samples whose length is not `omega.len() * dim`.
    pub fn new(xc: &[Vec<f64>], omega: &[f64], dim: usize) -> Self {
        let ns = xc.len();
        assert!(ns >= 2, "a Gram of {ns} shapes");
        let width = xc[0].len();
        assert_eq!(
            width,
            omega.len() * dim,
            "samples and weights differ in length"
        );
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
        let (eigenvalues, eigenvectors) = eigen_descending(xt.as_ref(), yt.as_ref());
        Self {
            xt,
            wexp,
            dim,
            eigenvalues,
            eigenvectors,
        }
    }

    /// Eigenvalues, descending (negative rounding clamped to 0).
    pub fn eigenvalues(&self) -> &[f64] {
        &self.eigenvalues
    }

    /// Unit eigenvectors, column `m` for eigenvalue `m`.
    pub fn eigenvectors(&self) -> MatRef<'_, f64> {
        self.eigenvectors.as_ref()
    }

    /// The derivatives of `f(lambda)` in the samples and the weights, for
    /// `phi_m = df/dlambda_m` (eigenvalues distinct: `dlambda = v^T dC v`), and the weights
    /// `omega` the Gram was built with.
    pub fn gradient(&self, phi: &[f64], omega: &[f64]) -> SampleGradient {
        let ns = self.xt.ncols();
        let dim = self.dim;
        let zt = gradient_kernel(self.xt.as_ref(), self.eigenvectors.as_ref(), phi);
        let scale = 1.0 / (ns - 1) as f64;
        let dx = (0..ns)
            .map(|i| {
                zt.col_as_slice(i)
                    .iter()
                    .zip(&self.wexp)
                    .map(|(z, w)| 2.0 * scale * w * z)
                    .collect()
            })
            .collect();
        let mut q = vec![0.0; omega.len()];
        for i in 0..ns {
            for (k, (a, b)) in self
                .xt
                .col_as_slice(i)
                .iter()
                .zip(zt.col_as_slice(i))
                .enumerate()
            {
                q[k / dim] += a * b;
            }
        }
        let qbar = q.iter().zip(omega).map(|(a, b)| a * b).sum();
        SampleGradient { dx, q, qbar, scale }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_sums_in_shape_order() {
        let rows = vec![vec![1.0, 2.0], vec![3.0, 6.0], vec![2.0, 1.0]];
        assert_eq!(mean_of_shapes(&rows), vec![2.0, 3.0]);
        let (m, xc) = centered(&rows);
        assert_eq!(m, vec![2.0, 3.0]);
        assert_eq!(xc[1], vec![1.0, 3.0]);
        assert!(mean_of_shapes::<Vec<f64>>(&[]).is_empty());
    }

    #[test]
    fn gradient_matches_finite_differences() {
        // f(lambda) = sum lambda^2 / 2, phi = lambda; perturb one sample.
        let x = vec![
            vec![1.0, 0.5, -0.2, 0.3],
            vec![-0.4, 0.1, 0.7, -0.9],
            vec![0.2, -0.8, 0.1, 0.4],
        ];
        let omega = [0.3, 0.7];
        let f = |x: &[Vec<f64>]| {
            let (_, xc) = centered(x);
            let g = WeightedGram::new(&xc, &omega, 2);
            g.eigenvalues().iter().map(|l| l * l / 2.0).sum::<f64>()
        };
        let (_, xc) = centered(&x);
        let g = WeightedGram::new(&xc, &omega, 2);
        let grad = g.gradient(g.eigenvalues(), &omega);
        let h = 1e-6;
        let (mut a, mut b) = (x.clone(), x.clone());
        a[1][2] += h;
        b[1][2] -= h;
        let fd = (f(&a) - f(&b)) / (2.0 * h);
        assert!(
            (fd - grad.dx[1][2]).abs() < 1e-7,
            "{fd} vs {}",
            grad.dx[1][2]
        );
    }
}
