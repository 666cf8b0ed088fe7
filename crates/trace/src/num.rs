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

/// "00" to "99", two bytes each.
const DIGITS2: &[u8; 200] = b"\
0001020304050607080910111213141516171819\
2021222324252627282930313233343536373839\
4041424344454647484950515253545556575859\
6061626364656667686970717273747576777879\
8081828384858687888990919293949596979899";

/// Append the decimal digits of `v`.
#[inline]
pub(crate) fn push_u64(buf: &mut Vec<u8>, mut v: u64) {
    let mut tmp = [0u8; 20];
    let mut i = tmp.len();
    while v >= 100 {
        let d = (v % 100) as usize * 2;
        v /= 100;
        i -= 2;
        tmp[i..i + 2].copy_from_slice(&DIGITS2[d..d + 2]);
    }
    if v >= 10 {
        let d = v as usize * 2;
        i -= 2;
        tmp[i..i + 2].copy_from_slice(&DIGITS2[d..d + 2]);
    } else {
        i -= 1;
        tmp[i] = b'0' + v as u8;
    }
    buf.extend_from_slice(&tmp[i..]);
}

/// Append the decimal digits of `v`, with a leading `-` when negative.
#[inline]
pub(crate) fn push_i64(buf: &mut Vec<u8>, v: i64) {
    if v < 0 {
        buf.push(b'-');
    }
    push_u64(buf, v.unsigned_abs());
}

/// Append the value of a signal as CSV and JSON Lines hold it (see [`signed_value`]).
#[inline]
pub(crate) fn push_value(buf: &mut Vec<u8>, raw: u64, width: u32, signed: bool) {
    let w = width.clamp(1, 64);
    if signed {
        push_i64(buf, sext(raw, w));
    } else {
        push_u64(buf, raw & mask(w));
    }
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
        assert_eq!(s(|b| push_u64(b, 0)), "0");
        for v in (0..100_000).chain([99, 100, 101, 999_999_999_999, 1 << 47]) {
            assert_eq!(s(|b| push_u64(b, v)), v.to_string());
        }
        assert_eq!(s(|b| push_u64(b, u64::MAX)), u64::MAX.to_string());
        assert_eq!(s(|b| push_i64(b, i64::MIN)), i64::MIN.to_string());
        assert_eq!(s(|b| push_i64(b, -7)), "-7");
        assert_eq!(s(|b| push_value(b, 0xff, 8, true)), "-1");
        assert_eq!(s(|b| push_value(b, 0xff, 8, false)), "255");
        assert_eq!(
            s(|b| push_value(b, u64::MAX, 64, false)),
            u64::MAX.to_string()
        );
        assert_eq!(signed_value(0x80, 8, true), -128);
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
