//! Formulation I by its closed form against Gauss quadrature with Table 2's counts: two
//! independent roads to one number, equal to rounding (1e-12 relative), on random
//! populations with mixed knots and degrees; mid-point converging to them; invariance under
//! refinement and elevation; and the two roads of the spectrum (eq. 9).

mod common;

use common::*;
use splinessm_covariance::*;
use splinessm_geometry::Direction;
use splinessm_stats::frobenius_norm;

fn opts(formulation: Formulation, method: Method, points: Option<usize>) -> CovarianceOptions {
    CovarianceOptions {
        formulation,
        method: Some(method),
        points,
        tolerance: splinessm_covariance::DEFAULT_TOLERANCE,
        par: Par::Seq,
    }
}

fn max_rel_diff(a: &faer::Mat<f64>, b: &faer::Mat<f64>) -> f64 {
    let scale = frobenius_norm(a.as_ref());
    let mut worst: f64 = 0.0;
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            worst = worst.max((a[(i, j)] - b[(i, j)]).abs() / scale);
        }
    }
    worst
}

#[test]
fn fi_analytic_equals_gauss_on_mixed_curves() {
    let mut rng = Rng(11);
    for trial in 0..20 {
        let dim = 2 + trial % 2;
        let ns = rng.range(2, 7);
        let curves = (0..ns)
            .map(|_| {
                let p = rng.range(1, 4);
                let n = rng.range(p + 1, p + 7);
                random_curve(&mut rng, p, n, dim)
            })
            .collect();
        let pop = CurvePopulation::try_new(curves, vec![]).unwrap();
        let a = curve_covariance(&pop, &opts(Formulation::I, Method::Analytic, None))
            .unwrap()
            .matrix(Par::Seq);
        let g = curve_covariance(&pop, &opts(Formulation::I, Method::Gauss, None))
            .unwrap()
            .matrix(Par::Seq);
        let d = max_rel_diff(&a, &g);
        assert!(
            d < 1e-12,
            "trial {trial}: analytic vs Gauss differ by {d:e}"
        );
        // One point fewer than Table 2 is not exact (so this test can fail).
        let p = pop.curves().iter().map(|c| c.degree()).max().unwrap();
        let low = curve_covariance(&pop, &opts(Formulation::I, Method::Gauss, Some(p)))
            .unwrap()
            .matrix(Par::Seq);
        assert!(
            max_rel_diff(&a, &low) > 1e-12,
            "trial {trial}: p points should not be exact"
        );
    }
}

#[test]
fn fi_analytic_equals_gauss_on_mixed_surfaces() {
    let mut rng = Rng(12);
    for trial in 0..6 {
        let ns = rng.range(2, 5);
        let surfaces = (0..ns)
            .map(|_| {
                let (p, q) = (rng.range(1, 3), rng.range(1, 3));
                let (nu, nv) = (rng.range(p + 1, p + 4), rng.range(q + 1, q + 4));
                random_surface(&mut rng, p, q, nu, nv)
            })
            .collect();
        let pop = SurfacePopulation::try_new(surfaces, vec![]).unwrap();
        let a = surface_covariance(&pop, &opts(Formulation::I, Method::Analytic, None))
            .unwrap()
            .matrix(Par::Seq);
        let g = surface_covariance(&pop, &opts(Formulation::I, Method::Gauss, None))
            .unwrap()
            .matrix(Par::Seq);
        let d = max_rel_diff(&a, &g);
        assert!(
            d < 1e-12,
            "trial {trial}: analytic vs Gauss differ by {d:e}"
        );
    }
}

#[test]
fn fi_analytic_equals_gauss_under_random_reparameterizations() {
    let mut rng = Rng(13);
    for trial in 0..12 {
        let ns = rng.range(2, 5);
        let dim = 2;
        let curves: Vec<_> = (0..ns)
            .map(|_| {
                let p = rng.range(1, 3);
                let n = rng.range(p + 1, p + 5);
                random_curve(&mut rng, p, n, dim)
            })
            .collect();
        let reparams = (0..ns)
            .map(|i| {
                (i > 0 || trial % 2 == 0).then(|| {
                    let d = rng.range(1, 3);
                    let n = rng.range(d + 1, d + 5);
                    random_reparam(&mut rng, d, n)
                })
            })
            .collect();
        let pop = CurvePopulation::try_new(curves, reparams).unwrap();
        let a = curve_covariance(&pop, &opts(Formulation::I, Method::Analytic, None))
            .unwrap()
            .matrix(Par::Seq);
        let g = curve_covariance(&pop, &opts(Formulation::I, Method::Gauss, None))
            .unwrap()
            .matrix(Par::Seq);
        let d = max_rel_diff(&a, &g);
        assert!(
            d < 1e-12,
            "trial {trial}: analytic vs Gauss differ by {d:e}"
        );
    }
}

