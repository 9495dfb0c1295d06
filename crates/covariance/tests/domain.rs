//! A population integrates over its shapes' common knot domain: curves built directly on
//! knots `[0, 0, 0, 1, 2, 2, 2]` (domain `[0, 2]`, not through the file reader's
//! normalization) give one covariance by the analytic, Gauss and mid-point roads of
//! formulation I, and one formulation II by Gauss and mid-point; shapes on differing
//! domains are refused.

use faer::Mat;
use splinessm_covariance::*;
use splinessm_geometry::{BSplineCurve, BSplineSurface, CurveReparam, KnotVector};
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

/// Five quadratic plane curves on `knots`, each a different bend of one control polygon.
fn curves(knots: &[f64]) -> Vec<BSplineCurve> {
    (0..5)
        .map(|i| {
            let t = i as f64;
            let k = KnotVector::try_new(2, knots.to_vec()).unwrap();
            let pts = vec![
                vec![0.0, 0.1 * t],
                vec![1.0 + 0.2 * t, 1.0 - 0.1 * t * t],
                vec![2.0 - 0.1 * t, 0.5 + 0.3 * t],
                vec![3.0, 0.2 * (t - 2.0).powi(2)],
            ];
            BSplineCurve::try_new(k, &pts).unwrap()
        })
        .collect()
}

fn relative(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    let d = a - b;
    frobenius_norm(d.as_ref()) / frobenius_norm(b.as_ref())
}

fn matrix(pop: &CurvePopulation, o: CovarianceOptions) -> Mat<f64> {
    curve_covariance(pop, &o).unwrap().matrix(Par::Seq)
}

#[test]
fn formulation_i_roads_agree_on_a_domain_other_than_the_unit_interval() {
    let pop = CurvePopulation::try_new(curves(&[0., 0., 0., 1., 2., 2., 2.]), vec![]).unwrap();
    let analytic = matrix(&pop, opts(Formulation::I, Method::Analytic, None));
    let gauss = matrix(&pop, opts(Formulation::I, Method::Gauss, None));
    let midpoint = matrix(&pop, opts(Formulation::I, Method::Midpoint, Some(20_000)));
    let (g, m) = (relative(&gauss, &analytic), relative(&midpoint, &analytic));
    eprintln!("formulation I on [0, 2]: Gauss {g:.2e}, mid-point (20000) {m:.2e}");
    assert!(g < 1e-13, "Gauss against analytic: {g:e}");
    assert!(m < 1e-8, "mid-point against analytic: {m:e}");
    // The integral is over [0, 2]: twice the integral of the same shapes on [0, 1].
    let unit = CurvePopulation::try_new(curves(&[0., 0., 0., 0.5, 1., 1., 1.]), vec![]).unwrap();
    let half = matrix(&unit, opts(Formulation::I, Method::Analytic, None));
    let twice = Mat::from_fn(half.nrows(), half.ncols(), |i, j| 2.0 * half[(i, j)]);
    let d = relative(&analytic, &twice);
    assert!(
        d < 1e-13,
        "formulation I on [0, 2] is not twice that on [0, 1]: {d:e}"
    );
}

