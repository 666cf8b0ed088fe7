//! The FST sink read back by two independent readers: wellen (Rust) and GTKWave's `fst2vcd`
//! (libfst, C; from Debian's gtkwave package, scripts/install-hdl-tools.sh; the tests fail
//! when it is missing). `fst2vcd`'s value changes must be those of our own VCD sink for the
//! same run, and wellen's values those fed in, at every clock: over many blocks, every width
//! from 1 to 64, values with the top bit set, changes far apart, a window, a reduced signal
//! set, and no clock at all.

mod common;

use common::*;
use shadelsi_hw::{Probe, Signal};
use shadelsi_spec::mask;
use shadelsi_trace::{FstOptions, FstPack, FstSink, VcdSink, Window};
use std::collections::HashMap;
use std::io::Cursor;
use std::process::Command;

const PERIOD_NS: u32 = 100;

/// Signals of every width from 1 to 64, in a few scopes (one signed, as registers are).
fn wide_signals() -> Vec<Signal> {
    (1..=64u32)
        .map(|w| Signal {
            name: format!("g{}.s{}.v{w}", w % 3, w % 2),
            width: w,
            signed: w % 5 == 0,
        })
        .collect()
}

/// `clocks` snapshots of `sigs`: some signals change every clock, some every few, some once
/// in hundreds of clocks (long time deltas); values fill their width (top bit set too).
fn wide_run(sigs: &[Signal], clocks: u64) -> Vec<(u64, Vec<u64>)> {
    let mut x = 0x9e37_79b9_7f4a_7c15u64;
    let mut vals = vec![0u64; sigs.len()];
    (0..clocks)
        .map(|c| {
            for (i, (v, s)) in vals.iter_mut().zip(sigs).enumerate() {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                let every = [1, 2, 3, 7, 150, 400][i % 6];
                if c % every == (i as u64) % every {
                    *v = x & mask(s.width);
                }
            }
            (c, vals.clone())
        })
        .collect()
}

fn feed<P: Probe>(p: &mut P, run: &[(u64, Vec<u64>)]) {
    for (c, v) in run {
        p.clock(*c, v);
    }
}

fn fst_of(sigs: &[Signal], w: &Window, opts: FstOptions, run: &[(u64, Vec<u64>)]) -> Vec<u8> {
    let mut sink =
        FstSink::with_options(Cursor::new(Vec::new()), sigs, w, PERIOD_NS, opts).unwrap();
    feed(&mut sink, run);
    sink.finish().unwrap().into_inner()
}

fn vcd_of(sigs: &[Signal], w: &Window, run: &[(u64, Vec<u64>)]) -> String {
    let mut sink = VcdSink::new(Vec::new(), sigs, w, PERIOD_NS).unwrap();
    feed(&mut sink, run);
    String::from_utf8(sink.finish().unwrap()).unwrap()
}

fn require(tool: &str) {
    let found = Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    assert!(
        found,
        "{tool} is not installed: run scripts/install-hdl-tools.sh (as root) first"
    );
}

