//! A traced run (`Driver::run` with a probe) keeps one snapshot from clock to clock, asks the
//! probe for its signals once, and captures anew only what a clock can change (after a clock
//! that starts drained, not the array's and the pipeline's registers). Each clock's snapshot
//! must be the one `Chip::step_probed` builds afresh, and the chip's state after the run the
//! one it leaves: checked on the built-in scenes and methods, on the built-in spec and
//! shadelsi-2, for every signal and for probes that want a few, in runs handed back at many
//! points.

use shadelsi_hw::{BusIn, Chip, Driver, Probe};
use shadelsi_setup::{setup, Method, SetupOptions};
use shadelsi_spec::Spec;

/// Every snapshot a probe is handed, with its clock.
struct Record {
    want: u64,
    rows: Vec<(u64, Vec<u64>)>,
}

impl Probe for Record {
    fn wanted(&self) -> u64 {
        self.want
    }
    fn clock(&mut self, clock: u64, values: &[u64]) {
        self.rows.push((clock, values.to_vec()));
    }
}

/// The stream clock by clock through `Chip::step_probed`, as the host presents it (a word a
/// clock as the FIFO takes them, then end-of-stream) until the chip is done.
fn step_by_step(chip: &mut Chip, words: &[u64], probe: &mut Record) {
    let mut next = 0;
    while !(next == words.len() && chip.done()) {
        let bus = match words.get(next) {
            Some(&data) => BusIn {
                valid: true,
                data,
                eos: false,
            },
            None => BusIn {
                valid: false,
                data: 0,
                eos: true,
            },
        };
        next += usize::from(chip.step_probed(bus, probe));
    }
}

/// The snapshots of a traced `Driver::run` in slices of `slice` clocks against those of
/// `step_by_step`, with the probe wanting `want`.
fn check(spec: &Spec, words: &[u64], (w, h): (u32, u32), want: u64, slice: u64, what: &str) {
    let mut reference = Record {
        want,
        rows: Vec::new(),
    };
    let mut stepped = Chip::new(spec, w, h);
    step_by_step(&mut stepped, words, &mut reference);
    let mut traced = Record {
        want,
        rows: Vec::new(),
    };
    let mut chip = Chip::new(spec, w, h);
    let mut d = Driver::new(words);
    while !d.run(&mut chip, &mut traced, slice) {}
    assert_eq!(traced.rows.len(), reference.rows.len(), "{what}: clocks");
    for (t, r) in traced.rows.iter().zip(&reference.rows) {
        assert_eq!(t, r, "{what}: snapshot of clock {}", r.0);
    }
    assert_eq!(chip.state(), stepped.state(), "{what}: state");
    assert!(chip.counters().pixels > 0, "{what}: no pixels");
}

/// The wanted set of the signals named (a whole block by its name, as in `--signals`).
fn wanted(chip: &Chip, names: &[&str]) -> u64 {
    let mut m = 0;
    for (i, s) in chip.signals().iter().enumerate() {
        let block = s.name.split('.').next().unwrap();
        if names.iter().any(|n| *n == s.name || *n == block) {
            m |= 1 << i;
        }
    }
    assert_ne!(m, 0, "{names:?}: no such signal");
    m
}

#[test]
fn traced_runs_hand_the_probe_each_clocks_own_snapshot() {
    traced_runs_on(&Spec::builtin());
}

#[test]
fn traced_runs_on_the_second_spec_too() {
    // Dense packing, a 64-bit bus and a span queue of 8: other drained clocks and decoders.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/hw-spec/shadelsi-2.json");
    traced_runs_on(&Spec::load(std::path::Path::new(path)).unwrap());
}

fn traced_runs_on(spec: &Spec) {
    let spec = spec.clone();
    for name in ["default", "two-materials", "triangle"] {
        let scene = shadelsi_scene::builtin(name).unwrap();
        let size = (scene.width, scene.height);
        let chip = Chip::new(&spec, size.0, size.1);
        // Every signal; one block; signals of blocks captured apart (front end, array, output).
        let wants = [
            ("all", u64::MAX),
            ("out,wr", wanted(&chip, &["out", "wr"])),
            ("bus", wanted(&chip, &["bus"])),
            (
                "dec.left,array.s.f,out.pix",
                wanted(&chip, &["dec.left", "array.s.f", "out.pix"]),
            ),
        ];
        for m in Method::ALL {
            let s = setup(&spec, &scene, m, SetupOptions::default()).unwrap();
            for (signals, want) in wants {
                for slice in [u64::MAX, 1, 7] {
                    let what = format!("{name} {m}, signals {signals}, slices of {slice}");
                    check(&spec, &s.words, size, want, slice, &what);
                }
            }
        }
    }
}
