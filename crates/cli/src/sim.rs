//! Running the model on a scene: setup, the chip, and a progress bar for long runs.

use anyhow::{anyhow, Result};
use shadelsi_hw::{Chip, Driver, NoProbe, Probe, RunResult};
use shadelsi_scene::ScreenScene;
use shadelsi_setup::{setup, Method, Setup, SetupOptions};
use shadelsi_spec::Spec;

/// Clocks per slice between progress-bar updates.
const SLICE: u64 = 1 << 20;

pub fn do_setup(
    spec: &Spec,
    scene: &ScreenScene,
    method: Method,
    opts: SetupOptions,
) -> Result<Setup> {
    setup(spec, scene, method, opts).map_err(|e| anyhow!("{}: {e}", scene.name))
}

/// Run the chip over the setup's words with an optional probe and clock limit.
pub fn simulate<P: Probe>(
    spec: &Spec,
    scene: &ScreenScene,
    s: &Setup,
    probe: &mut P,
    max_clocks: Option<u64>,
) -> (Chip, RunResult) {
    simulate_from(spec, scene, s, probe, 0, max_clocks)
}

/// [`simulate`], with the clocks before `from` run untraced (the probe sees none of them): the
/// fast path up to a trace window's start, which stops at exactly that clock in the same state
/// as clock-by-clock stepping (`tests/fast_path.rs`).
pub fn simulate_from<P: Probe>(
    spec: &Spec,
    scene: &ScreenScene,
    s: &Setup,
    probe: &mut P,
    from: u64,
    max_clocks: Option<u64>,
) -> (Chip, RunResult) {
    let mut chip = Chip::new(spec, scene.width, scene.height);
    let mut d = Driver::new(&s.words);
    // A rough clock estimate for the bar: words plus pixels (or the clock limit). The bar
    // appears on a terminal once the run has lasted a moment (a traced run is slower).
    let limit = max_clocks.unwrap_or(u64::MAX);
    let est = (s.words.len() as u64 + s.stats.pixels * 2).min(limit);
    let what = if P::ENABLED { "tracing" } else { "simulating" };
    let mut pb = shadelsi_progress::Progress::new(est, what, "clocks");
    let mut done = false;
    while !done && chip.counters().clocks < limit {
        // A traced run steps clock by clock anyway: shorter slices keep its bar moving.
        let slice = if P::ENABLED { SLICE >> 4 } else { SLICE };
        let now = chip.counters().clocks;
        done = if now < from {
            d.run(&mut chip, &mut NoProbe, SLICE.min(from.min(limit) - now))
        } else {
            d.run(&mut chip, probe, slice.min(limit - now))
        };
        pb.set(chip.counters().clocks);
    }
    pb.finish();
    let r = RunResult {
        counters: *chip.counters(),
        status: *chip.status(),
        truncated: !done,
    };
    (chip, r)
}

/// Run untraced.
pub fn simulate_plain(spec: &Spec, scene: &ScreenScene, s: &Setup) -> (Chip, RunResult) {
    simulate(spec, scene, s, &mut NoProbe, None)
}
