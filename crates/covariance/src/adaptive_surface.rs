//! The error-controlled Gauss rule of a surface population: the tensor grid of the union of
//! both directions' breakpoints, refined line by line until the covariance it integrates
//! is known to a relative tolerance. The surface counterpart of [`crate::adaptive`].
//!
//! # The rule
//!
//! Without reparameterizations the shapes are written on one common basis (knot
//! insertion, [`splinessm_geometry::common_basis_surfaces`]), whose cells (a knot span in
//! `u` times a knot span in `v`) are the cells of the union of the shapes' breakpoints. On
//! a cell the centred surfaces are `Xc_i = sum_a y_ia N_a` over the `m = (p + 1)(q + 1)`
//! tensor B-spline functions that do not vanish there, so the cell's share of the
//! unnormalized covariance (eq. 10 and 12, before `1 / (nS - 1)` and the normalizer) is
//!
//! `C_c = y_c M~_c y_c^T`, `M_c[a][b] = int_c N_a N_b omega du dv`,
//!
//! with `omega = 1` (formulation I) or `|J| = |S_u x S_v|` of the mean surface
//! (formulation II). A sub-cell is integrated with the `n_u x n_v` and with the
//! `2 n_u x 2 n_v` tensor Gauss-Legendre rules (`n = min(p + 3, 32)` per direction, so
//! that `2 n` is the fixed count `2 (p + 1) + 4` of formulation II); the difference `dM` of
//! the two gives the error of the lower rule's value of the cell's covariance exactly in
//! the Frobenius norm, `|dC|_F^2 = tr(dM~ G dM~ G)` with the cell's coefficient Gram
//! `G = y_c^T y_c` (`k x k`, `k = m dim`): no `nS x nS` matrix per cell. A sub-cell is
//! accepted when
//!
//! `|dC|_F / |C|_F + |dW| / W <= tolerance * (its area / the domain's)`
//!
//! for both weightings (`W = int |J|`; `|C|_F` by the `2n` rule on the unrefined grid,
//! summed over the cells as `sum_c y_c M~_c y_c^T`: exactly by the `nS x nS` matrix where
//! that is cheap, else bounded from below by `tr C / sqrt(rank)`, which only makes the
//! estimate larger).
//!
//! The rule stays a tensor product (the samples, weights and mass matrices of the
//! pipeline are tensor grids): a rejected sub-cell bisects the `u` interval or the `v`
//! interval of the grid it lies on, across the whole domain. The direction is the one
//! whose 1-D refinement removes the most error: the error of the `n_u x 2 n_v` rule (what
//! `u` alone contributes) against that of `2 n_u x n_v`; both are bisected when neither is
//! below a quarter of the other. Intervals are bisected to at most [`MAX_DEPTH`] levels
//! and the grid holds at most [`MAX_PIECES`] cells; a cell already at rounding
//! ([`ROUNDING`]) is not bisected. The rule returned has `2 n_u x 2 n_v`
//! points on every cell.
//!
//! # The estimate
//!
//! As for curves: the sum over the cells of the left-hand side above, a bound of the
//! relative Frobenius error of the lower rule on the same cells; the covariance is computed
//! with the higher one.

use std::collections::HashMap;

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};
use rayon::prelude::*;
use splinessm_geometry::quadrature::{gauss_legendre_shared, Rule};
use splinessm_geometry::{common_basis_surfaces, BSplineSurface, KnotVector};
use splinessm_stats::frobenius_norm;

use crate::adaptive::{check_tolerance, frobenius_of, lower_points, QuadratureEstimate};
use crate::error::CovarianceError;
use crate::rule::TensorRule;

/// The deepest bisection of one knot span (per direction): intervals of `2^-40` of it.
pub const MAX_DEPTH: u32 = 40;

/// The most cells of one rule.
pub const MAX_PIECES: usize = 1 << 16;

/// The share of relative error that is rounding: a cell whose estimate is below this
/// fraction of its area's share is not bisected (its moments by both rules agree to the
/// rounding of their sums), so a tolerance near or below rounding ends the refinement at
/// once, with the estimate reached, instead of at the limits.
pub const ROUNDING: f64 = 16.0 * f64::EPSILON;

