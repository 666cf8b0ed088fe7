//! `shadelsi compare`: run the model on one scene and method and compare its frame buffer with
//! the float reference, either of the same method (the model's arithmetic must stay within
//! 1 LSB of it) or of exact Phong (the method's approximation error, reported only). The
//! experiment is [`shadelsi_lab::compare::compare`]; this parses, prints and writes the heat
//! map.

use crate::common::SceneLimits;
use crate::common::{write_atomic, write_png_rgb, Common, Failed};
use anyhow::{anyhow, Result};
use shadelsi_lab::compare::{compare, histogram_line, Against};
use shadelsi_reference::compare::heatmap;
use std::path::PathBuf;

#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum AgainstArg {
    /// The same method in f64: fail when coverage differs or any pixel is off by more than
    /// 1 LSB.
    Same,
    /// Exact Phong: report the approximation error; fail only when coverage differs.
    Phong,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scene resource limits.
    #[command(flatten)]
    pub limits: SceneLimits,
    /// A scene file (JSON) or the name of a built-in scene (`shadelsi scenes` lists them).
    #[arg(long, default_value = shadelsi_scene::DEFAULT_SCENE)]
    pub scene: String,
    /// Shading method: gouraud, bishop, kai-quad, kai-cubic, kai-smooth, kai-adaptive.
    #[arg(long, default_value = "kai-cubic")]
    pub method: String,
    /// Hardware specification file (default: the built-in hw-spec/shadelsi.json).
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// What to compare the model with.
    #[arg(long, value_enum, default_value = "same")]
    pub against: AgainstArg,
    /// Write an RGB heat map of the per-pixel error (black 0 LSB, blue 1, cyan 4, green 8,
    /// yellow 16, red 32, white 64 and above; magenta where coverage differs).
    #[arg(long, value_name = "FILE.png")]
    pub heatmap: Option<PathBuf>,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> Result<()> {
    // compare writes no file but the heat map (--heatmap): it takes no --out.
    let common = Common {
        scene: a.scene.clone(),
        method: a.method.clone(),
        spec: a.spec.clone(),
        out: None,
        limits: a.limits.clone(),
    };
    let spec = common.spec()?;
    let scene = common.scene()?;
    let method = common.method()?;
    let against = match a.against {
        AgainstArg::Same => Against::Same,
        AgainstArg::Phong => Against::Phong,
    };
    let c = compare(&spec, &scene, method, against).map_err(|e| anyhow!("{e}"))?;
    let (diff, model, reference) = (&c.diff, &c.model, &c.reference);
    if let Some(p) = &a.heatmap {
        let hm = heatmap(diff);
        write_atomic(p, |f| write_png_rgb(f, diff.width, diff.height, &hm))?;
    }
    let pass = c.pass();
    let rm = against.reference(method);
    let model_covered = model.covered.iter().filter(|&&c| c).count();
    if a.json {
        let v = serde_json::json!({
            "scene": scene.name, "method": method.name(), "against": against.name(),
            "reference": rm.name(), "width": scene.width, "height": scene.height,
            "model_covered": model_covered,
            "reference_covered": reference.covered_count(),
            "chip": { "counters": model.counters, "status": model.status,
                      "truncated": model.truncated, "setup": model.setup },
            "diff": diff, "pass": pass,
            "heatmap": a.heatmap.as_ref().map(|p| p.display().to_string()),
        });
        outln!("{v}");
    } else {
        outln!(
            "scene {} ({}x{}), model {} vs reference {} (f64)",
            scene.name,
            scene.width,
            scene.height,
            method,
            rm
        );
        outln!(
            "  covered: model {model_covered}, reference {}; coverage mismatches {}",
            reference.covered_count(),
            diff.coverage_mismatch
        );
        outln!(
            "  error over {} pixels: max {} LSB, mean {:.4} LSB, PSNR {}, over 1 LSB {}",
            diff.compared,
            diff.max_abs,
            diff.mean_abs,
            diff.psnr
                .map_or("inf (identical)".to_string(), |p| format!("{p:.2} dB")),
            diff.over_1lsb
        );
        outln!("  histogram |error|:count  {}", histogram_line(diff));
        outln!("{}", crate::common::range_line(&model.setup));
        outln!("{}", crate::common::mode_line(&model.setup, &spec));
        if let Some((x, y, m, r)) = diff.first_mismatch {
            outln!("  first pixel over 1 LSB: ({x}, {y}) model {m} reference {r}");
        }
        if !c.chip_ok() {
            outln!(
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
            outln!("wrote {}", p.display());
        }
        // Against Phong only the coverage is a verdict; the error is the method's, reported.
        let verdict = match (pass, against) {
            (false, _) => "FAIL",
            (true, Against::Same) => "PASS",
            (true, Against::Phong) => {
                "PASS (coverage identical; the error against Phong is reported, not bounded)"
            }
        };
        outln!("{verdict}");
    }
    match c.failure() {
        Some(why) => Err(Failed(why).into()),
        None => Ok(()),
    }
}
