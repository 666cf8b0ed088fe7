//! Output files that are complete or absent, shared by the CLI and the report generator
//! (`shadelsi_analysis::report`): a file is written to a temporary file beside its target and
//! renamed into place; a symlink is written through to what it names; a device, FIFO or
//! socket is written directly; a directory is filled as a temporary sibling and renamed. The
//! temporary files and directories alive are registered, and [`install_cleanup`] removes them
//! on SIGINT, SIGTERM and SIGHUP, so that an interrupted run leaves nothing behind.
//!
//! This crate must not depend on any other shadelsi crate; it knows files, not formats.

use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Why an output could not be written: the message names the path asked for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutError(pub String);

impl std::fmt::Display for OutError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for OutError {}

fn err(msg: String) -> OutError {
    OutError(msg)
}

/// Temporary files and directories not yet renamed into place.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Remove the live temporary paths on SIGINT, SIGTERM and SIGHUP, then exit with `code`.
/// `ctrlc` (with its `termination` feature) runs the handler on an ordinary thread, so it may
/// lock and touch the file system, which a raw signal handler may not.
pub fn install_cleanup(code: i32) {
    let _ = ctrlc::set_handler(move || {
        remove_live();
        std::process::exit(code);
    });
}

/// Remove every live temporary path now (before an exit that skips destructors).
pub fn remove_live() {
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

/// Where an output path is written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    /// `-`: standard output (the caller's to handle).
    Stdout,
    /// A device, FIFO or socket: opened and written as it is.
    Direct(PathBuf),
    /// A regular file (or none yet): temporary file beside it, then rename.
    Atomic(PathBuf),
}

/// Where `path` is written: its symlinks followed to what they name (at most 40, as the
/// kernel does).
pub fn target(path: &Path) -> Result<Target, OutError> {
    if path.as_os_str() == "-" {
        return Ok(Target::Stdout);
    }
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&p)
                    .map_err(|e| err(format!("{}: cannot read the link: {e}", p.display())))?;
                p = match p.parent() {
                    Some(d) if link.is_relative() => d.join(link),
                    _ => link,
                };
            }
            Ok(m) if m.is_dir() => {
                return Err(err(format!(
                    "{}: is a directory, expected a file",
                    path.display()
                )))
            }
            Ok(m) if m.is_file() => return Ok(Target::Atomic(p)),
            Ok(_) => return Ok(Target::Direct(p)),
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Target::Atomic(p)),
            Err(e) => return Err(err(format!("{}: {e}", path.display()))),
        }
    }
    Err(err(format!(
        "{}: too many levels of symbolic links",
        path.display()
    )))
}

/// Check, before any work, that `path` can be written: [`target`], and for a regular file
/// that the directory it goes in exists (its temporary file is made there). A command checks
/// every output this way first, so that one found unwritable after the others were written
/// does not leave them behind from a command that failed.
pub fn check(path: &Path) -> Result<Target, OutError> {
    let t = target(path)?;
    if let Target::Atomic(p) = &t {
        let dir = parent_dir(p);
        if !dir.is_dir() {
            return Err(err(format!(
                "{}: the directory {} does not exist",
                path.display(),
                dir.display()
            )));
        }
    }
    Ok(t)
}

/// The directory `path` is in (`.` for a bare name).
pub fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// A temporary file beside its target, removed on a signal or when dropped unpersisted.
pub struct TempOut {
    tmp: tempfile::NamedTempFile,
    _live: Live,
}

impl TempOut {
    /// A temporary file beside `path` (`path` names the output in messages).
    pub fn beside(path: &Path) -> Result<TempOut, OutError> {
        let tmp = tempfile::Builder::new()
            .prefix(".shadelsi-")
            .tempfile_in(parent_dir(path))
            // The io error only: tempfile's own message names its random temporary path.
            .map_err(|e| {
                let text = e.to_string();
                let cause = text.split(" at path ").next().unwrap_or(&text).to_string();
                err(format!(
                    "{}: cannot create the output file: {cause}",
                    path.display()
                ))
            })?;
        let live = Live::new(tmp.path());
        Ok(TempOut { tmp, _live: live })
    }
    /// The open temporary file.
    pub fn file_mut(&mut self) -> &mut std::fs::File {
        self.tmp.as_file_mut()
    }
    /// A second handle to the temporary file (for writers that own their file).
    pub fn reopen(&self) -> io::Result<std::fs::File> {
        self.tmp.reopen()
    }
    /// Give the file the usual mode (temporary files are 0600) and rename it to `path`.
    pub fn persist(self, path: &Path) -> Result<(), OutError> {
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = self
                .tmp
                .as_file()
                .set_permissions(std::fs::Permissions::from_mode(0o644));
        }
        self.tmp
            .persist(path)
            .map_err(|e| err(format!("{}: cannot write: {}", path.display(), e.error)))?;
        Ok(())
    }
}

/// Write `bytes` to the file `path`, complete or not at all (see the crate doc); `-` is
/// refused (standard output is the caller's).
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), OutError> {
    let failed = |e: io::Error| err(format!("{}: writing failed: {e}", path.display()));
    match target(path)? {
        Target::Stdout => Err(err(
            "-: standard output is not a file here; give a file name".to_string(),
        )),
        Target::Direct(p) => {
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .open(&p)
                .map_err(|e| err(format!("{}: cannot open: {e}", path.display())))?;
            f.write_all(bytes).map_err(failed)
        }
        Target::Atomic(p) => {
            let mut tmp = TempOut::beside(&p)?;
            tmp.file_mut().write_all(bytes).map_err(failed)?;
            tmp.persist(&p)
        }
    }
}

/// Make the directory `out` by `fill`ing a temporary sibling, complete or not at all: a new
/// `out` is the renamed sibling; into an existing `out` each entry of the sibling is renamed
/// over its namesake (other files there are left alone). On an error nothing is changed.
pub fn write_dir_atomic<T, E: From<OutError>>(
    out: &Path,
    fill: impl FnOnce(&Path) -> Result<T, E>,
) -> Result<T, E> {
    let parent = parent_dir(out);
    std::fs::create_dir_all(&parent).map_err(|e| err(format!("{}: {e}", parent.display())))?;
    let tmp = tempfile::Builder::new()
        .prefix(".shadelsi-")
        .tempdir_in(&parent)
        .map_err(|e| {
            err(format!(
                "{}: cannot create a temporary directory: {e}",
                parent.display()
            ))
        })?;
    let live = Live::new(tmp.path());
    let r = fill(tmp.path())?;
    let into = |e: io::Error| {
        err(format!(
            "{}: cannot move the files into place: {e}",
            out.display()
        ))
    };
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
        return Err(err(format!("{}: exists and is not a directory", out.display())).into());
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_is_written_whole_through_a_symlink_and_no_temporary_is_left() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real.txt");
        std::fs::write(&real, "old").unwrap();
        let link = dir.path().join("link.txt");
        #[cfg(unix)]
        std::os::unix::fs::symlink(&real, &link).unwrap();
        write_bytes(&link, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
        assert!(!LIVE
            .lock()
            .unwrap()
            .iter()
            .any(|p| p.starts_with(dir.path())));
    }

    #[test]
    fn a_temporary_is_registered_while_it_lives_and_removed_by_remove_live() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("x.md");
        let tmp = TempOut::beside(&out).unwrap();
        let p = tmp.tmp.path().to_path_buf();
        assert!(LIVE.lock().unwrap().contains(&p));
        remove_live();
        assert!(!p.exists());
        drop(tmp);
        assert!(!LIVE.lock().unwrap().contains(&p));
    }
}
