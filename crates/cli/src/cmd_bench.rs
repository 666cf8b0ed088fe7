//! `shadelsi bench`: simulator speed (model clocks per second, untraced and traced; setup
//! triangles per second; reference pixels per second) and the chip's own figure of merit
//! (pixels per clock per built-in scene and mode). Every figure is the median of `--runs`.

use crate::common::{load_spec, median};
use crate::sim::{do_setup, simulate};
use anyhow::{anyhow, Result};
use serde_json::json;
use shadelsi_hw::{fast_path_build, pixels_per_clock, Chip, Driver, NoProbe};
use shadelsi_scene::ScreenScene;
use shadelsi_setup::{Method, SetupOptions};
use shadelsi_trace::{Format, FstSink, Sink, Window};
use std::path::PathBuf;
use std::time::Instant;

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

fn time<T>(f: impl FnOnce() -> T) -> (f64, T) {
    let t = Instant::now();
    let r = f();
    (t.elapsed().as_secs_f64(), r)
}

pub fn run(a: Args) -> Result<()> {
    let spec = load_spec(a.spec.as_deref())?;
    let runs = a.runs.max(1);
    let stress: ScreenScene = shadelsi_scene::stress_scene(a.triangles, 1920, 1080);
    let method = Method::KaiCubic;
    let opts = SetupOptions {
        skip_triangles: true,
        ..Default::default()
    };

    // Setup throughput on the stress mesh.
    let mut setup_s = Vec::new();
    let mut s = None;
    for _ in 0..runs {
        let (t, r) = time(|| do_setup(&spec, &stress, method, opts));
        setup_s.push(t);
        s = Some(r?);
    }
    let s = s.ok_or_else(|| anyhow!("no setup run"))?;
    let setup_med = median(setup_s);

    // Model throughput, no probe, on the stress mesh's command stream: one chip, reset
    // before each run, as a simulator running stream after stream uses it. A first, untimed
    // run touches the frame memory, so the runs time the model and not the host's page
    // faults. Then the same with a new chip each run (allocation and first touch included).
    let mut chip = Chip::new(&spec, stress.width, stress.height);
    let mut model = Vec::new();
    let mut clocks = 0;
    let mut ppc_stress = 0.0;
    for i in 0..=runs {
        chip.reset();
        let (t, _) = time(|| Driver::new(&s.words).run(&mut chip, &mut NoProbe, u64::MAX));
        if !chip.done() {
            return Err(anyhow!("the stress stream did not drain"));
        }
        clocks = chip.counters().clocks;
        ppc_stress = pixels_per_clock(chip.counters());
        if i > 0 {
            model.push(clocks as f64 / t);
        }
    }
    drop(chip);
    let model_cps = median(model);
    let mut cold = Vec::new();
    for _ in 0..runs {
        let (t, (_, r)) = time(|| simulate(&spec, &stress, &s, &mut NoProbe, None));
        cold.push(r.counters.clocks as f64 / t);
    }
    let model_new_chip_cps = median(cold);
    if a.model_only {
        let v = json!({"runs": runs, "model_clocks_per_s": model_cps, "model_build": fast_path_build(),
            "model_new_chip_clocks_per_s": model_new_chip_cps, "model_clocks": clocks,
            "stress_pixels_per_clock": ppc_stress, "stress_triangles": stress.triangle_count()});
        if a.json {
            outln!("{v}");
        } else {
            outln!("model, no probe: {:.1} M clocks/s (median of {runs}) over {clocks} clocks, {:.3} pixels/clock; with a new chip each run {:.1} M clocks/s; {} build",
                model_cps / 1e6, ppc_stress, model_new_chip_cps / 1e6, fast_path_build());
        }
        return Ok(());
    }

    // Traced runs to a file, on the same stream (a window of the first clocks keeps the files
    // at a sensible size; the untraced rate is measured on the same window).
    let window_clocks = clocks.min(2_000_000);
    let mut win = Vec::new();
    for _ in 0..runs {
        let (t, (_, r)) = time(|| simulate(&spec, &stress, &s, &mut NoProbe, Some(window_clocks)));
        win.push(r.counters.clocks as f64 / t);
    }
    let window_cps = median(win);
    let dir = tempfile::tempdir()?;
    // Each traced figure: clocks a second (median) and the file's size.
    let traced = |format: Option<Format>| -> Result<(f64, u64)> {
        let mut v = Vec::new();
        let mut size = 0;
        for _ in 0..runs.min(3) {
            let ext = format.map_or("fst", |f| f.extension());
            let path = dir.path().join(format!("bench.{ext}"));
            // Each run writes a new file, as a user's trace does: truncating the last run's
            // file instead makes the kernel write it back during this run.
            if path.exists() {
                std::fs::remove_file(&path)?;
            }
            let f = std::io::BufWriter::new(std::fs::File::create(&path)?);
            let t0 = Instant::now();
            let chip = Chip::new(&spec, stress.width, stress.height);
            let r = match format {
                Some(format) => {
                    let mut sink = Sink::for_chip(format, f, &chip, &Window::all())
                        .map_err(|e| anyhow!("{e}"))?;
                    drop(chip);
                    let (_, r) = simulate(&spec, &stress, &s, &mut sink, Some(window_clocks));
                    sink.finish()?;
                    r
                }
                None => {
                    let mut sink =
                        FstSink::for_chip(f, &chip, &Window::all()).map_err(|e| anyhow!("{e}"))?;
                    drop(chip);
                    let (_, r) = simulate(&spec, &stress, &s, &mut sink, Some(window_clocks));
                    sink.finish()?;
                    r
                }
            };
            v.push(r.counters.clocks as f64 / t0.elapsed().as_secs_f64());
            size = std::fs::metadata(&path)?.len();
        }
        Ok((median(v), size))
    };
    let (csv_cps, csv_bytes) = traced(Some(Format::Csv))?;
    let (vcd_cps, vcd_bytes) = traced(Some(Format::Vcd))?;
    let (fst_cps, fst_bytes) = traced(None)?;

    // Reference renderer throughput (exact Phong).
    let mut refp = Vec::new();
    for _ in 0..runs {
        let (t, img) = time(|| {
            shadelsi_reference::render(&stress, shadelsi_reference::RefMethod::Phong, &spec)
        });
        let covered = img.covered.iter().filter(|c| **c).count() as f64;
        refp.push(covered / t);
    }
    let ref_pps = median(refp);

    // Chip figure of merit per built-in scene and method.
    let mut scenes = Vec::new();
    if !a.no_scenes {
        for (name, _) in shadelsi_scene::builtin_list() {
            let scene =
                shadelsi_scene::builtin(name).ok_or_else(|| anyhow!("built-in scene {name}"))?;
            for m in Method::ALL {
                let st = do_setup(&spec, &scene, m, opts)?;
                let (_, r) = simulate(&spec, &scene, &st, &mut NoProbe, None);
                let avg_span = if st.stats.spans > 0 {
                    st.stats.pixels as f64 / st.stats.spans as f64
                } else {
                    0.0
                };
                let modes: Vec<String> = scene
                    .materials
                    .iter()
                    .filter_map(|mat| {
                        shadelsi_setup::choose_mode(&spec.modes(), m, mat).map(|x| x.name.clone())
                    })
                    .collect();
                // Pixels per clock of the shading pass alone: without the power-table loads,
                // which a frame sequence pays once per material change, not per frame.
                let table_words = st.stats.table_words as u64;
                let shading_clocks = r.counters.clocks.saturating_sub(table_words);
                scenes.push(json!({
                    "scene": name, "method": m.name(), "modes": modes,
                    "pixels": r.counters.pixels, "clocks": r.counters.clocks,
                    "pixels_per_clock": pixels_per_clock(&r.counters),
                    "pixels_per_clock_excl_table_load": if shading_clocks > 0 { r.counters.pixels as f64 / shading_clocks as f64 } else { 0.0 },
                    "avg_span": avg_span, "words_per_span": if st.stats.spans > 0 { st.stats.words as f64 / st.stats.spans as f64 } else { 0.0 },
                    "stall_clocks": r.counters.stall_clocks, "bus_wait_clocks": r.counters.bus_wait_clocks,
                }));
            }
        }
    }

    let v = json!({
        "runs": runs,
        "stress_triangles": stress.triangle_count(),
        "stress_size": [stress.width, stress.height],
        "model_clocks_per_s": model_cps,
        "model_build": fast_path_build(),
        "model_new_chip_clocks_per_s": model_new_chip_cps,
        "model_clocks": clocks,
        "stress_pixels_per_clock": ppc_stress,
        "trace_window_clocks": window_clocks,
        "model_window_clocks_per_s": window_cps,
        "csv_trace_clocks_per_s": csv_cps,
        "vcd_clocks_per_s": vcd_cps,
        "fst_clocks_per_s": fst_cps,
        "csv_slowdown": window_cps / csv_cps,
        "vcd_slowdown": window_cps / vcd_cps,
        "fst_slowdown": window_cps / fst_cps,
        "csv_bytes": csv_bytes,
        "vcd_bytes": vcd_bytes,
        "fst_bytes": fst_bytes,
        "setup_seconds": setup_med,
        "setup_triangles_per_s": stress.triangle_count() as f64 / setup_med,
        "setup_spans_per_s": s.stats.spans as f64 / setup_med,
        "reference_pixels_per_s": ref_pps,
        "pixels_per_clock": scenes,
    });
    if a.json {
        outln!("{v}");
        return Ok(());
    }
    outln!("shadelsi bench: median of {runs} runs, spec {}", spec.name);
    outln!(
        "  stress mesh: {} triangles at 1920x1080, kai-cubic, {} spans, {} words",
        stress.triangle_count(),
        s.stats.spans,
        s.stats.words
    );
    outln!(
        "  setup            {:>8.3} s  = {:>12.0} triangles/s  {:>12.0} spans/s",
        setup_med,
        stress.triangle_count() as f64 / setup_med,
        s.stats.spans as f64 / setup_med
    );
    outln!(
        "  model, no probe  {:>12.1} M clocks/s over {} clocks ({:.3} pixels/clock); {:.1} M with a new chip each run; {} build",
        model_cps / 1e6,
        clocks,
        ppc_stress,
        model_new_chip_cps / 1e6,
        fast_path_build()
    );
    outln!("  first {window_clocks} clocks: untraced {:.1} M clocks/s, CSV {:.2} M clocks/s ({:.1}x slower), VCD {:.2} M clocks/s ({:.1}x slower), FST {:.2} M clocks/s ({:.1}x slower)",
        window_cps / 1e6, csv_cps / 1e6, window_cps / csv_cps, vcd_cps / 1e6, window_cps / vcd_cps, fst_cps / 1e6, window_cps / fst_cps);
    outln!(
        "  trace files of those clocks: CSV {:.1} MB, VCD {:.1} MB, FST {:.1} MB",
        csv_bytes as f64 / 1e6,
        vcd_bytes as f64 / 1e6,
        fst_bytes as f64 / 1e6
    );
    outln!("  reference (phong) {:>11.1} M pixels/s", ref_pps / 1e6);
    if !scenes.is_empty() {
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
        for r in &scenes {
            outln!(
                "  {:<14} {:<11} {:<14} {:>8} {:>9} {:>7.3} {:>9.3} {:>9.1}",
                r["scene"].as_str().unwrap_or(""),
                r["method"].as_str().unwrap_or(""),
                r["modes"]
                    .as_array()
                    .map(|m| m
                        .iter()
                        .filter_map(|x| x.as_str())
                        .collect::<Vec<_>>()
                        .join(","))
                    .unwrap_or_default(),
                r["pixels"],
                r["clocks"],
                r["pixels_per_clock"].as_f64().unwrap_or(0.0),
                r["pixels_per_clock_excl_table_load"]
                    .as_f64()
                    .unwrap_or(0.0),
                r["avg_span"].as_f64().unwrap_or(0.0)
            );
        }
    }
    Ok(())
}
