//! Bernstein algebra used by the paper.
//!
//! * Basis: `B^p_j(t) = C(p, j) t^j (1 - t)^(p - j)` on `[0, 1]`.
//! * Product (the identity before eq. 19, used in eq. 18):
//!   `B^p_i B^q_j = C(p, i) C(q, j) / C(p + q, i + j) B^(p+q)_(i+j)`, so the product of two
//!   Bernstein forms `a` (degree p) and `b` (degree q) has the degree `p + q` coefficients
//!   `c_k = sum_{i+j=k} C(p,i) C(q,j) / C(p+q,k) a_i b_j`.
//! * Integral (eq. 19): `int_0^1 sum_j B^p_j(t) c_j dt = (sum_j c_j) / (p + 1)`.
//! * Composition (eq. 40-41): a degree `p` Bezier `S(s)` composed with a degree `d`
//!   polynomial `s = r(t)` in Bernstein form is a degree `p d` Bezier in `t`.
//!
//! Coefficients of vector-valued forms are stored flat, `dim` numbers per coefficient.

use crate::net::binomial;

/// Value of the Bernstein polynomial `B^p_j(t)`.
pub fn basis(p: usize, j: usize, t: f64) -> f64 {
    if j > p {
        return 0.0;
    }
    binomial(p, j) * t.powi(j as i32) * (1.0 - t).powi((p - j) as i32)
}

/// Evaluates a Bernstein form with `dim`-vector coefficients at `t` by de Casteljau's
/// algorithm (numerically stable for `t` in `[0, 1]`).
pub fn de_casteljau(coeffs: &[f64], dim: usize, t: f64) -> Vec<f64> {
    let n = coeffs.len() / dim;
    let mut work = coeffs.to_vec();
    for level in 1..n {
        for j in 0..n - level {
            for c in 0..dim {
                work[j * dim + c] = (1.0 - t) * work[j * dim + c] + t * work[(j + 1) * dim + c];
            }
        }
    }
    work.truncate(dim);
    work
}

/// Coefficients of the product of two scalar Bernstein forms of degrees `a.len() - 1` and
/// `b.len() - 1` (eq. 18 with the identity before eq. 19).
///
/// ```
/// use splinessm_geometry::bernstein::{integral, product};
/// // (1 - t) * t = t (1 - t) = B^2_1(t) / 2.
/// let c = product(&[1.0, 0.0], &[0.0, 1.0]);
/// assert_eq!(c, vec![0.0, 0.5, 0.0]);
/// // Eq. 19: int_0^1 t (1 - t) dt = (0 + 1/2 + 0) / 3 = 1/6.
/// assert!((integral(&c) - 1.0 / 6.0).abs() < 1e-16);
/// ```
pub fn product(a: &[f64], b: &[f64]) -> Vec<f64> {
    let (p, q) = (a.len() - 1, b.len() - 1);
    let mut c = vec![0.0; p + q + 1];
    for (i, &ai) in a.iter().enumerate() {
        for (j, &bj) in b.iter().enumerate() {
            c[i + j] += binomial(p, i) * binomial(q, j) * ai * bj;
        }
    }
    for (k, ck) in c.iter_mut().enumerate() {
        *ck /= binomial(p + q, k);
    }
    c
}

/// Coefficients of the scalar product `a(t) . b(t)` of two vector Bernstein forms of one
/// dimension `dim` (eq. 18: the `Q^(i1,i2)_j` of the paper).
pub fn dot_product(a: &[f64], b: &[f64], dim: usize) -> Vec<f64> {
    let (p, q) = (a.len() / dim - 1, b.len() / dim - 1);
    let mut c = vec![0.0; p + q + 1];
    for i in 0..=p {
        for j in 0..=q {
            let dot: f64 = a[i * dim..(i + 1) * dim]
                .iter()
                .zip(&b[j * dim..(j + 1) * dim])
                .map(|(x, y)| x * y)
                .sum();
            c[i + j] += binomial(p, i) * binomial(q, j) * dot;
        }
    }
    for (k, ck) in c.iter_mut().enumerate() {
        *ck /= binomial(p + q, k);
    }
    c
}

/// The integral over `[0, 1]` of a scalar Bernstein form (eq. 19): the mean of its
/// coefficients.
pub fn integral(c: &[f64]) -> f64 {
    c.iter().sum::<f64>() / c.len() as f64
}

