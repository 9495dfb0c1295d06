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
use faer::{Accum, Mat, MatRef, Par};
use splinessm_geometry::KnotVector;
use splinessm_stats::Features;

use crate::banded::{LowerBand, SymmetricBand};
use crate::error::CovarianceError;
use crate::rule::TensorRule;

/// `M_w[j][k] = sum_g w_g N_j(u_g) N_k(u_g)` for the basis of `knots`, in band storage
/// (half-bandwidth `p`).
pub fn weighted_mass_curve(knots: &KnotVector, nodes: &[f64], weights: &[f64]) -> SymmetricBand {
    let n = knots.n_basis();
    let p = knots.degree();
    let mut m = SymmetricBand::zeros(n, p);
    let mut basis = vec![0.0; p + 1];
    for (&u, &w) in nodes.iter().zip(weights) {
        let span = knots.find_span(u);
        knots.basis_into(span, u, &mut basis);
        for (a, &na) in basis.iter().enumerate() {
            for (b, &nb) in basis.iter().enumerate().take(a + 1) {
                m.add_lower(span - p + a, span - p + b, w * na * nb);
            }
        }
    }
    m
}

/// `M_w` of a tensor-product basis at the points of a tensor rule, with one weight per
/// point (u-major), in band storage. Control index `i * nv + j`, so the half-bandwidth is
/// `p nv + q`.
pub fn weighted_mass_surface(
    ku: &KnotVector,
    kv: &KnotVector,
    rule: &TensorRule,
    weights: &[f64],
) -> SymmetricBand {
    let (nu, nv) = (ku.n_basis(), kv.n_basis());
    let (p, q) = (ku.degree(), kv.degree());
    let bu: Vec<(usize, Vec<f64>)> = rule.u.nodes.iter().map(|&u| ku.basis(u)).collect();
    let bv: Vec<(usize, Vec<f64>)> = rule.v.nodes.iter().map(|&v| kv.basis(v)).collect();
    let mut m = SymmetricBand::zeros(nu * nv, p * nv + q);
    // The local basis functions in increasing index, so `local[..=a]` are those at or
    // below `local[a]`: the lower triangle of the local outer product.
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
            for (t, &(i, x)) in local.iter().enumerate() {
                for &(j, y) in &local[..=t] {
                    m.add_lower(i, j, w * x * y);
                }
            }
        }
    }
    m
}

/// A factor `L` with `L L^T = M`: the Cholesky factor, banded like the mass matrix it
/// comes from, or any dense one.
#[derive(Debug, Clone)]
pub enum Factor {
    /// Lower band factor (the Cholesky factor of a definite band matrix).
    Band(LowerBand),
    /// Dense factor.
    Dense(Mat<f64>),
}

impl Factor {
    /// The order `n` of `M`.
    pub fn n(&self) -> usize {
        match self {
            Factor::Band(l) => l.n(),
            Factor::Dense(l) => l.nrows(),
        }
    }

    /// The factor as a dense `n x n` matrix.
    ///
    /// # Errors
    /// [`CovarianceError::Size`] beyond [`splinessm_geometry::limits::MAX_MATRIX_NUMBERS`]
    /// numbers (`what` names the matrix in the message).
    pub fn to_dense(&self, what: &str) -> Result<Mat<f64>, CovarianceError> {
        match self {
            Factor::Band(l) => {
                check_dense(l.n(), what)?;
                Ok(l.to_dense())
            }
            Factor::Dense(l) => Ok(l.clone()),
        }
    }

    /// For each block of [`BAND_BLOCK`] columns, the first row `r0` of the rows outside
    /// which the block is exactly zero, and the block on those rows as a dense matrix
    /// (empty for a zero block).
    fn column_blocks(&self) -> Vec<(usize, Mat<f64>)> {
        let n = self.n();
        (0..n)
            .step_by(BAND_BLOCK)
            .map(|start| {
                let width = BAND_BLOCK.min(n - start);
                match self {
                    Factor::Band(l) => l.column_block(start, width),
                    Factor::Dense(l) => dense_block(l.as_ref(), start, width),
                }
            })
            .collect()
    }
}

/// Refuses a dense `n x n` matrix beyond
/// [`splinessm_geometry::limits::MAX_MATRIX_NUMBERS`] numbers, naming `what` needs it.
///
/// # Errors
/// [`CovarianceError::Size`] with the figure.
pub fn check_dense(n: usize, what: &str) -> Result<(), CovarianceError> {
    let max = splinessm_geometry::limits::MAX_MATRIX_NUMBERS;
    match n.checked_mul(n) {
        Some(numbers) if numbers <= max => Ok(()),
        _ => Err(CovarianceError::Size(format!(
            "{what} has {n} x {n} entries ({} GB of float64), more than the limit of {max} \
             numbers ({} GB)",
            crate::coefficient::gigabytes(n as f64 * n as f64),
            crate::coefficient::gigabytes(max as f64),
        ))),
    }
}

