//! The untraced fast path (`Driver::run` with `NoProbe`) is an accelerator of the clock: at
//! every point where it hands control back, the chip's whole state (`Chip::state`: pipeline
//! registers, pending bank, span queue, FIFO, assembly register, power table and pointer,
//! frame registers, frame and z memories, counters, status, the last clock's combinational
//! values) equals the state clock-by-clock stepping (`Driver::run_stepped`) leaves, field by
//! field. Checked for both builds of the fast path (BMI2 where the CPU has it, and portable),
//! over the built-in scenes and methods, FIFO and queue depths, corrupted streams, and
//! generated spec variants (adder counts and schedules, widths, bus width, table sizes), each
//! run handed back at many points (slices of many lengths).

use proptest::prelude::*;
use shadelsi_hw::{Chip, Driver, NoProbe};
use shadelsi_setup::{setup, Method, SetupOptions};
use shadelsi_spec::Spec;

/// Slice lengths a run is handed back after, in turn: single clocks, the stretches' edges
/// (the fast path keeps a run's last clock a plain step) and long runs of whole pixels.
const SLICES: [u64; 9] = [1, 2, 3, 4, 5, 9, 64, 777, 4099];

/// A stream run three ways in the same slices: the fast path as `Driver::run` picks it, its
/// portable build, and clock by clock. After every slice the three states must be equal.
/// Returns the stepped chip at the end.
fn check(spec: &Spec, words: &[u64], (w, h): (u32, u32), slices: &[u64], what: &str) -> Chip {
    let mut fast = (Chip::new(spec, w, h), Driver::new(words));
    let mut portable = (Chip::new(spec, w, h), Driver::new(words).portable());
    let mut stepped = (Chip::new(spec, w, h), Driver::new(words));
    for (i, &n) in slices.iter().cycle().enumerate() {
        let done = stepped.1.run_stepped(&mut stepped.0, &mut NoProbe, n);
        for (run, build) in [
            (&mut fast, "fast path"),
            (&mut portable, "portable fast path"),
        ] {
            let d = run.1.run(&mut run.0, &mut NoProbe, n);
            let at = stepped.0.counters().clocks;
            let place = format!("{what}: {build}, slice {i} ({n} clocks) ending at clock {at}");
            assert_eq!(d, done, "{place}: done");
            assert_eq!(run.1.sent(), stepped.1.sent(), "{place}: words sent");
            assert_eq!(run.0.state(), stepped.0.state(), "{place}: state");
            assert_eq!(run.0.snapshot(), stepped.0.snapshot(), "{place}: snapshot");
        }
        // The slices after the end: the fast path must also leave a drained chip alone.
        if done && i >= slices.len() {
            break;
        }
        assert!(i < 1 << 22, "{what}: the run does not end");
    }
    stepped.0
}

/// A stream whole, then in slices.
fn check_both(spec: &Spec, words: &[u64], size: (u32, u32), what: &str) -> Chip {
    let whole = check(spec, words, size, &[u64::MAX], what);
    let sliced = check(spec, words, size, &SLICES, &format!("{what}, in slices"));
    assert_eq!(
        whole.state(),
        sliced.state(),
        "{what}: whole against sliced"
    );
    whole
}

/// The built-in spec with another span-queue depth and FIFO depth.
fn spec_with(span_queue: u32, fifo_depth: u32) -> Spec {
    let mut spec = Spec::builtin();
    spec.timing.span_queue = span_queue;
    spec.bus.fifo_depth = fifo_depth;
    spec.validate("test").unwrap();
    spec
}

/// The built-in spec with six adders and the two-channel cubic's six additions in one clock
/// (one clock a pixel): an adder pattern with no compiled copy of the kernel.
fn six_adders() -> Spec {
    let mut spec = Spec::builtin();
    spec.timing.adders = 6;
    let m = spec.modes.iter_mut().find(|m| m.name == "cubic2").unwrap();
    let all: Vec<[String; 2]> = m.phases.concat();
    m.phases = vec![all];
    spec.validate("test").unwrap();
    spec
}

