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
//! * formulation II, mid-point: `dDL/domega_g = q_g / (nS - 1)` through the quadrangle areas
//!   of the mean grid, each split into two triangles, differentiated in their corners;
//! * formulation II, Gauss: `omega_g = w_g J_g / sum_h w_h J_h` with `J = |T_u x T_v|` of the
//!   mean tangents `T_u = 1/nS sum_i (S_x X_u + S_y Y_u)` (and `T_v`), `R_i = (X, Y)`;
//!   `dJ = alpha . dT_u + beta . dT_v` with `alpha = (|T_v|^2 T_u - (T_u.T_v) T_v) / J`,
//!   `beta = (|T_u|^2 T_v - (T_u.T_v) T_u) / J`, and `dT_u` needs the second partials of `S_i`
//!   and the derivatives `N_k,u`, `N_k,v` of the reparameterization basis.

use splinessm_covariance::rule::{gauss_on_breaks, midpoint, union_breaks, TensorRule};
use splinessm_covariance::Formulation;
use splinessm_geometry::{BSplineSurface, KnotVector, SurfaceReparam};

use crate::curve_objective::{Evaluation, Integration};
use crate::eigen::{centered, spectral, SpectralGradient};
use crate::parallel::per_shape;

/// How many curve points' work one surface point of the rule is, for [`per_shape`].
const SURFACE_POINT_COST: usize = 4;

/// The description length of a surface population as a function of its reparameterizations.
#[derive(Debug, Clone)]
pub struct SurfaceObjective {
    surfaces: Vec<BSplineSurface>,
    knots: (KnotVector, KnotVector),
    formulation: Formulation,
    rule: TensorRule,
    /// Formulation II by Gauss: weights `|J|` of the mean shape at the rule's points.
    jacobian: bool,
    lambda_cut: f64,
}

