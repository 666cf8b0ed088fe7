//! The chip's depth arithmetic, written out independently of the host setup from the hw-spec's
//! depth rule (hw-spec/README.md, "Span unit and pixel writer"), so that the reference picks
//! the same visible surface as the chip even where two surfaces are within a z-buffer step.
//!
//! Per span of the fill rule (and per piece of at most `frame.max_span` pixels, each re-seeded),
//! starting at pixel x_s of row y: the start value is the depth plane at the pixel centre
//! (x_s + 0.5, y + 0.5) rounded half away from zero to the z load's precision (2^-24), the step
//! is dz/dx rounded to the dz load's precision (2^-40); pixel x_s + k has the register value
//! z_s + k dz (modulo 2^48, the register's width) and the key
//! clamp(floor(z 2^zbuf_bits), 0, 2^zbuf_bits - 1).

use shadelsi_spec::{Fixed, Spec};

/// How depth keys are formed: exactly, or with the chip's per-span fixed point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DepthRule {
    /// `floor(z 2^bits)` of the exact depth at each pixel centre (no span arithmetic).
    Exact { zbuf_bits: u32 },
    /// The chip's arithmetic with the spec's depth formats.
    Chip(ChipDepth),
}

/// The spec's depth formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChipDepth {
    /// The span unit's z register.
    pub reg: Fixed,
    /// Bits the z and dz loads carry (the register's top bits; they wrap there).
    pub z_width: u32,
    pub dz_width: u32,
    pub zbuf_bits: u32,
    /// Longest span; longer rows are sent, and stepped, as pieces.
    pub max_span: u32,
}

impl From<u32> for DepthRule {
    fn from(zbuf_bits: u32) -> DepthRule {
        DepthRule::Exact { zbuf_bits }
    }
}

impl From<&Spec> for DepthRule {
    fn from(spec: &Spec) -> DepthRule {
        let (z, dz) = (spec.load_z(), spec.load_dz());
        DepthRule::Chip(ChipDepth {
            reg: spec.depth.fixed(),
            z_width: z.carried.width,
            dz_width: dz.carried.width,
            zbuf_bits: spec.depth.zbuf_bits,
            max_span: spec.frame.max_span,
        })
    }
}

/// `v` rounded half away from zero at `frac` fraction bits, wrapped to `width` bits; 0 when
/// not finite.
fn round_wrap(v: f64, frac: u32, width: u32, signed: bool) -> i128 {
    let k = (v * (2f64).powi(frac as i32)).round();
    if !k.is_finite() {
        return 0;
    }
    wrap(k as i128, width, signed)
}

/// `v` modulo 2^width, as two's complement when `signed`.
fn wrap(v: i128, width: u32, signed: bool) -> i128 {
    let u = v & ((1i128 << width) - 1);
    if signed && u >> (width - 1) != 0 {
        u - (1i128 << width)
    } else {
        u
    }
}

/// The keys of one row of one triangle: `eval(x)` is the depth plane at screen x on this row,
/// `dzdx` its slope; `out[i - x0]` gets the key of pixel i for i in x0..=x1.
pub fn row_keys(
    rule: DepthRule,
    x0: u32,
    x1: u32,
    eval: impl Fn(f64) -> f64,
    dzdx: f64,
    out: &mut Vec<u32>,
) {
    out.clear();
    match rule {
        DepthRule::Exact { zbuf_bits } => {
            out.extend((x0..=x1).map(|i| exact_key(eval(f64::from(i) + 0.5), zbuf_bits)));
        }
        DepthRule::Chip(c) => {
            let (w, sg) = (c.reg.width, c.reg.signed);
            // A carried value loads into the register's top bits.
            let load = |v: f64, cw: u32| {
                let carried = round_wrap(v, c.reg.frac - (w - cw), cw, sg);
                wrap(carried << (w - cw), w, sg)
            };
            let dz = load(dzdx, c.dz_width);
            let shift = c.reg.frac - c.zbuf_bits;
            let max = (1i128 << c.zbuf_bits) - 1;
            let mut xs = x0;
            while xs <= x1 {
                let last = (xs + c.max_span.max(1) - 1).min(x1);
                let mut z = load(eval(f64::from(xs) + 0.5), c.z_width);
                for _ in xs..=last {
                    out.push((z >> shift).clamp(0, max) as u32);
                    z = wrap(z + dz, w, sg);
                }
                xs = last + 1;
            }
        }
    }
}

/// `clamp(floor(z 2^bits), 0, 2^bits - 1)`, 0 for NaN.
pub fn exact_key(z: f64, zbuf_bits: u32) -> u32 {
    let max = ((1u64 << zbuf_bits) - 1) as f64;
    let q = (z * (2f64).powi(zbuf_bits as i32)).floor();
    if q.is_nan() {
        0
    } else {
        q.clamp(0.0, max) as u32
    }
}
