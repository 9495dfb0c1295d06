//! The quality measures of a shape model (Davies et al. 2002): compactness against the
//! total variance and the covariance crate's spectrum, generalization against a direct
//! landmark-space PCA and on populations of exactly k modes, specificity against its closed
//! form for two shapes and under scaling, invariance to the shapes' order, exact replay.

use faer::{Mat, Side};
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use splinessm_covariance::quality::{
    landmark_weights, quality, Measure, Quality, QualityError, QualityOptions, Weighting,
};
use splinessm_covariance::{point_covariance, Formulation, Par, PointPopulation};

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    StandardNormal.sample(rng)
}

/// `n` random shapes of `points` 2-D landmarks scattered around an ellipse.
fn random_population(n: usize, points: usize, seed: u64) -> PointPopulation {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let shapes = (0..n)
        .map(|_| {
            (0..points)
                .flat_map(|g| {
                    let t = std::f64::consts::PI * g as f64 / points as f64;
                    [3.0 * t.cos(), t.sin()]
                })
                .map(|c| c + 0.1 * normal(&mut rng))
                .collect()
        })
        .collect();
    PointPopulation::try_new(2, shapes, None).unwrap()
}

/// `n` shapes `mean + sum_{l < k} a_il u_l` with random mean, directions and amplitudes.
fn k_mode_population(n: usize, points: usize, k: usize, seed: u64) -> PointPopulation {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let width = 2 * points;
    let mean: Vec<f64> = (0..width).map(|_| normal(&mut rng)).collect();
    let directions: Vec<Vec<f64>> = (0..k)
        .map(|_| (0..width).map(|_| normal(&mut rng)).collect())
        .collect();
    let shapes = (0..n)
        .map(|_| {
            let a: Vec<f64> = (0..k).map(|_| normal(&mut rng)).collect();
            (0..width)
                .map(|c| mean[c] + (0..k).map(|l| a[l] * directions[l][c]).sum::<f64>())
                .collect()
        })
        .collect();
    PointPopulation::try_new(2, shapes, None).unwrap()
}

fn options(samples: usize, seed: u64) -> QualityOptions {
    QualityOptions {
        samples,
        seed,
        max_modes: None,
    }
}

fn evaluate(pop: &PointPopulation, weighting: Weighting, opts: &QualityOptions) -> Quality {
    quality(pop, &landmark_weights(pop, weighting), opts).unwrap()
}

/// `1/(nS - 1) sum_i |x_i - xbar|^2_w` with the weights normalized.
fn total_variance(pop: &PointPopulation, weights: &[f64]) -> f64 {
    let n = pop.len();
    let total_w: f64 = weights.iter().sum();
    let width = pop.shapes()[0].len();
    let mean: Vec<f64> = (0..width)
        .map(|c| pop.shapes().iter().map(|x| x[c]).sum::<f64>() / n as f64)
        .collect();
    pop.shapes()
        .iter()
        .map(|x| {
            (0..width)
                .map(|c| weights[c / pop.dim()] / total_w * (x[c] - mean[c]).powi(2))
                .sum::<f64>()
        })
        .sum::<f64>()
        / (n - 1) as f64
}

fn relative_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

fn assert_measures_close(a: &[Measure], b: &[Measure], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.modes, y.modes);
        assert!(
            relative_close(x.value, y.value, tol) && relative_close(x.std_error, y.std_error, tol),
            "{what} M = {}: {x:?} vs {y:?}",
            x.modes
        );
    }
}

