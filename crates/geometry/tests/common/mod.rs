//! Shared test support: seeded proptest configuration, strategies for random knot vectors,
//! curves and surfaces, independent reference implementations (the Cox-de Boor recursion
//! straight from its definition, derivative control nets) and tolerance helpers.
//!
//! Nothing here calls the algorithms under test except to build inputs.

#![allow(dead_code)]

use std::iter::repeat_n;
use std::ops::RangeInclusive;

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use splinessm_geometry::{BSplineCurve, BSplineSurface, KnotVector};

/// Unit roundoff of f64 (machine epsilon).
pub const EPS: f64 = f64::EPSILON;

/// "Geometry unchanged" tolerance, relative to the control point scale: `1e-12` is about
/// 4500 eps. Knot insertion and degree elevation are chains of convex combinations (each
/// adds at most a few eps times the scale) followed by a point evaluation ((p + 1) terms),
/// so for the <= 20 insertions and degrees <= 8 used here the error stays well below it.
pub const SAME_GEOMETRY: f64 = 1e-12;

/// A deterministic proptest configuration: a fixed seed, `cases` cases, no files written.
pub fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(0x5eed_5ee5),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Clamped knots of a degree in `degree` on `[start, start + len]` (start in `[-2, 2]`,
/// length in `[0.5, 3]`), with `0..=max_interior` distinct interior values of multiplicity
/// `1..=p` each. Gaps between consecutive values are drawn from `[0.2, 1]` before scaling,
/// so no span is shorter than a fifth of the longest.
pub fn knots(
    degree: RangeInclusive<usize>,
    max_interior: usize,
) -> impl Strategy<Value = KnotVector> {
    knots_on(degree, max_interior, (-2.0..2.0, 0.5..3.0))
}

/// As [`knots`] on `[0, 1]`.
pub fn unit_knots(
    degree: RangeInclusive<usize>,
    max_interior: usize,
) -> impl Strategy<Value = KnotVector> {
    knots_on(degree, max_interior, (0.0..=0.0, 1.0..=1.0))
}

fn knots_on<A, B>(
    degree: RangeInclusive<usize>,
    max_interior: usize,
    domain: (A, B),
) -> impl Strategy<Value = KnotVector>
where
    A: Strategy<Value = f64> + Clone,
    B: Strategy<Value = f64> + Clone,
{
    degree
        .prop_flat_map(move |p| {
            (
                Just(p),
                prop::collection::vec((0.2f64..1.0, 1..=p), 0..=max_interior),
                0.2f64..1.0,
                domain.0.clone(),
                domain.1.clone(),
            )
        })
        .prop_map(|(p, interior, last_gap, start, len)| {
            let total: f64 = interior.iter().map(|g| g.0).sum::<f64>() + last_gap;
            let mut k = vec![start; p + 1];
            let mut x = 0.0;
            for (gap, m) in interior {
                x += gap;
                k.extend(repeat_n(start + len * (x / total), m));
            }
            k.extend(repeat_n(start + len, p + 1));
            KnotVector::try_new(p, k).expect("generated knots are valid")
        })
}

/// Control coordinates in `[-1, 1]` times a scale of `1e-3`, `1` or `1e3`, so that
/// tolerances relative to the scale are exercised.
pub fn coordinates(n: usize) -> impl Strategy<Value = Vec<f64>> {
    (
        prop::collection::vec(-1.0f64..1.0, n),
        prop_oneof![Just(1e-3), Just(1.0), Just(1e3)],
    )
        .prop_map(|(c, s)| c.into_iter().map(|x| x * s).collect())
}

/// A random curve of dimension `dim` with a degree in `degree` and up to 5 interior knots.
pub fn curve(dim: usize, degree: RangeInclusive<usize>) -> impl Strategy<Value = BSplineCurve> {
    curve_with(dim, knots(degree, 5))
}

/// A random curve on the given knots.
pub fn curve_with(
    dim: usize,
    knots: impl Strategy<Value = KnotVector>,
) -> impl Strategy<Value = BSplineCurve> {
    knots
        .prop_flat_map(move |k| {
            let n = k.n_basis() * dim;
            (Just(k), coordinates(n))
        })
        .prop_map(move |(k, c)| {
            BSplineCurve::from_flat(k, dim, c).expect("generated curve is valid")
        })
}

/// A random surface of dimension `dim`, degrees in `degree`, up to 3 interior knots per
/// direction.
pub fn surface(dim: usize, degree: RangeInclusive<usize>) -> impl Strategy<Value = BSplineSurface> {
    surface_with(dim, knots(degree.clone(), 3), knots(degree, 3))
}

/// A random surface on the given knots.
pub fn surface_with(
    dim: usize,
    ku: impl Strategy<Value = KnotVector>,
    kv: impl Strategy<Value = KnotVector>,
) -> impl Strategy<Value = BSplineSurface> {
    (ku, kv)
        .prop_flat_map(move |(ku, kv)| {
            let n = ku.n_basis() * kv.n_basis() * dim;
            (Just(ku), Just(kv), coordinates(n))
        })
        .prop_map(move |(ku, kv, c)| {
            let (nu, nv) = (ku.n_basis(), kv.n_basis());
            BSplineSurface::from_flat(ku, kv, dim, nu, nv, c).expect("generated surface is valid")
        })
}

/// The non-empty spans `[x_i, x_{i+1}]` between consecutive breakpoints.
pub fn spans(knots: &KnotVector) -> Vec<(f64, f64)> {
    knots
        .breakpoints()
        .windows(2)
        .map(|w| (w[0], w[1]))
        .collect()
}

/// Fractions of a span at which the samples lie.
pub const FRACTIONS: [f64; 6] = [0.0, 0.1, 0.37, 0.5, 0.81, 0.999];

/// Sample parameters: every breakpoint (the domain end included) and six points per span.
pub fn samples(knots: &KnotVector) -> Vec<f64> {
    let mut out = Vec::new();
    for (a, b) in spans(knots) {
        out.extend(FRACTIONS.iter().map(|f| a + f * (b - a)));
    }
    out.push(knots.domain().1);
    out
}

/// Samples strictly inside spans (away from knots), with the span each lies in.
pub fn interior_samples(knots: &KnotVector) -> Vec<(f64, (f64, f64))> {
    let mut out = Vec::new();
    for (a, b) in spans(knots) {
        out.extend([0.2, 0.5, 0.7].iter().map(|f| (a + f * (b - a), (a, b))));
    }
    out
}

/// Largest absolute value (0 for an empty slice).
pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Largest coordinate difference `max_c |a_c - b_c|`.
pub fn dist(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "points of different dimension");
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

/// Shortest non-empty span of a knot vector.
pub fn min_span(knots: &KnotVector) -> f64 {
    spans(knots)
        .iter()
        .map(|(a, b)| b - a)
        .fold(f64::INFINITY, f64::min)
}

/// `N_{i,p}(u)` straight from the Cox-de Boor definition (recursive, with `0 / 0 = 0`), with
/// the convention that the last non-empty span is closed at the right end of the domain.
pub fn cox_de_boor(knots: &[f64], i: usize, p: usize, u: f64) -> f64 {
    cox_de_boor_derivative(knots, i, p, 0, u)
}

/// `d^k/du^k N_{i,p}(u)` by the derivative recursion
/// `N'_{i,p} = p N_{i,p-1} / (u_{i+p} - u_i) - p N_{i+1,p-1} / (u_{i+p+1} - u_{i+1})`
/// (terms with a zero denominator are zero).
pub fn cox_de_boor_derivative(knots: &[f64], i: usize, p: usize, k: usize, u: f64) -> f64 {
    if k > p {
        return 0.0;
    }
    if p == 0 {
        let last = knots[knots.len() - 1];
        let inside = knots[i] <= u && u < knots[i + 1];
        // The last non-empty span also holds the right end of the domain.
        let at_end = u == last && knots[i] < knots[i + 1] && knots[i + 1] == last;
        return if inside || at_end { 1.0 } else { 0.0 };
    }
    let pf = p as f64;
    let (l, r) = (knots[i + p] - knots[i], knots[i + p + 1] - knots[i + 1]);
    let lower = |j: usize| {
        if k == 0 {
            cox_de_boor(knots, j, p - 1, u)
        } else {
            cox_de_boor_derivative(knots, j, p - 1, k - 1, u)
        }
    };
    let left = if l > 0.0 { lower(i) / l } else { 0.0 };
    let right = if r > 0.0 { lower(i + 1) / r } else { 0.0 };
    if k == 0 {
        let a = if l > 0.0 { (u - knots[i]) * left } else { 0.0 };
        let b = if r > 0.0 {
            (knots[i + p + 1] - u) * right
        } else {
            0.0
        };
        a + b
    } else {
        pf * (left - right)
    }
}

/// The control points of the `k`-th derivative curve (The NURBS Book eq. 3.8, applied `k`
/// times): `Q^(k)_i = (p - k + 1) / (u_{i+p+1} - u_{i+k}) (Q^(k-1)_{i+1} - Q^(k-1)_i)`, with
/// zero where the knot difference is zero. Rows have `stride` numbers. `S^(k)` lies in their
/// convex hull, so their largest coordinate bounds `|S^(k)|`.
pub fn derivative_net(knots: &KnotVector, stride: usize, control: &[f64], k: usize) -> Vec<f64> {
    let p = knots.degree();
    let u = knots.knots();
    let mut q = control.to_vec();
    for j in 1..=k {
        if j > p {
            return vec![0.0; stride];
        }
        let rows = q.len() / stride;
        let mut next = vec![0.0; (rows - 1) * stride];
        for i in 0..rows - 1 {
            let den = u[i + p + 1] - u[i + j];
            if den > 0.0 {
                let f = (p - j + 1) as f64 / den;
                for c in 0..stride {
                    next[i * stride + c] = f * (q[(i + 1) * stride + c] - q[i * stride + c]);
                }
            }
        }
        q = next;
    }
    q
}

/// A bound on `|S^(k)|` over the whole curve (see [`derivative_net`]).
pub fn derivative_bound(curve: &BSplineCurve, k: usize) -> f64 {
    max_abs(&derivative_net(
        curve.knots(),
        curve.dim(),
        curve.control_flat(),
        k,
    ))
}

/// Transposes a flat `rows x cols` net of `dim`-vectors.
pub fn transpose_net(control: &[f64], rows: usize, cols: usize, dim: usize) -> Vec<f64> {
    let mut out = vec![0.0; control.len()];
    for i in 0..rows {
        for j in 0..cols {
            let (s, d) = ((i * cols + j) * dim, (j * rows + i) * dim);
            out[d..d + dim].copy_from_slice(&control[s..s + dim]);
        }
    }
    out
}

/// A bound on `|d^(k+l) S / du^k dv^l|` over the whole surface: the largest coordinate of
/// the derivative net taken `k` times along u and `l` times along v.
pub fn partial_bound(s: &BSplineSurface, k: usize, l: usize) -> f64 {
    let (nu, nv) = s.n_control();
    let d = s.dim();
    let qu = derivative_net(s.knots_u(), nv * d, s.control_flat(), k);
    let rows = qu.len() / (nv * d);
    let t = transpose_net(&qu, rows, nv, d);
    let _ = nu;
    max_abs(&derivative_net(s.knots_v(), rows * d, &t, l))
}

/// `p! / (p - k)!` (0 for `k > p`).
pub fn falling(p: usize, k: usize) -> f64 {
    if k > p {
        return 0.0;
    }
    ((p - k + 1)..=p).map(|x| x as f64).product()
}

/// Bound on the `k`-th derivative of any basis function of degree `p` on knots whose
/// shortest non-empty span is `delta`: `|N^(k)_{i,p}| <= p!/(p-k)! (2 / delta)^k`. (The
/// derivative is `p!/(p-k)!` times a combination of degree `p - k` basis functions whose
/// coefficients, built by `k` divided differences of knot spans `>= delta`, sum in absolute
/// value to at most `(2 / delta)^k`.)
pub fn basis_derivative_bound(p: usize, k: usize, delta: f64) -> f64 {
    falling(p, k) * (2.0 / delta).powi(k as i32)
}

/// Tolerance for a central difference `(f(u + h) - f(u - h)) / 2h` of a function whose
/// third derivative is bounded by `m3` and whose evaluation error is at most `round`:
/// truncation `h^2 m3 / 6` plus rounding `round / h`, doubled for safety.
pub fn central_difference_tolerance(h: f64, m3: f64, round: f64) -> f64 {
    2.0 * (h * h * m3 / 6.0 + round / h)
}
