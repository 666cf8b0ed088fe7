//! The one definition of a clock of the chip: [`Chip::step`]. Each block's half of a clock
//! lives in its module (fifo, decoder, span_queue, array, output, writer); this module says in
//! which order they see the clock's start state and how the clock's edge combines them. The
//! fast path (`fast/`) is an accelerator of this definition, checked against it on the whole
//! state by `tests/fast_path.rs`.

use crate::array::stage1;
use crate::chip::Chip;
use crate::decoder::Dec;
use crate::fifo::BusIn;
use crate::output::stage2;
use crate::signals;
use crate::state::Comb;
use crate::writer::{stage3, Mem};
use crate::{err, Probe};

impl Chip {
    /// True when the stream has ended and every stage has drained.
    pub fn done(&self) -> bool {
        self.st.eos_seen && self.quiescent()
    }

    /// True when the FIFO, the decoder and every pipeline stage are empty (end of stream or
    /// not): the chip is waiting for a command.
    pub fn quiescent(&self) -> bool {
        self.st.fifo_len == 0 && matches!(self.st.dec, Dec::Idle) && self.drained()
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
        let clock = self.st.counters.clocks;
        let mut snap = [0u64; signals::NSIG];
        let want = probe.wanted();
        signals::capture_state(self, &mut snap, want);
        let accepted = self.step_inner(bus);
        signals::capture_comb(self, &mut snap, want);
        probe.clock(clock, &snap);
        accepted
    }

    /// The array, the span queue and the pipeline registers are empty.
    #[inline(always)]
    pub(crate) fn drained(&self) -> bool {
        let p = &self.st.p;
        !p.active && self.st.q_len == 0 && !p.s2.valid && !p.s3.valid
    }

    /// One clock: the array's half, then the front end's, each reading the state at the
    /// clock's start where the other half writes it.
    #[inline(always)]
    pub(crate) fn step_inner(&mut self, bus: BusIn) -> bool {
        let full0 = self.queue_full();
        let drained0 = self.drained();
        let (pass, idx, specv, pix) = self.array_half();
        let (pop, ready, accepted) = self.front(bus, full0, drained0);
        self.st.counters.clocks += 1;
        self.st.comb = Comb {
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

    /// The array's and pipeline's half of a clock: the writer, the output stage, the array
    /// and the span switch. Returns the combinational values of the snapshot (the writer's
    /// pass; the output stage's table address, entry and pixel). [`Chip::step_inner`] adds
    /// the front end; the fast path runs this half alone in a clock in which the decoder
    /// cannot take a word, with the FIFO's half after it.
    #[inline(always)]
    pub(crate) fn array_half(&mut self) -> (bool, u32, u32, u8) {
        let st = &mut self.st;
        let queued0 = st.q_len > 0;
        let mut mem = Mem {
            fb: &mut st.fb,
            zbuf: &mut st.zbuf,
            w: st.frame_w,
            h: st.frame_h,
        };
        let (pass, addr) = stage3(&st.p, &mut mem, &mut st.counters);
        if addr {
            self.flag(err::ADDR);
        }
        let st = &mut self.st;
        let (idx, specv, pix) = stage2(&mut st.p, &self.cfg, &st.table);
        if st.p.active {
            stage1(&mut st.p, &self.cfg, &mut st.counters);
        } else {
            st.p.s2.valid = false;
            if st.eos_seen && st.fifo_len == 0 && matches!(st.dec, Dec::Idle) {
                st.counters.idle_clocks += 1;
            } else {
                st.counters.stall_clocks += 1;
            }
        }
        if !st.p.active && queued0 {
            self.take_span();
        }
        (pass, idx, specv, pix)
    }
}
