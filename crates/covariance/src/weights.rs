//! Weights of formulation II: the Jacobian of the mean shape (eq. 13-14) at quadrature
//! points, and its discrete stand-ins, arc length (eq. 29) and area (eq. 30) around each
//! landmark of the mean shape, with what their derivatives need (the optimizer's gradient,
//! Sec. 5): [`DiscreteWeights`] carries the segment directions and triangle corners, and
//! the Jacobian's derivative `d|J| = (T . dT) / |J|` (curves) or
//! `alpha . dT_u + beta . dT_v` (surfaces) is taken by the shape families
//! ([`crate::family`]) from the mean tangents these functions read.

use splinessm_geometry::BSplineSurface;

/// `|J(u_g)| = |Sbar'(u_g)|` (eq. 13) from the mean shape's derivatives, `dim` per point.
pub fn curve_jacobian(mean_derivatives: &[f64], dim: usize) -> Vec<f64> {
    mean_derivatives
        .chunks(dim)
        .map(|d| d.iter().map(|x| x * x).sum::<f64>().sqrt())
        .collect()
}

/// `|J|` (eq. 14) of a surface at every point of the tensor grid `u x v` (u-major), the
/// same numbers as [`surface_jacobian`] of `BSplineSurface::partials` at each point but at
/// the cost of the grid's rows: the contraction in `u` is done once per `u` node for every
/// column of the net, then each point only contracts in `v`.
pub fn surface_jacobian_on_grid(surface: &BSplineSurface, u: &[f64], v: &[f64]) -> Vec<f64> {
    let (p, q) = surface.degree();
    let (ku, kv) = (surface.knots_u(), surface.knots_v());
    let (ua, ub) = ku.domain();
    let (va, vb) = kv.domain();
    let dim = surface.dim();
    let (_, nv) = surface.n_control();
    let net = surface.control_flat();
    let v_basis: Vec<(usize, Vec<Vec<f64>>)> = v
        .iter()
        .map(|&v| {
            let v = v.clamp(va, vb);
            let span = kv.find_span(v);
            (span, kv.basis_derivatives(span, v, 1))
        })
        .collect();
    let mut out = Vec::with_capacity(u.len() * v.len());
    // row[k][j * dim + c]: sum_r N^(k)_r(u) P[su - p + r][j][c], for k = 0 (value), 1 (d/du).
    let mut row = [vec![0.0; nv * dim], vec![0.0; nv * dim]];
    let mut partials = vec![0.0; 2 * dim];
    for &u in u {
        let u = u.clamp(ua, ub);
        let su = ku.find_span(u);
        let nu_d = ku.basis_derivatives(su, u, 1);
        for (k, row) in row.iter_mut().enumerate() {
            row.iter_mut().for_each(|x| *x = 0.0);
            for r in 0..=p {
                let w = nu_d[k][r];
                let line = &net[(su - p + r) * nv * dim..(su - p + r + 1) * nv * dim];
                for (o, &c) in row.iter_mut().zip(line) {
                    *o += w * c;
                }
            }
        }
        for (sv, nv_d) in &v_basis {
            partials.iter_mut().for_each(|x| *x = 0.0);
            // S_u = sum_s N_s(v) row[1][sv - q + s], S_v = sum_s N'_s(v) row[0][sv - q + s].
            let (du, dv) = partials.split_at_mut(dim);
            for (s, &w) in nv_d[0].iter().enumerate() {
                let j = (sv - q + s) * dim;
                let pt = &row[1][j..j + dim];
                du.iter_mut().zip(pt).for_each(|(o, &c)| *o += w * c);
            }
            for (s, &w) in nv_d[1].iter().enumerate() {
                let j = (sv - q + s) * dim;
                let pt = &row[0][j..j + dim];
                dv.iter_mut().zip(pt).for_each(|(o, &c)| *o += w * c);
            }
            out.push(surface_jacobian(&partials, dim)[0]);
        }
    }
    out
}

/// `|J(u_g, v_g)| = |Sbar_u x Sbar_v|` (eq. 14) from the mean shape's partials (`2 dim` per
/// point: `S_u` then `S_v`). Written as `sqrt(|S_u|^2 |S_v|^2 - (S_u . S_v)^2)`, which is
/// the cross product's length in 3-D and the area element in any dimension.
pub fn surface_jacobian(mean_partials: &[f64], dim: usize) -> Vec<f64> {
    mean_partials
        .chunks(2 * dim)
        .map(|d| {
            let (a, b) = d.split_at(dim);
            let aa: f64 = a.iter().map(|x| x * x).sum();
            let bb: f64 = b.iter().map(|x| x * x).sum();
            let ab: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
            (aa * bb - ab * ab).max(0.0).sqrt()
        })
        .collect()
}

