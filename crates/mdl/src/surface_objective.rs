//! The description length of a reparameterized surface population and its analytic
//! gradient (Sec. 5 with the surface reparameterizations of eq. 33-34).
//!
//! Samples `x_ig = S_i(R_i(u_g, v_g))` on a tensor rule: Gauss on the spans of the union of
//! the reparameterizations' and the shapes' breakpoints (no exactness is claimed for
//! surfaces, Sec. 4.2.1), or `n x n` mid-point landmarks. Weights `omega_g`: the rule's
//! (formulation I), or the area around each mean landmark over the total (formulation II,
//! mid-point, eq. 30). With `Z = P G Xc` as for curves ([`crate::curve_objective`]):
//!
//! * `dDL/dx_ig = 2 omega_g Z_ig / (nS - 1)` and
//!   `dx_ig / d(b_ik)_c = dS_i/dx_c (R_i(u_g, v_g)) N_k(u_g, v_g)`;
//! * formulation II: `dDL/domega_g = q_g / (nS - 1)` through the quadrangle areas of the mean
//!   grid, each split into two triangles, differentiated in their corners.

use splinessm_covariance::rule::{gauss_on_breaks, midpoint, union_breaks, TensorRule};
use splinessm_covariance::Formulation;
use splinessm_geometry::{BSplineSurface, KnotVector, SurfaceReparam};

use crate::curve_objective::{Evaluation, Integration};
use crate::eigen::{eigen_descending, gradient_kernel};
use crate::objective::{description_length, description_length_derivative};

/// The description length of a surface population as a function of its reparameterizations.
#[derive(Debug, Clone)]
pub struct SurfaceObjective {
    surfaces: Vec<BSplineSurface>,
    knots: (KnotVector, KnotVector),
    formulation: Formulation,
    rule: TensorRule,
    lambda_cut: f64,
}

/// Why a surface objective cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SurfaceObjectiveError {
    /// Formulation II by Gauss needs second derivatives of the shapes through `R`: not offered.
    #[error("formulation II of surfaces is optimized with the mid-point rule (eq. 30): use --method midpoint")]
    GaussII,
    /// A rule with no points.
    #[error("{0}")]
    Rule(String),
}

impl SurfaceObjective {
    /// The objective of `surfaces` under reparameterizations on `knots` (u and v).
    ///
    /// # Errors
    /// [`SurfaceObjectiveError`] for formulation II by Gauss or an empty rule.
    pub fn new(
        surfaces: Vec<BSplineSurface>,
        knots: (KnotVector, KnotVector),
        formulation: Formulation,
        integration: Integration,
        lambda_cut: f64,
    ) -> Result<Self, SurfaceObjectiveError> {
        let rule_err = |e: splinessm_geometry::quadrature::QuadratureError| {
            SurfaceObjectiveError::Rule(e.to_string())
        };
        let rule = match integration {
            Integration::Midpoint(n) => TensorRule {
                u: midpoint(n).map_err(rule_err)?,
                v: midpoint(n).map_err(rule_err)?,
            },
            Integration::Gauss(n) => {
                if formulation == Formulation::II {
                    return Err(SurfaceObjectiveError::GaussII);
                }
                let bu = union_breaks(
                    surfaces
                        .iter()
                        .map(|s| s.knots_u().breakpoints())
                        .chain([knots.0.breakpoints()]),
                );
                let bv = union_breaks(
                    surfaces
                        .iter()
                        .map(|s| s.knots_v().breakpoints())
                        .chain([knots.1.breakpoints()]),
                );
                TensorRule {
                    u: gauss_on_breaks(&bu, n).map_err(rule_err)?,
                    v: gauss_on_breaks(&bv, n).map_err(rule_err)?,
                }
            }
        };
        Ok(Self {
            surfaces,
            knots,
            formulation,
            rule,
            lambda_cut,
        })
    }

    /// The rule.
    pub fn rule(&self) -> &TensorRule {
        &self.rule
    }

    /// `lambda_cut`.
    pub fn lambda_cut(&self) -> f64 {
        self.lambda_cut
    }

