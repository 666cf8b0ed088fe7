//! Signal traces of the shadelsi chip model: streaming writers for CSV, JSON Lines, VCD and FST,
//! and a streaming comparator for CSV and JSON Lines traces.
//!
//! Every writer is a [`shadelsi_hw::Probe`]: hand it to [`shadelsi_hw::run`] (or
//! [`shadelsi_hw::Chip::step_probed`]) and it writes one record per clock to any
//! [`std::io::Write`], with no per-clock allocation, so memory stays flat however long the run.
//! The snapshots are batched; a full batch is formatted on a worker thread the sink starts
//! (while the model runs on) and its text is written to the writer, in order, in large writes:
//! on the calling thread, or on the worker once the sink has the writer there
//! ([`Sink::with_writer_thread`], for a `Send` writer), which frees the model's thread. A
//! [`Window`] limits a trace to a clock range and to a set of signals; a sink tells the model
//! which signals it reads ([`shadelsi_hw::Probe::wanted`]), and the model captures only their
//! blocks.
//!
//! - [`CsvSink`]: a header row `clock,<signal names...>`, then one row per clock.
//! - [`JsonlSink`]: one JSON object per clock, `{"clock":N,"bus.valid":1,...}`.
//! - [`VcdSink`]: an IEEE 1364-2005 (section 18) value change dump with the dotted signal names
//!   as nested scopes under `chip`, a `clk` signal, and a time scale derived from the spec's clock
//!   period.
//! - [`FstSink`]: the same waveform as GTKWave's compressed FST format, to a seekable writer,
//!   encoded here from the integers (no FST crate: see `fst.rs`): each batch is a value change
//!   block, LZ4-packed ([`FstPack`]), encoded on the worker thread like the text formats.
//! - [`gtkw_save_file`]: a GTKWave save file for such a waveform (a group per block of the
//!   chip, a radix per signal, a clock range in view); [`FirstSpan`] finds the first span's
//!   clocks for it during the run.
//!
//! CSV and JSON Lines hold each value as the integer the register holds: unsigned decimal for
//! unsigned signals, signed decimal (sign-extended from the signal's width) for signed ones. VCD
//! holds the raw bit pattern.
//!
//! [`diff_traces`] and [`diff_trace_files`] compare two CSV or JSON Lines traces clock by clock
//! and signal by signal, reading both line by line, and return a [`DiffReport`].
//!
//! This crate depends only on the spec and hw crates of the workspace; it must not depend on the
//! scene, setup, reference or CLI crates.

use std::fmt;
use std::io;
use std::path::Path;
use std::str::FromStr;

mod csv;
mod diff;
mod fields;
mod fst;
mod fst_block;
mod fst_chain;
mod fst_head;
mod gtkw;
mod jsonl;
mod num;
mod out;
mod vcd;
mod window;

pub use csv::CsvSink;
pub use diff::{diff_trace_files, diff_traces, DiffReport, Divergence, LengthMismatch, Side};
pub use fst::{FstOptions, FstSink, FST_BLOCK_CLOCKS};
pub use fst_block::FstPack;
pub use gtkw::{
    gtkw_first_span_view, gtkw_group, gtkw_group_count, gtkw_save_file, gtkw_trace_name, FirstSpan,
    GtkwView, GTKW_GROUPS,
};
pub use jsonl::JsonlSink;
pub use num::{format_vcd_vector, signed_value};
pub use vcd::{vcd_id, VcdSink, VcdTimescale};
pub use window::{ClockRange, Window};

/// A value as a trace file holds it: wide enough for every unsigned and signed 64-bit register.
pub type TraceValue = i128;

/// Where in a trace a parse error is: the file (once the caller knows it), the 1-based line, and
/// the 1-based column or the field.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Location {
    pub file: Option<String>,
    /// Which of two compared traces, when the file is not known.
    pub side: Option<Side>,
    pub line: u64,
    pub column: Option<usize>,
    pub field: Option<String>,
}

