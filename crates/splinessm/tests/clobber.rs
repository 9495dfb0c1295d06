//! What the commands do to the files around them: an output folder is locked for the run,
//! nothing is replaced without `--force` (not even a file that appears during the run),
//! special files are written to and never replaced, two outputs of one command never name
//! one file, a command's outputs are written all or none, temporary files of killed runs
//! are cleared, outputs are checked before the work, and a closed pipe ends quietly.

mod common;

use std::fs;
use std::io::Read;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

use common::{curves, refused, splinessm};

/// Quarter circles as points, as `pts.json`.
fn points(dir: &Path) {
    splinessm(dir)
        .args(["example", "quarter-circles", "-o", "pts.json"])
        .assert()
        .success();
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut n: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    n.sort();
    n
}

const OPTIMIZE: [&str; 8] = [
    "optimize",
    "pop.json",
    "--max-iterations",
    "3",
    "--landmarks",
    "8",
    "--quiet",
    "-o",
];

/// The id of a process that has ended.
fn dead_pid() -> u32 {
    let mut child = Command::new("true")
        .spawn()
        .or_else(|_| Command::new("sh").arg("-c").arg("exit 0").spawn())
        .unwrap();
    let pid = child.id();
    child.wait().unwrap();
    pid
}

#[test]
fn a_folder_locked_by_a_running_process_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    curves(dir.path());
    let out = dir.path().join("out");
    fs::create_dir(&out).unwrap();
    // This test's own process is running.
    let pid = std::process::id().to_string();
    fs::write(out.join(".splinessm.lock"), format!("{pid}\n")).unwrap();
    let expected = format!("out is in use by another splinessm run (process {pid})");
    refused(dir.path(), &[&OPTIMIZE[..], &["out"]].concat(), &expected);
    refused(
        dir.path(),
        &["study", "reparam", "--max-points", "10", "-o", "out"],
        &expected,
    );
    refused(dir.path(), &["demo", "--dir", "out"], &expected);
    refused(dir.path(), &["demo", "--dir", "out", "--force"], &expected);
    // The other run's lock is left alone, and nothing else was written.
    assert_eq!(names(&out), [".splinessm.lock"]);
    assert_eq!(
        fs::read_to_string(out.join(".splinessm.lock")).unwrap(),
        format!("{pid}\n")
    );
}

#[test]
fn what_a_killed_run_left_is_taken_over_and_cleared() {
    let dir = tempfile::tempdir().unwrap();
    curves(dir.path());
    let out = dir.path().join("out");
    fs::create_dir_all(out.join(".splinessm-staging-left")).unwrap();
    fs::write(out.join(".splinessm-staging-left/report.json"), "old").unwrap();
    let dead = dead_pid();
    fs::write(out.join(".splinessm.lock"), format!("{dead}\n")).unwrap();
    fs::write(out.join(format!(".splinessm-{dead}-abc123.tmp")), "part").unwrap();
    splinessm(dir.path())
        .args(OPTIMIZE)
        .arg("out")
        .assert()
        .success();
    let files = names(&out);
    assert!(files.iter().all(|f| !f.starts_with('.')), "{files:?}");
    assert!(files.iter().any(|f| f == "report.json"), "{files:?}");
}

