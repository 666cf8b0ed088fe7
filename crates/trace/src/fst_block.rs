//! FST value change blocks, encoded straight from a batch's integer values.
//!
//! A block is complete in itself: its start and end time, a frame (every handle's value at the
//! start time, as ASCII digits), the wave data (one chain of changes per handle that changes),
//! the position table of those chains, and the time table (the block's times, a varint delta
//! each). A chain entry is the distance in time-table entries from the handle's previous
//! change (from entry 0 for its first), then the value: for a 1-bit handle both in one varint,
//! `delta << 2 | bit << 1`; for a wider one `delta << 1`, then its bits most significant first,
//! packed into whole bytes and padded with zeros at the end.
//!
//! So a batch of clocks, with the values of the record before it, is a block that any thread
//! can encode: this is a [`Records`] format of the trace pipeline (crates/trace/src/out.rs),
//! whose batches become blocks. Each clock has two time-table entries, `clk` rising with the
//! clock's values and falling at the half period.

use crate::fst_chain::Chains;
use crate::fst_head::{put_svarint, put_varint, BLOCK_VALUE_CHANGES};
use crate::num::Dst;
use crate::out::{Chunk, Record, Records};
use lz4_flex::block::{compress_into_with_table, get_maximum_output_size, CompressTable};
use std::sync::{Arc, Mutex};

/// How the chains of a value change block are packed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FstPack {
    /// Each chain that shrinks under LZ4 is stored LZ4-packed (GTKWave's `fst4` packing, which
    /// every FST reader reads), the others as they are.
    #[default]
    Lz4,
    /// Every chain as it is: larger files, written faster.
    Raw,
}

impl std::str::FromStr for FstPack {
    type Err = String;
    fn from_str(s: &str) -> Result<FstPack, String> {
        match s.to_ascii_lowercase().as_str() {
            "lz4" => Ok(FstPack::Lz4),
            "raw" | "none" => Ok(FstPack::Raw),
            other => Err(format!(
                "unknown FST packing `{other}`: expected lz4 or raw"
            )),
        }
    }
}

impl std::fmt::Display for FstPack {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FstPack::Lz4 => "lz4",
            FstPack::Raw => "raw",
        })
    }
}

/// The wave data's pack type byte: LZ4 (a chain's length 0 says it is stored as it is).
const PACK_LZ4: u8 = b'4';
/// Bytes of a chain's start packed to see whether the chain packs.
const PROBE: usize = 2048;
/// Chains shorter than this are stored as they are (as libfst does: LZ4 does not pay there).
const MIN_PACK: usize = 32;
/// Bytes of the varint of a chain's length at most.
const MAX_VLI: usize = 10;

/// What every block of a file shares: the handles' columns and widths, and the clock.
pub(crate) struct Shape {
    /// The handles after `clk` (handle `k + 2` is `cols[k]`): the column in a batch's values
    /// and the width.
    pub cols: Vec<(usize, u32)>,
    pub ticks_per_clock: u64,
    pub pack: FstPack,
    /// Clocks in a block (the pipe's batch).
    pub block_clocks: usize,
    /// The file before the first block: header, hierarchy, geometry.
    pub head: Vec<u8>,
}

impl Shape {
    /// The handles, `clk` included.
    pub fn handles(&self) -> usize {
        self.cols.len() + 1
    }

    /// A block of one time `end` with no change, whose frame holds `values` (all unknown when
    /// `None`): the end of the dump.
    pub fn end_block(&self, start: u64, end: u64, values: Option<&[u64]>) -> Vec<u8> {
        let mut b = BlockWriter::begin(Vec::new(), start, end);
        frame(&mut b.out, self, values);
        let handles = self.handles();
        put_varint(&mut b.out, handles as u64);
        b.out.push(PACK_LZ4);
        let mut positions = Vec::new();
        put_varint(&mut positions, (handles as u64) << 1);
        b.out.extend_from_slice(&positions);
        b.out
            .extend_from_slice(&(positions.len() as u64).to_be_bytes());
        let mut times = Vec::new();
        put_varint(&mut times, end);
        b.out.extend_from_slice(&times);
        for v in [times.len() as u64, times.len() as u64, 1] {
            b.out.extend_from_slice(&v.to_be_bytes());
        }
        b.finish(0)
    }
}

