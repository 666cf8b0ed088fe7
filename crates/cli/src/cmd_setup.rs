//! `shadelsi setup`: write the host setup of a scene as JSON.

use crate::common::{write_atomic, Common};
use crate::sim::do_setup;
use anyhow::Result;
use shadelsi_setup::SetupOptions;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
}

pub fn run(a: Args) -> Result<()> {
    let spec = a.common.spec()?;
    let scene = a.common.scene()?;
    let method = a.common.method()?;
    let out = a.common.out_or(format!("{}-setup.json", a.common.stem()));
    let s = do_setup(
        &spec,
        &scene,
        method,
        SetupOptions {
            detail: true,
            skip_triangles: false,
        },
    )?;
    let hex: Vec<String> = s
        .words
        .iter()
        .map(|w| format!("{w:0width$x}", width = spec.bus.width.div_ceil(4) as usize))
        .collect();
    write_atomic(&out, |f| {
        let mut v = serde_json::to_value(&s)?;
        v["words"] = serde_json::json!(hex);
        serde_json::to_writer_pretty(&mut *f, &v)?;
        writeln!(f)?;
        Ok(())
    })?;
    println!(
        "{} triangles, {} spans, {} command words ({} degenerate skipped); wrote {}",
        s.stats.triangles,
        s.stats.spans,
        s.stats.words,
        s.stats.degenerate,
        out.display()
    );
    Ok(())
}
