//! The VCD sink (IEEE 1364-2005 section 18, four-state value change dump; the chip only ever
//! dumps 0 and 1).

use crate::num::{digits, write_bits, write_u64, Dst, MAX_BITS, MAX_DEC};
use crate::out::{append, Chunk, Pipe, Record, Records};
use crate::{TraceError, Window};
use shadelsi_hw::{Probe, Signal};
use shadelsi_spec::mask;
use std::fmt;
use std::io::{self, Write};

/// The time unit of a dump and the clock period in that unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VcdTimescale {
    /// `s`, `ms`, `us`, `ns`, `ps` or `fs`.
    pub unit: &'static str,
    /// Ticks of `unit` in one clock period (always even: the clock falls at the half period).
    pub ticks_per_clock: u64,
}

impl VcdTimescale {
    /// The largest unit (with factor 1) in which both the period and the half period are whole:
    /// 100 ns gives `1 ns` and 100 ticks per clock, 2000 ns gives `1 us` and 2, 101 ns gives
    /// `1 ps` and 101000.
    pub fn from_period_ns(period_ns: u32) -> Result<VcdTimescale, TraceError> {
        if period_ns == 0 {
            return Err(TraceError::Config(
                "the clock period must be above 0 ns".to_string(),
            ));
        }
        const UNITS: [(&str, u64); 6] = [
            ("s", 1_000_000_000_000_000),
            ("ms", 1_000_000_000_000),
            ("us", 1_000_000_000),
            ("ns", 1_000_000),
            ("ps", 1_000),
            ("fs", 1),
        ];
        let half_fs = u64::from(period_ns) * 1_000_000 / 2;
        let (unit, size) = UNITS
            .into_iter()
            .find(|(_, size)| half_fs % size == 0)
            .expect("1 fs divides every half period of a whole number of ns");
        Ok(VcdTimescale {
            unit,
            ticks_per_clock: 2 * half_fs / size,
        })
    }
}

impl fmt::Display for VcdTimescale {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "1 {}", self.unit)
    }
}

/// The identifier code of the `n`th variable: printable ASCII 33..=126, shortest first
/// (`!`, `"`, ... `~`, `!!`, `"!`, ...).
pub fn vcd_id(mut n: usize) -> String {
    let mut s = String::new();
    loop {
        s.push(char::from(33 + (n % 94) as u8));
        n /= 94;
        if n == 0 {
            break;
        }
        n -= 1;
    }
    s
}

/// One dumped signal.
#[derive(Debug, Clone, Copy)]
struct Col {
    width: u32,
    /// The identifier code, as `ids[id.0..id.1]`.
    id: (usize, usize),
}

/// How a dumped signal is written when it changes.
#[derive(Debug, Clone, Copy)]
struct Dump {
    /// The signal's bits.
    mask: u64,
    /// A vector (`b<digits> <id>`) rather than a scalar (`<digit><id>`).
    vector: bool,
    /// The text after the value: ` <id>` (vectors) or `<id>`, and the line break.
    suffix: [u8; SUFFIX],
    suffix_len: usize,
    /// The value last dumped.
    prev: u64,
}

/// The dumped signals.
#[derive(Clone)]
struct Dumps {
    list: Vec<Dump>,
}

impl Dumps {
    /// Write the values of `values` (one per dump, in order) that differ from those last
    /// dumped (`all`: every value) at `buf[pos..]`, remembering them; return the position
    /// after them.
    #[inline]
    fn changes<D: Dst + ?Sized>(
        &mut self,
        values: &[u64],
        all: bool,
        buf: &mut D,
        mut pos: usize,
    ) -> usize {
        debug_assert_eq!(values.len(), self.list.len());
        if all {
            // Make every value differ from the one last dumped, so that each is dumped now.
            for (d, &v) in self.list.iter_mut().zip(values) {
                d.prev = !v;
            }
        }
        for (d, &v) in self.list.iter_mut().zip(values) {
            if v != d.prev {
                pos = Self::change(d, v, buf, pos);
            }
        }
        pos
    }

