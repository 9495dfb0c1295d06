//! The error-controlled rule of surface populations against independent references:
//! composite tensor Gauss on many sub-cells written here from the surfaces' own
//! evaluation, a population whose mean nearly stops, the property that the estimate bounds
//! the true error, and the paper's plane-bump values.

mod common;

use common::{random_surface, Rng};
use proptest::prelude::*;
use splinessm_covariance::{
    surface_covariance, CovarianceOptions, Formulation, Method, Par, SurfacePopulation,
    DEFAULT_TOLERANCE,
};
use splinessm_geometry::quadrature::gauss_legendre_on;
use splinessm_geometry::{BSplineSurface, KnotVector};

/// The distinct breakpoints of the surfaces in one direction (`u` when `first`).
fn breaks(surfaces: &[BSplineSurface], first: bool) -> Vec<f64> {
    let mut b: Vec<f64> = surfaces
        .iter()
        .flat_map(|s| {
            if first {
                s.knots_u().breakpoints()
            } else {
                s.knots_v().breakpoints()
            }
        })
        .collect();
    b.sort_by(f64::total_cmp);
    b.dedup();
    b
}

/// A composite Gauss rule: `points` nodes on each of `pieces` equal sub-intervals of every
/// span between `breaks`.
fn composite(breaks: &[f64], pieces: usize, points: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut nodes, mut weights) = (Vec::new(), Vec::new());
    for w in breaks.windows(2) {
        let h = (w[1] - w[0]) / pieces as f64;
        for k in 0..pieces {
            let r =
                gauss_legendre_on(points, w[0] + k as f64 * h, w[0] + (k + 1) as f64 * h).unwrap();
            nodes.extend(&r.nodes);
            weights.extend(&r.weights);
        }
    }
    (nodes, weights)
}

/// The covariance matrix (eq. 10 or 12) by composite tensor Gauss: `pieces.0 x pieces.1`
/// sub-cells of `points.0 x points.1` on every cell of the union of breakpoints, from the
/// surfaces' own points and partials (`|J| = |S_u x S_v|` of the mean).
fn reference(
    surfaces: &[BSplineSurface],
    formulation: Formulation,
    pieces: (usize, usize),
    points: (usize, usize),
) -> Vec<Vec<f64>> {
    let ns = surfaces.len();
    let dim = surfaces[0].dim();
    let (un, uw) = composite(&breaks(surfaces, true), pieces.0, points.0);
    let (vn, vw) = composite(&breaks(surfaces, false), pieces.1, points.1);
    let mut c = vec![vec![0.0; ns]; ns];
    let mut total = 0.0;
    for (&u, &wu) in un.iter().zip(&uw) {
        for (&v, &wv) in vn.iter().zip(&vw) {
            let mut x = vec![vec![0.0; dim]; ns];
            let (mut su, mut sv) = (vec![0.0; dim], vec![0.0; dim]);
            for (i, s) in surfaces.iter().enumerate() {
                let p = s.partials(u, v, 1);
                x[i].copy_from_slice(&p[0][0]);
                for q in 0..dim {
                    su[q] += p[1][0][q] / ns as f64;
                    sv[q] += p[0][1][q] / ns as f64;
                }
            }
            let omega = match formulation {
                Formulation::I => wu * wv,
                Formulation::II => {
                    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum();
                    let (aa, bb, ab): (f64, f64, f64) =
                        (dot(&su, &su), dot(&sv, &sv), dot(&su, &sv));
                    wu * wv * (aa * bb - ab * ab).max(0.0).sqrt()
                }
            };
            total += omega;
            let mean: Vec<f64> = (0..dim)
                .map(|q| x.iter().map(|p| p[q]).sum::<f64>() / ns as f64)
                .collect();
            for i in 0..ns {
                for j in 0..=i {
                    let dot: f64 = (0..dim)
                        .map(|q| (x[i][q] - mean[q]) * (x[j][q] - mean[q]))
                        .sum();
                    c[i][j] += omega * dot;
                }
            }
        }
    }
    let norm = match formulation {
        Formulation::I => 1.0,
        Formulation::II => total,
    } * (ns - 1) as f64;
    (0..ns)
        .map(|i| (0..ns).map(|j| c[i.max(j)][i.min(j)] / norm).collect())
        .collect()
}

