//! Symmetric band matrices and their Cholesky factor.
//!
//! A B-spline basis function overlaps only its neighbours, so every (weighted) mass matrix
//! `M_jk = sum_g w_g N_j(u_g) N_k(u_g)` is banded: `M_jk = 0` for `|j - k| > p` on a curve
//! basis of degree `p`, and for `|j - k| > p nv + q` on a `nu x nv` tensor-product basis of
//! degree `(p, q)` numbered `i * nv + j`. Its Cholesky factor keeps the band, so it costs
//! `n b^2` work and `n (b + 1)` numbers instead of `n^3 / 3` and `n^2` (for a 60 x 60
//! bi-quadratic net, `n = 3600`, `b = 122`: about 300 times less work, and 30 times less
//! memory). faer has dense and general sparse factorizations but no band one; a sparse
//! factorization would reorder the unknowns and lose the band that the features product
//! of [`crate::coefficient`] walks, so the factorization is written here and checked
//! against faer's dense Cholesky in the tests.

use faer::Mat;

/// A symmetric `n x n` matrix stored by its lower band of half-width `b`: entry `(i, k)`
/// for `i - b <= k <= i`, row by row (`data[i * (b + 1) + k + b - i]`; the slots with
/// `k < 0` in the first rows stay zero).
#[derive(Debug, Clone, PartialEq)]
pub struct SymmetricBand {
    n: usize,
    b: usize,
    data: Vec<f64>,
}

/// The lower triangular band factor `L` of a [`SymmetricBand`], `M = L L^T`, in the same
/// layout.
#[derive(Debug, Clone, PartialEq)]
pub struct LowerBand {
    n: usize,
    b: usize,
    data: Vec<f64>,
}

impl SymmetricBand {
    /// The zero matrix of size `n` and half-bandwidth `b` (clamped to `n - 1`).
    pub fn zeros(n: usize, b: usize) -> Self {
        let b = b.min(n.saturating_sub(1));
        Self {
            n,
            b,
            data: vec![0.0; n * (b + 1)],
        }
    }

    /// The order `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The half-bandwidth `b`.
    pub fn bandwidth(&self) -> usize {
        self.b
    }

    /// Adds `x` to entry `(i, k)` with `k <= i` (and so to `(k, i)`).
    ///
    /// # Panics
    /// When `k > i` or `i - k` exceeds the bandwidth: the callers' index arithmetic is wrong.
    #[inline]
    pub fn add_lower(&mut self, i: usize, k: usize, x: f64) {
        assert!(
            k <= i && i - k <= self.b,
            "({i}, {k}) outside the lower band"
        );
        self.data[i * (self.b + 1) + k + self.b - i] += x;
    }

    /// Entry `(i, k)` (zero outside the band).
    pub fn get(&self, i: usize, k: usize) -> f64 {
        let (i, k) = if k > i { (k, i) } else { (i, k) };
        if i - k > self.b {
            0.0
        } else {
            self.data[i * (self.b + 1) + k + self.b - i]
        }
    }

    /// The full `n x n` matrix.
    pub fn to_dense(&self) -> Mat<f64> {
        Mat::from_fn(self.n, self.n, |i, k| self.get(i, k))
    }

    /// The Cholesky factor `L` (`M = L L^T`, `L` lower with the same band), or `None` when a
    /// pivot is not positive (the matrix is not positive definite to working precision).
    pub fn cholesky(&self) -> Option<LowerBand> {
        let (n, b) = (self.n, self.b);
        let w = b + 1;
        let mut l = vec![0.0; n * w];
        for i in 0..n {
            let first = i.saturating_sub(b);
            // Row i of L, columns first..=i, sits at l[i * w + (k + b - i)].
            for k in first..=i {
                // sum_{t = max(first, k - b)}^{k - 1} L[i][t] L[k][t]; both rows hold t
                // contiguously, so this is a dot product of two slices.
                let t0 = first.max(k.saturating_sub(b));
                let len = k - t0;
                let ri = i * w + t0 + b - i;
                let rk = k * w + t0 + b - k;
                let dot: f64 = l[ri..ri + len]
                    .iter()
                    .zip(&l[rk..rk + len])
                    .map(|(a, c)| a * c)
                    .sum();
                let m = self.data[i * w + k + b - i] - dot;
                let value = if k == i {
                    if m.is_nan() || m <= 0.0 {
                        return None;
                    }
                    m.sqrt()
                } else {
                    m / l[k * w + b]
                };
                l[i * w + k + b - i] = value;
            }
        }
        Some(LowerBand { n, b, data: l })
    }
}

