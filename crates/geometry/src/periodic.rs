//! Closed (periodic) B-spline curves and their periodic reparameterizations.
//!
//! A periodic knot vector of degree `p` is given by the breakpoints of one period,
//! `0 = t_0 < t_1 <= ... <= t_{n-1} < t_n = 1`, extended periodically (`t_{k+n} = t_k + 1`).
//! On it live `n` distinct basis functions `N_j`, `j = 0..n`, where `N_j` is the degree-`p`
//! B-spline on `t_j, ..., t_{j+p+1}` (its support starts at `t_j`), taken modulo the period.
//! A closed curve is `C(u) = sum_j P_{j mod n} N_j(u)`: `C(u + 1) = C(u)`, and `C` is
//! `C^(p-m)` at a knot of multiplicity `m`, `u = 0` included (where `m = 1`).
//!
//! On one period a closed curve is a chain of polynomial pieces, so it equals a clamped open
//! B-spline on `[0, 1]` with the same interior knots ([`ClosedCurve::to_open`], computed by
//! knot insertion at `0` and `1` on the unwrapped knot vector). That open form gives the
//! Bezier pieces of the analytic covariance (eq. 18-22), evaluation and derivatives of any
//! order; [`ClosedCurve::insert_knot`] inserts knots periodically.
//!
//! A closed curve's reparameterization ([`ClosedReparam`]) is
//! `R(u) = u + sigma + sum_j c_j M_j(u)` with `M_j` the periodic B-splines of its own knots:
//! `R(u + 1) = R(u) + 1`, and the shape is sampled at `C(R(u) mod 1)`. `R'(u) > 0` is
//! certified by the Bernstein coefficients of `R'` on every span, not by sampling.

use thiserror::Error;

use crate::curve::BSplineCurve;
use crate::error::GeometryError;
use crate::knot::KnotVector;

/// Why periodic knots, a closed curve or a periodic reparameterization were refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PeriodicError {
    /// Degree 0.
    #[error("degree must be at least 1, got 0")]
    ZeroDegree,
    /// Fewer than two breakpoints.
    #[error("{len} knots are too few: the knots of one period are 0 = t_0 < ... < t_n = 1, at least [0, 1]")]
    TooFew {
        /// Number of knots given.
        len: usize,
    },
    /// A knot is NaN or infinite.
    #[error("knot {index} is not a finite number ({value})")]
    NotFinite {
        /// Position in the knots.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The first knot is not 0 or the last is not 1.
    #[error("the knots of one period run from 0 to 1, got {start} ... {end}")]
    NotUnitPeriod {
        /// First knot.
        start: f64,
        /// Last knot.
        end: f64,
    },
    /// `t_index < t_{index-1}`.
    #[error("knots decrease at index {index}: {previous} is followed by {value}")]
    Decreasing {
        /// Position of the smaller knot.
        index: usize,
        /// The knot before it.
        previous: f64,
        /// The knot itself.
        value: f64,
    },
    /// 0 (the same knot as 1) is repeated: `t_1 = 0` or `t_{n-1} = 1`.
    #[error("the period's start 0 (the same knot as 1) must be a simple knot: 0 = t_0 < t_1 and t_(n-1) < t_n = 1")]
    RepeatedStart,
    /// An interior knot repeated more than `p` times.
    #[error("knot {value} is repeated {multiplicity} times, more than the degree {max}")]
    Multiplicity {
        /// The repeated value.
        value: f64,
        /// How often it occurs.
        multiplicity: usize,
        /// The degree.
        max: usize,
    },
    /// Fewer than `p + 1` control points (coefficients).
    #[error("{n_control} control points are too few for a closed curve of degree {degree}: it needs at least {}", degree + 1)]
    TooFewControl {
        /// Number of control points given.
        n_control: usize,
        /// Degree.
        degree: usize,
    },
    /// The number of control points is not the number of knot intervals of one period.
    #[error("{n_control} control points do not fit {len} knots of one period: a closed curve has as many control points as knot intervals ({expected})")]
    CountMismatch {
        /// Number of control points.
        n_control: usize,
        /// Number of knots.
        len: usize,
        /// `len - 1`.
        expected: usize,
    },
    /// Control points (coordinates) refused by the curve checks.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// The shift of a reparameterization is not finite.
    #[error("the shift is not a finite number ({0})")]
    Shift(f64),
    /// A coefficient of a reparameterization is not finite.
    #[error("coefficient {index} is not a finite number ({value})")]
    NotFiniteCoefficient {
        /// Position.
        index: usize,
        /// The value.
        value: f64,
    },
    /// `R'` is not certified positive: a Bernstein coefficient of `R'` is not positive.
    #[error("R is not increasing: R' has the Bernstein coefficient {value} on the span [{start}, {end}] (every one must be positive)")]
    NotMonotone {
        /// Span start.
        start: f64,
        /// Span end.
        end: f64,
        /// The smallest Bernstein coefficient of `R'` on it.
        value: f64,
    },
    /// A knot to insert is not strictly inside the period.
    #[error("knot {0} is not strictly inside the period (0, 1)")]
    OutsidePeriod(f64),
    /// Inserting would exceed multiplicity `p`.
    #[error("inserting knot {value} {times} more time(s) would exceed multiplicity {max}")]
    TooManyInsertions {
        /// The knot.
        value: f64,
        /// Insertions asked.
        times: usize,
        /// The degree.
        max: usize,
    },
}

