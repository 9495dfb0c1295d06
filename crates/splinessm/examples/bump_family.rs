//! The optimizer's searches against an expensive one on the far-apart line-bump family
//! ([`splinessm_paper::LineBumpFamily`]): for each member, the description length of one
//! run (`--search local`), of the default `optimize` (`--search elastic`), of
//! `--search global`, and the best found from many starts (the identity, seeded random
//! warps, the two elastic registrations of `splinessm_mdl::register` onto the central shape and
//! onto the first shape, and a bump-to-bump map built from the known bump centres), each
//! under six `lambda_cut` schedules (continuation from 10, 100, 1000 and, two ways, 10^4
//! times the default's down to it) and with both memories of the minimizer, all at the
//! same final `lambda_cut` and rule; and the spread of the bump centres in parameter.
//!
//! `cargo run --release -p splinessm --example bump_family -- [members] [restarts] [first]`
//! (default 15 members from member 0, 8 restarts).
//!
//! The bump centre of a shape is the parameter at which the optimized shape reaches the
//! x-centre of its bump's area: `R_i^{-1}(t_c)`, with `t_c` the centre on the shape as given
//! ([`splinessm_paper::bump_centre`]). The spread is the largest centre less the smallest.

use std::time::Instant;

use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use splinessm::{optimize, CurveShape, OptimizeOptions, Outcome, Population, Search};
use splinessm_geometry::{BSplineCurve, CurveReparam, KnotVector};
use splinessm_mdl::register::{self, ElasticCost};
use splinessm_mdl::{optimize_curves_from, CurveOptimization, CurveOptions, Memory, Stopping};

/// The `lambda_cut` schedules of the search, as multiples of the final one.
const SCHEDULES: [&[f64]; 6] = [
    &[1.0],
    &[10.0, 1.0],
    &[100.0, 1.0],
    &[1000.0, 1.0],
    &[1e4, 1e2, 1.0],
    &[1e4, 1e3, 1e2, 1e1, 1.0],
];

/// One run under `schedule` from `start`, at `lambda_cut` times each factor in turn.
fn run_schedule(
    curves: &[BSplineCurve],
    start: Vec<Option<CurveReparam>>,
    base: &CurveOptions,
    lambda_cut: f64,
    schedule: &[f64],
) -> Option<CurveOptimization> {
    let mut from = start;
    let mut last = None;
    for &f in schedule {
        let options = CurveOptions {
            lambda_cut: Some(lambda_cut * f),
            ..base.clone()
        };
        let out = optimize_curves_from(curves.to_vec(), &from, &options, &mut |_| {}).ok()?;
        from = out.reparams.iter().cloned().map(Some).collect();
        last = Some(out);
    }
    last
}

/// The bump-to-bump start: `R_i` maps the first shape's centre `c0` onto shape `i`'s
/// `ci`, linearly on either side (its coefficients at the Greville abscissae of `knots`,
/// which keeps it increasing).
fn bump_to_bump(knots: &KnotVector, c0: f64, ci: f64) -> CurveReparam {
    let b: Vec<f64> = knots
        .greville()
        .into_iter()
        .map(|g| {
            if g <= c0 {
                g / c0 * ci
            } else {
                ci + (g - c0) / (1.0 - c0) * (1.0 - ci)
            }
        })
        .collect();
    CurveReparam::try_new(knots.clone(), b).expect("increasing")
}

fn spread(centres: &[f64], reparams: &[CurveReparam]) -> f64 {
    let u: Vec<f64> = centres
        .iter()
        .zip(reparams)
        .map(|(t, r)| r.inverse(*t))
        .collect();
    u.iter().cloned().fold(f64::MIN, f64::max) - u.iter().cloned().fold(f64::MAX, f64::min)
}

