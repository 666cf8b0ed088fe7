//! `shadelsi trace`: run the model on a scene with a trace sink as the probe and write one
//! record per clock (CSV or JSON Lines). The sink streams through a buffer into the output
//! file, so memory stays flat however long the run. `shadelsi vcd` shares [`write_trace`].

use crate::common::{write_atomic, Common};
use crate::sim::{do_setup, simulate_from};
use anyhow::{anyhow, bail, Context, Result};
use shadelsi_hw::{Chip, Probe, RunResult, Signal};
use shadelsi_scene::ScreenScene;
use shadelsi_setup::{Setup, SetupOptions};
use shadelsi_spec::Spec;
use shadelsi_trace::{
    gtkw_first_span_view, gtkw_group_count, gtkw_save_file, ClockRange, FirstSpan, Format, FstSink,
    GtkwView, Sink, VcdTimescale, Window,
};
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
    let fst = out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("fst"));
    let format = match &a.format {
        _ if fst => Format::Vcd,
        Some(f) => match f.parse::<Format>() {
            Ok(f) if f != Format::Vcd => f,
            _ => bail!("--format: unknown trace format `{f}`: expected csv or jsonl (or ndjson); `shadelsi vcd` writes VCD and FST"),
        },
        // Standard output has no extension: CSV unless --format says otherwise.
        None if out.as_os_str() == "-" => Format::Csv,
        None => Format::from_path(&out).map_err(|_| {
            anyhow!(
                "{}: cannot tell the trace format from the extension: expected .csv, .jsonl or \
                 .ndjson, or name one with --format (`shadelsi vcd` writes .vcd and .fst)",
                out.display()
            )
        })?,
    };
    if format == Format::Vcd || fst {
        bail!(
            "{}: `shadelsi trace` writes CSV or JSON Lines; use `shadelsi vcd` for a VCD or FST waveform",
            out.display()
        );
    }
    write_trace(&a.common, &a.window, Output::Text(format), &out, false)
}

/// What `write_trace` writes: a text trace or waveform of the streaming sinks, or FST.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    Text(Format),
    Fst,
}

impl std::fmt::Display for Output {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Output::Text(format) => write!(f, "{format}"),
            Output::Fst => f.write_str("FST"),
        }
    }
}

/// A finished traced run: its result, and the first span's clocks when they were watched.
struct Traced {
    result: RunResult,
    span: Option<ClockRange>,
}

/// What a traced run needs.
struct Run<'a> {
    spec: &'a Spec,
    scene: &'a ScreenScene,
    setup: &'a Setup,
    limit: Option<u64>,
    window: &'a Window,
    signals: &'a [Signal],
    gtkw: bool,
}

impl Run<'_> {
    /// Run with `sink` as the probe (behind a first-span watch for the saved view); refuse a
    /// window that starts after the run's last clock. Returns the sink, not finished.
    fn run<P: Probe>(&self, sink: P) -> Result<(P, Traced)> {
        let start = self.window.clocks.start;
        let (sink, result, span) = if self.gtkw {
            let mut watch = FirstSpan::new(sink, self.signals, start)
                .context("the chip has no array.active or span.count signal")?;
            let (_, r) = simulate_from(
                self.spec, self.scene, self.setup, &mut watch, start, self.limit,
            );
            let span = watch.span();
            (watch.inner, r, span)
        } else {
            let mut sink = sink;
            let (_, r) = simulate_from(
                self.spec, self.scene, self.setup, &mut sink, start, self.limit,
            );
            (sink, r, None)
        };
        if result.counters.clocks <= start {
            return Err(NothingTraced(format!(
                "--cycles {}: the run ended after {} clocks, before the window starts: nothing to trace",
                self.window.clocks, result.counters.clocks
            ))
            .into());
        }
        Ok((sink, Traced { result, span }))
    }
}

