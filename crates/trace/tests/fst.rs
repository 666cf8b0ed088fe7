//! The FST sink, read back with wellen: every signal at every clock against the CSV trace of
//! the same run.

mod common;

use common::*;
use shadelsi_spec::mask;
use shadelsi_trace::{CsvSink, FstOptions, FstSink, Window};
use std::io::Cursor;

fn fst(window: &Window) -> Vec<u8> {
    let mut sink = FstSink::for_chip(Cursor::new(Vec::new()), &chip(), window).unwrap();
    run(&mut sink);
    sink.finish().unwrap().into_inner()
}

fn csv(window: &Window) -> (Vec<String>, Vec<(u64, Vec<i128>)>) {
    let mut sink = CsvSink::for_chip(Vec::new(), &chip(), window).unwrap();
    run(&mut sink);
    parse_csv(&String::from_utf8(sink.finish().unwrap()).unwrap())
}

fn read(bytes: &[u8]) -> wellen::simple::Waveform {
    wellen::simple::read_from_reader(Cursor::new(bytes.to_vec())).expect("wellen reads the FST")
}

/// Check every signal of `names` (and clk) at both edges of every clock of `rows` against
/// the FST; return the waveform's time table.
fn check_against_csv(bytes: &[u8], names: &[String], rows: &[(u64, Vec<i128>)]) -> Vec<u64> {
    let period = spec().clock.period_ns as u64;
    let sigs = signals();
    let mut wave = read(bytes);
    let h = wave.hierarchy();
    assert_eq!(
        h.timescale().map(|t| (t.factor, t.unit)),
        Some((1, wellen::TimescaleUnit::NanoSeconds))
    );
    assert_eq!(h.file_format(), wellen::FileFormat::Fst);
    let mut refs = Vec::new();
    for n in names {
        let mut path: Vec<&str> = vec!["chip"];
        path.extend(n.split('.'));
        let leaf = path.pop().unwrap();
        let var = h
            .lookup_var(&path, &leaf)
            .unwrap_or_else(|| panic!("{n} is in the FST"));
        let width = sigs.iter().find(|s| &s.name == n).unwrap().width;
        assert_eq!(h[var].length(), Some(width), "{n}");
        refs.push(h[var].signal_ref());
    }
    assert_eq!(
        h.iter_vars().count(),
        names.len() + 1,
        "the signals and clk"
    );
    let clk = h[h.lookup_var(&["chip"], &"clk").unwrap()].signal_ref();
    let mut all = refs.clone();
    all.push(clk);
    wave.load_signals(&all);
    let times = wave.time_table().to_vec();
    let value = |r, t: u64| -> u64 {
        let idx = match times.binary_search(&t) {
            Ok(i) => i,
            Err(i) => i.checked_sub(1).unwrap_or_else(|| panic!("time {t}")),
        } as u32;
        let s = wave.get_signal(r).unwrap();
        let off = s.get_offset(idx).expect("a value at or before the time");
        let bits = s.get_value_at(&off, 0).to_bit_string().unwrap();
        u64::from_str_radix(&bits, 2).unwrap()
    };
    for (c, vals) in rows {
        assert_eq!(value(clk, c * period), 1, "clk rises at clock {c}");
        assert_eq!(
            value(clk, c * period + period / 2),
            0,
            "clk falls in clock {c}"
        );
        for ((n, v), s) in names.iter().zip(vals).zip(&refs) {
            let width = sigs.iter().find(|x| &x.name == n).unwrap().width;
            let want = (*v as u64) & mask(width);
            assert_eq!(value(*s, c * period), want, "{n} at clock {c}");
            assert_eq!(value(*s, c * period + period / 2), want, "{n} in clock {c}");
        }
    }
    times
}

#[test]
fn fst_matches_the_csv_trace() {
    let bytes = fst(&Window::all());
    let (names, rows) = csv(&Window::all());
    assert_eq!(names.len(), signals().len());
    let times = check_against_csv(&bytes, &names, &rows);
    // Both edges of every clock, and the end of the last clock.
    let n = rows.len() as u64;
    assert_eq!(times.last(), Some(&(n * 100)));
    assert_eq!(times.len() as u64, 2 * n + 1);
}