/// The first clock after the batches formatted so far, and its values: the end of the dump.
#[derive(Default)]
pub(crate) struct Tally {
    pub blocks: u64,
    /// The last clock formatted and its values (in batch column order).
    pub last: Option<(u64, Vec<u64>)>,
}

/// LZ4 hash tables of each formatter's own (a clone starts with new ones): one for inputs
/// below 64 KiB (16-bit positions), one for longer ones. The table is chosen by the input's
/// length alone, so a chain packs to the same bytes whichever thread packs it (a table
/// `lz4_flex` upgrades in place would make the bytes depend on what it packed before).
struct Lz4Table {
    small: CompressTable,
    large: CompressTable,
}

impl Lz4Table {
    fn new() -> Lz4Table {
        Lz4Table {
            small: CompressTable::small(),
            large: CompressTable::large(),
        }
    }

    /// Pack `data` into `out`; the packed length.
    fn pack(&mut self, data: &[u8], out: &mut [u8]) -> Option<usize> {
        let table = if data.len() >= usize::from(u16::MAX) {
            &mut self.large
        } else {
            &mut self.small
        };
        compress_into_with_table(data, out, table).ok()
    }
}

impl Clone for Lz4Table {
    fn clone(&self) -> Lz4Table {
        Lz4Table::new()
    }
}

/// The stored `clk` chain of a block of `.0` clocks (a clone starts empty).
#[derive(Default)]
struct ClkCache(usize, Chunk);

impl Clone for ClkCache {
    fn clone(&self) -> ClkCache {
        ClkCache::default()
    }
}

/// The FST block format of the trace pipeline (see the module doc).
#[derive(Clone)]
pub(crate) struct Blocks {
    shape: Arc<Shape>,
    tally: Arc<Mutex<Tally>>,
    chains: Chains,
    /// The `clk` chain of a block of `clk.0` clocks (the same in every block of that many).
    clk: ClkCache,
    times: Vec<u8>,
    positions: Vec<u8>,
    table: Lz4Table,
}

impl Blocks {
    pub fn new(shape: Arc<Shape>, tally: Arc<Mutex<Tally>>) -> Blocks {
        // The widths in column order.
        let mut widths = vec![1; shape.cols.len()];
        for &(col, w) in &shape.cols {
            widths[col] = w;
        }
        Blocks {
            chains: Chains::new(&widths),
            shape,
            tally,
            clk: ClkCache::default(),
            times: Vec::new(),
            positions: Vec::new(),
            table: Lz4Table::new(),
        }
    }

    /// The `clk` chain of a block of `m` clocks as stored (packed), and its unpacked length:
    /// rising at entry 0 (from the frame's 0, or unknown before the first record), then
    /// falling and rising an entry apart. The same in every block of `m` clocks: made once.
    fn clk_chain(&mut self, m: usize) -> (&[u8], usize) {
        if self.clk.0 != m {
            let mut c = Vec::with_capacity(2 * m);
            c.push(1 << 1);
            for e in 1..2 * m {
                c.push((1 << 2) | (((e & 1 == 0) as u8) << 1));
            }
            self.clk.1.pos = 0;
            put_chain(&mut self.clk.1, &c, self.shape.pack, &mut self.table);
            self.clk.0 = m;
        }
        (self.clk.1.bytes(), 2 * m)
    }

    /// The time table of `clocks`: a rise and a fall each, as varint deltas from 0.
    fn time_table(&mut self, clocks: &[u64]) {
        let tpc = self.shape.ticks_per_clock;
        let half = tpc / 2;
        self.times.clear();
        let mut at = 0u64;
        for &c in clocks {
            let rise = c.saturating_mul(tpc);
            put_varint(&mut self.times, rise - at);
            put_varint(&mut self.times, half);
            at = rise + half;
        }
    }

