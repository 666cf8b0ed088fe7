//! The FST sink: GTKWave's compressed waveform format, written with the `fst-writer` crate.
//! Same contents as the VCD sink (a `chip` scope with `clk` and the dotted names as nested
//! scopes, the spec's time scale, values at the rising edge), about a tenth of the size.
//!
//! The snapshots are batched as in the other sinks; the FST writer (change detection, the
//! crate's encoding and LZ4 compression, the file writes) runs on a thread of its own, which
//! owns the output, so the model's thread only copies values.

use crate::num::BIN8;
use crate::{ClockRange, TraceError, VcdTimescale, Window};
use fst_writer::{
    FstBodyWriter, FstFileType, FstHeaderWriter, FstInfo, FstScopeType, FstSignalId, FstSignalType,
    FstVarDirection, FstVarType,
};
use shadelsi_hw::{Probe, Signal};
use shadelsi_spec::mask;
use std::io::{self, Seek, Write};
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::thread::{self, JoinHandle};

/// Bytes of value changes the FST writer holds in memory before it writes a block. The crate
/// keeps each signal's changes as a linked list through one buffer and walks it to write the
/// block: a block that stays in the cache is three times faster to write than one of 16 MiB,
/// and the file is as small (the spot frame: 19.8 MB against 19.7 MB).
const FLUSH_AT: usize = 512 << 10;
/// Bytes of values in a batch handed to the writer thread.
const BATCH_BYTES: usize = 1 << 20;
/// Batches on their way to the writer thread at most.
const IN_FLIGHT: usize = 4;

fn fst_err(e: fst_writer::FstWriteError) -> io::Error {
    match e {
        fst_writer::FstWriteError::Io(e) => e,
        other => io::Error::other(other.to_string()),
    }
}

/// The FST time exponent (`10^e` seconds) of a VCD time unit.
fn exponent(unit: &str) -> i8 {
    match unit {
        "s" => 0,
        "ms" => -3,
        "us" => -6,
        "ns" => -9,
        "ps" => -12,
        _ => -15,
    }
}

/// Clocks and their values (`width` selected signals each).
#[derive(Default)]
struct Batch {
    clocks: Vec<u64>,
    values: Vec<u64>,
}

/// The writer's side: the FST body, the signals' ids and widths, and the values last written.
struct Body<W: Write + Seek> {
    w: FstBodyWriter<W>,
    clk: FstSignalId,
    ids: Vec<FstSignalId>,
    widths: Vec<u32>,
    prev: Vec<u64>,
    /// True until the first clock is written (every value is written then).
    first: bool,
    ticks_per_clock: u64,
    /// The end of the dump when no clock is written: the window's start.
    start: u64,
    /// Bytes of changes held before a block is written.
    block: usize,
    last: Option<u64>,
}

impl<W: Write + Seek> Body<W> {
    /// Write the clocks of `b`: `clk` rises with the clock's values, and falls at the half
    /// period.
    fn write(&mut self, b: &Batch) -> fst_writer::Result<()> {
        let n = self.ids.len();
        let tpc = self.ticks_per_clock;
        let mut text = [0u8; 64];
        for (k, &clock) in b.clocks.iter().enumerate() {
            let values = &b.values[k * n..(k + 1) * n];
            // The crate writes a block only right before a time change.
            if self.w.size() >= self.block {
                self.w.flush()?;
            }
            let rise = clock.saturating_mul(tpc);
            self.w.time_change(rise)?;
            self.w.signal_change(self.clk, b"1")?;
            let all = std::mem::take(&mut self.first);
            let cols = self.prev.iter_mut().zip(&self.ids).zip(&self.widths);
            for (((prev, &id), &width), &v) in cols.zip(values) {
                if all || v != *prev {
                    *prev = v;
                    self.w.signal_change(id, binary(&mut text, v, width))?;
                }
            }
            self.w.time_change(rise.saturating_add(tpc / 2))?;
            self.w.signal_change(self.clk, b"0")?;
            self.last = Some(clock);
        }
        Ok(())
    }

