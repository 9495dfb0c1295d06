//! Mergeable moments of a population on one common basis, and the shape model from them.
//!
//! For shapes without reparameterization on one basis (shared knots and degree), every
//! covariance of the coefficient road is a quadratic form in the mean-removed control
//! points, `C = Xc (M (x) I) Xc^T / (nS - 1)` ([`crate::coefficient`], eq. 20, 22 for the
//! exact mass matrix), and its nonzero spectrum is that of the small matrix (eq. 9)
//!
//! `K = (L (x) I)^T S (L (x) I) / (nS - 1)`, with `S = Xc^T Xc = sum_i (x_i - xbar)(x_i - xbar)^T`
//!
//! the scatter of the control points and `M = L L^T`. `M` is the exact mass matrix
//! (analytic formulation I), the rule's weighted mass matrix (formulation I by Gauss or
//! mid-points), or the one weighted by the Jacobian or the arc length of the *mean* shape
//! (formulation II, eq. 12-14, 28-30): in every case a function of the mean. So the count
//! `n`, the mean `xbar` and the scatter `S` determine the spectrum and the model (mean,
//! modes `phi_m = S (L (x) I) w_m / ((n - 1) lambda_m)` for the unit eigenvectors `w_m` of
//! `K`, eq. 9b) exactly, and they merge without the shapes (Chan, Golub and LeVeque 1979):
//!
//! `n = na + nb`, `delta = xbar_b - xbar_a`, `xbar = xbar_a + delta nb / n`,
//! `S = S_a + S_b + delta delta^T na nb / n`.
//!
//! A population split into shards gives, shard by shard and merged, the model of the whole
//! population to rounding. The scores of the shapes need a second pass over them (their
//! projection on the modes); a model from moments has none.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par, Side};
use splinessm_geometry::{
    common_basis_curves, common_basis_surfaces, BSplineCurve, BSplineSurface, KnotVector,
};

use crate::coefficient::factor;
use crate::error::CovarianceError;
use crate::family::Weighting;
use crate::formulation::{analytic_refused, curve_metric, integration_of, surface_metric};
use crate::mass::mass_factor;
use crate::model::ModelGeometry;
use crate::options::{CovarianceOptions, Method};

/// The common basis of the shapes whose moments are taken.
#[derive(Debug, Clone, PartialEq)]
pub enum Basis {
    /// Curves on one knot vector.
    Curve(KnotVector),
    /// Tensor-product surfaces on the knots in `u` and in `v`.
    Surface(KnotVector, KnotVector),
}

impl Basis {
    /// Basis functions (control points per shape).
    pub fn n_basis(&self) -> usize {
        match self {
            Basis::Curve(k) => k.n_basis(),
            Basis::Surface(u, v) => u.n_basis() * v.n_basis(),
        }
    }

    /// The highest degree, which sizes the Gauss rules (Table 2).
    pub fn degree(&self) -> usize {
        match self {
            Basis::Curve(k) => k.degree(),
            Basis::Surface(u, v) => u.degree().max(v.degree()),
        }
    }

    /// The basis in words (kind, degree, number of basis functions).
    pub fn describe(&self) -> String {
        match self {
            Basis::Curve(k) => format!(
                "curves of degree {} on {} knots ({} control points)",
                k.degree(),
                k.knots().len(),
                k.n_basis()
            ),
            Basis::Surface(u, v) => format!(
                "surfaces of degree ({}, {}) on {} x {} knots ({} x {} control points)",
                u.degree(),
                v.degree(),
                u.knots().len(),
                v.knots().len(),
                u.n_basis(),
                v.n_basis()
            ),
        }
    }
}

/// Count, mean and scatter of the control points of shapes on one basis, with the largest
/// coordinate seen (which sets the rounding floor below which a mode is noise).
#[derive(Debug, Clone, PartialEq)]
pub struct Moments {
    basis: Basis,
    dim: usize,
    count: u64,
    mean: Vec<f64>,
    scatter: Mat<f64>,
    max_abs: f64,
}

/// Why moments cannot be built, merged or read.
fn invalid(message: String) -> CovarianceError {
    CovarianceError::Unsupported(message)
}

