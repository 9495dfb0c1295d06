//! Quadrature in coefficient space.
//!
//! When every shape is a B-spline on one common basis (and has no reparameterization), its
//! sample at a point is `S_i(u_g) = sum_j N_j(u_g) P_ij`, so a weighted Gram of samples is a
//! quadratic form in the control points:
//!
//! `C = 1 / (nS - 1) * Xc (M_w (x) I) Xc^T`, `M_w[j][k] = sum_g w_g N_j(u_g) N_k(u_g) / W`.
//!
//! `M_w` is the weighted mass matrix of the rule (the exact mass matrix of [`crate::mass`]
//! when the rule is Gauss with Table 2's count and `w_g` its weights). It costs one pass
//! over the rule's points, independent of the number of shapes, and the Gram product then
//! has the size of the control net instead of the number of sample points: for 1000 surfaces
//! of 30 x 30 control points with 280 x 280 Gauss points this is 2700 columns instead of
//! 235 200. With `M_w = L L^T` the features are `F = Xc (L (x) I) / sqrt(nS - 1)`.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par, Side};
use splinessm_geometry::KnotVector;
use splinessm_stats::Features;

use crate::rule::TensorRule;

/// `M_w[j][k] = sum_g w_g N_j(u_g) N_k(u_g)` for the basis of `knots`.
pub fn weighted_mass_curve(knots: &KnotVector, nodes: &[f64], weights: &[f64]) -> Mat<f64> {
    let n = knots.n_basis();
    let p = knots.degree();
    let mut m = Mat::zeros(n, n);
    let mut basis = vec![0.0; p + 1];
    for (&u, &w) in nodes.iter().zip(weights) {
        let span = knots.find_span(u);
        knots.basis_into(span, u, &mut basis);
        for (a, &na) in basis.iter().enumerate() {
            for (b, &nb) in basis.iter().enumerate() {
                m[(span - p + a, span - p + b)] += w * na * nb;
            }
        }
    }
    m
}

/// `M_w` of a tensor-product basis at the points of a tensor rule, with one weight per
/// point (u-major). Control index `i * nv + j`.
pub fn weighted_mass_surface(
    ku: &KnotVector,
    kv: &KnotVector,
    rule: &TensorRule,
    weights: &[f64],
) -> Mat<f64> {
    let (nu, nv) = (ku.n_basis(), kv.n_basis());
    let (p, q) = (ku.degree(), kv.degree());
    let bu: Vec<(usize, Vec<f64>)> = rule.u.nodes.iter().map(|&u| ku.basis(u)).collect();
    let bv: Vec<(usize, Vec<f64>)> = rule.v.nodes.iter().map(|&v| kv.basis(v)).collect();
    let mut m = Mat::zeros(nu * nv, nu * nv);
    let mut local = vec![(0usize, 0.0f64); (p + 1) * (q + 1)];
    for (a, (su, nu_vals)) in bu.iter().enumerate() {
        for (b, (sv, nv_vals)) in bv.iter().enumerate() {
            let w = weights[a * bv.len() + b];
            if w == 0.0 {
                continue;
            }
            let mut k = 0;
            for (r, &x) in nu_vals.iter().enumerate() {
                for (s, &y) in nv_vals.iter().enumerate() {
                    local[k] = ((su - p + r) * nv + sv - q + s, x * y);
                    k += 1;
                }
            }
            for &(i, x) in &local {
                for &(j, y) in &local {
                    m[(i, j)] += w * x * y;
                }
            }
        }
    }
    m
}

/// A factor `L` with `L L^T = m` for a symmetric positive semidefinite `m`: the Cholesky
/// factor when `m` is definite, else `Q sqrt(max(Lambda, 0))` from its eigendecomposition
/// (a rule with fewer points than basis functions gives a singular `M_w`).
pub fn factor(m: MatRef<'_, f64>) -> Mat<f64> {
    if let Ok(llt) = m.llt(Side::Lower) {
        return llt.L().to_owned();
    }
    match m.self_adjoint_eigen(Side::Lower) {
        Ok(evd) => {
            let s = evd.S().column_vector();
            let u = evd.U();
            Mat::from_fn(m.nrows(), m.ncols(), |i, k| {
                u[(i, k)] * s[k].max(0.0).sqrt()
            })
        }
        Err(_) => Mat::zeros(m.nrows(), m.ncols()),
    }
}

/// Columns per block of the banded product in [`features`].
const BAND_BLOCK: usize = 64;

