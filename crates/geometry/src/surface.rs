//! Tensor-product B-spline surfaces `S(u, v) = sum_i sum_j N_{i,p}(u) N_{j,q}(v) P_ij`
//! (the paper's eq. 21 for one Bezier patch), with partial derivatives and the normal
//! `S_u x S_v` whose length is the area element `|J|` of eq. 14.

use crate::error::GeometryError;
use crate::knot::KnotVector;
use crate::net;

/// Scratch space of [`BSplineSurface::partials_into`], reused between calls.
#[derive(Debug, Clone, Default)]
pub struct SurfaceWork {
    basis: crate::knot::BasisWork,
    nu: Vec<f64>,
    nv: Vec<f64>,
    temp: Vec<f64>,
}

/// A clamped tensor-product B-spline surface of degree `(p, q)` with `nu x nv` control
/// points in `R^dim`.
///
/// Storage is u-major: coordinate `c` of `P_ij` (i along u, j along v) is
/// `control[(i * nv + j) * dim + c]`.
#[derive(Debug, Clone, PartialEq)]
pub struct BSplineSurface {
    knots_u: KnotVector,
    knots_v: KnotVector,
    dim: usize,
    nu: usize,
    nv: usize,
    control: Vec<f64>,
}

/// Which parameter direction of a surface an operation acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// The first parameter, `u` (index `i` of `P_ij`).
    U,
    /// The second parameter, `v` (index `j` of `P_ij`).
    V,
}

impl BSplineSurface {
    /// A surface from its knot vectors and control net `control[i][j]` = `P_ij`.
    ///
    /// ```
    /// use splinessm_geometry::{BSplineSurface, KnotVector};
    /// // The bilinear patch through (0,0,0), (0,1,0), (1,0,0), (1,1,1) is (u, v, u v).
    /// let k = KnotVector::uniform(1, 2).unwrap();
    /// let net = vec![
    ///     vec![vec![0.0, 0.0, 0.0], vec![0.0, 1.0, 0.0]],
    ///     vec![vec![1.0, 0.0, 0.0], vec![1.0, 1.0, 1.0]],
    /// ];
    /// let s = BSplineSurface::try_new(k.clone(), k, &net).unwrap();
    /// assert_eq!((s.degree(), s.n_control(), s.dim()), ((1, 1), (2, 2), 3));
    /// assert_eq!(s.point(0.5, 0.25), vec![0.5, 0.25, 0.125]);
    /// // S_u = (1, 0, v), S_v = (0, 1, u), S_uv = (0, 0, 1).
    /// let d = s.partials(0.5, 0.25, 2);
    /// assert_eq!((d[1][0].clone(), d[0][1].clone(), d[1][1].clone()), (vec![1.0, 0.0, 0.25], vec![0.0, 1.0, 0.5], vec![0.0, 0.0, 1.0]));
    /// // The normal S_u x S_v = (-v, -u, 1) (eq. 14: its length is the area element).
    /// assert_eq!(s.normal(0.5, 0.25).unwrap(), [-0.25, -0.5, 1.0]);
    /// ```
    ///
    /// # Errors
    /// [`GeometryError`] for an empty or ragged net, non-finite coordinates or knot counts
    /// that do not fit the net.
    pub fn try_new(
        knots_u: KnotVector,
        knots_v: KnotVector,
        control: &[Vec<Vec<f64>>],
    ) -> Result<Self, GeometryError> {
        let nu = control.len();
        let nv = control.first().map_or(0, Vec::len);
        if nu == 0 || nv == 0 {
            return Err(GeometryError::Empty(
                "a surface needs a non-empty control net",
            ));
        }
        let mut points = Vec::with_capacity(nu * nv);
        for (i, row) in control.iter().enumerate() {
            if row.len() != nv {
                return Err(GeometryError::Ragged {
                    index: i,
                    len: row.len(),
                    expected: nv,
                });
            }
            points.extend(row.iter().cloned());
        }
        let (dim, flat) = net::flatten_points(&points)?;
        Self::from_flat(knots_u, knots_v, dim, nu, nv, flat)
    }

    /// A surface from flat u-major control coordinates.
    ///
    /// # Errors
    /// As [`BSplineSurface::try_new`].
    pub fn from_flat(
        knots_u: KnotVector,
        knots_v: KnotVector,
        dim: usize,
        nu: usize,
        nv: usize,
        control: Vec<f64>,
    ) -> Result<Self, GeometryError> {
        if dim == 0 || nu == 0 || nv == 0 || control.len() != nu * nv * dim {
            return Err(GeometryError::Empty(
                "a surface needs nu * nv control points of dimension >= 1",
            ));
        }
        net::check_finite(&control, dim)?;
        net::check_count(&knots_u, nu, "u ")?;
        net::check_count(&knots_v, nv, "v ")?;
        Ok(Self {
            knots_u,
            knots_v,
            dim,
            nu,
            nv,
            control,
        })
    }

