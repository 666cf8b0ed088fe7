//! The untraced array kernel: many clocks of one span on scalar locals, with the same results
//! as the stage functions of the crate root clock by clock.

use super::{
    output, step_channel, wrap_add, write_pixel, Cfg, Counters, Mem, Pipe, Stage2, Stage3,
    REGS_PER_CHANNEL,
};
use shadelsi_spec::OutputShifts;

include!(concat!(env!("OUT_DIR"), "/builtin_aligned.rs"));

/// `k` clocks of stages 3, 2 and 1 inside one span, on scalar locals: the same arithmetic as
/// [`stage3`], [`stage2`] and [`stage1`] (shared through [`output`], [`write_pixel`] and
/// [`wrap_add`]), with the mode's constants hoisted. Requires that the span and the pixels in
/// the pipeline registers (which may still be the last span's) stay inside the frame, and that
/// the span does not end within the `k` clocks.
///
/// The adder patterns of the built-in modes get their own compiled copy (the masks as
/// constants); any other pattern a spec defines runs the generic copy.
#[inline(always)]
pub(crate) fn span_kernel(
    p: &mut Pipe,
    cfg: &Cfg,
    table: &[u32],
    mem: &mut Mem,
    c: &mut Counters,
    k: u64,
) {
    if k == 0 {
        return;
    }
    let m = cfg.cmodes[p.act.mode as usize];
    let st = m.steps;
    match (m.phases, st[0], st[1]) {
        (1, [0b001, 0], _) => kernel::<false, 0b001, 0, 0, 0>(p, cfg, table, mem, c, k),
        (1, [0b011, 0b011], _) => kernel::<false, 0b011, 0b011, 0, 0>(p, cfg, table, mem, c, k),
        (1, [0b011, 0], _) => kernel::<false, 0b011, 0, 0, 0>(p, cfg, table, mem, c, k),
        (1, [0b111, 0], _) => kernel::<false, 0b111, 0, 0, 0>(p, cfg, table, mem, c, k),
        (2, [0b111, 0], [0, 0b111]) => kernel::<true, 0b111, 0, 0, 0b111>(p, cfg, table, mem, c, k),
        _ => kernel::<false, 0xff, 0xff, 0xff, 0xff>(p, cfg, table, mem, c, k),
    }
}

