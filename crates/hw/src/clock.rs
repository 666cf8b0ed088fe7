//! The one definition of a clock of the chip: [`Chip::step`]. Each block's half of a clock
//! lives in its module (fifo, decoder, span_queue, array, output, writer); this module says in
//! which order they see the clock's start state and how the clock's edge combines them. The
//! fast path (`fast/`) is an accelerator of this definition, checked against it on the whole
//! state by `tests/fast_path.rs`. A clock that starts with the chip drained has a shorter form
//! of the same clock (`step_drained`), checked against the general one on the whole state,
//! clock by clock, by this module's test; the traced clock (`step_traced`) captures the
//! snapshot around either.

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
        let want = probe.wanted();
        let mut snap = [0u64; signals::NSIG];
        signals::capture_state(self, &mut snap, want);
        self.step_traced(bus, probe, &mut snap, want)
    }

    /// One clock of a traced run, [`Chip::step_probed`] with the snapshot kept from clock to
    /// clock: `snap` holds this clock's start state (the groups of `want`), and is left
    /// holding the next clock's. The start state is captured after the previous clock, not
    /// before this one, so it is not held in registers across the step.
    #[inline(always)]
    pub(crate) fn step_traced<P: Probe>(
        &mut self,
        bus: BusIn,
        probe: &mut P,
        snap: &mut signals::Snapshot,
        want: u64,
    ) -> bool {
        let clock = self.st.counters.clocks;
        // A clock that starts drained leaves the array's and the pipeline's registers as they
        // were (see `step_drained`): of the registered signals only the front end's change.
        let (accepted, changed) = if self.drained() {
            (self.step_drained(bus), want & signals::FRONT)
        } else {
            (self.step_general(bus), want)
        };
        signals::capture_comb(self, snap, want);
        probe.clock(clock, snap);
        signals::capture_state(self, snap, changed);
        accepted
    }

    /// The array, the span queue and the pipeline registers are empty.
    #[inline(always)]
    pub(crate) fn drained(&self) -> bool {
        let p = &self.st.p;
        !p.active && self.st.q_len == 0 && !p.s2.valid && !p.s3.valid
    }

    /// One clock: [`Chip::step_general`], or its shorter form for a chip that starts the
    /// clock drained, [`Chip::step_drained`].
    #[inline(always)]
    pub(crate) fn step_inner(&mut self, bus: BusIn) -> bool {
        if self.drained() {
            self.step_drained(bus)
        } else {
            self.step_general(bus)
        }
    }

    /// One clock from any state: the array's half, then the front end's, each reading the
    /// state at the clock's start where the other half writes it.
    #[inline(always)]
    pub(crate) fn step_general(&mut self, bus: BusIn) -> bool {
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

    /// [`Chip::step_general`] from a drained state ([`Chip::drained`]), with the array's half
    /// reduced to what it does then: its stall or idle count. The writer and the output stage
    /// have no pixel (their combinational values are 0), the array no span, and the span
    /// queue none to switch in; the pipeline registers stay empty.
    #[inline(always)]
    pub(crate) fn step_drained(&mut self, bus: BusIn) -> bool {
        debug_assert!(self.drained());
        let full0 = self.queue_full();
        self.count_no_span();
        let (pop, ready, accepted) = self.front(bus, full0, true);
        self.st.counters.clocks += 1;
        self.st.comb = Comb {
            bus,
            ready,
            pop,
            idx: 0,
            spec: 0,
            pix: 0,
            pass: false,
        };
        accepted
    }

    /// A clock with no span in the array, counted before the front end's half: idle once the
    /// stream has ended and the front end is empty, a stall before.
    #[inline(always)]
    fn count_no_span(&mut self) {
        let st = &mut self.st;
        if st.eos_seen && st.fifo_len == 0 && matches!(st.dec, Dec::Idle) {
            st.counters.idle_clocks += 1;
        } else {
            st.counters.stall_clocks += 1;
        }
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
            self.count_no_span();
        }
        if !self.st.p.active && queued0 {
            self.take_span();
        }
        (pass, idx, specv, pix)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use shadelsi_spec::Spec;

    /// A command stream from `cmds`, each `(kind, a, b)` one command: MODE, FRAME, AMBIENT,
    /// TABLE, TABLE_PAIR, NOP, an undefined opcode, TRI, SPAN or SPAN_NEXT with its data words
    /// (short spans near the origin, some outside a small frame), or a raw word.
    fn stream(chip: &Chip, cmds: &[(u8, u64, u64)]) -> Vec<u64> {
        let o = &chip.spec.opcodes;
        let (c, coord) = (chip.coord_bits, chip.cfg.coord_mask);
        let op = |code: u32| u64::from(code) << chip.op_shift;
        let modes: Vec<u64> = chip.modes.iter().map(|m| u64::from(m.code)).collect();
        let mut mode = modes[0] as usize;
        let mut w = vec![op(o.mode) | modes[0]];
        for &(kind, a, b) in cmds {
            let data = |w: &mut Vec<u64>, (pos, end): (u16, u16), count_at: bool| {
                for (i, f) in chip.sched[pos as usize..end as usize].iter().enumerate() {
                    let short = matches!(f.target, crate::decoder::Target::Count) && count_at;
                    w.push(if short {
                        b % 5
                    } else {
                        a.rotate_left(i as u32 * 7) ^ b
                    });
                }
            };
            match kind % 10 {
                0 => {
                    mode = modes[a as usize % modes.len()] as usize;
                    w.push(op(o.mode) | mode as u64);
                }
                1 => w.push(op(o.frame) | (4 + b % 8) << c | (4 + a % 12)),
                2 => w.push(op(o.ambient) | (a & chip.ambient_mask)),
                3 => w.push(
                    op(o.table)
                        | (a & ((1 << chip.table_entry_bits) - 1))
                        | (b % 40) << chip.table_entry_bits,
                ),
                4 => w.push(op(o.table_pair) | (a & chip.bus_mask & !(op(!0)))),
                5 => w.push(if a % 2 == 0 {
                    op(o.nop)
                } else {
                    chip.bus_mask & a
                }),
                6 => {
                    w.push(op(o.tri));
                    data(&mut w, chip.tri_at[mode], false);
                }
                7 | 8 => {
                    w.push(op(o.span) | (b % 10) << c | (a % 14));
                    data(&mut w, chip.span_at[mode], true);
                }
                _ => {
                    w.push(op(o.span_next) | (1 + b % 4) << c | ((a % 14) & coord));
                    data(&mut w, chip.span_next_at[mode], false);
                }
            }
        }
        w
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// `step_drained`, which `step_inner` takes for a clock that starts drained, leaves the
        /// whole state `step_general` leaves, clock by clock, on streams of every command
        /// (the fast path's checks cannot see it: both sides of those step through it). The
        /// stream may end in the middle of a command; the chip is clocked on after it is done.
        #[test]
        fn a_drained_clock_is_the_general_clock(
            cmds in prop::collection::vec((any::<u8>(), any::<u64>(), any::<u64>()), 1..60),
            cut in any::<prop::sample::Index>(),
            second in any::<bool>(),
        ) {
            // The built-in spec, or shadelsi-2 (dense packing, a 64-bit bus, a queue of 8),
            // whose drained clocks decode otherwise; any word stream is the chip's input.
            let spec = if second {
                let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../hw-spec/shadelsi-2.json");
                Spec::load(std::path::Path::new(path)).unwrap()
            } else {
                Spec::builtin()
            };
            let mut a = Chip::new(&spec, 16, 12);
            let mut b = Chip::new(&spec, 16, 12);
            let mut words = stream(&a, &cmds);
            words.truncate(1 + cut.index(words.len()));
            let (mut next, mut drained, mut after) = (0, 0u64, 0);
            // Until the chip is done, and two clocks after (idle clocks).
            while after < 2 {
                after += usize::from(next == words.len() && a.done());
                let bus = match words.get(next) {
                    Some(&data) => BusIn { valid: true, data, eos: false },
                    None => BusIn { valid: false, data: 0, eos: true },
                };
                drained += u64::from(a.drained());
                let took = a.step_inner(bus);
                prop_assert_eq!(took, b.step_general(bus));
                prop_assert_eq!(a.state(), b.state(), "clock {}", a.st.counters.clocks);
                next += usize::from(took);
                prop_assert!(a.st.counters.clocks < 1 << 20, "the stream does not drain");
            }
            // Every stream starts and ends drained.
            prop_assert!(drained >= 3);
        }
    }
}
