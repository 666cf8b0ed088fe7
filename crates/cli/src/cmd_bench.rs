//! `shadelsi bench`: simulator speed (model clocks per second, untraced and traced; setup
//! triangles per second; reference pixels per second) and the chip's own figure of merit
//! (pixels per clock per built-in scene and mode). Every figure is the median of `--runs`.
//! The measuring is `shadelsi_lab::bench`; this parses and prints.

use crate::common::load_spec;
use anyhow::Result;
use shadelsi_lab::bench::{Bench, BenchOptions, BenchReport, ModelFigures, SceneFigures};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Runs per figure (the median is reported).
    #[arg(long, default_value_t = 5, value_parser = crate::common::at_least_one)]
    pub runs: usize,
    /// Triangles in the synthetic stress mesh (setup and model throughput).
    #[arg(long, default_value_t = 100_000)]
    pub triangles: usize,
    /// Most triangles --triangles may ask for.
    #[arg(long, value_name = "N", default_value_t = shadelsi_scene::DEFAULT_MAX_TRIANGLES)]
    pub max_triangles: u64,
    /// Hardware specification file (default: the built-in one).
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// Skip the per-scene pixels-per-clock table.
    #[arg(long)]
    pub no_scenes: bool,
    /// Measure only the untraced model (setup once, then the model `--runs` times).
    #[arg(long)]
    pub model_only: bool,
}

pub fn run(a: Args) -> Result<()> {
    let spec = load_spec(a.spec.as_deref())?;
    let opts = BenchOptions {
        runs: a.runs,
        triangles: crate::common::stress_triangles(a.triangles, a.max_triangles)?,
        scenes: !a.no_scenes,
        model_only: a.model_only,
    };
    let bench = shadelsi_lab::bench::run(&spec, &opts)?;
    if a.json {
        // Through a JSON value: its keys print in sorted order, as they always have.
        outln!("{}", serde_json::to_value(&bench)?);
        return Ok(());
    }
    match &bench {
        Bench::Model(m) => print_model_only(m),
        Bench::Full(r) => print_report(&spec.name, r),
    }
    Ok(())
}

fn print_model_only(m: &ModelFigures) {
    outln!("model, no probe: {:.1} M clocks/s (median of {}) over {} clocks, {:.3} pixels/clock; with a new chip each run {:.1} M clocks/s; {} build",
        m.model_clocks_per_s / 1e6, m.runs, m.model_clocks, m.stress_pixels_per_clock, m.model_new_chip_clocks_per_s / 1e6, m.model_build);
}

fn print_report(spec_name: &str, r: &BenchReport) {
    let m = &r.model;
    outln!(
        "shadelsi bench: median of {} runs, spec {spec_name}",
        m.runs
    );
    outln!(
        "  stress mesh: {} triangles at {}x{}, kai-cubic, {} spans, {} words",
        m.stress_triangles,
        r.stress_size[0],
        r.stress_size[1],
        r.stress_spans,
        r.stress_words
    );
    outln!(
        "  setup            {:>8.3} s  = {:>12.0} triangles/s  {:>12.0} spans/s",
        r.setup_seconds,
        r.setup_triangles_per_s,
        r.setup_spans_per_s
    );
    outln!(
        "  model, no probe  {:>12.1} M clocks/s over {} clocks ({:.3} pixels/clock); {:.1} M with a new chip each run; {} build",
        m.model_clocks_per_s / 1e6,
        m.model_clocks,
        m.stress_pixels_per_clock,
        m.model_new_chip_clocks_per_s / 1e6,
        m.model_build
    );
    outln!("  first {} clocks: untraced {:.1} M clocks/s, CSV {:.2} M clocks/s ({:.1}x slower), VCD {:.2} M clocks/s ({:.1}x slower), FST {:.2} M clocks/s ({:.1}x slower)",
        r.trace_window_clocks, r.model_window_clocks_per_s / 1e6, r.csv_trace_clocks_per_s / 1e6, r.csv_slowdown,
        r.vcd_clocks_per_s / 1e6, r.vcd_slowdown, r.fst_clocks_per_s / 1e6, r.fst_slowdown);
    outln!(
        "  the same clocks, VCD of `{}` only: {:.2} M clocks/s ({:.1}x slower), {:.1} MB",
        r.vcd_selected_signals,
        r.vcd_selected_clocks_per_s / 1e6,
        r.vcd_selected_slowdown,
        r.vcd_selected_bytes as f64 / 1e6
    );
    outln!(
        "  trace files of those clocks: CSV {:.1} MB, VCD {:.1} MB, FST {:.1} MB",
        r.csv_bytes as f64 / 1e6,
        r.vcd_bytes as f64 / 1e6,
        r.fst_bytes as f64 / 1e6
    );
    outln!(
        "  reference (phong) {:>11.1} M pixels/s",
        r.reference_pixels_per_s / 1e6
    );
    if !r.scenes.is_empty() {
        print_scenes(&r.scenes);
    }
}

fn print_scenes(scenes: &[SceneFigures]) {
    outln!(
        "\n  {:<14} {:<11} {:<14} {:>8} {:>9} {:>7} {:>9} {:>9}",
        "scene",
        "method",
        "modes",
        "pixels",
        "clocks",
        "px/clk",
        "excl.tbl",
        "avg span"
    );
    for r in scenes {
        outln!(
            "  {:<14} {:<11} {:<14} {:>8} {:>9} {:>7.3} {:>9.3} {:>9.1}",
            r.scene,
            r.method,
            r.modes.join(","),
            r.pixels,
            r.clocks,
            r.pixels_per_clock,
            r.pixels_per_clock_excl_table_load,
            r.avg_span
        );
    }
}