#[test]
fn two_runs_into_one_folder_and_a_file_dropped_in_during_a_run() {
    // A run long enough to be caught while it works: many landmarks and iterations.
    let dir = tempfile::tempdir().unwrap();
    splinessm(dir.path())
        .args(["example", "line-bump", "--count", "24", "-o", "pop.json"])
        .assert()
        .success();
    let out = dir.path().join("out");
    let mut first = Command::new(env!("CARGO_BIN_EXE_splinessm"))
        .current_dir(dir.path())
        .args(["optimize", "pop.json", "--landmarks", "200", "--quiet"])
        .args(["--max-iterations", "400", "-o", "out"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !out.join(".splinessm.lock").exists() && start.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(5));
    }
    let still_running = first.try_wait().unwrap().is_none();
    if !still_running {
        eprintln!("skipped: the first run ended before it could be caught");
        return;
    }
    // The second run is refused at once, without touching the first one's staging.
    let second = splinessm(dir.path())
        .args(OPTIMIZE)
        .arg("out")
        .output()
        .unwrap();
    let second_err = String::from_utf8_lossy(&second.stderr);
    let caught = first.try_wait().unwrap().is_none();
    // The user's own file, created only if the first run has not written its report.
    let dropped = fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(out.join("report.json"))
        .map(|mut f| std::io::Write::write_all(&mut f, b"mine").unwrap())
        .is_ok();
    let status = first.wait().unwrap();
    let mut first_err = String::new();
    first
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut first_err)
        .unwrap();
    if caught {
        assert_eq!(second.status.code(), Some(1), "{second_err}");
        assert!(
            second_err.contains("in use by another splinessm run"),
            "{second_err}"
        );
    }
    if dropped {
        assert_eq!(status.code(), Some(1), "{first_err}");
        assert!(
            first_err.contains("report.json appeared in the folder during this run"),
            "{first_err}"
        );
        assert_eq!(fs::read_to_string(out.join("report.json")).unwrap(), "mine");
        assert_eq!(names(&out), ["report.json"], "nothing else was moved in");
    } else {
        assert!(status.success(), "{first_err}");
    }
}

/// Whether `path` is a FIFO.
#[cfg(unix)]
fn is_fifo(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_fifo())
}

#[cfg(unix)]
#[test]
fn special_files_are_written_to_and_never_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("skipped: no mkfifo");
        return;
    }
    for force in [false, true] {
        let path = fifo.clone();
        let reader = std::thread::spawn(move || {
            let mut text = String::new();
            fs::File::open(path)
                .unwrap()
                .read_to_string(&mut text)
                .unwrap();
            text
        });
        let mut cmd = splinessm(dir.path());
        cmd.args(["example", "quarter-circles", "-o", "pipe"]);
        if force {
            cmd.arg("--force");
        }
        cmd.timeout(Duration::from_secs(60)).assert().success();
        let text = reader.join().unwrap();
        assert!(
            text.starts_with('{') && text.contains("\"shapes\""),
            "{text}"
        );
        assert!(is_fifo(&fifo), "the FIFO is still a FIFO (force {force})");
    }
    assert_eq!(names(dir.path()), ["pipe"], "no temporary file is left");
    let null = Path::new("/dev/null");
    if fs::metadata(null).is_ok_and(|m| m.file_type().is_char_device()) {
        curves(dir.path());
        for force in [&[][..], &["--force"]] {
            splinessm(dir.path())
                .args(["example", "line-bump", "-o", "/dev/null"])
                .args(force)
                .assert()
                .success()
                .stdout("");
            splinessm(dir.path())
                .args(["model", "pop.json", "-o", "m.json", "--plot", "/dev/null"])
                .arg("--force")
                .assert()
                .success();
            assert!(fs::metadata(null).unwrap().file_type().is_char_device());
        }
    }
}

#[test]
fn two_outputs_naming_one_file_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    curves(dir.path());
    points(dir.path());
    let d = dir.path();
    refused(
        d,
        &["covariance", "pop.json", "--npy", "c.npy", "-o", "c.npy"],
        "-o and --npy name the same file",
    );
    refused(
        d,
        &["fit", "pts.json", "--report", "r.json", "-o", "./r.json"],
        "-o and --report name the same file",
    );
    fs::create_dir(d.join("sub")).unwrap();
    refused(
        d,
        &[
            "evaluate",
            "pts.json",
            "-o",
            "q.txt",
            "--plot",
            "sub/../q.txt",
        ],
        "-o and --plot name the same file",
    );
    refused(
        d,
        &[
            "model",
            "pop.json",
            "-o",
            "m.json",
            "--variations",
            "m.json",
        ],
        "-o and --variations name the same file",
    );
    #[cfg(unix)]
    {
        // A link to an existing file, and a second name (hard link) of one.
        fs::write(d.join("m.json"), "mine").unwrap();
        std::os::unix::fs::symlink("m.json", d.join("link.json")).unwrap();
        fs::hard_link(d.join("m.json"), d.join("hard.json")).unwrap();
        for other in ["link.json", "hard.json"] {
            refused(
                d,
                &[
                    "model", "pop.json", "-o", "m.json", "--plot", other, "--force",
                ],
                "-o and --plot name the same file",
            );
        }
        assert_eq!(fs::read_to_string(d.join("m.json")).unwrap(), "mine");
    }
    let mut left = names(d);
    left.retain(|n| {
        ![
            "pop.json",
            "pts.json",
            "sub",
            "m.json",
            "link.json",
            "hard.json",
        ]
        .contains(&n.as_str())
    });
    assert!(left.is_empty(), "{left:?}");
}

