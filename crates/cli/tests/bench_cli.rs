//! `shadelsi bench` through the built binary: the figures it prints are of the run it says
//! (the clock count and pixels per clock of the stress stream match a clock-by-clock run of
//! the same stream), and every rate is a positive number. No speed is asserted: these
//! machines are shared, and the targets are read off the bench's output, not tested.

use shadelsi_hw::{Chip, Driver, Probe};
use shadelsi_setup::{setup, Method, SetupOptions};
use shadelsi_spec::Spec;
use std::process::{Command, Output};

const TRIANGLES: usize = 300;

fn bench(args: &[&str]) -> serde_json::Value {
    let o: Output = Command::new(env!("CARGO_BIN_EXE_shadelsi"))
        .arg("bench")
        .args(args)
        .output()
        .expect("run the shadelsi binary");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

/// An enabled probe that ignores what it sees: forces clock-by-clock stepping.
struct Stepwise;
impl Probe for Stepwise {
    fn clock(&mut self, _: u64, _: &[u64]) {}
}

/// Clocks and pixels per clock of the stress stream, stepped clock by clock.
fn stress_run() -> (u64, f64) {
    let spec = Spec::builtin();
    let scene = shadelsi_scene::stress_scene(TRIANGLES, 1920, 1080);
    let s = setup(&spec, &scene, Method::KaiCubic, SetupOptions::default()).unwrap();
    let mut chip = Chip::new(&spec, scene.width, scene.height);
    assert!(Driver::new(&s.words).run(&mut chip, &mut Stepwise, u64::MAX));
    let c = chip.counters();
    (c.clocks, c.pixels as f64 / c.clocks as f64)
}

fn positive(v: &serde_json::Value, key: &str) -> f64 {
    let x = v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing: {v}"));
    assert!(x > 0.0 && x.is_finite(), "{key} = {x}");
    x
}

#[test]
fn model_only_reports_the_stress_stream_it_ran() {
    let n = TRIANGLES.to_string();
    let v = bench(&["--model-only", "--runs", "2", "--triangles", &n, "--json"]);
    let (clocks, ppc) = stress_run();
    assert_eq!(v["model_clocks"].as_u64(), Some(clocks), "{v}");
    assert!(
        matches!(v["model_build"].as_str(), Some("bmi2" | "portable")),
        "{v}"
    );
    assert!((positive(&v, "stress_pixels_per_clock") - ppc).abs() < 1e-12);
    positive(&v, "model_clocks_per_s");
    positive(&v, "model_new_chip_clocks_per_s");
    assert_eq!(v["runs"], 2);
}

#[test]
fn the_full_bench_covers_every_scene_and_method() {
    let n = TRIANGLES.to_string();
    let v = bench(&["--runs", "1", "--triangles", &n, "--json"]);
    let (clocks, _) = stress_run();
    assert_eq!(v["model_clocks"].as_u64(), Some(clocks), "{v}");
    assert!(
        matches!(v["model_build"].as_str(), Some("bmi2" | "portable")),
        "{v}"
    );
    for key in [
        "model_clocks_per_s",
        "model_new_chip_clocks_per_s",
        "model_window_clocks_per_s",
        "csv_trace_clocks_per_s",
        "vcd_clocks_per_s",
        "setup_triangles_per_s",
        "reference_pixels_per_s",
    ] {
        positive(&v, key);
    }
    let rows = v["pixels_per_clock"]
        .as_array()
        .expect("pixels_per_clock rows");
    let expected = shadelsi_scene::builtin_list().len() * Method::ALL.len();
    assert_eq!(rows.len(), expected);
    for r in rows {
        let ppc = positive(r, "pixels_per_clock");
        let excl = positive(r, "pixels_per_clock_excl_table_load");
        // One pixel a clock at most, and leaving out the table load never lowers it.
        assert!(ppc <= 1.0 && excl <= 1.0 && excl >= ppc, "{r}");
    }
}