/// Why a surface objective cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SurfaceObjectiveError {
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
        let jacobian =
            formulation == Formulation::II && matches!(integration, Integration::Gauss(_));
        Ok(Self {
            surfaces,
            knots,
            formulation,
            rule,
            jacobian,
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
        // Basis of the reparameterization knots and its derivative at the rule's nodes.
        let basis_at = |k: &KnotVector, t: f64| {
            let span = k.find_span(t);
            let ders = k.basis_derivatives(span, t, 1);
            (span, ders[0].clone(), ders[1].clone())
        };
        let bu: Vec<(usize, Vec<f64>, Vec<f64>)> =
            self.rule.u.nodes.iter().map(|&u| basis_at(ku, u)).collect();
        let bv: Vec<(usize, Vec<f64>, Vec<f64>)> =
            self.rule.v.nodes.iter().map(|&v| basis_at(kv, v)).collect();
        let jac = self.jacobian;
        let order = if jac && with_gradient {
            2
        } else {
            usize::from(with_gradient || jac)
        };
        // Per shape (in parallel when there is enough work): samples and first partials of
        // S_i(R_i); for formulation II by Gauss also the chain-rule tangents A = dS(R)/du,
        // B = dS(R)/dv, the second partials of S, and the partials of R.
        let with_second = jac && with_gradient;
        // A surface point costs several curve points (two maps, allocated partials).
        let sampled = per_shape(ns, ns * ng * SURFACE_POINT_COST, |i| {
            let map = reparams[i].as_surface();
            let mut x = vec![0.0; ng * dim];
            let mut sx = vec![0.0; ng * dim];
            let mut sy = vec![0.0; ng * dim];
            let mut tan = vec![0.0; if jac { ng * 2 * dim } else { 0 }];
            let mut second = vec![0.0; if with_second { ng * 3 * dim } else { 0 }];
            let mut rjac = vec![0.0; if jac { ng * 4 } else { 0 }];
            for a in 0..nu {
                for b in 0..nv {
                    let rp =
                        map.partials(self.rule.u.nodes[a], self.rule.v.nodes[b], usize::from(jac));
                    let (rx, ry) = (rp[0][0][0], rp[0][0][1]);
                    let p = self.surfaces[i].partials(rx, ry, order);
                    let g = a * nv + b;
                    x[g * dim..(g + 1) * dim].copy_from_slice(&p[0][0]);
                    if order >= 1 {
                        sx[g * dim..(g + 1) * dim].copy_from_slice(&p[1][0]);
                        sy[g * dim..(g + 1) * dim].copy_from_slice(&p[0][1]);
                    }
                    if jac {
                        let (xu, yu, xv, yv) = (rp[1][0][0], rp[1][0][1], rp[0][1][0], rp[0][1][1]);
                        rjac[g * 4..g * 4 + 4].copy_from_slice(&[xu, yu, xv, yv]);
                        for c in 0..dim {
                            tan[g * 2 * dim + c] = p[1][0][c] * xu + p[0][1][c] * yu;
                            tan[g * 2 * dim + dim + c] = p[1][0][c] * xv + p[0][1][c] * yv;
                        }
                        if with_second {
                            for c in 0..dim {
                                second[g * 3 * dim + c] = p[2][0][c];
                                second[g * 3 * dim + dim + c] = p[1][1][c];
                                second[g * 3 * dim + 2 * dim + c] = p[0][2][c];
                            }
                        }
                    }
                }
            }
            (x, sx, sy, tan, second, rjac)
        });
        let (mut x, mut sx, mut sy) = (Vec::new(), Vec::new(), Vec::new());
        let (mut tan, mut second, mut rjac) = (Vec::new(), Vec::new(), Vec::new());
        for (xi, sxi, syi, ti, si, ri) in sampled {
            x.push(xi);
            sx.push(sxi);
            sy.push(syi);
            if jac {
                tan.push(ti);
                rjac.push(ri);
            }
            if with_second {
                second.push(si);
            }
        }
        let (mean, xc) = centered(&x);
        let grid = (self.formulation == Formulation::II && !jac)
            .then(|| AreaGrid::new(&mean, dim, nu, nv));
        // Formulation II by Gauss: mean tangents T_u, T_v and J = |T_u x T_v| (eq. 14).
        let base = self.rule.weights();
        let mut mean_tan = vec![0.0; ng * 2 * dim];
        let mut jv = vec![0.0; ng];
        let mut total = 1.0;
        if jac {
            for t in &tan {
                mean_tan
                    .iter_mut()
                    .zip(t)
                    .for_each(|(m, v)| *m += v / ns as f64);
            }
            for g in 0..ng {
                let (tu, tv) = mean_tan[g * 2 * dim..(g + 1) * 2 * dim].split_at(dim);
                let uu: f64 = tu.iter().map(|x| x * x).sum();
                let vv: f64 = tv.iter().map(|x| x * x).sum();
                let uv: f64 = tu.iter().zip(tv).map(|(a, b)| a * b).sum();
                jv[g] = (uu * vv - uv * uv).max(0.0).sqrt();
            }
            total = base.iter().zip(&jv).map(|(w, j)| w * j).sum();
        }
        let omega = match &grid {
            Some(g) => g.omega.clone(),
            None if jac => base.iter().zip(&jv).map(|(w, j)| w * j / total).collect(),
            None => base.clone(),
        };
        let (lambda, dl, spectral_gradient) =
            spectral(&xc, &omega, dim, self.lambda_cut, with_gradient);
        let Some(SpectralGradient {
            mut dx,
            q,
            qbar,
            scale,
        }) = spectral_gradient
        else {
            return Evaluation {
                description_length: dl,
                eigenvalues: lambda,
                gradient: None,
            };
        };
        if let Some(grid) = &grid {
            let mut common = vec![0.0; ng * dim];
            grid.add_landmark_gradient(&q, qbar, scale / ns as f64, &mut common);
            for dxi in dx.iter_mut() {
                dxi.iter_mut().zip(&common).for_each(|(a, b)| *a += b);
            }
        }
        let mut grad = vec![vec![0.0; nu_r * nv_r * 2]; ns];
        if jac {
            for i in 0..ns {
                for (a, (su, nu_v, nu_d)) in bu.iter().enumerate() {
                    for (b, (sv, nv_v, nv_d)) in bv.iter().enumerate() {
                        let g = a * nv + b;
                        if jv[g] == 0.0 {
                            continue;
                        }
                        let coef = scale * base[g] / total * (q[g] - qbar) / ns as f64;
                        // dJ = alpha . dT_u + beta . dT_v.
                        let (tu, tv) = mean_tan[g * 2 * dim..(g + 1) * 2 * dim].split_at(dim);
                        let uu: f64 = tu.iter().map(|x| x * x).sum();
                        let vv: f64 = tv.iter().map(|x| x * x).sum();
                        let uv: f64 = tu.iter().zip(tv).map(|(a, b)| a * b).sum();
                        let alpha: Vec<f64> = (0..dim)
                            .map(|c| (vv * tu[c] - uv * tv[c]) / jv[g])
                            .collect();
                        let beta: Vec<f64> = (0..dim)
                            .map(|c| (uu * tv[c] - uv * tu[c]) / jv[g])
                            .collect();
                        let [xu, yu, xv, yv] = [
                            rjac[i][g * 4],
                            rjac[i][g * 4 + 1],
                            rjac[i][g * 4 + 2],
                            rjac[i][g * 4 + 3],
                        ];
                        let sec = &second[i][g * 3 * dim..(g + 1) * 3 * dim];
                        let (sxx, sxy, syy) = (&sec[..dim], &sec[dim..2 * dim], &sec[2 * dim..]);
                        let (gx, gy) = (
                            &sx[i][g * dim..(g + 1) * dim],
                            &sy[i][g * dim..(g + 1) * dim],
                        );
                        let dot = |w: &[f64], f: &dyn Fn(usize) -> f64| {
                            (0..dim).map(|c| w[c] * f(c)).sum::<f64>()
                        };
                        // Component 0 (the x coefficient of b_k) and 1 (the y coefficient).
                        let n0 = dot(&alpha, &|c| sxx[c] * xu + sxy[c] * yu)
                            + dot(&beta, &|c| sxx[c] * xv + sxy[c] * yv);
                        let n1 = dot(&alpha, &|c| sxy[c] * xu + syy[c] * yu)
                            + dot(&beta, &|c| sxy[c] * xv + syy[c] * yv);
                        let (u0, u1) = (dot(&alpha, &|c| gx[c]), dot(&alpha, &|c| gy[c]));
                        let (v0, v1) = (dot(&beta, &|c| gx[c]), dot(&beta, &|c| gy[c]));
                        for (r, (wu, du)) in nu_v.iter().zip(nu_d).enumerate() {
                            for (t, (wv, dv)) in nv_v.iter().zip(nv_d).enumerate() {
                                let k = (su - d + r) * nv_r + (sv - e + t);
                                let (n, nu_k, nv_k) = (wu * wv, du * wv, wu * dv);
                                grad[i][2 * k] += coef * (n0 * n + u0 * nu_k + v0 * nv_k);
                                grad[i][2 * k + 1] += coef * (n1 * n + u1 * nu_k + v1 * nv_k);
                            }
                        }
                    }
                }
            }
        }
        for i in 0..ns {
            for (a, (su, nbu, _)) in bu.iter().enumerate() {
                for (b, (sv, nbv, _)) in bv.iter().enumerate() {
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
