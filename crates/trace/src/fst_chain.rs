//! The chains of changes of an FST value change block, one a signal, from a batch's integers.
//!
//! An entry is the distance in time-table entries from the signal's previous change in the
//! block (from entry 0 for its first), then the value: for a 1-bit signal both in one varint,
//! `delta << 2 | bit << 1`; for a wider one the varint `delta << 1`, then the value's bits most
//! significant first in whole bytes, padded with zeros at the end (GTKWave's `fstapi.c`). The
//! rise of the batch's clock `k` is time-table entry `2k`.
//!
//! The batch is read a tile of clocks at a time, signal by signal, with the signal's state in
//! registers. All the chains live in one buffer, each in a region that holds its longest
//! possible chain, so an entry is written with whole-word stores and no growth check.

use crate::num::Dst;

/// Bytes a varint of a chain entry takes at most: blocks of at most 2^20 clocks keep the
/// varints below 2^28.
const MAX_VLI: usize = 4;
/// Room past a region's longest chain: a value is stored as a whole 8-byte word.
const SLACK: usize = 8;
/// Bytes of values scanned signal by signal at a time (a tile of clocks): about the L1 cache.
const TILE_BYTES: usize = 32 << 10;

/// One signal's chain in the block being encoded.
#[derive(Clone, Copy, Default)]
struct Col {
    /// The chain is `buf[base..at]`.
    base: usize,
    at: usize,
    /// The time-table entry of the last change, and the value then (masked to the width).
    last: u32,
    prev: u64,
    /// The value's bytes: the big-endian `v << shift`, `bytes` of it (none for 1 bit).
    shift: u32,
    bytes: usize,
}

/// The chains of the signals of a block, in the batch's column order.
#[derive(Clone, Default)]
pub(crate) struct Chains {
    cols: Vec<Col>,
    /// Each column's width as a mask: bits above it are not part of the value.
    masks: Vec<u64>,
    buf: Vec<u8>,
}

impl Chains {
    /// Chains for signals of `widths` (1 to 64 bits), in column order.
    pub fn new(widths: &[u32]) -> Chains {
        let cols = widths
            .iter()
            .map(|&w| {
                let one = w <= 1;
                Col {
                    shift: if one { 0 } else { 64 - w },
                    bytes: if one { 0 } else { w.div_ceil(8) as usize },
                    ..Col::default()
                }
            })
            .collect();
        let masks = widths
            .iter()
            .map(|&w| u64::MAX >> (64 - w.clamp(1, 64)))
            .collect();
        Chains {
            cols,
            masks,
            buf: Vec::new(),
        }
    }

    /// The chain of column `col`.
    pub fn chain(&self, col: usize) -> &[u8] {
        let c = &self.cols[col];
        &self.buf[c.base..c.at]
    }

    /// Fill the chains with the changes of a batch (`n` values a clock): from `prev`, the
    /// record before the batch (the block's frame), or every signal at the first clock when
    /// there is none.
    pub fn scan(&mut self, values: &[u64], n: usize, prev: Option<&[u64]>) {
        debug_assert_eq!(n, self.cols.len());
        if n == 0 {
            return;
        }
        let m = values.len() / n;
        let mut end = 0;
        for c in &mut self.cols {
            c.base = end;
            c.at = end;
            c.last = 0;
            end += m * (MAX_VLI + c.bytes) + SLACK;
        }
        if self.buf.len() < end {
            self.buf.resize(end, 0);
        }
        let buf = &mut self.buf[..];
        for (col, (c, &mask)) in self.cols.iter_mut().zip(&self.masks).enumerate() {
            let v = values[col] & mask;
            if prev.is_none_or(|p| p[col] & mask != v) {
                if c.bytes == 0 {
                    put::<true>(buf, c, 0, v);
                } else {
                    put::<false>(buf, c, 0, v);
                }
            }
            c.prev = v;
        }
        // A tile of clocks at a time, signal by signal: the tile's values stay in the cache.
        let tile = (TILE_BYTES / (8 * n)).max(1);
        let mut k0 = 1;
        while k0 < m {
            let k1 = (k0 + tile).min(m);
            for (col, (c, &mask)) in self.cols.iter_mut().zip(&self.masks).enumerate() {
                if c.bytes == 0 {
                    scan_column::<true>(buf, c, mask, values, n, col, k0..k1);
                } else {
                    scan_column::<false>(buf, c, mask, values, n, col, k0..k1);
                }
            }
            k0 = k1;
        }
    }
}