impl LowerBand {
    /// The order `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The half-bandwidth `b`: `L[i][k] = 0` unless `k <= i <= k + b`.
    pub fn bandwidth(&self) -> usize {
        self.b
    }

    /// Entry `(i, k)` (zero outside the band).
    pub fn get(&self, i: usize, k: usize) -> f64 {
        if k > i || i - k > self.b {
            0.0
        } else {
            self.data[i * (self.b + 1) + k + self.b - i]
        }
    }

    /// The rows `r0..r1` outside which columns `start..start + width` are zero, and that
    /// block as a dense `(r1 - r0) x width` matrix.
    pub fn column_block(&self, start: usize, width: usize) -> (usize, Mat<f64>) {
        let r0 = start;
        let r1 = (start + width + self.b).min(self.n);
        (
            r0,
            Mat::from_fn(r1 - r0, width, |r, c| self.get(r0 + r, start + c)),
        )
    }

    /// The full `n x n` matrix.
    pub fn to_dense(&self) -> Mat<f64> {
        Mat::from_fn(self.n, self.n, |i, k| self.get(i, k))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Side;

    fn random(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
    }

    /// `A A^T + n I` restricted to a band, made diagonally dominant so it stays definite.
    fn band(n: usize, b: usize, seed: &mut u64) -> SymmetricBand {
        let mut m = SymmetricBand::zeros(n, b);
        for i in 0..n {
            for k in i.saturating_sub(b)..i {
                m.add_lower(i, k, random(seed));
            }
            m.add_lower(i, i, 2.0 * b as f64 + 1.0 + random(seed).abs());
        }
        m
    }

    #[test]
    fn band_factor_equals_faer_dense_cholesky() {
        let mut seed = 11;
        for (n, b) in [
            (1, 0),
            (5, 0),
            (7, 2),
            (40, 6),
            (40, 39),
            (63, 17),
            (10, 50),
        ] {
            let m = band(n, b, &mut seed);
            let l = m.cholesky().expect("definite");
            let dense = m.to_dense().llt(Side::Lower).expect("definite");
            let reference = dense.L().to_owned();
            let ours = l.to_dense();
            for i in 0..n {
                for k in 0..n {
                    assert!(
                        (ours[(i, k)] - reference[(i, k)]).abs() <= 1e-13,
                        "n {n} b {b} ({i}, {k}): {} vs {}",
                        ours[(i, k)],
                        reference[(i, k)]
                    );
                }
            }
        }
    }

    #[test]
    fn factor_reproduces_the_matrix_and_keeps_the_band() {
        let mut seed = 5;
        let m = band(50, 7, &mut seed);
        let l = m.cholesky().unwrap().to_dense();
        let d = m.to_dense();
        for i in 0..50 {
            for k in 0..50 {
                let llt: f64 = (0..50).map(|t| l[(i, t)] * l[(k, t)]).sum();
                assert!((llt - d[(i, k)]).abs() <= 1e-12, "({i}, {k})");
                if k > i || i - k > 7 {
                    assert_eq!(l[(i, k)], 0.0);
                }
            }
        }
    }

    #[test]
    fn indefinite_and_semidefinite_matrices_have_no_factor() {
        let mut m = SymmetricBand::zeros(3, 1);
        m.add_lower(0, 0, 1.0);
        m.add_lower(1, 0, 2.0);
        m.add_lower(1, 1, 1.0);
        m.add_lower(2, 2, 1.0);
        assert!(m.cholesky().is_none());
        let mut s = SymmetricBand::zeros(2, 1);
        s.add_lower(0, 0, 1.0);
        s.add_lower(1, 0, 1.0);
        s.add_lower(1, 1, 1.0);
        assert!(s.cholesky().is_none());
    }

    #[test]
    fn column_blocks_cover_the_nonzeros() {
        let mut seed = 9;
        let l = band(30, 4, &mut seed).cholesky().unwrap();
        let dense = l.to_dense();
        for (start, width) in [(0, 8), (8, 8), (24, 6), (29, 1)] {
            let (r0, block) = l.column_block(start, width);
            for i in 0..30 {
                for c in 0..width {
                    let inside = i >= r0 && i < r0 + block.nrows();
                    let v = if inside { block[(i - r0, c)] } else { 0.0 };
                    assert_eq!(v, dense[(i, start + c)], "({i}, {})", start + c);
                }
            }
        }
    }
}
