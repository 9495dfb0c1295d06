//! Exact composition of a shape with its reparameterization, `S(R(u))`, as one B-spline
//! (eq. 38-41 of the paper).
//!
//! * Curves: on every span between the reparameterization's breakpoints and the shape's
//!   breakpoints mapped back through `R^{-1}` (eq. 45), `R` is one Bernstein form of degree
//!   `d` (eq. 39) whose image lies in one Bezier piece of `S` (degree `p`, eq. 38), and the
//!   composition is one Bezier of degree `p d` (eq. 40-41, [`bernstein::compose`]). The
//!   pieces are joined into a B-spline of degree `p d` whose interior breakpoints are those
//!   span ends, each repeated `p d` times (continuity `C^0` in the representation; the curve
//!   itself is as smooth as `S` and `R` make it).
//! * Surfaces: on one Bezier patch of `R = (R_u, R_v)` (bidegree `(d, e)`) whose image lies in
//!   one Bezier patch of `S` (bidegree `(p, q)`),
//!   `S(R) = sum_jk B^p_j(a) B^q_k(b) P_jk` with `a`, `b` the patch-local forms of `R_u`,
//!   `R_v`, a tensor-product Bernstein form of bidegree `((p + q) d, (p + q) e)`. The
//!   composition is a tensor-product B-spline on the breakpoints of `R` exactly when every
//!   patch of `R` maps into one patch of `S`: the preimage of a knot line of `S` under `R`
//!   is a curve, which in general is no knot line, and then no tensor-product B-spline
//!   equals `S(R)` ([`ComposeError::AcrossKnotLine`]). A surface without interior knots
//!   (one Bezier patch) is always composable.

use thiserror::Error;

use crate::bernstein;
use crate::error::GeometryError;
use crate::knot::KnotVector;
use crate::limits::MAX_COORDINATES;
use crate::net::binomial;
use crate::{BSplineCurve, BSplineSurface, CurveReparam, SurfaceReparam};

/// Why a composition `S(R(u))` could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ComposeError {
    /// The shape's knot domain is not the unit interval (square) that `R` maps onto.
    #[error("the shape's knot domain is {domain}, but a reparameterization maps onto [0, 1]: map the knots onto [0, 1] first")]
    Domain {
        /// The domain, in words.
        domain: String,
    },
    /// The composed B-spline would hold more than [`MAX_COORDINATES`] numbers.
    #[error("the composed B-spline would have {coordinates} coordinates (degree {degree}), more than {MAX_COORDINATES}: choose a reparameterization with fewer coefficients or a lower degree")]
    TooLarge {
        /// Coordinates it would hold (`usize::MAX` on overflow).
        coordinates: usize,
        /// Its degree (per direction, the larger for surfaces).
        degree: usize,
    },
    /// A patch of a surface's reparameterization is mapped across a knot line of the surface.
    #[error("S(R(u, v)) is not a tensor-product B-spline: R maps its patch [{u0}, {u1}] x [{v0}, {v1}] across the knot line {line} of the surface (the preimage of a knot line under R is a curve, not a knot line)")]
    AcrossKnotLine {
        /// The patch's u span start.
        u0: f64,
        /// The patch's u span end.
        u1: f64,
        /// The patch's v span start.
        v0: f64,
        /// The patch's v span end.
        v1: f64,
        /// The knot line, `u = x` or `v = x`.
        line: String,
    },
    /// The composed pieces did not make a valid B-spline (not expected).
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// A closed composition's origin or pieces were refused ([`crate::compose_closed`]).
    #[error("{0}")]
    Invalid(String),
}

/// Sorted breakpoints of `all` in `[a, b]`, the ends included, with values closer than
/// `1e-14` (relative to the domain) taken as one, so that rounding of inverse-mapped knots
/// leaves no sliver spans; the last is `b` exactly.
///
/// ```
/// let b = splinessm_geometry::union_breaks([0.5, 0.25, 0.5 + 1e-17, 2.0], (0.0, 1.0));
/// assert_eq!(b, vec![0.0, 0.25, 0.5, 1.0]);
/// ```
pub fn union_breaks(all: impl IntoIterator<Item = f64>, (a, b): (f64, f64)) -> Vec<f64> {
    let tol = 1e-14 * (b - a).abs().max(a.abs()).max(b.abs()).max(1.0);
    let mut all: Vec<f64> = all.into_iter().filter(|x| x.is_finite()).collect();
    all.push(a);
    all.push(b);
    all.sort_by(f64::total_cmp);
    let mut out: Vec<f64> = Vec::with_capacity(all.len());
    for x in all {
        let x = x.clamp(a, b);
        match out.last() {
            Some(&last) if x - last <= tol => {}
            _ => out.push(x),
        }
    }
    if let Some(last) = out.last_mut() {
        *last = b;
    }
    out
}

