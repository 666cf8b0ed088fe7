//! A small chip run shared by the tests: a 16x16 frame, mode `linear`, one triangle, two spans.
#![allow(dead_code)]

use shadelsi_hw::{Chip, Probe, Signal};
use shadelsi_spec::{mask, Load, Spec};

pub const MEM: u32 = 16;

pub fn spec() -> Spec {
    Spec::builtin()
}

pub fn chip() -> Chip {
    Chip::new(&spec(), MEM, MEM)
}

/// The command words: FRAME, MODE linear, AMBIENT, TRI (dz, d.d1), two SPANs (count, z, d.f).
/// Register values go as their loads carry them (the top bits the spec's `loads` name).
pub fn words(spec: &Spec) -> Vec<u64> {
    let bw = spec.bus.width;
    let op = |code: u32| u64::from(code) << (bw - spec.bus.opcode_bits);
    let c = spec.frame.coord_bits;
    let value = |out: &mut Vec<u64>, v: i64, width: u32| {
        let u = (v as u64) & mask(width);
        for k in 0..spec.words_for(width) {
            let sh = k * bw;
            out.push(if sh < 64 { (u >> sh) & mask(bw) } else { 0 });
        }
    };
    let load = |out: &mut Vec<u64>, v: f64, ld: Load| value(out, ld.quantize(v), ld.carried.width);
    let linear = spec.mode_by_name("linear").expect("mode linear");
    assert_eq!(linear.tri_regs.len(), 1);
    assert_eq!(linear.span_regs.len(), 1);
    let d1 = spec.load_of(linear.tri_regs[0]);
    let f = spec.load_of(linear.span_regs[0]);
    let mut w = vec![
        op(spec.opcodes.frame) | u64::from(MEM) << c | u64::from(MEM),
        op(spec.opcodes.mode) | u64::from(linear.code),
        op(spec.opcodes.ambient) | spec.output.ambient_fixed().quantize(2.0) as u64,
        op(spec.opcodes.tri),
    ];
    load(&mut w, -0.001, spec.load_dz()); // dz
    load(&mut w, -3.25, d1); // d.d1 (negative: exercises signed values)
    for (x, y, n, z0, v) in [(2u64, 3u64, 5u64, 0.5, 40.0), (1, 4, 6, 0.25, 30.5)] {
        w.push(op(spec.opcodes.span) | y << c | x);
        value(&mut w, n as i64, spec.frame.count_bits);
        load(&mut w, z0, spec.load_z());
        load(&mut w, v, f);
    }
    w
}

/// Run the chip over the words with `probe`.
pub fn run<P: Probe>(probe: &mut P) -> shadelsi_hw::RunResult {
    let mut chip = chip();
    let spec = spec();
    let r = shadelsi_hw::run(&mut chip, &words(&spec), probe, Some(10_000));
    assert!(!r.truncated, "the run drains");
    assert_eq!(r.status.errors, 0, "{}", r.status.describe());
    assert_eq!(r.counters.pixels, 11);
    r
}

pub fn signals() -> Vec<Signal> {
    chip().signals().to_vec()
}

/// Records every snapshot.
#[derive(Default)]
pub struct Recorder {
    pub rows: Vec<(u64, Vec<u64>)>,
}

impl Probe for Recorder {
    fn clock(&mut self, clock: u64, values: &[u64]) {
        self.rows.push((clock, values.to_vec()));
    }
}

pub fn record() -> Recorder {
    let mut r = Recorder::default();
    run(&mut r);
    r
}

/// Parse a CSV trace this crate wrote: header names (without `clock`) and rows.
pub fn parse_csv(text: &str) -> (Vec<String>, Vec<(u64, Vec<i128>)>) {
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    assert_eq!(header[0], "clock");
    let rows = lines
        .map(|l| {
            let mut f = l.split(',');
            let c = f.next().unwrap().parse().unwrap();
            (c, f.map(|v| v.parse().unwrap()).collect())
        })
        .collect();
    (header[1..].to_vec(), rows)
}

/// A writer that fails after `left` bytes.
pub struct Failing {
    pub left: usize,
}

impl std::io::Write for Failing {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.left == 0 {
            return Err(std::io::Error::other("disk full"));
        }
        let n = buf.len().min(self.left);
        self.left -= n;
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}
