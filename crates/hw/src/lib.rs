//! The cycle-level model of the shadelsi shading LSI: command FIFO, decoder, the four-adder
//! forward-difference array, the output stage (power table, combine, round, saturate) and the
//! pixel writer (depth test, frame-buffer write). One [`Chip::step`] is one clock.
//!
//! Every width, format, opcode and mode comes from a [`shadelsi_spec::Spec`]. The model knows
//! nothing of files or trace formats: it hands a per-clock snapshot of its signals to an optional
//! [`Probe`]. With [`NoProbe`] the clock loop has no allocation, no dynamic dispatch and no
//! formatting, and [`Driver::run`] simulates the array and the front end apart while a span is in
//! the array, and runs the decoder over a batch of words while the array waits for one (a fast
//! path proven equal to stepping clock by clock by `tests/fast_path.rs`). On x86-64 CPUs with
//! BMI2 that fast path runs a copy of itself compiled for BMI2, chosen once per call (the one
//! `unsafe` call in the crate, behind the CPU check); [`Driver::portable`] forces the other.
//! Its pixel loop also has a copy with the built-in spec's output-stage constants compiled in
//! (`build.rs` writes them from the spec crate), used when a chip's spec has the same ones.
//!
//! This crate must not depend on the scene, setup, reference, trace or CLI crates.

use shadelsi_spec::{
    bits_for, mask, Mode, OutputShifts, RegId, Spec, CHANNELS, MAX_MODES, MAX_PHASES,
    REGS_PER_CHANNEL,
};

mod kernel;
mod signals;
use kernel::span_kernel;
pub use signals::{Signal, SignalId};

/// Registers in the array's register file (two channels of f, D1, D2, D3).
pub const NREGS: usize = CHANNELS * REGS_PER_CHANNEL;

/// Error flags in the status register (sticky, host-readable).
pub mod err {
    /// A header word with an opcode the spec does not define. The word is dropped.
    pub const OPCODE: u32 = 1 << 0;
    /// The stream ended (eos asserted) in the middle of a command. The command is dropped.
    pub const TRUNCATED: u32 = 1 << 1;
    /// A MODE command with a code the mode table does not define. The mode is unchanged.
    pub const MODE: u32 = 1 << 2;
    /// A SPAN with a pixel count of 0 or above `frame.max_span`. The span is dropped.
    pub const SPAN: u32 = 1 << 3;
    /// A pixel outside the frame set by FRAME, a FRAME larger than the frame-buffer memory, or
    /// a TABLE or TABLE_PAIR address outside the power table. The write is dropped.
    pub const ADDR: u32 = 1 << 4;
    /// Number of flag bits.
    pub const BITS: u32 = 5;
    /// Human names, by bit.
    pub const NAMES: [&str; BITS as usize] = ["opcode", "truncated", "mode", "span", "addr"];
}

/// What the host drives onto the command bus in one clock.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BusIn {
    /// A word is presented.
    pub valid: bool,
    /// The word (low `bus.width` bits are used).
    pub data: u64,
    /// End of stream: no more words will come.
    pub eos: bool,
}

/// Receives one snapshot per clock. `values` is indexed like [`Chip::signals`].
pub trait Probe {
    /// False for a probe that ignores snapshots; the model then builds none.
    const ENABLED: bool = true;
    fn clock(&mut self, clock: u64, values: &[u64]);
}

/// The default probe: no snapshot is ever built.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoProbe;
impl Probe for NoProbe {
    const ENABLED: bool = false;
    #[inline(always)]
    fn clock(&mut self, _: u64, _: &[u64]) {}
}

/// Counters the chip keeps (readable by the host).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Counters {
    /// Clocks simulated.
    pub clocks: u64,
    /// Pixels shaded by the array (frame-buffer write attempts).
    pub pixels: u64,
    /// Pixels that passed the depth test and were written.
    pub pixels_written: u64,
    /// Pixels that failed the depth test.
    pub depth_fail: u64,
    /// Clocks the array was stepping a span.
    pub busy_clocks: u64,
    /// Clocks the array had no span while the command stream had not ended.
    pub stall_clocks: u64,
    /// Clocks the array had no span after the stream ended (drain and tail).
    pub idle_clocks: u64,
    /// Clocks the host held a word the FIFO could not take (back-pressure).
    pub bus_wait_clocks: u64,
    /// Words accepted from the bus.
    pub words: u64,
    /// Spans started by the array.
    pub spans: u64,
}

/// The status register.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Status {
    /// Sticky error flags (see [`err`]).
    pub errors: u32,
    /// The first error: its flag, the index of the word that caused it, and the clock.
    pub first_error: Option<(u32, u64, u64)>,
}

impl Status {
    /// A readable description of the flags.
    pub fn describe(&self) -> String {
        let names: Vec<&str> = (0..err::BITS)
            .filter(|b| self.errors & (1 << b) != 0)
            .map(|b| err::NAMES[b as usize])
            .collect();
        match self.first_error {
            Some((flag, word, clock)) => format!(
                "error flags [{}]; first: {} at command word {} (clock {})",
                names.join(", "),
                err::NAMES[flag.trailing_zeros() as usize],
                word,
                clock
            ),
            None => "no errors".to_string(),
        }
    }
}

/// A mode compiled for the hot loop.
#[derive(Debug, Clone, Copy, Default)]
struct CMode {
    defined: bool,
    phases: u8,
    /// Per phase and channel: the bit mask of registers (f = bit 0 .. D2 = bit 2) that take
    /// their next difference: the spec's adder list of the phase (which allows only
    /// `r += next(r)` within one channel, each register at most once a phase).
    steps: [[u8; CHANNELS]; MAX_PHASES],
    specular: bool,
}

/// Where a data word of a multi-word command goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Target {
    Reg(u8),
    Z,
    Dz,
    Count,
}

/// One data word of a command: its target and the bit offset of this word within the value.
#[derive(Debug, Clone, Copy)]
struct Field {
    target: Target,
    shift: u32,
    last: bool,
    /// `64 -` the width the command carries for this value (the value's bits to the top of 64
    /// bits, the bits above them dropped), and `64 -` the register's width (an arithmetic
    /// shift back down to the register's place, sign-extended, the bits below the carried
    /// ones zero; for the unsigned count, equal to `top_sh` and a logical shift).
    top_sh: u32,
    ext_sh: u32,
}

/// A bank of registers: the array's active bank, the entries of the span queue, and the
/// pending bank the decoder fills.
#[derive(Debug, Clone, Copy, Default)]
struct Bank {
    regs: [i64; NREGS],
    z: i64,
    dz: i64,
    x: u32,
    y: u32,
    count: u32,
    mode: u8,
    ambient: u32,
}

#[derive(Debug, Clone, Copy, Default)]
struct Stage2 {
    valid: bool,
    x: u32,
    y: u32,
    z: i64,
    fd: i64,
    fs: i64,
    specular: bool,
    ambient: u32,
}