    /// Write the change of `d` to `v` at `buf[pos..]` and return the position after it.
    #[inline(always)]
    fn change<D: Dst + ?Sized>(d: &mut Dump, v: u64, buf: &mut D, mut pos: usize) -> usize {
        d.prev = v;
        if d.vector {
            buf.put(pos, b"b");
            pos = write_bits(buf, pos + 1, v & d.mask);
        } else {
            buf.put(pos, &[b'0' + (v & 1) as u8]);
            pos += 1;
        }
        buf.put(pos, &d.suffix);
        pos + d.suffix_len
    }
}

/// Room for a dump's suffix: a space, an identifier code (at most 10 characters for any
/// `usize` index) and the line break.
const SUFFIX: usize = 16;

/// What follows a clock's digits at its two edges when a clock is `10^k` ticks (`k` from 1 to
/// 7, as the built-in 100 ns period in ns): the rise is the clock's digits and `k` zeros, the
/// fall its digits, a 5 and `k - 1` zeros. So a clock's number is converted once for both.
#[derive(Debug, Clone, Copy)]
struct Edges {
    /// The zeros, the line break and `1!`, and the line break.
    rise: [u8; EDGE],
    rise_len: usize,
    /// The 5 and zeros, the line break and `0!`, and the line break.
    fall: [u8; EDGE],
    fall_len: usize,
}

/// Room for an edge's text after the clock's digits: seven digits and two line breaks and
/// `1!` or `0!`.
const EDGE: usize = 16;

impl Edges {
    fn new(ts: VcdTimescale) -> Option<Edges> {
        let k = (1..=7).find(|&k| ts.ticks_per_clock == 10u64.pow(k))? as usize;
        let piece = |text: String| {
            let mut p = [0; EDGE];
            p[..text.len()].copy_from_slice(text.as_bytes());
            (p, text.len())
        };
        let (rise, rise_len) = piece(format!("{}\n1!\n", "0".repeat(k)));
        let (fall, fall_len) = piece(format!("5{}\n0!\n", "0".repeat(k - 1)));
        Some(Edges {
            rise,
            rise_len,
            fall,
            fall_len,
        })
    }
}

/// `$dumpvars` and `$end` around the first clock's values, each with its line break.
const DUMPVARS: &[u8; 10] = b"$dumpvars\n";
const END: &[u8; 5] = b"$end\n";

/// A scope of the `$scope` tree: its items in first-appearance order.
#[derive(Default)]
struct Scope {
    name: String,
    items: Vec<Item>,
}

enum Item {
    /// A column, with its leaf name.
    Var(usize, String),
    Scope(Scope),
}

impl Scope {
    fn child(&mut self, name: &str) -> &mut Scope {
        let pos = self
            .items
            .iter()
            .position(|it| matches!(it, Item::Scope(s) if s.name == name));
        let pos = pos.unwrap_or_else(|| {
            self.items.push(Item::Scope(Scope {
                name: name.to_string(),
                items: Vec::new(),
            }));
            self.items.len() - 1
        });
        match &mut self.items[pos] {
            Item::Scope(s) => s,
            Item::Var(..) => unreachable!(),
        }
    }

    fn has_var(&self, leaf: &str) -> bool {
        self.items
            .iter()
            .any(|it| matches!(it, Item::Var(_, n) if n == leaf))
    }

    fn write(&self, out: &mut String, cols: &[Col], ids: &str, depth: usize) {
        use fmt::Write as _;
        let pad = "  ".repeat(depth);
        let _ = writeln!(out, "{pad}$scope module {} $end", self.name);
        if depth == 0 {
            let _ = writeln!(out, "{pad}  $var wire 1 {} clk $end", &ids[..1]);
        }
        for it in &self.items {
            match it {
                Item::Var(k, leaf) => {
                    let c = cols[*k];
                    let _ = writeln!(
                        out,
                        "{pad}  $var wire {} {} {leaf} $end",
                        c.width,
                        &ids[c.id.0..c.id.1]
                    );
                }
                Item::Scope(s) => s.write(out, cols, ids, depth + 1),
            }
        }
        let _ = writeln!(out, "{pad}$upscope $end");
    }
}

