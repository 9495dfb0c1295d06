//! Validated clamped knot vectors and the B-spline basis on them.
//!
//! A knot vector `U = {u_0, ..., u_{n+p+1}}` of degree `p` defines `n + 1` B-spline basis
//! functions `N_{i,p}(u)` by the Cox-de Boor recursion (the paper's eq. 31 uses them for the
//! reparameterization functions, eq. 15 and 21 for the shapes). splinessm works with *clamped*
//! knot vectors only: the first and the last `p + 1` knots are equal, so that a curve starts
//! at its first control point and ends at its last, and every span is a Bezier piece after
//! knot insertion.
//!
//! [`KnotVector::try_new`] never repairs input: knots that are not finite, decrease, repeat
//! more than `p + 1` times, or are not clamped are refused with an error that carries the
//! offending numbers.

use crate::error::KnotError;

/// Scratch space of [`KnotVector::basis_derivatives_into`], reused between calls.
#[derive(Debug, Clone, Default)]
pub struct BasisWork {
    ndu: Vec<f64>,
    left: Vec<f64>,
    right: Vec<f64>,
    a: Vec<f64>,
}

/// A clamped, non-decreasing knot vector of a given degree, with every invariant checked.
///
/// Invariants: `degree >= 1`; every knot finite; knots non-decreasing; no interior value
/// repeated more than `degree` times (so the shape is continuous) and no end value more than
/// `degree + 1` times; the first and last `degree + 1` knots equal (clamped); the
/// domain `[u_0, u_last]` has positive length.
#[derive(Debug, Clone, PartialEq)]
pub struct KnotVector {
    degree: usize,
    knots: Vec<f64>,
}

impl KnotVector {
    /// Checks `knots` for degree `degree` and wraps them.
    ///
    /// ```
    /// use splinessm_geometry::{KnotError, KnotVector};
    /// let knots = KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]).unwrap();
    /// assert_eq!((knots.degree(), knots.n_basis(), knots.domain()), (2, 4, (0.0, 1.0)));
    /// assert_eq!(knots.breakpoints(), vec![0.0, 0.5, 1.0]);
    /// // Decreasing knots are refused with the offending values, never repaired.
    /// let err = KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 0.6, 0.4, 1.0, 1.0, 1.0]).unwrap_err();
    /// assert_eq!(err, KnotError::Decreasing { index: 4, previous: 0.6, value: 0.4 });
    /// // An interior knot repeated more than p times would break continuity.
    /// let err = KnotVector::try_new(1, vec![0.0, 0.0, 0.5, 0.5, 1.0, 1.0]).unwrap_err();
    /// assert!(matches!(err, KnotError::Multiplicity { multiplicity: 2, max: 1, interior: true, .. }));
    /// ```
    ///
    /// # Errors
    /// [`KnotError`] naming the first violated invariant and the values that violate it.
    pub fn try_new(degree: usize, knots: Vec<f64>) -> Result<Self, KnotError> {
        if degree == 0 {
            return Err(KnotError::ZeroDegree);
        }
        let min = 2 * (degree + 1);
        if knots.len() < min {
            return Err(KnotError::TooFew {
                len: knots.len(),
                degree,
                min,
            });
        }
        for (index, &value) in knots.iter().enumerate() {
            if !value.is_finite() {
                return Err(KnotError::NotFinite { index, value });
            }
        }
        for index in 1..knots.len() {
            if knots[index] < knots[index - 1] {
                return Err(KnotError::Decreasing {
                    index,
                    previous: knots[index - 1],
                    value: knots[index],
                });
            }
        }
        // Non-decreasing knots with an empty domain are all equal: say so, rather than
        // report the one run of them as an end multiplicity above p + 1.
        let last = knots.len() - 1;
        if knots[0] >= knots[last] {
            return Err(KnotError::EmptyDomain {
                start: knots[0],
                end: knots[last],
            });
        }
        let mut start = 0;
        while start < knots.len() {
            let mut end = start + 1;
            while end < knots.len() && knots[end] == knots[start] {
                end += 1;
            }
            // Interior knots: at most p (the shape stays continuous); ends: p + 1.
            let interior = start > 0 && end < knots.len();
            let max = if interior { degree } else { degree + 1 };
            if end - start > max {
                return Err(KnotError::Multiplicity {
                    value: knots[start],
                    multiplicity: end - start,
                    max,
                    interior,
                });
            }
            start = end;
        }
        let first_clamped = knots[..=degree].iter().all(|&k| k == knots[0]);
        let last_clamped = knots[last - degree..].iter().all(|&k| k == knots[last]);
        if !first_clamped || !last_clamped {
            return Err(KnotError::NotClamped {
                degree,
                start: knots[..=degree].to_vec(),
                end: knots[last - degree..].to_vec(),
            });
        }
        Ok(Self { degree, knots })
    }

