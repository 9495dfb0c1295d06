//! Reparameterizations of the parameter domain (Sec. 4.1 of the paper).
//!
//! * Curves: `R(u) = sum_i N_{i,d}(u) b_i` (eq. 31), clamped, `b_0 = 0`, `b_n = 1`, and
//!   `b_i < b_{i+1}` (eq. 32), which makes `R' > 0`, so `R` is a bijection of `[0, 1]`.
//! * Surfaces: `R(u, v) = sum_ij N_{i,d}(u) N_{j,e}(v) b_ij` with `b_ij = (bu_ij, bv_ij)`
//!   (eq. 33), the boundary of the unit square kept on itself (`bu = 0` on the first row,
//!   `1` on the last, `bv = 0` on the first column, `1` on the last, each side monotone), and
//!   `det J > 0` everywhere (eq. 34). `det J` is a piecewise polynomial: on each Bezier patch
//!   of `R` it is a Bernstein form of degree `(2d - 1, 2e - 1)`; positive coefficients
//!   certify positivity without sampling, and de Casteljau subdivision sharpens the
//!   certificate where the coefficients alone do not suffice.

use thiserror::Error;

use crate::bernstein;
use crate::error::GeometryError;
use crate::knot::KnotVector;
use crate::net;

/// Tolerance on the end values `b_0 = 0`, `b_n = 1` and the boundary rows of a surface
/// reparameterization: values within it of 0 or 1 are accepted (as given, not rounded).
pub const END_TOLERANCE: f64 = 1e-12;

/// Levels of de Casteljau subdivision tried before `det J > 0` is declared uncertifiable.
pub const CERTIFICATE_DEPTH: usize = 6;

/// Why a reparameterization was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ReparamError {
    /// The knots or the number of coefficients are wrong.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// A coefficient is NaN or infinite.
    #[error("coefficient {index} is not a finite number ({value})")]
    NotFinite {
        /// Flat index of the coefficient.
        index: usize,
        /// The value.
        value: f64,
    },
    /// `R(0) != 0` or `R(1) != 1`.
    #[error("coefficients must start at 0 and end at 1 so that R maps [0, 1] onto [0, 1]; got b_0 = {first}, b_n = {last}")]
    Ends {
        /// `b_0`.
        first: f64,
        /// `b_n`.
        last: f64,
    },
    /// `b_{index} >= b_{index+1}` (eq. 32).
    #[error("coefficients must be strictly increasing (eq. 32): b_{index} = {value} is followed by b_{} = {next}", index + 1)]
    NotIncreasing {
        /// Index of the first coefficient of the offending pair.
        index: usize,
        /// `b_index`.
        value: f64,
        /// `b_{index+1}`.
        next: f64,
    },
    /// A boundary coefficient of a surface reparameterization leaves its side of the square.
    #[error("boundary coefficient b[{i}][{j}] = ({bu}, {bv}) must lie on its side of the unit square ({side})")]
    Boundary {
        /// Row (u index).
        i: usize,
        /// Column (v index).
        j: usize,
        /// u component.
        bu: f64,
        /// v component.
        bv: f64,
        /// Which condition failed.
        side: &'static str,
    },
    /// `det J` could not be certified positive (eq. 34).
    #[error("the Jacobian determinant of R is not positive everywhere (eq. 34): {detail}")]
    NotBijective {
        /// Where and by how much it fails.
        detail: String,
    },
}

/// A validated curve reparameterization `R(u)` (eq. 31-32).
#[derive(Debug, Clone, PartialEq)]
pub struct CurveReparam {
    knots: KnotVector,
    coefficients: Vec<f64>,
}