#[test]
fn formulation_ii_roads_agree_on_a_domain_other_than_the_unit_interval() {
    let pop = CurvePopulation::try_new(curves(&[0., 0., 0., 1., 2., 2., 2.]), vec![]).unwrap();
    let unit = CurvePopulation::try_new(curves(&[0., 0., 0., 0.5, 1., 1., 1.]), vec![]).unwrap();
    let gauss = matrix(&pop, opts(Formulation::II, Method::Gauss, Some(60)));
    // Formulation II does not see the parameterization, so not the domain's length either.
    let same = matrix(&unit, opts(Formulation::II, Method::Gauss, Some(60)));
    let d = relative(&gauss, &same);
    assert!(
        d < 1e-12,
        "formulation II by Gauss changed with the domain: {d:e}"
    );
    // The mid-point landmarks lie on the whole domain: the same points in space as on [0, 1].
    let mid =
        |pop: &CurvePopulation, n| matrix(pop, opts(Formulation::II, Method::Midpoint, Some(n)));
    let (m10, m20) = (mid(&pop, 10_000), mid(&pop, 20_000));
    let d = relative(&m20, &mid(&unit, 20_000));
    assert!(
        d < 1e-12,
        "formulation II by mid-point changed with the domain: {d:e}"
    );
    // The discrete form (eq. 29) converges to the integral at first order: the polyline of
    // the mid-point landmarks misses half an interval at each end.
    let (e10, e20) = (relative(&m10, &gauss), relative(&m20, &gauss));
    eprintln!("formulation II on [0, 2]: mid-point against Gauss (60): {e10:.2e} (10000), {e20:.2e} (20000)");
    assert!(e20 < 2e-4, "mid-point (20000) against Gauss: {e20:e}");
    assert!(
        (e10 / e20 - 2.0).abs() < 0.1,
        "first-order convergence: {e10:e} -> {e20:e}"
    );
}

#[test]
fn shapes_on_differing_domains_are_refused() {
    let mut mixed = curves(&[0., 0., 0., 1., 2., 2., 2.]);
    mixed[3] = curves(&[0., 0., 0., 0.5, 1., 1., 1.]).remove(3);
    let err = CurvePopulation::try_new(mixed, vec![]).unwrap_err();
    assert!(
        matches!(err, CovarianceError::Domain { shape: 3, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("[0, 1]"), "{err}");

    // Reparameterizations map [0, 1] onto itself: they need shapes on [0, 1].
    let r = CurveReparam::identity(2, 5).unwrap();
    let err = CurvePopulation::try_new(curves(&[0., 0., 0., 1., 2., 2., 2.]), vec![Some(r); 5])
        .unwrap_err();
    assert!(matches!(err, CovarianceError::ReparamDomain(_)), "{err}");

    let surface = |b: f64| {
        let k = KnotVector::try_new(1, vec![0., 0., b, b]).unwrap();
        let net = vec![
            vec![vec![0., 0., 0.], vec![0., 1., 0.]],
            vec![vec![1., 0., 0.], vec![1., 1., 1.]],
        ];
        BSplineSurface::try_new(k.clone(), k, &net).unwrap()
    };
    let err = SurfacePopulation::try_new(vec![surface(1.0), surface(2.0)], vec![]).unwrap_err();
    assert!(
        matches!(err, CovarianceError::Domain { shape: 1, .. }),
        "{err}"
    );
}

#[test]
fn gauss_counts_above_the_limit_are_errors() {
    let pop = CurvePopulation::try_new(curves(&[0., 0., 0., 1., 2., 2., 2.]), vec![]).unwrap();
    // Above 64 points per span a count is composite (pieces of 64); above 4096 it is refused.
    let max = splinessm_geometry::quadrature::MAX_GAUSS_COUNT;
    for formulation in [Formulation::I, Formulation::II] {
        let err = curve_covariance(&pop, &opts(formulation, Method::Gauss, Some(max + 1)));
        assert!(
            matches!(err, Err(CovarianceError::Quadrature(_))),
            "{err:?}"
        );
        assert!(curve_covariance(&pop, &opts(formulation, Method::Gauss, Some(max))).is_ok());
    }
    assert!(Integration::Gauss(max + 1).check().is_err());
    assert!(Integration::Midpoint(0).check().is_err());
}

#[test]
fn library_errors_speak_of_the_library() {
    let pop = CurvePopulation::try_new(curves(&[0., 0., 0., 1., 2., 2., 2.]), vec![]).unwrap();
    let err = curve_covariance(&pop, &opts(Formulation::II, Method::Analytic, None)).unwrap_err();
    let text = err.to_string();
    assert!(!text.contains("--"), "{text}");
    assert!(text.contains("Method::Gauss"), "{text}");
}