    /// Degrees `(p, q)`.
    pub fn degree(&self) -> (usize, usize) {
        (self.knots_u.degree(), self.knots_v.degree())
    }

    /// Knot vector along `u`.
    pub fn knots_u(&self) -> &KnotVector {
        &self.knots_u
    }

    /// Knot vector along `v`.
    pub fn knots_v(&self) -> &KnotVector {
        &self.knots_v
    }

    /// Spatial dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Control net size `(nu, nv)`.
    pub fn n_control(&self) -> (usize, usize) {
        (self.nu, self.nv)
    }

    /// Control point `P_ij`.
    pub fn control_point(&self, i: usize, j: usize) -> &[f64] {
        let k = (i * self.nv + j) * self.dim;
        &self.control[k..k + self.dim]
    }

    /// All control coordinates, u-major.
    pub fn control_flat(&self) -> &[f64] {
        &self.control
    }

    /// The control net as `net[i][j] = P_ij`.
    pub fn control_net(&self) -> Vec<Vec<Vec<f64>>> {
        (0..self.nu)
            .map(|i| {
                (0..self.nv)
                    .map(|j| self.control_point(i, j).to_vec())
                    .collect()
            })
            .collect()
    }

    /// The point `S(u, v)` (parameters clamped to the domain).
    pub fn point(&self, u: f64, v: f64) -> Vec<f64> {
        self.partials(u, v, 0).swap_remove(0).swap_remove(0)
    }

    /// Partial derivatives `d^(k+l) S / du^k dv^l` for `k + l <= order`
    /// (The NURBS Book, A3.6): `out[k][l]`, zero where `k + l > order`.
    pub fn partials(&self, u: f64, v: f64, order: usize) -> Vec<Vec<Vec<f64>>> {
        let dim = self.dim;
        let mut flat = vec![0.0; (order + 1) * (order + 1) * dim];
        self.partials_into(u, v, order, &mut SurfaceWork::default(), &mut flat);
        flat.chunks(dim)
            .collect::<Vec<_>>()
            .chunks(order + 1)
            .map(|row| row.iter().map(|p| p.to_vec()).collect())
            .collect()
    }

    /// [`BSplineSurface::partials`] written into `out`: `d^(k+l) S / du^k dv^l` at
    /// `((k (order + 1) + l) dim ..)`, `(order + 1)^2 dim` numbers, zero where
    /// `k + l > order`; `work` is scratch space, grown once and then reused, so that a loop
    /// over many points does not allocate.
    ///
    /// # Panics
    /// If `out` is shorter than `(order + 1)^2 dim`.
    pub fn partials_into(
        &self,
        u: f64,
        v: f64,
        order: usize,
        work: &mut SurfaceWork,
        out: &mut [f64],
    ) {
        let (p, q) = self.degree();
        let (ua, ub) = self.knots_u.domain();
        let (va, vb) = self.knots_v.domain();
        let (u, v) = (u.clamp(ua, ub), v.clamp(va, vb));
        let su = self.knots_u.find_span(u);
        let sv = self.knots_v.find_span(v);
        let dim = self.dim;
        work.nu.resize((order + 1) * (p + 1), 0.0);
        work.nv.resize((order + 1) * (q + 1), 0.0);
        work.temp.resize((q + 1) * dim, 0.0);
        let SurfaceWork {
            basis,
            nu: nu_d,
            nv: nv_d,
            temp,
        } = work;
        self.knots_u
            .basis_derivatives_into(su, u, order, basis, nu_d);
        self.knots_v
            .basis_derivatives_into(sv, v, order, basis, nv_d);
        let side = order + 1;
        let out = &mut out[..side * side * dim];
        out.iter_mut().for_each(|x| *x = 0.0);
        for k in 0..=order {
            temp.iter_mut().for_each(|x| *x = 0.0);
            for (s, t) in temp.chunks_mut(dim).enumerate() {
                for r in 0..=p {
                    let w = nu_d[k * (p + 1) + r];
                    let pt = self.control_point(su - p + r, sv - q + s);
                    for (o, &c) in t.iter_mut().zip(pt) {
                        *o += w * c;
                    }
                }
            }
            for l in 0..=(order - k) {
                let o = &mut out[(k * side + l) * dim..(k * side + l + 1) * dim];
                for (s, t) in temp.chunks(dim).enumerate() {
                    let w = nv_d[l * (q + 1) + s];
                    for (o, &c) in o.iter_mut().zip(t) {
                        *o += w * c;
                    }
                }
            }
        }
    }

