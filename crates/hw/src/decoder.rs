//! The command decoder: takes one word a clock from the FIFO, runs the commands that set the
//! chip's registers (MODE, AMBIENT, TABLE, TABLE_PAIR, FRAME), and collects a SPAN's or TRI's
//! data words in the assembly register and the pending bank, which a SPAN's last word moves
//! to the span queue.

use crate::chip::Chip;
use crate::err;
use crate::state::Bank;
use shadelsi_spec::{bits_for, mask, Carried, Command, Load, Packing, Spec, MAX_MODES};

/// What an opcode means, by opcode value (decoded once from the spec's opcode table).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Op {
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

/// The decoder's state.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) enum Dec {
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

/// Where a data word of a multi-word command goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Target {
    Reg(u8),
    Z,
    Dz,
    Count,
    /// Dense packing: word `k` of command `cmd` (0 the header) into the command buffer; the
    /// command's last word unpacks the buffer into the pending bank.
    Word {
        k: u8,
        cmd: u8,
    },
}

/// A dense command's value: where its bits are in the command buffer, and how it loads.
#[derive(Debug, Clone)]
pub(crate) struct DenseValue {
    /// (word, lowest bit in the word, bits, place in the value), low piece first.
    pub(crate) pieces: Vec<(u8, u32, u32, u32)>,
    /// The load's target and shifts (`shift` and `last` unused).
    pub(crate) load: Field,
}

/// One data word of a command: its target and the bit offset of this word within the value.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Field {
    pub(crate) target: Target,
    pub(crate) shift: u32,
    pub(crate) last: bool,
    /// `64 -` the width the command carries for this value (the value's bits to the top of 64
    /// bits, the bits above them dropped), and `64 -` the register's width (an arithmetic
    /// shift back down to the register's place, sign-extended, the bits below the carried
    /// ones zero; for the unsigned count, equal to `top_sh` and a logical shift).
    pub(crate) top_sh: u32,
    pub(crate) ext_sh: u32,
}

/// The data-word schedules of every mode's SPAN and TRI, end to end, and each one's range by
/// mode code.
pub(crate) struct Schedules {
    pub(crate) fields: Vec<Field>,
    pub(crate) span_at: [(u16, u16); MAX_MODES],
    pub(crate) span_next_at: [(u16, u16); MAX_MODES],
    pub(crate) tri_at: [(u16, u16); MAX_MODES],
    /// Dense packing: each command's values, by the `cmd` of its [`Target::Word`] fields.
    pub(crate) dense: Vec<Vec<DenseValue>>,
}

