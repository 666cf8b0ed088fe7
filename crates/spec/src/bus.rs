//! The command bus and what its commands carry: bus and FIFO widths, the frame's coordinate
//! and count fields, the opcodes, and how many top bits of each register a TRI or SPAN loads.

use crate::{bits_for, Load, Mode, RegId, Spec, REGS_PER_CHANNEL};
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
    /// How a SPAN, SPAN_NEXT or TRI carries its values: `word` (the default: each value in
    /// its own ceil(load / width) words after the header) or `dense` (the header's fields, then
    /// every value back to back, from the header's free bits on across whole words).
    #[serde(default, skip_serializing_if = "Packing::is_word")]
    pub packing: Packing,
}

/// How the shading commands carry their values (see [`Bus::packing`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Packing {
    #[default]
    Word,
    Dense,
}

impl Packing {
    pub fn is_word(&self) -> bool {
        *self == Packing::Word
    }
}

/// The shading commands, whose values a [`DenseLayout`] places.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// SPAN: x and y in the header, then the count, z and the span registers.
    Span,
    /// SPAN_NEXT: x and count in the header, then z and the span registers.
    SpanNext,
    /// TRI: dz and the triangle registers.
    Tri,
}

/// A value a dense command carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Carried {
    Count,
    Z,
    Dz,
    Reg(RegId),
}

/// A value's place in a dense command's bit stream: the stream is the header word's bits below
/// the opcode, then each data word's bits, low bit first.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DenseField {
    pub what: Carried,
    /// First stream bit.
    pub at: u32,
    /// Bits carried.
    pub width: u32,
}

/// One piece of a dense value: the bits it takes of one command word.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DensePiece {
    /// The command's word (0: the header).
    pub word: u32,
    /// The piece's first bit in that word.
    pub bit: u32,
    /// Bits in the piece.
    pub len: u32,
    /// The value's bits before this piece (the piece is the value's bits `done..done + len`).
    pub done: u32,
}

/// The layout of one mode's dense SPAN, SPAN_NEXT or TRI.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DenseLayout {
    /// The values after the header's own fields (x, y or x, count), in stream order.
    pub fields: Vec<DenseField>,
    /// Data words after the header: enough for the stream, and at least one (the decoder ends
    /// a command on a data word).
    pub words: u32,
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

    /// Stream bits a dense command's header word carries: all but the opcode.
    pub fn header_stream_bits(&self) -> u32 {
        self.bus.width - self.bus.opcode_bits
    }

    /// Where stream bit `s` of a dense command is: (word of the command, 0 the header; bit).
    pub fn stream_bit(&self, s: u32) -> (u32, u32) {
        let h = self.header_stream_bits();
        if s < h {
            (0, s)
        } else {
            (1 + (s - h) / self.bus.width, (s - h) % self.bus.width)
        }
    }

    /// The pieces of the dense value `f`, one per command word it touches, low bits first:
    /// the decoder (model and RTL) assembles the value from them.
    pub fn dense_pieces(&self, f: &DenseField) -> Vec<DensePiece> {
        let mut pieces = Vec::new();
        let mut done = 0;
        while done < f.width {
            let (word, bit) = self.stream_bit(f.at + done);
            let room = if word == 0 {
                self.header_stream_bits()
            } else {
                self.bus.width
            } - bit;
            let len = room.min(f.width - done);
            pieces.push(DensePiece {
                word,
                bit,
                len,
                done,
            });
            done += len;
        }
        pieces
    }

    /// The dense layout of `mode`'s command `cmd`: the header's fields (SPAN: x, y; SPAN_NEXT:
    /// x, count; TRI: none), then the count (SPAN), z or dz, and the mode's registers.
    pub fn dense_layout(&self, mode: &Mode, cmd: Command) -> DenseLayout {
        let c = self.frame.coord_bits;
        let (mut at, mut vals) = match cmd {
            Command::Span => (2 * c, vec![(Carried::Count, self.frame.count_bits)]),
            Command::SpanNext => (c + self.frame.count_bits, vec![]),
            Command::Tri => (0, vec![]),
        };
        let regs = if cmd == Command::Tri {
            vals.push((Carried::Dz, self.load_dz().carried.width));
            &mode.tri_regs
        } else {
            vals.push((Carried::Z, self.load_z().carried.width));
            &mode.span_regs
        };
        vals.extend(
            regs.iter()
                .map(|r| (Carried::Reg(*r), self.load_of(*r).carried.width)),
        );
        let mut fields = Vec::with_capacity(vals.len());
        for (what, width) in vals {
            fields.push(DenseField { what, at, width });
            at += width;
        }
        let past_header = at.saturating_sub(self.header_stream_bits());
        DenseLayout {
            fields,
            words: past_header.div_ceil(self.bus.width).max(1),
        }
    }

    /// Width of the FIFO level counter.
    pub fn fifo_level_bits(&self) -> u32 {
        bits_for(u64::from(self.bus.fifo_depth))
    }
}

