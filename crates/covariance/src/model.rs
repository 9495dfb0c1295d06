//! The statistical shape model (eq. 6 and 9): mean shape, modes and eigenvalues.
//!
//! With the unit eigenvectors `v_m` of the nS x nS covariance and the mean-removed control
//! points `Xc` on one basis, mode `m` is the B-spline displacement
//! `phi_m = Xc^T v_m / sqrt((nS - 1) lambda_m)` (eq. 9b). A shape of the model is
//! `Sbar + sum_m b_m sqrt(lambda_m) phi_m`; shape `i` of the population has
//! `b_m = sqrt(nS - 1) v_m[i]`, so `b` is measured in standard deviations. For formulations
//! whose metric is positive definite on the coefficients (analytic, Gauss), the modes are
//! orthonormal in that metric and the model reproduces every shape of the population.

use splinessm_geometry::limits::MAX_COORDINATES;
use splinessm_geometry::{
    common_basis_curves, common_basis_surfaces, compose_curve, compose_surface, curves_share_basis,
    BSplineCurve, BSplineSurface, ClosedCurve,
};
use splinessm_stats::Spectrum;

use crate::align::{align, AlignOptions, Metric, Similarity};
use crate::error::CovarianceError;
use crate::formulation::{curve_covariance, point_covariance, surface_covariance, Covariance};
use crate::mass::mass_matrix;
use crate::options::CovarianceOptions;
use crate::population::{CurvePopulation, PointPopulation, SurfacePopulation};

/// Options of a shape model.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ModelOptions {
    /// How the covariance is computed.
    pub covariance: CovarianceOptions,
    /// Procrustes alignment before the model, or none.
    pub align: Option<AlignOptions>,
    /// Keep at most this many modes (all nonzero ones when `None`).
    pub max_modes: Option<usize>,
}

/// The geometry of a model: mean and modes, of the population's kind.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelGeometry {
    /// Curves: mean curve and modes as B-spline displacements on the mean's basis.
    Curves {
        /// The mean shape.
        mean: BSplineCurve,
        /// The modes (control points are displacements).
        modes: Vec<BSplineCurve>,
    },
    /// Surfaces: mean and modes on one basis.
    Surfaces {
        /// The mean shape.
        mean: BSplineSurface,
        /// The modes.
        modes: Vec<BSplineSurface>,
    },
    /// Closed curves: mean and modes as closed B-splines on one periodic basis (the modes'
    /// control points are displacements).
    Closed {
        /// The mean shape.
        mean: ClosedCurve,
        /// The modes.
        modes: Vec<ClosedCurve>,
    },
    /// Landmarks: mean and modes as flat point arrays.
    Points {
        /// Coordinates per point.
        dim: usize,
        /// The grid of surface landmarks, if any.
        grid: Option<(usize, usize)>,
        /// The mean landmarks.
        mean: Vec<f64>,
        /// The modes.
        modes: Vec<Vec<f64>>,
    },
}

/// A statistical shape model.
#[derive(Debug, Clone)]
pub struct ShapeModel {
    /// All eigenvalues of the covariance, descending (eq. 6).
    pub eigenvalues: Vec<f64>,
    /// `lambda_m / sum lambda`, descending.
    pub explained_variance: Vec<f64>,
    /// Mean and modes (one mode per kept nonzero eigenvalue).
    pub geometry: ModelGeometry,
    /// The covariance the model was built from (possibly after alignment).
    pub covariance: Covariance,
    /// Scores `b[i][m]` of the population's shapes, in standard deviations.
    pub scores: Vec<Vec<f64>>,
    /// Procrustes iterations, when aligned.
    pub align_iterations: Option<usize>,
}

impl ShapeModel {
    /// Number of modes kept.
    pub fn n_modes(&self) -> usize {
        self.scores.first().map_or(0, Vec::len)
    }

    /// Flat control points (or landmarks) of `mean + sum_m b_m sqrt(lambda_m) phi_m`;
    /// missing `b_m` are 0.
    pub fn synthesize_flat(&self, b: &[f64]) -> Vec<f64> {
        self.geometry.synthesize_flat(&self.eigenvalues, b)
    }
}

