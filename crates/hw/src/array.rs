//! The array: the forward-difference adders and the span unit (x, z and the pixel count of the
//! active span). Stage 1 of the pixel pipeline.

use crate::chip::Cfg;
use crate::state::{Counters, Pipe, Stage2};
use shadelsi_spec::{
    step_registers, wrap_add, Mode, CHANNELS, MAX_MODES, MAX_PHASES, REGS_PER_CHANNEL,
};

/// A mode compiled for the hot loop.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct CMode {
    pub(crate) defined: bool,
    pub(crate) phases: u8,
    /// Per phase and channel: the bit mask of registers that take their next difference
    /// ([`Mode::step_masks`]).
    pub(crate) steps: [[u8; CHANNELS]; MAX_PHASES],
    pub(crate) specular: bool,
}

/// The mode table as the array uses it, by mode code.
pub(crate) fn compile_modes(modes: &[Mode]) -> [CMode; MAX_MODES] {
    let mut cmodes = [CMode::default(); MAX_MODES];
    for m in modes {
        cmodes[m.code as usize] = CMode {
            defined: true,
            phases: m.phases.len() as u8,
            steps: m.step_masks(),
            specular: m.specular_table,
        };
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

/// One channel's adders ([`step_registers`], which the setup's pixel prediction shares), with
/// the masks of the built-in modes dispatched to their own compiled copies (runtime masks in
/// the clock-by-clock loop).
#[inline(always)]
pub(crate) fn step_channel(r: &mut [i64], mask: u8, sh: u32) {
    match mask {
        0 => {}
        0b001 => step_registers(r, 0b001, sh),
        0b011 => step_registers(r, 0b011, sh),
        0b111 => step_registers(r, 0b111, sh),
        _ => step_registers(r, mask, sh),
    }
}
