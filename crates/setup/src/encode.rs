//! Command-word packing with the hw-spec's bit layout: [`bitpack`] (the reference definition,
//! with bitvec) and [`Encoder`] (shifts and masks, the setup's hot path).

use shadelsi_spec::{Packing, Spec};

/// The command-word bit layout, packed with bitvec: the reference definition of the layout.
/// [`Encoder`] packs with plain shifts and masks (the setup's hot path); the two agree for
/// every valid field (`tests/encoder.rs` checks it, against a third plain packer too).
pub mod bitpack {
    use bitvec::prelude::*;

    /// A header word of a `bus`-bit bus: `fields` (value, width) packed from bit 0 upward,
    /// each value cut to its width, and `op` in the top `op_bits` bits.
    pub fn header(bus: u32, op_bits: u32, op: u32, fields: &[(u64, u32)]) -> u64 {
        let mut w = BitArray::<[u64; 1], Lsb0>::ZERO;
        let mut pos = 0usize;
        for &(v, width) in fields {
            let width = width as usize;
            if width > 0 {
                w[pos..pos + width].store_le(v & shadelsi_spec::mask(width as u32));
            }
            pos += width;
        }
        let bus = bus as usize;
        w[bus - op_bits as usize..bus].store_le(op);
        w[..bus].load_le::<u64>()
    }

    /// The low `width` bits of `raw` as ceil(width / bus) words of a `bus`-bit bus, low word
    /// first.
    pub fn value(bus: u32, raw: i64, width: u32, out: &mut Vec<u64>) {
        let v = raw as u64;
        let bits = &v.view_bits::<Lsb0>()[..width as usize];
        for chunk in bits.chunks(bus as usize) {
            out.push(chunk.load_le::<u64>());
        }
    }
}

/// [`bitpack::header`] with shifts and masks.
#[inline]
fn pack_header(bus: u32, op_bits: u32, op: u32, fields: &[(u64, u32)]) -> u64 {
    assert!(bus <= 64 && op_bits <= bus, "bus layout out of range");
    let mut w = 0u64;
    let mut pos = 0u32;
    for &(v, width) in fields {
        if width > 0 {
            assert!(pos + width <= 64, "header fields exceed 64 bits");
            w |= (v & shadelsi_spec::mask(width)) << pos;
        }
        pos += width;
    }
    let sh = bus - op_bits;
    let om = shadelsi_spec::mask(op_bits);
    w = (w & !(om << sh)) | ((u64::from(op) & om) << sh);
    w & shadelsi_spec::mask(bus)
}

/// [`bitpack::value`] with shifts and masks.
#[inline]
fn pack_value(bus: u32, raw: i64, width: u32, out: &mut Vec<u64>) {
    assert!(width <= 64 && bus > 0, "value layout out of range");
    let v = raw as u64;
    let mut c = 0;
    while c < width {
        let n = bus.min(width - c);
        out.push((v >> c) & shadelsi_spec::mask(n));
        c += bus;
    }
}

/// Packs command words with the hw-spec's bit layout (defined by [`bitpack`]).
#[derive(Debug, Clone)]
pub struct Encoder {
    bus: u32,
    op_bits: u32,
    coord_bits: u32,
    /// TABLE and TABLE_PAIR: opcodes, entry width, address width.
    op_table: u32,
    op_table_pair: u32,
    entry_bits: u32,
    index_bits: u32,
    /// Dense packing (`bus.packing`): the shading commands' values back to back.
    dense: bool,
    /// Stream bits of a header word (all but the opcode).
    header_bits: u32,
    /// The open dense command: its header's index in `words` and the bits used of its last
    /// word.
    stream: Option<(usize, u32)>,
    words: Vec<u64>,
}