impl CurveReparam {
    /// Checks and wraps a reparameterization.
    ///
    /// ```
    /// use splinessm_geometry::{CurveReparam, KnotVector, ReparamError};
    /// // b = (0, 1/4, 1) on one quadratic span: R(u) = (u + u^2) / 2.
    /// let r = CurveReparam::try_new(KnotVector::uniform(2, 3).unwrap(), vec![0.0, 0.25, 1.0]).unwrap();
    /// assert_eq!(r.eval(0.5), 0.375);
    /// assert_eq!(r.eval_with_derivative(0.5), (0.375, 1.0));
    /// assert!((r.inverse(0.375) - 0.5).abs() < 1e-15);
    /// // Eq. 32: the coefficients must strictly increase.
    /// let err = CurveReparam::try_new(KnotVector::uniform(2, 4).unwrap(), vec![0.0, 0.6, 0.5, 1.0]);
    /// assert_eq!(err.unwrap_err(), ReparamError::NotIncreasing { index: 1, value: 0.6, next: 0.5 });
    /// ```
    ///
    /// # Errors
    /// [`ReparamError`] for a count mismatch, non-finite values, ends other than 0 and 1, or
    /// coefficients that do not strictly increase.
    pub fn try_new(knots: KnotVector, coefficients: Vec<f64>) -> Result<Self, ReparamError> {
        net::check_count(&knots, coefficients.len(), "")?;
        if let Some(index) = coefficients.iter().position(|v| !v.is_finite()) {
            return Err(ReparamError::NotFinite {
                index,
                value: coefficients[index],
            });
        }
        let (first, last) = (coefficients[0], coefficients[coefficients.len() - 1]);
        if first.abs() > END_TOLERANCE || (last - 1.0).abs() > END_TOLERANCE {
            return Err(ReparamError::Ends { first, last });
        }
        if let Some(index) = coefficients.windows(2).position(|w| w[0] >= w[1]) {
            return Err(ReparamError::NotIncreasing {
                index,
                value: coefficients[index],
                next: coefficients[index + 1],
            });
        }
        Ok(Self {
            knots,
            coefficients,
        })
    }

    /// The identity `R(u) = u` as a degree-`degree` B-spline with `n` coefficients on
    /// uniform knots (Greville abscissae as coefficients).
    ///
    /// # Errors
    /// [`ReparamError::Geometry`] when `n <= degree`.
    pub fn identity(degree: usize, n: usize) -> Result<Self, ReparamError> {
        let knots = KnotVector::uniform(degree, n).map_err(|source| GeometryError::Knots {
            direction: "",
            source,
        })?;
        let coefficients = knots.greville();
        Self::try_new(knots, coefficients)
    }

    /// The knot vector.
    pub fn knots(&self) -> &KnotVector {
        &self.knots
    }

    /// Degree `d`.
    pub fn degree(&self) -> usize {
        self.knots.degree()
    }

    /// The coefficients `b_0, ..., b_n`.
    pub fn coefficients(&self) -> &[f64] {
        &self.coefficients
    }

    /// `R(u)`; `u` outside the knot domain (normally `[0, 1]`) is clamped to it.
    pub fn eval(&self, u: f64) -> f64 {
        let d = self.degree();
        let (a, b) = self.knots.domain();
        let (span, basis) = self.knots.basis(u.clamp(a, b));
        basis
            .iter()
            .enumerate()
            .map(|(k, b)| b * self.coefficients[span - d + k])
            .sum()
    }

    /// `R(u)` and `R'(u)`.
    pub fn eval_with_derivative(&self, u: f64) -> (f64, f64) {
        let d = self.degree();
        let (a, b) = self.knots.domain();
        let u = u.clamp(a, b);
        let span = self.knots.find_span(u);
        let ders = self.knots.basis_derivatives(span, u, 1);
        let mut out = (0.0, 0.0);
        for k in 0..=d {
            out.0 += ders[0][k] * self.coefficients[span - d + k];
            out.1 += ders[1][k] * self.coefficients[span - d + k];
        }
        out
    }