    /// The samples `S_i(R_i(u_g, v_g))` of every shape, flat (u-major points).
    pub fn samples(&self, reparams: &[SurfaceReparam]) -> Vec<Vec<f64>> {
        self.surfaces
            .iter()
            .zip(reparams)
            .map(|(s, r)| {
                let mut out = Vec::with_capacity(self.rule.len() * s.dim());
                for &u in &self.rule.u.nodes {
                    for &v in &self.rule.v.nodes {
                        let [x, y] = r.eval(u, v);
                        out.extend(s.point(x, y));
                    }
                }
                out
            })
            .collect()
    }

    /// The description length, eigenvalues and (optionally) the gradient in the
    /// coefficients: `gradient[i][(a * nv + b) * 2 + c]` for coefficient `b_ab`, component `c`.
    pub fn evaluate(&self, reparams: &[SurfaceReparam], with_gradient: bool) -> Evaluation {
        let ns = self.surfaces.len();
        let dim = self.surfaces[0].dim();
        let (ku, kv) = &self.knots;
        let (d, e) = (ku.degree(), kv.degree());
        let (nu_r, nv_r) = (ku.n_basis(), kv.n_basis());
        let (nu, nv) = (self.rule.u.len(), self.rule.v.len());
        let ng = nu * nv;
        let bu: Vec<(usize, Vec<f64>)> = self.rule.u.nodes.iter().map(|&u| ku.basis(u)).collect();
        let bv: Vec<(usize, Vec<f64>)> = self.rule.v.nodes.iter().map(|&v| kv.basis(v)).collect();
        let mut x = vec![vec![0.0; ng * dim]; ns];
        let mut sx = vec![vec![0.0; ng * dim]; ns];
        let mut sy = vec![vec![0.0; ng * dim]; ns];
        for i in 0..ns {
            for a in 0..nu {
                for b in 0..nv {
                    let [rx, ry] = reparams[i].eval(self.rule.u.nodes[a], self.rule.v.nodes[b]);
                    let p = self.surfaces[i].partials(rx, ry, usize::from(with_gradient));
                    let g = a * nv + b;
                    x[i][g * dim..(g + 1) * dim].copy_from_slice(&p[0][0]);
                    if with_gradient {
                        sx[i][g * dim..(g + 1) * dim].copy_from_slice(&p[1][0]);
                        sy[i][g * dim..(g + 1) * dim].copy_from_slice(&p[0][1]);
                    }
                }
            }
        }
        let mean: Vec<f64> = (0..ng * dim)
            .map(|k| x.iter().map(|r| r[k]).sum::<f64>() / ns as f64)
            .collect();
        let xc: Vec<Vec<f64>> = x
            .iter()
            .map(|r| r.iter().zip(&mean).map(|(a, m)| a - m).collect())
            .collect();
        let grid = (self.formulation == Formulation::II).then(|| AreaGrid::new(&mean, dim, nu, nv));
        let omega = match &grid {
            Some(g) => g.omega.clone(),
            None => self.rule.weights(),
        };
        let (lambda, v) = eigen_descending(&xc, &omega, dim, ns);
        let dl = description_length(&lambda, self.lambda_cut);
        if !with_gradient {
            return Evaluation {
                description_length: dl,
                eigenvalues: lambda,
                gradient: None,
            };
        }
        let phi = description_length_derivative(&lambda, self.lambda_cut);
        let z = gradient_kernel(&xc, &v, &phi);
        let scale = 1.0 / (ns - 1) as f64;
        let mut dx: Vec<Vec<f64>> = z
            .iter()
            .map(|zi| {
                zi.iter()
                    .enumerate()
                    .map(|(k, v)| 2.0 * scale * omega[k / dim] * v)
                    .collect()
            })
            .collect();
        if let Some(grid) = &grid {
            let q: Vec<f64> = (0..ng)
                .map(|g| {
                    (0..ns)
                        .map(|i| {
                            (0..dim)
                                .map(|c| xc[i][g * dim + c] * z[i][g * dim + c])
                                .sum::<f64>()
                        })
                        .sum()
                })
                .collect();
            let qbar: f64 = q.iter().zip(&omega).map(|(a, b)| a * b).sum();
            let mut common = vec![0.0; ng * dim];
            grid.add_landmark_gradient(&q, qbar, scale / ns as f64, &mut common);
            for dxi in dx.iter_mut() {
                dxi.iter_mut().zip(&common).for_each(|(a, b)| *a += b);
            }
        }
        let mut grad = vec![vec![0.0; nu_r * nv_r * 2]; ns];
        for i in 0..ns {
            for (a, (su, nbu)) in bu.iter().enumerate() {
                for (b, (sv, nbv)) in bv.iter().enumerate() {
                    let g = a * nv + b;
                    let gx: f64 = (0..dim)
                        .map(|c| dx[i][g * dim + c] * sx[i][g * dim + c])
                        .sum();
                    let gy: f64 = (0..dim)
                        .map(|c| dx[i][g * dim + c] * sy[i][g * dim + c])
                        .sum();
                    for (r, wu) in nbu.iter().enumerate() {
                        for (s, wv) in nbv.iter().enumerate() {
                            let k = (su - d + r) * nv_r + (sv - e + s);
                            grad[i][2 * k] += gx * wu * wv;
                            grad[i][2 * k + 1] += gy * wu * wv;
                        }
                    }
                }
            }
        }
        Evaluation {
            description_length: dl,
            eigenvalues: lambda,
            gradient: Some(grad),
        }
    }
}

