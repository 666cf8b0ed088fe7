//! `shadelsi`: the command-line front end of the shading-LSI simulator. A thin clap layer over
//! the library crates (spec, scene, raster, setup, hw, reference, trace, rtl, lab): each
//! command parses, calls one library function and prints; it owns files, formats, progress
//! and exit codes, and no shading logic or experiment of its own. Nothing depends on it;
//! the library crates must not depend on it.

#[macro_use]
mod output;
mod cmd_bench;
mod cmd_compare;
mod cmd_cosim;
mod cmd_curve;
mod cmd_diff_trace;
mod cmd_machband;
mod cmd_reference;
mod cmd_render;
mod cmd_report;
mod cmd_rtl;
mod cmd_scenes;
mod cmd_setup;
mod cmd_sweep;
mod cmd_trace;
mod cmd_vcd;
mod common;
mod sim;

use clap::{Parser, Subcommand};
use common::{Failed, EXIT_FAIL, EXIT_INPUT};

const EXAMPLES: &str = "\
Examples:
  shadelsi render                                   # default scene, paper's cubic, writes a PNG
  shadelsi render --scene torus --method gouraud --out torus.png
  shadelsi scenes                                   # list the built-in scenes
  shadelsi setup --scene triangle --method kai-cubic --out setup.json
";

#[derive(Parser, Debug)]
#[command(name = "shadelsi", version, about = "Cycle-accurate simulator of a four-adder near-Phong shading LSI", after_help = EXAMPLES)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
    /// kai-adaptive's bound: the most LSB a pixel may differ from kai-cubic's (docs/method.md
    /// section 10).
    #[arg(long, global = true, default_value_t = shadelsi_setup::adaptive::DEFAULT_BOUND.max)]
    adaptive_bound: u8,
    /// kai-adaptive's mean bound: the most LSB a triangle's pixels may differ from kai-cubic's
    /// on average (0 to 65.535, in thousandths).
    #[arg(long, global = true, default_value_t = shadelsi_setup::adaptive::DEFAULT_BOUND.mean())]
    adaptive_mean: f64,
    /// kai-adaptive's edge bound: the most LSB a triangle's float intensity may differ from
    /// kai-cubic's where its edges cross row centres (0 to 65.535, in thousandths).
    #[arg(long, global = true, default_value_t = shadelsi_setup::adaptive::DEFAULT_BOUND.edge())]
    adaptive_edge: f64,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Run the model on a scene and write the frame buffer as a PNG.
    #[command(
        after_help = "Examples:\n  shadelsi render\n  shadelsi render --scene coarse --method gouraud --out coarse.png\n  shadelsi render --scene my-scene.json --spec my-spec.json --json"
    )]
    Render(cmd_render::Args),
    /// Render the scene with the float reference renderer (exact Phong or a method in f64).
    #[command(
        after_help = "Examples:\n  shadelsi reference --method phong --out phong.png\n  shadelsi reference --scene torus --method kai-cubic --rgb --out torus.png"
    )]
    Reference(cmd_reference::Args),
    /// Write the host setup (control points, polynomials, start values, command words) as JSON.
    #[command(
        after_help = "Examples:\n  shadelsi setup --scene triangle --method kai-cubic --out setup.json"
    )]
    Setup(cmd_setup::Args),
    /// Run the model and write a per-clock trace (CSV or JSON Lines).
    #[command(
        after_help = "Examples:\n  shadelsi trace --scene triangle --out t.csv\n  shadelsi trace --out t.jsonl --cycles 1000..2000 --signals array,out.pix\n  shadelsi trace --out t.csv --max-clocks 50000"
    )]
    Trace(cmd_trace::Args),
    /// Run the model and write a VCD or FST waveform for GTKWave.
    #[command(
        after_help = "Examples:\n  shadelsi vcd --scene triangle --out t.vcd        # then: gtkwave t.vcd\n  shadelsi vcd --out w.vcd --cycles 5000..6000\n  shadelsi vcd --out t.fst --gtkw                   # then: gtkwave t.fst t.gtkw"
    )]
    Vcd(cmd_vcd::Args),
    /// Compare the model's image with the float reference (exit 1 when over the bound).
    #[command(
        after_help = "Examples:\n  shadelsi compare --scene torus --method kai-cubic\n  shadelsi compare --against phong --heatmap err.png --json"
    )]
    Compare(cmd_compare::Args),
    /// Compare two per-clock traces and report the first divergence (exit 1 when they differ).
    #[command(
        after_help = "Examples:\n  shadelsi diff-trace traces/triangle-gouraud.csv mine.csv\n  shadelsi diff-trace a.csv b.jsonl --json"
    )]
    DiffTrace(cmd_diff_trace::Args),
    /// Measure Mach bands: derivative and value jumps across shared edges, per method.
    #[command(
        after_help = "Examples:\n  shadelsi machband --scene coarse\n  shadelsi machband --scene torus --methods gouraud,kai-cubic,kai-smooth --json"
    )]
    Machband(cmd_machband::Args),
    /// Sweep register fraction bits and report the error and the span length where 1 LSB breaks.
    #[command(
        after_help = "Examples:\n  shadelsi sweep --group d --bits 16..44 --out sweep-d.png\n  shadelsi sweep --group s --bits 30..48 --json"
    )]
    Sweep(cmd_sweep::Args),
    /// List the built-in scenes.
    #[command(after_help = "Examples:\n  shadelsi scenes\n  shadelsi scenes --json")]
    Scenes(cmd_scenes::Args),
    /// Measure simulator and chip performance.
    #[command(
        after_help = "Examples:\n  shadelsi bench\n  shadelsi bench --json --runs 7\n  shadelsi bench --model-only --triangles 2000"
    )]
    Bench(cmd_bench::Args),
    /// Write the synthesizable Verilog of the chip (from the hw-spec) and its co-simulation harnesses.
    #[command(after_help = "Examples:\n  shadelsi rtl --out rtl/ --lint --synth")]
    Rtl(cmd_rtl::Args),
    /// Co-simulate the RTL (Verilator, Icarus) against the model clock by clock; --bench for speed.
    #[command(
        after_help = "Examples:\n  shadelsi cosim --scene triangle --method kai-cubic --sim both\n  shadelsi cosim --bench"
    )]
    Cosim(cmd_cosim::Args),
    /// The paper's one-dimensional analysis: each method's largest error along a span, per angle.
    #[command(
        after_help = "Examples:\n  shadelsi curve\n  shadelsi curve --angles 10,20,30,45,60,90 --json\n  shadelsi curve --out curve.png"
    )]
    Curve(cmd_curve::Args),
    /// Rebuild the generated tables and figures of docs/results.md and docs/paper.md (--check: verify them).
    #[command(
        after_help = "Examples:\n  shadelsi report\n  shadelsi report --check\n  shadelsi report --only curve,ledger"
    )]
    Report(cmd_report::Args),
}