    /// `R(u)` and `R'(u)` without allocation (the inverse's Newton iteration): the Cox-de
    /// Boor triangle on the stack, and `R'` from its degree `d - 1` row,
    /// `R' = d sum_i N_{i,d-1} (b_i - b_{i-1}) / (t_{i+d} - t_i)`.
    fn value_and_slope(&self, u: f64) -> (f64, f64) {
        const MAX: usize = 24;
        let d = self.degree();
        if d >= MAX {
            return self.eval_with_derivative(u);
        }
        let (a, b) = self.knots.domain();
        let u = u.clamp(a, b);
        let span = self.knots.find_span(u);
        let t = self.knots.knots();
        let c = &self.coefficients;
        let mut n = [0.0f64; MAX + 1];
        let mut left = [0.0f64; MAX + 1];
        let mut right = [0.0f64; MAX + 1];
        n[0] = 1.0;
        let mut slope = 0.0;
        for j in 1..=d {
            if j == d {
                // n[..d] holds N_{i,d-1}(u) for i = span - d + 1 + k.
                for (k, nk) in n.iter().enumerate().take(d) {
                    let i = span + 1 + k - d;
                    let h = t[i + d] - t[i];
                    if h > 0.0 {
                        slope += nk * d as f64 * (c[i] - c[i - 1]) / h;
                    }
                }
            }
            left[j] = u - t[span + 1 - j];
            right[j] = t[span + j] - u;
            let mut saved = 0.0;
            for r in 0..j {
                let temp = n[r] / (right[r + 1] + left[j - r]);
                n[r] = saved + right[r + 1] * temp;
                saved = left[j - r] * temp;
            }
            n[j] = saved;
        }
        let value = (0..=d).map(|k| n[k] * c[span - d + k]).sum();
        (value, slope)
    }

    /// The `u` with `R(u) = x` (eq. 45), by safeguarded Newton iteration, to rounding. `u`
    /// lies in the knot domain (normally `[0, 1]`); `x` outside `[0, 1]` gives its ends.
    ///
    /// This is the one inverse of the workspace (the rules of the covariance and of the
    /// optimizer's objective both map knots back with it). Newton steps are kept inside a
    /// bisection bracket; the iteration stops when a step is below 4 ulps of `u` (relative,
    /// so small parameters keep their digits) or the bracket is one rounding of the domain
    /// wide; no evaluation allocates.
    ///
    /// ```
    /// use splinessm_geometry::{CurveReparam, KnotVector};
    /// let knots = KnotVector::uniform(3, 6).unwrap();
    /// let r = CurveReparam::try_new(knots, vec![0.0, 0.05, 0.1, 0.5, 0.9, 1.0]).unwrap();
    /// for k in 0..=10 {
    ///     let u = k as f64 / 10.0;
    ///     assert!((r.inverse(r.eval(u)) - u).abs() < 1e-12);
    /// }
    /// assert_eq!((r.inverse(-0.5), r.inverse(2.0)), (0.0, 1.0));
    /// ```
    pub fn inverse(&self, x: f64) -> f64 {
        let (a, b) = self.knots.domain();
        if x <= 0.0 {
            return a;
        }
        if x >= 1.0 {
            return b;
        }
        let (mut lo, mut hi) = (a, b);
        let mut u = a + x * (b - a);
        // Bracket width below which the bisection stops: one rounding of the domain's size.
        let width = f64::EPSILON * a.abs().max(b.abs()).max(b - a);
        for _ in 0..200 {
            let (r, dr) = self.value_and_slope(u);
            let f = r - x;
            if f == 0.0 {
                return u;
            }
            if f < 0.0 {
                lo = u;
            } else {
                hi = u;
            }
            let mut next = u - f / dr;
            if !(next > lo && next < hi && next.is_finite()) {
                next = 0.5 * (lo + hi);
            }
            if (next - u).abs() <= 4.0 * f64::EPSILON * u.abs().max(f64::MIN_POSITIVE)
                || hi - lo <= width
            {
                return next;
            }
            u = next;
        }
        u
    }

    /// The Bezier pieces of `R`: `(start, end, d + 1 coefficients)` per non-empty span.
    pub fn bezier_pieces(&self) -> Vec<(f64, f64, Vec<f64>)> {
        net::bezier_segments(&self.knots, 1, &self.coefficients)
    }
}

/// One Bezier patch of `det J`: `(u span, v span, degree, u-major Bernstein coefficients)`.
type JacobianPatch = ((f64, f64), (f64, f64), (usize, usize), Vec<f64>);

/// A validated surface reparameterization `R(u, v)` (eq. 33-34).
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceReparam {
    knots_u: KnotVector,
    knots_v: KnotVector,
    nu: usize,
    nv: usize,
    /// `(bu, bv)` of `b_ij` at `2 * (i * nv + j)`.
    coefficients: Vec<f64>,
}

