//! The benchmark and the colour frame, called as `shadelsi bench` and `shadelsi render --rgb`
//! call them. No speed is asserted (shared machines): the figures must be of the run they
//! name, and every rate a positive number.

use shadelsi_hw::{Chip, Driver, Probe};
use shadelsi_lab::bench::{self, Bench, BenchOptions};
use shadelsi_lab::colour::{simulate_rgb, simulate_rgb_with, ColourError, MaterialPlane};
use shadelsi_lab::model::{set_up, written_pixels};
use shadelsi_reference::{colourise, NO_MATERIAL};
use shadelsi_setup::{setup, Method, SetupOptions};
use shadelsi_spec::Spec;

/// An enabled probe that ignores what it sees: forces clock-by-clock stepping.
struct Stepwise;
impl Probe for Stepwise {
    fn clock(&mut self, _: u64, _: &[u64]) {}
}

fn positive(what: &str, x: f64) {
    assert!(x > 0.0 && x.is_finite(), "{what} = {x}");
}

#[test]
fn the_bench_reports_the_stress_stream_it_ran() {
    let spec = Spec::builtin();
    let triangles = 40;
    let scene = shadelsi_scene::stress_scene(triangles, 1920, 1080);
    let s = setup(&spec, &scene, Method::KaiCubic, SetupOptions::default()).unwrap();
    let mut chip = Chip::new(&spec, scene.width, scene.height);
    assert!(Driver::new(&s.words).run(&mut chip, &mut Stepwise, u64::MAX));
    let c = *chip.counters();
    let opts = BenchOptions {
        runs: 1,
        triangles,
        scenes: true,
        model_only: false,
    };
    let Bench::Full(r) = bench::run(&spec, &opts).unwrap() else {
        panic!("a full bench gave the model only");
    };
    let m = &r.model;
    assert_eq!(m.model_clocks, c.clocks);
    assert_eq!(m.stress_triangles, scene.triangle_count());
    assert_eq!(m.stress_pixels_per_clock, c.pixels as f64 / c.clocks as f64);
    assert_eq!(
        r.trace_window_clocks,
        c.clocks.min(bench::TRACE_WINDOW_CLOCKS)
    );
    assert_eq!(
        (r.stress_spans, r.stress_words),
        (s.stats.spans, s.stats.words)
    );
    for (what, x) in [
        ("model", m.model_clocks_per_s),
        ("new chip", m.model_new_chip_clocks_per_s),
        ("window", r.model_window_clocks_per_s),
        ("csv", r.csv_trace_clocks_per_s),
        ("vcd", r.vcd_clocks_per_s),
        ("fst", r.fst_clocks_per_s),
        ("vcd of some signals", r.vcd_selected_clocks_per_s),
        ("setup", r.setup_triangles_per_s),
        ("reference", r.reference_pixels_per_s),
    ] {
        positive(what, x);
    }
    assert_eq!(
        r.csv_slowdown,
        r.model_window_clocks_per_s / r.csv_trace_clocks_per_s
    );
    assert!(r.csv_bytes > 0 && r.vcd_bytes > 0 && r.fst_bytes > 0);
    // The reduced VCD holds fewer signals than the whole one, and some.
    assert!(r.vcd_selected_bytes > 0 && r.vcd_selected_bytes < r.vcd_bytes);
    let n = shadelsi_scene::builtin_list().len() * Method::ALL.len();
    assert_eq!(r.scenes.len(), n);
    for f in &r.scenes {
        assert!(f.pixels > 0 && f.clocks > f.pixels / 2, "{f:?}");
        assert!(
            f.pixels_per_clock_excl_table_load >= f.pixels_per_clock,
            "{f:?}"
        );
    }
}

#[test]
fn model_only_stops_after_the_model() {
    let spec = Spec::builtin();
    let opts = BenchOptions {
        runs: 2,
        triangles: 20,
        scenes: true,
        model_only: true,
    };
    let Bench::Model(m) = bench::run(&spec, &opts).unwrap() else {
        panic!("--model-only ran everything");
    };
    assert_eq!(m.runs, 2);
    positive("model", m.model_clocks_per_s);
}

#[test]
fn the_median_is_the_middle_or_the_mean_of_the_middle_two() {
    assert_eq!(bench::median(vec![]), 0.0);
    assert_eq!(bench::median(vec![3.0, 1.0, 2.0]), 2.0);
    assert_eq!(bench::median(vec![4.0, 1.0, 3.0, 2.0]), 2.5);
}

