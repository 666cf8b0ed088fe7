//! The hardware specification of the shadelsi shading LSI, loaded from `hw-spec/shadelsi.json`.
//!
//! This crate is the single source of truth for widths, fixed-point formats, command opcodes,
//! modes and timing. The built-in default is compiled in (`Spec::builtin`); `Spec::load` reads an
//! override file. Every other crate takes its widths from a [`Spec`]; none restates one.
//!
//! [`edit`] derives edited specs (other fraction bits for a register group, for the sweep).
//!
//! It must not depend on any other shadelsi crate, and it does no I/O except in `Spec::load`.

pub mod budget;

use serde::{Deserialize, Serialize};
use std::path::Path;

pub mod edit;

/// The text of the default specification, as shipped in `hw-spec/shadelsi.json`.
pub const BUILTIN_JSON: &str = include_str!("../../../hw-spec/shadelsi.json");

/// A specification error: where it is (file, and line/column or field) and what was expected.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}:{column}: {msg}")]
    Json {
        file: String,
        line: usize,
        column: usize,
        msg: String,
    },
    #[error("{file}: field `{field}`: {msg}")]
    Field {
        file: String,
        field: String,
        msg: String,
    },
}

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

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Clock {
    /// Clock period in nanoseconds (10 MHz = 100 ns, the rate of the chips of the era).
    pub period_ns: u32,
}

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

/// One entry of the mode table.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeSpec {
    pub name: String,
    pub code: u32,
    /// Host methods that use this mode.
    pub methods: Vec<String>,
    /// Polynomial degree of each channel along x.
    pub degree: u32,
    /// Channels in use ("d", "s").
    pub channels: Vec<String>,
    /// Whether the output stage adds a power-table entry addressed by channel s.
    pub specular_table: bool,
    /// Adder assignment per clock phase: each entry is [destination, addend]; the destination
    /// register takes destination + addend on the clock edge. One pixel takes `phases.len()`
    /// clocks.
    pub phases: Vec<Vec<[String; 2]>>,
    /// Registers loaded once per triangle (TRI command), in word order after dz.
    pub tri_regs: Vec<String>,
    /// Registers loaded per span (SPAN command), in word order after z.
    pub span_regs: Vec<String>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// Pipeline stages from the adder array to the frame-buffer write (array, output, writer).
    pub pipeline_stages: u32,
    /// Shading adders in the array.
    pub adders: u32,
    /// Decoded spans that can wait for the array (the span queue between the decoder and
    /// the array), 1 to 64.
    pub span_queue: u32,
}

/// The whole specification, as the file holds it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    pub name: String,
    pub version: u32,
    pub clock: Clock,
    pub bus: Bus,
    pub frame: Frame,
    pub channels: Channels,
    pub depth: Depth,
    pub loads: Loads,
    pub output: Output,
    pub opcodes: Opcodes,
    pub modes: Vec<ModeSpec>,
    pub timing: Timing,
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
/// The most clock phases (clocks per pixel) a mode may have in the model.
pub const MAX_PHASES: usize = 2;
/// Mode codes the model's mode decoder can hold (`2^bus.mode_bits` at most).
pub const MAX_MODES: usize = 8;
/// The number of pipeline stages the model implements (array, output stage, pixel writer).
pub const MODEL_PIPELINE_STAGES: u32 = 3;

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

/// A mode with its register references resolved.
#[derive(Debug, Clone)]
pub struct Mode {
    pub name: String,
    pub code: u32,
    pub methods: Vec<String>,
    pub degree: u32,
    pub channels: Vec<u8>,
    pub specular_table: bool,
    /// Per phase, per adder: (destination, addend).
    pub phases: Vec<Vec<(RegId, RegId)>>,
    pub tri_regs: Vec<RegId>,
    pub span_regs: Vec<RegId>,
}

impl Mode {
    pub fn clocks_per_pixel(&self) -> u32 {
        self.phases.len() as u32
    }
    /// Distinct adders used (the widest phase).
    pub fn adders_used(&self) -> usize {
        self.phases.iter().map(|p| p.len()).max().unwrap_or(0)
    }
}

