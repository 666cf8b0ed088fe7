//! `shadelsi sweep`: vary the fraction bits of one register group and measure what they buy.
//!
//! For each fraction-bit count F the spec is cloned and the group's format edited: `frac = F`
//! and `width = max(old width, integer bits + F + sign)`, so the integer part never shrinks
//! below the shipped spec's (no new overflow) and the register widens only when F needs it.
//! The group's loads (`loads.d`, `loads.s`, or `loads.z` and `loads.dz`: how many top bits of
//! a register a command carries) move with the register: each keeps the number of low bits it
//! drops, but carries at least the integer bits and the sign. So F is the register's fraction
//! bits, and a load that dropped k bits still has F - k. The edited spec is validated like a
//! spec file (an invalid one is reported, not run). Then:
//!
//! * every regression scene (the built-in scenes by default) is set up and run on the model
//!   and compared with the same-method float reference: the largest error in LSB;
//! * the span length at which the 1 LSB bound first breaks is measured directly: for each
//!   length L in 16, 32, ..., 2048 a synthetic scene with one wide screen-space triangle whose
//!   top row is exactly L pixels, with strongly curved normals (76 degrees across the row), is
//!   run on the model and compared; reported is the smallest L whose maximum error exceeds
//!   1 LSB (or "none up to 2048"). For the depth group the error measured on these scenes is
//!   that of the z-buffer instead: the largest |model - reference| of the stored depth in
//!   z-buffer steps (`depth.zbuf_bits`), the reference being floor(z 2^zbuf_bits) of the exact
//!   depth. (A single triangle has no visibility to get wrong, and an occlusion test only sees
//!   errors of one sign.)
//!
//! The plot (PNG, no text: the plotting crate is built without fonts) has two panels sharing
//! the x axis, F from the first to the last value of `--bits` with a tick per bit (taller every
//! 4 bits, counted from the first): left, log2 of the largest error over the regression scenes
//! (grid line per power of two, bold line at log2 = 0, i.e. 1 LSB, the bound; a 0 error is drawn
//! at the bottom, -1);
//! right, log2 of the break length (grid 4 = 16 to 11 = 2048; "none up to 2048" drawn as a
//! hollow marker at 12). Digits under the ticks are drawn with a small built-in pixel font.

use crate::cmd_compare::run_model;
use crate::common::{load_spec, parse_method, write_atomic, write_png_rgb, Common};
use anyhow::{anyhow, bail, Result};
use rayon::prelude::*;
use serde::Serialize;
use shadelsi_reference::compare::ImageDiff;
use shadelsi_reference::{render_with, DepthRule, RefImage, RefMethod};
use shadelsi_scene::math::normalize;
use shadelsi_scene::{halfway, Material, ScreenMesh, ScreenScene};
use shadelsi_setup::Method;
use shadelsi_spec::{Fixed, Spec};
use std::path::PathBuf;

#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    /// channels.d (diffuse channel: f, D1, D2, D3).
    D,
    /// channels.s (specular-argument channel).
    S,
    /// depth (z and dz; depth.zbuf_bits is unchanged).
    Depth,
}

impl Group {
    fn field(&self) -> &'static str {
        match self {
            Group::D => "channels.d",
            Group::S => "channels.s",
            Group::Depth => "depth",
        }
    }
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Register group whose fraction bits are swept.
    #[arg(long, value_enum)]
    pub group: Group,
    /// Fraction-bit counts `A..B` (inclusive) or a single count.
    #[arg(long, value_name = "A..B")]
    pub bits: String,
    /// Method whose chip mode is exercised.
    #[arg(long, default_value = "kai-cubic")]
    pub mode_method: String,
    /// Comma-separated regression scenes (built-in names or files); default: every built-in
    /// scene.
    #[arg(long)]
    pub scenes: Option<String>,
    /// Base hardware specification (default: the built-in one).
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// The plot (PNG); default `sweep-<group>.png`.
    #[arg(long, value_name = "plot.png")]
    pub out: Option<PathBuf>,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Span lengths of the synthetic scenes.
pub const LENGTHS: [u32; 8] = [16, 32, 64, 128, 256, 512, 1024, 2048];
/// Rows of the synthetic triangle.
const SYN_ROWS: f64 = 8.0;

fn parse_bits(s: &str) -> Result<Vec<u32>> {
    let bad = || anyhow!("--bits: expected A..B or a single number, got `{s}`");
    let (a, b) = match s.split_once("..") {
        Some((a, b)) => (a.trim(), b.trim().trim_start_matches('=')),
        None => (s.trim(), s.trim()),
    };
    let a: u32 = a.parse().map_err(|_| bad())?;
    let b: u32 = b.parse().map_err(|_| bad())?;
    if a > b {
        bail!("--bits: the range {a}..{b} is empty");
    }
    if b > 64 {
        bail!("--bits: at most 64 fraction bits, got {b}");
    }
    Ok((a..=b).collect())
}

