//! Every number the generated Verilog uses, derived from a [`Spec`] exactly as the model
//! (`shadelsi_hw::Chip::new`) derives its own. The generator holds no width of its own: each
//! value here is computed from the spec and emitted as a `localparam`.

use crate::RtlError;
use shadelsi_hw::{err, words_left_bits, Chip, Signal, NREGS};
use shadelsi_spec::{bits_for, Carried, Command, Mode, Packing, RegId, Spec, REGS_PER_CHANNEL};

/// Where a data word of a multi-word command goes (mirrors the model's `Target`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    Count,
    Z,
    Dz,
    Reg(usize),
}

impl Target {
    /// A short lower-case name for Verilog identifiers.
    pub fn ident(&self) -> String {
        match self {
            Target::Count => "count".into(),
            Target::Z => "z".into(),
            Target::Dz => "dz".into(),
            Target::Reg(i) => reg_ident(*i),
        }
    }
    /// The name in comments (as in the hw-spec).
    pub fn label(&self) -> String {
        match self {
            Target::Count => "count".into(),
            Target::Z => "z".into(),
            Target::Dz => "dz".into(),
            Target::Reg(i) => RegId::from_flat(*i).name(),
        }
    }
}

/// `d_f`, `s_d3`: the identifier of an array register.
pub fn reg_ident(flat: usize) -> String {
    RegId::from_flat(flat).name().replace('.', "_")
}

/// How a command value is loaded: bits carried, their left shift into the register, and the
/// number of bus words.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LoadShape {
    pub bits: u32,
    pub shift: u32,
    pub words: u32,
}

/// One data word of a command: target, index of the word within the value, last word or not.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Field {
    pub target: Target,
    pub word: u32,
    pub last: bool,
}

/// Dense packing (`bus.packing`): one mode's SPAN, SPAN_NEXT or TRI, whose words go to the
/// command buffer (`cb0` the header, `cb1`.. the data words but the last) and whose last word
/// loads every value from slices of the buffer and of itself.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DenseCmd {
    /// Schedule kind: 0 SPAN, 1 TRI, 2 SPAN_NEXT.
    pub kind: u32,
    pub code: u32,
    /// Data words after the header.
    pub words: u32,
    /// Each value: its target and its pieces, low first.
    pub values: Vec<(Target, Vec<Piece>)>,
}

/// Part of a dense value: (command word, 0 the header; lowest bit in it; bits).
pub type Piece = (u32, u32, u32);

/// All derived parameters of one spec.
#[derive(Debug, Clone)]
pub struct Params {
    pub spec_name: String,
    pub spec_version: u32,
    pub bus_w: u32,
    pub op_w: u32,
    pub mode_w: u32,
    pub fifo_depth: u32,
    pub fifo_aw: u32,
    pub level_w: u32,
    /// Span-queue depth (`timing.span_queue`), its pointer width and its level width.
    pub sq: u32,
    pub sq_aw: u32,
    pub sq_w: u32,
    pub tail_w: u32,
    pub coord_w: u32,
    pub count_w: u32,
    pub max_span: u32,
    /// Width of the frame-size registers and of the memory-size straps (`coord_w + 1`, so a
    /// memory of `2^coord_w` pixels a side can be named).
    pub frame_w: u32,
    /// Frame-buffer address width (`y * width + x` with both below `2^frame_w`).
    pub fb_aw: u32,
    pub reg_w: [u32; NREGS],
    pub zw: u32,
    pub zbuf_w: u32,
    pub z_shift: u32,
    pub pix_w: u32,
    pub ofrac: u32,
    pub tab_idx_w: u32,
    pub tab_len: u32,
    pub tab_max: u32,
    pub tab_e_w: u32,
    pub amb_w: u32,
    pub tap_w: u32,
    pub fd_shift: u32,
    pub fs_shift: u32,
    /// Fraction bits of the table address (`output.table_interp_bits`): linear interpolation.
    pub interp: u32,
    pub table_shift: u32,
    /// Width of the output-stage sum (the spec's sum width plus one bit for the rounding half).
    pub sum_w: u32,
    pub left_w: u32,
    pub phase_w: u32,
    pub err_w: u32,
    /// Bit of each error flag in the status register: opcode, truncated, mode, span, addr.
    pub err_bit: [u32; 5],
    pub op_nop: u32,
    pub op_frame: u32,
    pub op_mode: u32,
    pub op_ambient: u32,
    pub op_table: u32,
    pub op_tri: u32,
    pub op_span: u32,
    pub op_span_next: u32,
    pub op_table_pair: u32,
    pub modes: Vec<Mode>,
    pub loads: Vec<(Target, LoadShape)>,
    pub span_sched: Vec<(u32, Vec<Field>)>,
    pub tri_sched: Vec<(u32, Vec<Field>)>,
    /// Bus words of the widest value minus one: the accumulator slots (0 with dense packing).
    pub acc_slots: u32,
    /// Dense packing: every mode's commands (empty with word packing), and the command
    /// buffer's words (header and data words but the last).
    pub dense: Vec<DenseCmd>,
    pub cbuf_slots: u32,
    /// Widest adder operand per physical adder (0 for an adder no mode uses).
    pub adder_w: Vec<u32>,
    pub adders: usize,
    pub signals: Vec<Signal>,
}

