//! `shadelsi cosim`: lock-step co-simulation of the generated RTL against the model. Sets up
//! the scene (or reads a stimulus file) and hands it to [`shadelsi_rtl::cosim::cosim`], which
//! builds the RTL under Verilator and/or Icarus Verilog in a temporary directory, runs the
//! model and each simulator, and compares the traces through the comparator of `shadelsi
//! diff-trace` (and the final frame buffers); `tests/cosim.rs` runs the same code. Exit 0
//! when every trace is identical, 1 on a difference, 2 when a tool is missing (the message
//! names it and `scripts/install-hdl-tools.sh`).
//!
//! `--bench` ([`shadelsi_rtl::bench::bench`]) measures simulated clocks per second of the
//! model and of the Verilator build of the RTL on the same command stream, untraced and with
//! VCD tracing.

use crate::common::{load_scene, load_spec, parse_method, Failed, SceneLimits};
use crate::sim::do_setup;
use anyhow::{anyhow, bail, Context, Result};
use serde_json::json;
use shadelsi_rtl::bench::{bench as run_bench, BenchOptions};
use shadelsi_rtl::cosim::{cosim, Simulator};
use shadelsi_rtl::Stimulus;
use shadelsi_scene::ScreenScene;
use shadelsi_setup::SetupOptions;
use shadelsi_spec::Spec;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scene resource limits.
    #[command(flatten)]
    pub limits: SceneLimits,
    /// A scene file (JSON) or the name of a built-in scene (`shadelsi scenes` lists them).
    #[arg(long, default_value = shadelsi_scene::DEFAULT_SCENE)]
    pub scene: String,
    /// Shading method: gouraud, bishop, kai-quad, kai-cubic, kai-smooth, kai-adaptive.
    #[arg(long, default_value = "kai-cubic")]
    pub method: String,
    /// Hardware specification file (default: the built-in hw-spec/shadelsi.json).
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// Which RTL simulator(s) to run.
    #[arg(long, default_value = "both", value_name = "verilator|iverilog|both")]
    pub sim: String,
    /// Drive this stimulus file (hex words, `wait` lines) instead of the scene's words; the
    /// frame-buffer size comes from --mem.
    #[arg(long, value_name = "FILE")]
    pub words: Option<PathBuf>,
    /// Frame-buffer memory size for --words, `WxH`.
    #[arg(long, value_name = "WxH")]
    pub mem: Option<String>,
    /// The most memory --mem may ask for, in MiB (the frame-buffer memories of the model
    /// and the harnesses, estimated per pixel and checked before anything is allocated).
    #[arg(long, value_name = "MIB", default_value_t = 1024)]
    pub mem_limit: u64,
    /// Write the scene's command words (one hex word a line, the harnesses' input) and stop.
    #[arg(long, value_name = "FILE")]
    pub dump_words: Option<PathBuf>,
    /// Stop both sides after N clocks (a window of a long run).
    #[arg(long, value_name = "N")]
    pub max_clocks: Option<u64>,
    /// Keep the RTL, builds and traces in this directory instead of a temporary one.
    #[arg(long, value_name = "DIR")]
    pub keep: Option<PathBuf>,
    /// Speed benchmark: the model against the Verilator build, untraced and with VCD.
    #[arg(long)]
    pub bench: bool,
    /// Benchmark: runs per figure (the median is reported).
    #[arg(long, default_value_t = 3, value_parser = crate::common::at_least_one)]
    pub runs: usize,
    /// Benchmark: triangles of the synthetic stress scene (1920x1080, kai-cubic) that makes
    /// the command stream, unless --scene is given explicitly.
    #[arg(long, default_value_t = 30_000)]
    pub triangles: usize,
    /// Benchmark: use --scene/--method instead of the stress scene.
    #[arg(long)]
    pub bench_scene: bool,
    /// Benchmark: clocks of the VCD runs (both sides stop there; the files are large).
    #[arg(long, default_value_t = 1_000_000)]
    pub vcd_clocks: u64,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

fn sims(s: &str) -> Result<Vec<Simulator>> {
    Ok(match s {
        "verilator" => vec![Simulator::Verilator],
        "iverilog" | "icarus" => vec![Simulator::Icarus],
        "both" => vec![Simulator::Verilator, Simulator::Icarus],
        _ => bail!("--sim: unknown simulator `{s}`, expected verilator, iverilog or both"),
    })
}

/// Bytes a frame-buffer pixel of --mem costs, estimated over the model and the harnesses
/// (each side holds the memory as words; Verilator and Icarus their own copies).
const MEM_BYTES_PER_PIXEL: u64 = 4;