impl SurfaceReparam {
    /// Checks and wraps a reparameterization; `coefficients[i][j] = [bu_ij, bv_ij]`.
    ///
    /// ```
    /// use splinessm_geometry::{KnotVector, ReparamError, SurfaceReparam};
    /// let identity = SurfaceReparam::identity((1, 1), (3, 3)).unwrap();
    /// let [u, v] = identity.eval(0.3, 0.7);
    /// assert!((u - 0.3).abs() < 1e-15 && (v - 0.7).abs() < 1e-15);
    /// // Moving the centre coefficient of the 3 x 3 bilinear net keeps a bijection...
    /// let mut c = identity.coefficients();
    /// c[1][1] = [0.6, 0.4];
    /// let knots = identity.knots_u().clone();
    /// let moved = SurfaceReparam::try_new(knots.clone(), knots.clone(), &c).unwrap();
    /// assert_eq!(moved.eval(0.5, 0.5), [0.6, 0.4]);
    /// // ...moving it past the corner folds the square over itself (eq. 34 fails).
    /// c[1][1] = [1.2, 1.2];
    /// let folded = SurfaceReparam::try_new(knots.clone(), knots, &c);
    /// assert!(matches!(folded, Err(ReparamError::NotBijective { .. })));
    /// ```
    ///
    /// # Errors
    /// [`ReparamError`] for counts, non-finite values, a boundary coefficient off its side,
    /// a side that is not strictly monotone, or `det J` that cannot be certified positive.
    pub fn try_new(
        knots_u: KnotVector,
        knots_v: KnotVector,
        coefficients: &[Vec<[f64; 2]>],
    ) -> Result<Self, ReparamError> {
        let nu = coefficients.len();
        let nv = coefficients.first().map_or(0, Vec::len);
        net::check_count(&knots_u, nu, "u ")?;
        net::check_count(&knots_v, nv, "v ")?;
        let mut flat = Vec::with_capacity(2 * nu * nv);
        for (i, row) in coefficients.iter().enumerate() {
            if row.len() != nv {
                return Err(GeometryError::Ragged {
                    index: i,
                    len: row.len(),
                    expected: nv,
                }
                .into());
            }
            for b in row {
                flat.extend_from_slice(b);
            }
        }
        if let Some(index) = flat.iter().position(|v| !v.is_finite()) {
            return Err(ReparamError::NotFinite {
                index: index / 2,
                value: flat[index],
            });
        }
        let r = Self {
            knots_u,
            knots_v,
            nu,
            nv,
            coefficients: flat,
        };
        r.check_boundary()?;
        r.certify()?;
        Ok(r)
    }

    /// The identity `R(u, v) = (u, v)` with `nu x nv` coefficients of degree `(d, e)`.
    ///
    /// # Errors
    /// [`ReparamError::Geometry`] when a count does not exceed its degree.
    pub fn identity(degree: (usize, usize), n: (usize, usize)) -> Result<Self, ReparamError> {
        let cu = CurveReparam::identity(degree.0, n.0)?;
        let cv = CurveReparam::identity(degree.1, n.1)?;
        let coefficients: Vec<Vec<[f64; 2]>> = cu
            .coefficients()
            .iter()
            .map(|&bu| cv.coefficients().iter().map(|&bv| [bu, bv]).collect())
            .collect();
        Self::try_new(cu.knots.clone(), cv.knots.clone(), &coefficients)
    }

    /// Knots along u.
    pub fn knots_u(&self) -> &KnotVector {
        &self.knots_u
    }

    /// Knots along v.
    pub fn knots_v(&self) -> &KnotVector {
        &self.knots_v
    }

    /// Number of coefficients `(nu, nv)`.
    pub fn n_coefficients(&self) -> (usize, usize) {
        (self.nu, self.nv)
    }

    /// Coefficient `b_ij = (bu, bv)`.
    pub fn coefficient(&self, i: usize, j: usize) -> [f64; 2] {
        let k = 2 * (i * self.nv + j);
        [self.coefficients[k], self.coefficients[k + 1]]
    }

