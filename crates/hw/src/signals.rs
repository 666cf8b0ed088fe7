//! The per-clock snapshot: the signal list (names as in hw-spec/README.md, widths from the
//! spec) and the code that fills it from the chip's state.

use crate::{err, words_left_bits, Chip, Dec, NREGS};
use shadelsi_spec::{RegId, Spec};

/// One signal of the snapshot.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Signal {
    /// Dotted hierarchical name, e.g. `array.d.f`; all but the last part are scopes.
    pub name: String,
    /// Width in bits.
    pub width: u32,
    /// True for two's-complement registers (values are stored masked to `width`).
    pub signed: bool,
}

/// Indices of the signals in the snapshot, in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(usize)]
pub enum SignalId {
    BusValid,
    BusData,
    BusReady,
    BusEos,
    FifoLevel,
    DecBusy,
    DecLeft,
    DecPop,
    DecQueued,
    DecErrors,
    DecTptr,
    ArrayActive,
    ArrayMode,
    ArrayPhase,
    /// First of the eight array registers (d.f, d.d1, d.d2, d.d3, s.f, ... s.d3).
    ArrayReg0,
    SpanX = SignalId::ArrayReg0 as usize + NREGS,
    SpanY,
    SpanCount,
    SpanZ,
    SpanDz,
    OutValid,
    OutX,
    OutY,
    OutIdx,
    OutSpec,
    OutPix,
    WrValid,
    WrX,
    WrY,
    WrZ,
    WrPix,
    WrPass,
    Count,
}

pub(crate) fn build(spec: &Spec) -> Vec<Signal> {
    let s = |name: &str, width: u32| Signal {
        name: name.to_string(),
        width,
        signed: false,
    };
    let c = spec.frame.coord_bits;
    let o = &spec.output;
    let mut v = vec![
        s("bus.valid", 1),
        s("bus.data", spec.bus.width),
        s("bus.ready", 1),
        s("bus.eos", 1),
        s("fifo.level", spec.fifo_level_bits()),
        s("dec.busy", 1),
        s("dec.left", words_left_bits(spec)),
        s("dec.pop", 1),
        s("dec.queued", spec.span_queue_bits()),
        s("dec.errors", err::BITS),
        s("dec.tptr", o.table_index_bits()),
        s("array.active", 1),
        s("array.mode", spec.bus.mode_bits),
        s("array.phase", 1),
    ];
    for i in 0..NREGS {
        let r = RegId::from_flat(i);
        let f = spec.channel(r.chan);
        v.push(Signal {
            name: format!("array.{}", r.name()),
            width: f.width,
            signed: f.signed,
        });
    }
    let dz = spec.depth.fixed();
    v.extend([
        s("span.x", c),
        s("span.y", c),
        s("span.count", spec.frame.count_bits),
        Signal {
            name: "span.z".into(),
            width: dz.width,
            signed: dz.signed,
        },
        Signal {
            name: "span.dz".into(),
            width: dz.width,
            signed: dz.signed,
        },
        s("out.valid", 1),
        s("out.x", c),
        s("out.y", c),
        s("out.idx", o.table_index_bits()),
        s("out.spec", o.table_fixed().width),
        s("out.pix", o.pixel_bits),
        s("wr.valid", 1),
        s("wr.x", c),
        s("wr.y", c),
        s("wr.z", spec.depth.zbuf_bits),
        s("wr.pix", o.pixel_bits),
        s("wr.pass", 1),
    ]);
    assert_eq!(v.len(), SignalId::Count as usize);
    v
}

/// Signals in a snapshot.
pub(crate) const NSIG: usize = SignalId::Count as usize;

/// One clock's snapshot, indexed by [`SignalId`].
pub(crate) type Snapshot = [u64; NSIG];

/// The signals `first..=last` as a [`crate::Probe::wanted`] set.
const fn span(first: SignalId, last: SignalId) -> u64 {
    (u64::MAX >> (63 - last as u32)) & (u64::MAX << first as u32)
}

