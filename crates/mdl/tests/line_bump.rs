//! Sec. 6.4.1: line-bump (nS = 4, nb = 16) optimized with formulation II (continuous, by
//! Gauss quadrature) makes the bumps correspond: the parameter of each shape's bump apex, mapped back through
//! its reparameterization, agrees across shapes to 0.03.

use splinessm_covariance::Formulation;
use splinessm_mdl::{optimize_curves, CurveOptions, Integration, Memory, Stopping};

/// Parameter of the highest point of a curve (y is the bump's height), by dense search.
/// The options of the search tests: 64 mid-point landmarks, `search`.
fn with_search(search: splinessm_mdl::Search) -> CurveOptions {
    CurveOptions {
        integration: Integration::Midpoint(64),
        search,
        ..CurveOptions::default()
    }
}

/// The largest bump centre of `family` less the smallest, in the parameter the
/// reparameterizations give (`R_i^{-1}` of each shape's own centre).
fn centre_spread(
    family: &splinessm_paper::LineBumpFamily,
    reparams: &[splinessm_geometry::CurveReparam],
) -> f64 {
    let u: Vec<f64> = family
        .bump_centres()
        .iter()
        .zip(reparams)
        .map(|(t, r)| r.inverse(*t))
        .collect();
    u.iter().cloned().fold(f64::MIN, f64::max) - u.iter().cloned().fold(f64::MAX, f64::min)
}

fn apex(curve: &splinessm_geometry::BSplineCurve) -> f64 {
    let n = 20000;
    (0..=n)
        .map(|j| j as f64 / n as f64)
        .max_by(|a, b| curve.point(*a)[1].total_cmp(&curve.point(*b)[1]))
        .unwrap()
}

#[test]
fn formulation_ii_makes_the_bumps_correspond() {
    let curves = splinessm_paper::line_bump(4).unwrap();
    let options = CurveOptions {
        formulation: Formulation::II,
        integration: Integration::Gauss(4),
        reparam_degree: 2,
        reparam_coefficients: 16,
        lambda_cut: None,
        stopping: Stopping {
            max_iterations: 4000,
            ..Stopping::default()
        },
        memory: Memory::default(),
        search: splinessm_mdl::Search::Local,
    };
    let out = optimize_curves(curves.clone(), &options, &mut |_| {}).unwrap();
    assert!(
        out.last.description_length < out.initial.description_length - 1.0,
        "{} -> {}",
        out.initial.description_length,
        out.last.description_length
    );
    let apexes: Vec<f64> = curves
        .iter()
        .zip(&out.reparams)
        .map(|(c, r)| r.inverse(apex(c)))
        .collect();
    let spread = apexes.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - apexes.iter().cloned().fold(f64::INFINITY, f64::min);
    let before: Vec<f64> = curves.iter().map(apex).collect();
    eprintln!(
        "apex parameters before {before:?}, after {apexes:?}, DL {} -> {}, {} iterations, {:.3} s",
        out.initial.description_length,
        out.last.description_length,
        out.history.len() - 1,
        out.seconds
    );
    assert!(spread < 0.03, "apex parameters {apexes:?} spread {spread}");
}

