//! The array: the forward-difference adders and the span unit (x, z and the pixel count of the
//! active span). Stage 1 of the pixel pipeline.

use crate::chip::Cfg;
use crate::state::{Counters, Pipe, Stage2};
use shadelsi_spec::{Mode, CHANNELS, MAX_MODES, MAX_PHASES, REGS_PER_CHANNEL};

/// A mode compiled for the hot loop.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct CMode {
    pub(crate) defined: bool,
    pub(crate) phases: u8,
    /// Per phase and channel: the bit mask of registers (f = bit 0 .. D2 = bit 2) that take
    /// their next difference: the spec's adder list of the phase (which allows only
    /// `r += next(r)` within one channel, each register at most once a phase).
    pub(crate) steps: [[u8; CHANNELS]; MAX_PHASES],
    pub(crate) specular: bool,
}

/// The mode table as the array uses it, by mode code.
pub(crate) fn compile_modes(modes: &[Mode]) -> [CMode; MAX_MODES] {
    let mut cmodes = [CMode::default(); MAX_MODES];
    for m in modes {
        let c = &mut cmodes[m.code as usize];
        c.defined = true;
        c.phases = m.phases.len() as u8;
        c.specular = m.specular_table;
        for (pi, p) in m.phases.iter().enumerate() {
            for (d, _) in p {
                c.steps[pi][d.chan as usize] |= 1 << d.idx;
            }
        }
    }
    cmodes
}

/// Stage 1 with a span in the array: the adders and the span unit.
#[inline(always)]
pub(crate) fn stage1(p: &mut Pipe, cfg: &Cfg, c: &mut Counters) {
    c.busy_clocks += 1;
    let m = &cfg.cmodes[p.act.mode as usize];
    let ph = p.phase as usize;
    if ph == 0 {
        p.s2 = Stage2 {
            valid: true,
            x: p.act.x,
            y: p.act.y,
            z: p.act.z,
            fd: p.act.regs[0],
            fs: p.act.regs[REGS_PER_CHANNEL],
            specular: m.specular,
            ambient: p.act.ambient,
        };
        c.pixels += 1;
    } else {
        p.s2.valid = false;
    }
    // All adders read the old register values and write on the same edge: stepping each
    // channel from f upward reads every addend before it is overwritten.
    let (d, s) = p.act.regs.split_at_mut(REGS_PER_CHANNEL);
    step_channel(d, m.steps[ph][0], cfg.reg_sh[0]);
    step_channel(s, m.steps[ph][1], cfg.reg_sh[REGS_PER_CHANNEL]);
    if ph + 1 == m.phases as usize {
        p.phase = 0;
        p.act.x = (p.act.x + 1) & cfg.coord_mask as u32;
        p.act.z = wrap_add(p.act.z, p.act.dz, cfg.z_sh);
        p.act.count -= 1;
        if p.act.count == 0 {
            p.active = false;
        }
    } else {
        p.phase += 1;
    }
}

/// One channel's adders: `r[i] += r[i + 1]` for every bit i of `mask`, old values on the
/// right-hand side (ascending order makes the in-place update read them before they change).
#[inline(always)]
pub(crate) fn step_channel(r: &mut [i64], mask: u8, sh: u32) {
    match mask {
        0 => {}
        0b001 => r[0] = wrap_add(r[0], r[1], sh),
        0b011 => {
            r[0] = wrap_add(r[0], r[1], sh);
            r[1] = wrap_add(r[1], r[2], sh);
        }
        0b111 => {
            r[0] = wrap_add(r[0], r[1], sh);
            r[1] = wrap_add(r[1], r[2], sh);
            r[2] = wrap_add(r[2], r[3], sh);
        }
        _ => {
            for i in 0..REGS_PER_CHANNEL - 1 {
                if mask & (1 << i) != 0 {
                    r[i] = wrap_add(r[i], r[i + 1], sh);
                }
            }
        }
    }
}

/// One adder of the array: two's-complement sum of two registers at width `64 - sh`, wrapping
/// (the carry out of the top bit is dropped). `sh` is `64 - width`.
#[inline(always)]
pub fn wrap_add(a: i64, b: i64, sh: u32) -> i64 {
    (a.wrapping_add(b) << sh) >> sh
}