/// Every signal.
pub(crate) const ALL: u64 = span(SignalId::BusValid, SignalId::WrPass);
/// The groups the snapshot is captured in: a probe that wants none of a group's signals
/// costs no capture of it. Each group is one block's signals, in the list's order.
const BUS: u64 = span(SignalId::BusValid, SignalId::BusEos);
pub(crate) const FRONT: u64 = span(SignalId::FifoLevel, SignalId::DecTptr);
const ARRAY: u64 = span(SignalId::ArrayActive, SignalId::SpanDz);
const OUT: u64 = span(SignalId::OutValid, SignalId::OutPix);
const WR: u64 = span(SignalId::WrValid, SignalId::WrPass);
const _: () = assert!(NSIG <= 64 && BUS | FRONT | ARRAY | OUT | WR == ALL);

/// Registered state at the start of the clock, of the groups `want` touches.
#[inline(always)]
pub(crate) fn capture_state(chip: &Chip, out: &mut Snapshot, want: u64) {
    use SignalId as S;
    if want & FRONT != 0 {
        out[S::FifoLevel as usize] = chip.fifo_len as u64;
        let (busy, left) = match chip.dec {
            Dec::Idle => (0, 0),
            Dec::Span { pos, end } | Dec::Tri { pos, end } => (1, (end - pos) as usize),
        };
        out[S::DecBusy as usize] = busy;
        out[S::DecLeft as usize] = left as u64;
        out[S::DecQueued as usize] = chip.q_len as u64;
        out[S::DecErrors as usize] = chip.status.errors as u64;
        out[S::DecTptr as usize] = chip.tptr as u64;
    }
    if want & ARRAY != 0 {
        out[S::ArrayActive as usize] = chip.p.active as u64;
        out[S::ArrayMode as usize] = chip.p.act.mode as u64;
        out[S::ArrayPhase as usize] = chip.p.phase as u64;
        for i in 0..NREGS {
            out[S::ArrayReg0 as usize + i] = chip.p.act.regs[i] as u64 & chip.reg_masks[i];
        }
        out[S::SpanX as usize] = chip.p.act.x as u64;
        out[S::SpanY as usize] = chip.p.act.y as u64;
        out[S::SpanCount as usize] = chip.p.act.count as u64;
        out[S::SpanZ as usize] = chip.p.act.z as u64 & chip.z_mask;
        out[S::SpanDz as usize] = chip.p.act.dz as u64 & chip.z_mask;
    }
    if want & OUT != 0 {
        let s2 = &chip.p.s2;
        out[S::OutValid as usize] = s2.valid as u64;
        out[S::OutX as usize] = s2.x as u64;
        out[S::OutY as usize] = s2.y as u64;
    }
    if want & WR != 0 {
        let s3 = &chip.p.s3;
        out[S::WrValid as usize] = s3.valid as u64;
        out[S::WrX as usize] = s3.x as u64;
        out[S::WrY as usize] = s3.y as u64;
        out[S::WrZ as usize] = s3.zq as u64;
        out[S::WrPix as usize] = s3.pix as u64;
    }
}

/// Inputs and combinational outputs of the clock just stepped, of the groups `want` touches.
#[inline(always)]
pub(crate) fn capture_comb(chip: &Chip, out: &mut Snapshot, want: u64) {
    use SignalId as S;
    let c = &chip.comb;
    if want & BUS != 0 {
        out[S::BusValid as usize] = c.bus.valid as u64;
        out[S::BusData as usize] = if c.bus.valid {
            c.bus.data & chip.bus_mask
        } else {
            0
        };
        out[S::BusReady as usize] = c.ready as u64;
        out[S::BusEos as usize] = c.bus.eos as u64;
    }
    if want & FRONT != 0 {
        out[S::DecPop as usize] = c.pop as u64;
    }
    if want & OUT != 0 {
        out[S::OutIdx as usize] = c.idx as u64;
        out[S::OutSpec as usize] = c.spec as u64;
        out[S::OutPix as usize] = c.pix as u64;
    }
    if want & WR != 0 {
        out[S::WrPass as usize] = c.pass as u64;
    }
}
