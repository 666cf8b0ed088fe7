//! The untraced array kernel: many clocks of one span on scalar locals, with the same results
//! as the stage functions of the clock (`array`, `output`, `writer`) clock by clock.

use crate::array::step_channel;
use crate::chip::Cfg;
use crate::output::output;
use crate::state::{Counters, Pipe, Stage2, Stage3};
use crate::writer::{write_pixel, Mem};
use shadelsi_spec::{step_registers, wrap_add, OutputShifts, REGS_PER_CHANNEL};

include!(concat!(env!("OUT_DIR"), "/builtin_aligned.rs"));

/// `k` clocks of stages 3, 2 and 1 inside one span, on scalar locals: the same arithmetic as
/// [`stage3`], [`stage2`] and [`stage1`] (shared through [`output`], [`write_pixel`] and
/// [`wrap_add`]), with the mode's constants hoisted. Requires that the span and the pixels in
/// the pipeline registers (which may still be the last span's) stay inside the frame, and that
/// the span does not end within the `k` clocks.
///
/// The adder patterns of the built-in modes get their own compiled copy (the masks as
/// constants); for any other pattern a spec defines this returns false having done nothing,
/// and the caller steps the clock's stage functions instead (no generic copy to keep equal).
#[inline(always)]
pub(crate) fn span_kernel(
    p: &mut Pipe,
    cfg: &Cfg,
    table: &[u32],
    mem: &mut Mem,
    c: &mut Counters,
    k: u64,
) -> bool {
    let m = cfg.cmodes[p.act.mode as usize];
    let st = m.steps;
    match (m.phases, st[0], st[1]) {
        (1, [0b001, 0], _) => kernel::<false, 0b001, 0, 0, 0>(p, cfg, table, mem, c, k),
        (1, [0b011, 0b011], _) => kernel::<false, 0b011, 0b011, 0, 0>(p, cfg, table, mem, c, k),
        (1, [0b011, 0], _) => kernel::<false, 0b011, 0, 0, 0>(p, cfg, table, mem, c, k),
        (1, [0b111, 0], _) => kernel::<false, 0b111, 0, 0, 0>(p, cfg, table, mem, c, k),
        (2, [0b111, 0], [0, 0b111]) => kernel::<true, 0b111, 0, 0, 0b111>(p, cfg, table, mem, c, k),
        _ => return false,
    }
    true
}

/// The kernel of [`span_kernel`]. `TWO`: two clock phases; `D0, S0, D1, S1`: the step masks
/// of channels d and s in phases 0 and 1.
#[inline(always)]
fn kernel<const TWO: bool, const D0: u8, const S0: u8, const D1: u8, const S1: u8>(
    p: &mut Pipe,
    cfg: &Cfg,
    table: &[u32],
    mem: &mut Mem,
    c: &mut Counters,
    k: u64,
) {
    let r = p.act.regs;
    let mut l = Local {
        span: Span {
            y: p.act.y,
            ambient: p.act.ambient,
            specular: cfg.cmodes[p.act.mode as usize].specular,
            dz: p.act.dz,
        },
        dr: [r[0], r[1], r[2], r[3]],
        sr: [r[4], r[5], r[6], r[7]],
        x: p.act.x,
        z: p.act.z,
        count: p.act.count,
        ph: p.phase,
        q2: p.s2,
        q3: p.s3,
        pixels: 0,
        wc: Counters::default(),
    };
    let mut left = k;
    while left > 0 {
        // A run of whole pixels, at a state between pixels where the loop's pattern repeats:
        // for two phases, phase 0 with the output stage's register empty; for one phase, any
        // clock (its register holds the last pixel).
        let bulk = if TWO {
            l.ph == 0 && !l.q2.valid && left >= 4
        } else {
            l.q2.valid && left >= 2
        };
        if bulk {
            left -= l.pixel_run::<TWO, D0, S0, D1, S1>(cfg, table, mem, left);
        } else {
            l.clock::<TWO, D0, S0, D1, S1>(cfg, table, mem);
            left -= 1;
        }
    }
    let (dr, sr) = (l.dr, l.sr);
    p.act.regs = [dr[0], dr[1], dr[2], dr[3], sr[0], sr[1], sr[2], sr[3]];
    p.act.x = l.x;
    p.act.z = l.z;
    p.act.count = l.count;
    p.phase = l.ph;
    p.s2 = l.q2;
    p.s3 = l.q3;
    c.busy_clocks += k;
    c.pixels += l.pixels;
    c.pixels_written += l.wc.pixels_written;
    c.depth_fail += l.wc.depth_fail;
}