/// Arc length around each landmark of the mean polyline (eq. 29): half of each adjacent
/// segment, so the weights sum to the polyline's length. The raw weights of
/// [`ArcLengthWeights`].
pub fn polyline_weights(mean: &[f64], dim: usize) -> Vec<f64> {
    ArcLengthWeights::new(mean, dim).raw
}

/// Area around each landmark of a mean grid of `nu x nv` points, u-major (eq. 30): each
/// quadrangle of the grid, split into two triangles, gives a quarter of its area to each
/// of its four corners, so the weights sum to the area of the mean grid. This is the
/// two-dimensional counterpart of eq. 29 (the paper leaves the last row and column of its
/// quadrangles unspecified). The raw weights of [`AreaWeights`].
pub fn grid_area_weights(mean: &[f64], dim: usize, nu: usize, nv: usize) -> Vec<f64> {
    AreaWeights::new(mean, dim, nu, nv).raw
}

/// The discrete weights of formulation II at mid-point landmarks (eq. 28-30), with what
/// their derivative in the mean landmarks needs: arc length for curves, area for surfaces.
#[derive(Debug, Clone)]
pub enum DiscreteWeights {
    /// Arc length around each landmark of a mean polyline (eq. 29).
    ArcLength(ArcLengthWeights),
    /// Area around each landmark of a mean grid (eq. 30).
    Area(AreaWeights),
}

impl DiscreteWeights {
    /// The weights before normalization (they sum to the length or area of the mean).
    pub fn raw(&self) -> &[f64] {
        match self {
            Self::ArcLength(w) => &w.raw,
            Self::Area(w) => &w.raw,
        }
    }

    /// The normalized weights `omega_g` (they sum to 1).
    pub fn omega(&self) -> &[f64] {
        match self {
            Self::ArcLength(w) => &w.omega,
            Self::Area(w) => &w.omega,
        }
    }

    /// The total length or area, the normalizer of [`DiscreteWeights::omega`].
    pub fn total(&self) -> f64 {
        match self {
            Self::ArcLength(w) => w.length,
            Self::Area(w) => w.total,
        }
    }

    /// Adds `scale * d(sum_g q_g omega_g)/d(mean landmark)` to every shape's sample gradient
    /// in `dx` (each flat like the samples). The mean landmark is the mean over shapes, so
    /// pass `scale = 1 / ((nS - 1) nS)` for `dDL/domega_g = q_g / (nS - 1)`.
    pub fn add_landmark_gradient(&self, q: &[f64], qbar: f64, scale: f64, dx: &mut [Vec<f64>]) {
        match self {
            Self::ArcLength(w) => {
                for dxi in dx.iter_mut() {
                    w.add_landmark_gradient(q, qbar, scale, dxi);
                }
            }
            Self::Area(w) => {
                let mut common = vec![0.0; w.mean.len()];
                w.add_landmark_gradient(q, qbar, scale, &mut common);
                for dxi in dx.iter_mut() {
                    dxi.iter_mut().zip(&common).for_each(|(a, b)| *a += b);
                }
            }
        }
    }
}

/// Arc-length weights of mean landmarks (eq. 29), raw and normalized, with the segment
/// directions their derivative needs.
#[derive(Debug, Clone)]
pub struct ArcLengthWeights {
    raw: Vec<f64>,
    omega: Vec<f64>,
    /// Unit direction of each segment `j -> j + 1` (zero for a zero-length segment).
    dirs: Vec<Vec<f64>>,
    length: f64,
}

impl ArcLengthWeights {
    /// The weights of the mean polyline `mean` (flat, `dim` per landmark).
    pub fn new(mean: &[f64], dim: usize) -> Self {
        let pts: Vec<&[f64]> = mean.chunks(dim).collect();
        let n = pts.len();
        let mut seg = Vec::with_capacity(n.saturating_sub(1));
        let mut dirs = Vec::with_capacity(n.saturating_sub(1));
        for w in pts.windows(2) {
            let e: Vec<f64> = (0..dim).map(|c| w[1][c] - w[0][c]).collect();
            let l = e.iter().map(|x| x * x).sum::<f64>().sqrt();
            dirs.push(if l > 0.0 {
                e.iter().map(|x| x / l).collect()
            } else {
                vec![0.0; dim]
            });
            seg.push(l);
        }
        let length: f64 = seg.iter().sum();
        let raw: Vec<f64> = (0..n)
            .map(|j| {
                let before = if j > 0 { seg[j - 1] } else { 0.0 };
                let after = if j + 1 < n { seg[j] } else { 0.0 };
                0.5 * (before + after)
            })
            .collect();
        let omega = raw.iter().map(|w| w / length).collect();
        Self {
            raw,
            omega,
            dirs,
            length,
        }
    }

