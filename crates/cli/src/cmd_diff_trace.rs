//! `shadelsi diff-trace`: compare two per-clock traces (CSV or JSON Lines, each format from
//! its extension, so a CSV trace can be compared with a JSON Lines one) clock by clock and
//! signal by signal, reading both line by line. Exit 0 when identical, 1 when they differ
//! (the report names the first divergence), 2 when an input cannot be read.

use crate::common::Failed;
use anyhow::{anyhow, Result};
use shadelsi_trace::diff_trace_files;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The expected trace (.csv, .jsonl or .ndjson).
    pub a: PathBuf,
    /// The actual trace (.csv, .jsonl or .ndjson).
    pub b: PathBuf,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> Result<()> {
    let report = diff_trace_files(&a.a, &a.b).map_err(|e| anyhow!("{e}"))?;
    if a.json {
        outln!("{}", serde_json::to_string(&report)?);
    } else {
        out!("{report}");
    }
    if report.is_identical() {
        return Ok(());
    }
    let what = match (&report.first_divergence, &report.length_mismatch) {
        (Some(d), _) => format!("first divergence at clock {}, signal {}", d.clock, d.signal),
        (None, Some(m)) => format!("trace {} has {} more clocks", m.longer, m.extra_clocks),
        (None, None) => "the signal lists differ".to_string(),
    };
    Err(Failed(format!(
        "{} and {} differ: {what}",
        a.a.display(),
        a.b.display()
    ))
    .into())
}