/// Every pixel the spans cover has its material, nothing else has one, each material the
/// setup sent (two) appears, and the colour is the frame buffer through the ramps of that plane.
#[test]
fn the_material_plane_marks_exactly_the_written_pixels() {
    let spec = Spec::builtin();
    let scene = shadelsi_scene::builtin("two-materials").unwrap();
    let s = set_up(&spec, &scene, Method::KaiCubic).unwrap();
    let mut plane = None;
    let (chip, r, rgb) = simulate_rgb_with(&spec, &scene, &s, |p| {
        let mut chip = Chip::new(&spec, scene.width, scene.height);
        let r = shadelsi_hw::run(&mut chip, &s.words, p, None);
        plane = Some(p.plane().to_vec());
        (chip, r)
    })
    .unwrap();
    let plane = plane.unwrap();
    assert!(!r.truncated && r.status.errors == 0);
    let written = written_pixels(&scene, &s);
    for (k, (&m, &w)) in plane.iter().zip(&written).enumerate() {
        assert_eq!(m != NO_MATERIAL, w, "pixel {k}");
    }
    let mut used: Vec<u16> = plane
        .iter()
        .copied()
        .filter(|&m| m != NO_MATERIAL)
        .collect();
    used.sort_unstable();
    used.dedup();
    let mut sent: Vec<u16> = s.triangles.iter().map(|t| t.material as u16).collect();
    sent.sort_unstable();
    sent.dedup();
    assert_eq!(used, sent);
    assert!(used.len() >= 2, "{used:?}");
    let ramps: Vec<_> = scene.materials.iter().map(|m| m.ramp.clone()).collect();
    let want = colourise(
        chip.frame_buffer(),
        &plane,
        &ramps,
        spec.output.full_scale(),
    );
    assert_eq!(rgb, want);
    let (_, r2, rgb2) = simulate_rgb(&spec, &scene, &s).unwrap();
    assert_eq!((r2.counters, rgb2), (r.counters, rgb));
}

#[test]
fn the_plane_refuses_a_setup_without_triangle_records_and_a_short_run() {
    let spec = Spec::builtin();
    let scene = shadelsi_scene::builtin("two-materials").unwrap();
    let opts = SetupOptions {
        skip_triangles: true,
        ..Default::default()
    };
    let bare = setup(&spec, &scene, Method::KaiCubic, opts).unwrap();
    let chip = Chip::new(&spec, 1, 1);
    assert!(matches!(
        MaterialPlane::new(&chip, &scene, &bare),
        Err(ColourError::NoTriangles)
    ));
    let s = set_up(&spec, &scene, Method::KaiCubic).unwrap();
    let r = simulate_rgb_with(&spec, &scene, &s, |p| {
        let mut chip = Chip::new(&spec, scene.width, scene.height);
        let r = shadelsi_hw::run(&mut chip, &s.words, p, Some(100));
        (chip, r)
    });
    assert!(matches!(r, Err(ColourError::WriteCount { .. })));
}

#[test]
fn whole_frame_traces_are_of_the_whole_frame() {
    use shadelsi_trace::{Format, Sink, Window};
    let spec = Spec::builtin();
    let scene = shadelsi_scene::builtin("coarse").unwrap();
    let f = bench::frame_trace_figures(&spec, &scene, 1).unwrap();
    let s = setup(&spec, &scene, Method::KaiCubic, SetupOptions::default()).unwrap();
    let mut chip = Chip::new(&spec, scene.width, scene.height);
    // The same frame traced here: the bench's file holds all of it (CSV has no date).
    let mut sink = Sink::for_chip(Format::Csv, Vec::new(), &chip, &Window::all()).unwrap();
    assert!(Driver::new(&s.words).run(&mut chip, &mut sink, u64::MAX));
    let csv = sink.finish().unwrap();
    assert_eq!(f.clocks, chip.counters().clocks);
    let formats: Vec<&str> = f.traces.iter().map(|t| t.format).collect();
    assert_eq!(formats, ["csv", "vcd", "fst"]);
    assert_eq!(f.traces[0].bytes, csv.len() as u64);
    positive("untraced", f.untraced_clocks_per_s);
    for t in &f.traces {
        positive(t.format, t.clocks_per_s);
        positive(t.format, t.slowdown);
        assert!(t.bytes > 0, "{}", t.format);
    }
}
