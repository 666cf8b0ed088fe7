//! The chip: the constants its spec fixes at construction (decoded once for the hot loop) and
//! its state ([`ChipState`]), with the host's view of both.

use crate::array::{compile_modes, CMode};
use crate::decoder::{dense_buffer_words, op_kinds, DenseValue, Field, Op, Schedules};
use crate::signals::{self, Signal};
use crate::state::{ChipState, Counters, Status};
use crate::NREGS;
use shadelsi_spec::{mask, Mode, OutputShifts, RegId, Spec, MAX_MODES};

/// Constants of the datapath derived from the spec once, at construction.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cfg {
    pub(crate) cmodes: [CMode; MAX_MODES],
    pub(crate) reg_sh: [u32; NREGS],
    pub(crate) z_sh: u32,
    pub(crate) coord_mask: u64,
    /// The output stage's shifts and limits (for the registers as the stage functions hold
    /// them, sign-extended).
    pub(crate) out: OutputShifts,
    /// The output stage's constants for the kernel's left-aligned registers, and whether they
    /// are the built-in spec's (the kernel then runs a copy with them compiled in).
    pub(crate) aligned: OutputShifts,
    pub(crate) aligned_builtin: bool,
}

/// The chip and its frame-buffer memory.
pub struct Chip {
    pub(crate) spec: Spec,
    pub(crate) cfg: Cfg,
    pub(crate) modes: Vec<Mode>,
    // The decoder's constants.
    pub(crate) bus_mask: u64,
    pub(crate) op_shift: u32,
    pub(crate) op_mask: u64,
    pub(crate) op_kind: Vec<Op>,
    pub(crate) mode_mask: u64,
    pub(crate) ambient_mask: u64,
    pub(crate) table_entry_bits: u32,
    pub(crate) coord_bits: u32,
    pub(crate) count_mask: u64,
    pub(crate) max_span: u32,
    pub(crate) table_entry_mask: u64,
    pub(crate) table_index_bits: u32,
    /// The data-word schedules of every mode's SPAN and TRI, end to end; `span_at` and
    /// `tri_at` give each one's range.
    pub(crate) sched: Vec<Field>,
    pub(crate) span_at: [(u16, u16); MAX_MODES],
    pub(crate) span_next_at: [(u16, u16); MAX_MODES],
    pub(crate) tri_at: [(u16, u16); MAX_MODES],
    /// Dense packing: each command's values in the command buffer (empty with word packing).
    pub(crate) dense: Vec<Vec<DenseValue>>,
    /// The frame-buffer memory's size.
    pub(crate) mem_w: u32,
    pub(crate) mem_h: u32,
    /// Everything a clock changes.
    pub(crate) st: ChipState,
    pub(crate) signals: Vec<Signal>,
    /// Masks of the registers' widths, for the snapshot.
    pub(crate) reg_masks: [u64; NREGS],
    pub(crate) z_mask: u64,
}

/// The snapshot's capture (`signals.rs`) reads the state's registers as the chip's.
impl std::ops::Deref for Chip {
    type Target = ChipState;
    fn deref(&self) -> &ChipState {
        &self.st
    }
}

impl Chip {
    /// A chip built to `spec`, with frame-buffer memory of `mem_w` x `mem_h` pixels.
    pub fn new(spec: &Spec, mem_w: u32, mem_h: u32) -> Chip {
        let modes = spec.modes();
        let bw = spec.bus.width;
        let Schedules {
            fields: sched,
            span_at,
            span_next_at,
            tri_at,
            dense,
        } = Schedules::new(spec);
        let mut reg_sh = [0; NREGS];
        for (i, sh) in reg_sh.iter_mut().enumerate() {
            *sh = 64 - spec.channel(RegId::from_flat(i).chan).width;
        }
        let o = &spec.output;
        let out = spec.output_shifts();
        let aligned = out.aligned(spec);
        Chip {
            cfg: Cfg {
                cmodes: compile_modes(&modes),
                reg_sh,
                z_sh: 64 - spec.depth.width,
                coord_mask: mask(spec.frame.coord_bits),
                out,
                aligned,
                aligned_builtin: aligned == crate::fast::BUILTIN_ALIGNED,
            },
            bus_mask: mask(bw),
            op_shift: bw - spec.bus.opcode_bits,
            op_mask: mask(spec.bus.opcode_bits),
            op_kind: op_kinds(spec),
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
            span_next_at,
            tri_at,
            dense,
            mem_w,
            mem_h,
            st: ChipState::power_on(
                spec.bus.fifo_depth as usize,
                spec.timing.span_queue as usize,
                o.table_len(),
                dense_buffer_words(spec),
                mem_w,
                mem_h,
            ),
            reg_masks: std::array::from_fn(|i| mask(spec.channel(RegId::from_flat(i).chan).width)),
            z_mask: mask(spec.depth.width),
            signals: signals::build(spec),
            modes,
            spec: spec.clone(),
        }
    }

    /// Back to the power-on state of [`Chip::new`] (registers, FIFO, span queue, power table,
    /// counters, status, frame size, and a cleared frame buffer and z-buffer), keeping the
    /// memory allocated: a host running many streams through one chip.
    pub fn reset(&mut self) {
        self.st.reset(self.mem_w, self.mem_h);
    }

    /// The whole state: two chips built to one spec behave alike from here on exactly when
    /// their states are equal.
    pub fn state(&self) -> &ChipState {
        &self.st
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
        &self.st.counters
    }
    pub fn status(&self) -> &Status {
        &self.st.status
    }
    /// The frame buffer (row-major, `frame_size()` pixels wide).
    pub fn frame_buffer(&self) -> &[u8] {
        &self.st.fb
    }
    /// The z-buffer (row-major, same layout as the frame buffer).
    pub fn z_buffer(&self) -> &[u32] {
        &self.st.zbuf
    }
    /// The frame size set by the last FRAME command (the memory size before one).
    pub fn frame_size(&self) -> (u32, u32) {
        (self.st.frame_w, self.st.frame_h)
    }
    /// The power table as loaded.
    pub fn power_table(&self) -> &[u32] {
        &self.st.table
    }
    /// The resolved mode table.
    pub fn modes(&self) -> &[Mode] {
        &self.modes
    }

    /// The current snapshot: registered state now, and the combinational values of the last
    /// clock stepped.
    pub fn snapshot(&self) -> Vec<u64> {
        let mut v = [0u64; signals::NSIG];
        signals::capture_state(self, &mut v, signals::ALL);
        signals::capture_comb(self, &mut v, signals::ALL);
        v.to_vec()
    }

    /// Raise an error flag in the status register, recording the first.
    #[inline(always)]
    pub(crate) fn flag(&mut self, f: u32) {
        let st = &mut self.st;
        if st.status.first_error.is_none() {
            st.status.first_error = Some((f, st.counters.words, st.counters.clocks));
        }
        st.status.errors |= f;
    }
}
