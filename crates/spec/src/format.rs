//! Fixed-point formats and register loads: the bit-level arithmetic every register of the
//! chip shares (masks, sign extension, the host's quantiser, a load's carried top bits).

use serde::{Deserialize, Serialize};

/// A two's-complement (or unsigned) fixed-point format: `width` bits, `frac` of them fraction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fixed {
    pub width: u32,
    pub frac: u32,
    pub signed: bool,
}

impl Fixed {
    /// Integer bits, not counting the sign bit.
    pub fn int_bits(&self) -> u32 {
        self.width - self.frac - u32::from(self.signed)
    }
    /// The bit mask of `width` bits.
    pub fn mask(&self) -> u64 {
        mask(self.width)
    }
    /// Q-notation as used in the prose: `s11.36` for signed, `u8.4` for unsigned.
    pub fn q(&self) -> String {
        format!(
            "{}{}.{}",
            if self.signed { "s" } else { "u" },
            self.int_bits(),
            self.frac
        )
    }
    /// Round `v * 2^frac` to the nearest integer (half away from zero) and wrap it to `width`
    /// bits, sign-extended for signed formats. This is the host's quantiser.
    pub fn quantize(&self, v: f64) -> i64 {
        let scaled = (v * (2f64).powi(self.frac as i32)).round();
        let i = if scaled.is_finite() {
            scaled as i128
        } else {
            0
        };
        self.wrap(i)
    }
    /// Wrap an integer to `width` bits (two's complement), sign-extended if signed.
    pub fn wrap(&self, v: i128) -> i64 {
        let m = self.mask() as i128;
        let u = (v & m) as u64;
        if self.signed {
            sext(u, self.width)
        } else {
            u as i64
        }
    }
    /// The real value of a register holding `raw`.
    pub fn to_f64(&self, raw: i64) -> f64 {
        raw as f64 / (2f64).powi(self.frac as i32)
    }
    /// The size of one unit in the last place.
    pub fn lsb(&self) -> f64 {
        (2f64).powi(-(self.frac as i32))
    }
}

/// A mask of the low `w` bits (`w` in 0..=64).
#[inline(always)]
pub const fn mask(w: u32) -> u64 {
    if w >= 64 {
        u64::MAX
    } else {
        (1u64 << w) - 1
    }
}

/// Sign-extend the low `w` bits of `v` (`w` in 1..=64).
#[inline(always)]
pub const fn sext(v: u64, w: u32) -> i64 {
    let sh = 64 - w;
    ((v << sh) as i64) >> sh
}

/// A register load: the register's format, and the narrower format the command carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Load {
    /// The register.
    pub reg: Fixed,
    /// What the command carries: the top `width` bits of the register.
    pub carried: Fixed,
    /// Left shift from the carried value to the register (`reg.width - carried.width`).
    pub shift: u32,
}

impl Load {
    pub fn new(reg: Fixed, bits: u32) -> Load {
        let shift = reg.width - bits;
        Load {
            reg,
            carried: Fixed {
                width: bits,
                frac: reg.frac.saturating_sub(shift),
                signed: reg.signed,
            },
            shift,
        }
    }
    /// The carried integer for a real value: round to nearest at the carried precision.
    pub fn quantize(&self, v: f64) -> i64 {
        let k = (v * (2f64).powi(self.carried.frac as i32)).round();
        let i = if k.is_finite() { k as i128 } else { 0 };
        self.carried.wrap(i)
    }
    /// The register value a carried integer loads.
    pub fn to_register(&self, carried: i64) -> i64 {
        self.reg.wrap((carried as i128) << self.shift)
    }
}

/// Bits needed to hold the value `n`.
pub fn bits_for(n: u64) -> u32 {
    (64 - n.leading_zeros()).max(1)
}