impl ModelGeometry {
    /// Flat control points (or landmarks) of the mean and of every mode.
    pub fn flats(&self) -> (&[f64], Vec<&[f64]>) {
        match self {
            ModelGeometry::Curves { mean, modes } => (
                mean.control_flat(),
                modes.iter().map(|m| m.control_flat()).collect(),
            ),
            ModelGeometry::Closed { mean, modes } => (
                mean.control_flat(),
                modes.iter().map(|m| m.control_flat()).collect(),
            ),
            ModelGeometry::Surfaces { mean, modes } => (
                mean.control_flat(),
                modes.iter().map(|m| m.control_flat()).collect(),
            ),
            ModelGeometry::Points { mean, modes, .. } => {
                (mean, modes.iter().map(Vec::as_slice).collect())
            }
        }
    }

    /// Flat control points (or landmarks) of `mean + sum_m b_m sqrt(lambda_m) phi_m` for
    /// the model's `eigenvalues`; missing `b_m` are 0 (eq. 9b: `b` in standard deviations).
    pub fn synthesize_flat(&self, eigenvalues: &[f64], b: &[f64]) -> Vec<f64> {
        let (mean, modes) = self.flats();
        let mut out = mean.to_vec();
        for (m, phi) in modes.iter().enumerate() {
            let w = b.get(m).copied().unwrap_or(0.0) * eigenvalues[m].max(0.0).sqrt();
            for (o, p) in out.iter_mut().zip(phi.iter()) {
                *o += w * p;
            }
        }
        out
    }
}

/// Mean, modes and scores.
pub(crate) type ModesAndScores = (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>);

/// Modes `phi_m = Xc^T v_m / sqrt((nS - 1) lambda_m)` and scores from the covariance.
pub(crate) fn modes_and_scores(
    spectrum: &Spectrum,
    controls: &[&[f64]],
    opts: &ModelOptions,
) -> Result<ModesAndScores, CovarianceError> {
    let ns = controls.len();
    let width = controls[0].len();
    let mean = splinessm_stats::mean_of_shapes(controls);
    // A mode is kept when its eigenvalue stands above the rounding of the data itself: the
    // spectrum's own cutoff is relative to its largest eigenvalue, which is itself rounding
    // noise when the shapes are all equal (a variance below (1e-12 |x|_max)^2 is noise).
    let scale = controls
        .iter()
        .flat_map(|c| c.iter())
        .fold(0.0f64, |a, x| a.max(x.abs()));
    let floor = (1e-12 * scale).powi(2);
    let rank = spectrum
        .eigenvalues
        .iter()
        .take_while(|&&l| l > floor)
        .count();
    let keep = rank.min(opts.max_modes.unwrap_or(usize::MAX));
    let mut modes = Vec::with_capacity(keep);
    for m in 0..keep {
        let lambda = spectrum.eigenvalues[m];
        let s = 1.0 / (((ns - 1) as f64) * lambda).sqrt();
        let mut phi = vec![0.0; width];
        for (i, c) in controls.iter().enumerate() {
            let v = spectrum.shape_vectors[(i, m)] * s;
            for ((p, x), mu) in phi.iter_mut().zip(c.iter()).zip(&mean) {
                *p += v * (x - mu);
            }
        }
        modes.push(phi);
    }
    let root = ((ns - 1) as f64).sqrt();
    let scores = (0..ns)
        .map(|i| {
            (0..keep)
                .map(|m| root * spectrum.shape_vectors[(i, m)])
                .collect()
        })
        .collect();
    Ok((mean, modes, scores))
}

pub(crate) fn explained(eigenvalues: &[f64]) -> Vec<f64> {
    let total: f64 = eigenvalues.iter().sum();
    eigenvalues
        .iter()
        .map(|l| if total > 0.0 { l / total } else { 0.0 })
        .collect()
}