/// A member of the far-apart family whose bumps lie inside the line: one run from the
/// identity stops with the bumps spread over 0.48 of the parameter; the global search
/// brings them together and lowers the description length.
#[test]
fn the_global_search_brings_far_apart_bumps_together() {
    let family = splinessm_paper::LineBumpFamily::member(5).unwrap();
    assert!(!family.touches_an_end());
    let options = with_search;
    let local = optimize_curves(
        family.curves.clone(),
        &options(splinessm_mdl::Search::Local),
        &mut |_| {},
    )
    .unwrap();
    let global = optimize_curves(
        family.curves.clone(),
        &options(splinessm_mdl::Search::Global { restarts: 0 }),
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(global.lambda_cut, local.lambda_cut);
    assert_eq!(
        global.initial.description_length,
        local.initial.description_length
    );
    let (l, g) = (
        local.last.description_length,
        global.last.description_length,
    );
    assert!(g < 0.95 * l, "global {g} against local {l}");
    assert!(global.start.is_some() && local.start.is_none());
    let spread = |reparams: &[splinessm_geometry::CurveReparam]| centre_spread(&family, reparams);
    assert!(spread(&local.reparams) > 0.3, "{}", spread(&local.reparams));
    assert!(
        spread(&global.reparams) < 0.05,
        "{}",
        spread(&global.reparams)
    );
}

/// A member whose first bump starts at the line's first point and whose last runs into its
/// last point: one run from the identity stops about 14 % higher than the run from the
/// elastic registration onto the central shape, and the default search ends at most as
/// high. Registering onto the first shape instead (whose bump the start of the line cuts)
/// does not align the last bump.
#[test]
fn the_elastic_search_registers_onto_the_central_shape_and_keeps_the_lower_run() {
    use splinessm_mdl::register::{elastic_start_onto, reference_shape, ElasticCost};
    let family = splinessm_paper::LineBumpFamily::member(3).unwrap();
    let ns = family.curves.len();
    let options = with_search;
    let local = optimize_curves(
        family.curves.clone(),
        &options(splinessm_mdl::Search::Local),
        &mut |_| {},
    )
    .unwrap();
    let mut values = Vec::new();
    let elastic = optimize_curves(
        family.curves.clone(),
        &options(splinessm_mdl::Search::Elastic),
        &mut |r| values.push(r.value),
    )
    .unwrap();
    // The identity's run is one of the runs, with the same lambda_cut, and its progress is
    // the one shown first (then, the runs ending far apart, the second round's first run).
    assert_eq!(elastic.lambda_cut, local.lambda_cut);
    let identity: Vec<f64> = local.history.iter().map(|r| r.value).collect();
    assert_eq!(values[..identity.len()], identity[..]);
    assert!(elastic.runs > 7 && values.len() > identity.len());
    let reference = reference_shape(&family.curves, ElasticCost::SquareRootVelocity);
    assert!(reference != 0 && reference != ns - 1, "{reference}");
    let knots = splinessm_geometry::KnotVector::uniform(2, 16).unwrap();
    let onto =
        |r| elastic_start_onto(&family.curves, &knots, ElasticCost::SquareRootVelocity, r).unwrap();
    let registered = splinessm_mdl::optimize_curves_from(
        family.curves.clone(),
        &onto(reference).into_iter().map(Some).collect::<Vec<_>>(),
        &CurveOptions {
            lambda_cut: Some(local.lambda_cut),
            ..options(splinessm_mdl::Search::Local)
        },
        &mut |_| {},
    )
    .unwrap();
    let (l, r, e) = (
        local.last.description_length,
        registered.last.description_length,
        elastic.last.description_length,
    );
    assert!(r < 0.9 * l, "registered {r} against local {l}");
    assert!(e <= r, "elastic {e} against registered {r}");
    // The bump centres of the start onto the central shape agree; onto the first shape they do not.
    let spread = |reparams: &[splinessm_geometry::CurveReparam]| centre_spread(&family, reparams);
    assert!(
        spread(&onto(reference)) < 0.06,
        "{}",
        spread(&onto(reference))
    );
    assert!(spread(&onto(0)) > 0.3, "{}", spread(&onto(0)));
}

/// The identity's run inside the elastic search is the local run, bit for bit (its
/// progress records are one run's), and the search keeps at most its description length;
/// on a pool of one thread, where the two runs go one after the other, the outcome is the
/// same bits as on two.
#[test]
fn the_elastic_search_contains_one_run_and_does_not_depend_on_the_threads() {
    let curves = splinessm_paper::line_bump(4).unwrap();
    let options = with_search;
    let local = optimize_curves(
        curves.clone(),
        &options(splinessm_mdl::Search::Local),
        &mut |_| {},
    )
    .unwrap();
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let mut values = Vec::new();
                let run = optimize_curves(
                    curves.clone(),
                    &options(splinessm_mdl::Search::Elastic),
                    &mut |r| values.push((r.iteration, r.value)),
                )
                .unwrap();
                (run, values)
            })
    };
    let (one, one_values) = on(1);
    let (two, two_values) = on(2);
    let local_values: Vec<_> = local
        .history
        .iter()
        .map(|r| (r.iteration, r.value))
        .collect();
    // Two threads: the identity's run is shown; one thread: both runs, the identity's first.
    assert_eq!(two_values, local_values);
    assert_eq!(one_values[..local_values.len()], local_values[..]);
    assert!(two.last.description_length <= local.last.description_length);
    assert_eq!(one.last.description_length, two.last.description_length);
    assert_eq!(one.reparams, two.reparams);
    assert_eq!(one.start, two.start);
    // The first round's runs end within 1 % of each other: no second round (six runs: the
    // tangent registration's central shape is the first).
    assert_eq!((one.runs, two.runs), (6, 6));
}