/// The validated knots of one period of a periodic B-spline basis of degree `p`:
/// `0 = t_0 < t_1 <= ... <= t_{n-1} < t_n = 1`, interior multiplicity at most `p`.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicKnots {
    degree: usize,
    knots: Vec<f64>,
}

impl PeriodicKnots {
    /// Checks the knots `t_0, ..., t_n` of one period for degree `degree`.
    ///
    /// ```
    /// use splinessm_geometry::{PeriodicError, PeriodicKnots};
    /// let k = PeriodicKnots::try_new(3, vec![0.0, 0.25, 0.5, 0.75, 1.0]).unwrap();
    /// assert_eq!((k.degree(), k.n_basis()), (3, 4));
    /// // t_{k+n} = t_k + 1 and t_{k-n} = t_k - 1.
    /// assert_eq!((k.extended(5), k.extended(-1)), (1.25, -0.25));
    /// let err = PeriodicKnots::try_new(2, vec![0.0, 0.5, 0.9]).unwrap_err();
    /// assert_eq!(err, PeriodicError::NotUnitPeriod { start: 0.0, end: 0.9 });
    /// ```
    ///
    /// # Errors
    /// [`PeriodicError`] naming the first violated invariant and its values.
    pub fn try_new(degree: usize, knots: Vec<f64>) -> Result<Self, PeriodicError> {
        if degree == 0 {
            return Err(PeriodicError::ZeroDegree);
        }
        if knots.len() < 2 {
            return Err(PeriodicError::TooFew { len: knots.len() });
        }
        if let Some((index, &value)) = knots.iter().enumerate().find(|(_, k)| !k.is_finite()) {
            return Err(PeriodicError::NotFinite { index, value });
        }
        let last = knots.len() - 1;
        if knots[0] != 0.0 || knots[last] != 1.0 {
            return Err(PeriodicError::NotUnitPeriod {
                start: knots[0],
                end: knots[last],
            });
        }
        for index in 1..knots.len() {
            if knots[index] < knots[index - 1] {
                return Err(PeriodicError::Decreasing {
                    index,
                    previous: knots[index - 1],
                    value: knots[index],
                });
            }
        }
        if knots[1] == 0.0 || knots[last - 1] == 1.0 {
            return Err(PeriodicError::RepeatedStart);
        }
        let mut start = 1;
        while start < last {
            let mut end = start + 1;
            while end < last && knots[end] == knots[start] {
                end += 1;
            }
            if end - start > degree {
                return Err(PeriodicError::Multiplicity {
                    value: knots[start],
                    multiplicity: end - start,
                    max: degree,
                });
            }
            start = end;
        }
        Ok(Self { degree, knots })
    }

    /// Uniform periodic knots `i / n`, `i = 0..=n`, for `n` basis functions of degree
    /// `degree`.
    ///
    /// # Errors
    /// [`PeriodicError::TooFewControl`] when `n <= degree`, [`PeriodicError::ZeroDegree`].
    pub fn uniform(degree: usize, n: usize) -> Result<Self, PeriodicError> {
        if degree == 0 {
            return Err(PeriodicError::ZeroDegree);
        }
        if n < degree + 1 {
            return Err(PeriodicError::TooFewControl {
                n_control: n,
                degree,
            });
        }
        let knots = (0..=n).map(|i| i as f64 / n as f64).collect();
        Self::try_new(degree, knots)
    }