#[test]
fn windowed_fst_starts_at_the_window() {
    let w = Window::all().with_clocks("5..20").unwrap();
    let bytes = fst(&w);
    let (names, rows) = csv(&w);
    assert_eq!(rows.len(), 15);
    let times = check_against_csv(&bytes, &names, &rows);
    // Every file starts at time 0 (as fst-writer's did): before the window every value is unknown.
    assert_eq!(times[..2], [0, 500]);
    assert_eq!(times.last(), Some(&2000));
    let mut wave = read(&bytes);
    let refs: Vec<_> = wave
        .hierarchy()
        .iter_vars()
        .map(|v| v.signal_ref())
        .collect();
    wave.load_signals(&refs);
    for r in refs {
        let s = wave.get_signal(r).unwrap();
        let bits = s
            .get_value_at(&s.get_offset(0).unwrap(), 0)
            .to_bit_string()
            .unwrap();
        assert!(bits.chars().all(|c| c == 'x'), "{bits} before the window");
    }
}

#[test]
fn filtered_fst_holds_only_the_selected_signals() {
    let w = Window::all().with_signals(["out", "bus.data", "array.s"]);
    let bytes = fst(&w);
    let (names, rows) = csv(&w);
    assert_eq!(names[0], "bus.data");
    assert!(names.iter().any(|n| n == "array.s.d3"));
    assert!(!names.iter().any(|n| n == "array.d.f"));
    check_against_csv(&bytes, &names, &rows);
}

#[test]
fn the_sink_stops_at_the_first_write_error() {
    // A disk that fills at the header, in a later block, and at the end (the last block, the
    // end block and the header's patch): each is an error of `finish`, never a panic.
    let full = full_size();
    for limit in [200, full / 2, full - 10, full - 1] {
        sink_on_a_disk_of(limit);
    }
}

/// The size of the file of `run` with every signal.
fn full_size() -> usize {
    fst(&Window::all()).len()
}

fn sink_on_a_disk_of(limit: usize) {
    struct Full(Cursor<Vec<u8>>, usize);
    impl std::io::Write for Full {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            let end = self.0.position() as usize + b.len();
            if end > self.1 {
                return Err(std::io::Error::other("disk full"));
            }
            self.0.write(b)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    impl std::io::Seek for Full {
        fn seek(&mut self, p: std::io::SeekFrom) -> std::io::Result<u64> {
            self.0.seek(p)
        }
    }
    let r = FstSink::for_chip(
        Full(Cursor::new(Vec::new()), limit),
        &chip(),
        &Window::all(),
    );
    let e = match r {
        Err(e) => e.to_string(),
        Ok(mut sink) => {
            run(&mut sink);
            sink.finish()
                .err()
                .expect("a full disk is an error")
                .to_string()
        }
    };
    assert!(e.contains("disk full"), "a disk of {limit} bytes: {e}");
}

#[test]
fn empty_windows_still_make_a_valid_file() {
    for w in ["100000..", "0..1"] {
        let w = Window::all().with_clocks(w).unwrap();
        let bytes = fst(&w);
        let wave = read(&bytes);
        assert_eq!(wave.hierarchy().iter_vars().count(), signals().len() + 1);
    }
    // No clock at all: the sink finished before the run.
    let sink = FstSink::for_chip(Cursor::new(Vec::new()), &chip(), &Window::all()).unwrap();
    let bytes = sink.finish().unwrap().into_inner();
    read(&bytes);
}

#[test]
fn fst_in_small_blocks_matches_the_csv_trace() {
    let opts = FstOptions {
        block_clocks: 3,
        ..FstOptions::default()
    };
    // The whole run (signed registers with negative values among them), and a window of a
    // reduced signal set; blocks of 3 clocks, so every block boundary falls somewhere new.
    for w in [
        Window::all(),
        Window::all()
            .with_clocks("5..40")
            .unwrap()
            .with_signals(["array", "bus.data"]),
    ] {
        let period = spec().clock.period_ns;
        let mut sink =
            FstSink::with_options(Cursor::new(Vec::new()), &signals(), &w, period, opts).unwrap();
        run(&mut sink);
        let bytes = sink.finish().unwrap().into_inner();
        let (names, rows) = csv(&w);
        check_against_csv(&bytes, &names, &rows);
    }
}