/// A clamped knot vector of `degree` on `breaks`, every interior breakpoint `degree` times.
fn bezier_knots(degree: usize, breaks: &[f64]) -> Result<KnotVector, GeometryError> {
    let n = breaks.len();
    let mut k = vec![breaks[0]; degree + 1];
    for &x in &breaks[1..n - 1] {
        k.extend(std::iter::repeat_n(x, degree));
    }
    k.extend(std::iter::repeat_n(breaks[n - 1], degree + 1));
    KnotVector::try_new(degree, k).map_err(|source| GeometryError::Knots {
        direction: "",
        source,
    })
}

/// Numbers a B-spline of `spans` pieces of degree `degree` (per direction) holds, or `None`
/// on overflow.
fn coordinates(spans: &[usize], degree: &[usize], dim: usize) -> Option<usize> {
    spans.iter().zip(degree).try_fold(dim, |acc, (&s, &p)| {
        s.checked_mul(p)?.checked_add(1)?.checked_mul(acc)
    })
}

/// The breakpoints of `S(R(u))`: those of `R` and those of `S` mapped back through `R^{-1}`
/// (eq. 45), on `R`'s domain.
pub fn composed_breaks(curve: &BSplineCurve, r: &CurveReparam) -> Vec<f64> {
    let mapped = curve
        .knots()
        .breakpoints()
        .into_iter()
        .map(|x| r.inverse(x));
    union_breaks(
        r.knots().breakpoints().into_iter().chain(mapped),
        r.knots().domain(),
    )
}

/// `S(R(u))` as one B-spline curve of degree `p d`, exactly (to rounding): see the module
/// docs (eq. 38-41, 45).
///
/// ```
/// use splinessm_geometry::{compose_curve, BSplineCurve, CurveReparam, KnotVector};
/// // S(s) = (s, s^2) on one quadratic span; R(u) = (u + u^2) / 2.
/// let s = BSplineCurve::try_new(KnotVector::uniform(2, 3)?,
///     &[vec![0.0, 0.0], vec![0.5, 0.0], vec![1.0, 1.0]])?;
/// let r = CurveReparam::try_new(KnotVector::uniform(2, 3)?, vec![0.0, 0.25, 1.0])?;
/// let c = compose_curve(&s, &r)?;
/// assert_eq!(c.degree(), 4);
/// let u = 0.3;
/// let (a, b) = (c.point(u), s.point(r.eval(u)));
/// assert!((a[0] - b[0]).abs() < 1e-15 && (a[1] - b[1]).abs() < 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// [`ComposeError::Domain`] for a curve whose knot domain is not `[0, 1]`,
/// [`ComposeError::TooLarge`] for a result beyond [`MAX_COORDINATES`].
pub fn compose_curve(curve: &BSplineCurve, r: &CurveReparam) -> Result<BSplineCurve, ComposeError> {
    let (a, b) = curve.knots().domain();
    if (a, b) != (0.0, 1.0) {
        return Err(ComposeError::Domain {
            domain: format!("[{a}, {b}]"),
        });
    }
    let (p, d, dim) = (curve.degree(), r.degree(), curve.dim());
    let q = p * d;
    let breaks = composed_breaks(curve, r);
    let spans = breaks.len() - 1;
    let total = coordinates(&[spans], &[q], dim);
    if total.is_none_or(|t| t > MAX_COORDINATES) {
        return Err(ComposeError::TooLarge {
            coordinates: total.unwrap_or(usize::MAX),
            degree: q,
        });
    }
    let pieces = curve.bezier_pieces();
    let rpieces = r.bezier_pieces();
    let mut control = Vec::with_capacity((spans * q + 1) * dim);
    for (s, w) in breaks.windows(2).enumerate() {
        let (t0, t1) = (w[0], w[1]);
        let mid = 0.5 * (t0 + t1);
        let (ra, rb, rc) = rpieces
            .iter()
            .find(|(a, b, _)| mid >= *a && mid <= *b)
            .unwrap_or(&rpieces[rpieces.len() - 1]);
        let map = bernstein::restrict(rc, 1, (t0 - ra) / (rb - ra), (t1 - ra) / (rb - ra));
        let image = bernstein::de_casteljau(&map, 1, 0.5)[0];
        let piece = pieces
            .iter()
            .find(|p| image >= p.start && image <= p.end)
            .unwrap_or(&pieces[pieces.len() - 1]);
        let local: Vec<f64> = map
            .iter()
            .map(|x| (x - piece.start) / (piece.end - piece.start))
            .collect();
        let y = bernstein::compose(&piece.control, dim, &local);
        let from = if s == 0 { 0 } else { dim };
        control.extend_from_slice(&y[from..]);
    }
    Ok(BSplineCurve::from_flat(
        bezier_knots(q, &breaks)?,
        dim,
        control,
    )?)
}

