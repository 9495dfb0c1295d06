//! Speed of the covariance, recorded in docs/benchmarks.md:
//!
//! * `surfaces/*`: covariance and spectrum of 10, 100 and 1000 bi-quadratic 30 x 30
//!   surfaces (seeded smooth perturbations of a plane and of a bump), formulation I
//!   analytic and formulation II Gauss with its default points (10 per span, 280 x 280);
//! * `net/*`: formulation II of 10 surfaces against the size of the net (15, 30, 60), whose
//!   weighted mass matrix has `(nu nv)^2` entries;
//! * `gram/*`: the Gram product `Features::covariance` (`F F^T`) against plain faer
//!   matmuls of the same shape, `A B^T` (the Gram's memory layout) and `A B` (both
//!   column-major), with the throughput in floating-point operations (`2 nS^2 k`; criterion
//!   prints it as elements/s, i.e. FLOP/s);
//! * `worms/*`: the shape model of the 6376 worms of `data/worms` (formulation I
//!   and II), file reading included, as `splinessm model` does it (less its JSON writing).
//!   Skipped when the file is not there; `SPLINESSM_WORMS` names another path.
//!
//! Every measurement uses all cores (as the command line does by default), or
//! `SPLINESSM_BENCH_THREADS` of them. Sample sizes are
//! kept small so that `cargo bench -p splinessm-covariance` ends in a few minutes on 2 cores.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat};
use splinessm_covariance::model::{curve_model, ModelOptions};
use splinessm_covariance::{
    surface_covariance, CovarianceOptions, CurvePopulation, Formulation, Method, Par,
    SurfacePopulation,
};
use splinessm_geometry::{BSplineSurface, KnotVector};
use splinessm_io::{read_population, Population};
use splinessm_stats::Features;

/// Control points per direction of the benchmark surfaces.
const NET: usize = 30;
/// Population sizes.
const SIZES: [usize; 3] = [10, 100, 1000];

/// A small deterministic generator (splitmix64), so every run measures the same shapes.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[-a, a]`.
    fn sym(&mut self, a: f64) -> f64 {
        a * (2.0 * self.uniform() - 1.0)
    }
}