#[test]
fn compactness_sums_to_the_total_variance_and_matches_the_covariance_spectrum() {
    let pop = random_population(7, 15, 1);
    for (weighting, formulation) in [
        (Weighting::Uniform, Formulation::I),
        (Weighting::ArcLength, Formulation::II),
    ] {
        let weights = landmark_weights(&pop, weighting);
        let q = quality(&pop, &weights, &options(10, 0)).unwrap();
        assert_eq!(q.compactness.len(), 6);
        let last = q.compactness.last().unwrap();
        let total = total_variance(&pop, &weights);
        assert!(relative_close(last.value, total, 1e-12), "{weighting:?}");
        // The discrete covariance of the covariance crate (D / nP, or arc-length weighted
        // normalized by the total weight, eq. 7a, 28-29) has the same eigenvalues.
        let spectrum = point_covariance(&pop, formulation)
            .unwrap()
            .spectrum(Par::Seq)
            .unwrap();
        let mut cumulative = 0.0;
        for (m, c) in q.compactness.iter().enumerate() {
            cumulative += spectrum.eigenvalues[m];
            assert_eq!(c.modes, m + 1);
            assert!(
                relative_close(c.value, cumulative, 1e-12),
                "{weighting:?} M = {m}"
            );
            let se = (2.0f64 / 7.0).sqrt() * cumulative;
            assert!(relative_close(c.std_error, se, 1e-12));
        }
    }
}

#[test]
fn a_population_of_k_modes_generalizes_exactly_from_k_modes() {
    let k = 3;
    let pop = k_mode_population(9, 20, k, 2);
    let weights = landmark_weights(&pop, Weighting::Uniform);
    let total = total_variance(&pop, &weights);
    let q = quality(&pop, &weights, &options(100, 0)).unwrap();
    assert_eq!(q.generalization.len(), 8);
    for g in &q.generalization {
        if g.modes >= k {
            assert!(g.value <= 1e-20 * total, "M = {}: {g:?}", g.modes);
            assert!(g.std_error <= 1e-20 * total);
        } else {
            assert!(g.value >= 1e-3 * total, "M = {}: {g:?}", g.modes);
        }
    }
    // The model has k modes: compactness stops growing at M = k.
    let c = &q.compactness;
    assert!(relative_close(c[k - 1].value, c[c.len() - 1].value, 1e-12));
    assert!(c[k - 2].value < c[k - 1].value * (1.0 - 1e-6));
}

/// Leave-one-out errors by the landmark-space road: PCA of the big covariance of
/// `W^(1/2) x` (eq. 2), projection by its top eigenvectors.
fn direct_generalization(pop: &PointPopulation, weights: &[f64], modes: usize) -> Vec<f64> {
    let n = pop.len();
    let dim = pop.dim();
    let total: f64 = weights.iter().sum();
    let width = pop.shapes()[0].len();
    let scaled: Vec<Vec<f64>> = pop
        .shapes()
        .iter()
        .map(|x| {
            (0..width)
                .map(|c| (weights[c / dim] / total).sqrt() * x[c])
                .collect()
        })
        .collect();
    let mut errors = vec![0.0; modes];
    for i in 0..n {
        let others: Vec<&Vec<f64>> = (0..n).filter(|&j| j != i).map(|j| &scaled[j]).collect();
        let mean: Vec<f64> = (0..width)
            .map(|c| others.iter().map(|x| x[c]).sum::<f64>() / (n - 1) as f64)
            .collect();
        let cov = Mat::from_fn(width, width, |a, b| {
            others
                .iter()
                .map(|x| (x[a] - mean[a]) * (x[b] - mean[b]))
                .sum::<f64>()
                / (n - 2) as f64
        });
        let evd = cov.self_adjoint_eigen(Side::Lower).unwrap();
        let u = evd.U();
        let r: Vec<f64> = (0..width).map(|c| scaled[i][c] - mean[c]).collect();
        for (m, e) in errors.iter_mut().enumerate() {
            // M = m + 1 modes, of the n - 2 that a model of n - 1 shapes has; faer's
            // eigenvalues ascend, so the top ones are the last columns.
            let kept = (m + 1).min(n - 2);
            let mut res = r.clone();
            for col in width - kept..width {
                let b: f64 = (0..width).map(|c| r[c] * u[(c, col)]).sum();
                (0..width).for_each(|c| res[c] -= b * u[(c, col)]);
            }
            *e += res.iter().map(|x| x * x).sum::<f64>() / n as f64;
        }
    }
    errors
}

