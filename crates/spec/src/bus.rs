//! The command bus and what its commands carry: bus and FIFO widths, the frame's coordinate
//! and count fields, the opcodes, and how many top bits of each register a TRI or SPAN loads.

use crate::{bits_for, Load, RegId, Spec, REGS_PER_CHANNEL};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bus {
    /// Command bus width in bits; one word is accepted per clock.
    pub width: u32,
    /// Opcode field width; the opcode occupies the top bits of a header word.
    pub opcode_bits: u32,
    /// Width of the mode-code field of the MODE command (and of the mode register).
    pub mode_bits: u32,
    /// Depth of the command FIFO in words.
    pub fifo_depth: u32,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Frame {
    /// Width of the x and y fields (pixel address counter and scanline register).
    pub coord_bits: u32,
    /// Width of the span pixel count field.
    pub count_bits: u32,
    /// Longest span the chip accepts, in pixels.
    pub max_span: u32,
}

/// Load widths: how many of a register's top bits a TRI or SPAN command carries. The bits
/// below are loaded as zero, so a load of `L` bits into a `W`-bit register with `F` fraction
/// bits has `F - (W - L)` fraction bits of precision.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Loads {
    /// Channel d: f, D1, D2, D3.
    pub d: [u32; REGS_PER_CHANNEL],
    /// Channel s: f, D1, D2, D3.
    pub s: [u32; REGS_PER_CHANNEL],
    /// Depth start value z.
    pub z: u32,
    /// Depth step dz.
    pub dz: u32,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Opcodes {
    pub nop: u32,
    pub frame: u32,
    pub mode: u32,
    pub ambient: u32,
    pub table: u32,
    pub tri: u32,
    pub span: u32,
    /// A SPAN on the scanline below the last one: x and count in the header, y = y + 1.
    pub span_next: u32,
    /// Two power-table entries in one word, at the decoder's table pointer and the next
    /// address (TABLE sets the pointer to its address + 1; TABLE_PAIR advances it by 2).
    pub table_pair: u32,
}

impl Spec {
    /// How a register is loaded: the format of the value the command carries (its top
    /// `load` bits) and the shift that places it in the register.
    pub fn load_of(&self, r: RegId) -> Load {
        let f = self.channel(r.chan);
        let l = if r.chan == 0 {
            self.loads.d
        } else {
            self.loads.s
        }[r.idx as usize];
        Load::new(f, l)
    }
    /// How the depth start value is loaded.
    pub fn load_z(&self) -> Load {
        Load::new(self.depth.fixed(), self.loads.z)
    }
    /// How the depth step is loaded.
    pub fn load_dz(&self) -> Load {
        Load::new(self.depth.fixed(), self.loads.dz)
    }

    /// Bus words needed to carry one value of `width` bits.
    pub fn words_for(&self, width: u32) -> u32 {
        width.div_ceil(self.bus.width)
    }

    /// Width of the FIFO level counter.
    pub fn fifo_level_bits(&self) -> u32 {
        bits_for(u64::from(self.bus.fifo_depth))
    }
}
