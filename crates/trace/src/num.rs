//! Allocation-free number formatting for the sinks.

use crate::TraceValue;
use shadelsi_spec::{mask, sext};

/// The integer a register of `width` bits holding the bit pattern `raw` stands for: `raw`
/// (masked to `width`) for unsigned signals, `raw` sign-extended from `width` for signed ones.
#[inline]
pub fn signed_value(raw: u64, width: u32, signed: bool) -> TraceValue {
    let w = width.clamp(1, 64);
    if signed {
        TraceValue::from(sext(raw, w))
    } else {
        TraceValue::from(raw & mask(w))
    }
}

/// The eight decimal digits of `n` (below `10^8`, with leading zeros), most significant first,
/// as the bytes of a little-endian `u64` holding the digit values 0 to 9: the digits of each
/// half, quarter and eighth are split apart in parallel lanes of one register.
#[inline(always)]
fn lanes8(n: u64) -> u64 {
    debug_assert!(n < 100_000_000);
    // Two lanes of 32 bits: the top and bottom four digits.
    let hi = n / 10_000;
    let x = hi | ((n - hi * 10_000) << 32);
    // Four lanes of 16 bits: pairs of digits (x / 100 is x * 10486 >> 20 for x below 10^4).
    let q = ((x * 10_486) >> 20) & 0x0000_007f_0000_007f;
    let x = q | ((x - q * 100) << 16);
    // Eight lanes of 8 bits: digits (y / 10 is y * 103 >> 10 for y below 100).
    let q = ((x * 103) >> 10) & 0x000f_000f_000f_000f;
    q | ((x - q * 10) << 8)
}

/// `'0'` in each byte.
const ASCII0: u64 = 0x3030_3030_3030_3030;

/// The digits of `n` (from 1 to below `10^8`) without leading zeros as ASCII bytes of a
/// little-endian `u64` (the bytes past them are zero), and how many there are.
#[inline(always)]
pub(crate) fn digits(n: u64) -> (u64, usize) {
    debug_assert!(n >= 1);
    let raw = lanes8(n);
    // The leading zero digits are the low zero bytes.
    let zeros = (raw.trailing_zeros() / 8) as usize;
    ((raw | ASCII0) >> (8 * zeros), 8 - zeros)
}

/// Where a record is assembled: stores of fixed-size pieces at byte positions (relative to the
/// record's start). The formatting writes whole 8-, 16- and 32-byte pieces and overwrites the
/// bytes past a piece's text with the next piece.
pub(crate) trait Dst {
    /// Store `src` at `pos..pos + N`.
    fn put<const N: usize>(&mut self, pos: usize, src: &[u8; N]);
}

impl Dst for [u8] {
    #[inline(always)]
    fn put<const N: usize>(&mut self, pos: usize, src: &[u8; N]) {
        self[pos..pos + N].copy_from_slice(src);
    }
}

/// A fixed-size buffer whose stores need no range checks: positions are masked with `MASK`
/// (which they never exceed), and every store of up to `LEN - MASK` bytes then fits.
pub(crate) struct Win<'a, const MASK: usize, const LEN: usize>(&'a mut [u8; LEN]);

impl<'a, const MASK: usize, const LEN: usize> Win<'a, MASK, LEN> {
    #[inline(always)]
    pub(crate) fn new(buf: &'a mut [u8; LEN]) -> Self {
        Win(buf)
    }
}

impl<const MASK: usize, const LEN: usize> Dst for Win<'_, MASK, LEN> {
    #[inline(always)]
    fn put<const N: usize>(&mut self, pos: usize, src: &[u8; N]) {
        debug_assert!(pos <= MASK && MASK + N <= LEN, "a store outside its window");
        let p = pos & MASK;
        self.0[p..p + N].copy_from_slice(src);
    }
}

/// Records of at most [`ROW`] bytes (their scratch included) are assembled in a [`Row`].
pub(crate) const ROW: usize = 1 << 12;
/// The largest piece stored into a [`Row`].
pub(crate) const PIECE: usize = 64;
/// A window of the output holding one record of at most [`ROW`] bytes.
pub(crate) type Row<'a> = Win<'a, { ROW - 1 }, { ROW + PIECE }>;

