//! The weighted Gram of centered samples, its eigenpairs, and the kernel of the eigenvalue
//! derivatives, for objectives that differentiate a function of the spectrum (the
//! description length of the paper's Sec. 5) with respect to the samples and the weights.
//!
//! Samples are stored one shape per column (`(nG dim) x nS`), so that the Gram
//! `C = 1/(nS-1) sum_g omega_g Xc_g Xc_g^T` (eq. 7a, 10, 12 with the weights normalized) and
//! the kernel `Z = P G Xc` are each one matrix product.
//!
//! ## Two roads to one spectrum (eq. 9)
//!
//! With `A = Omega^(1/2) Xc^T / sqrt(nS - 1)` (`D x nS`, `D = nG dim` sample coordinates,
//! `Omega` the weights per coordinate), `C = A^T A` (`nS x nS`, the [`Road::Gram`]) and
//! `K = A A^T` (`D x D`, the [`Road::Coordinates`]) share their nonzero eigenvalues, and the
//! unit eigenvectors convert by `v_m = A^T u_m / sqrt(lambda_m)` (eq. 9). The kernel of the
//! gradient needs only the nonzero modes (a null vector `v` of `C` has `Xc^T v = 0`, so it
//! adds nothing to `Z`), hence
//!
//! `Z^T = Xc^T G P = (Xc^T A^T) U diag(phi_m / lambda_m) U^T A P`,
//!
//! three products of `D x D` by `D x nS`. The Gram road costs `nS^2 D + nS^3` per
//! evaluation, the coordinate road `D^2 nS + D^3`: [`WeightedGram::new`] takes the
//! coordinate road when `nS > D`, so the cost grows linearly in the number of shapes.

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

/// Which matrix of eq. 9 carries the spectrum of a [`WeightedGram`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Road {
    /// The `nS x nS` Gram `C = A^T A` (eq. 7a): cheaper when shapes are few.
    Gram,
    /// The `D x D` matrix `K = A A^T` of the sample coordinates (eq. 2, 9): cheaper when the
    /// shapes outnumber the coordinates, linear in `nS`.
    Coordinates,
}

impl Road {
    /// The cheaper road for `ns` shapes of `width` sample coordinates: the coordinates when
    /// `ns > width`.
    pub fn cheaper(ns: usize, width: usize) -> Self {
        if ns > width {
            Road::Coordinates
        } else {
            Road::Gram
        }
    }
}

/// The eigenpairs a [`WeightedGram`] keeps, by its road.
#[derive(Debug, Clone)]
enum Eigen {
    /// Unit eigenvectors of `C` (`nS x nS`), column `m` for eigenvalue `m`.
    Gram(Mat<f64>),
    /// `A` (`D x nS`) and the unit eigenvectors `U` of `K = A A^T` (`D x D`).
    Coordinates { a: Mat<f64>, u: Mat<f64> },
}

/// The weighted Gram `C = 1/(nS-1) sum_g omega_g Xc_g Xc_g^T` of centered samples, with its
/// eigenpairs (eq. 6-7a), ready for the kernel of a spectral function's gradient; the
/// eigenpairs come from whichever side of eq. 9 is smaller ([`Road`]).
#[derive(Debug, Clone)]
pub struct WeightedGram {
    xt: Mat<f64>,
    wexp: Vec<f64>,
    dim: usize,
    eigenvalues: Vec<f64>,
    eigen: Eigen,
}

impl WeightedGram {
    /// The Gram of centered samples `xc` (per shape, `nG dim` numbers, point after point)
    /// with per-point weights `omega` (`nG` numbers), and its eigendecomposition, by the
    /// cheaper road ([`Road::cheaper`]).
    ///
    /// # Panics
    /// For fewer than two shapes or samples whose length is not `omega.len() * dim`.
    pub fn new(xc: &[Vec<f64>], omega: &[f64], dim: usize) -> Self {
        let width = xc.first().map_or(0, Vec::len);
        Self::with_road(xc, omega, dim, Road::cheaper(xc.len(), width))
    }

