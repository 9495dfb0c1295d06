//! Where a command writes its results: standard output, files written atomically, or a
//! folder of files.
//!
//! * A file is never overwritten unless `--force` is given, and only a regular file is ever
//!   replaced: a character device or a FIFO (`-o /dev/null`, a named pipe) is written to as
//!   it is, and anything else is refused.
//! * Every file is first written to a temporary file beside it (`.splinessm-PID-XXXX.tmp`)
//!   and renamed onto its name once complete. A command with several outputs stages all of
//!   them and moves them into place only when every one is written ([`Staged`]), so a
//!   failure leaves none. Without `--force` the rename refuses to replace a file that
//!   appeared meanwhile.
//! * A folder of results ([`StagedDir`]) is locked for the run (`.splinessm.lock`, holding
//!   the process id), written into a hidden staging folder inside it and moved into place
//!   at the end, again without replacing anything that appeared meanwhile unless `--force`.
//! * Temporary files and staging folders of runs that were killed are removed by later
//!   runs that write into the same folder.

use std::ffi::OsStr;
use std::fs::{self, File, OpenOptions, Permissions};
use std::io::{self, BufWriter, Write};
use std::path::{Component, Path, PathBuf};
use std::time::{Duration, SystemTime};

use anyhow::{anyhow, bail, Context, Result};
use splinessm::{Direction, Format};

/// The format that output `path` names by its extension, which must be one of
/// `supported`; `default` for standard output (`-`, or no file).
pub fn format_of(
    path: Option<&Path>,
    supported: &'static [Format],
    default: Format,
) -> Result<Format> {
    match path.filter(|p| p.as_os_str() != "-") {
        None => Ok(default),
        // A folder has no format: that, not its extension, is what is wrong.
        Some(p) if p.is_dir() => bail!("output {} is a directory", p.display()),
        // A device or FIFO has no format of its own: it takes the default.
        Some(p)
            if fs::metadata(p).is_ok_and(|m| is_device(&m))
                && Format::of_extension(p).is_none() =>
        {
            Ok(default)
        }
        Some(p) => Ok(Format::among(p, supported, Direction::Write)?),
    }
}

/// The `-o/--output` and `--force` options, for every command that writes a result.
#[derive(clap::Args, Debug)]
pub struct OutputArgs {
    /// Write the result to this file instead of standard output (`-` is standard output);
    /// the format is chosen by the extension.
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
    /// exist or cannot be written, a dangling symbolic link (without `--force`), and any
    /// special file but a character device or a FIFO (which are written to directly).
    pub fn open(&self) -> Result<Output> {
        let Some(path) = self.path.as_ref().filter(|p| p.as_os_str() != "-") else {
            return Ok(Output::Stdout);
        };
        let device = check_file(path, self.force)?;
        Ok(Output::File {
            path: path.clone(),
            force: self.force,
            device,
        })
    }
}

/// Checks the output file `path` (see [`OutputArgs::open`]); whether it is a character
/// device or a FIFO, written to in place.
fn check_file(path: &Path, force: bool) -> Result<bool> {
    match fs::metadata(path) {
        Ok(meta) if meta.is_dir() => bail!("output {} is a directory", path.display()),
        Ok(meta) if meta.is_file() => {
            if !force {
                bail!(
                    "output {} exists: refusing to overwrite it (use --force to replace it)",
                    path.display()
                );
            }
            check_folder(path, folder_of(path))?;
            Ok(false)
        }
        Ok(meta) => {
            if is_device(&meta) {
                Ok(true)
            } else {
                bail!(
                    "output {} is {}: only regular files are replaced, and character devices \
                     and FIFOs written to",
                    path.display(),
                    special_kind(&meta)
                )
            }
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            if let Ok(link) = fs::read_link(path) {
                if !force {
                    bail!(
                        "output {} is a symbolic link to {}, which does not exist: refusing \
                         to write through it (use --force to replace the link)",
                        path.display(),
                        link.display()
                    );
                }
            }
            check_folder(path, folder_of(path))?;
            Ok(false)
        }
        Err(e) => {
            // Most often a file where a folder should be, which the folder's check names.
            check_folder(path, folder_of(path))?;
            bail!("output {}: {}", path.display(), e.kind())
        }
    }
}