/// Write the decimal digits of `v` at `pos` and return the position after them. `buf` must
/// hold at least [`MAX_DEC`] bytes from `pos`: the digits are written eight at a time, and the
/// bytes after them are scratch for the caller to write over.
#[inline(always)]
pub(crate) fn write_u64<D: Dst + ?Sized>(buf: &mut D, pos: usize, v: u64) -> usize {
    if v < 10 {
        buf.put(pos, &[b'0' + v as u8]);
        pos + 1
    } else if v < 100_000_000 {
        let (x, n) = digits(v);
        buf.put(pos, &x.to_le_bytes());
        pos + n
    } else {
        write_u64_long(buf, pos, v)
    }
}

/// [`write_u64`] of a value of nine digits or more: a group of one to eight digits, then one
/// or two groups of eight.
#[inline(always)]
fn write_u64_long<D: Dst + ?Sized>(buf: &mut D, pos: usize, v: u64) -> usize {
    const E8: u64 = 100_000_000;
    let hi = v / E8;
    let lo = lanes8(v - hi * E8) | ASCII0;
    let pos = if hi < E8 {
        let (x, n) = digits(hi);
        buf.put(pos, &x.to_le_bytes());
        pos + n
    } else {
        let top = hi / E8;
        let (x, n) = digits(top);
        buf.put(pos, &x.to_le_bytes());
        let mid = lanes8(hi - top * E8) | ASCII0;
        buf.put(pos + n, &mid.to_le_bytes());
        pos + n + 8
    };
    buf.put(pos, &lo.to_le_bytes());
    pos + 8
}

/// The longest decimal text of a 64-bit value: 20 digits, or `-` and 19 digits.
pub(crate) const MAX_DEC: usize = 20;

/// Write a signal's value as CSV and JSON Lines hold it (see [`signed_value`]) at `pos` and
/// return the position after it. `shift` is `64 - width` (width clamped to 1..=64); `buf` must
/// hold at least `MAX_DEC + 1` bytes from `pos`.
#[inline(always)]
pub(crate) fn write_value<D: Dst + ?Sized>(
    buf: &mut D,
    pos: usize,
    raw: u64,
    shift: u32,
    signed: bool,
) -> usize {
    if signed {
        let v = ((raw << shift) as i64) >> shift;
        if v < 0 {
            buf.put(pos, b"-");
            return write_u64(buf, pos + 1, v.unsigned_abs());
        }
        write_u64(buf, pos, v as u64)
    } else {
        write_u64(buf, pos, (raw << shift) >> shift)
    }
}

/// `BIN8[x]`: the eight binary digits of the byte `x`, most significant first, as the bytes of a
/// little-endian `u64`.
pub(crate) const BIN8: [u64; 256] = {
    let mut t = [0u64; 256];
    let mut x = 0;
    while x < 256 {
        let mut e = 0u64;
        let mut i = 0;
        while i < 8 {
            e |= (b'0' as u64 + ((x as u64 >> (7 - i)) & 1)) << (8 * i);
            i += 1;
        }
        t[x] = e;
        x += 1;
    }
    t
};

/// The room [`write_bits`] needs after `pos`: 64 digits and the 8-byte stores' overrun.
pub(crate) const MAX_BITS: usize = 72;

/// Write the binary digits of `v` without leading zeros (at least one digit) at `pos` and
/// return the position after them. Up to [`MAX_BITS`] bytes from `pos` are overwritten;
/// the bytes after the digits are scratch for the caller to write over.
#[inline]
pub(crate) fn write_bits<D: Dst + ?Sized>(buf: &mut D, pos: usize, v: u64) -> usize {
    let digits = 64 - (v | 1).leading_zeros() as usize;
    let bytes = digits.div_ceil(8);
    let lead = bytes * 8 - digits;
    // The top byte, its leading zero digits shifted out.
    let top = BIN8[(v >> (8 * (bytes - 1))) as usize & 0xff] >> (8 * lead);
    buf.put(pos, &top.to_le_bytes());
    let mut at = pos + 8 - lead;
    for b in (0..bytes - 1).rev() {
        let chunk = BIN8[(v >> (8 * b)) as usize & 0xff];
        buf.put(at, &chunk.to_le_bytes());
        at += 8;
    }
    pos + digits
}

