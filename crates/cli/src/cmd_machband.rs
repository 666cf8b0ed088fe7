//! `shadelsi machband`: the Mach-band table of one scene (method.md section 8): at every
//! scanline crossing of an edge shared by two triangles, the jump of the intensity's
//! x-derivative (LSB per pixel) and of the intensity (LSB) between the two triangles' own
//! float shading functions; mean, 95th percentile and maximum per method.

use crate::cmd_reference::parse_ref_method;
use crate::common::SceneLimits;
use crate::common::{write_atomic, Common};
use anyhow::{bail, Result};
use shadelsi_reference::machband::table;
use shadelsi_reference::RefMethod;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scene resource limits.
    #[command(flatten)]
    pub limits: SceneLimits,
    /// A scene file (JSON) or the name of a built-in scene (`shadelsi scenes` lists them).
    #[arg(long, default_value = shadelsi_scene::DEFAULT_SCENE)]
    pub scene: String,
    /// `all` (every chip method, then exact Phong) or a comma-separated list of gouraud,
    /// bishop, kai-quad, kai-cubic, kai-smooth, kai-adaptive, phong.
    #[arg(long, default_value = "all")]
    pub methods: String,
    /// Print the table as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Also write the output (text or JSON) to this file.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Parse `all` or a comma-separated method list.
pub fn parse_methods(s: &str) -> Result<Vec<RefMethod>> {
    if s.trim() == "all" {
        // kai-adaptive in the list carries the --adaptive-* bound, as when it is named.
        return Ok(RefMethod::all()
            .into_iter()
            .map(|m| match m {
                RefMethod::Same(m) => RefMethod::Same(crate::common::with_bound(m)),
                p => p,
            })
            .collect());
    }
    let v: Vec<RefMethod> = s
        .split(',')
        .map(|m| parse_ref_method("--methods", m.trim()))
        .collect::<Result<_>>()?;
    if v.is_empty() {
        bail!("--methods: no method given");
    }
    Ok(v)
}

pub fn run(a: Args) -> Result<()> {
    let methods = parse_methods(&a.methods)?;
    let common = Common {
        scene: a.scene.clone(),
        method: "kai-cubic".into(),
        spec: None,
        out: None,
        limits: a.limits.clone(),
    };
    let scene = common.scene()?;
    let t = table(&scene, &methods);
    let text = if a.json {
        format!("{}\n", serde_json::to_string(&t)?)
    } else {
        let shared = t.rows.first().map_or(0, |r| r.shared_edges);
        format!(
            "scene {} ({}x{}): {shared} shared edges; jumps across them at scanline crossings\n\
             (dI/dx in LSB per pixel, I in LSB)\n{t}",
            scene.name, scene.width, scene.height
        )
    };
    out!("{text}");
    // `--out -` is the standard output just written.
    if let Some(p) = a.out.as_ref().filter(|p| p.as_os_str() != "-") {
        write_atomic(p, |f| {
            f.write_all(text.as_bytes())?;
            Ok(())
        })?;
    }
    Ok(())
}
