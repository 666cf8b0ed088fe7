//! One co-simulation, the same for `shadelsi cosim` and `tests/cosim.rs`: the stimulus is run
//! on the model (a CSV trace, every signal, every clock) and on the RTL under Verilator or
//! Icarus Verilog (the harness writes the same CSV), and the two traces are compared clock by
//! clock with `shadelsi_trace::diff_trace_files` (the comparator of `shadelsi diff-trace`),
//! then the final frame buffers, `done` and the status flags.

use crate::stim::{model_trace, ModelRun, Stimulus};
use crate::tools::{read_fb_dump, require};
use crate::{
    generate, IverilogBuild, Rtl, RtlError, SimResult, SimRun, VerilatorBuild, VerilatorOptions,
};
use shadelsi_spec::Spec;
use shadelsi_trace::{diff_trace_files, DiffReport};
use std::path::{Path, PathBuf};

/// An RTL simulator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Simulator {
    Verilator,
    Icarus,
}

impl Simulator {
    pub fn name(&self) -> &'static str {
        match self {
            Simulator::Verilator => "verilator",
            Simulator::Icarus => "iverilog",
        }
    }
    /// The tools it needs.
    fn tools(&self) -> &'static [&'static str] {
        match self {
            Simulator::Verilator => &["verilator", "make", "g++"],
            Simulator::Icarus => &["iverilog", "vvp"],
        }
    }
}

/// The RTL of a spec, written and built for some simulators.
#[derive(Debug, Clone)]
pub struct Builds {
    pub spec: Spec,
    pub rtl: Rtl,
    /// Where the RTL and the builds are.
    pub dir: PathBuf,
    pub verilator: Option<VerilatorBuild>,
    pub icarus: Option<IverilogBuild>,
}

impl Builds {
    /// Generate the RTL of `spec` into `dir` and build it for each of `sims`, with a
    /// simulation memory of `fb_depth` words. Every tool is checked first: a missing one is
    /// an error naming it before anything runs.
    pub fn new(
        spec: &Spec,
        dir: &Path,
        sims: &[Simulator],
        fb_depth: u64,
    ) -> Result<Builds, RtlError> {
        for s in sims {
            require(s.tools(), &format!("the {} co-simulation", s.name()))?;
        }
        let rtl = generate(spec)?;
        rtl.write(dir)?;
        let fb_depth = fb_depth.max(1);
        let mut b = Builds {
            spec: spec.clone(),
            dir: dir.to_path_buf(),
            verilator: None,
            icarus: None,
            rtl,
        };
        if sims.contains(&Simulator::Verilator) {
            let opts = VerilatorOptions {
                fb_depth,
                ..Default::default()
            };
            b.verilator = Some(VerilatorBuild::build(&b.rtl, dir, "obj_verilator", opts)?);
        }
        if sims.contains(&Simulator::Icarus) {
            b.icarus = Some(IverilogBuild::build(&b.rtl, dir, "tb", fb_depth)?);
        }
        Ok(b)
    }

    /// Run `stim` with a frame-buffer memory of `mem` pixels on the model and under `sim`,
    /// for at most `max_clocks`, and compare. The files (stimulus, both traces, the RTL's
    /// frame buffer) go into `run_dir`.
    pub fn run(
        &self,
        sim: Simulator,
        stim: &Stimulus,
        mem: (u32, u32),
        max_clocks: Option<u64>,
        run_dir: &Path,
    ) -> Result<Outcome, RtlError> {
        std::fs::create_dir_all(run_dir).map_err(|e| RtlError::io(run_dir, e))?;
        let words = run_dir.join("words.hex");
        stim.write(&words, self.spec.bus.width)?;
        let model_csv = run_dir.join("model.csv");
        let model = model_trace(&self.spec, stim, mem, &model_csv, max_clocks)?;
        let csv = run_dir.join(format!("{}.csv", sim.name()));
        let fb = run_dir.join(format!("{}-fb.hex", sim.name()));
        let r = SimRun {
            words,
            mem,
            csv: Some(csv.clone()),
            vcd: None,
            fb: Some(fb.clone()),
            max_clocks,
        };
        let not_built = || RtlError::Other(format!("no {} build", sim.name()));
        let rtl = match sim {
            Simulator::Verilator => self.verilator.as_ref().ok_or_else(not_built)?.run(&r)?,
            Simulator::Icarus => self.icarus.as_ref().ok_or_else(not_built)?.run(&r)?,
        };
        let report =
            diff_trace_files(&model_csv, &csv).map_err(|e| RtlError::Other(e.to_string()))?;
        Ok(Outcome {
            sim,
            rtl_frame_buffer: read_fb_dump(&fb)?,
            model,
            rtl,
            report,
            dir: run_dir.to_path_buf(),
        })
    }
}

/// The result of one co-simulation.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub sim: Simulator,
    pub model: ModelRun,
    pub rtl: SimResult,
    /// The model's trace (A) against the RTL's (B).
    pub report: DiffReport,
    pub rtl_frame_buffer: Vec<u8>,
    /// Where the files are.
    pub dir: PathBuf,
}

impl Outcome {
    pub fn frame_buffer_identical(&self) -> bool {
        self.rtl_frame_buffer == self.model.frame_buffer
    }
    /// The traces, the frame buffers, `done` and the status are the same.
    pub fn identical(&self) -> bool {
        self.difference().is_none()
    }
    /// The first thing that differs, described; None when identical.
    pub fn difference(&self) -> Option<String> {
        let (sim, dir) = (self.sim.name(), self.dir.display());
        if !self.report.is_identical() {
            return Some(format!(
                "{sim}: the RTL trace differs from the model's (files in {dir}):\n{}",
                self.report
            ));
        }
        if !self.frame_buffer_identical() {
            let first = self
                .rtl_frame_buffer
                .iter()
                .zip(&self.model.frame_buffer)
                .position(|(a, b)| a != b);
            return Some(format!(
                "{sim}: the final frame buffers differ (first pixel {first:?}; {} vs {} pixels; files in {dir})",
                self.rtl_frame_buffer.len(),
                self.model.frame_buffer.len()
            ));
        }
        if self.rtl.done != self.model.done || self.rtl.status != self.model.status.errors {
            return Some(format!(
                "{sim}: done/status differ: RTL {} {:#x}, model {} {:#x}",
                self.rtl.done, self.rtl.status, self.model.done, self.model.status.errors
            ));
        }
        None
    }
}

/// The `cosim` command: build the RTL of `spec` in `dir` for `sims` (a memory of `mem`) and
/// co-simulate `stim` under each.
pub fn cosim(
    spec: &Spec,
    stim: &Stimulus,
    mem: (u32, u32),
    max_clocks: Option<u64>,
    dir: &Path,
    sims: &[Simulator],
) -> Result<Vec<Outcome>, RtlError> {
    let b = Builds::new(spec, dir, sims, u64::from(mem.0) * u64::from(mem.1))?;
    sims.iter()
        .map(|&s| b.run(s, stim, mem, max_clocks, dir))
        .collect()
}