impl Params {
    pub fn new(spec: &Spec) -> Result<Params, RtlError> {
        check_sizes(spec)?;
        let bad = |m: String| Err(RtlError::Unsupported(m));
        let modes = spec.modes();
        let bus_w = spec.bus.width;
        let fifo_depth = spec.bus.fifo_depth;
        let fifo_aw = bits_for(u64::from(fifo_depth - 1));
        let sq = spec.timing.span_queue;
        let level_w = spec.fifo_level_bits();
        let tail_w = fifo_aw.max(level_w) + 1;
        let coord_w = spec.frame.coord_bits;
        let mut reg_w = [0; NREGS];
        for (i, w) in reg_w.iter_mut().enumerate() {
            *w = spec.channel(RegId::from_flat(i).chan).width;
        }
        let o = &spec.output;
        let tab_e_w = o.table_fixed().width;
        let amb_w = o.ambient_fixed().width;
        let tap_w = o.pixel_bits + 1 + o.frac;
        let signals = Chip::new(spec, 1, 1).signals().to_vec();
        let width_of = |name: &str| {
            signals
                .iter()
                .find(|s| s.name == name)
                .map(|s| s.width)
                .ok_or_else(|| RtlError::Unsupported(format!("the model has no signal `{name}`")))
        };
        let phase_w = width_of("array.phase")?;
        let max_phases = modes.iter().map(|m| m.phases.len()).max().unwrap_or(1) as u64;
        if bits_for(max_phases - 1) > phase_w {
            return bad(format!(
                "a mode has {max_phases} phases; the model's array.phase signal has {phase_w} bits"
            ));
        }
        let zw = spec.depth.width;
        let zbuf_w = spec.depth.zbuf_bits;
        if zbuf_w >= zw {
            return bad("depth.zbuf_bits must be below depth.width".into());
        }
        let fd_shift = spec.channels.d.frac - o.frac;
        let fs_shift = spec.channels.s.frac - o.table_addr_bits - o.table_interp_bits - 1;
        if tap_w >= spec.channels.d.width {
            return bad(format!(
                "channels.d.width: the diffuse tap (output.pixel_bits + 1 + output.frac = {tap_w} bits) must be narrower than channel d, which has {} bits",
                spec.channels.d.width
            ));
        }
        let tab_idx_w = o.table_index_bits();
        if tab_idx_w + o.table_interp_bits > spec.channels.s.width {
            return bad("the table index is wider than channel s".into());
        }
        let sum_w = o.sum_width() + 1;
        let table_shift = o.frac - o.table_frac;
        let loads = load_shapes(spec);
        let (span_sched, tri_sched) = schedules(&modes, &loads)?;
        let left_w = words_left_bits(spec);
        let longest = span_sched
            .iter()
            .chain(&tri_sched)
            .map(|(_, s)| s.len() as u64)
            .max()
            .unwrap_or(0);
        if bits_for(longest) > left_w {
            return bad("a command is longer than the model's dec.left counter".into());
        }
        let dense = dense_cmds(spec, &modes);
        let cbuf_slots = dense.iter().map(|c| c.words).max().unwrap_or(0);
        let acc_slots = if dense.is_empty() {
            loads.iter().map(|(_, l)| l.words).max().unwrap_or(1) - 1
        } else {
            0
        };
        let adders = spec.timing.adders as usize;
        let adder_w = adder_widths(&modes, &reg_w, adders);
        let flag_bit = |f: u32| f.trailing_zeros();
        let p = Params {
            spec_name: spec.name.clone(),
            spec_version: spec.version,
            bus_w,
            op_w: spec.bus.opcode_bits,
            mode_w: spec.bus.mode_bits,
            fifo_depth,
            fifo_aw,
            level_w,
            sq,
            sq_aw: bits_for(u64::from(sq - 1)),
            sq_w: spec.span_queue_bits(),
            tail_w,
            coord_w,
            count_w: spec.frame.count_bits,
            max_span: spec.frame.max_span,
            frame_w: coord_w + 1,
            fb_aw: 2 * coord_w + 1,
            reg_w,
            zw,
            zbuf_w,
            z_shift: spec.depth.frac - zbuf_w,
            pix_w: o.pixel_bits,
            ofrac: o.frac,
            tab_idx_w,
            tab_len: o.table_len() as u32,
            tab_max: 1 << o.table_addr_bits,
            tab_e_w,
            amb_w,
            tap_w,
            fd_shift,
            fs_shift,
            interp: o.table_interp_bits,
            table_shift,
            sum_w,
            left_w,
            phase_w,
            err_w: err::BITS,
            err_bit: [
                flag_bit(err::OPCODE),
                flag_bit(err::TRUNCATED),
                flag_bit(err::MODE),
                flag_bit(err::SPAN),
                flag_bit(err::ADDR),
            ],
            op_nop: spec.opcodes.nop,
            op_frame: spec.opcodes.frame,
            op_mode: spec.opcodes.mode,
            op_ambient: spec.opcodes.ambient,
            op_table: spec.opcodes.table,
            op_tri: spec.opcodes.tri,
            op_span: spec.opcodes.span,
            op_span_next: spec.opcodes.span_next,
            op_table_pair: spec.opcodes.table_pair,
            modes,
            loads,
            span_sched,
            tri_sched,
            acc_slots,
            dense,
            cbuf_slots,
            adder_w,
            adders,
            signals,
        };
        p.check_signal_widths()?;
        Ok(p)
    }

