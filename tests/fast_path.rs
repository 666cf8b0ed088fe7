//! The untraced fast path (`Driver::run` with `NoProbe`, which simulates the array and the
//! front end in stretches) gives exactly the results of clock-by-clock stepping: the frame
//! buffer, the z-buffer, every counter, the status and the whole snapshot, at the end of a
//! run and at any clock in the middle of one.

use proptest::prelude::*;
use shadelsi_hw::{Chip, Driver, NoProbe, Probe};
use shadelsi_setup::{setup, Method, SetupOptions};
use shadelsi_spec::Spec;

/// An enabled probe that ignores what it sees: forces clock-by-clock stepping.
struct Stepwise;
impl Probe for Stepwise {
    fn clock(&mut self, _: u64, _: &[u64]) {}
}

/// The fast path and clock-by-clock stepping; the fast path's portable build must equal its
/// BMI2 build (which `Driver::run` picks where the CPU has BMI2).
fn both(spec: &Spec, words: &[u64], w: u32, h: u32, clocks: u64) -> (Chip, Chip) {
    let mut a = Chip::new(spec, w, h);
    let mut b = Chip::new(spec, w, h);
    let mut c = Chip::new(spec, w, h);
    Driver::new(words).run(&mut a, &mut NoProbe, clocks);
    Driver::new(words).run(&mut b, &mut Stepwise, clocks);
    Driver::new(words)
        .portable()
        .run(&mut c, &mut NoProbe, clocks);
    assert_same(&a, &c, "portable build of the fast path");
    (a, b)
}

fn assert_same(a: &Chip, b: &Chip, what: &str) {
    assert_eq!(a.counters(), b.counters(), "{what}: counters");
    assert_eq!(a.status(), b.status(), "{what}: status");
    assert_eq!(a.snapshot(), b.snapshot(), "{what}: snapshot");
    assert!(a.frame_buffer() == b.frame_buffer(), "{what}: frame buffer");
    assert!(a.z_buffer() == b.z_buffer(), "{what}: z-buffer");
}

/// The built-in spec with another span-queue depth and FIFO depth.
fn spec_with(span_queue: u32, fifo_depth: u32) -> Spec {
    let mut spec = Spec::builtin();
    spec.timing.span_queue = span_queue;
    spec.bus.fifo_depth = fifo_depth;
    spec.validate("test").unwrap();
    spec
}

#[test]
fn every_builtin_scene_and_method() {
    let builtin = Spec::builtin();
    // The built-in queue and FIFO, then the smallest queue and a FIFO not a power of two, then
    // another output stage (a smaller power table: the kernel's copy without the built-in
    // constants compiled in).
    let mut table_11 = Spec::builtin();
    table_11.output.table_addr_bits = 11;
    table_11.validate("test").unwrap();
    for (spec, what) in [
        (builtin, "built-in"),
        (spec_with(1, 5), "queue 1 fifo 5"),
        (table_11, "table_addr_bits 11"),
    ] {
        for (name, _) in shadelsi_scene::builtin_list() {
            let scene = shadelsi_scene::builtin(name).unwrap();
            for m in Method::ALL {
                let s = setup(&spec, &scene, m, SetupOptions::default()).unwrap();
                let (a, b) = both(&spec, &s.words, scene.width, scene.height, u64::MAX);
                assert_same(&a, &b, &format!("{what}: {name} {m}"));
                assert!(a.done());
                // Stopping in the middle of the run, too.
                let half = a.counters().clocks / 2 + 7;
                let (a, b) = both(&spec, &s.words, scene.width, scene.height, half);
                assert_same(&a, &b, &format!("{what}: {name} {m} at clock {half}"));
            }
        }
    }
}

#[test]
fn fifo_and_queue_depths_and_stopping_points() {
    // FIFO depths from 1 (the front end never holds a second word) up, and queue depths from
    // 1; every method on a scene where one object hides another (depth-test failures in the
    // kernel); stopped at a spread of clocks through the run.
    let scene = shadelsi_scene::builtin("two-materials").unwrap();
    for fifo in [1, 2, 3, 16] {
        for queue in [1, 2, 4] {
            let spec = spec_with(queue, fifo);
            for m in Method::ALL {
                let s = setup(&spec, &scene, m, SetupOptions::default()).unwrap();
                let (a, b) = both(&spec, &s.words, scene.width, scene.height, u64::MAX);
                let what = format!("fifo {fifo} queue {queue} {m}");
                assert_same(&a, &b, &what);
                assert!(a.counters().depth_fail > 0, "{what}: no depth-test failure");
                let total = a.counters().clocks;
                for stop in (1..total).step_by(total as usize / 23 + 1) {
                    let (a, b) = both(&spec, &s.words, scene.width, scene.height, stop);
                    assert_same(&a, &b, &format!("{what} at clock {stop}"));
                }
            }
        }
    }
}

#[test]
fn a_reset_chip_runs_as_a_new_one() {
    let spec = Spec::builtin();
    let scene = shadelsi_scene::builtin("two-materials").unwrap();
    let s = setup(&spec, &scene, Method::KaiCubic, SetupOptions::default()).unwrap();
    let other = setup(&spec, &scene, Method::Bishop, SetupOptions::default()).unwrap();
    let (a, _) = both(&spec, &s.words, scene.width, scene.height, u64::MAX);
    // A chip stopped in the middle of another stream (span queue, FIFO, table and decoder
    // all in use), then reset.
    let mut b = Chip::new(&spec, scene.width, scene.height);
    Driver::new(&other.words).run(&mut b, &mut NoProbe, a.counters().clocks / 3);
    assert!(!b.quiescent());
    b.reset();
    Driver::new(&s.words).run(&mut b, &mut NoProbe, u64::MAX);
    assert_same(&a, &b, "reset chip");
    assert_eq!(a.power_table(), b.power_table());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Real command streams with random corruption (garbage words, truncation, spans off
    /// the frame, a too-small frame memory) and random stopping points.
    #[test]
    fn corrupted_streams(
        method in 0usize..5,
        edits in proptest::collection::vec((any::<usize>(), any::<u32>()), 0..6),
        cut in any::<usize>(),
        mem_shrink in 0u32..3,
        stop in any::<u64>(),
        span_queue in 1u32..6,
    ) {
        let spec = spec_with(span_queue, Spec::builtin().bus.fifo_depth);
        let scene = shadelsi_scene::builtin("triangle").unwrap();
        let s = setup(&spec, &scene, Method::ALL[method], SetupOptions::default()).unwrap();
        let mut words = s.words.clone();
        for (at, w) in edits {
            let i = at % words.len();
            words[i] = u64::from(w);
        }
        words.truncate(words.len() - cut % 8);
        let (w, h) = (scene.width - mem_shrink * 9, scene.height - mem_shrink * 7);
        let (a, b) = both(&spec, &words, w, h, 1 << 16);
        assert_same(&a, &b, "corrupted stream");
        let stop = stop % (a.counters().clocks + 1);
        let (a, b) = both(&spec, &words, w, h, stop);
        assert_same(&a, &b, "corrupted stream, stopped early");
    }
}