    /// The weights of the *closed* mean polyline `mean` (eq. 29 with the segment from the
    /// last landmark back to the first, as for a closed curve): every landmark has two
    /// neighbours, and the weights sum to the closed polygon's perimeter.
    pub fn closed(mean: &[f64], dim: usize) -> Self {
        let mut ring = mean.to_vec();
        ring.extend_from_slice(&mean[..dim.min(mean.len())]);
        let open = Self::new(&ring, dim);
        let n = mean.len() / dim.max(1);
        // The ring's segments, the closing one last.
        let lengths: Vec<f64> = (0..n)
            .map(|s| {
                let a = &ring[s * dim..(s + 1) * dim];
                let b = &ring[(s + 1) * dim..(s + 2) * dim];
                a.iter()
                    .zip(b)
                    .map(|(x, y)| (y - x) * (y - x))
                    .sum::<f64>()
                    .sqrt()
            })
            .collect();
        let length: f64 = lengths.iter().sum();
        let raw: Vec<f64> = (0..n)
            .map(|j| 0.5 * (lengths[(j + n - 1) % n] + lengths[j]))
            .collect();
        let omega = raw.iter().map(|w| w / length).collect();
        Self {
            raw,
            omega,
            dirs: open.dirs,
            length,
        }
    }

    /// Adds `scale * d(sum_j q_j omega_j)/d(mean landmark j)` to `out` (flat, per landmark):
    /// segment `s` contributes `a_s = ((q_s + q_{s+1}) / 2 - qbar) / L` along its direction
    /// (for a closed polyline, the last segment joins the last landmark to the first).
    pub fn add_landmark_gradient(&self, q: &[f64], qbar: f64, scale: f64, out: &mut [f64]) {
        let dim = self.dirs.first().map_or(0, Vec::len);
        let n = self.raw.len();
        for (s, e) in self.dirs.iter().enumerate() {
            let t = (s + 1) % n;
            let a = ((q[s] + q[t]) / 2.0 - qbar) / self.length * scale;
            for c in 0..dim {
                out[t * dim + c] += a * e[c];
                out[s * dim + c] -= a * e[c];
            }
        }
    }
}

/// Area weights of a mean grid (eq. 30, a quarter of each quadrangle to each corner), raw
/// and normalized, with what their derivative needs.
#[derive(Debug, Clone)]
pub struct AreaWeights {
    raw: Vec<f64>,
    omega: Vec<f64>,
    quads: Vec<[usize; 4]>,
    mean: Vec<f64>,
    dim: usize,
    total: f64,
}

/// Area of the triangle `a b c` in any dimension (`|e1| |e2| sin / 2` by the Gram
/// determinant) and its gradient in `b` and in `c`.
fn triangle_area_and_gradient(a: &[f64], b: &[f64], c: &[f64]) -> (f64, Vec<f64>, Vec<f64>) {
    let e1: Vec<f64> = b.iter().zip(a).map(|(x, y)| x - y).collect();
    let e2: Vec<f64> = c.iter().zip(a).map(|(x, y)| x - y).collect();
    let aa: f64 = e1.iter().map(|x| x * x).sum();
    let bb: f64 = e2.iter().map(|x| x * x).sum();
    let ab: f64 = e1.iter().zip(&e2).map(|(x, y)| x * y).sum();
    let area = 0.5 * (aa * bb - ab * ab).max(0.0).sqrt();
    if area == 0.0 {
        return (0.0, vec![0.0; a.len()], vec![0.0; a.len()]);
    }
    // dA/de1 = (|e2|^2 e1 - (e1.e2) e2) / (4A), dA/de2 = (|e1|^2 e2 - (e1.e2) e1) / (4A).
    let g1 = e1
        .iter()
        .zip(&e2)
        .map(|(x, y)| (bb * x - ab * y) / (4.0 * area))
        .collect();
    let g2 = e2
        .iter()
        .zip(&e1)
        .map(|(y, x)| (aa * y - ab * x) / (4.0 * area))
        .collect();
    (area, g1, g2)
}