/// What stays fixed over one span.
#[derive(Clone, Copy)]
struct Span {
    y: u32,
    ambient: u32,
    specular: bool,
    dz: i64,
}

/// The span's registers and the two pipeline registers as the kernel's locals (the loop keeps
/// them, and the writer's counters, in machine registers).
struct Local {
    span: Span,
    dr: [i64; 4],
    sr: [i64; 4],
    x: u32,
    z: i64,
    count: u32,
    ph: u8,
    q2: Stage2,
    q3: Stage3,
    pixels: u64,
    wc: Counters,
}

impl Local {
    /// The adders of phase `ph` and, after a pixel's last phase, the span unit's step.
    #[inline(always)]
    fn step<const TWO: bool, const D0: u8, const S0: u8, const D1: u8, const S1: u8>(
        &mut self,
        cfg: &Cfg,
    ) {
        let (sh_d, sh_s) = (cfg.reg_sh[0], cfg.reg_sh[REGS_PER_CHANNEL]);
        if TWO && self.ph == 1 {
            step_channel(&mut self.dr, D1, sh_d);
            step_channel(&mut self.sr, S1, sh_s);
        } else {
            step_channel(&mut self.dr, D0, sh_d);
            step_channel(&mut self.sr, S0, sh_s);
        }
        if self.ph == u8::from(TWO) {
            self.ph = 0;
            self.x = (self.x + 1) & cfg.coord_mask as u32;
            self.z = wrap_add(self.z, self.span.dz, cfg.z_sh);
            self.count -= 1;
        } else {
            self.ph += 1;
        }
    }

    /// One clock of the writer, the output stage and the array. The pipeline registers may
    /// still hold the last span's pixels, so each carries its own y, mode and ambient (as in
    /// the stage functions).
    #[inline(always)]
    fn clock<const TWO: bool, const D0: u8, const S0: u8, const D1: u8, const S1: u8>(
        &mut self,
        cfg: &Cfg,
        table: &[u32],
        mem: &mut Mem,
    ) {
        let q3 = self.q3;
        if q3.valid {
            write_pixel(mem, q3.x, q3.y, q3.zq, q3.pix, &mut self.wc);
        }
        self.q3.valid = self.q2.valid;
        if self.q2.valid {
            let s = self.q2;
            let (_, _, pix, zq) = output(cfg, table, s.fd, s.fs, s.z, s.specular, s.ambient);
            self.q3 = Stage3 {
                valid: true,
                x: s.x,
                y: s.y,
                zq,
                pix,
            };
        }
        self.q2.valid = self.ph == 0;
        if self.ph == 0 {
            self.q2 = self.stage2(true);
            self.pixels += 1;
        }
        self.step::<TWO, D0, S0, D1, S1>(cfg);
    }

    /// The output stage's register holding the array's current pixel.
    #[inline(always)]
    fn stage2(&self, valid: bool) -> Stage2 {
        Stage2 {
            valid,
            x: self.x,
            y: self.span.y,
            z: self.z,
            fd: self.dr[0],
            fs: self.sr[0],
            specular: self.span.specular,
            ambient: self.span.ambient,
        }
    }