    /// The final time (the end of the last clock) and the file's header.
    fn finish(mut self) -> io::Result<W> {
        let end = self.last.map_or(self.start, |c| c.saturating_add(1));
        // A file with no time step does not read back: a dump of no clock at time 0 ends one
        // tick later, every value unknown.
        let end = end.saturating_mul(self.ticks_per_clock).max(1);
        self.w.time_change(end).map_err(fst_err)?;
        let mut w = self.w.finish().map_err(fst_err)?;
        w.flush()?;
        Ok(w)
    }
}

/// The `width` low bits of `v` as ASCII binary digits, most significant first.
#[inline]
fn binary(text: &mut [u8; 64], v: u64, width: u32) -> &[u8] {
    let width = width.clamp(1, 64) as usize;
    if width == 1 {
        text[63] = b'0' + (v & 1) as u8;
    } else {
        let v = v & mask(width as u32);
        for byte in 0..8 {
            let at = 56 - 8 * byte;
            let digits = BIN8[(v >> (8 * byte)) as usize & 0xff].to_le_bytes();
            text[at..at + 8].copy_from_slice(&digits);
        }
    }
    &text[64 - width..]
}

/// The thread that writes the FST file; it hands back the body when its channel closes, or
/// stops at the first error.
struct Worker<W: Write + Seek> {
    jobs: SyncSender<Batch>,
    spare: Receiver<Batch>,
    handle: JoinHandle<(Body<W>, io::Result<()>)>,
}

/// Writes an FST waveform of the selected signals: a `chip` scope with `clk` and the signals in
/// nested scopes mirroring their dotted names, the time scale from the clock period (see
/// [`VcdTimescale`]); `clk` rises at `clock * period` with the clock's values and falls at the
/// half period; the file ends at the end of the last clock. Write errors are kept for
/// [`FstSink::finish`].
pub struct FstSink<W: Write + Seek + Send + 'static> {
    /// The body, while it is not on the writer thread.
    here: Option<Body<W>>,
    worker: Option<Worker<W>>,
    /// False once a writer thread could not be started.
    spawn: bool,
    error: Option<io::Error>,
    batch: Batch,
    sel: Vec<usize>,
    /// The selected signals as a probe's wanted set.
    wanted: u64,
    cap: usize,
    clocks: ClockRange,
    last: Option<u64>,
    ts: VcdTimescale,
}

/// Scopes and variables of the hierarchy, nested by the dotted names' parts in
/// first-appearance order; `items` are (parts, column).
fn write_scopes<W: Write + Seek>(
    h: &mut FstHeaderWriter<W>,
    items: &[(Vec<&str>, usize)],
    depth: usize,
    ids: &mut [Option<FstSignalId>],
    widths: &[u32],
) -> fst_writer::Result<()> {
    let mut done = vec![false; items.len()];
    for i in 0..items.len() {
        if done[i] {
            continue;
        }
        let (parts, col) = &items[i];
        if parts.len() == depth + 1 {
            done[i] = true;
            let id = h.var(
                parts[depth],
                FstSignalType::bit_vec(widths[*col]),
                FstVarType::Wire,
                FstVarDirection::Implicit,
                None,
            )?;
            ids[*col] = Some(id);
            continue;
        }
        let name = parts[depth];
        let mut inner = Vec::new();
        for j in i..items.len() {
            let (p, _) = &items[j];
            if !done[j] && p.len() > depth + 1 && p[depth] == name {
                done[j] = true;
                inner.push(items[j].clone());
            }
        }
        h.scope(name, "", FstScopeType::Module)?;
        write_scopes(h, &inner, depth + 1, ids, widths)?;
        h.up_scope()?;
    }
    Ok(())
}