/// `frac = f`, `width = max(width, int bits + f + sign)`.
fn edit(old: Fixed, f: u32) -> Fixed {
    let w = old.int_bits() + f + u32::from(old.signed);
    Fixed {
        width: old.width.max(w),
        frac: f,
        signed: old.signed,
    }
}

/// A load width for a register moved from `old` to `new`: the load keeps the number of low
/// bits it drops (`register width - load width`), but carries at least the integer bits and
/// the sign (the spec's rule).
fn moved_load(load: u32, old: Fixed, new: Fixed) -> u32 {
    let dropped = old.width.saturating_sub(load);
    new.width
        .saturating_sub(dropped)
        .max(new.width - new.frac)
        .min(new.width)
}

/// The base spec with the group's fraction bits set to `f` (and its loads moved with the
/// register, see [`moved_load`]), validated.
pub fn edited_spec(base: &Spec, group: Group, f: u32) -> Result<Spec, String> {
    let mut s = base.clone();
    match group {
        Group::D => {
            let (o, n) = (s.channels.d, edit(s.channels.d, f));
            s.channels.d = n;
            s.loads.d = s.loads.d.map(|l| moved_load(l, o, n));
        }
        Group::S => {
            let (o, n) = (s.channels.s, edit(s.channels.s, f));
            s.channels.s = n;
            s.loads.s = s.loads.s.map(|l| moved_load(l, o, n));
        }
        Group::Depth => {
            let (o, n) = (s.depth.fixed(), edit(s.depth.fixed(), f));
            s.depth.width = n.width;
            s.depth.frac = n.frac;
            s.loads.z = moved_load(s.loads.z, o, n);
            s.loads.dz = moved_load(s.loads.dz, o, n);
        }
    }
    let label = format!("sweep {}.frac = {f}", group.field());
    s.validate(&label).map_err(|e| e.to_string())?;
    Ok(s)
}

/// The load widths of the swept group, for the report.
fn group_loads(s: &Spec, g: Group) -> Vec<u32> {
    match g {
        Group::D => s.loads.d.to_vec(),
        Group::S => s.loads.s.to_vec(),
        Group::Depth => vec![s.loads.z, s.loads.dz],
    }
}

/// The synthetic scene of span length `len`: one triangle whose top row (y = 0.5) covers
/// exactly columns 0..len, 8 rows tall, normals 76 degrees apart across the row; with
/// depth falling from 0.712 at the left to 0.3 at the right.
pub fn synthetic(len: u32) -> ScreenScene {
    let n = |v: [f64; 3]| normalize(v).unwrap_or([0.0, 0.0, 1.0]);
    let light = n([0.2, -0.3, 0.93]);
    let rows = SYN_ROWS;
    // The right edge runs from (x1, 0) to (0, rows): at y = 0.5 it is at x1 (1 - 0.5/rows).
    let x1 = f64::from(len) * rows / (rows - 0.5);
    // Depth falls from left to right; the values are not short binary fractions, so rounding
    // them is not exact.
    let (z_left, z_right) = (0.712_345_67, 0.3);
    let p = [[0.0, 0.0, z_left], [x1, 0.0, z_right], [0.0, rows, z_left]];
    let mesh = ScreenMesh {
        positions: p.to_vec(),
        normals: vec![
            n([-0.6, -0.2, 0.77]),
            n([0.6, -0.2, 0.77]),
            n([-0.6, 0.3, 0.75]),
        ],
        triangles: vec![[0, 1, 2]],
        material: 0,
    };
    ScreenScene {
        name: format!("span-{len}"),
        width: x1.ceil() as u32 + 1,
        height: rows as u32,
        light,
        halfway: halfway(light),
        materials: vec![Material {
            ambient: 0.05,
            diffuse: 0.6,
            specular: 0.35,
            shininess: 12.0,
            ramp: None,
        }],
        meshes: vec![mesh],
        warnings: vec![],
        notes: vec![],
    }
}

/// One scene compared on the model.
#[derive(Debug, Clone, Serialize)]
pub struct SceneResult {
    pub scene: String,
    pub max_abs: u32,
    pub over_1lsb: u64,
    pub coverage_mismatch: u64,
    pub chip_errors: u32,
}