    /// A run of whole pixels over up to `left` clocks, from a state where the loop's pattern
    /// repeats; returns the clocks run. Each pixel is shaded and written at once instead of a
    /// clock later (the writer's order does not matter: the pixels of one span have different
    /// addresses), except the pipeline's last one or two, which stay in the pipeline registers
    /// as the clock-by-clock loop leaves them.
    #[inline(always)]
    fn pixel_run<const TWO: bool, const D0: u8, const S0: u8, const D1: u8, const S1: u8>(
        &mut self,
        cfg: &Cfg,
        table: &[u32],
        mem: &mut Mem,
        left: u64,
    ) -> u64 {
        let q3 = self.q3;
        if q3.valid {
            write_pixel(mem, q3.x, q3.y, q3.zq, q3.pix, &mut self.wc);
        }
        // Clocks of the run; the pixels the array starts in it; the ones written in it.
        let clocks = if TWO { left & !1 } else { left };
        let started = if TWO { clocks / 2 } else { clocks };
        let direct = if TWO { started - 1 } else { started - 2 };
        if !TWO {
            // The register's pixel: shaded and written now.
            let s = self.q2;
            let (_, _, pix, zq) = output(cfg, table, s.fd, s.fs, s.z, s.specular, s.ambient);
            write_pixel(mem, s.x, s.y, zq, pix, &mut self.wc);
        }
        let sp = self.span;
        let base = sp.y as usize * mem.w as usize + self.x as usize;
        let end = base + direct as usize;
        let a = Aligned::new(cfg, sp.ambient);
        let (zrow, frow) = (&mut mem.zbuf[base..end], &mut mem.fb[base..end]);
        let regs = (&mut self.dr, &mut self.sr, &mut self.z, sp.dz);
        let written = match (sp.specular, cfg.aligned_builtin) {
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
        self.wc.pixels_written += written;
        self.wc.depth_fail += direct - written;
        self.x = (self.x + direct as u32) & cfg.coord_mask as u32;
        // The run's last pixel (two phases) or last two (one phase): into the output stage's
        // register and on to the writer's, as the clocks leave them.
        let (_, _, pix, zq) = output(
            cfg,
            table,
            self.dr[0],
            self.sr[0],
            self.z,
            sp.specular,
            sp.ambient,
        );
        self.q3 = Stage3 {
            valid: true,
            x: self.x,
            y: sp.y,
            zq,
            pix,
        };
        self.q2 = self.stage2(false);
        // The array's clocks of that pixel (two phases: both; one phase: its one, then the
        // next pixel's into the output stage's register).
        let (sh_d, sh_s, coord) = (cfg.reg_sh[0], cfg.reg_sh[REGS_PER_CHANNEL], cfg.coord_mask);
        step_channel(&mut self.dr, D0, sh_d);
        step_channel(&mut self.sr, S0, sh_s);
        if TWO {
            step_channel(&mut self.dr, D1, sh_d);
            step_channel(&mut self.sr, S1, sh_s);
        }
        self.x = (self.x + 1) & coord as u32;
        self.z = wrap_add(self.z, sp.dz, cfg.z_sh);
        if !TWO {
            self.q2 = self.stage2(true);
            step_channel(&mut self.dr, D0, sh_d);
            step_channel(&mut self.sr, S0, sh_s);
            self.x = (self.x + 1) & coord as u32;
            self.z = wrap_add(self.z, sp.dz, cfg.z_sh);
        }
        self.pixels += started;
        self.count -= started as u32;
        clocks
    }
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
            base: cfg.aligned.pixel_base(ambient),
        }
    }

    /// [`output`] of left-aligned f_d, f_s and z: the pixel and the z-buffer key. `SPEC`: the
    /// mode adds the power table's entry. `BUILTIN`: the constants are the built-in spec's
    /// ([`BUILTIN_ALIGNED`], which the caller has checked), compiled in.
    #[inline(always)]
    fn shade<const SPEC: bool, const BUILTIN: bool>(
        &self,
        table: &[u32],
        fd: i64,
        fs: i64,
        z: i64,
    ) -> (u8, u32) {
        let k = if BUILTIN { BUILTIN_ALIGNED } else { self.k };
        let specv = if SPEC {
            k.table_entry(table, k.table_address(fs)).1
        } else {
            0
        };
        let pix = k.pixel(self.base, k.diffuse_tap(fd), specv);
        let zq = k.zbuf_key(z);
        (pix, zq)
    }
}

/// One channel's adders on left-aligned registers, where the adder's wrap at the register's
/// width is the native wrap of 64 bits. The same masks as [`step_channel`].
#[inline(always)]
fn step_aligned(r: &mut [i64; 4], mask: u8) {
    step_registers(r, mask, 0);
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
