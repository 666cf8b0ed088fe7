//! The FST sink: GTKWave's compressed waveform format, encoded here from the snapshots'
//! integers. Same contents as the VCD sink (a `chip` scope with `clk` and the dotted names as
//! nested scopes, the spec's time scale, values at the rising edge), a fraction of the size.
//!
//! It is a format of the trace pipeline (crates/trace/src/out.rs): each batch of clocks is one
//! value change block, complete in itself (crates/trace/src/fst_block.rs), encoded on the
//! pipeline's worker thread or on the calling thread while the worker is behind, and written
//! in order. The end of the dump (a block of the final time) and the header's end time and
//! block count are written by [`FstSink::finish`], which seeks back to the header.
//!
//! The encoder is our own rather than the `fst-writer` crate's: that crate takes each value
//! as a string of ASCII digits and packs it digit by digit (15,785 instructions a traced clock
//! of the bench's stress stream, callgrind), and libfst's own 64-bit entry point makes digits
//! first too. Taking the integers, a traced clock costs about a ninth of that (the generated
//! `trace-instructions` block of docs/results.md), for a file 1 to 2 % larger.

use crate::fst_block::{Blocks, FstPack, Shape, Tally};
use crate::fst_head::{header, patch_header, HeadInfo, Hierarchy};
use crate::out::Pipe;
use crate::{TraceError, VcdTimescale, Window};
use shadelsi_hw::{Probe, Signal};
use std::io::{self, Seek, Write};
use std::sync::{Arc, Mutex};

/// Clocks in a value change block by default (see [`FstOptions::block_clocks`]).
pub const FST_BLOCK_CLOCKS: usize = 16_384;
/// Clocks in a block at most: a block's time-table entries (two a clock) and chain offsets
/// stay well inside the 32-bit words readers keep them in.
const MAX_BLOCK_CLOCKS: usize = 1 << 20;

/// How an FST file is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FstOptions {
    /// Clocks in each value change block (1 to 2^20; default [`FST_BLOCK_CLOCKS`]). A block is
    /// one batch of the pipeline: longer blocks pack a little better and hold more memory
    /// (eight bytes a selected signal a clock, for several batches in flight).
    pub block_clocks: usize,
    /// How the chains of changes are packed (default LZ4).
    pub pack: FstPack,
}