/// The built-in spec with the two-channel quadratic in two clocks, channel d's adders in the
/// first and s's in the second: another pattern with no compiled copy.
fn quad2_in_two_clocks() -> Spec {
    let mut spec = Spec::builtin();
    let m = spec.modes.iter_mut().find(|m| m.name == "quad2").unwrap();
    let (d, s) = m
        .phases
        .concat()
        .into_iter()
        .partition(|a| a[0].starts_with("d."));
    m.phases = vec![d, s];
    spec.validate("test").unwrap();
    spec
}

/// The built-in spec with no mode adding the power table's entry (the kernel's copies without
/// the table, for the two-channel modes' adder patterns too).
/// The second spec (hw-spec/shadelsi-2.json: 64-bit bus, dense packing, deeper queue).
fn second_spec() -> Spec {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("hw-spec/shadelsi-2.json");
    Spec::load(&path).unwrap()
}

/// The built-in spec with dense packing (values across word boundaries on a 32-bit bus).
fn dense_32() -> Spec {
    let mut spec = Spec::builtin();
    spec.bus.packing = shadelsi_spec::Packing::Dense;
    spec.validate("test").unwrap();
    spec
}

fn without_power_table() -> Spec {
    let mut spec = Spec::builtin();
    spec.modes.iter_mut().for_each(|m| m.specular_table = false);
    spec.validate("test").unwrap();
    spec
}

#[test]
fn every_builtin_scene_and_method() {
    // The built-in queue and FIFO; the smallest queue and a FIFO not a power of two; another
    // output stage (a smaller power table: the kernel's copy without the built-in constants
    // compiled in); two adder patterns without a kernel copy (the clock's stage functions); no
    // mode with the power table (the built-in spec's streams, whose two-channel modes then
    // run the kernel's copies without the table).
    let mut table_11 = Spec::builtin();
    table_11.output.table_addr_bits = 11;
    table_11.validate("test").unwrap();
    let builtin = Spec::builtin();
    for (spec, set_up_for, what) in [
        (Spec::builtin(), None, "built-in"),
        (spec_with(1, 5), None, "queue 1 fifo 5"),
        (table_11, None, "table_addr_bits 11"),
        (six_adders(), None, "six adders"),
        (quad2_in_two_clocks(), None, "quad2 in two clocks"),
        (without_power_table(), Some(&builtin), "no power table"),
        (second_spec(), None, "shadelsi-2"),
        (dense_32(), None, "dense 32-bit"),
    ] {
        for (name, _) in shadelsi_scene::builtin_list() {
            let scene = shadelsi_scene::builtin(name).unwrap();
            for m in Method::ALL {
                let stream_spec = set_up_for.unwrap_or(&spec);
                let s = setup(stream_spec, &scene, m, SetupOptions::default()).unwrap();
                let size = (scene.width, scene.height);
                let chip = check_both(&spec, &s.words, size, &format!("{what}: {name} {m}"));
                assert!(chip.done());
                assert!(chip.counters().pixels > 0, "{what}: {name} {m}: no pixels");
            }
        }
    }
}

