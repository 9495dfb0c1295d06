//! Where a command writes its result: standard output, or a file written atomically.
//!
//! A file is never overwritten unless `--force` is given, and is written to a temporary file
//! in the same directory that is renamed onto the destination only once it is complete, so a
//! failure leaves no partial output (and, without `--force`, the rename refuses to replace a
//! file that appeared meanwhile).

use std::fs::{self, Permissions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

/// The `-o/--output` and `--force` options, for every command that writes a result.
#[derive(clap::Args, Debug)]
pub struct OutputArgs {
    /// Write the result to this file instead of standard output (`-` is standard output).
    #[arg(short = 'o', long = "output", value_name = "OUT.json")]
    path: Option<PathBuf>,
    /// Replace the output file if it exists.
    #[arg(long)]
    force: bool,
}

impl OutputArgs {
    /// Output to `path`, replacing it only when `force` (for a command's second file).
    pub fn to(path: PathBuf, force: bool) -> Self {
        Self {
            path: Some(path),
            force,
        }
    }

    /// The file given (`-` and none are standard output).
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// Whether `--force` was given.
    pub fn force(&self) -> bool {
        self.force
    }

    /// The destination, checked before any work is done: an existing file is refused
    /// without `--force`, a directory always, and so is a file in a folder that does not
    /// exist.
    pub fn open(&self) -> Result<Output> {
        let Some(path) = self.path.as_ref().filter(|p| p.as_os_str() != "-") else {
            return Ok(Output::Stdout);
        };
        if path.is_dir() {
            bail!("output {} is a directory", path.display());
        }
        let folder = match path.parent() {
            Some(dir) if !dir.as_os_str().is_empty() => dir,
            _ => Path::new("."),
        };
        if !folder.is_dir() {
            bail!(
                "output {}: the folder {} does not exist",
                path.display(),
                folder.display()
            );
        }
        if path.exists() && !self.force {
            bail!(
                "output {} exists: refusing to overwrite it (use --force to replace it)",
                path.display()
            );
        }
        Ok(Output::File {
            path: path.clone(),
            force: self.force,
        })
    }
}

/// A checked destination (see [`OutputArgs::open`]).
#[derive(Debug)]
pub enum Output {
    /// Standard output.
    Stdout,
    /// A file, replaced only when `force`.
    File {
        /// The destination.
        path: PathBuf,
        /// Whether an existing file may be replaced.
        force: bool,
    },
}

impl Output {
    /// Writes the result that `write` produces; to a file, atomically.
    pub fn write_with(&self, write: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
        match self {
            Output::Stdout => {
                let mut out = BufWriter::new(io::stdout().lock());
                write(&mut out)?;
                out.flush().context("cannot write to standard output")
            }
            Output::File { path, force } => write_file(path, *force, write)
                .with_context(|| format!("cannot write {}", path.display())),
        }
    }
}

/// Writes to a temporary file beside `path`, then renames it onto `path`.
fn write_file(
    path: &Path,
    force: bool,
    write: impl FnOnce(&mut dyn Write) -> Result<()>,
) -> Result<()> {
    let dir = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    builder.prefix(".splinessm-").suffix(".tmp");
    #[cfg(unix)]
    {
        // As an ordinary new file (the umask applies), not tempfile's owner-only 0600.
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(Permissions::from_mode(0o666));
    }
    let mut temp = builder
        .tempfile_in(dir)
        .with_context(|| format!("cannot create a temporary file in {}", dir.display()))?;
    {
        let mut out = BufWriter::new(temp.as_file_mut());
        write(&mut out)?;
        out.flush()?;
    }
    temp.as_file().sync_all()?;
    let persisted = if force {
        temp.persist(path)
    } else {
        temp.persist_noclobber(path)
    };
    // On failure the temporary file is removed when the returned handle drops.
    persisted.map(drop).map_err(|e| {
        if e.error.kind() == io::ErrorKind::AlreadyExists {
            anyhow::anyhow!(
                "it appeared while this command ran: refusing to overwrite it (use --force)"
            )
        } else {
            anyhow::Error::new(e.error)
        }
    })
}

/// Prefix of the staging folders of [`StagedDir`] (hidden).
const STAGING_PREFIX: &str = ".splinessm-staging-";

/// Whether `name` is that of a staging folder of [`StagedDir`].
fn is_staging(name: &std::ffi::OsStr) -> bool {
    name.to_string_lossy().starts_with(STAGING_PREFIX)
}

/// Refuses two outputs of one command that name the same file (each would replace the
/// other). `outputs` are `(option, path)`; standard output (`-`) is not a file.
pub fn distinct_outputs(outputs: &[(&str, Option<&Path>)]) -> Result<()> {
    let files: Vec<(&str, PathBuf)> = outputs
        .iter()
        .filter_map(|&(option, path)| {
            let path = path.filter(|p| p.as_os_str() != "-")?;
            // The folder resolved (`..`, links), then the name: one key per file.
            let folder = match path.parent() {
                Some(dir) if !dir.as_os_str().is_empty() => dir,
                _ => Path::new("."),
            };
            let key = match (folder.canonicalize(), path.file_name()) {
                (Ok(dir), Some(name)) => dir.join(name),
                _ => std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf()),
            };
            Some((option, key))
        })
        .collect();
    for (k, (a, pa)) in files.iter().enumerate() {
        if let Some((b, _)) = files[..k].iter().find(|(_, pb)| pb == pa) {
            bail!(
                "{b} and {a} name the same file {}: give each its own",
                pa.display()
            );
        }
    }
    Ok(())
}