/// The most numbers of one cell's coefficient Gram (`k^2`, `k = (p + 1)(q + 1) dim`); the
/// rule is not offered above it ([`surface_adaptive_fits`]).
pub const MAX_GRAM_NUMBERS: usize = 1 << 20;

/// Whether the error-controlled rule is offered for surfaces of degrees `(p, q)` in `dim`
/// dimensions: the coefficient Gram of a cell holds at most [`MAX_GRAM_NUMBERS`] numbers.
pub fn surface_adaptive_fits(degrees: (usize, usize), dim: usize) -> bool {
    let k = (degrees.0 + 1) * (degrees.1 + 1) * dim;
    k.checked_mul(k).is_some_and(|x| x <= MAX_GRAM_NUMBERS)
}

/// An interval `[alpha, beta]` of knot span `s` (index into the direction's spans) in the
/// span's reference coordinate `t in [-1, 1]`, with a unique id.
#[derive(Debug, Clone, Copy)]
struct Interval {
    s: usize,
    alpha: f64,
    beta: f64,
    depth: u32,
    id: usize,
}

/// One direction: its knots, spans `(a, b, knot span index)` and Gauss points.
struct Direction<'a> {
    knots: &'a KnotVector,
    spans: Vec<(f64, f64, usize)>,
    n: usize,
}

impl Direction<'_> {
    /// `r` Gauss nodes of an interval: `(u, weight in u, N, N')`.
    fn nodes(&self, iv: &Interval, r: usize) -> Vec<(f64, f64, Vec<f64>, Vec<f64>)> {
        let (a, b, span) = self.spans[iv.s];
        let gl = gauss_legendre_shared(r).expect("2n <= 64 points");
        let half_t = (iv.beta - iv.alpha) / 2.0;
        let half_u = (b - a) / 2.0;
        gl.nodes
            .iter()
            .zip(&gl.weights)
            .map(|(&x, &w)| {
                let t = iv.alpha + (x + 1.0) * half_t;
                let u = a + (t + 1.0) * half_u;
                let mut d = self.knots.basis_derivatives(span, u, 1);
                let dn = d.pop().unwrap_or_default();
                let n = d.pop().unwrap_or_default();
                (u, w * half_t * half_u, n, dn)
            })
            .collect()
    }

    fn length(&self, iv: &Interval) -> f64 {
        let (a, b, _) = self.spans[iv.s];
        (iv.beta - iv.alpha) / 2.0 * (b - a)
    }
}

/// The integrals of a cell by one rule: `M` for both weightings and `W = int |J|`.
struct Moments {
    plain: Vec<f64>,
    jacobian: Vec<f64>,
    w: f64,
}

/// What the rules say about a cell: `|dC|_F` for I and II and `|dW|` between the lower
/// and the higher rule.
struct Verdict {
    plain: f64,
    jacobian: f64,
    w: f64,
    /// The higher rule's `W` and `tr C_c` of both weightings.
    high_w: f64,
    trace_i: f64,
    trace_ii: f64,
}

struct Context<'a> {
    u: Direction<'a>,
    v: Direction<'a>,
    /// Centred control coordinates of every shape (flat, the common net's layout).
    centred: Vec<Vec<f64>>,
    /// The mean's control coordinates.
    mean: Vec<f64>,
    dim: usize,
    nv_control: usize,
    degrees: (usize, usize),
}