    /// The signals the model traces must have the widths the RTL registers have.
    fn check_signal_widths(&self) -> Result<(), RtlError> {
        for s in &self.signals {
            let w = self.signal_width(&s.name)?;
            if w != s.width {
                return Err(RtlError::Unsupported(format!(
                    "signal {}: the model traces {} bits, the RTL has {w}",
                    s.name, s.width
                )));
            }
        }
        Ok(())
    }

    /// True when some command of some mode loads `t`.
    pub fn loaded(&self, t: Target) -> bool {
        self.span_sched
            .iter()
            .chain(&self.tri_sched)
            .any(|(_, s)| s.iter().any(|f| f.target == t))
    }

    pub fn load(&self, t: Target) -> LoadShape {
        self.loads.iter().find(|(x, _)| *x == t).unwrap().1
    }

    /// Index of the f register of channel `chan` in the flat register file.
    pub fn f_reg(chan: usize) -> usize {
        chan * REGS_PER_CHANNEL
    }

    /// Width of a trace signal as the RTL holds it.
    pub fn signal_width(&self, name: &str) -> Result<u32, RtlError> {
        Ok(match name {
            "bus.valid" | "bus.ready" | "bus.eos" | "dec.busy" | "dec.pop" | "array.active"
            | "out.valid" | "wr.valid" | "wr.pass" => 1,
            "bus.data" => self.bus_w,
            "fifo.level" => self.level_w,
            "dec.queued" => self.sq_w,
            "dec.left" => self.left_w,
            "dec.errors" => self.err_w,
            "dec.tptr" => self.tab_idx_w,
            "array.mode" => self.mode_w,
            "array.phase" => self.phase_w,
            "span.x" | "span.y" | "out.x" | "out.y" | "wr.x" | "wr.y" => self.coord_w,
            "span.count" => self.count_w,
            "span.z" | "span.dz" => self.zw,
            "out.idx" => self.tab_idx_w,
            "out.spec" => self.tab_e_w,
            "out.pix" | "wr.pix" => self.pix_w,
            "wr.z" => self.zbuf_w,
            n => match n.strip_prefix("array.").and_then(RegId::parse) {
                Some(r) => self.reg_w[r.flat()],
                None => {
                    return Err(RtlError::Unsupported(format!(
                        "the model traces `{n}`, which the RTL does not know"
                    )))
                }
            },
        })
    }
}