    /// Coefficients as `c[i][j] = [bu, bv]`.
    pub fn coefficients(&self) -> Vec<Vec<[f64; 2]>> {
        (0..self.nu)
            .map(|i| (0..self.nv).map(|j| self.coefficient(i, j)).collect())
            .collect()
    }

    /// `R(u, v)`.
    pub fn eval(&self, u: f64, v: f64) -> [f64; 2] {
        let (d, e) = (self.knots_u.degree(), self.knots_v.degree());
        let ((ua, ub), (va, vb)) = (self.knots_u.domain(), self.knots_v.domain());
        let (su, bu) = self.knots_u.basis(u.clamp(ua, ub));
        let (sv, bv) = self.knots_v.basis(v.clamp(va, vb));
        let mut out = [0.0; 2];
        for (a, &wa) in bu.iter().enumerate() {
            for (b, &wb) in bv.iter().enumerate() {
                let c = self.coefficient(su - d + a, sv - e + b);
                out[0] += wa * wb * c[0];
                out[1] += wa * wb * c[1];
            }
        }
        out
    }

    fn check_boundary(&self) -> Result<(), ReparamError> {
        let (nu, nv) = (self.nu, self.nv);
        let near = |x: f64, t: f64| (x - t).abs() <= END_TOLERANCE;
        for i in 0..nu {
            for j in 0..nv {
                let [bu, bv] = self.coefficient(i, j);
                let fail = |side| Err(ReparamError::Boundary { i, j, bu, bv, side });
                if i == 0 && !near(bu, 0.0) {
                    return fail("first u row needs bu = 0");
                }
                if i == nu - 1 && !near(bu, 1.0) {
                    return fail("last u row needs bu = 1");
                }
                if j == 0 && !near(bv, 0.0) {
                    return fail("first v column needs bv = 0");
                }
                if j == nv - 1 && !near(bv, 1.0) {
                    return fail("last v column needs bv = 1");
                }
            }
        }
        for &i in &[0, nu - 1] {
            for j in 1..nv {
                let (a, b) = (self.coefficient(i, j - 1), self.coefficient(i, j));
                if a[1] >= b[1] {
                    return Err(ReparamError::Boundary {
                        i,
                        j,
                        bu: b[0],
                        bv: b[1],
                        side: "bv must strictly increase along a u = 0 or u = 1 side",
                    });
                }
            }
        }
        for &j in &[0, nv - 1] {
            for i in 1..nu {
                let (a, b) = (self.coefficient(i - 1, j), self.coefficient(i, j));
                if a[0] >= b[0] {
                    return Err(ReparamError::Boundary {
                        i,
                        j,
                        bu: b[0],
                        bv: b[1],
                        side: "bu must strictly increase along a v = 0 or v = 1 side",
                    });
                }
            }
        }
        Ok(())
    }

    /// The Bezier patches of `det J` as `(u span, v span, degree, coefficients)`.
    fn jacobian_patches(&self) -> Vec<JacobianPatch> {
        let (d, e) = (self.knots_u.degree(), self.knots_v.degree());
        let surface = crate::BSplineSurface::from_flat(
            self.knots_u.clone(),
            self.knots_v.clone(),
            2,
            self.nu,
            self.nv,
            self.coefficients.clone(),
        )
        .expect("a validated reparameterization is a valid 2-D surface");
        let mut out = Vec::new();
        for patch in surface.bezier_patches() {
            let c = |i: usize, j: usize, k: usize| patch.control[(i * (e + 1) + j) * 2 + k];
            // Partial derivatives as Bernstein forms (scaled by the spans' lengths).
            let su = d as f64 / (patch.u.1 - patch.u.0);
            let sv = e as f64 / (patch.v.1 - patch.v.0);
            let mut du = [vec![0.0; d * (e + 1)], vec![0.0; d * (e + 1)]];
            let mut dv = [vec![0.0; (d + 1) * e], vec![0.0; (d + 1) * e]];
            for k in 0..2 {
                for i in 0..d {
                    for j in 0..=e {
                        du[k][i * (e + 1) + j] = su * (c(i + 1, j, k) - c(i, j, k));
                    }
                }
                for i in 0..=d {
                    for j in 0..e {
                        dv[k][i * e + j] = sv * (c(i, j + 1, k) - c(i, j, k));
                    }
                }
            }
            let a = bernstein::product_2d(&du[0], (d - 1, e), &dv[1], (d, e - 1));
            let b = bernstein::product_2d(&dv[0], (d, e - 1), &du[1], (d - 1, e));
            let det: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
            out.push((patch.u, patch.v, (2 * d - 1, 2 * e - 1), det));
        }
        out
    }