/// The folder a file `path` lies in (`.` for a bare name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    }
}

/// Checks that `folder`, where `path` goes, exists, is a folder and can be written.
fn check_folder(path: &Path, folder: &Path) -> Result<()> {
    if !folder.is_dir() {
        if let Some(file) = file_on_the_way(folder) {
            bail!(
                "output {}: {} is a file, not a folder",
                path.display(),
                file.display()
            );
        }
        bail!(
            "output {}: the folder {} does not exist",
            path.display(),
            folder.display()
        );
    }
    probe(folder).with_context(|| format!("output {}", path.display()))
}

/// The first ancestor of `dir` (or `dir` itself) that exists but is not a folder.
fn file_on_the_way(dir: &Path) -> Option<PathBuf> {
    let mut ancestors: Vec<&Path> = dir
        .ancestors()
        .filter(|a| !a.as_os_str().is_empty())
        .collect();
    ancestors.reverse();
    ancestors
        .into_iter()
        .find(|a| a.exists() && !a.is_dir())
        .map(Path::to_path_buf)
}

/// Whether a file can be created in `folder`: creates a temporary file there and removes it.
fn probe(folder: &Path) -> Result<()> {
    temp_builder()
        .tempfile_in(folder)
        .map(drop)
        .map_err(|e| anyhow!("cannot write into {}: {}", folder.display(), e.kind()))
}

/// Whether `meta` is a character device or a FIFO (written to in place).
fn is_device(meta: &fs::Metadata) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        t.is_char_device() || t.is_fifo()
    }
    #[cfg(not(unix))]
    {
        let _ = meta;
        false
    }
}

/// What kind of special file `meta` is, for messages.
fn special_kind(meta: &fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    let _ = meta;
    "not a regular file"
}

/// Prefix of every temporary file this program writes (then its process id and `-`).
const TEMP_PREFIX: &str = ".splinessm-";

/// A builder of temporary files named `.splinessm-PID-XXXX.tmp`, so that a later run can
/// tell those of a process that was killed.
fn temp_builder() -> tempfile::Builder<'static, 'static> {
    static PREFIX: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    let prefix = PREFIX.get_or_init(|| format!("{TEMP_PREFIX}{}-", std::process::id()));
    let mut builder = tempfile::Builder::new();
    builder.prefix(prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        // As an ordinary new file (the umask applies), not tempfile's owner-only 0600.
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(Permissions::from_mode(0o666));
    }
    builder
}

/// How long a temporary file whose writer cannot be told is kept.
const STALE_AFTER: Duration = Duration::from_secs(3600);

/// Whether process `pid` is running; `None` where that cannot be told.
fn alive(pid: u32) -> Option<bool> {
    if pid == std::process::id() {
        return Some(true);
    }
    if cfg!(target_os = "linux") {
        Some(Path::new("/proc").join(pid.to_string()).exists())
    } else if cfg!(unix) {
        // `ps -p` succeeds for a process of any user (`kill -0` fails for another's).
        std::process::Command::new("ps")
            .args(["-p", &pid.to_string()])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()
            .ok()
            .map(|s| s.success())
    } else {
        None
    }
}

/// The process id in the name of one of this program's temporary files or staging folders
/// (`PREFIX` + digits + `-`), if it has one.
fn pid_in(rest: &str) -> Option<u32> {
    let (digits, _) = rest.split_once('-')?;
    digits.parse().ok()
}

/// Whether the entry `name` (with its metadata) is a temporary file or staging folder left
/// by a run that is no longer running: its process is dead, or (where that cannot be told,
/// or for names without a process id) it is older than an hour.
fn is_stale(name: &OsStr, meta: &fs::Metadata) -> bool {
    let name = name.to_string_lossy();
    let rest = if let Some(rest) = name.strip_prefix(STAGING_PREFIX) {
        if !meta.is_dir() {
            return false;
        }
        rest
    } else if let Some(rest) = name.strip_prefix(TEMP_PREFIX) {
        if !meta.is_file() || !rest.ends_with(".tmp") {
            return false;
        }
        rest
    } else {
        return false;
    };
    let old = meta
        .modified()
        .ok()
        .and_then(|m| SystemTime::now().duration_since(m).ok())
        .is_some_and(|age| age > STALE_AFTER);
    match pid_in(rest).and_then(alive) {
        Some(running) => !running,
        None => old,
    }
}