/// The shapes `S_i(R_i(u))` of a curve population as B-splines: each reparameterized
/// shape composed exactly ([`compose_curve`], eq. 38-41, degree `p d`), the others as they
/// are.
///
/// # Errors
/// [`CovarianceError::Compose`] naming the shape, and for a common basis beyond
/// [`MAX_COORDINATES`] numbers.
pub fn composed_curves(pop: &CurvePopulation) -> Result<Vec<BSplineCurve>, CovarianceError> {
    let curves = pop
        .curves()
        .iter()
        .zip(pop.reparams())
        .enumerate()
        .map(|(shape, (c, r))| match r {
            None => Ok(c.clone()),
            Some(r) => {
                compose_curve(c, r).map_err(|source| CovarianceError::Compose { shape, source })
            }
        })
        .collect::<Result<Vec<_>, _>>()?;
    if pop.is_reparameterized() {
        // The common basis holds every shape's breakpoints with the largest degree.
        let breaks =
            crate::rule::union_breaks(curves.iter().map(|c| c.knots().breakpoints()), (0.0, 1.0));
        let degree = curves.iter().map(BSplineCurve::degree).max().unwrap_or(1);
        check_common(&[breaks.len() - 1], &[degree], pop.dim(), curves.len())?;
    }
    Ok(curves)
}

/// The shapes `S_i(R_i(u, v))` of a surface population as B-splines ([`compose_surface`]):
/// exact where every patch of `R_i` maps into one patch of `S_i`, refused otherwise.
///
/// # Errors
/// As [`composed_curves`].
pub fn composed_surfaces(pop: &SurfacePopulation) -> Result<Vec<BSplineSurface>, CovarianceError> {
    let surfaces =
        pop.surfaces()
            .iter()
            .zip(pop.reparams())
            .enumerate()
            .map(|(shape, (s, r))| match r {
                None => Ok(s.clone()),
                Some(r) => compose_surface(s, r)
                    .map_err(|source| CovarianceError::Compose { shape, source }),
            })
            .collect::<Result<Vec<_>, _>>()?;
    if pop.is_reparameterized() {
        let breaks = |f: fn(&BSplineSurface) -> Vec<f64>| {
            crate::rule::union_breaks(surfaces.iter().map(f), (0.0, 1.0)).len() - 1
        };
        let su = breaks(|s| s.knots_u().breakpoints());
        let sv = breaks(|s| s.knots_v().breakpoints());
        let pu = surfaces.iter().map(|s| s.degree().0).max().unwrap_or(1);
        let pv = surfaces.iter().map(|s| s.degree().1).max().unwrap_or(1);
        check_common(&[su, sv], &[pu, pv], pop.dim(), surfaces.len())?;
    }
    Ok(surfaces)
}

/// Refuses a common basis of `spans` pieces of `degree` (per direction) for `shapes` shapes
/// that would hold more than [`MAX_COORDINATES`] numbers, before it is built.
fn check_common(
    spans: &[usize],
    degree: &[usize],
    dim: usize,
    shapes: usize,
) -> Result<(), CovarianceError> {
    let total = spans
        .iter()
        .zip(degree)
        .try_fold(dim.saturating_mul(shapes), |acc, (&s, &p)| {
            s.checked_mul(p)?.checked_add(1)?.checked_mul(acc)
        });
    if total.is_none_or(|t| t > MAX_COORDINATES) {
        return Err(CovarianceError::Unsupported(format!(
            "the composed shapes on their common basis ({} spans of degree {}) would hold {} \
             coordinates, more than {MAX_COORDINATES}: choose reparameterizations with fewer \
             coefficients, or model landmarks of the shapes",
            spans
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(" x "),
            degree
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(" x "),
            total.map_or("more than 2^64".into(), |t| t.to_string())
        )));
    }
    Ok(())
}

/// Generalized Procrustes alignment of curves ([`crate::align`]) in the metric of the
/// integrated squared distance: the curves are brought to their common basis first. Returns
/// the aligned curves (on that basis) and the iterations done.
///
/// # Errors
/// [`CovarianceError`] when the curves have no common basis or an SVD fails.
pub fn align_curves(
    curves: Vec<BSplineCurve>,
    options: &AlignOptions,
) -> Result<(Vec<BSplineCurve>, usize), CovarianceError> {
    let common = common_basis_curves(&curves)?;
    let dim = common[0].dim();
    let knots = common[0].knots().clone();
    let flat: Vec<Vec<f64>> = common.iter().map(|c| c.control_flat().to_vec()).collect();
    let out = align(
        &flat,
        dim,
        &Metric::band(crate::mass::mass_band(&knots)),
        options,
    )?;
    let aligned = out
        .shapes
        .into_iter()
        .map(|c| BSplineCurve::from_flat(knots.clone(), dim, c))
        .collect::<Result<_, _>>()?;
    Ok((aligned, out.iterations))
}