/// Refuses `dir` as an output folder, before any work, when it is a file, or when it holds
/// anything and `force` is not given. A staging folder left by a run that was killed does
/// not count. `other` is the option that names another folder (`-o`, `--dir`).
pub fn check_dir(dir: &Path, force: bool, other: &str) -> Result<()> {
    if dir.is_file() {
        bail!("{} is a file, not a folder", dir.display());
    }
    if force || !dir.is_dir() {
        return Ok(());
    }
    let mut entries =
        fs::read_dir(dir).with_context(|| format!("cannot read {}", dir.display()))?;
    let used = entries.any(|e| e.map_or(true, |e| !is_staging(&e.file_name())));
    if used {
        bail!(
            "{} exists and is not empty: refusing to write into it (use --force, or {other} another folder)",
            dir.display()
        );
    }
    Ok(())
}

/// An output folder while a run writes into it: every file goes to a hidden staging folder
/// inside it and is moved into place only once all are written ([`StagedDir::commit`]), so
/// a failure leaves the folder as it was (and removes it again if this run created it).
/// Only an I/O error between two of the final renames (a full disk does not cause one: the
/// files are already written) could leave part of the new files.
pub struct StagedDir {
    dir: PathBuf,
    created: bool,
    temp: Option<tempfile::TempDir>,
}

impl StagedDir {
    /// Creates `dir` if needed, and the staging folder in it.
    pub fn new(dir: &Path) -> Result<Self> {
        let created = !dir.exists();
        fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        // Staging folders of runs that were killed: only this program makes them.
        for entry in fs::read_dir(dir)?.flatten() {
            if is_staging(&entry.file_name()) && entry.path().is_dir() {
                let _ = fs::remove_dir_all(entry.path());
            }
        }
        let mut staged = Self {
            dir: dir.to_path_buf(),
            created,
            temp: None,
        };
        staged.temp = Some(
            tempfile::Builder::new()
                .prefix(STAGING_PREFIX)
                .tempdir_in(dir)
                .with_context(|| format!("cannot create a staging folder in {}", dir.display()))?,
        );
        Ok(staged)
    }

    /// Where the files are written until [`StagedDir::commit`].
    pub fn path(&self) -> &Path {
        self.temp.as_ref().expect("open until committed").path()
    }

