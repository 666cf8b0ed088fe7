//! The output stage: pixel width, guard bits, the power table, and the shifts and limits
//! derived from them.

use crate::{mask, Fixed, Spec};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Bits of the written pixel.
    pub pixel_bits: u32,
    /// Guard fraction bits carried by the output adder (ambient, diffuse tap, table entries).
    pub frac: u32,
    /// The power table has `2^table_addr_bits + 1` entries covering N.H in [0, 1].
    pub table_addr_bits: u32,
    /// Fraction bits of a power-table entry (entry width = pixel_bits + table_frac).
    pub table_frac: u32,
    /// Fraction bits of the table address below `table_addr_bits`: the output stage
    /// interpolates linearly between the two entries around the address with a weight of this
    /// many bits (0: no interpolation, the nearest entry). Absent in a file: 0.
    #[serde(default)]
    pub table_interp_bits: u32,
}

impl Output {
    /// Entries in the power table.
    pub fn table_len(&self) -> usize {
        (1usize << self.table_addr_bits) + 1
    }
    /// Width of the table address field (it must hold `2^table_addr_bits`).
    pub fn table_index_bits(&self) -> u32 {
        self.table_addr_bits + 1
    }
    /// Format of one power-table entry.
    pub fn table_fixed(&self) -> Fixed {
        Fixed {
            width: self.pixel_bits + self.table_frac,
            frac: self.table_frac,
            signed: false,
        }
    }
    /// Format of the ambient register.
    pub fn ambient_fixed(&self) -> Fixed {
        Fixed {
            width: self.pixel_bits + self.frac,
            frac: self.frac,
            signed: false,
        }
    }
    /// Output LSBs of intensity 1 (the largest pixel, 2^pixel_bits - 1): the unit of channel d,
    /// the ambient register and the table entries.
    pub fn full_scale(&self) -> f64 {
        mask(self.pixel_bits) as f64
    }
    /// Width of the output sum (ambient + diffuse tap + table entry), before saturation:
    /// three unsigned terms each below 2^(pixel_bits+1) need two more bits.
    pub fn sum_width(&self) -> u32 {
        self.pixel_bits + 3 + self.frac
    }
}

/// The output stage's shifts and limits, derived from the widths (hw-spec/README.md, Output
/// stage): what the model's stages, and its left-aligned kernel, compute with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputShifts {
    /// Right shift of f_d to the diffuse tap (at `output.frac` fraction bits).
    pub fd_shift: u32,
    /// Right shift of f_s to the table address at one bit more than `table_addr_bits +
    /// table_interp_bits` (rounded by +1 and >> 1).
    pub fs_shift: u32,
    /// Fraction bits of the table address (`output.table_interp_bits`): the interpolation
    /// weight between entries `address >> interp` and the next.
    pub interp: u32,
    /// Right shift of z to the z-buffer key.
    pub z_shift: u32,
    /// Saturation of the diffuse tap (2^(pixel_bits + 1) at `output.frac` fraction bits).
    pub tap_max: i64,
    /// The largest table address, 2^table_addr_bits.
    pub table_max: i64,
    /// Left shift of a table entry to `output.frac` fraction bits.
    pub table_shift: u32,
    /// The rounding half at `output.frac` fraction bits.
    pub half: u32,
    /// Right shift of the sum to the pixel.
    pub out_shift: u32,
    /// The largest pixel and z-buffer key.
    pub pix_max: u32,
    pub zq_max: i64,
}