/// The kernel of [`span_kernel`]. `TWO`: two clock phases; `D0, S0, D1, S1`: the step masks
/// of channels d and s in phases 0 and 1; 0xff means "read them from the mode".
#[inline(always)]
fn kernel<const TWO: bool, const D0: u8, const S0: u8, const D1: u8, const S1: u8>(
    p: &mut Pipe,
    cfg: &Cfg,
    table: &[u32],
    mem: &mut Mem,
    c: &mut Counters,
    k: u64,
) {
    let m = cfg.cmodes[p.act.mode as usize];
    let generic = D0 == 0xff;
    let (sh_d, sh_s, sh_z) = (cfg.reg_sh[0], cfg.reg_sh[REGS_PER_CHANNEL], cfg.z_sh);
    let (y, ambient, specular, dz) = (p.act.y, p.act.ambient, m.specular, p.act.dz);
    let last = if generic { m.phases - 1 } else { u8::from(TWO) };
    let coord = cfg.coord_mask as u32;
    let r = p.act.regs;
    let mut dr = [r[0], r[1], r[2], r[3]];
    let mut sr = [r[4], r[5], r[6], r[7]];
    let (mut x, mut z, mut count, mut ph) = (p.act.x, p.act.z, p.act.count, p.phase);
    let mut q2 = p.s2;
    let mut q3 = p.s3;
    let mut pixels = 0u64;
    // The writer's counters, kept local so that the loop holds them in registers.
    let mut wc = Counters::default();
    let mut left = k;
    while left > 0 {
        // A run of whole pixels, at a state between pixels where the loop's pattern repeats:
        // for two phases, phase 0 with the output stage's register empty; for one phase, any
        // clock (its register holds the last pixel). Each pixel is shaded and written at once
        // instead of a clock later (the writer's order does not matter: the pixels of one span
        // have different addresses), except the pipeline's last one or two, which stay in the
        // pipeline registers as the clock-by-clock loop leaves them.
        let bulk = if TWO {
            ph == 0 && !q2.valid && left >= 4
        } else {
            q2.valid && left >= 2
        };
        if !generic && bulk {
            if q3.valid {
                write_pixel(mem, q3.x, q3.y, q3.zq, q3.pix, &mut wc);
            }
            // Clocks of the run; the pixels the array starts in it; the ones written in it.
            let clocks = if TWO { left & !1 } else { left };
            let started = if TWO { clocks / 2 } else { clocks };
            let direct = if TWO { started - 1 } else { started - 2 };
            if !TWO {
                // The register's pixel: shaded and written now.
                let s = q2;
                let (_, _, pix, zq) = output(cfg, table, s.fd, s.fs, s.z, s.specular, s.ambient);
                write_pixel(mem, s.x, s.y, zq, pix, &mut wc);
            }
            let base = y as usize * mem.w as usize + x as usize;
            let end = base + direct as usize;
            let a = Aligned::new(cfg, ambient);
            let (zrow, frow) = (&mut mem.zbuf[base..end], &mut mem.fb[base..end]);
            let regs = (&mut dr, &mut sr, &mut z, dz);
            let written = match (specular, cfg.aligned_builtin) {
                (true, true) => {
                    run_aligned::<TWO, true, true, D0, S0, D1, S1>(&a, table, zrow, frow, regs)
                }
                (true, false) => {
                    run_aligned::<TWO, true, false, D0, S0, D1, S1>(&a, table, zrow, frow, regs)
                }
                (false, true) => {
                    run_aligned::<TWO, false, true, D0, S0, D1, S1>(&a, table, zrow, frow, regs)
                }
                (false, false) => {
                    run_aligned::<TWO, false, false, D0, S0, D1, S1>(&a, table, zrow, frow, regs)
                }
            };
            wc.pixels_written += written;
            wc.depth_fail += direct - written;
            x = (x + direct as u32) & coord;
            // The run's last pixel (two phases) or last two (one phase): into the output
            // stage's register and on to the writer's, as the clocks leave them.
            let (pix, zq) = {
                let (_, _, pix, zq) = output(cfg, table, dr[0], sr[0], z, specular, ambient);
                (pix, zq)
            };
            q3 = Stage3 {
                valid: true,
                x,
                y,
                zq,
                pix,
            };
            q2 = Stage2 {
                valid: false,
                x,
                y,
                z,
                fd: dr[0],
                fs: sr[0],
                specular,
                ambient,
            };
            step_channel(&mut dr, D0, sh_d);
            step_channel(&mut sr, S0, sh_s);
            if TWO {
                step_channel(&mut dr, D1, sh_d);
                step_channel(&mut sr, S1, sh_s);
            }
            x = (x + 1) & coord;
            z = wrap_add(z, dz, sh_z);
            if !TWO {
                q2.valid = true;
                q2.x = x;
                q2.z = z;
                q2.fd = dr[0];
                q2.fs = sr[0];
                step_channel(&mut dr, D0, sh_d);
                step_channel(&mut sr, S0, sh_s);
                x = (x + 1) & coord;
                z = wrap_add(z, dz, sh_z);
            }
            pixels += started;
            count -= started as u32;
            left -= clocks;
            continue;
        }
        // One clock: the pipeline registers may still hold the last span's pixels, so each
        // carries its own y, mode and ambient (as in the stage functions).
        left -= 1;
        if q3.valid {
            write_pixel(mem, q3.x, q3.y, q3.zq, q3.pix, &mut wc);
        }
        q3.valid = q2.valid;
        if q2.valid {
            let s = q2;
            let (_, _, pix, zq) = output(cfg, table, s.fd, s.fs, s.z, s.specular, s.ambient);
            q3 = Stage3 {
                valid: true,
                x: s.x,
                y: s.y,
                zq,
                pix,
            };
        }
        q2.valid = ph == 0;
        if ph == 0 {
            q2 = Stage2 {
                valid: true,
                x,
                y,
                z,
                fd: dr[0],
                fs: sr[0],
                specular,
                ambient,
            };
            pixels += 1;
        }
        if generic {
            let (md, ms) = (m.steps[ph as usize][0], m.steps[ph as usize][1]);
            step_channel(&mut dr, md, sh_d);
            step_channel(&mut sr, ms, sh_s);
        } else if TWO && ph == 1 {
            step_channel(&mut dr, D1, sh_d);
            step_channel(&mut sr, S1, sh_s);
        } else {
            step_channel(&mut dr, D0, sh_d);
            step_channel(&mut sr, S0, sh_s);
        }
        if ph == last {
            ph = 0;
            x = (x + 1) & coord;
            z = wrap_add(z, dz, sh_z);
            count -= 1;
        } else {
            ph += 1;
        }
    }
    p.act.regs = [dr[0], dr[1], dr[2], dr[3], sr[0], sr[1], sr[2], sr[3]];
    p.act.x = x;
    p.act.z = z;
    p.act.count = count;
    p.phase = ph;
    p.s2 = q2;
    p.s3 = q3;
    c.busy_clocks += k;
    c.pixels += pixels;
    c.pixels_written += wc.pixels_written;
    c.depth_fail += wc.depth_fail;
}

