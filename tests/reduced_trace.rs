//! A trace of some signals (`--signals`) captures only their blocks' signals (the sinks tell
//! the model which they read, `Probe::wanted`). Its values must be those of the whole trace:
//! each reduced CSV trace of a real frame is checked column by column, clock by clock, against
//! the trace of all signals, and each reduced VCD and JSON Lines trace is checked byte for byte
//! against the same trace made with every signal captured.

use shadelsi_hw::{run, Chip, Probe};
use shadelsi_setup::{setup, Method, SetupOptions};
use shadelsi_spec::Spec;
use shadelsi_trace::{Format, Sink, Window};
use std::collections::HashMap;

/// Signal selections across the chip's blocks: each block alone, parts of blocks, mixes.
const SELECTIONS: &[&[&str]] = &[
    &["bus"],
    &["fifo", "dec"],
    &["dec.pop"],
    &["array"],
    &["array.s", "span.z"],
    &["span"],
    &["out"],
    &["out.pix", "wr.pass"],
    &["wr"],
    &["bus.data", "array.d.f", "out.valid", "wr.z", "dec.left"],
];

/// A probe that asks for every signal (the default) and hands the snapshot on.
struct AllSignals<P>(P);

impl<P: Probe> Probe for AllSignals<P> {
    fn clock(&mut self, clock: u64, values: &[u64]) {
        self.0.clock(clock, values);
    }
}

/// The command words of a frame that runs every block (the default scene, kai-cubic: every
/// span goes through the array, output stage and writer).
fn frame() -> (Spec, shadelsi_scene::ScreenScene, Vec<u64>) {
    let spec = Spec::builtin();
    let scene = shadelsi_scene::resolve("default").unwrap_or_else(|e| panic!("{e}"));
    let s = setup(&spec, &scene, Method::KaiCubic, SetupOptions::default())
        .unwrap_or_else(|e| panic!("setup: {e:?}"));
    (spec, scene, s.words)
}

/// The trace of `window` in `format`; with `all`, every signal is captured.
fn trace(format: Format, window: &Window, all: bool) -> String {
    let (spec, scene, words) = frame();
    let mut chip = Chip::new(&spec, scene.width, scene.height);
    let sink = Sink::for_chip(format, Vec::new(), &chip, window).expect("a sink");
    let sink = match sink {
        Sink::Vcd(v) => Sink::Vcd(v.with_date("fixed")),
        other => other,
    };
    let (r, out) = if all {
        let mut p = AllSignals(sink);
        let r = run(&mut chip, &words, &mut p, None);
        (r, p.0.finish())
    } else {
        let mut p = sink;
        let r = run(&mut chip, &words, &mut p, None);
        (r, p.finish())
    };
    assert!(!r.truncated && r.status.errors == 0, "the frame drains");
    String::from_utf8(out.expect("write the trace")).expect("UTF-8")
}

/// Column names and rows of a CSV trace.
fn parse_csv(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut lines = text.lines();
    let names = lines
        .next()
        .expect("a header")
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (names, rows)
}

#[test]
fn a_reduced_trace_holds_the_whole_traces_columns() {
    let (names, rows) = parse_csv(&trace(Format::Csv, &Window::all(), false));
    let col: HashMap<&str, usize> = names
        .iter()
        .enumerate()
        .map(|(k, n)| (n.as_str(), k))
        .collect();
    assert!(rows.len() > 10_000, "a real frame: {} clocks", rows.len());
    for sel in SELECTIONS {
        let w = Window::all().with_signals(sel.iter().copied());
        let (rnames, rrows) = parse_csv(&trace(Format::Csv, &w, false));
        assert!(rnames.len() < names.len(), "{sel:?} selects a part");
        assert_eq!(rrows.len(), rows.len(), "{sel:?}: one row a clock");
        let cols: Vec<usize> = rnames.iter().map(|n| col[n.as_str()]).collect();
        for (c, (rrow, row)) in rrows.iter().zip(&rows).enumerate() {
            for (k, &j) in cols.iter().enumerate() {
                assert_eq!(
                    rrow[k], row[j],
                    "{sel:?}: `{}` at row {c} (clock {})",
                    rnames[k], row[0]
                );
            }
        }
        // The columns that change in the frame are most of them, so a column left at 0 shows.
        let changing = (1..rnames.len())
            .filter(|&k| rrows.iter().any(|r| r[k] != rrows[0][k]))
            .count();
        assert!(
            2 * changing >= rnames.len() - 1,
            "{sel:?}: {changing} of {} columns change",
            rnames.len() - 1
        );
    }
}

#[test]
fn reduced_vcd_and_jsonl_traces_are_those_of_a_full_capture() {
    for format in [Format::Vcd, Format::Jsonl] {
        for sel in SELECTIONS {
            let w = Window::all().with_signals(sel.iter().copied());
            let reduced = trace(format, &w, false);
            let full = trace(format, &w, true);
            assert!(reduced == full, "{format} {sel:?}: the traces differ");
        }
    }
}