    /// Moves every staged file into the output folder (replacing an earlier run's).
    /// A folder in the way of one of them is refused before anything is moved.
    pub fn commit(mut self) -> Result<()> {
        let temp = self.temp.take().expect("committed once");
        let staged: Vec<PathBuf> = fs::read_dir(temp.path())?
            .map(|e| e.map(|e| e.path()))
            .collect::<io::Result<_>>()?;
        let target = |from: &Path| self.dir.join(from.file_name().unwrap_or_default());
        if let Some(to) = staged.iter().map(|p| target(p)).find(|to| to.is_dir()) {
            bail!(
                "{} is a folder: cannot replace it with a file (nothing was written)",
                to.display()
            );
        }
        for from in &staged {
            let to = target(from);
            fs::rename(from, &to)
                .with_context(|| format!("cannot move {} into place", to.display()))?;
        }
        self.created = false;
        Ok(())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        // The staged files go first, then the folder if this run made it (and it is empty).
        drop(self.temp.take());
        if self.created {
            let _ = fs::remove_dir(&self.dir);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn staged_with(dir: &Path, names: &[&str]) -> StagedDir {
        let staged = StagedDir::new(dir).unwrap();
        for name in names {
            fs::write(staged.path().join(name), format!("new {name}")).unwrap();
        }
        staged
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut n: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        n.sort();
        n
    }

    #[test]
    fn a_run_that_fails_leaves_the_folder_as_it_was() {
        let root = tempfile::tempdir().unwrap();
        let fresh = root.path().join("fresh");
        drop(staged_with(&fresh, &["a.json", "b.svg"]));
        assert!(!fresh.exists(), "the folder this run created is removed");
        let old = root.path().join("old");
        fs::create_dir(&old).unwrap();
        fs::write(old.join("a.json"), "earlier").unwrap();
        drop(staged_with(&old, &["a.json", "b.svg"]));
        assert_eq!(names(&old), ["a.json"]);
        assert_eq!(fs::read_to_string(old.join("a.json")).unwrap(), "earlier");
    }

    #[test]
    fn commit_moves_every_file_or_none() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("out");
        staged_with(&dir, &["a.json", "b.svg"]).commit().unwrap();
        assert_eq!(names(&dir), ["a.json", "b.svg"]);
        assert_eq!(fs::read_to_string(dir.join("b.svg")).unwrap(), "new b.svg");
        // A folder in the way of one file: nothing is replaced.
        fs::write(dir.join("a.json"), "kept").unwrap();
        fs::remove_file(dir.join("b.svg")).unwrap();
        fs::create_dir(dir.join("b.svg")).unwrap();
        let err = staged_with(&dir, &["a.json", "b.svg"])
            .commit()
            .unwrap_err();
        assert!(err.to_string().contains("is a folder"), "{err}");
        assert_eq!(fs::read_to_string(dir.join("a.json")).unwrap(), "kept");
        assert_eq!(names(&dir), ["a.json", "b.svg"]);
    }

    #[test]
    fn staging_folders_of_killed_runs_do_not_count_and_are_cleared() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("out");
        fs::create_dir_all(dir.join(".splinessm-staging-left")).unwrap();
        check_dir(&dir, false, "-o").unwrap();
        staged_with(&dir, &["a.json"]).commit().unwrap();
        assert_eq!(names(&dir), ["a.json"]);
        fs::write(dir.join(".splinessm-mine"), "").unwrap();
        assert!(
            check_dir(&dir, false, "-o").is_err(),
            "a user's own file counts"
        );
    }

    #[test]
    fn outputs_must_be_distinct_files_in_existing_folders() {
        let file = |p: &'static str| Some(Path::new(p));
        assert!(distinct_outputs(&[("-o", file("m.json")), ("--plot", file("p.svg"))]).is_ok());
        assert!(distinct_outputs(&[("-o", file("-")), ("--plot", file("-"))]).is_ok());
        assert!(distinct_outputs(&[("-o", None), ("--plot", file("p.svg"))]).is_ok());
        let err = distinct_outputs(&[("-o", file("m.json")), ("--plot", file("src/../m.json"))]);
        assert!(err.is_err(), "src/../m.json is m.json");
        let err = distinct_outputs(&[("--variations", file("v.json")), ("--plot", file("v.json"))])
            .unwrap_err();
        assert!(err
            .to_string()
            .starts_with("--variations and --plot name the same file"));
        let missing = OutputArgs::to(PathBuf::from("no-such-folder-here/m.json"), false);
        assert!(missing
            .open()
            .unwrap_err()
            .to_string()
            .contains("does not exist"));
    }
}