/// The output stage's constants for registers held left-aligned in 64 bits (a register of
/// width w as `value << (64 - w)`): each shift of [`output`] folded into the alignment shift.
#[derive(Debug, Clone, Copy)]
struct Aligned {
    sh_d: u32,
    sh_s: u32,
    sh_z: u32,
    /// [`OutputShifts::aligned`] of the spec.
    k: OutputShifts,
    /// Ambient plus the rounding half.
    base: i64,
}

impl Aligned {
    #[inline(always)]
    fn new(cfg: &Cfg, ambient: u32) -> Aligned {
        Aligned {
            sh_d: cfg.reg_sh[0],
            sh_s: cfg.reg_sh[REGS_PER_CHANNEL],
            sh_z: cfg.z_sh,
            k: cfg.aligned,
            base: ambient as i64 + cfg.aligned.half as i64,
        }
    }

    /// [`output`] of left-aligned f_d, f_s and z: the pixel and the z-buffer key. `SPEC`: the
    /// mode adds the power table's entry. `BUILTIN`: the constants are the built-in spec's
    /// ([`BUILTIN_ALIGNED`], which the caller has checked), compiled in. (`max` then `min`
    /// rather than `clamp`, which would check its bounds' order every pixel.)
    #[inline(always)]
    fn shade<const SPEC: bool, const BUILTIN: bool>(
        &self,
        table: &[u32],
        fd: i64,
        fs: i64,
        z: i64,
    ) -> (u8, u32) {
        let k = if BUILTIN { BUILTIN_ALIGNED } else { self.k };
        // `(fd >> fd_shift).min(tap_max)` when fd is not negative, else 0.
        let tap = (fd >> k.fd_shift).max(0).min(k.tap_max);
        let specv = if SPEC {
            let t = ((fs >> k.fs_shift) + 1) >> 1;
            crate::table_lookup(table, t, k.table_max, k.interp).1
        } else {
            0
        };
        let sum = self.base + tap + ((specv as i64) << k.table_shift);
        let pix = ((sum >> k.out_shift) as u32).min(k.pix_max) as u8;
        let zq = (z >> k.z_shift).max(0).min(k.zq_max) as u32;
        (pix, zq)
    }
}

/// One channel's adders on left-aligned registers, where the adder's wrap at the register's
/// width is the native wrap of 64 bits. The same masks as [`step_channel`].
#[inline(always)]
fn step_aligned(r: &mut [i64; 4], mask: u8) {
    for i in 0..REGS_PER_CHANNEL - 1 {
        if mask & (1 << i) != 0 {
            r[i] = r[i].wrapping_add(r[i + 1]);
        }
    }
}

/// Shade and write one pixel per element of `zrow`/`frow` (the span's next addresses), each
/// as the clocks of one pixel step the registers; returns the pixels that passed the depth
/// test. The registers come in and go out in their normal (sign-extended) form. `BUILTIN`:
/// as in [`Aligned::shade`].
#[inline(always)]
fn run_aligned<
    const TWO: bool,
    const SPEC: bool,
    const BUILTIN: bool,
    const D0: u8,
    const S0: u8,
    const D1: u8,
    const S1: u8,
