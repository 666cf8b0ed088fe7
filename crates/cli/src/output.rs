//! Every output of the CLI, in one place. Standard output goes through [`outln!`]/[`out!`]:
//! a closed pipe ends the command quietly (exit 0, as `| head` expects), any other write error
//! (a full disk) is an error with exit 2, never a panic. Files are complete or absent: written
//! to a temporary file beside the target and renamed, through a symlink to its target, straight
//! into a device or FIFO, to standard output for `-` (the file side is `shadelsi_outfile`,
//! shared with the report generator); the temporary files and directories alive are removed
//! on SIGINT, SIGTERM and SIGHUP (exit 130).

use crate::common::EXIT_INPUT;
use anyhow::{bail, Context, Result};
use std::fs::File;
use std::io::{self, Write};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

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
/// Remove the live temporary paths on SIGINT, SIGTERM and SIGHUP, then exit
/// ([`shadelsi_outfile::install_cleanup`]; the report's files register there too).
pub fn install_cleanup() {
    shadelsi_outfile::install_cleanup(EXIT_SIGNAL);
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

use shadelsi_outfile::{remove_live, target as outfile_target, Target, TempOut};

fn target(path: &Path) -> Result<Target> {
    Ok(outfile_target(path)?)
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
            let mut tmp = TempOut::beside(&p)?;
            write_all(tmp.file_mut())
                .with_context(|| format!("{}: writing failed", path.display()))?;
            Ok(tmp.persist(&p)?)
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
            let tmp = TempOut::beside(&p)?;
            let file = tmp
                .reopen()
                .with_context(|| format!("{}: cannot create the output file", path.display()))?;
            let file = write(file).with_context(|| format!("{}: writing failed", path.display()))?;
            drop(file);
            Ok(tmp.persist(&p)?)
        }
    }
}

/// Make the directory `out` by `fill`ing a temporary sibling, complete or not at all
/// ([`shadelsi_outfile::write_dir_atomic`]).
pub fn write_dir_atomic<T>(out: &Path, fill: impl FnOnce(&Path) -> Result<T>) -> Result<T> {
    shadelsi_outfile::write_dir_atomic(out, |p| fill(p).map_err(DirError))
        .map_err(|e: DirError| e.0)
}

/// An error of `write_dir_atomic`'s fill or of the crate, kept as anyhow's.
struct DirError(anyhow::Error);
impl From<shadelsi_outfile::OutError> for DirError {
    fn from(e: shadelsi_outfile::OutError) -> Self {
        DirError(e.into())
    }
}