    /// Degree `p`.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The knots of one period, `t_0 = 0, ..., t_n = 1`.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Number of distinct basis functions (and of control points), `n`.
    pub fn n_basis(&self) -> usize {
        self.knots.len() - 1
    }

    /// The periodically extended knot `t_k` (`t_{k+n} = t_k + 1`), any integer `k`.
    pub fn extended(&self, k: isize) -> f64 {
        let n = self.n_basis() as isize;
        let (q, r) = (k.div_euclid(n), k.rem_euclid(n));
        self.knots[r as usize] + q as f64
    }

    /// The nonzero periodic basis functions at `u` (taken modulo 1) and their span.
    ///
    /// With `u` in span `k` (`t_k <= u < t_{k+1}`, `k` in `0..n`; zero-length spans are
    /// skipped, as in a clamped knot vector's span search), the result is
    /// `(k, [N_{k-p}(u), ..., N_k(u)])`: the `p + 1` B-splines of degree `p` on the
    /// periodically extended knots whose support holds `u` (Cox-de Boor, The NURBS Book
    /// A2.2). Basis function `j` (possibly negative) belongs to control point
    /// `j.rem_euclid(n)`, so that `C(u) = sum_r P_{(k-p+r) mod n} N_{k-p+r}(u)`. The values
    /// are non-negative and sum to 1; a NaN `u` gets span 0 and NaN values.
    ///
    /// ```
    /// use splinessm_geometry::{ClosedCurve, PeriodicKnots};
    /// let knots = PeriodicKnots::uniform(2, 4).unwrap();
    /// // u = 1.125 is u = 0.125, in span 0: N_{-2}, N_{-1}, N_0 (control points 2, 3, 0).
    /// let (span, values) = knots.basis(1.125);
    /// assert_eq!(span, 0);
    /// assert!((values.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    /// let pts = [vec![1.0, 1.0], vec![-1.0, 1.0], vec![-1.0, -1.0], vec![1.0, -1.0]];
    /// let curve = ClosedCurve::try_new(knots.clone(), &pts).unwrap();
    /// let n = knots.n_basis() as isize;
    /// let mut point = [0.0; 2];
    /// for (r, v) in values.iter().enumerate() {
    ///     let j = (span as isize - 2 + r as isize).rem_euclid(n) as usize;
    ///     point[0] += v * pts[j][0];
    ///     point[1] += v * pts[j][1];
    /// }
    /// let c = curve.point(0.125);
    /// assert!((point[0] - c[0]).abs() < 1e-15 && (point[1] - c[1]).abs() < 1e-15);
    /// ```
    pub fn basis(&self, u: f64) -> (usize, Vec<f64>) {
        let p = self.degree;
        let n = self.n_basis();
        let mut u = u.rem_euclid(1.0);
        // rem_euclid of a tiny negative number rounds up to 1, the start of the next period.
        if u >= 1.0 {
            u = 0.0;
        }
        // Largest k in 0..n with t_k <= u (t_0 = 0 <= u < 1 = t_n); NaN gets span 0.
        let k = self.knots[..n]
            .partition_point(|&t| t <= u)
            .saturating_sub(1);
        let t = |i: isize| self.extended(i);
        let k_i = k as isize;
        let mut out = vec![0.0; p + 1];
        let mut left = vec![0.0; p + 1];
        let mut right = vec![0.0; p + 1];
        out[0] = 1.0;
        for j in 1..=p {
            left[j] = u - t(k_i + 1 - j as isize);
            right[j] = t(k_i + j as isize) - u;
            let mut saved = 0.0;
            for r in 0..j {
                let den = right[r + 1] + left[j - r];
                let value = out[r];
                out[r] = saved + value * (right[r + 1] / den);
                saved = value * (left[j - r] / den);
            }
            out[j] = saved;
        }
        (k, out)
    }