/// An interrupt stops the elastic run too, and does not wait for it: with stopping rules
/// that keep the elastic run going for seconds, the search returns within a fraction of
/// that.
#[test]
fn an_interrupt_does_not_wait_for_the_elastic_run() {
    use splinessm_mdl::register::{elastic_start, ElasticCost};
    struct Interrupt;
    let family = splinessm_paper::LineBumpFamily::member(3).unwrap();
    let options = |search| CurveOptions {
        integration: Integration::Midpoint(64),
        stopping: splinessm_mdl::Stopping {
            max_iterations: 1_000_000,
            gradient_tolerance: 0.0,
            value_tolerance: 0.0,
            patience: 1_000_000,
            max_seconds: Some(3.0),
        },
        search,
        ..CurveOptions::default()
    };
    // How long the elastic run alone takes under these rules.
    let knots = splinessm_geometry::KnotVector::uniform(2, 16).unwrap();
    let start: Vec<_> = elastic_start(&family.curves, &knots, ElasticCost::SquareRootVelocity)
        .unwrap()
        .into_iter()
        .map(Some)
        .collect();
    // On a pool of its own: the other tests' work on the global pool does not delay the
    // search's runs.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let begun = std::time::Instant::now();
    pool.install(|| {
        splinessm_mdl::optimize_curves_from(
            family.curves.clone(),
            &start,
            &options(splinessm_mdl::Search::Local),
            &mut |_| {},
        )
    })
    .unwrap();
    let alone = begun.elapsed().as_secs_f64();
    let begun = std::time::Instant::now();
    let outcome = pool.install(|| {
        std::panic::catch_unwind(|| {
            optimize_curves(
                family.curves.clone(),
                &options(splinessm_mdl::Search::Elastic),
                &mut |r| {
                    if r.iteration == 5 {
                        std::panic::resume_unwind(Box::new(Interrupt));
                    }
                },
            )
        })
    });
    let interrupted = begun.elapsed().as_secs_f64();
    let payload = outcome.expect_err("the interrupt propagates");
    assert!(payload.downcast_ref::<Interrupt>().is_some());
    assert!(
        interrupted < 0.3 * alone,
        "interrupted after {interrupted} s, the elastic run alone takes {alone} s"
    );
}

/// On a small population the default also runs from the tangent registration and after
/// continuations: on member 10 of the far-apart family (4 shapes, bumps touching both
/// ends) the run it keeps comes after a continuation, and is lower
/// than both runs at lambda_cut of the two-run search (from the identity and from the
/// registration by square-root velocity) by more than 1 %.
#[test]
fn the_wide_default_continues_the_registrations_of_a_small_population() {
    use splinessm_mdl::register::{elastic_start, ElasticCost};
    let family = splinessm_paper::LineBumpFamily::member(10).unwrap();
    let curves = family.curves.clone();
    assert!(splinessm_mdl::search::searches_wide(
        curves.len(),
        2,
        Integration::Midpoint(64)
    ));
    let elastic = optimize_curves(
        curves.clone(),
        &with_search(splinessm_mdl::Search::Elastic),
        &mut |_| {},
    )
    .unwrap();
    let local = optimize_curves(
        curves.clone(),
        &with_search(splinessm_mdl::Search::Local),
        &mut |_| {},
    )
    .unwrap();
    let knots = splinessm_geometry::KnotVector::uniform(2, 16).unwrap();
    let start: Vec<_> = elastic_start(&curves, &knots, ElasticCost::SquareRootVelocity)
        .unwrap()
        .into_iter()
        .map(Some)
        .collect();
    let registered = splinessm_mdl::optimize_curves_from(
        curves,
        &start,
        &CurveOptions {
            lambda_cut: Some(local.lambda_cut),
            ..with_search(splinessm_mdl::Search::Local)
        },
        &mut |_| {},
    )
    .unwrap();
    let two = local
        .last
        .description_length
        .min(registered.last.description_length);
    let wide = elastic.last.description_length;
    assert!(wide < 0.99 * two, "wide {wide} against two runs {two}");
    let winner = elastic.start.unwrap();
    assert!(winner.contains(", after "), "{winner}");
}

