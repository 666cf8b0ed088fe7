//! The span queue between the decoder and the array: complete spans (register banks) in
//! order, pushed by a SPAN's last word, popped by the span switch on the edge where the array
//! frees up.

use crate::chip::Chip;

impl Chip {
    /// The pending bank joins the queue's tail (the caller has checked for room).
    #[inline(always)]
    pub(crate) fn queue_push(&mut self) {
        let st = &mut self.st;
        let mut tail = st.q_head + st.q_len;
        if tail >= st.queue.len() {
            tail -= st.queue.len();
        }
        st.queue[tail] = st.pend;
        st.q_len += 1;
    }

    /// True when the span queue has no room.
    #[inline(always)]
    pub(crate) fn queue_full(&self) -> bool {
        self.st.q_len == self.st.queue.len()
    }

    /// Span switch: the head of the span queue moves to the array on the edge where it frees
    /// up.
    #[inline(always)]
    pub(crate) fn take_span(&mut self) {
        self.st.p.act = self.st.queue[self.st.q_head];
        self.mark_dirty();
        let st = &mut self.st;
        st.q_head += 1;
        if st.q_head == st.queue.len() {
            st.q_head = 0;
        }
        st.q_len -= 1;
        st.p.active = true;
        st.p.phase = 0;
        st.counters.spans += 1;
    }
}
