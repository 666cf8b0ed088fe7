//! The command encoder: its words agree with the bitvec reference packer
//! (`shadelsi_setup::bitpack`) and with a plain shift-and-mask packer written here, for random
//! fields, values and bus layouts.

use proptest::prelude::*;
use shadelsi_setup::{bitpack, Encoder};
use shadelsi_spec::Spec;

fn mask(w: u32) -> u64 {
    if w >= 64 {
        u64::MAX
    } else {
        (1u64 << w) - 1
    }
}

/// A header word, packed by hand: fields from bit 0 up, the opcode over the top bits.
fn plain_header(bus: u32, op_bits: u32, op: u32, fields: &[(u64, u32)]) -> u64 {
    let mut w: u128 = 0;
    let mut pos = 0;
    for &(v, width) in fields {
        w |= u128::from(v & mask(width)) << pos;
        pos += width;
    }
    let top = bus - op_bits;
    let keep = !(u128::from(mask(op_bits)) << top);
    w = (w & keep) | (u128::from(u64::from(op) & mask(op_bits)) << top);
    (w & u128::from(mask(bus))) as u64
}

/// A value of `width` bits as bus words, low word first, packed by hand.
fn plain_value(bus: u32, raw: i64, width: u32) -> Vec<u64> {
    let v = (raw as u64) & mask(width);
    let n = width.div_ceil(bus);
    (0..n)
        .map(|i| ((u128::from(v) >> (i * bus)) as u64) & mask(bus))
        .collect()
}

fn encoder(bus: u32, op_bits: u32, coord_bits: u32) -> Encoder {
    let mut spec = Spec::builtin();
    spec.bus.width = bus;
    spec.bus.opcode_bits = op_bits;
    spec.frame.coord_bits = coord_bits;
    Encoder::new(&spec)
}

/// Fields whose widths sum to at most 64 bits.
fn fields() -> impl Strategy<Value = Vec<(u64, u32)>> {
    prop::collection::vec((any::<u64>(), 0u32..=24), 0..6).prop_map(|mut f| {
        let mut total = 0;
        f.retain(|&(_, w)| {
            total += w;
            total <= 64
        });
        f
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn header_words_agree(bus in 8u32..=64, op_bits in 1u32..=8, op in any::<u32>(),
                          f in fields()) {
        let mut e = encoder(bus, op_bits, 12);
        e.header(op, &f);
        let want = plain_header(bus, op_bits, op, &f);
        prop_assert_eq!(e.words(), &[want][..]);
        prop_assert_eq!(bitpack::header(bus, op_bits, op, &f), want);
    }

    #[test]
    fn value_words_agree(bus in 8u32..=64, raw in any::<i64>(), width in 0u32..=64) {
        let mut e = encoder(bus, 4, 12);
        e.value(raw, width);
        let want = plain_value(bus, raw, width);
        prop_assert_eq!(e.words(), &want[..]);
        let mut r = Vec::new();
        bitpack::value(bus, raw, width, &mut r);
        prop_assert_eq!(r, want);
    }

    #[test]
    fn coordinate_headers_agree(x in 0u32..4096, y in 0u32..4096, op in 0u32..16) {
        let mut e = encoder(32, 4, 12);
        e.header_xy(op, x, y);
        let want = plain_header(32, 4, op, &[(u64::from(x), 12), (u64::from(y), 12)]);
        prop_assert_eq!(e.words(), &[want][..]);
        // The hw-spec layout: [11:0] x, [23:12] y, opcode in [31:28].
        prop_assert_eq!(want, u64::from(x) | u64::from(y) << 12 | u64::from(op) << 28);
    }
}

#[test]
fn a_sequence_of_commands_concatenates() {
    let mut e = encoder(32, 4, 12);
    e.header(5, &[]);
    e.value(-2, 48);
    e.header_xy(6, 17, 1000);
    assert_eq!(
        e.words(),
        &[5 << 28, 0xffff_fffe, 0xffff, 17 | 1000 << 12 | 6 << 28][..]
    );
    assert_eq!(e.len(), 4);
    assert!(!e.is_empty());
}