/// `WxH`, refused before anything is allocated when it needs more than `limit_mib`.
fn parse_mem(s: &str, limit_mib: u64) -> Result<(u32, u32)> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| anyhow!("--mem: expected WxH, got `{s}`"))?;
    let (w, h): (u32, u32) = (
        w.trim().parse().context("--mem: width")?,
        h.trim().parse().context("--mem: height")?,
    );
    let need = u64::from(w) * u64::from(h) * MEM_BYTES_PER_PIXEL;
    let limit = limit_mib.saturating_mul(1 << 20);
    if w == 0 || h == 0 {
        bail!("--mem: {w}x{h} has no pixels, expected a width and a height of at least 1");
    }
    if need > limit {
        bail!(
            "--mem: {w}x{h} needs about {} MiB (at {MEM_BYTES_PER_PIXEL} bytes a pixel), over the limit of {limit_mib} MiB; raise it with --mem-limit MIB",
            need.div_ceil(1 << 20)
        );
    }
    Ok((w, h))
}

/// The working directory: --keep, or a temporary one removed at the end.
fn workdir(keep: &Option<PathBuf>) -> Result<(PathBuf, Option<tempfile::TempDir>)> {
    match keep {
        Some(d) => {
            std::fs::create_dir_all(d).with_context(|| format!("{}", d.display()))?;
            // The tools run in subdirectories: they need the absolute path.
            let abs = d
                .canonicalize()
                .with_context(|| format!("{}", d.display()))?;
            Ok((abs, None))
        }
        None => {
            let t = tempfile::Builder::new()
                .prefix("shadelsi-cosim-")
                .tempdir()?;
            Ok((t.path().to_path_buf(), Some(t)))
        }
    }
}

fn scene_words(spec: &Spec, a: &Args) -> Result<(ScreenScene, Vec<u64>)> {
    let scene = load_scene(&a.scene, spec, &a.limits)?;
    let method = parse_method("--method", &a.method)?;
    let s = do_setup(spec, &scene, method, SetupOptions::default())?;
    Ok((scene, s.words))
}

/// The stimulus, a description of it, and the frame-buffer memory size.
fn stimulus(spec: &Spec, a: &Args) -> Result<(String, Stimulus, (u32, u32))> {
    Ok(match &a.words {
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("{}", p.display()))?;
            let stim = Stimulus::parse(&text).map_err(|e| anyhow!("{}: {e}", p.display()))?;
            let mem = parse_mem(
                a.mem.as_deref().ok_or_else(|| {
                    anyhow!("--words needs --mem WxH (the frame-buffer memory size)")
                })?,
                a.mem_limit,
            )?;
            (p.display().to_string(), stim, mem)
        }
        None => {
            let (scene, words) = scene_words(spec, a)?;
            (
                format!("scene {}, method {}", scene.name, a.method),
                Stimulus::from_words(&words),
                (scene.width, scene.height),
            )
        }
    })
}

pub fn run(a: Args) -> Result<()> {
    let spec = load_spec(a.spec.as_deref())?;
    if a.bench {
        return bench(&spec, &a);
    }
    let sims = sims(&a.sim)?;
    if a.max_clocks == Some(0) {
        bail!("--max-clocks: must be at least 1");
    }
    let (what, stim, mem) = stimulus(&spec, &a)?;
    if let Some(p) = &a.dump_words {
        let text = stim.to_text(spec.bus.width);
        crate::common::write_atomic(p, |w| Ok(w.write_all(text.as_bytes())?))?;
        outln!(
            "{what}: wrote {} stimulus entries to {}",
            stim.entries.len(),
            p.display()
        );
        return Ok(());
    }
    let (dir, _tmp) = workdir(&a.keep)?;
    let outcomes =
        cosim(&spec, &stim, mem, a.max_clocks, &dir, &sims).map_err(|e| anyhow!("{e}"))?;
    let m = &outcomes[0].model;
    if a.json {
        // JSON mode: standard output holds the JSON object alone.
        eprintln!(
            "{what}: model {} clocks{}",
            m.clocks,
            if m.done {
                ""
            } else {
                " (stopped at --max-clocks)"
            }
        );
    } else {
        outln!(
            "{what}: model {} clocks{} ({})",
            m.clocks,
            if m.done {
                ""
            } else {
                " (stopped at --max-clocks)"
            },
            m.status.describe()
        );
    }
    let mut failed = Vec::new();
    let mut results = Vec::new();
    for o in &outcomes {
        let name = o.sim.name();
        let same = o.identical();
        if a.json {
            results.push(json!({"sim": name, "identical": same,
                "frame_buffer_identical": o.frame_buffer_identical(),
                "clocks": o.rtl.clocks, "report": o.report}));
        } else if same {
            outln!(
                "{name}: identical to the model: {} clocks x {} signals; frame buffer identical",
                o.report.clocks_compared,
                o.report.signals_compared
            );
        }
        if let Some(d) = o.difference() {
            if !a.json {
                outln!("{name}: differs from the model\n{d}");
            }
            failed.push(name);
        }
    }
    if a.json {
        outln!(
            "{}",
            json!({"stimulus": what, "model_clocks": m.clocks, "results": results})
        );
    }
    if a.keep.is_some() && a.json {
        eprintln!("kept the RTL, builds and traces in {}", dir.display());
    } else if a.keep.is_some() {
        outln!("kept the RTL, builds and traces in {}", dir.display());
    }
    if !failed.is_empty() {
        return Err(Failed(format!(
            "the RTL differs from the model under {}",
            failed.join(" and ")
        ))
        .into());
    }
    Ok(())
}