/// One fraction-bit count.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub frac: u32,
    pub width: Option<u32>,
    /// Load widths of the group (f, D1, D2, D3; or z, dz).
    pub loads: Vec<u32>,
    /// Why the edited spec is invalid, if it is.
    pub invalid: Option<String>,
    /// Largest error over the regression scenes (LSB).
    pub max_abs: Option<u32>,
    pub scenes: Vec<SceneResult>,
    /// Largest error per synthetic span length (LSB; z-buffer steps for the depth group).
    pub spans: Vec<(u32, u32)>,
    /// The smallest span length whose error exceeds 1 LSB; None: none up to the longest.
    pub break_len: Option<u32>,
}

fn compare_one(
    spec: &Spec,
    scene: &ScreenScene,
    method: Method,
    r: &RefImage,
) -> Result<SceneResult> {
    let m = run_model(spec, scene, method, r)?;
    let d = ImageDiff::between(&m.pixels, &m.covered, r);
    Ok(SceneResult {
        scene: scene.name.clone(),
        max_abs: d.max_abs,
        over_1lsb: d.over_1lsb,
        coverage_mismatch: d.coverage_mismatch,
        chip_errors: m.status.errors,
    })
}

/// The largest z-buffer error (in z-buffer steps) of the model over the reference's covered
/// pixels; 255 when the chip raised errors or coverage differs.
fn depth_error(spec: &Spec, scene: &ScreenScene, method: Method, r: &RefImage) -> Result<u32> {
    let m = run_model(spec, scene, method, r)?;
    if m.status.errors != 0 || m.covered != r.covered {
        return Ok(255);
    }
    Ok(m.zbuf
        .iter()
        .zip(&r.depth)
        .zip(&r.covered)
        .filter(|(_, &c)| c)
        .map(|((&a, &b), _)| a.abs_diff(b))
        .max()
        .unwrap_or(0))
}

/// A scene result's error for the sweep: the pixel error, or 255 when the chip raised errors
/// or coverage differs (the bound is broken either way).
fn effective(r: &SceneResult) -> u32 {
    if r.chip_errors != 0 || r.coverage_mismatch != 0 {
        255
    } else {
        r.max_abs
    }
}