    /// Append the block of a batch whose chains and time table are filled.
    fn write_block(&mut self, clocks: &[u64], prev: Option<&[u64]>, out: &mut Chunk) {
        let tpc = self.shape.ticks_per_clock;
        let half = tpc / 2;
        let first = clocks[0].saturating_mul(tpc);
        // The block starts where the previous one ended (the fall of the clock before), the
        // first one at 0.
        let start = match prev {
            Some(_) => first.saturating_sub(tpc - half),
            None => 0,
        };
        let end = clocks[clocks.len() - 1].saturating_mul(tpc) + half;
        let mut head = BlockWriter::begin(Vec::new(), start, end);
        frame(&mut head.out, &self.shape, prev);
        let handles = self.shape.handles();
        put_varint(&mut head.out, handles as u64);
        let block_at = out.pos;
        out.put(&head.out);
        // The wave data, positions from the pack type byte.
        let vc_start = out.pos;
        out.put(&[PACK_LZ4]);
        self.positions.clear();
        let pack = self.shape.pack;
        let mut at_prev = 0usize;
        let mut zeros = 0u64;
        let mut memory = 0u64;
        let m = clocks.len();
        // `clk` (handle 1) first, at position 1.
        let (clk, clk_len) = self.clk_chain(m);
        out.put(clk);
        put_svarint(&mut self.positions, (1 << 1) | 1);
        at_prev += 1;
        memory += clk_len as u64;
        let (chains, table) = (&self.chains, &mut self.table);
        for &(col, _) in &self.shape.cols {
            let data = chains.chain(col);
            if data.is_empty() {
                zeros += 1;
                continue;
            }
            if zeros > 0 {
                put_varint(&mut self.positions, zeros << 1);
                zeros = 0;
            }
            let at = out.pos - vc_start;
            put_svarint(&mut self.positions, (((at - at_prev) as i64) << 1) | 1);
            at_prev = at;
            memory += data.len() as u64;
            put_chain(out, data, pack, table);
        }
        if zeros > 0 {
            put_varint(&mut self.positions, zeros << 1);
        }
        out.put(&self.positions);
        out.put(&(self.positions.len() as u64).to_be_bytes());
        put_time_table(out, &self.times, 2 * m as u64);
        let len = (out.pos - block_at - 1) as u64;
        out.buf[block_at + 1..block_at + 9].copy_from_slice(&len.to_be_bytes());
        out.buf[block_at + 25..block_at + 33].copy_from_slice(&memory.to_be_bytes());
    }
}

/// Append a chain: its unpacked length and the LZ4 block where that is shorter, else 0 and the
/// chain as it is.
fn put_chain(out: &mut Chunk, data: &[u8], pack: FstPack, table: &mut Lz4Table) {
    if pack == FstPack::Lz4 && data.len() >= MIN_PACK && packs(data, table) {
        let mut len = Vec::with_capacity(MAX_VLI);
        put_varint(&mut len, data.len() as u64);
        out.reserve(len.len() + get_maximum_output_size(data.len()));
        let at = out.pos + len.len();
        if let Some(packed) = table.pack(data, &mut out.buf[at..]) {
            if packed < data.len() {
                out.put(&len);
                out.pos += packed;
                return;
            }
        }
    }
    out.put(&[0]);
    out.put(data);
}

/// False when the start of `data` does not pack to 9/10 of its size or less under LZ4: the
/// whole chain would not pay for its packing either (changing registers, whose low bytes
/// differ at every change).
fn packs(data: &[u8], table: &mut Lz4Table) -> bool {
    if data.len() < 2 * PROBE {
        return true;
    }
    let mut out = [0u8; get_maximum_output_size(PROBE)];
    let sample = &data[..PROBE];
    match table.pack(sample, &mut out) {
        Some(n) => n * 10 <= sample.len() * 9,
        None => true,
    }
}

/// Append the time table (`entries` varint deltas in `times`), zlib-packed where that is
/// shorter, and its three lengths.
fn put_time_table(out: &mut Chunk, times: &[u8], entries: u64) {
    let packed = miniz_oxide::deflate::compress_to_vec_zlib(times, 1);
    let stored = if packed.len() < times.len() {
        &packed[..]
    } else {
        times
    };
    out.put(stored);
    for v in [times.len() as u64, stored.len() as u64, entries] {
        out.put(&v.to_be_bytes());
    }
}

/// Append the frame: every handle's value at the block's start as ASCII digits (`clk` low,
/// the others from `values`), or all unknown before the first record; with its lengths.
fn frame(out: &mut Vec<u8>, shape: &Shape, values: Option<&[u64]>) {
    let bits: usize = 1 + shape.cols.iter().map(|&(_, w)| w as usize).sum::<usize>();
    put_varint(out, bits as u64);
    put_varint(out, bits as u64); // stored as it is
    put_varint(out, shape.handles() as u64);
    match values {
        None => out.resize(out.len() + bits, b'x'),
        Some(v) => {
            out.push(b'0');
            for &(col, width) in &shape.cols {
                out.extend((0..width).rev().map(|i| b'0' + ((v[col] >> i) & 1) as u8));
            }
        }
    }
}

