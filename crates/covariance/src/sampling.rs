//! Evaluation of a population at the points of a rule: `S_i(R_i(u_g))` for every shape `i`
//! and point `g` (eq. 35-37), and the derivatives of the mean shape that formulation II's
//! Jacobian needs (eq. 13-14, with the chain rule `d/du S_i(R_i(u)) = S_i'(R_i(u)) R_i'(u)`).
//!
//! Shapes that share a knot vector and have no reparameterization share one table of basis
//! values, so sampling them is a sparse matrix product with no allocation per point.

use rayon::prelude::*;
use splinessm_geometry::{BSplineCurve, BSplineSurface, KnotVector};

use crate::population::{CurvePopulation, SurfacePopulation};
use crate::rule::TensorRule;

/// Basis values and first derivatives of one knot vector at a list of parameters.
struct BasisTable {
    p: usize,
    spans: Vec<usize>,
    /// `values[(g * 2 + k) * (p + 1) + r]`: derivative `k` of basis `span - p + r` at node `g`.
    values: Vec<f64>,
}

impl BasisTable {
    fn new(knots: &KnotVector, nodes: &[f64]) -> Self {
        let p = knots.degree();
        let (a, b) = knots.domain();
        let mut spans = Vec::with_capacity(nodes.len());
        let mut values = Vec::with_capacity(nodes.len() * 2 * (p + 1));
        for &u in nodes {
            let u = u.clamp(a, b);
            let span = knots.find_span(u);
            let d = knots.basis_derivatives(span, u, 1);
            spans.push(span);
            values.extend_from_slice(&d[0]);
            values.extend_from_slice(&d[1]);
        }
        Self { p, spans, values }
    }

    /// Basis derivative `k` (0 or 1) at node `g`: `(first control index, p + 1 values)`.
    fn row(&self, g: usize, k: usize) -> (usize, &[f64]) {
        let w = self.p + 1;
        let start = (g * 2 + k) * w;
        (self.spans[g] - self.p, &self.values[start..start + w])
    }
}

/// Samples of a population at `n` points: `values[i]` holds `n * dim` numbers of shape `i`;
/// `mean_derivatives` holds, per point, the mean shape's derivative (curves: `dim` numbers)
/// or partials `S_u, S_v` (surfaces: `2 dim` numbers), when asked for.
pub struct Sampled {
    /// Per shape, `n * dim` coordinates, point after point.
    pub values: Vec<Vec<f64>>,
    /// Per point, the mean shape's derivatives, point after point.
    pub mean_derivatives: Option<Vec<f64>>,
}

fn add_scaled(out: &mut [f64], w: f64, x: &[f64]) {
    for (o, &v) in out.iter_mut().zip(x) {
        *o += w * v;
    }
}

/// One curve at `nodes` through its own table: values and (optionally) derivatives.
fn sample_curve(
    curve: &BSplineCurve,
    table: &BasisTable,
    chain: Option<&[f64]>,
    derivs: bool,
) -> (Vec<f64>, Vec<f64>) {
    let dim = curve.dim();
    let n = table.spans.len();
    let mut values = vec![0.0; n * dim];
    let mut d = if derivs {
        vec![0.0; n * dim]
    } else {
        Vec::new()
    };
    for g in 0..n {
        let (first, basis) = table.row(g, 0);
        let out = &mut values[g * dim..(g + 1) * dim];
        for (r, &w) in basis.iter().enumerate() {
            add_scaled(out, w, curve.control_point(first + r));
        }
        if derivs {
            let (first, basis) = table.row(g, 1);
            let scale = chain.map_or(1.0, |c| c[g]);
            let out = &mut d[g * dim..(g + 1) * dim];
            for (r, &w) in basis.iter().enumerate() {
                add_scaled(out, w * scale, curve.control_point(first + r));
            }
        }
    }
    (values, d)
}

/// Samples every curve at `S_i(R_i(u_g))`.
pub fn sample_curves(pop: &CurvePopulation, nodes: &[f64], derivatives: bool) -> Sampled {
    let curves = pop.curves();
    let reparams = pop.reparams();
    let shared = (!pop.is_reparameterized()
        && curves.iter().all(|c| c.knots() == curves[0].knots()))
    .then(|| BasisTable::new(curves[0].knots(), nodes));
    let per_shape: Vec<(Vec<f64>, Vec<f64>)> = curves
        .par_iter()
        .zip(reparams.par_iter())
        .map(|(curve, reparam)| match (&shared, reparam) {
            (Some(table), _) => sample_curve(curve, table, None, derivatives),
            (None, None) => sample_curve(
                curve,
                &BasisTable::new(curve.knots(), nodes),
                None,
                derivatives,
            ),
            (None, Some(r)) => {
                let (x, dx): (Vec<f64>, Vec<f64>) =
                    nodes.iter().map(|&u| r.eval_with_derivative(u)).unzip();
                sample_curve(
                    curve,
                    &BasisTable::new(curve.knots(), &x),
                    Some(&dx),
                    derivatives,
                )
            }
        })
        .collect();
    let mean_derivatives =
        derivatives.then(|| mean_of(per_shape.iter().map(|(_, d)| d.as_slice())));
    Sampled {
        values: per_shape.into_iter().map(|(v, _)| v).collect(),
        mean_derivatives,
    }
}

