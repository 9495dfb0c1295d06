//! The description length of a reparameterized curve population and its analytic gradient
//! (Sec. 5 of the paper).
//!
//! The covariance is a weighted Gram of samples `x_ig = S_i(R_i(u_g))` (eq. 35-37),
//! `C = 1/(nS-1) sum_g omega_g Xc_g Xc_g^T`, with `omega_g` the rule's weight (formulation I),
//! the rule's weight times `|J|` of the mean shape over its total (formulation II, Gauss), or
//! the arc length around the mean landmark over the total (formulation II, mid-point,
//! eq. 28-29). For an eigenpair `C v = lambda v` with `|v| = 1`,
//! `dlambda = v^T dC v` (eigenvalues distinct), so with `G = V diag(DL'(lambda)) V^T` and
//! `Z = P G Xc` (`P` removes the mean over shapes):
//!
//! * the samples give `dDL/dx_ig = 2 omega_g Z_ig / (nS - 1)`, and
//!   `dx_ig / db_ik = S_i'(R_i(u_g)) N_k(u_g)`;
//! * the weights give `dDL/domega_g = q_g / (nS - 1)` with `q_g = sum_i Xc_ig . Z_ig`, and
//!   `omega` depends on `b` through the mean shape: its tangent
//!   `T_g = 1/nS sum_i S_i'(R_i) R_i'` (Gauss, with
//!   `dT_g/db_ik = (S_i''(R_i) R_i' N_k + S_i'(R_i) N_k') / nS`) or its landmarks (mid-point).

use splinessm_covariance::Formulation;
use splinessm_geometry::quadrature::gauss_legendre;
use splinessm_geometry::{BSplineCurve, CurveReparam, KnotVector};

use crate::eigen::{centered, spectral, SpectralGradient};
use crate::parallel::per_shape;
use splinessm_geometry::Piecewise;

/// How the integral of the covariance is evaluated during the optimization.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integration {
    /// Gauss-Legendre with this many points per span of the union of the reparameterizations'
    /// breakpoints and the shapes' breakpoints mapped back (eq. 45).
    Gauss(usize),
    /// `n` landmarks at the mid-points `(j + 1/2) / n` (eq. 26, 28), as in the paper's Sec. 6.4.
    Midpoint(usize),
}

/// The objective's value at one set of reparameterizations.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// Description length (eq. 47a).
    pub description_length: f64,
    /// Eigenvalues of the covariance, descending.
    pub eigenvalues: Vec<f64>,
    /// `dDL/db_ik` per shape `i` and coefficient `k` (when asked for).
    pub gradient: Option<Vec<Vec<f64>>>,
}

/// The description length of a curve population as a function of its reparameterizations.
#[derive(Debug, Clone)]
pub struct CurveObjective {
    curves: Vec<BSplineCurve>,
    pieces: Vec<Piecewise>,
    /// The reparameterization basis as one piecewise polynomial of dimension `nb`.
    basis: Piecewise,
    knots: KnotVector,
    formulation: Formulation,
    integration: Integration,
    lambda_cut: f64,
}

/// Per node: first nonzero reparameterization basis function, `N_k` and `N_k'` there
/// (`d + 1` values each per node, flat).
struct NodeBasis {
    first: Vec<usize>,
    n: Vec<f64>,
    dn: Vec<f64>,
    width: usize,
}

impl NodeBasis {
    fn row(&self, g: usize) -> (usize, &[f64], &[f64]) {
        let w = self.width;
        (
            self.first[g],
            &self.n[g * w..(g + 1) * w],
            &self.dn[g * w..(g + 1) * w],
        )
    }
}

impl CurveObjective {
    /// The objective of `curves` under reparameterizations on `knots`.
    pub fn new(
        curves: Vec<BSplineCurve>,
        knots: KnotVector,
        formulation: Formulation,
        integration: Integration,
        lambda_cut: f64,
    ) -> Self {
        let pieces = curves.iter().map(Piecewise::new).collect();
        let nb = knots.n_basis();
        let mut identity = vec![0.0; nb * nb];
        (0..nb).for_each(|k| identity[k * nb + k] = 1.0);
        let basis = Piecewise::new(
            &BSplineCurve::from_flat(knots.clone(), nb, identity)
                .expect("the identity net fits its knots"),
        );
        Self {
            curves,
            pieces,
            basis,
            knots,
            formulation,
            integration,
            lambda_cut,
        }
    }

    /// The reparameterization knots.
    pub fn knots(&self) -> &KnotVector {
        &self.knots
    }

    /// The curves.
    pub fn curves(&self) -> &[BSplineCurve] {
        &self.curves
    }

    /// `lambda_cut`.
    pub fn lambda_cut(&self) -> f64 {
        self.lambda_cut
    }