/// `|A - B|_F / |B|_F`.
fn relative(a: &faer::Mat<f64>, b: &[Vec<f64>]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (i, row) in b.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            num += (a[(i, j)] - x).powi(2);
            den += x * x;
        }
    }
    (num / den).sqrt()
}

fn options(formulation: Formulation, points: Option<usize>, tolerance: f64) -> CovarianceOptions {
    CovarianceOptions {
        formulation,
        method: Some(Method::Gauss),
        points,
        tolerance,
        ..Default::default()
    }
}

/// Bezier control values of the cubic `a0 + a1 t + a2 t^2 + a3 t^3` on `[0, 1]`.
fn bezier_of(a: [f64; 4]) -> [f64; 4] {
    [
        a[0],
        a[0] + a[1] / 3.0,
        a[0] + 2.0 * a[1] / 3.0 + a[2] / 3.0,
        a[0] + a[1] + a[2] + a[3],
    ]
}

/// Bi-(cubic, quadratic) patches whose mean is `x = (u - 1/2)^3 + eps u`, `y = v`,
/// `z = 0.3 (u - 1/2)^2`: `S_u` of the mean is `(3 (u - 1/2)^2 + eps, 0, 0.6 (u - 1/2))` and
/// `S_v = (0, 1, 0)`, so `|J|` of the mean is `eps` on the line `u = 1/2` (the surfaces fold
/// there); the shapes are the mean plus seeded displacements that sum to zero, refined at
/// `refine_u` (the same surfaces on more cells).
fn near_stop(eps: f64, shapes: usize, seed: u64, refine_u: &[f64]) -> Vec<BSplineSurface> {
    let x = bezier_of([-0.125, 0.75 + eps, -1.5, 1.0]);
    let z = bezier_of([0.075, -0.3, 0.3, 0.0]);
    let y = [0.0, 0.5, 1.0];
    let mut rng = Rng(seed);
    let mut offsets: Vec<Vec<f64>> = (0..shapes)
        .map(|_| (0..36).map(|_| 0.1 * (rng.uniform() - 0.5)).collect())
        .collect();
    for k in 0..36 {
        let mean: f64 = offsets.iter().map(|o| o[k]).sum::<f64>() / shapes as f64;
        offsets.iter_mut().for_each(|o| o[k] -= mean);
    }
    let ku = KnotVector::try_new(3, vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0]).unwrap();
    let kv = KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0]).unwrap();
    offsets
        .iter()
        .map(|o| {
            let net: Vec<Vec<Vec<f64>>> = (0..4)
                .map(|a| {
                    (0..3)
                        .map(|b| {
                            let k = (a * 3 + b) * 3;
                            vec![x[a] + o[k], y[b] + o[k + 1], z[a] + o[k + 2]]
                        })
                        .collect()
                })
                .collect();
            let s = BSplineSurface::try_new(ku.clone(), kv.clone(), &net).unwrap();
            if refine_u.is_empty() {
                s
            } else {
                s.refine(splinessm_geometry::Direction::U, refine_u)
                    .unwrap()
            }
        })
        .collect()
}