impl AreaWeights {
    /// The weights of the mean grid `mean` (`nu x nv` landmarks, u-major, `dim` each).
    pub fn new(mean: &[f64], dim: usize, nu: usize, nv: usize) -> Self {
        let p = |a: usize, b: usize| &mean[(a * nv + b) * dim..(a * nv + b + 1) * dim];
        let mut raw = vec![0.0; nu * nv];
        let mut quads = Vec::new();
        for a in 0..nu.saturating_sub(1) {
            for b in 0..nv.saturating_sub(1) {
                let area = triangle_area_and_gradient(p(a, b), p(a + 1, b), p(a + 1, b + 1)).0
                    + triangle_area_and_gradient(p(a, b), p(a + 1, b + 1), p(a, b + 1)).0;
                let corners = [
                    a * nv + b,
                    (a + 1) * nv + b,
                    (a + 1) * nv + b + 1,
                    a * nv + b + 1,
                ];
                for &k in &corners {
                    raw[k] += 0.25 * area;
                }
                quads.push(corners);
            }
        }
        let total: f64 = raw.iter().sum();
        let omega = raw.iter().map(|x| x / total).collect();
        Self {
            raw,
            omega,
            quads,
            mean: mean.to_vec(),
            dim,
            total,
        }
    }

    /// Adds `scale * d(sum_g q_g omega_g)/d(mean landmark)` to `out` (flat, per landmark).
    pub fn add_landmark_gradient(&self, q: &[f64], qbar: f64, scale: f64, out: &mut [f64]) {
        let dim = self.dim;
        let p = |k: usize| &self.mean[k * dim..(k + 1) * dim];
        for corners in &self.quads {
            let a = (corners.iter().map(|&k| q[k]).sum::<f64>() / 4.0 - qbar) / self.total * scale;
            for [i0, i1, i2] in [
                [corners[0], corners[1], corners[2]],
                [corners[0], corners[2], corners[3]],
            ] {
                let (_, g1, g2) = triangle_area_and_gradient(p(i0), p(i1), p(i2));
                for c in 0..dim {
                    out[i1 * dim + c] += a * g1[c];
                    out[i2 * dim + c] += a * g2[c];
                    out[i0 * dim + c] -= a * (g1[c] + g2[c]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use splinessm_geometry::KnotVector;

    #[test]
    fn polyline_weights_sum_to_length() {
        let pts = [0.0, 0.0, 3.0, 4.0, 3.0, 5.0];
        let w = polyline_weights(&pts, 2);
        assert_eq!(w, vec![2.5, 3.0, 0.5]);
    }

    #[test]
    fn grid_weights_sum_to_area() {
        // A 3 x 3 grid on the square [0, 2]^2 in 3-D.
        let mut pts = Vec::new();
        for a in 0..3 {
            for b in 0..3 {
                pts.extend([a as f64, b as f64, 0.0]);
            }
        }
        let w = grid_area_weights(&pts, 3, 3, 3);
        assert!((w.iter().sum::<f64>() - 4.0).abs() < 1e-15);
        assert!((w[4] - 1.0).abs() < 1e-15 && (w[0] - 0.25).abs() < 1e-15);
    }

    #[test]
    fn grid_jacobian_is_the_pointwise_one() {
        // A bi-quadratic by cubic surface on uneven knots, in 3-D.
        let ku = KnotVector::try_new(2, vec![0., 0., 0., 0.3, 0.5, 1., 1., 1.]).unwrap();
        let kv = KnotVector::try_new(3, vec![0., 0., 0., 0., 0.6, 1., 1., 1., 1.]).unwrap();
        let net: Vec<Vec<Vec<f64>>> = (0..5)
            .map(|a| {
                (0..5)
                    .map(|b| {
                        let (x, y) = (a as f64, b as f64);
                        vec![x + 0.1 * y * y, y - 0.2 * x, (x * y).sin()]
                    })
                    .collect()
            })
            .collect();
        let s = BSplineSurface::try_new(ku, kv, &net).unwrap();
        let u = [0.0, 0.1, 0.3, 0.45, 0.9, 1.0];
        let v = [0.0, 0.2, 0.6, 0.61, 1.0];
        let grid = surface_jacobian_on_grid(&s, &u, &v);
        let mut k = 0;
        for &a in &u {
            for &b in &v {
                let d = s.partials(a, b, 1);
                let partials: Vec<f64> = d[1][0].iter().chain(&d[0][1]).copied().collect();
                assert_eq!(grid[k], surface_jacobian(&partials, 3)[0], "({a}, {b})");
                k += 1;
            }
        }
    }

    #[test]
    fn jacobians() {
        assert_eq!(curve_jacobian(&[3.0, 4.0], 2), vec![5.0]);
        let j = surface_jacobian(&[2.0, 0.0, 0.0, 1.0, 3.0, 0.0], 3);
        assert!((j[0] - 6.0).abs() < 1e-15);
    }
}