impl Default for FstOptions {
    fn default() -> FstOptions {
        FstOptions {
            block_clocks: FST_BLOCK_CLOCKS,
            pack: FstPack::default(),
        }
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

/// Writes an FST waveform of the selected signals: a `chip` scope with `clk` and the signals in
/// nested scopes mirroring their dotted names, the time scale from the clock period (see
/// [`VcdTimescale`]); `clk` rises at `clock * period` with the clock's values and falls at the
/// half period; the file ends at the end of the last clock. Before the first traced clock (at
/// times from 0) every value is unknown. Write errors are kept for [`FstSink::finish`]. The
/// blocks are encoded on the pipeline's worker (or here while it is behind) and written here,
/// as the end needs the writer to seek. A sink dropped without `finish` leaves a file without
/// its end block and header counts, which readers refuse: write it atomically, as the CLI does.
pub struct FstSink<W: Write + Seek> {
    pipe: Pipe<W, Blocks>,
    shape: Arc<Shape>,
    tally: Arc<Mutex<Tally>>,
    /// The window's first clock: the end of a dump of no clock.
    start: u64,
    ts: VcdTimescale,
}

/// Scopes and variables of the hierarchy, nested by the dotted names' parts in
/// first-appearance order; `items` are (parts, column). Returns the columns in handle order.
fn write_scopes(
    h: &mut Hierarchy,
    items: &[(Vec<&str>, usize)],
    depth: usize,
    widths: &[u32],
    order: &mut Vec<usize>,
) {
    let mut done = vec![false; items.len()];
    for i in 0..items.len() {
        if done[i] {
            continue;
        }
        let (parts, col) = &items[i];
        if parts.len() == depth + 1 {
            done[i] = true;
            h.var(parts[depth], widths[*col]);
            order.push(*col);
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
        h.scope(name);
        write_scopes(h, &inner, depth + 1, widths, order);
        h.up_scope();
    }
}

impl<W: Write + Seek> FstSink<W> {
    /// A sink writing the signals of `signals` that `window` selects to `out`, for a clock of
    /// `period_ns`, with the default [`FstOptions`].
    pub fn new(
        out: W,
        signals: &[Signal],
        window: &Window,
        period_ns: u32,
    ) -> Result<FstSink<W>, TraceError> {
        FstSink::with_options(out, signals, window, period_ns, FstOptions::default())
    }

    /// [`FstSink::new`] with `options`. Nothing is written before the first block (or
    /// [`FstSink::finish`]).
    pub fn with_options(
        out: W,
        signals: &[Signal],
        window: &Window,
        period_ns: u32,
        options: FstOptions,
    ) -> Result<FstSink<W>, TraceError> {
        let ts = VcdTimescale::from_period_ns(period_ns)?;
        let sel = window.select(signals)?;
        if !(1..=MAX_BLOCK_CLOCKS).contains(&options.block_clocks) {
            return Err(TraceError::Config(format!(
                "FST block of {} clocks: expected 1 to {MAX_BLOCK_CLOCKS}",
                options.block_clocks
            )));
        }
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
        let mut h = Hierarchy::default();
        h.scope("chip");
        h.var("clk", 1);
        let mut order = Vec::with_capacity(sel.len());
        write_scopes(&mut h, &items, 0, &widths, &mut order);
        h.up_scope();
        let version = format!(
            "shadelsi {} ({})",
            env!("CARGO_PKG_VERSION"),
            env!("CARGO_PKG_NAME")
        );
        let mut head = Vec::new();
        header(
            &mut head,
            &HeadInfo {
                timescale: exponent(ts.unit),
                version: &version,
                date: &crate::vcd::now_utc(),
                scopes: h.scopes,
                vars: h.widths.len() as u64,
                handles: h.widths.len() as u64,
            },
        );
        h.write(&mut head);
        let shape = Arc::new(Shape {
            cols: order.iter().map(|&c| (c, widths[c])).collect(),
            ticks_per_clock: ts.ticks_per_clock,
            pack: options.pack,
            block_clocks: options.block_clocks,
            head,
        });
        let tally = Arc::new(Mutex::new(Tally::default()));
        let blocks = Blocks::new(shape.clone(), tally.clone());
        Ok(FstSink {
            pipe: Pipe::new(out, blocks, sel, window.clocks),
            shape,
            tally,
            start: window.clocks.start,
            ts,
        })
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

    /// Write what is pending, the end of the dump (the end of the last clock, or the window's
    /// start for a dump of no clock, at least one tick: a file with no time does not read back) and
    /// the header's end time and block count; return the writer, or the first error.
    pub fn finish(self) -> io::Result<W> {
        let mut w = self.pipe.finish()?;
        let t = self.tally.lock().unwrap_or_else(|e| e.into_inner());
        let tpc = self.ts.ticks_per_clock;
        let (start, end, values) = match &t.last {
            Some((c, v)) => {
                let rise = c.saturating_mul(tpc);
                (rise + tpc / 2, rise.saturating_add(tpc), Some(&v[..]))
            }
            None => (0, self.start.saturating_mul(tpc).max(1), None),
        };
        w.write_all(&self.shape.end_block(start, end, values))?;
        patch_header(&mut w, end, t.blocks + 1)?;
        w.flush()?;
        Ok(w)
    }
}

impl<W: Write + Seek> Probe for FstSink<W> {
    #[inline(always)]
    fn wanted(&self) -> u64 {
        self.pipe.wanted()
    }
    #[inline]
    fn clock(&mut self, clock: u64, values: &[u64]) {
        self.pipe.clock(clock, values);
    }
}
