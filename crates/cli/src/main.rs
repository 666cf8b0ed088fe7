//! `shadelsi`: the command-line front end of the shading-LSI simulator. A thin clap layer over
//! the library crates (spec, scene, raster, setup, hw, reference, trace); it owns files,
//! formats, progress and exit codes, and no shading logic of its own.

mod cmd_bench;
mod cmd_compare;
mod cmd_cosim;
mod cmd_diff_trace;
mod cmd_machband;
mod cmd_reference;
mod cmd_render;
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
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Run the model on a scene and write the frame buffer as a PNG.
    Render(cmd_render::Args),
    /// Render the scene with the float reference renderer (exact Phong or a method in f64).
    Reference(cmd_reference::Args),
    /// Write the host setup (control points, polynomials, start values, command words) as JSON.
    Setup(cmd_setup::Args),
    /// Run the model and write a per-clock trace (CSV or JSON Lines).
    Trace(cmd_trace::Args),
    /// Run the model and write a VCD waveform for GTKWave.
    Vcd(cmd_vcd::Args),
    /// Compare the model's image with the float reference (exit 1 when over the bound).
    Compare(cmd_compare::Args),
    /// Compare two per-clock traces and report the first divergence (exit 1 when they differ).
    DiffTrace(cmd_diff_trace::Args),
    /// Measure Mach bands: derivative and value jumps across shared edges, per method.
    Machband(cmd_machband::Args),
    /// Sweep register fraction bits and report the error and the span length where 1 LSB breaks.
    Sweep(cmd_sweep::Args),
    /// List the built-in scenes.
    Scenes(cmd_scenes::Args),
    /// Measure simulator and chip performance.
    Bench(cmd_bench::Args),
    /// Write the synthesizable Verilog of the chip (from the hw-spec) and its co-simulation harnesses.
    Rtl(cmd_rtl::Args),
    /// Co-simulate the RTL (Verilator, Icarus) against the model clock by clock; --bench for speed.
    Cosim(cmd_cosim::Args),
}

fn main() {
    let cli = Cli::parse();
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
    };
    if let Err(e) = r {
        eprintln!("error: {e:#}");
        let code = if e.downcast_ref::<Failed>().is_some() {
            EXIT_FAIL
        } else {
            EXIT_INPUT
        };
        std::process::exit(code);
    }
}