impl Encoder {
    pub fn new(spec: &Spec) -> Encoder {
        Encoder {
            bus: spec.bus.width,
            op_bits: spec.bus.opcode_bits,
            coord_bits: spec.frame.coord_bits,
            op_table: spec.opcodes.table,
            op_table_pair: spec.opcodes.table_pair,
            entry_bits: spec.output.table_fixed().width,
            index_bits: spec.output.table_index_bits(),
            dense: spec.bus.packing == Packing::Dense,
            header_bits: spec.header_stream_bits(),
            stream: None,
            words: Vec::new(),
        }
    }
    /// A header word: `fields` (value, width) packed from bit 0 upward, opcode in the top bits.
    pub fn header(&mut self, op: u32, fields: &[(u64, u32)]) {
        let w = pack_header(self.bus, self.op_bits, op, fields);
        self.words.push(w);
    }
    /// The header of a shading command (SPAN, SPAN_NEXT, TRI), whose values follow with
    /// [`Encoder::count`] and [`Encoder::value`] and end with [`Encoder::end_command`]. Dense
    /// packing: the values start in the header's free bits.
    pub fn command(&mut self, op: u32, fields: &[(u64, u32)]) {
        self.end_command();
        self.header(op, fields);
        if self.dense {
            let used = fields.iter().map(|f| f.1).sum();
            self.stream = Some((self.words.len() - 1, used));
        }
    }
    /// A SPAN's pixel count: a data word of its own, or (dense) the stream's next bits.
    pub fn count(&mut self, count: u64, bits: u32) {
        if self.dense {
            self.value(count as i64, bits);
        } else {
            self.header(0, &[(count, bits)]);
        }
    }
    /// The end of a shading command: a dense command ends on a data word (a zero word when
    /// its values all fit in the header).
    pub fn end_command(&mut self) {
        if let Some((h, _)) = self.stream.take() {
            if self.words.len() == h + 1 {
                self.words.push(0);
            }
        }
    }
    /// A register value of `width` bits, as ceil(width / bus) words, low word first; dense, the
    /// open command's next `width` bits.
    pub fn value(&mut self, raw: i64, width: u32) {
        let Some((h, mut pos)) = self.stream else {
            pack_value(self.bus, raw, width, &mut self.words);
            return;
        };
        assert!(width <= 64, "value layout out of range");
        let v = raw as u64;
        let mut done = 0;
        while done < width {
            let last = self.words.len() - 1;
            let cap = if last == h {
                self.header_bits
            } else {
                self.bus
            };
            if pos == cap {
                self.words.push(0);
                pos = 0;
                continue;
            }
            let n = (cap - pos).min(width - done);
            self.words[last] |= ((v >> done) & shadelsi_spec::mask(n)) << pos;
            pos += n;
            done += n;
        }
        self.stream = Some((h, pos));
    }
    /// A whole power table from address 0: TABLE for entry 0 (which sets the table pointer to
    /// 1), then TABLE_PAIR for two entries a word, and TABLE for an odd last entry. 4,097
    /// entries take 2,049 words.
    pub fn power_table(&mut self, table: &[u32]) {
        let Some((first, rest)) = table.split_first() else {
            return;
        };
        let (tw, ib) = (self.entry_bits, self.index_bits);
        self.header(self.op_table, &[(u64::from(*first), tw), (0, ib)]);
        let mut pairs = rest.chunks_exact(2);
        for p in &mut pairs {
            self.header(
                self.op_table_pair,
                &[(u64::from(p[0]), tw), (u64::from(p[1]), tw)],
            );
        }
        if let [e] = pairs.remainder() {
            let last = (table.len() - 1) as u64;
            self.header(self.op_table, &[(u64::from(*e), tw), (last, ib)]);
        }
    }
    /// Header of a two-coordinate command (SPAN: x, y; FRAME: width, height).
    pub fn header_xy(&mut self, op: u32, x: u32, y: u32) {
        let c = self.coord_bits;
        self.header(op, &[(u64::from(x), c), (u64::from(y), c)]);
    }
    /// The words so far (a dense command still open may take more bits of the last).
    pub fn words(&self) -> &[u64] {
        &self.words
    }
    pub fn len(&self) -> usize {
        self.words.len()
    }
    pub fn is_empty(&self) -> bool {
        self.words.is_empty()
    }
    pub fn into_words(self) -> Vec<u64> {
        self.words
    }
    pub(crate) fn reserve(&mut self, n: usize) {
        self.words.reserve(n);
    }
    pub(crate) fn truncate(&mut self, n: usize) {
        // Only between commands: no dense command stays open across a cut.
        self.stream = None;
        self.words.truncate(n);
    }
}