    /// The distinct knot values of one period, `0` and `1` included.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut b = self.knots.clone();
        b.dedup();
        b
    }

    /// The multiplicity of `u` (taken modulo 1) as a knot of the periodic vector.
    pub fn multiplicity(&self, u: f64) -> usize {
        let u = u.rem_euclid(1.0);
        self.knots[..self.n_basis()]
            .iter()
            .filter(|&&k| k == u)
            .count()
    }

    /// The clamped knot vector on `[0, 1]` with the same interior knots:
    /// `[0; p+1], t_1, ..., t_{n-1}, [1; p+1]` (that of [`ClosedCurve::to_open`]).
    pub fn to_clamped(&self) -> KnotVector {
        let p = self.degree;
        let n = self.n_basis();
        let mut k = vec![0.0; p + 1];
        k.extend_from_slice(&self.knots[1..n]);
        k.extend(std::iter::repeat_n(1.0, p + 1));
        KnotVector::try_new(p, k).expect("periodic knots give valid clamped knots")
    }

    /// The same knots with `values` (inside `(0, 1)`) inserted, sorted.
    fn with(&self, values: &[f64]) -> Vec<f64> {
        let mut k = self.knots.clone();
        k.extend_from_slice(values);
        k.sort_by(f64::total_cmp);
        k
    }
}

/// One insertion of `u` into an (unclamped, non-decreasing) knot vector `knots` with
/// control points `ctrl` (Boehm; The NURBS Book A5.1 with r = 1). `u` must have `p` knots
/// on each side of its span.
fn insert_raw(p: usize, knots: &mut Vec<f64>, ctrl: &mut Vec<f64>, dim: usize, u: f64) {
    // Span k: knots[k] <= u < knots[k + 1].
    let k = knots.partition_point(|&t| t <= u) - 1;
    let s = knots[..=k].iter().rev().take_while(|&&t| t == u).count();
    let mut new = Vec::with_capacity(ctrl.len() + dim);
    let n_ctrl = ctrl.len() / dim;
    for i in 0..=n_ctrl {
        if i + p <= k {
            new.extend_from_slice(&ctrl[i * dim..(i + 1) * dim]);
        } else if i >= k + 1 - s {
            new.extend_from_slice(&ctrl[(i - 1) * dim..i * dim]);
        } else {
            let a = (u - knots[i]) / (knots[i + p] - knots[i]);
            for c in 0..dim {
                new.push(a * ctrl[i * dim + c] + (1.0 - a) * ctrl[(i - 1) * dim + c]);
            }
        }
    }
    knots.insert(k + 1, u);
    *ctrl = new;
}

/// A closed B-spline curve `C(u) = sum_j P_{j mod n} N_j(u)` on periodic knots, in any
/// dimension, with its open clamped form on one period.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedCurve {
    knots: PeriodicKnots,
    dim: usize,
    control: Vec<f64>,
    open: BSplineCurve,
}

impl ClosedCurve {
    /// A closed curve from its knots and `n` control points (each of `dim` coordinates).
    ///
    /// ```
    /// use splinessm_geometry::{ClosedCurve, PeriodicKnots};
    /// // A periodic quadratic on four uniform spans through the mid-points of a square's sides.
    /// let knots = PeriodicKnots::uniform(2, 4).unwrap();
    /// let sq = [vec![1.0, 1.0], vec![-1.0, 1.0], vec![-1.0, -1.0], vec![1.0, -1.0]];
    /// let c = ClosedCurve::try_new(knots, &sq).unwrap();
    /// let a = c.point(0.0);
    /// let b = c.point(1.0);
    /// assert!((a[0] - b[0]).abs() < 1e-15 && (a[1] - b[1]).abs() < 1e-15);
    /// // At u = 0 the curve is the mid-point of P_{n-2} P_{n-1} (the basis starting at t_{-2}, t_{-1}).
    /// assert!((a[0] - 0.0).abs() < 1e-15 && (a[1] + 1.0).abs() < 1e-15);
    /// ```
    ///
    /// # Errors
    /// [`PeriodicError`] for fewer than `p + 1` points, a count other than `n`, or points
    /// the curve checks refuse (ragged, not finite).
    pub fn try_new(
        knots: PeriodicKnots,
        control_points: &[Vec<f64>],
    ) -> Result<Self, PeriodicError> {
        let dim = control_points.first().map_or(0, Vec::len);
        if dim == 0 {
            return Err(GeometryError::Empty(
                "a curve needs at least one control point of dimension >= 1",
            )
            .into());
        }
        let mut flat = Vec::with_capacity(control_points.len() * dim);
        for (index, p) in control_points.iter().enumerate() {
            if p.len() != dim {
                return Err(GeometryError::Ragged {
                    index,
                    len: p.len(),
                    expected: dim,
                }
                .into());
            }
            flat.extend_from_slice(p);
        }
        Self::from_flat(knots, dim, flat)
    }