impl Spec {
    /// The compiled-in default specification.
    pub fn builtin() -> Spec {
        Spec::parse(BUILTIN_JSON, "<built-in hw-spec/shadelsi.json>")
            .expect("the built-in hw-spec is valid (checked by the spec crate's tests)")
    }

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

    /// Read and validate a specification file.
    pub fn load(path: &Path) -> Result<Spec, SpecError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SpecError::Io {
            file: file.clone(),
            source,
        })?;
        Spec::parse(&text, &file)
    }

    /// Parse and validate specification text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Spec, SpecError> {
        let spec: Spec = serde_json::from_str(text).map_err(|e| SpecError::Json {
            file: file.to_string(),
            line: e.line(),
            column: e.column(),
            msg: e.to_string(),
        })?;
        spec.validate(file)?;
        Ok(spec)
    }

    /// Check every constraint the model and the setup rely on.
    pub fn validate(&self, file: &str) -> Result<(), SpecError> {
        let err = |field: &str, msg: String| SpecError::Field {
            file: file.to_string(),
            field: field.to_string(),
            msg,
        };
        let width = |field: &str, w: u32, lo: u32, hi: u32| {
            if w < lo || w > hi {
                Err(err(
                    field,
                    format!("expected a width from {lo} to {hi} bits, got {w}"),
                ))
            } else {
                Ok(())
            }
        };
        let fixed = |field: &str, f: &Fixed| -> Result<(), SpecError> {
            width(&format!("{field}.width"), f.width, 2, 64)?;
            if f.frac + u32::from(f.signed) > f.width {
                return Err(err(
                    &format!("{field}.frac"),
                    format!(
                        "fraction bits ({}) plus sign exceed the width ({})",
                        f.frac, f.width
                    ),
                ));
            }
            Ok(())
        };
        if self.clock.period_ns == 0 {
            return Err(err(
                "clock.period_ns",
                "expected a period above 0 ns".into(),
            ));
        }
        width("bus.width", self.bus.width, 8, 64)?;
        width("bus.opcode_bits", self.bus.opcode_bits, 1, 8)?;
        width("bus.mode_bits", self.bus.mode_bits, 1, 3)?;
        if self.bus.fifo_depth == 0 || self.bus.fifo_depth > 1 << 16 {
            return Err(err(
                "bus.fifo_depth",
                format!("expected 1 to 65536 words, got {}", self.bus.fifo_depth),
            ));
        }
        width("frame.coord_bits", self.frame.coord_bits, 1, 16)?;
        width("frame.count_bits", self.frame.count_bits, 1, 16)?;
        if self.frame.max_span == 0 || u64::from(self.frame.max_span) > mask(self.frame.count_bits)
        {
            return Err(err(
                "frame.max_span",
                format!(
                    "expected 1 to 2^count_bits - 1 = {}, got {}",
                    mask(self.frame.count_bits),
                    self.frame.max_span
                ),
            ));
        }
        fixed("channels.d", &self.channels.d)?;
        fixed("channels.s", &self.channels.s)?;
        fixed("depth", &self.depth.fixed())?;
        let mut loads: Vec<(String, u32, Fixed)> = Vec::new();
        for (name, l, f) in [
            ("loads.d", &self.loads.d, self.channels.d),
            ("loads.s", &self.loads.s, self.channels.s),
        ] {
            for (i, b) in l.iter().enumerate() {
                loads.push((format!("{name}[{i}]"), *b, f));
            }
        }
        loads.push(("loads.z".into(), self.loads.z, self.depth.fixed()));
        loads.push(("loads.dz".into(), self.loads.dz, self.depth.fixed()));
        for (name, l, f) in loads {
            let min = f.width - f.frac;
            if l < min || l > f.width {
                return Err(err(
                    &name,
                    format!(
                        "expected a load width from {min} (every integer bit and the sign) to the register width {}, got {l}",
                        f.width
                    ),
                ));
            }
        }
        if self.depth.zbuf_bits == 0 || self.depth.zbuf_bits > self.depth.frac.min(32) {
            return Err(err(
                "depth.zbuf_bits",
                format!(
                    "expected 1 to min(depth.frac, 32) = {}, got {}",
                    self.depth.frac.min(32),
                    self.depth.zbuf_bits
                ),
            ));
        }
        width("output.pixel_bits", self.output.pixel_bits, 1, 8)?;
        if self.output.frac > 16 {
            return Err(err(
                "output.frac",
                format!("expected 0 to 16 guard bits, got {}", self.output.frac),
            ));
        }
        width("output.table_addr_bits", self.output.table_addr_bits, 1, 16)?;
        if self.output.table_frac > 16 {
            return Err(err(
                "output.table_frac",
                format!("expected 0 to 16 bits, got {}", self.output.table_frac),
            ));
        }
        if self.output.table_frac > self.output.frac {
            return Err(err(
                "output.table_frac",
                format!(
                    "a table entry cannot carry more fraction bits ({}) than the output adder ({})",
                    self.output.table_frac, self.output.frac
                ),
            ));
        }
        if self.channels.d.frac < self.output.frac {
            return Err(err(
                "channels.d.frac",
                format!(
                    "the diffuse channel needs at least output.frac = {} fraction bits, got {}",
                    self.output.frac, self.channels.d.frac
                ),
            ));
        }
        if self.output.table_interp_bits > 8 {
            return Err(err(
                "output.table_interp_bits",
                format!(
                    "expected 0 to 8 bits, got {}",
                    self.output.table_interp_bits
                ),
            ));
        }
        let addr_frac = self.output.table_addr_bits + self.output.table_interp_bits + 1;
        if self.channels.s.frac < addr_frac {
            return Err(err(
                "channels.s.frac",
                format!(
                    "the specular channel needs at least table_addr_bits + table_interp_bits + 1 = {addr_frac} fraction bits, got {}",
                    self.channels.s.frac
                ),
            ));
        }
        let payload = self.bus.width - self.bus.opcode_bits;
        let ops = &self.opcodes;
        let all = [
            ("opcodes.nop", ops.nop),
            ("opcodes.frame", ops.frame),
            ("opcodes.mode", ops.mode),
            ("opcodes.ambient", ops.ambient),
            ("opcodes.table", ops.table),
            ("opcodes.tri", ops.tri),
            ("opcodes.span", ops.span),
            ("opcodes.span_next", ops.span_next),
            ("opcodes.table_pair", ops.table_pair),
        ];
        for (i, (name, v)) in all.iter().enumerate() {
            if u64::from(*v) > mask(self.bus.opcode_bits) {
                return Err(err(
                    name,
                    format!("opcode {v} does not fit in {} bits", self.bus.opcode_bits),
                ));
            }
            if let Some((other, _)) = all[..i].iter().find(|(_, w)| w == v) {
                return Err(err(name, format!("opcode {v} is already used by {other}")));
            }
        }
        let need = |field: &str, bits: u32| {
            if bits > payload {
                Err(err(
                    field,
                    format!(
                        "the command needs {bits} payload bits, the bus has {payload} beside the opcode"
                    ),
                ))
            } else {
                Ok(())
            }
        };
        need("frame.coord_bits", 2 * self.frame.coord_bits)?;
        need("frame.count_bits", self.frame.count_bits)?;
        need(
            "frame.count_bits",
            self.frame.coord_bits + self.frame.count_bits,
        )?;
        need(
            "output.table_addr_bits",
            self.output.table_index_bits() + self.output.table_fixed().width,
        )?;
        need("output.table_frac", 2 * self.output.table_fixed().width)?;
        need("output.frac", self.output.ambient_fixed().width)?;
        if self.timing.pipeline_stages != MODEL_PIPELINE_STAGES {
            return Err(err(
                "timing.pipeline_stages",
                format!(
                    "the model implements {MODEL_PIPELINE_STAGES} stages (array, output, writer), got {}",
                    self.timing.pipeline_stages
                ),
            ));
        }
        if self.timing.span_queue == 0 || self.timing.span_queue > 64 {
            return Err(err(
                "timing.span_queue",
                format!("expected 1 to 64 spans, got {}", self.timing.span_queue),
            ));
        }
        if self.timing.adders == 0 || self.timing.adders > 8 {
            return Err(err(
                "timing.adders",
                format!("expected 1 to 8 adders, got {}", self.timing.adders),
            ));
        }
        if self.modes.is_empty() {
            return Err(err("modes", "expected at least one mode".into()));
        }

        for (mi, m) in self.modes.iter().enumerate() {
            let f = |s: &str| format!("modes[{mi}].{s}");
            if u64::from(m.code) > mask(self.bus.mode_bits) {
                return Err(err(
                    &f("code"),
                    format!(
                        "expected 0 to {} (bus.mode_bits), got {}",
                        mask(self.bus.mode_bits),
                        m.code
                    ),
                ));
            }
            if let Some(o) = self.modes[..mi].iter().find(|o| o.code == m.code) {
                return Err(err(
                    &f("code"),
                    format!("code {} is already used by mode {}", m.code, o.name),
                ));
            }
            if !(1..=3).contains(&m.degree) {
                return Err(err(
                    &f("degree"),
                    format!("expected 1 to 3, got {}", m.degree),
                ));
            }
            for c in &m.channels {
                if !CHANNEL_NAMES.contains(&c.as_str()) {
                    return Err(err(
                        &f("channels"),
                        format!("unknown channel `{c}`, expected one of d, s"),
                    ));
                }
            }
            if m.specular_table && !m.channels.iter().any(|c| c == "s") {
                return Err(err(
                    &f("specular_table"),
                    "the power table is addressed by channel s, which this mode lacks".into(),
                ));
            }
            if m.phases.is_empty() {
                return Err(err(&f("phases"), "expected at least one phase".into()));
            }
            for (pi, p) in m.phases.iter().enumerate() {
                if m.phases.len() > MAX_PHASES {
                    return Err(err(
                        &f("phases"),
                        format!(
                            "the model supports up to {MAX_PHASES} clocks per pixel, got {}",
                            m.phases.len()
                        ),
                    ));
                }
                if p.len() > self.timing.adders as usize {
                    return Err(err(
                        &f(&format!("phases[{pi}]")),
                        format!(
                            "uses {} adders, the array has {}",
                            p.len(),
                            self.timing.adders
                        ),
                    ));
                }
                let mut dsts = Vec::new();
                for (ai, pair) in p.iter().enumerate() {
                    for r in pair {
                        if RegId::parse(r).is_none() {
                            return Err(err(
                                &f(&format!("phases[{pi}][{ai}]")),
                                format!("unknown register `{r}`, expected c.r with c in d, s and r in f, d1, d2, d3"),
                            ));
                        }
                    }
                    let d = RegId::parse(&pair[0]).unwrap();
                    let a = RegId::parse(&pair[1]).unwrap();
                    if d.chan != a.chan || a.idx != d.idx + 1 {
                        return Err(err(
                            &f(&format!("phases[{pi}][{ai}]")),
                            format!(
                                "an adder sums a register and the next difference of its own channel, got {} + {}",
                                pair[0], pair[1]
                            ),
                        ));
                    }
                    if dsts.contains(&d) {
                        return Err(err(
                            &f(&format!("phases[{pi}][{ai}]")),
                            format!("register {} is written twice in one phase", pair[0]),
                        ));
                    }
                    dsts.push(d);
                }
            }
            for (list, name) in [(&m.tri_regs, "tri_regs"), (&m.span_regs, "span_regs")] {
                for r in list {
                    if RegId::parse(r).is_none() {
                        return Err(err(&f(name), format!("unknown register `{r}`")));
                    }
                }
            }
        }
        Ok(())
    }

    /// Resolve the mode table.
    pub fn modes(&self) -> Vec<Mode> {
        self.modes
            .iter()
            .map(|m| Mode {
                name: m.name.clone(),
                code: m.code,
                methods: m.methods.clone(),
                degree: m.degree,
                channels: m
                    .channels
                    .iter()
                    .map(|c| CHANNEL_NAMES.iter().position(|n| n == c).unwrap() as u8)
                    .collect(),
                specular_table: m.specular_table,
                phases: m
                    .phases
                    .iter()
                    .map(|p| {
                        p.iter()
                            .map(|[d, a]| (RegId::parse(d).unwrap(), RegId::parse(a).unwrap()))
                            .collect()
                    })
                    .collect(),
                tri_regs: m
                    .tri_regs
                    .iter()
                    .map(|r| RegId::parse(r).unwrap())
                    .collect(),
                span_regs: m
                    .span_regs
                    .iter()
                    .map(|r| RegId::parse(r).unwrap())
                    .collect(),
            })
            .collect()
    }

    /// The mode with this name.
    pub fn mode_by_name(&self, name: &str) -> Option<Mode> {
        self.modes().into_iter().find(|m| m.name == name)
    }

    /// Format of a channel by index (0 = d, 1 = s).
    pub fn channel(&self, chan: u8) -> Fixed {
        if chan == 0 {
            self.channels.d
        } else {
            self.channels.s
        }
    }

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

    /// Width of the span queue's level counter.
    pub fn span_queue_bits(&self) -> u32 {
        bits_for(u64::from(self.timing.span_queue))
    }
}

