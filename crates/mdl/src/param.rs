//! Free variables of the optimization and the reparameterizations they define.
//!
//! Curves (eq. 31-32): `R(u) = sum_k N_{k,d}(u) b_k` with `b_0 = 0`, `b_n = 1` and
//! `b_k < b_{k+1}`. The increments are a softmax of free variables,
//! `b_{k+1} - b_k = exp(z_k) / sum_j exp(z_j)`, so every `z` in `R^n` is a valid, strictly
//! increasing reparameterization: the constrained problem becomes unconstrained. The
//! Jacobian is `db_k / dz_j = delta_j ([j < k] - b_k)`.
//!
//! Closed curves: `R(u) = u + sigma + sum_j c_j M_j(u)` on periodic knots. Written on the
//! lifted periodic basis, `R(u) = sum_k b_k M_k(u)` with `b_{k+m} = b_k + 1`, `R' > 0` holds
//! when the increments `b_{k+1} - b_k` are positive; they are a softmax of `m` free
//! variables (they sum to 1 over a period) and the shift `sigma` is one more free variable
//! ([`ClosedParam`]).
//!
//! Surfaces (eq. 33-34): the boundary coefficients stay at the identity's (the boundary of
//! the square is kept on itself, pointwise) and the interior coefficients `(bu, bv)` are the
//! free variables; validity (`det J > 0`) is certified for every iterate
//! (`SurfaceReparam::try_new`), and an invalid step has infinite cost, so the line search
//! steps back.

use splinessm_geometry::{
    ClosedReparam, CurveReparam, KnotVector, PeriodicError, PeriodicKnots, ReparamError,
    SurfaceReparam,
};

/// The smallest increment `b_{k+1} - b_k` a warm start is given (see
/// [`CurveParam::free_of`]): a few units in the last place of coefficients near 1.
pub const MIN_INCREMENT: f64 = 1e-15;

/// The softmax map `z -> b` for one curve reparameterization.
#[derive(Debug, Clone)]
pub struct CurveParam {
    knots: KnotVector,
}

impl CurveParam {
    /// A parameterization on the given reparameterization knots (degree `d`, `n + 1`
    /// coefficients, `n` free variables).
    pub fn new(knots: KnotVector) -> Self {
        Self { knots }
    }

    /// The knots.
    pub fn knots(&self) -> &KnotVector {
        &self.knots
    }

    /// Number of free variables `n` (one per increment).
    pub fn n_free(&self) -> usize {
        self.knots.n_basis() - 1
    }

    /// Coefficients `b` and increments `delta` of `z`.
    pub fn coefficients(&self, z: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let top = z.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let e: Vec<f64> = z.iter().map(|x| (x - top).exp()).collect();
        let total: f64 = e.iter().sum();
        let delta: Vec<f64> = e.iter().map(|x| x / total).collect();
        let mut b = Vec::with_capacity(z.len() + 1);
        b.push(0.0);
        let mut acc = 0.0;
        for d in &delta[..delta.len() - 1] {
            acc += d;
            b.push(acc);
        }
        b.push(1.0);
        (b, delta)
    }

    /// The reparameterization of `z`.
    ///
    /// # Errors
    /// [`ReparamError`] only when an increment underflows to 0 (z spread over ~700).
    pub fn reparam(&self, z: &[f64]) -> Result<CurveReparam, ReparamError> {
        CurveReparam::try_new(self.knots.clone(), self.coefficients(z).0)
    }

    /// Free variables of a given strictly increasing reparameterization on these knots:
    /// `z_k = log(max(b_{k+1} - b_k, MIN_INCREMENT))`. The floor keeps every increment
    /// above rounding of the cumulative sums that rebuild `b`: an optimized
    /// reparameterization may have increments of one unit in the last place, which the
    /// softmax's sums would merge (and `b` would no longer increase strictly). It moves a
    /// coefficient by at most `n MIN_INCREMENT`.
    pub fn free_of(&self, r: &CurveReparam) -> Vec<f64> {
        r.coefficients()
            .windows(2)
            .map(|w| (w[1] - w[0]).max(MIN_INCREMENT).ln())
            .collect()
    }