#[cfg(unix)]
#[test]
fn a_command_whose_last_output_fails_leaves_none() {
    use std::os::unix::fs::FileTypeExt;
    // Every write to /dev/full fails: no space left.
    let full = Path::new("/dev/full");
    if !fs::metadata(full).is_ok_and(|m| m.file_type().is_char_device()) {
        eprintln!("skipped: no /dev/full");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    curves(dir.path());
    points(dir.path());
    let d = dir.path();
    let runs: [&[&str]; 5] = [
        &[
            "model",
            "pop.json",
            "-o",
            "m.json",
            "--variations",
            "v.json",
            "--plot",
            "/dev/full",
        ],
        &[
            "model",
            "pop.json",
            "-o",
            "/dev/full",
            "--variations",
            "v.json",
            "--plot",
            "m.svg",
        ],
        &["evaluate", "pts.json", "-o", "/dev/full", "--plot", "q.svg"],
        &[
            "covariance",
            "pop.json",
            "--npy",
            "c.npy",
            "-o",
            "/dev/full",
        ],
        &[
            "fit",
            "pts.json",
            "--report",
            "r.json",
            "-o",
            "/dev/full",
            "--control-points",
            "4",
        ],
    ];
    for args in runs {
        let out = splinessm(d).args(args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains("/dev/full"), "{args:?}: {stderr}");
        assert_eq!(names(d), ["pop.json", "pts.json"], "{args:?}");
    }
}

#[test]
fn temporary_files_of_killed_runs_are_removed_and_a_live_runs_kept() {
    let dir = tempfile::tempdir().unwrap();
    curves(dir.path());
    let out = dir.path().join("out");
    fs::create_dir(&out).unwrap();
    let dead = format!(".splinessm-{}-a1b2c3.tmp", dead_pid());
    let live = format!(".splinessm-{}-d4e5f6.tmp", std::process::id());
    let (old, new) = (".splinessm-plot-Xy12Zq.tmp", ".splinessm-Zz98Yy.tmp");
    for name in [dead.as_str(), live.as_str(), old, new, ".splinessm-mine"] {
        fs::write(out.join(name), "part").unwrap();
    }
    // One without a process id in its name, written two hours ago.
    fs::File::options()
        .write(true)
        .open(out.join(old))
        .unwrap()
        .set_modified(SystemTime::now() - Duration::from_secs(7200))
        .unwrap();
    splinessm(dir.path())
        .args(["model", "pop.json", "-o", "out/m.json"])
        .assert()
        .success();
    let mut expected = vec![
        live,
        new.to_string(),
        ".splinessm-mine".into(),
        "m.json".into(),
    ];
    expected.sort();
    assert_eq!(names(&out), expected);
}

#[test]
fn outputs_are_checked_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    curves(dir.path());
    let d = dir.path();
    let folder_to_stdout = "-o -: this command writes a folder of files, not standard output";
    refused(d, &[&OPTIMIZE[..], &["-"]].concat(), folder_to_stdout);
    refused(
        d,
        &["study", "reparam", "--max-points", "10", "-o", "-"],
        folder_to_stdout,
    );
    refused(
        d,
        &["demo", "--dir", "-"],
        "--dir -: this command writes a folder of files",
    );
    fs::write(d.join("afile"), "mine").unwrap();
    refused(
        d,
        &[&OPTIMIZE[..], &["afile/sub"]].concat(),
        "afile is a file, not a folder",
    );
    refused(
        d,
        &["model", "pop.json", "-o", "afile/m.json"],
        "afile is a file, not a folder",
    );
    refused(
        d,
        &["covariance", "pop.json", "--npy", "afile/x/c.npy"],
        "afile is a file, not a folder",
    );
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("nowhere/m.json", d.join("dangling")).unwrap();
        std::os::unix::fs::symlink("nowhere/m.json", d.join("dangling.json")).unwrap();
        refused(
            d,
            &["model", "pop.json", "-o", "dangling.json"],
            "dangling.json is a symbolic link to nowhere/m.json, which does not exist",
        );
        refused(
            d,
            &[&OPTIMIZE[..], &["dangling"]].concat(),
            "dangling is a symbolic link to nowhere/m.json, which does not exist",
        );
        use std::os::unix::fs::PermissionsExt;
        let ro = d.join("ro");
        fs::create_dir(&ro).unwrap();
        fs::set_permissions(&ro, fs::Permissions::from_mode(0o555)).unwrap();
        // Permissions do not stop the superuser.
        if fs::write(ro.join("probe"), "").is_err() {
            refused(
                d,
                &["model", "pop.json", "-o", "ro/m.json"],
                "cannot write into ro",
            );
            refused(
                d,
                &[&OPTIMIZE[..], &["ro/out"]].concat(),
                "cannot write into ro",
            );
        } else {
            eprintln!("skipped the read-only folder: running as the superuser");
            fs::remove_file(ro.join("probe")).unwrap();
        }
        fs::set_permissions(&ro, fs::Permissions::from_mode(0o755)).unwrap();
        assert!(names(&ro).is_empty());
    }
    let mut left = names(d);
    left.retain(|n| {
        !["pop.json", "afile", "dangling", "dangling.json", "ro"].contains(&n.as_str())
    });
    assert!(left.is_empty(), "{left:?}");
}

