//! The error-controlled Gauss rule of a curve population: pieces of the union of knot
//! spans, bisected until the covariance they integrate is known to a relative tolerance.
//!
//! Formulation II weights the integrand by `|J|` of the mean shape (eq. 12-13), which is
//! not a polynomial: where the mean nearly stops (`|J|` close to zero) no fixed count of
//! Gauss points per span is accurate, and formulation I under a count above the 64 points
//! of one rule is not exact either ([`crate::rule::gauss_pieces`]). This rule measures its
//! own error on the population it integrates and refines where the error is.
//!
//! # The rule
//!
//! Every span of the union of breakpoints (the shapes' knots, mapped back through
//! `R_i^{-1}` under reparameterizations, eq. 45) is one polynomial piece of degree `q = p d`
//! of every `S_i(R_i(u))`. On each span the centred shapes are interpolated at `q + 1`
//! Chebyshev points (exactly: they are polynomials of degree `q`) and written in the
//! Chebyshev basis `T_a` of the span, `Xc_i(u) = sum_a c_ia T_a(t)`, so that the span's
//! share of the unnormalized covariance (eq. 10 and 12, before the `1 / (nS - 1)` and the
//! normalizer) is
//!
//! `C_s = sum_ab M_s[a][b] c_a c_b^T`, `M_s[a][b] = int_s T_a T_b omega du`,
//!
//! with `omega = 1` (formulation I) or `|J|` of the mean (formulation II). A piece of a
//! span (first the span itself) is integrated with `n` and with `2n` Gauss-Legendre points
//! (`n = min(q + 3, 32)`); the difference `dM` of the two gives the error of the `n`-point
//! value of the piece's covariance exactly in the Frobenius norm,
//! `|dC|_F^2 = tr(dM~ G dM~ G)` with `G = c^T c` (`dM~ = dM (x) I_dim`), without forming
//! any `nS x nS` matrix. A piece is accepted when
//!
//! `|dC|_F / |C|_F + |dW| / W <= tolerance * (its length / the domain's)`
//!
//! for both weightings (`W = int |J|`, the normalizer of formulation II; `|C|_F` from the
//! spans with `2n` points), and bisected otherwise, to at most [`MAX_DEPTH`] levels and
//! [`MAX_PIECES`] pieces. The rule returned has the `2n` points on every accepted piece.
//!
//! # The estimate
//!
//! [`QuadratureEstimate::relative_error`] is the sum over the accepted pieces of the
//! left-hand side above: a bound (by the triangle inequality, to first order in the
//! normalizer) of the relative Frobenius error of the covariance by the `n`-point rule on
//! the same pieces. The covariance itself is computed with the `2n` points, whose error is
//! smaller still, so the estimate is conservative. When the tolerance cannot be met
//! (rounding, at tolerances near `1e-15`; or the limits of depth and pieces), the rule is
//! returned with the estimate it reached and [`QuadratureEstimate::met`] is false.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};
use rayon::prelude::*;
use splinessm_geometry::quadrature::{gauss_legendre_shared, QuadratureError, Rule};

use crate::error::CovarianceError;

/// The default relative tolerance of the error-controlled rule on the covariance.
pub const DEFAULT_TOLERANCE: f64 = 1e-10;

/// The deepest bisection of one span: pieces of `2^-40` of it.
pub const MAX_DEPTH: u32 = 40;

/// The most pieces of one rule.
pub const MAX_PIECES: usize = 1 << 16;

/// Above this many floating-point operations the norm `|C|_F` of the denominator is
/// bounded from below by `tr C / sqrt(rank)` instead of computed.
const NORM_FLOPS: f64 = 4e9;

/// What an error-controlled rule achieved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadratureEstimate {
    /// The estimated relative error of the covariance in the Frobenius norm (a
    /// conservative bound, see [`crate::adaptive`]).
    pub relative_error: f64,
    /// The tolerance that was asked for.
    pub tolerance: f64,
    /// Pieces of the rule.
    pub pieces: usize,
    /// Gauss-Legendre points on each piece.
    pub points_per_piece: usize,
}

impl QuadratureEstimate {
    /// Whether the estimate is within the tolerance.
    pub fn met(&self) -> bool {
        self.relative_error <= self.tolerance
    }

