//! The streaming trace comparator (CSV and JSON Lines): the report and the row-by-row diff;
//! [`reader`] parses the two traces.

mod reader;
use reader::Reader;

use crate::{Format, TraceError, TraceValue};
use std::collections::HashMap;
use std::fmt;
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;

/// One of the two compared traces: A is the expected one, B the actual one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Side {
    A,
    B,
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Side::A => "A",
            Side::B => "B",
        })
    }
}

/// The first place two traces differ.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Divergence {
    /// The clock (of trace A, if the two rows name different clocks).
    pub clock: u64,
    /// The signal, or `clock` when the two rows are of different clocks.
    pub signal: String,
    /// The value in trace A (`None`: the signal is only in trace B).
    pub expected: Option<TraceValue>,
    /// The value in trace B (`None`: the signal is only in trace A).
    pub actual: Option<TraceValue>,
    /// The line of the row in trace A and in trace B (1-based).
    pub line_a: u64,
    pub line_b: u64,
}

/// One trace has more clocks than the other.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct LengthMismatch {
    /// The longer trace.
    pub longer: Side,
    /// Clocks (rows) past the end of the shorter trace.
    pub extra_clocks: u64,
    /// The first of them.
    pub first_extra_clock: u64,
}

/// The result of comparing two traces.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct DiffReport {
    /// Rows compared (the length of the shorter trace).
    pub clocks_compared: u64,
    /// Compared rows with at least one difference.
    pub clocks_differing: u64,
    /// Signals in both traces.
    pub signals_compared: usize,
    /// Distinct signals with at least one difference (signals in only one trace count, and so
    /// does `clock` when rows of different clocks were paired).
    pub signals_differing: usize,
    /// Their names, in the order of trace A (then B).
    pub differing_signals: Vec<String>,
    /// Signals only in trace A, and only in trace B (a header difference).
    pub only_in_a: Vec<String>,
    pub only_in_b: Vec<String>,
    pub first_divergence: Option<Divergence>,
    pub length_mismatch: Option<LengthMismatch>,
}

impl DiffReport {
    /// True when the traces have the same signals, the same length and the same values.
    pub fn is_identical(&self) -> bool {
        self.clocks_differing == 0
            && self.only_in_a.is_empty()
            && self.only_in_b.is_empty()
            && self.length_mismatch.is_none()
    }
}

fn opt(v: Option<TraceValue>) -> String {
    match v {
        Some(v) => v.to_string(),
        None => "(absent)".to_string(),
    }
}

fn names(list: &[String]) -> String {
    const MAX: usize = 12;
    let mut s = list
        .iter()
        .take(MAX)
        .cloned()
        .collect::<Vec<_>>()
        .join(", ");
    if list.len() > MAX {
        s.push_str(&format!(", ... ({} more)", list.len() - MAX));
    }
    s
}

impl fmt::Display for DiffReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_identical() {
            return writeln!(
                f,
                "traces are identical: {} clocks, {} signals",
                self.clocks_compared, self.signals_compared
            );
        }
        writeln!(f, "traces differ")?;
        writeln!(f, "  clocks compared:   {}", self.clocks_compared)?;
        writeln!(f, "  clocks differing:  {}", self.clocks_differing)?;
        write!(
            f,
            "  signals differing: {} (of {} in both traces)",
            self.signals_differing, self.signals_compared
        )?;
        if self.differing_signals.is_empty() {
            writeln!(f)?;
        } else {
            writeln!(f, ": {}", names(&self.differing_signals))?;
        }
        if !self.only_in_a.is_empty() {
            writeln!(f, "  only in A:         {}", names(&self.only_in_a))?;
        }
        if !self.only_in_b.is_empty() {
            writeln!(f, "  only in B:         {}", names(&self.only_in_b))?;
        }
        if let Some(d) = &self.first_divergence {
            writeln!(
                f,
                "  first divergence:  clock {}, signal {}: expected {} (A, line {}), got {} (B, line {})",
                d.clock,
                d.signal,
                opt(d.expected),
                d.line_a,
                opt(d.actual),
                d.line_b
            )?;
        }
        if let Some(m) = &self.length_mismatch {
            writeln!(
                f,
                "  length mismatch:   trace {} has {} more clock{} (from clock {})",
                m.longer,
                m.extra_clocks,
                if m.extra_clocks == 1 { "" } else { "s" },
                m.first_extra_clock
            )?;
        }
        Ok(())
    }
}

/// Compare two traces of `format` (CSV or JSON Lines) clock by clock and signal by signal
/// (signals matched by name). Trace A is the expected one. Both are read line by line.
///
/// Parse errors carry the line (and column or field) and the side, but no file name; wrap them
/// with [`TraceError::in_file`].
pub fn diff_traces(
    a: impl BufRead,
    b: impl BufRead,
    format: Format,
) -> Result<DiffReport, TraceError> {
    let ra = Reader::new(a, format, Side::A)?;
    let rb = Reader::new(b, format, Side::B)?;
    diff_readers(ra, rb)
}

/// Compare two trace files; each one's format comes from its extension (so a CSV trace can be
/// compared with a JSON Lines one). Errors name the file.
pub fn diff_trace_files(
    path_a: impl AsRef<Path>,
    path_b: impl AsRef<Path>,
) -> Result<DiffReport, TraceError> {
    let (pa, pb) = (path_a.as_ref(), path_b.as_ref());
    let name = |side: Side| match side {
        Side::A => pa.display().to_string(),
        Side::B => pb.display().to_string(),
    };
    let open = |p: &Path, side: Side| -> Result<Reader<BufReader<File>>, TraceError> {
        let format = Format::from_path(p)?;
        let f = File::open(p).map_err(|e| TraceError::from(e).in_file(name(side)))?;
        Reader::new(BufReader::with_capacity(1 << 16, f), format, side)
            .map_err(|e| e.in_file(name(side)))
    };
    let ra = open(pa, Side::A)?;
    let rb = open(pb, Side::B)?;
    diff_readers(ra, rb).map_err(|e| match side_of(&e) {
        Some(side) => e.in_file(name(side)),
        None => e,
    })
}