/// Bits needed to hold the value `n`.
pub fn bits_for(n: u64) -> u32 {
    (64 - n.leading_zeros()).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_is_valid() {
        let s = Spec::builtin();
        assert_eq!(s.modes().len(), 5);
        assert_eq!(s.timing.span_queue, 4);
        assert_eq!(s.channels.d.q(), "s11.36");
    }

    #[test]
    fn quantize_rounds_and_wraps() {
        let f = Fixed {
            width: 8,
            frac: 4,
            signed: true,
        };
        assert_eq!(f.quantize(1.0), 16);
        assert_eq!(f.quantize(-1.03125), -17);
        assert_eq!(f.quantize(8.0), -128); // wraps
        assert_eq!(f.quantize(f64::NAN), 0);
        let u = Fixed {
            width: 8,
            frac: 0,
            signed: false,
        };
        assert_eq!(u.quantize(256.0), 0);
        assert_eq!(u.quantize(255.0), 255);
    }

    fn with(edit: impl Fn(&mut serde_json::Value)) -> Result<Spec, SpecError> {
        let mut v: serde_json::Value = serde_json::from_str(BUILTIN_JSON).unwrap();
        edit(&mut v);
        Spec::parse(&v.to_string(), "t.json")
    }

    #[test]
    fn bad_specs_name_the_field() {
        let e = with(|v| v["channels"]["d"]["width"] = 0.into()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.json: field `channels.d.width`: expected a width from 2 to 64 bits, got 0"
        );
        let e = with(|v| v["channels"]["s"]["width"] = 65.into()).unwrap_err();
        assert!(e.to_string().contains("channels.s.width"), "{e}");
        let e = with(|v| v["depth"]["frac"] = 60.into()).unwrap_err();
        assert!(e.to_string().contains("`depth.frac`"), "{e}");
        let e = with(|v| v["modes"][1]["phases"][0][0][0] = "q.f".into()).unwrap_err();
        assert!(e.to_string().contains("unknown register `q.f`"), "{e}");
        let e = with(|v| {
            v.as_object_mut().unwrap().remove("bus");
        })
        .unwrap_err();
        assert!(e.to_string().contains("missing field `bus`"), "{e}");
        let e = with(|v| v["bogus"] = 1.into()).unwrap_err();
        assert!(e.to_string().contains("unknown field `bogus`"), "{e}");
        let e = with(|v| v["timing"]["span_queue"] = 0.into()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.json: field `timing.span_queue`: expected 1 to 64 spans, got 0"
        );
        let e = with(|v| {
            v["timing"].as_object_mut().unwrap().remove("span_queue");
        })
        .unwrap_err();
        assert!(e.to_string().contains("missing field `span_queue`"), "{e}");
        // TABLE_PAIR: its own opcode, and two entries beside the opcode.
        let e = with(|v| v["opcodes"]["table_pair"] = 4.into()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.json: field `opcodes.table_pair`: opcode 4 is already used by opcodes.table"
        );
        let e = with(|v| {
            v["output"]["frac"] = 7.into();
            v["output"]["table_frac"] = 7.into();
        })
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.json: field `output.table_frac`: the command needs 30 payload bits, the bus has 28 beside the opcode"
        );
    }

    #[test]
    fn json_errors_have_line_and_column() {
        let e = Spec::parse("{\n  \"name\": 3\n}", "x.json").unwrap_err();
        match e {
            SpecError::Json { line, column, .. } => assert_eq!((line, column), (2, 11)),
            other => panic!("{other}"),
        }
    }
}
