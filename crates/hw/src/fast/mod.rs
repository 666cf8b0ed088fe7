//! The fast path: an accelerator of the clock defined in `clock.rs`, used by [`Driver::run`]
//! with no probe. It simulates many clocks at once where the chip's blocks provably do not
//! interact (a stretch of a span in the array; a run of the decoder over words while the
//! array waits), and steps [`Chip::step_inner`] everywhere else. Wherever it hands control
//! back (the end of a [`Driver::run`]), the chip's whole state ([`crate::ChipState`]) equals
//! what stepping clock by clock leaves: `tests/fast_path.rs` compares the two field by field.
//! It defines no behaviour of its own: every rule it relies on is stated where it is used,
//! with the clock-level function it reproduces.

mod front;
mod kernel;

use crate::array::stage1;
use crate::chip::Chip;
use crate::driver::Driver;
use crate::output::stage2;
use crate::writer::{stage3, Mem};
pub(crate) use kernel::BUILTIN_ALIGNED;

/// Stretches up to this many clocks are stepped in place by the stage functions.
const SHORT_STRETCH: u64 = 3;

impl Chip {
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
        let (p, st) = (&self.st.p, &self.st);
        if !p.active {
            return 0;
        }
        let inside = |x: u32, y: u32, n: u32| {
            y < st.frame_h && u64::from(x) + u64::from(n) <= u64::from(st.frame_w)
        };
        if !inside(p.act.x, p.act.y, p.act.count)
            || (p.s2.valid && !inside(p.s2.x, p.s2.y, 1))
            || (p.s3.valid && !inside(p.s3.x, p.s3.y, 1))
        {
            return 0;
        }
        let cpp = u64::from(self.cfg.cmodes[p.act.mode as usize].phases);
        (u64::from(p.act.count) * cpp - u64::from(p.phase)).saturating_sub(1)
    }

    /// `k` clocks of the array and the output pipeline alone (see [`Chip::stretch`]): the
    /// kernel where the mode's adder pattern has a compiled copy, else the stage functions of
    /// the clock, one clock at a time.
    #[inline(always)]
    fn array_stretch(&mut self, k: u64) {
        let st = &mut self.st;
        let mut mem = Mem {
            fb: &mut st.fb,
            zbuf: &mut st.zbuf,
            w: st.frame_w,
            h: st.frame_h,
        };
        let (p, cfg, table, c) = (&mut st.p, &self.cfg, &st.table[..], &mut st.counters);
        // Too short to repay the kernel's set-up, or an adder pattern without a copy.
        if k <= SHORT_STRETCH || !kernel::span_kernel(p, cfg, table, &mut mem, c, k) {
            for _ in 0..k {
                stage3(p, &mut mem, c);
                stage2(p, cfg, table);
                stage1(p, cfg, c);
            }
        }
    }
}

impl Driver<'_> {
    pub(crate) fn run_fast(&mut self, chip: &mut Chip, clocks: u64) -> bool {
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
            if chip.step_inner(self.bus()) {
                self.next += 1;
            }
            left -= 1;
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