/// The benchmark's command stream: the scene's, or the stress scene's.
fn bench_words(spec: &Spec, a: &Args) -> Result<(String, (u32, u32), Vec<u64>)> {
    if a.bench_scene {
        let (scene, words) = scene_words(spec, a)?;
        let what = format!("scene {}, method {}", scene.name, a.method);
        return Ok((what, (scene.width, scene.height), words));
    }
    let scene = shadelsi_lab::bench::stress_scene(crate::common::stress_triangles(
        a.triangles,
        a.limits.max_triangles,
    )?);
    let s = do_setup(
        spec,
        &scene,
        shadelsi_setup::Method::KaiCubic,
        SetupOptions {
            skip_triangles: true,
            ..Default::default()
        },
    )?;
    let what = format!(
        "stress scene, {} triangles, {}x{}, kai-cubic",
        scene.triangle_count(),
        scene.width,
        scene.height
    );
    Ok((what, (scene.width, scene.height), s.words))
}

fn bench(spec: &Spec, a: &Args) -> Result<()> {
    let (what, mem, words) = bench_words(spec, a)?;
    let (dir, _tmp) = workdir(&a.keep)?;
    eprintln!(
        "building the Verilator harness (untraced and --trace) in {}",
        dir.display()
    );
    let o = BenchOptions {
        runs: a.runs,
        vcd_clocks: a.vcd_clocks,
    };
    let r = run_bench(spec, &words, mem, o, &dir).map_err(|e| anyhow!("{e}"))?;
    let (mp, vp, ms) = (
        r.model_clocks_per_s,
        r.verilator_clocks_per_s,
        r.model_stepped_clocks_per_s,
    );
    let (mv, vv) = (r.model_vcd_clocks_per_s, r.verilator_vcd_clocks_per_s);
    if a.json {
        outln!(
            "{}",
            json!({"stream": what, "words": r.words, "clocks": r.clocks, "runs": r.runs,
                "model_clocks_per_s": mp, "verilator_clocks_per_s": vp, "untraced_ratio": mp / vp,
                "model_stepped_clocks_per_s": ms, "stepped_ratio": ms / vp,
                "vcd_clocks": r.vcd_clocks, "model_vcd_clocks_per_s": mv,
                "verilator_vcd_clocks_per_s": vv, "vcd_ratio": mv / vv,
                "model_vcd_bytes": r.model_vcd_bytes, "verilator_vcd_bytes": r.verilator_vcd_bytes})
        );
        return Ok(());
    }
    outln!(
        "stream: {what}: {} words, {} clocks; median of {} runs",
        r.words,
        r.clocks,
        r.runs
    );
    outln!(
        "untraced:   model {:8.2} M clocks/s   verilator {:8.2} M clocks/s   model/verilator {:.2}x",
        mp / 1e6,
        vp / 1e6,
        mp / vp
    );
    outln!(
        "untraced, model stepped every clock (Chip::step, no stretch fast path): {:8.2} M clocks/s   model/verilator {:.2}x",
        ms / 1e6,
        ms / vp
    );
    outln!(
        "VCD ({} clocks): model {:8.2} M clocks/s   verilator {:8.2} M clocks/s   model/verilator {:.2}x   (files {} / {} bytes)",
        r.vcd_clocks,
        mv / 1e6,
        vv / 1e6,
        mv / vv,
        r.model_vcd_bytes,
        r.verilator_vcd_bytes
    );
    Ok(())
}