#[test]
fn a_mean_that_nearly_stops_is_integrated_to_the_tolerance() {
    let eps = 1e-3;
    for refine in [vec![], vec![0.3, 0.7]] {
        let surfaces = near_stop(eps, 5, 7, &refine);
        let pop = SurfacePopulation::try_new(surfaces.clone(), vec![]).unwrap();
        // The mean nearly stops: |J| <= 1e-3 on u = 1/2.
        let min_j = (0..=400)
            .map(|k| {
                let u = k as f64 / 400.0;
                let (mut su, mut sv) = ([0.0; 3], [0.0; 3]);
                for s in &surfaces {
                    let p = s.partials(u, 0.4, 1);
                    for q in 0..3 {
                        su[q] += p[1][0][q] / 5.0;
                        sv[q] += p[0][1][q] / 5.0;
                    }
                }
                let n = [
                    su[1] * sv[2] - su[2] * sv[1],
                    su[2] * sv[0] - su[0] * sv[2],
                    su[0] * sv[1] - su[1] * sv[0],
                ];
                n.iter().map(|x| x * x).sum::<f64>().sqrt()
            })
            .fold(f64::INFINITY, f64::min);
        assert!(min_j <= 1e-3 * (1.0 + 1e-9), "min |J| {min_j}");
        // |J| of the mean depends on u only: many pieces along u; along v the integrand is
        // a polynomial of degree 4. The reference and its own convergence.
        let fine = reference(&surfaces, Formulation::II, (256, 1), (24, 6));
        let finer = reference(&surfaces, Formulation::II, (512, 1), (24, 6));
        let m = faer::Mat::from_fn(5, 5, |i, j| finer[i][j]);
        assert!(
            relative(&m, &fine) < 1e-12,
            "reference {}",
            relative(&m, &fine)
        );

        let cov =
            surface_covariance(&pop, &options(Formulation::II, None, DEFAULT_TOLERANCE)).unwrap();
        let estimate = cov
            .quadrature
            .expect("formulation II of surfaces is error-controlled by default");
        let error = relative(&cov.matrix(Par::Seq), &fine);
        assert!(estimate.met(), "{estimate:?}");
        assert!(error <= DEFAULT_TOLERANCE, "error {error:e}, {estimate:?}");
        assert!(
            error <= estimate.relative_error.max(1e-13),
            "error {error:e}, {estimate:?}"
        );
        // The fixed count the rule replaces misses by far more than the tolerance.
        let fixed = surface_covariance(&pop, &options(Formulation::II, Some(10), 1e-10)).unwrap();
        assert!(fixed.quadrature.is_none());
        let fixed_error = relative(&fixed.matrix(Par::Seq), &fine);
        eprintln!(
            "near stop, refine {refine:?}: error {error:e}, fixed {fixed_error:e}, {estimate:?}"
        );
        assert!(
            fixed_error > 1e3 * DEFAULT_TOLERANCE,
            "fixed {fixed_error:e}"
        );
        // Formulation I keeps Table 2's exact count.
        let i = surface_covariance(&pop, &options(Formulation::I, None, 1e-10)).unwrap();
        assert!(i.quadrature.is_none() && i.points == Some(4));
    }
}

#[test]
fn a_tolerance_that_cannot_be_met_is_reported() {
    let surfaces = near_stop(1e-3, 4, 3, &[]);
    let pop = SurfacePopulation::try_new(surfaces, vec![]).unwrap();
    let cov = surface_covariance(&pop, &options(Formulation::II, None, 1e-17)).unwrap();
    let e = cov.quadrature.unwrap();
    assert!(
        !e.met() && e.warning().unwrap().contains("not met"),
        "{e:?}"
    );
}