>(
    a: &Aligned,
    table: &[u32],
    zrow: &mut [u32],
    frow: &mut [u8],
    regs: (&mut [i64; 4], &mut [i64; 4], &mut i64, i64),
) -> u64 {
    let (dr, sr, z, dz) = regs;
    let mut d = dr.map(|v| v << a.sh_d);
    let mut s = sr.map(|v| v << a.sh_s);
    let (mut za, dza) = (*z << a.sh_z, dz << a.sh_z);
    let mut written = 0u64;
    for (zc, fc) in zrow.iter_mut().zip(frow.iter_mut()) {
        let (pix, zq) = a.shade::<SPEC, BUILTIN>(table, d[0], s[0], za);
        if zq >= *zc {
            *zc = zq;
            *fc = pix;
            written += 1;
        }
        step_aligned(&mut d, D0);
        step_aligned(&mut s, S0);
        if TWO {
            step_aligned(&mut d, D1);
            step_aligned(&mut s, S1);
        }
        za = za.wrapping_add(dza);
    }
    *dr = d.map(|v| v >> a.sh_d);
    *sr = s.map(|v| v >> a.sh_s);
    *z = za >> a.sh_z;
    written
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use shadelsi_spec::Spec;

    fn cfg_of(spec: &Spec) -> Cfg {
        crate::Chip::new(spec, 1, 1).cfg
    }

    #[test]
    fn the_built_in_spec_runs_the_kernel_with_its_constants_compiled_in() {
        let spec = Spec::builtin();
        let cfg = cfg_of(&spec);
        assert!(cfg.aligned_builtin);
        assert_eq!(BUILTIN_ALIGNED, spec.output_shifts().aligned(&spec));
        // Another output stage does not.
        let mut other = spec.clone();
        other.output.table_addr_bits -= 1;
        other.validate("test").unwrap();
        assert!(!cfg_of(&other).aligned_builtin);
    }

    proptest! {
        /// The left-aligned output stage equals [`output`] on the sign-extended registers, and
        /// the aligned adder equals [`wrap_add`], at random register widths from 48 bits (wide
        /// enough for the built-in loads) up to 64.
        #[test]
        fn aligned_output_and_adders_equal_the_stage_functions(
            fd in any::<i64>(), fs in any::<i64>(), z in any::<i64>(), dz in any::<i64>(),
            ambient in 0u32..4096, specular in any::<bool>(),
            wd in 48u32..=64, ws in 48u32..=64, wz in 48u32..=64, table in any::<[u32; 8]>(),
        ) {
            let mut spec = Spec::builtin();
            // Other register widths, keeping the fraction bits within them.
            spec.channels.d.width = wd.max(spec.channels.d.frac + 1);
            spec.channels.s.width = ws.max(spec.channels.s.frac + 1);
            spec.depth.width = wz.max(spec.depth.frac + 1);
            prop_assume!(spec.validate("test").is_ok());
            let cfg = cfg_of(&spec);
            let table: Vec<u32> = (0..=cfg.out.table_max as usize).map(|i| table[i % 8] & 0xff).collect();
            let (sd, ss, sz) = (cfg.reg_sh[0], cfg.reg_sh[REGS_PER_CHANNEL], cfg.z_sh);
            // Registers as the datapath holds them: sign-extended at their widths.
            let (fd, fs, z) = ((fd << sd) >> sd, (fs << ss) >> ss, (z << sz) >> sz);
            let a = Aligned::new(&cfg, ambient);
            let (_, _, pix, zq) = output(&cfg, &table, fd, fs, z, specular, ambient);
            let shade = if specular {
                Aligned::shade::<true, false>
            } else {
                Aligned::shade::<false, false>
            };
            prop_assert_eq!(shade(&a, &table, fd << sd, fs << ss, z << sz), (pix, zq));
            // With the built-in spec's constants compiled in (where they are this spec's).
            if cfg.aligned_builtin {
                let shade = if specular {
                    Aligned::shade::<true, true>
                } else {
                    Aligned::shade::<false, true>
                };
                prop_assert_eq!(shade(&a, &table, fd << sd, fs << ss, z << sz), (pix, zq));
            }
            let mut r = [fd << sd, fs << sd, 0, 0];
            step_aligned(&mut r, 0b001);
            prop_assert_eq!(r[0] >> sd, wrap_add(fd, (fs << sd) >> sd, sd));
            prop_assert_eq!(((z << sz).wrapping_add(dz << sz)) >> sz, wrap_add(z, dz, sz));
        }
    }
}
