//! `shadelsi scenes`: list the built-in scenes.

use anyhow::{anyhow, Result};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Print as JSON (name, description, size, triangles).
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> Result<()> {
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
        println!("{}", serde_json::Value::Array(v));
        return Ok(());
    }
    for (n, d, w, h, t) in rows {
        let def = if n == shadelsi_scene::DEFAULT_SCENE {
            " (default)"
        } else {
            ""
        };
        println!("{n:<16} {w:>4}x{h:<4} {t:>6} triangles  {d}{def}");
    }
    Ok(())
}