#[test]
fn midpoint_and_gauss_converge_to_analytic() {
    let mut rng = Rng(14);
    let curves = (0..4).map(|_| random_curve(&mut rng, 2, 8, 2)).collect();
    let pop = CurvePopulation::try_new(curves, vec![]).unwrap();
    let exact = curve_covariance(&pop, &opts(Formulation::I, Method::Analytic, None))
        .unwrap()
        .matrix(Par::Seq);
    let errs: Vec<f64> = [10, 40, 160, 640]
        .iter()
        .map(|&n| {
            max_rel_diff(
                &exact,
                &curve_covariance(&pop, &opts(Formulation::I, Method::Midpoint, Some(n)))
                    .unwrap()
                    .matrix(Par::Seq),
            )
        })
        .collect();
    // Second order: each fourfold refinement cuts the error by about 16 (at least 8 here).
    for w in errs.windows(2) {
        assert!(w[1] < w[0] / 8.0, "mid-point errors {errs:?}");
    }
    assert!(errs[3] < 1e-4, "mid-point errors {errs:?}");
    // Formulation II: Gauss converges as points grow.
    let fine = curve_covariance(&pop, &opts(Formulation::II, Method::Gauss, Some(40)))
        .unwrap()
        .frobenius(Par::Seq);
    let errs: Vec<f64> = [2, 4, 8]
        .iter()
        .map(|&n| {
            (curve_covariance(&pop, &opts(Formulation::II, Method::Gauss, Some(n)))
                .unwrap()
                .frobenius(Par::Seq)
                - fine)
                .abs()
                / fine
        })
        .collect();
    assert!(
        errs[2] < errs[0] && errs[2] < 1e-6,
        "FII Gauss errors {errs:?}"
    );
    // Eq. 29 gives the two end landmarks half a cell each, so mid-point FII converges at
    // first order: a fourfold refinement cuts the error by about 4.
    let mid: Vec<f64> = [500, 2000, 8000]
        .iter()
        .map(|&n| {
            (curve_covariance(&pop, &opts(Formulation::II, Method::Midpoint, Some(n)))
                .unwrap()
                .frobenius(Par::Seq)
                - fine)
                .abs()
                / fine
        })
        .collect();
    assert!(
        mid[1] < mid[0] / 3.0 && mid[2] < mid[1] / 3.0 && mid[2] < 2e-4,
        "FII mid-point errors {mid:?}"
    );
}

#[test]
fn covariance_is_unchanged_by_refinement_and_elevation() {
    let mut rng = Rng(15);
    let curves: Vec<_> = (0..5).map(|_| random_curve(&mut rng, 2, 7, 3)).collect();
    let changed: Vec<_> = curves
        .iter()
        .enumerate()
        .map(|(i, c)| {
            if i % 2 == 0 {
                c.elevate(1).insert_knot(0.37, 2).unwrap()
            } else {
                c.refine(&[0.11, 0.8]).unwrap()
            }
        })
        .collect();
    let a = CurvePopulation::try_new(curves, vec![]).unwrap();
    let b = CurvePopulation::try_new(changed, vec![]).unwrap();
    for (f, m) in [
        (Formulation::I, Method::Analytic),
        (Formulation::II, Method::Gauss),
        (Formulation::I, Method::Midpoint),
    ] {
        let ca = curve_covariance(&a, &opts(f, m, None))
            .unwrap()
            .matrix(Par::Seq);
        let cb = curve_covariance(&b, &opts(f, m, None))
            .unwrap()
            .matrix(Par::Seq);
        // Gauss FII on the refined spans is another (finer) rule: equal to its accuracy.
        let tol = if f == Formulation::II { 1e-9 } else { 1e-12 };
        assert!(
            max_rel_diff(&ca, &cb) < tol,
            "{f:?} {m:?}: {:e}",
            max_rel_diff(&ca, &cb)
        );
    }
    let s: Vec<_> = (0..3)
        .map(|_| random_surface(&mut rng, 2, 2, 5, 4))
        .collect();
    let t: Vec<_> = s
        .iter()
        .map(|x| {
            x.elevate(Direction::U, 1)
                .refine(Direction::V, &[0.3])
                .unwrap()
        })
        .collect();
    let ca = surface_covariance(
        &SurfacePopulation::try_new(s, vec![]).unwrap(),
        &opts(Formulation::I, Method::Analytic, None),
    )
    .unwrap()
    .matrix(Par::Seq);
    let cb = surface_covariance(
        &SurfacePopulation::try_new(t, vec![]).unwrap(),
        &opts(Formulation::I, Method::Analytic, None),
    )
    .unwrap()
    .matrix(Par::Seq);
    assert!(max_rel_diff(&ca, &cb) < 1e-12);
}

