//! B-spline curves `S(u) = sum_i N_{i,p}(u) P_i` in any dimension (the paper's eq. 15 for a
//! single Bezier piece; a B-spline is a chain of them, Sec. 3.1).

use crate::error::GeometryError;
use crate::knot::KnotVector;
use crate::net;

/// A clamped B-spline curve of degree `p` with `n + 1` control points in `R^dim`.
///
/// Control points are stored flat, point after point: coordinate `c` of point `i` is
/// `control[i * dim + c]`.
#[derive(Debug, Clone, PartialEq)]
pub struct BSplineCurve {
    knots: KnotVector,
    dim: usize,
    control: Vec<f64>,
}

impl BSplineCurve {
    /// A curve from its knot vector and control points (each a slice of `dim` coordinates).
    ///
    /// ```
    /// use splinessm_geometry::{BSplineCurve, GeometryError, KnotVector};
    /// // The quadratic Bezier with control points (0, 0), (1/2, 0), (1, 1) is (u, u^2).
    /// let knots = KnotVector::uniform(2, 3).unwrap();
    /// let curve = BSplineCurve::try_new(knots.clone(), &[vec![0.0, 0.0], vec![0.5, 0.0], vec![1.0, 1.0]]).unwrap();
    /// assert_eq!((curve.degree(), curve.dim(), curve.n_control()), (2, 2, 3));
    /// assert_eq!(curve.point(0.5), vec![0.5, 0.25]);
    /// // S(u), S'(u) = (1, 2u), S''(u) = (0, 2).
    /// let d = curve.derivatives(0.25, 2);
    /// assert_eq!(d, vec![vec![0.25, 0.0625], vec![1.0, 0.5], vec![0.0, 2.0]]);
    /// // Three control points need 3 + 2 + 1 = 6 knots; four do not fit.
    /// let four = [vec![0.0, 0.0], vec![1.0, 0.0], vec![2.0, 0.0], vec![3.0, 0.0]];
    /// assert!(matches!(BSplineCurve::try_new(knots, &four), Err(GeometryError::Knots { .. })));
    /// ```
    ///
    /// # Errors
    /// [`GeometryError`] when there are no points, points of different dimension, a
    /// coordinate is not finite, or the knot count is not `n_control + degree + 1`.
    pub fn try_new(knots: KnotVector, control_points: &[Vec<f64>]) -> Result<Self, GeometryError> {
        let (dim, control) = net::flatten_points(control_points)?;
        Self::from_flat(knots, dim, control)
    }

    /// A curve from flat control coordinates (`control.len() == n_control * dim`).
    ///
    /// # Errors
    /// As [`BSplineCurve::try_new`]; [`GeometryError::Ragged`] when `control.len()` is not a
    /// multiple of `dim`.
    pub fn from_flat(
        knots: KnotVector,
        dim: usize,
        control: Vec<f64>,
    ) -> Result<Self, GeometryError> {
        if dim == 0 || control.is_empty() {
            return Err(GeometryError::Empty(
                "a curve needs at least one control point of dimension >= 1",
            ));
        }
        // A trailing partial point (`is_multiple_of` would need Rust 1.87; MSRV is 1.80).
        if control.len() / dim * dim != control.len() {
            return Err(GeometryError::Ragged {
                index: control.len() / dim,
                len: control.len() % dim,
                expected: dim,
            });
        }
        net::check_finite(&control, dim)?;
        let n_control = control.len() / dim;
        net::check_count(&knots, n_control, "")?;
        Ok(Self {
            knots,
            dim,
            control,
        })
    }

    /// Degree `p`.
    pub fn degree(&self) -> usize {
        self.knots.degree()
    }

    /// The knot vector.
    pub fn knots(&self) -> &KnotVector {
        &self.knots
    }

    /// Spatial dimension of the control points.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of control points `n + 1`.
    pub fn n_control(&self) -> usize {
        self.control.len() / self.dim
    }

    /// Control point `i`.
    pub fn control_point(&self, i: usize) -> &[f64] {
        &self.control[i * self.dim..(i + 1) * self.dim]
    }

    /// All control coordinates, point after point.
    pub fn control_flat(&self) -> &[f64] {
        &self.control
    }

    /// Control points as a vector of points.
    pub fn control_points(&self) -> Vec<Vec<f64>> {
        self.control.chunks(self.dim).map(<[f64]>::to_vec).collect()
    }