/// Append the changes of column `col` (`mask` its width) over the batch's clocks `ks`. Four
/// clocks at a time are checked at once first: most signals hold their value for a while.
#[inline(never)]
fn scan_column<const ONE: bool>(
    buf: &mut [u8],
    c: &mut Col,
    mask: u64,
    values: &[u64],
    n: usize,
    col: usize,
    ks: std::ops::Range<usize>,
) {
    let mut st = *c;
    let mut entry = 2 * ks.start as u32;
    let mut quads = values[ks.start * n..ks.end * n].chunks_exact(4 * n);
    for quad in quads.by_ref() {
        let v = [
            quad[col],
            quad[n + col],
            quad[2 * n + col],
            quad[3 * n + col],
        ];
        let p = st.prev;
        if ((v[0] ^ p) | (v[1] ^ p) | (v[2] ^ p) | (v[3] ^ p)) & mask != 0 {
            for (j, v) in v.into_iter().enumerate() {
                let v = v & mask;
                if v != st.prev {
                    st.prev = v;
                    put::<ONE>(buf, &mut st, entry + 2 * j as u32, v);
                }
            }
        }
        entry += 8;
    }
    for row in quads.remainder().chunks_exact(n) {
        let v = row[col] & mask;
        if v != st.prev {
            st.prev = v;
            put::<ONE>(buf, &mut st, entry, v);
        }
        entry += 2;
    }
    *c = st;
}

/// Append the change of `c` to `v` at time-table entry `entry` (its region has room); `ONE`
/// for a 1-bit signal.
#[inline(always)]
fn put<const ONE: bool>(buf: &mut [u8], c: &mut Col, entry: u32, v: u64) {
    let delta = entry - c.last;
    c.last = entry;
    if ONE {
        c.at = put_vli(buf, c.at, (delta << 2) | ((v as u32 & 1) << 1));
    } else {
        let at = put_vli(buf, c.at, delta << 1);
        buf.put(at, &(v << c.shift).to_be_bytes());
        c.at = at + c.bytes;
    }
}

/// Store the varint `v` at `pos` of `buf`; return the position after it.
#[inline(always)]
fn put_vli(buf: &mut [u8], pos: usize, v: u32) -> usize {
    if v < 0x80 {
        buf[pos] = v as u8;
        pos + 1
    } else {
        put_vli_long(buf, pos, v)
    }
}

#[inline(never)]
fn put_vli_long(buf: &mut [u8], mut pos: usize, mut v: u32) -> usize {
    while v >= 0x80 {
        buf[pos] = v as u8 | 0x80;
        v >>= 7;
        pos += 1;
    }
    buf[pos] = v as u8;
    pos + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chain_of(width: u32, values: &[u64]) -> Vec<u8> {
        let mut c = Chains::new(&[width]);
        c.scan(values, 1, None);
        c.chain(0).to_vec()
    }

    #[test]
    fn bit_changes_are_delta_and_bit_in_one_varint() {
        // Clocks 0, 1 (no change), 2, 3: entries 0, 4 and 6 (two a clock).
        assert_eq!(chain_of(1, &[1, 1, 0, 1]), [0b10, 4 << 2, (2 << 2) | 0b10]);
    }

    #[test]
    fn vector_changes_are_left_aligned_bytes() {
        // 12 bits 0xabc: 1010_1011 1100_0000.
        assert_eq!(chain_of(12, &[0xabc]), [0, 0xab, 0xc0]);
        // Bits above the width are not part of the value: no change at clock 1.
        assert_eq!(chain_of(4, &[0x5, 0x15, 0x6]), [0, 0x50, 4 << 1, 0x60]);
        assert_eq!(
            chain_of(64, &[u64::MAX]),
            [0, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff]
        );
    }

    #[test]
    fn long_deltas_take_more_varint_bytes() {
        let mut v = vec![0u64; 100];
        v[99] = 1;
        // Entry 198: delta 198 << 1 = 396 = 0x18c.
        assert_eq!(chain_of(2, &v), [0, 0x00, 0x8c, 0x03, 0x40]);
    }

    #[test]
    fn the_first_clock_changes_only_from_the_record_before() {
        let mut c = Chains::new(&[1, 8, 8]);
        c.scan(&[1, 7, 9, 1, 7, 10], 3, Some(&[1, 6, 9]));
        assert!(c.chain(0).is_empty());
        assert_eq!(c.chain(1), [0, 7]);
        assert_eq!(c.chain(2), [2 << 1, 10]);
    }

    #[test]
    fn more_than_64_signals_take_several_masks() {
        let n = 70;
        let mut values = vec![0u64; 2 * n];
        values[n + 69] = 1;
        values[n + 3] = 1;
        let mut c = Chains::new(&vec![1; n]);
        c.scan(&values, n, Some(&vec![0; n]));
        for s in 0..n {
            let want: &[u8] = if s == 3 || s == 69 {
                &[(2 << 2) | 2]
            } else {
                &[]
            };
            assert_eq!(c.chain(s), want, "signal {s}");
        }
    }
}