/// A VCD-safe name part (no white space).
fn vcd_name(s: &str) -> String {
    if s.is_empty() {
        return "_".to_string();
    }
    s.chars()
        .map(|c| if c.is_whitespace() { '_' } else { c })
        .collect()
}

/// The current UTC date (or `SOURCE_DATE_EPOCH`, for reproducible dumps).
pub(crate) fn now_utc() -> String {
    let secs = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse::<u64>().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.as_secs())
                .unwrap_or(0)
        });
    utc_date(secs)
}

/// `YYYY-MM-DD HH:MM:SS UTC` for seconds since the Unix epoch.
fn utc_date(secs: u64) -> String {
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let days = (secs / 86_400) as i64;
    let tod = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02} UTC",
        tod / 3600,
        tod / 60 % 60,
        tod % 60
    )
}

/// Writes a value change dump.
///
/// The header has `$date`, `$version`, `$timescale` (from the clock period, see
/// [`VcdTimescale`]), a `chip` scope holding a `clk` signal and the selected signals in nested
/// scopes mirroring their dotted names. `clk` rises at `clock * period` and falls at the half
/// period; each clock's signal values are dumped at its rising edge. The first clock of the
/// window is a full `$dumpvars`; later clocks write changes only. The dump ends with the
/// timestamp of the end of the last clock.
pub struct VcdSink<W: Write> {
    pipe: Pipe<W, VcdRecords>,
    ts: VcdTimescale,
}

/// The text of a value change dump.
#[derive(Clone)]
struct VcdRecords {
    ts: VcdTimescale,
    /// The definitions section, from `$scope` to `$enddefinitions $end`.
    defs: String,
    date: Option<String>,
    /// The signals dumped, with the values last dumped.
    dumps: Dumps,
    /// True for the first clock of the dump (written with `$dumpvars`).
    first: bool,
    /// The first clock of the window (the end of a dump of no clock).
    start: u64,
    /// The edges' text after the clock's digits, for a clock of a power of ten ticks.
    edges: Option<Edges>,
    /// The most bytes a clock takes.
    room: usize,
}

impl VcdRecords {
    fn header(&mut self, out: &mut Chunk) {
        let date = self.date.take().unwrap_or_else(now_utc);
        out.put(b"$date\n  ");
        out.put(date.as_bytes());
        out.put(b"\n$end\n$version\n  shadelsi ");
        out.put(env!("CARGO_PKG_VERSION").as_bytes());
        out.put(b" (");
        out.put(env!("CARGO_PKG_NAME").as_bytes());
        out.put(b")");
        out.put(b"\n$end\n$timescale ");
        out.put(self.ts.to_string().as_bytes());
        out.put(b" $end\n");
        out.put(self.defs.as_bytes());
    }

    /// Write `#<t>` and a line break at `pos` (`buf` must hold `MAX_DEC + 2` bytes from it);
    /// return the position after it.
    #[inline(always)]
    fn time<D: Dst + ?Sized>(buf: &mut D, pos: usize, t: u64) -> usize {
        buf.put(pos, b"#");
        let pos = write_u64(buf, pos + 1, t);
        buf.put(pos, b"\n");
        pos + 1
    }
}

impl Record for VcdRecords {
    fn room(&self) -> usize {
        self.room
    }

    /// Dump the clock `clock` with `values` (the pipe drops clocks not after the last).
    #[inline(always)]
    fn write<D: Dst + ?Sized>(&mut self, buf: &mut D, clock: u64, values: &[u64]) -> usize {
        let first = std::mem::take(&mut self.first);
        if let Some(e) = self
            .edges
            .filter(|_| !first && (1..100_000_000).contains(&clock))
        {
            // `#`, the clock's digits (converted once, stored twice) and the edge's text.
            let (x, n) = digits(clock);
            buf.put(0, b"#");
            buf.put(1, &x.to_le_bytes());
            buf.put(1 + n, &e.rise);
            let pos = self.dumps.changes(values, false, buf, 1 + n + e.rise_len);
            buf.put(pos, b"#");
            buf.put(pos + 1, &x.to_le_bytes());
            buf.put(pos + 1 + n, &e.fall);
            return pos + 1 + n + e.fall_len;
        }
        let tpc = self.ts.ticks_per_clock;
        let rise = clock.saturating_mul(tpc);
        let mut pos = Self::time(buf, 0, rise);
        if first {
            buf.put(pos, DUMPVARS);
            pos += DUMPVARS.len();
        }
        buf.put(pos, b"1!\n");
        pos = self.dumps.changes(values, first, buf, pos + 3);
        if first {
            buf.put(pos, END);
            pos += END.len();
        }
        pos = Self::time(buf, pos, rise.saturating_add(tpc / 2));
        buf.put(pos, b"0!\n");
        pos + 3
    }
}