#[derive(Debug, Clone, Copy, Default)]
struct Stage3 {
    valid: bool,
    x: u32,
    y: u32,
    zq: u32,
    pix: u8,
}

/// What an opcode means, by opcode value (decoded once from the spec's opcode table).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Op {
    Nop,
    Frame,
    Mode,
    Ambient,
    Table,
    TablePair,
    Tri,
    Span,
    SpanNext,
    Unknown,
}

#[derive(Debug, Clone, Copy, Default)]
enum Dec {
    #[default]
    Idle,
    /// Collecting the data words of a command: the next field of the schedule, and its end.
    Span {
        pos: u16,
        end: u16,
    },
    Tri {
        pos: u16,
        end: u16,
    },
}

/// A run of command words: `Fifo(slot, n)`, n words of the FIFO's ring from a slot (no wrap);
/// `Host(words)`, words still with the host.
#[derive(Clone, Copy)]
enum Piece<'a> {
    Fifo(usize, usize),
    Host(&'a [u64]),
}

/// Constants of the datapath derived from the spec once, at construction.
#[derive(Debug, Clone, Copy)]
struct Cfg {
    cmodes: [CMode; MAX_MODES],
    reg_sh: [u32; NREGS],
    z_sh: u32,
    coord_mask: u64,
    /// The output stage's shifts and limits (for the registers as the stage functions hold
    /// them, sign-extended).
    out: OutputShifts,
    /// The output stage's constants for the kernel's left-aligned registers, and whether they
    /// are the built-in spec's (the kernel then runs a copy with them compiled in).
    aligned: OutputShifts,
    aligned_builtin: bool,
}

/// The pixel pipeline's state: the active bank in the array and the two pipeline registers.
#[derive(Debug, Clone, Copy, Default)]
struct Pipe {
    act: Bank,
    active: bool,
    phase: u8,
    s2: Stage2,
    s3: Stage3,
}

/// The frame-buffer memory as the writer sees it.
struct Mem<'a> {
    fb: &'a mut [u8],
    zbuf: &'a mut [u32],
    w: u32,
    h: u32,
}

/// Stage 3: pixel writer (depth test and frame-buffer write). Returns (written, address
/// error).
#[inline(always)]
fn stage3(p: &Pipe, m: &mut Mem, c: &mut Counters) -> (bool, bool) {
    if !p.s3.valid {
        return (false, false);
    }
    let s = p.s3;
    if s.x < m.w && s.y < m.h {
        return (write_pixel(m, s.x, s.y, s.zq, s.pix, c), false);
    }
    (false, true)
}

