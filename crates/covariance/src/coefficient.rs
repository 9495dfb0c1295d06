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

/// The features `F = Xc (L (x) I_dim) / sqrt(nS - 1)` of control arrays (flat, `n x dim`,
/// one per shape) for a factor `L` (`n x n`) of the metric.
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
    for c in 0..dim {
        let xc = Mat::from_fn(ns, n, |i, j| controls[i][j * dim + c] - mean[j * dim + c]);
        matmul(fc.as_mut(), Accum::Replace, xc.as_ref(), l, scale, par);
        for k in 0..n {
            for i in 0..ns {
                out[(i, k * dim + c)] = fc[(i, k)];
            }
        }
    }
    Features::new(out)
}
