//! The chip's state as one value: every register, memory and counter a clock changes, and
//! nothing the spec fixes at construction. Two chips built to one spec that compare equal here
//! behave identically from now on; `tests/fast_path.rs` compares the fast path's state with
//! the stepped model's this way.

use crate::decoder::Dec;
use crate::{err, BusIn, NREGS};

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

/// A bank of registers: the array's active bank, the entries of the span queue, and the
/// pending bank the decoder fills.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Bank {
    pub(crate) regs: [i64; NREGS],
    pub(crate) z: i64,
    pub(crate) dz: i64,
    pub(crate) x: u32,
    pub(crate) y: u32,
    pub(crate) count: u32,
    pub(crate) mode: u8,
    pub(crate) ambient: u32,
}

/// The pipeline register between the array and the output stage.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Stage2 {
    pub(crate) valid: bool,
    pub(crate) x: u32,
    pub(crate) y: u32,
    pub(crate) z: i64,
    pub(crate) fd: i64,
    pub(crate) fs: i64,
    pub(crate) specular: bool,
    pub(crate) ambient: u32,
}

/// The pipeline register between the output stage and the writer.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Stage3 {
    pub(crate) valid: bool,
    pub(crate) x: u32,
    pub(crate) y: u32,
    pub(crate) zq: u32,
    pub(crate) pix: u8,
}

/// The pixel pipeline's state: the active bank in the array and the two pipeline registers.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Pipe {
    pub(crate) act: Bank,
    pub(crate) active: bool,
    pub(crate) phase: u8,
    pub(crate) s2: Stage2,
    pub(crate) s3: Stage3,
}

/// Combinational values of the last clock, kept for the probe.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Comb {
    pub(crate) bus: BusIn,
    pub(crate) ready: bool,
    pub(crate) pop: bool,
    pub(crate) idx: u32,
    pub(crate) spec: u32,
    pub(crate) pix: u8,
    pub(crate) pass: bool,
}

/// Everything a clock of the chip changes: the pipeline registers, the decoder (state,
/// assembly register, pending bank, power-table pointer), the FIFO, the span queue, the power
/// table, the frame registers, the frame and z memories, the counters, the status register,
/// and the last clock's combinational values. Compared whole by `PartialEq`, every field; the
/// FIFO as the words it holds (its head, level and those words in order), not the slots of its
/// ring that hold words already decoded, which nothing reads (the fast path's decoder takes
/// some words straight from the host, so those slots never see them).
#[derive(Clone)]
pub struct ChipState {
    /// The array's active bank and the two pipeline registers.
    pub(crate) p: Pipe,
    /// The command FIFO: a ring of `fifo.len()` words, `fifo_len` of them from `fifo_head`.
    pub(crate) fifo: Vec<u64>,
    pub(crate) fifo_head: usize,
    pub(crate) fifo_len: usize,
    /// The decoder's state and its assembly register (the value being collected).
    pub(crate) dec: Dec,
    pub(crate) acc: u64,
    /// Dense packing: the command buffer (a shading command's words, the header first; empty
    /// with word packing).
    pub(crate) cmd_buf: Vec<u64>,
    /// The pending bank the decoder fills.
    pub(crate) pend: Bank,
    /// The span queue: complete spans waiting for the array, `q_len` of them from `q_head`.
    pub(crate) queue: Vec<Bank>,
    pub(crate) q_head: usize,
    pub(crate) q_len: usize,
    pub(crate) table: Vec<u32>,
    /// The decoder's power-table pointer: the address of TABLE_PAIR's first entry.
    pub(crate) tptr: u32,
    /// The frame registers set by FRAME.
    pub(crate) frame_w: u32,
    pub(crate) frame_h: u32,
    pub(crate) fb: Vec<u8>,
    pub(crate) zbuf: Vec<u32>,
    /// Memory indices that may hold a pixel written since the last clear (whole rows of the
    /// spans taken since): FRAME clears only these, as the rest is still zero.
    pub(crate) dirty: std::ops::Range<usize>,
    pub(crate) eos_seen: bool,
    pub(crate) counters: Counters,
    pub(crate) status: Status,
    pub(crate) comb: Comb,
}

impl PartialEq for ChipState {
    fn eq(&self, o: &ChipState) -> bool {
        // Every field by name, so that a new one cannot be left out of the comparison.
        let ChipState {
            p,
            fifo,
            fifo_head,
            fifo_len,
            dec,
            acc,
            cmd_buf,
            pend,
            queue,
            q_head,
            q_len,
            table,
            tptr,
            frame_w,
            frame_h,
            fb,
            zbuf,
            dirty,
            eos_seen,
            counters,
            status,
            comb,
        } = self;
        *p == o.p
            && fifo.len() == o.fifo.len()
            && (*fifo_head, *fifo_len) == (o.fifo_head, o.fifo_len)
            && self.fifo_words().eq(o.fifo_words())
            && (*dec, *acc, *pend) == (o.dec, o.acc, o.pend)
            && cmd_buf == &o.cmd_buf
            && (queue, *q_head, *q_len) == (&o.queue, o.q_head, o.q_len)
            && (table, *tptr) == (&o.table, o.tptr)
            && (*frame_w, *frame_h, fb, zbuf) == (o.frame_w, o.frame_h, &o.fb, &o.zbuf)
            && (dirty, *eos_seen) == (&o.dirty, o.eos_seen)
            && (*counters, *status, *comb) == (o.counters, o.status, o.comb)
    }
}

