//! `shadelsi cosim`: lock-step co-simulation of the generated RTL against the model. Sets up
//! the scene, runs the model to a CSV trace, builds and runs the RTL under Verilator and/or
//! Icarus Verilog in a temporary directory, and compares each RTL trace with the model's
//! through the same comparator as `shadelsi diff-trace` (and the final frame buffers). Exit 0
//! when every trace is identical, 1 on a difference, 2 when a tool is missing (the message
//! names it and `scripts/install-hdl-tools.sh`).
//!
//! `--bench` measures simulated clocks per second of the model and of the Verilator build of
//! the RTL on the same command stream, untraced and with VCD tracing.

use crate::common::{load_spec, median, parse_method, Failed};
use crate::sim::do_setup;
use anyhow::{anyhow, bail, Context, Result};
use serde_json::json;
use shadelsi_hw::{Chip, Driver, NoProbe};
use shadelsi_rtl::tools::{read_fb_dump, require};
use shadelsi_rtl::{
    generate, model_trace, IverilogBuild, Rtl, SimRun, Stimulus, VerilatorBuild, VerilatorOptions,
};
use shadelsi_scene::ScreenScene;
use shadelsi_setup::SetupOptions;
use shadelsi_spec::Spec;
use shadelsi_trace::{diff_trace_files, VcdSink, Window};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scene file (JSON) or the name of a built-in scene (`shadelsi scenes` lists them).
    #[arg(long, default_value = shadelsi_scene::DEFAULT_SCENE)]
    pub scene: String,
    /// Shading method: gouraud, bishop, kai-quad, kai-cubic, kai-smooth.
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
    #[arg(long, default_value_t = 3)]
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

fn sims(s: &str) -> Result<(bool, bool)> {
    Ok(match s {
        "verilator" => (true, false),
        "iverilog" | "icarus" => (false, true),
        "both" => (true, true),
        _ => bail!("--sim: unknown simulator `{s}`, expected verilator, iverilog or both"),
    })
}

fn parse_mem(s: &str) -> Result<(u32, u32)> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| anyhow!("--mem: expected WxH, got `{s}`"))?;
    Ok((
        w.trim().parse().context("--mem: width")?,
        h.trim().parse().context("--mem: height")?,
    ))
}

