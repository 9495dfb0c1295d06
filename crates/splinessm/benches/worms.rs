//! `splinessm model worms-6376.bspline.json -o m.json` as the library runs it, step by
//! step: reading the population file (4.4 MB), the model (covariance, spectrum, mean, modes
//! and scores) of formulation I (closed form) and of formulation II (the error-controlled
//! Gauss rule at its default tolerance), and writing the model file (4.2 MB, into memory),
//! then the three together for formulation II. All cores, as the command line uses them.
//! Skipped when `data/worms/worms-6376.bspline.json` is not there.
//! `cargo bench -p splinessm --bench worms`.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use splinessm::{CovarianceOptions, Formulation, ModelOptions, Par, ShapeModel};

fn options(formulation: Formulation) -> ModelOptions {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    ModelOptions {
        covariance: CovarianceOptions {
            formulation,
            par: if threads > 1 {
                Par::rayon(threads)
            } else {
                Par::Seq
            },
            ..CovarianceOptions::default()
        },
        align: None,
        max_modes: None,
    }
}

fn worms(c: &mut Criterion) {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/worms/worms-6376.bspline.json");
    let Ok(pop) = splinessm::read(&path) else {
        eprintln!("worms: no {}: skipped", path.display());
        return;
    };
    let (fi, fii) = (options(Formulation::I), options(Formulation::II));
    let model = ShapeModel::fit(&pop, &fii).unwrap();
    let mut group = c.benchmark_group("worms command");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(4));
    group.bench_function("read", |b| {
        b.iter(|| black_box(splinessm::read(&path).unwrap().len()))
    });
    group.bench_function("model FI analytic", |b| {
        b.iter(|| black_box(ShapeModel::fit(&pop, &fi).unwrap().eigenvalues[0]))
    });
    group.bench_function("model FII default", |b| {
        b.iter(|| black_box(ShapeModel::fit(&pop, &fii).unwrap().eigenvalues[0]))
    });
    group.bench_function("write the model file", |b| {
        b.iter(|| {
            let mut bytes = Vec::new();
            model.write_to(&mut bytes).unwrap();
            black_box(bytes.len())
        })
    });
    group.bench_function("read, model FII, write", |b| {
        b.iter(|| {
            let pop = splinessm::read(&path).unwrap();
            let mut bytes = Vec::new();
            ShapeModel::fit(&pop, &fii)
                .unwrap()
                .write_to(&mut bytes)
                .unwrap();
            black_box(bytes.len())
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    // No HTML/SVG reports (plotters without gnuplot takes minutes per benchmark).
    config = Criterion::default().without_plots();
    targets = worms
}
criterion_main!(benches);