impl Context<'_> {
    fn m(&self) -> usize {
        (self.degrees.0 + 1) * (self.degrees.1 + 1)
    }

    /// Index of the first control coordinate of local function `a` (u-major `(r, s)`) of a
    /// cell on knot spans `(su, sv)`.
    fn control_index(&self, su: usize, sv: usize, r: usize, s: usize) -> usize {
        let (p, q) = self.degrees;
        ((su - p + r) * self.nv_control + (sv - q + s)) * self.dim
    }

    /// The Gram `G = y_c^T y_c` of the centred coefficients on the cell of spans `(iu, iv)`.
    fn gram(&self, iu: usize, iv: usize) -> Vec<f64> {
        let (p, q) = self.degrees;
        let (su, sv) = (self.u.spans[iu].2, self.v.spans[iv].2);
        let dim = self.dim;
        let k = self.m() * dim;
        let ns = self.centred.len();
        let mut columns = Vec::with_capacity(k);
        for r in 0..=p {
            for s in 0..=q {
                let start = self.control_index(su, sv, r, s);
                for c in 0..dim {
                    columns.push(start + c);
                }
            }
        }
        let y = Mat::from_fn(ns, k, |i, j| self.centred[i][columns[j]]);
        let mut g = Mat::<f64>::zeros(k, k);
        matmul(
            g.as_mut(),
            Accum::Replace,
            y.transpose(),
            y.as_ref(),
            1.0,
            Par::Seq,
        );
        (0..k * k).map(|x| g[(x / k, x % k)]).collect()
    }

    /// The moments of cell `(cu, cv)` by the `ru x rv` tensor Gauss rule.
    fn moments(&self, cu: &Interval, cv: &Interval, ru: usize, rv: usize) -> Moments {
        let (p, q) = self.degrees;
        let (mu, mv) = (p + 1, q + 1);
        let m = mu * mv;
        let dim = self.dim;
        let (su, sv) = (self.u.spans[cu.s].2, self.v.spans[cv.s].2);
        let nodes_u = self.u.nodes(cu, ru);
        let nodes_v = self.v.nodes(cv, rv);
        let mut out = Moments {
            plain: vec![0.0; m * m],
            jacobian: vec![0.0; m * m],
            w: 0.0,
        };
        let mut phi = vec![0.0; m];
        let mut partials = vec![0.0; 2 * dim];
        for (_, wu, nu, du) in &nodes_u {
            for (_, wv, nv, dv) in &nodes_v {
                let w = wu * wv;
                partials.iter_mut().for_each(|x| *x = 0.0);
                for r in 0..mu {
                    for s in 0..mv {
                        phi[r * mv + s] = nu[r] * nv[s];
                        let start = self.control_index(su, sv, r, s);
                        let pt = &self.mean[start..start + dim];
                        let (xu, xv) = (du[r] * nv[s], nu[r] * dv[s]);
                        for c in 0..dim {
                            partials[c] += xu * pt[c];
                            partials[dim + c] += xv * pt[c];
                        }
                    }
                }
                let (tu, tv) = partials.split_at(dim);
                let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(a, b)| a * b).sum::<f64>();
                let (aa, bb, ab) = (dot(tu, tu), dot(tv, tv), dot(tu, tv));
                // As crate::weights::surface_jacobian, without its allocation.
                let j = (aa * bb - ab * ab).max(0.0).sqrt();
                for (a, &pa) in phi.iter().enumerate() {
                    let wa = w * pa;
                    for (b, &pb) in phi[..=a].iter().enumerate() {
                        let x = wa * pb;
                        out.plain[a * m + b] += x;
                        out.jacobian[a * m + b] += x * j;
                    }
                }
                out.w += w * j;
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

    /// `(|dC|_F I, |dC|_F II, |dW|)` between two rules' moments.
    fn difference(&self, low: &Moments, high: &Moments, gram: &[f64]) -> (f64, f64, f64) {
        let diff = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(a, b)| a - b).collect::<Vec<_>>();
        let m = self.m();
        (
            frobenius_of(m, self.dim, &diff(&low.plain, &high.plain), gram),
            frobenius_of(m, self.dim, &diff(&low.jacobian, &high.jacobian), gram),
            (low.w - high.w).abs(),
        )
    }

    fn judge(&self, cu: &Interval, cv: &Interval) -> Verdict {
        self.judge_keeping(cu, cv).0
    }

    /// [`Context::judge`], with the higher rule's moments.
    fn judge_keeping(&self, cu: &Interval, cv: &Interval) -> (Verdict, Moments) {
        let gram = self.gram(cu.s, cv.s);
        let low = self.moments(cu, cv, self.u.n, self.v.n);
        let high = self.moments(cu, cv, 2 * self.u.n, 2 * self.v.n);
        let (plain, jacobian, w) = self.difference(&low, &high, &gram);
        // tr(M~ G) = sum_ab M[a][b] sum_c G[(b, c), (a, c)].
        let (m, dim) = (self.m(), self.dim);
        let k = m * dim;
        let trace = |mm: &[f64]| -> f64 {
            let mut t = 0.0;
            for a in 0..m {
                for b in 0..m {
                    let g: f64 = (0..dim)
                        .map(|c| gram[(b * dim + c) * k + a * dim + c])
                        .sum();
                    t += mm[a * m + b] * g;
                }
            }
            t
        };
        let verdict = Verdict {
            plain,
            jacobian,
            w,
            high_w: high.w,
            trace_i: trace(&high.plain),
            trace_ii: trace(&high.jacobian),
        };
        (verdict, high)
    }

    /// The errors of a cell when only `u` (first) or only `v` (second) has the lower rule,
    /// as `|dC|_F II + |dW|` weighted like the acceptance test by `scale`.
    fn directions(&self, cu: &Interval, cv: &Interval, scale: (f64, f64, f64)) -> (f64, f64) {
        let gram = self.gram(cu.s, cv.s);
        let (nu, nv) = (self.u.n, self.v.n);
        let high = self.moments(cu, cv, 2 * nu, 2 * nv);
        let of = |low: Moments| {
            let (a, b, c) = self.difference(&low, &high, &gram);
            (a * scale.0).max(b * scale.1 + c * scale.2)
        };
        (
            of(self.moments(cu, cv, nu, 2 * nv)),
            of(self.moments(cu, cv, 2 * nu, nv)),
        )
    }
}