    /// A closed curve from flat control coordinates (`n * dim` numbers).
    ///
    /// # Errors
    /// As [`ClosedCurve::try_new`].
    pub fn from_flat(
        knots: PeriodicKnots,
        dim: usize,
        control: Vec<f64>,
    ) -> Result<Self, PeriodicError> {
        if dim == 0 || control.is_empty() {
            return Err(GeometryError::Empty(
                "a curve needs at least one control point of dimension >= 1",
            )
            .into());
        }
        if control.len() / dim * dim != control.len() {
            return Err(GeometryError::Ragged {
                index: control.len() / dim,
                len: control.len() % dim,
                expected: dim,
            }
            .into());
        }
        for (i, &x) in control.iter().enumerate() {
            if !x.is_finite() {
                return Err(GeometryError::NotFinite {
                    index: i / dim,
                    coordinate: i % dim,
                    value: x,
                }
                .into());
            }
        }
        let n_control = control.len() / dim;
        let p = knots.degree();
        if n_control < p + 1 {
            return Err(PeriodicError::TooFewControl {
                n_control,
                degree: p,
            });
        }
        if n_control != knots.n_basis() {
            return Err(PeriodicError::CountMismatch {
                n_control,
                len: knots.knots().len(),
                expected: knots.n_basis(),
            });
        }
        let open = open_form(&knots, dim, &control)?;
        Ok(Self {
            knots,
            dim,
            control,
            open,
        })
    }

    /// The knots of one period.
    pub fn knots(&self) -> &PeriodicKnots {
        &self.knots
    }

    /// Degree `p`.
    pub fn degree(&self) -> usize {
        self.knots.degree()
    }

    /// Spatial dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of control points `n`.
    pub fn n_control(&self) -> usize {
        self.control.len() / self.dim
    }

    /// The control points, flat (`control[j * dim + c]`).
    pub fn control_flat(&self) -> &[f64] {
        &self.control
    }

    /// The control points, one `Vec` each.
    pub fn control_points(&self) -> Vec<Vec<f64>> {
        self.control.chunks(self.dim).map(<[f64]>::to_vec).collect()
    }

    /// The clamped open B-spline on `[0, 1]` equal to this curve on one period (knots
    /// [`PeriodicKnots::to_clamped`], `n + p` control points): the first and last control
    /// points are both `C(0)`.
    pub fn to_open(&self) -> &BSplineCurve {
        &self.open
    }

    /// The point `C(u)` for any real `u` (periodic).
    pub fn point(&self, u: f64) -> Vec<f64> {
        self.open.point(u.rem_euclid(1.0))
    }

    /// The derivatives `C^(k)(u)`, `k = 0..=order`, for any real `u` (periodic; at a knot
    /// of multiplicity `m` those above order `p - m` are the right-hand ones).
    pub fn derivatives(&self, u: f64, order: usize) -> Vec<Vec<f64>> {
        self.open.derivatives(u.rem_euclid(1.0), order)
    }

    /// The Bezier pieces of one period, one per non-empty knot span, in order.
    pub fn bezier_pieces(&self) -> Vec<crate::BezierCurve> {
        self.open.bezier_pieces()
    }

    /// The same curve with the knots `values` (each strictly inside `(0, 1)`) inserted
    /// periodically (Boehm's rule on the periodic control polygon). The geometry is
    /// unchanged; the start point `u = 0` stays where it was.
    ///
    /// ```
    /// use splinessm_geometry::{ClosedCurve, PeriodicKnots};
    /// let knots = PeriodicKnots::uniform(3, 5).unwrap();
    /// let pts: Vec<Vec<f64>> = (0..5).map(|i| vec![(i as f64).cos(), (i * i) as f64]).collect();
    /// let c = ClosedCurve::try_new(knots, &pts).unwrap();
    /// let fine = c.refine(&[0.1, 0.5, 0.5]).unwrap();
    /// assert_eq!(fine.n_control(), 8);
    /// let (a, b) = (c.point(0.37), fine.point(0.37));
    /// assert!((a[0] - b[0]).abs() < 1e-14 && (a[1] - b[1]).abs() < 1e-14);
    /// ```
    ///
    /// # Errors
    /// [`PeriodicError::OutsidePeriod`] for a knot not in `(0, 1)`,
    /// [`PeriodicError::TooManyInsertions`] for a multiplicity above `p`.
    pub fn refine(&self, values: &[f64]) -> Result<Self, PeriodicError> {
        let p = self.degree();
        for &v in values {
            if v.is_nan() || v <= 0.0 || v >= 1.0 {
                return Err(PeriodicError::OutsidePeriod(v));
            }
            let times = values.iter().filter(|&&w| w == v).count();
            let have = self.knots.multiplicity(v);
            if have + times > p {
                return Err(PeriodicError::TooManyInsertions {
                    value: v,
                    times,
                    max: p,
                });
            }
        }
        let mut curve = self.clone();
        for &v in values {
            curve = curve.insert_once(v)?;
        }
        Ok(curve)
    }

