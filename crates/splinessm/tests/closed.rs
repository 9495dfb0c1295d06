//! Closed curves through the facade: read from a file, sampled on one period, their
//! covariance (the analytic road against the mid-point sampling of the closed curves), a
//! model whose mean and modes are closed curves that reproduce the shapes, saved and loaded
//! back, and Procrustes alignment that removes a rotation.

use splinessm::{
    align, covariance, read, sample, AlignOptions, CovarianceOptions, Formulation, Method,
    ModelOptions, Par, Population, Scheme, ShapeModel,
};

/// Five rounded triangles `r(t) = 1 + a cos 3t`, of varying `a`, as closed cubic fits on 12
/// uniform periodic knots (control points of the interpolating polygon are near the curve;
/// the shapes differ, which is all a covariance needs), some rotated.
fn population_text(rotate: bool) -> String {
    let shapes: Vec<String> = (0..5)
        .map(|i| {
            let a = 0.1 + 0.04 * i as f64;
            let turn = if rotate { 0.3 * i as f64 } else { 0.0 };
            let n = 12;
            let pts: Vec<String> = (0..n)
                .map(|j| {
                    let t = std::f64::consts::TAU * j as f64 / n as f64;
                    let r = 1.0 + a * (3.0 * t).cos();
                    let (x, y) = (r * t.cos(), r * t.sin());
                    let (c, s) = (turn.cos(), turn.sin());
                    format!("[{}, {}]", c * x - s * y, s * x + c * y)
                })
                .collect();
            let knots: Vec<String> = (0..=n).map(|k| format!("{}", k as f64 / n as f64)).collect();
            format!(
                r#"{{"type": "curve", "name": "tri-{i}", "closed": true, "degree": 3, "knots": [{}], "control_points": [{}]}}"#,
                knots.join(", "),
                pts.join(", ")
            )
        })
        .collect();
    format!("{{\"shapes\": [{}]}}", shapes.join(",\n"))
}

fn load(rotate: bool) -> Population {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("closed.json");
    std::fs::write(&path, population_text(rotate)).unwrap();
    read(&path).unwrap()
}

#[test]
fn sampling_takes_one_period() {
    let pop = load(false);
    assert!(pop.is_closed());
    let Population::Points(points) = sample(&pop, Scheme::Uniform, 8).unwrap() else {
        panic!("not points")
    };
    let Population::Closed(curves) = &pop else {
        unreachable!()
    };
    // u_j = j / 8: the last sample is not the first again.
    assert_eq!(points[0].points.len(), 8);
    assert_eq!(points[0].points[7], curves[0].point(7.0 / 8.0));
    assert_ne!(points[0].points[7], points[0].points[0]);
}

#[test]
fn covariance_by_closed_form_and_by_fine_midpoints_agree() {
    let pop = load(false);
    let exact = covariance(&pop, &CovarianceOptions::default()).unwrap();
    let mid = covariance(
        &pop,
        &CovarianceOptions {
            method: Some(Method::Midpoint),
            points: Some(4000),
            ..Default::default()
        },
    )
    .unwrap();
    let (a, b) = (exact.matrix(Par::Seq), mid.matrix(Par::Seq));
    let scale = a[(0, 0)].abs().max(a[(4, 4)].abs());
    for i in 0..5 {
        for j in 0..5 {
            // The mid-point rule is second order: (1/4000)^2 relative, with room.
            assert!((a[(i, j)] - b[(i, j)]).abs() < 1e-5 * scale, "{i} {j}");
        }
    }
    let two = covariance(
        &pop,
        &CovarianceOptions {
            formulation: Formulation::II,
            method: Some(Method::Midpoint),
            points: Some(400),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(two.frobenius(Par::Seq) > 0.0);
}

#[test]
fn a_model_of_closed_curves_has_closed_modes_and_reproduces_the_shapes() {
    let pop = load(false);
    let model = ShapeModel::fit(&pop, &ModelOptions::default()).unwrap();
    assert!(model.n_modes() >= 1);
    let mean = model.mean().unwrap();
    assert!(mean.is_closed());
    assert!(model.modes().unwrap().is_closed());
    // The scores give back the first shape, control point by control point.
    let again = model.synthesize(&model.scores[0], "again").unwrap();
    let (Population::Closed(a), Population::Closed(shapes)) = (&again, &pop) else {
        panic!("not closed")
    };
    let d = a[0]
        .curve
        .control_flat()
        .iter()
        .zip(shapes[0].curve.control_flat())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(d < 1e-12, "{d}");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("model.json");
    model.save(&path).unwrap();
    assert_eq!(ShapeModel::load(&path).unwrap(), model);
}

#[test]
fn alignment_removes_the_rotations() {
    let rotated = load(true);
    let (aligned, _) = splinessm::align_counted(&rotated, &AlignOptions::default()).unwrap();
    assert!(aligned.is_closed());
    let straight = align(&load(false), &AlignOptions::default()).unwrap();
    let total = |p: &Population| {
        covariance(p, &CovarianceOptions::default())
            .unwrap()
            .frobenius(Par::Seq)
    };
    // The rotations were the largest variation; after alignment the spread is that of the
    // unrotated shapes aligned.
    let (r, a, s) = (total(&rotated), total(&aligned), total(&straight));
    assert!(a < 0.5 * r, "rotated {r}, aligned {a}");
    assert!(
        (a - s).abs() < 1e-4 * s.max(1e-12),
        "aligned {a}, straight aligned {s}"
    );
}
