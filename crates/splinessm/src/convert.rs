//! From a population file's shapes to the populations the covariance layer computes on, and
//! the options every computing command shares.

use anyhow::{bail, Result};
use clap::ValueEnum;
use splinessm_covariance::{
    CovarianceOptions, CurvePopulation, Formulation, Method, Par, PointPopulation,
    SurfacePopulation,
};
use splinessm_io::Population;

/// A population ready for the covariance layer.
pub enum Shapes {
    /// Curves.
    Curves(CurvePopulation),
    /// Surfaces.
    Surfaces(SurfacePopulation),
    /// Landmarks.
    Points(PointPopulation),
}

/// Converts a checked population file.
pub fn shapes(pop: &Population) -> Result<Shapes> {
    Ok(match pop {
        Population::Curves(c) => Shapes::Curves(CurvePopulation::try_new(
            c.iter().map(|s| s.curve.clone()).collect(),
            c.iter().map(|s| s.reparam.clone()).collect(),
        )?),
        Population::Surfaces(s) => Shapes::Surfaces(SurfacePopulation::try_new(
            s.iter().map(|x| x.surface.clone()).collect(),
            s.iter().map(|x| x.reparam.clone()).collect(),
        )?),
        Population::Points(p) => {
            let dim = pop.dim();
            let grid = p[0].grid;
            PointPopulation::try_new(dim, p.iter().map(|s| s.points.concat()).collect(), grid)
                .map(Shapes::Points)?
        }
    })
}

/// The most `--threads` accepted (each is an operating-system thread, spawned at start).
pub const MAX_THREADS: usize = 1024;

/// `--formulation`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FormulationArg {
    /// Formulation I (eq. 10); discrete plain form D/nP for points (eq. 7a, 27).
    #[value(name = "I", alias = "i", alias = "1")]
    I,
    /// Formulation II (eq. 12), weighted by |J| of the mean shape; length/area-weighted
    /// discrete form for points (eq. 28-30).
    #[value(name = "II", alias = "ii", alias = "2")]
    II,
}

/// `--method`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Closed form (eq. 20, 22, 44): formulation I only.
    Analytic,
    /// Gauss-Legendre per knot span.
    Gauss,
    /// Mid-point rule.
    Midpoint,
}

/// The options of every command that computes a covariance.
#[derive(clap::Args, Debug, Clone)]
pub struct ComputeArgs {
    /// Continuous formulation (I: eq. 10, II: eq. 12).
    #[arg(long, value_enum, default_value = "I")]
    pub formulation: FormulationArg,
    /// Integration method. Default: analytic for formulation I, gauss for II. Ignored
    /// for points populations, which use the discrete forms.
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Gauss points per knot span (gauss) or points per direction (midpoint). Default:
    /// the exact count of Table 2 for I, 2(pd+1)+4 for II; 100 for midpoint.
    #[arg(long, value_name = "N")]
    pub points: Option<usize>,
    /// Threads for the matrix products and sampling (default: all cores; at most 1024).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
}

impl ComputeArgs {
    /// The covariance options for `shapes`, after setting up the thread pool; refuses a
    /// mid-point rule that would sample more than
    /// [`MAX_COORDINATES`](crate::commands::sample::MAX_COORDINATES) coordinates in all.
    pub fn options_for(&self, shapes: &Shapes) -> Result<CovarianceOptions> {
        let options = self.options(matches!(shapes, Shapes::Points(_)))?;
        if options.method == Method::Midpoint {
            let n = options
                .points
                .unwrap_or(splinessm_covariance::DEFAULT_MIDPOINT_POINTS);
            let (per_shape, len, dim) = match shapes {
                Shapes::Curves(p) => (Some(n), p.len(), p.dim()),
                Shapes::Surfaces(p) => (n.checked_mul(n), p.len(), p.dim()),
                Shapes::Points(_) => return Ok(options),
            };
            let max = crate::commands::sample::MAX_COORDINATES;
            let total = per_shape
                .and_then(|p| p.checked_mul(len))
                .and_then(|p| p.checked_mul(dim));
            if total.is_none_or(|t| t > max) {
                bail!(
                    "--points {n}: the mid-point rule would sample more than {max} coordinates \
                     in all ({len} shapes of dimension {dim}): choose a smaller --points"
                );
            }
        }
        Ok(options)
    }

    /// The covariance options, after setting up the thread pool.
    pub fn options(&self, is_points: bool) -> Result<CovarianceOptions> {
        let formulation = match self.formulation {
            FormulationArg::I => Formulation::I,
            FormulationArg::II => Formulation::II,
        };
        let method = match (self.method, formulation) {
            (Some(MethodArg::Analytic), _) => Method::Analytic,
            (Some(MethodArg::Gauss), _) => Method::Gauss,
            (Some(MethodArg::Midpoint), _) => Method::Midpoint,
            (None, Formulation::I) => Method::Analytic,
            (None, Formulation::II) => Method::Gauss,
        };
        if is_points && (self.method.is_some() || self.points.is_some()) {
            bail!("a points population uses the discrete forms (eq. 7a, 28-30): --method and --points do not apply");
        }
        if self.points == Some(0) {
            bail!("--points must be at least 1");
        }
        if let Some(n) = self.points {
            if method == Method::Gauss && n > splinessm_geometry::quadrature::MAX_GAUSS_POINTS {
                bail!(
                    "--points {n}: Gauss rules have 1 to {} points per span",
                    splinessm_geometry::quadrature::MAX_GAUSS_POINTS
                );
            }
        }
        if !is_points && formulation == Formulation::II && method == Method::Analytic {
            bail!(
                "formulation II has no closed form (its weight |J| is the square root of a \
                 polynomial, Sec. 3.2 of the paper): use --method gauss or --method midpoint"
            );
        }
        let threads = set_threads(self.threads)?;
        let par = if threads > 1 {
            Par::rayon(threads)
        } else {
            Par::Seq
        };
        Ok(CovarianceOptions {
            formulation,
            method,
            points: self.points,
            par,
        })
    }
}

/// Sets up rayon's global pool with `threads` threads (default: all cores) and returns
/// the number; refuses 0 and more than [`MAX_THREADS`].
pub fn set_threads(threads: Option<usize>) -> Result<usize> {
    let threads = match threads {
        Some(0) => bail!("--threads must be at least 1"),
        Some(n) if n > MAX_THREADS => {
            bail!("--threads {n}: at most {MAX_THREADS} threads")
        }
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    // The global pool can be set once per process; a second call keeps the first.
    let _ = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global();
    Ok(threads)
}

/// The `--threads` option of the commands that work shape by shape in parallel.
#[derive(clap::Args, Debug, Default)]
pub struct ThreadsArgs {
    /// Threads for the work done shape by shape (default: all cores; at most 1024). The
    /// results do not depend on it.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
}

impl ThreadsArgs {
    /// Sets up the thread pool ([`set_threads`]).
    pub fn apply(&self) -> Result<usize> {
        set_threads(self.threads)
    }
}

/// Text for a formulation.
pub fn formulation_name(f: Formulation) -> &'static str {
    match f {
        Formulation::I => "I",
        Formulation::II => "II",
    }
}

/// Text for a method (`discrete` for point populations).
pub fn method_name(m: Option<Method>) -> &'static str {
    match m {
        Some(Method::Analytic) => "analytic",
        Some(Method::Gauss) => "gauss",
        Some(Method::Midpoint) => "midpoint",
        None => "discrete",
    }
}
