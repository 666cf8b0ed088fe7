//! Every output of the CLI, in one place. Standard output goes through [`outln!`]/[`out!`]:
//! a closed pipe ends the command quietly (exit 0, as `| head` expects), any other write error
//! (a full disk) is an error with exit 2, never a panic. Files are complete or absent: written
//! to a temporary file beside the target and renamed, through a symlink to its target, straight
//! into a device or FIFO, to standard output for `-`; the temporary files and directories alive
//! are removed on SIGINT, SIGTERM and SIGHUP (exit 130).

use crate::common::EXIT_INPUT;
use anyhow::{anyhow, bail, Context, Result};
use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// Print a line on standard output (see the module doc for what a failed write does).
macro_rules! outln {
    () => { $crate::output::out_fmt(format_args!(""), true) };
    ($($t:tt)*) => { $crate::output::out_fmt(format_args!($($t)*), true) };
}

/// Print on standard output without a newline.
#[allow(unused_macros)]
macro_rules! out {
    ($($t:tt)*) => { $crate::output::out_fmt(format_args!($($t)*), false) };
}

/// Exit status after SIGINT, SIGTERM or SIGHUP (the shell's 128 + SIGINT).
pub const EXIT_SIGNAL: i32 = 130;

/// True once a file output went to standard output (`--out -`): messages then go to stderr.
static STDOUT_TAKEN: AtomicBool = AtomicBool::new(false);
/// Temporary files and directories not yet renamed into place.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Remove the live temporary paths on SIGINT, SIGTERM and SIGHUP, then exit. `ctrlc` (with
/// its `termination` feature) runs the handler on an ordinary thread, so it may lock and
/// touch the file system, which a raw signal handler may not.
pub fn install_cleanup() {
    let _ = ctrlc::set_handler(|| {
        remove_live();
        std::process::exit(EXIT_SIGNAL);
    });
}

fn remove_live() {
    let live = match LIVE.lock() {
        Ok(l) => l.clone(),
        Err(p) => p.into_inner().clone(),
    };
    for p in live {
        if p.is_dir() {
            let _ = std::fs::remove_dir_all(&p);
        } else {
            let _ = std::fs::remove_file(&p);
        }
    }
}

/// A temporary path registered for removal on a signal while this guard lives.
struct Live(PathBuf);
impl Live {
    fn new(p: &Path) -> Live {
        if let Ok(mut l) = LIVE.lock() {
            l.push(p.to_path_buf());
        }
        Live(p.to_path_buf())
    }
}
impl Drop for Live {
    fn drop(&mut self) {
        if let Ok(mut l) = LIVE.lock() {
            l.retain(|p| p != &self.0);
        }
    }
}

/// What `outln!` calls.
pub fn out_fmt(args: std::fmt::Arguments, newline: bool) {
    if STDOUT_TAKEN.load(Ordering::Relaxed) {
        let mut e = io::stderr().lock();
        let _ = e.write_fmt(args);
        if newline {
            let _ = e.write_all(b"\n");
        }
        return;
    }
    let mut s = io::stdout().lock();
    let r = s
        .write_fmt(args)
        .and_then(|_| if newline { s.write_all(b"\n") } else { Ok(()) });
    if let Err(e) = r {
        stdout_failed(&e);
    }
}

/// Flush standard output at the end of a command (see [`out_fmt`]).
pub fn flush_stdout() {
    if let Err(e) = io::stdout().flush() {
        stdout_failed(&e);
    }
}

/// Standard output failed: a closed pipe ends quietly, anything else is an error (exit 2).
fn stdout_failed(e: &io::Error) -> ! {
    remove_live();
    if e.kind() == io::ErrorKind::BrokenPipe {
        std::process::exit(0);
    }
    let _ = writeln!(io::stderr(), "error: standard output: {e}");
    std::process::exit(EXIT_INPUT);
}

/// Where an `--out` path is written.
enum Target {
    /// `-`: standard output.
    Stdout,
    /// A device, FIFO or socket: opened and written as it is.
    Direct(PathBuf),
    /// A regular file (or none yet): temporary file beside it, then rename.
    Atomic(PathBuf),
}

/// Follow `path`'s symlinks to what they name (at most 40, as the kernel does).
fn target(path: &Path) -> Result<Target> {
    if path.as_os_str() == "-" {
        return Ok(Target::Stdout);
    }
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&p)
                    .with_context(|| format!("{}: cannot read the link", p.display()))?;
                p = match p.parent() {
                    Some(d) if link.is_relative() => d.join(link),
                    _ => link,
                };
            }
            Ok(m) if m.is_dir() => bail!("{}: is a directory, expected a file", path.display()),
            Ok(m) if m.is_file() => return Ok(Target::Atomic(p)),
            Ok(_) => return Ok(Target::Direct(p)),
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Target::Atomic(p)),
            Err(e) => return Err(anyhow!("{}: {e}", path.display())),
        }
    }
    bail!("{}: too many levels of symbolic links", path.display())
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// A temporary file beside `path`, registered for removal on a signal.
fn temp_beside(path: &Path) -> Result<(tempfile::NamedTempFile, Live)> {
    let tmp = tempfile::Builder::new()
        .prefix(".shadelsi-")
        .tempfile_in(parent_dir(path))
        // The io error only: tempfile's own message names its random temporary path.
        .map_err(|e| {
            let text = e.to_string();
            let cause = text.split(" at path ").next().unwrap_or(&text).to_string();
            anyhow!("{}: cannot create the output file: {cause}", path.display())
        })?;
    let live = Live::new(tmp.path());
    Ok((tmp, live))
}