/// The Procrustes motions of the shapes `S_i(R_i(u))` of a curve population: the shapes
/// are composed exactly ([`composed_curves`]) and aligned on their common basis
/// ([`align_curves`]); motion `i` applied to the control points of `S_i` moves
/// `S_i(R_i(u))` onto its aligned place, `R_i` unchanged. Returns the motions and the
/// iterations done. The commands take the cheaper road of the same integrals,
/// [`crate::sampled_align::curve_motions`] (samples on an exact rule); this one is its
/// independent check (`tests/sampled_motions.rs`: equal to 1e-10).
///
/// # Errors
/// As [`composed_curves`] and [`align_curves`].
pub fn curve_motions(
    pop: &CurvePopulation,
    options: &AlignOptions,
) -> Result<(Vec<Similarity>, usize), CovarianceError> {
    let common = common_basis_curves(&composed_curves(pop)?)?;
    let dim = common[0].dim();
    let flat: Vec<Vec<f64>> = common.iter().map(|c| c.control_flat().to_vec()).collect();
    let metric = Metric::band(crate::mass::mass_band(common[0].knots()));
    let out = align(&flat, dim, &metric, options)?;
    Ok((out.transforms, out.iterations))
}

/// The Procrustes motions of the shapes `S_i(R_i(u, v))` of a surface population, as
/// [`curve_motions`] (the composition must exist, [`composed_surfaces`]).
///
/// # Errors
/// As [`composed_surfaces`] and [`align_surfaces`].
pub fn surface_motions(
    pop: &SurfacePopulation,
    options: &AlignOptions,
) -> Result<(Vec<Similarity>, usize), CovarianceError> {
    let common = common_basis_surfaces(&composed_surfaces(pop)?)?;
    let dim = common[0].dim();
    let flat: Vec<Vec<f64>> = common.iter().map(|c| c.control_flat().to_vec()).collect();
    let metric = Metric::surface(
        mass_matrix(common[0].knots_u())?,
        mass_matrix(common[0].knots_v())?,
    );
    let out = align(&flat, dim, &metric, options)?;
    Ok((out.transforms, out.iterations))
}

/// Generalized Procrustes alignment of surfaces on their common basis, in the metric
/// `Mu (x) Mv` of the integrated squared distance; as [`align_curves`].
///
/// # Errors
/// As [`align_curves`].
pub fn align_surfaces(
    surfaces: Vec<BSplineSurface>,
    options: &AlignOptions,
) -> Result<(Vec<BSplineSurface>, usize), CovarianceError> {
    let common = common_basis_surfaces(&surfaces)?;
    let dim = common[0].dim();
    let (ku, kv) = (common[0].knots_u().clone(), common[0].knots_v().clone());
    let (nu, nv) = common[0].n_control();
    let flat: Vec<Vec<f64>> = common.iter().map(|c| c.control_flat().to_vec()).collect();
    let metric = Metric::surface(mass_matrix(&ku)?, mass_matrix(&kv)?);
    let out = align(&flat, dim, &metric, options)?;
    let aligned = out
        .shapes
        .into_iter()
        .map(|c| BSplineSurface::from_flat(ku.clone(), kv.clone(), dim, nu, nv, c))
        .collect::<Result<_, _>>()?;
    Ok((aligned, out.iterations))
}

/// Generalized Procrustes alignment of landmark sets (identity metric); as
/// [`align_curves`].
///
/// # Errors
/// As [`align_curves`].
pub fn align_points(
    pop: &PointPopulation,
    options: &AlignOptions,
) -> Result<(PointPopulation, usize), CovarianceError> {
    let out = align(
        pop.shapes(),
        pop.dim(),
        &Metric::landmarks(pop.n_points()),
        options,
    )?;
    Ok((
        PointPopulation::try_new(pop.dim(), out.shapes, pop.grid())?,
        out.iterations,
    ))
}

