//! Golden per-clock traces: `traces/<scene>-<method>.csv` hold every signal of the model at
//! every clock of small runs that together use every chip mode (see traces/README.md). Each
//! test regenerates its trace in a temporary directory with the trace library's sink (the code
//! `shadelsi trace` runs) and compares it with the golden file using
//! `shadelsi_trace::diff_trace_files` (the code `shadelsi diff-trace` runs).
//!
//! Blessing is explicit: with `SHADELSI_BLESS=1` the tests (re)write the golden files instead
//! of comparing. `SHADELSI_BLESS=1 cargo test -p shadelsi-suite --test golden_traces`.

use shadelsi_hw::{run, Chip, Probe};
use shadelsi_setup::{setup, Method, SetupOptions};
use shadelsi_spec::Spec;
use shadelsi_trace::{diff_trace_files, Format, Sink, Window};
use std::collections::BTreeSet;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// One golden trace: the scene, the method, the chip mode it must run in, and the clock
/// window (`None`: the whole frame).
struct Golden {
    scene: &'static str,
    method: &'static str,
    mode: &'static str,
    clocks: Option<&'static str>,
}

const GOLDENS: &[Golden] = &[
    Golden {
        scene: "triangle",
        method: "gouraud",
        mode: "linear",
        clocks: None,
    },
    Golden {
        scene: "triangle",
        method: "kai-quad",
        mode: "quad2",
        clocks: None,
    },
    Golden {
        scene: "triangle",
        method: "kai-cubic",
        mode: "cubic2",
        clocks: None,
    },
    Golden {
        scene: "matte",
        method: "kai-cubic",
        mode: "cubic1",
        clocks: Some("0..5000"),
    },
    Golden {
        scene: "matte",
        method: "kai-quad",
        mode: "quad1",
        clocks: Some("0..5000"),
    },
];

const BLESS_HOW: &str = "SHADELSI_BLESS=1 cargo test -p shadelsi-suite --test golden_traces";

fn traces_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("traces")
}

fn blessing() -> bool {
    std::env::var("SHADELSI_BLESS").is_ok_and(|v| v == "1")
}

/// Forwards every clock to the sink and notes the modes the array runs in.
struct ModeProbe<P> {
    inner: P,
    active: usize,
    mode: usize,
    modes: BTreeSet<u64>,
    clocks: u64,
}

impl<P: Probe> Probe for ModeProbe<P> {
    fn clock(&mut self, clock: u64, values: &[u64]) {
        if values[self.active] == 1 {
            self.modes.insert(values[self.mode]);
        }
        self.clocks = self.clocks.max(clock + 1);
        self.inner.clock(clock, values);
    }
}

/// Run the golden's scene and write its CSV trace to `out`.
fn generate(g: &Golden, out: &Path) {
    let spec = Spec::builtin();
    let scene = shadelsi_scene::resolve(g.scene).unwrap_or_else(|e| panic!("{e}"));
    let method = Method::parse(g.method).expect("a method name");
    let s = setup(&spec, &scene, method, SetupOptions::default())
        .unwrap_or_else(|e| panic!("{}: setup: {e:?}", g.scene));
    let mut chip = Chip::new(&spec, scene.width, scene.height);
    let mut window = Window::all();
    if let Some(c) = g.clocks {
        window = window.with_clocks(c).expect("a valid window");
    }
    let file = BufWriter::new(File::create(out).expect("create the trace file"));
    let sink = Sink::for_chip(Format::Csv, file, &chip, &window).expect("a CSV sink");
    let index = |name: &str| {
        chip.signals()
            .iter()
            .position(|s| s.name == name)
            .unwrap_or_else(|| panic!("signal {name}"))
    };
    let mut probe = ModeProbe {
        active: index("array.active"),
        mode: index("array.mode"),
        inner: sink,
        modes: BTreeSet::new(),
        clocks: 0,
    };
    // As `shadelsi trace` does: the run stops at the end of the window.
    let r = run(&mut chip, &s.words, &mut probe, window.clocks.end);
    probe.inner.finish().expect("write the trace");

    let name = format!("{}-{}", g.scene, g.method);
    assert_eq!(r.status.errors, 0, "{name}: {}", r.status.describe());
    match window.clocks.end {
        None => assert!(!r.truncated, "{name}: the frame drains"),
        Some(end) => assert_eq!(
            (r.truncated, probe.clocks),
            (true, end),
            "{name}: the frame is longer than the window {}",
            window.clocks
        ),
    }
    let code = u64::from(
        chip.modes()
            .iter()
            .find(|m| m.name == g.mode)
            .unwrap_or_else(|| panic!("the spec has a mode {}", g.mode))
            .code,
    );
    assert_eq!(
        probe.modes,
        BTreeSet::from([code]),
        "{name}: the array runs in mode {} (code {code}) only",
        g.mode
    );
}

fn check(g: &Golden) {
    let name = format!("{}-{}.csv", g.scene, g.method);
    let golden = traces_dir().join(&name);
    let tmp = tempfile::tempdir().expect("a temporary directory");
    let fresh = tmp.path().join(&name);
    generate(g, &fresh);

    if blessing() {
        // Replace the golden atomically: copy beside it, then rename over it.
        let part = traces_dir().join(format!(".{name}.part"));
        std::fs::copy(&fresh, &part).expect("copy the new trace into traces/");
        std::fs::rename(&part, &golden).expect("replace the golden trace");
        let size = std::fs::metadata(&golden).map(|m| m.len()).unwrap_or(0);
        eprintln!("blessed {} ({size} bytes)", golden.display());
        return;
    }
    assert!(
        golden.is_file(),
        "golden trace {} is missing; bless it (write it from the current model) with\n  {BLESS_HOW}",
        golden.display()
    );
    let report = diff_trace_files(&golden, &fresh).unwrap_or_else(|e| panic!("{e}"));
    if !report.is_identical() {
        // Keep the new trace for a look (`shadelsi diff-trace`, a spreadsheet).
        let kept = Path::new(env!("CARGO_TARGET_TMPDIR")).join(&name);
        let kept = match std::fs::copy(&fresh, &kept) {
            Ok(_) => format!("the new trace is kept at {}", kept.display()),
            Err(e) => format!("(could not keep the new trace: {e})"),
        };
        panic!(
            "{} (expected, A) differs from the trace of the current model (actual, B):\n{report}\
             {kept}\nif the change is intended, re-bless with\n  {BLESS_HOW}",
            golden.display()
        );
    }
}

#[test]
fn golden_triangle_gouraud() {
    check(&GOLDENS[0]);
}

#[test]
fn golden_triangle_kai_quad() {
    check(&GOLDENS[1]);
}

#[test]
fn golden_triangle_kai_cubic() {
    check(&GOLDENS[2]);
}

#[test]
fn golden_matte_kai_cubic() {
    check(&GOLDENS[3]);
}

#[test]
fn golden_matte_kai_quad() {
    check(&GOLDENS[4]);
}

#[test]
fn the_goldens_cover_every_chip_mode() {
    let covered: BTreeSet<&str> = GOLDENS.iter().map(|g| g.mode).collect();
    for m in Spec::builtin().modes() {
        assert!(
            covered.contains(m.name.as_str()),
            "no golden trace runs mode {}",
            m.name
        );
    }
    let names: BTreeSet<String> = GOLDENS
        .iter()
        .map(|g| format!("{}-{}", g.scene, g.method))
        .collect();
    assert_eq!(names.len(), GOLDENS.len(), "one file per golden");
}