/// Give the temporary file the usual mode (temporary files are 0600) and rename it to `path`.
fn persist(tmp: tempfile::NamedTempFile, path: &Path) -> Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = tmp
            .as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644));
    }
    tmp.persist(path)
        .map_err(|e| anyhow!("{}: cannot write: {}", path.display(), e.error))?;
    Ok(())
}

/// Standard output as an `--out` file: notes a closed pipe, whatever the writer makes of the
/// error it returns.
struct StdoutFile<'a> {
    inner: io::StdoutLock<'a>,
    broken: Option<io::Error>,
}
impl StdoutFile<'_> {
    fn check<T>(&mut self, r: io::Result<T>) -> io::Result<T> {
        if let Err(e) = &r {
            if e.kind() == io::ErrorKind::BrokenPipe {
                self.broken = Some(io::Error::from(io::ErrorKind::BrokenPipe));
            }
        }
        r
    }
}
impl Write for StdoutFile<'_> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let r = self.inner.write(buf);
        self.check(r)
    }
    fn flush(&mut self) -> io::Result<()> {
        let r = self.inner.flush();
        self.check(r)
    }
}

/// Write an output file: complete or absent (see the module doc); `-` is standard output.
pub fn write_atomic(path: &Path, write: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
    let write_all = |w: &mut dyn Write| -> Result<()> {
        let mut b = io::BufWriter::new(w);
        write(&mut b)?;
        b.flush()?;
        Ok(())
    };
    match target(path)? {
        Target::Stdout => {
            STDOUT_TAKEN.store(true, Ordering::Relaxed);
            let mut out = StdoutFile {
                inner: io::stdout().lock(),
                broken: None,
            };
            let r = write_all(&mut out);
            if let Some(e) = &out.broken {
                stdout_failed(e);
            }
            r.context("standard output: writing failed")
        }
        Target::Direct(p) => {
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .open(&p)
                .with_context(|| format!("{}: cannot open", path.display()))?;
            write_all(&mut f).with_context(|| format!("{}: writing failed", path.display()))
        }
        Target::Atomic(p) => {
            let (mut tmp, _live) = temp_beside(&p)?;
            write_all(tmp.as_file_mut())
                .with_context(|| format!("{}: writing failed", path.display()))?;
            persist(tmp, &p)
        }
    }
}

/// [`write_atomic`] through an owned `File` (FST seeks back to its header), which standard
/// output is not: `-` is refused.
pub fn write_atomic_file(
    path: &Path,
    what: &str,
    write: impl FnOnce(File) -> Result<File>,
) -> Result<()> {
    match target(path)? {
        Target::Stdout => bail!(
            "--out -: {what} is a binary format written with seeks and cannot go to standard output; give a file name"
        ),
        Target::Direct(p) => {
            let f = std::fs::OpenOptions::new()
                .write(true)
                .open(&p)
                .with_context(|| format!("{}: cannot open", path.display()))?;
            write(f).with_context(|| format!("{}: writing failed", path.display()))?;
            Ok(())
        }
        Target::Atomic(p) => {
            let (tmp, _live) = temp_beside(&p)?;
            let file = tmp
                .reopen()
                .with_context(|| format!("{}: cannot create the output file", path.display()))?;
            let file = write(file).with_context(|| format!("{}: writing failed", path.display()))?;
            drop(file);
            persist(tmp, &p)
        }
    }
}

/// Make the directory `out` by `fill`ing a temporary sibling, complete or not at all: a new
/// `out` is the renamed sibling; into an existing `out` each entry of the sibling is renamed
/// over its namesake (other files there are left alone). On an error nothing is changed.
pub fn write_dir_atomic<T>(out: &Path, fill: impl FnOnce(&Path) -> Result<T>) -> Result<T> {
    let parent = parent_dir(out);
    std::fs::create_dir_all(&parent).with_context(|| format!("{}", parent.display()))?;
    let tmp = tempfile::Builder::new()
        .prefix(".shadelsi-")
        .tempdir_in(&parent)
        .with_context(|| format!("{}: cannot create a temporary directory", parent.display()))?;
    let live = Live::new(tmp.path());
    let r = fill(tmp.path())?;
    let into = |e: io::Error| anyhow!("{}: cannot move the files into place: {e}", out.display());
    if !out.exists() {
        // Temporary directories are private (0700); an output directory gets the usual mode.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(tmp.path(), std::fs::Permissions::from_mode(0o755));
        }
        std::fs::rename(tmp.path(), out).map_err(into)?;
        drop(live);
        return Ok(r);
    }
    if !out.is_dir() {
        bail!("{}: exists and is not a directory", out.display());
    }
    for entry in std::fs::read_dir(tmp.path()).map_err(into)? {
        let entry = entry.map_err(into)?;
        let dst = out.join(entry.file_name());
        if dst.is_dir() && entry.path().is_dir() {
            std::fs::remove_dir_all(&dst).map_err(into)?;
        }
        std::fs::rename(entry.path(), &dst).map_err(into)?;
    }
    drop(live);
    Ok(r)
}
