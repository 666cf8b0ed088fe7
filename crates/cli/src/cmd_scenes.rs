//! `shadelsi scenes`: list the built-in scenes, or print a scene's bounds (`--bounds`); and
//! the scene loading that prints what became of the input triangles.

use crate::common::Common;
use anyhow::{anyhow, Result};
use shadelsi_scene::{Bounds, Loaded};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Print as JSON (name, description, size, triangles).
    #[arg(long)]
    pub json: bool,
    /// Print the world-space bounds of a scene's meshes (file or built-in name) and the
    /// camera that `"camera": {"fit": {}}` makes of them, instead of the list.
    #[arg(long, value_name = "SCENE")]
    pub bounds: Option<String>,
}

/// Load the scene of `c` with its triangle counts, printing its warnings on standard error.
pub fn load_counted(c: &Common) -> Result<Loaded> {
    let limits = c.limits.of(&c.spec()?);
    let l = shadelsi_scene::resolve_full(&c.scene, &limits).map_err(|e| anyhow!("{e}"))?;
    for w in &l.scene.warnings {
        eprintln!("warning: {}: {w}", c.scene);
    }
    Ok(l)
}

fn fmt_v(v: [f64; 3]) -> String {
    format!("[{:.6}, {:.6}, {:.6}]", v[0], v[1], v[2])
}

fn fmt_bounds(b: &Option<Bounds>) -> String {
    match b {
        Some(b) => format!(
            "min {} max {} centre {} radius {:.6}",
            fmt_v(b.min),
            fmt_v(b.max),
            fmt_v(b.centre),
            b.radius
        ),
        None => "no triangles".to_string(),
    }
}

fn bounds(name: &str, json: bool) -> Result<()> {
    let limits = shadelsi_scene::Limits::builtin();
    let l = shadelsi_scene::resolve_full(name, &limits).map_err(|e| anyhow!("{e}"))?;
    let b = &l.bounds;
    if json {
        outln!("{}", serde_json::to_string(b)?);
        return Ok(());
    }
    outln!(
        "scene {} ({}x{}), world space",
        l.scene.name,
        l.scene.width,
        l.scene.height
    );
    for m in &b.meshes {
        outln!(
            "  {}: {} triangles, {}",
            m.mesh,
            m.triangles,
            fmt_bounds(&m.bounds)
        );
    }
    outln!("  all: {}", fmt_bounds(&b.all));
    if let Some(f) = &b.fit {
        outln!(
            "fit camera: \"perspective\": {{ \"eye\": {}, \"target\": {}, \"up\": {}, \
             \"fov_y_deg\": {}, \"near\": {:.6}, \"far\": {:.6} }}",
            fmt_v(f.eye),
            fmt_v(f.target),
            fmt_v(f.up),
            f.fov_y_deg,
            f.near,
            f.far
        );
    }
    Ok(())
}

pub fn run(a: Args) -> Result<()> {
    if let Some(name) = &a.bounds {
        return bounds(name, a.json);
    }
    let mut rows = Vec::new();
    for (name, desc) in shadelsi_scene::builtin_list() {
        let s = shadelsi_scene::builtin(name)
            .ok_or_else(|| anyhow!("built-in scene {name} failed to build"))?;
        rows.push((name, desc, s.width, s.height, s.triangle_count()));
    }
    if a.json {
        let v: Vec<_> = rows
            .iter()
            .map(|(n, d, w, h, t)| serde_json::json!({"name": n, "description": d, "width": w, "height": h, "triangles": t}))
            .collect();
        outln!("{}", serde_json::Value::Array(v));
        return Ok(());
    }
    for (n, d, w, h, t) in rows {
        let def = if n == shadelsi_scene::DEFAULT_SCENE {
            " (default)"
        } else {
            ""
        };
        outln!("{n:<16} {w:>4}x{h:<4} {t:>6} triangles  {d}{def}");
    }
    Ok(())
}
