//! Synthesizable Verilog-2005 of the shadelsi shading LSI, generated from the hw-spec, and the
//! lock-step co-simulation of that RTL against the cycle-level model.
//!
//! - [`generate`] turns a [`Spec`] into the RTL files: the synthesizable chip
//!   (`shadelsi_chip`, `shadelsi_fifo`, `shadelsi_table`), the simulation-only memory and top
//!   (`shadelsi_fbmem`, `shadelsi_sim`), a Verilator C++ main and an Icarus testbench.
//! - [`stim`] is the stimulus both sides share (command words, and `wait` points), and the
//!   model side of a co-simulation: the same drive, a CSV trace through `shadelsi_trace`.
//! - [`cosim`] is one co-simulation (the model's trace against an RTL simulator's, the frame
//!   buffers, the status), which `shadelsi cosim` and `tests/cosim.rs` both run.
//! - [`bench`] measures the model against the Verilator build (`shadelsi cosim --bench`).
//! - [`tools`] runs verilator, iverilog/vvp and yosys: lint, synthesis, builds and runs. A
//!   missing tool is an error naming it and `scripts/install-hdl-tools.sh`.
//!
//! Every width in the RTL is a `localparam` whose value comes from the spec (see
//! [`params::Params`]); the mode table and command schedules are generated from
//! `spec.modes()`. docs/rtl.md describes the design and the co-simulation.
//!
//! It uses the spec, the model (the golden reference it is compared with) and the trace crate;
//! it must not depend on the scene, setup, reference or CLI crates.

pub mod bench;
pub mod cosim;
pub mod harness;
pub mod params;
pub mod stim;
pub mod tools;
pub mod verilog;

use shadelsi_spec::Spec;
use std::path::{Path, PathBuf};

pub use params::Params;
pub use stim::{model_trace, run_model, Entry, ModelRun, Stimulus};
pub use tools::{
    lint, synth, IverilogBuild, SimResult, SimRun, SynthReport, VerilatorBuild, VerilatorOptions,
};

/// The synthesizable top module.
pub const TOP: &str = "shadelsi_chip";
/// The simulation top (chip and frame-buffer memory) the harnesses drive.
pub const SIM_TOP: &str = "shadelsi_sim";
/// The Icarus testbench module.
pub const TB_TOP: &str = "tb_shadelsi";
/// The script that installs the HDL tools.
pub const INSTALL_SCRIPT: &str = "scripts/install-hdl-tools.sh";

/// Errors of generation and of the tool runs.
#[derive(Debug, thiserror::Error)]
pub enum RtlError {
    /// The spec uses something the generator does not implement.
    #[error("the RTL generator does not support this spec: {0}")]
    Unsupported(String),
    /// A tool is not installed.
    #[error("`{tool}` is not installed (needed for {what}); install verilator, iverilog and yosys with `{INSTALL_SCRIPT}` (Debian, as root)")]
    MissingTool { tool: String, what: String },
    /// A tool ran and failed.
    #[error("{tool} failed ({status}):\n{output}")]
    ToolFailed {
        tool: String,
        status: String,
        output: String,
    },
    /// Lint produced warnings.
    #[error("verilator --lint-only -Wall reported warnings:\n{0}")]
    Lint(String),
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{0}")]
    Other(String),
}

impl RtlError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> RtlError {
        RtlError::Io {
            path: path.display().to_string(),
            source,
        }
    }
}

/// What a generated file is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// Synthesizable RTL of the chip.
    Synth,
    /// Simulation-only Verilog (the memory model and the simulation top).
    Sim,
    /// The Verilator C++ main.
    VerilatorMain,
    /// The Icarus testbench.
    IcarusTb,
    /// A yosys script.
    Script,
}

/// One generated file.
#[derive(Debug, Clone)]
pub struct RtlFile {
    pub name: String,
    pub kind: FileKind,
    pub text: String,
}

/// The generated RTL and harnesses of one spec.
#[derive(Debug, Clone)]
pub struct Rtl {
    pub params: Params,
    pub files: Vec<RtlFile>,
}