pub fn run(a: Args) -> Result<()> {
    let bits = parse_bits(&a.bits)?;
    let method = parse_method(&a.mode_method)?;
    let base = load_spec(a.spec.as_deref())?;
    let names: Vec<String> = match &a.scenes {
        Some(s) => s
            .split(',')
            .map(|x| x.trim().to_string())
            .filter(|x| !x.is_empty())
            .collect(),
        None => shadelsi_scene::builtin_list()
            .into_iter()
            .map(|(n, _)| n.to_string())
            .collect(),
    };
    if names.is_empty() {
        bail!("--scenes: no scene given");
    }
    let scenes: Vec<ScreenScene> = names
        .iter()
        .map(|n| {
            Common {
                scene: n.clone(),
                method: method.name().into(),
                spec: None,
                out: None,
            }
            .scene()
        })
        .collect::<Result<_>>()?;
    // Exact depth keys, floor(z 2^zbuf_bits): the depth group measures the z-buffer's error.
    let exact = DepthRule::Exact {
        zbuf_bits: base.depth.zbuf_bits,
    };
    let refs: Vec<RefImage> = scenes
        .par_iter()
        .map(|s| render_with(s, RefMethod::Same(method), &base, exact))
        .collect();
    let syn: Vec<ScreenScene> = LENGTHS.iter().map(|&l| synthetic(l)).collect();
    let syn_refs: Vec<RefImage> = syn
        .par_iter()
        .map(|s| render_with(s, RefMethod::Same(method), &base, exact))
        .collect();
    let out = a.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!("sweep-{}.png", a.group.field().replace('.', "-")))
    });
    let pb = crate::common::progress(bits.len() as u64, "sweeping");
    let rows: Vec<Row> = bits
        .par_iter()
        .map(|&f| -> Result<Row> {
            let spec = match edited_spec(&base, a.group, f) {
                Ok(s) => s,
                Err(e) => {
                    pb.inc(1);
                    return Ok(Row {
                        frac: f,
                        width: None,
                        loads: vec![],
                        invalid: Some(e),
                        max_abs: None,
                        scenes: vec![],
                        spans: vec![],
                        break_len: None,
                    });
                }
            };
            let width = match a.group {
                Group::D => spec.channels.d.width,
                Group::S => spec.channels.s.width,
                Group::Depth => spec.depth.width,
            };
            let sc: Vec<SceneResult> = scenes
                .iter()
                .zip(&refs)
                .map(|(s, r)| compare_one(&spec, s, method, r))
                .collect::<Result<_>>()?;
            let mut spans = Vec::new();
            let mut break_len = None;
            for ((s, r), &l) in syn.iter().zip(&syn_refs).zip(&LENGTHS) {
                let e = if a.group == Group::Depth {
                    depth_error(&spec, s, method, r)?
                } else {
                    effective(&compare_one(&spec, s, method, r)?)
                };
                spans.push((l, e));
                if e > 1 && break_len.is_none() {
                    break_len = Some(l);
                }
            }
            pb.inc(1);
            Ok(Row {
                frac: f,
                width: Some(width),
                loads: group_loads(&spec, a.group),
                invalid: None,
                max_abs: sc.iter().map(effective).max(),
                scenes: sc,
                spans,
                break_len,
            })
        })
        .collect::<Result<_>>()?;
    pb.finish_and_clear();
    let png = plot(&rows)?;
    write_atomic(&out, |w| write_png_rgb(w, PLOT_W, PLOT_H, &png))?;
    let longest = LENGTHS[LENGTHS.len() - 1];
    if a.json {
        let v = serde_json::json!({
            "group": a.group.field(), "method": method.name(), "scenes": names,
            "base_spec": base.name, "width_rule": "width = max(old width, int bits + frac + sign); loads keep the low bits they drop",
            "lengths": LENGTHS, "rows": rows, "plot": out.display().to_string(),
        });
        println!("{v}");
    } else {
        let f0 = base_frac(&base, a.group);
        println!(
            "sweep of {}.frac (shipped: {f0}), mode of {}, scenes {}",
            a.group.field(),
            method,
            names.join(",")
        );
        println!("  width = max(shipped width, integer bits + frac + sign), loads keep the low bits they drop;");
        println!("  errors in LSB vs the same method in f64");
        println!(
            "  {:>4} {:>5} {:>12} {:>14} {:>16}  {}",
            "frac",
            "width",
            "loads",
            "max error",
            "break span (px)",
            if a.group == Group::Depth {
                "per-length max z-buffer error in steps (16..2048)"
            } else {
                "per-length max error (16..2048)"
            }
        );
        for r in &rows {
            match &r.invalid {
                Some(e) => println!("  {:>4} {:>5} invalid spec: {e}", r.frac, "-"),
                None => println!(
                    "  {:>4} {:>5} {:>12} {:>14} {:>16}  {}",
                    r.frac,
                    r.width.unwrap_or(0),
                    r.loads
                        .iter()
                        .map(|l| l.to_string())
                        .collect::<Vec<_>>()
                        .join(","),
                    r.max_abs.unwrap_or(0),
                    r.break_len
                        .map_or(format!("none <= {longest}"), |l| l.to_string()),
                    r.spans
                        .iter()
                        .map(|(_, e)| e.to_string())
                        .collect::<Vec<_>>()
                        .join(" ")
                ),
            }
        }
        println!("wrote {}", out.display());
    }
    Ok(())
}

fn base_frac(s: &Spec, g: Group) -> u32 {
    match g {
        Group::D => s.channels.d.frac,
        Group::S => s.channels.s.frac,
        Group::Depth => s.depth.frac,
    }
}

// ---------------------------------------------------------------------------------------------
// The plot.

const PLOT_W: u32 = 960;
const PLOT_H: u32 = 420;

/// 3x5 pixel digits, rows top to bottom, 3 bits each (MSB left).
const DIGITS: [[u8; 5]; 10] = [
    [7, 5, 5, 5, 7],
    [2, 6, 2, 2, 7],
    [7, 1, 7, 4, 7],
    [7, 1, 7, 1, 7],
    [5, 5, 7, 1, 1],
    [7, 4, 7, 1, 7],
    [7, 4, 7, 5, 7],
    [7, 1, 1, 1, 1],
    [7, 5, 7, 5, 7],
    [7, 5, 7, 1, 7],
];
const MINUS: [u8; 5] = [0, 0, 7, 0, 0];

