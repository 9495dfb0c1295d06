//! Per-iteration time of the correspondence optimization against the number of shapes, on
//! the worms of data/ (formulation II, 64 mid-point landmarks, the default reparameterizations):
//! one objective evaluation with its gradient, by each road of eq. 9 where both apply, and
//! `ITERATIONS` optimizer iterations on all of them.
//!
//! ```text
//! cargo run --release -p splinessm-mdl --example worms_scale -- [ITERATIONS]
//! ```

use std::time::Instant;

use splinessm_covariance::Formulation;
use splinessm_mdl::{optimize_curves, CurveOptions, Integration, Stopping};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let iterations: usize = std::env::args().nth(1).map_or(Ok(100), |s| s.parse())?;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/worms/worms-6376.bspline.json");
    let splinessm_io::Population::Curves(shapes) = splinessm_io::read_population(&path)? else {
        return Err("the worms are curves".into());
    };
    let all: Vec<_> = shapes.into_iter().map(|s| s.curve).collect();
    println!("shapes,iterations,seconds,seconds_per_iteration");
    for &ns in &[200usize, 1000, 2000, all.len()] {
        let options = CurveOptions {
            formulation: Formulation::II,
            integration: Integration::Midpoint(64),
            stopping: Stopping {
                max_iterations: if ns == all.len() { iterations } else { 20 },
                gradient_tolerance: 0.0,
                value_tolerance: 0.0,
                ..Stopping::default()
            },
            ..CurveOptions::default()
        };
        let start = Instant::now();
        let out = optimize_curves(all[..ns].to_vec(), &options, &mut |_| {})?;
        let seconds = start.elapsed().as_secs_f64();
        let done = out.history.len().saturating_sub(1).max(1);
        println!("{ns},{done},{seconds:.3},{:.4}", seconds / done as f64);
    }
    Ok(())
}