/// The shape of each target's load: bits carried, zero bits below them, bus words.
fn load_shapes(spec: &Spec) -> Vec<(Target, LoadShape)> {
    let shape = |l: shadelsi_spec::Load| LoadShape {
        bits: l.carried.width,
        shift: l.shift,
        words: spec.words_for(l.carried.width),
    };
    let mut loads = vec![
        (
            Target::Count,
            LoadShape {
                bits: spec.frame.count_bits,
                shift: 0,
                words: 1,
            },
        ),
        (Target::Z, shape(spec.load_z())),
        (Target::Dz, shape(spec.load_dz())),
    ];
    for i in 0..NREGS {
        loads.push((Target::Reg(i), shape(spec.load_of(RegId::from_flat(i)))));
    }
    loads
}

/// A mode code and the fields its command's data words load, in order.
type Schedule = Vec<(u32, Vec<Field>)>;

/// Each mode's SPAN and TRI schedules: the data words in order, each the word of a field.
fn schedules(
    modes: &[Mode],
    loads: &[(Target, LoadShape)],
) -> Result<(Schedule, Schedule), RtlError> {
    let shape_of = |t: Target| loads.iter().find(|(x, _)| *x == t).unwrap().1;
    let fields = |out: &mut Vec<Field>, t: Target| {
        let n = shape_of(t).words;
        for k in 0..n {
            out.push(Field {
                target: t,
                word: k,
                last: k + 1 == n,
            });
        }
    };
    let mut span_sched = Vec::new();
    let mut tri_sched = Vec::new();
    for m in modes {
        let mut s = vec![Field {
            target: Target::Count,
            word: 0,
            last: true,
        }];
        fields(&mut s, Target::Z);
        for r in &m.span_regs {
            fields(&mut s, Target::Reg(r.flat()));
        }
        if s.last().map(|f| f.target) == Some(Target::Count) {
            return Err(RtlError::Unsupported(
                "a SPAN must end with a value after its count".into(),
            ));
        }
        span_sched.push((m.code, s));
        let mut t = Vec::new();
        fields(&mut t, Target::Dz);
        for r in &m.tri_regs {
            fields(&mut t, Target::Reg(r.flat()));
        }
        tri_sched.push((m.code, t));
    }
    Ok((span_sched, tri_sched))
}

/// Dense packing: each mode's SPAN, TRI and SPAN_NEXT, from the spec's dense layout.
fn dense_cmds(spec: &Spec, modes: &[Mode]) -> Vec<DenseCmd> {
    if spec.bus.packing != Packing::Dense {
        return Vec::new();
    }
    let mut out = Vec::new();
    for m in modes {
        for (kind, cmd) in [
            (0, Command::Span),
            (1, Command::Tri),
            (2, Command::SpanNext),
        ] {
            let layout = spec.dense_layout(m, cmd);
            let values = layout
                .fields
                .iter()
                .map(|f| {
                    let t = match f.what {
                        Carried::Count => Target::Count,
                        Carried::Z => Target::Z,
                        Carried::Dz => Target::Dz,
                        Carried::Reg(r) => Target::Reg(r.flat()),
                    };
                    let pieces = spec
                        .dense_pieces(f)
                        .iter()
                        .map(|p| (p.word, p.bit, p.len))
                        .collect();
                    (t, pieces)
                })
                .collect();
            out.push(DenseCmd {
                kind,
                code: m.code,
                words: layout.words,
                values,
            });
        }
    }
    out
}

/// Each adder's width: the widest register it adds in any mode and phase.
fn adder_widths(modes: &[Mode], reg_w: &[u32; NREGS], adders: usize) -> Vec<u32> {
    let mut adder_w = vec![0u32; adders];
    for m in modes {
        for p in &m.phases {
            for (a, (d, s)) in p.iter().enumerate() {
                adder_w[a] = adder_w[a].max(reg_w[d.flat()]).max(reg_w[s.flat()]);
            }
        }
    }
    adder_w
}

/// The sizes the RTL's structures need: a FIFO of 2 words, a banked table, a queue of 2.
fn check_sizes(spec: &Spec) -> Result<(), RtlError> {
    let bad = |m: String| Err(RtlError::Unsupported(m));
    let fifo_depth = spec.bus.fifo_depth;
    let sq = spec.timing.span_queue;
    if fifo_depth < 2 {
        return bad(format!(
            "bus.fifo_depth {fifo_depth}: the RTL FIFO needs at least 2 words"
        ));
    }
    if spec.output.table_addr_bits < 2 {
        return bad(format!(
            "output.table_addr_bits {}: the RTL's even/odd-banked power table needs at least 2",
            spec.output.table_addr_bits
        ));
    }
    if sq < 2 {
        return bad(format!(
            "timing.span_queue {sq}: the RTL span queue needs at least 2 entries"
        ));
    }
    Ok(())
}
