//! The CSV sink.

use crate::fields::Fields;
use crate::num::{write_u64, Dst, MAX_DEC};
use crate::out::{Chunk, Pipe, Record, Records};
use crate::{TraceError, Window};
use shadelsi_hw::{Probe, Signal};
use std::io::{self, Write};

/// Writes a header row `clock,<signal names...>` and then one row per clock in the window.
pub struct CsvSink<W: Write> {
    pipe: Pipe<W, CsvRecords>,
}

/// The text of a CSV trace.
#[derive(Clone)]
struct CsvRecords {
    /// The header row.
    header: Vec<u8>,
    /// The columns after `clock`, each `,<value>`.
    fields: Fields,
    /// The most bytes a row takes: the clock, the fields and the line break.
    room: usize,
}

impl Record for CsvRecords {
    fn room(&self) -> usize {
        self.room
    }

    #[inline(always)]
    fn write<D: Dst + ?Sized>(&mut self, buf: &mut D, clock: u64, values: &[u64]) -> usize {
        let pos = write_u64(buf, 0, clock);
        let pos = self.fields.write(values, buf, pos, |_, _, pos| pos);
        buf.put(pos, b"\n");
        pos + 1
    }
}

impl Records for CsvRecords {
    fn start(&mut self, out: &mut Chunk) {
        out.put(&self.header);
    }
}

/// Append a CSV field, quoted when it holds a comma, a quote or a line break.
pub(crate) fn push_field(buf: &mut Vec<u8>, s: &str) {
    if s.contains([',', '"', '\n', '\r']) {
        buf.push(b'"');
        for b in s.bytes() {
            if b == b'"' {
                buf.push(b'"');
            }
            buf.push(b);
        }
        buf.push(b'"');
    } else {
        buf.extend_from_slice(s.as_bytes());
    }
}

impl<W: Write> CsvSink<W> {
    /// A sink writing the signals of `signals` that `window` selects to `out`.
    pub fn new(out: W, signals: &[Signal], window: &Window) -> Result<CsvSink<W>, TraceError> {
        let sel = window.select(signals)?;
        crate::window::check_columns(signals, &sel)?;
        let fields = Fields::new(signals, &sel, b",");
        let mut header = b"clock".to_vec();
        for &i in &sel {
            header.push(b',');
            push_field(&mut header, &signals[i].name);
        }
        header.push(b'\n');
        let records = CsvRecords {
            header,
            room: MAX_DEC + fields.room() + 1,
            fields,
        };
        Ok(CsvSink {
            pipe: Pipe::new(out, records, sel, window.clocks),
        })
    }

    /// A sink over the signals of `chip`.
    pub fn for_chip(
        out: W,
        chip: &shadelsi_hw::Chip,
        window: &Window,
    ) -> Result<CsvSink<W>, TraceError> {
        CsvSink::new(out, chip.signals(), window)
    }

    /// Flush and return the writer, or the first write error.
    pub fn finish(self) -> io::Result<W> {
        self.pipe.finish()
    }
}

impl<W: Write + Send + 'static> CsvSink<W> {
    /// Hand the writer to the sink's worker thread, which then writes the text as well as
    /// formatting it (see [`crate::Sink::with_writer_thread`]). Call it before the first clock.
    pub fn with_writer_thread(mut self) -> CsvSink<W> {
        self.pipe.writer_thread();
        self
    }
}

impl<W: Write> Probe for CsvSink<W> {
    #[inline(always)]
    fn wanted(&self) -> u64 {
        self.pipe.wanted()
    }
    #[inline]
    fn clock(&mut self, clock: u64, values: &[u64]) {
        self.pipe.clock(clock, values);
    }
}