/// Removes the stale temporary files of `folder` (see [`is_stale`]); staging folders too
/// when `staging` (only while holding the folder's lock).
fn clean_stale(folder: &Path, staging: bool) {
    let Ok(entries) = fs::read_dir(folder) else {
        return;
    };
    for entry in entries.flatten() {
        let Ok(meta) = entry.metadata() else { continue };
        let name = entry.file_name();
        if meta.is_dir() {
            if staging && is_staging(&name) {
                let _ = fs::remove_dir_all(entry.path());
            }
        } else if is_stale(&name, &meta) {
            let _ = fs::remove_file(entry.path());
        }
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
        /// A character device or FIFO, written to in place.
        device: bool,
    },
}

impl Output {
    /// Writes the result that `write` produces: to standard output as it comes, to a file
    /// atomically.
    pub fn write_with(&self, write: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
        match self {
            Output::Stdout => {
                let mut out = BufWriter::new(io::stdout().lock());
                write(&mut out)?;
                out.flush().context("cannot write to standard output")
            }
            Output::File { .. } => {
                let mut staged = Staged::new();
                staged.write(self, write)?;
                staged.commit()
            }
        }
    }

    /// The file, unless standard output.
    pub fn path(&self) -> Option<&Path> {
        match self {
            Output::Stdout => None,
            Output::File { path, .. } => Some(path),
        }
    }
}

/// One staged output of [`Staged`].
struct Item {
    /// The destination.
    target: PathBuf,
    force: bool,
    device: bool,
    /// The complete content, to be moved (or, for a device, copied) onto `target`.
    temp: tempfile::TempPath,
}

/// The outputs of one command, written to temporary files and moved into place together
/// by [`Staged::commit`]: when anything fails before, none is left. What goes to standard
/// output is held until then too.
#[derive(Default)]
pub struct Staged {
    items: Vec<Item>,
    stdout: Vec<u8>,
    cleaned: Vec<PathBuf>,
}

impl Staged {
    /// Nothing staged yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// A temporary file for `out` (a file), for a writer that takes a path: beside the
    /// destination (in the system's temporary folder for a device). Standard output is
    /// refused.
    pub fn file(&mut self, out: &Output) -> Result<PathBuf> {
        let Output::File {
            path,
            force,
            device,
        } = out
        else {
            bail!("this output needs a file name, not standard output");
        };
        let temp = if *device {
            temp_builder().tempfile()
        } else {
            let folder = folder_of(path);
            if !self.cleaned.iter().any(|c| c == folder) {
                clean_stale(folder, false);
                self.cleaned.push(folder.to_path_buf());
            }
            temp_builder().tempfile_in(folder)
        }
        .with_context(|| format!("cannot write {}: no temporary file", path.display()))?;
        let temp = temp.into_temp_path();
        let at = temp.to_path_buf();
        self.items.push(Item {
            target: path.clone(),
            force: *force,
            device: *device,
            temp,
        });
        Ok(at)
    }

    /// Writes the result that `write` produces for `out`.
    pub fn write(
        &mut self,
        out: &Output,
        write: impl FnOnce(&mut dyn Write) -> Result<()>,
    ) -> Result<()> {
        if let Output::Stdout = out {
            return write(&mut self.stdout);
        }
        let at = self.file(out)?;
        let name = out.path().unwrap_or(&at).display().to_string();
        let written = (|| -> Result<()> {
            let file = OpenOptions::new().write(true).open(&at)?;
            let mut w = BufWriter::new(&file);
            write(&mut w)?;
            w.flush()?;
            drop(w);
            file.sync_all()?;
            Ok(())
        })();
        written.with_context(|| format!("cannot write {name}"))
    }