/// The Gram ("mass") matrix of the degree-`p` Bernstein basis on `[0, 1]`:
/// `M_ij = int_0^1 B^p_i B^p_j = C(p,i) C(p,j) / (C(2p, i+j) (2p + 1))` (eq. 18-20 combined),
/// row-major `(p + 1) x (p + 1)`.
///
/// ```
/// // Degree 1: int (1 - t)^2 = 1/3, int t (1 - t) = 1/6.
/// let m = splinessm_geometry::bernstein::mass_matrix(1);
/// let want = [1.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0, 1.0 / 3.0];
/// assert!(m.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-16));
/// ```
pub fn mass_matrix(p: usize) -> Vec<f64> {
    let mut m = vec![0.0; (p + 1) * (p + 1)];
    for i in 0..=p {
        for j in 0..=p {
            m[i * (p + 1) + j] =
                binomial(p, i) * binomial(p, j) / (binomial(2 * p, i + j) * (2 * p + 1) as f64);
        }
    }
    m
}

/// Degree elevation of a Bernstein form by `t`: the same polynomial with degree `p + t`.
pub fn elevate(coeffs: &[f64], dim: usize, t: usize) -> Vec<f64> {
    let p = coeffs.len() / dim - 1;
    let mut out = vec![0.0; (p + t + 1) * dim];
    for i in 0..=p + t {
        for j in i.saturating_sub(t)..=p.min(i) {
            let f = binomial(p, j) * binomial(t, i - j) / binomial(p + t, i);
            for c in 0..dim {
                out[i * dim + c] += f * coeffs[j * dim + c];
            }
        }
    }
    out
}

/// Composition `S(r(t))` (eq. 40-41): `bezier` has `p + 1` control points of dimension
/// `dim` in its local parameter `s` in `[0, 1]`; `r` is a scalar Bernstein form of degree
/// `d` in `t` whose values are local parameters of `bezier`. The result has `p d + 1`
/// control points of dimension `dim`.
///
/// `S(r) = sum_j C(p, j) r^j (1 - r)^(p - j) P_j`: the powers of `r` and `1 - r` are built
/// by repeated Bernstein products, so the composition is exact up to rounding.
///
/// ```
/// use splinessm_geometry::bernstein::{compose, de_casteljau};
/// // S(s) = (s, s^2) with control points (0, 0), (1/2, 0), (1, 1); r(t) = t / 2.
/// let bezier = [0.0, 0.0, 0.5, 0.0, 1.0, 1.0];
/// let r = [0.0, 0.5];
/// let composed = compose(&bezier, 2, &r);
/// // S(r(t)) = (t / 2, t^2 / 4): degree 2 * 1, control points (0, 0), (1/4, 0), (1/2, 1/4).
/// assert_eq!(composed, vec![0.0, 0.0, 0.25, 0.0, 0.5, 0.25]);
/// let t = 0.6;
/// let direct = de_casteljau(&bezier, 2, de_casteljau(&r, 1, t)[0]);
/// let via = de_casteljau(&composed, 2, t);
/// assert!((direct[0] - via[0]).abs() < 1e-15 && (direct[1] - via[1]).abs() < 1e-15);
/// ```
pub fn compose(bezier: &[f64], dim: usize, r: &[f64]) -> Vec<f64> {
    let p = bezier.len() / dim - 1;
    let d = r.len() - 1;
    let one_minus: Vec<f64> = r.iter().map(|x| 1.0 - x).collect();
    // powers[k] = r^k and co_powers[k] = (1 - r)^k, degree k d each.
    let mut powers = vec![vec![1.0]];
    let mut co_powers = vec![vec![1.0]];
    for k in 1..=p {
        powers.push(product(&powers[k - 1], r));
        co_powers.push(product(&co_powers[k - 1], &one_minus));
    }
    let mut out = vec![0.0; (p * d + 1) * dim];
    for j in 0..=p {
        let basis = product(&powers[j], &co_powers[p - j]);
        let w = binomial(p, j);
        for (k, &bk) in basis.iter().enumerate() {
            for c in 0..dim {
                out[k * dim + c] += w * bk * bezier[j * dim + c];
            }
        }
    }
    out
}