impl Eq for ChipState {}

impl ChipState {
    /// The words in the FIFO, oldest first.
    fn fifo_words(&self) -> impl Iterator<Item = u64> + '_ {
        let d = self.fifo.len();
        (0..self.fifo_len).map(move |i| self.fifo[(self.fifo_head + i) % d])
    }

    /// The power-on state of a chip with a FIFO of `fifo` words, a span queue of `queue`
    /// entries, a power table of `table` entries and a memory of `mem_w` x `mem_h` pixels.
    pub(crate) fn power_on(
        fifo: usize,
        queue: usize,
        table: usize,
        cmd_buf: usize,
        mem_w: u32,
        mem_h: u32,
    ) -> ChipState {
        let pixels = mem_w as usize * mem_h as usize;
        ChipState {
            p: Pipe::default(),
            fifo: vec![0; fifo],
            fifo_head: 0,
            fifo_len: 0,
            dec: Dec::Idle,
            acc: 0,
            cmd_buf: vec![0; cmd_buf],
            pend: Bank::default(),
            queue: vec![Bank::default(); queue],
            q_head: 0,
            q_len: 0,
            table: vec![0; table],
            tptr: 0,
            frame_w: mem_w,
            frame_h: mem_h,
            fb: vec![0; pixels],
            zbuf: vec![0; pixels],
            dirty: 0..0,
            eos_seen: false,
            counters: Counters::default(),
            status: Status::default(),
            comb: Comb::default(),
        }
    }

    /// Back to [`ChipState::power_on`], keeping the memories allocated.
    pub(crate) fn reset(&mut self, mem_w: u32, mem_h: u32) {
        self.p = Pipe::default();
        self.fifo.fill(0);
        self.fifo_head = 0;
        self.fifo_len = 0;
        self.dec = Dec::Idle;
        self.acc = 0;
        self.cmd_buf.fill(0);
        self.pend = Bank::default();
        self.queue.fill(Bank::default());
        self.q_head = 0;
        self.q_len = 0;
        self.table.fill(0);
        self.tptr = 0;
        self.frame_w = mem_w;
        self.frame_h = mem_h;
        self.fb.fill(0);
        self.zbuf.fill(0);
        self.dirty = 0..0;
        self.eos_seen = false;
        self.counters = Counters::default();
        self.status = Status::default();
        self.comb = Comb::default();
    }

    /// The counters.
    pub fn counters(&self) -> &Counters {
        &self.counters
    }
}

/// A memory in a debug print: its size, its non-zero entries and a checksum, not its
/// megabytes.
struct Summary<'a, T>(&'a [T]);

impl<T: Copy + Into<u64>> std::fmt::Debug for Summary<'_, T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // FNV-1a over the entries: equal memories print equal, a difference almost surely not.
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        let mut nonzero = 0usize;
        for &v in self.0 {
            let v: u64 = v.into();
            nonzero += usize::from(v != 0);
            h = (h ^ v).wrapping_mul(0x0000_0100_0000_01b3);
        }
        write!(
            f,
            "[{} entries, {nonzero} non-zero, fnv {h:016x}]",
            self.0.len()
        )
    }
}

impl std::fmt::Debug for ChipState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ChipState")
            .field("p", &self.p)
            .field("fifo", &self.fifo_words().collect::<Vec<u64>>())
            .field("fifo_head", &self.fifo_head)
            .field("fifo_len", &self.fifo_len)
            .field("dec", &self.dec)
            .field("acc", &self.acc)
            .field("cmd_buf", &self.cmd_buf)
            .field("pend", &self.pend)
            .field("queue", &self.queue)
            .field("q_head", &self.q_head)
            .field("q_len", &self.q_len)
            .field("table", &Summary(&self.table))
            .field("tptr", &self.tptr)
            .field("frame_w", &self.frame_w)
            .field("frame_h", &self.frame_h)
            .field("fb", &Summary(&self.fb))
            .field("zbuf", &Summary(&self.zbuf))
            .field("dirty", &self.dirty)
            .field("eos_seen", &self.eos_seen)
            .field("counters", &self.counters)
            .field("status", &self.status)
            .field("comb", &self.comb)
            .finish()
    }
}