    /// The warning to show when the tolerance was not met, `None` when it was.
    pub fn warning(&self) -> Option<String> {
        (!self.met()).then(|| {
            format!(
                "the quadrature tolerance {:.3e} was not met: the estimated relative error of \
                 the covariance is {:.3e} ({} pieces of {} points); the result is the best \
                 this rule reaches (rounding limits tolerances near 1e-15)",
                self.tolerance, self.relative_error, self.pieces, self.points_per_piece
            )
        })
    }
}

/// Refuses a tolerance that is not a number in `(0, 1)`.
///
/// # Errors
/// [`QuadratureError::Tolerance`] for such a tolerance.
pub fn check_tolerance(tolerance: f64) -> Result<(), QuadratureError> {
    if tolerance.is_finite() && tolerance > 0.0 && tolerance < 1.0 {
        Ok(())
    } else {
        Err(QuadratureError::Tolerance(format!("{tolerance:.6e}")))
    }
}

/// Gauss points `n` of the lower rule for pieces of polynomial degree `q`: the higher rule
/// has `2n <= 64` points.
pub fn lower_points(degree: usize) -> usize {
    (degree + 3).min(32)
}

/// `T_a(t)` and `T_a'(t)`, `a = 0..m`, of the Chebyshev polynomials of the first kind.
fn chebyshev(t: f64, value: &mut [f64], slope: &mut [f64]) {
    let m = value.len();
    // T_{a+1} = 2t T_a - T_{a-1}; T_a' = a U_{a-1}, U_a = 2t U_{a-1} - U_{a-2} from
    // U_{-2} = -1, U_{-1} = 0.
    let (mut t0, mut t1) = (1.0, t);
    let (mut u2, mut u1) = (-1.0, 0.0);
    for a in 0..m {
        value[a] = t0;
        slope[a] = a as f64 * u1;
        (t0, t1) = (t1, 2.0 * t * t1 - t0);
        (u2, u1) = (u1, 2.0 * t * u1 - u2);
    }
}

/// One span's data: its ends, the Chebyshev coefficients of the mean (`m dim`, index
/// `a dim + c`) and the Gram `G = c^T c` of the centred shapes' coefficients (`k x k`,
/// `k = m dim`).
struct Span {
    a: f64,
    b: f64,
    mean: Vec<f64>,
    gram: Vec<f64>,
}

/// The integrals of a piece: `M` for both weightings and `W = int |J|`.
struct Moments {
    plain: Vec<f64>,
    jacobian: Vec<f64>,
    w: f64,
}

/// A piece `[alpha, beta]` of span `s` in the span's reference coordinate `t in [-1, 1]`.
#[derive(Clone, Copy)]
struct Piece {
    s: usize,
    alpha: f64,
    beta: f64,
    depth: u32,
}

/// What the two rules say about a piece.
struct Verdict {
    /// `|dC|_F` for formulation I and II, `|dW|` (II).
    plain: f64,
    jacobian: f64,
    w: f64,
    /// The higher rule's moments (for the denominators).
    high: Moments,
}

struct Context<'a> {
    spans: &'a [Span],
    m: usize,
    dim: usize,
    n: usize,
}

impl Context<'_> {
    /// The moments of a piece by the `r`-point Gauss rule, with its nodes and weights in
    /// `u` appended to `rule` when given.
    fn moments(&self, p: Piece, r: usize, mut rule: Option<&mut Rule>) -> Moments {
        let (m, dim) = (self.m, self.dim);
        let span = &self.spans[p.s];
        let gl = gauss_legendre_shared(r).expect("2n <= 64 points");
        let half_t = (p.beta - p.alpha) / 2.0;
        let half_u = (span.b - span.a) / 2.0;
        let mut out = Moments {
            plain: vec![0.0; m * m],
            jacobian: vec![0.0; m * m],
            w: 0.0,
        };
        let (mut v, mut d) = (vec![0.0; m], vec![0.0; m]);
        for (&x, &wx) in gl.nodes.iter().zip(&gl.weights) {
            let t = p.alpha + (x + 1.0) * half_t;
            let w = wx * half_t * half_u;
            chebyshev(t, &mut v, &mut d);
            let mut tt = 0.0;
            for c in 0..dim {
                let tc: f64 = (0..m).map(|a| d[a] * span.mean[a * dim + c]).sum::<f64>() / half_u;
                tt += tc * tc;
            }
            let j = tt.sqrt();
            for a in 0..m {
                for b in 0..=a {
                    let x = w * v[a] * v[b];
                    out.plain[a * m + b] += x;
                    out.jacobian[a * m + b] += x * j;
                }
            }
            out.w += w * j;
            if let Some(rule) = rule.as_deref_mut() {
                rule.nodes.push(span.a + (t + 1.0) * half_u);
                rule.weights.push(w);
            }
        }
        for a in 0..m {
            for b in 0..a {
                out.plain[b * m + a] = out.plain[a * m + b];
                out.jacobian[b * m + a] = out.jacobian[a * m + b];
            }
        }
        out
    }

    fn frobenius(&self, dm: &[f64], gram: &[f64]) -> f64 {
        frobenius_of(self.m, self.dim, dm, gram)
    }

    fn judge(&self, p: Piece) -> Verdict {
        let low = self.moments(p, self.n, None);
        let high = self.moments(p, 2 * self.n, None);
        let diff = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(a, b)| a - b).collect::<Vec<_>>();
        let gram = &self.spans[p.s].gram;
        Verdict {
            plain: self.frobenius(&diff(&low.plain, &high.plain), gram),
            jacobian: self.frobenius(&diff(&low.jacobian, &high.jacobian), gram),
            w: (low.w - high.w).abs(),
            high,
        }
    }
}

