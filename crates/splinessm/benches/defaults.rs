//! `splinessm::optimize` with the library's defaults, as `splinessm optimize POP -o DIR`
//! runs it (the optimization and the quality of the landmark models before and after):
//! line-bump (target < 0.2 s), the 40 IMM hands fitted with 24 cubic control points
//! (< 2 s) and six 20 x 20 bi-quadratic plane-bumps (< 2 s); and, for comparison, the
//! curves with one run (`--search local`) instead of the default elastic search.
//! `cargo bench -p splinessm --bench defaults`.

use criterion::{criterion_group, criterion_main, Criterion};
use splinessm::{fit, optimize, FitOptions, OptimizeOptions, Population, Search, SurfaceShape};
use splinessm_paper::PlaneBumpDesign;

fn defaults(c: &mut Criterion) {
    let mut group = c.benchmark_group("optimize with defaults");
    group.sample_size(10);
    let options = OptimizeOptions::default();
    let one_run = OptimizeOptions {
        search: Search::Local,
        ..OptimizeOptions::default()
    };
    let line_bump = splinessm::example("line-bump", None).unwrap();
    group.bench_function("line-bump (4 curves)", |b| {
        b.iter(|| optimize(&line_bump, &options, &mut |_| {}).unwrap())
    });
    group.bench_function("line-bump (4 curves), one run", |b| {
        b.iter(|| optimize(&line_bump, &one_run, &mut |_| {}).unwrap())
    });
    let hands =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/hands/hands.points.json");
    if let Ok(points) = splinessm::read(&hands) {
        let fitted = fit(
            &points,
            &FitOptions {
                degree: 3,
                n_control: 24,
                ..FitOptions::default()
            },
        )
        .unwrap()
        .population;
        group.bench_function("hands (40 cubics, 24 control points)", |b| {
            b.iter(|| optimize(&fitted, &options, &mut |_| {}).unwrap())
        });
        group.bench_function("hands (40 cubics, 24 control points), one run", |b| {
            b.iter(|| optimize(&fitted, &one_run, &mut |_| {}).unwrap())
        });
    }
    let design = PlaneBumpDesign {
        n_control: 20,
        top_u: 6,
        top_v: 5,
        first_u: 3,
        first_v: 7,
        travel: 6.0,
        ..PlaneBumpDesign::PAPER
    };
    let surfaces = Population::Surfaces(
        design
            .build(6)
            .unwrap()
            .into_iter()
            .map(|s| SurfaceShape::new(None, s, None).unwrap())
            .collect(),
    );
    group.bench_function("plane-bump (6 surfaces of 20 x 20)", |b| {
        b.iter(|| optimize(&surfaces, &options, &mut |_| {}).unwrap())
    });
    group.finish();
}

criterion_group!(benches, defaults);
criterion_main!(benches);
