//! Surface fits: a surface sampled on a grid in its own space is recovered, the residual is
//! orthogonal to every tensor-product basis function (the separable fit is the exact
//! tensor-product least squares), corners are interpolated on request, and the averaged
//! grid parameters are the book's.

// Index loops follow the book's notation (A[j][i] = N_i(t_j)).
#![allow(clippy::needless_range_loop)]

mod common;

use common::{collocation, max_diff, Rng};
use splinessm_fit::{
    fit_surface, fit_surface_with, grid_parameters, parameters, KnotPlacement, Parameterization,
    SurfaceFitOptions,
};
use splinessm_geometry::{BSplineSurface, KnotVector};

fn random_surface(rng: &mut Rng, ku: KnotVector, kv: KnotVector, dim: usize) -> BSplineSurface {
    let (nu, nv) = (ku.n_basis(), kv.n_basis());
    let net: Vec<Vec<Vec<f64>>> = (0..nu)
        .map(|_| (0..nv).map(|_| rng.point(dim)).collect())
        .collect();
    BSplineSurface::try_new(ku, kv, &net).unwrap()
}

fn grid(surface: &BSplineSurface, u: &[f64], v: &[f64]) -> Vec<Vec<f64>> {
    u.iter()
        .flat_map(|&a| v.iter().map(move |&b| surface.point(a, b)))
        .collect()
}

fn uniform(n: usize) -> Vec<f64> {
    (0..n).map(|j| j as f64 / (n - 1) as f64).collect()
}

fn net(s: &BSplineSurface) -> Vec<Vec<f64>> {
    s.control_flat()
        .chunks(s.dim())
        .map(<[f64]>::to_vec)
        .collect()
}

#[test]
fn a_surface_sampled_on_a_uniform_grid_is_recovered() {
    let mut rng = Rng::new(11);
    for (p, q) in [(1, 1), (2, 3), (3, 2), (4, 1)] {
        for (cu, cv) in [(p + 1, q + 1), (p + 4, q + 2), (p + 7, q + 6)] {
            let ku = KnotVector::uniform(p, cu).unwrap();
            let kv = KnotVector::uniform(q, cv).unwrap();
            let surface = random_surface(&mut rng, ku, kv, 3);
            let (u, v) = (uniform(2 * cu + 1), uniform(cv + 3));
            let points = grid(&surface, &u, &v);
            let options = SurfaceFitOptions {
                degree: (p, q),
                n_control: (cu, cv),
                parameterization: Parameterization::Uniform,
                knots: KnotPlacement::Uniform,
                interpolate_ends: false,
            };
            let fit = fit_surface(&points, u.len(), v.len(), &options).unwrap();
            let err = max_diff(&net(&fit.surface), &net(&surface));
            assert!(err < 1e-10, "({p}, {q}) ({cu}, {cv}): {err:e}");
            assert!(fit.residuals.max < 1e-10);
            assert_eq!(fit.residuals.n_points, u.len() * v.len());
        }
    }
}

#[test]
fn given_parameters_and_knots_recover_the_surface() {
    let mut rng = Rng::new(12);
    for (p, q) in [(2, 2), (3, 1)] {
        let (cu, cv) = (p + 5, q + 3);
        let (ku, kv) = (rng.knots(p, cu), rng.knots(q, cv));
        let surface = random_surface(&mut rng, ku.clone(), kv.clone(), 2);
        let (u, v) = (rng.parameters(30 * cu), rng.parameters(30 * cv));
        let points = grid(&surface, &u, &v);
        for ends in [false, true] {
            let fit =
                fit_surface_with(&points, (u.len(), v.len()), [&u, &v], [&ku, &kv], ends).unwrap();
            let err = max_diff(&net(&fit.surface), &net(&surface));
            assert!(err < 1e-10, "({p}, {q}) ends {ends}: {err:e}");
        }
    }
}