#[test]
fn fifo_and_queue_depths() {
    // FIFO depths from 1 (the front end never holds a second word) up, and queue depths from
    // 1; every method on a scene where one object hides another (depth-test failures in the
    // kernel).
    let scene = shadelsi_scene::builtin("two-materials").unwrap();
    for fifo in [1, 2, 3, 16] {
        for queue in [1, 2, 4] {
            let spec = spec_with(queue, fifo);
            for m in Method::ALL {
                let s = setup(&spec, &scene, m, SetupOptions::default()).unwrap();
                let what = format!("fifo {fifo} queue {queue} {m}");
                let size = (scene.width, scene.height);
                let chip = check_both(&spec, &s.words, size, &what);
                assert!(
                    chip.counters().depth_fail > 0,
                    "{what}: no depth-test failure"
                );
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
    let size = (scene.width, scene.height);
    let a = check(&spec, &s.words, size, &[u64::MAX], "reference run");
    // A chip stopped in the middle of another stream (span queue, FIFO, table and decoder
    // all in use), then reset.
    let mut b = Chip::new(&spec, scene.width, scene.height);
    Driver::new(&other.words).run(&mut b, &mut NoProbe, a.counters().clocks / 3);
    assert!(!b.quiescent());
    b.reset();
    assert_eq!(b.state(), Chip::new(&spec, size.0, size.1).state());
    Driver::new(&s.words).run(&mut b, &mut NoProbe, u64::MAX);
    assert_eq!(a.state(), b.state(), "reset chip");
}

/// One mode's adders regrouped: each adder of the mode into clock phase 0 or 1 by the bits of
/// `split` (all in phase 0 when `two` is false), never earlier than the adder before it in its
/// channel's chain (a register steps before its addend does: the spec's rule).
fn regroup(phases: &[Vec<[String; 2]>], two: bool, split: u32) -> Vec<Vec<[String; 2]>> {
    let all: Vec<[String; 2]> = phases.concat();
    if !two {
        return vec![all];
    }
    let mut out = vec![vec![], vec![]];
    let mut last = [0usize; 2];
    for (i, a) in all.into_iter().enumerate() {
        let chan = usize::from(a[0].starts_with("s."));
        last[chan] = last[chan].max((split >> i) as usize & 1);
        out[last[chan]].push(a);
    }
    out
}

/// The parameters of a generated spec variant.
#[derive(Debug, Clone)]
struct Variant {
    adders: u32,
    /// Per mode: two phases or one, the split, and whether a mode with channel s adds the
    /// power table's entry.
    schedules: Vec<(bool, u32, bool)>,
    /// Register widths taken off d and s (with their fractions) and z (loads narrowed to fit).
    narrower: [u32; 3],
    bus_width: u32,
    table_addr_bits: u32,
    pixel_bits: u32,
    fifo_depth: u32,
    span_queue: u32,
    dense: bool,
}

impl Variant {
    /// The built-in spec with this variant's changes; None when they do not make a valid spec.
    fn spec(&self) -> Option<Spec> {
        let mut spec = Spec::builtin();
        let mut widest = 0;
        for (m, &(two, split, specular)) in spec.modes.iter_mut().zip(&self.schedules) {
            m.phases = regroup(&m.phases, two, split);
            widest = m.phases.iter().map(Vec::len).fold(widest, usize::max);
            if m.channels.iter().any(|c| c == "s") {
                m.specular_table = specular;
            }
        }
        spec.timing.adders = self.adders.max(widest as u32);
        let [nd, ns, nz] = self.narrower;
        // Channel d keeps its integer bits too (it holds intensities up to the full scale).
        spec.channels.d.width -= nd;
        spec.channels.d.frac -= nd;
        // Channel s keeps its integer bits (its fraction is at most its width less the sign).
        spec.channels.s.width -= ns;
        spec.channels.s.frac -= ns;
        spec.depth.width -= nz;
        let (wd, ws, wz) = (
            spec.channels.d.width,
            spec.channels.s.width,
            spec.depth.width,
        );
        spec.loads.d.iter_mut().for_each(|l| *l = (*l).min(wd));
        spec.loads.s.iter_mut().for_each(|l| *l = (*l).min(ws));
        spec.loads.z = spec.loads.z.min(wz);
        spec.loads.dz = spec.loads.dz.min(wz);
        spec.bus.width = self.bus_width;
        spec.output.table_addr_bits = self.table_addr_bits;
        spec.output.pixel_bits = self.pixel_bits;
        spec.bus.fifo_depth = self.fifo_depth;
        spec.timing.span_queue = self.span_queue;
        if self.dense {
            spec.bus.packing = shadelsi_spec::Packing::Dense;
        }
        spec.validate("variant").ok().map(|_| spec)
    }
}

fn variant() -> impl Strategy<Value = Variant> {
    let modes = Spec::builtin().modes.len();
    (
        1u32..=8,
        proptest::collection::vec((any::<bool>(), any::<u32>(), any::<bool>()), modes),
        [0u32..=11, 0u32..=8, 0u32..=7],
        prop_oneof![Just(28u32), Just(30), Just(32), Just(40), Just(64)],
        2u32..=12,
        4u32..=8,
        prop_oneof![Just(1u32), Just(2), Just(3), Just(16)],
        (1u32..=5, any::<bool>()),
    )
        .prop_map(
            |(
                adders,
                schedules,
                narrower,
                bus_width,
                table_addr_bits,
                pixel_bits,
                fifo,
                (queue, dense),
            )| {
                Variant {
                    adders,
                    schedules,
                    narrower,
                    bus_width,
                    table_addr_bits,
                    pixel_bits,
                    fifo_depth: fifo,
                    span_queue: queue,
                    dense,
                }
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Real command streams with random corruption (garbage words, truncation, spans off
    /// the frame, a too-small frame memory), handed back in slices.
    #[test]
    fn corrupted_streams(
        method in 0usize..5,
        edits in proptest::collection::vec((any::<usize>(), any::<u32>()), 0..6),
        cut in any::<usize>(),
        mem_shrink in 0u32..3,
        span_queue in 1u32..6,
        dense in any::<bool>(),
        slices in proptest::collection::vec(1u64..3000, 1..8),
    ) {
        let mut spec = spec_with(span_queue, Spec::builtin().bus.fifo_depth);
        if dense {
            spec.bus.packing = shadelsi_spec::Packing::Dense;
        }
        let scene = shadelsi_scene::builtin("triangle").unwrap();
        let s = setup(&spec, &scene, Method::ALL[method], SetupOptions::default()).unwrap();
        let mut words = s.words.clone();
        for (at, w) in edits {
            let i = at % words.len();
            words[i] = u64::from(w);
        }
        words.truncate(words.len() - cut % 8);
        let size = (scene.width - mem_shrink * 9, scene.height - mem_shrink * 7);
        check(&spec, &words, size, &slices, "corrupted stream");
    }

    /// Valid spec variants: other adder counts and clock schedules (adder patterns with and
    /// without a compiled kernel copy), modes with and without the power table, narrower
    /// registers and bus (values over more words), other power-table sizes and pixel widths
    /// (the kernel's copy without the built-in constants), FIFO and queue depths.
    #[test]
    fn spec_variants(
        v in variant(),
        method in 0usize..5,
        scene in prop_oneof![Just("triangle"), Just("two-materials")],
        slices in proptest::collection::vec(1u64..3000, 1..8),
    ) {
        let spec = v.spec();
        prop_assume!(spec.is_some());
        let spec = spec.unwrap();
        let scene = shadelsi_scene::builtin(scene).unwrap();
        let s = setup(&spec, &scene, Method::ALL[method], SetupOptions::default());
        prop_assume!(s.is_ok());
        let words = s.unwrap().words;
        let size = (scene.width, scene.height);
        let chip = check(&spec, &words, size, &[u64::MAX], "spec variant");
        prop_assert!(chip.done());
        check(&spec, &words, size, &slices, "spec variant, in slices");
    }
}

#[test]
fn the_variants_are_mostly_valid_and_reach_every_kind_of_schedule() {
    // The generated axis is not empty: of a fixed sample of variants, most make a valid spec
    // that the setup takes for most methods, some with a schedule of one clock a pixel for a
    // mode the built-in spec gives two, and some the other way round.
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let builtin = Spec::builtin();
    let (mut valid, mut merged, mut split, mut set_up) = (0, 0, 0, 0);
    for _ in 0..200 {
        let v = variant().new_tree(&mut runner).unwrap().current();
        let Some(spec) = v.spec() else { continue };
        valid += 1;
        let scene = shadelsi_scene::builtin("triangle").unwrap();
        set_up += Method::ALL
            .iter()
            .filter(|&&m| setup(&spec, &scene, m, SetupOptions::default()).is_ok())
            .count();
        for (m, b) in spec.modes.iter().zip(&builtin.modes) {
            merged += usize::from(m.phases.len() < b.phases.len());
            split += usize::from(m.phases.len() > b.phases.len());
        }
    }
    assert!(valid > 150, "only {valid} of 200 variants are valid");
    assert!(merged > 0 && split > 0, "merged {merged} split {split}");
    // A variant whose modes with channel s all lack the power table refuses the glossy
    // triangle for the four methods with a specular term (it used to drop the highlight).
    assert!(
        set_up > 3 * valid,
        "setup took only {set_up} of {valid} x 5 methods"
    );
}