    /// Chain rule: the gradient in `z` of a function whose gradient in `b` is `grad_b`.
    pub fn pull_back(&self, z: &[f64], grad_b: &[f64]) -> Vec<f64> {
        let (b, delta) = self.coefficients(z);
        // dF/dz_j = delta_j (sum_{k > j} g_k - sum_k g_k b_k).
        let weighted: f64 = grad_b.iter().zip(&b).map(|(g, b)| g * b).sum();
        let mut tail = 0.0;
        let mut out = vec![0.0; z.len()];
        for j in (0..z.len()).rev() {
            tail += grad_b[j + 1];
            out[j] = delta[j] * (tail - weighted);
        }
        out
    }
}

/// The softmax increments `delta` of `z` (they sum to 1).
fn softmax(z: &[f64]) -> Vec<f64> {
    let top = z.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let e: Vec<f64> = z.iter().map(|x| (x - top).exp()).collect();
    let total: f64 = e.iter().sum();
    e.iter().map(|x| x / total).collect()
}

/// The free variables of a periodic reparameterization `R(u) = u + sigma + sum_j c_j M_j(u)`
/// of a closed curve: `m` softmax variables `z` of the increments of the lifted
/// coefficients and the shift, `x = [z_0, ..., z_{m-1}, sigma]`.
///
/// With `xi_k` the Greville abscissae of the periodic knots (`u = sum_k xi_k M_k(u)`,
/// `xi_{k+m} = xi_k + 1`) and `B_k = delta_0 + ... + delta_{k-1}`, the coefficients are
/// `c_k = xi_0 - xi_k + B_k` (so `c_0 = 0`): `R(u) = sum_k (xi_0 + sigma + B_k) M_k(u)`,
/// whose lifted coefficients increase by `delta_k > 0`, so every `x` is a valid,
/// strictly increasing reparameterization. The identity is `z = 0`, `sigma = 0` on uniform
/// knots.
#[derive(Debug, Clone)]
pub struct ClosedParam {
    knots: PeriodicKnots,
    /// `xi_0 - xi_k`, `k = 0..m`.
    offsets: Vec<f64>,
}

impl ClosedParam {
    /// A parameterization on the periodic knots `knots` (degree `d`, `m` coefficients).
    pub fn new(knots: PeriodicKnots) -> Self {
        let d = knots.degree();
        let m = knots.n_basis();
        let greville = |k: usize| {
            (1..=d)
                .map(|j| knots.extended((k + j) as isize))
                .sum::<f64>()
                / d as f64
        };
        let xi0 = greville(0);
        let offsets = (0..m).map(|k| xi0 - greville(k)).collect();
        Self { knots, offsets }
    }

    /// The knots.
    pub fn knots(&self) -> &PeriodicKnots {
        &self.knots
    }

    /// Number of free variables, `m + 1` (the increments' and the shift).
    pub fn n_free(&self) -> usize {
        self.knots.n_basis() + 1
    }

    /// The coefficients `c`, the increments `delta` and the shift of `x`.
    pub fn coefficients(&self, x: &[f64]) -> (Vec<f64>, Vec<f64>, f64) {
        let m = self.knots.n_basis();
        let delta = softmax(&x[..m]);
        let mut c = Vec::with_capacity(m);
        let mut acc = 0.0;
        for (offset, d) in self.offsets.iter().zip(&delta) {
            c.push(offset + acc);
            acc += d;
        }
        (c, delta, x[m])
    }

    /// The reparameterization of `x`.
    ///
    /// # Errors
    /// [`PeriodicError`] only when an increment underflows to 0 or the shift is not finite.
    pub fn reparam(&self, x: &[f64]) -> Result<ClosedReparam, PeriodicError> {
        let (c, _, shift) = self.coefficients(x);
        ClosedReparam::try_new(self.knots.clone(), c, shift)
    }

    /// The free variables of a reparameterization on these knots, or `None` when its lifted
    /// coefficients do not increase (a valid `R` whose `R' > 0` the softmax cannot
    /// represent). The constant part of `c` moves into the shift (`sum_j M_j = 1`).
    pub fn free_of(&self, r: &ClosedReparam) -> Option<Vec<f64>> {
        let m = self.knots.n_basis();
        let c = r.coefficients();
        // b_k - (xi_0 + sigma') with sigma' = sigma + c_0: c_k - c_0 - offsets_k.
        let lifted: Vec<f64> = (0..m).map(|k| c[k] - c[0] - self.offsets[k]).collect();
        let mut x = Vec::with_capacity(m + 1);
        for k in 0..m {
            let next = if k + 1 < m { lifted[k + 1] } else { 1.0 };
            let delta = next - lifted[k];
            if delta.is_nan() || delta <= 0.0 {
                return None;
            }
            x.push(delta.ln());
        }
        x.push(r.shift() + c[0]);
        Some(x)
    }

