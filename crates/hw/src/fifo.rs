//! The front end: the command bus and the command FIFO, and the clock's front half (the
//! decoder takes at most one word from the FIFO, then the FIFO takes the bus word if it has
//! room).

use crate::chip::Chip;
use crate::decoder::Dec;
use crate::err;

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

impl Chip {
    /// The front end's half of a clock: the decoder takes at most one word from the FIFO,
    /// then the FIFO takes the bus word if it has room. `full0`, `drained0`: the span queue
    /// was full, the array and pipeline empty, at the clock's start. Returns (pop, ready,
    /// accepted).
    #[inline(always)]
    pub(crate) fn front(&mut self, bus: BusIn, full0: bool, drained0: bool) -> (bool, bool, bool) {
        let mut pop = false;
        if self.st.fifo_len > 0 {
            let w = self.st.fifo[self.st.fifo_head];
            pop = self.decode(w, full0, drained0);
            if pop {
                self.fifo_pop();
            }
        } else if bus.eos && self.st.eos_seen && !matches!(self.st.dec, Dec::Idle) {
            self.flag(err::TRUNCATED);
            self.st.dec = Dec::Idle;
            self.st.acc = 0;
        }
        // Bus: ready when the FIFO had room at the start of the clock (a word the decoder pops
        // in the same clock does not make room until the next one).
        let ready = self.st.fifo_len + usize::from(pop) < self.st.fifo.len();
        let accepted = bus.valid && ready;
        if accepted {
            self.fifo_push(bus.data);
            self.st.counters.words += 1;
        } else if bus.valid {
            self.st.counters.bus_wait_clocks += 1;
        }
        if bus.eos {
            self.st.eos_seen = true;
        }
        (pop, ready, accepted)
    }

    /// Drop the word at the FIFO's head (the decoder took it).
    #[inline(always)]
    fn fifo_pop(&mut self) {
        let st = &mut self.st;
        st.fifo_head += 1;
        if st.fifo_head == st.fifo.len() {
            st.fifo_head = 0;
        }
        st.fifo_len -= 1;
    }

    /// Append a bus word to the FIFO (the caller has checked for room).
    #[inline(always)]
    pub(crate) fn fifo_push(&mut self, w: u64) {
        let st = &mut self.st;
        let mut tail = st.fifo_head + st.fifo_len;
        if tail >= st.fifo.len() {
            tail -= st.fifo.len();
        }
        st.fifo[tail] = w & self.bus_mask;
        st.fifo_len += 1;
    }
}
