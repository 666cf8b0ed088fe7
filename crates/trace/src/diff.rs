//! The streaming trace comparator (CSV and JSON Lines).

use crate::{Format, Location, TraceError, TraceValue};
use serde::de::{self, DeserializeSeed, MapAccess, Visitor};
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

/// Reads a CSV or JSON Lines trace one row at a time.
struct Reader<R: BufRead> {
    input: R,
    format: Format,
    side: Side,
    /// The line last read (1-based; 0 before the first).
    line: u64,
    buf: String,
    /// Signal names (not counting `clock`).
    names: Vec<String>,
    /// JSON Lines: key -> column.
    index: HashMap<String, usize>,
    /// The values of the row last read, by column.
    values: Vec<TraceValue>,
    /// JSON Lines: which columns the row being read has set.
    seen: Vec<bool>,
    /// CSV: field start offsets of the row being read.
    starts: Vec<usize>,
    /// JSON Lines: the first line, already parsed, not yet handed out as a row.
    pending: Option<u64>,
}

impl<R: BufRead> Reader<R> {
    fn new(input: R, format: Format, side: Side) -> Result<Reader<R>, TraceError> {
        if format == Format::Vcd {
            return Err(TraceError::Unsupported { file: None, format });
        }
        let mut r = Reader {
            input,
            format,
            side,
            line: 0,
            buf: String::new(),
            names: Vec::new(),
            index: HashMap::new(),
            values: Vec::new(),
            seen: Vec::new(),
            starts: Vec::new(),
            pending: None,
        };
        match format {
            Format::Csv => r.csv_header()?,
            _ => r.jsonl_first()?,
        }
        Ok(r)
    }

    fn names(&self) -> &[String] {
        &self.names
    }

    fn values(&self) -> &[TraceValue] {
        &self.values
    }

    fn at(&self) -> Location {
        let mut l = Location::line(self.line);
        l.side = Some(self.side);
        l
    }

    fn err(&self, at: Location, msg: impl Into<String>) -> TraceError {
        TraceError::parse(at, msg)
    }

    /// Read the next non-blank line into `buf` (without its line break). False at the end.
    fn read_line(&mut self) -> Result<bool, TraceError> {
        loop {
            self.buf.clear();
            let n = self.input.read_line(&mut self.buf).map_err(|e| {
                if e.kind() == std::io::ErrorKind::InvalidData {
                    let mut at = self.at();
                    at.line += 1;
                    self.err(at, "the line is not valid UTF-8")
                } else {
                    TraceError::Io {
                        file: None,
                        source: e,
                    }
                }
            })?;
            if n == 0 {
                return Ok(false);
            }
            self.line += 1;
            let t = self.buf.trim_end_matches(['\n', '\r']).len();
            self.buf.truncate(t);
            if !self.buf.trim().is_empty() {
                return Ok(true);
            }
        }
    }

    /// The next row's clock (its values in `values`), or `None` at the end.
    fn next_row(&mut self) -> Result<Option<u64>, TraceError> {
        if let Some(c) = self.pending.take() {
            return Ok(Some(c));
        }
        if !self.read_line()? {
            return Ok(None);
        }
        match self.format {
            Format::Csv => self.csv_row().map(Some),
            _ => self.jsonl_row(false).map(Some),
        }
    }

    /// Read (and check) every remaining row; returns how many there were.
    fn count_rest(&mut self) -> Result<u64, TraceError> {
        let mut n = 0;
        while self.next_row()?.is_some() {
            n += 1;
        }
        Ok(n)
    }

    fn csv_header(&mut self) -> Result<(), TraceError> {
        if !self.read_line()? {
            return Err(self.err(
                Location {
                    line: 1,
                    ..self.at()
                },
                "the trace is empty: expected a header row `clock,<signal names...>`",
            ));
        }
        let fields = split_quoted(&self.buf).map_err(|(col, msg)| {
            self.err(self.at().column(col), format!("bad header row: {msg}"))
        })?;
        if fields.first().map(|f| f.trim()) != Some("clock") {
            return Err(self.err(
                self.at().column(1),
                "expected a header row starting with `clock`",
            ));
        }
        for f in &fields[1..] {
            let name = f.trim().to_string();
            if self.index.insert(name.clone(), self.names.len()).is_some() {
                return Err(self.err(
                    self.at().field(name.clone()),
                    format!("signal `{name}` appears twice in the header"),
                ));
            }
            self.names.push(name);
        }
        self.values = vec![0; self.names.len()];
        Ok(())
    }

    fn csv_row(&mut self) -> Result<u64, TraceError> {
        let line = std::mem::take(&mut self.buf);
        let r = self.csv_fields(&line);
        self.buf = line;
        r
    }