    /// Chain rule: the gradient in `x` of a function whose gradient in
    /// `[c_0, ..., c_{m-1}, sigma]` is `grad` (as [`splinessm_covariance::ClosedFamily`]'s
    /// pull-back gives it).
    pub fn pull_back(&self, x: &[f64], grad: &[f64]) -> Vec<f64> {
        let m = self.knots.n_basis();
        let delta = softmax(&x[..m]);
        // c_k = offsets_k + B_k, dB_k/dz_j = delta_j ([j < k] - B_k):
        // dF/dz_j = delta_j (sum_{k > j} g_k - sum_k g_k B_k).
        let mut b = 0.0;
        let mut weighted = 0.0;
        for k in 0..m {
            weighted += grad[k] * b;
            b += delta[k];
        }
        let mut out = vec![0.0; m + 1];
        let mut tail = 0.0;
        for j in (0..m).rev() {
            out[j] = delta[j] * (tail - weighted);
            tail += grad[j];
        }
        out[m] = grad[m];
        out
    }
}

/// Interior coefficients of a surface reparameterization as free variables.
#[derive(Debug, Clone)]
pub struct SurfaceParam {
    identity: SurfaceReparam,
}

impl SurfaceParam {
    /// A parameterization around the identity of degree `degree` with `n` coefficients per
    /// direction.
    ///
    /// # Errors
    /// [`ReparamError`] when a count does not exceed its degree.
    pub fn new(degree: (usize, usize), n: (usize, usize)) -> Result<Self, ReparamError> {
        Ok(Self {
            identity: SurfaceReparam::identity(degree, n)?,
        })
    }

    /// The identity reparameterization.
    pub fn identity(&self) -> &SurfaceReparam {
        &self.identity
    }

    /// Number of free variables: `2 (nu - 2) (nv - 2)`.
    pub fn n_free(&self) -> usize {
        let (nu, nv) = self.identity.n_coefficients();
        2 * nu.saturating_sub(2) * nv.saturating_sub(2)
    }

    /// Free variables of the identity.
    pub fn identity_free(&self) -> Vec<f64> {
        self.free_of(&self.identity)
    }

    /// Free variables of a reparameterization on these knots.
    pub fn free_of(&self, r: &SurfaceReparam) -> Vec<f64> {
        let (nu, nv) = self.identity.n_coefficients();
        let mut out = Vec::with_capacity(self.n_free());
        for i in 1..nu - 1 {
            for j in 1..nv - 1 {
                out.extend(r.coefficient(i, j));
            }
        }
        out
    }

    /// The coefficient grid of `x` (boundary from the identity).
    pub fn grid(&self, x: &[f64]) -> Vec<Vec<[f64; 2]>> {
        let mut c = self.identity.coefficients();
        let (nu, nv) = self.identity.n_coefficients();
        let mut k = 0;
        for row in c.iter_mut().take(nu - 1).skip(1) {
            for b in row.iter_mut().take(nv - 1).skip(1) {
                *b = [x[k], x[k + 1]];
                k += 2;
            }
        }
        c
    }

    /// The reparameterization of `x`, certified bijective.
    ///
    /// # Errors
    /// [`ReparamError::NotBijective`] when `det J > 0` cannot be certified.
    pub fn reparam(&self, x: &[f64]) -> Result<SurfaceReparam, ReparamError> {
        SurfaceReparam::try_new(
            self.identity.knots_u().clone(),
            self.identity.knots_v().clone(),
            &self.grid(x),
        )
    }

