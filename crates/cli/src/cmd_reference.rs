//! `shadelsi reference`: render a scene with the float reference renderer (exact Phong, or one
//! of the chip's methods evaluated in f64) and write it as a PNG.

use crate::common::{write_atomic, write_png_gray, write_png_rgb, Common};
use anyhow::{anyhow, Result};
use shadelsi_reference::{render, RefMethod};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// --method also accepts `phong` (exact Phong shading) here.
    #[command(flatten)]
    pub common: Common,
    /// Write RGB through each material's colour ramp (grey where a material has none).
    #[arg(long)]
    pub rgb: bool,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Parse `--method` for the reference: `phong` or a chip method.
pub fn parse_ref_method(s: &str) -> Result<RefMethod> {
    RefMethod::parse(s).ok_or_else(|| {
        anyhow!(
            "--method: unknown method `{s}`, expected one of {}",
            RefMethod::names()
        )
    })
}

pub fn run(a: Args) -> Result<()> {
    let method = parse_ref_method(&a.common.method)?;
    let spec = a.common.spec()?;
    let scene = a.common.scene()?;
    let out = a.common.out_or(format!("{}-ref.png", a.common.stem()));
    let img = render(&scene, method, &spec);
    let (w, h) = (img.width, img.height);
    if a.rgb {
        let rgb = img.rgb();
        write_atomic(&out, |f| write_png_rgb(f, w, h, &rgb))?;
    } else {
        write_atomic(&out, |f| write_png_gray(f, w, h, &img.pixels))?;
    }
    let covered = img.covered_count();
    if a.json {
        let v = serde_json::json!({
            "scene": scene.name, "method": method.name(), "width": w, "height": h,
            "covered": covered, "rgb": a.rgb, "image": out.display().to_string(),
        });
        println!("{v}");
    } else {
        println!(
            "scene {} ({w}x{h}), reference {} in f64, {covered} pixels covered",
            scene.name, method
        );
        println!("wrote {}", out.display());
    }
    Ok(())
}
