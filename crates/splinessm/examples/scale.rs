//! The costs of docs/scale.md, measured: the model (streamed `.npz` moments), one
//! correspondence-optimization iteration and `evaluate`, each against the number of shapes,
//! printed as CSV and drawn as log-log plots into a folder.
//!
//! ```text
//! cargo run --release -p splinessm --example scale -- docs/img
//! ```
//!
//! Model: seeded random cubic curves of 12 control points (`npz_population`'s), 10^3 to
//! 10^6 shapes, formulation II by Gauss, from the file to the model. MDL: the worms of data/,
//! formulation II, 64 mid-point landmarks, seconds per iteration over 20 iterations (100 for
//! all 6376). Evaluate: the worms, 64 landmarks, 1000 random shapes.

use std::io::BufWriter;
use std::path::Path;
use std::time::Instant;

use splinessm::layers::covariance::Formulation;
use splinessm::layers::geometry::KnotVector;
use splinessm::layers::io::{NpzBasis, NpzLayout, NpzWriter};
use splinessm::layers::mdl::{optimize_curves, CurveOptions, Integration, Stopping};
use splinessm::layers::plot::{chart, Chart, Legend, Mark, Series};
use splinessm::{CovarianceOptions, EvaluateOptions, ModelOptions, Moments, Par, Population};

/// Seeded random curves, as the `npz_population` example writes them.
fn write_curves(path: &Path, n_shapes: usize) -> Result<(), Box<dyn std::error::Error>> {
    let mut seed = 2024u64;
    let mut next = || {
        seed = seed.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let n = 12;
    let layout = NpzLayout {
        basis: NpzBasis::Curve(KnotVector::uniform(3, n)?),
        dim: 2,
        n_shapes,
    };
    let file = BufWriter::with_capacity(1 << 20, std::fs::File::create(path)?);
    let mut w = NpzWriter::new(file, layout, None)?;
    let mut row = vec![0.0; 2 * n];
    for _ in 0..n_shapes {
        let (a, b) = (1.0 + 0.2 * next(), 0.5 + 0.1 * next());
        for j in 0..n {
            let t = std::f64::consts::PI * j as f64 / (n - 1) as f64;
            row[2 * j] = a * t.cos() + 0.02 * next();
            row[2 * j + 1] = b * t.sin() + 0.02 * next();
        }
        w.push(&row)?;
    }
    w.finish()?;
    Ok(())
}

fn plot(dir: &Path, file: &str, title: &str, y: &str, series: Vec<Series>) {
    let mut c = Chart::new(title, "shapes nS", y)
        .log_x(true)
        .log_y(true)
        .legend(Legend::UpperLeft);
    for s in series {
        c = c.with(s, Mark::LineMarkers);
    }
    chart(&dir.join(file), &c).expect("the plot is written");
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).unwrap_or_else(|| ".".into());
    let out = Path::new(&out);
    let tmp = tempfile::tempdir()?;
    println!("what,shapes,seconds");
    // The model from a streamed .npz.
    let mut model_points = Vec::new();
    for &ns in &[1_000usize, 10_000, 100_000, 1_000_000] {
        let path = tmp.path().join(format!("curves-{ns}.npz"));
        write_curves(&path, ns)?;
        let options = ModelOptions {
            covariance: CovarianceOptions {
                formulation: Formulation::II,
                par: Par::rayon(0),
                ..Default::default()
            },
            ..Default::default()
        };
        let start = Instant::now();
        let model = Moments::of_file(&path, Par::rayon(0))?.model(&options)?;
        let s = start.elapsed().as_secs_f64();
        assert_eq!(model.provenance.n_shapes, ns);
        println!("model,{ns},{s:.4}");
        model_points.push((ns as f64, s));
    }
    // The worms.
    let worms = splinessm::read(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/worms/worms-6376.bspline.json"),
    )?;
    let Population::Curves(shapes) = &worms else {
        return Err("the worms are curves".into());
    };
    let sizes = [200usize, 500, 1000, 2000, shapes.len()];
    let mut mdl_points = Vec::new();
    for &ns in &sizes {
        let curves: Vec<_> = shapes[..ns].iter().map(|s| s.curve.clone()).collect();
        let iterations = if ns == shapes.len() { 100 } else { 20 };
        let options = CurveOptions {
            formulation: Formulation::II,
            integration: Integration::Midpoint(64),
            stopping: Stopping {
                max_iterations: iterations,
                gradient_tolerance: 0.0,
                value_tolerance: 0.0,
                ..Stopping::default()
            },
            ..CurveOptions::default()
        };
        let start = Instant::now();
        let o = optimize_curves(curves, &options, &mut |_| {})?;
        let s = start.elapsed().as_secs_f64();
        let done = o.history.len().saturating_sub(1).max(1);
        println!("mdl-iteration,{ns},{:.5}", s / done as f64);
        println!("mdl-{done}-iterations,{ns},{s:.3}");
        mdl_points.push((ns as f64, s / done as f64));
    }
    let mut evaluate_points = Vec::new();
    for &ns in &sizes {
        let pop = Population::Curves(shapes[..ns].to_vec());
        let start = Instant::now();
        let e = splinessm::evaluate(&pop, &EvaluateOptions::default())?;
        let s = start.elapsed().as_secs_f64();
        assert_eq!(e.n_shapes, ns);
        println!("evaluate,{ns},{s:.3}");
        evaluate_points.push((ns as f64, s));
    }
    plot(
        out,
        "scale-model.svg",
        "model from a streamed .npz (cubic curves, 12 control points, FII Gauss)",
        "seconds",
        vec![Series::new("model", model_points)],
    );
    plot(
        out,
        "scale-mdl.svg",
        "one MDL iteration, worms, FII, 64 mid-point landmarks",
        "seconds per iteration",
        vec![Series::new("iteration", mdl_points)],
    );
    plot(
        out,
        "scale-evaluate.svg",
        "evaluate, worms, 64 landmarks, 1000 random shapes",
        "seconds",
        vec![Series::new("evaluate", evaluate_points)],
    );
    Ok(())
}