/// For each block of [`BAND_BLOCK`] columns of `l`, the rows `r0..r1` outside which the
/// block is exactly zero (`r0 == r1` for a zero block).
fn block_rows(l: MatRef<'_, f64>) -> Vec<(usize, usize)> {
    let n = l.nrows();
    (0..l.ncols())
        .step_by(BAND_BLOCK)
        .map(|start| {
            let end = (start + BAND_BLOCK).min(l.ncols());
            let (mut r0, mut r1) = (n, 0);
            for j in start..end {
                let col = l.col(j);
                if let Some(first) = (0..n).find(|&i| col[i] != 0.0) {
                    let last = (first..n).rev().find(|&i| col[i] != 0.0).unwrap_or(first);
                    r0 = r0.min(first);
                    r1 = r1.max(last + 1);
                }
            }
            if r0 >= r1 {
                (0, 0)
            } else {
                (r0, r1)
            }
        })
        .collect()
}

/// The features `F = Xc (L (x) I_dim) / sqrt(nS - 1)` of control arrays (flat, `n x dim`,
/// one per shape) for a factor `L` (`n x n`) of the metric.
///
/// The factor of a B-spline mass matrix is banded (a basis function overlaps only its
/// neighbours: bandwidth `p` for curves, about `(p + 1) nv` for a `nu x nv` surface net), so
/// the product is taken block of columns by block of columns over the rows where the block
/// is nonzero: for 30 x 30 bi-quadratic surfaces, 1/7 of the dense product's work. The
/// terms left out are exact zeros.
pub fn features(controls: &[&[f64]], dim: usize, l: MatRef<'_, f64>, par: Par) -> Features {
    let ns = controls.len();
    let n = l.nrows();
    let mut mean = vec![0.0; n * dim];
    for c in controls {
        mean.iter_mut()
            .zip(c.iter())
            .for_each(|(m, x)| *m += x / ns as f64);
    }
    let scale = 1.0 / ((ns - 1) as f64).sqrt();
    let mut out = Mat::zeros(ns, n * dim);
    let mut fc = Mat::zeros(ns, n);
    let blocks = block_rows(l);
    for c in 0..dim {
        let xc = Mat::from_fn(ns, n, |i, j| controls[i][j * dim + c] - mean[j * dim + c]);
        for (b, &(r0, r1)) in blocks.iter().enumerate() {
            let start = b * BAND_BLOCK;
            let width = BAND_BLOCK.min(n - start);
            let mut target = fc.as_mut().subcols_mut(start, width);
            if r0 == r1 {
                target.fill(0.0);
                continue;
            }
            matmul(
                target,
                Accum::Replace,
                xc.as_ref().subcols(r0, r1 - r0),
                l.submatrix(r0, start, r1 - r0, width),
                scale,
                par,
            );
        }
        for k in 0..n {
            for i in 0..ns {
                out[(i, k * dim + c)] = fc[(i, k)];
            }
        }
    }
    Features::new(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `Xc (L (x) I) / sqrt(nS - 1)` by one dense product per coordinate.
    fn dense(controls: &[&[f64]], dim: usize, l: MatRef<'_, f64>) -> Mat<f64> {
        let (ns, n) = (controls.len(), l.nrows());
        let mean: Vec<f64> = (0..n * dim)
            .map(|k| controls.iter().map(|c| c[k]).sum::<f64>() / ns as f64)
            .collect();
        let xc = Mat::from_fn(ns, n * dim, |i, k| controls[i][k] - mean[k]);
        let scale = 1.0 / ((ns - 1) as f64).sqrt();
        Mat::from_fn(ns, n * dim, |i, k| {
            let (j, c) = (k / dim, k % dim);
            scale
                * (0..n)
                    .map(|r| xc[(i, r * dim + c)] * l[(r, j)])
                    .sum::<f64>()
        })
    }

    #[test]
    fn banded_product_equals_the_dense_one() {
        let n = 150;
        let mut seed = 3u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
        };
        let rows: Vec<Vec<f64>> = (0..7)
            .map(|_| (0..n * 2).map(|_| next()).collect())
            .collect();
        let controls: Vec<&[f64]> = rows.iter().map(Vec::as_slice).collect();
        // Lower band of width 9 with a zero column, a full factor, and an upper-band one.
        let values: Vec<f64> = (0..n * n).map(|_| next()).collect();
        let banded = Mat::from_fn(n, n, |i, j| {
            if j != 70 && i >= j && i - j <= 9 {
                values[i * n + j]
            } else {
                0.0
            }
        });
        let full = Mat::from_fn(n, n, |i, j| values[i * n + j]);
        let upper = banded.transpose().to_owned();
        for l in [banded, full, upper] {
            let f = features(&controls, 2, l.as_ref(), Par::Seq).matrix;
            let d = dense(&controls, 2, l.as_ref());
            for i in 0..f.nrows() {
                for k in 0..f.ncols() {
                    assert!((f[(i, k)] - d[(i, k)]).abs() <= 1e-14, "({i}, {k})");
                }
            }
        }
    }
}