impl Moments {
    /// Moments from their parts, checked: `mean` has `n_basis * dim` numbers, `scatter` is
    /// square of that order and symmetric, everything finite, `count >= 1`.
    ///
    /// # Errors
    /// [`CovarianceError::Unsupported`] naming the part that does not fit.
    pub fn from_parts(
        basis: Basis,
        dim: usize,
        count: u64,
        mean: Vec<f64>,
        scatter: Mat<f64>,
        max_abs: f64,
    ) -> Result<Self, CovarianceError> {
        let width = basis.n_basis() * dim;
        if dim == 0 {
            return Err(invalid("moments: the dimension is 0".into()));
        }
        if count == 0 {
            return Err(invalid("moments: the count of shapes is 0".into()));
        }
        if mean.len() != width {
            return Err(invalid(format!(
                "moments: the mean has {} numbers, but {} in dimension {dim} need {width}",
                mean.len(),
                basis.describe()
            )));
        }
        if scatter.nrows() != width || scatter.ncols() != width {
            return Err(invalid(format!(
                "moments: the scatter is {} x {}, but the mean has {width} numbers",
                scatter.nrows(),
                scatter.ncols()
            )));
        }
        if let Some(k) = mean.iter().position(|x| !x.is_finite()) {
            return Err(invalid(format!(
                "moments: mean entry {k} is not finite ({})",
                mean[k]
            )));
        }
        for j in 0..width {
            for i in 0..width {
                let x = scatter[(i, j)];
                if !x.is_finite() || x != scatter[(j, i)] {
                    return Err(invalid(format!(
                        "moments: scatter entry ({i}, {j}) is {x}: the scatter must be finite \
                         and symmetric"
                    )));
                }
            }
        }
        if !(max_abs.is_finite() && max_abs >= 0.0) {
            return Err(invalid(format!(
                "moments: the largest coordinate is {max_abs}"
            )));
        }
        Ok(Self {
            basis,
            dim,
            count,
            mean,
            scatter,
            max_abs,
        })
    }

    /// The moments of flat control arrays (`n_basis * dim` numbers each, control point
    /// after control point) on `basis`: the mean first, then the scatter of the rows less
    /// it (two passes, one matrix product).
    ///
    /// # Errors
    /// [`CovarianceError::Unsupported`] for no rows, a row of the wrong length or a
    /// coordinate that is not finite.
    pub fn of_rows(
        basis: Basis,
        dim: usize,
        rows: &[&[f64]],
        par: Par,
    ) -> Result<Self, CovarianceError> {
        let width = basis.n_basis() * dim;
        if rows.is_empty() {
            return Err(invalid("moments of no shapes".into()));
        }
        let mut max_abs = 0.0f64;
        for (i, r) in rows.iter().enumerate() {
            if r.len() != width {
                return Err(invalid(format!(
                    "shape {i} has {} control coordinates, but {} in dimension {dim} have {width}",
                    r.len(),
                    basis.describe()
                )));
            }
            for x in r.iter() {
                if !x.is_finite() {
                    return Err(invalid(format!(
                        "shape {i} has a control coordinate that is not finite ({x})"
                    )));
                }
                max_abs = max_abs.max(x.abs());
            }
        }
        let mean = splinessm_stats::mean_of_shapes(rows);
        let xc = Mat::from_fn(rows.len(), width, |i, k| rows[i][k] - mean[k]);
        let mut scatter = Mat::zeros(width, width);
        matmul(
            scatter.as_mut(),
            Accum::Replace,
            xc.transpose(),
            xc.as_ref(),
            1.0,
            par,
        );
        symmetrize(&mut scatter);
        Ok(Self {
            basis,
            dim,
            count: rows.len() as u64,
            mean,
            scatter,
            max_abs,
        })
    }

    /// The moments of curves, brought to their common basis first (degree elevation and
    /// knot refinement, exact).
    ///
    /// # Errors
    /// [`CovarianceError`] for no curves, curves without a common basis, or mixed dimensions.
    pub fn of_curves(curves: &[BSplineCurve], par: Par) -> Result<Self, CovarianceError> {
        let common = common_basis_curves(curves)?;
        let Some(first) = common.first() else {
            return Err(invalid("moments of no shapes".into()));
        };
        let dim = first.dim();
        if let Some(i) = common.iter().position(|c| c.dim() != dim) {
            return Err(CovarianceError::MixedDimensions {
                shape: i,
                dim: common[i].dim(),
                expected: dim,
            });
        }
        let rows: Vec<&[f64]> = common.iter().map(|c| c.control_flat()).collect();
        Self::of_rows(Basis::Curve(first.knots().clone()), dim, &rows, par)
    }