    /// Certifies `det J > 0` on the whole square (eq. 34) without sampling.
    ///
    /// # Errors
    /// [`ReparamError::NotBijective`] with the place where `det J <= 0` (a Bezier corner,
    /// where the coefficient is the value) or where certification gave up.
    pub fn certify(&self) -> Result<(), ReparamError> {
        for (us, vs, deg, det) in self.jacobian_patches() {
            let mut stack = vec![(us, vs, det, 0usize)];
            while let Some((us, vs, c, depth)) = stack.pop() {
                let (p, q) = deg;
                let corners = [
                    (0, 0, us.0, vs.0),
                    (0, q, us.0, vs.1),
                    (p, 0, us.1, vs.0),
                    (p, q, us.1, vs.1),
                ];
                for (i, j, u, v) in corners {
                    let value = c[i * (q + 1) + j];
                    if value <= 0.0 {
                        return Err(ReparamError::NotBijective {
                            detail: format!("det J = {value:e} at (u, v) = ({u:.6}, {v:.6})"),
                        });
                    }
                }
                if c.iter().all(|&x| x > 0.0) {
                    continue;
                }
                if depth == CERTIFICATE_DEPTH {
                    let min = c.iter().cloned().fold(f64::INFINITY, f64::min);
                    return Err(ReparamError::NotBijective {
                        detail: format!(
                            "could not certify det J > 0 on [{:.6}, {:.6}] x [{:.6}, {:.6}] (smallest Bernstein coefficient {min:e} after {depth} subdivisions)",
                            us.0, us.1, vs.0, vs.1
                        ),
                    });
                }
                let (um, vm) = (0.5 * (us.0 + us.1), 0.5 * (vs.0 + vs.1));
                let [ll, lh, hl, hh] = bernstein::split_2d(&c, deg);
                stack.push(((us.0, um), (vs.0, vm), ll, depth + 1));
                stack.push(((us.0, um), (vm, vs.1), lh, depth + 1));
                stack.push(((um, us.1), (vs.0, vm), hl, depth + 1));
                stack.push(((um, us.1), (vm, vs.1), hh, depth + 1));
            }
        }
        Ok(())
    }
}

impl SurfaceReparam {
    /// `R` as a 2-D B-spline surface (component 0 is `R_u`, 1 is `R_v`), for evaluation of
    /// its partial derivatives.
    pub fn as_surface(&self) -> crate::BSplineSurface {
        crate::BSplineSurface::from_flat(
            self.knots_u.clone(),
            self.knots_v.clone(),
            2,
            self.nu,
            self.nv,
            self.coefficients.clone(),
        )
        .expect("a validated reparameterization is a valid 2-D surface")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_and_slope_is_eval_with_derivative() {
        for degree in 1..=4 {
            let n = degree + 6;
            let mut k = vec![0.0; degree + 1];
            k.extend((1..n - degree).map(|j| (j as f64 / (n - degree) as f64).powf(1.7)));
            k.extend(vec![1.0; degree + 1]);
            let knots = KnotVector::try_new(degree, k).unwrap();
            let b: Vec<f64> = (0..n)
                .map(|i| (i as f64 / (n - 1) as f64).powi(2))
                .collect();
            let r = CurveReparam::try_new(knots, b).unwrap();
            for j in 0..=200 {
                let u = j as f64 / 200.0;
                let (v0, s0) = r.eval_with_derivative(u);
                let (v1, s1) = r.value_and_slope(u);
                assert!(
                    (v0 - v1).abs() < 1e-15 && (s0 - s1).abs() < 1e-13 * s0.abs().max(1.0),
                    "degree {degree}, u {u}: ({v0}, {s0}) vs ({v1}, {s1})"
                );
            }
        }
    }
}