#[test]
fn generalization_matches_a_direct_landmark_space_pca() {
    let pop = random_population(6, 5, 3);
    for weighting in [Weighting::Uniform, Weighting::ArcLength] {
        let weights = landmark_weights(&pop, weighting);
        let q = quality(&pop, &weights, &options(10, 0)).unwrap();
        let direct = direct_generalization(&pop, &weights, 5);
        for (g, d) in q.generalization.iter().zip(&direct) {
            assert!(
                relative_close(g.value, *d, 1e-10),
                "{weighting:?} M = {}: {} vs {d}",
                g.modes,
                g.value
            );
        }
        // G(nS - 1) = G(nS - 2): the left-out models have nS - 2 modes.
        assert_eq!(q.generalization[4].value, q.generalization[3].value);
    }
}

#[test]
fn two_shapes_have_closed_forms() {
    // x_1, x_2 at squared distance |d|^2_w = 2: lambda_1 = |d|^2 / 2 = 1, G(1) = |d|^2 = 2
    // (the left-out model is the other shape). The shapes sit at scores +-a, a = |d| / 2
    // = sqrt(1/2), and a random shape at b = z sqrt(lambda_1), so
    // S(1) = E[(|z| - a)^2] = 1 - 2 a sqrt(2 / pi) + a^2 = 3/2 - 2 / sqrt(pi).
    let pop = PointPopulation::try_new(
        2,
        vec![vec![0.0, 0.0, 1.0, 1.0], vec![1.0, 1.0, 2.0, 0.0]],
        None,
    )
    .unwrap();
    // |d|^2_w = (1 + 1 + 1 + 1) / 2 = 2 with uniform weights 1/2.
    let q = evaluate(&pop, Weighting::Uniform, &options(200_000, 5));
    assert!(relative_close(q.compactness[0].value, 1.0, 1e-14));
    assert!(relative_close(q.generalization[0].value, 2.0, 1e-14));
    assert!(q.generalization[0].std_error.abs() < 1e-14);
    let s = q.specificity[0];
    let expected = 1.5 - 2.0 / std::f64::consts::PI.sqrt();
    assert!(
        (s.value - expected).abs() < 4.0 * s.std_error,
        "{s:?} vs {expected}"
    );
}

#[test]
fn a_tighter_population_is_more_specific_by_the_square_of_the_scale() {
    let pop = random_population(8, 12, 4);
    let n = pop.len();
    let width = pop.shapes()[0].len();
    let mean: Vec<f64> = (0..width)
        .map(|c| pop.shapes().iter().map(|x| x[c]).sum::<f64>() / n as f64)
        .collect();
    // Every shape halfway to the mean: the mean (and so the uniform weights) is unchanged,
    // every deviation halves, every squared distance quarters.
    let tight = PointPopulation::try_new(
        2,
        pop.shapes()
            .iter()
            .map(|x| {
                (0..width)
                    .map(|c| mean[c] + 0.5 * (x[c] - mean[c]))
                    .collect()
            })
            .collect(),
        None,
    )
    .unwrap();
    let opts = options(500, 9);
    let wide = evaluate(&pop, Weighting::Uniform, &opts);
    let narrow = evaluate(&tight, Weighting::Uniform, &opts);
    let quarter = |q: &[Measure]| -> Vec<Measure> {
        q.iter()
            .map(|m| Measure {
                modes: m.modes,
                value: 0.25 * m.value,
                std_error: 0.25 * m.std_error,
            })
            .collect()
    };
    for (a, b) in wide.specificity.iter().zip(&narrow.specificity) {
        assert!(b.value < a.value, "M = {}", a.modes);
    }
    assert_measures_close(&narrow.specificity, &quarter(&wide.specificity), 1e-9, "S");
    assert_measures_close(
        &narrow.generalization,
        &quarter(&wide.generalization),
        1e-9,
        "G",
    );
    assert_measures_close(&narrow.compactness, &quarter(&wide.compactness), 1e-12, "C");
}

