//! `shadelsi setup`: write the host setup of a scene as JSON, streamed while it is computed.

use crate::common::{write_atomic, Common};
use anyhow::{anyhow, Result};
use shadelsi_setup::json::{write_json, Detail};

#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum DetailArg {
    /// Totals, warnings, power tables and ambient values.
    Summary,
    /// Also a record per triangle (channel polynomials, TRI values) and the command words.
    Triangle,
    /// Also every span's start values and words.
    Span,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
    /// How much to write (a large mesh at `span` writes hundreds of megabytes).
    #[arg(long, value_enum, default_value = "span")]
    pub detail: DetailArg,
}

pub fn run(a: Args) -> Result<()> {
    let spec = a.common.spec()?;
    let scene = a.common.scene()?;
    let method = a.common.method()?;
    let out = a.common.out_or(format!("{}-setup.json", a.common.stem()));
    let detail = match a.detail {
        DetailArg::Summary => Detail::Summary,
        DetailArg::Triangle => Detail::Triangle,
        DetailArg::Span => Detail::Span,
    };
    let mut s = None;
    write_atomic(&out, |f| {
        let r = write_json(&spec, &scene, method, detail, f)
            .map_err(|e| anyhow!("{}: {e}", scene.name))?;
        s = Some(r);
        Ok(())
    })?;
    let s = s.ok_or_else(|| anyhow!("no setup"))?;
    outln!(
        "{} triangles, {} spans, {} command words ({} degenerate skipped); wrote {}",
        s.stats.triangles,
        s.stats.spans,
        s.stats.words,
        s.stats.degenerate,
        out.display()
    );
    outln!("{}", crate::common::range_line(&s.stats));
    outln!("{}", crate::common::mode_line(&s.stats, &spec));
    Ok(())
}