/// The working directory: --keep, or a temporary one removed at the end.
fn workdir(keep: &Option<PathBuf>) -> Result<(PathBuf, Option<tempfile::TempDir>)> {
    match keep {
        Some(d) => {
            std::fs::create_dir_all(d).with_context(|| format!("{}", d.display()))?;
            Ok((d.clone(), None))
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
    let scene = shadelsi_scene::resolve(&a.scene).map_err(|e| anyhow!("{e}"))?;
    let method = parse_method(&a.method)?;
    let s = do_setup(spec, &scene, method, SetupOptions::default())?;
    Ok((scene, s.words))
}

pub fn run(a: Args) -> Result<()> {
    let spec = load_spec(a.spec.as_deref())?;
    if a.bench {
        return bench(&spec, &a);
    }
    let (use_v, use_i) = sims(&a.sim)?;
    if a.max_clocks == Some(0) {
        bail!("--max-clocks: must be at least 1");
    }
    // The stimulus and the memory size.
    let (what, stim, mem) = match &a.words {
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("{}", p.display()))?;
            let stim = Stimulus::parse(&text).map_err(|e| anyhow!("{}: {e}", p.display()))?;
            let mem = parse_mem(a.mem.as_deref().ok_or_else(|| {
                anyhow!("--words needs --mem WxH (the frame-buffer memory size)")
            })?)?;
            (p.display().to_string(), stim, mem)
        }
        None => {
            let (scene, words) = scene_words(&spec, &a)?;
            (
                format!("scene {}, method {}", scene.name, a.method),
                Stimulus::from_words(&words),
                (scene.width, scene.height),
            )
        }
    };
    if let Some(p) = &a.dump_words {
        stim.write(p, spec.bus.width).map_err(|e| anyhow!("{e}"))?;
        println!(
            "{what}: wrote {} stimulus entries to {}",
            stim.entries.len(),
            p.display()
        );
        return Ok(());
    }
    // Every tool first: a missing one is exit 2, before anything runs.
    if use_v {
        require(&["verilator", "make", "g++"], "the Verilator co-simulation")
            .map_err(|e| anyhow!("{e}"))?;
    }
    if use_i {
        require(&["iverilog", "vvp"], "the Icarus co-simulation").map_err(|e| anyhow!("{e}"))?;
    }
    let (dir, _tmp) = workdir(&a.keep)?;
    let rtl = generate(&spec).map_err(|e| anyhow!("{e}"))?;
    rtl.write(&dir).map_err(|e| anyhow!("{e}"))?;
    let words_path = dir.join("words.hex");
    stim.write(&words_path, spec.bus.width)
        .map_err(|e| anyhow!("{e}"))?;
    let model_csv = dir.join("model.csv");
    let m = model_trace(&spec, &stim, mem, &model_csv, a.max_clocks).map_err(|e| anyhow!("{e}"))?;
    println!(
        "{what}: model {} clocks{} ({})",
        m.clocks,
        if m.done {
            ""
        } else {
            " (stopped at --max-clocks)"
        },
        m.status.describe()
    );
    let mut results = Vec::new();
    let mut failed = Vec::new();
    let depth = u64::from(mem.0) * u64::from(mem.1);
    let mut check =
        |name: &str, run: &dyn Fn(&SimRun) -> Result<shadelsi_rtl::SimResult>| -> Result<()> {
            let csv = dir.join(format!("{name}.csv"));
            let fb = dir.join(format!("{name}-fb.hex"));
            let r = run(&SimRun {
                words: words_path.clone(),
                mem,
                csv: Some(csv.clone()),
                vcd: None,
                fb: Some(fb.clone()),
                max_clocks: a.max_clocks,
            })?;
            let report = diff_trace_files(&model_csv, &csv).map_err(|e| anyhow!("{e}"))?;
            let fb_rtl = read_fb_dump(&fb).map_err(|e| anyhow!("{e}"))?;
            let fb_same = fb_rtl == m.frame_buffer;
            let same = report.is_identical() && fb_same;
            if a.json {
                results.push(
                    json!({"sim": name, "identical": same, "frame_buffer_identical": fb_same,
                "clocks": r.clocks, "report": report}),
                );
            } else if same {
                println!(
                "{name}: identical to the model: {} clocks x {} signals; frame buffer identical",
                report.clocks_compared, report.signals_compared
            );
            } else {
                print!("{name}: differs from the model\n{report}");
                if !fb_same {
                    let first = fb_rtl.iter().zip(&m.frame_buffer).position(|(x, y)| x != y);
                    println!(
                        "{name}: frame buffer differs (first pixel {:?}; {} vs {} pixels)",
                        first,
                        fb_rtl.len(),
                        m.frame_buffer.len()
                    );
                }
                failed.push(name.to_string());
            }
            Ok(())
        };
    if use_v {
        let b = VerilatorBuild::build(
            &rtl,
            &dir,
            "obj_verilator",
            VerilatorOptions {
                fb_depth: depth.max(1),
                ..Default::default()
            },
        )
        .map_err(|e| anyhow!("{e}"))?;
        check("verilator", &|r| b.run(r).map_err(|e| anyhow!("{e}")))?;
    }
    if use_i {
        let b = IverilogBuild::build(&rtl, &dir, "tb", depth.max(1)).map_err(|e| anyhow!("{e}"))?;
        check("iverilog", &|r| b.run(r).map_err(|e| anyhow!("{e}")))?;
    }
    if a.json {
        println!(
            "{}",
            json!({"stimulus": what, "model_clocks": m.clocks, "results": results})
        );
    }
    if a.keep.is_some() {
        println!("kept the RTL, builds and traces in {}", dir.display());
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

/// The model stepped with `Chip::step` every clock (no stretch fast path), as
/// `shadelsi_hw::Driver` drives it: clocks and seconds.
fn model_rate_stepped(spec: &Spec, mem: (u32, u32), words: &[u64]) -> (u64, f64) {
    let mut chip = Chip::new(spec, mem.0, mem.1);
    let t = Instant::now();
    let mut next = 0;
    while next < words.len() {
        let bus = shadelsi_hw::BusIn {
            valid: true,
            data: words[next],
            eos: false,
        };
        if chip.step(bus) {
            next += 1;
        }
    }
    let eos = shadelsi_hw::BusIn {
        valid: false,
        data: 0,
        eos: true,
    };
    while !chip.done() {
        chip.step(eos);
    }
    (chip.counters().clocks, t.elapsed().as_secs_f64())
}

/// The model's clocks per second on `words`: untraced, or with a VCD of the first `vcd` clocks.
fn model_rate(
    spec: &Spec,
    mem: (u32, u32),
    words: &[u64],
    vcd: Option<(&Path, u64)>,
) -> Result<(u64, f64)> {
    let mut chip = Chip::new(spec, mem.0, mem.1);
    let mut d = Driver::new(words);
    match vcd {
        None => {
            let t = Instant::now();
            d.run(&mut chip, &mut NoProbe, u64::MAX);
            let s = t.elapsed().as_secs_f64();
            Ok((chip.counters().clocks, s))
        }
        Some((path, clocks)) => {
            let f = std::io::BufWriter::with_capacity(1 << 16, std::fs::File::create(path)?);
            let t = Instant::now();
            let mut sink = VcdSink::new(f, chip.signals(), &Window::all(), spec.clock.period_ns)
                .map_err(|e| anyhow!("{e}"))?;
            d.run(&mut chip, &mut sink, clocks);
            sink.finish()?;
            let s = t.elapsed().as_secs_f64();
            Ok((chip.counters().clocks, s))
        }
    }
}

fn bench(spec: &Spec, a: &Args) -> Result<()> {
    require(&["verilator", "make", "g++"], "the Verilator benchmark")
        .map_err(|e| anyhow!("{e}"))?;
    let runs = a.runs.max(1);
    let (what, scene, words) = if a.bench_scene {
        let (scene, words) = scene_words(spec, a)?;
        (
            format!("scene {}, method {}", scene.name, a.method),
            scene,
            words,
        )
    } else {
        let scene = shadelsi_scene::stress_scene(a.triangles, 1920, 1080);
        let s = do_setup(
            spec,
            &scene,
            shadelsi_setup::Method::KaiCubic,
            SetupOptions {
                skip_triangles: true,
                ..Default::default()
            },
        )?;
        (
            format!(
                "stress scene, {} triangles, 1920x1080, kai-cubic",
                scene.triangle_count()
            ),
            scene,
            s.words,
        )
    };
    let mem = (scene.width, scene.height);
    let (dir, _tmp) = workdir(&a.keep)?;
    let rtl: Rtl = generate(spec).map_err(|e| anyhow!("{e}"))?;
    rtl.write(&dir).map_err(|e| anyhow!("{e}"))?;
    let words_path = dir.join("words.hex");
    Stimulus::from_words(&words)
        .write(&words_path, spec.bus.width)
        .map_err(|e| anyhow!("{e}"))?;
    let depth = (u64::from(mem.0) * u64::from(mem.1)).max(1);
    eprintln!(
        "building the Verilator harness (untraced and --trace) in {}",
        dir.display()
    );
    let plain = VerilatorBuild::build(
        &rtl,
        &dir,
        "obj_plain",
        VerilatorOptions {
            fb_depth: depth,
            ..Default::default()
        },
    )
    .map_err(|e| anyhow!("{e}"))?;
    let traced = VerilatorBuild::build(
        &rtl,
        &dir,
        "obj_trace",
        VerilatorOptions {
            trace: true,
            trace_depth: 1,
            fb_depth: depth,
            ..Default::default()
        },
    )
    .map_err(|e| anyhow!("{e}"))?;

    let mut m_step = Vec::new();
    let mut m_plain = Vec::new();
    let mut v_plain = Vec::new();
    let mut m_vcd = Vec::new();
    let mut v_vcd = Vec::new();
    let mut clocks = 0;
    let mut vcd_clocks = 0;
    let (mut m_vcd_bytes, mut v_vcd_bytes) = (0, 0);
    let mvcd = dir.join("model.vcd");
    let vvcd = dir.join("verilator.vcd");
    for _ in 0..runs {
        let (c, s) = model_rate(spec, mem, &words, None)?;
        clocks = c;
        m_plain.push(c as f64 / s);
        let (c2, s2) = model_rate_stepped(spec, mem, &words);
        if c2 != c {
            bail!("the model stepped clock by clock took {c2} clocks, the Driver {c}");
        }
        m_step.push(c2 as f64 / s2);
        let r = plain
            .run(&SimRun {
                words: words_path.clone(),
                mem,
                ..Default::default()
            })
            .map_err(|e| anyhow!("{e}"))?;
        if r.clocks != c {
            bail!("the Verilator run took {} clocks, the model {c}", r.clocks);
        }
        v_plain.push(r.clocks as f64 / r.seconds);
        let (c, s) = model_rate(spec, mem, &words, Some((&mvcd, a.vcd_clocks)))?;
        vcd_clocks = c;
        m_vcd.push(c as f64 / s);
        m_vcd_bytes = std::fs::metadata(&mvcd).map(|m| m.len()).unwrap_or(0);
        let r = traced
            .run(&SimRun {
                words: words_path.clone(),
                mem,
                vcd: Some(vvcd.clone()),
                max_clocks: Some(a.vcd_clocks),
                ..Default::default()
            })
            .map_err(|e| anyhow!("{e}"))?;
        v_vcd.push(r.clocks as f64 / r.seconds);
        v_vcd_bytes = std::fs::metadata(&vvcd).map(|m| m.len()).unwrap_or(0);
        let _ = std::fs::remove_file(&mvcd);
        let _ = std::fs::remove_file(&vvcd);
    }
    let ms = median(m_step);
    let (mp, vp, mv, vv) = (
        median(m_plain),
        median(v_plain),
        median(m_vcd),
        median(v_vcd),
    );
    if a.json {
        println!(
            "{}",
            json!({"stream": what, "words": words.len(), "clocks": clocks, "runs": runs,
                "model_clocks_per_s": mp, "verilator_clocks_per_s": vp, "untraced_ratio": mp / vp,
                "model_stepped_clocks_per_s": ms, "stepped_ratio": ms / vp,
                "vcd_clocks": vcd_clocks, "model_vcd_clocks_per_s": mv,
                "verilator_vcd_clocks_per_s": vv, "vcd_ratio": mv / vv,
                "model_vcd_bytes": m_vcd_bytes, "verilator_vcd_bytes": v_vcd_bytes})
        );
        return Ok(());
    }
    println!(
        "stream: {what}: {} words, {clocks} clocks; median of {runs} runs",
        words.len()
    );
    println!(
        "untraced:   model {:8.2} M clocks/s   verilator {:8.2} M clocks/s   model/verilator {:.2}x",
        mp / 1e6,
        vp / 1e6,
        mp / vp
    );
    println!(
        "untraced, model stepped every clock (Chip::step, no stretch fast path): {:8.2} M clocks/s   model/verilator {:.2}x",
        ms / 1e6,
        ms / vp
    );
    println!(
        "VCD ({vcd_clocks} clocks): model {:8.2} M clocks/s   verilator {:8.2} M clocks/s   model/verilator {:.2}x   (files {} / {} bytes)",
        mv / 1e6,
        vv / 1e6,
        mv / vv,
        m_vcd_bytes,
        v_vcd_bytes
    );
    Ok(())
}
