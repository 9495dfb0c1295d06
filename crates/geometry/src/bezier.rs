//! Bezier pieces of B-splines (the paper's eq. 15 and 21): a B-spline curve (surface) is a
//! chain (grid) of Bezier curves (patches), one per non-empty knot span, and every integral
//! of the paper is summed piece by piece over them (Sec. 3.1.2).

use crate::bernstein;

/// One Bezier piece of a curve: `S(u) = sum_j B^p_j(t) P_j` with `t = (u - start) / (end - start)`.
#[derive(Debug, Clone, PartialEq)]
pub struct BezierCurve {
    /// Start of the knot span this piece covers.
    pub start: f64,
    /// End of the knot span.
    pub end: f64,
    /// Degree `p`.
    pub degree: usize,
    /// Spatial dimension.
    pub dim: usize,
    /// `p + 1` control points, flat (`control[j * dim + c]`).
    pub control: Vec<f64>,
}

impl BezierCurve {
    /// Control point `j`.
    pub fn control_point(&self, j: usize) -> &[f64] {
        &self.control[j * self.dim..(j + 1) * self.dim]
    }

    /// The point at the local parameter `t` in `[0, 1]` (de Casteljau).
    pub fn point_local(&self, t: f64) -> Vec<f64> {
        bernstein::de_casteljau(&self.control, self.dim, t)
    }

    /// The point at the global parameter `u` in `[start, end]`.
    pub fn point(&self, u: f64) -> Vec<f64> {
        self.point_local((u - self.start) / (self.end - self.start))
    }
}

/// One Bezier patch of a surface over `[u.0, u.1] x [v.0, v.1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct BezierSurface {
    /// The u span.
    pub u: (f64, f64),
    /// The v span.
    pub v: (f64, f64),
    /// Degrees `(p, q)`.
    pub degree: (usize, usize),
    /// Spatial dimension.
    pub dim: usize,
    /// `(p + 1) (q + 1)` control points, u-major: `P_jk` at `(j * (q + 1) + k) * dim`.
    pub control: Vec<f64>,
}

impl BezierSurface {
    /// Control point `P_jk`.
    pub fn control_point(&self, j: usize, k: usize) -> &[f64] {
        let i = (j * (self.degree.1 + 1) + k) * self.dim;
        &self.control[i..i + self.dim]
    }

    /// The point at local parameters `(s, t)` in `[0, 1]^2`.
    pub fn point_local(&self, s: f64, t: f64) -> Vec<f64> {
        let (p, q) = self.degree;
        let d = self.dim;
        // Collapse v first: each u-row j is a Bezier curve in v.
        let mut rows = Vec::with_capacity((p + 1) * d);
        for j in 0..=p {
            rows.extend(bernstein::de_casteljau(
                &self.control[j * (q + 1) * d..(j + 1) * (q + 1) * d],
                d,
                t,
            ));
        }
        bernstein::de_casteljau(&rows, d, s)
    }

    /// The point at global parameters `(u, v)`.
    pub fn point(&self, u: f64, v: f64) -> Vec<f64> {
        self.point_local(
            (u - self.u.0) / (self.u.1 - self.u.0),
            (v - self.v.0) / (self.v.1 - self.v.0),
        )
    }
}