    /// The moments of surfaces on their common basis; as [`Moments::of_curves`].
    ///
    /// # Errors
    /// As [`Moments::of_curves`].
    pub fn of_surfaces(surfaces: &[BSplineSurface], par: Par) -> Result<Self, CovarianceError> {
        let common = common_basis_surfaces(surfaces)?;
        let Some(first) = common.first() else {
            return Err(invalid("moments of no shapes".into()));
        };
        let dim = first.dim();
        if let Some(i) = common.iter().position(|c| c.dim() != dim) {
            return Err(CovarianceError::MixedDimensions {
                shape: i,
                dim: common[i].dim(),
                expected: dim,
            });
        }
        let rows: Vec<&[f64]> = common.iter().map(|c| c.control_flat()).collect();
        let basis = Basis::Surface(first.knots_u().clone(), first.knots_v().clone());
        Self::of_rows(basis, dim, &rows, par)
    }

    /// Merges `other` into `self` (Chan et al.'s pairwise update, see the module docs).
    ///
    /// # Errors
    /// [`CovarianceError::Unsupported`] when the two are not on one basis in one dimension.
    pub fn merge(&mut self, other: &Moments) -> Result<(), CovarianceError> {
        if self.basis != other.basis || self.dim != other.dim {
            return Err(invalid(format!(
                "moments on different bases cannot be merged: {} in dimension {} and {} in \
                 dimension {}",
                self.basis.describe(),
                self.dim,
                other.basis.describe(),
                other.dim
            )));
        }
        let (na, nb) = (self.count as f64, other.count as f64);
        let n = na + nb;
        let delta: Vec<f64> = other
            .mean
            .iter()
            .zip(&self.mean)
            .map(|(b, a)| b - a)
            .collect();
        let f = na * nb / n;
        for (j, dj) in delta.iter().enumerate() {
            for (i, di) in delta.iter().enumerate() {
                self.scatter[(i, j)] += other.scatter[(i, j)] + f * di * dj;
            }
        }
        for (m, d) in self.mean.iter_mut().zip(&delta) {
            *m += d * nb / n;
        }
        self.count += other.count;
        self.max_abs = self.max_abs.max(other.max_abs);
        Ok(())
    }

    /// The basis.
    pub fn basis(&self) -> &Basis {
        &self.basis
    }

