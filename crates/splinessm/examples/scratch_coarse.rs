use splinessm_geometry::{BSplineCurve, CurveReparam, KnotVector};
use splinessm_mdl::{optimize_curves_from, CurveOptions, Integration, Stopping};

fn coarse(c: &BSplineCurve, n: usize) -> BSplineCurve {
    let m = 400;
    let u: Vec<f64> = (0..=m).map(|j| j as f64 / m as f64).collect();
    let pts: Vec<Vec<f64>> = u.iter().map(|&t| c.point(t)).collect();
    let knots = KnotVector::uniform(c.degree(), n).unwrap();
    splinessm_fit::fit_curve_with(&pts, &u, &knots, true)
        .unwrap()
        .curve
}

fn main() {
    let levels: Vec<usize> = std::env::var("LEVELS")
        .unwrap_or("5,8".into())
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    for m in 0..15u64 {
        let fam = splinessm_paper::LineBumpFamily::member(m).unwrap();
        let base = CurveOptions {
            integration: Integration::Midpoint(64),
            stopping: Stopping {
                max_iterations: 5000,
                ..Stopping::default()
            },
            ..CurveOptions::default()
        };
        let id = optimize_curves_from(fam.curves.clone(), &[], &base, &mut |_| {}).unwrap();
        let lc = id.lambda_cut;
        let o = CurveOptions {
            lambda_cut: Some(lc),
            ..base.clone()
        };
        let mut from: Vec<Option<CurveReparam>> = vec![None; fam.curves.len()];
        for &n in &levels {
            let shapes: Vec<BSplineCurve> = fam.curves.iter().map(|c| coarse(c, n)).collect();
            let out = optimize_curves_from(shapes, &from, &o, &mut |_| {}).unwrap();
            from = out.reparams.into_iter().map(Some).collect();
        }
        let out = optimize_curves_from(fam.curves.clone(), &from, &o, &mut |_| {}).unwrap();
        let c = fam.bump_centres();
        let u: Vec<f64> = c
            .iter()
            .zip(&out.reparams)
            .map(|(t, r)| r.inverse(*t))
            .collect();
        let sp =
            u.iter().cloned().fold(f64::MIN, f64::max) - u.iter().cloned().fold(f64::MAX, f64::min);
        println!(
            "{m} identity {:.3} coarse-to-fine {:.3} spread {:.3}",
            id.last.description_length, out.last.description_length, sp
        );
    }
}