/// Runs `args` in `dir` with standard output a pipe that is closed after `keep` bytes;
/// checks that the command ends with exit code 0 and says nothing.
fn into_a_closed_pipe(dir: &Path, args: &[&str], keep: usize) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_splinessm"))
        .current_dir(dir)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut head = vec![0u8; keep];
    stdout.read_exact(&mut head).unwrap();
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error")).collect();
    assert!(errors.is_empty(), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
}

#[test]
fn a_closed_pipe_ends_every_command_quietly() {
    let dir = tempfile::tempdir().unwrap();
    curves(dir.path());
    points(dir.path());
    let d = dir.path();
    into_a_closed_pipe(d, &["example", "quarter-circles", "--count", "100000"], 1);
    into_a_closed_pipe(d, &["sample", "pop.json", "-n", "100000"], 1);
    into_a_closed_pipe(d, &["sample", "pop.json", "-n", "100000", "-o", "-"], 1);
    // Small outputs: the pipe is closed before they are written.
    let small: [&[&str]; 5] = [
        &["covariance", "pop.json"],
        &["covariance", "pop.json", "--json"],
        &["model", "pop.json"],
        &["evaluate", "pts.json"],
        &["fit", "pts.json", "--control-points", "4"],
    ];
    for args in small {
        into_a_closed_pipe(d, args, 0);
    }
    into_a_closed_pipe(d, &[&OPTIMIZE[..], &["out"]].concat(), 0);
    assert!(
        d.join("out/report.json").exists(),
        "the results are written"
    );
    into_a_closed_pipe(
        d,
        &["study", "reparam", "--max-points", "10", "-o", "st"],
        0,
    );
    into_a_closed_pipe(d, &["demo", "--dir", "dm"], 0);
    assert!(
        d.join("dm/summary.txt").exists(),
        "the demo's files are written"
    );
    assert!(d.join("dm/optimize/report.json").exists());
}
