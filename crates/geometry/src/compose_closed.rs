//! A closed curve under a periodic reparameterization as one closed B-spline (eq. 38-41
//! on a period): `F(v) = C(R(v + o) mod 1)`, exactly, read from a common origin `o`.
//!
//! `R(u) = u + sigma + sum_j c_j M_j(u)` has a simple knot at `u = 0`, where it is only
//! `C^(d-1)`, so `C(R(u))` is `C^(d-1)` there and of degree `p d`: its start would be a
//! knot of multiplicity above 1, which a closed curve's start (a simple knot) cannot be.
//! Read from an origin `o` where no piece of any shape ends, `F(v) = C(R(v + o))` is one
//! polynomial across `v = 0`, and a closed B-spline of degree `q = p d` on the knots
//! `0, b_1 (q times), ..., b_m (q times), 1`, with `b_k` the breakpoints of `C(R(u))`
//! (`R`'s knots and `R^{-1}` of `C`'s) less `o`, holds it exactly. Its control points are
//! the blossoms of its pieces at the knots of their supports (de Boor-Fix:
//! `P_j = F_k[t_(j+1), ..., t_(j+q)]` for any piece `F_k` on a span of `t_j .. t_(j+q+1)`),
//! each piece the exact Bernstein composition of a piece of `C` with a piece of `R`.
//! A common shift of the parameter of every shape changes no integral over the period, so
//! a population composed at one origin has the covariance of the shapes `C_i(R_i(u))`.

use crate::bernstein;
use crate::compose::ComposeError;
use crate::limits::MAX_COORDINATES;
use crate::periodic::{ClosedCurve, ClosedReparam, PeriodicKnots};

/// The breakpoints in `[0, 1)` of `C(R(u) mod 1)`: `R`'s knots and the parameters that
/// `R` maps onto `C`'s knots (eq. 45 on a period).
pub fn closed_composed_breaks(curve: &ClosedCurve, r: &ClosedReparam) -> Vec<f64> {
    let mut b: Vec<f64> = r.knots().breakpoints();
    b.pop();
    for t in curve
        .knots()
        .breakpoints()
        .iter()
        .take(curve.knots().breakpoints().len() - 1)
    {
        b.push(r.inverse(*t));
    }
    b.iter_mut().for_each(|x| {
        if *x >= 1.0 {
            *x = 0.0;
        }
    });
    b.sort_by(f64::total_cmp);
    // Values closer than 1e-14 (rounding of the inverse-mapped knots) are one break: no
    // sliver spans.
    b.dedup_by(|x, y| (*x - *y).abs() <= 1e-14);
    b
}

/// The middle of the widest gap between consecutive values of `breaks` (in `[0, 1)`,
/// taken periodically): an origin where no piece of any shape ends.
pub fn closed_origin(breaks: &[f64]) -> f64 {
    let mut b: Vec<f64> = breaks.iter().map(|x| x.rem_euclid(1.0)).collect();
    b.sort_by(f64::total_cmp);
    b.dedup();
    if b.is_empty() {
        return 0.5;
    }
    let mut best = (b[0] + 1.0 - b[b.len() - 1], b[b.len() - 1]);
    for w in b.windows(2) {
        if w[1] - w[0] > best.0 {
            best = (w[1] - w[0], w[0]);
        }
    }
    (best.1 + 0.5 * best.0).rem_euclid(1.0)
}

/// The blossom of the Bezier polynomial `g` (degree `q`, `dim` coordinates a point) at
/// the local parameters `s` (`q` of them): de Casteljau with `s[k]` at level `k`.
fn blossom(g: &[f64], dim: usize, s: &[f64]) -> Vec<f64> {
    let mut w = g.to_vec();
    let q = g.len() / dim - 1;
    for (level, &t) in s.iter().enumerate() {
        for j in 0..(q - level) {
            for c in 0..dim {
                w[j * dim + c] = (1.0 - t) * w[j * dim + c] + t * w[(j + 1) * dim + c];
            }
        }
    }
    w[..dim].to_vec()
}