    /// Index of the free variable of coefficient `(i, j)`, component `c`, if it is free.
    pub fn free_index(&self, i: usize, j: usize, c: usize) -> Option<usize> {
        let (nu, nv) = self.identity.n_coefficients();
        (i > 0 && i < nu - 1 && j > 0 && j < nv - 1).then(|| 2 * ((i - 1) * (nv - 2) + (j - 1)) + c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn increments_below_rounding_still_give_a_valid_reparameterization() {
        // A last increment of half a unit in the last place at b = 1 is valid as given,
        // but the sums that rebuild b from the softmax may merge it.
        let knots = KnotVector::uniform(2, 16).unwrap();
        let p = CurveParam::new(knots.clone());
        for seed in 0..200u32 {
            let mut b: Vec<f64> = (0..15)
                .map(|k| {
                    let x = ((k as u32 * 7919 + seed * 104_729) % 1000) as f64 / 1000.0;
                    k as f64 + 0.9 * x
                })
                .collect();
            let top = b[14];
            b.iter_mut().for_each(|x| *x /= top + 1.0);
            b[0] = 0.0;
            b[14] = 1.0 - f64::EPSILON / 2.0;
            b.push(1.0);
            let r = CurveReparam::try_new(knots.clone(), b).unwrap();
            let back = p.reparam(&p.free_of(&r)).unwrap();
            for (a, b) in back.coefficients().iter().zip(r.coefficients()) {
                assert!((a - b).abs() < 1e-13, "seed {seed}: {a} against {b}");
            }
        }
    }

    #[test]
    fn softmax_pull_back_matches_finite_differences() {
        let p = CurveParam::new(KnotVector::uniform(2, 6).unwrap());
        let z = vec![0.3, -0.2, 0.5, 0.0, -1.0];
        let g = vec![0.7, -1.1, 0.4, 2.0, -0.3, 0.9];
        let f = |z: &[f64]| {
            p.coefficients(z)
                .0
                .iter()
                .zip(&g)
                .map(|(b, g)| b * g)
                .sum::<f64>()
        };
        let grad = p.pull_back(&z, &g);
        for j in 0..z.len() {
            let h = 1e-6;
            let (mut a, mut b) = (z.clone(), z.clone());
            a[j] += h;
            b[j] -= h;
            let fd = (f(&a) - f(&b)) / (2.0 * h);
            assert!((fd - grad[j]).abs() < 1e-8, "j = {j}: {fd} vs {}", grad[j]);
        }
        let (b, _) = p.coefficients(&z);
        assert!(b.windows(2).all(|w| w[0] < w[1]) && b[0] == 0.0 && b[5] == 1.0);
    }

    #[test]
    fn closed_pull_back_matches_finite_differences() {
        let knots = PeriodicKnots::try_new(2, vec![0.0, 0.1, 0.35, 0.5, 0.8, 1.0]).unwrap();
        let p = ClosedParam::new(knots);
        let x = vec![0.3, -0.2, 0.5, 0.0, -1.0, 0.37];
        let g = vec![0.7, -1.1, 0.4, 2.0, -0.3, 0.9];
        let f = |x: &[f64]| {
            let (c, _, s) = p.coefficients(x);
            c.iter().zip(&g).map(|(c, g)| c * g).sum::<f64>() + s * g[5]
        };
        let grad = p.pull_back(&x, &g);
        for j in 0..x.len() {
            let h = 1e-6;
            let (mut a, mut b) = (x.clone(), x.clone());
            a[j] += h;
            b[j] -= h;
            let fd = (f(&a) - f(&b)) / (2.0 * h);
            assert!((fd - grad[j]).abs() < 1e-8, "j = {j}: {fd} vs {}", grad[j]);
        }
    }

    #[test]
    fn closed_identity_and_round_trip() {
        let p = ClosedParam::new(PeriodicKnots::uniform(3, 8).unwrap());
        let (c, delta, s) = p.coefficients(&[0.0; 9]);
        assert!(c.iter().all(|c| c.abs() < 1e-15) && s == 0.0);
        assert!(delta.iter().all(|d| (d - 0.125).abs() < 1e-15));
        let x = vec![0.2, -0.4, 0.1, 0.6, -0.3, 0.0, 0.5, -0.1, 0.25];
        let r = p.reparam(&x).unwrap();
        let back = p.free_of(&r).unwrap();
        let r2 = p.reparam(&back).unwrap();
        for k in 0..=20 {
            let u = k as f64 / 20.0;
            assert!((r.eval(u) - r2.eval(u)).abs() < 1e-14);
            assert!(r.eval_with_derivative(u).1 > 0.0);
        }
        // A shift and constant coefficients are the same R.
        let moved = ClosedReparam::try_new(
            p.knots().clone(),
            r.coefficients().iter().map(|c| c + 0.1).collect(),
            r.shift() - 0.1,
        )
        .unwrap();
        let again = p.reparam(&p.free_of(&moved).unwrap()).unwrap();
        assert!((again.eval(0.3) - r.eval(0.3)).abs() < 1e-14);
    }
}
