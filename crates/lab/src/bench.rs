//! The simulator's speed and the chip's figure of merit, as `shadelsi bench` reports them:
//! model clocks per second (untraced, and traced to CSV, VCD and FST over a window of the
//! first clocks, and to VCD of a few signals), setup triangles per second, reference pixels per second, and pixels per
//! clock per built-in scene and method. Every rate is the median of `runs` timed runs.
//!
//! The field names are the `bench --json` keys, which `shadelsi-analysis` and the CLI's tests
//! read: renaming one breaks them.

use crate::LabError;
use serde::Serialize;
use shadelsi_hw::{fast_path_build, pixels_per_clock, Chip, Driver, NoProbe, Probe, RunResult};
use shadelsi_scene::ScreenScene;
use shadelsi_setup::{setup, Method, Setup, SetupOptions};
use shadelsi_spec::Spec;
use shadelsi_trace::{Format, FstSink, Sink, TraceError, Window};
use std::path::Path;
use std::time::Instant;

/// The stress mesh's frame (the size of a full-HD screen).
pub const STRESS_SIZE: [u32; 2] = [1920, 1080];
/// The bench's stress mesh of `triangles` triangles, in its frame ([`STRESS_SIZE`]): what
/// `bench`, `cosim --bench` and the report's stress tables all run.
pub fn stress_scene(triangles: usize) -> shadelsi_scene::ScreenScene {
    shadelsi_scene::stress_scene(triangles, STRESS_SIZE[0], STRESS_SIZE[1])
}
/// At most this many first clocks of the stress stream are traced: the files stay a sensible
/// size, and the untraced rate is measured on the same window.
pub const TRACE_WINDOW_CLOCKS: u64 = 2_000_000;
/// At most this many runs per traced figure (each writes a whole trace file).
pub const TRACED_RUNS: usize = 3;
/// The signals of the bench's reduced trace (`--signals` as `shadelsi vcd` takes them): the
/// output stage and the writer, whose blocks alone the model then captures.
pub const TRACE_SELECTED_SIGNALS: &str = "out,wr";

/// What to measure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BenchOptions {
    /// Timed runs per figure (at least one is made).
    pub runs: usize,
    /// Triangles in the synthetic stress mesh.
    pub triangles: usize,
    /// Measure pixels per clock on each built-in scene and method.
    pub scenes: bool,
    /// Measure only the untraced model (setup once, then the model `runs` times).
    pub model_only: bool,
}

/// Errors of a benchmark run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// The setup refused a scene.
    #[error(transparent)]
    Setup(#[from] LabError),
    /// A built-in scene named by the list is missing.
    #[error("built-in scene {0}")]
    NoScene(String),
    /// The stress stream did not drain in an unlimited run.
    #[error("the stress stream did not drain")]
    NotDrained,
    /// A trace file could not be opened or written.
    #[error(transparent)]
    Trace(#[from] TraceError),
    /// The temporary trace directory or a trace file failed.
    #[error("{what}: {source}")]
    Io {
        what: String,
        source: std::io::Error,
    },
}

fn io_err(what: impl Into<String>) -> impl FnOnce(std::io::Error) -> BenchError {
    let what = what.into();
    move |source| BenchError::Io { what, source }
}

/// The untraced model on the stress stream.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelFigures {
    pub runs: usize,
    pub stress_triangles: usize,
    /// Median clocks a second, one chip reset before each run.
    pub model_clocks_per_s: f64,
    /// Which fast path the model was built with (`bmi2` or `portable`).
    pub model_build: &'static str,
    /// Median clocks a second with a new chip each run (allocation and first touch included).
    pub model_new_chip_clocks_per_s: f64,
    /// Clocks of the whole stress stream.
    pub model_clocks: u64,
    pub stress_pixels_per_clock: f64,
}

/// Pixels per clock of one built-in scene under one method.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneFigures {
    pub scene: String,
    pub method: String,
    /// The modes the setup chose for the scene's materials.
    pub modes: Vec<String>,
    pub pixels: u64,
    pub clocks: u64,
    pub pixels_per_clock: f64,
    /// Of the shading pass alone: without the power-table loads, which a frame sequence pays
    /// once per material change, not per frame.
    pub pixels_per_clock_excl_table_load: f64,
    pub avg_span: f64,
    pub words_per_span: f64,
    pub stall_clocks: u64,
    pub bus_wait_clocks: u64,
}

