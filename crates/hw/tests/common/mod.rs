//! A minimal command encoder for the model's tests, written from the hw-spec prose
//! (independently of the setup crate's bitvec encoder).
#![allow(dead_code)]

use shadelsi_spec::{Load, Mode, RegId, Spec};

pub struct Enc<'a> {
    pub spec: &'a Spec,
    pub words: Vec<u64>,
}

impl<'a> Enc<'a> {
    pub fn new(spec: &'a Spec) -> Self {
        Enc {
            spec,
            words: vec![],
        }
    }
    fn op(&self, op: u32) -> u64 {
        u64::from(op) << (self.spec.bus.width - self.spec.bus.opcode_bits)
    }
    pub fn raw(&mut self, w: u64) -> &mut Self {
        self.words.push(w);
        self
    }
    pub fn frame(&mut self, w: u32, h: u32) -> &mut Self {
        let c = self.spec.frame.coord_bits;
        let v = self.op(self.spec.opcodes.frame) | u64::from(h) << c | u64::from(w);
        self.raw(v)
    }
    pub fn mode(&mut self, code: u32) -> &mut Self {
        let v = self.op(self.spec.opcodes.mode) | u64::from(code);
        self.raw(v)
    }
    pub fn ambient(&mut self, a: u32) -> &mut Self {
        let v = self.op(self.spec.opcodes.ambient) | u64::from(a);
        self.raw(v)
    }
    pub fn table(&mut self, addr: u32, data: u32) -> &mut Self {
        let tw = self.spec.output.table_fixed().width;
        let v = self.op(self.spec.opcodes.table) | u64::from(addr) << tw | u64::from(data);
        self.raw(v)
    }
    /// TABLE_PAIR: `lo` at the table pointer, `hi` at the next address.
    pub fn table_pair(&mut self, lo: u32, hi: u32) -> &mut Self {
        let tw = self.spec.output.table_fixed().width;
        let v = self.op(self.spec.opcodes.table_pair) | u64::from(hi) << tw | u64::from(lo);
        self.raw(v)
    }
    pub fn value(&mut self, v: i64, width: u32) -> &mut Self {
        let bw = self.spec.bus.width;
        let n = width.div_ceil(bw);
        let u = (v as u64) & shadelsi_spec::mask(width);
        for k in 0..n {
            let sh = k * bw;
            self.words.push((u >> sh) & shadelsi_spec::mask(bw));
        }
        self
    }
    /// A register value as a load carries it: its top `load.carried.width` bits. The low bits
    /// must be zero (use [`Enc::loadable`]).
    pub fn load(&mut self, v: i64, load: Load) -> &mut Self {
        assert_eq!(
            v & ((1i64 << load.shift) - 1),
            0,
            "low bits of a loaded value must be zero"
        );
        self.value(v >> load.shift, load.carried.width)
    }
    /// TRI: header, dz, then the mode's triangle registers (values by flat register index).
    pub fn tri(&mut self, mode: &Mode, dz: i64, regs: &[i64; 8]) -> &mut Self {
        let h = self.op(self.spec.opcodes.tri);
        self.raw(h);
        self.load(dz, self.spec.load_dz());
        for r in &mode.tri_regs {
            self.load(regs[r.flat()], self.spec.load_of(*r));
        }
        self
    }
    /// SPAN: header (y, x), count, z, then the mode's span registers.
    pub fn span(
        &mut self,
        mode: &Mode,
        x: u32,
        y: u32,
        count: u32,
        z: i64,
        regs: &[i64; 8],
    ) -> &mut Self {
        let c = self.spec.frame.coord_bits;
        let h = self.op(self.spec.opcodes.span) | u64::from(y) << c | u64::from(x);
        self.raw(h);
        self.raw(u64::from(count));
        self.load(z, self.spec.load_z());
        for r in &mode.span_regs {
            self.load(regs[r.flat()], self.spec.load_of(*r));
        }
        self
    }
    /// SPAN_NEXT: header [coord_bits-1:0] x, then count; y is the last SPAN's plus one.
    pub fn span_next(
        &mut self,
        mode: &Mode,
        x: u32,
        count: u32,
        z: i64,
        regs: &[i64; 8],
    ) -> &mut Self {
        let c = self.spec.frame.coord_bits;
        let h = self.op(self.spec.opcodes.span_next) | u64::from(count) << c | u64::from(x);
        self.raw(h);
        self.load(z, self.spec.load_z());
        for r in &mode.span_regs {
            self.load(regs[r.flat()], self.spec.load_of(*r));
        }
        self
    }
}

/// Register values as the loads can carry them: round each to its load's precision.
pub fn loadable(spec: &Spec, regs: [f64; 8]) -> [i64; 8] {
    let mut out = [0; 8];
    for (i, o) in out.iter_mut().enumerate() {
        let ld = spec.load_of(RegId::from_flat(i));
        *o = ld.to_register(ld.quantize(regs[i]));
    }
    out
}

/// A depth value as the z load carries it.
pub fn loadable_z(spec: &Spec, z: f64) -> i64 {
    let ld = spec.load_z();
    ld.to_register(ld.quantize(z))
}

/// A depth step as the dz load carries it.
pub fn loadable_dz(spec: &Spec, dz: f64) -> i64 {
    let ld = spec.load_dz();
    ld.to_register(ld.quantize(dz))
}
