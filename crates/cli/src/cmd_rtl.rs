//! `shadelsi rtl`: write the synthesizable Verilog-2005 of the chip, generated from the
//! hw-spec, with the co-simulation harnesses (a Verilator C++ main and an Icarus testbench).
//! `--lint` runs `verilator --lint-only -Wall` on it, `--synth` runs yosys and prints the cell
//! count; both work with a relative or an absolute `--out` ([`shadelsi_rtl::write_and_check`]).
//! docs/rtl.md describes the design.

use crate::common::load_spec;
use crate::output::write_dir_atomic;
use anyhow::{anyhow, Result};
use shadelsi_rtl::{write_and_check, FileKind};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output directory (created if missing).
    #[arg(long, default_value = "rtl")]
    pub out: PathBuf,
    /// Hardware specification file (default: the built-in hw-spec/shadelsi.json).
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// Generate a chip with only this mode (e.g. `cubic2`), for the hardware cost per mode.
    #[arg(long, value_name = "MODE")]
    pub mode: Option<String>,
    /// Lint the result with `verilator --lint-only -Wall` (fails on any warning).
    #[arg(long)]
    pub lint: bool,
    /// Synthesize the result with yosys and print the cell count.
    #[arg(long)]
    pub synth: bool,
}

pub fn run(a: Args) -> Result<()> {
    let spec = load_spec(a.spec.as_deref())?;
    // Written and checked in a temporary sibling, moved into place only when all passed: a
    // failed write or `--lint` leaves nothing.
    let c = write_dir_atomic(&a.out, |dir| {
        let mut c =
            write_and_check(&spec, a.mode.as_deref(), dir, a.lint, a.synth).map_err(|e| {
                anyhow!(
                    "{}",
                    e.to_string()
                        .replace(&*dir.to_string_lossy(), &a.out.to_string_lossy())
                )
            })?;
        for cmd in &mut c.lint {
            *cmd = cmd.replace(&*dir.to_string_lossy(), &a.out.to_string_lossy());
        }
        Ok(c)
    })?;
    let list = |k: &[FileKind]| c.rtl.names(k).join(", ");
    outln!(
        "wrote {} (spec {}{}): RTL {}; simulation {}; harnesses {}",
        a.out.display(),
        c.spec.name,
        a.mode
            .as_ref()
            .map(|m| format!(", mode {m} only"))
            .unwrap_or_default(),
        list(&[FileKind::Synth]),
        list(&[FileKind::Sim]),
        list(&[FileKind::VerilatorMain, FileKind::IcarusTb]),
    );
    for cmd in &c.lint {
        outln!("lint clean: {cmd}");
    }
    for (macro_table, r) in &c.synth {
        outln!(
            "yosys synth -flatten -top {}: {} cells ({} flip-flops){}",
            shadelsi_rtl::TOP,
            r.cells,
            r.flops(),
            if *macro_table {
                ", power table as a RAM macro"
            } else {
                ", power table as flip-flops"
            }
        );
    }
    Ok(())
}