/// The lowest description length of `runs`, if any.
fn lowest(runs: impl IntoIterator<Item = CurveOptimization>) -> Option<CurveOptimization> {
    runs.into_iter().min_by(|a, b| {
        a.last
            .description_length
            .total_cmp(&b.last.description_length)
    })
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("a count"))
        .collect();
    let members = args.first().copied().unwrap_or(15);
    let restarts = args.get(1).copied().unwrap_or(8);
    let from_member = args.get(2).copied().unwrap_or(0) as u64;
    println!(
        "| member | nS | touches an end | one run | default | --search global | best found | one run / best - 1 | default / best - 1 | global / best - 1 | elastic (SRV) | elastic (tangent) | bump to bump | centre spread: one run | default | global | best | bump to bump | one run s | default s | global s | search s | default runs | default kept | global kept |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let (mut worst, mut worst_default, mut worst_global): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let (mut within, mut within_default, mut within_global) = (0, 0, 0);
    for m in from_member..from_member + members as u64 {
        let family = splinessm_paper::LineBumpFamily::member(m).unwrap();
        let centres = family.bump_centres();
        let population = Population::Curves(
            family
                .curves
                .iter()
                .map(|c| CurveShape::new(None, c.clone(), None).unwrap())
                .collect(),
        );
        let search = |search: Search| {
            let begun = Instant::now();
            let options = OptimizeOptions {
                search,
                ..OptimizeOptions::default()
            };
            let done = optimize(&population, &options, &mut |_| {}).unwrap();
            let Outcome::Curves(run) = done.outcome else {
                unreachable!("curves")
            };
            (run, begun.elapsed().as_secs_f64())
        };
        let (run, local_seconds) = search(Search::Local);
        let (default, default_seconds) = search(OptimizeOptions::default().search);
        let (global, global_seconds) = search(Search::Global { restarts: 2 });
        let lambda_cut = run.lambda_cut;
        // The search: the default's own rule and knots, at its lambda_cut.
        let rule = splinessm_mdl::Integration::Midpoint(splinessm::default_rule_landmarks(
            family.curves[0].knots().breakpoints().len() - 1,
            64,
        ));
        let base = CurveOptions {
            integration: rule,
            stopping: Stopping {
                max_iterations: 5000,
                ..Stopping::default()
            },
            ..CurveOptions::default()
        };
        let knots = KnotVector::uniform(base.reparam_degree, base.reparam_coefficients).unwrap();
        let ns = family.curves.len();
        let begun = Instant::now();
        let mut failed = 0;
        // Each schedule with both memories of the minimizer: they descend into different
        // valleys from the same start.
        let limited = CurveOptions {
            memory: Memory::Limited { pairs: 10 },
            ..base.clone()
        };
        let mut search = |start: Vec<Option<CurveReparam>>| {
            let runs: Vec<CurveOptimization> = SCHEDULES
                .iter()
                .flat_map(|schedule| [(schedule, &base), (schedule, &limited)])
                .filter_map(|(schedule, options)| {
                    let out =
                        run_schedule(&family.curves, start.clone(), options, lambda_cut, schedule);
                    failed += usize::from(out.is_none());
                    out
                })
                .collect();
            lowest(runs)
        };
        // Structured starts: the elastic registrations (onto the central shape and onto the first
        // shape) and the bump-to-bump map.
        let mut elastic = |cost| {
            let central = register::elastic_start(&family.curves, &knots, cost).unwrap();
            let first = register::elastic_start_onto(&family.curves, &knots, cost, 0).unwrap();
            lowest(
                [central, first]
                    .into_iter()
                    .filter_map(|start| search(start.into_iter().map(Some).collect())),
            )
        };
        let srv = elastic(ElasticCost::SquareRootVelocity);
        let tangent = elastic(ElasticCost::Tangent);
        let b2b = search(
            (0..ns)
                .map(|i| Some(bump_to_bump(&knots, centres[0], centres[i])))
                .collect(),
        );
        // Seeded restarts: the identity and random warps.
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + m);
        let mut random = Vec::new();
        for r in 0..=restarts {
            let start = (0..ns)
                .map(|i| {
                    (r > 0 && i > 0)
                        .then(|| splinessm_mdl::search::random_reparam(&mut rng, &knots, 0.6))
                })
                .collect();
            random.extend(search(start));
        }
        let search_seconds = begun.elapsed().as_secs_f64();
        let dl = |o: &Option<CurveOptimization>| {
            o.as_ref().map_or(f64::NAN, |o| o.last.description_length)
        };
        let (srv_dl, tangent_dl, b2b_dl) = (dl(&srv), dl(&tangent), dl(&b2b));
        let b2b_spread = b2b
            .as_ref()
            .map_or(f64::NAN, |o| spread(&centres, &o.reparams));
        let best = lowest(
            random
                .into_iter()
                .chain(srv)
                .chain(tangent)
                .chain(b2b)
                .chain([run.clone(), default.clone(), global.clone()]),
        )
        .unwrap();
        let best_dl = best.last.description_length;
        let (local_dl, default_dl, global_dl) = (
            run.last.description_length,
            default.last.description_length,
            global.last.description_length,
        );
        let (ratio, default_ratio, global_ratio) = (
            local_dl / best_dl - 1.0,
            default_dl / best_dl - 1.0,
            global_dl / best_dl - 1.0,
        );
        worst = worst.max(ratio);
        worst_default = worst_default.max(default_ratio);
        worst_global = worst_global.max(global_ratio);
        within += usize::from(ratio <= 0.01);
        within_default += usize::from(default_ratio <= 0.01);
        within_global += usize::from(global_ratio <= 0.01);
        println!(
            "| {m} | {ns} | {} | {local_dl:.3} | {default_dl:.3} | {global_dl:.3} | {best_dl:.3} | {:.1} % | {:.1} % | {:.1} % | {srv_dl:.3} | {tangent_dl:.3} | {b2b_dl:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {b2b_spread:.3} | {local_seconds:.2} | {default_seconds:.2} | {global_seconds:.2} | {search_seconds:.0} | {} | {} | {} |",
            if family.touches_an_end() { "yes" } else { "no" },
            100.0 * ratio,
            100.0 * default_ratio,
            100.0 * global_ratio,
            spread(&centres, &run.reparams),
            spread(&centres, &default.reparams),
            spread(&centres, &global.reparams),
            spread(&centres, &best.reparams),
            default.runs,
            default.start.as_deref().unwrap_or(""),
            global.start.as_deref().unwrap_or(""),
        );
        if failed > 0 {
            println!(
                "(member {m}: {failed} runs of the search stopped at a stage that could not start)"
            );
        }
    }
    println!(
        "within 1 % of the best: one run {within}, default {within_default}, global {within_global} of {members}; worst: one run {:.1} %, default {:.1} %, global {:.1} %",
        100.0 * worst,
        100.0 * worst_default,
        100.0 * worst_global
    );
}
