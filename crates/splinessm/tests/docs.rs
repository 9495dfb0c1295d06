//! The documentation agrees with the command line: every default that docs/cli.md states is
//! the one `--help` shows, and every option with a default is in docs/cli.md; and the
//! README's quick start runs as written.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use common::splinessm;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A default as docs/cli.md states it.
#[derive(Debug, PartialEq)]
enum Stated {
    /// A value in `code`: the option's clap default.
    Value(String),
    /// Words: the option has no fixed default.
    Words(String),
}

/// The tables of docs/cli.md: command (`sample`, `study reparam`) -> option -> default.
fn documented() -> BTreeMap<String, BTreeMap<String, Stated>> {
    let text = std::fs::read_to_string(repo().join("docs/cli.md")).unwrap();
    let mut out: BTreeMap<String, BTreeMap<String, Stated>> = BTreeMap::new();
    let mut command: Option<String> = None;
    for line in text.lines() {
        if let Some(c) = line.strip_prefix("## splinessm ") {
            command = Some(c.trim().to_owned());
            out.entry(c.trim().to_owned()).or_default();
            continue;
        }
        let Some(command) = &command else { continue };
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        // | `--flag` | default |
        let [_, option, default, _] = cells.as_slice() else {
            continue;
        };
        let Some(option) = option.strip_prefix('`').and_then(|o| o.strip_suffix('`')) else {
            continue;
        };
        let stated = match default.strip_prefix('`').and_then(|d| d.strip_suffix('`')) {
            Some(value) => Stated::Value(value.to_owned()),
            None => Stated::Words(default.to_string()),
        };
        let previous = out
            .get_mut(command)
            .unwrap()
            .insert(option.to_owned(), stated);
        assert!(previous.is_none(), "{command} {option} is documented twice");
    }
    out
}

/// The options of `splinessm ARGS --help` and their clap defaults (`None` without one).
fn help(args: &[&str]) -> BTreeMap<String, Option<String>> {
    let mut cmd = splinessm(Path::new("."));
    let out = cmd.args(args).arg("--help").output().unwrap();
    assert!(out.status.success(), "{args:?}");
    let text = String::from_utf8(out.stdout).unwrap();
    // Each option is its line `  -o, --output <DIR>` and the lines after it, up to the
    // next option.
    let mut options: Vec<(String, String)> = Vec::new();
    for line in text.lines() {
        let trimmed = line.trim_start();
        // Options are indented by 2 or 6 spaces, their descriptions by more.
        let indent = line.len() - trimmed.len();
        let starts_option = (2..=6).contains(&indent) && trimmed.starts_with('-');
        if starts_option {
            let long = trimmed
                .split([' ', ','])
                .find(|w| w.starts_with("--"))
                .unwrap_or_default()
                .trim_end_matches(|c: char| !c.is_alphanumeric())
                .to_owned();
            options.push((long, line.to_owned()));
        } else if let Some((_, body)) = options.last_mut() {
            if line.is_empty() || !line.starts_with(' ') {
                continue;
            }
            body.push(' ');
            body.push_str(trimmed);
        }
    }
    options
        .into_iter()
        .filter(|(long, _)| !long.is_empty())
        .map(|(long, body)| {
            let default = body
                .split("[default: ")
                .nth(1)
                .map(|rest| rest.split(']').next().unwrap_or_default().to_owned());
            (long, default)
        })
        .collect()
}

#[test]
fn every_documented_default_is_the_command_lines_and_every_default_is_documented() {
    let docs = documented();
    // Every command that has an option with a default is documented.
    for command in [
        "sample",
        "fit",
        "covariance",
        "model",
        "align",
        "evaluate",
        "example",
        "optimize",
        "demo",
        "study reparam",
        "study surface",
    ] {
        assert!(
            docs.contains_key(command),
            "docs/cli.md has no section for {command}"
        );
    }
    for (command, options) in &docs {
        let args: Vec<&str> = command.split(' ').collect();
        let clap = help(&args);
        for (option, stated) in options {
            let Some(default) = clap.get(option) else {
                panic!("docs/cli.md: splinessm {command} has no option {option}");
            };
            match stated {
                Stated::Value(value) => assert_eq!(
                    default.as_ref(),
                    Some(value),
                    "docs/cli.md says splinessm {command} {option} defaults to {value}"
                ),
                Stated::Words(words) => assert_eq!(
                    default, &None,
                    "docs/cli.md says splinessm {command} {option} defaults to {words:?}, \
                     but --help shows a fixed default"
                ),
            }
        }
        for (option, default) in &clap {
            if let Some(default) = default {
                assert!(
                    options.contains_key(option),
                    "splinessm {command} {option} defaults to {default}: docs/cli.md does not say so"
                );
            }
        }
    }
}

/// The lines of the README's quick start: the first code block after the marker.
fn quick_start() -> Vec<String> {
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let marker =
        "<!-- quick start: the commands below are run by crates/splinessm/tests/docs.rs -->";
    let after = readme
        .split(marker)
        .nth(1)
        .expect("the README has the quick-start marker");
    let block = after
        .split("```")
        .nth(1)
        .expect("a code block follows the marker");
    block
        .lines()
        .skip(1)
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(str::to_owned)
        .collect()
}

#[test]
fn the_readmes_quick_start_runs_as_written() {
    let lines = quick_start();
    assert!(lines.len() >= 4, "{lines:?}");
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The commands name the shipped data as data/...: the same files here.
    std::os::unix::fs::symlink(repo().join("data"), d.join("data")).unwrap();
    for line in &lines {
        let words: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(words[0], "splinessm", "{line}");
        let out = splinessm(d).args(&words[1..]).output().unwrap();
        assert!(
            out.status.success(),
            "{line}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // What the quick start says it makes.
    for file in [
        "my-landmarks.csv",
        "shapes.json",
        "aligned.json",
        "model.json",
        "model.svg",
        "modes.vtp",
        "quality.svg",
    ] {
        assert!(d.join(file).is_file(), "{file}");
    }
    let model = splinessm::ShapeModel::load(d.join("model.json")).unwrap();
    assert_eq!(model.provenance.n_shapes, 40);
    assert!(model.explained_variance[0] > 0.2);
}
