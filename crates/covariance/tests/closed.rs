//! Closed populations: the analytic road of the open forms against sampling the closed
//! curves through the closed family (two roads to one number), invariance under a common
//! shift of the start point, the closing segment of the discrete weights, and the
//! pull-back of the closed family against finite differences.

use faer::Mat;
use splinessm_covariance::family::{Integration, Needs, ShapeFamily};
use splinessm_covariance::weights::ArcLengthWeights;
use splinessm_covariance::{
    closed_covariance, ClosedFamily, ClosedPopulation, CovarianceOptions, Formulation, Method, Par,
};
use splinessm_geometry::{ClosedCurve, ClosedReparam, PeriodicKnots};

struct Stream(u64);
impl Stream {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// Four closed curves near a circle, on two different knot vectors (mixed knots).
fn population() -> Vec<ClosedCurve> {
    let mut s = Stream(0x2545_f491_4f6c_dd1d);
    let knots = [
        PeriodicKnots::uniform(3, 8).unwrap(),
        PeriodicKnots::try_new(3, vec![0.0, 0.1, 0.3, 0.45, 0.5, 0.7, 0.8, 0.9, 1.0]).unwrap(),
    ];
    (0..4)
        .map(|i| {
            let k = knots[i % 2].clone();
            let n = k.n_basis();
            let pts: Vec<Vec<f64>> = (0..n)
                .map(|j| {
                    let a = std::f64::consts::TAU * j as f64 / n as f64;
                    vec![a.cos() + 0.2 * s.next(), a.sin() + 0.2 * s.next()]
                })
                .collect();
            ClosedCurve::try_new(k, &pts).unwrap()
        })
        .collect()
}

fn matrix(pop: &ClosedPopulation, options: &CovarianceOptions) -> Mat<f64> {
    closed_covariance(pop, options).unwrap().matrix(Par::Seq)
}

fn max_rel(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    let scale = (0..a.nrows())
        .flat_map(|i| (0..a.ncols()).map(move |j| (i, j)))
        .map(|(i, j)| a[(i, j)].abs())
        .fold(0.0, f64::max);
    (0..a.nrows())
        .flat_map(|i| (0..a.ncols()).map(move |j| (i, j)))
        .map(|(i, j)| (a[(i, j)] - b[(i, j)]).abs() / scale)
        .fold(0.0, f64::max)
}

fn options(formulation: Formulation, method: Method, points: Option<usize>) -> CovarianceOptions {
    CovarianceOptions {
        formulation,
        method: Some(method),
        points,
        ..Default::default()
    }
}

#[test]
fn analytic_fi_equals_gauss_sampling_of_the_closed_curves() {
    let curves = population();
    let plain = ClosedPopulation::try_new(curves.clone(), Vec::new()).unwrap();
    let analytic = matrix(&plain, &options(Formulation::I, Method::Analytic, None));
    // The identity reparameterization sends the population through the closed family's
    // sampling road (Gauss, Table 2's exact count) instead of the open forms' mass matrix.
    let identity = vec![Some(ClosedReparam::shifted(2, 5, 0.0).unwrap()); 4];
    let sampled = ClosedPopulation::try_new(curves, identity).unwrap();
    let gauss = matrix(&sampled, &options(Formulation::I, Method::Gauss, None));
    assert!(
        max_rel(&analytic, &gauss) < 1e-12,
        "{}",
        max_rel(&analytic, &gauss)
    );
}

#[test]
fn a_common_shift_of_the_start_point_changes_nothing() {
    let curves = population();
    let plain = ClosedPopulation::try_new(curves.clone(), Vec::new()).unwrap();
    let shifted = ClosedPopulation::try_new(
        curves,
        vec![Some(ClosedReparam::shifted(3, 6, 0.37).unwrap()); 4],
    )
    .unwrap();
    for (f, m) in [
        (Formulation::I, Method::Gauss),
        (Formulation::II, Method::Gauss),
    ] {
        let a = matrix(&plain, &options(f, m, Some(6)));
        let b = matrix(&shifted, &options(f, m, Some(6)));
        // The shifted Gauss rule has other spans (the knots moved by 0.37); FI is exact on
        // both, FII (|J| is not polynomial) agrees to the rule's accuracy.
        let tol = if f == Formulation::I { 1e-12 } else { 1e-6 };
        assert!(max_rel(&a, &b) < tol, "{f:?}: {}", max_rel(&a, &b));
    }
}

/// Regular polygons (closed degree-1 curves), scaled and moved: the mid-points of their
/// edges form a regular polygon, so the closed arc-length weights are all equal and
/// formulation II by mid-point equals formulation I by mid-point. The open polyline's
/// weights (no closing segment) would halve the first and last landmarks' weights.
#[test]
fn discrete_weights_include_the_closing_segment() {
    let n = 7;
    let shapes: Vec<ClosedCurve> = [(1.0, 0.0, 0.0), (1.3, 0.2, -0.1), (0.8, -0.3, 0.4)]
        .iter()
        .map(|&(s, x, y)| {
            let pts: Vec<Vec<f64>> = (0..n)
                .map(|j| {
                    let a = std::f64::consts::TAU * j as f64 / n as f64;
                    vec![x + s * a.cos(), y + s * a.sin()]
                })
                .collect();
            ClosedCurve::try_new(PeriodicKnots::uniform(1, n).unwrap(), &pts).unwrap()
        })
        .collect();
    let pop = ClosedPopulation::try_new(shapes, Vec::new()).unwrap();
    let one = matrix(&pop, &options(Formulation::I, Method::Midpoint, Some(n)));
    let two = matrix(&pop, &options(Formulation::II, Method::Midpoint, Some(n)));
    assert!(max_rel(&one, &two) < 1e-13, "{}", max_rel(&one, &two));

    // The weights themselves: a unit square's closed weights are 1 each (perimeter 4).
    let square = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0];
    let w = ArcLengthWeights::closed(&square, 2);
    let open = ArcLengthWeights::new(&square, 2);
    let dw = splinessm_covariance::weights::DiscreteWeights::ArcLength(w);
    assert_eq!(dw.raw(), &[1.0, 1.0, 1.0, 1.0]);
    assert_eq!(dw.total(), 4.0);
    let dopen = splinessm_covariance::weights::DiscreteWeights::ArcLength(open);
    assert_eq!(dopen.raw(), &[0.5, 1.0, 1.0, 0.5]);
}