/// All cores, or `SPLINESSM_BENCH_THREADS`.
fn all_cores() -> Par {
    let n = std::env::var("SPLINESSM_BENCH_THREADS")
        .ok()
        .and_then(|t| t.parse::<usize>().ok())
        .filter(|&t| t > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if n > 1 {
        Par::rayon(n)
    } else {
        Par::Seq
    }
}

/// `n` bi-quadratic surfaces with `net x net` control points on uniform knots: shape `i` is
/// a plane (even `i`) or a Gaussian bump (odd `i`) over the unit square, each with its own
/// smooth random perturbation (a few low sine modes in every coordinate).
fn surfaces(n: usize, net: usize, seed: u64) -> SurfacePopulation {
    let mut rng = Rng(seed);
    let knots = KnotVector::uniform(2, net).expect("uniform knots");
    let shapes = (0..n)
        .map(|i| {
            let amp: Vec<[f64; 3]> = (0..4)
                .map(|_| [rng.sym(0.02), rng.sym(0.02), rng.sym(0.05)])
                .collect();
            let height = if i % 2 == 1 { 0.3 + rng.sym(0.1) } else { 0.0 };
            let control: Vec<Vec<Vec<f64>>> = (0..net)
                .map(|a| {
                    (0..net)
                        .map(|b| {
                            let (x, y) = (a as f64 / (net - 1) as f64, b as f64 / (net - 1) as f64);
                            let r2 = (x - 0.5).powi(2) + (y - 0.5).powi(2);
                            let mut p = [x, y, height * (-r2 / 0.05).exp()];
                            for (k, w) in amp.iter().enumerate() {
                                let f = (k + 1) as f64 * std::f64::consts::PI;
                                let s = (f * x).sin() * (f * y).sin();
                                p.iter_mut().zip(w).for_each(|(c, w)| *c += w * s);
                            }
                            p.to_vec()
                        })
                        .collect()
                })
                .collect();
            BSplineSurface::try_new(knots.clone(), knots.clone(), &control).expect("a valid net")
        })
        .collect();
    SurfacePopulation::try_new(shapes, vec![]).expect("a valid population")
}

fn options(formulation: Formulation, method: Method) -> CovarianceOptions {
    CovarianceOptions {
        formulation,
        method: Some(method),
        points: None,
        tolerance: splinessm_covariance::DEFAULT_TOLERANCE,
        par: all_cores(),
    }
}

/// Covariance and spectrum of 10, 100, 1000 surfaces, FI analytic and FII Gauss.
fn bench_surfaces(c: &mut Criterion) {
    let mut group = c.benchmark_group("surfaces");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    let par = all_cores();
    for n in SIZES {
        let pop = surfaces(n, NET, 2024 + n as u64);
        for (label, formulation, method) in [
            ("fi_analytic", Formulation::I, Method::Analytic),
            ("fii_gauss", Formulation::II, Method::Gauss),
        ] {
            let opts = options(formulation, method);
            group.bench_with_input(BenchmarkId::new(label, n), &pop, |b, pop| {
                b.iter(|| {
                    let cov = surface_covariance(pop, &opts).expect("covariance");
                    let spectrum = cov.spectrum(par).expect("spectrum");
                    black_box(spectrum.eigenvalues[0])
                })
            });
        }
    }
    group.finish();
}

/// How formulation II's road scales with the control net: its weighted mass matrix has
/// half-bandwidth `p nv + q`, and its band factor costs `nu nv (p nv + q)^2` (10 surfaces,
/// nets of 15 to 100).
fn bench_net(c: &mut Criterion) {
    let mut group = c.benchmark_group("net");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    let par = all_cores();
    let opts = options(Formulation::II, Method::Gauss);
    for net in [15, 30, 60, 100] {
        let pop = surfaces(10, net, 99 + net as u64);
        group.bench_with_input(BenchmarkId::new("fii_gauss_10", net), &pop, |b, pop| {
            b.iter(|| {
                let cov = surface_covariance(pop, &opts).expect("covariance");
                black_box(cov.spectrum(par).expect("spectrum").eigenvalues[0])
            })
        });
    }
    group.finish();
}

/// The Gram product of the features of 100 and 1000 surfaces (`nS x 2700`) against plain
/// matmuls of the same shape (`nS x 2700` times `2700 x nS`) on random matrices.
fn bench_gram(c: &mut Criterion) {
    let mut group = c.benchmark_group("gram");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    let par = all_cores();
    for n in [100, 1000] {
        let pop = surfaces(n, NET, 7 + n as u64);
        let features = surface_covariance(&pop, &options(Formulation::I, Method::Analytic))
            .expect("covariance")
            .features;
        let k = features.matrix.ncols();
        group.throughput(Throughput::Elements((2 * n * n * k) as u64));
        let id = format!("{n}x{k}");
        group.bench_with_input(
            BenchmarkId::new("features_covariance", &id),
            &features,
            |b, f: &Features| b.iter(|| black_box(f.covariance(par))),
        );
        let mut rng = Rng(n as u64);
        let a = Mat::from_fn(n, k, |_, _| rng.sym(1.0));
        let bt = Mat::from_fn(n, k, |_, _| rng.sym(1.0));
        let bm = Mat::from_fn(k, n, |_, _| rng.sym(1.0));
        let mut out = Mat::<f64>::zeros(n, n);
        group.bench_function(BenchmarkId::new("faer_matmul_abt", &id), |b| {
            b.iter(|| {
                let rhs = bt.transpose();
                matmul(out.as_mut(), Accum::Replace, a.as_ref(), rhs, 1.0, par);
                black_box(out[(0, 0)])
            })
        });
        group.bench_function(BenchmarkId::new("faer_matmul_ab", &id), |b| {
            b.iter(|| {
                let rhs = bm.as_ref();
                matmul(out.as_mut(), Accum::Replace, a.as_ref(), rhs, 1.0, par);
                black_box(out[(0, 0)])
            })
        });
    }
    group.finish();
}

/// The worms file: `SPLINESSM_WORMS`, else `data/worms/worms-6376.bspline.json`
/// beside the repository.
fn worms_path() -> Option<PathBuf> {
    let path = std::env::var_os("SPLINESSM_WORMS").map_or_else(
        || {
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("../../data/worms/worms-6376.bspline.json")
        },
        PathBuf::from,
    );
    path.is_file().then_some(path)
}

/// The curves of a population file.
fn curve_population(pop: &Population) -> CurvePopulation {
    let Population::Curves(c) = pop else {
        panic!("the worms are curves");
    };
    CurvePopulation::try_new(
        c.iter().map(|s| s.curve.clone()).collect(),
        c.iter().map(|s| s.reparam.clone()).collect(),
    )
    .expect("a valid population")
}

/// `splinessm model` on the 6376 worms, FI (analytic) and FII (Gauss), reading included.
fn bench_worms(c: &mut Criterion) {
    let Some(path) = worms_path() else {
        eprintln!("worms: no worms-6376.bspline.json (set SPLINESSM_WORMS): skipped");
        return;
    };
    let mut group = c.benchmark_group("worms");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    group.bench_function("read", |b| {
        b.iter(|| black_box(read_population(&path).expect("the worms file").len()))
    });
    for (label, formulation, method) in [
        ("model_fi_analytic", Formulation::I, Method::Analytic),
        ("model_fii_gauss", Formulation::II, Method::Gauss),
    ] {
        let opts = ModelOptions {
            covariance: options(formulation, method),
            align: None,
            max_modes: None,
        };
        group.bench_function(label, |b| {
            b.iter(|| {
                let pop = read_population(&path).expect("the worms file");
                let model = curve_model(&curve_population(&pop), &opts).expect("model");
                black_box(model.eigenvalues[0])
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    // No HTML/SVG reports: with plotters (no gnuplot here) they take minutes per benchmark.
    config = Criterion::default().without_plots();
    targets = bench_surfaces, bench_net, bench_gram, bench_worms
}
criterion_main!(benches);