    /// Writes the staged content into the devices and FIFOs among the outputs, moves every
    /// other staged file onto its destination, then writes what goes to standard output.
    /// Everything is checked first; without `--force` a file that appeared since
    /// the command started is not replaced, and then none is written.
    pub fn commit(self) -> Result<()> {
        for item in self.items.iter().filter(|i| !i.device) {
            check_replaceable(&item.target, item.force, "while this command ran")?;
        }
        let (devices, files): (Vec<Item>, Vec<Item>) =
            self.items.into_iter().partition(|i| i.device);
        // Devices and FIFOs first: writing to them is what fails most (a full device, a
        // reader gone), and then no file has been moved yet.
        for item in devices {
            copy_into(&item.temp, &item.target)
                .with_context(|| format!("cannot write {}", item.target.display()))?;
        }
        let mut created: Vec<PathBuf> = Vec::new();
        for item in files {
            let existed = fs::symlink_metadata(&item.target).is_ok();
            let moved = if item.force {
                item.temp.persist(&item.target)
            } else {
                item.temp.persist_noclobber(&item.target)
            };
            if let Err(e) = moved {
                // Undo what this commit created (nothing was there before).
                for path in &created {
                    let _ = fs::remove_file(path);
                }
                if e.error.kind() == io::ErrorKind::AlreadyExists {
                    bail!(
                        "output {} appeared while this command ran: refusing to overwrite it \
                         (nothing was written; use --force to replace it)",
                        item.target.display()
                    );
                }
                return Err(anyhow::Error::new(e.error))
                    .with_context(|| format!("cannot move {} into place", item.target.display()));
            }
            if !existed {
                created.push(item.target);
            }
        }
        if !self.stdout.is_empty() {
            let mut out = io::stdout().lock();
            out.write_all(&self.stdout)
                .and_then(|()| out.flush())
                .context("cannot write to standard output")?;
        }
        Ok(())
    }
}

/// Refuses to replace `target`: without `force` when anything is there, with it when that
/// is a folder or a special file. `when` says since when it is there, for the message.
fn check_replaceable(target: &Path, force: bool, when: &str) -> Result<()> {
    let Ok(meta) = fs::symlink_metadata(target) else {
        return Ok(());
    };
    if !force {
        bail!(
            "output {} appeared {when}: refusing to overwrite it (nothing was written; use \
             --force to replace it)",
            target.display()
        );
    }
    if meta.is_dir() {
        bail!(
            "{} is a folder: cannot replace it with a file (nothing was written)",
            target.display()
        );
    }
    if !meta.is_file() && !meta.file_type().is_symlink() {
        bail!(
            "{} is {}: only regular files are replaced (nothing was written)",
            target.display(),
            special_kind(&meta)
        );
    }
    Ok(())
}

/// Writes the content of `from` into the device or FIFO `to`, in place.
fn copy_into(from: &Path, to: &Path) -> io::Result<()> {
    let mut source = File::open(from)?;
    let mut sink = OpenOptions::new().write(true).open(to)?;
    io::copy(&mut source, &mut sink)?;
    sink.flush()
}

/// Prefix of the staging folders of [`StagedDir`] (hidden).
const STAGING_PREFIX: &str = ".splinessm-staging-";

/// The lock file of an output folder while a run writes into it.
const LOCK_NAME: &str = ".splinessm.lock";

/// Whether `name` is that of a staging folder of [`StagedDir`].
fn is_staging(name: &OsStr) -> bool {
    name.to_string_lossy().starts_with(STAGING_PREFIX)
}

/// Whether `name` is one of this program's own entries in an output folder (the lock,
/// staging folders, temporary files), which do not make the folder "used".
fn is_own(name: &OsStr) -> bool {
    let n = name.to_string_lossy();
    n.starts_with(LOCK_NAME)
        || is_staging(name)
        || (n.starts_with(TEMP_PREFIX) && n.ends_with(".tmp"))
}

