//! `shadelsi report`: rebuild every generated table and figure of docs/results.md and
//! docs/paper.md from the current code (`shadelsi_analysis::report`), or with `--check`
//! compare the committed tables with a fresh run (exit 1 when one is stale).

use crate::common::Failed;
use anyhow::{anyhow, Result};
use shadelsi_analysis::report;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The repository root (the docs are under ROOT/docs).
    #[arg(long, default_value = ".")]
    pub root: PathBuf,
    /// Check the committed tables against a fresh run instead of writing them (timing
    /// sections are left out).
    #[arg(long)]
    pub check: bool,
    /// Build only these sections (comma separated).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Leave out the timing sections (bench, waveforms-corpus, trace-instructions).
    #[arg(long)]
    pub no_bench: bool,
}

pub fn run(a: Args) -> Result<()> {
    let exe = std::env::current_exe().ok();
    let o = report::Options {
        check: a.check,
        only: a.only,
        no_bench: a.no_bench,
    };
    let out = report::run(&a.root, exe, &o).map_err(|e| anyhow!(e))?;
    if a.check {
        outln!("checked {} sections", out.built.len());
        if !out.stale.is_empty() {
            return Err(Failed(format!(
                "stale generated sections (rerun `shadelsi report`): {}",
                out.stale.join(", ")
            ))
            .into());
        }
        outln!("all fresh");
    } else {
        for s in &out.built {
            outln!("built {s}");
        }
        for f in &out.files {
            outln!("wrote {f}");
        }
    }
    Ok(())
}