impl Location {
    /// A position in an unnamed input.
    pub fn line(line: u64) -> Location {
        Location {
            file: None,
            side: None,
            line,
            column: None,
            field: None,
        }
    }
    pub fn column(mut self, column: usize) -> Location {
        self.column = Some(column);
        self
    }
    pub fn field(mut self, field: impl Into<String>) -> Location {
        self.field = Some(field.into());
        self
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.file, self.side) {
            (Some(file), _) => write!(f, "{file}:{}", self.line)?,
            (None, Some(side)) => write!(f, "trace {side}: line {}", self.line)?,
            (None, None) => write!(f, "line {}", self.line)?,
        }
        if let Some(c) = self.column {
            write!(f, ":{c}")?;
        }
        if let Some(field) = &self.field {
            write!(f, ": field `{field}`")?;
        }
        Ok(())
    }
}

fn file_prefix(file: &Option<String>) -> String {
    match file {
        Some(f) => format!("{f}: "),
        None => String::new(),
    }
}

/// Errors of trace configuration, writing and comparison.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    /// A clock window that does not parse, is reversed or is empty.
    #[error("invalid clock window `{text}`: {msg}")]
    Window { text: String, msg: String },
    /// A signal filter names a signal (or scope) the chip does not have.
    #[error(
        "unknown signal `{name}`; give signal names or the scopes they are in (e.g. `bus`, \
         `array.d`), from: {}",
        valid.join(", ")
    )]
    UnknownSignal { name: String, valid: Vec<String> },
    /// A format name that is not `csv`, `jsonl`/`ndjson` or `vcd`.
    #[error("unknown trace format `{0}`: expected csv, jsonl (or ndjson) or vcd")]
    UnknownFormat(String),
    /// A path whose extension names no trace format.
    #[error("{path}: cannot tell the trace format from the extension: expected .csv, .jsonl, .ndjson or .vcd")]
    UnknownExtension { path: String },
    /// The comparator reads CSV and JSON Lines only.
    #[error("{}cannot compare {format} traces: only CSV and JSON Lines traces can be compared", file_prefix(.file))]
    Unsupported {
        file: Option<String>,
        format: Format,
    },
    /// A sink setting that cannot be written (zero clock period, clashing names).
    #[error("{0}")]
    Config(String),
    /// Reading or writing failed.
    #[error("{}{source}", file_prefix(.file))]
    Io {
        file: Option<String>,
        #[source]
        source: io::Error,
    },
    /// A trace that does not parse: a bad row, a wrong field count, bad JSON, a non-integer value.
    #[error("{at}: {msg}")]
    Parse { at: Location, msg: String },
}

impl TraceError {
    /// The same error, naming `file` as the input it came from (parse and I/O errors).
    pub fn in_file(self, file: impl Into<String>) -> TraceError {
        let file = Some(file.into());
        match self {
            TraceError::Parse { mut at, msg } => {
                at.file = file;
                TraceError::Parse { at, msg }
            }
            TraceError::Io { source, .. } => TraceError::Io { file, source },
            TraceError::Unsupported { format, .. } => TraceError::Unsupported { file, format },
            other => other,
        }
    }

    pub(crate) fn parse(at: Location, msg: impl Into<String>) -> TraceError {
        TraceError::Parse {
            at,
            msg: msg.into(),
        }
    }
}

impl From<io::Error> for TraceError {
    fn from(source: io::Error) -> TraceError {
        TraceError::Io { file: None, source }
    }
}

/// A trace file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    Csv,
    Jsonl,
    Vcd,
}

impl Format {
    /// The format a path's extension names: `.csv`, `.jsonl` or `.ndjson`, `.vcd` (any case).
    pub fn from_path(path: &Path) -> Result<Format, TraceError> {
        let unknown = || TraceError::UnknownExtension {
            path: path.display().to_string(),
        };
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .ok_or_else(unknown)?;
        match ext.to_ascii_lowercase().as_str() {
            "csv" => Ok(Format::Csv),
            "jsonl" | "ndjson" => Ok(Format::Jsonl),
            "vcd" => Ok(Format::Vcd),
            _ => Err(unknown()),
        }
    }