    fn csv_fields(&mut self, line: &str) -> Result<u64, TraceError> {
        let want = self.names.len() + 1;
        if line.contains('"') {
            // Quoted fields: rare, take the slow path.
            let fields =
                split_quoted(line).map_err(|(col, msg)| self.err(self.at().column(col), msg))?;
            if fields.len() != want {
                return Err(self.field_count(fields.len(), want));
            }
            let mut clock = 0;
            for (k, f) in fields.iter().enumerate() {
                // Offsets are not tracked on this path; name the field only.
                clock = self.csv_value(k, f, None)?.unwrap_or(clock);
            }
            return Ok(clock);
        }
        self.starts.clear();
        self.starts.push(0);
        self.starts
            .extend(line.match_indices(',').map(|(i, _)| i + 1));
        if self.starts.len() != want {
            return Err(self.field_count(self.starts.len(), want));
        }
        let mut clock = 0;
        for k in 0..want {
            let s = self.starts[k];
            let e = if k + 1 < want {
                self.starts[k + 1] - 1
            } else {
                line.len()
            };
            clock = self
                .csv_value(k, &line[s..e], Some(s + 1))?
                .unwrap_or(clock);
        }
        Ok(clock)
    }

    fn field_count(&self, got: usize, want: usize) -> TraceError {
        self.err(
            self.at(),
            format!(
                "expected {want} fields (clock and {} signals, as in the header), got {got}",
                want - 1
            ),
        )
    }

    /// Parse field `k` of a CSV row; returns the clock for field 0.
    fn csv_value(
        &mut self,
        k: usize,
        text: &str,
        column: Option<usize>,
    ) -> Result<Option<u64>, TraceError> {
        let t = text.trim();
        let at = || {
            let mut at = self.at();
            at.column = column;
            at.field(if k == 0 { "clock" } else { &self.names[k - 1] })
        };
        if k == 0 {
            return t.parse::<u64>().map(Some).map_err(|_| {
                self.err(
                    at(),
                    format!("expected a clock number (an unsigned integer), got `{t}`"),
                )
            });
        }
        let v = t
            .parse::<TraceValue>()
            .map_err(|_| self.err(at(), format!("expected an integer, got `{t}`")))?;
        self.values[k - 1] = v;
        Ok(None)
    }

    fn jsonl_first(&mut self) -> Result<(), TraceError> {
        if !self.read_line()? {
            // An empty JSON Lines trace: no signals, no clocks.
            return Ok(());
        }
        let c = self.jsonl_row(true)?;
        self.pending = Some(c);
        Ok(())
    }

    fn jsonl_row(&mut self, learn: bool) -> Result<u64, TraceError> {
        let line = std::mem::take(&mut self.buf);
        let r = self.jsonl_parse(&line, learn);
        self.buf = line;
        r
    }

    fn jsonl_parse(&mut self, line: &str, learn: bool) -> Result<u64, TraceError> {
        self.seen.clear();
        self.seen.resize(self.names.len(), false);
        let mut state = RowState {
            learn,
            names: &mut self.names,
            index: &mut self.index,
            values: &mut self.values,
            seen: &mut self.seen,
            clock: None,
            key: None,
            problem: None,
        };
        let mut de = serde_json::Deserializer::from_str(line);
        let res = (&mut state).deserialize(&mut de).and_then(|()| de.end());
        let RowState {
            clock,
            key,
            problem,
            ..
        } = state;
        if let Err(e) = res {
            let mut at = self.at().column(e.column().max(1));
            if let Some(k) = key {
                at = at.field(k);
            }
            let msg = match problem {
                Some(p) => p,
                None => e
                    .to_string()
                    .split(" at line ")
                    .next()
                    .unwrap_or("")
                    .to_string(),
            };
            return Err(self.err(at, format!("bad JSON Lines row: {msg}")));
        }
        if let Some(k) = self.seen.iter().position(|s| !s) {
            return Err(self.err(
                self.at().field(self.names[k].clone()),
                format!(
                    "missing signal `{}` (every row must have the first row's signals)",
                    self.names[k]
                ),
            ));
        }
        clock.ok_or_else(|| self.err(self.at(), "missing field `clock`"))
    }
}