/// Append a VCD vector value: `b` and the binary digits of `value` without leading zeros (at
/// least one digit). The identifier code is not written.
#[inline]
pub fn format_vcd_vector(buf: &mut Vec<u8>, value: u64) {
    buf.push(b'b');
    if value == 0 {
        buf.push(b'0');
        return;
    }
    let top = 63 - value.leading_zeros();
    for bit in (0..=top).rev() {
        buf.push(b'0' + ((value >> bit) & 1) as u8);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(f: impl Fn(&mut Vec<u8>)) -> String {
        let mut b = Vec::new();
        f(&mut b);
        String::from_utf8(b).unwrap()
    }

    #[test]
    fn decimal() {
        let text = |raw: u64, width: u32, signed: bool| {
            let mut buf = [0u8; 32];
            let end = write_value(&mut buf[..], 0, raw, 64 - width, signed);
            String::from_utf8(buf[..end].to_vec()).unwrap()
        };
        for v in (0..100_000).chain([99, 100, 101, 999_999_999_999, 1 << 47, u64::MAX]) {
            assert_eq!(text(v, 64, false), v.to_string());
        }
        assert_eq!(text(i64::MIN as u64, 64, true), i64::MIN.to_string());
        assert_eq!(text(-7i64 as u64, 64, true), "-7");
        assert_eq!(text(0xff, 8, true), "-1");
        assert_eq!(text(0xff, 8, false), "255");
        assert_eq!(signed_value(0x80, 8, true), -128);
    }

    #[test]
    fn fast_decimal() {
        let mut buf = [b'x'; 64];
        let mut check = |raw: u64, width: u32, signed: bool| {
            let end = write_value(&mut buf[..], 3, raw, 64 - width, signed);
            assert_eq!(
                std::str::from_utf8(&buf[3..end]).unwrap(),
                signed_value(raw, width, signed).to_string(),
                "{raw:#x} width {width} signed {signed}"
            );
        };
        let mut vals: Vec<u64> = (0..2000).collect();
        for k in 0..64 {
            vals.extend([1u64 << k, (1u64 << k) - 1, (1u64 << k) + 1]);
        }
        for p in (1..20).map(|k| 10u64.pow(k)) {
            vals.extend([p - 1, p, p + 1]);
        }
        vals.extend([u64::MAX, u64::MAX - 1, i64::MAX as u64, i64::MIN as u64]);
        for &v in &vals {
            for w in [1, 2, 7, 8, 13, 31, 32, 33, 47, 63, 64] {
                check(v, w, false);
                check(v, w, true);
            }
        }
        // As a field's text is formatted: after a lead of up to one byte, in a 32-byte window
        // whose stores stay below position 16.
        for lead in [0, 1] {
            for &v in &vals {
                for (w, signed) in [(64, false), (64, true), (40, true), (3, false)] {
                    let mut text = [b','; 32];
                    let end =
                        write_value(&mut Win::<15, 32>::new(&mut text), lead, v, 64 - w, signed);
                    assert_eq!(
                        std::str::from_utf8(&text[lead..end]).unwrap(),
                        signed_value(v, w, signed).to_string()
                    );
                }
            }
        }
    }

    #[test]
    fn fast_bits() {
        let mut buf = [b'x'; 100];
        let mut vals: Vec<u64> = (0..1000).collect();
        for k in 0..64 {
            vals.extend([1u64 << k, (1u64 << k) - 1, (1u64 << k) + 1, !(1u64 << k)]);
        }
        vals.extend([u64::MAX, 0xa5a5_a5a5_a5a5_a5a5, 0x0123_4567_89ab_cdef]);
        for v in vals {
            let end = write_bits(&mut buf[..], 5, v);
            let mut want = Vec::new();
            format_vcd_vector(&mut want, v);
            assert_eq!(&buf[5..end], &want[1..], "{v:#x}");
        }
    }

    #[test]
    fn vectors() {
        assert_eq!(s(|b| format_vcd_vector(b, 0)), "b0");
        assert_eq!(s(|b| format_vcd_vector(b, 1)), "b1");
        assert_eq!(s(|b| format_vcd_vector(b, 6)), "b110");
        assert_eq!(
            s(|b| format_vcd_vector(b, u64::MAX)),
            format!("b{}", "1".repeat(64))
        );
    }
}