    /// As [`WeightedGram::new`], by the given road: both give one spectrum and one
    /// gradient, to rounding.
    ///
    /// ```
    /// use splinessm_stats::kernel::{Road, WeightedGram};
    /// // Five 1-D shapes of two points (D = 2 < nS = 5), centered.
    /// let xc = vec![vec![1.0, 0.5], vec![-1.0, 0.2], vec![0.3, -0.4], vec![-0.5, 0.1], vec![0.2, -0.4]];
    /// let omega = [0.25, 0.75];
    /// let gram = WeightedGram::with_road(&xc, &omega, 1, Road::Gram);
    /// let small = WeightedGram::with_road(&xc, &omega, 1, Road::Coordinates);
    /// assert_eq!(small.eigenvalues().len(), 5); // nS eigenvalues, the last nS - D are 0
    /// for (a, b) in gram.eigenvalues().iter().zip(small.eigenvalues()) {
    ///     assert!((a - b).abs() <= 1e-14);
    /// }
    /// ```
    ///
    /// # Panics
    /// As [`WeightedGram::new`].
    pub fn with_road(xc: &[Vec<f64>], omega: &[f64], dim: usize, road: Road) -> Self {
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
        for (i, x) in xc.iter().enumerate() {
            xt.col_as_slice_mut(i).copy_from_slice(x);
        }
        let (eigenvalues, eigen) = match road {
            Road::Gram => {
                let mut yt = Mat::<f64>::zeros(width, ns);
                for (i, x) in xc.iter().enumerate() {
                    for ((y, x), w) in yt.col_as_slice_mut(i).iter_mut().zip(x).zip(&wexp) {
                        *y = x * w;
                    }
                }
                let (values, v) = eigen_descending(xt.as_ref(), yt.as_ref());
                (values, Eigen::Gram(v))
            }
            Road::Coordinates => {
                let scale = 1.0 / ((ns - 1) as f64).sqrt();
                let root: Vec<f64> = wexp.iter().map(|w| w.sqrt() * scale).collect();
                let mut a = Mat::<f64>::zeros(width, ns);
                for (i, x) in xc.iter().enumerate() {
                    for ((y, x), r) in a.col_as_slice_mut(i).iter_mut().zip(x).zip(&root) {
                        *y = x * r;
                    }
                }
                // nS eigenvalues as on the Gram road: the D of K, then zeros (or the first
                // nS of K's, the rest being zeros, when D >= nS).
                let (mut values, u) = coordinate_eigen(a.as_ref());
                values.resize(ns, 0.0);
                (values, Eigen::Coordinates { a, u })
            }
        };
        Self {
            xt,
            wexp,
            dim,
            eigenvalues,
            eigen,
        }
    }

    /// The road the eigenpairs came from.
    pub fn road(&self) -> Road {
        match self.eigen {
            Eigen::Gram(_) => Road::Gram,
            Eigen::Coordinates { .. } => Road::Coordinates,
        }
    }

    /// Eigenvalues, descending (negative rounding clamped to 0), `nS` of them on either road.
    pub fn eigenvalues(&self) -> &[f64] {
        &self.eigenvalues
    }

    /// The kernel `Z^T = Xc^T G P` (column `i`: shape `i`) for `phi_m = df/dlambda_m`.
    fn kernel(&self, phi: &[f64]) -> Mat<f64> {
        match &self.eigen {
            Eigen::Gram(v) => gradient_kernel(self.xt.as_ref(), v.as_ref(), phi),
            Eigen::Coordinates { a, u } => coordinate_kernel(
                self.xt.as_ref(),
                a.as_ref(),
                u.as_ref(),
                &self.eigenvalues,
                phi,
            ),
        }
    }

