//! `splinessm optimize`: the folder it writes, what the files hold, and its refusals.

mod common;

use common::splinessm;
use predicates::prelude::*;
use splinessm_io::{read_population, Population};

fn line_bump(dir: &std::path::Path) {
    splinessm(dir)
        .args(["example", "line-bump", "-o", "lb.json"])
        .assert()
        .success();
}

#[test]
fn optimize_writes_every_result_and_lowers_the_description_length() {
    let dir = tempfile::tempdir().unwrap();
    line_bump(dir.path());
    splinessm(dir.path())
        .args([
            "optimize",
            "lb.json",
            "--max-iterations",
            "60",
            "--landmarks",
            "19",
            "-o",
            "out",
        ])
        .assert()
        .success()
        .stdout(predicate::str::contains("description length"));
    let out = dir.path().join("out");
    for f in [
        "optimized.json",
        "history.csv",
        "landmarks.json",
        "report.json",
        "dl.svg",
        "reparams.svg",
        "landmarks.svg",
        "quality.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let quality = std::fs::read_to_string(out.join("quality.svg")).unwrap();
    for text in [
        "compactness",
        "generalization",
        "specificity",
        "initial correspondence",
        "optimized",
    ] {
        assert!(quality.contains(text), "quality.svg: {text} missing");
    }
    let Population::Curves(shapes) = read_population(out.join("optimized.json")).unwrap() else {
        panic!("curves")
    };
    assert_eq!(shapes.len(), 4);
    assert!(shapes.iter().all(|s| s.reparam.is_some()));
    let Population::Points(lm) = read_population(out.join("landmarks.json")).unwrap() else {
        panic!("points")
    };
    assert!(lm.iter().all(|s| s.points.len() == 19));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let (a, b) = (
        report["initial_description_length"].as_f64().unwrap(),
        report["final_description_length"].as_f64().unwrap(),
    );
    assert!(b < a, "{a} -> {b}");
    for key in ["compactness", "generalization", "specificity"] {
        assert!(
            report[key]["before"].is_array() && report[key]["after"].is_array(),
            "{key}"
        );
    }
    // The landmark figures show the correspondence: every shape overlaid, each landmark
    // in the colour of its index (19 of them per shape), with the colour bar; R_i(u) - u
    // of shapes 2-4 with a legend.
    for name in ["landmarks.svg", "landmarks-initial.svg"] {
        let svg = std::fs::read_to_string(out.join(name)).unwrap();
        assert!(
            svg.contains("19 landmarks") && svg.contains("all 4 shapes"),
            "{name}"
        );
        assert!(svg.contains("landmark index"), "{name}: colour bar");
        assert_eq!(svg.matches("<circle").count(), 4 * 19, "{name}");
    }
    let reparams = std::fs::read_to_string(out.join("reparams.svg")).unwrap();
    assert!(reparams.contains("R_2(u) - u") && reparams.contains("R_4(u) - u"));
    assert!(reparams.contains("shapes 2-4") && !reparams.contains("R_1(u)"));
    let ev = report["eigenvalues_after"].as_array().unwrap();
    assert!(ev.windows(2).all(|w| w[0].as_f64() >= w[1].as_f64()));
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let mut lines = history.lines();
    assert_eq!(
        lines.next(),
        Some("iteration,description_length,gradient_norm,seconds")
    );
    let values: Vec<f64> = lines
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert!(
        values.windows(2).all(|w| w[1] <= w[0]),
        "description length never increases"
    );
    assert!(std::fs::read_to_string(out.join("dl.svg"))
        .unwrap()
        .starts_with("<svg"));
}

#[test]
fn optimize_refuses_a_folder_with_results_and_points() {
    let dir = tempfile::tempdir().unwrap();
    line_bump(dir.path());
    std::fs::create_dir(dir.path().join("full")).unwrap();
    std::fs::write(dir.path().join("full/keep.txt"), "mine").unwrap();
    splinessm(dir.path())
        .args(["optimize", "lb.json", "-o", "full"])
        .assert()
        .failure()
        .stderr(predicate::str::contains("not empty"));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("full/keep.txt")).unwrap(),
        "mine"
    );
    splinessm(dir.path())
        .args(["example", "quarter-circles", "-o", "qc.json"])
        .assert()
        .success();
    splinessm(dir.path())
        .args(["optimize", "qc.json", "-o", "o2"])
        .assert()
        .failure()
        .stderr(predicate::str::contains("fit the points first"));
    assert!(!dir.path().join("o2").exists());
    // A staging folder left by a killed run does not make a folder "not empty".
    std::fs::create_dir_all(dir.path().join("o3/.splinessm-staging-left")).unwrap();
    splinessm(dir.path())
        .args(["optimize", "lb.json", "--max-iterations", "2", "-o", "o3"])
        .assert()
        .success();
    assert!(dir.path().join("o3/optimized.json").is_file());
    assert!(
        !dir.path().join("o3/.splinessm-staging-left").exists(),
        "and it is cleared"
    );
}