    /// The point `S(u)`; `u` outside the domain is clamped to it.
    pub fn point(&self, u: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.dim];
        self.point_into(u, &mut out);
        out
    }

    /// The point `S(u)` written into `out` (length `dim`).
    pub fn point_into(&self, u: f64, out: &mut [f64]) {
        let p = self.degree();
        let (a, b) = self.knots.domain();
        let (span, basis) = self.knots.basis(u.clamp(a, b));
        out.iter_mut().for_each(|x| *x = 0.0);
        for (k, &b) in basis.iter().enumerate() {
            let row = self.control_point(span - p + k);
            for (o, &c) in out.iter_mut().zip(row) {
                *o += b * c;
            }
        }
    }

    /// Derivatives `S^(k)(u)` for `k = 0..=order` (row `k` is the `k`-th derivative).
    pub fn derivatives(&self, u: f64, order: usize) -> Vec<Vec<f64>> {
        let p = self.degree();
        let (a, b) = self.knots.domain();
        let u = u.clamp(a, b);
        let span = self.knots.find_span(u);
        let ders = self.knots.basis_derivatives(span, u, order);
        ders.iter()
            .map(|row| {
                let mut out = vec![0.0; self.dim];
                for (k, &n) in row.iter().enumerate() {
                    for (o, &c) in out.iter_mut().zip(self.control_point(span - p + k)) {
                        *o += n * c;
                    }
                }
                out
            })
            .collect()
    }

    /// The same curve with every interior knot in `new_knots` inserted once more (knot
    /// refinement, The NURBS Book A5.4). The geometry is unchanged.
    ///
    /// ```
    /// use splinessm_geometry::{BSplineCurve, GeometryError, KnotVector};
    /// let knots = KnotVector::uniform(3, 5).unwrap();
    /// let pts: Vec<Vec<f64>> = (0..5).map(|i| vec![i as f64, (i * i % 3) as f64]).collect();
    /// let curve = BSplineCurve::try_new(knots, &pts).unwrap();
    /// let fine = curve.refine(&[0.2, 0.5, 0.7]).unwrap();
    /// assert_eq!(fine.n_control(), 8);
    /// assert_eq!(fine.knots().multiplicity(0.5), 2);
    /// for k in 0..=20 {
    ///     let u = k as f64 / 20.0;
    ///     let (a, b) = (curve.point(u), fine.point(u));
    ///     assert!((a[0] - b[0]).abs() < 1e-13 && (a[1] - b[1]).abs() < 1e-13);
    /// }
    /// // A knot at an end of the domain is not an interior knot.
    /// assert!(matches!(curve.refine(&[1.0]), Err(GeometryError::OutsideDomain { .. })));
    /// ```
    ///
    /// # Errors
    /// [`GeometryError::OutsideDomain`] for a knot not strictly inside the domain,
    /// [`GeometryError::TooManyInsertions`] when a knot would exceed multiplicity `p`.
    pub fn refine(&self, new_knots: &[f64]) -> Result<Self, GeometryError> {
        let (knots, control) = net::refine(&self.knots, self.dim, &self.control, new_knots)?;
        Ok(Self {
            knots,
            dim: self.dim,
            control,
        })
    }

    /// The same curve with knot `u` inserted `times` times (The NURBS Book A5.1, as a
    /// refinement). The geometry is unchanged.
    ///
    /// # Errors
    /// As [`BSplineCurve::refine`].
    pub fn insert_knot(&self, u: f64, times: usize) -> Result<Self, GeometryError> {
        self.refine(&vec![u; times])
    }

    /// The same curve written with degree `p + t` (The NURBS Book A5.9): every knot's
    /// multiplicity grows by `t`, the geometry is unchanged.
    ///
    /// ```
    /// use splinessm_geometry::{BSplineCurve, KnotVector};
    /// let knots = KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 0.4, 1.0, 1.0, 1.0]).unwrap();
    /// let pts = [vec![0.0, 0.0], vec![1.0, 2.0], vec![3.0, 2.0], vec![4.0, 0.0]];
    /// let curve = BSplineCurve::try_new(knots, &pts).unwrap();
    /// let cubic = curve.elevate(1);
    /// assert_eq!(cubic.degree(), 3);
    /// // Each of the two spans' knots grows by one: 4 + 4 + 2 knots, 6 control points.
    /// assert_eq!(cubic.knots().knots(), &[0.0, 0.0, 0.0, 0.0, 0.4, 0.4, 1.0, 1.0, 1.0, 1.0]);
    /// assert_eq!(cubic.n_control(), 6);
    /// for k in 0..=20 {
    ///     let u = k as f64 / 20.0;
    ///     let (a, b) = (curve.point(u), cubic.point(u));
    ///     assert!((a[0] - b[0]).abs() < 1e-13 && (a[1] - b[1]).abs() < 1e-13);
    /// }
    /// ```
    pub fn elevate(&self, t: usize) -> Self {
        let (knots, control) = net::elevate(&self.knots, self.dim, &self.control, t);
        Self {
            knots,
            dim: self.dim,
            control,
        }
    }

    /// The Bezier pieces of the curve, one per non-empty knot span, in order.
    ///
    /// ```
    /// use splinessm_geometry::{BSplineCurve, KnotVector};
    /// let knots = KnotVector::uniform(2, 4).unwrap();
    /// let pts = [vec![0.0], vec![1.0], vec![3.0], vec![4.0]];
    /// let curve = BSplineCurve::try_new(knots, &pts).unwrap();
    /// let pieces = curve.bezier_pieces();
    /// assert_eq!(pieces.len(), 2);
    /// assert_eq!((pieces[1].start, pieces[1].end), (0.5, 1.0));
    /// // The pieces meet at the knot, at the mid-point of P_1 P_2.
    /// assert_eq!(pieces[0].control_point(2), &[2.0]);
    /// assert!((pieces[1].point(0.75)[0] - curve.point(0.75)[0]).abs() < 1e-14);
    /// ```
    pub fn bezier_pieces(&self) -> Vec<crate::BezierCurve> {
        net::bezier_segments(&self.knots, self.dim, &self.control)
            .into_iter()
            .map(|(start, end, control)| crate::BezierCurve {
                start,
                end,
                degree: self.degree(),
                dim: self.dim,
                control,
            })
            .collect()
    }

    /// The curve with each control point replaced by `f(point)` (which must keep finiteness).
    pub fn map_control(
        &self,
        dim: usize,
        mut f: impl FnMut(&[f64], &mut [f64]),
    ) -> Result<Self, GeometryError> {
        let mut control = vec![0.0; self.n_control() * dim];
        for (src, dst) in self.control.chunks(self.dim).zip(control.chunks_mut(dim)) {
            f(src, dst);
        }
        Self::from_flat(self.knots.clone(), dim, control)
    }
}
