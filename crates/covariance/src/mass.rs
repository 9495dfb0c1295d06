//! The B-spline mass matrix `M_jk = int_0^1 N_j(u) N_k(u) du`, exact.
//!
//! On each knot span the B-splines are combinations of Bernstein polynomials (Bezier
//! extraction: `N|_s = C_s^T B`), and the Bernstein Gram matrix is closed form (eq. 18-19:
//! `int B^p_i B^p_j = C(p,i) C(p,j) / (C(2p, i+j) (2p+1))`), so
//! `M = sum_s h_s C_s^T M_B C_s` with `h_s` the span's length. With it the analytic
//! formulation I (eq. 20 and 22 summed over the pieces) is the quadratic form
//! `C_i1i2 = (P_i1 - Pbar)^T (M (x) I) (P_i2 - Pbar) / (nS - 1)`, and `M_u (x) M_v` for
//! surfaces.

use faer::{Mat, Side};
use splinessm_geometry::{bernstein, BSplineCurve, KnotVector};

/// The mass matrix of the basis of `knots` (`n x n`, symmetric positive definite).
pub fn mass_matrix(knots: &KnotVector) -> Mat<f64> {
    let n = knots.n_basis();
    let p = knots.degree();
    let mut identity = vec![0.0; n * n];
    for i in 0..n {
        identity[i * n + i] = 1.0;
    }
    let basis = BSplineCurve::from_flat(knots.clone(), n, identity)
        .expect("the identity net fits its knots");
    let mb = bernstein::mass_matrix(p);
    let mut m = Mat::zeros(n, n);
    for piece in basis.bezier_pieces() {
        let h = piece.end - piece.start;
        // c[r * n + j]: Bezier coefficient r of basis function j on this span. Only the p + 1
        // basis functions that live on the span have nonzero columns.
        let c = &piece.control;
        let live: Vec<usize> = (0..n)
            .filter(|&j| (0..=p).any(|r| c[r * n + j] != 0.0))
            .collect();
        for &j in &live {
            for &k in &live {
                let mut acc = 0.0;
                for r in 0..=p {
                    let crj = c[r * n + j];
                    if crj == 0.0 {
                        continue;
                    }
                    for s in 0..=p {
                        acc += crj * mb[r * (p + 1) + s] * c[s * n + k];
                    }
                }
                m[(j, k)] += h * acc;
            }
        }
    }
    m
}

/// The lower Cholesky factor `L` of the mass matrix, `M = L L^T`.
pub fn mass_factor(knots: &KnotVector) -> Mat<f64> {
    let m = mass_matrix(knots);
    let llt = m
        .llt(Side::Lower)
        .expect("a B-spline mass matrix is positive definite");
    llt.L().to_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mass_matrix_of_bezier_is_bernstein_gram_and_rows_sum_to_basis_integrals() {
        let k = KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0]).unwrap();
        let m = mass_matrix(&k);
        let mb = bernstein::mass_matrix(2);
        for i in 0..3 {
            for j in 0..3 {
                assert!((m[(i, j)] - mb[i * 3 + j]).abs() < 1e-16);
            }
        }
        // Partition of unity: sum_k M_jk = int N_j = (u_{j+p+1} - u_j) / (p + 1).
        let k = KnotVector::try_new(
            3,
            vec![0.0, 0.0, 0.0, 0.0, 0.2, 0.5, 0.5, 0.9, 1.0, 1.0, 1.0, 1.0],
        )
        .unwrap();
        let m = mass_matrix(&k);
        let u = k.knots();
        for j in 0..k.n_basis() {
            let row: f64 = (0..k.n_basis()).map(|c| m[(j, c)]).sum();
            assert!((row - (u[j + 4] - u[j]) / 4.0).abs() < 1e-15, "row {j}");
        }
    }
}