    /// Nodes and weights of the rule for these reparameterizations.
    pub fn rule(&self, reparams: &[CurveReparam]) -> (Vec<f64>, Vec<f64>) {
        match self.integration {
            Integration::Midpoint(n) => (
                (0..n).map(|j| (j as f64 + 0.5) / n as f64).collect(),
                vec![1.0 / n as f64; n],
            ),
            Integration::Gauss(n) => {
                let mut breaks: Vec<f64> = self.knots.breakpoints();
                for (c, r) in self.curves.iter().zip(reparams) {
                    breaks.extend(
                        c.knots()
                            .breakpoints()
                            .iter()
                            .map(|&x| self.inverse(r.coefficients(), x)),
                    );
                }
                let breaks = splinessm_covariance::rule::union_breaks([breaks]);
                let reference = gauss_legendre(n.clamp(1, 64)).expect("clamped to 1..=64");
                let mut nodes = Vec::new();
                let mut weights = Vec::new();
                for w in breaks.windows(2) {
                    let r = reference.mapped((-1.0, 1.0), w[0], w[1]);
                    nodes.extend(r.nodes);
                    weights.extend(r.weights);
                }
                (nodes, weights)
            }
        }
    }

    /// The reparameterization basis and its derivative at the nodes, without allocating per
    /// node.
    fn node_basis(&self, nodes: &[f64]) -> NodeBasis {
        let d = self.knots.degree();
        let w = d + 1;
        let mut buf = vec![0.0; 3 * w];
        let mut out = NodeBasis {
            first: vec![0; nodes.len()],
            n: vec![0.0; nodes.len() * w],
            dn: vec![0.0; nodes.len() * w],
            width: w,
        };
        for (g, &u) in nodes.iter().enumerate() {
            let first = self.knots.find_span(u) - d;
            self.basis.eval2_coordinates(u, first, w, &mut buf);
            out.first[g] = first;
            for k in 0..w {
                out.n[g * w + k] = buf[k];
                out.dn[g * w + k] = buf[w + k];
            }
        }
        out
    }

    /// `R^{-1}(x)` for coefficients `b` (eq. 45), by safeguarded Newton iteration.
    fn inverse(&self, b: &[f64], x: f64) -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        if x >= 1.0 {
            return 1.0;
        }
        let d = self.knots.degree();
        let w = d + 1;
        let mut buf = vec![0.0; 3 * w];
        let (mut lo, mut hi, mut u) = (0.0f64, 1.0f64, x);
        for _ in 0..100 {
            let first = self.knots.find_span(u) - d;
            self.basis.eval2_coordinates(u, first, w, &mut buf);
            let b = &b[first..first + w];
            let r: f64 = buf[..w].iter().zip(b).map(|(n, b)| n * b).sum();
            let dr: f64 = buf[w..2 * w].iter().zip(b).map(|(n, b)| n * b).sum();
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
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            if (next - u).abs() <= 4.0 * f64::EPSILON || hi - lo <= f64::EPSILON {
                return next;
            }
            u = next;
        }
        u
    }

    /// The description length, eigenvalues and (optionally) the gradient in the coefficients.
    pub fn evaluate(&self, reparams: &[CurveReparam], with_gradient: bool) -> Evaluation {
        let ns = self.curves.len();
        let dim = self.curves[0].dim();
        let d = self.knots.degree();
        let (nodes, w) = self.rule(reparams);
        let ng = nodes.len();
        let basis = self.node_basis(&nodes);
        // Samples, first and second derivatives of each shape at R_i(u_g), and R_i'(u_g),
        // shape by shape (in parallel when there is enough work).
        let sampled = per_shape(ns, ns * ng, |i| {
            let b = reparams[i].coefficients();
            let (mut x, mut s1, mut s2) = (
                vec![0.0; ng * dim],
                vec![0.0; ng * dim],
                vec![0.0; ng * dim],
            );
            let mut rp = vec![0.0; ng];
            let mut ders = vec![0.0; 3 * dim];
            for g in 0..ng {
                let (first, n, dn) = basis.row(g);
                let r: f64 = n.iter().zip(&b[first..]).map(|(n, b)| n * b).sum();
                rp[g] = dn.iter().zip(&b[first..]).map(|(n, b)| n * b).sum();
                self.pieces[i].eval2(r, &mut ders);
                // Element by element: `copy_from_slice` of 2 or 3 numbers is a call to
                // memmove, which took a fifth of the time of an evaluation.
                for c in 0..dim {
                    x[g * dim + c] = ders[c];
                    s1[g * dim + c] = ders[dim + c];
                    s2[g * dim + c] = ders[2 * dim + c];
                }
            }
            (x, s1, s2, rp)
        });
        let mut x = Vec::with_capacity(ns);
        let mut s1 = Vec::with_capacity(ns);
        let mut s2 = Vec::with_capacity(ns);
        let mut rp = Vec::with_capacity(ns);
        for (a, b, c, r) in sampled {
            x.push(a);
            s1.push(b);
            s2.push(c);
            rp.push(r);
        }
        let (mean, xc) = centered(&x);
        // Weights omega_g and what their gradient needs.
        let weights = match self.formulation {
            Formulation::I => Weights::Plain(w.clone()),
            Formulation::II => match self.integration {
                Integration::Gauss(_) => {
                    let tangent: Vec<f64> = (0..ng * dim)
                        .map(|k| {
                            (0..ns).map(|i| s1[i][k] * rp[i][k / dim]).sum::<f64>() / ns as f64
                        })
                        .collect();
                    let j: Vec<f64> = tangent
                        .chunks(dim)
                        .map(|t| t.iter().map(|v| v * v).sum::<f64>().sqrt())
                        .collect();
                    let total: f64 = w.iter().zip(&j).map(|(a, b)| a * b).sum();
                    Weights::Jacobian {
                        omega: w.iter().zip(&j).map(|(a, b)| a * b / total).collect(),
                        w: w.clone(),
                        total,
                        tangent,
                        j,
                    }
                }
                Integration::Midpoint(_) => Weights::Polyline(Polyline::new(&mean, dim)),
            },
        };
        let omega = weights.omega();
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
        let nb = self.knots.n_basis();
        if let Weights::Polyline(poly) = &weights {
            for dxi in dx.iter_mut() {
                poly.add_landmark_gradient(&q, qbar, scale / ns as f64, dxi);
            }
        }
        let grad = per_shape(ns, ns * ng, |i| {
            let mut grad = vec![0.0; nb];
            if let Weights::Jacobian {
                w,
                total,
                tangent,
                j,
                ..
            } = &weights
            {
                for g in 0..ng {
                    let (first, n, dn) = basis.row(g);
                    if j[g] == 0.0 {
                        continue;
                    }
                    let coef = scale * w[g] / total * (q[g] - qbar) / ns as f64 / j[g];
                    let t = &tangent[g * dim..(g + 1) * dim];
                    let a: f64 =
                        (0..dim).map(|c| t[c] * s2[i][g * dim + c]).sum::<f64>() * rp[i][g];
                    let bterm: f64 = (0..dim).map(|c| t[c] * s1[i][g * dim + c]).sum();
                    for k in 0..=d {
                        grad[first + k] += coef * (a * n[k] + bterm * dn[k]);
                    }
                }
            }
            for g in 0..ng {
                let (first, n, _) = basis.row(g);
                let dot: f64 = (0..dim)
                    .map(|c| dx[i][g * dim + c] * s1[i][g * dim + c])
                    .sum();
                for k in 0..=d {
                    grad[first + k] += dot * n[k];
                }
            }
            grad
        });
        Evaluation {
            description_length: dl,
            eigenvalues: lambda,
            gradient: Some(grad),
        }
    }
}