#[cfg(test)]
mod tests {
    use crate::{Command, Packing, Spec, BUILTIN_JSON};

    fn dense_64() -> Spec {
        let mut v: serde_json::Value = serde_json::from_str(BUILTIN_JSON).unwrap();
        v["bus"]["width"] = 64.into();
        v["bus"]["packing"] = "dense".into();
        Spec::parse(&v.to_string(), "t.json").unwrap()
    }

    #[test]
    fn dense_layouts_pack_values_back_to_back() {
        let spec = dense_64();
        assert_eq!(spec.bus.packing, Packing::Dense);
        let modes = spec.modes();
        let words = |name: &str, c: Command| {
            let m = modes.iter().find(|m| m.name == name).unwrap();
            spec.dense_layout(m, c).words
        };
        // cubic2's SPAN_NEXT: x, count (24 bits), z 32, d.f 32, d.d1 32, d.d2 48, s.f 32,
        // s.d1 32, s.d2 56: 288 bits, 60 in the header and 228 in 4 data words.
        assert_eq!(words("cubic2", Command::SpanNext), 4);
        assert_eq!(words("cubic2", Command::Span), 4);
        assert_eq!(words("cubic2", Command::Tri), 2);
        assert_eq!(words("linear", Command::SpanNext), 1);
        let m = modes.iter().find(|m| m.name == "cubic2").unwrap();
        let l = spec.dense_layout(m, Command::SpanNext);
        // z from bit 24, in the header; d.f from bit 56 crosses into the first data word.
        assert_eq!((l.fields[0].at, l.fields[0].width), (24, 32));
        assert_eq!(spec.stream_bit(l.fields[1].at), (0, 56));
        assert_eq!(spec.stream_bit(l.fields[1].at + 4), (1, 0));
        // d.f's 32 bits: 4 in the header's top bits (56..60), 28 from the first data word.
        let p = |word, bit, len, done| super::DensePiece {
            word,
            bit,
            len,
            done,
        };
        assert_eq!(
            spec.dense_pieces(&l.fields[1]),
            [p(0, 56, 4, 0), p(1, 0, 28, 4)]
        );
        // d.d2 (48 bits from stream bit 120): the top 4 bits of data word 1, then 44 of word 2.
        let d2 = l.fields[3];
        assert_eq!((d2.at, d2.width), (120, 48));
        assert_eq!(spec.dense_pieces(&d2), [p(1, 60, 4, 0), p(2, 0, 44, 4)]);
    }

    #[test]
    fn packing_is_word_or_dense() {
        let mut v: serde_json::Value = serde_json::from_str(BUILTIN_JSON).unwrap();
        v["bus"]["packing"] = "tight".into();
        let e = Spec::parse(&v.to_string(), "t.json")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("t.json") && e.contains("unknown variant `tight`"),
            "{e}"
        );
        assert_eq!(Spec::builtin().bus.packing, Packing::Word);
    }
}
