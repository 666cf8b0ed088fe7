//! The JSON Lines sink.

use crate::num::{push_u64, push_value};
use crate::out::Out;
use crate::{ClockRange, TraceError, Window};
use shadelsi_hw::{Probe, Signal};
use std::io::{self, Write};

/// Writes one JSON object per clock in the window: `{"clock":N,"bus.valid":1,...}`.
pub struct JsonlSink<W: Write> {
    out: Out<W>,
    clocks: ClockRange,
    /// (index into the snapshot, width, signed) of each key.
    cols: Vec<(usize, u32, bool)>,
    /// `,"<name>":` for each key, concatenated; `ends[k]` is where key `k`'s text ends.
    keys: Vec<u8>,
    ends: Vec<usize>,
}

impl<W: Write> JsonlSink<W> {
    /// A sink writing the signals of `signals` that `window` selects to `out`.
    pub fn new(out: W, signals: &[Signal], window: &Window) -> Result<JsonlSink<W>, TraceError> {
        let sel = window.select(signals)?;
        crate::window::check_columns(signals, &sel)?;
        let mut keys = Vec::new();
        let mut ends = Vec::with_capacity(sel.len());
        for &i in &sel {
            keys.push(b',');
            let quoted = serde_json::to_string(&signals[i].name)
                .map_err(|e| TraceError::Config(format!("cannot encode a signal name: {e}")))?;
            keys.extend_from_slice(quoted.as_bytes());
            keys.push(b':');
            ends.push(keys.len());
        }
        Ok(JsonlSink {
            out: Out::new(out),
            clocks: window.clocks,
            cols: sel
                .iter()
                .map(|&i| (i, signals[i].width, signals[i].signed))
                .collect(),
            keys,
            ends,
        })
    }

    /// A sink over the signals of `chip`.
    pub fn for_chip(
        out: W,
        chip: &shadelsi_hw::Chip,
        window: &Window,
    ) -> Result<JsonlSink<W>, TraceError> {
        JsonlSink::new(out, chip.signals(), window)
    }

    /// Flush and return the writer, or the first write error.
    pub fn finish(self) -> io::Result<W> {
        self.out.finish()
    }
}

impl<W: Write> Probe for JsonlSink<W> {
    #[inline]
    fn clock(&mut self, clock: u64, values: &[u64]) {
        if !self.clocks.contains(clock) || self.out.failed() {
            return;
        }
        let line = &mut self.out.line;
        line.extend_from_slice(b"{\"clock\":");
        push_u64(line, clock);
        let mut start = 0;
        for (&(i, w, s), &end) in self.cols.iter().zip(&self.ends) {
            line.extend_from_slice(&self.keys[start..end]);
            start = end;
            push_value(line, values[i], w, s);
        }
        line.extend_from_slice(b"}\n");
        self.out.emit();
    }
}