    /// Coordinates per control point.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of shapes.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// The mean control points (flat, control point after control point).
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// The scatter `S = sum_i (x_i - xbar)(x_i - xbar)^T` of the flat control points.
    pub fn scatter(&self) -> MatRef<'_, f64> {
        self.scatter.as_ref()
    }

    /// The largest absolute control coordinate of the shapes.
    pub fn max_abs(&self) -> f64 {
        self.max_abs
    }

    /// The factor `L` (`n_basis x n_basis`, dense) of the metric `M = L L^T` of `options`.
    fn metric_factor(
        &self,
        options: &CovarianceOptions,
    ) -> Result<(Mat<f64>, Option<usize>), CovarianceError> {
        let method = options.resolved_method();
        let integration = integration_of(
            options.formulation,
            method,
            options.points,
            (self.basis.degree(), 1),
            options.tolerance,
            matches!(self.basis, Basis::Curve(_)),
        );
        let Some(integration) = integration else {
            analytic_refused(options.formulation)?;
            return Ok((
                match &self.basis {
                    Basis::Curve(k) => mass_factor(k)?.to_dense("the factor of the mass matrix")?,
                    Basis::Surface(u, v) => kron(
                        &mass_factor(u)?.to_dense("the factor of the mass matrix in u")?,
                        &mass_factor(v)?.to_dense("the factor of the mass matrix in v")?,
                    ),
                },
                None,
            ));
        };
        integration.check()?;
        let weighting = Weighting::of(options.formulation, integration);
        let band = match &self.basis {
            Basis::Curve(k) => {
                let mean = BSplineCurve::from_flat(k.clone(), self.dim, self.mean.clone())?;
                // The error-controlled rule measures its error on the covariance it
                // integrates: shapes whose covariance is proportional to the population's
                // (the mean plus and minus each principal direction of the scatter) give it
                // the same pieces as the shapes themselves.
                let spread = match integration {
                    crate::family::Integration::Adaptive { .. } => self.spread_curves(k)?,
                    _ => vec![mean.clone()],
                };
                curve_metric(&spread, &mean, integration, weighting, self.size())?
            }
            Basis::Surface(u, v) => {
                let mean = BSplineSurface::from_flat(
                    u.clone(),
                    v.clone(),
                    self.dim,
                    u.n_basis(),
                    v.n_basis(),
                    self.mean.clone(),
                )?;
                surface_metric(
                    std::slice::from_ref(&mean),
                    &mean,
                    integration,
                    weighting,
                    self.size(),
                )?
            }
        };
        let l = factor(&band)?.to_dense("the factor of the metric")?;
        Ok((l, integration.points()))
    }

    /// The size of the shapes, against which a degenerate mean is judged: the root mean
    /// square distance of the control points from their centroid, from the mean and the
    /// scatter (as [`crate::formulation::size_of`] measures the shapes).
    fn size(&self) -> f64 {
        let d = self.dim;
        let n = self.mean.len() / d.max(1);
        if n == 0 || self.count == 0 {
            return 0.0;
        }
        let centroid: Vec<f64> = (0..d)
            .map(|c| (0..n).map(|j| self.mean[j * d + c]).sum::<f64>() / n as f64)
            .collect();
        let of_mean: f64 = (0..n)
            .map(|j| {
                (0..d)
                    .map(|c| (self.mean[j * d + c] - centroid[c]).powi(2))
                    .sum::<f64>()
            })
            .sum();
        let trace: f64 = (0..n * d).map(|k| self.scatter[(k, k)]).sum();
        ((of_mean + trace / self.count as f64) / n as f64).sqrt()
    }

    /// The mean plus and minus `sqrt(mu_k) u_k` for the eigenpairs of the scatter with
    /// `mu_k` above rounding: their scatter is `2 S`, their mean the mean.
    fn spread_curves(&self, knots: &KnotVector) -> Result<Vec<BSplineCurve>, CovarianceError> {
        let (values, vectors) = splinessm_stats::symmetric_eigen(self.scatter.as_ref(), Par::Seq)?;
        let top = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut out = Vec::new();
        for (k, &mu) in values.iter().enumerate() {
            if mu.is_nan() || mu <= top * 1e-14 {
                continue;
            }
            let r = mu.sqrt();
            for sign in [1.0, -1.0] {
                let control: Vec<f64> = (0..self.mean.len())
                    .map(|j| self.mean[j] + sign * r * vectors[(j, k)])
                    .collect();
                out.push(BSplineCurve::from_flat(knots.clone(), self.dim, control)?);
            }
        }
        if out.is_empty() {
            out.push(BSplineCurve::from_flat(
                knots.clone(),
                self.dim,
                self.mean.clone(),
            )?);
        }
        Ok(out)
    }

    /// The shape model of the population these moments came from, by `options` (its
    /// formulation and method; the coefficient road of [`crate::coefficient`]), keeping at
    /// most `max_modes` modes: the same eigenvalues, mean and modes as the model of the
    /// shapes themselves ([`crate::model`]) to rounding, modes up to their sign.
    ///
    /// # Errors
    /// [`CovarianceError::TooFewShapes`] for fewer than two shapes, and as the covariance
    /// of the shapes (analytic formulation II refused, rule counts, a degenerate mean).
    pub fn model(
        &self,
        options: &CovarianceOptions,
        max_modes: Option<usize>,
    ) -> Result<MomentModel, CovarianceError> {
        if self.count < 2 {
            return Err(CovarianceError::TooFewShapes(self.count as usize));
        }
        let par = options.par;
        let (l, points) = self.metric_factor(options)?;
        let (n, dim) = (l.nrows(), self.dim);
        let width = n * dim;
        // L (x) I_dim on the flat layout (control point after control point).
        let big = Mat::from_fn(width, width, |r, c| {
            if r % dim == c % dim {
                l[(r / dim, c / dim)]
            } else {
                0.0
            }
        });
        let denom = (self.count - 1) as f64;
        // T = S (L (x) I), K = (L (x) I)^T T / (n - 1).
        let mut t = Mat::zeros(width, width);
        matmul(
            t.as_mut(),
            Accum::Replace,
            self.scatter.as_ref(),
            big.as_ref(),
            1.0,
            par,
        );
        let mut k = Mat::zeros(width, width);
        matmul(
            k.as_mut(),
            Accum::Replace,
            big.transpose(),
            t.as_ref(),
            1.0 / denom,
            par,
        );
        symmetrize(&mut k);
        let evd = k
            .self_adjoint_eigen(Side::Lower)
            .map_err(|_| CovarianceError::Stats(splinessm_stats::StatsError::Eigen))?;
        let s = evd.S().column_vector();
        let u = evd.U();
        let ns = usize::try_from(self.count).unwrap_or(usize::MAX);
        let size = width.max(ns);
        let top = s[width - 1].abs();
        // The spectrum's rounding cut (as splinessm_stats::Spectrum), min(nS, width) values.
        let cut = top * f64::EPSILON * size as f64 * 16.0;
        let mut eigenvalues: Vec<f64> = (0..width)
            .rev()
            .map(|m| if s[m] <= cut { 0.0 } else { s[m] })
            .collect();
        eigenvalues.truncate(width.min(ns));
        let floor = (1e-12 * self.max_abs).powi(2);
        let rank = eigenvalues.iter().take_while(|&&x| x > floor).count();
        let keep = rank.min(max_modes.unwrap_or(usize::MAX));
        // phi_m = S (L (x) I) w_m / ((n - 1) lambda_m) = T w_m / ((n - 1) lambda_m).
        let w = Mat::from_fn(width, keep, |r, m| u[(r, width - 1 - m)]);
        let mut phi = Mat::zeros(width, keep);
        matmul(
            phi.as_mut(),
            Accum::Replace,
            t.as_ref(),
            w.as_ref(),
            1.0,
            par,
        );
        let modes: Vec<Vec<f64>> = (0..keep)
            .map(|m| {
                let s = 1.0 / (denom * eigenvalues[m]);
                (0..width).map(|r| phi[(r, m)] * s).collect()
            })
            .collect();
        let total: f64 = eigenvalues.iter().sum();
        let explained_variance = eigenvalues
            .iter()
            .map(|x| if total > 0.0 { x / total } else { 0.0 })
            .collect();
        let geometry = match &self.basis {
            Basis::Curve(kn) => {
                let to = |c: Vec<f64>| BSplineCurve::from_flat(kn.clone(), dim, c);
                ModelGeometry::Curves {
                    mean: to(self.mean.clone())?,
                    modes: modes.into_iter().map(to).collect::<Result<_, _>>()?,
                }
            }
            Basis::Surface(ku, kv) => {
                let (nu, nv) = (ku.n_basis(), kv.n_basis());
                let to =
                    |c: Vec<f64>| BSplineSurface::from_flat(ku.clone(), kv.clone(), dim, nu, nv, c);
                ModelGeometry::Surfaces {
                    mean: to(self.mean.clone())?,
                    modes: modes.into_iter().map(to).collect::<Result<_, _>>()?,
                }
            }
        };
        Ok(MomentModel {
            eigenvalues,
            explained_variance,
            geometry,
            method: options.resolved_method(),
            points,
        })
    }
}