/// The key of an output path by which two outputs are compared: the file's canonical path
/// where it exists, else its canonical folder and its name, else the path made absolute
/// and normalized (`.` and `..` resolved by name).
fn identity(path: &Path) -> PathBuf {
    if let Ok(full) = path.canonicalize() {
        return full;
    }
    if let (Ok(dir), Some(name)) = (folder_of(path).canonicalize(), path.file_name()) {
        return dir.join(name);
    }
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut out = PathBuf::new();
    for part in absolute.components() {
        match part {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

/// Whether two existing paths are one file (hard links too).
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(a), Ok(b)) = (fs::metadata(a), fs::metadata(b)) {
            return a.dev() == b.dev() && a.ino() == b.ino();
        }
    }
    let _ = (a, b);
    false
}

/// Refuses two outputs of one command that name the same file (each would replace the
/// other). `outputs` are `(option, path)`; standard output (`-`) is not a file.
pub fn distinct_outputs(outputs: &[(&str, Option<&Path>)]) -> Result<()> {
    let files: Vec<(&str, &Path, PathBuf)> = outputs
        .iter()
        .filter_map(|&(option, path)| {
            let path = path.filter(|p| p.as_os_str() != "-")?;
            Some((option, path, identity(path)))
        })
        .collect();
    for (k, (a, path_a, key_a)) in files.iter().enumerate() {
        if let Some((b, _, _)) = files[..k]
            .iter()
            .find(|(_, path_b, key_b)| key_b == key_a || same_file(path_a, path_b))
        {
            bail!(
                "{b} and {a} name the same file {}: give each its own",
                key_a.display()
            );
        }
    }
    Ok(())
}

/// Refuses `dir` as an output folder, before any work: standard output (`-`), a file or
/// anything else that is not a folder (a dangling symbolic link), a folder that cannot be
/// created or written, and one that holds anything when `force` is not given (this
/// program's lock, staging folders and temporary files do not count). `option` is the
/// option that names the folder (`-o`, `--dir`).
pub fn check_dir(dir: &Path, force: bool, option: &str) -> Result<()> {
    if dir.as_os_str() == "-" {
        bail!(
            "{option} -: this command writes a folder of files, not standard output; name a folder"
        );
    }
    if let Ok(meta) = fs::symlink_metadata(dir) {
        if meta.file_type().is_symlink() && !dir.exists() {
            let link = fs::read_link(dir).unwrap_or_default();
            bail!(
                "{} is a symbolic link to {}, which does not exist: name a folder",
                dir.display(),
                link.display()
            );
        }
    }
    if dir.exists() && !dir.is_dir() {
        bail!("{} is a file, not a folder", dir.display());
    }
    if let Some(file) = file_on_the_way(dir) {
        bail!(
            "{}: {} is a file, not a folder",
            dir.display(),
            file.display()
        );
    }
    // The folder, or the nearest one above it that exists, where it will be created.
    let existing = dir
        .ancestors()
        .map(|a| {
            if a.as_os_str().is_empty() {
                Path::new(".")
            } else {
                a
            }
        })
        .find(|a| a.is_dir())
        .unwrap_or(Path::new("."));
    probe(existing)?;
    if force || !dir.is_dir() {
        return Ok(());
    }
    let mut entries =
        fs::read_dir(dir).with_context(|| format!("cannot read {}", dir.display()))?;
    let used = entries.any(|e| e.map_or(true, |e| !is_own(&e.file_name())));
    if used {
        bail!(
            "{} exists and is not empty: refusing to write into it (use --force, or {option} another folder)",
            dir.display()
        );
    }
    Ok(())
}

/// The lock of an output folder: `.splinessm.lock`, created only if absent and holding the
/// process id; removed on drop.
#[derive(Debug)]
pub struct DirLock {
    path: PathBuf,
}