/// The power table at address `t` (N.H at `interp` fraction bits below the table's
/// `table_max` = 2^table_addr_bits steps, rounded): clamped to 0..=table_max << interp, the
/// entry at `i = t >> interp` interpolated toward entry i + 1 by the weight `w = t mod
/// 2^interp`, `e_i + round_half_up((e_(i+1) - e_i) w / 2^interp)` (the two entries are in the
/// table's two banks, read in the same clock). Returns (i, the entry).
#[inline(always)]
pub(crate) fn table_lookup(table: &[u32], t: i64, table_max: i64, interp: u32) -> (u32, u32) {
    let t = t.max(0).min(table_max << interp);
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

/// The output stage's arithmetic: table address, table entry, pixel and z-buffer key.
#[inline(always)]
fn output(
    cfg: &Cfg,
    table: &[u32],
    fd: i64,
    fs: i64,
    z: i64,
    specular: bool,
    ambient: u32,
) -> (u32, u32, u8, u32) {
    let tap = if fd < 0 {
        0
    } else {
        (fd >> cfg.out.fd_shift).min(cfg.out.tap_max)
    };
    let (mut idx, mut specv) = (0u32, 0u32);
    if specular {
        let t = ((fs >> cfg.out.fs_shift) + 1) >> 1;
        (idx, specv) = table_lookup(table, t, cfg.out.table_max, cfg.out.interp);
    }
    let sum = ambient as i64 + tap + ((specv as i64) << cfg.out.table_shift);
    let pix =
        (((sum + cfg.out.half as i64) >> cfg.out.out_shift) as u32).min(cfg.out.pix_max) as u8;
    let zq = (z >> cfg.out.z_shift).clamp(0, cfg.out.zq_max) as u32;
    (idx, specv, pix, zq)
}

/// The writer's depth test and write at a checked address.
#[inline(always)]
fn write_pixel(m: &mut Mem, x: u32, y: u32, zq: u32, pix: u8, c: &mut Counters) -> bool {
    let a = y as usize * m.w as usize + x as usize;
    if zq >= m.zbuf[a] {
        m.zbuf[a] = zq;
        m.fb[a] = pix;
        c.pixels_written += 1;
        true
    } else {
        c.depth_fail += 1;
        false
    }
}

/// Stage 2: output stage (power table, combine, round, saturate). Returns the table address,
/// the table entry and the pixel (for the probe).
#[inline(always)]
fn stage2(p: &mut Pipe, cfg: &Cfg, table: &[u32]) -> (u32, u32, u8) {
    if !p.s2.valid {
        p.s3.valid = false;
        return (0, 0, 0);
    }
    let s = p.s2;
    let (idx, specv, pix, zq) = output(cfg, table, s.fd, s.fs, s.z, s.specular, s.ambient);
    p.s3 = Stage3 {
        valid: true,
        x: s.x,
        y: s.y,
        zq,
        pix,
    };
    (idx, specv, pix)
}

/// Stage 1 with a span in the array: the adders and the span unit.
#[inline(always)]
fn stage1(p: &mut Pipe, cfg: &Cfg, c: &mut Counters) {
    c.busy_clocks += 1;
    let m = &cfg.cmodes[p.act.mode as usize];
    let ph = p.phase as usize;
    if ph == 0 {
        p.s2 = Stage2 {
            valid: true,
            x: p.act.x,
            y: p.act.y,
            z: p.act.z,
            fd: p.act.regs[0],
            fs: p.act.regs[REGS_PER_CHANNEL],
            specular: m.specular,
            ambient: p.act.ambient,
        };
        c.pixels += 1;
    } else {
        p.s2.valid = false;
    }
    // All adders read the old register values and write on the same edge: stepping each
    // channel from f upward reads every addend before it is overwritten.
    let (d, s) = p.act.regs.split_at_mut(REGS_PER_CHANNEL);
    step_channel(d, m.steps[ph][0], cfg.reg_sh[0]);
    step_channel(s, m.steps[ph][1], cfg.reg_sh[REGS_PER_CHANNEL]);
    if ph + 1 == m.phases as usize {
        p.phase = 0;
        p.act.x = (p.act.x + 1) & cfg.coord_mask as u32;
        p.act.z = wrap_add(p.act.z, p.act.dz, cfg.z_sh);
        p.act.count -= 1;
        if p.act.count == 0 {
            p.active = false;
        }
    } else {
        p.phase += 1;
    }
}

/// One channel's adders: `r[i] += r[i + 1]` for every bit i of `mask`, old values on the
/// right-hand side (ascending order makes the in-place update read them before they change).
#[inline(always)]
fn step_channel(r: &mut [i64], mask: u8, sh: u32) {
    match mask {
        0 => {}
        0b001 => r[0] = wrap_add(r[0], r[1], sh),
        0b011 => {
            r[0] = wrap_add(r[0], r[1], sh);
            r[1] = wrap_add(r[1], r[2], sh);
        }
        0b111 => {
            r[0] = wrap_add(r[0], r[1], sh);
            r[1] = wrap_add(r[1], r[2], sh);
            r[2] = wrap_add(r[2], r[3], sh);
        }
        _ => {
            for i in 0..REGS_PER_CHANNEL - 1 {
                if mask & (1 << i) != 0 {
                    r[i] = wrap_add(r[i], r[i + 1], sh);
                }
            }
        }
    }
}

/// Combinational values of the last clock, kept for the probe.
#[derive(Debug, Clone, Copy, Default)]
struct Comb {
    bus: BusIn,
    ready: bool,
    pop: bool,
    idx: u32,
    spec: u32,
    pix: u8,
    pass: bool,
}

/// The chip and its frame-buffer memory.
pub struct Chip {
    spec: Spec,
    cfg: Cfg,
    p: Pipe,
    modes: Vec<Mode>,
    bus_mask: u64,
    op_shift: u32,
    op_mask: u64,
    op_kind: Vec<Op>,
    mode_mask: u64,
    ambient_mask: u64,
    table_entry_bits: u32,
    coord_bits: u32,
    count_mask: u64,
    max_span: u32,
    table_entry_mask: u64,
    table_index_bits: u32,
    // Decoder schedules per mode code.
    /// The data-word schedules of every mode's SPAN and TRI, end to end; `span_at` and
    /// `tri_at` give each one's range.
    sched: Vec<Field>,
    span_at: [(u16, u16); MAX_MODES],
    tri_at: [(u16, u16); MAX_MODES],
    // State.
    fifo: Vec<u64>,
    fifo_head: usize,
    fifo_len: usize,
    dec: Dec,
    acc: u64,
    pend: Bank,
    /// The span queue: complete spans waiting for the array, `q_len` of them from `q_head`.
    queue: Vec<Bank>,
    q_head: usize,
    q_len: usize,
    table: Vec<u32>,
    /// The decoder's power-table pointer: the address of TABLE_PAIR's first entry.
    tptr: u32,
    frame_w: u32,
    frame_h: u32,
    mem_w: u32,
    mem_h: u32,
    fb: Vec<u8>,
    zbuf: Vec<u32>,
    /// Memory indices that may hold a pixel written since the last clear (whole rows of the
    /// spans taken since): FRAME clears only these, as the rest is still zero.
    dirty: std::ops::Range<usize>,
    eos_seen: bool,
    counters: Counters,
    status: Status,
    comb: Comb,
    signals: Vec<Signal>,
    /// Masks of the registers' widths, for the snapshot.
    reg_masks: [u64; NREGS],
    z_mask: u64,
}

impl Chip {
    /// A chip built to `spec`, with frame-buffer memory of `mem_w` x `mem_h` pixels.
    pub fn new(spec: &Spec, mem_w: u32, mem_h: u32) -> Chip {
        let modes = spec.modes();
        let mut cmodes = [CMode::default(); MAX_MODES];
        let mut sched: Vec<Field> = Vec::new();
        let mut span_at = [(0u16, 0u16); MAX_MODES];
        let mut tri_at = [(0u16, 0u16); MAX_MODES];
        let bw = spec.bus.width;
        let value_fields = |out: &mut Vec<Field>, target: Target, load: shadelsi_spec::Load| {
            let n = spec.words_for(load.carried.width);
            for k in 0..n {
                // A value is at most 64 bits (the spec checks it), so every word's shift is
                // below 64.
                debug_assert!(k * bw < 64);
                out.push(Field {
                    target,
                    shift: k * bw,
                    last: k + 1 == n,
                    top_sh: 64 - load.carried.width,
                    ext_sh: 64 - load.reg.width,
                });
            }
        };
        for m in &modes {
            let c = &mut cmodes[m.code as usize];
            c.defined = true;
            c.phases = m.phases.len() as u8;
            c.specular = m.specular_table;
            for (pi, p) in m.phases.iter().enumerate() {
                for (d, _) in p {
                    c.steps[pi][d.chan as usize] |= 1 << d.idx;
                }
            }
            let start = sched.len() as u16;
            sched.push(Field {
                target: Target::Count,
                shift: 0,
                last: true,
                top_sh: 64 - spec.frame.count_bits,
                ext_sh: 64 - spec.frame.count_bits,
            });
            value_fields(&mut sched, Target::Z, spec.load_z());
            for r in &m.span_regs {
                value_fields(&mut sched, Target::Reg(r.flat() as u8), spec.load_of(*r));
            }
            span_at[m.code as usize] = (start, sched.len() as u16);
            let start = sched.len() as u16;
            value_fields(&mut sched, Target::Dz, spec.load_dz());
            for r in &m.tri_regs {
                value_fields(&mut sched, Target::Reg(r.flat() as u8), spec.load_of(*r));
            }
            tri_at[m.code as usize] = (start, sched.len() as u16);
        }
        let mut reg_sh = [0; NREGS];
        for (i, sh) in reg_sh.iter_mut().enumerate() {
            *sh = 64 - spec.channel(RegId::from_flat(i).chan).width;
        }
        let o = &spec.output;
        let signals = signals::build(spec);
        let out = spec.output_shifts();
        let aligned = out.aligned(spec);
        Chip {
            cfg: Cfg {
                cmodes,
                reg_sh,
                z_sh: 64 - spec.depth.width,
                coord_mask: mask(spec.frame.coord_bits),
                out,
                aligned,
                aligned_builtin: aligned == kernel::BUILTIN_ALIGNED,
            },
            p: Pipe::default(),
            bus_mask: mask(bw),
            op_shift: bw - spec.bus.opcode_bits,
            op_mask: mask(spec.bus.opcode_bits),
            op_kind: {
                let o = &spec.opcodes;
                let mut k = vec![Op::Unknown; 1 << spec.bus.opcode_bits];
                for (code, op) in [
                    (o.nop, Op::Nop),
                    (o.frame, Op::Frame),
                    (o.mode, Op::Mode),
                    (o.ambient, Op::Ambient),
                    (o.table, Op::Table),
                    (o.tri, Op::Tri),
                    (o.span, Op::Span),
                    (o.span_next, Op::SpanNext),
                    (o.table_pair, Op::TablePair),
                ] {
                    k[code as usize] = op;
                }
                k
            },
            ambient_mask: o.ambient_fixed().mask(),
            table_entry_bits: o.table_fixed().width,
            mode_mask: mask(spec.bus.mode_bits),
            coord_bits: spec.frame.coord_bits,
            count_mask: mask(spec.frame.count_bits),
            max_span: spec.frame.max_span,
            table_entry_mask: o.table_fixed().mask(),
            table_index_bits: o.table_index_bits(),
            sched,
            span_at,
            tri_at,
            fifo: vec![0; spec.bus.fifo_depth as usize],
            fifo_head: 0,
            fifo_len: 0,
            dec: Dec::Idle,
            acc: 0,
            pend: Bank::default(),
            queue: vec![Bank::default(); spec.timing.span_queue as usize],
            q_head: 0,
            q_len: 0,
            table: vec![0; o.table_len()],
            tptr: 0,
            frame_w: mem_w,
            frame_h: mem_h,
            mem_w,
            mem_h,
            fb: vec![0; mem_w as usize * mem_h as usize],
            zbuf: vec![0; mem_w as usize * mem_h as usize],
            dirty: 0..0,
            eos_seen: false,
            counters: Counters::default(),
            status: Status::default(),
            comb: Comb::default(),
            reg_masks: std::array::from_fn(|i| mask(spec.channel(RegId::from_flat(i).chan).width)),
            z_mask: mask(spec.depth.width),
            signals,
            modes,
            spec: spec.clone(),
        }
    }

    /// Back to the power-on state of [`Chip::new`] (registers, FIFO, span queue, power table,
    /// counters, status, frame size, and a cleared frame buffer and z-buffer), keeping the
    /// memory allocated: a host running many streams through one chip.
    pub fn reset(&mut self) {
        self.p = Pipe::default();
        self.fifo.fill(0);
        self.fifo_head = 0;
        self.fifo_len = 0;
        self.dec = Dec::Idle;
        self.acc = 0;
        self.pend = Bank::default();
        self.queue.fill(Bank::default());
        self.q_head = 0;
        self.q_len = 0;
        self.table.fill(0);
        self.tptr = 0;
        self.frame_w = self.mem_w;
        self.frame_h = self.mem_h;
        self.fb.fill(0);
        self.zbuf.fill(0);
        self.dirty = 0..0;
        self.eos_seen = false;
        self.counters = Counters::default();
        self.status = Status::default();
        self.comb = Comb::default();
    }

    /// The spec this chip was built to.
    pub fn spec(&self) -> &Spec {
        &self.spec
    }
    /// The signals of the per-clock snapshot, in snapshot order.
    pub fn signals(&self) -> &[Signal] {
        &self.signals
    }
    pub fn counters(&self) -> &Counters {
        &self.counters
    }
    pub fn status(&self) -> &Status {
        &self.status
    }
    /// The frame buffer (row-major, `frame_size()` pixels wide).
    pub fn frame_buffer(&self) -> &[u8] {
        &self.fb
    }
    /// The z-buffer (row-major, same layout as the frame buffer).
    pub fn z_buffer(&self) -> &[u32] {
        &self.zbuf
    }
    /// The frame size set by the last FRAME command (the memory size before one).
    pub fn frame_size(&self) -> (u32, u32) {
        (self.frame_w, self.frame_h)
    }
    /// The power table as loaded.
    pub fn power_table(&self) -> &[u32] {
        &self.table
    }
    /// The resolved mode table.
    pub fn modes(&self) -> &[Mode] {
        &self.modes
    }

    /// True when the stream has ended and every stage has drained.
    pub fn done(&self) -> bool {
        self.eos_seen && self.quiescent()
    }

    /// True when the FIFO, the decoder and every pipeline stage are empty (end of stream or
    /// not): the chip is waiting for a command.
    pub fn quiescent(&self) -> bool {
        self.fifo_len == 0
            && matches!(self.dec, Dec::Idle)
            && self.q_len == 0
            && !self.p.active
            && !self.p.s2.valid
            && !self.p.s3.valid
    }

    /// Advance one clock with no probe. Returns whether a presented word was accepted.
    #[inline]
    pub fn step(&mut self, bus: BusIn) -> bool {
        self.step_inner(bus)
    }

    /// Advance one clock and hand the clock's snapshot to `probe`.
    #[inline]
    pub fn step_probed<P: Probe>(&mut self, bus: BusIn, probe: &mut P) -> bool {
        if !P::ENABLED {
            return self.step_inner(bus);
        }
        let clock = self.counters.clocks;
        let mut snap = [0u64; signals::NSIG];
        signals::capture_state(self, &mut snap);
        let accepted = self.step_inner(bus);
        signals::capture_comb(self, &mut snap);
        probe.clock(clock, &snap);
        accepted
    }

    /// The current snapshot: registered state now, and the combinational values of the last
    /// clock stepped.
    pub fn snapshot(&self) -> Vec<u64> {
        let mut v = [0u64; signals::NSIG];
        signals::capture_state(self, &mut v);
        signals::capture_comb(self, &mut v);
        v.to_vec()
    }

    #[inline(always)]
    fn flag(&mut self, f: u32) {
        if self.status.first_error.is_none() {
            self.status.first_error = Some((f, self.counters.words, self.counters.clocks));
        }
        self.status.errors |= f;
    }

    /// Span switch: the head of the span queue moves to the array on the edge where it frees
    /// up.
    #[inline(always)]
    fn take_span(&mut self) {
        self.p.act = self.queue[self.q_head];
        self.mark_dirty();
        self.q_head += 1;
        if self.q_head == self.queue.len() {
            self.q_head = 0;
        }
        self.q_len -= 1;
        self.p.active = true;
        self.p.phase = 0;
        self.counters.spans += 1;
    }

    /// The array's and pipeline's half of a clock: the writer, the output stage, the array
    /// and the span switch. Returns the combinational values of the snapshot (the writer's
    /// pass; the output stage's table address, entry and pixel). [`Chip::step_inner`] adds
    /// the front end; the fast path runs this half alone in a clock in which the decoder
    /// cannot take a word (the chip is not drained and [`Chip::front_blocked`] holds), with
    /// the FIFO's half after it and without the combinational snapshot, which a later clock
    /// overwrites.
    #[inline(always)]
    fn array_half(&mut self) -> (bool, u32, u32, u8) {
        let queued0 = self.q_len > 0;
        let mut mem = Mem {
            fb: &mut self.fb,
            zbuf: &mut self.zbuf,
            w: self.frame_w,
            h: self.frame_h,
        };
        let (pass, addr) = stage3(&self.p, &mut mem, &mut self.counters);
        if addr {
            self.flag(err::ADDR);
        }
        let (idx, specv, pix) = stage2(&mut self.p, &self.cfg, &self.table);
        if self.p.active {
            stage1(&mut self.p, &self.cfg, &mut self.counters);
        } else {
            self.p.s2.valid = false;
            if self.eos_seen && self.fifo_len == 0 && matches!(self.dec, Dec::Idle) {
                self.counters.idle_clocks += 1;
            } else {
                self.counters.stall_clocks += 1;
            }
        }
        if !self.p.active && queued0 {
            self.take_span();
        }
        (pass, idx, specv, pix)
    }

    /// The active span's row may be written from now on (x wraps at the coordinate width, so
    /// a span can reach any pixel of its row; a row outside the frame is never written).
    #[inline(always)]
    fn mark_dirty(&mut self) {
        let y = self.p.act.y as usize;
        if y < self.frame_h as usize {
            let w = self.frame_w as usize;
            let row = y * w..(y + 1) * w;
            self.dirty = if self.dirty.is_empty() {
                row
            } else {
                self.dirty.start.min(row.start)..self.dirty.end.max(row.end)
            };
        }
    }

    #[inline(always)]
    fn drained(&self) -> bool {
        !self.p.active && self.q_len == 0 && !self.p.s2.valid && !self.p.s3.valid
    }

    #[inline(always)]
    fn step_inner(&mut self, bus: BusIn) -> bool {
        let full0 = self.q_len == self.queue.len();
        let drained0 = self.drained();
        let (pass, idx, specv, pix) = self.array_half();
        let (pop, ready, accepted) = self.front(bus, full0, drained0);
        self.counters.clocks += 1;
        self.comb = Comb {
            bus,
            ready,
            pop,
            idx,
            spec: specv,
            pix,
            pass,
        };
        accepted
    }

    /// The front end: the decoder takes at most one word from the FIFO, then the FIFO takes
    /// the bus word if it has room. Returns (pop, ready, accepted).
    #[inline(always)]
    fn front(&mut self, bus: BusIn, full0: bool, drained0: bool) -> (bool, bool, bool) {
        let mut pop = false;
        if self.fifo_len > 0 {
            let w = self.fifo[self.fifo_head];
            pop = self.decode(w, full0, drained0);
            if pop {
                self.fifo_head += 1;
                if self.fifo_head == self.fifo.len() {
                    self.fifo_head = 0;
                }
                self.fifo_len -= 1;
            }
        } else if bus.eos && self.eos_seen && !matches!(self.dec, Dec::Idle) {
            self.flag(err::TRUNCATED);
            self.dec = Dec::Idle;
            self.acc = 0;
        }
        // Bus: ready when the FIFO had room at the start of the clock (a word the decoder pops
        // in the same clock does not make room until the next one).
        let ready = self.fifo_len + usize::from(pop) < self.fifo.len();
        let accepted = bus.valid && ready;
        if accepted {
            self.fifo_push(bus.data);
            self.counters.words += 1;
        } else if bus.valid {
            self.counters.bus_wait_clocks += 1;
        }
        if bus.eos {
            self.eos_seen = true;
        }
        (pop, ready, accepted)
    }

    /// Append a bus word to the FIFO (the caller has checked for room).
    #[inline(always)]
    fn fifo_push(&mut self, w: u64) {
        let mut tail = self.fifo_head + self.fifo_len;
        if tail >= self.fifo.len() {
            tail -= self.fifo.len();
        }
        self.fifo[tail] = w & self.bus_mask;
        self.fifo_len += 1;
    }

    /// True when, inside a stretch (array busy, so not drained, and the span queue does not
    /// shrink), the decoder cannot take the word at the head of the FIFO this clock, nor in
    /// any later clock of the stretch: the word is the last of a SPAN and the span queue is
    /// full, or it is a TABLE, TABLE_PAIR or FRAME header, which waits for the drain.
    #[inline(always)]
    fn front_blocked(&self) -> bool {
        if self.fifo_len == 0 {
            return false;
        }
        match self.dec {
            Dec::Span { pos, end } => pos + 1 == end && self.q_len == self.queue.len(),
            Dec::Tri { .. } => false,
            Dec::Idle => {
                let op = ((self.fifo[self.fifo_head] >> self.op_shift) & self.op_mask) as usize;
                matches!(self.op_kind[op], Op::Table | Op::TablePair | Op::Frame)
            }
        }
    }

    /// Clocks that the array and the front end can be simulated apart from each other: the
    /// active span's clocks before its last one, while nothing in the pipeline can leave the
    /// frame. 0 when that does not hold.
    ///
    /// In such a stretch the two halves of the chip do not interact: the span switch happens
    /// only on the span's last clock, a TABLE, TABLE_PAIR or FRAME command waits (the pipeline
    /// is not drained), and the decoder writes only the pending bank and the tail of the span
    /// queue, which the array does not read.
    #[inline(always)]
    fn stretch(&self) -> u64 {
        if !self.p.active {
            return 0;
        }
        let inside = |x: u32, y: u32, n: u32| {
            y < self.frame_h && u64::from(x) + u64::from(n) <= u64::from(self.frame_w)
        };
        if !inside(self.p.act.x, self.p.act.y, self.p.act.count)
            || (self.p.s2.valid && !inside(self.p.s2.x, self.p.s2.y, 1))
            || (self.p.s3.valid && !inside(self.p.s3.x, self.p.s3.y, 1))
        {
            return 0;
        }
        let cpp = u64::from(self.cfg.cmodes[self.p.act.mode as usize].phases);
        (u64::from(self.p.act.count) * cpp - u64::from(self.p.phase)).saturating_sub(1)
    }

    /// `k` clocks of the array and the output pipeline alone (see [`Chip::stretch`]).
    #[inline(always)]
    fn array_stretch(&mut self, k: u64) {
        let mut mem = Mem {
            fb: &mut self.fb,
            zbuf: &mut self.zbuf,
            w: self.frame_w,
            h: self.frame_h,
        };
        let (p, cfg, table, c) = (&mut self.p, &self.cfg, &self.table[..], &mut self.counters);
        if k <= SHORT_STRETCH {
            // Too short to repay the kernel's set-up.
            for _ in 0..k {
                stage3(p, &mut mem, c);
                stage2(p, cfg, table);
                stage1(p, cfg, c);
            }
            return;
        }
        span_kernel(p, cfg, table, &mut mem, c, k);
    }

    /// Decode one word; returns whether it was consumed this clock.
    #[inline(always)]
    fn decode(&mut self, w: u64, full0: bool, drained0: bool) -> bool {
        match self.dec {
            Dec::Idle => {
                let op = self.op_kind[((w >> self.op_shift) & self.op_mask) as usize];
                if matches!(op, Op::Span | Op::SpanNext | Op::Tri)
                    && !self.cfg.cmodes[self.pend.mode as usize].defined
                {
                    // No MODE yet, and the reset mode is not in this spec's table.
                    self.flag(err::MODE);
                    return true;
                }
                match op {
                    Op::Span => {
                        let y = (w >> self.coord_bits) & self.cfg.coord_mask;
                        let x = w & self.cfg.coord_mask;
                        self.pend.y = y as u32;
                        self.pend.x = x as u32;
                        let (pos, end) = self.span_at[self.pend.mode as usize];
                        self.dec = Dec::Span { pos, end };
                    }
                    Op::SpanNext => {
                        // x and count in the header, the scanline below the last SPAN's.
                        self.pend.x = (w & self.cfg.coord_mask) as u32;
                        self.pend.count = ((w >> self.coord_bits) & self.count_mask) as u32;
                        self.pend.y = ((u64::from(self.pend.y) + 1) & self.cfg.coord_mask) as u32;
                        // The schedule without its first field (the count word).
                        let (pos, end) = self.span_at[self.pend.mode as usize];
                        self.dec = Dec::Span { pos: pos + 1, end };
                    }
                    Op::Tri => {
                        let (pos, end) = self.tri_at[self.pend.mode as usize];
                        self.dec = Dec::Tri { pos, end };
                    }
                    Op::Mode => {
                        let code = (w & self.mode_mask) as usize;
                        if self.cfg.cmodes[code].defined {
                            self.pend.mode = code as u8;
                        } else {
                            self.flag(err::MODE);
                        }
                    }
                    Op::Ambient => {
                        self.pend.ambient = (w & self.ambient_mask) as u32;
                    }
                    Op::Table => {
                        if !drained0 {
                            return false;
                        }
                        let data = w & self.table_entry_mask;
                        let addr = (w >> self.table_entry_bits) & mask(self.table_index_bits);
                        if (addr as usize) < self.table.len() {
                            self.table[addr as usize] = data as u32;
                        } else {
                            self.flag(err::ADDR);
                        }
                        self.tptr = ((addr + 1) & mask(self.table_index_bits)) as u32;
                    }
                    Op::TablePair => {
                        if !drained0 {
                            return false;
                        }
                        // Entries at the pointer and the next address: one in each bank of
                        // the even/odd-banked table, so both are written in one clock.
                        let a = self.tptr as usize;
                        if a + 1 < self.table.len() {
                            self.table[a] = (w & self.table_entry_mask) as u32;
                            self.table[a + 1] =
                                ((w >> self.table_entry_bits) & self.table_entry_mask) as u32;
                        } else {
                            self.flag(err::ADDR);
                        }
                        self.tptr =
                            ((u64::from(self.tptr) + 2) & mask(self.table_index_bits)) as u32;
                    }
                    Op::Frame => {
                        if !drained0 {
                            return false;
                        }
                        let h = ((w >> self.coord_bits) & self.cfg.coord_mask) as u32;
                        let wd = (w & self.cfg.coord_mask) as u32;
                        if wd > self.mem_w || h > self.mem_h {
                            self.flag(err::ADDR);
                        } else {
                            self.frame_w = wd;
                            self.frame_h = h;
                            // The frame-buffer controller's block clear (not a chip clock cost),
                            // of the memory written since the last one.
                            let d = std::mem::replace(&mut self.dirty, 0..0);
                            self.fb[d.clone()].fill(0);
                            self.zbuf[d].fill(0);
                        }
                    }
                    Op::Nop => {}
                    Op::Unknown => self.flag(err::OPCODE),
                }
                true
            }
            Dec::Span { pos, end } => {
                if pos + 1 == end && full0 {
                    // The last word waits until the span queue has room.
                    return false;
                }
                let f = self.sched[pos as usize];
                self.field(f, w);
                if pos + 1 == end {
                    self.dec = Dec::Idle;
                    let c = self.pend.count;
                    if c == 0 || c > self.max_span {
                        self.flag(err::SPAN);
                    } else {
                        let mut tail = self.q_head + self.q_len;
                        if tail >= self.queue.len() {
                            tail -= self.queue.len();
                        }
                        self.queue[tail] = self.pend;
                        self.q_len += 1;
                    }
                } else {
                    self.dec = Dec::Span { pos: pos + 1, end };
                }
                true
            }
            Dec::Tri { pos, end } => {
                let f = self.sched[pos as usize];
                self.field(f, w);
                self.dec = if pos + 1 == end {
                    Dec::Idle
                } else {
                    Dec::Tri { pos: pos + 1, end }
                };
                true
            }
        }
    }

    /// The data words of a command from schedule position `pos` on, from the FIFO's ring or
    /// from the host (masked to the bus width, as the FIFO masks what it takes), as
    /// [`Chip::field`] takes them one a clock.
    #[inline(never)]
    fn data_words(&mut self, pos: usize, words: Piece, bus_mask: u64) {
        let words = match words {
            Piece::Fifo(s, n) => &self.fifo[s..s + n],
            Piece::Host(w) => w,
        };
        let (sched, pend) = (&self.sched[pos..pos + words.len()], &mut self.pend);
        let mut acc = self.acc;
        for (f, &w) in sched.iter().zip(words) {
            // A field's shift is below 64 (a value is at most 64 bits: see `Chip::new`).
            acc |= (w & bus_mask) << f.shift;
            if f.last {
                load(pend, f, acc);
                acc = 0;
            }
        }
        self.acc = acc;
    }

    #[inline(always)]
    fn field(&mut self, f: Field, w: u64) {
        if f.shift < 64 {
            self.acc |= w << f.shift;
        }
        if f.last {
            load(&mut self.pend, &f, self.acc);
            self.acc = 0;
        }
    }
}

/// A value's last word is in: the value assembled in `acc` goes to its register in the
/// pending bank. The carried bits are the top bits of the register; the bits below load as
/// zero.
#[inline(always)]
fn load(pend: &mut Bank, f: &Field, acc: u64) {
    // Both shifts are below 64: a carried width is 1 to 64 bits and no wider than its
    // register (the spec checks both).
    let top = acc << f.top_sh;
    let value = (top as i64) >> f.ext_sh;
    match f.target {
        Target::Reg(r) => pend.regs[r as usize] = value,
        Target::Z => pend.z = value,
        Target::Dz => pend.dz = value,
        Target::Count => pend.count = (top >> f.ext_sh) as u32,
    }
}

/// Slot `i` of a ring of `d` slots (`i % d`, without the division while `i < 2d`).
#[inline(always)]
fn ring(i: usize, d: usize) -> usize {
    if i < d {
        i
    } else if i < 2 * d {
        i - d
    } else {
        i % d
    }
}

/// Stretches up to this many clocks are stepped in place by the stage functions.
const SHORT_STRETCH: u64 = 3;

/// One adder of the array: two's-complement sum of two registers at width `64 - sh`, wrapping
/// (the carry out of the top bit is dropped). `sh` is `64 - width`.
#[inline(always)]
pub fn wrap_add(a: i64, b: i64, sh: u32) -> i64 {
    (a.wrapping_add(b) << sh) >> sh
}

/// Totals of a run.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct RunResult {
    pub counters: Counters,
    pub status: Status,
    /// True when the run stopped at `max_clocks` before the chip drained.
    pub truncated: bool,
}

