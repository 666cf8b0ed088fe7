//! The speed of the model against the Verilator build of the RTL on one command stream:
//! simulated clocks per second untraced (the model's fast path, and the model stepped every
//! clock), and with VCD tracing of a first window. What `shadelsi cosim --bench` prints.

use crate::stim::Stimulus;
use crate::tools::require;
use crate::{generate, RtlError, SimRun, VerilatorBuild, VerilatorOptions};
use shadelsi_hw::{Chip, Driver, NoProbe};
use shadelsi_spec::Spec;
use shadelsi_trace::{VcdSink, Window};
use std::path::Path;
use std::time::Instant;

/// What to measure.
#[derive(Debug, Clone, Copy)]
pub struct BenchOptions {
    /// Runs per figure (the median is reported).
    pub runs: usize,
    /// Clocks of the VCD runs (both sides stop there).
    pub vcd_clocks: u64,
}

/// Medians over the runs, in simulated clocks per second.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchReport {
    pub words: usize,
    pub clocks: u64,
    pub runs: usize,
    pub model_clocks_per_s: f64,
    pub verilator_clocks_per_s: f64,
    /// The model stepped with `Chip::step` every clock (no fast path).
    pub model_stepped_clocks_per_s: f64,
    pub vcd_clocks: u64,
    pub model_vcd_clocks_per_s: f64,
    pub verilator_vcd_clocks_per_s: f64,
    pub model_vcd_bytes: u64,
    pub verilator_vcd_bytes: u64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    match v.len() {
        0 => 0.0,
        n if n % 2 == 1 => v[n / 2],
        n => (v[n / 2 - 1] + v[n / 2]) / 2.0,
    }
}

/// The model's clocks and seconds on `words`: the fast path, or stepped every clock.
fn model_rate(spec: &Spec, mem: (u32, u32), words: &[u64], stepped: bool) -> (u64, f64) {
    let mut chip = Chip::new(spec, mem.0, mem.1);
    let mut d = Driver::new(words);
    let t = Instant::now();
    if stepped {
        d.run_stepped(&mut chip, &mut shadelsi_hw::NoProbe, u64::MAX);
    } else {
        d.run(&mut chip, &mut NoProbe, u64::MAX);
    }
    (chip.counters().clocks, t.elapsed().as_secs_f64())
}

/// The model's clocks and seconds with a VCD of the first `clocks` clocks written to `path`.
fn model_vcd_rate(
    spec: &Spec,
    mem: (u32, u32),
    words: &[u64],
    path: &Path,
    clocks: u64,
) -> Result<(u64, f64), RtlError> {
    let mut chip = Chip::new(spec, mem.0, mem.1);
    let mut d = Driver::new(words);
    let f = std::fs::File::create(path).map_err(|e| RtlError::io(path, e))?;
    let f = std::io::BufWriter::with_capacity(1 << 16, f);
    let t = Instant::now();
    let mut sink = VcdSink::new(f, chip.signals(), &Window::all(), spec.clock.period_ns)
        .map_err(|e| RtlError::Other(e.to_string()))?;
    d.run(&mut chip, &mut sink, clocks);
    sink.finish().map_err(|e| RtlError::io(path, e))?;
    Ok((chip.counters().clocks, t.elapsed().as_secs_f64()))
}

fn size(p: &Path) -> u64 {
    std::fs::metadata(p).map(|m| m.len()).unwrap_or(0)
}

/// Build the Verilator harness (untraced and traced) of `spec` in `dir` and measure both
/// sides on `words` with a frame-buffer memory of `mem`.
pub fn bench(
    spec: &Spec,
    words: &[u64],
    mem: (u32, u32),
    o: BenchOptions,
    dir: &Path,
) -> Result<BenchReport, RtlError> {
    require(&["verilator", "make", "g++"], "the Verilator benchmark")?;
    let runs = o.runs.max(1);
    let rtl = generate(spec)?;
    rtl.write(dir)?;
    let words_path = dir.join("words.hex");
    Stimulus::from_words(words).write(&words_path, spec.bus.width)?;
    let fb_depth = (u64::from(mem.0) * u64::from(mem.1)).max(1);
    let opts = VerilatorOptions {
        fb_depth,
        ..Default::default()
    };
    let plain = VerilatorBuild::build(&rtl, dir, "obj_plain", opts)?;
    let traced_opts = VerilatorOptions {
        trace: true,
        trace_depth: 1,
        ..opts
    };
    let traced = VerilatorBuild::build(&rtl, dir, "obj_trace", traced_opts)?;
    let (mvcd, vvcd) = (dir.join("model.vcd"), dir.join("verilator.vcd"));
    let mut r = BenchReport {
        words: words.len(),
        clocks: 0,
        runs,
        model_clocks_per_s: 0.0,
        verilator_clocks_per_s: 0.0,
        model_stepped_clocks_per_s: 0.0,
        vcd_clocks: 0,
        model_vcd_clocks_per_s: 0.0,
        verilator_vcd_clocks_per_s: 0.0,
        model_vcd_bytes: 0,
        verilator_vcd_bytes: 0,
    };
    let mut v: [Vec<f64>; 5] = Default::default();
    for _ in 0..runs {
        let (c, s) = model_rate(spec, mem, words, false);
        r.clocks = c;
        v[0].push(c as f64 / s);
        let (c2, s2) = model_rate(spec, mem, words, true);
        if c2 != c {
            return Err(RtlError::Other(format!(
                "the model stepped clock by clock took {c2} clocks, the fast path {c}"
            )));
        }
        v[1].push(c2 as f64 / s2);
        let run = SimRun {
            words: words_path.clone(),
            mem,
            ..Default::default()
        };
        let p = plain.run(&run)?;
        if p.clocks != c {
            return Err(RtlError::Other(format!(
                "the Verilator run took {} clocks, the model {c}",
                p.clocks
            )));
        }
        v[2].push(p.clocks as f64 / p.seconds);
        let (c, s) = model_vcd_rate(spec, mem, words, &mvcd, o.vcd_clocks)?;
        r.vcd_clocks = c;
        v[3].push(c as f64 / s);
        r.model_vcd_bytes = size(&mvcd);
        let t = traced.run(&SimRun {
            vcd: Some(vvcd.clone()),
            max_clocks: Some(o.vcd_clocks),
            ..run
        })?;
        v[4].push(t.clocks as f64 / t.seconds);
        r.verilator_vcd_bytes = size(&vvcd);
        let _ = std::fs::remove_file(&mvcd);
        let _ = std::fs::remove_file(&vvcd);
    }
    let [m, ms, vp, mv, vv] = v.map(median);
    r.model_clocks_per_s = m;
    r.model_stepped_clocks_per_s = ms;
    r.verilator_clocks_per_s = vp;
    r.model_vcd_clocks_per_s = mv;
    r.verilator_vcd_clocks_per_s = vv;
    Ok(r)
}