/// Set up the scene, run the model with an `output` sink over the window as the probe, and
/// write the trace to `out` atomically (nothing is left behind on an error). Everything that
/// can be checked is checked before the output file is created. With `gtkw`, a GTKWave save
/// file is written beside it (`<out stem>.gtkw`).
pub fn write_trace(
    common: &Common,
    wa: &WindowArgs,
    output: Output,
    out: &Path,
    gtkw: bool,
) -> Result<()> {
    let spec = common.spec()?;
    let scene = common.scene()?;
    let method = common.method()?;
    let window = wa.window()?;
    let limit = window
        .run_limit(wa.max_clocks)
        .map_err(|e| anyhow!("{e}"))?;
    if out.is_dir() {
        bail!(
            "{}: is a directory; --out names the trace file",
            out.display()
        );
    }
    if gtkw && out.as_os_str() == "-" {
        bail!("--gtkw: the save file names the dump file; it needs an --out file, not `-`");
    }
    // The save file's place is checked before the dump is written, so that a failure does not
    // leave a dump behind from a command that failed.
    let gtkw_path = out.with_extension("gtkw");
    if gtkw && gtkw_path == out {
        bail!(
            "--gtkw: --out {} is the save file's own name (the dump's name with the extension \
             .gtkw); give the dump another extension, e.g. .vcd or .fst",
            out.display()
        );
    }
    if gtkw {
        shadelsi_outfile::check(&gtkw_path).map_err(|e| {
            anyhow!(
                "--gtkw: {} (the save file is the dump's name with the extension .gtkw)",
                e.0
            )
        })?;
    }
    // The signal list (it depends on the spec only), to check the filter before anything runs
    // or is written.
    let signals = Chip::new(&spec, 1, 1).signals().to_vec();
    let sel = window
        .select(&signals)
        .map_err(|e| anyhow!("--signals: {e}"))?;
    let selected = sel.len();
    let start = window.clocks.start;
    let setup = do_setup(&spec, &scene, method, SetupOptions::default())?;

    let ctx = Run {
        spec: &spec,
        scene: &scene,
        setup: &setup,
        limit,
        window: &window,
        signals: &signals,
        gtkw,
    };
    let mut done: Option<Traced> = None;
    let period = spec.clock.period_ns;
    let written = match output {
        Output::Text(format) if out.as_os_str() == "-" => write_atomic(out, |w| {
            let sink = Sink::new(format, w, &signals, &window, period)?;
            let (sink, t) = ctx.run(sink)?;
            sink.finish()?;
            done = Some(t);
            Ok(())
        }),
        // A file is owned by the sink's worker thread, which formats and writes it: the
        // model's thread only steps and copies values (docs/results.md, section 6).
        Output::Text(format) => crate::output::write_atomic_file(out, "the trace", |file| {
            let w = std::io::BufWriter::with_capacity(1 << 16, file);
            let sink = Sink::new(format, w, &signals, &window, period)?.with_writer_thread();
            let (sink, t) = ctx.run(sink)?;
            let file = sink.finish()?.into_inner().map_err(|e| e.into_error())?;
            done = Some(t);
            Ok(file)
        }),
        Output::Fst => crate::output::write_atomic_file(out, "FST", |file| {
            let w = std::io::BufWriter::new(file);
            let sink = FstSink::new(w, &signals, &window, period)?;
            let (sink, t) = ctx.run(sink)?;
            let file = sink.finish()?.into_inner().map_err(|e| e.into_error())?;
            done = Some(t);
            Ok(file)
        }),
    };
    written.map_err(|e| match e.downcast_ref::<NothingTraced>() {
        Some(n) => anyhow!("{n}"),
        None => e,
    })?;
    let Traced { result: r, span } = done.context("the run did not finish")?;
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
    // Standard output has no size to read back.
    let wrote = match std::fs::metadata(out) {
        Ok(m) if out.as_os_str() != "-" => {
            format!("wrote {} ({output}, {} bytes)", out.display(), m.len())
        }
        _ => format!("wrote standard output ({output})"),
    };
    outln!(
        "traced {traced} clocks ({start}..{end}, {how}), {selected} signals, \
         scene {}, method {method}: {wrote}",
        scene.name,
    );
    if gtkw {
        let view = gtkw_first_span_view(span, start, end);
        let path = gtkw_path;
        let dump = std::fs::canonicalize(out).unwrap_or_else(|_| out.to_path_buf());
        let text = gtkw_save_file(&GtkwView {
            dump: &dump.display().to_string(),
            signals: &signals,
            selected: &sel,
            timescale: VcdTimescale::from_period_ns(spec.clock.period_ns)?,
            clocks: view,
        });
        write_atomic(&path, |w| Ok(w.write_all(text.as_bytes())?))?;
        outln!(
            "wrote {} (GTKWave save file: {} groups, clocks {view} in view)",
            path.display(),
            gtkw_group_count(&text)
        );
    }
    if r.status.errors != 0 {
        eprintln!("warning: the chip raised {}", r.status.describe());
    }
    Ok(())
}