    /// The derivatives of `f(lambda)` in the samples and the weights, for
    /// `phi_m = df/dlambda_m` (eigenvalues distinct: `dlambda = v^T dC v`), and the weights
    /// `omega` the Gram was built with.
    pub fn gradient(&self, phi: &[f64], omega: &[f64]) -> SampleGradient {
        let ns = self.xt.ncols();
        let dim = self.dim;
        let zt = self.kernel(phi);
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

/// Eigenvalues (descending, clamped to 0) and unit eigenvectors of `K = A A^T` (`D x D`). A
/// failed eigensolver gives NaN eigenvalues.
fn coordinate_eigen(a: MatRef<'_, f64>) -> (Vec<f64>, Mat<f64>) {
    let d = a.nrows();
    let mut k = Mat::<f64>::zeros(d, d);
    matmul(k.as_mut(), Accum::Replace, a, a.transpose(), 1.0, Par::Seq);
    // On the caller's thread, as every eigendecomposition: bit-identical on any pool.
    match crate::spectrum::symmetric_eigen(k.as_ref(), Par::Seq) {
        Ok((s, u)) => {
            let lambda = (0..d).rev().map(|m| s[m].max(0.0)).collect();
            let u = Mat::from_fn(d, d, |i, m| u[(i, d - 1 - m)]);
            (lambda, u)
        }
        Err(_) => (vec![f64::NAN; d], Mat::zeros(d, d)),
    }
}

/// `Z^T = Xc^T G P` by the coordinate road: `(Xc^T A^T) U diag(phi_m / lambda_m) U^T A`,
/// rows then centered over the shapes (`P`). Modes at or below the rounding of `K`
/// (`lambda <= 16 eps D lambda_1`) are null vectors of `C` and add nothing.
fn coordinate_kernel(
    xt: MatRef<'_, f64>,
    a: MatRef<'_, f64>,
    u: MatRef<'_, f64>,
    lambda: &[f64],
    phi: &[f64],
) -> Mat<f64> {
    let (d, ns) = (a.nrows(), a.ncols());
    let top = lambda.first().copied().unwrap_or(0.0);
    let cut = top * f64::EPSILON * (d.max(ns) as f64) * 16.0;
    // At most min(D, nS) modes (the rest are zero on either side).
    let kept = lambda.iter().take(d).take_while(|&&l| l > cut).count();
    let uk = u.subcols(0, kept);
    // B = Xc^T A^T (D x D).
    let mut b = Mat::<f64>::zeros(d, d);
    matmul(b.as_mut(), Accum::Replace, xt, a.transpose(), 1.0, Par::Seq);
    // BU = B U diag(phi / lambda) (D x kept), then H = BU U^T (D x D).
    let mut bu = Mat::<f64>::zeros(d, kept);
    matmul(bu.as_mut(), Accum::Replace, b.as_ref(), uk, 1.0, Par::Seq);
    for (m, (f, l)) in phi.iter().zip(lambda).take(kept).enumerate() {
        let s = f / l;
        bu.col_mut(m).iter_mut().for_each(|e| *e *= s);
    }
    let mut h = Mat::<f64>::zeros(d, d);
    matmul(
        h.as_mut(),
        Accum::Replace,
        bu.as_ref(),
        uk.transpose(),
        1.0,
        Par::Seq,
    );
    let mut zt = Mat::<f64>::zeros(d, ns);
    matmul(zt.as_mut(), Accum::Replace, h.as_ref(), a, 1.0, Par::Seq);
    // P on the right: every row less its mean over the shapes.
    for r in 0..d {
        let mean = (0..ns).map(|i| zt[(r, i)]).sum::<f64>() / ns as f64;
        (0..ns).for_each(|i| zt[(r, i)] -= mean);
    }
    zt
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

    /// Seeded samples: `ns` shapes of `np` points in `dim` dimensions, with a spread spectrum.
    fn samples(ns: usize, np: usize, dim: usize, seed: u64) -> (Vec<Vec<f64>>, Vec<f64>) {
        let mut seed = seed;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
        };
        let width = np * dim;
        let x: Vec<Vec<f64>> = (0..ns)
            .map(|_| (0..width).map(|k| next() / (1.0 + k as f64)).collect())
            .collect();
        let omega: Vec<f64> = (0..np).map(|_| next() + 0.7).collect();
        (x, omega)
    }

    #[test]
    fn both_roads_give_one_spectrum_and_one_gradient_eq_9() {
        // nS > D (the coordinate road is the cheaper) and nS < D (the Gram road is).
        for &(ns, np, dim) in &[(40usize, 6usize, 2usize), (9, 4, 3), (7, 5, 2)] {
            let (x, omega) = samples(ns, np, dim, 11 + ns as u64);
            let (_, xc) = centered(&x);
            let gram = WeightedGram::with_road(&xc, &omega, dim, Road::Gram);
            let small = WeightedGram::with_road(&xc, &omega, dim, Road::Coordinates);
            assert_eq!(gram.road(), Road::Gram);
            assert_eq!(small.road(), Road::Coordinates);
            assert_eq!(small.eigenvalues().len(), ns);
            let top = gram.eigenvalues()[0];
            for (a, b) in gram.eigenvalues().iter().zip(small.eigenvalues()) {
                assert!((a - b).abs() <= 1e-13 * top, "{ns}x{np}x{dim}: {a} vs {b}");
            }
            // A spectral function that weighs every mode differently, with a cut.
            let cut = 0.05 * top;
            let phi: Vec<f64> = gram
                .eigenvalues()
                .iter()
                .map(|l| 1.0 / l.max(cut))
                .collect();
            let (g, s) = (gram.gradient(&phi, &omega), small.gradient(&phi, &omega));
            let size = g.dx.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
            assert!(size > 0.0);
            for (a, b) in g.dx.iter().flatten().zip(s.dx.iter().flatten()) {
                assert!(
                    (a - b).abs() <= 1e-12 * size,
                    "{ns}x{np}x{dim}: dx {a} vs {b}"
                );
            }
            let qsize = g.q.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            for (a, b) in g.q.iter().zip(&s.q) {
                assert!((a - b).abs() <= 1e-12 * qsize, "q {a} vs {b}");
            }
            assert!((g.qbar - s.qbar).abs() <= 1e-12 * qsize);
        }
        assert_eq!(Road::cheaper(40, 12), Road::Coordinates);
        assert_eq!(Road::cheaper(12, 12), Road::Gram);
    }

    #[test]
    fn the_coordinate_road_matches_finite_differences() {
        // f(lambda) = sum lambda^2 / 2 on 30 shapes of 2 2-D points (D = 4 < nS).
        let (x, omega) = samples(30, 2, 2, 5);
        let f = |x: &[Vec<f64>]| {
            let (_, xc) = centered(x);
            let g = WeightedGram::with_road(&xc, &omega, 2, Road::Coordinates);
            g.eigenvalues().iter().map(|l| l * l / 2.0).sum::<f64>()
        };
        let (_, xc) = centered(&x);
        let g = WeightedGram::new(&xc, &omega, 2);
        assert_eq!(g.road(), Road::Coordinates);
        let grad = g.gradient(g.eigenvalues(), &omega);
        let h = 1e-6;
        for (i, k) in [(3usize, 1usize), (17, 2), (29, 0)] {
            let (mut a, mut b) = (x.clone(), x.clone());
            a[i][k] += h;
            b[i][k] -= h;
            let fd = (f(&a) - f(&b)) / (2.0 * h);
            assert!(
                (fd - grad.dx[i][k]).abs() < 1e-8,
                "{fd} vs {}",
                grad.dx[i][k]
            );
        }
    }
}
