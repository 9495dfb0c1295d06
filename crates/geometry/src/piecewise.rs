//! A B-spline curve as polynomial pieces in the power basis, for fast evaluation of points
//! and first and second derivatives at many arbitrary parameters without allocation (the
//! optimizer evaluates every shape at its own `R_i(u_g)` in every iteration).
//!
//! Each Bezier piece `sum_j B^p_j(t) P_j` on `[a, b]`, `t = (u - a) / (b - a)`, is rewritten
//! as `sum_k c_k t^k` with `c_k = sum_{j <= k} (-1)^(k-j) C(p, k) C(k, j) P_j`, evaluated by
//! Horner's rule.

use crate::BSplineCurve;

/// A curve as power-basis pieces.
#[derive(Debug, Clone)]
pub struct Piecewise {
    dim: usize,
    degree: usize,
    breaks: Vec<f64>,
    /// Per piece, `(p + 1) * dim` coefficients, `c_k` at `k * dim`.
    coefficients: Vec<Vec<f64>>,
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

impl Piecewise {
    /// The pieces of `curve`.
    ///
    /// ```
    /// use splinessm_geometry::{BSplineCurve, KnotVector, Piecewise};
    /// let knots = KnotVector::try_new(3, vec![0.0, 0.0, 0.0, 0.0, 0.3, 0.7, 1.0, 1.0, 1.0, 1.0]).unwrap();
    /// let pts: Vec<Vec<f64>> = (0..6).map(|i| vec![i as f64, ((i * 5) % 4) as f64]).collect();
    /// let curve = BSplineCurve::try_new(knots, &pts).unwrap();
    /// let pieces = Piecewise::new(&curve);
    /// let mut out = [0.0; 6];
    /// for u in [0.0, 0.1, 0.3, 0.55, 0.99, 1.0] {
    ///     pieces.eval2(u, &mut out);
    ///     let d = curve.derivatives(u, 2);
    ///     for (k, row) in d.iter().enumerate() {
    ///         for c in 0..2 {
    ///             assert!((out[k * 2 + c] - row[c]).abs() < 1e-10 * (1.0 + row[c].abs()));
    ///         }
    ///     }
    /// }
    /// ```
    pub fn new(curve: &BSplineCurve) -> Self {
        let dim = curve.dim();
        let p = curve.degree();
        let pieces = curve.bezier_pieces();
        let mut breaks = vec![pieces[0].start];
        let mut coefficients = Vec::with_capacity(pieces.len());
        for piece in &pieces {
            breaks.push(piece.end);
            let mut c = vec![0.0; (p + 1) * dim];
            for k in 0..=p {
                for j in 0..=k {
                    let sign = if (k - j) % 2 == 0 { 1.0 } else { -1.0 };
                    let f = sign * binomial(p, k) * binomial(k, j);
                    for d in 0..dim {
                        c[k * dim + d] += f * piece.control[j * dim + d];
                    }
                }
            }
            coefficients.push(c);
        }
        Self {
            dim,
            degree: p,
            breaks,
            coefficients,
        }
    }

    /// `S(u)`, `S'(u)`, `S''(u)` written into `out` (`3 * dim` numbers).
    pub fn eval2(&self, u: f64, out: &mut [f64]) {
        self.eval2_coordinates(u, 0, self.dim, out);
    }

    /// Coordinates `first..first + count` of `S(u)`, `S'(u)`, `S''(u)`, written into `out`
    /// (`3 * count` numbers: the values, then the first, then the second derivatives).
    ///
    /// For the basis of a spline space written as one curve whose coordinates are the basis
    /// functions, the `d + 1` functions that do not vanish at `u` are a run of coordinates:
    /// this evaluates only those.
    pub fn eval2_coordinates(&self, u: f64, first: usize, count: usize, out: &mut [f64]) {
        debug_assert!(first + count <= self.dim, "coordinates past the dimension");
        let n = self.coefficients.len();
        let u = u.clamp(self.breaks[0], self.breaks[n]);
        let piece = (self.breaks[1..n].partition_point(|&b| b <= u)).min(n - 1);
        let (a, b) = (self.breaks[piece], self.breaks[piece + 1]);
        let h = b - a;
        let t = (u - a) / h;
        let c = &self.coefficients[piece];
        let dim = self.dim;
        let p = self.degree;
        for j in 0..count {
            let d = first + j;
            let (mut v, mut dv, mut ddv) = (0.0, 0.0, 0.0);
            for k in (0..=p).rev() {
                ddv = ddv * t + 2.0 * dv;
                dv = dv * t + v;
                v = v * t + c[k * dim + d];
            }
            out[j] = v;
            out[count + j] = dv / h;
            out[2 * count + j] = ddv / (h * h);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::KnotVector;

    #[test]
    fn matches_the_b_spline_and_its_derivatives() {
        let knots = KnotVector::try_new(
            3,
            vec![0.0, 0.0, 0.0, 0.0, 0.3, 0.3, 0.7, 1.0, 1.0, 1.0, 1.0],
        )
        .unwrap();
        let pts: Vec<Vec<f64>> = (0..7)
            .map(|i| vec![i as f64, ((i * 7) % 5) as f64, (i * i) as f64 * 0.1])
            .collect();
        let c = BSplineCurve::try_new(knots, &pts).unwrap();
        let pw = Piecewise::new(&c);
        let mut out = vec![0.0; 9];
        for k in 0..=100 {
            let u = k as f64 / 100.0;
            pw.eval2(u, &mut out);
            let d = c.derivatives(u, 2);
            for o in 0..3 {
                for x in 0..3 {
                    let want = d[o][x];
                    assert!(
                        (out[o * 3 + x] - want).abs() < 1e-10 * (1.0 + want.abs()),
                        "u {u} order {o}: {} vs {want}",
                        out[o * 3 + x]
                    );
                }
            }
        }
    }

    #[test]
    fn a_run_of_coordinates_equals_those_of_the_whole_evaluation() {
        let knots =
            KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 0.25, 0.5, 0.5, 1.0, 1.0, 1.0]).unwrap();
        let nb = knots.n_basis();
        let mut identity = vec![0.0; nb * nb];
        (0..nb).for_each(|k| identity[k * nb + k] = 1.0);
        let basis = Piecewise::new(&BSplineCurve::from_flat(knots.clone(), nb, identity).unwrap());
        let (mut all, mut run) = (vec![0.0; 3 * nb], vec![0.0; 9]);
        for k in 0..=50 {
            let u = k as f64 / 50.0;
            basis.eval2(u, &mut all);
            let first = knots.find_span(u) - 2;
            basis.eval2_coordinates(u, first, 3, &mut run);
            for o in 0..3 {
                for j in 0..nb {
                    let inside = j >= first && j < first + 3;
                    let want = if inside { run[o * 3 + j - first] } else { 0.0 };
                    assert!(
                        (all[o * nb + j] - want).abs() <= 1e-12,
                        "u {u} order {o} basis {j}"
                    );
                }
            }
        }
    }
}