/// `f(R) = sum_g w_g sum_i a_ig . C_i(R_i(u_g) mod 1)` is linear in the samples, so its
/// gradient in `[c, sigma]` is the family's pull-back of `dx = w_g a_ig`.
#[test]
fn pull_back_matches_finite_differences_shift_included() {
    let curves = population();
    let family = ClosedFamily::new(curves).unwrap();
    let knots = PeriodicKnots::uniform(3, 6).unwrap();
    let coeffs = vec![0.01, -0.02, 0.015, 0.0, -0.01, 0.02];
    let r = ClosedReparam::try_new(knots.clone(), coeffs.clone(), 0.21).unwrap();
    let rule = family
        .rule_for_knots(Integration::Gauss(5), &[None, Some(&r), None, None], &knots)
        .unwrap();
    let ng = family.n_points(&rule);
    let w = family.rule_weights(&rule);
    let mut s = Stream(7);
    let a: Vec<f64> = (0..ng * 2).map(|_| s.next()).collect();
    let f = |r: &ClosedReparam| -> f64 {
        let jet = family.sample(1, Some(r), &rule, Needs::default());
        let x = ClosedFamily::values(&jet);
        (0..ng * 2).map(|k| w[k / 2] * a[k] * x[k]).sum()
    };
    let jet = family.sample(
        1,
        Some(&r),
        &rule,
        Needs {
            tangents: false,
            gradient: true,
        },
    );
    let dx: Vec<f64> = (0..ng * 2).map(|k| w[k / 2] * a[k]).collect();
    let grad = family.pull_back(&r, &rule, &jet, &dx, None);
    assert_eq!(grad.len(), 7);
    let h = 1e-6;
    for k in 0..7 {
        let bump = |e: f64| {
            let mut c = coeffs.clone();
            let mut shift = 0.21;
            if k < 6 {
                c[k] += e;
            } else {
                shift += e;
            }
            ClosedReparam::try_new(knots.clone(), c, shift).unwrap()
        };
        let fd = (f(&bump(h)) - f(&bump(-h))) / (2.0 * h);
        assert!(
            (fd - grad[k]).abs() < 1e-6 * (1.0 + fd.abs()),
            "k {k}: fd {fd} vs {}",
            grad[k]
        );
    }
}