/// The control points on `knots` (periodic, of degree `q`) of the closed curve whose
/// pieces on `[0, 1]` are the Bezier polynomials `pieces` (`(start, end, coefficients)`
/// of degree `q`, in order, covering `[0, 1]`; every non-empty span of `knots` inside one
/// piece): `P_j` is the blossom of a piece on a non-empty span of `t_j .. t_(j+q+1)` at
/// `t_(j+1), ..., t_(j+q)` (de Boor-Fix), exact to rounding. Written for the pieces of a
/// composition and for a curve brought to finer knots.
pub(crate) fn blossom_control(
    knots: &PeriodicKnots,
    dim: usize,
    pieces: &[(f64, f64, Vec<f64>)],
) -> Vec<f64> {
    let q = knots.degree() as isize;
    let n = knots.n_basis();
    let mut control = Vec::with_capacity(n * dim);
    for j in 0..n as isize {
        // The first non-empty span among t_j .. t_(j+q+1), and the piece it lies in.
        let k = (j..=j + q)
            .find(|&k| knots.extended(k + 1) > knots.extended(k))
            .expect("a support holds a non-empty span");
        let (a, b) = (knots.extended(k), knots.extended(k + 1));
        let mid = 0.5 * (a + b);
        let period = mid.floor();
        let at = mid - period;
        let index = pieces
            .partition_point(|(s, _, _)| *s <= at)
            .saturating_sub(1)
            .min(pieces.len() - 1);
        let (pa, pb, g) = &pieces[index];
        let args: Vec<f64> = (1..=q)
            .map(|i| (knots.extended(j + i) - period - pa) / (pb - pa))
            .collect();
        control.extend(blossom(g, dim, &args));
    }
    control
}

impl ClosedCurve {
    /// The same curve on the finer periodic `knots` (every knot of this curve among them,
    /// as often at least, and the same degree), exactly: the control points are the
    /// blossoms of the curve's pieces ([`ClosedCurve::refine`] inserts knots one by one;
    /// this takes every knot at once, in time linear in the knots).
    ///
    /// # Errors
    /// [`ComposeError::Invalid`] for knots of another degree or without this curve's
    /// knots.
    pub fn on_knots(&self, knots: &PeriodicKnots) -> Result<ClosedCurve, ComposeError> {
        if knots.degree() != self.degree() {
            return Err(ComposeError::Invalid(format!(
                "knots of degree {} for a closed curve of degree {}",
                knots.degree(),
                self.degree()
            )));
        }
        if knots == self.knots() {
            return Ok(self.clone());
        }
        for b in self.knots().breakpoints() {
            if b > 0.0 && b < 1.0 && knots.multiplicity(b) < self.knots().multiplicity(b) {
                return Err(ComposeError::Invalid(format!(
                    "the finer knots lack the curve's knot {b} (multiplicity {})",
                    self.knots().multiplicity(b)
                )));
            }
        }
        let pieces: Vec<(f64, f64, Vec<f64>)> = self
            .bezier_pieces()
            .into_iter()
            .map(|p| (p.start, p.end, p.control))
            .collect();
        let control = blossom_control(knots, self.dim(), &pieces);
        ClosedCurve::from_flat(knots.clone(), self.dim(), control)
            .map_err(|e| ComposeError::Invalid(e.to_string()))
    }
}