    /// The same curve with knot `u` in `(0, 1)` inserted `times` times.
    ///
    /// # Errors
    /// As [`ClosedCurve::refine`].
    pub fn insert_knot(&self, u: f64, times: usize) -> Result<Self, PeriodicError> {
        self.refine(&vec![u; times])
    }

    /// One periodic insertion of `u` in `(0, 1)`.
    fn insert_once(&self, u: f64) -> Result<Self, PeriodicError> {
        let p = self.degree() as isize;
        let n = self.n_control() as isize;
        let dim = self.dim;
        let t = &self.knots;
        // Span k of one period: t_k <= u < t_{k+1}; s = multiplicity of u so far.
        let k = (t.knots().partition_point(|&x| x <= u) - 1) as isize;
        let s = t.multiplicity(u) as isize;
        let ctrl = |j: isize| {
            let j = j.rem_euclid(n) as usize;
            &self.control[j * dim..(j + 1) * dim]
        };
        let mut new = vec![0.0; (n as usize + 1) * dim];
        // New indices k-p+1 ..= k-s are blended, k-s+1 ..= k-p+n+1 shifted (periodic mod n+1).
        for i in (k - p + 1)..=(k - p + n + 1) {
            let dst = i.rem_euclid(n + 1) as usize;
            let out = &mut new[dst * dim..(dst + 1) * dim];
            if i <= k - s {
                let a = (u - t.extended(i)) / (t.extended(i + p) - t.extended(i));
                for c in 0..dim {
                    out[c] = a * ctrl(i)[c] + (1.0 - a) * ctrl(i - 1)[c];
                }
            } else {
                out.copy_from_slice(ctrl(i - 1));
            }
        }
        let knots = PeriodicKnots::try_new(self.degree(), t.with(&[u]))?;
        Self::from_flat(knots, dim, new)
    }

    /// The closed curve on `knots` whose open form is `open` (a clamped curve on
    /// [`PeriodicKnots::to_clamped`] of `knots`, smooth enough at `u = 0` to close): the
    /// control points are read off the open form's (`P_j` is the open form's point `j + p`
    /// for `j < n - p`, and the last `p` follow from the first `p` open points). Exact when
    /// `open` is the open form of a closed curve on these knots.
    ///
    /// # Errors
    /// [`PeriodicError::CountMismatch`] when `open` is not on the clamped form of `knots`.
    pub fn from_open(knots: PeriodicKnots, open: &BSplineCurve) -> Result<Self, PeriodicError> {
        let n = knots.n_basis();
        let p = knots.degree();
        let dim = open.dim();
        if open.knots() != &knots.to_clamped() {
            return Err(PeriodicError::CountMismatch {
                n_control: open.n_control(),
                len: knots.knots().len(),
                expected: n,
            });
        }
        // The open form is linear in P: open = A P with A of size (n + p) x n. Columns of
        // A from unit control vectors; solve the normal equations (small and well posed:
        // A has full column rank).
        let mut a = vec![0.0; (n + p) * n];
        for j in 0..n {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            let col = open_form(&knots, 1, &e)?;
            for (r, &v) in col.control_flat().iter().enumerate() {
                a[r * n + j] = v;
            }
        }
        let q = open.control_flat();
        let mut ata = vec![0.0; n * n];
        let mut atq = vec![0.0; n * dim];
        for r in 0..n + p {
            for i in 0..n {
                let ari = a[r * n + i];
                if ari == 0.0 {
                    continue;
                }
                for j in 0..n {
                    ata[i * n + j] += ari * a[r * n + j];
                }
                for c in 0..dim {
                    atq[i * dim + c] += ari * q[r * dim + c];
                }
            }
        }
        let control = solve_spd(n, &mut ata, &mut atq, dim);
        Self::from_flat(knots, dim, control)
    }
}

