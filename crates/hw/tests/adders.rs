//! The native-integer adders equal a bit-level reference adder (bitvec ripple carry), and the
//! forward-difference array's error over the longest span stays inside the stated bound.

mod common;
use bitvec::prelude::*;
use common::Enc;
use proptest::prelude::*;
use shadelsi_hw::{run, wrap_add, Chip, Probe};
use shadelsi_spec::{sext, RegId, Spec};

/// A ripple-carry adder over `w` bits, two's complement, carry out dropped.
fn bitvec_add(a: i64, b: i64, w: usize) -> i64 {
    let (ua, ub) = (a as u64, b as u64);
    let (ba, bb) = (ua.view_bits::<Lsb0>(), ub.view_bits::<Lsb0>());
    let mut sum = bitvec![u64, Lsb0; 0; w];
    let mut carry = false;
    for i in 0..w {
        let (x, y) = (ba[i], bb[i]);
        sum.set(i, x ^ y ^ carry);
        carry = (x & y) | (carry & (x ^ y));
    }
    // Sign-extend from bit w-1.
    let neg = sum[w - 1];
    let mut out = if neg { u64::MAX } else { 0 };
    out.view_bits_mut::<Lsb0>()[..w].copy_from_bitslice(&sum);
    out as i64
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]
    #[test]
    fn native_adder_equals_bitvec_adder(w in 2u32..=64, a in any::<i64>(), b in any::<i64>()) {
        let (a, b) = (sext(a as u64, w), sext(b as u64, w));
        prop_assert_eq!(wrap_add(a, b, 64 - w), bitvec_add(a, b, w as usize));
    }
}

/// Records channel-d's f register and the written pixel per shaded pixel.
struct Taps {
    i_valid: usize,
    i_f: [usize; 2],
    i_phase: usize,
    f: Vec<[u64; 2]>,
}
impl Probe for Taps {
    fn clock(&mut self, _: u64, v: &[u64]) {
        if v[self.i_valid] == 1 && v[self.i_phase] == 0 {
            self.f.push([v[self.i_f[0]], v[self.i_f[1]]]);
        }
    }
}

#[test]
fn longest_span_worst_case_rounding_stays_within_the_bound() {
    // Start values chosen so that every register's rounding error is +1/2 LSB, all of one
    // sign: after n steps f is off by sum_k C(n, k) / 2 LSB of the register format, the
    // worst case of hw-spec/README.md ("Register widths"). Checked exactly, in integers,
    // over the longest span the spec allows, in both channels.
    let spec = Spec::builtin();
    let mode = spec.mode_by_name("cubic2").unwrap();
    let n = spec.frame.max_span;
    // Register values in units of each load's LSB (the loads carry the top bits only, so the
    // real start value (2 r + 1) / 2 of a load LSB rounds to r with an error of half a load LSB).
    // d: a gentle cubic that stays inside the channel's range over n pixels.
    let units = [1000i64, 1 << 4, -(1 << 10), 1, 7, 1 << 2, -(1 << 6), 1];
    let mut regs = [0i64; 8];
    for (i, r) in regs.iter_mut().enumerate() {
        *r = spec.load_of(RegId::from_flat(i)).to_register(units[i]);
    }
    let mut e = Enc::new(&spec);
    e.frame(n, 1).mode(mode.code);
    e.tri(&mode, 0, &regs).span(&mode, 0, 0, n, 0, &regs);
    let mut chip = Chip::new(&spec, n, 1);
    let find = |s: &str| chip.signals().iter().position(|x| x.name == s).unwrap();
    let mut taps = Taps {
        i_valid: find("array.active"),
        i_f: [find("array.d.f"), find("array.s.f")],
        i_phase: find("array.phase"),
        f: vec![],
    };
    let r = run(&mut chip, &e.words, &mut taps, None);
    assert_eq!(r.status.errors, 0);
    assert_eq!(taps.f.len(), n as usize);
    // Exact values in units of half an LSB: the real start values are (2 r_k + 1) / 2.
    let binom = |n: u64, k: u64| -> i128 {
        if k > n {
            return 0;
        }
        (0..k).fold(1i128, |acc, i| acc * (n - i) as i128 / (i + 1) as i128)
    };
    for (chan, width, base) in [
        (0usize, spec.channels.d.width, 0usize),
        (1, spec.channels.s.width, 4),
    ] {
        let fmt = spec.channel(chan as u8);
        let mut worst = 0f64;
        for (i, f) in taps.f.iter().enumerate() {
            let i = i as u64;
            // In half register LSBs: exact real value minus the model's register.
            let half = |k: usize| {
                1i128
                    << spec
                        .load_of(RegId {
                            chan: chan as u8,
                            idx: k as u8,
                        })
                        .shift
            };
            let exact2: i128 = (0..4)
                .map(|k| binom(i, k as u64) * (2 * regs[base + k] as i128 + half(k)))
                .sum();
            let model = sext(f[chan], width) as i128;
            let err_half_lsb = exact2 - 2 * model;
            let predicted: i128 = (0..4).map(|k| binom(i, k as u64) * half(k)).sum();
            assert_eq!(err_half_lsb, predicted, "channel {chan} pixel {i}");
            worst = worst.max(err_half_lsb as f64 / 2.0 * fmt.lsb());
        }
        // The bound in the units of the channel: d in output LSB, s in N.H.
        // (hw-spec/README.md: at most 2^-4 LSB in d and 2^-16 in s over max_span pixels.)
        let bound = if chan == 0 {
            1.0 / 16.0
        } else {
            1.0 / (1 << 16) as f64
        };
        assert!(
            worst < bound,
            "channel {chan}: worst {worst} over {n} pixels"
        );
    }
}
