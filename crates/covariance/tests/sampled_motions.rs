//! The motions of reparameterized curves by two roads: from their samples on the exact
//! Gauss rule (`sampled_align`) and from their exact composition on a common basis
//! (`model::curve_motions`). Both integrate the same squared distances exactly, so the
//! motions agree to rounding; a rule two points per span short does not.

use splinessm_covariance::align::AlignOptions;
use splinessm_covariance::sampled_align::{exact_count, sampled_motions};
use splinessm_covariance::{CurveFamily, CurvePopulation};

#[test]
fn sampled_motions_equal_the_composed_ones() {
    let curves = splinessm_paper::line_bump(4).unwrap();
    let r = splinessm_paper::line_bump_reparams();
    // Turn and move each curve, so that the alignment has work to do.
    let moved: Vec<_> = curves
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let a = 0.3 * i as f64;
            let flat: Vec<f64> = c
                .control_flat()
                .chunks(c.dim())
                .flat_map(|p| {
                    let mut q = p.to_vec();
                    q[0] = a.cos() * p[0] - a.sin() * p[1] + i as f64;
                    q[1] = a.sin() * p[0] + a.cos() * p[1];
                    q
                })
                .collect();
            splinessm_geometry::BSplineCurve::from_flat(c.knots().clone(), c.dim(), flat).unwrap()
        })
        .collect();
    let reparams = vec![
        None,
        Some(r.ra.clone()),
        Some(r.rb.clone()),
        Some(r.ra.clone()),
    ];
    for scale in [false, true] {
        let options = AlignOptions {
            scale,
            ..AlignOptions::default()
        };
        let pop = CurvePopulation::try_new(moved.clone(), reparams.clone()).unwrap();
        let (composed, _) = splinessm_covariance::model::curve_motions(&pop, &options).unwrap();
        let (sampled, _) =
            splinessm_covariance::sampled_align::curve_motions(&moved, &reparams, &options)
                .unwrap();
        let worst = |a: &[splinessm_covariance::align::Similarity],
                     b: &[splinessm_covariance::align::Similarity]| {
            a.iter()
                .zip(b)
                .flat_map(|(x, y)| {
                    x.linear
                        .iter()
                        .zip(&y.linear)
                        .chain(x.translation.iter().zip(&y.translation))
                        .map(|(p, q)| (p - q).abs())
                })
                .fold(0.0f64, f64::max)
        };
        let d = worst(&composed, &sampled);
        assert!(d < 1e-10, "scale {scale}: motions differ by {d}");
        // A rule two points per span short of exact is off by more than rounding.
        let family = CurveFamily::new(moved.clone()).unwrap();
        let refs: Vec<_> = reparams.iter().map(Option::as_ref).collect();
        let p = moved[0].degree();
        let d_r = r.ra.degree();
        let short = exact_count(p, d_r) - 2;
        let (coarse, _) = sampled_motions(&family, &refs, short.max(1), &options).unwrap();
        assert!(worst(&composed, &coarse) > 1e-9, "scale {scale}");
    }
}