/// A shape model from moments: what [`crate::model::ShapeModel`] holds but the scores.
#[derive(Debug, Clone)]
pub struct MomentModel {
    /// Eigenvalues, descending, `min(nS, n_basis dim)` of them (eq. 6).
    pub eigenvalues: Vec<f64>,
    /// `lambda_m / sum lambda`.
    pub explained_variance: Vec<f64>,
    /// Mean and modes.
    pub geometry: ModelGeometry,
    /// The method used.
    pub method: Method,
    /// Gauss points per span or mid-points per direction (`None`: analytic).
    pub points: Option<usize>,
}

/// `a (x) b`, index `(i * nb + k, j * mb + l)`.
fn kron(a: &Mat<f64>, b: &Mat<f64>) -> Mat<f64> {
    let (nb, mb) = (b.nrows(), b.ncols());
    Mat::from_fn(a.nrows() * nb, a.ncols() * mb, |r, c| {
        a[(r / nb, c / mb)] * b[(r % nb, c % mb)]
    })
}

/// Makes a product that is symmetric up to rounding exactly symmetric.
fn symmetrize(m: &mut Mat<f64>) {
    for j in 0..m.ncols() {
        for i in 0..j {
            let v = 0.5 * (m[(i, j)] + m[(j, i)]);
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
    }
}
