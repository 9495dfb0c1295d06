//! The B-spline mass matrix `M_jk = int_0^1 N_j(u) N_k(u) du`, exact.
//!
//! On each knot span the B-splines are combinations of Bernstein polynomials (Bezier
//! extraction: `N|_s = C_s^T B`), and the Bernstein Gram matrix is closed form (eq. 18-19:
//! `int B^p_i B^p_j = C(p,i) C(p,j) / (C(2p, i+j) (2p+1))`), so
//! `M = sum_s h_s C_s^T M_B C_s` with `h_s` the span's length. With it the analytic
//! formulation I (eq. 20 and 22 summed over the pieces) is the quadratic form
//! `C_i1i2 = (P_i1 - Pbar)^T (M (x) I) (P_i2 - Pbar) / (nS - 1)`, and `M_u (x) M_v` for
//! surfaces.
//!
//! `M` is banded (`M_jk = 0` for `|j - k| > p`) and is built and factored in band storage,
//! `n (p + 1)` numbers: a curve of 40 000 control points needs 1 MB at degree 3, where the
//! dense `n x n` matrix would take 12.8 GB. Its condition number grows like the Bernstein
//! basis's, roughly `4^p`, so from degree 25 to 30 on a Cholesky pivot can round to zero or
//! below; [`mass_factor`] then takes the eigendecomposition instead
//! ([`crate::coefficient::factor`]), which has the same backward error `eps |M|`.

use faer::Mat;
use splinessm_geometry::{bernstein, BSplineCurve, KnotVector};

use crate::banded::SymmetricBand;
use crate::coefficient::{factor, Factor};
use crate::error::CovarianceError;

/// The mass matrix of the basis of `knots` in band storage (half-bandwidth `p`, symmetric
/// positive definite).
///
/// The Bezier extraction runs on a curve of dimension `p + 1` whose control point `j` is
/// the unit vector `e_(j mod (p + 1))`: the `p + 1` basis functions that live on a span have
/// distinct residues, so component `c` of a piece is the live basis function of residue
/// `c`. That costs `n (p + 1)` numbers instead of the `n^2` of the identity net.
pub fn mass_band(knots: &KnotVector) -> SymmetricBand {
    let n = knots.n_basis();
    let p = knots.degree();
    let w = p + 1;
    let mut control = vec![0.0; n * w];
    for j in 0..n {
        control[j * w + j % w] = 1.0;
    }
    let basis =
        BSplineCurve::from_flat(knots.clone(), w, control).expect("a unit net fits its knots");
    let mb = bernstein::mass_matrix(p);
    let mut m = SymmetricBand::zeros(n, p);
    // t[r * w + b] = (M_B C)_rb for the live function b of the span.
    let mut t = vec![0.0; w * w];
    for piece in basis.bezier_pieces() {
        let h = piece.end - piece.start;
        let first = knots.find_span(0.5 * (piece.start + piece.end)) - p;
        // c[r * w + residue]: Bezier coefficient r of the live function of that residue.
        let c = &piece.control;
        let col = |a: usize| (first + a) % w;
        for r in 0..w {
            for b in 0..w {
                t[r * w + b] = (0..w).map(|s| mb[r * w + s] * c[s * w + col(b)]).sum();
            }
        }
        for a in 0..w {
            for b in 0..=a {
                let acc: f64 = (0..w).map(|r| c[r * w + col(a)] * t[r * w + b]).sum();
                m.add_lower(first + a, first + b, h * acc);
            }
        }
    }
    m
}

/// The mass matrix of the basis of `knots` (`n x n`, symmetric positive definite), dense.
///
/// # Errors
/// [`CovarianceError::Size`] when `n x n` numbers exceed
/// [`splinessm_geometry::limits::MAX_MATRIX_NUMBERS`].
pub fn mass_matrix(knots: &KnotVector) -> Result<Mat<f64>, CovarianceError> {
    let n = knots.n_basis();
    crate::coefficient::check_dense(n, "the dense mass matrix of the alignment")?;
    Ok(mass_band(knots).to_dense())
}

/// A factor `L` of the mass matrix, `M = L L^T`: the band Cholesky factor, or, where a
/// pivot rounds to zero at high degree, `Q sqrt(max(Lambda, 0))` of its eigendecomposition.
///
/// # Errors
/// [`CovarianceError::Size`] when the eigendecomposition would need more than
/// [`splinessm_geometry::limits::MAX_MATRIX_NUMBERS`] numbers, [`CovarianceError::Stats`]
/// when it fails.
pub fn mass_factor(knots: &KnotVector) -> Result<Factor, CovarianceError> {
    factor(&mass_band(knots))
}