/// A block's first fields: type, length and memory (patched by [`BlockWriter::finish`]),
/// start and end time.
struct BlockWriter {
    out: Vec<u8>,
}

impl BlockWriter {
    fn begin(mut out: Vec<u8>, start: u64, end: u64) -> BlockWriter {
        out.push(BLOCK_VALUE_CHANGES);
        for v in [0, start, end, 0] {
            out.extend_from_slice(&v.to_be_bytes());
        }
        BlockWriter { out }
    }

    /// The block with its length and the memory a reader needs for its unpacked chains.
    fn finish(mut self, memory: u64) -> Vec<u8> {
        let len = (self.out.len() - 1) as u64;
        self.out[1..9].copy_from_slice(&len.to_be_bytes());
        self.out[25..33].copy_from_slice(&memory.to_be_bytes());
        self.out
    }
}

impl Record for Blocks {
    /// Not used: [`Records::format`] writes whole blocks, never one record at a time.
    fn room(&self) -> usize {
        0
    }

    /// Not used (see [`Blocks::room`]): writes nothing.
    fn write<D: Dst + ?Sized>(&mut self, _buf: &mut D, _clock: u64, _values: &[u64]) -> usize {
        0
    }
}

impl Records for Blocks {
    const MONOTONIC: bool = true;

    fn batch_clocks(&self) -> Option<usize> {
        Some(self.shape.block_clocks)
    }

    fn start(&mut self, out: &mut Chunk) {
        out.put(&self.shape.head);
    }

    /// The block of a batch.
    fn format(
        &mut self,
        clocks: &[u64],
        values: &[u64],
        width: usize,
        prev: Option<&[u64]>,
        out: &mut Chunk,
    ) {
        if clocks.is_empty() {
            return;
        }
        self.chains.scan(values, width, prev);
        self.time_table(clocks);
        self.write_block(clocks, prev, out);
        let last = clocks[clocks.len() - 1];
        let row = &values[values.len() - width..];
        let mut t = self.tally.lock().unwrap_or_else(|e| e.into_inner());
        t.blocks += 1;
        if !matches!(&t.last, Some((c, _)) if *c >= last) {
            t.last = Some((last, row.to_vec()));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A formatter of two signals (64 and 8 bits) in blocks of `clocks`.
    fn blocks() -> Blocks {
        let shape = Arc::new(Shape {
            cols: vec![(0, 64), (1, 8)],
            ticks_per_clock: 2,
            pack: FstPack::Lz4,
            block_clocks: 1 << 20,
            head: Vec::new(),
        });
        Blocks::new(shape, Arc::default())
    }

    fn batch(clocks: std::ops::Range<u64>) -> (Vec<u64>, Vec<u64>) {
        let c: Vec<u64> = clocks.collect();
        // The wide signal counts (a chain that packs), the narrow one steps now and then.
        let v = c.iter().flat_map(|&k| [k * 3, (k / 7) & 0xff]).collect();
        (c, v)
    }

    fn block(b: &mut Blocks, clocks: &[u64], values: &[u64], prev: Option<&[u64]>) -> Vec<u8> {
        let mut out = Chunk::default();
        b.format(clocks, values, 2, prev, &mut out);
        out.bytes().to_vec()
    }

    #[test]
    fn a_block_is_the_same_whichever_formatter_wrote_it() {
        // A first block with a chain of more than 64 KiB, then a short one: the second block's
        // bytes must not depend on what the formatter packed before.
        let (c1, v1) = batch(0..20_000);
        let (c2, v2) = batch(20_000..20_500);
        let prev = &v1[v1.len() - 2..];
        let mut a = blocks();
        block(&mut a, &c1, &v1, None);
        let after = block(&mut a, &c2, &v2, Some(prev));
        let fresh = block(&mut blocks(), &c2, &v2, Some(prev));
        assert_eq!(after, fresh);
        // And the clone of a formatter that packed before writes the same.
        let cloned = block(&mut a.clone(), &c2, &v2, Some(prev));
        assert_eq!(cloned, fresh);
    }
}
