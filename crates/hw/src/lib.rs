//! The cycle-level model of the shadelsi shading LSI, in the chip's own blocks: the front end
//! and command FIFO (`fifo`), the decoder with its pending bank and assembly register
//! (`decoder`), the span queue (`span_queue`), the four-adder forward-difference array and
//! span unit (`array`), the output stage (power table, combine, round, saturate: `output`) and
//! the pixel writer (depth test, frame and z memory: `writer`). The chip's whole state is one
//! value, [`ChipState`] (`state`); one module (`clock`) defines a clock, [`Chip::step`], from
//! the blocks' halves, and nothing else defines the chip's behaviour.
//!
//! Every width, format, opcode and mode comes from a [`shadelsi_spec::Spec`]. The model knows
//! nothing of files or trace formats: it hands a per-clock snapshot of its signals to an
//! optional [`Probe`], capturing only the blocks whose signals the probe wants
//! ([`Probe::wanted`], asked once a run). A traced run keeps one snapshot from clock to clock
//! and captures the registered signals after each clock for the next, except those a clock
//! that starts drained leaves as they were (the array's and the pipeline's); such a clock is
//! stepped in a shorter form ([`Chip::step`] takes it whenever the chip is drained). With
//! [`NoProbe`], [`Driver::run`] (`driver`) runs the fast path
//! (`fast/`), an accelerator of the clock: it simulates the array and the front end apart while
//! a span is in the array, and runs the decoder over a batch of words while the array waits
//! for one, and wherever it hands back it leaves the state stepping leaves (checked on the
//! whole [`ChipState`] by `tests/fast_path.rs`). The hot loop has no allocation, no dynamic
//! dispatch and no formatting. On x86-64 CPUs with BMI2 the fast path runs a copy of itself
//! compiled for BMI2, chosen once per call (the one `unsafe` call in the crate, behind the CPU
//! check); [`Driver::portable`] forces the other. Its pixel loop has one copy per built-in
//! adder pattern (other patterns step the clock's stage functions) and a copy with the
//! built-in spec's output-stage constants compiled in (`build.rs` writes them from the spec
//! crate), used when a chip's spec has the same ones.
//!
//! This crate must not depend on the scene, setup, reference, trace or CLI crates.

mod array;
mod chip;
mod clock;
mod decoder;
mod driver;
mod fast;
mod fifo;
mod output;
mod signals;
mod span_queue;
mod state;
mod writer;

pub use chip::Chip;
pub use decoder::words_left_bits;
pub(crate) use decoder::Dec;
pub use driver::{pixels_per_clock, run, Driver, RunResult};
pub use fast::fast_path_build;
pub use fifo::BusIn;
pub use shadelsi_spec::wrap_add;
pub use signals::{Signal, SignalId};
pub use state::{ChipState, Counters, Status};

use shadelsi_spec::{CHANNELS, REGS_PER_CHANNEL};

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

/// Receives one snapshot per clock. `values` is indexed like [`Chip::signals`].
pub trait Probe {
    /// False for a probe that ignores snapshots; the model then builds none.
    const ENABLED: bool = true;
    /// The signals this probe reads, bit `i` for signal `i` ([`SignalId`]); the model may
    /// leave the others 0 in the snapshot. Asked once per [`Driver::run`] (and per
    /// [`Chip::step_probed`]): the set must not change during a run. Default: all.
    #[inline(always)]
    fn wanted(&self) -> u64 {
        u64::MAX
    }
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