/// The shape model of a curve population (on the common basis of its shapes). A
/// reparameterized shape is modelled as the B-spline `S_i(R_i(u))`, composed exactly
/// ([`composed_curves`]), so the model is the continuous model of the reparameterized
/// population in every formulation and method.
///
/// # Errors
/// [`CovarianceError`] from the composition or the covariance.
pub fn curve_model(
    pop: &CurvePopulation,
    opts: &ModelOptions,
) -> Result<ShapeModel, CovarianceError> {
    let dim = pop.dim();
    let composed = composed_curves(pop)?;
    // Curves on one knot vector are their own common basis (no copy of them).
    let mut common = if curves_share_basis(&composed) {
        composed
    } else {
        common_basis_curves(&composed)?
    };
    let knots = common[0].knots().clone();
    let mut align_iterations = None;
    if let Some(a) = &opts.align {
        let (aligned, iterations) = align_curves(common, a)?;
        common = aligned;
        align_iterations = Some(iterations);
    }
    let pop = CurvePopulation::try_new(common, vec![])?;
    let cov = curve_covariance(&pop, &opts.covariance)?;
    let controls: Vec<&[f64]> = pop.curves().iter().map(|c| c.control_flat()).collect();
    let spectrum = cov.spectrum(opts.covariance.par)?;
    let (mean, modes, scores) = modes_and_scores(&spectrum, &controls, opts)?;
    let to_curve = |c: Vec<f64>| BSplineCurve::from_flat(knots.clone(), dim, c);
    Ok(ShapeModel {
        explained_variance: explained(&spectrum.eigenvalues),
        eigenvalues: spectrum.eigenvalues,
        geometry: ModelGeometry::Curves {
            mean: to_curve(mean)?,
            modes: modes.into_iter().map(to_curve).collect::<Result<_, _>>()?,
        },
        covariance: cov,
        scores,
        align_iterations,
    })
}

/// The shape model of a surface population; reparameterized shapes are composed exactly
/// where that is possible ([`composed_surfaces`]).
///
/// # Errors
/// As [`curve_model`].
pub fn surface_model(
    pop: &SurfacePopulation,
    opts: &ModelOptions,
) -> Result<ShapeModel, CovarianceError> {
    let dim = pop.dim();
    let mut common = common_basis_surfaces(&composed_surfaces(pop)?)?;
    let (ku, kv) = (common[0].knots_u().clone(), common[0].knots_v().clone());
    let (nu, nv) = common[0].n_control();
    let mut align_iterations = None;
    if let Some(a) = &opts.align {
        let (aligned, iterations) = align_surfaces(common, a)?;
        common = aligned;
        align_iterations = Some(iterations);
    }
    let pop = SurfacePopulation::try_new(common, vec![])?;
    let cov = surface_covariance(&pop, &opts.covariance)?;
    let controls: Vec<&[f64]> = pop.surfaces().iter().map(|c| c.control_flat()).collect();
    let spectrum = cov.spectrum(opts.covariance.par)?;
    let (mean, modes, scores) = modes_and_scores(&spectrum, &controls, opts)?;
    let to_surface =
        |c: Vec<f64>| BSplineSurface::from_flat(ku.clone(), kv.clone(), dim, nu, nv, c);
    Ok(ShapeModel {
        explained_variance: explained(&spectrum.eigenvalues),
        eigenvalues: spectrum.eigenvalues,
        geometry: ModelGeometry::Surfaces {
            mean: to_surface(mean)?,
            modes: modes
                .into_iter()
                .map(to_surface)
                .collect::<Result<_, _>>()?,
        },
        covariance: cov,
        scores,
        align_iterations,
    })
}

/// The shape model of a landmark population (discrete forms).
///
/// # Errors
/// As [`curve_model`].
pub fn point_model(
    pop: &PointPopulation,
    opts: &ModelOptions,
) -> Result<ShapeModel, CovarianceError> {
    let dim = pop.dim();
    let mut pop = pop.clone();
    let mut align_iterations = None;
    if let Some(a) = &opts.align {
        let (aligned, iterations) = align_points(&pop, a)?;
        pop = aligned;
        align_iterations = Some(iterations);
    }
    let cov = point_covariance(&pop, opts.covariance.formulation)?;
    let controls: Vec<&[f64]> = pop.shapes().iter().map(Vec::as_slice).collect();
    let spectrum = cov.spectrum(opts.covariance.par)?;
    let (mean, modes, scores) = modes_and_scores(&spectrum, &controls, opts)?;
    Ok(ShapeModel {
        explained_variance: explained(&spectrum.eigenvalues),
        eigenvalues: spectrum.eigenvalues,
        geometry: ModelGeometry::Points {
            dim,
            grid: pop.grid(),
            mean,
            modes,
        },
        covariance: cov,
        scores,
        align_iterations,
    })
}
