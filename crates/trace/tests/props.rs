//! Property tests of the VCD value encoding.

use proptest::prelude::*;
use shadelsi_hw::{Probe, Signal};
use shadelsi_spec::mask;
use shadelsi_trace::{format_vcd_vector, VcdSink, Window};
use std::io::Cursor;

fn width_and_value() -> impl Strategy<Value = (u32, u64)> {
    (1u32..=64, any::<u64>()).prop_map(|(w, v)| (w, v & mask(w)))
}

proptest! {
    /// `b<digits>` parses back to the value, without leading zeros, in at most `width` digits.
    #[test]
    fn vector_text_round_trips((width, value) in width_and_value()) {
        let mut buf = Vec::new();
        format_vcd_vector(&mut buf, value);
        let s = std::str::from_utf8(&buf).unwrap();
        let digits = s.strip_prefix('b').unwrap();
        prop_assert!(!digits.is_empty() && digits.len() <= width as usize);
        prop_assert!(digits == "0" || digits.starts_with('1'));
        prop_assert_eq!(u64::from_str_radix(digits, 2).unwrap(), value);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// A signal dumped by the sink reads back (with wellen) as the same bit pattern, for the first
    /// value (in `$dumpvars`) and for a change.
    #[test]
    fn dumped_values_read_back((width, v0) in width_and_value(), v1 in any::<u64>()) {
        let v1 = v1 & mask(width);
        let signals = [
            Signal { name: "t.x".into(), width, signed: false },
            Signal { name: "t.y".into(), width, signed: true },
        ];
        let mut sink = VcdSink::new(Vec::new(), &signals, &Window::all(), 100).unwrap();
        sink.clock(0, &[v0, v1]);
        sink.clock(1, &[v1, v0]);
        let text = sink.finish().unwrap();
        let mut wave = wellen::simple::read_from_reader(Cursor::new(text)).unwrap();
        let h = wave.hierarchy();
        let x = h[h.lookup_var(&["chip", "t"], &"x").unwrap()].signal_ref();
        let y = h[h.lookup_var(&["chip", "t"], &"y").unwrap()].signal_ref();
        wave.load_signals(&[x, y]);
        let times = wave.time_table().to_vec();
        for (r, want) in [(x, [v0, v1]), (y, [v1, v0])] {
            let s = wave.get_signal(r).unwrap();
            for (c, want) in want.into_iter().enumerate() {
                let idx = times.binary_search(&(c as u64 * 100)).unwrap() as u32;
                let off = s.get_offset(idx).unwrap();
                let bits = s.get_value_at(&off, 0).to_bit_string().unwrap();
                prop_assert_eq!(bits.len(), width as usize);
                prop_assert_eq!(u64::from_str_radix(&bits, 2).unwrap(), want);
            }
        }
    }
}