/// Where the first round's runs end more than 1 % apart, the wide default runs a second
/// round: on member 6 of the far-apart family (5 shapes, bumps touching both ends) it
/// keeps a run of that round, more than 3 % below the global search's (15 runs from the
/// identity, both registrations, random warps, at lambda_cut and after a continuation);
/// on one thread, where the runs go one after the other, the outcome is the same bits as
/// on two.
#[test]
fn the_wide_default_runs_a_second_round_where_its_runs_disagree() {
    let family = splinessm_paper::LineBumpFamily::member(6).unwrap();
    let on = |threads: usize, search| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                optimize_curves(family.curves.clone(), &with_search(search), &mut |_| {}).unwrap()
            })
    };
    let two = on(2, splinessm_mdl::Search::Elastic);
    let global = on(2, splinessm_mdl::Search::Global { restarts: 2 });
    assert!(two.runs > 7, "{} runs", two.runs);
    let (e, g) = (two.last.description_length, global.last.description_length);
    assert!(e < 0.97 * g, "elastic {e} against global {g}");
    let one = on(1, splinessm_mdl::Search::Elastic);
    assert_eq!(one.last.description_length, two.last.description_length);
    assert_eq!(one.reparams, two.reparams);
    assert_eq!((one.start, one.runs), (two.start, two.runs));
}

/// A time limit spent by the first round leaves out the second.
#[test]
fn a_spent_time_limit_leaves_out_the_second_round() {
    let family = splinessm_paper::LineBumpFamily::member(6).unwrap();
    let options = CurveOptions {
        stopping: Stopping {
            max_seconds: Some(0.0),
            ..Stopping::default()
        },
        ..with_search(splinessm_mdl::Search::Elastic)
    };
    let run = optimize_curves(family.curves.clone(), &options, &mut |_| {}).unwrap();
    assert!(run.runs <= 7, "{} runs", run.runs);
}

/// The reference of the registration is the shape whose worst registration costs least:
/// on the members of the far-apart family where most bumps lie near one end and a few near
/// the other, the start puts every bump centre within 0.05 of the others (onto the shape
/// whose registrations cost least in sum, the few stayed about 0.7 away).
#[test]
fn the_central_shape_registers_every_bump() {
    use splinessm_mdl::register::{elastic_start, ElasticCost};
    let knots = splinessm_geometry::KnotVector::uniform(2, 16).unwrap();
    for m in [15, 18, 21] {
        let family = splinessm_paper::LineBumpFamily::member(m).unwrap();
        let start = elastic_start(&family.curves, &knots, ElasticCost::SquareRootVelocity).unwrap();
        let spread = centre_spread(&family, &start);
        assert!(spread < 0.05, "member {m}: spread {spread}");
    }
}

/// The third round's hops are kept only where a rule of 16 times the landmarks confirms
/// them: on member 43 of the far-apart family the first two rounds end at 26.991 by the
/// default 64 landmarks (28.188 by 1024), and unchecked hops reached 25.92 by 64 landmarks
/// by squeezing bumps between them, 31.15 by 1024. The search keeps a hop lower by both.
#[test]
fn the_hops_are_kept_only_where_a_finer_rule_confirms_them() {
    let family = splinessm_paper::LineBumpFamily::member(43).unwrap();
    let run = optimize_curves(
        family.curves.clone(),
        &with_search(splinessm_mdl::Search::Elastic),
        &mut |_| {},
    )
    .unwrap();
    let fine = splinessm_mdl::optimize_curves_from(
        family.curves.clone(),
        &run.reparams.iter().cloned().map(Some).collect::<Vec<_>>(),
        &CurveOptions {
            integration: Integration::Midpoint(64 * splinessm_mdl::search::HOP_CHECK_FACTOR),
            lambda_cut: Some(run.lambda_cut),
            stopping: Stopping {
                max_iterations: 0,
                ..Stopping::default()
            },
            ..CurveOptions::default()
        },
        &mut |_| {},
    )
    .unwrap()
    .last
    .description_length;
    let dl = run.last.description_length;
    let start = run.start.unwrap_or_default();
    assert_eq!(run.runs, 169);
    assert!(start.starts_with("hop "), "{start}");
    assert!(dl < 26.991, "{dl}");
    assert!(fine < 28.188, "{fine} by 1024 landmarks");
}
