//! Register loads: the host's quantiser at each load's carried precision.

use shadelsi_spec::{Load, RegId};

/// A register load with its scale factor precomputed: [`Load::quantize`] without the
/// per-call `powi` and the 128-bit conversion where 64 bits hold the value (same result).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RegLoad {
    pub(crate) reg: RegId,
    pub(crate) ld: Load,
    scale: f64,
}

impl RegLoad {
    pub(crate) fn new(reg: RegId, ld: Load) -> RegLoad {
        RegLoad {
            reg,
            ld,
            scale: (2f64).powi(ld.carried.frac as i32),
        }
    }
    /// Exactly `self.ld.quantize(v)`.
    #[inline]
    pub(crate) fn quantize(&self, v: f64) -> i64 {
        let x = v * self.scale;
        // |x| < 2^63: round half away from zero in integers (x - trunc(x) is exact, and x is
        // already an integer from 2^52 up), and wrapping the low bits of the i64 is what
        // `Fixed::wrap` does with the i128. Otherwise (huge, or not finite) the general path.
        if x.abs() < 9_223_372_036_854_775_808.0 {
            let t = x as i64;
            let frac = x - t as f64;
            let k = t + i64::from(frac >= 0.5) - i64::from(frac <= -0.5);
            let f = self.ld.carried;
            let u = (k as u64) & f.mask();
            if f.signed {
                shadelsi_spec::sext(u, f.width)
            } else {
                u as i64
            }
        } else {
            self.ld.quantize(v)
        }
    }
    pub(crate) fn width(&self) -> u32 {
        self.ld.carried.width
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use shadelsi_spec::Spec;

    fn all_loads(spec: &Spec) -> Vec<Load> {
        let mut v = vec![spec.load_z(), spec.load_dz()];
        for chan in 0..2 {
            for idx in 0..4 {
                v.push(spec.load_of(RegId { chan, idx }));
            }
        }
        v
    }

    /// A value to quantise, in units of the load LSB: halves and near-halves, huge values
    /// (past 2^52 and 2^63), and plain reals.
    fn units() -> impl Strategy<Value = f64> {
        prop_oneof![
            (-1000i64..1000).prop_map(|k| k as f64 + 0.5),
            (-1000i64..1000).prop_map(|k| k as f64 + 0.49999999999999994),
            (-1000i64..1000).prop_map(|k| k as f64 - 0.5000000000000001),
            -1e6f64..1e6,
            -1e20f64..1e20,
            prop::num::f64::ANY,
            Just(9_223_372_036_854_775_808.0),
            Just(-9_223_372_036_854_775_808.0),
            Just(9_223_372_036_854_774_784.0),
            Just(4_503_599_627_370_497.0),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 5000, ..ProptestConfig::default() })]

        #[test]
        fn fast_quantiser_equals_load_quantize(u in units(), which in 0usize..10) {
            static LOADS: std::sync::OnceLock<Vec<Load>> = std::sync::OnceLock::new();
            let ld = LOADS.get_or_init(|| all_loads(&Spec::builtin()))[which];
            let r = RegLoad::new(RegId { chan: 0, idx: 0 }, ld);
            let v = u * ld.carried.lsb();
            prop_assert_eq!(r.quantize(v), ld.quantize(v), "value {} ({} LSB)", v, u);
        }
    }
}
