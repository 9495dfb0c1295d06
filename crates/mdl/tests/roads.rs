//! The description length and its gradient by the two roads of eq. 9 (the nS x nS Gram and
//! the matrix of the sample coordinates) agree to rounding, on 120 worms of data/ with 16
//! mid-point landmarks (32 coordinates < 120 shapes) and 12 Gauss points, both formulations.

use splinessm_covariance::Formulation;
use splinessm_mdl::{CurveObjective, CurveParam, Integration, Road};

fn worms(n: usize) -> Vec<splinessm_geometry::BSplineCurve> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/worms/worms-200.bspline.json");
    let splinessm_io::Population::Curves(shapes) = splinessm_io::read_population(path).unwrap()
    else {
        unreachable!("the worms are curves")
    };
    shapes.into_iter().take(n).map(|s| s.curve).collect()
}

#[test]
fn gram_and_coordinate_roads_give_one_value_and_gradient() {
    let curves = worms(120);
    let param = CurveParam::new(splinessm_geometry::KnotVector::uniform(2, 6).unwrap());
    let mut seed = 9u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.4
    };
    let reparams: Vec<_> = (0..curves.len())
        .map(|i| {
            let z: Vec<f64> = (0..param.n_free())
                .map(|_| if i == 0 { 0.0 } else { rnd() })
                .collect();
            param.reparam(&z).unwrap()
        })
        .collect();
    for (formulation, integration) in [
        (Formulation::II, Integration::Midpoint(16)),
        (Formulation::I, Integration::Midpoint(16)),
        (Formulation::II, Integration::Gauss(2)),
    ] {
        let obj = CurveObjective::new(
            curves.clone(),
            param.knots().clone(),
            formulation,
            integration,
            1e-4,
        )
        .unwrap();
        let gram = obj.clone().with_road(Road::Gram).evaluate(&reparams, true);
        let small = obj
            .clone()
            .with_road(Road::Coordinates)
            .evaluate(&reparams, true);
        let chosen = obj.evaluate(&reparams, true);
        let what = format!("{formulation:?} {integration:?}");
        let rel = (gram.description_length - small.description_length).abs()
            / gram.description_length.abs();
        assert!(
            rel <= 1e-12,
            "{what}: DL {} vs {} ({rel:e})",
            gram.description_length,
            small.description_length
        );
        if matches!(integration, Integration::Midpoint(_)) {
            // 32 coordinates for 120 shapes: the coordinate road is the cheaper, and taken.
            assert_eq!(
                chosen.description_length, small.description_length,
                "{what}"
            );
        }
        let (a, b) = (gram.gradient.unwrap(), small.gradient.unwrap());
        let size = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(size > 0.0);
        let worst = a
            .iter()
            .flatten()
            .zip(b.iter().flatten())
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        // On the landmarks (32 coordinates, the coordinate road is the one taken) the two
        // agree to 1e-12 of the gradient's size. By Gauss(2) on the union of 120 shapes'
        // knots the coordinates outnumber the shapes, the Gram road is the one taken, and
        // the coordinate road's cut-off of rounding modes (16 eps D lambda_1, D in the
        // thousands) drops modes the Gram keeps: measured 2.2e-10 of the size.
        let tol = if matches!(integration, Integration::Midpoint(_)) {
            1e-12
        } else {
            1e-9
        };
        assert!(
            worst <= tol * size,
            "{what}: gradient differs by {worst:e} of {size:e}"
        );
        assert_eq!(gram.eigenvalues.len(), small.eigenvalues.len());
    }
}