/// Every figure of a full benchmark run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchReport {
    #[serde(flatten)]
    pub model: ModelFigures,
    pub stress_size: [u32; 2],
    /// Spans and command words of the stress stream (for the text report).
    #[serde(skip)]
    pub stress_spans: usize,
    #[serde(skip)]
    pub stress_words: usize,
    pub trace_window_clocks: u64,
    /// Untraced median clocks a second over the trace window.
    pub model_window_clocks_per_s: f64,
    pub csv_trace_clocks_per_s: f64,
    pub vcd_clocks_per_s: f64,
    pub fst_clocks_per_s: f64,
    /// VCD of [`TRACE_SELECTED_SIGNALS`] only, over the same window.
    pub vcd_selected_signals: &'static str,
    pub vcd_selected_clocks_per_s: f64,
    pub csv_slowdown: f64,
    pub vcd_slowdown: f64,
    pub fst_slowdown: f64,
    pub vcd_selected_slowdown: f64,
    pub csv_bytes: u64,
    pub vcd_bytes: u64,
    pub fst_bytes: u64,
    pub vcd_selected_bytes: u64,
    pub setup_seconds: f64,
    pub setup_triangles_per_s: f64,
    pub setup_spans_per_s: f64,
    pub reference_pixels_per_s: f64,
    #[serde(rename = "pixels_per_clock")]
    pub scenes: Vec<SceneFigures>,
}

/// A benchmark's result: the model alone, or every figure.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Bench {
    Model(ModelFigures),
    Full(Box<BenchReport>),
}

/// The median of `v` (0 when empty; the mean of the middle two when even).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n == 0 {
        0.0
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

fn time<T>(f: impl FnOnce() -> T) -> (f64, T) {
    let t = Instant::now();
    let r = f();
    (t.elapsed().as_secs_f64(), r)
}

fn set_up(
    spec: &Spec,
    scene: &ScreenScene,
    method: Method,
    opts: SetupOptions,
) -> Result<Setup, LabError> {
    setup(spec, scene, method, opts).map_err(|e| LabError::Setup {
        scene: scene.name.clone(),
        message: e.to_string(),
    })
}

/// A new chip over the scene's frame, run over the setup's words (to `max_clocks` at most).
fn run_new_chip<P: Probe>(
    spec: &Spec,
    scene: &ScreenScene,
    s: &Setup,
    probe: &mut P,
    max_clocks: Option<u64>,
) -> RunResult {
    let mut chip = Chip::new(spec, scene.width, scene.height);
    shadelsi_hw::run(&mut chip, &s.words, probe, max_clocks)
}

/// Clocks a second of a run.
fn rate(r: &RunResult, seconds: f64) -> f64 {
    r.counters.clocks as f64 / seconds
}

/// Measure what `opts` asks for on the chip of `spec`.
pub fn run(spec: &Spec, opts: &BenchOptions) -> Result<Bench, BenchError> {
    let runs = opts.runs.max(1);
    let stress = stress_scene(opts.triangles);
    let (setup_seconds, s) = setup_figures(spec, &stress, runs)?;
    let model = model_figures(spec, &stress, &s, runs)?;
    if opts.model_only {
        return Ok(Bench::Model(model));
    }
    let window = model.model_clocks.min(TRACE_WINDOW_CLOCKS);
    let win: Vec<f64> = (0..runs)
        .map(|_| {
            let (t, r) = time(|| run_new_chip(spec, &stress, &s, &mut NoProbe, Some(window)));
            rate(&r, t)
        })
        .collect();
    let window_cps = median(win);
    let dir = tempfile::tempdir().map_err(io_err("the trace directory"))?;
    let all = Window::all();
    let selected = Window::all().with_signals(TRACE_SELECTED_SIGNALS.split(','));
    let traced =
        |format, w: &Window| traced_figures(spec, &stress, &s, dir.path(), format, w, window, runs);
    let (csv_cps, csv_bytes) = traced(Some(Format::Csv), &all)?;
    let (vcd_cps, vcd_bytes) = traced(Some(Format::Vcd), &all)?;
    let (fst_cps, fst_bytes) = traced(None, &all)?;
    let (sel_cps, sel_bytes) = traced(Some(Format::Vcd), &selected)?;
    let scenes = if opts.scenes {
        scene_figures(spec)?
    } else {
        Vec::new()
    };
    let triangles = stress.triangle_count() as f64;
    Ok(Bench::Full(Box::new(BenchReport {
        stress_size: [stress.width, stress.height],
        stress_spans: s.stats.spans,
        stress_words: s.stats.words,
        trace_window_clocks: window,
        model_window_clocks_per_s: window_cps,
        csv_trace_clocks_per_s: csv_cps,
        vcd_clocks_per_s: vcd_cps,
        fst_clocks_per_s: fst_cps,
        vcd_selected_signals: TRACE_SELECTED_SIGNALS,
        vcd_selected_clocks_per_s: sel_cps,
        csv_slowdown: window_cps / csv_cps,
        vcd_slowdown: window_cps / vcd_cps,
        fst_slowdown: window_cps / fst_cps,
        vcd_selected_slowdown: window_cps / sel_cps,
        csv_bytes,
        vcd_bytes,
        fst_bytes,
        vcd_selected_bytes: sel_bytes,
        setup_seconds,
        setup_triangles_per_s: triangles / setup_seconds,
        setup_spans_per_s: s.stats.spans as f64 / setup_seconds,
        reference_pixels_per_s: reference_rate(spec, &stress, runs),
        scenes,
        model,
    })))
}

