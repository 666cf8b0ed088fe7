//! The fast path's front end: the decoder over a run of words in one pass, and the FIFO over
//! clocks in which the decoder waits, each the same as that many clocks of `Chip::front`.

use crate::chip::Chip;
use crate::decoder::{load, Dec, Op};
use crate::driver::Driver;

/// A run of command words: `Fifo(slot, n)`, n words of the FIFO's ring from a slot (no wrap);
/// `Host(words)`, words still with the host.
#[derive(Clone, Copy)]
enum Piece<'a> {
    Fifo(usize, usize),
    Host(&'a [u64]),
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

impl Chip {
    /// True when, inside a stretch (array busy, so not drained, and the span queue does not
    /// shrink), the decoder cannot take the word at the head of the FIFO this clock, nor in
    /// any later clock of the stretch: the word is the last of a SPAN and the span queue is
    /// full, or it is a TABLE, TABLE_PAIR or FRAME header, which waits for the drain.
    #[inline(always)]
    pub(crate) fn front_blocked(&self) -> bool {
        if self.st.fifo_len == 0 {
            return false;
        }
        match self.st.dec {
            Dec::Span { pos, end } => pos + 1 == end && self.queue_full(),
            Dec::Tri { .. } => false,
            Dec::Idle => {
                let op = self.op_of(self.st.fifo[self.st.fifo_head]);
                matches!(op, Op::Table | Op::TablePair | Op::Frame)
            }
        }
    }

    /// The data words of a command from schedule position `pos` on, from the FIFO's ring or
    /// from the host (masked to the bus width, as the FIFO masks what it takes), as
    /// [`Chip::field`] takes them one a clock.
    #[inline(never)]
    fn data_words(&mut self, pos: usize, words: Piece, bus_mask: u64) {
        if !self.dense.is_empty() {
            // Dense packing: each word into the command buffer, as the stepped clock does.
            let n = match words {
                Piece::Fifo(_, n) => n,
                Piece::Host(w) => w.len(),
            };
            for i in 0..n {
                let w = match words {
                    Piece::Fifo(s, _) => self.st.fifo[s + i],
                    Piece::Host(h) => h[i],
                };
                self.field(self.sched[pos + i], w & bus_mask);
            }
            return;
        }
        let words = match words {
            Piece::Fifo(s, n) => &self.st.fifo[s..s + n],
            Piece::Host(w) => w,
        };
        let (sched, pend) = (&self.sched[pos..pos + words.len()], &mut self.st.pend);
        let mut acc = self.st.acc;
        for (f, &w) in sched.iter().zip(words) {
            // A field's shift is below 64 (a value is at most 64 bits: see `Chip::new`).
            acc |= (w & bus_mask) << f.shift;
            if f.last {
                load(pend, f, acc);
                acc = 0;
            }
        }
        self.st.acc = acc;
    }
}

impl Driver<'_> {
    /// `n` clocks of a front end whose decoder is blocked for all of them (see
    /// [`Chip::front_blocked`]): the FIFO takes a word a clock while it has room; then the
    /// next word waits on the bus, or, once every word is taken, end-of-stream is asserted.
    #[inline(always)]
    pub(crate) fn fill_blocked(&mut self, chip: &mut Chip, n: u64) {
        let avail = (self.words.len() - self.next) as u64;
        let room = (chip.st.fifo.len() - chip.st.fifo_len) as u64;
        let pushes = room.min(avail).min(n);
        for _ in 0..pushes {
            chip.fifo_push(self.words[self.next]);
            self.next += 1;
        }
        chip.st.counters.words += pushes;
        if avail > pushes {
            // A word not taken stays on the bus: it waits every remaining clock.
            chip.st.counters.bus_wait_clocks += n - pushes;
        } else if avail < n {
            // All words taken before the stretch ends: end-of-stream from then on.
            chip.st.eos_seen = true;
        }
        chip.st.counters.clocks += n;
    }

    /// True when the FIFO holds a word in every clock from now on while the host presents
    /// one every clock (a FIFO that starts full takes no word in that clock, so it must hold
    /// two: a FIFO of one word is empty in the next clock).
    #[inline(always)]
    fn fifo_keeps_a_word(chip: &Chip) -> bool {
        chip.st.fifo_len > usize::from(chip.st.fifo_len == chip.st.fifo.len())
    }

    /// `k` clocks of the front end inside a stretch (see [`Chip::stretch`]): clock by clock
    /// until [`Driver::decode_run`] applies, then that run, then the blocked rest.
    #[inline(always)]
    pub(crate) fn front_stretch(&mut self, chip: &mut Chip, k: u64) {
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
            let full0 = chip.queue_full();
            let (_, _, accepted) = chip.front(self.bus(), full0, false);
            chip.st.counters.clocks += 1;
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
    pub(crate) fn front_idle(&mut self, chip: &mut Chip, max: u64) -> u64 {
        if !Self::fifo_keeps_a_word(chip) {
            return 0;
        }
        let n = max.min((self.words.len() - self.next) as u64) as usize;
        let b = self.decode_run(chip, n, true);
        chip.st.counters.stall_clocks += b as u64;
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
        let (l0, d, head) = (chip.st.fifo_len, chip.st.fifo.len(), chip.st.fifo_head);
        let bus_mask = chip.bus_mask;
        let starts_full = usize::from(l0 == d);
        let (clocks0, words0) = (chip.st.counters.clocks, chip.st.counters.words);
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
            let (pos, end) = match chip.st.dec {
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
                chip.st.dec = match chip.st.dec {
                    Dec::Span { end, .. } => Dec::Span { pos, end },
                    Dec::Tri { end, .. } if pos < end => Dec::Tri { pos, end },
                    _ => Dec::Idle,
                };
                if b == n {
                    break;
                }
            }
            // The counters as of this clock's start, where an error flag records its place.
            chip.st.counters.clocks = clocks0 + b as u64;
            chip.st.counters.words = words0 + b.saturating_sub(starts_full) as u64;
            let w = word(&chip.st.fifo, b);
            let full0 = chip.queue_full();
            if !chip.decode(w, full0, drained) {
                break;
            }
            b += 1;
            if drained && chip.st.q_len > 0 {
                break;
            }
        }
        chip.st.counters.clocks = clocks0;
        chip.st.counters.words = words0;
        if b > 0 {
            // The b clocks: the FIFO took a word in each but the first when it started full.
            let pushed = b - starts_full;
            // The words still in the FIFO at the end, from the slot after the last kept one
            // (the ring in at most two pieces). The slots the decoder emptied keep what they
            // held: not the FIFO's state (see `ChipState`'s equality).
            let first = b.max(l0);
            let src = &self.words[self.next + first - l0..self.next + pushed];
            let s = ring(head + first, d);
            let (a, rest) = src.split_at(src.len().min(d - s));
            for (slot, &w) in chip.st.fifo[s..s + a.len()].iter_mut().zip(a) {
                *slot = w & bus_mask;
            }
            for (slot, &w) in chip.st.fifo[..rest.len()].iter_mut().zip(rest) {
                *slot = w & bus_mask;
            }
            chip.st.fifo_head = ring(head + b, d);
            chip.st.fifo_len = l0 - starts_full;
            self.next += pushed;
            chip.st.counters.words += pushed as u64;
            chip.st.counters.bus_wait_clocks += starts_full as u64;
            chip.st.counters.clocks += b as u64;
        }
        b
    }
}