/// Refuses a tensor rule on surfaces of `n_control = (nu, nv)` coefficients and degrees
/// `(p, q)` whose plan exceeds [`splinessm_geometry::limits::MAX_MATRIX_NUMBERS`] numbers:
/// the rule's `nodes.0 x nodes.1` points with their weights and the mean's `dim`
/// coordinates at each, or the banded weighted mass matrix (`nu nv` rows of
/// `p nv + q + 1`), before either is allocated.
///
/// # Errors
/// [`CovarianceError::Size`] with the figures and what to change.
pub fn check_surface_plan(
    n_control: (usize, usize),
    degrees: (usize, usize),
    nodes: (usize, usize),
    dim: usize,
) -> Result<(), CovarianceError> {
    let max = splinessm_geometry::limits::MAX_MATRIX_NUMBERS as f64;
    let points = nodes.0 as f64 * nodes.1 as f64;
    let rule = points * (dim as f64 + 2.0);
    let (nu, nv) = n_control;
    let band = nu as f64 * nv as f64 * (degrees.0 as f64 * nv as f64 + degrees.1 as f64 + 1.0);
    if rule > max {
        return Err(CovarianceError::Size(format!(
            "the tensor rule has {} x {} points ({} GB with their weights and the mean's \
             coordinates), more than the limit of {} numbers ({} GB): choose fewer points \
             per span, or the mid-point rule with fewer points per direction",
            nodes.0,
            nodes.1,
            gigabytes(rule),
            splinessm_geometry::limits::MAX_MATRIX_NUMBERS,
            gigabytes(max),
        )));
    }
    if band > max {
        return Err(CovarianceError::Size(format!(
            "surfaces of {nu} x {nv} control points: the weighted mass matrix has {} \
             coefficients and {} GB in its band, more than the limit of {} numbers ({} GB): \
             fit the surfaces with fewer control points",
            nu * nv,
            gigabytes(band),
            splinessm_geometry::limits::MAX_MATRIX_NUMBERS,
            gigabytes(max),
        )));
    }
    Ok(())
}

/// `numbers` float64 in GB, to 3 significant digits.
pub(crate) fn gigabytes(numbers: f64) -> String {
    let gb = numbers * 8.0 / 1e9;
    splinessm_geometry::number::significant(gb, 3)
}

/// A factor of a symmetric positive semidefinite `m`: its band Cholesky factor when `m`
/// is definite to working precision, else `Q sqrt(max(Lambda, 0))` from its
/// eigendecomposition. That happens for a rule with fewer points than basis functions
/// (a singular `M_w`) and for a basis of high degree, whose mass matrix has a condition
/// number of about `4^p` (a pivot rounds to zero from degree 25 to 30 on); both factors
/// reproduce `m` with a backward error of `eps |m|`. The dense fallback costs `n^3` work and
/// `n^2` numbers.
///
/// # Errors
/// [`CovarianceError::Size`] when the dense fallback exceeds
/// [`splinessm_geometry::limits::MAX_MATRIX_NUMBERS`], [`CovarianceError::Stats`] when the
/// eigensolver fails.
pub fn factor(m: &SymmetricBand) -> Result<Factor, CovarianceError> {
    if let Some(l) = m.cholesky() {
        return Ok(Factor::Band(l));
    }
    check_dense(
        m.n(),
        "the metric has no Cholesky factor (singular or of high degree) and its \
         eigendecomposition",
    )?;
    Ok(Factor::Dense(psd_factor(m.to_dense().as_ref())?))
}

/// `Q sqrt(max(Lambda, 0))` of a symmetric positive semidefinite `m` (its lower triangle is
/// read), a factor `L L^T = m` that needs no positive pivot.
///
/// # Errors
/// [`CovarianceError::Stats`] when the eigensolver fails.
pub fn psd_factor(m: MatRef<'_, f64>) -> Result<Mat<f64>, CovarianceError> {
    let (s, u) = splinessm_stats::symmetric_eigen(m, Par::Seq)?;
    Ok(Mat::from_fn(m.nrows(), m.ncols(), |i, k| {
        u[(i, k)] * s[k].max(0.0).sqrt()
    }))
}

/// Columns per block of the banded product in [`features`].
const BAND_BLOCK: usize = 64;

/// Columns `start..start + width` of a dense `l` on the rows `r0..r1` outside which they
/// are exactly zero, as `(r0, block)` (an empty block for a zero one).
fn dense_block(l: MatRef<'_, f64>, start: usize, width: usize) -> (usize, Mat<f64>) {
    let n = l.nrows();
    let (mut r0, mut r1) = (n, 0);
    for j in start..start + width {
        let col = l.col(j);
        if let Some(first) = (0..n).find(|&i| col[i] != 0.0) {
            let last = (first..n).rev().find(|&i| col[i] != 0.0).unwrap_or(first);
            r0 = r0.min(first);
            r1 = r1.max(last + 1);
        }
    }
    if r0 >= r1 {
        return (0, Mat::zeros(0, width));
    }
    (r0, l.submatrix(r0, start, r1 - r0, width).to_owned())
}