#[test]
fn the_plane_bump_values_are_those_of_the_fixed_count() {
    let surfaces = splinessm_paper::plane_bump(4).unwrap();
    let pop = SurfacePopulation::try_new(surfaces, vec![]).unwrap();
    let adaptive = surface_covariance(&pop, &options(Formulation::II, None, 1e-10)).unwrap();
    let e = adaptive.quadrature.expect("error-controlled by default");
    assert!(e.met(), "{e:?}");
    // The former default: 2 (p + 1) + 4 = 10 points per span for the bi-quadratic
    // surfaces.
    let fixed = surface_covariance(&pop, &options(Formulation::II, Some(10), 1e-10)).unwrap();
    let f = fixed.matrix(Par::Seq);
    let rows: Vec<Vec<f64>> = (0..4)
        .map(|i| (0..4).map(|j| f[(i, j)]).collect())
        .collect();
    let diff = relative(&adaptive.matrix(Par::Seq), &rows);
    eprintln!("plane-bump: adaptive vs fixed {diff:e}, {e:?}");
    assert!(diff <= 1e-10, "{diff:e} {e:?}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// On small random surface populations (degrees 1 to 3 per direction, 3 or 4 shapes on
    /// different knots) and tolerances from 1e-3 to 1e-10, the estimate bounds the true
    /// error of formulation II against composite tensor Gauss on the same cells.
    #[test]
    fn the_estimate_bounds_the_true_error(
        seed in 0u64..1_000_000,
        p in 1usize..=3,
        q in 1usize..=3,
        shapes in 3usize..=4,
        exponent in 3i32..=10,
    ) {
        let mut rng = Rng(seed);
        let (nu, nv) = (p + 1 + rng.range(0, 2), q + 1 + rng.range(0, 2));
        let surfaces: Vec<BSplineSurface> =
            (0..shapes).map(|_| random_surface(&mut rng, p, q, nu, nv)).collect();
        let pop = SurfacePopulation::try_new(surfaces.clone(), vec![]).unwrap();
        let tolerance = 10f64.powi(-exponent);
        let cov = surface_covariance(&pop, &options(Formulation::II, None, tolerance)).unwrap();
        let e = cov.quadrature.unwrap();
        let fine = reference(&surfaces, Formulation::II, (2, 2), (16, 16));
        let error = relative(&cov.matrix(Par::Seq), &fine);
        prop_assert!(e.met(), "{e:?}");
        prop_assert!(error <= e.relative_error.max(1e-13), "error {error:e} {e:?}");
    }
}

/// `n` bi-quadratic surfaces with `net x net` control points on uniform knots, planes and
/// bumps with smooth seeded perturbations (the surfaces of the covariance benches).
fn bench_surfaces(n: usize, net: usize, seed: u64) -> SurfacePopulation {
    let mut rng = Rng(seed);
    let mut sym = |a: f64| a * (2.0 * rng.uniform() - 1.0);
    let knots = KnotVector::uniform(2, net).unwrap();
    let shapes = (0..n)
        .map(|i| {
            let amp: Vec<[f64; 3]> = (0..4).map(|_| [sym(0.02), sym(0.02), sym(0.05)]).collect();
            let height = if i % 2 == 1 { 0.3 + sym(0.1) } else { 0.0 };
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
            BSplineSurface::try_new(knots.clone(), knots.clone(), &control).unwrap()
        })
        .collect();
    SurfacePopulation::try_new(shapes, vec![]).unwrap()
}

/// The cost of the error-controlled rule against the fixed count it replaces (run with
/// `--ignored --nocapture`; best of 3 wall-clock times).
#[test]
#[ignore]
fn timing_against_the_fixed_rule() {
    let best = |pop: &SurfacePopulation, points: Option<usize>| {
        let mut out = (f64::INFINITY, None);
        for _ in 0..3 {
            let t = std::time::Instant::now();
            let cov = surface_covariance(pop, &options(Formulation::II, points, 1e-10)).unwrap();
            out = (out.0.min(t.elapsed().as_secs_f64()), cov.quadrature);
        }
        out
    };
    let mut cases = vec![(
        "plane-bump 4 x 11x11".to_string(),
        SurfacePopulation::try_new(splinessm_paper::plane_bump(4).unwrap(), vec![]).unwrap(),
    )];
    for n in [10, 100, 1000] {
        cases.push((
            format!("{n} x 30x30"),
            bench_surfaces(n, 30, 2024 + n as u64),
        ));
    }
    for (name, pop) in &cases {
        let (fixed, _) = best(pop, Some(10));
        let (adaptive, e) = best(pop, None);
        eprintln!(
            "{name}: fixed {:.2} ms, adaptive {:.2} ms ({:.2}x), {e:?}",
            fixed * 1e3,
            adaptive * 1e3,
            adaptive / fixed
        );
    }
}