fn plot(rows: &[Row]) -> Result<Vec<u8>> {
    use plotters::prelude::*;
    let mut buf = vec![255u8; (PLOT_W * PLOT_H * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (PLOT_W, PLOT_H)).into_drawing_area();
        let e = |e: DrawingAreaErrorKind<_>| anyhow!("plot: {e:?}");
        root.fill(&WHITE).map_err(e)?;
        let fr: Vec<u32> = rows.iter().map(|r| r.frac).collect();
        let (fa, fb) = (
            *fr.first().unwrap_or(&0) as f64,
            *fr.last().unwrap_or(&1) as f64,
        );
        let fb = if fb > fa { fb } else { fa + 1.0 };
        let errs: Vec<(f64, f64)> = rows
            .iter()
            .filter_map(|r| {
                r.max_abs
                    .map(|m| (r.frac as f64, if m == 0 { -1.0 } else { (m as f64).log2() }))
            })
            .collect();
        let ymax_err = errs.iter().map(|p| p.1).fold(1.0f64, f64::max).ceil();
        let brk: Vec<(f64, f64, bool)> = rows
            .iter()
            .filter(|r| r.invalid.is_none())
            .map(|r| {
                (
                    r.frac as f64,
                    r.break_len.map_or(12.0, |l| (l as f64).log2()),
                    r.break_len.is_none(),
                )
            })
            .collect();
        let panels = [
            (40i32, 470i32, -1.0f64, ymax_err, 0.0f64),
            (520, 950, 4.0, 12.0, 11.0),
        ];
        let (top, bottom) = (20i32, PLOT_H as i32 - 40);
        let grey = RGBColor(210, 210, 210);
        let draw_digits =
            |x: i32, y: i32, v: i64, root: &DrawingArea<BitMapBackend, _>| -> Result<()> {
                let s = v.to_string();
                let wpx = s.len() as i32 * 8 - 2;
                let mut cx = x - wpx / 2;
                for ch in s.chars() {
                    let g = if ch == '-' {
                        MINUS
                    } else {
                        DIGITS[ch.to_digit(10).unwrap_or(0) as usize]
                    };
                    for (ry, bits) in g.iter().enumerate() {
                        for rx in 0..3 {
                            if bits & (4 >> rx) != 0 {
                                let (px, py) = (cx + rx * 2, y + ry as i32 * 2);
                                root.draw(&Rectangle::new(
                                    [(px, py), (px + 2, py + 2)],
                                    BLACK.filled(),
                                ))
                                .map_err(|e| anyhow!("plot: {e:?}"))?;
                            }
                        }
                    }
                    cx += 8;
                }
                Ok(())
            };
        for (pi, &(x0, x1, y0, y1, mark)) in panels.iter().enumerate() {
            let sx = |f: f64| x0 + ((f - fa) / (fb - fa) * f64::from(x1 - x0)).round() as i32;
            let sy =
                |v: f64| bottom - ((v - y0) / (y1 - y0) * f64::from(bottom - top)).round() as i32;
            // Grid: one line per integer y.
            let mut yv = y0;
            while yv <= y1 + 1e-9 {
                let c = if (yv - mark).abs() < 1e-9 {
                    BLACK
                } else {
                    grey
                };
                let w = if (yv - mark).abs() < 1e-9 { 2 } else { 1 };
                root.draw(&PathElement::new(
                    vec![(x0, sy(yv)), (x1, sy(yv))],
                    c.stroke_width(w),
                ))
                .map_err(e)?;
                draw_digits(x0 - 14, sy(yv) - 5, yv as i64, &root)?;
                yv += 1.0;
            }
            // Axes and x ticks.
            root.draw(&PathElement::new(
                vec![(x0, top), (x0, bottom), (x1, bottom)],
                BLACK.stroke_width(1),
            ))
            .map_err(e)?;
            for (k, &f) in fr.iter().enumerate() {
                let x = sx(f as f64);
                let len = if k % 4 == 0 { 8 } else { 4 };
                root.draw(&PathElement::new(
                    vec![(x, bottom), (x, bottom + len)],
                    BLACK.stroke_width(1),
                ))
                .map_err(e)?;
                if k % 4 == 0 {
                    draw_digits(x, bottom + 12, i64::from(f), &root)?;
                }
            }
            if pi == 0 {
                let pts: Vec<(i32, i32)> = errs.iter().map(|&(f, v)| (sx(f), sy(v))).collect();
                root.draw(&PathElement::new(pts.clone(), RED.stroke_width(2)))
                    .map_err(e)?;
                for p in pts {
                    root.draw(&Circle::new(p, 4, RED.filled())).map_err(e)?;
                }
            } else {
                let pts: Vec<(i32, i32)> = brk.iter().map(|&(f, v, _)| (sx(f), sy(v))).collect();
                root.draw(&PathElement::new(pts, BLUE.stroke_width(2)))
                    .map_err(e)?;
                for &(f, v, none) in &brk {
                    let c = Circle::new(
                        (sx(f), sy(v)),
                        4,
                        if none {
                            BLUE.stroke_width(2)
                        } else {
                            BLUE.filled()
                        },
                    );
                    root.draw(&c).map_err(e)?;
                }
            }
        }
        root.present().map_err(e)?;
    }
    Ok(buf)
}
