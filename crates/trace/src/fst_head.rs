//! The parts of an FST file around its value change blocks: the header (patched at the end with
//! the end time and the block count), the hierarchy of scopes and variables, the geometry (each
//! handle's width), and the variable-length integers every part of the format uses.
//!
//! The layout follows GTKWave's `fstapi.c` (the reference writer and reader): a file is a
//! sequence of blocks, each a type byte and a big-endian `u64` length that counts itself.

use std::io::{self, Seek, SeekFrom, Write};

/// Block types.
pub(crate) const BLOCK_HEADER: u8 = 0;
pub(crate) const BLOCK_GEOMETRY: u8 = 3;
pub(crate) const BLOCK_HIERARCHY_LZ4: u8 = 6;
/// Value changes with the signed position table (`FST_BL_VCDATA_DYN_ALIAS2`).
pub(crate) const BLOCK_VALUE_CHANGES: u8 = 8;

/// The header block's length (after its type byte), and the offsets of its fields patched at
/// the end.
const HEADER_LENGTH: u64 = 329;
const HEADER_END_TIME_AT: u64 = 1 + 2 * 8;
const HEADER_BLOCKS_AT: u64 = 1 + 8 * 8;
const VERSION_BYTES: usize = 128;
const DATE_BYTES: usize = 119;
/// Hierarchy records.
const SCOPE: u8 = 254;
const UP_SCOPE: u8 = 255;
const SCOPE_MODULE: u8 = 0;
const VAR_WIRE: u8 = 16;
const DIRECTION_IMPLICIT: u8 = 0;
const FILE_TYPE_VERILOG: u8 = 0;

/// Append `v` as an unsigned LEB128 varint (7 bits a byte, least significant first).
#[inline]
pub(crate) fn put_varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push(v as u8 | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

/// Append `v` as a signed varint: 7-bit groups of the two's complement, least significant
/// first, as few as keep the sign (bit 6 of the last group).
pub(crate) fn put_svarint(out: &mut Vec<u8>, mut v: i64) {
    loop {
        let byte = (v & 0x7f) as u8;
        v >>= 7;
        let done = (v == 0 && byte & 0x40 == 0) || (v == -1 && byte & 0x40 != 0);
        if done {
            out.push(byte);
            return;
        }
        out.push(byte | 0x80);
    }
}

fn put_u64(out: &mut Vec<u8>, v: u64) {
    out.extend_from_slice(&v.to_be_bytes());
}

/// Append `s` NUL-padded to `n` bytes (cut to `n - 1` bytes at a character boundary).
fn put_fixed(out: &mut Vec<u8>, s: &str, n: usize) {
    let mut end = s.len().min(n - 1);
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    out.extend_from_slice(&s.as_bytes()[..end]);
    out.resize(out.len() + n - end, 0);
}

fn put_cstr(out: &mut Vec<u8>, s: &str) {
    out.extend_from_slice(s.as_bytes());
    out.push(0);
}

/// What the header says about the file.
pub(crate) struct HeadInfo<'a> {
    /// All times are in units of `10^timescale` seconds.
    pub timescale: i8,
    pub version: &'a str,
    pub date: &'a str,
    pub scopes: u64,
    pub vars: u64,
    pub handles: u64,
}

/// The header block, its end time and block count zero until [`patch_header`].
pub(crate) fn header(out: &mut Vec<u8>, info: &HeadInfo) {
    out.push(BLOCK_HEADER);
    put_u64(out, HEADER_LENGTH);
    put_u64(out, 0); // start time
    put_u64(out, 0); // end time, patched
    out.extend_from_slice(&std::f64::consts::E.to_le_bytes()); // the endianness test
    put_u64(out, 0); // memory the writer used
    put_u64(out, info.scopes);
    put_u64(out, info.vars);
    put_u64(out, info.handles);
    put_u64(out, 0); // value change blocks, patched
    out.push(info.timescale as u8);
    put_fixed(out, info.version, VERSION_BYTES);
    put_fixed(out, info.date, DATE_BYTES);
    out.push(FILE_TYPE_VERILOG);
    put_u64(out, 0); // time zero: times are shown as written
}