#[test]
fn spectrum_of_small_matrix_equals_big_covariance_spectrum() {
    let mut rng = Rng(16);
    let first = random_curve(&mut rng, 3, 6, 2);
    let curves = (0..30)
        .map(|_| {
            first
                .map_control(2, |src, dst| {
                    dst.iter_mut()
                        .zip(src)
                        .for_each(|(d, s)| *d = s + rng.uniform() - 0.5)
                })
                .unwrap()
        })
        .collect();
    let pop = CurvePopulation::try_new(curves, vec![]).unwrap();
    let c = curve_covariance(&pop, &opts(Formulation::I, Method::Analytic, None)).unwrap();
    // 30 shapes, 12 coefficients: the spectrum takes the coefficient road.
    let road = c.spectrum(Par::Seq).unwrap();
    let direct = Spectrum::of_matrix(c.matrix(Par::Seq).as_ref()).unwrap();
    for k in 0..12 {
        assert!(
            (road.eigenvalues[k] - direct.eigenvalues[k]).abs() < 1e-12 * direct.eigenvalues[0]
        );
    }
    assert!(direct.eigenvalues[12..]
        .iter()
        .all(|&l| l.abs() < 1e-12 * direct.eigenvalues[0]));
    let sum_sq: f64 = road.eigenvalues.iter().map(|l| l * l).sum();
    assert!((sum_sq.sqrt() - c.frobenius(Par::Seq)).abs() < 1e-12 * c.frobenius(Par::Seq));
}

#[test]
fn analytic_formulation_ii_is_refused() {
    let mut rng = Rng(17);
    let pop = CurvePopulation::try_new(
        (0..3).map(|_| random_curve(&mut rng, 2, 5, 2)).collect(),
        vec![],
    )
    .unwrap();
    let e = curve_covariance(&pop, &opts(Formulation::II, Method::Analytic, None)).unwrap_err();
    assert!(e.to_string().contains("no closed form"), "{e}");
}

#[test]
fn coefficient_road_equals_sample_road() {
    // Identity reparameterizations send the population down the sample road; without
    // them it takes the coefficient road. Both must give one matrix.
    let mut rng = Rng(18);
    let curves: Vec<_> = (0..4).map(|_| random_curve(&mut rng, 2, 6, 2)).collect();
    let identity = splinessm_geometry::CurveReparam::identity(1, 2).unwrap();
    let plain = CurvePopulation::try_new(curves.clone(), vec![]).unwrap();
    let sampled = CurvePopulation::try_new(curves, vec![Some(identity); 4]).unwrap();
    for (f, m, n) in [
        (Formulation::I, Method::Gauss, None),
        (Formulation::II, Method::Gauss, Some(7)),
        (Formulation::I, Method::Midpoint, Some(50)),
        (Formulation::II, Method::Midpoint, Some(50)),
    ] {
        let a = curve_covariance(&plain, &opts(f, m, n))
            .unwrap()
            .matrix(Par::Seq);
        let b = curve_covariance(&sampled, &opts(f, m, n))
            .unwrap()
            .matrix(Par::Seq);
        assert!(
            max_rel_diff(&a, &b) < 1e-12,
            "{f:?} {m:?}: {:e}",
            max_rel_diff(&a, &b)
        );
    }
    // Equal and unequal degrees; the band of the weighted mass matrix is p nv + q. Five
    // mid-points on a net of 7 x 11 make it singular (the dense fallback factor).
    for (p, q, nu, nv) in [(2, 2, 4, 5), (3, 2, 7, 11)] {
        let surfaces: Vec<_> = (0..3)
            .map(|_| random_surface(&mut rng, p, q, nu, nv))
            .collect();
        let id = splinessm_geometry::SurfaceReparam::identity((1, 1), (2, 2)).unwrap();
        let plain = SurfacePopulation::try_new(surfaces.clone(), vec![]).unwrap();
        let sampled = SurfacePopulation::try_new(surfaces, vec![Some(id); 3]).unwrap();
        for (f, m, n) in [
            (Formulation::I, Method::Gauss, Some(4)),
            (Formulation::II, Method::Gauss, Some(5)),
            (Formulation::II, Method::Midpoint, Some(20)),
            (Formulation::I, Method::Midpoint, Some(5)),
        ] {
            let a = surface_covariance(&plain, &opts(f, m, n))
                .unwrap()
                .matrix(Par::Seq);
            let b = surface_covariance(&sampled, &opts(f, m, n))
                .unwrap()
                .matrix(Par::Seq);
            assert!(
                max_rel_diff(&a, &b) < 1e-12,
                "surfaces ({p}, {q}) {nu} x {nv} {f:?} {m:?}: {:e}",
                max_rel_diff(&a, &b)
            );
        }
    }
}