/// Generate the RTL of `spec`.
pub fn generate(spec: &Spec) -> Result<Rtl, RtlError> {
    let p = Params::new(spec)?;
    let f = |name: &str, kind: FileKind, text: String| RtlFile {
        name: name.to_string(),
        kind,
        text,
    };
    let files = vec![
        f("shadelsi_chip.v", FileKind::Synth, verilog::chip(&p)),
        f("shadelsi_fifo.v", FileKind::Synth, verilog::fifo(&p)),
        f("shadelsi_table.v", FileKind::Synth, verilog::table(&p)),
        f("shadelsi_fbmem.v", FileKind::Sim, verilog::fbmem(&p)),
        f("shadelsi_sim.v", FileKind::Sim, verilog::sim(&p)),
        f(
            "sim_main.cpp",
            FileKind::VerilatorMain,
            harness::verilator_main(&p),
        ),
        f(
            "tb_shadelsi.v",
            FileKind::IcarusTb,
            harness::iverilog_tb(&p),
        ),
        f("synth.ys", FileKind::Script, tools::synth_script(false)),
        f(
            "synth_table_macro.ys",
            FileKind::Script,
            tools::synth_script(true),
        ),
    ];
    Ok(Rtl { params: p, files })
}

impl Rtl {
    /// Write every file into `dir` (created if missing).
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, RtlError> {
        std::fs::create_dir_all(dir).map_err(|e| RtlError::io(dir, e))?;
        let mut out = Vec::new();
        for f in &self.files {
            let path = dir.join(&f.name);
            std::fs::write(&path, &f.text).map_err(|e| RtlError::io(&path, e))?;
            out.push(path);
        }
        Ok(out)
    }

    /// Names of the files of `kinds`.
    pub fn names(&self, kinds: &[FileKind]) -> Vec<String> {
        self.files
            .iter()
            .filter(|f| kinds.contains(&f.kind))
            .map(|f| f.name.clone())
            .collect()
    }
}

/// The spec with its mode table reduced to one mode: the RTL of a chip that only has that mode
/// (for the hardware cost per mode).
pub fn spec_for_mode(spec: &Spec, mode: &str) -> Result<Spec, RtlError> {
    let mut s = spec.clone();
    s.modes.retain(|m| m.name == mode);
    if s.modes.is_empty() {
        return Err(RtlError::Other(format!(
            "no mode `{mode}`; the spec has {}",
            spec.modes
                .iter()
                .map(|m| m.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    s.validate("<reduced spec>")
        .map_err(|e| RtlError::Other(e.to_string()))?;
    Ok(s)
}

/// What [`write_and_check`] did: the spec the RTL was generated from, the RTL, the lint
/// commands that ran clean, and the synthesis reports (power table as a RAM macro, then as
/// flip-flops).
#[derive(Debug, Clone)]
pub struct Checked {
    pub spec: Spec,
    pub rtl: Rtl,
    pub lint: Vec<String>,
    pub synth: Vec<(bool, SynthReport)>,
}

/// The `rtl` command: generate the RTL of `spec` (or of a chip with only `mode`), write it
/// into `dir`, and lint and/or synthesize it there. `dir` may be relative or absolute.
pub fn write_and_check(
    spec: &Spec,
    mode: Option<&str>,
    dir: &Path,
    lint: bool,
    synth: bool,
) -> Result<Checked, RtlError> {
    let spec = match mode {
        Some(m) => spec_for_mode(spec, m)?,
        None => spec.clone(),
    };
    let rtl = generate(&spec)?;
    rtl.write(dir)?;
    let lint = if lint {
        tools::lint(&rtl, dir)?
    } else {
        Vec::new()
    };
    let mut reports = Vec::new();
    if synth {
        for macro_table in [true, false] {
            reports.push((macro_table, tools::synth(dir, macro_table)?));
        }
    }
    Ok(Checked {
        spec,
        rtl,
        lint,
        synth: reports,
    })
}