    /// A clamped knot vector on `[0, 1]` with `n_basis` basis functions of degree `degree`
    /// and uniformly spaced simple interior knots `i / (n_basis - degree)`.
    ///
    /// ```
    /// use splinessm_geometry::KnotVector;
    /// let knots = KnotVector::uniform(3, 6).unwrap();
    /// assert_eq!(knots.knots(), &[0.0, 0.0, 0.0, 0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0, 1.0, 1.0, 1.0]);
    /// // The basis is a partition of unity: the p + 1 nonzero functions sum to 1.
    /// let (span, basis) = knots.basis(0.4);
    /// assert_eq!(span, 4);
    /// assert!((basis.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    /// assert!(KnotVector::uniform(3, 3).is_err());
    /// ```
    ///
    /// # Errors
    /// [`KnotError::TooFew`] when `n_basis <= degree`, [`KnotError::ZeroDegree`] for degree 0.
    pub fn uniform(degree: usize, n_basis: usize) -> Result<Self, KnotError> {
        if degree == 0 {
            return Err(KnotError::ZeroDegree);
        }
        if n_basis < degree + 1 {
            return Err(KnotError::TooFew {
                len: n_basis + degree + 1,
                degree,
                min: 2 * (degree + 1),
            });
        }
        let spans = n_basis - degree;
        let mut knots = vec![0.0; degree + 1];
        knots.extend((1..spans).map(|i| i as f64 / spans as f64));
        knots.extend(std::iter::repeat_n(1.0, degree + 1));
        Self::try_new(degree, knots)
    }

    /// The degree `p`.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// All knots `u_0, ..., u_{n+p+1}`.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The number of basis functions `n + 1 = len - p - 1`, i.e. of control points.
    pub fn n_basis(&self) -> usize {
        self.knots.len() - self.degree - 1
    }

    /// The Greville abscissae `xi_i = (u_{i+1} + ... + u_{i+p}) / p`, one per basis function:
    /// the coefficients of the identity (`sum_i xi_i N_{i,p}(u) = u`), and the points where
    /// Schoenberg's variation-diminishing spline samples a function. For degree 0, the
    /// midpoints of the spans.
    ///
    /// ```
    /// use splinessm_geometry::KnotVector;
    /// let k = KnotVector::uniform(2, 4).unwrap(); // 0 0 0 0.5 1 1 1
    /// assert_eq!(k.greville(), vec![0.0, 0.25, 0.75, 1.0]);
    /// ```
    pub fn greville(&self) -> Vec<f64> {
        let p = self.degree;
        let k = &self.knots;
        (0..self.n_basis())
            .map(|i| {
                if p == 0 {
                    0.5 * (k[i] + k[i + 1])
                } else {
                    k[i + 1..=i + p].iter().sum::<f64>() / p as f64
                }
            })
            .collect()
    }

    /// The parameter domain `[u_p, u_{n+1}]`, which is `[u_0, u_last]` for clamped knots.
    pub fn domain(&self) -> (f64, f64) {
        (self.knots[0], self.knots[self.knots.len() - 1])
    }

