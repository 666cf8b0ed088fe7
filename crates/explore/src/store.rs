//! The JSON Lines file of a run: one [`Record`] a line. A line is written with one `write` of
//! the whole line and its newline, so an interrupted run leaves whole lines and at most one
//! torn last line (no newline); reading takes the whole lines, and the appender cuts the torn
//! tail off before it appends. A complete line that does not parse is an error naming the
//! file, line and column (the file is not the explorer's, or was edited).
//!
//! A line is kept as its text beside the record parsed from it, and files are rewritten and
//! merged from the texts: serde_json's float parsing is not exact to the last bit (without
//! its `float_roundtrip` feature), so a record parsed and written again could differ from
//! its line; tables and plots are made from parsed records, the same for a run and a merge.

use crate::point::Record;
use crate::ExploreError;
use std::collections::HashMap;
use std::fs::File;
use std::io::{Seek, SeekFrom, Write};
use std::path::Path;

/// A whole line of a file: its text (without the newline) and the record it holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    pub text: String,
    pub record: Record,
}

/// The lines of a file, the length of its whole lines, and whether a torn tail follows.
#[derive(Debug, Clone, Default)]
pub struct Loaded {
    pub lines: Vec<Line>,
    /// Bytes of whole lines (where appending starts).
    pub good_len: u64,
    /// Bytes after the last newline (a torn line), dropped.
    pub torn: u64,
}

/// Read a JSON Lines file; a missing file is empty.
pub fn read(path: &Path) -> Result<Loaded, ExploreError> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Loaded::default()),
        Err(e) => return Err(ExploreError::io(path, format!("cannot read: {e}"))),
    };
    let good = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let text = std::str::from_utf8(&bytes[..good])
        .map_err(|e| ExploreError::io(path, format!("not UTF-8: {e}")))?;
    let mut lines = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let r: Record = serde_json::from_str(line).map_err(|e| ExploreError::Json {
            file: path.display().to_string(),
            line: i + 1,
            column: e.column(),
            msg: shadelsi_spec::json_message(&e),
        })?;
        lines.push(Line {
            text: line.to_string(),
            record: r,
        });
    }
    Ok(Loaded {
        lines,
        good_len: good as u64,
        torn: (bytes.len() - good) as u64,
    })
}

/// One line of a record (with its newline).
pub fn line(r: &Record) -> String {
    let mut s = serde_json::to_string(r).unwrap_or_default();
    s.push('\n');
    s
}

/// Appends records to a file, one whole line per write.
pub struct Appender {
    file: File,
    path: String,
}

impl Appender {
    /// Open `path` for appending after its first `good_len` bytes (the rest, a torn line, is
    /// cut off); the file is created when missing.
    pub fn open(path: &Path, good_len: u64) -> Result<Appender, ExploreError> {
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .read(true)
            .write(true)
            .open(path)
            .map_err(|e| ExploreError::io(path, format!("cannot open: {e}")))?;
        file.set_len(good_len)
            .and_then(|_| file.seek(SeekFrom::End(0)).map(|_| ()))
            .map_err(|e| ExploreError::io(path, format!("cannot cut the torn line: {e}")))?;
        Ok(Appender {
            file,
            path: path.display().to_string(),
        })
    }

    /// Append one record as one write.
    pub fn push(&mut self, r: &Record) -> Result<(), ExploreError> {
        self.file
            .write_all(line(r).as_bytes())
            .and_then(|_| self.file.flush())
            .map_err(|e| ExploreError::Io {
                file: self.path.clone(),
                msg: format!("writing failed: {e}"),
            })
    }
}

impl Line {
    /// The line with its record's `index` set to `index` (a grid that grew renumbers its
    /// points). The text is patched, not re-serialized, so the other fields keep their text.
    pub fn reindexed(&self, index: usize) -> Line {
        let old = format!("{{\"index\":{},", self.record.index);
        let text = match self.text.strip_prefix(&old) {
            Some(rest) => format!("{{\"index\":{index},{rest}"),
            None => {
                let mut r = self.record.clone();
                r.index = index;
                line(&r).trim_end().to_string()
            }
        };
        let mut record = self.record.clone();
        record.index = index;
        Line { text, record }
    }
}

/// Lines in their canonical order: grid index, then key.
pub fn sort(lines: &mut [Line]) {
    lines.sort_by(|a, b| {
        let (a, b) = (&a.record, &b.record);
        a.index.cmp(&b.index).then_with(|| a.key().cmp(&b.key()))
    });
}

/// The records of `lines`.
pub fn records(lines: &[Line]) -> Vec<Record> {
    lines.iter().map(|l| l.record.clone()).collect()
}

/// The text of a file of `lines`, sorted.
pub fn sorted_text(lines: &[Line]) -> String {
    let mut v = lines.to_vec();
    sort(&mut v);
    v.iter().map(|l| format!("{}\n", l.text)).collect()
}

/// Write `lines` sorted to `path`, complete or not at all, through `shadelsi_outfile` (the
/// project's one writer: a symlink is written through, the file gets the usual mode, and its
/// temporary is removed on a signal).
pub fn write_sorted(path: &Path, lines: &[Line]) -> Result<(), ExploreError> {
    check_out(path)?;
    shadelsi_outfile::write_bytes(path, sorted_text(lines).as_bytes())
        .map_err(|e| ExploreError::Out(e.0))
}

/// Refuse `-` as the JSON Lines file: a run appends to it and resumes from it, which standard
/// output cannot do.
pub fn check_out(path: &Path) -> Result<(), ExploreError> {
    if path.as_os_str() == "-" {
        return Err(ExploreError::Out(
            "--out -: the explorer needs a file it can append to and resume from, not standard output; give a file name".into(),
        ));
    }
    Ok(())
}

/// The lines of several files, one per point key, sorted. A key in two files must have the
/// same line (a point is deterministic); a torn last line of a file is left out and counted.
pub fn merge(paths: &[&Path]) -> Result<(Vec<Line>, u64), ExploreError> {
    let mut by_key: HashMap<String, (Line, String)> = HashMap::new();
    let mut torn = 0;
    for p in paths {
        if !p.exists() {
            return Err(ExploreError::io(p, "no such file"));
        }
        let l = read(p)?;
        torn += u64::from(l.torn > 0);
        for r in l.lines {
            let k = r.record.key();
            match by_key.get(&k) {
                Some((old, from)) if old.text != r.text => {
                    return Err(ExploreError::io(
                        p,
                        format!("point `{k}` differs from the one in {from}"),
                    ))
                }
                Some(_) => {}
                None => {
                    by_key.insert(k, (r, p.display().to_string()));
                }
            }
        }
    }
    let mut v: Vec<Line> = by_key.into_values().map(|(r, _)| r).collect();
    sort(&mut v);
    Ok((v, torn))
}