impl<W: Write + Seek + Send + 'static> FstSink<W> {
    /// A sink writing the signals of `signals` that `window` selects to `out`, for a clock of
    /// `period_ns`. The header is written now.
    pub fn new(
        out: W,
        signals: &[Signal],
        window: &Window,
        period_ns: u32,
    ) -> Result<FstSink<W>, TraceError> {
        let ts = VcdTimescale::from_period_ns(period_ns)?;
        let sel = window.select(signals)?;
        let mut names = std::collections::HashSet::new();
        let mut items = Vec::with_capacity(sel.len());
        let mut widths = Vec::with_capacity(sel.len());
        for (k, &i) in sel.iter().enumerate() {
            let s = &signals[i];
            let parts: Vec<&str> = s.name.split('.').collect();
            if s.name == "clk" || parts.iter().any(|p| p.is_empty()) || !names.insert(&s.name) {
                return Err(TraceError::Config(format!(
                    "signal `{}` clashes with another variable of its FST scope",
                    s.name
                )));
            }
            widths.push(s.width.clamp(1, 64));
            items.push((parts, k));
        }
        let info = FstInfo {
            start_time: window.clocks.start.saturating_mul(ts.ticks_per_clock),
            timescale_exponent: exponent(ts.unit),
            version: format!(
                "shadelsi {} ({})",
                env!("CARGO_PKG_VERSION"),
                env!("CARGO_PKG_NAME")
            ),
            date: crate::vcd::now_utc(),
            file_type: FstFileType::Verilog,
        };
        let header = || -> fst_writer::Result<(FstBodyWriter<W>, FstSignalId, Vec<FstSignalId>)> {
            let mut h = FstHeaderWriter::new(out, &info)?;
            h.scope("chip", "", FstScopeType::Module)?;
            let clk = h.var(
                "clk",
                FstSignalType::bit_vec(1),
                FstVarType::Wire,
                FstVarDirection::Implicit,
                None,
            )?;
            let mut ids = vec![None; items.len()];
            write_scopes(&mut h, &items, 0, &mut ids, &widths)?;
            h.up_scope()?;
            let ids = ids
                .into_iter()
                .map(|id| id.expect("every column has a var"))
                .collect();
            Ok((h.finish()?, clk, ids))
        };
        let (mut w, clk, ids) = header().map_err(|e| TraceError::Io {
            file: None,
            source: fst_err(e),
        })?;
        // Unchanged values are not handed to the writer at all.
        w.set_deduplicate(false);
        let n = sel.len();
        let body = Body {
            w,
            clk,
            ids,
            widths,
            prev: vec![0; n],
            first: true,
            ticks_per_clock: ts.ticks_per_clock,
            start: window.clocks.start,
            block: FLUSH_AT,
            last: None,
        };
        Ok(FstSink {
            here: Some(body),
            worker: None,
            spawn: true,
            error: None,
            batch: Batch::default(),
            cap: (BATCH_BYTES / (8 * (n + 1))).clamp(64, 1 << 16),
            wanted: crate::window::wanted(&sel),
            sel,
            clocks: window.clocks,
            last: None,
            ts,
        })
    }

    /// Write a block of the file each time about `bytes` of value changes are held (default
    /// 512 KiB; the writer's memory grows with it). No effect once clocks are written.
    pub fn with_block_bytes(mut self, bytes: usize) -> FstSink<W> {
        if let Some(body) = self.here.as_mut() {
            body.block = bytes.max(1);
        }
        self
    }

    /// A sink over the signals of `chip`, with the time scale from its spec's clock period.
    pub fn for_chip(
        out: W,
        chip: &shadelsi_hw::Chip,
        window: &Window,
    ) -> Result<FstSink<W>, TraceError> {
        FstSink::new(out, chip.signals(), window, chip.spec().clock.period_ns)
    }

    /// The time scale of the dump.
    pub fn timescale(&self) -> VcdTimescale {
        self.ts
    }

    fn start_worker(&mut self) {
        let Some(body) = self.here.take() else {
            return;
        };
        let (jobs, rx) = mpsc::sync_channel::<Batch>(IN_FLIGHT);
        let (back, spare) = mpsc::sync_channel::<Batch>(IN_FLIGHT + 1);
        let (give, take) = mpsc::sync_channel::<Body<W>>(1);
        let spawned = thread::Builder::new()
            .name("shadelsi-fst".to_string())
            .spawn(move || {
                let Ok(mut body) = take.recv() else {
                    unreachable!("the body is sent right after the spawn");
                };
                let mut result = Ok(());
                while let Ok(mut b) = rx.recv() {
                    if let Err(e) = body.write(&b) {
                        result = Err(fst_err(e));
                        break;
                    }
                    b.clocks.clear();
                    b.values.clear();
                    let _ = back.try_send(b);
                }
                (body, result)
            });
        match spawned {
            Ok(handle) => {
                // The body moves over only once the thread is there.
                if let Err(mpsc::SendError(b)) = give.send(body) {
                    self.spawn = false;
                    self.here = Some(b);
                    return;
                }
                self.worker = Some(Worker {
                    jobs,
                    spare,
                    handle,
                });
            }
            // No thread: the body is written on this thread.
            Err(_) => {
                self.spawn = false;
                self.here = Some(body);
            }
        }
    }

    /// Hand the batch to the writer thread (or write it here).
    #[cold]
    #[inline(never)]
    fn ship(&mut self) {
        if self.batch.clocks.is_empty() || self.error.is_some() {
            return;
        }
        if self.worker.is_none() && self.spawn {
            self.start_worker();
        }
        let next = match &self.worker {
            Some(wk) => wk.spare.try_recv().unwrap_or_default(),
            None => Batch::default(),
        };
        let b = std::mem::replace(&mut self.batch, next);
        if let Some(wk) = &self.worker {
            if wk.jobs.send(b).is_err() {
                // The thread stopped at an error; `finish` reports it.
                self.error = Some(io::Error::other("the FST writing thread stopped"));
            }
        } else if let Some(body) = self.here.as_mut() {
            if let Err(e) = body.write(&b) {
                self.error = Some(fst_err(e));
            }
        }
    }

    /// Write what is pending and the end of the dump; return the writer, or the first error.
    pub fn finish(mut self) -> io::Result<W> {
        self.ship();
        let mut error = self.error.take();
        if let Some(wk) = self.worker.take() {
            drop(wk.jobs);
            match wk.handle.join() {
                Ok((body, result)) => {
                    if let Err(e) = result {
                        error = Some(e);
                    }
                    self.here = Some(body);
                }
                Err(_) => error = Some(io::Error::other("the FST writing thread panicked")),
            }
        }
        if let Some(e) = error {
            return Err(e);
        }
        match self.here.take() {
            Some(body) => body.finish(),
            None => Err(io::Error::other("the FST writer was lost")),
        }
    }
}