/// Powers `x^k` for `k = 0..=n` of a scalar tensor-product Bernstein form of bidegree
/// `deg` (each of bidegree `k deg`).
fn powers_2d(x: &[f64], deg: (usize, usize), n: usize) -> Vec<Vec<f64>> {
    let mut out = vec![vec![1.0]];
    for k in 1..=n {
        let prev = &out[k - 1];
        let next = bernstein::product_2d(prev, ((k - 1) * deg.0, (k - 1) * deg.1), x, deg);
        out.push(next);
    }
    out
}

/// `S(R(u, v))` as one tensor-product B-spline surface of bidegree `((p + q) d, (p + q) e)`
/// on the breakpoints of `R`, exactly (to rounding), where every Bezier patch of `R` maps
/// into one Bezier patch of `S` (certified by the convex hull of the patch's coefficients):
/// see the module docs.
///
/// # Errors
/// [`ComposeError::Domain`] for a surface off `[0, 1]^2`, [`ComposeError::AcrossKnotLine`]
/// where a patch of `R` is mapped across a knot line of `S`, [`ComposeError::TooLarge`].
pub fn compose_surface(
    surface: &BSplineSurface,
    r: &SurfaceReparam,
) -> Result<BSplineSurface, ComposeError> {
    let ((a, b), (c, e0)) = (surface.knots_u().domain(), surface.knots_v().domain());
    if ((a, b), (c, e0)) != ((0.0, 1.0), (0.0, 1.0)) {
        return Err(ComposeError::Domain {
            domain: format!("[{a}, {b}] x [{c}, {e0}]"),
        });
    }
    let (p, q) = surface.degree();
    let (d, e) = (r.knots_u().degree(), r.knots_v().degree());
    let (big_p, big_q) = ((p + q) * d, (p + q) * e);
    let dim = surface.dim();
    let bu = r.knots_u().breakpoints();
    let bv = r.knots_v().breakpoints();
    let (su, sv) = (bu.len() - 1, bv.len() - 1);
    let total = coordinates(&[su, sv], &[big_p, big_q], dim);
    if total.is_none_or(|t| t > MAX_COORDINATES) {
        return Err(ComposeError::TooLarge {
            coordinates: total.unwrap_or(usize::MAX),
            degree: big_p.max(big_q),
        });
    }
    let s_patches = surface.bezier_patches();
    let (ku, kv) = (
        surface.knots_u().breakpoints(),
        surface.knots_v().breakpoints(),
    );
    let interior = |k: &[f64]| k[1..k.len() - 1].to_vec();
    let (iu, iv) = (interior(&ku), interior(&kv));
    let tol = 1e-12;
    let (nu, nv) = (su * big_p + 1, sv * big_q + 1);
    let mut control = vec![0.0; nu * nv * dim];
    let r_patches = r.as_surface().bezier_patches();
    for (k, patch) in r_patches.iter().enumerate() {
        let (pu, pv) = (k / sv, k % sv);
        let n = (d + 1) * (e + 1);
        let ru: Vec<f64> = (0..n).map(|j| patch.control[2 * j]).collect();
        let rv: Vec<f64> = (0..n).map(|j| patch.control[2 * j + 1]).collect();
        let range = |x: &[f64]| {
            x.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &y| {
                    (lo.min(y), hi.max(y))
                })
        };
        let across = |x: &[f64], lines: &[f64], name: &str| {
            let (lo, hi) = range(x);
            lines
                .iter()
                .find(|&&l| lo < l - tol && hi > l + tol)
                .map(|l| format!("{name} = {l}"))
        };
        if let Some(line) = across(&ru, &iu, "u").or_else(|| across(&rv, &iv, "v")) {
            return Err(ComposeError::AcrossKnotLine {
                u0: patch.u.0,
                u1: patch.u.1,
                v0: patch.v.0,
                v1: patch.v.1,
                line,
            });
        }
        let centre = [
            0.5 * (range(&ru).0 + range(&ru).1),
            0.5 * (range(&rv).0 + range(&rv).1),
        ];
        let sp = s_patches
            .iter()
            .find(|s| {
                centre[0] >= s.u.0 && centre[0] <= s.u.1 && centre[1] >= s.v.0 && centre[1] <= s.v.1
            })
            .unwrap_or(&s_patches[s_patches.len() - 1]);
        let local = |x: &[f64], (s0, s1): (f64, f64)| -> Vec<f64> {
            x.iter().map(|y| (y - s0) / (s1 - s0)).collect()
        };
        let (la, lb) = (local(&ru, sp.u), local(&rv, sp.v));
        let co = |x: &[f64]| x.iter().map(|y| 1.0 - y).collect::<Vec<_>>();
        let (pa, qa) = (powers_2d(&la, (d, e), p), powers_2d(&co(&la), (d, e), p));
        let (pb, qb) = (powers_2d(&lb, (d, e), q), powers_2d(&co(&lb), (d, e), q));
        let deg_a = (p * d, p * e);
        let deg_b = (q * d, q * e);
        let basis_a: Vec<Vec<f64>> = (0..=p)
            .map(|j| {
                let mut f = bernstein::product_2d(
                    &pa[j],
                    (j * d, j * e),
                    &qa[p - j],
                    ((p - j) * d, (p - j) * e),
                );
                let w = binomial(p, j);
                f.iter_mut().for_each(|x| *x *= w);
                f
            })
            .collect();
        let basis_b: Vec<Vec<f64>> = (0..=q)
            .map(|j| {
                let mut f = bernstein::product_2d(
                    &pb[j],
                    (j * d, j * e),
                    &qb[q - j],
                    ((q - j) * d, (q - j) * e),
                );
                let w = binomial(q, j);
                f.iter_mut().for_each(|x| *x *= w);
                f
            })
            .collect();
        let mut local_net = vec![0.0; (big_p + 1) * (big_q + 1) * dim];
        for j in 0..=p {
            for l in 0..=q {
                let f = bernstein::product_2d(&basis_a[j], deg_a, &basis_b[l], deg_b);
                let point = sp.control_point(j, l);
                for (m, &w) in f.iter().enumerate() {
                    for c in 0..dim {
                        local_net[m * dim + c] += w * point[c];
                    }
                }
            }
        }
        for i in 0..=big_p {
            for j in 0..=big_q {
                let (gi, gj) = (pu * big_p + i, pv * big_q + j);
                let src = (i * (big_q + 1) + j) * dim;
                let dst = (gi * nv + gj) * dim;
                control[dst..dst + dim].copy_from_slice(&local_net[src..src + dim]);
            }
        }
    }
    let knots_u = bezier_knots(big_p, &bu).map_err(|e| match e {
        GeometryError::Knots { source, .. } => GeometryError::Knots {
            direction: "u ",
            source,
        },
        e => e,
    })?;
    let knots_v = bezier_knots(big_q, &bv).map_err(|e| match e {
        GeometryError::Knots { source, .. } => GeometryError::Knots {
            direction: "v ",
            source,
        },
        e => e,
    })?;
    Ok(BSplineSurface::from_flat(
        knots_u, knots_v, dim, nu, nv, control,
    )?)
}
