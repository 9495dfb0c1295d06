//! Helpers of the fit tests: a seeded generator, B-splines to sample, the collocation
//! matrix by the geometry kernel's basis, and tolerances.

#![allow(dead_code)] // Each test file uses a part.

use splinessm_geometry::{BSplineCurve, KnotVector};

/// A small seeded generator (SplitMix64), so that every run replays.
pub struct Rng(u64);

impl Rng {
    /// A generator from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// A uniform number in `[0, 1)`.
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A uniform number in `[a, b)`.
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }

    /// A random point in `[-1, 1)^dim`.
    pub fn point(&mut self, dim: usize) -> Vec<f64> {
        (0..dim).map(|_| self.range(-1.0, 1.0)).collect()
    }

    /// `n` sorted parameters in `(0, 1)` with 0 and 1 added at the ends.
    pub fn parameters(&mut self, n: usize) -> Vec<f64> {
        let mut t: Vec<f64> = (0..n - 2).map(|_| self.range(0.001, 0.999)).collect();
        t.sort_by(f64::total_cmp);
        t.insert(0, 0.0);
        t.push(1.0);
        t
    }

    /// A clamped knot vector on `[0, 1]` with `n_control` basis functions of degree `p` and
    /// random simple interior knots.
    pub fn knots(&mut self, p: usize, n_control: usize) -> KnotVector {
        let mut interior: Vec<f64> = (0..n_control - p - 1)
            .map(|_| self.range(0.05, 0.95))
            .collect();
        interior.sort_by(f64::total_cmp);
        let mut k = vec![0.0; p + 1];
        k.extend(interior);
        k.extend(vec![1.0; p + 1]);
        KnotVector::try_new(p, k).unwrap()
    }

    /// A random curve on `knots`.
    pub fn curve(&mut self, knots: KnotVector, dim: usize) -> BSplineCurve {
        let control: Vec<Vec<f64>> = (0..knots.n_basis()).map(|_| self.point(dim)).collect();
        BSplineCurve::try_new(knots, &control).unwrap()
    }
}

/// `A[j][i] = N_i(t_j)` as rows of plain numbers, from the kernel's basis.
pub fn collocation(knots: &KnotVector, t: &[f64]) -> Vec<Vec<f64>> {
    let p = knots.degree();
    t.iter()
        .map(|&t| {
            let mut row = vec![0.0; knots.n_basis()];
            let (span, basis) = knots.basis(t);
            for (k, b) in basis.into_iter().enumerate() {
                row[span - p + k] = b;
            }
            row
        })
        .collect()
}

/// The largest absolute difference of two point lists.
pub fn max_diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs()))
        .fold(0.0, f64::max)
}
