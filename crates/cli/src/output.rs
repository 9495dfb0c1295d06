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

    /// Whether `--force` was given.
    pub fn force(&self) -> bool {
        self.force
    }

    /// The destination, checked before any work is done: an existing file is refused
    /// without `--force`, and a directory always.
    pub fn open(&self) -> Result<Output> {
        let Some(path) = self.path.as_ref().filter(|p| p.as_os_str() != "-") else {
            return Ok(Output::Stdout);
        };
        if path.is_dir() {
            bail!("output {} is a directory", path.display());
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
const STAGING_PREFIX: &str = ".splinessm-";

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
    let used = entries.any(|e| {
        e.map_or(true, |e| {
            !e.file_name().to_string_lossy().starts_with(STAGING_PREFIX)
        })
    });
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
    pub fn commit(mut self) -> Result<()> {
        let temp = self.temp.take().expect("committed once");
        for entry in fs::read_dir(temp.path())? {
            let entry = entry?;
            let to = self.dir.join(entry.file_name());
            fs::rename(entry.path(), &to)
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