/// The weights `omega_g` of a formulation, with what their derivative needs.
enum Weights {
    Plain(Vec<f64>),
    Jacobian {
        omega: Vec<f64>,
        w: Vec<f64>,
        total: f64,
        tangent: Vec<f64>,
        j: Vec<f64>,
    },
    Polyline(Polyline),
}

impl Weights {
    fn omega(&self) -> Vec<f64> {
        match self {
            Weights::Plain(w) => w.clone(),
            Weights::Jacobian { omega, .. } => omega.clone(),
            Weights::Polyline(p) => p.omega.clone(),
        }
    }
}

/// Arc-length weights of the mean landmarks (eq. 29), normalized, with segment directions.
pub(crate) struct Polyline {
    omega: Vec<f64>,
    /// Unit direction of each segment `j -> j + 1` (zero for a zero-length segment).
    dirs: Vec<Vec<f64>>,
    length: f64,
}

impl Polyline {
    pub(crate) fn new(mean: &[f64], dim: usize) -> Self {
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
        let omega = (0..n)
            .map(|j| {
                let before = if j > 0 { seg[j - 1] } else { 0.0 };
                let after = if j + 1 < n { seg[j] } else { 0.0 };
                0.5 * (before + after) / length
            })
            .collect();
        Self {
            omega,
            dirs,
            length,
        }
    }

    /// Adds `scale * d(sum_j q_j omega_j)/d(mean landmark j)` to `out` (flat, per landmark):
    /// segment `s` contributes `a_s = ((q_s + q_{s+1}) / 2 - qbar) / L` along its direction.
    pub(crate) fn add_landmark_gradient(&self, q: &[f64], qbar: f64, scale: f64, out: &mut [f64]) {
        let dim = self.dirs.first().map_or(0, Vec::len);
        for (s, e) in self.dirs.iter().enumerate() {
            let a = ((q[s] + q[s + 1]) / 2.0 - qbar) / self.length * scale;
            for c in 0..dim {
                out[(s + 1) * dim + c] += a * e[c];
                out[s * dim + c] -= a * e[c];
            }
        }
    }
}