/// Split one CSV line into fields, undoing RFC 4180 quoting. Errors give a 1-based column.
fn split_quoted(line: &str) -> Result<Vec<String>, (usize, String)> {
    let mut fields = Vec::new();
    let mut cur = String::new();
    let mut chars = line.char_indices().peekable();
    let mut quoted = false;
    let mut field_start = true;
    while let Some((i, c)) = chars.next() {
        if quoted {
            if c == '"' {
                if chars.peek().map(|&(_, n)| n) == Some('"') {
                    chars.next();
                    cur.push('"');
                } else {
                    quoted = false;
                    match chars.peek() {
                        None | Some((_, ',')) => {}
                        Some(&(j, _)) => {
                            return Err((j + 1, "expected `,` after a closing quote".into()))
                        }
                    }
                }
            } else {
                cur.push(c);
            }
            continue;
        }
        match c {
            '"' if field_start => {
                quoted = true;
                field_start = false;
                continue;
            }
            '"' => return Err((i + 1, "a quote inside an unquoted field".into())),
            ',' => {
                fields.push(std::mem::take(&mut cur));
                field_start = true;
                continue;
            }
            _ => cur.push(c),
        }
        field_start = false;
    }
    if quoted {
        return Err((line.len() + 1, "unterminated quoted field".into()));
    }
    fields.push(cur);
    Ok(fields)
}

/// The parse state of one JSON Lines row.
struct RowState<'a> {
    /// First row: keys define the signals.
    learn: bool,
    names: &'a mut Vec<String>,
    index: &'a mut HashMap<String, usize>,
    values: &'a mut Vec<TraceValue>,
    seen: &'a mut Vec<bool>,
    clock: Option<u64>,
    /// The key whose value is being read (for errors).
    key: Option<String>,
    /// A message for an error raised here (serde's own messages are kept otherwise).
    problem: Option<String>,
}

impl<'de> DeserializeSeed<'de> for &mut RowState<'_> {
    type Value = ();
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for &mut RowState<'_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a JSON object of signal values")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let mut col = 0usize;
        while let Some(key) = map.next_key::<Key<'de>>()? {
            let key = key.as_str();
            if key == "clock" {
                if self.clock.is_some() {
                    return Err(self.fail(key, "field `clock` appears twice".into()));
                }
                self.key = Some("clock".into());
                let v = map.next_value_seed(IntSeed)?;
                let c = u64::try_from(v)
                    .map_err(|_| self.fail("clock", format!("expected a clock number, got {v}")))?;
                self.clock = Some(c);
                self.key = None;
                continue;
            }
            // Fast path: keys in the first row's order.
            let k = if self.names.get(col).is_some_and(|n| n == key) {
                col
            } else if let Some(&k) = self.index.get(key) {
                k
            } else if self.learn {
                self.index.insert(key.to_string(), self.names.len());
                self.names.push(key.to_string());
                self.values.push(0);
                self.seen.push(false);
                self.names.len() - 1
            } else {
                return Err(self.fail(key, format!("signal `{key}` is not in the first row")));
            };
            if self.seen[k] {
                return Err(self.fail(key, format!("field `{key}` appears twice")));
            }
            self.key = Some(key.to_string());
            self.values[k] = map.next_value_seed(IntSeed)?;
            self.key = None;
            self.seen[k] = true;
            col = k + 1;
        }
        Ok(())
    }
}

impl RowState<'_> {
    fn fail<E: de::Error>(&mut self, key: &str, msg: String) -> E {
        self.key = Some(key.to_string());
        self.problem = Some(msg.clone());
        E::custom(msg)
    }
}

/// A map key, borrowed when it has no escapes.
enum Key<'de> {
    Borrowed(&'de str),
    Owned(String),
}

impl Key<'_> {
    fn as_str(&self) -> &str {
        match self {
            Key::Borrowed(s) => s,
            Key::Owned(s) => s,
        }
    }
}

impl<'de> de::Deserialize<'de> for Key<'de> {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Key<'de>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a signal name")
            }
            fn visit_borrowed_str<E: de::Error>(self, s: &'de str) -> Result<Key<'de>, E> {
                Ok(Key::Borrowed(s))
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<Key<'de>, E> {
                Ok(Key::Owned(s.to_string()))
            }
            fn visit_string<E: de::Error>(self, s: String) -> Result<Key<'de>, E> {
                Ok(Key::Owned(s))
            }
        }
        d.deserialize_str(V)
    }
}

/// Reads an integer value (and nothing else).
struct IntSeed;

impl<'de> DeserializeSeed<'de> for IntSeed {
    type Value = TraceValue;
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<TraceValue, D::Error> {
        d.deserialize_any(self)
    }
}

impl Visitor<'_> for IntSeed {
    type Value = TraceValue;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("an integer")
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<TraceValue, E> {
        Ok(v.into())
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<TraceValue, E> {
        Ok(v.into())
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<TraceValue, E> {
        Err(E::custom(format!("expected an integer, got {v}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_fields() {
        assert_eq!(
            split_quoted(r#"clock,"a,b","c""d",e"#).unwrap(),
            vec!["clock", "a,b", "c\"d", "e"]
        );
        assert!(split_quoted(r#"a,"b"#).is_err());
        assert!(split_quoted(r#"a,b"c"#).is_err());
        assert!(split_quoted(r#"a,"b"c"#).is_err());
    }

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