/// GTKWave's `fst2vcd` of `bytes`.
fn fst2vcd(bytes: &[u8]) -> String {
    require("fst2vcd");
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("t.fst");
    std::fs::write(&path, bytes).unwrap();
    let o = Command::new("fst2vcd").arg(&path).output().unwrap();
    assert!(
        o.status.success(),
        "fst2vcd failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// A value as a VCD holds it: its bits, or `None` when any bit is unknown.
type Value = Option<u128>;

/// The value changes of a VCD text, `(time, dotted name, value)` in file order, and the last
/// time.
fn changes(text: &str) -> (Vec<(u64, String, Value)>, u64) {
    let mut scopes: Vec<String> = Vec::new();
    let mut names: HashMap<String, String> = HashMap::new();
    let mut out = Vec::new();
    let mut time = 0;
    let mut words = text.split_whitespace();
    let value = |bits: &str| -> Value { u128::from_str_radix(bits, 2).ok() };
    while let Some(w) = words.next() {
        match w {
            "$scope" => {
                words.next();
                scopes.push(words.next().unwrap().to_string());
            }
            "$upscope" => {
                scopes.pop();
            }
            "$var" => {
                let (_, _, id, name) = (words.next(), words.next(), words.next(), words.next());
                let mut full = scopes.clone();
                full.push(name.unwrap().to_string());
                names.insert(id.unwrap().to_string(), full.join("."));
            }
            "$date" | "$version" | "$timescale" | "$comment" => {
                for w in words.by_ref() {
                    if w == "$end" {
                        break;
                    }
                }
            }
            _ if w.starts_with('#') => time = w[1..].parse().unwrap(),
            _ if w.starts_with('b') => {
                let id = words.next().unwrap();
                out.push((time, names[id].clone(), value(&w[1..])));
            }
            _ if w.len() >= 2 && matches!(w.as_bytes()[0], b'0' | b'1' | b'x' | b'z') => {
                out.push((time, names[&w[1..]].clone(), value(&w[..1])));
            }
            _ => {}
        }
    }
    (out, time)
}

/// `fst2vcd`'s changes of the FST equal the VCD sink's, once the unknown values the FST holds
/// before a window (at time 0) are set aside.
fn assert_same_changes(fst: &[u8], vcd: &str, window_start: u64) {
    // The order of the changes at one time is the writer's.
    let text = fst2vcd(fst);
    // The header's time zero is a display offset for GTKWave (fst-writer wrote the window's
    // start there, and GTKWave showed a window from clock 5000 at twice its time).
    assert!(
        text.lines()
            .all(|l| !l.starts_with("$timezero") || l.contains(" 0 ")),
        "a time zero other than 0: {}",
        text.lines()
            .find(|l| l.starts_with("$timezero"))
            .unwrap_or("")
    );
    let (mut from_fst, end_fst) = changes(&text);
    let (mut from_vcd, end_vcd) = changes(vcd);
    from_fst.sort();
    from_vcd.sort();
    let (unknown, known): (Vec<_>, Vec<_>) = from_fst
        .into_iter()
        .partition(|(t, _, v)| *t == 0 && v.is_none() && window_start > 0);
    assert!(unknown.iter().all(|(t, _, _)| *t == 0));
    assert!(!from_vcd.is_empty());
    assert_eq!(known.len(), from_vcd.len(), "as many changes");
    for (k, (a, b)) in known.iter().zip(&from_vcd).enumerate() {
        assert_eq!(a, b, "change {k}");
    }
    assert_eq!(end_fst, end_vcd, "the end of the dump");
}

/// wellen's value of every selected signal at every clock of `run` is the one fed in.
fn assert_wellen_values(
    bytes: &[u8],
    sigs: &[Signal],
    sel: &[usize],
    run: &[(u64, Vec<u64>)],
    inside: impl Fn(u64) -> bool,
) {
    let mut wave = wellen::simple::read_from_reader(Cursor::new(bytes.to_vec())).unwrap();
    let h = wave.hierarchy();
    let refs: Vec<_> = sel
        .iter()
        .map(|&i| {
            let mut path: Vec<&str> = vec!["chip"];
            path.extend(sigs[i].name.split('.'));
            let leaf = path.pop().unwrap();
            let var = h.lookup_var(&path, &leaf).expect("the signal is there");
            assert_eq!(h[var].length(), Some(sigs[i].width));
            h[var].signal_ref()
        })
        .collect();
    wave.load_signals(&refs);
    let times = wave.time_table().to_vec();
    let period = u64::from(PERIOD_NS);
    let mut checked = 0;
    for (c, vals) in run.iter().filter(|(c, _)| inside(*c)) {
        for half in [0, period / 2] {
            let idx = times.binary_search(&(c * period + half)).unwrap() as u32;
            for (&i, r) in sel.iter().zip(&refs) {
                let s = wave.get_signal(*r).unwrap();
                let bits = s
                    .get_value_at(&s.get_offset(idx).unwrap(), 0)
                    .to_bit_string()
                    .unwrap();
                assert_eq!(
                    u64::from_str_radix(&bits, 2).unwrap(),
                    vals[i],
                    "{} at clock {c}",
                    sigs[i].name
                );
            }
        }
        checked += 1;
    }
    assert!(checked > 0);
}

fn blocks_of(clocks: usize) -> FstOptions {
    FstOptions {
        block_clocks: clocks,
        ..FstOptions::default()
    }
}

#[test]
fn every_width_reads_back_in_both_readers_over_many_blocks() {
    let sigs = wide_signals();
    let run = wide_run(&sigs, 3000);
    let all: Vec<usize> = (0..sigs.len()).collect();
    for (opts, what) in [
        (blocks_of(37), "37-clock blocks"),
        (FstOptions::default(), "one block"),
        (
            FstOptions {
                block_clocks: 1000,
                pack: FstPack::Raw,
            },
            "raw chains",
        ),
        (blocks_of(1), "a block a clock"),
    ] {
        let w = Window::all();
        let bytes = fst_of(&sigs, &w, opts, &run);
        assert_wellen_values(&bytes, &sigs, &all, &run, |_| true);
        assert_same_changes(&bytes, &vcd_of(&sigs, &w, &run), 0);
        eprintln!("{what}: {} bytes", bytes.len());
    }
}

#[test]
fn a_window_and_a_signal_set_read_back_in_both_readers() {
    let sigs = wide_signals();
    let run = wide_run(&sigs, 2000);
    let w = Window::all()
        .with_clocks("333..1500")
        .unwrap()
        .with_signals(["g1", "g0.s0.v60"]);
    let sel = w.select(&sigs).unwrap();
    assert!(sel.len() > 10 && sel.len() < sigs.len(), "{sel:?}");
    let bytes = fst_of(&sigs, &w, blocks_of(100), &run);
    assert_wellen_values(&bytes, &sigs, &sel, &run, |c| (333..1500).contains(&c));
    assert_same_changes(&bytes, &vcd_of(&sigs, &w, &run), 333);
}

#[test]
fn the_chip_run_in_small_blocks_is_the_vcd_sinks_in_fst2vcd() {
    let rows = record().rows;
    let sigs = signals();
    for w in [
        Window::all(),
        Window::all().with_clocks("7..60").unwrap(),
        Window::all().with_signals(["array", "out.pix"]),
    ] {
        let mut sink =
            FstSink::with_options(Cursor::new(Vec::new()), &sigs, &w, PERIOD_NS, blocks_of(5))
                .unwrap();
        run(&mut sink);
        let bytes = sink.finish().unwrap().into_inner();
        let sel = w.select(&sigs).unwrap();
        let inside = |c: u64| w.clocks.contains(c);
        assert_wellen_values(&bytes, &sigs, &sel, &rows, inside);
        let mut vcd = VcdSink::new(Vec::new(), &sigs, &w, PERIOD_NS).unwrap();
        run(&mut vcd);
        let vcd = String::from_utf8(vcd.finish().unwrap()).unwrap();
        assert_same_changes(&bytes, &vcd, w.clocks.start);
    }
}

#[test]
fn an_empty_dump_reads_back_in_both_readers() {
    let sigs = wide_signals();
    for w in ["0..", "500.."] {
        let w = Window::all().with_clocks(w).unwrap();
        let bytes = fst_of(&sigs, &w, FstOptions::default(), &[]);
        let text = fst2vcd(&bytes);
        let (ch, end) = changes(&text);
        assert!(ch.iter().all(|(_, _, v)| v.is_none()), "all unknown");
        assert_eq!(ch.len(), sigs.len() + 1, "every signal and clk, once");
        assert_eq!(end, (w.clocks.start * u64::from(PERIOD_NS)).max(1));
        let wave = wellen::simple::read_from_reader(Cursor::new(bytes)).unwrap();
        assert_eq!(wave.hierarchy().iter_vars().count(), sigs.len() + 1);
    }
}

/// The values at `time` as fst-reader reads them when asked from that time on: it starts at
/// the block holding `time`, from that block's frame.
fn values_from(bytes: &[u8], time: u64) -> HashMap<String, u64> {
    let mut r = fst_reader::FstReader::open(Cursor::new(bytes.to_vec())).unwrap();
    let mut names = HashMap::new();
    let mut scopes: Vec<String> = Vec::new();
    r.read_hierarchy(|e| match e {
        fst_reader::FstHierarchyEntry::Scope { name, .. } => scopes.push(name),
        fst_reader::FstHierarchyEntry::UpScope => {
            scopes.pop();
        }
        fst_reader::FstHierarchyEntry::Var { name, handle, .. } => {
            let mut full = scopes[1..].to_vec();
            full.push(name);
            names.insert(handle.get_index(), full.join("."));
        }
        _ => {}
    })
    .unwrap();
    let mut at = HashMap::new();
    let filter = fst_reader::FstFilter::filter_time(time, time);
    r.read_signals(&filter, |t, h, v| {
        if let (true, fst_reader::FstSignalValue::String(bits)) = (t <= time, v) {
            let bits = std::str::from_utf8(bits).unwrap();
            at.insert(
                names[&h.get_index()].clone(),
                u64::from_str_radix(bits, 2).unwrap(),
            );
        }
    })
    .unwrap();
    at
}

#[test]
fn a_read_from_a_later_block_starts_from_its_frame() {
    let sigs = wide_signals();
    let run = wide_run(&sigs, 2000);
    let period = u64::from(PERIOD_NS);
    let bytes = fst_of(&sigs, &Window::all(), blocks_of(64), &run);
    // Inside blocks (at a rise, at a fall), at the first rise and the last fall of a block,
    // between a block's start (the fall before) and its first rise, where only its frame holds
    // the values, and the end of the dump (the last block: no change, a frame).
    let times = [
        (100, 1),
        (1000, 0),
        (1024, 0),
        (1087, 1),
        (1793, 1),
        (1999, 1),
    ]
    .map(|(clock, half)| (clock * period + half * period / 2, clock, half))
    .into_iter()
    .chain([(1024 * period - 1, 1023, 1), (1088 * period - 10, 1087, 1)])
    .chain([(2000 * period, 1999, 1)]);
    for (t, clock, half) in times {
        let at = values_from(&bytes, t);
        assert_eq!(at["clk"], 1 - half, "clk at {t}");
        for (s, &v) in sigs.iter().zip(&run[clock as usize].1) {
            assert_eq!(at[&s.name], v, "{} at {t}", s.name);
        }
    }
}

/// The value change blocks of an FST file (walking its blocks), and the header's end time and
/// block count.
fn blocks_and_header(bytes: &[u8]) -> (u64, u64, u64) {
    let u64_at = |at: usize| u64::from_be_bytes(bytes[at..at + 8].try_into().unwrap());
    let (mut at, mut blocks) = (0, 0);
    while at < bytes.len() {
        blocks += u64::from(bytes[at] == 8);
        at += 1 + u64_at(at + 1) as usize;
    }
    assert_eq!(at, bytes.len(), "the blocks fill the file");
    (blocks, u64_at(17), u64_at(65))
}

#[test]
fn the_header_counts_the_blocks_and_ends_at_the_end() {
    let sigs = wide_signals();
    let run = wide_run(&sigs, 1000);
    for (clocks, blocks) in [
        (64, 16 + 1),
        (1000, 1 + 1),
        (FstOptions::default().block_clocks, 2),
    ] {
        let bytes = fst_of(&sigs, &Window::all(), blocks_of(clocks), &run);
        let (walked, end, counted) = blocks_and_header(&bytes);
        assert_eq!((walked, counted), (blocks, blocks), "{clocks}-clock blocks");
        assert_eq!(end, 1000 * u64::from(PERIOD_NS));
    }
    let bytes = fst_of(&sigs, &Window::all(), FstOptions::default(), &[]);
    assert_eq!(blocks_and_header(&bytes), (1, 1, 1));
}