/// `sqrt(tr(dM~ G dM~ G))`, the Frobenius norm of `c dM~ c^T` for coefficients `c` of
/// `m` functions in `dim` coordinates with Gram `G = c^T c` (`k x k`, index `a dim + c`,
/// `k = m dim`) and the difference `dM` of two rules' moments (`m x m`), `dM~ = dM (x) I_dim`.
pub(crate) fn frobenius_of(m: usize, dim: usize, dm: &[f64], gram: &[f64]) -> f64 {
    let k = m * dim;
    // H[(a, c), q] = sum_b dM[a][b] G[(b, c), q].
    let mut h = vec![0.0; k * k];
    for a in 0..m {
        for b in 0..m {
            let x = dm[a * m + b];
            if x == 0.0 {
                continue;
            }
            for c in 0..dim {
                let (row, src) = ((a * dim + c) * k, (b * dim + c) * k);
                for q in 0..k {
                    h[row + q] += x * gram[src + q];
                }
            }
        }
    }
    let mut tr = 0.0;
    for p in 0..k {
        for q in 0..k {
            tr += h[p * k + q] * h[q * k + p];
        }
    }
    tr.max(0.0).sqrt()
}

/// `|C|_F` of `C = sum_s c_s M~_s c_s^T` for both weightings from the coefficient matrix
/// `y` (`nS x S k`) and the spans' moments: by the `nS x nS` matrix or the `S k x S k`
/// Gram, whichever is cheaper, or bounded below by `tr C / sqrt(rank)` when both are
/// too costly.
fn norms(y: &Mat<f64>, moments: &[&Moments], ctx: &Context<'_>) -> (f64, f64) {
    let (m, dim) = (ctx.m, ctx.dim);
    let k = m * dim;
    let (ns, cols) = (y.nrows(), y.ncols());
    // Span s's moments of the plain (0) or the Jacobian (1) weighting.
    let moment = |s: usize, which: usize| {
        if which == 0 {
            &moments[s].plain
        } else {
            &moments[s].jacobian
        }
    };
    // Z = Y B, B = blockdiag(M~_s).
    let z = |which: usize| {
        Mat::from_fn(ns, cols, |i, col| {
            let (s, r) = (col / k, col % k);
            let (a, c) = (r / dim, r % dim);
            let mm = moment(s, which);
            (0..m)
                .map(|b| mm[a * m + b] * y[(i, s * k + b * dim + c)])
                .sum()
        })
    };
    let (ns_f, cols_f) = (ns as f64, cols as f64);
    let by_shapes = ns_f * ns_f * cols_f;
    let by_coefficients = ns_f * cols_f * cols_f;
    if by_shapes.min(by_coefficients) > NORM_FLOPS {
        // tr C = sum_i (Z Y^T)_ii.
        let rank = ns_f.min(cols_f).max(1.0).sqrt();
        let tr = |zm: &Mat<f64>| -> f64 {
            (0..ns)
                .map(|i| (0..cols).map(|c| zm[(i, c)] * y[(i, c)]).sum::<f64>())
                .sum::<f64>()
                / rank
        };
        return (tr(&z(0)), tr(&z(1)));
    }
    if by_shapes <= by_coefficients {
        let norm = |zm: Mat<f64>| -> f64 {
            let mut c = Mat::<f64>::zeros(ns, ns);
            matmul(
                c.as_mut(),
                Accum::Replace,
                zm.as_ref(),
                y.transpose(),
                1.0,
                Par::rayon(0),
            );
            c.norm_l2()
        };
        return (norm(z(0)), norm(z(1)));
    }
    // |Y B Y^T|_F^2 = tr(B K B K) with the Gram K = Y^T Y of the coefficients, one product
    // for both weightings; P = B K is block by block (B is block diagonal): tr(P P).
    let mut gram = Mat::<f64>::zeros(cols, cols);
    matmul(
        gram.as_mut(),
        Accum::Replace,
        y.transpose(),
        y.as_ref(),
        1.0,
        Par::rayon(0),
    );
    let norm = |which: usize| -> f64 {
        let p = Mat::from_fn(cols, cols, |row, q| -> f64 {
            let (s, r) = (row / k, row % k);
            let (a, c) = (r / dim, r % dim);
            let mm = moment(s, which);
            (0..m)
                .map(|b| mm[a * m + b] * gram[(s * k + b * dim + c, q)])
                .sum()
        });
        let mut tr = 0.0;
        for i in 0..cols {
            for j in 0..cols {
                tr += p[(i, j)] * p[(j, i)];
            }
        }
        tr.max(0.0).sqrt()
    };
    (norm(0), norm(1))
}

