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

impl OutputShifts {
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