/// Solves `A X = B` for a symmetric positive definite `n x n` `A` and `dim` right-hand
/// sides (Cholesky, in place).
fn solve_spd(n: usize, a: &mut [f64], b: &mut [f64], dim: usize) -> Vec<f64> {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        let d = d.max(f64::MIN_POSITIVE).sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    for c in 0..dim {
        for i in 0..n {
            let mut s = b[i * dim + c];
            for k in 0..i {
                s -= a[i * n + k] * b[k * dim + c];
            }
            b[i * dim + c] = s / a[i * n + i];
        }
        for i in (0..n).rev() {
            let mut s = b[i * dim + c];
            for k in i + 1..n {
                s -= a[k * n + i] * b[k * dim + c];
            }
            b[i * dim + c] = s / a[i * n + i];
        }
    }
    b.to_vec()
}

/// The clamped open form on `[0, 1]` of the closed curve on `knots` with flat control
/// `control`: unwrap (knots `t_{-p} .. t_{n+p}`, points `P_{j mod n}`, `j = -p .. n-1`),
/// insert `0` and `1` until each has multiplicity `p`, keep the `n + p` points whose basis
/// functions live on `[0, 1]`.
fn open_form(
    knots: &PeriodicKnots,
    dim: usize,
    control: &[f64],
) -> Result<BSplineCurve, PeriodicError> {
    let p = knots.degree() as isize;
    let n = knots.n_basis() as isize;
    let mut ext: Vec<f64> = (-p..=n + p).map(|k| knots.extended(k)).collect();
    let mut ctrl = Vec::with_capacity(((n + p) as usize) * dim);
    for j in -p..n {
        let j = j.rem_euclid(n) as usize;
        ctrl.extend_from_slice(&control[j * dim..(j + 1) * dim]);
    }
    let p = p as usize;
    for _ in 1..p {
        insert_raw(p, &mut ext, &mut ctrl, dim, 0.0);
        insert_raw(p, &mut ext, &mut ctrl, dim, 1.0);
    }
    let z = ext.partition_point(|&t| t < 0.0);
    let first = z - 1;
    let count = n as usize + p;
    let control = ctrl[first * dim..(first + count) * dim].to_vec();
    Ok(BSplineCurve::from_flat(knots.to_clamped(), dim, control)?)
}

/// A closed curve's reparameterization `R(u) = u + sigma + sum_j c_j M_j(u)`, with `M_j`
/// the periodic B-splines of degree `d` on its own knots; `R'(u) > 0` certified.
///
/// The reparameterized shape is `C(R(u) mod 1)`: `sigma` moves the start point along the
/// curve and the periodic part changes the speed. `R(u + 1) = R(u) + 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedReparam {
    shift: f64,
    /// `sum_j c_j M_j` as a closed curve of dimension 1.
    offset: ClosedCurve,
}

impl ClosedReparam {
    /// Checks `R` from its knots, coefficients `c_0, ..., c_{m-1}` and shift `sigma`.
    ///
    /// ```
    /// use splinessm_geometry::{ClosedReparam, PeriodicError, PeriodicKnots};
    /// let k = PeriodicKnots::uniform(2, 4).unwrap();
    /// let r = ClosedReparam::try_new(k.clone(), vec![0.05, -0.05, 0.05, -0.05], 0.3).unwrap();
    /// assert!((r.eval(1.0) - r.eval(0.0) - 1.0).abs() < 1e-15);
    /// // Large coefficients make R decrease somewhere: refused, with the span.
    /// let err = ClosedReparam::try_new(k, vec![1.0, -1.0, 1.0, -1.0], 0.0).unwrap_err();
    /// assert!(matches!(err, PeriodicError::NotMonotone { .. }));
    /// ```
    ///
    /// # Errors
    /// [`PeriodicError::Shift`] for a shift that is not finite,
    /// [`PeriodicError::NotFiniteCoefficient`], the count errors of [`ClosedCurve`], and
    /// [`PeriodicError::NotMonotone`] when a Bernstein coefficient of `R'` is not positive.
    pub fn try_new(
        knots: PeriodicKnots,
        coefficients: Vec<f64>,
        shift: f64,
    ) -> Result<Self, PeriodicError> {
        if !shift.is_finite() {
            return Err(PeriodicError::Shift(shift));
        }
        if let Some((index, &value)) = coefficients
            .iter()
            .enumerate()
            .find(|(_, c)| !c.is_finite())
        {
            return Err(PeriodicError::NotFiniteCoefficient { index, value });
        }
        let offset = ClosedCurve::from_flat(knots, 1, coefficients)?;
        let r = Self { shift, offset };
        r.certify()?;
        Ok(r)
    }

