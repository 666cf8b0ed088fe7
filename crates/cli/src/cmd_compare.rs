//! `shadelsi compare`: run the model on one scene and method and compare its frame buffer with
//! the float reference, either of the same method (the model's arithmetic must stay within
//! 1 LSB of it) or of exact Phong (the method's approximation error, reported only).

use crate::common::{write_atomic, write_png_rgb, Common, Failed};
use crate::sim::{do_setup, simulate_plain};
use anyhow::{anyhow, Result};
use shadelsi_reference::compare::{heatmap, model_coverage, ImageDiff};
use shadelsi_reference::{render, RefImage, RefMethod};
use shadelsi_setup::{Method, SetupOptions};
use shadelsi_spec::Spec;
use std::path::PathBuf;

#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Against {
    /// The same method in f64: fail when coverage differs or any pixel is off by more than
    /// 1 LSB.
    Same,
    /// Exact Phong: report the approximation error; fail only when coverage differs.
    Phong,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
    /// What to compare the model with.
    #[arg(long, value_enum, default_value = "same")]
    pub against: Against,
    /// Write an RGB heat map of the per-pixel error (black 0 LSB, blue 1, cyan 4, green 8,
    /// yellow 16, red 32, white 64 and above; magenta where coverage differs).
    #[arg(long, value_name = "FILE.png")]
    pub heatmap: Option<PathBuf>,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// The model's frame buffer and which pixels it wrote, for a setup of `method`.
pub struct ModelImage {
    pub pixels: Vec<u8>,
    pub covered: Vec<bool>,
    /// The z-buffer as the run left it.
    pub zbuf: Vec<u32>,
    pub counters: shadelsi_hw::Counters,
    pub status: shadelsi_hw::Status,
    pub truncated: bool,
    /// The setup's totals (with the register-range contract's counts).
    pub setup: shadelsi_setup::SetupStats,
}

/// Run the model; its coverage is [`model_coverage`].
pub fn run_model(
    spec: &Spec,
    scene: &shadelsi_scene::ScreenScene,
    method: Method,
    reference: &RefImage,
) -> Result<ModelImage> {
    let s = do_setup(
        spec,
        scene,
        method,
        SetupOptions {
            skip_triangles: true,
            ..Default::default()
        },
    )?;
    let (chip, r) = simulate_plain(spec, scene, &s);
    let fb = chip.frame_buffer();
    let zb = chip.z_buffer();
    let covered = model_coverage(fb, zb, reference);
    Ok(ModelImage {
        pixels: fb.to_vec(),
        covered,
        zbuf: zb.to_vec(),
        counters: r.counters,
        status: r.status,
        truncated: r.truncated,
        setup: s.stats,
    })
}

/// One line of the error histogram: `0:123 1:45 ...`.
pub fn histogram_line(d: &ImageDiff) -> String {
    d.histogram
        .iter()
        .map(|(e, c)| format!("{e}:{c}"))
        .collect::<Vec<_>>()
        .join(" ")
}

pub fn run(a: Args) -> Result<()> {
    let spec = a.common.spec()?;
    let scene = a.common.scene()?;
    let method = a.common.method()?;
    let rm = match a.against {
        Against::Same => RefMethod::Same(method),
        Against::Phong => RefMethod::Phong,
    };
    let reference = render(&scene, rm, &spec);
    let model = run_model(&spec, &scene, method, &reference)?;
    let diff = ImageDiff::between(&model.pixels, &model.covered, &reference);
    if let Some(p) = &a.heatmap {
        let hm = heatmap(&diff);
        write_atomic(p, |f| write_png_rgb(f, diff.width, diff.height, &hm))?;
    }
    let chip_ok = model.status.errors == 0 && !model.truncated;
    let pass = chip_ok
        && match a.against {
            Against::Same => diff.within_1lsb(),
            Against::Phong => diff.coverage_mismatch == 0,
        };
    let against = match a.against {
        Against::Same => "same",
        Against::Phong => "phong",
    };
    if a.json {
        let v = serde_json::json!({
            "scene": scene.name, "method": method.name(), "against": against,
            "reference": rm.name(), "width": scene.width, "height": scene.height,
            "model_covered": model.covered.iter().filter(|&&c| c).count(),
            "reference_covered": reference.covered_count(),
            "chip": { "counters": model.counters, "status": model.status,
                      "truncated": model.truncated, "setup": model.setup },
            "diff": diff, "pass": pass,
            "heatmap": a.heatmap.as_ref().map(|p| p.display().to_string()),
        });
        println!("{v}");
    } else {
        println!(
            "scene {} ({}x{}), model {} vs reference {} (f64)",
            scene.name, scene.width, scene.height, method, rm
        );
        println!(
            "  covered: model {}, reference {}; coverage mismatches {}",
            model.covered.iter().filter(|&&c| c).count(),
            reference.covered_count(),
            diff.coverage_mismatch
        );
        println!(
            "  error over {} pixels: max {} LSB, mean {:.4} LSB, PSNR {}, over 1 LSB {}",
            diff.compared,
            diff.max_abs,
            diff.mean_abs,
            diff.psnr
                .map_or("inf (identical)".to_string(), |p| format!("{p:.2} dB")),
            diff.over_1lsb
        );
        println!("  histogram |error|:count  {}", histogram_line(&diff));
        println!("{}", crate::common::range_line(&model.setup));
        if let Some((x, y, m, r)) = diff.first_mismatch {
            println!("  first pixel over the bound: ({x}, {y}) model {m} reference {r}");
        }
        if !chip_ok {
            println!(
                "  chip: {}{}",
                model.status.describe(),
                if model.truncated {
                    ", run truncated"
                } else {
                    ""
                }
            );
        }
        if let Some(p) = &a.heatmap {
            println!("wrote {}", p.display());
        }
        println!("{}", if pass { "PASS" } else { "FAIL" });
    }
    if !chip_ok {
        return Err(Failed(format!("the chip raised {}", model.status.describe())).into());
    }
    if diff.coverage_mismatch > 0 {
        return Err(Failed(format!(
            "{} pixels differ in coverage from the reference",
            diff.coverage_mismatch
        ))
        .into());
    }
    if a.against == Against::Same && diff.max_abs > 1 {
        let (x, y, m, r) = diff
            .first_mismatch
            .ok_or_else(|| anyhow!("inconsistent diff"))?;
        return Err(Failed(format!(
            "max error {} LSB exceeds the 1 LSB bound at {} pixels (first at ({x}, {y}): model {m}, reference {r})",
            diff.max_abs, diff.over_1lsb
        ))
        .into());
    }
    Ok(())
}