/// `F(v) = C(R(v + origin) mod 1)` as a closed B-spline of degree `p d`, exactly (see the
/// module docs). `origin` must not be a breakpoint of `C(R(u))`
/// ([`closed_composed_breaks`]; [`closed_origin`] gives one).
///
/// ```
/// use splinessm_geometry::{closed_composed_breaks, closed_origin, compose_closed, ClosedCurve, ClosedReparam, PeriodicKnots};
/// let knots = PeriodicKnots::uniform(3, 8).unwrap();
/// let pts: Vec<Vec<f64>> = (0..8).map(|j| { let t = j as f64 * 0.785; vec![t.cos(), (2.0 * t).sin()] }).collect();
/// let c = ClosedCurve::try_new(knots, &pts).unwrap();
/// let r = ClosedReparam::try_new(PeriodicKnots::uniform(2, 4).unwrap(), vec![0.03, -0.02, 0.01, 0.0], 0.3).unwrap();
/// let o = closed_origin(&closed_composed_breaks(&c, &r));
/// let f = compose_closed(&c, &r, o).unwrap();
/// assert_eq!(f.degree(), 6);
/// for v in [0.0, 0.21, 0.5, 0.77] {
///     let (a, b) = (f.point(v), c.point(r.eval(v + o)));
///     assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12);
/// }
/// ```
///
/// # Errors
/// [`ComposeError::TooLarge`] for a result beyond [`MAX_COORDINATES`];
/// [`ComposeError::Invalid`] for an origin on a breakpoint.
pub fn compose_closed(
    curve: &ClosedCurve,
    r: &ClosedReparam,
    origin: f64,
) -> Result<ClosedCurve, ComposeError> {
    let (p, d, dim) = (curve.degree(), r.degree(), curve.dim());
    let q = p * d;
    let origin = origin.rem_euclid(1.0);
    let mut breaks: Vec<f64> = closed_composed_breaks(curve, r)
        .iter()
        .map(|b| (b - origin).rem_euclid(1.0))
        .collect();
    breaks.sort_by(f64::total_cmp);
    breaks.dedup();
    // A break at the origin, to rounding (R^{-1} is found by bisection).
    if breaks.iter().any(|&b| b.min(1.0 - b) <= 1e-12) {
        return Err(ComposeError::Invalid(format!(
            "the origin {origin} is a breakpoint of C(R(u)): choose one inside a piece"
        )));
    }
    // The pieces between 0, the breaks and 1 (the first and the last are one polynomial).
    let mut ends = vec![0.0];
    ends.extend_from_slice(&breaks);
    ends.push(1.0);
    let m = breaks.len();
    let total = (m * q + 1).checked_mul(dim);
    if total.is_none_or(|t| t > MAX_COORDINATES) {
        return Err(ComposeError::TooLarge {
            coordinates: total.unwrap_or(usize::MAX),
            degree: q,
        });
    }
    let cpieces = curve.bezier_pieces();
    let rpieces = r.bezier_pieces();
    let pieces: Vec<(f64, f64, Vec<f64>)> = ends
        .windows(2)
        .map(|w| {
            let (u0, u1) = (w[0] + origin, w[1] + origin);
            let mid = 0.5 * (u0 + u1);
            let k = mid.floor();
            let (ra, rb, rc) = rpieces
                .iter()
                .find(|(a, b, _)| mid - k >= *a && mid - k <= *b)
                .unwrap_or(&rpieces[rpieces.len() - 1]);
            let map: Vec<f64> =
                bernstein::restrict(rc, 1, (u0 - k - ra) / (rb - ra), (u1 - k - ra) / (rb - ra))
                    .iter()
                    .map(|x| x + k)
                    .collect();
            let image = bernstein::de_casteljau(&map, 1, 0.5)[0];
            let wrap = image.floor();
            let x = image - wrap;
            let piece = cpieces
                .iter()
                .find(|c| x >= c.start && x <= c.end)
                .unwrap_or(&cpieces[cpieces.len() - 1]);
            let local: Vec<f64> = map
                .iter()
                .map(|y| (y - wrap - piece.start) / (piece.end - piece.start))
                .collect();
            (w[0], w[1], bernstein::compose(&piece.control, dim, &local))
        })
        .collect();
    let mut knots = vec![0.0];
    for &b in &breaks {
        knots.extend(std::iter::repeat_n(b, q));
    }
    knots.push(1.0);
    let knots =
        PeriodicKnots::try_new(q, knots).map_err(|e| ComposeError::Invalid(e.to_string()))?;
    let control = blossom_control(&knots, dim, &pieces);
    ClosedCurve::from_flat(knots, dim, control).map_err(|e| ComposeError::Invalid(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_composition_is_the_curve_at_the_reparameterized_parameter() {
        for (p, d) in [(1, 1), (2, 1), (3, 2), (2, 3)] {
            let knots =
                PeriodicKnots::try_new(p, vec![0.0, 0.1, 0.35, 0.5, 0.62, 0.9, 1.0]).unwrap();
            let pts: Vec<Vec<f64>> = (0..6)
                .map(|j| {
                    let t = j as f64;
                    vec![t.cos() + 0.1 * t, (1.3 * t).sin(), 0.2 * t * t]
                })
                .collect();
            let c = ClosedCurve::try_new(knots, &pts).unwrap();
            let rk = PeriodicKnots::uniform(d, 5).unwrap();
            let r = ClosedReparam::try_new(rk, vec![0.02, -0.03, 0.04, 0.0, -0.01], 0.77).unwrap();
            let o = closed_origin(&closed_composed_breaks(&c, &r));
            let f = compose_closed(&c, &r, o).unwrap();
            assert_eq!(f.degree(), p * d);
            for k in 0..200 {
                let v = k as f64 / 200.0;
                let (a, b) = (f.point(v), c.point(r.eval(v + o)));
                for (x, y) in a.iter().zip(&b) {
                    assert!((x - y).abs() < 1e-11, "p {p}, d {d}, v {v}: {x} vs {y}");
                }
            }
        }
    }

    #[test]
    fn an_origin_on_a_breakpoint_is_refused() {
        let c = ClosedCurve::try_new(
            PeriodicKnots::uniform(2, 4).unwrap(),
            &[
                vec![1.0, 0.0],
                vec![0.0, 1.0],
                vec![-1.0, 0.0],
                vec![0.0, -1.0],
            ],
        )
        .unwrap();
        let r = ClosedReparam::try_new(PeriodicKnots::uniform(2, 4).unwrap(), vec![0.0; 4], 0.0)
            .unwrap();
        assert!(compose_closed(&c, &r, 0.25).is_err());
        assert!(compose_closed(&c, &r, 0.1).is_ok());
    }
}
