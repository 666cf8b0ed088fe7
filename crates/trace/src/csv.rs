//! The CSV sink.

use crate::num::{push_u64, push_value};
use crate::out::Out;
use crate::{ClockRange, TraceError, Window};
use shadelsi_hw::{Probe, Signal};
use std::io::{self, Write};

/// Writes a header row `clock,<signal names...>` and then one row per clock in the window.
pub struct CsvSink<W: Write> {
    out: Out<W>,
    clocks: ClockRange,
    /// (index into the snapshot, width, signed) of each column.
    cols: Vec<(usize, u32, bool)>,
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
        let mut out = Out::new(out);
        out.line.extend_from_slice(b"clock");
        for &i in &sel {
            out.line.push(b',');
            push_field(&mut out.line, &signals[i].name);
        }
        out.line.push(b'\n');
        out.emit();
        Ok(CsvSink {
            out,
            clocks: window.clocks,
            cols: sel
                .iter()
                .map(|&i| (i, signals[i].width, signals[i].signed))
                .collect(),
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
        self.out.finish()
    }
}

impl<W: Write> Probe for CsvSink<W> {
    #[inline]
    fn clock(&mut self, clock: u64, values: &[u64]) {
        if !self.clocks.contains(clock) || self.out.failed() {
            return;
        }
        let line = &mut self.out.line;
        push_u64(line, clock);
        for &(i, w, s) in &self.cols {
            line.push(b',');
            push_value(line, values[i], w, s);
        }
        line.push(b'\n');
        self.out.emit();
    }
}