/// The host side of the command bus: presents `words` one per clock, as fast as the FIFO
/// takes them, then asserts end-of-stream. Resumable, so a caller can run in slices.
#[derive(Debug, Clone)]
pub struct Driver<'a> {
    words: &'a [u64],
    next: usize,
    /// The untraced fast path may use the build for CPUs with BMI2 (see [`Driver::run`]).
    bmi2: bool,
}

impl<'a> Driver<'a> {
    pub fn new(words: &'a [u64]) -> Driver<'a> {
        Driver {
            words,
            next: 0,
            bmi2: true,
        }
    }
    /// Run the untraced fast path's portable build even on a CPU with BMI2, so tests can
    /// check that both builds give the same results.
    pub fn portable(mut self) -> Driver<'a> {
        self.bmi2 = false;
        self
    }
    /// Words accepted so far.
    pub fn sent(&self) -> usize {
        self.next
    }
    /// Clock the chip until it drains or `clocks` clocks have passed; true when drained.
    ///
    /// With a probe every clock is a [`Chip::step_probed`]. Without one ([`NoProbe`]) the
    /// same clocks are simulated in stretches: while a span is in the array, the array and
    /// the front end do not interact until the span's last clock, so each is run for the
    /// stretch on its own (the array's pixels in whole-pixel runs, the decoder over the
    /// stretch's words in one pass); while the drained array waits for a span, the decoder's
    /// clocks run as one such pass. The results (frame buffer, counters, status, every
    /// register) are the same as clock-by-clock stepping; `tests/fast_path.rs` checks it.
    ///
    /// On x86-64 CPUs with BMI2 the fast path runs a copy of itself compiled for BMI2
    /// (shifts by a register amount in one instruction, which the output stage does for every
    /// pixel; about 14 % faster here). The choice is made once per call, not in the loop.
    #[inline]
    pub fn run<P: Probe>(&mut self, chip: &mut Chip, probe: &mut P, clocks: u64) -> bool {
        if !P::ENABLED {
            return self.run_fast(chip, clocks);
        }
        let mut left = clocks;
        // While words remain the chip cannot be done: no need to ask every clock.
        while left > 0 && self.next < self.words.len() {
            let bus = BusIn {
                valid: true,
                data: self.words[self.next],
                eos: false,
            };
            if chip.step_probed(bus, probe) {
                self.next += 1;
            }
            left -= 1;
        }
        let eos = BusIn {
            valid: false,
            data: 0,
            eos: true,
        };
        while left > 0 && !chip.done() {
            chip.step_probed(eos, probe);
            left -= 1;
        }
        chip.done()
    }
}

