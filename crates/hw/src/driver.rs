//! The host side of the command bus: [`Driver`] presents a stream's words one a clock, as fast
//! as the FIFO takes them, then asserts end-of-stream.

use crate::chip::Chip;
use crate::fifo::BusIn;
use crate::state::{Counters, Status};
use crate::{signals, Probe};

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
    pub(crate) words: &'a [u64],
    pub(crate) next: usize,
    /// The untraced fast path may use the build for CPUs with BMI2 (see [`Driver::run`]).
    pub(crate) bmi2: bool,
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
    /// With a probe every clock is a [`Chip::step_probed`]. Without one ([`crate::NoProbe`])
    /// the same clocks run on the fast path (`fast/`): while a span is in the array, the array
    /// and the front end do not interact until the span's last clock, so each is run for the
    /// stretch on its own (the array's pixels in whole-pixel runs, the decoder over the
    /// stretch's words in one pass); while the drained array waits for a span, the decoder's
    /// clocks run as one such pass. When it returns, the chip's whole state
    /// ([`Chip::state`]) is the one clock-by-clock stepping leaves; `tests/fast_path.rs`
    /// checks it.
    ///
    /// On x86-64 CPUs with BMI2 the fast path runs a copy of itself compiled for BMI2
    /// (shifts by a register amount in one instruction, which the output stage does for every
    /// pixel; about 14 % faster here). The choice is made once per call, not in the loop.
    #[inline]
    pub fn run<P: Probe>(&mut self, chip: &mut Chip, probe: &mut P, clocks: u64) -> bool {
        if !P::ENABLED {
            return self.run_fast(chip, clocks);
        }
        self.run_stepped(chip, probe, clocks)
    }

    /// [`Driver::run`] clock by clock, each clock a [`Chip::step_probed`]. The probe's
    /// [`Probe::wanted`] is asked once, and the snapshot is one buffer for the whole call.
    pub fn run_stepped<P: Probe>(&mut self, chip: &mut Chip, probe: &mut P, clocks: u64) -> bool {
        if !P::ENABLED {
            return self.run_steps(chip, clocks, |chip, bus| chip.step_inner(bus));
        }
        let want = probe.wanted();
        let mut snap = [0u64; signals::NSIG];
        signals::capture_state(chip, &mut snap, want);
        self.run_steps(chip, clocks, |chip, bus| {
            chip.step_traced(bus, probe, &mut snap, want)
        })
    }

    /// Up to `clocks` clocks, each `step(chip, bus)` (which returns whether the word was
    /// accepted), until the chip is done.
    #[inline(always)]
    fn run_steps(
        &mut self,
        chip: &mut Chip,
        clocks: u64,
        mut step: impl FnMut(&mut Chip, BusIn) -> bool,
    ) -> bool {
        let mut left = clocks;
        // While words remain the chip cannot be done: no need to ask every clock.
        while left > 0 && self.next < self.words.len() {
            if step(chip, self.bus()) {
                self.next += 1;
            }
            left -= 1;
        }
        let eos = self.bus();
        while left > 0 && !chip.done() {
            step(chip, eos);
            left -= 1;
        }
        chip.done()
    }

    /// What the host drives this clock: the next word, or end-of-stream once all are taken.
    #[inline(always)]
    pub(crate) fn bus(&self) -> BusIn {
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
        counters: *chip.counters(),
        status: *chip.status(),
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