/// Write the end time and the number of value change blocks into the header of `w` (which
/// starts at position 0), and seek back to the end.
pub(crate) fn patch_header<W: Write + Seek>(w: &mut W, end: u64, blocks: u64) -> io::Result<()> {
    w.seek(SeekFrom::Start(HEADER_END_TIME_AT))?;
    w.write_all(&end.to_be_bytes())?;
    w.seek(SeekFrom::Start(HEADER_BLOCKS_AT))?;
    w.write_all(&blocks.to_be_bytes())?;
    w.seek(SeekFrom::End(0))?;
    Ok(())
}

/// The hierarchy's records, built scope by scope; every variable gets a handle of its own.
#[derive(Default)]
pub(crate) struct Hierarchy {
    bytes: Vec<u8>,
    pub scopes: u64,
    /// The width of each handle, in handle order (handle `k + 1` is `widths[k]`).
    pub widths: Vec<u32>,
}

impl Hierarchy {
    pub fn scope(&mut self, name: &str) {
        self.scopes += 1;
        self.bytes.push(SCOPE);
        self.bytes.push(SCOPE_MODULE);
        put_cstr(&mut self.bytes, name);
        put_cstr(&mut self.bytes, "");
    }

    pub fn up_scope(&mut self) {
        self.bytes.push(UP_SCOPE);
    }

    /// A wire of `width` bits; returns its handle.
    pub fn var(&mut self, name: &str, width: u32) -> u32 {
        self.bytes.push(VAR_WIRE);
        self.bytes.push(DIRECTION_IMPLICIT);
        put_cstr(&mut self.bytes, name);
        put_varint(&mut self.bytes, u64::from(width));
        put_varint(&mut self.bytes, 0); // not an alias
        self.widths.push(width);
        self.widths.len() as u32
    }

    /// Append the hierarchy block (LZ4) and the geometry block (uncompressed) to `out`.
    pub fn write(&self, out: &mut Vec<u8>) {
        let packed = lz4_flex::block::compress(&self.bytes);
        out.push(BLOCK_HIERARCHY_LZ4);
        put_u64(out, (2 * 8 + packed.len()) as u64);
        put_u64(out, self.bytes.len() as u64);
        out.extend_from_slice(&packed);

        let mut geometry = Vec::new();
        for &w in &self.widths {
            put_varint(&mut geometry, u64::from(w));
        }
        out.push(BLOCK_GEOMETRY);
        put_u64(out, (3 * 8 + geometry.len()) as u64);
        put_u64(out, geometry.len() as u64);
        put_u64(out, self.widths.len() as u64);
        out.extend_from_slice(&geometry);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn varint(v: u64) -> Vec<u8> {
        let mut o = Vec::new();
        put_varint(&mut o, v);
        o
    }

    fn svarint(v: i64) -> Vec<u8> {
        let mut o = Vec::new();
        put_svarint(&mut o, v);
        o
    }

    #[test]
    fn varints_are_leb128() {
        assert_eq!(varint(0), [0]);
        assert_eq!(varint(0x7f), [0x7f]);
        assert_eq!(varint(0x80), [0x80, 0x01]);
        assert_eq!(varint(300), [0xac, 0x02]);
        assert_eq!(varint(u64::MAX).len(), 10);
        assert_eq!(*varint(u64::MAX).last().unwrap(), 1);
    }

    #[test]
    fn signed_varints_keep_the_sign_in_the_last_group() {
        // GTKWave's own: 0x13 is 19, 0x7b is -5 (fst-reader's test vectors).
        assert_eq!(svarint(19), [0x13]);
        assert_eq!(svarint(-5), [0x7b]);
        assert_eq!(svarint(63), [0x3f]);
        assert_eq!(svarint(64), [0xc0, 0x00]);
        assert_eq!(svarint(-64), [0x40]);
        assert_eq!(svarint(-65), [0xbf, 0x7f]);
    }

    #[test]
    fn the_header_is_its_declared_length() {
        let mut h = Vec::new();
        header(
            &mut h,
            &HeadInfo {
                timescale: -9,
                version: "v",
                date: "d",
                scopes: 1,
                vars: 2,
                handles: 2,
            },
        );
        assert_eq!(h.len() as u64, 1 + HEADER_LENGTH);
        assert_eq!(h[73], (-9i8) as u8);
        // Over-long strings are cut, keeping a NUL.
        let mut h = Vec::new();
        let long = "é".repeat(200);
        header(
            &mut h,
            &HeadInfo {
                timescale: 0,
                version: &long,
                date: &long,
                scopes: 0,
                vars: 0,
                handles: 0,
            },
        );
        assert_eq!(h.len() as u64, 1 + HEADER_LENGTH);
    }
}