impl Driver<'_> {
    #[inline(always)]
    fn bus(&self) -> BusIn {
        match self.words.get(self.next) {
            Some(&data) => BusIn {
                valid: true,
                data,
                eos: false,
            },
            None => BusIn {
                valid: false,
                data: 0,
                eos: true,
            },
        }
    }

    /// `n` clocks of a front end whose decoder is blocked for all of them (see
    /// [`Chip::front_blocked`]): the FIFO takes a word a clock while it has room; then the
    /// next word waits on the bus, or, once every word is taken, end-of-stream is asserted.
    #[inline(always)]
    fn fill_blocked(&mut self, chip: &mut Chip, n: u64) {
        let avail = (self.words.len() - self.next) as u64;
        let room = (chip.fifo.len() - chip.fifo_len) as u64;
        let pushes = room.min(avail).min(n);
        for _ in 0..pushes {
            chip.fifo_push(self.words[self.next]);
            self.next += 1;
        }
        chip.counters.words += pushes;
        if avail > pushes {
            // A word not taken stays on the bus: it waits every remaining clock.
            chip.counters.bus_wait_clocks += n - pushes;
        } else if avail < n {
            // All words taken before the stretch ends: end-of-stream from then on.
            chip.eos_seen = true;
        }
        chip.counters.clocks += n;
    }

    /// True when the FIFO holds a word in every clock from now on while the host presents
    /// one every clock (a FIFO that starts full takes no word in that clock, so it must hold
    /// two: a FIFO of one word is empty in the next clock).
    #[inline(always)]
    fn fifo_keeps_a_word(chip: &Chip) -> bool {
        chip.fifo_len > usize::from(chip.fifo_len == chip.fifo.len())
    }

    /// `k` clocks of the front end inside a stretch (see [`Chip::stretch`]): clock by clock
    /// until [`Driver::decode_run`] applies, then that run, then the blocked rest.
    #[inline(always)]
    fn front_stretch(&mut self, chip: &mut Chip, k: u64) {
        let mut i = 0;
        loop {
            if i == k {
                return;
            }
            if chip.front_blocked() {
                self.fill_blocked(chip, k - i);
                return;
            }
            if Self::fifo_keeps_a_word(chip) && (self.words.len() - self.next) as u64 >= k - i {
                break;
            }
            let bus = self.bus();
            let full0 = chip.q_len == chip.queue.len();
            let (_, _, accepted) = chip.front(bus, full0, false);
            chip.counters.clocks += 1;
            self.next += usize::from(accepted);
            i += 1;
        }
        let n = (k - i) as usize;
        let b = self.decode_run(chip, n, false);
        if b < n {
            // Blocked from here to the end of the stretch.
            self.fill_blocked(chip, (n - b) as u64);
        }
    }

    /// Up to `max` clocks of a drained chip (array idle, span queue and pipeline empty) whose
    /// front end decodes: every clock a stall of the array, until the clock in which the
    /// decoder queues a span. Returns the clocks simulated; 0 when [`Driver::decode_run`]
    /// does not apply (the caller steps the clock).
    #[inline(always)]
    fn front_idle(&mut self, chip: &mut Chip, max: u64) -> u64 {
        if !Self::fifo_keeps_a_word(chip) {
            return 0;
        }
        let n = max.min((self.words.len() - self.next) as u64) as usize;
        let b = self.decode_run(chip, n, true);
        chip.counters.stall_clocks += b as u64;
        b as u64
    }

    /// Up to `n` clocks of the front end in which the FIFO keeps a word in every clock and the
    /// host presents one every clock (the caller checks both). Until the decoder blocks, the
    /// decoder takes one word a clock and the words it takes are the FIFO's, in order,
    /// followed by the host's: the FIFO keeps its level (one less if it starts full). So the
    /// decoder runs over that sequence directly and the FIFO is brought up to date once, at
    /// the end. `drained`: the chip is drained (TABLE, TABLE_PAIR and FRAME go ahead), and the run ends
    /// after the clock that queues a span; otherwise the array is busy and the span queue
    /// does not shrink. Returns the clocks simulated: `n`, or fewer when the decoder blocks
    /// (not counted) or a span is queued (counted).
    #[inline(always)]
    fn decode_run(&mut self, chip: &mut Chip, n: usize, drained: bool) -> usize {
        let (l0, d, head) = (chip.fifo_len, chip.fifo.len(), chip.fifo_head);
        let bus_mask = chip.bus_mask;
        let starts_full = usize::from(l0 == d);
        let (clocks0, words0) = (chip.counters.clocks, chip.counters.words);
        // The word the decoder sees in the run's clock j.
        let word = |fifo: &[u64], j: usize| -> u64 {
            if j < l0 {
                let s = head + j;
                fifo[if s >= d { s - d } else { s }]
            } else {
                self.words[self.next + j - l0] & bus_mask
            }
        };
        let mut b = 0usize;
        while b < n {
            // The data words of a command (all but a SPAN's last) never wait, never flag an
            // error and never queue a span: straight into the pending bank.
            let (pos, end) = match chip.dec {
                Dec::Span { pos, end } => (pos as usize, end as usize - 1),
                Dec::Tri { pos, end } => (pos as usize, end as usize),
                Dec::Idle => (0, 0),
            };
            if pos < end {
                let m = (end - pos).min(n - b);
                // Words b..b+m: from the FIFO (at most two pieces of its ring), then the host's.
                let in_fifo = l0.saturating_sub(b).min(m);
                let s = head + b.min(l0);
                let s = if s >= d { s - d } else { s };
                let first = in_fifo.min(d - s);
                chip.data_words(pos, Piece::Fifo(s, first), bus_mask);
                if first < in_fifo {
                    chip.data_words(pos + first, Piece::Fifo(0, in_fifo - first), bus_mask);
                }
                if in_fifo < m {
                    let from = self.next + (b + in_fifo).saturating_sub(l0);
                    let host = &self.words[from..from + (m - in_fifo)];
                    chip.data_words(pos + in_fifo, Piece::Host(host), bus_mask);
                }
                b += m;
                let pos = (pos + m) as u16;
                chip.dec = match chip.dec {
                    Dec::Span { end, .. } => Dec::Span { pos, end },
                    Dec::Tri { end, .. } if pos < end => Dec::Tri { pos, end },
                    _ => Dec::Idle,
                };
                if b == n {
                    break;
                }
            }
            // The counters as of this clock's start, where an error flag records its place.
            chip.counters.clocks = clocks0 + b as u64;
            chip.counters.words = words0 + b.saturating_sub(starts_full) as u64;
            let w = word(&chip.fifo, b);
            let full0 = chip.q_len == chip.queue.len();
            if !chip.decode(w, full0, drained) {
                break;
            }
            b += 1;
            if drained && chip.q_len > 0 {
                break;
            }
        }
        chip.counters.clocks = clocks0;
        chip.counters.words = words0;
        if b > 0 {
            // The b clocks: the FIFO took a word in each but the first when it started full.
            let pushed = b - starts_full;
            // The words still in the FIFO at the end, from the slot after the last kept one
            // (the ring in at most two pieces).
            let first = b.max(l0);
            let src = &self.words[self.next + first - l0..self.next + pushed];
            let s = ring(head + first, d);
            let (a, rest) = src.split_at(src.len().min(d - s));
            for (slot, &w) in chip.fifo[s..s + a.len()].iter_mut().zip(a) {
                *slot = w & bus_mask;
            }
            for (slot, &w) in chip.fifo[..rest.len()].iter_mut().zip(rest) {
                *slot = w & bus_mask;
            }
            chip.fifo_head = ring(head + b, d);
            chip.fifo_len = l0 - starts_full;
            self.next += pushed;
            chip.counters.words += pushed as u64;
            chip.counters.bus_wait_clocks += starts_full as u64;
            chip.counters.clocks += b as u64;
        }
        b
    }

    fn run_fast(&mut self, chip: &mut Chip, clocks: u64) -> bool {
        #[cfg(target_arch = "x86_64")]
        if self.bmi2 && has_bmi2() {
            // SAFETY: `run_fast_bmi2` needs BMI2, and the CPU has it (checked just above).
            return unsafe { self.run_fast_bmi2(chip, clocks) };
        }
        self.run_fast_body(chip, clocks)
    }

    /// [`Driver::run_fast_body`] compiled for CPUs with BMI2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "bmi2")]
    fn run_fast_bmi2(&mut self, chip: &mut Chip, clocks: u64) -> bool {
        self.run_fast_body(chip, clocks)
    }

    #[inline(always)]
    fn run_fast_body(&mut self, chip: &mut Chip, clocks: u64) -> bool {
        let mut left = clocks;
        while left > 0 {
            if self.next >= self.words.len() && chip.done() {
                return true;
            }
            // Keep the last clock a plain step, so the combinational snapshot is current.
            let k = chip.stretch().min(left - 1);
            if k >= 2 {
                chip.array_stretch(k);
                self.front_stretch(chip, k);
                left -= k;
                continue;
            }
            if left > 1 && !chip.drained() && chip.front_blocked() {
                // A clock (typically a span's last, with its switch) in which the decoder
                // waits: the array's half, then the FIFO's. Not the run's last clock, which
                // stays a plain step for the combinational snapshot.
                chip.array_half();
                self.fill_blocked(chip, 1);
                left -= 1;
                continue;
            }
            if chip.drained() && left > 2 {
                let n = self.front_idle(chip, left - 1);
                if n > 0 {
                    left -= n;
                    continue;
                }
            }
            {
                let bus = self.bus();
                if chip.step_inner(bus) {
                    self.next += 1;
                }
                left -= 1;
            }
        }
        chip.done()
    }
}