/// The features `F = Xc (L (x) I_dim) / sqrt(nS - 1)` of control arrays (flat, `n x dim`,
/// one per shape) for a factor `L` (`n x n`) of the metric.
///
/// The factor of a B-spline mass matrix is banded (a basis function overlaps only its
/// neighbours: bandwidth `p` for curves, `p nv + q` for a `nu x nv` surface net), so the
/// product is taken block of columns by block of columns over the rows where the block
/// is nonzero: for 30 x 30 bi-quadratic surfaces, 1/7 of the dense product's work. The
/// terms left out are exact zeros.
pub fn features(controls: &[&[f64]], dim: usize, l: &Factor, par: Par) -> Features {
    let ns = controls.len();
    let n = l.n();
    let mean = splinessm_stats::mean_of_shapes(controls);
    let scale = 1.0 / ((ns - 1) as f64).sqrt();
    let mut out = Mat::zeros(ns, n * dim);
    let mut fc = Mat::zeros(ns, n);
    let blocks = l.column_blocks();
    for c in 0..dim {
        let xc = Mat::from_fn(ns, n, |i, j| controls[i][j * dim + c] - mean[j * dim + c]);
        for (b, (r0, block)) in blocks.iter().enumerate() {
            let start = b * BAND_BLOCK;
            let mut target = fc.as_mut().subcols_mut(start, block.ncols());
            if block.nrows() == 0 {
                target.fill(0.0);
                continue;
            }
            matmul(
                target,
                Accum::Replace,
                xc.as_ref().subcols(*r0, block.nrows()),
                block.as_ref(),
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
    use faer::Side;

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
    fn band_and_dense_factors_of_a_surface_mass_matrix_give_one_gram() {
        use crate::rule::{gauss_on_breaks, TensorRule};
        let ku = KnotVector::uniform(2, 9).unwrap();
        let kv = KnotVector::uniform(3, 7).unwrap();
        let rule = TensorRule {
            u: gauss_on_breaks(&ku.breakpoints(), 3).unwrap(),
            v: gauss_on_breaks(&kv.breakpoints(), 4).unwrap(),
        };
        let weights: Vec<f64> = rule
            .weights()
            .iter()
            .enumerate()
            .map(|(g, w)| w * (1.0 + 0.3 * (g as f64).sin()))
            .collect();
        let m = weighted_mass_surface(&ku, &kv, &rule, &weights);
        assert_eq!(m.bandwidth(), 2 * 7 + 3);
        let band = factor(&m).unwrap();
        assert!(matches!(band, Factor::Band(_)));
        let dense = Factor::Dense(m.to_dense().llt(Side::Lower).unwrap().L().to_owned());
        let mut seed = 1u64;
        let rows: Vec<Vec<f64>> = (0..5)
            .map(|_| {
                (0..63 * 3)
                    .map(|_| {
                        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
                        (seed >> 11) as f64 / (1u64 << 53) as f64
                    })
                    .collect()
            })
            .collect();
        let controls: Vec<&[f64]> = rows.iter().map(Vec::as_slice).collect();
        let gram = |l: &Factor| {
            let f = features(&controls, 3, l, Par::Seq).matrix;
            f.as_ref() * f.transpose()
        };
        let (a, b) = (gram(&band), gram(&dense));
        for i in 0..5 {
            for k in 0..5 {
                assert!((a[(i, k)] - b[(i, k)]).abs() <= 1e-14 * b[(i, i)].abs().max(1.0));
            }
        }
    }

    #[test]
    fn a_singular_mass_matrix_falls_back_to_a_dense_factor() {
        // Two mid-points for a basis of five functions: M_w has rank at most 2 * 2.
        let k = KnotVector::uniform(2, 5).unwrap();
        let m = weighted_mass_curve(&k, &[0.25, 0.75], &[0.5, 0.5]);
        let l = factor(&m).unwrap();
        let Factor::Dense(l) = l else {
            panic!("a singular matrix has no Cholesky factor")
        };
        let d = m.to_dense();
        let llt = l.as_ref() * l.transpose();
        for i in 0..5 {
            for j in 0..5 {
                assert!((llt[(i, j)] - d[(i, j)]).abs() <= 1e-14);
            }
        }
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
            let f = features(&controls, 2, &Factor::Dense(l.clone()), Par::Seq).matrix;
            let d = dense(&controls, 2, l.as_ref());
            for i in 0..f.nrows() {
                for k in 0..f.ncols() {
                    assert!((f[(i, k)] - d[(i, k)]).abs() <= 1e-14, "({i}, {k})");
                }
            }
        }
    }
}
