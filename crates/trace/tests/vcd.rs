//! The VCD sink, read back with wellen.

mod common;

use common::*;
use shadelsi_spec::mask;
use shadelsi_trace::{CsvSink, VcdSink, Window};
use std::io::Cursor;

fn vcd(window: &Window) -> String {
    let mut sink = VcdSink::for_chip(Vec::new(), &chip(), window)
        .unwrap()
        .with_date("2000-01-01 00:00:00 UTC");
    run(&mut sink);
    String::from_utf8(sink.finish().unwrap()).unwrap()
}

fn csv(window: &Window) -> (Vec<String>, Vec<(u64, Vec<i128>)>) {
    let mut sink = CsvSink::for_chip(Vec::new(), &chip(), window).unwrap();
    run(&mut sink);
    parse_csv(&String::from_utf8(sink.finish().unwrap()).unwrap())
}

/// Check every signal of `names` (and clk) at every clock of `rows` against the VCD text.
fn check_against_csv(text: &str, names: &[String], rows: &[(u64, Vec<i128>)]) {
    let period = spec().clock.period_ns as u64;
    let sigs = signals();
    let mut wave = wellen::simple::read_from_reader(Cursor::new(text.as_bytes().to_vec()))
        .expect("wellen reads the dump");
    let h = wave.hierarchy();
    assert_eq!(
        h.timescale().map(|t| (t.factor, t.unit)),
        Some((1, wellen::TimescaleUnit::NanoSeconds))
    );
    let mut refs = Vec::new();
    for n in names {
        let mut path: Vec<&str> = vec!["chip"];
        path.extend(n.split('.'));
        let leaf = path.pop().unwrap();
        let var = h
            .lookup_var(&path, &leaf)
            .unwrap_or_else(|| panic!("{n} is in the dump"));
        let width = sigs.iter().find(|s| &s.name == n).unwrap().width;
        assert_eq!(h[var].length(), Some(width), "{n}");
        refs.push(h[var].signal_ref());
    }
    let clk = h[h.lookup_var(&["chip"], &"clk").unwrap()].signal_ref();
    let mut all = refs.clone();
    all.push(clk);
    wave.load_signals(&all);
    let times = wave.time_table().to_vec();
    let value = |r, t: u64| -> u64 {
        let idx = times
            .binary_search(&t)
            .unwrap_or_else(|_| panic!("time {t}")) as u32;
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
        for ((n, v), (r, s)) in names.iter().zip(vals).zip(refs.iter().zip(names)) {
            let width = sigs.iter().find(|x| &x.name == s).unwrap().width;
            assert_eq!(
                value(*r, c * period),
                (*v as u64) & mask(width),
                "{n} at clock {c}"
            );
        }
    }
}

#[test]
fn vcd_matches_the_csv_trace() {
    let text = vcd(&Window::all());
    let (names, rows) = csv(&Window::all());
    assert!(text.starts_with("$date\n  2000-01-01 00:00:00 UTC\n$end\n$version\n  shadelsi "));
    assert!(text.contains("$timescale 1 ns $end\n"));
    assert!(text.contains("$scope module chip $end\n"));
    assert!(text.contains("$var wire 1 ! clk $end\n"));
    assert!(
        text.contains("$var wire 48 "),
        "vectors carry their real width"
    );
    // Each scope is opened once, nested scopes inside their parent.
    assert_eq!(text.matches("$scope module array $end").count(), 1);
    assert_eq!(text.matches("$scope module d $end").count(), 1);
    assert_eq!(text.matches("$scope module s $end").count(), 1);
    assert_eq!(
        text.matches("$scope").count(),
        text.matches("$upscope $end").count()
    );
    let array = text.find("$scope module array $end").unwrap();
    let d = text.find("$scope module d $end").unwrap();
    let span = text.find("$scope module span $end").unwrap();
    assert!(array < d && d < span);
    // Ends with the timestamp of the end of the last clock, and a newline.
    let n = rows.len() as u64;
    assert!(
        text.ends_with(&format!("\n#{}\n", n * 100)),
        "{}",
        &text[text.len() - 40..]
    );
    check_against_csv(&text, &names, &rows);
}

#[test]
fn windowed_vcd_starts_with_a_full_dump() {
    let w = Window::all().with_clocks("5..20").unwrap();
    let text = vcd(&w);
    let (names, rows) = csv(&w);
    assert_eq!(rows.len(), 15);
    let body = &text[text.find("$enddefinitions $end\n").unwrap()..];
    let mut lines = body.lines().skip(1);
    assert_eq!(lines.next(), Some("#500"));
    assert_eq!(lines.next(), Some("$dumpvars"));
    let dump: Vec<&str> = lines.by_ref().take_while(|l| *l != "$end").collect();
    assert_eq!(dump.len(), names.len() + 1, "every signal and clk");
    assert_eq!(dump[0], "1!");
    assert_eq!(lines.next(), Some("#550"));
    assert_eq!(lines.next(), Some("0!"));
    assert!(text.ends_with("\n#2000\n"));

    let mut wave = wellen::simple::read_from_reader(Cursor::new(text.as_bytes().to_vec())).unwrap();
    assert_eq!(wave.time_table()[0], 500);
    let refs: Vec<_> = wave
        .hierarchy()
        .iter_vars()
        .map(|v| v.signal_ref())
        .collect();
    assert_eq!(refs.len(), names.len() + 1);
    wave.load_signals(&refs);
    for r in refs {
        assert_eq!(wave.get_signal(r).unwrap().get_first_time_idx(), Some(0));
    }
    check_against_csv(&text, &names, &rows);
}

#[test]
fn filtered_vcd_holds_only_the_selected_signals() {
    let w = Window::all().with_signals(["out", "bus.data"]);
    let text = vcd(&w);
    let (names, rows) = csv(&w);
    assert_eq!(names[0], "bus.data");
    assert!(!text.contains("$scope module array"));
    assert_eq!(text.matches("$var ").count(), names.len() + 1);
    check_against_csv(&text, &names, &rows);
}

#[test]
fn empty_window_still_makes_a_valid_dump() {
    let w = Window::all().with_clocks("100000..").unwrap();
    let text = vcd(&w);
    assert!(text.contains("$enddefinitions $end\n#10000000\n"), "{text}");
    wellen::simple::read_from_reader(Cursor::new(text.into_bytes())).unwrap();
}