/// The error-controlled rule on the spans between `breaks` for a population whose shapes
/// are polynomials of degree `degree` on every span (see [`crate::adaptive`]).
/// `samples(nodes)` gives each shape's points at `nodes` (`dim` numbers per node).
///
/// # Errors
/// [`CovarianceError::Quadrature`] for a tolerance [`check_tolerance`] refuses; the errors
/// of `samples`.
pub fn adaptive_rule(
    breaks: &[f64],
    degree: usize,
    dim: usize,
    tolerance: f64,
    samples: impl FnOnce(&[f64]) -> Result<Vec<Vec<f64>>, CovarianceError>,
) -> Result<(Rule, QuadratureEstimate), CovarianceError> {
    check_tolerance(tolerance)?;
    let m = degree + 1;
    let k = m * dim;
    let n = lower_points(degree);
    let ends: Vec<(f64, f64)> = breaks
        .windows(2)
        .filter(|w| w[1] > w[0])
        .map(|w| (w[0], w[1]))
        .collect();
    let length: f64 = ends.iter().map(|(a, b)| b - a).sum();
    // Chebyshev points t_j = cos((2j + 1) pi / 2m) and the transform to coefficients:
    // c_a = (2 - [a = 0]) / m sum_j f(t_j) T_a(t_j).
    let theta = |j: usize| (2 * j + 1) as f64 * std::f64::consts::PI / (2 * m) as f64;
    let cheb_t: Vec<f64> = (0..m).map(|j| theta(j).cos()).collect();
    let transform: Vec<f64> = (0..m)
        .flat_map(|a| {
            (0..m).map(move |j| {
                let scale = if a == 0 { 1.0 } else { 2.0 } / m as f64;
                scale * (a as f64 * theta(j)).cos()
            })
        })
        .collect();
    let nodes: Vec<f64> = ends
        .iter()
        .flat_map(|&(a, b)| cheb_t.iter().map(move |&t| a + (t + 1.0) * (b - a) / 2.0))
        .collect();
    let values = samples(&nodes)?;
    let ns = values.len();
    let width = ends.len() * k;
    // Coefficients of every shape on every span, then centred: y is nS x (S k).
    let coefficients: Vec<Vec<f64>> = values
        .par_iter()
        .map(|v| {
            let mut out = vec![0.0; width];
            for s in 0..ends.len() {
                for a in 0..m {
                    for c in 0..dim {
                        out[s * k + a * dim + c] = (0..m)
                            .map(|j| transform[a * m + j] * v[s * k + j * dim + c])
                            .sum();
                    }
                }
            }
            out
        })
        .collect();
    let mean: Vec<f64> = (0..width)
        .map(|q| coefficients.iter().map(|c| c[q]).sum::<f64>() / ns.max(1) as f64)
        .collect();
    let y = Mat::from_fn(ns, width, |i, q| coefficients[i][q] - mean[q]);
    let spans: Vec<Span> = ends
        .par_iter()
        .enumerate()
        .map(|(s, &(a, b))| {
            let block = y.as_ref().subcols(s * k, k);
            let mut g = Mat::<f64>::zeros(k, k);
            matmul(
                g.as_mut(),
                Accum::Replace,
                block.transpose(),
                block,
                1.0,
                Par::Seq,
            );
            Span {
                a,
                b,
                mean: mean[s * k..(s + 1) * k].to_vec(),
                gram: (0..k * k).map(|q| g[(q / k, q % k)]).collect(),
            }
        })
        .collect();
    let ctx = Context {
        spans: &spans,
        m,
        dim,
        n,
    };
    let mut pending: Vec<Piece> = (0..spans.len())
        .map(|s| Piece {
            s,
            alpha: -1.0,
            beta: 1.0,
            depth: 0,
        })
        .collect();
    let first: Vec<Verdict> = pending.par_iter().map(|&p| ctx.judge(p)).collect();
    let highs: Vec<&Moments> = first.iter().map(|v| &v.high).collect();
    let (norm_i, norm_ii) = norms(&y, &highs, &ctx);
    let total_w: f64 = first.iter().map(|v| v.high.w).sum();
    // The relative errors of a piece for both weightings (0 where nothing is integrated).
    let ratio = |x: f64, d: f64| if d > 0.0 { x / d } else { 0.0 };
    let error_of = |v: &Verdict| -> (f64, f64) {
        (
            ratio(v.plain, norm_i),
            ratio(v.jacobian, norm_ii) + ratio(v.w, total_w),
        )
    };
    let mut accepted: Vec<Piece> = Vec::new();
    let (mut sum_i, mut sum_ii) = (0.0, 0.0);
    let mut verdicts = first;
    loop {
        let mut next = Vec::new();
        let room = MAX_PIECES.saturating_sub(accepted.len() + 2 * pending.len());
        for (p, v) in pending.iter().zip(&verdicts) {
            let (e_i, e_ii) = error_of(v);
            let span = &spans[p.s];
            let share = (p.beta - p.alpha) / 2.0 * (span.b - span.a) / length;
            let fine = e_i.max(e_ii) <= tolerance * share;
            if fine || p.depth >= MAX_DEPTH || room == 0 {
                accepted.push(*p);
                sum_i += e_i;
                sum_ii += e_ii;
            } else {
                let mid = (p.alpha + p.beta) / 2.0;
                let depth = p.depth + 1;
                next.push(Piece {
                    beta: mid,
                    depth,
                    ..*p
                });
                next.push(Piece {
                    alpha: mid,
                    depth,
                    ..*p
                });
            }
        }
        if next.is_empty() {
            break;
        }
        verdicts = next.par_iter().map(|&p| ctx.judge(p)).collect();
        pending = next;
    }
    accepted.sort_by(|x, y| (x.s, x.alpha).partial_cmp(&(y.s, y.alpha)).expect("finite"));
    let mut rule = Rule {
        nodes: Vec::with_capacity(accepted.len() * 2 * n),
        weights: Vec::with_capacity(accepted.len() * 2 * n),
    };
    for &p in &accepted {
        ctx.moments(p, 2 * n, Some(&mut rule));
    }
    let estimate = QuadratureEstimate {
        relative_error: sum_i.max(sum_ii),
        tolerance,
        pieces: accepted.len(),
        points_per_piece: 2 * n,
    };
    Ok((rule, estimate))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chebyshev_polynomials_and_slopes() {
        let (mut v, mut d) = (vec![0.0; 5], vec![0.0; 5]);
        let t = 0.3f64;
        chebyshev(t, &mut v, &mut d);
        let exact = [
            1.0,
            t,
            2.0 * t * t - 1.0,
            4.0 * t.powi(3) - 3.0 * t,
            8.0 * t.powi(4) - 8.0 * t * t + 1.0,
        ];
        let slope = [
            0.0,
            1.0,
            4.0 * t,
            12.0 * t * t - 3.0,
            32.0 * t.powi(3) - 16.0 * t,
        ];
        for a in 0..5 {
            assert!((v[a] - exact[a]).abs() < 1e-15, "T_{a}");
            assert!((d[a] - slope[a]).abs() < 1e-14, "T_{a}'");
        }
    }

    #[test]
    fn tolerances_outside_zero_one_are_refused() {
        for t in [0.0, -1e-10, 1.0, f64::NAN, f64::INFINITY] {
            assert!(check_tolerance(t).is_err(), "{t}");
        }
        assert!(check_tolerance(1e-10).is_ok());
    }
}
