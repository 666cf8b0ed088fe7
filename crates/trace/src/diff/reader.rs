//! Reads a CSV or JSON Lines trace one row at a time, with the line of each row for errors.

use super::Side;
use crate::{Format, Location, TraceError, TraceValue};
use serde::de::{self, DeserializeSeed, MapAccess, Visitor};
use std::collections::HashMap;
use std::fmt;
use std::io::BufRead;

/// Reads a CSV or JSON Lines trace one row at a time.
pub(super) struct Reader<R: BufRead> {
    input: R,
    format: Format,
    side: Side,
    /// The line last read (1-based; 0 before the first).
    pub(super) line: u64,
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
    pub(super) fn new(input: R, format: Format, side: Side) -> Result<Reader<R>, TraceError> {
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

    pub(super) fn names(&self) -> &[String] {
        &self.names
    }

    pub(super) fn values(&self) -> &[TraceValue] {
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
    pub(super) fn next_row(&mut self) -> Result<Option<u64>, TraceError> {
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
    pub(super) fn count_rest(&mut self) -> Result<u64, TraceError> {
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
                None => shadelsi_spec::json_message(&e),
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
}
