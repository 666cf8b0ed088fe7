//! The chains of changes of an FST value change block, one a signal, from a batch's integers.
//!
//! An entry is the distance in time-table entries from the signal's previous change in the
//! block (from entry 0 for its first), then the value: for a 1-bit signal both in one varint,
//! `delta << 2 | bit << 1`; for a wider one the varint `delta << 1`, then the value's bits most
//! significant first in whole bytes, padded with zeros at the end (GTKWave's `fstapi.c`). The
//! rise of the batch's clock `k` is time-table entry `2k`.
//!
//! On CPUs with AVX2 the batch is read 64 clocks at a time: each clock's changed signals are
//! the bits of a word (four signals an instruction), the 64 words are transposed into a word a
//! signal, and each signal's changes are written from its word. Elsewhere (and beyond 64
//! signals) it is read a tile of clocks at a time, signal by signal, four clocks checked at
//! once. Either way a chain's state is in registers while it is written. All the chains live
//! in one buffer, each in a region that holds its longest possible chain, so an entry is
//! written with whole-word stores and no growth check.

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
        self.scan_with(values, n, prev, n <= 64 && has_avx2());
    }

    /// [`Chains::scan`], by clock masks (at most 64 signals) or signal by signal: the same
    /// chains either way.
    fn scan_with(&mut self, values: &[u64], n: usize, prev: Option<&[u64]>, by_masks: bool) {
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
        if by_masks {
            scan_by_masks(buf, &mut self.cols, &self.masks, values, n, m);
            return;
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

/// True on an x86-64 CPU with AVX2, where a clock's mask of changed signals takes an
/// instruction for four signals: there the clock masks are faster than scanning signal by
/// signal (at the encoder's commit, 1,688 against 1,858 instructions a traced clock of the
/// bench's stream), elsewhere slower.
fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::arch::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// The changes of clocks `1..m` of a batch of at most 64 signals, 64 clocks at a time: each
/// clock's changed signals as the bits of a word (no branch per signal), the 64 words turned
/// into one word a signal (bit `j`: changed at the tile's clock `j`), then each signal's
/// changes written from its word, its chain's state in registers.
fn scan_by_masks(
    buf: &mut [u8],
    cols: &mut [Col],
    masks: &[u64],
    values: &[u64],
    n: usize,
    m: usize,
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        return unsafe { scan_by_masks_avx2(buf, cols, masks, values, n, m) };
    }
    scan_by_masks_body(buf, cols, masks, values, n, m);
}

/// [`scan_by_masks`] compiled for AVX2, which builds a clock's mask four signals an instruction.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn scan_by_masks_avx2(
    buf: &mut [u8],
    cols: &mut [Col],
    masks: &[u64],
    values: &[u64],
    n: usize,
    m: usize,
) {
    scan_by_masks_body(buf, cols, masks, values, n, m);
}

#[inline(always)]
fn scan_by_masks_body(
    buf: &mut [u8],
    cols: &mut [Col],
    masks: &[u64],
    values: &[u64],
    n: usize,
    m: usize,
) {
    let mut bits = [0u64; 64];
    let mut k0 = 1;
    while k0 < m {
        let k1 = (k0 + 64).min(m);
        for (j, b) in bits.iter_mut().enumerate() {
            let k = k0 + j;
            *b = if k < k1 {
                change_mask(
                    &values[k * n..(k + 1) * n],
                    &values[(k - 1) * n..k * n],
                    masks,
                )
            } else {
                0
            };
        }
        transpose(&mut bits);
        for (col, (c, &changed)) in cols.iter_mut().zip(&bits).enumerate() {
            if changed != 0 {
                if c.bytes == 0 {
                    put_bits::<true>(buf, c, changed, values, n, col, k0);
                } else {
                    put_bits::<false>(buf, c, changed, values, n, col, k0);
                }
            }
        }
        k0 = k1;
    }
}

/// Bit `i` set where `a[i]` and `b[i]` differ in the bits of `masks[i]` (64 columns at most).
#[inline(always)]
fn change_mask(a: &[u64], b: &[u64], masks: &[u64]) -> u64 {
    let mut m = 0u64;
    for (i, ((x, y), k)) in a.iter().zip(b).zip(masks).enumerate() {
        m |= u64::from((x ^ y) & k != 0) << i;
    }
    m
}

/// Transpose a 64x64 bit matrix: bit `s` of `a[k]` becomes bit `k` of `a[s]` (Hacker's
/// Delight, section 7-3: swapping blocks of half the size six times).
fn transpose(a: &mut [u64; 64]) {
    let mut j = 32;
    let mut m = 0x0000_0000_ffff_ffffu64;
    while j != 0 {
        let mut k = 0;
        while k < 64 {
            let t = ((a[k] >> j) ^ a[k + j]) & m;
            a[k + j] ^= t;
            a[k] ^= t << j;
            k = (k + j + 1) & !j;
        }
        j >>= 1;
        m ^= m << j;
    }
}

/// Append the changes of column `col` at the clocks `k0 + j` of the set bits `j` of `changed`.
#[inline(never)]
fn put_bits<const ONE: bool>(
    buf: &mut [u8],
    c: &mut Col,
    mut changed: u64,
    values: &[u64],
    n: usize,
    col: usize,
    k0: usize,
) {
    let (mut at, mut last) = (c.at, c.last);
    let (shift, bytes) = (c.shift, c.bytes);
    while changed != 0 {
        let k = k0 + changed.trailing_zeros() as usize;
        changed &= changed - 1;
        let v = values[k * n + col];
        let entry = 2 * k as u32;
        let delta = entry - last;
        last = entry;
        if ONE {
            at = put_vli(buf, at, (delta << 2) | ((v as u32 & 1) << 1));
        } else {
            at = put_vli(buf, at, delta << 1);
            buf.put(at, &(v << shift).to_be_bytes());
            at += bytes;
        }
    }
    (c.at, c.last) = (at, last);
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
    fn the_transpose_moves_bit_s_of_word_k_to_bit_k_of_word_s() {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut a = [0u64; 64];
        for w in &mut a {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            *w = x;
        }
        let mut t = a;
        transpose(&mut t);
        for (s, row) in t.iter().enumerate() {
            for (k, word) in a.iter().enumerate() {
                assert_eq!((row >> k) & 1, (word >> s) & 1, "bit {s} of word {k}");
            }
        }
    }

    #[test]
    fn clock_masks_and_signal_scans_make_the_same_chains() {
        let widths: Vec<u32> = (1..=64).collect();
        let n = widths.len();
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut values = vec![0u64; 700 * n];
        for k in 1..700 {
            for s in 0..n {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                let hold = (x >> 60) & 7 < 6;
                values[k * n + s] = if hold { values[(k - 1) * n + s] } else { x };
            }
        }
        for prev in [None, Some(&values[n..2 * n])] {
            let mut a = Chains::new(&widths);
            let mut b = Chains::new(&widths);
            a.scan_with(&values, n, prev, true);
            b.scan_with(&values, n, prev, false);
            for s in 0..n {
                assert!(!a.chain(s).is_empty());
                assert_eq!(a.chain(s), b.chain(s), "signal {s}");
            }
        }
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