/// `sum_kl N_i(u_k) N_j(v_l) r_kl = 0` for every `(i, j)` whose control point is free:
/// `A_u^T R A_v = 0`, the normal equations of `min |A_u P A_v^T - Q|`.
#[test]
fn residuals_are_orthogonal_to_the_tensor_product_basis() {
    let mut rng = Rng::new(13);
    let (nu, nv) = (17, 13);
    let points: Vec<Vec<f64>> = (0..nu)
        .flat_map(|k| (0..nv).map(move |l| (k, l)))
        .map(|(k, l)| {
            let (x, y) = (k as f64 / 4.0, l as f64 / 3.0);
            vec![x, y, (x * y).sin() + 0.05 * rng.next()]
        })
        .collect();
    for method in Parameterization::ALL {
        for placement in KnotPlacement::ALL {
            let options = SurfaceFitOptions {
                degree: (3, 2),
                n_control: (7, 5),
                parameterization: method,
                knots: placement,
                interpolate_ends: false,
            };
            let fit = fit_surface(&points, nu, nv, &options).unwrap();
            assert!(fit.residuals.rms > 1e-3);
            let au = collocation(fit.surface.knots_u(), &fit.u);
            let av = collocation(fit.surface.knots_v(), &fit.v);
            for i in 0..7 {
                for j in 0..5 {
                    for c in 0..3 {
                        let mut dot = 0.0;
                        for k in 0..nu {
                            for l in 0..nv {
                                let s = fit.surface.point(fit.u[k], fit.v[l]);
                                dot += au[k][i] * av[l][j] * (points[k * nv + l][c] - s[c]);
                            }
                        }
                        assert!(
                            dot.abs() < 1e-12,
                            "{method:?} {placement:?} ({i}, {j}): {dot:e}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn corners_are_interpolated_exactly() {
    let mut rng = Rng::new(14);
    let (nu, nv) = (9, 11);
    let points: Vec<Vec<f64>> = (0..nu * nv).map(|_| rng.point(3)).collect();
    for method in Parameterization::ALL {
        let options = SurfaceFitOptions {
            degree: (2, 3),
            n_control: (5, 6),
            parameterization: method,
            interpolate_ends: true,
            ..SurfaceFitOptions::default()
        };
        let fit = fit_surface(&points, nu, nv, &options).unwrap();
        let s = &fit.surface;
        assert_eq!(s.point(0.0, 0.0), points[0]);
        assert_eq!(s.point(0.0, 1.0), points[nv - 1]);
        assert_eq!(s.point(1.0, 0.0), points[(nu - 1) * nv]);
        assert_eq!(s.point(1.0, 1.0), points[nu * nv - 1]);
    }
}

#[test]
fn grid_parameters_average_the_lines() {
    // Rows of a grid stretched differently: row k = 0..3 has point l at x = l^2 * (k+1).
    let (nu, nv) = (3, 4);
    let points: Vec<Vec<f64>> = (0..nu)
        .flat_map(|k| (0..nv).map(move |l| vec![(l * l * (k + 1)) as f64, 10.0 * k as f64]))
        .collect();
    let (u, v) = grid_parameters(&points, nu, nv, Parameterization::ChordLength).unwrap();
    // Along v every row has the same relative chords 1, 3, 5 (of 9).
    assert!(max_diff(&[v], &[vec![0.0, 1.0 / 9.0, 4.0 / 9.0, 1.0]]) < 1e-15);
    // Along u: the average of the columns' own chord-length parameters.
    let mut expected = [0.0; 3];
    for l in 0..nv {
        let column: Vec<Vec<f64>> = (0..nu).map(|k| points[k * nv + l].clone()).collect();
        let t = parameters(&column, Parameterization::ChordLength).unwrap();
        for k in 0..nu {
            expected[k] += t[k] / nv as f64;
        }
    }
    assert!(max_diff(&[u], &[expected.to_vec()]) < 1e-15);
    // A pole (a row collapsed to one point) is left out of the v average.
    let mut pole = points.clone();
    for l in 0..nv {
        pole[l] = vec![0.0, 0.0];
    }
    let (_, v) = grid_parameters(&pole, nu, nv, Parameterization::ChordLength).unwrap();
    assert!(max_diff(&[v], &[vec![0.0, 1.0 / 9.0, 4.0 / 9.0, 1.0]]) < 1e-15);
}

/// `between` of a surface: zero for a bilinear interpolant of a grid (the surface is the
/// cells' bilinear patches), positive for a smooth surface through a coarse grid.
#[test]
fn between_measures_the_surface_inside_the_cells() {
    let (nu, nv) = (5, 4);
    let mut rng = Rng::new(15);
    let points: Vec<Vec<f64>> = (0..nu * nv).map(|_| rng.point(3)).collect();
    let options = SurfaceFitOptions {
        degree: (1, 1),
        n_control: (nu, nv),
        knots: KnotPlacement::Average,
        ..SurfaceFitOptions::default()
    };
    let fit = fit_surface(&points, nu, nv, &options).unwrap();
    assert!(
        fit.residuals.max < 1e-14 && fit.between < 1e-14,
        "{}",
        fit.between
    );
    let options = SurfaceFitOptions {
        degree: (3, 3),
        n_control: (nu, nv),
        ..options
    };
    let fit = fit_surface(&points, nu, nv, &options).unwrap();
    assert!(
        fit.residuals.max < 1e-12 && fit.between > 1e-3,
        "{}",
        fit.between
    );
}