impl DirLock {
    /// Locks `dir` (which exists). A lock whose process is no longer running is taken over;
    /// one of a running process, or one that cannot be told, is refused with its name.
    pub fn acquire(dir: &Path) -> Result<Self> {
        let path = dir.join(LOCK_NAME);
        for _ in 0..2 {
            match OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(mut file) => {
                    let lock = Self { path };
                    writeln!(file, "{}", std::process::id())
                        .with_context(|| format!("cannot write {}", lock.path.display()))?;
                    return Ok(lock);
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                    let holder = fs::read_to_string(&path)
                        .ok()
                        .and_then(|s| s.trim().parse::<u32>().ok());
                    match holder.map(|pid| (pid, alive(pid))) {
                        Some((pid, Some(false))) => take_over(dir, &path, pid)?,
                        Some((pid, _)) => bail!(
                            "{} is in use by another splinessm run (process {pid}): wait for \
                             it to finish, or write elsewhere (if no such run is going on, \
                             remove {})",
                            dir.display(),
                            path.display()
                        ),
                        None => bail!(
                            "{} is in use by another splinessm run (the lock {} names no \
                             process): wait for it to finish, or write elsewhere (if no run \
                             is going on, remove the lock)",
                            dir.display(),
                            path.display()
                        ),
                    }
                }
                Err(e) => {
                    return Err(e)
                        .with_context(|| format!("cannot create the lock {}", path.display()))
                }
            }
        }
        bail!(
            "cannot lock {}: {} keeps reappearing",
            dir.display(),
            path.display()
        )
    }
}

/// Removes the lock `path` of `dir` left by process `dead`, which was killed. Two runs that
/// find it at once must not both remove it (the second would remove the first one's new
/// lock): the removal happens only while holding `.splinessm.lock.takeover` (created only
/// if absent, so by one run at a time), and only if the lock still names `dead`.
fn take_over(dir: &Path, path: &Path, dead: u32) -> Result<()> {
    let guard = dir.join(format!("{LOCK_NAME}.takeover"));
    let busy = || {
        anyhow!(
            "{} is in use by another splinessm run (one is taking over the lock of process              {dead}, which ended): try again (if no run is going on, remove {})",
            dir.display(),
            guard.display()
        )
    };
    match OpenOptions::new().write(true).create_new(true).open(&guard) {
        Ok(_) => {}
        Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
            // A guard left by a run killed in these few instructions is old.
            let old = fs::metadata(&guard)
                .and_then(|m| m.modified())
                .ok()
                .and_then(|m| SystemTime::now().duration_since(m).ok())
                .is_some_and(|age| age > Duration::from_secs(60));
            if !old {
                return Err(busy());
            }
            let _ = fs::remove_file(&guard);
            OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&guard)
                .map_err(|_| busy())?;
        }
        Err(e) => {
            return Err(e).with_context(|| format!("cannot create {}", guard.display()));
        }
    }
    let still = fs::read_to_string(path)
        .ok()
        .and_then(|s| s.trim().parse::<u32>().ok());
    if still == Some(dead) {
        let _ = fs::remove_file(path);
    }
    let _ = fs::remove_file(&guard);
    Ok(())
}

impl Drop for DirLock {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
    }
}

/// An output folder while a run writes into it: locked ([`DirLock`]) from the start, so
/// that a second run into it is refused before it does any work; every file goes to a
/// hidden staging folder inside it and is moved into place only once all are written
/// ([`StagedDir::commit`]), so a failure leaves the folder as it was (and removes it again
/// if this run created it). Only an I/O error between two of the final renames (a full
/// disk does not cause one: the files are already written) could leave part of the new
/// files.
pub struct StagedDir {
    dir: PathBuf,
    force: bool,
    created: bool,
    temp: Option<tempfile::TempDir>,
    lock: Option<DirLock>,
}

