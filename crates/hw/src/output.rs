//! The output stage: power table, combine, round, saturate. Stage 2 of the pixel pipeline.

use crate::chip::Cfg;
use crate::state::{Pipe, Stage3};

/// The power table at address `t` (N.H at `interp` fraction bits below the table's
/// `table_max` = 2^table_addr_bits steps, rounded): clamped to 0..=table_max << interp, the
/// entry at `i = t >> interp` interpolated toward entry i + 1 by the weight `w = t mod
/// 2^interp`, `e_i + round_half_up((e_(i+1) - e_i) w / 2^interp)` (the two entries are in the
/// table's two banks, read in the same clock). Returns (i, the entry).
#[inline(always)]
pub(crate) fn table_lookup(table: &[u32], t: i64, table_max: i64, interp: u32) -> (u32, u32) {
    let t = t.max(0).min(table_max << interp);
    let i = (t >> interp) as usize;
    let e0 = table[i];
    if interp == 0 {
        return (i as u32, e0);
    }
    let w = t & ((1 << interp) - 1);
    if w == 0 {
        return (i as u32, e0);
    }
    let e1 = table[i + 1] as i64;
    let d = ((e1 - e0 as i64) * w + (1 << (interp - 1))) >> interp;
    (i as u32, (e0 as i64 + d) as u32)
}

/// The output stage's arithmetic: table address, table entry, pixel and z-buffer key.
#[inline(always)]
pub(crate) fn output(
    cfg: &Cfg,
    table: &[u32],
    fd: i64,
    fs: i64,
    z: i64,
    specular: bool,
    ambient: u32,
) -> (u32, u32, u8, u32) {
    let tap = if fd < 0 {
        0
    } else {
        (fd >> cfg.out.fd_shift).min(cfg.out.tap_max)
    };
    let (mut idx, mut specv) = (0u32, 0u32);
    if specular {
        let t = ((fs >> cfg.out.fs_shift) + 1) >> 1;
        (idx, specv) = table_lookup(table, t, cfg.out.table_max, cfg.out.interp);
    }
    let sum = ambient as i64 + tap + ((specv as i64) << cfg.out.table_shift);
    let pix =
        (((sum + cfg.out.half as i64) >> cfg.out.out_shift) as u32).min(cfg.out.pix_max) as u8;
    let zq = (z >> cfg.out.z_shift).clamp(0, cfg.out.zq_max) as u32;
    (idx, specv, pix, zq)
}

/// Stage 2: output stage (power table, combine, round, saturate). Returns the table address,
/// the table entry and the pixel (for the probe).
#[inline(always)]
pub(crate) fn stage2(p: &mut Pipe, cfg: &Cfg, table: &[u32]) -> (u32, u32, u8) {
    if !p.s2.valid {
        p.s3.valid = false;
        return (0, 0, 0);
    }
    let s = p.s2;
    let (idx, specv, pix, zq) = output(cfg, table, s.fd, s.fs, s.z, s.specular, s.ambient);
    p.s3 = Stage3 {
        valid: true,
        x: s.x,
        y: s.y,
        zq,
        pix,
    };
    (idx, specv, pix)
}
