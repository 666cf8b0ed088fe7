//! The output stage: power table, combine, round, saturate. Stage 2 of the pixel pipeline.

use crate::chip::Cfg;
use crate::state::{Pipe, Stage3};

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
        idx = t.clamp(0, cfg.out.table_max) as u32;
        specv = table[idx as usize];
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