#[test]
fn the_measures_do_not_depend_on_the_order_of_the_shapes() {
    let pop = random_population(7, 10, 6);
    let mut order: Vec<usize> = (0..pop.len()).rev().collect();
    order.rotate_left(2);
    let shuffled = PointPopulation::try_new(
        2,
        order.iter().map(|&i| pop.shapes()[i].clone()).collect(),
        None,
    )
    .unwrap();
    for weighting in [Weighting::Uniform, Weighting::ArcLength] {
        let opts = options(300, 11);
        let a = evaluate(&pop, weighting, &opts);
        let b = evaluate(&shuffled, weighting, &opts);
        assert_measures_close(&a.compactness, &b.compactness, 1e-12, "C");
        assert_measures_close(&a.generalization, &b.generalization, 1e-10, "G");
        assert_measures_close(&a.specificity, &b.specificity, 1e-9, "S");
    }
}

#[test]
fn a_seed_replays_exactly_and_another_seed_agrees_within_the_error() {
    let pop = random_population(6, 8, 7);
    let a = evaluate(&pop, Weighting::Uniform, &options(400, 3));
    let b = evaluate(&pop, Weighting::Uniform, &options(400, 3));
    assert_eq!(a, b);
    let c = evaluate(&pop, Weighting::Uniform, &options(400, 4));
    assert_eq!(a.compactness, c.compactness);
    assert_eq!(a.generalization, c.generalization);
    assert_ne!(a.specificity, c.specificity);
    for (x, y) in a.specificity.iter().zip(&c.specificity) {
        let se = (x.std_error.powi(2) + y.std_error.powi(2)).sqrt();
        assert!((x.value - y.value).abs() < 6.0 * se, "M = {}", x.modes);
    }
}

#[test]
fn fewer_modes_give_the_first_values_of_all_modes() {
    let pop = random_population(6, 8, 8);
    let all = evaluate(&pop, Weighting::Uniform, &options(200, 1));
    let two = evaluate(
        &pop,
        Weighting::Uniform,
        &QualityOptions {
            max_modes: Some(2),
            ..options(200, 1)
        },
    );
    assert_eq!(two.compactness, all.compactness[..2]);
    assert_eq!(two.generalization, all.generalization[..2]);
    assert_eq!(two.specificity, all.specificity[..2]);
    let many = evaluate(
        &pop,
        Weighting::Uniform,
        &QualityOptions {
            max_modes: Some(50),
            ..options(200, 1)
        },
    );
    assert_eq!(many, all);
}

#[test]
fn serializes_under_the_report_keys() {
    let pop = random_population(3, 4, 9);
    let q = evaluate(&pop, Weighting::Uniform, &options(5, 0));
    let value = serde_json::to_value(&q).unwrap();
    for key in ["compactness", "generalization", "specificity"] {
        let list = value[key].as_array().unwrap();
        assert_eq!(list.len(), 2);
        assert_eq!(list[0]["modes"], 1);
        assert!(list[1]["value"].is_f64() && list[1]["std_error"].is_f64());
    }
    let back: Quality = serde_json::from_value(value).unwrap();
    assert_eq!(back, q);
}

#[test]
fn bad_input_is_refused() {
    let pop = random_population(4, 3, 10);
    let opts = options(10, 0);
    assert_eq!(
        quality(&pop, &[1.0; 2], &opts).unwrap_err(),
        QualityError::WeightCount {
            weights: 2,
            points: 3
        }
    );
    assert_eq!(
        quality(&pop, &[1.0, -1.0, 1.0], &opts).unwrap_err(),
        QualityError::Weight {
            index: 1,
            value: -1.0
        }
    );
    assert!(matches!(
        quality(&pop, &[0.0; 3], &opts),
        Err(QualityError::WeightTotal(_))
    ));
    assert_eq!(
        quality(&pop, &[1.0; 3], &options(0, 0)).unwrap_err(),
        QualityError::NoSamples
    );
    let none = QualityOptions {
        max_modes: Some(0),
        ..opts
    };
    assert_eq!(
        quality(&pop, &[1.0; 3], &none).unwrap_err(),
        QualityError::NoModes
    );
    let mut shapes = pop.shapes().to_vec();
    shapes[2][4] = f64::NAN;
    let bad = PointPopulation::try_new(2, shapes, None).unwrap();
    assert!(matches!(
        quality(&bad, &[1.0; 3], &opts),
        Err(QualityError::Coordinate {
            shape: 2,
            coordinate: 4,
            ..
        })
    ));
}