impl Schedules {
    pub(crate) fn new(spec: &Spec) -> Schedules {
        if spec.bus.packing == Packing::Dense {
            return Schedules::dense(spec);
        }
        let mut sched: Vec<Field> = Vec::new();
        let mut span_at = [(0u16, 0u16); MAX_MODES];
        let mut tri_at = [(0u16, 0u16); MAX_MODES];
        let bw = spec.bus.width;
        let value_fields = |out: &mut Vec<Field>, target: Target, load: Load| {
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
        for m in &spec.modes() {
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
        // SPAN_NEXT: the SPAN schedule without its first field (the count word).
        let span_next_at = span_at.map(|(p, e)| (p + 1, e));
        Schedules {
            fields: sched,
            span_at,
            span_next_at,
            tri_at,
            dense: Vec::new(),
        }
    }

    /// Dense packing: every data word goes to the command buffer; the last one unpacks it
    /// (the spec's [`shadelsi_spec::DenseLayout`]).
    fn dense(spec: &Spec) -> Schedules {
        let mut s = Schedules {
            fields: Vec::new(),
            span_at: [(0, 0); MAX_MODES],
            span_next_at: [(0, 0); MAX_MODES],
            tri_at: [(0, 0); MAX_MODES],
            dense: Vec::new(),
        };
        for m in &spec.modes() {
            for cmd in [Command::Span, Command::SpanNext, Command::Tri] {
                let layout = spec.dense_layout(m, cmd);
                let id = s.dense.len() as u8;
                let start = s.fields.len() as u16;
                for k in 1..=layout.words {
                    s.fields.push(Field {
                        target: Target::Word {
                            k: k as u8,
                            cmd: id,
                        },
                        shift: 0,
                        last: k == layout.words,
                        top_sh: 0,
                        ext_sh: 0,
                    });
                }
                let at = (start, s.fields.len() as u16);
                match cmd {
                    Command::Span => s.span_at[m.code as usize] = at,
                    Command::SpanNext => s.span_next_at[m.code as usize] = at,
                    Command::Tri => s.tri_at[m.code as usize] = at,
                }
                s.dense
                    .push(layout.fields.iter().map(|f| dense_value(spec, f)).collect());
            }
        }
        s
    }
}

/// A dense value's pieces (one per command word it touches) and its load.
fn dense_value(spec: &Spec, f: &shadelsi_spec::DenseField) -> DenseValue {
    let (target, reg_w) = match f.what {
        Carried::Count => (Target::Count, spec.frame.count_bits),
        Carried::Z => (Target::Z, spec.depth.width),
        Carried::Dz => (Target::Dz, spec.depth.width),
        Carried::Reg(r) => (Target::Reg(r.flat() as u8), spec.channel(r.chan).width),
    };
    let pieces = spec
        .dense_pieces(f)
        .iter()
        .map(|p| (p.word as u8, p.bit, p.len, p.done))
        .collect();
    DenseValue {
        pieces,
        load: Field {
            target,
            shift: 0,
            last: true,
            top_sh: 64 - f.width,
            ext_sh: 64 - reg_w,
        },
    }
}

/// Words of the longest dense command, the header included (0 with word packing).
pub(crate) fn dense_buffer_words(spec: &Spec) -> usize {
    if spec.bus.packing != Packing::Dense {
        return 0;
    }
    let cmds = [Command::Span, Command::SpanNext, Command::Tri];
    spec.modes()
        .iter()
        .flat_map(|m| cmds.map(|c| spec.dense_layout(m, c).words))
        .max()
        .map_or(0, |w| w as usize + 1)
}

/// The opcode table by opcode value.
pub(crate) fn op_kinds(spec: &Spec) -> Vec<Op> {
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
    let word_packed = 1 + spec.words_for(spec.depth.width) + max_regs * spec.words_for(widest);
    bits_for(u64::from(word_packed).max(dense_buffer_words(spec) as u64)).max(1)
}

impl Chip {
    /// The opcode of a header word.
    #[inline(always)]
    pub(crate) fn op_of(&self, w: u64) -> Op {
        self.op_kind[((w >> self.op_shift) & self.op_mask) as usize]
    }

    /// Decode one word; returns whether it was consumed this clock. `full0`: the span queue
    /// was full at the clock's start; `drained0`: the array and the pipeline were empty.
    #[inline(always)]
    pub(crate) fn decode(&mut self, w: u64, full0: bool, drained0: bool) -> bool {
        match self.st.dec {
            Dec::Idle => self.header(w, drained0),
            Dec::Span { pos, end } => {
                if pos + 1 == end && full0 {
                    // The last word waits until the span queue has room.
                    return false;
                }
                let f = self.sched[pos as usize];
                self.field(f, w);
                if pos + 1 == end {
                    self.st.dec = Dec::Idle;
                    let c = self.st.pend.count;
                    if c == 0 || c > self.max_span {
                        self.flag(err::SPAN);
                    } else {
                        self.queue_push();
                    }
                } else {
                    self.st.dec = Dec::Span { pos: pos + 1, end };
                }
                true
            }
            Dec::Tri { pos, end } => {
                let f = self.sched[pos as usize];
                self.field(f, w);
                self.st.dec = if pos + 1 == end {
                    Dec::Idle
                } else {
                    Dec::Tri { pos: pos + 1, end }
                };
                true
            }
        }
    }

    /// A header word, with the decoder idle; returns whether it was consumed this clock.
    #[inline(always)]
    fn header(&mut self, w: u64, drained0: bool) -> bool {
        let op = self.op_of(w);
        if matches!(op, Op::Span | Op::SpanNext | Op::Tri)
            && !self.cfg.cmodes[self.st.pend.mode as usize].defined
        {
            // No MODE yet, and the reset mode is not in this spec's table.
            self.flag(err::MODE);
            return true;
        }
        let coord = self.cfg.coord_mask;
        let pend = &mut self.st.pend;
        match op {
            Op::Span => {
                pend.y = ((w >> self.coord_bits) & coord) as u32;
                pend.x = (w & coord) as u32;
                let (pos, end) = self.span_at[pend.mode as usize];
                self.st.dec = Dec::Span { pos, end };
                self.keep_header(w);
            }
            Op::SpanNext => {
                // x and count in the header, the scanline below the last SPAN's.
                pend.x = (w & coord) as u32;
                pend.count = ((w >> self.coord_bits) & self.count_mask) as u32;
                pend.y = ((u64::from(pend.y) + 1) & coord) as u32;
                let (pos, end) = self.span_next_at[pend.mode as usize];
                self.st.dec = Dec::Span { pos, end };
                self.keep_header(w);
            }
            Op::Tri => {
                let (pos, end) = self.tri_at[pend.mode as usize];
                self.st.dec = Dec::Tri { pos, end };
                self.keep_header(w);
            }
            Op::Mode => {
                let code = (w & self.mode_mask) as usize;
                if self.cfg.cmodes[code].defined {
                    pend.mode = code as u8;
                } else {
                    self.flag(err::MODE);
                }
            }
            Op::Ambient => pend.ambient = (w & self.ambient_mask) as u32,
            // The commands that change what the pipeline reads wait for it to drain.
            Op::Table | Op::TablePair | Op::Frame if !drained0 => return false,
            Op::Table => self.table_write(w),
            Op::TablePair => self.table_pair(w),
            Op::Frame => {
                let h = ((w >> self.coord_bits) & coord) as u32;
                let wd = (w & coord) as u32;
                if !self.set_frame(wd, h) {
                    self.flag(err::ADDR);
                }
            }
            Op::Nop => {}
            Op::Unknown => self.flag(err::OPCODE),
        }
        true
    }

    /// TABLE: one entry at the word's address; the pointer moves to the next address.
    #[inline(always)]
    fn table_write(&mut self, w: u64) {
        let data = w & self.table_entry_mask;
        let addr = (w >> self.table_entry_bits) & mask(self.table_index_bits);
        if (addr as usize) < self.st.table.len() {
            self.st.table[addr as usize] = data as u32;
        } else {
            self.flag(err::ADDR);
        }
        self.st.tptr = ((addr + 1) & mask(self.table_index_bits)) as u32;
    }

    /// TABLE_PAIR: entries at the pointer and the next address, one in each bank of the
    /// even/odd-banked table, so both are written in one clock.
    #[inline(always)]
    fn table_pair(&mut self, w: u64) {
        let a = self.st.tptr as usize;
        if a + 1 < self.st.table.len() {
            self.st.table[a] = (w & self.table_entry_mask) as u32;
            self.st.table[a + 1] = ((w >> self.table_entry_bits) & self.table_entry_mask) as u32;
        } else {
            self.flag(err::ADDR);
        }
        self.st.tptr = ((u64::from(self.st.tptr) + 2) & mask(self.table_index_bits)) as u32;
    }

    /// Dense packing: a shading command's header word is word 0 of the command buffer (its
    /// free bits carry the first values).
    #[inline(always)]
    fn keep_header(&mut self, w: u64) {
        if let Some(b) = self.st.cmd_buf.first_mut() {
            *b = w;
        }
    }

    /// Dense packing: the command's words are in; every value goes to the pending bank.
    fn unpack(&mut self, cmd: usize) {
        for v in &self.dense[cmd] {
            let mut acc = 0u64;
            for &(word, lo, n, at) in &v.pieces {
                acc |= ((self.st.cmd_buf[word as usize] >> lo) & mask(n)) << at;
            }
            load(&mut self.st.pend, &v.load, acc);
        }
    }

    /// A data word into the assembly register; a value's last word loads it.
    #[inline(always)]
    pub(crate) fn field(&mut self, f: Field, w: u64) {
        if let Target::Word { k, cmd } = f.target {
            self.st.cmd_buf[k as usize] = w;
            if f.last {
                self.unpack(cmd as usize);
            }
            return;
        }
        if f.shift < 64 {
            self.st.acc |= w << f.shift;
        }
        if f.last {
            load(&mut self.st.pend, &f, self.st.acc);
            self.st.acc = 0;
        }
    }
}

/// A value's last word is in: the value assembled in `acc` goes to its register in the
/// pending bank. The carried bits are the top bits of the register; the bits below load as
/// zero.
#[inline(always)]
pub(crate) fn load(pend: &mut Bank, f: &Field, acc: u64) {
    // Both shifts are below 64: a carried width is 1 to 64 bits and no wider than its
    // register (the spec checks both).
    let top = acc << f.top_sh;
    let value = (top as i64) >> f.ext_sh;
    match f.target {
        Target::Reg(r) => pend.regs[r as usize] = value,
        Target::Z => pend.z = value,
        Target::Dz => pend.dz = value,
        Target::Count => pend.count = (top >> f.ext_sh) as u32,
        // Command-buffer words never load a register (see `Chip::field`).
        Target::Word { .. } => {}
    }
}