impl StagedDir {
    /// Creates `dir` if needed, locks it, clears what killed runs left in it and creates
    /// the staging folder. On commit an existing file is replaced only when `force`.
    pub fn new(dir: &Path, force: bool) -> Result<Self> {
        let created = !dir.exists();
        fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let mut staged = Self {
            dir: dir.to_path_buf(),
            force,
            created,
            temp: None,
            lock: None,
        };
        staged.lock = Some(DirLock::acquire(dir)?);
        // Holding the lock, every staging folder here is a killed run's.
        clean_stale(dir, true);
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

    /// Moves every staged file into the output folder. Without `force` nothing is
    /// replaced: a file that appeared in the folder during the run is named and nothing is
    /// moved. With it, earlier files are replaced, but a folder or special file in the way
    /// of one of them is refused before anything is moved. Returns the folder's lock, held
    /// until dropped.
    pub fn commit(mut self) -> Result<DirLock> {
        let temp = self.temp.take().expect("committed once");
        let mut staged: Vec<PathBuf> = fs::read_dir(temp.path())?
            .map(|e| e.map(|e| e.path()))
            .collect::<io::Result<_>>()?;
        staged.sort();
        let target = |from: &Path| self.dir.join(from.file_name().unwrap_or_default());
        for from in &staged {
            check_replaceable(&target(from), self.force, "in the folder during this run")?;
        }
        let mut created: Vec<PathBuf> = Vec::new();
        for from in &staged {
            let to = target(from);
            let moved = if self.force {
                fs::rename(from, &to)
            } else {
                tempfile::TempPath::try_from_path(from)
                    .and_then(|temp| temp.persist_noclobber(&to).map_err(|e| e.error))
            };
            if let Err(e) = moved {
                for path in &created {
                    let _ = fs::remove_file(path);
                }
                if e.kind() == io::ErrorKind::AlreadyExists {
                    bail!(
                        "output {} appeared in the folder during this run: refusing to \
                         overwrite it (nothing was written; use --force to replace it)",
                        to.display()
                    );
                }
                return Err(e).with_context(|| format!("cannot move {} into place", to.display()));
            }
            if !self.force {
                created.push(to);
            }
        }
        self.created = false;
        Ok(self.lock.take().expect("locked until committed"))
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        // The staged files go first, then the lock, then the folder if this run made it
        // (and it is empty).
        drop(self.temp.take());
        drop(self.lock.take());
        if self.created {
            let _ = fs::remove_dir(&self.dir);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn staged_with(dir: &Path, names: &[&str]) -> StagedDir {
        let staged = StagedDir::new(dir, true).unwrap();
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
    fn without_force_a_file_that_appeared_during_the_run_is_kept_and_nothing_moved() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("out");
        let staged = StagedDir::new(&dir, false).unwrap();
        for name in ["a.json", "b.svg", "c.csv"] {
            fs::write(staged.path().join(name), "new").unwrap();
        }
        assert!(
            StagedDir::new(&dir, false).is_err(),
            "a second run is refused while the folder is locked"
        );
        fs::write(dir.join("b.svg"), "mine").unwrap();
        let err = staged.commit().unwrap_err().to_string();
        assert!(
            err.contains("b.svg appeared in the folder during this run"),
            "{err}"
        );
        assert_eq!(names(&dir), ["b.svg"]);
        assert_eq!(fs::read_to_string(dir.join("b.svg")).unwrap(), "mine");
        // With force it is replaced, and the lock is gone once the run is over.
        drop(staged_with(&dir, &["a.json", "b.svg"]).commit().unwrap());
        assert_eq!(names(&dir), ["a.json", "b.svg"]);
        assert_eq!(fs::read_to_string(dir.join("b.svg")).unwrap(), "new b.svg");
    }

    #[test]
    fn staged_outputs_are_moved_together_or_not_at_all() {
        let root = tempfile::tempdir().unwrap();
        let out = |name: &str| {
            OutputArgs::to(root.path().join(name), false)
                .open()
                .unwrap()
        };
        let (a, b) = (out("a.json"), out("b.json"));
        let mut staged = Staged::new();
        staged.write(&a, |w| Ok(w.write_all(b"a")?)).unwrap();
        staged.write(&b, |w| Ok(w.write_all(b"b")?)).unwrap();
        fs::write(root.path().join("b.json"), "mine").unwrap();
        let err = staged.commit().unwrap_err().to_string();
        assert!(
            err.contains("b.json appeared while this command ran"),
            "{err}"
        );
        assert_eq!(names(root.path()), ["b.json"]);
        let mut staged = Staged::new();
        staged.write(&a, |w| Ok(w.write_all(b"a")?)).unwrap();
        let failed = staged.write(&out("c.json"), |_| anyhow::bail!("no"));
        assert!(failed.is_err());
        drop(staged);
        assert_eq!(names(root.path()), ["b.json"], "a failure leaves no file");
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
        let err = distinct_outputs(&[
            ("-o", file("no/such/../m.json")),
            ("--plot", file("no/./m.json")),
        ]);
        assert!(
            err.is_err(),
            "named alike once normalized, in folders that do not exist"
        );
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
