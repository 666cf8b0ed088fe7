//! The decimal fields of a CSV or JSON Lines record, each kept as formatted text and formatted
//! again only when its signal changes (most signals hold their value over most clocks).

use crate::num::{write_value, Dst, Win};
use shadelsi_hw::Signal;

/// Bytes of a field's text: a one-byte lead, a sign and 20 digits, with room for the 8-byte
/// stores of the digit formatting; copied whole to the record.
pub(crate) const SLOT: usize = 32;

/// A field's slot and the record from `at`: each store goes to both, at the same offset.
struct Both<'a, D: ?Sized> {
    /// Positions in the slot stay below 16 (a lead, a sign, 20 digits in 8-byte stores
    /// ending by byte 22).
    slot: Win<'a, 15, SLOT>,
    out: &'a mut D,
    at: usize,
}

impl<D: Dst + ?Sized> Dst for Both<'_, D> {
    #[inline(always)]
    fn put<const N: usize>(&mut self, pos: usize, src: &[u8; N]) {
        self.slot.put(pos, src);
        self.out.put(self.at + pos, src);
    }
}

#[derive(Debug, Clone, Copy)]
struct Field {
    /// The lead (`,` for CSV, nothing for JSON Lines) and the value; past `len`, scratch.
    text: [u8; SLOT],
    /// The raw value the text holds.
    prev: u64,
    /// Length of the text.
    len: usize,
    /// `64 - width`, the width clamped to 1..=64.
    shift: u32,
    signed: bool,
}

/// The fields of the selected signals.
#[derive(Clone)]
pub(crate) struct Fields {
    fields: Vec<Field>,
    /// Length of the lead.
    lead: usize,
    primed: bool,
}

impl Fields {
    /// Fields of `signals[i]` for each `i` in `sel`, each text starting with `lead` (at most one
    /// byte).
    pub(crate) fn new(signals: &[Signal], sel: &[usize], lead: &[u8]) -> Fields {
        assert!(lead.len() <= 1, "a field's lead is at most one byte");
        let mut text = [0; SLOT];
        text[..lead.len()].copy_from_slice(lead);
        let fields = sel
            .iter()
            .map(|&i| {
                let s = &signals[i];
                Field {
                    text,
                    prev: 0,
                    len: lead.len(),
                    shift: 64 - s.width.clamp(1, 64),
                    signed: s.signed,
                }
            })
            .collect();
        Fields {
            fields,
            lead: lead.len(),
            primed: false,
        }
    }

    /// The most bytes [`Fields::write`] writes for the fields themselves (scratch included).
    pub(crate) fn room(&self) -> usize {
        self.fields.len() * SLOT
    }

    /// Write the fields for `values` (one per field, in order) at `buf[pos..]` and return the
    /// position after them. Before field `k`, `before(k, buf, pos)` may write a fixed text (and
    /// returns the position after it); `buf` must hold [`Fields::room`] bytes from `pos` and
    /// what `before` writes.
    #[inline]
    pub(crate) fn write<D: Dst + ?Sized>(
        &mut self,
        values: &[u64],
        buf: &mut D,
        mut pos: usize,
        mut before: impl FnMut(usize, &mut D, usize) -> usize,
    ) -> usize {
        debug_assert_eq!(values.len(), self.fields.len());
        if !self.primed {
            // Make every field differ from its text, so that each is formatted now.
            self.primed = true;
            for (f, &v) in self.fields.iter_mut().zip(values) {
                f.prev = !v;
            }
        }
        let lead = self.lead;
        for (k, (f, &v)) in self.fields.iter_mut().zip(values).enumerate() {
            pos = before(k, buf, pos);
            if v != f.prev {
                f.prev = v;
                // The new text goes to the slot and the record at once: copying the slot
                // right after its piecewise stores would wait for them (no store forwarding).
                // The slot's first byte is the lead (or, with none, written over by the value).
                let [head, ..] = f.text;
                buf.put(pos, &[head]);
                f.len = write_value(
                    &mut Both {
                        slot: Win::new(&mut f.text),
                        out: &mut *buf,
                        at: pos,
                    },
                    lead,
                    v,
                    f.shift,
                    f.signed,
                );
            } else {
                // The whole slot: the bytes past the text are written over by what follows.
                buf.put(pos, &f.text);
            }
            pos += f.len;
        }
        pos
    }
}