/// The setup of the stress mesh (kai-cubic, no triangle records): median seconds, and the
/// setup itself.
fn setup_figures(
    spec: &Spec,
    stress: &ScreenScene,
    runs: usize,
) -> Result<(f64, Setup), BenchError> {
    let opts = SetupOptions {
        skip_triangles: true,
        ..Default::default()
    };
    let mut seconds = Vec::new();
    let mut s = None;
    for _ in 0..runs {
        let (t, r) = time(|| set_up(spec, stress, Method::KaiCubic, opts));
        seconds.push(t);
        s = Some(r?);
    }
    let s = s.expect("at least one setup run");
    Ok((median(seconds), s))
}

/// The model, no probe, on the stress stream: one chip, reset before each run, as a simulator
/// running stream after stream uses it. A first, untimed run touches the frame memory, so the
/// runs time the model and not the host's page faults. Then the same with a new chip each run.
fn model_figures(
    spec: &Spec,
    stress: &ScreenScene,
    s: &Setup,
    runs: usize,
) -> Result<ModelFigures, BenchError> {
    let mut chip = Chip::new(spec, stress.width, stress.height);
    let mut reused = Vec::new();
    let (mut clocks, mut ppc) = (0, 0.0);
    for i in 0..=runs {
        chip.reset();
        let (t, _) = time(|| Driver::new(&s.words).run(&mut chip, &mut NoProbe, u64::MAX));
        if !chip.done() {
            return Err(BenchError::NotDrained);
        }
        clocks = chip.counters().clocks;
        ppc = pixels_per_clock(chip.counters());
        if i > 0 {
            reused.push(clocks as f64 / t);
        }
    }
    drop(chip);
    let new_chip: Vec<f64> = (0..runs)
        .map(|_| {
            let (t, r) = time(|| run_new_chip(spec, stress, s, &mut NoProbe, None));
            rate(&r, t)
        })
        .collect();
    Ok(ModelFigures {
        runs,
        stress_triangles: stress.triangle_count(),
        model_clocks_per_s: median(reused),
        model_build: fast_path_build(),
        model_new_chip_clocks_per_s: median(new_chip),
        model_clocks: clocks,
        stress_pixels_per_clock: ppc,
    })
}

/// One traced figure over the first `window` clocks, of the signals `signals` selects:
/// median clocks a second and the file's size. `format` `None` is FST (its own sink, not one
/// of [`Sink`]'s text formats).
#[allow(clippy::too_many_arguments)]
fn traced_figures(
    spec: &Spec,
    stress: &ScreenScene,
    s: &Setup,
    dir: &Path,
    format: Option<Format>,
    signals: &Window,
    window: u64,
    runs: usize,
) -> Result<(f64, u64), BenchError> {
    let mut rates = Vec::new();
    let mut size = 0;
    let ext = format.map_or("fst", |f| f.extension());
    let path = dir.join(format!("bench.{ext}"));
    let what = path.display().to_string();
    for _ in 0..runs.min(TRACED_RUNS) {
        // Each run writes a new file, as a user's trace does: truncating the last run's file
        // instead makes the kernel write it back during this run.
        if path.exists() {
            std::fs::remove_file(&path).map_err(io_err(&what))?;
        }
        let f = std::io::BufWriter::new(std::fs::File::create(&path).map_err(io_err(&what))?);
        let t0 = Instant::now();
        let chip = Chip::new(spec, stress.width, stress.height);
        let r = match format {
            Some(format) => {
                // The sink's worker owns the file: formats and writes while the model runs.
                let mut sink = Sink::for_chip(format, f, &chip, signals)?.with_writer_thread();
                drop(chip);
                let r = run_new_chip(spec, stress, s, &mut sink, Some(window));
                sink.finish().map_err(io_err(&what))?;
                r
            }
            None => {
                let mut sink = FstSink::for_chip(f, &chip, signals)?;
                drop(chip);
                let r = run_new_chip(spec, stress, s, &mut sink, Some(window));
                sink.finish().map_err(io_err(&what))?;
                r
            }
        };
        rates.push(rate(&r, t0.elapsed().as_secs_f64()));
        size = std::fs::metadata(&path).map_err(io_err(&what))?.len();
    }
    Ok((median(rates), size))
}