    /// The identity plus a shift, `R(u) = u + sigma`, on uniform knots of degree `d` with
    /// `m` coefficients (all zero).
    ///
    /// # Errors
    /// As [`PeriodicKnots::uniform`] and [`ClosedReparam::try_new`].
    pub fn shifted(degree: usize, m: usize, shift: f64) -> Result<Self, PeriodicError> {
        Self::try_new(PeriodicKnots::uniform(degree, m)?, vec![0.0; m], shift)
    }

    /// The knots of one period of `R`'s periodic part.
    pub fn knots(&self) -> &PeriodicKnots {
        self.offset.knots()
    }

    /// Degree `d`.
    pub fn degree(&self) -> usize {
        self.offset.degree()
    }

    /// The coefficients `c_j`.
    pub fn coefficients(&self) -> &[f64] {
        self.offset.control_flat()
    }

    /// The shift `sigma`.
    pub fn shift(&self) -> f64 {
        self.shift
    }

    /// The periodic part `sum_j c_j M_j` as a closed curve of dimension 1.
    pub fn periodic_part(&self) -> &ClosedCurve {
        &self.offset
    }

    /// `R(u)` (not reduced modulo 1).
    pub fn eval(&self, u: f64) -> f64 {
        u + self.shift + self.offset.point(u)[0]
    }

    /// `(R(u), R'(u))`.
    pub fn eval_with_derivative(&self, u: f64) -> (f64, f64) {
        let d = self.offset.derivatives(u, 1);
        (u + self.shift + d[0][0], 1.0 + d[1][0])
    }

    /// The `u` in `[0, 1)` with `R(u) = x` modulo 1 (bisection then Newton; `R` is
    /// strictly increasing with `R(u + 1) = R(u) + 1`).
    pub fn inverse(&self, x: f64) -> f64 {
        let r0 = self.eval(0.0);
        // x + m in [r0, r0 + 1).
        let target = r0 + (x - r0).rem_euclid(1.0);
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if self.eval(mid) < target {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo < 1e-15 {
                break;
            }
        }
        let u = 0.5 * (lo + hi);
        if u >= 1.0 {
            0.0
        } else {
            u
        }
    }

    /// Certifies `R' > 0`: every Bernstein coefficient of `R' = 1 + sum_j c_j M_j'` on every
    /// span is positive (sufficient, by the convex hull property).
    ///
    /// # Errors
    /// [`PeriodicError::NotMonotone`] with the span and the smallest coefficient.
    pub fn certify(&self) -> Result<(), PeriodicError> {
        let d = self.degree() as f64;
        for piece in self.offset.bezier_pieces() {
            let h = piece.end - piece.start;
            let c = &piece.control;
            let min = c
                .windows(2)
                .map(|w| 1.0 + d * (w[1] - w[0]) / h)
                .fold(f64::INFINITY, f64::min);
            if min.is_nan() || min <= 0.0 {
                return Err(PeriodicError::NotMonotone {
                    start: piece.start,
                    end: piece.end,
                    value: min,
                });
            }
        }
        Ok(())
    }

    /// `R` on one period as Bezier pieces `(start, end, coefficients)` of degree `d`
    /// (`R(u)` itself, the identity and the shift included), for composing with a shape.
    pub fn bezier_pieces(&self) -> Vec<(f64, f64, Vec<f64>)> {
        let d = self.degree();
        self.offset
            .bezier_pieces()
            .into_iter()
            .map(|piece| {
                let (a, b) = (piece.start, piece.end);
                let coeffs = (0..=d)
                    .map(|j| piece.control[j] + self.shift + a + (b - a) * j as f64 / d as f64)
                    .collect();
                (a, b, coeffs)
            })
            .collect()
    }
}
