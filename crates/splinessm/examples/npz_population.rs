//! Writes a large seeded random population as a `.npz` archive, shape by shape (memory of
//! one shape), for the scale benchmarks of docs/benchmarks.md and docs/scale.md:
//!
//! ```text
//! cargo run --release -p splinessm --example npz_population -- curves 1000000 curves.npz
//! cargo run --release -p splinessm --example npz_population -- surfaces 100000 surfaces.npz
//! ```
//!
//! Curves: cubic, 12 control points in 2-D, a perturbed half ellipse. Surfaces: bicubic,
//! 30 x 30 control points in 3-D, a perturbed bump.

use std::io::BufWriter;

use splinessm::layers::geometry::KnotVector;
use splinessm::layers::io::{NpzBasis, NpzLayout, NpzWriter};

/// splitmix64, uniform in [-0.5, 0.5).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, kind, count, out] = args.as_slice() else {
        return Err("usage: npz_population curves|surfaces COUNT OUT.npz".into());
    };
    let n_shapes: usize = count.parse()?;
    let file = BufWriter::with_capacity(1 << 20, std::fs::File::create(out)?);
    let mut rng = Rng(2024);
    match kind.as_str() {
        "curves" => {
            let n = 12;
            let layout = NpzLayout {
                basis: NpzBasis::Curve(KnotVector::uniform(3, n)?),
                dim: 2,
                n_shapes,
            };
            let mut w = NpzWriter::new(file, layout, None)?;
            let mut row = vec![0.0; n * 2];
            for _ in 0..n_shapes {
                let (a, b) = (1.0 + 0.2 * rng.next(), 0.5 + 0.1 * rng.next());
                for j in 0..n {
                    let t = std::f64::consts::PI * j as f64 / (n - 1) as f64;
                    row[2 * j] = a * t.cos() + 0.02 * rng.next();
                    row[2 * j + 1] = b * t.sin() + 0.02 * rng.next();
                }
                w.push(&row)?;
            }
            w.finish()?;
        }
        "surfaces" => {
            let n = 30;
            let k = KnotVector::uniform(3, n)?;
            let layout = NpzLayout {
                basis: NpzBasis::Surface(k.clone(), k),
                dim: 3,
                n_shapes,
            };
            let mut w = NpzWriter::new(file, layout, None)?;
            let mut row = vec![0.0; n * n * 3];
            for _ in 0..n_shapes {
                let h = 0.3 + 0.1 * rng.next();
                for a in 0..n {
                    for b in 0..n {
                        let (x, y) = (a as f64 / (n - 1) as f64, b as f64 / (n - 1) as f64);
                        let r2 = (x - 0.5).powi(2) + (y - 0.5).powi(2);
                        let k = (a * n + b) * 3;
                        row[k] = x;
                        row[k + 1] = y;
                        row[k + 2] = h * (-8.0 * r2).exp() + 0.01 * rng.next();
                    }
                }
                w.push(&row)?;
            }
            w.finish()?;
        }
        other => return Err(format!("unknown kind {other:?}: curves or surfaces").into()),
    }
    Ok(())
}