#[test]
fn optimize_surfaces_keeps_every_reparameterization_bijective() {
    let dir = tempfile::tempdir().unwrap();
    splinessm(dir.path())
        .args(["example", "plane-bump", "-o", "pb.json"])
        .assert()
        .success();
    splinessm(dir.path())
        .args([
            "optimize",
            "pb.json",
            "--reparam-coefficients",
            "5",
            "--landmarks",
            "15",
            "--max-iterations",
            "15",
            "-o",
            "out",
        ])
        .assert()
        .success();
    // Reading the result re-certifies every reparameterization (det J > 0, eq. 34).
    let Population::Surfaces(shapes) =
        read_population(dir.path().join("out/optimized.json")).unwrap()
    else {
        panic!("surfaces")
    };
    assert!(shapes.iter().all(|s| s.reparam.is_some()));
    assert!(dir.path().join("out/quality.svg").is_file());
    // The landmarks in 3-D: 15 x 15 per shape, coloured by index, titles that count.
    let svg = std::fs::read_to_string(dir.path().join("out/landmarks.svg")).unwrap();
    assert!(svg.contains("15 x 15 landmarks") && svg.contains("landmark index"));
    assert_eq!(svg.matches("<circle").count(), shapes.len() * 225);
    let reparams = std::fs::read_to_string(dir.path().join("out/reparams.svg")).unwrap();
    let last = shapes.len().min(5);
    assert!(reparams.contains(&format!("shapes 2-{last}")));
    // More landmarks than a surface grid takes is refused, not silently capped.
    splinessm(dir.path())
        .args(["optimize", "pb.json", "--landmarks", "65", "-o", "out2"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("surfaces take at most 64"));
    assert!(!dir.path().join("out2").exists());
}

#[test]
fn the_thread_count_does_not_change_the_result() {
    let dir = tempfile::tempdir().unwrap();
    line_bump(dir.path());
    // 4 shapes x 6000 landmarks: enough work for the objective's parallel loops.
    let run = |threads: &str, out: &str| {
        splinessm(dir.path())
            .args([
                "optimize",
                "lb.json",
                "--method",
                "midpoint",
                "--landmarks",
                "6000",
            ])
            .args(["--max-iterations", "3", "--threads", threads, "-o", out])
            .assert()
            .success();
        std::fs::read_to_string(dir.path().join(out).join("optimized.json")).unwrap()
    };
    assert_eq!(run("1", "one"), run("2", "two"));
    splinessm(dir.path())
        .args(["optimize", "lb.json", "--threads", "0", "-o", "zero"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("--threads must be at least 1"));
}

#[test]
fn the_global_search_keeps_the_lowest_run_and_names_it() {
    let dir = tempfile::tempdir().unwrap();
    line_bump(dir.path());
    let run = |search: &str, out: &str| {
        splinessm(dir.path())
            .args([
                "optimize",
                "lb.json",
                "--search",
                search,
                "--restarts",
                "1",
                "--max-iterations",
                "40",
                "-o",
                out,
            ])
            .assert()
            .success()
    };
    run("local", "local");
    run("global", "global").stdout(predicate::str::contains(
        "search: the lowest description length came from",
    ));
    run("elastic", "elastic").stdout(
        predicate::str::contains("search: the lowest description length came from")
            .and(predicate::str::is_match(r"\(of \d+ runs\)").unwrap()),
    );
    let report = |out: &str| -> serde_json::Value {
        serde_json::from_str(
            &std::fs::read_to_string(dir.path().join(out).join("report.json")).unwrap(),
        )
        .unwrap()
    };
    let (local, global, elastic) = (report("local"), report("global"), report("elastic"));
    // The identity at lambda_cut is one of the searches' runs, with the same options: their
    // results are at most the local one.
    let dl = |r: &serde_json::Value| r["final_description_length"].as_f64().unwrap();
    for (name, search) in [("global", &global), ("elastic", &elastic)] {
        assert!(
            dl(search) <= dl(&local),
            "{name}: {} > {}",
            dl(search),
            dl(&local)
        );
        assert_eq!(
            search["initial_description_length"],
            local["initial_description_length"]
        );
        assert!(search["strategy"]
            .as_str()
            .unwrap()
            .starts_with(&format!("{name} search")));
        assert!(search["search_winner"].is_string());
        assert!(search["search_runs"].as_u64().unwrap() >= 2, "{name}");
    }
    assert!(local["search_winner"].is_null());
    assert!(local["search_runs"].is_null());
}

#[test]
fn the_default_search_is_one_run_where_several_starts_do_not_apply() {
    let dir = tempfile::tempdir().unwrap();
    line_bump(dir.path());
    splinessm(dir.path())
        .args(["example", "plane-bump", "-o", "pb.json"])
        .assert()
        .success();
    let strategy = |args: &[&str], out: &str| -> serde_json::Value {
        let input = if out == "surfaces" {
            "pb.json"
        } else {
            "lb.json"
        };
        splinessm(dir.path())
            .args(["optimize", input, "--max-iterations", "2", "-o", out])
            .args(args)
            .assert()
            .success();
        serde_json::from_str(
            &std::fs::read_to_string(dir.path().join(out).join("report.json")).unwrap(),
        )
        .unwrap()
    };
    let default = strategy(&[], "default");
    assert!(default["strategy"]
        .as_str()
        .unwrap()
        .starts_with("elastic search"));
    assert!(default["search_winner"].is_string());
    // At least the first round's six runs (the paper's line-bump: the tangent
    // registration's central shape is the first).
    assert!(default["search_runs"].as_u64().unwrap() >= 6);
    for (args, out) in [
        (&["--align"][..], "aligned"),
        (&["--warm-start"][..], "warm"),
        (&["--landmarks", "8"][..], "surfaces"),
    ] {
        let report = strategy(args, out);
        assert!(
            report["strategy"]
                .as_str()
                .unwrap()
                .starts_with("one BFGS run"),
            "{args:?}: {}",
            report["strategy"]
        );
        assert!(report["search_winner"].is_null());
    }
}

#[test]
fn the_global_search_refuses_what_it_does_not_do() {
    let dir = tempfile::tempdir().unwrap();
    line_bump(dir.path());
    common::refused(
        dir.path(),
        &[
            "optimize", "lb.json", "--search", "global", "--align", "-o", "a",
        ],
        "the global search runs without interleaved alignment",
    );
    common::refused(
        dir.path(),
        &[
            "optimize",
            "lb.json",
            "--search",
            "global",
            "--warm-start",
            "-o",
            "b",
        ],
        "a warm start continues one run",
    );
    splinessm(dir.path())
        .args(["example", "plane-bump", "-o", "pb.json"])
        .assert()
        .success();
    common::refused(
        dir.path(),
        &["optimize", "pb.json", "--search", "global", "-o", "c"],
        "the global search is for open curves",
    );
}