#[cfg(test)]
mod tests {
    use super::*;
    use splinessm_geometry::quadrature::gauss_legendre_on;

    #[test]
    fn mass_matrix_of_bezier_is_bernstein_gram_and_rows_sum_to_basis_integrals() {
        let k = KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0]).unwrap();
        let m = mass_matrix(&k).unwrap();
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
        let m = mass_matrix(&k).unwrap();
        let u = k.knots();
        for j in 0..k.n_basis() {
            let row: f64 = (0..k.n_basis()).map(|c| m[(j, c)]).sum();
            assert!((row - (u[j + 4] - u[j]) / 4.0).abs() < 1e-15, "row {j}");
        }
    }

    /// `sum_g w_g N_j(u_g) N_k(u_g)` with `p + 1` Gauss points per span: exact for the
    /// degree-`2p` products, by a road that shares nothing with the Bezier extraction.
    fn by_gauss(knots: &KnotVector) -> Mat<f64> {
        let n = knots.n_basis();
        let p = knots.degree();
        let mut m = Mat::zeros(n, n);
        for s in knots.breakpoints().windows(2) {
            let rule = gauss_legendre_on(p + 1, s[0], s[1]).unwrap();
            for (&u, &wt) in rule.nodes.iter().zip(&rule.weights) {
                let (span, basis) = knots.basis(u);
                for (a, na) in basis.iter().enumerate() {
                    for (b, nb) in basis.iter().enumerate() {
                        m[(span - p + a, span - p + b)] += wt * na * nb;
                    }
                }
            }
        }
        m
    }

    #[test]
    fn band_mass_matrix_equals_gauss_with_repeated_knots_and_high_degree() {
        for (p, inner) in [
            (2, vec![0.3, 0.3]),
            (3, vec![0.1, 0.5, 0.5, 0.5, 0.7]),
            (5, vec![0.25, 0.5, 0.75]),
            (12, vec![0.4]),
        ] {
            let mut knots = vec![0.0; p + 1];
            knots.extend(&inner);
            knots.extend(vec![1.0; p + 1]);
            let k = KnotVector::try_new(p, knots).unwrap();
            let (a, b) = (mass_matrix(&k).unwrap(), by_gauss(&k));
            for i in 0..k.n_basis() {
                for j in 0..k.n_basis() {
                    assert!(
                        (a[(i, j)] - b[(i, j)]).abs() < 1e-14,
                        "p {p} ({i}, {j}): {} vs {}",
                        a[(i, j)],
                        b[(i, j)]
                    );
                }
            }
        }
    }

    #[test]
    fn high_degree_mass_matrices_have_a_factor_that_reproduces_them() {
        // From about degree 30 a Cholesky pivot of the Bernstein Gram matrix rounds to zero
        // or below; the factor must still reproduce M to its rounding.
        for p in [30, 40, 60] {
            let k = KnotVector::uniform(p, p + 3).unwrap();
            let m = mass_band(&k).to_dense();
            let l = mass_factor(&k).unwrap();
            let l = match l {
                Factor::Band(b) => b.to_dense(),
                Factor::Dense(d) => d,
            };
            let llt = l.as_ref() * l.transpose();
            // The largest row sum bounds |M|_2 (M is symmetric with non-negative entries).
            let norm = (0..m.nrows())
                .map(|i| (0..m.ncols()).map(|j| m[(i, j)].abs()).sum::<f64>())
                .fold(0.0, f64::max);
            for i in 0..m.nrows() {
                for j in 0..m.ncols() {
                    assert!(
                        (llt[(i, j)] - m[(i, j)]).abs() <= 1e-13 * norm,
                        "p {p} ({i}, {j})"
                    );
                }
            }
        }
    }

    #[test]
    fn many_control_points_stay_in_band_storage() {
        // 40 000 control points: the dense matrix would hold 1.6e9 numbers.
        let k = KnotVector::uniform(3, 40_000).unwrap();
        let band = mass_band(&k);
        assert_eq!(band.bandwidth(), 3);
        assert!(matches!(mass_factor(&k).unwrap(), Factor::Band(_)));
        assert!(matches!(mass_matrix(&k), Err(CovarianceError::Size(_))));
    }
}