fn main() {
    let cli = Cli::parse();
    let bound = shadelsi_setup::adaptive::Bound::new(
        cli.adaptive_bound,
        cli.adaptive_mean,
        cli.adaptive_edge,
    );
    let Some(bound) = bound else {
        eprintln!(
            "error: --adaptive-mean {}, --adaptive-edge {}: expected 0 to 65.535 LSB",
            cli.adaptive_mean, cli.adaptive_edge
        );
        std::process::exit(EXIT_INPUT);
    };
    common::set_adaptive_bound(bound);
    output::install_cleanup();
    let r = match cli.cmd {
        Cmd::Render(a) => cmd_render::run(a),
        Cmd::Setup(a) => cmd_setup::run(a),
        Cmd::Scenes(a) => cmd_scenes::run(a),
        Cmd::Reference(a) => cmd_reference::run(a),
        Cmd::Trace(a) => cmd_trace::run(a),
        Cmd::Vcd(a) => cmd_vcd::run(a),
        Cmd::Compare(a) => cmd_compare::run(a),
        Cmd::DiffTrace(a) => cmd_diff_trace::run(a),
        Cmd::Machband(a) => cmd_machband::run(a),
        Cmd::Sweep(a) => cmd_sweep::run(a),
        Cmd::Bench(a) => cmd_bench::run(a),
        Cmd::Rtl(a) => cmd_rtl::run(a),
        Cmd::Cosim(a) => cmd_cosim::run(a),
        Cmd::Curve(a) => cmd_curve::run(a),
        Cmd::Report(a) => cmd_report::run(a),
    };
    output::flush_stdout();
    if let Err(e) = r {
        use std::io::Write;
        let _ = writeln!(std::io::stderr(), "error: {e:#}");
        let code = if e.downcast_ref::<Failed>().is_some() {
            EXIT_FAIL
        } else {
            EXIT_INPUT
        };
        std::process::exit(code);
    }
}