/// Which build of the untraced fast path [`Driver::run`] uses on this CPU: `"bmi2"` or
/// `"portable"`.
pub fn fast_path_build() -> &'static str {
    if has_bmi2() {
        "bmi2"
    } else {
        "portable"
    }
}

/// Whether this CPU runs the fast path's BMI2 copy.
#[inline]
fn has_bmi2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("bmi2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Drive `words` through the chip until it drains, or until `max_clocks`.
pub fn run<P: Probe>(
    chip: &mut Chip,
    words: &[u64],
    probe: &mut P,
    max_clocks: Option<u64>,
) -> RunResult {
    let mut d = Driver::new(words);
    let done = d.run(chip, probe, max_clocks.unwrap_or(u64::MAX));
    RunResult {
        counters: chip.counters,
        status: chip.status,
        truncated: !done,
    }
}

/// Pixels per clock of a run (shaded pixels over all clocks).
pub fn pixels_per_clock(c: &Counters) -> f64 {
    if c.clocks == 0 {
        0.0
    } else {
        c.pixels as f64 / c.clocks as f64
    }
}

/// Width of the decoder's "words left" counter: enough for the longest command.
pub fn words_left_bits(spec: &Spec) -> u32 {
    let max_regs = spec
        .modes()
        .iter()
        .map(|m| m.span_regs.len().max(m.tri_regs.len()))
        .max()
        .unwrap_or(0) as u32;
    let widest = spec.channels.d.width.max(spec.channels.s.width);
    bits_for(u64::from(
        1 + spec.words_for(spec.depth.width) + max_regs * spec.words_for(widest),
    ))
    .max(1)
}
