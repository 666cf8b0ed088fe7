//! The output stage: power table, combine, round, saturate. Stage 2 of the pixel pipeline.

use crate::chip::Cfg;
use crate::state::{Pipe, Stage3};
#[cfg(doc)]
use shadelsi_spec::OutputShifts;

/// The output stage's arithmetic: table address, table entry, pixel and z-buffer key
/// ([`OutputShifts`]'s methods, which the setup's pixel prediction shares).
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
    let (idx, specv, pix) = cfg.out.shade(table, ambient, fd, fs, specular);
    (idx, specv, pix, cfg.out.zbuf_key(z))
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