impl Records for VcdRecords {
    const MONOTONIC: bool = true;

    /// The header: written before the first clock, or at the end of a dump of no clock.
    fn start(&mut self, out: &mut Chunk) {
        self.header(out);
    }

    fn format(
        &mut self,
        clocks: &[u64],
        values: &[u64],
        width: usize,
        prev: Option<&[u64]>,
        out: &mut Chunk,
    ) {
        match prev {
            Some(prev) => {
                self.first = false;
                for (d, &v) in self.dumps.list.iter_mut().zip(prev) {
                    d.prev = v;
                }
            }
            None => self.first = true,
        }
        append(self, out, clocks, values, width);
    }

    /// The final timestamp: the end of the last clock.
    fn end(&mut self, last: Option<u64>, out: &mut Chunk) {
        let end = match last {
            Some(c) => c.saturating_add(1),
            None => self.start,
        };
        out.reserve(MAX_DEC + 2);
        let pos = out.pos;
        out.pos = Self::time(
            &mut out.buf[..],
            pos,
            end.saturating_mul(self.ts.ticks_per_clock),
        );
    }
}

impl<W: Write> VcdSink<W> {
    /// A sink writing the signals of `signals` that `window` selects to `out`, for a clock of
    /// `period_ns`.
    pub fn new(
        out: W,
        signals: &[Signal],
        window: &Window,
        period_ns: u32,
    ) -> Result<VcdSink<W>, TraceError> {
        let ts = VcdTimescale::from_period_ns(period_ns)?;
        let sel = window.select(signals)?;
        let mut ids = vcd_id(0);
        let mut cols = Vec::with_capacity(sel.len());
        let mut root = Scope {
            name: "chip".to_string(),
            items: Vec::new(),
        };
        for (k, &i) in sel.iter().enumerate() {
            let s = &signals[i];
            let start = ids.len();
            ids.push_str(&vcd_id(k + 1));
            cols.push(Col {
                width: s.width.clamp(1, 64),
                id: (start, ids.len()),
            });
            let parts: Vec<&str> = s.name.split('.').collect();
            let (leaf, scopes) = parts.split_last().expect("split yields at least one part");
            let mut scope = &mut root;
            for p in scopes {
                scope = scope.child(&vcd_name(p));
            }
            let leaf = vcd_name(leaf);
            if scope.has_var(&leaf) || (scopes.is_empty() && leaf == "clk") {
                return Err(TraceError::Config(format!(
                    "signal `{}` clashes with another variable of its VCD scope",
                    s.name
                )));
            }
            scope.items.push(Item::Var(k, leaf));
        }
        let mut defs = String::new();
        root.write(&mut defs, &cols, &ids, 0);
        defs.push_str("$enddefinitions $end\n");
        let mut dumps = Vec::with_capacity(cols.len());
        for c in &cols {
            let id = &ids.as_bytes()[c.id.0..c.id.1];
            let vector = c.width > 1;
            let mut text = Vec::with_capacity(SUFFIX);
            if vector {
                text.push(b' ');
            }
            text.extend_from_slice(id);
            text.push(b'\n');
            let mut suffix = [0; SUFFIX];
            suffix
                .get_mut(..text.len())
                .ok_or_else(|| TraceError::Config("too many signals for VCD ids".to_string()))?
                .copy_from_slice(&text);
            dumps.push(Dump {
                mask: mask(c.width),
                vector,
                suffix,
                suffix_len: text.len(),
                prev: 0,
            });
        }
        // Two timestamps with `1!`/`0!`, `$dumpvars` and `$end`, and every signal's change
        // (a `b`, the digits with their scratch, the suffix).
        let room = 2 * (1 + MAX_DEC + 4)
            + DUMPVARS.len()
            + END.len()
            + dumps.len() * (1 + MAX_BITS + SUFFIX);
        let records = VcdRecords {
            ts,
            defs,
            date: None,
            first: true,
            dumps: Dumps { list: dumps },
            start: window.clocks.start,
            edges: Edges::new(ts),
            room,
        };
        Ok(VcdSink {
            pipe: Pipe::new(out, records, sel, window.clocks),
            ts,
        })
    }