impl<W: Write + Seek + Send + 'static> Probe for FstSink<W> {
    #[inline(always)]
    fn wanted(&self) -> u64 {
        self.wanted
    }
    #[inline]
    fn clock(&mut self, clock: u64, values: &[u64]) {
        if !self.clocks.contains(clock) || self.last.is_some_and(|l| clock <= l) {
            return;
        }
        self.last = Some(clock);
        let b = &mut self.batch;
        if b.clocks.is_empty() {
            b.clocks.reserve(self.cap);
            b.values.reserve(self.cap * self.sel.len());
        }
        b.clocks.push(clock);
        b.values.extend(self.sel.iter().map(|&i| values[i]));
        if b.clocks.len() >= self.cap {
            self.ship();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_digits() {
        let mut t = [0u8; 64];
        assert_eq!(binary(&mut t, 5, 4), b"0101");
        assert_eq!(binary(&mut t, 1, 1), b"1");
        assert_eq!(binary(&mut t, 2, 1), b"0");
        assert_eq!(binary(&mut t, 0x1ff, 8), b"11111111");
        let v = 0x8000_0000_0000_0001u64;
        let s = binary(&mut t, v, 64);
        assert_eq!(s.len(), 64);
        assert_eq!(s[0], b'1');
        assert_eq!(s[63], b'1');
        assert_eq!(s.iter().filter(|&&c| c == b'1').count(), 2);
        assert_eq!(binary(&mut t, 0b1011, 48).len(), 48);
        assert!(binary(&mut t, 0b1011, 48).ends_with(b"0001011"));
    }
}
