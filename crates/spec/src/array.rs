//! The shading array's registers: the two channels' formats, the depth format, and the
//! register names (channel d or s; f, D1, D2, D3) the mode table refers to.

use crate::{Fixed, Spec};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Channels {
    /// Diffuse channel (units: output LSB; 1.0 = one step of the 8-bit pixel).
    pub d: Fixed,
    /// Specular-argument channel (units: N.H, 1.0 = the full scale of the power table).
    pub s: Fixed,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Depth {
    pub width: u32,
    pub frac: u32,
    pub signed: bool,
    /// Bits stored per pixel in the z-buffer: the top `zbuf_bits` fraction bits of z.
    pub zbuf_bits: u32,
}

impl Depth {
    pub fn fixed(&self) -> Fixed {
        Fixed {
            width: self.width,
            frac: self.frac,
            signed: self.signed,
        }
    }
}

/// A register of the shading array: channel (0 = d, 1 = s) and index (0 = f, 1..=3 = D1..D3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RegId {
    pub chan: u8,
    pub idx: u8,
}

/// Registers per channel (f, D1, D2, D3).
pub const REGS_PER_CHANNEL: usize = 4;
/// Channels in the array.
pub const CHANNELS: usize = 2;
/// Channel names in register-file order.
pub const CHANNEL_NAMES: [&str; CHANNELS] = ["d", "s"];
/// Register names within a channel.
pub const REG_NAMES: [&str; REGS_PER_CHANNEL] = ["f", "d1", "d2", "d3"];

/// One adder of the array: two's-complement sum of two registers at width `64 - sh`, wrapping
/// (the carry out of the top bit is dropped). `sh` is `64 - width`.
#[inline(always)]
pub fn wrap_add(a: i64, b: i64, sh: u32) -> i64 {
    (a.wrapping_add(b) << sh) >> sh
}

/// One channel's adders in one clock: `r[i] += r[i + 1]` for every bit i of `mask` (a mode's
/// [`crate::Mode::step_masks`]), old values on the right-hand side (ascending order reads each
/// addend before it changes), each sum wrapping at width `64 - sh`.
#[inline(always)]
pub fn step_registers(r: &mut [i64], mask: u8, sh: u32) {
    for i in 0..REGS_PER_CHANNEL - 1 {
        if mask & (1 << i) != 0 {
            r[i] = wrap_add(r[i], r[i + 1], sh);
        }
    }
}

impl RegId {
    /// Index into the flat register file (`chan * 4 + idx`).
    pub fn flat(&self) -> usize {
        self.chan as usize * REGS_PER_CHANNEL + self.idx as usize
    }
    pub fn from_flat(i: usize) -> RegId {
        RegId {
            chan: (i / REGS_PER_CHANNEL) as u8,
            idx: (i % REGS_PER_CHANNEL) as u8,
        }
    }
    pub fn name(&self) -> String {
        format!(
            "{}.{}",
            CHANNEL_NAMES[self.chan as usize], REG_NAMES[self.idx as usize]
        )
    }
    pub fn parse(s: &str) -> Option<RegId> {
        let (c, r) = s.split_once('.')?;
        let chan = CHANNEL_NAMES.iter().position(|n| *n == c)? as u8;
        let idx = REG_NAMES.iter().position(|n| *n == r)? as u8;
        Some(RegId { chan, idx })
    }
}

impl Spec {
    /// Format of a channel by index (0 = d, 1 = s).
    pub fn channel(&self, chan: u8) -> Fixed {
        if chan == 0 {
            self.channels.d
        } else {
            self.channels.s
        }
    }
}
