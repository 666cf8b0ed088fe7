//! `shadelsi reference`: render a scene with the float reference renderer (exact Phong, or one
//! of the chip's methods evaluated in f64) and write it as a PNG.

use crate::cmd_scenes::load_counted;
use crate::common::SceneLimits;
use crate::common::{png_levels, write_atomic, write_png_gray, write_png_rgb, Common};
use anyhow::{anyhow, Result};
use shadelsi_reference::{render, RefMethod};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scene resource limits.
    #[command(flatten)]
    pub limits: SceneLimits,
    /// A scene file (JSON) or the name of a built-in scene (`shadelsi scenes` lists them).
    #[arg(long, default_value = shadelsi_scene::DEFAULT_SCENE)]
    pub scene: String,
    /// Shading method: phong (exact Phong shading), gouraud, bishop, kai-quad, kai-cubic,
    /// kai-smooth, kai-adaptive (a chip method evaluated in f64).
    #[arg(long, default_value = "phong")]
    pub method: String,
    /// Hardware specification file (default: the built-in hw-spec/shadelsi.json).
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// Output file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write RGB through each material's colour ramp (grey where a material has none).
    #[arg(long)]
    pub rgb: bool,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Parse a reference method given to `flag`: `phong` or a chip method.
pub fn parse_ref_method(flag: &str, s: &str) -> Result<RefMethod> {
    let bound = |m| match m {
        RefMethod::Same(m) => RefMethod::Same(crate::common::with_bound(m)),
        p => p,
    };
    RefMethod::parse(s).map(bound).ok_or_else(|| {
        anyhow!(
            "{flag}: unknown method `{s}`, expected one of {}",
            RefMethod::names()
        )
    })
}

pub fn run(a: Args) -> Result<()> {
    let common = Common {
        scene: a.scene,
        method: a.method,
        spec: a.spec,
        out: a.out,
        limits: a.limits.clone(),
    };
    let method = parse_ref_method("--method", &common.method)?;
    let spec = common.spec()?;
    let loaded = load_counted(&common)?;
    let scene = &loaded.scene;
    let out = common.out_or(format!("{}-ref.png", common.stem()));
    let img = render(scene, method, &spec);
    let (w, h) = (img.width, img.height);
    if a.rgb {
        let rgb = img.rgb();
        write_atomic(&out, |f| write_png_rgb(f, w, h, &rgb))?;
    } else {
        write_atomic(&out, |f| {
            write_png_gray(f, w, h, &png_levels(&spec, &img.pixels))
        })?;
    }
    let covered = img.covered_count();
    if a.json {
        let v = serde_json::json!({
            "scene": scene.name, "method": method.name(), "width": w, "height": h,
            "covered": covered, "rgb": a.rgb, "image": out.display().to_string(),
            "scene_triangles": loaded.counts,
        });
        outln!("{v}");
    } else {
        outln!(
            "scene {} ({w}x{h}), reference {} in f64, {covered} pixels covered",
            scene.name,
            method
        );
        outln!("  triangles {}", loaded.counts);
        outln!("wrote {}", out.display());
    }
    Ok(())
}
