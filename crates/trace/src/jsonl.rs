//! The JSON Lines sink.

use crate::fields::Fields;
use crate::num::{write_u64, Dst, MAX_DEC};
use crate::out::{Pipe, Record, Records};
use crate::{TraceError, Window};
use shadelsi_hw::{Probe, Signal};
use std::io::{self, Write};

/// Writes one JSON object per clock in the window: `{"clock":N,"bus.valid":1,...}`.
pub struct JsonlSink<W: Write> {
    pipe: Pipe<W, JsonlRecords>,
}

/// The text of a JSON Lines trace.
#[derive(Clone)]
struct JsonlRecords {
    /// The values after `clock`.
    fields: Fields,
    /// The key before each value, `,"<name>":`.
    keys: Keys,
    /// The most bytes a record takes.
    room: usize,
}

impl Record for JsonlRecords {
    fn room(&self) -> usize {
        self.room
    }

    #[inline(always)]
    fn write<D: Dst + ?Sized>(&mut self, buf: &mut D, clock: u64, values: &[u64]) -> usize {
        buf.put(0, OPEN);
        let pos = write_u64(buf, OPEN.len(), clock);
        let keys = &self.keys;
        let pos = self
            .fields
            .write(values, buf, pos, |k, buf, pos| keys.write(k, buf, pos));
        buf.put(pos, b"}\n");
        pos + 2
    }
}

/// Independent records, nothing before or after them: the defaults.
impl Records for JsonlRecords {}

/// The keys, each padded to whole chunks and copied chunk by chunk.
#[derive(Clone)]
struct Keys {
    /// Key `k` is `text[at[k].0..][..at[k].1]`, followed by padding to whole chunks.
    text: Vec<u8>,
    at: Vec<(usize, usize)>,
}

/// Bytes a key is copied in at a time.
const CHUNK: usize = 16;

impl Keys {
    /// Bytes of every key, padding included.
    fn room(&self) -> usize {
        self.text.len()
    }

    /// Write key `k` at `pos` (`buf` must hold its padded length) and return the position
    /// after it.
    #[inline]
    fn write<D: Dst + ?Sized>(&self, k: usize, buf: &mut D, pos: usize) -> usize {
        let (start, len) = self.at[k];
        for (c, chunk) in self.text[start..start + len.div_ceil(CHUNK) * CHUNK]
            .chunks_exact(CHUNK)
            .enumerate()
        {
            if let Ok(chunk) = <&[u8; CHUNK]>::try_from(chunk) {
                buf.put(pos + c * CHUNK, chunk);
            }
        }
        pos + len
    }
}

/// The start of each record, before the clock.
const OPEN: &[u8; 9] = b"{\"clock\":";

impl<W: Write> JsonlSink<W> {
    /// A sink writing the signals of `signals` that `window` selects to `out`.
    pub fn new(out: W, signals: &[Signal], window: &Window) -> Result<JsonlSink<W>, TraceError> {
        let sel = window.select(signals)?;
        crate::window::check_columns(signals, &sel)?;
        let mut keys = Keys {
            text: Vec::new(),
            at: Vec::with_capacity(sel.len()),
        };
        for &i in &sel {
            let quoted = serde_json::to_string(&signals[i].name)
                .map_err(|e| TraceError::Config(format!("cannot encode a signal name: {e}")))?;
            let start = keys.text.len();
            keys.text.push(b',');
            keys.text.extend_from_slice(quoted.as_bytes());
            keys.text.push(b':');
            let len = keys.text.len() - start;
            keys.text.resize(start + len.div_ceil(CHUNK) * CHUNK, 0);
            keys.at.push((start, len));
        }
        let fields = Fields::new(signals, &sel, b"");
        // The opening and the clock, the keys and values, `}` and the line break.
        let room = OPEN.len() + MAX_DEC + keys.room() + fields.room() + 2;
        let records = JsonlRecords { fields, keys, room };
        Ok(JsonlSink {
            pipe: Pipe::new(out, records, sel, window.clocks),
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
        self.pipe.finish()
    }
}

impl<W: Write + Send + 'static> JsonlSink<W> {
    /// Hand the writer to the sink's worker thread, which then writes the text as well as
    /// formatting it (see [`crate::Sink::with_writer_thread`]). Call it before the first clock.
    pub fn with_writer_thread(mut self) -> JsonlSink<W> {
        self.pipe.writer_thread();
        self
    }
}

impl<W: Write> Probe for JsonlSink<W> {
    #[inline(always)]
    fn wanted(&self) -> u64 {
        self.pipe.wanted()
    }
    #[inline]
    fn clock(&mut self, clock: u64, values: &[u64]) {
        self.pipe.clock(clock, values);
    }
}
