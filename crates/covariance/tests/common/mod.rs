//! Seeded random populations for the covariance tests.
#![allow(dead_code)]

use splinessm_geometry::{BSplineCurve, BSplineSurface, CurveReparam, KnotVector};

/// A small deterministic generator (splitmix64), so every test replays.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() as usize) % (hi - lo + 1)
    }
}

/// Random clamped knots on [0, 1] of degree p with `n` basis functions (some interior
/// knots repeated, never more than p times).
pub fn random_knots(rng: &mut Rng, p: usize, n: usize) -> KnotVector {
    loop {
        let mut interior: Vec<f64> = (0..n - p - 1).map(|_| 0.05 + 0.9 * rng.uniform()).collect();
        if interior.len() >= 2 && rng.uniform() < 0.3 {
            interior[1] = interior[0];
        }
        interior.sort_by(f64::total_cmp);
        let mut knots = vec![0.0; p + 1];
        knots.extend(interior);
        knots.extend(vec![1.0; p + 1]);
        if let Ok(k) = KnotVector::try_new(p, knots) {
            return k;
        }
    }
}

pub fn random_curve(rng: &mut Rng, p: usize, n: usize, dim: usize) -> BSplineCurve {
    let knots = random_knots(rng, p, n);
    let pts: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..dim)
                .map(|c| i as f64 * (c as f64 + 1.0) * 0.3 + rng.uniform() - 0.5)
                .collect()
        })
        .collect();
    BSplineCurve::try_new(knots, &pts).unwrap()
}

pub fn random_surface(rng: &mut Rng, p: usize, q: usize, nu: usize, nv: usize) -> BSplineSurface {
    let ku = random_knots(rng, p, nu);
    let kv = random_knots(rng, q, nv);
    let net: Vec<Vec<Vec<f64>>> = (0..nu)
        .map(|a| {
            (0..nv)
                .map(|b| {
                    vec![
                        a as f64 * 0.4 + 0.2 * rng.uniform(),
                        b as f64 * 0.3 + 0.2 * rng.uniform(),
                        rng.uniform(),
                    ]
                })
                .collect()
        })
        .collect();
    BSplineSurface::try_new(ku, kv, &net).unwrap()
}

/// A random strictly increasing reparameterization of degree d with n coefficients.
pub fn random_reparam(rng: &mut Rng, d: usize, n: usize) -> CurveReparam {
    let knots = random_knots(rng, d, n);
    let mut steps: Vec<f64> = (0..n - 1).map(|_| 0.2 + rng.uniform()).collect();
    let total: f64 = steps.iter().sum();
    steps.iter_mut().for_each(|s| *s /= total);
    let mut b = vec![0.0];
    for s in steps {
        b.push(b.last().unwrap() + s);
    }
    *b.last_mut().unwrap() = 1.0;
    CurveReparam::try_new(knots, b).unwrap()
}