    /// A sink over the signals of `chip`, with the time scale from its spec's clock period.
    pub fn for_chip(
        out: W,
        chip: &shadelsi_hw::Chip,
        window: &Window,
    ) -> Result<VcdSink<W>, TraceError> {
        VcdSink::new(out, chip.signals(), window, chip.spec().clock.period_ns)
    }

    /// Write `date` as the `$date` instead of the current UTC date (or `SOURCE_DATE_EPOCH`).
    /// It has no effect once the header is written (after the first clocks).
    pub fn with_date(mut self, date: impl Into<String>) -> VcdSink<W> {
        if let Some(r) = self.pipe.formatter() {
            r.date = Some(date.into());
        }
        self
    }

    /// The time scale of the dump.
    pub fn timescale(&self) -> VcdTimescale {
        self.ts
    }

    /// Write the final timestamp, flush and return the writer, or the first write error.
    pub fn finish(self) -> io::Result<W> {
        self.pipe.finish()
    }
}

impl<W: Write + Send + 'static> VcdSink<W> {
    /// Hand the writer to the sink's worker thread, which then writes the text as well as
    /// formatting it (see [`crate::Sink::with_writer_thread`]). Call it before the first clock.
    pub fn with_writer_thread(mut self) -> VcdSink<W> {
        self.pipe.writer_thread();
        self
    }
}

impl<W: Write> Probe for VcdSink<W> {
    #[inline(always)]
    fn wanted(&self) -> u64 {
        self.pipe.wanted()
    }
    #[inline]
    fn clock(&mut self, clock: u64, values: &[u64]) {
        self.pipe.clock(clock, values);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timescales() {
        let t = VcdTimescale::from_period_ns(100).unwrap();
        assert_eq!((t.to_string().as_str(), t.ticks_per_clock), ("1 ns", 100));
        let t = VcdTimescale::from_period_ns(101).unwrap();
        assert_eq!(
            (t.to_string().as_str(), t.ticks_per_clock),
            ("1 ps", 101_000)
        );
        let t = VcdTimescale::from_period_ns(2000).unwrap();
        assert_eq!((t.to_string().as_str(), t.ticks_per_clock), ("1 us", 2));
        let t = VcdTimescale::from_period_ns(2).unwrap();
        assert_eq!((t.to_string().as_str(), t.ticks_per_clock), ("1 ns", 2));
        let t = VcdTimescale::from_period_ns(1).unwrap();
        assert_eq!((t.to_string().as_str(), t.ticks_per_clock), ("1 ps", 1000));
        assert!(VcdTimescale::from_period_ns(0).is_err());
    }

    #[test]
    fn ids_are_compact_and_distinct() {
        assert_eq!(vcd_id(0), "!");
        assert_eq!(vcd_id(93), "~");
        assert_eq!(vcd_id(94), "!!");
        let all: std::collections::HashSet<String> = (0..20_000).map(vcd_id).collect();
        assert_eq!(all.len(), 20_000);
        assert!(all
            .iter()
            .all(|s| s.bytes().all(|b| (33..=126).contains(&b))));
    }

    #[test]
    fn date_format() {
        assert_eq!(utc_date(0), "1970-01-01 00:00:00 UTC");
        assert_eq!(utc_date(951_782_400 + 3661), "2000-02-29 01:01:01 UTC");
        assert_eq!(utc_date(1_735_689_599), "2024-12-31 23:59:59 UTC");
        let d = now_utc();
        assert_eq!(d.len(), "2024-01-01 00:00:00 UTC".len(), "{d}");
    }
}