    /// The same knots mapped affinely onto `[0, 1]`. The basis functions are composed with
    /// the same affine map, so a curve keeps its geometry; only its parameter is rescaled.
    pub fn to_unit_domain(&self) -> Self {
        let (a, b) = self.domain();
        if a == 0.0 && b == 1.0 {
            return self.clone();
        }
        let last = self.knots.len() - 1;
        let knots = self
            .knots
            .iter()
            .enumerate()
            .map(|(i, &k)| {
                if i <= self.degree {
                    0.0
                } else if i >= last - self.degree {
                    1.0
                } else {
                    ((k - a) / (b - a)).clamp(0.0, 1.0)
                }
            })
            .collect();
        Self {
            degree: self.degree,
            knots,
        }
    }

    /// The distinct knot values (breakpoints) `u_0 = x_0 < x_1 < ... < x_m = u_last`, ends
    /// included (`0` and `1` on the unit domain).
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut out: Vec<f64> = Vec::new();
        for &k in &self.knots {
            if out.last() != Some(&k) {
                out.push(k);
            }
        }
        out
    }

    /// The multiplicity of the knot value `u` (0 when `u` is not a knot).
    pub fn multiplicity(&self, u: f64) -> usize {
        self.knots.iter().filter(|&&k| k == u).count()
    }

    /// The index `i` of the non-empty span `[u_i, u_{i+1})` that holds `u` (The NURBS Book,
    /// algorithm A2.1). `u` outside the domain is clamped to it; `u` equal to the last knot
    /// belongs to the last non-empty span; NaN gets the first span.
    pub fn find_span(&self, u: f64) -> usize {
        let p = self.degree;
        let n = self.n_basis() - 1;
        if u >= self.knots[n + 1] {
            return n;
        }
        // NaN gets the first span (whose basis then evaluates to NaN), not the invalid
        // index `p - 1` the search below would give it.
        if u <= self.knots[p] || u.is_nan() {
            return p;
        }
        // Largest i in [p, n] with knots[i] <= u: binary search on the sorted slice.
        let upper = self.knots[p..=n + 1].partition_point(|&k| k <= u);
        p + upper - 1
    }

    /// Values of the `p + 1` basis functions that are nonzero on span `span` at `u`,
    /// `N_{span-p,p}(u), ..., N_{span,p}(u)`, written into `out` (The NURBS Book, A2.2).
    ///
    /// # Panics
    /// When `out.len() != p + 1` or `span` is not a valid span index (programming errors).
    pub fn basis_into(&self, span: usize, u: f64, out: &mut [f64]) {
        let p = self.degree;
        assert_eq!(out.len(), p + 1, "basis_into needs p + 1 outputs");
        let mut left = vec![0.0; p + 1];
        let mut right = vec![0.0; p + 1];
        out[0] = 1.0;
        for j in 1..=p {
            left[j] = u - self.knots[span + 1 - j];
            right[j] = self.knots[span + j] - u;
            let mut saved = 0.0;
            for r in 0..j {
                // Ratios first: at a knot one of them is exactly 0 and the other exactly 1,
                // so the basis is exact there (a clamped curve interpolates its ends).
                let den = right[r + 1] + left[j - r];
                let value = out[r];
                out[r] = saved + value * (right[r + 1] / den);
                saved = value * (left[j - r] / den);
            }
            out[j] = saved;
        }
    }

    /// The nonzero basis functions at `u` and their span: `(span, [N_{span-p}, ..., N_span])`.
    pub fn basis(&self, u: f64) -> (usize, Vec<f64>) {
        let span = self.find_span(u);
        let mut out = vec![0.0; self.degree + 1];
        self.basis_into(span, u, &mut out);
        (span, out)
    }

    /// Derivatives of orders `0..=order` of the `p + 1` nonzero basis functions on `span`
    /// at `u` (The NURBS Book, A2.3). Row `k` of the result holds the `k`-th derivatives
    /// `N^(k)_{span-p,p}(u), ..., N^(k)_{span,p}(u)`; rows past `p` are zero.
    pub fn basis_derivatives(&self, span: usize, u: f64, order: usize) -> Vec<Vec<f64>> {
        let p = self.degree;
        let mut flat = vec![0.0; (order + 1) * (p + 1)];
        let mut work = BasisWork::default();
        self.basis_derivatives_into(span, u, order, &mut work, &mut flat);
        flat.chunks(p + 1).map(<[f64]>::to_vec).collect()
    }

    /// [`KnotVector::basis_derivatives`] written into `out` (`(order + 1) (p + 1)` numbers,
    /// row `k` at `k (p + 1)`), with the scratch space `work` (grown once, then reused):
    /// no allocation in a loop over many points.
    ///
    /// # Panics
    /// If `out` is shorter than `(order + 1) (p + 1)`.
    pub fn basis_derivatives_into(
        &self,
        span: usize,
        u: f64,
        order: usize,
        work: &mut BasisWork,
        out: &mut [f64],
    ) {
        let p = self.degree;
        let w = p + 1;
        work.ndu.clear();
        work.ndu.resize(w * w, 0.0);
        work.left.clear();
        work.left.resize(w, 0.0);
        work.right.clear();
        work.right.resize(w, 0.0);
        work.a.clear();
        work.a.resize(2 * w, 0.0);
        let BasisWork {
            ndu,
            left,
            right,
            a,
        } = work;
        let at = |i: usize, j: usize| i * w + j;
        ndu[0] = 1.0;
        for j in 1..=p {
            left[j] = u - self.knots[span + 1 - j];
            right[j] = self.knots[span + j] - u;
            let mut saved = 0.0;
            for r in 0..j {
                // Lower triangle: knot differences; upper triangle: basis functions.
                ndu[at(j, r)] = right[r + 1] + left[j - r];
                // As in `basis_into`: ratios first, exact at knots.
                let value = ndu[at(r, j - 1)];
                ndu[at(r, j)] = saved + value * (right[r + 1] / ndu[at(j, r)]);
                saved = value * (left[j - r] / ndu[at(j, r)]);
            }
            ndu[at(j, j)] = saved;
        }
        let ders = &mut out[..(order + 1) * w];
        ders.iter_mut().for_each(|x| *x = 0.0);
        for j in 0..=p {
            ders[j] = ndu[at(j, p)];
        }
        let top = order.min(p);
        for r in 0..=p {
            let (mut s1, mut s2) = (0usize, w);
            a[0] = 1.0;
            for k in 1..=top {
                let mut d = 0.0;
                let rk = r as isize - k as isize;
                let pk = p - k;
                if r >= k {
                    a[s2] = a[s1] / ndu[at(pk + 1, rk as usize)];
                    d = a[s2] * ndu[at(rk as usize, pk)];
                }
                let j1 = if rk >= -1 { 1 } else { (-rk) as usize };
                let j2 = if (r as isize - 1) <= pk as isize {
                    k - 1
                } else {
                    p - r
                };
                for j in j1..=j2 {
                    let idx = (rk + j as isize) as usize;
                    a[s2 + j] = (a[s1 + j] - a[s1 + j - 1]) / ndu[at(pk + 1, idx)];
                    d += a[s2 + j] * ndu[at(idx, pk)];
                }
                if r <= pk {
                    a[s2 + k] = -a[s1 + k - 1] / ndu[at(pk + 1, r)];
                    d += a[s2 + k] * ndu[at(r, pk)];
                }
                ders[k * w + r] = d;
                std::mem::swap(&mut s1, &mut s2);
            }
        }
        let mut factor = p as f64;
        for k in 1..=top {
            for value in ders[k * w..(k + 1) * w].iter_mut() {
                *value *= factor;
            }
            factor *= (p - k) as f64;
        }
    }
}