    /// The usual file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Jsonl => "jsonl",
            Format::Vcd => "vcd",
        }
    }
}

impl FromStr for Format {
    type Err = TraceError;
    fn from_str(s: &str) -> Result<Format, TraceError> {
        match s.to_ascii_lowercase().as_str() {
            "csv" => Ok(Format::Csv),
            "jsonl" | "ndjson" | "json-lines" => Ok(Format::Jsonl),
            "vcd" => Ok(Format::Vcd),
            _ => Err(TraceError::UnknownFormat(s.to_string())),
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::Csv => "CSV",
            Format::Jsonl => "JSON Lines",
            Format::Vcd => "VCD",
        })
    }
}

/// Any of the three sinks, chosen at run time (for example from [`Format::from_path`]).
pub enum Sink<W: io::Write> {
    Csv(CsvSink<W>),
    Jsonl(JsonlSink<W>),
    Vcd(VcdSink<W>),
}

impl<W: io::Write> Sink<W> {
    /// A sink of `format` writing the signals of `chip` selected by `window` to `out`.
    pub fn for_chip(
        format: Format,
        out: W,
        chip: &shadelsi_hw::Chip,
        window: &Window,
    ) -> Result<Sink<W>, TraceError> {
        Sink::new(
            format,
            out,
            chip.signals(),
            window,
            chip.spec().clock.period_ns,
        )
    }

    /// A sink of `format` over `signals` (the VCD time scale comes from `period_ns`).
    pub fn new(
        format: Format,
        out: W,
        signals: &[shadelsi_hw::Signal],
        window: &Window,
        period_ns: u32,
    ) -> Result<Sink<W>, TraceError> {
        Ok(match format {
            Format::Csv => Sink::Csv(CsvSink::new(out, signals, window)?),
            Format::Jsonl => Sink::Jsonl(JsonlSink::new(out, signals, window)?),
            Format::Vcd => Sink::Vcd(VcdSink::new(out, signals, window, period_ns)?),
        })
    }

    /// Flush (VCD: write the final timestamp) and return the writer, or the first write error.
    pub fn finish(self) -> io::Result<W> {
        match self {
            Sink::Csv(s) => s.finish(),
            Sink::Jsonl(s) => s.finish(),
            Sink::Vcd(s) => s.finish(),
        }
    }
}

impl<W: io::Write + Send + 'static> Sink<W> {
    /// Hand the writer to the sink's worker thread, which then writes the text as well as
    /// formatting it, so the model's thread neither formats (but for a batch now and then,
    /// while the worker is behind) nor waits on the writes. Call it before the first clock;
    /// if no thread can be started the sink writes on the calling thread, as without it.
    pub fn with_writer_thread(self) -> Sink<W> {
        match self {
            Sink::Csv(s) => Sink::Csv(s.with_writer_thread()),
            Sink::Jsonl(s) => Sink::Jsonl(s.with_writer_thread()),
            Sink::Vcd(s) => Sink::Vcd(s.with_writer_thread()),
        }
    }
}

impl<W: io::Write> shadelsi_hw::Probe for Sink<W> {
    #[inline]
    fn wanted(&self) -> u64 {
        match self {
            Sink::Csv(s) => s.wanted(),
            Sink::Jsonl(s) => s.wanted(),
            Sink::Vcd(s) => s.wanted(),
        }
    }
    #[inline]
    fn clock(&mut self, clock: u64, values: &[u64]) {
        match self {
            Sink::Csv(s) => s.clock(clock, values),
            Sink::Jsonl(s) => s.clock(clock, values),
            Sink::Vcd(s) => s.clock(clock, values),
        }
    }
}