/// The knot spans of `knots` between distinct breakpoints: `(a, b, span index)`.
fn spans_of(knots: &KnotVector) -> Vec<(f64, f64, usize)> {
    crate::rule::union_breaks([knots.breakpoints()], knots.domain())
        .windows(2)
        .filter(|w| w[1] > w[0])
        .map(|w| (w[0], w[1], knots.find_span((w[0] + w[1]) / 2.0)))
        .collect()
}

/// Above this many floating-point operations (`nS^2 k` per cell) `|C|_F` is bounded from
/// below by `tr C / sqrt(rank)` instead of formed as `nS x nS`.
const NORM_FLOPS: f64 = 1e6;

impl Context<'_> {
    /// The centred coefficients `y_c` (`nS x k`) of the cell on spans `(iu, iv)`.
    fn block(&self, iu: usize, iv: usize) -> Mat<f64> {
        let (p, q) = self.degrees;
        let (su, sv) = (self.u.spans[iu].2, self.v.spans[iv].2);
        let dim = self.dim;
        let mut columns = Vec::with_capacity(self.m() * dim);
        for r in 0..=p {
            for s in 0..=q {
                let start = self.control_index(su, sv, r, s);
                columns.extend(start..start + dim);
            }
        }
        Mat::from_fn(self.centred.len(), columns.len(), |i, j| {
            self.centred[i][columns[j]]
        })
    }

    /// `|C|_F` of both weightings over the unrefined cells by the higher rule: exact by the
    /// `nS x nS` matrix when it is cheap ([`NORM_FLOPS`]), else bounded from below.
    fn norms(
        &self,
        cells: &[(Interval, Interval)],
        highs: &[Moments],
        traces: (f64, f64),
    ) -> (f64, f64) {
        let ns = self.centred.len();
        let k = self.m() * self.dim;
        if highs.len() == cells.len() {
            let parts: Vec<[Mat<f64>; 2]> = cells
                .par_iter()
                .zip(highs)
                .map(|((cu, cv), high)| {
                    let y = self.block(cu.s, cv.s);
                    [&high.plain, &high.jacobian].map(|mm| {
                        let z = Mat::from_fn(ns, k, |i, j| {
                            let (a, c) = (j / self.dim, j % self.dim);
                            (0..self.m())
                                .map(|b| mm[a * self.m() + b] * y[(i, b * self.dim + c)])
                                .sum::<f64>()
                        });
                        let mut out = Mat::<f64>::zeros(ns, ns);
                        matmul(
                            out.as_mut(),
                            Accum::Replace,
                            z.as_ref(),
                            y.transpose(),
                            1.0,
                            Par::Seq,
                        );
                        out
                    })
                })
                .collect();
            let mut sum = [Mat::<f64>::zeros(ns, ns), Mat::<f64>::zeros(ns, ns)];
            for part in parts {
                for (total, x) in sum.iter_mut().zip(&part) {
                    *total += x;
                }
            }
            return (
                frobenius_norm(sum[0].as_ref()),
                frobenius_norm(sum[1].as_ref()),
            );
        }
        // |C|_F >= tr C / sqrt(rank) (Cauchy-Schwarz on the eigenvalues).
        let rank = ((ns.max(2) - 1).min(cells.len() * k) as f64).sqrt();
        (traces.0 / rank, traces.1 / rank)
    }
}