/// Coefficients of the product of two scalar tensor-product Bernstein forms: `a` of degree
/// `da = (p1, q1)` and `b` of degree `db = (p2, q2)`, both u-major (`a[i * (q1 + 1) + j]`).
/// The result has degree `(p1 + p2, q1 + q2)`, u-major.
pub fn product_2d(a: &[f64], da: (usize, usize), b: &[f64], db: (usize, usize)) -> Vec<f64> {
    let (p, q) = (da.0 + db.0, da.1 + db.1);
    let mut c = vec![0.0; (p + 1) * (q + 1)];
    for i1 in 0..=da.0 {
        for j1 in 0..=da.1 {
            let wa = binomial(da.0, i1) * binomial(da.1, j1) * a[i1 * (da.1 + 1) + j1];
            for i2 in 0..=db.0 {
                for j2 in 0..=db.1 {
                    let wb = binomial(db.0, i2) * binomial(db.1, j2) * b[i2 * (db.1 + 1) + j2];
                    c[(i1 + i2) * (q + 1) + j1 + j2] += wa * wb;
                }
            }
        }
    }
    for k in 0..=p {
        for l in 0..=q {
            c[k * (q + 1) + l] /= binomial(p, k) * binomial(q, l);
        }
    }
    c
}

/// Splits a scalar tensor-product Bernstein form of degree `(p, q)` (u-major) at the middle
/// of both parameters (de Casteljau), returning the four sub-patches
/// `[u low v low, u low v high, u high v low, u high v high]`.
pub fn split_2d(c: &[f64], (p, q): (usize, usize)) -> [Vec<f64>; 4] {
    // Split a strided sequence of n + 1 values at t = 1/2 into (left, right).
    fn split_line(values: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let n = values.len();
        let mut work = values.to_vec();
        let mut left = vec![0.0; n];
        let mut right = vec![0.0; n];
        left[0] = work[0];
        right[n - 1] = work[n - 1];
        for level in 1..n {
            for j in 0..n - level {
                work[j] = 0.5 * (work[j] + work[j + 1]);
            }
            left[level] = work[0];
            right[n - 1 - level] = work[n - 1 - level];
        }
        (left, right)
    }
    let (nu, nv) = (p + 1, q + 1);
    // Along u: columns j.
    let mut low = vec![0.0; nu * nv];
    let mut high = vec![0.0; nu * nv];
    for j in 0..nv {
        let col: Vec<f64> = (0..nu).map(|i| c[i * nv + j]).collect();
        let (l, r) = split_line(&col);
        for i in 0..nu {
            low[i * nv + j] = l[i];
            high[i * nv + j] = r[i];
        }
    }
    let along_v = |m: &[f64]| {
        let mut a = vec![0.0; nu * nv];
        let mut b = vec![0.0; nu * nv];
        for i in 0..nu {
            let (l, r) = split_line(&m[i * nv..(i + 1) * nv]);
            a[i * nv..(i + 1) * nv].copy_from_slice(&l);
            b[i * nv..(i + 1) * nv].copy_from_slice(&r);
        }
        (a, b)
    };
    let (ll, lh) = along_v(&low);
    let (hl, hh) = along_v(&high);
    [ll, lh, hl, hh]
}

/// Splits a Bernstein form (`dim`-vector coefficients) at local parameter `t` by de
/// Casteljau's algorithm: `(left, right)` are the same polynomial on `[0, t]` and `[t, 1]`,
/// each reparameterized to `[0, 1]`.
pub fn split(coeffs: &[f64], dim: usize, t: f64) -> (Vec<f64>, Vec<f64>) {
    let n = coeffs.len() / dim;
    let mut work = coeffs.to_vec();
    let mut left = vec![0.0; coeffs.len()];
    let mut right = vec![0.0; coeffs.len()];
    left[..dim].copy_from_slice(&work[..dim]);
    right[(n - 1) * dim..].copy_from_slice(&work[(n - 1) * dim..]);
    for level in 1..n {
        for j in 0..n - level {
            for c in 0..dim {
                work[j * dim + c] = (1.0 - t) * work[j * dim + c] + t * work[(j + 1) * dim + c];
            }
        }
        left[level * dim..(level + 1) * dim].copy_from_slice(&work[..dim]);
        let k = n - 1 - level;
        right[k * dim..(k + 1) * dim].copy_from_slice(&work[k * dim..(k + 1) * dim]);
    }
    (left, right)
}

/// The Bernstein coefficients of the same polynomial on the sub-interval `[s0, s1]` of
/// `[0, 1]` (local parameters, `s0 < s1`), reparameterized to `[0, 1]`.
pub fn restrict(coeffs: &[f64], dim: usize, s0: f64, s1: f64) -> Vec<f64> {
    let upto = if s1 < 1.0 {
        split(coeffs, dim, s1).0
    } else {
        coeffs.to_vec()
    };
    if s0 <= 0.0 {
        return upto;
    }
    split(&upto, dim, s0 / s1).1
}