    /// The (unnormalized) normal `S_u x S_v` at `(u, v)`; its length is the area element
    /// `|J(u, v)|` of the paper's eq. 14.
    ///
    /// # Errors
    /// [`GeometryError::Dimension`] unless the surface lies in 3-D.
    pub fn normal(&self, u: f64, v: f64) -> Result<[f64; 3], GeometryError> {
        if self.dim != 3 {
            return Err(GeometryError::Dimension {
                expected: 3,
                got: self.dim,
            });
        }
        let d = self.partials(u, v, 1);
        let (a, b) = (&d[1][0], &d[0][1]);
        Ok([
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ])
    }

    /// The unit normal at `(u, v)`, `None` where the surface is singular (`S_u x S_v = 0`).
    ///
    /// # Errors
    /// As [`BSplineSurface::normal`].
    pub fn unit_normal(&self, u: f64, v: f64) -> Result<Option<[f64; 3]>, GeometryError> {
        let n = self.normal(u, v)?;
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        Ok((len > 0.0).then(|| [n[0] / len, n[1] / len, n[2] / len]))
    }

    /// The same net with u and v swapped (`P'_ji = P_ij`).
    pub fn transposed(&self) -> Self {
        let mut control = vec![0.0; self.control.len()];
        let d = self.dim;
        for i in 0..self.nu {
            for j in 0..self.nv {
                let src = (i * self.nv + j) * d;
                let dst = (j * self.nu + i) * d;
                control[dst..dst + d].copy_from_slice(&self.control[src..src + d]);
            }
        }
        Self {
            knots_u: self.knots_v.clone(),
            knots_v: self.knots_u.clone(),
            dim: d,
            nu: self.nv,
            nv: self.nu,
            control,
        }
    }

    /// Applies a row algorithm of [`net`] along `direction`.
    fn along(
        &self,
        direction: Direction,
        op: impl Fn(&KnotVector, usize, &[f64]) -> Result<(KnotVector, Vec<f64>), GeometryError>,
    ) -> Result<Self, GeometryError> {
        match direction {
            Direction::U => {
                let (knots_u, control) = op(&self.knots_u, self.nv * self.dim, &self.control)?;
                let nu = knots_u.n_basis();
                Ok(Self {
                    knots_u,
                    knots_v: self.knots_v.clone(),
                    dim: self.dim,
                    nu,
                    nv: self.nv,
                    control,
                })
            }
            Direction::V => Ok(self.transposed().along(Direction::U, op)?.transposed()),
        }
    }

    /// Knot refinement along one direction (The NURBS Book, A5.5); geometry unchanged.
    ///
    /// # Errors
    /// As [`crate::BSplineCurve::refine`].
    pub fn refine(&self, direction: Direction, new_knots: &[f64]) -> Result<Self, GeometryError> {
        self.along(direction, |k, s, c| net::refine(k, s, c, new_knots))
    }

    /// Degree elevation by `t` along one direction (The NURBS Book, A5.10); geometry
    /// unchanged.
    pub fn elevate(&self, direction: Direction, t: usize) -> Self {
        self.along(direction, |k, s, c| Ok(net::elevate(k, s, c, t)))
            .expect("degree elevation cannot fail")
    }

    /// The Bezier patches of the surface, one per pair of non-empty knot spans, u-major.
    pub fn bezier_patches(&self) -> Vec<crate::BezierSurface> {
        let (p, q) = self.degree();
        let d = self.dim;
        let mut out = Vec::new();
        for (u0, u1, rows) in net::bezier_segments(&self.knots_u, self.nv * d, &self.control) {
            // `rows` is a (p + 1) x nv net; split it along v.
            let strip = Self {
                knots_u: KnotVector::try_new(p, [vec![u0; p + 1], vec![u1; p + 1]].concat())
                    .expect("a Bezier knot vector is valid"),
                knots_v: self.knots_v.clone(),
                dim: d,
                nu: p + 1,
                nv: self.nv,
                control: rows,
            };
            let t = strip.transposed();
            for (v0, v1, cols) in net::bezier_segments(&t.knots_u, (p + 1) * d, &t.control) {
                // `cols` is (q + 1) x (p + 1), v-major: transpose back to u-major.
                let mut control = vec![0.0; (p + 1) * (q + 1) * d];
                for j in 0..=q {
                    for i in 0..=p {
                        let src = (j * (p + 1) + i) * d;
                        let dst = (i * (q + 1) + j) * d;
                        control[dst..dst + d].copy_from_slice(&cols[src..src + d]);
                    }
                }
                out.push(crate::BezierSurface {
                    u: (u0, u1),
                    v: (v0, v1),
                    degree: (p, q),
                    dim: d,
                    control,
                });
            }
        }
        out
    }
}