/// The error-controlled tensor rule of surfaces without reparameterizations on their
/// common domain (see [`crate::adaptive_surface`]), with what it achieved.
///
/// # Errors
/// [`CovarianceError::Quadrature`] for a tolerance [`check_tolerance`] refuses;
/// [`CovarianceError::Size`] for degrees whose cell Gram exceeds [`MAX_GRAM_NUMBERS`];
/// the errors of the common basis and of the factor of the mass matrix.
pub fn surface_adaptive_rule(
    surfaces: &[BSplineSurface],
    tolerance: f64,
) -> Result<(TensorRule, QuadratureEstimate), CovarianceError> {
    check_tolerance(tolerance)?;
    if surfaces.is_empty() {
        return Err(CovarianceError::TooFewShapes(0));
    }
    let common = common_basis_surfaces(surfaces)?;
    let dim = common[0].dim();
    let (ku, kv) = (common[0].knots_u().clone(), common[0].knots_v().clone());
    let degrees = (ku.degree(), kv.degree());
    if !surface_adaptive_fits(degrees, dim) {
        let k = (degrees.0 + 1) * (degrees.1 + 1) * dim;
        return Err(CovarianceError::Size(format!(
            "the error-controlled rule of surfaces of degrees {degrees:?} in {dim} dimensions \
             would hold {k} x {k} numbers per cell, more than {MAX_GRAM_NUMBERS}; give a \
             count of Gauss points"
        )));
    }
    let (_, nv_control) = common[0].n_control();
    let rows: Vec<&[f64]> = common.iter().map(|c| c.control_flat()).collect();
    let mean = splinessm_stats::mean_of_shapes(&rows);
    let centred: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| r.iter().zip(&mean).map(|(x, m)| x - m).collect())
        .collect();
    let u = Direction {
        knots: &ku,
        spans: spans_of(&ku),
        n: lower_points(degrees.0),
    };
    let v = Direction {
        knots: &kv,
        spans: spans_of(&kv),
        n: lower_points(degrees.1),
    };
    let ((u0, u1), (v0, v1)) = (ku.domain(), kv.domain());
    let area = (u1 - u0) * (v1 - v0);

    let ctx = Context {
        u,
        v,
        centred,
        mean,
        dim,
        nv_control,
        degrees,
    };
    let mut next_id = 0usize;
    let mut fresh = |s: usize, alpha: f64, beta: f64, depth: u32| {
        next_id += 1;
        Interval {
            s,
            alpha,
            beta,
            depth,
            id: next_id,
        }
    };
    let mut iu: Vec<Interval> = (0..ctx.u.spans.len())
        .map(|s| fresh(s, -1.0, 1.0, 0))
        .collect();
    let mut iv: Vec<Interval> = (0..ctx.v.spans.len())
        .map(|s| fresh(s, -1.0, 1.0, 0))
        .collect();
    // |C|_F and W of both weightings by the higher rule on the unrefined grid.
    let first: Vec<(Interval, Interval)> = iu
        .iter()
        .flat_map(|a| iv.iter().map(move |b| (*a, *b)))
        .collect();
    let mut verdicts: HashMap<(usize, usize), Verdict> = HashMap::new();
    let ns = ctx.centred.len();
    let exact = (ns * ns) as f64 * (first.len() * ctx.m() * dim) as f64 <= NORM_FLOPS;
    let (judged, highs): (Vec<Verdict>, Vec<Option<Moments>>) = first
        .par_iter()
        .map(|(a, b)| {
            let (v, high) = ctx.judge_keeping(a, b);
            (v, exact.then_some(high))
        })
        .unzip();
    let highs: Vec<Moments> = highs.into_iter().flatten().collect();
    let traces = judged
        .iter()
        .fold((0.0, 0.0), |t, v| (t.0 + v.trace_i, t.1 + v.trace_ii));
    let total_w: f64 = judged.iter().map(|v| v.high_w).sum();
    for ((a, b), v) in first.iter().zip(judged) {
        verdicts.insert((a.id, b.id), v);
    }
    let (norm_i, norm_ii) = ctx.norms(&first, &highs, traces);
    drop(highs);
    let ratio = |x: f64, d: f64| if d > 0.0 { x / d } else { 0.0 };
    let scale = (ratio(1.0, norm_i), ratio(1.0, norm_ii), ratio(1.0, total_w));
    let error_of =
        |v: &Verdict| -> (f64, f64) { (v.plain * scale.0, v.jacobian * scale.1 + v.w * scale.2) };
    let (sum_i, sum_ii) = loop {
        let todo: Vec<(Interval, Interval)> = iu
            .iter()
            .flat_map(|a| iv.iter().map(move |b| (*a, *b)))
            .filter(|(a, b)| !verdicts.contains_key(&(a.id, b.id)))
            .collect();
        let judged: Vec<Verdict> = todo.par_iter().map(|(a, b)| ctx.judge(a, b)).collect();
        for ((a, b), v) in todo.iter().zip(judged) {
            verdicts.insert((a.id, b.id), v);
        }
        let (mut sum_i, mut sum_ii) = (0.0, 0.0);
        let mut failing = Vec::new();
        for a in &iu {
            for b in &iv {
                let (e_i, e_ii) = error_of(&verdicts[&(a.id, b.id)]);
                sum_i += e_i;
                sum_ii += e_ii;
                let share = ctx.u.length(a) * ctx.v.length(b) / area;
                if e_i.max(e_ii) > tolerance.max(ROUNDING) * share {
                    failing.push((*a, *b));
                }
            }
        }
        if failing.is_empty() {
            break (sum_i, sum_ii);
        }
        let chosen: Vec<(f64, f64)> = failing
            .par_iter()
            .map(|(a, b)| ctx.directions(a, b, scale))
            .collect();
        let (mut split_u, mut split_v) = (Vec::new(), Vec::new());
        for ((a, b), (e_u, e_v)) in failing.iter().zip(chosen) {
            let top = e_u.max(e_v);
            if e_u >= 0.25 * top && a.depth < MAX_DEPTH && !split_u.contains(&a.id) {
                split_u.push(a.id);
            }
            if e_v >= 0.25 * top && b.depth < MAX_DEPTH && !split_v.contains(&b.id) {
                split_v.push(b.id);
            }
        }
        let cells = (iu.len() + split_u.len()) * (iv.len() + split_v.len());
        if (split_u.is_empty() && split_v.is_empty()) || cells > MAX_PIECES {
            break (sum_i, sum_ii);
        }
        let mut bisect = |list: &[Interval], split: &[usize]| -> Vec<Interval> {
            let mut out = Vec::with_capacity(list.len() + split.len());
            for x in list {
                if split.contains(&x.id) {
                    let mid = (x.alpha + x.beta) / 2.0;
                    out.push(fresh(x.s, x.alpha, mid, x.depth + 1));
                    out.push(fresh(x.s, mid, x.beta, x.depth + 1));
                } else {
                    out.push(*x);
                }
            }
            out
        };
        iu = bisect(&iu, &split_u);
        iv = bisect(&iv, &split_v);
    };
    let rule_of = |d: &Direction<'_>, list: &[Interval]| {
        let r = 2 * d.n;
        let mut rule = Rule {
            nodes: Vec::with_capacity(list.len() * r),
            weights: Vec::with_capacity(list.len() * r),
        };
        for x in list {
            for (node, w, _, _) in d.nodes(x, r) {
                rule.nodes.push(node);
                rule.weights.push(w);
            }
        }
        rule
    };
    let rule = TensorRule {
        u: rule_of(&ctx.u, &iu),
        v: rule_of(&ctx.v, &iv),
    };
    let estimate = QuadratureEstimate {
        relative_error: sum_i.max(sum_ii),
        tolerance,
        pieces: iu.len() * iv.len(),
        points_per_piece: 4 * ctx.u.n * ctx.v.n,
    };
    Ok((rule, estimate))
}
