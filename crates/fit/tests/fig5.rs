//! The paper's Fig. 5 (Sec. 6.1): the quarter circles of eq. 49 sampled at 100 points by
//! each scheme of Fig. 3 (angle, x, chord), fitted with quadratic B-splines of 4 to 20
//! control points on uniform knots, and the Frobenius norm of the covariance of the fitted
//! curves, formulation I (analytic, eq. 20) and II (Gauss, eq. 12).
//!
//! * chord-length parameterization: `|C_I|` = 0.1284 and `|C_II|` = 0.1200 (the values of
//!   the exact arcs, `docs/examples.md`) to 1e-3 whatever the scheme, from 8 control points
//!   on (Fig. 5(e)-(f));
//! * equidistant and centripetal parameterization: the norms depend on the scheme
//!   (Fig. 5(c)-(d), (g)-(h)).
//!
//! `cargo test -p splinessm-fit --test fig5 -- --nocapture` prints every value; the tables
//! of docs/fitting.md come from `cargo run -p splinessm-fit --example fig5`.

mod fig5_study;

use fig5_study::{fitted, norms, Norms, CONTROL_POINTS, N_POINTS};
use splinessm_fit::Parameterization;
use splinessm_paper::SamplingScheme;

/// `|C_I|` of the exact arcs (docs/examples.md; the paper's 0.1284).
const EXACT_FI: f64 = 0.128_364_011_6;
/// `|C_II|` of the exact arcs (the paper's 0.1200).
const EXACT_FII: f64 = 0.119_950_617_3;

/// The norms of every scheme, in `SamplingScheme::PAPER`'s order.
fn by_scheme(parameterization: Parameterization, n_control: usize) -> Vec<Norms> {
    SamplingScheme::PAPER
        .iter()
        .map(|&s| norms(s, parameterization, n_control))
        .collect()
}

fn spread(values: impl Iterator<Item = f64> + Clone) -> f64 {
    let max = values.clone().fold(f64::MIN, f64::max);
    let min = values.fold(f64::MAX, f64::min);
    max - min
}

#[test]
fn chord_length_makes_the_norms_independent_of_the_sampling() {
    for n in CONTROL_POINTS {
        let all = by_scheme(Parameterization::ChordLength, n);
        for (scheme, x) in SamplingScheme::PAPER.iter().zip(&all) {
            println!(
                "chord n {n:2} {:5}: FI {:.6} FII {:.6} (rms {:.1e})",
                scheme.name(),
                x.fi,
                x.fii,
                x.rms
            );
            if n >= 8 {
                assert!((x.fi - 0.1284).abs() < 1e-3, "{scheme} n {n}: {x:?}");
                assert!((x.fii - 0.1200).abs() < 1e-3, "{scheme} n {n}: {x:?}");
                // Closer still to the exact arcs' values than the paper's rounding needs.
                assert!((x.fi - EXACT_FI).abs() < 5e-4, "{scheme} n {n}: {x:?}");
                assert!((x.fii - EXACT_FII).abs() < 5e-4, "{scheme} n {n}: {x:?}");
            }
        }
        if n >= 8 {
            assert!(spread(all.iter().map(|x| x.fi)) < 5e-4);
            assert!(spread(all.iter().map(|x| x.fii)) < 5e-4);
        }
    }
}

#[test]
fn equidistant_and_centripetal_depend_on_the_sampling() {
    for parameterization in [Parameterization::Uniform, Parameterization::Centripetal] {
        for n in CONTROL_POINTS {
            let all = by_scheme(parameterization, n);
            for (scheme, x) in SamplingScheme::PAPER.iter().zip(&all) {
                println!(
                    "{} n {n:2} {:5}: FI {:.6} FII {:.6} (rms {:.1e})",
                    parameterization.name(),
                    scheme.name(),
                    x.fi,
                    x.fii,
                    x.rms
                );
            }
            if n >= 8 {
                // The schemes disagree by more than 5e-3 in both formulations, ten times
                // what chord length allows.
                let (fi, fii) = (
                    spread(all.iter().map(|x| x.fi)),
                    spread(all.iter().map(|x| x.fii)),
                );
                assert!(
                    fi > 5e-3 && fii > 5e-3,
                    "{parameterization:?} n {n}: {fi} {fii}"
                );
                // Angle sampling is uniform in arc length, so every parameterization is
                // arc length there and gives the exact arcs' values.
                assert!((all[0].fi - EXACT_FI).abs() < 5e-4);
                assert!((all[0].fii - EXACT_FII).abs() < 5e-4);
            }
        }
    }
}

/// The fit itself converges: more control points, smaller error (chord length, every
/// scheme), and 100 points fit a quadratic on 18 spans to about 1e-5.
#[test]
fn the_fitting_error_falls_with_the_control_points() {
    for scheme in SamplingScheme::PAPER {
        let errors: Vec<f64> = CONTROL_POINTS
            .map(|n| fitted(scheme, Parameterization::ChordLength, n).1)
            .collect();
        assert!(
            errors.windows(2).all(|w| w[1] < w[0]),
            "{scheme}: {errors:?}"
        );
        assert!(errors[errors.len() - 1] < 1e-5, "{scheme}: {errors:?}");
    }
    assert_eq!(N_POINTS, 100);
}