/// Mean of equally long vectors.
fn mean_of<'a>(rows: impl Iterator<Item = &'a [f64]>) -> Vec<f64> {
    let mut sum: Vec<f64> = Vec::new();
    let mut n = 0usize;
    for r in rows {
        if sum.is_empty() {
            sum = vec![0.0; r.len()];
        }
        add_scaled(&mut sum, 1.0, r);
        n += 1;
    }
    let inv = 1.0 / n.max(1) as f64;
    sum.iter_mut().for_each(|x| *x *= inv);
    sum
}

/// One surface on a tensor grid through tables in u and v: values and partials.
fn sample_surface_grid(
    s: &BSplineSurface,
    tu: &BasisTable,
    tv: &BasisTable,
    derivs: bool,
) -> (Vec<f64>, Vec<f64>) {
    let dim = s.dim();
    let (nu, nv) = (tu.spans.len(), tv.spans.len());
    let mut values = vec![0.0; nu * nv * dim];
    let mut d = if derivs {
        vec![0.0; nu * nv * 2 * dim]
    } else {
        Vec::new()
    };
    let (p, q) = s.degree();
    // temp[k][s][c]: u-derivative k of the u-collapsed row for v-index s.
    let mut temp = vec![0.0; 2 * (q + 1) * dim];
    for a in 0..nu {
        for b in 0..nv {
            let (fv, bv0) = tv.row(b, 0);
            let (_, bv1) = tv.row(b, 1);
            let kmax = if derivs { 2 } else { 1 };
            temp.iter_mut().for_each(|x| *x = 0.0);
            for k in 0..kmax {
                let (fu, bu) = tu.row(a, k);
                for sidx in 0..=q {
                    let out = &mut temp[(k * (q + 1) + sidx) * dim..(k * (q + 1) + sidx + 1) * dim];
                    for (r, &w) in bu.iter().enumerate().take(p + 1) {
                        add_scaled(out, w, s.control_point(fu + r, fv + sidx));
                    }
                }
            }
            let g = a * nv + b;
            let out = &mut values[g * dim..(g + 1) * dim];
            for sidx in 0..=q {
                add_scaled(out, bv0[sidx], &temp[sidx * dim..(sidx + 1) * dim]);
            }
            if derivs {
                let (du, dv) = d[g * 2 * dim..(g + 1) * 2 * dim].split_at_mut(dim);
                for sidx in 0..=q {
                    add_scaled(
                        du,
                        bv0[sidx],
                        &temp[((q + 1) + sidx) * dim..((q + 1) + sidx + 1) * dim],
                    );
                    add_scaled(dv, bv1[sidx], &temp[sidx * dim..(sidx + 1) * dim]);
                }
            }
        }
    }
    (values, d)
}

/// One reparameterized surface at `S_i(R_i(u_a, v_b))`, with partials by the chain rule
/// `d/du S(R) = S_x dRx/du + S_y dRy/du` (and likewise for v).
fn sample_surface_reparam(
    s: &BSplineSurface,
    r: &splinessm_geometry::SurfaceReparam,
    rule: &TensorRule,
    derivs: bool,
) -> (Vec<f64>, Vec<f64>) {
    let dim = s.dim();
    let n = rule.len();
    let map = r.as_surface();
    let mut values = Vec::with_capacity(n * dim);
    let mut d = Vec::with_capacity(if derivs { n * 2 * dim } else { 0 });
    let order = usize::from(derivs);
    for &u in &rule.u.nodes {
        for &v in &rule.v.nodes {
            let rp = map.partials(u, v, order);
            let partials = s.partials(rp[0][0][0], rp[0][0][1], order);
            values.extend_from_slice(&partials[0][0]);
            if derivs {
                let (ru, rv) = (&rp[1][0], &rp[0][1]);
                let (sx, sy) = (&partials[1][0], &partials[0][1]);
                d.extend(sx.iter().zip(sy).map(|(x, y)| x * ru[0] + y * ru[1]));
                d.extend(sx.iter().zip(sy).map(|(x, y)| x * rv[0] + y * rv[1]));
            }
        }
    }
    (values, d)
}

/// Samples every surface on the tensor rule, at `S_i(R_i(u_a, v_b))`.
pub fn sample_surfaces(pop: &SurfacePopulation, rule: &TensorRule, derivatives: bool) -> Sampled {
    let surfaces = pop.surfaces();
    let same = surfaces
        .iter()
        .all(|s| s.knots_u() == surfaces[0].knots_u() && s.knots_v() == surfaces[0].knots_v());
    let shared = same.then(|| {
        (
            BasisTable::new(surfaces[0].knots_u(), &rule.u.nodes),
            BasisTable::new(surfaces[0].knots_v(), &rule.v.nodes),
        )
    });
    let per_shape: Vec<(Vec<f64>, Vec<f64>)> = surfaces
        .par_iter()
        .zip(pop.reparams().par_iter())
        .map(|(s, r)| match (r, &shared) {
            (Some(r), _) => sample_surface_reparam(s, r, rule, derivatives),
            (None, Some((tu, tv))) => sample_surface_grid(s, tu, tv, derivatives),
            (None, None) => {
                let tu = BasisTable::new(s.knots_u(), &rule.u.nodes);
                let tv = BasisTable::new(s.knots_v(), &rule.v.nodes);
                sample_surface_grid(s, &tu, &tv, derivatives)
            }
        })
        .collect();
    let mean_derivatives =
        derivatives.then(|| mean_of(per_shape.iter().map(|(_, d)| d.as_slice())));
    Sampled {
        values: per_shape.into_iter().map(|(v, _)| v).collect(),
        mean_derivatives,
    }
}