/// The output stage's arithmetic, defined once for the hw model (its stages and its left-aligned
/// kernel, with [`OutputShifts::aligned`]) and for the setup's prediction of the chip's pixels.
/// (`max` then `min` rather than `clamp`, which would check its bounds' order every pixel.)
impl OutputShifts {
    /// The diffuse tap of f_d: max(0, f_d) at `output.frac` fraction bits, saturated at
    /// `tap_max`.
    #[inline(always)]
    pub fn diffuse_tap(&self, fd: i64) -> i64 {
        (fd >> self.fd_shift).max(0).min(self.tap_max)
    }
    /// The power table's address of f_s: `interp` fraction bits below `table_max`, rounded.
    #[inline(always)]
    pub fn table_address(&self, fs: i64) -> i64 {
        ((fs >> self.fs_shift) + 1) >> 1
    }
    /// The power table at address `t`: clamped to `0..=table_max << interp`, the entry at
    /// `i = t >> interp` interpolated toward entry i + 1 by the weight `w = t mod 2^interp`,
    /// `e_i + round_half_up((e_(i+1) - e_i) w / 2^interp)` (the two entries are in the
    /// table's two banks, read in the same clock). Returns (i, the entry).
    #[inline(always)]
    pub fn table_entry(&self, table: &[u32], t: i64) -> (u32, u32) {
        let interp = self.interp;
        let t = t.max(0).min(self.table_max << interp);
        let i = (t >> interp) as usize;
        let e0 = table[i];
        if interp == 0 {
            return (i as u32, e0);
        }
        let w = t & ((1 << interp) - 1);
        if w == 0 {
            return (i as u32, e0);
        }
        let e1 = table[i + 1] as i64;
        let d = ((e1 - e0 as i64) * w + (1 << (interp - 1))) >> interp;
        (i as u32, (e0 as i64 + d) as u32)
    }
    /// The ambient register plus the rounding half: the part of the output sum fixed for a
    /// span (a loop over pixels computes it once).
    #[inline(always)]
    pub fn pixel_base(&self, ambient: u32) -> i64 {
        ambient as i64 + self.half as i64
    }
    /// The pixel of the sum `base` ([`Self::pixel_base`]) + diffuse tap + table entry:
    /// rounded (the half is in `base`) and saturated.
    #[inline(always)]
    pub fn pixel(&self, base: i64, tap: i64, entry: u32) -> u8 {
        let sum = base + tap + ((entry as i64) << self.table_shift);
        ((sum >> self.out_shift) as u32).min(self.pix_max) as u8
    }
    /// The z-buffer key of z: its top `zbuf_bits` fraction bits, saturated.
    #[inline(always)]
    pub fn zbuf_key(&self, z: i64) -> u32 {
        (z >> self.z_shift).max(0).min(self.zq_max) as u32
    }
    /// The output stage on f_d and f_s: (table address, table entry, pixel); with no
    /// `specular` table term the address and entry are 0.
    #[inline(always)]
    pub fn shade(
        &self,
        table: &[u32],
        ambient: u32,
        fd: i64,
        fs: i64,
        specular: bool,
    ) -> (u32, u32, u8) {
        let (idx, entry) = if specular {
            self.table_entry(table, self.table_address(fs))
        } else {
            (0, 0)
        };
        let pix = self.pixel(self.pixel_base(ambient), self.diffuse_tap(fd), entry);
        (idx, entry, pix)
    }

    /// The same for registers held left-aligned in 64 bits (a register of width w as
    /// `value << (64 - w)`): each right shift plus its register's alignment, at most 63 (an
    /// arithmetic shift by 63 leaves only the sign, as two shifts adding to 64 or more do).
    pub fn aligned(&self, spec: &Spec) -> OutputShifts {
        let sh = |f: Fixed, s: u32| (64 - f.width + s).min(63);
        OutputShifts {
            fd_shift: sh(spec.channels.d, self.fd_shift),
            fs_shift: sh(spec.channels.s, self.fs_shift),
            z_shift: sh(spec.depth.fixed(), self.z_shift),
            ..*self
        }
    }
}

impl Spec {
    /// The output stage's shifts and limits (see [`OutputShifts`]).
    pub fn output_shifts(&self) -> OutputShifts {
        let o = &self.output;
        let t = o.table_addr_bits;
        OutputShifts {
            fd_shift: self.channels.d.frac - o.frac,
            fs_shift: self.channels.s.frac - t - o.table_interp_bits - 1,
            interp: o.table_interp_bits,
            z_shift: self.depth.frac - self.depth.zbuf_bits,
            tap_max: mask(o.pixel_bits + 1 + o.frac) as i64,
            table_max: 1 << t,
            table_shift: o.frac - o.table_frac,
            half: if o.frac > 0 { 1 << (o.frac - 1) } else { 0 },
            out_shift: o.frac,
            pix_max: mask(o.pixel_bits) as u32,
            zq_max: mask(self.depth.zbuf_bits) as i64,
        }
    }
}
