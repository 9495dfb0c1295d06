//! The options every computing command shares, turned into the library's options.

use anyhow::{bail, Result};
use clap::ValueEnum;
use splinessm::{CovarianceOptions, Formulation, Method, Par};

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

/// `--reference` of an alignment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum ReferenceArg {
    /// Generalized Procrustes: align to the mean of the aligned shapes, iterated until the
    /// mean stops moving (the mean takes the first shape's orientation).
    #[default]
    Mean,
    /// Align every shape onto the first shape, once (the first is only translated).
    First,
}

impl ReferenceArg {
    /// The library's reference.
    pub fn reference(self) -> splinessm::Reference {
        match self {
            ReferenceArg::Mean => splinessm::Reference::Mean,
            ReferenceArg::First => splinessm::Reference::First,
        }
    }
}

/// `--start` of an alignment of closed outlines.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum StartArg {
    /// Choose each outline's start point with its rotation: the alignment does not depend
    /// on where each outline starts.
    #[default]
    Free,
    /// Keep every outline's start point as given.
    Keep,
}

/// `--orientation` of closed outlines.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum OrientationArg {
    /// Reverse the outlines that run the other way round from the rest, with a note.
    #[default]
    Unify,
    /// Take the outlines as they run; refuse outlines that run both ways.
    Keep,
}

impl OrientationArg {
    /// The library's orientation.
    pub fn orientation(self) -> splinessm::Orientation {
        match self {
            OrientationArg::Unify => splinessm::Orientation::Unify,
            OrientationArg::Keep => splinessm::Orientation::Keep,
        }
    }
}

/// What an alignment does with closed outlines: where each starts and which way it runs.
#[derive(clap::Args, Debug, Clone, Copy, Default)]
pub struct OutlineArgs {
    /// Closed outlines: `free` chooses each outline's start point together with its
    /// rotation, so that the alignment does not depend on where each outline starts;
    /// `keep` keeps the starts as given.
    #[arg(long, value_enum, default_value = "free")]
    pub start: StartArg,
    /// Closed planar outlines that run both ways (clockwise and counter-clockwise):
    /// `unify` reverses those against the rest, with a note; `keep` refuses them.
    #[arg(long, value_enum, default_value = "unify")]
    pub orientation: OrientationArg,
}

impl OutlineArgs {
    /// `options` with these choices.
    pub fn apply(self, options: splinessm::AlignOptions) -> splinessm::AlignOptions {
        splinessm::AlignOptions {
            free_start: self.start == StartArg::Free,
            orientation: self.orientation.orientation(),
            ..options
        }
    }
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
    /// Gauss points per knot span (gauss) or points per direction (midpoint); counts
    /// above 64 are served as pieces of 64 points. Default: the exact count of Table 2 for
    /// I (up to 64), and otherwise the error-controlled rule (--tolerance) for curves and
    /// for surfaces without reparameterizations, 2(pd+1)+4 for reparameterized surfaces;
    /// 100 for midpoint.
    #[arg(long, value_name = "N")]
    pub points: Option<usize>,
    /// Relative tolerance on the covariance of the error-controlled Gauss rule (curves and
    /// surfaces without reparameterizations, formulation II or formulation I beyond Table
    /// 2's 64 points, without --points).
    #[arg(long, value_name = "TOL", default_value = "1e-10")]
    pub tolerance: f64,
    /// Threads for the matrix products and sampling (default: all cores; at most 1024).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
}

impl ComputeArgs {
    /// Sets up the thread pool of `--threads` before the first parallel work (reading a
    /// large population is); a count [`ComputeArgs::options`] refuses sets up nothing here.
    pub fn pool(&self) {
        let _ = set_threads(self.threads);
    }

    /// The covariance options, after setting up the thread pool.
    pub fn options(&self, is_points: bool) -> Result<CovarianceOptions> {
        let formulation = match self.formulation {
            FormulationArg::I => Formulation::I,
            FormulationArg::II => Formulation::II,
        };
        let given = self.method.map(|m| match m {
            MethodArg::Analytic => Method::Analytic,
            MethodArg::Gauss => Method::Gauss,
            MethodArg::Midpoint => Method::Midpoint,
        });
        let method = given.unwrap_or_else(|| Method::default_for(formulation));
        if is_points && (self.method.is_some() || self.points.is_some()) {
            bail!("a points population uses the discrete forms (eq. 7a, 28-30): --method and --points do not apply");
        }
        if method == Method::Analytic && formulation == Formulation::II {
            bail!(
                "formulation II has no closed form (its weight |J| is the square root of a \
                 polynomial, Sec. 3.2 of the paper): use --method gauss or --method midpoint"
            );
        }
        if self.points == Some(0) {
            bail!("--points must be at least 1");
        }
        if let Some(n) = self.points {
            let max = splinessm_geometry::quadrature::MAX_GAUSS_COUNT;
            if method == Method::Gauss && n > max {
                bail!(
                    "--points {n}: Gauss counts run from 1 to {max} points per span (above 64 \
                     as pieces of 64 points)"
                );
            }
        }
        if splinessm_covariance::adaptive::check_tolerance(self.tolerance).is_err() {
            bail!(
                "--tolerance {:.6e}: the tolerance is relative, a number between 0 and 1 \
                 (exclusive); the default is {:e}",
                self.tolerance,
                splinessm::DEFAULT_TOLERANCE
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
            method: given,
            points: self.points,
            tolerance: self.tolerance,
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

/// Refuses `--landmarks N` when the landmarks (`N` per curve, `N x N` per surface) would
/// have more coordinates than the library samples at once.
pub fn check_landmarks(n: usize, pop: &splinessm::Population) -> Result<()> {
    let max = splinessm_geometry::limits::MAX_COORDINATES;
    let grid = matches!(pop, splinessm::Population::Surfaces(_));
    if !splinessm_geometry::limits::samples_fit(n, grid, pop.len(), pop.dim()) {
        bail!(
            "--landmarks {n}: the landmarks would have more than {max} coordinates in all ({} \
             shapes of dimension {}): choose a smaller --landmarks",
            pop.len(),
            pop.dim()
        );
    }
    Ok(())
}
