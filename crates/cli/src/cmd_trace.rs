//! `shadelsi trace`: run the model on a scene with a trace sink as the probe and write one
//! record per clock (CSV or JSON Lines). The sink streams through a buffer into the output
//! file, so memory stays flat however long the run. `shadelsi vcd` shares [`write_trace`].

use crate::common::{write_atomic, Common};
use crate::sim::{do_setup, simulate};
use anyhow::{anyhow, bail, Context, Result};
use shadelsi_hw::{Chip, RunResult};
use shadelsi_setup::SetupOptions;
use shadelsi_trace::{Format, Sink, Window};
use std::path::Path;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
    /// Trace format: csv or jsonl (default: from the --out extension, .csv, .jsonl or .ndjson).
    #[arg(long, value_name = "csv|jsonl")]
    pub format: Option<String>,
    #[command(flatten)]
    pub window: WindowArgs,
}

/// Which part of the run a trace holds; shared by `trace` and `vcd`.
#[derive(clap::Args, Debug, Clone)]
pub struct WindowArgs {
    /// Trace only clocks A to B-1 (`A..B`), from A on (`A..`) or up to B-1 (`..B`).
    /// The run stops at the end of the window.
    #[arg(long, value_name = "A..B")]
    pub cycles: Option<String>,
    /// Trace only these signals or scopes (comma-separated, e.g. `bus,array.d.f`; default: all).
    #[arg(long, value_name = "NAMES", value_delimiter = ',')]
    pub signals: Option<Vec<String>>,
    /// Stop the run after N clocks even if the chip has not drained.
    #[arg(long, value_name = "N")]
    pub max_clocks: Option<u64>,
}

impl WindowArgs {
    /// The window, checked: a reversed or empty clock range is an error.
    pub fn window(&self) -> Result<Window> {
        let mut w = Window::all();
        if let Some(c) = &self.cycles {
            w = w.with_clocks(c).map_err(|e| anyhow!("--cycles: {e}"))?;
        }
        if let Some(s) = &self.signals {
            w = w.with_signals(s.iter().map(|n| n.trim().to_string()));
        }
        Ok(w)
    }
}

/// The window starts after the run's last clock (found only once the run is over).
#[derive(Debug)]
struct NothingTraced(String);
impl std::fmt::Display for NothingTraced {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for NothingTraced {}

pub fn run(a: Args) -> Result<()> {
    let out = a.common.out_or(format!("{}.csv", a.common.stem()));
    let format = match &a.format {
        Some(f) => match f.parse::<Format>() {
            Ok(f) if f != Format::Vcd => f,
            _ => bail!("--format: unknown trace format `{f}`: expected csv or jsonl (or ndjson); `shadelsi vcd` writes VCD"),
        },
        None => Format::from_path(&out).map_err(|e| anyhow!("{e}; or name one with --format"))?,
    };
    if format == Format::Vcd {
        bail!(
            "{}: `shadelsi trace` writes CSV or JSON Lines; use `shadelsi vcd` for a VCD waveform",
            out.display()
        );
    }
    write_trace(&a.common, &a.window, format, &out)
}

/// Set up the scene, run the model with a `format` sink over the window as the probe, and
/// write the trace to `out` atomically (nothing is left behind on an error). Everything that
/// can be checked is checked before the output file is created.
pub fn write_trace(common: &Common, wa: &WindowArgs, format: Format, out: &Path) -> Result<()> {
    let spec = common.spec()?;
    let scene = common.scene()?;
    let method = common.method()?;
    let window = wa.window()?;
    if wa.max_clocks == Some(0) {
        bail!("--max-clocks: must be at least 1");
    }
    if out.is_dir() {
        bail!(
            "{}: is a directory; --out names the trace file",
            out.display()
        );
    }
    // The signal list (it depends on the spec only), to check the filter before anything runs
    // or is written.
    let signals = Chip::new(&spec, 1, 1).signals().to_vec();
    let selected = window
        .select(&signals)
        .map_err(|e| anyhow!("--signals: {e}"))?
        .len();
    let start = window.clocks.start;
    if let Some(m) = wa.max_clocks {
        if m <= start {
            bail!(
                "--cycles {}: the window starts at clock {start}, but --max-clocks {m} stops the run before it",
                window.clocks
            );
        }
    }
    // Stop at the end of the window: nothing after it is traced.
    let limit = match (wa.max_clocks, window.clocks.end) {
        (Some(m), Some(e)) => Some(m.min(e)),
        (m, e) => m.or(e),
    };
    let setup = do_setup(&spec, &scene, method, SetupOptions::default())?;

    let mut result: Option<RunResult> = None;
    write_atomic(out, |w| {
        let mut sink = Sink::new(format, w, &signals, &window, spec.clock.period_ns)?;
        let (_chip, r) = simulate(&spec, &scene, &setup, &mut sink, limit);
        sink.finish()?;
        if r.counters.clocks <= start {
            return Err(NothingTraced(format!(
                "--cycles {}: the run ended after {} clocks, before the window starts: nothing to trace",
                window.clocks, r.counters.clocks
            ))
            .into());
        }
        result = Some(r);
        Ok(())
    })
    .map_err(|e| match e.downcast_ref::<NothingTraced>() {
        Some(n) => anyhow!("{n}"),
        None => e,
    })?;
    let r = result.context("the run did not finish")?;

    let total = r.counters.clocks;
    let end = window.clocks.end.map_or(total, |e| e.min(total));
    let traced = end - start;
    let how = if !r.truncated {
        if start == 0 && window.clocks.end.is_none() {
            "the whole frame".to_string()
        } else {
            format!("the frame ended at clock {total}")
        }
    } else if window.clocks.end == Some(total) {
        "the run stopped at the end of the window".to_string()
    } else {
        "stopped by --max-clocks before the chip drained".to_string()
    };
    let size = std::fs::metadata(out).map(|m| m.len()).unwrap_or(0);
    println!(
        "traced {traced} clocks ({start}..{end}, {how}), {selected} signals, \
         scene {}, method {method}: wrote {} ({format}, {} bytes)",
        scene.name,
        out.display(),
        size
    );
    if r.status.errors != 0 {
        eprintln!("warning: the chip raised {}", r.status.describe());
    }
    Ok(())
}