/// The reference renderer (exact Phong): median covered pixels a second.
fn reference_rate(spec: &Spec, stress: &ScreenScene, runs: usize) -> f64 {
    let rates = (0..runs)
        .map(|_| {
            let (t, img) = time(|| {
                shadelsi_reference::render(stress, shadelsi_reference::RefMethod::Phong, spec)
            });
            img.covered.iter().filter(|c| **c).count() as f64 / t
        })
        .collect();
    median(rates)
}

/// One trace format's figures over a whole frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameTrace {
    /// `csv`, `vcd` or `fst`.
    pub format: &'static str,
    /// Median clocks a second, the chip's construction and the file's writing included.
    pub clocks_per_s: f64,
    /// The untraced rate over this one.
    pub slowdown: f64,
    pub bytes: u64,
}

/// Whole-frame traces of one scene: what a user's `shadelsi vcd` (VCD and FST) and
/// `shadelsi trace` (CSV) of the frame cost, all signals, kai-cubic.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameTraces {
    pub scene: String,
    pub clocks: u64,
    /// Median clocks a second of the untraced model with a new chip each run.
    pub untraced_clocks_per_s: f64,
    pub traces: Vec<FrameTrace>,
}

/// Trace the whole frame of `scene` to CSV, VCD and FST files (`runs` timed runs each, at
/// most [`TRACED_RUNS`]) and time the untraced model over the same clocks.
pub fn frame_trace_figures(
    spec: &Spec,
    scene: &ScreenScene,
    runs: usize,
) -> Result<FrameTraces, BenchError> {
    let runs = runs.max(1);
    let opts = SetupOptions {
        skip_triangles: true,
        ..Default::default()
    };
    let s = set_up(spec, scene, Method::KaiCubic, opts)?;
    let mut clocks = 0;
    let untraced = median(
        (0..runs)
            .map(|_| {
                let (t, r) = time(|| run_new_chip(spec, scene, &s, &mut NoProbe, None));
                clocks = r.counters.clocks;
                rate(&r, t)
            })
            .collect(),
    );
    let dir = tempfile::tempdir().map_err(io_err("the trace directory"))?;
    let all = Window::all();
    let mut traces = Vec::new();
    for (format, name) in [
        (Some(Format::Csv), "csv"),
        (Some(Format::Vcd), "vcd"),
        (None, "fst"),
    ] {
        let (cps, bytes) = traced_figures(spec, scene, &s, dir.path(), format, &all, clocks, runs)?;
        traces.push(FrameTrace {
            format: name,
            clocks_per_s: cps,
            slowdown: untraced / cps,
            bytes,
        });
    }
    Ok(FrameTraces {
        scene: format!("{} ({}x{})", scene.name, scene.width, scene.height),
        clocks,
        untraced_clocks_per_s: untraced,
        traces,
    })
}

/// Pixels per clock per built-in scene and method (one untraced run each).
pub fn scene_figures(spec: &Spec) -> Result<Vec<SceneFigures>, BenchError> {
    let opts = SetupOptions {
        skip_triangles: true,
        ..Default::default()
    };
    let per = |n: u64, d: usize| if d > 0 { n as f64 / d as f64 } else { 0.0 };
    let mut out = Vec::new();
    for (name, _) in shadelsi_scene::builtin_list() {
        let scene =
            shadelsi_scene::builtin(name).ok_or_else(|| BenchError::NoScene(name.into()))?;
        for m in Method::ALL {
            let st = set_up(spec, &scene, m, opts)?;
            let r = run_new_chip(spec, &scene, &st, &mut NoProbe, None);
            let modes = scene
                .materials
                .iter()
                .filter_map(|mat| {
                    shadelsi_setup::choose_mode(&spec.modes(), m, mat).map(|x| x.name.clone())
                })
                .collect();
            let c = r.counters;
            let shading_clocks = c.clocks.saturating_sub(st.stats.table_words as u64);
            out.push(SceneFigures {
                scene: name.to_string(),
                method: m.name().to_string(),
                modes,
                pixels: c.pixels,
                clocks: c.clocks,
                pixels_per_clock: pixels_per_clock(&c),
                pixels_per_clock_excl_table_load: per(c.pixels, shading_clocks as usize),
                avg_span: per(st.stats.pixels, st.stats.spans),
                words_per_span: per(st.stats.words as u64, st.stats.spans),
                stall_clocks: c.stall_clocks,
                bus_wait_clocks: c.bus_wait_clocks,
            });
        }
    }
    Ok(out)
}