fn side_of(e: &TraceError) -> Option<Side> {
    match e {
        TraceError::Parse { at, .. } => at.side,
        _ => None,
    }
}

fn diff_readers<RA: BufRead, RB: BufRead>(
    mut a: Reader<RA>,
    mut b: Reader<RB>,
) -> Result<DiffReport, TraceError> {
    let index_b: HashMap<&str, usize> = b
        .names()
        .iter()
        .enumerate()
        .map(|(i, n)| (n.as_str(), i))
        .collect();
    let index_a: HashMap<&str, usize> = a
        .names()
        .iter()
        .enumerate()
        .map(|(i, n)| (n.as_str(), i))
        .collect();
    // (column in A, column in B) of the common signals, in A's order.
    let common: Vec<(usize, usize)> = a
        .names()
        .iter()
        .enumerate()
        .filter_map(|(i, n)| index_b.get(n.as_str()).map(|&j| (i, j)))
        .collect();
    let only_a: Vec<usize> = (0..a.names().len())
        .filter(|&i| !index_b.contains_key(a.names()[i].as_str()))
        .collect();
    let only_b: Vec<usize> = (0..b.names().len())
        .filter(|&j| !index_a.contains_key(b.names()[j].as_str()))
        .collect();
    drop((index_a, index_b));

    // Which common signals differed somewhere; and whether `clock` did.
    let mut differs = vec![false; common.len()];
    let mut clock_differs = false;
    let mut compared = 0u64;
    let mut differing = 0u64;
    let mut first: Option<Divergence> = None;
    let mut length_mismatch = None;
    loop {
        let ca = a.next_row()?;
        let cb = b.next_row()?;
        let (ca, cb) = match (ca, cb) {
            (Some(ca), Some(cb)) => (ca, cb),
            (None, None) => break,
            (Some(c), None) | (None, Some(c)) => {
                let (longer, rest) = if ca.is_some() {
                    (Side::A, a.count_rest()?)
                } else {
                    (Side::B, b.count_rest()?)
                };
                length_mismatch = Some(LengthMismatch {
                    longer,
                    extra_clocks: 1 + rest,
                    first_extra_clock: c,
                });
                break;
            }
        };
        compared += 1;
        let (va, vb) = (a.values(), b.values());
        let mut row_differs = false;
        let note = |first: &mut Option<Divergence>, signal: &str, e, g| {
            if first.is_none() {
                *first = Some(Divergence {
                    clock: ca,
                    signal: signal.to_string(),
                    expected: e,
                    actual: g,
                    line_a: a.line,
                    line_b: b.line,
                });
            }
        };
        if ca != cb {
            row_differs = true;
            clock_differs = true;
            note(
                &mut first,
                "clock",
                Some(TraceValue::from(ca)),
                Some(TraceValue::from(cb)),
            );
        }
        for (k, &(i, j)) in common.iter().enumerate() {
            if va[i] != vb[j] {
                row_differs = true;
                differs[k] = true;
                note(&mut first, &a.names()[i], Some(va[i]), Some(vb[j]));
            }
        }
        if let Some(&i) = only_a.first() {
            row_differs = true;
            note(&mut first, &a.names()[i], Some(va[i]), None);
        }
        if let Some(&j) = only_b.first() {
            row_differs = true;
            note(&mut first, &b.names()[j], None, Some(vb[j]));
        }
        if row_differs {
            differing += 1;
        }
    }

    let mut differing_signals: Vec<String> = Vec::new();
    if clock_differs {
        differing_signals.push("clock".to_string());
    }
    differing_signals.extend(
        common
            .iter()
            .zip(&differs)
            .filter(|(_, &d)| d)
            .map(|(&(i, _), _)| a.names()[i].clone()),
    );
    let only_in_a: Vec<String> = only_a.iter().map(|&i| a.names()[i].clone()).collect();
    let only_in_b: Vec<String> = only_b.iter().map(|&j| b.names()[j].clone()).collect();
    differing_signals.extend(only_in_a.iter().cloned());
    differing_signals.extend(only_in_b.iter().cloned());
    Ok(DiffReport {
        clocks_compared: compared,
        clocks_differing: differing,
        signals_compared: common.len(),
        signals_differing: differing_signals.len(),
        differing_signals,
        only_in_a,
        only_in_b,
        first_divergence: first,
        length_mismatch,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn report_serializes() {
        let r = DiffReport {
            clocks_compared: 3,
            clocks_differing: 1,
            signals_compared: 2,
            signals_differing: 1,
            differing_signals: vec!["x".into()],
            only_in_a: vec![],
            only_in_b: vec![],
            first_divergence: Some(Divergence {
                clock: 2,
                signal: "x".into(),
                expected: Some(-5),
                actual: Some(u64::MAX.into()),
                line_a: 3,
                line_b: 3,
            }),
            length_mismatch: None,
        };
        let j = serde_json::to_value(&r).unwrap();
        assert_eq!(j["first_divergence"]["expected"], -5);
        assert_eq!(j["first_divergence"]["actual"], u64::MAX);
        assert!(r.to_string().contains("expected -5"), "{r}");
    }
}