/// Area weights of a mean grid (eq. 30, a quarter of each quadrangle to each corner),
/// normalized, with what their derivative needs.
struct AreaGrid {
    omega: Vec<f64>,
    quads: Vec<([usize; 4], f64)>,
    mean: Vec<f64>,
    dim: usize,
    total: f64,
}

fn tri_area_and_gradient(a: &[f64], b: &[f64], c: &[f64]) -> (f64, Vec<f64>, Vec<f64>) {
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

impl AreaGrid {
    fn new(mean: &[f64], dim: usize, nu: usize, nv: usize) -> Self {
        let p = |a: usize, b: usize| &mean[(a * nv + b) * dim..(a * nv + b + 1) * dim];
        let mut w = vec![0.0; nu * nv];
        let mut quads = Vec::new();
        for a in 0..nu - 1 {
            for b in 0..nv - 1 {
                let area = tri_area_and_gradient(p(a, b), p(a + 1, b), p(a + 1, b + 1)).0
                    + tri_area_and_gradient(p(a, b), p(a + 1, b + 1), p(a, b + 1)).0;
                let corners = [
                    a * nv + b,
                    (a + 1) * nv + b,
                    (a + 1) * nv + b + 1,
                    a * nv + b + 1,
                ];
                for &k in &corners {
                    w[k] += 0.25 * area;
                }
                quads.push((corners, area));
            }
        }
        let total: f64 = w.iter().sum();
        let omega = w.iter().map(|x| x / total).collect();
        Self {
            omega,
            quads,
            mean: mean.to_vec(),
            dim,
            total,
        }
    }

    /// Adds `scale * d(sum_g q_g omega_g)/d(mean landmark)` to `out`.
    fn add_landmark_gradient(&self, q: &[f64], qbar: f64, scale: f64, out: &mut [f64]) {
        let dim = self.dim;
        let p = |k: usize| &self.mean[k * dim..(k + 1) * dim];
        for (corners, _) in &self.quads {
            let a = (corners.iter().map(|&k| q[k]).sum::<f64>() / 4.0 - qbar) / self.total * scale;
            for [i0, i1, i2] in [
                [corners[0], corners[1], corners[2]],
                [corners[0], corners[2], corners[3]],
            ] {
                let (_, g1, g2) = tri_area_and_gradient(p(i0), p(i1), p(i2));
                for c in 0..dim {
                    out[i1 * dim + c] += a * g1[c];
                    out[i2 * dim + c] += a * g2[c];
                    out[i0 * dim + c] -= a * (g1[c] + g2[c]);
                }
            }
        }
    }
}
