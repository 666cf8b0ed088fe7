//! CSV and JSON Lines sinks: values, windows, signal filters, errors.

mod common;

use common::*;
use shadelsi_trace::{signed_value, CsvSink, Format, JsonlSink, Sink, TraceError, Window};
use std::path::Path;

fn csv(window: &Window) -> String {
    let mut sink = CsvSink::for_chip(Vec::new(), &chip(), window).unwrap();
    run(&mut sink);
    String::from_utf8(sink.finish().unwrap()).unwrap()
}

fn jsonl(window: &Window) -> String {
    let mut sink = JsonlSink::for_chip(Vec::new(), &chip(), window).unwrap();
    run(&mut sink);
    String::from_utf8(sink.finish().unwrap()).unwrap()
}

#[test]
fn csv_holds_the_register_values() {
    let rec = record();
    let sigs = signals();
    let (names, rows) = parse_csv(&csv(&Window::all()));
    assert_eq!(
        names,
        sigs.iter().map(|s| s.name.clone()).collect::<Vec<_>>()
    );
    assert_eq!(rows.len(), rec.rows.len());
    for ((c, vals), (rc, raw)) in rows.iter().zip(&rec.rows) {
        assert_eq!(c, rc);
        for ((v, r), s) in vals.iter().zip(raw).zip(&sigs) {
            assert_eq!(*v, signed_value(*r, s.width, s.signed), "{} at {c}", s.name);
        }
    }
    // The run exercises negative values of a signed register and written pixels.
    let d1 = names.iter().position(|n| n == "array.d.d1").unwrap();
    assert!(rows.iter().any(|(_, v)| v[d1] < 0));
    let wr = names.iter().position(|n| n == "wr.valid").unwrap();
    assert_eq!(rows.iter().filter(|(_, v)| v[wr] == 1).count(), 11);
}

#[test]
fn csv_and_jsonl_agree() {
    let (names, rows) = parse_csv(&csv(&Window::all()));
    let text = jsonl(&Window::all());
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), rows.len());
    for (line, (c, vals)) in lines.iter().zip(&rows) {
        assert!(
            line.starts_with(&format!("{{\"clock\":{c},\"bus.valid\":")),
            "{line}"
        );
        let obj: serde_json::Map<String, serde_json::Value> = serde_json::from_str(line).unwrap();
        assert_eq!(obj.len(), names.len() + 1);
        assert_eq!(obj["clock"].as_u64(), Some(*c));
        for (n, v) in names.iter().zip(vals) {
            let j = &obj[n];
            let got = j
                .as_i64()
                .map(i128::from)
                .or(j.as_u64().map(i128::from))
                .unwrap();
            assert_eq!(got, *v, "{n} at clock {c}");
        }
    }
}

#[test]
fn window_and_signal_filter() {
    let rec = record();
    let sigs = signals();
    let w = Window::all()
        .with_clocks("5..20")
        .unwrap()
        .with_signals(["array.d", "bus.valid"]);
    let (names, rows) = parse_csv(&csv(&w));
    // Chip order, scope `array.d` expanded.
    assert_eq!(
        names,
        [
            "bus.valid",
            "array.d.f",
            "array.d.d1",
            "array.d.d2",
            "array.d.d3"
        ]
    );
    assert_eq!(
        rows.iter().map(|r| r.0).collect::<Vec<_>>(),
        (5..20).collect::<Vec<u64>>()
    );
    for (c, vals) in &rows {
        let raw = &rec.rows[*c as usize].1;
        for (n, v) in names.iter().zip(vals) {
            let i = sigs.iter().position(|s| &s.name == n).unwrap();
            assert_eq!(*v, signed_value(raw[i], sigs[i].width, sigs[i].signed));
        }
    }
    let text = jsonl(&w);
    assert_eq!(text.lines().count(), 15);
    assert!(text.starts_with("{\"clock\":5,\"bus.valid\":"), "{text}");

    // An open window from a clock inside the run (the run is longer than the 5..20 window).
    let from = rec.rows.len() - 5;
    assert!(from > 20, "{} clocks", rec.rows.len());
    let open = jsonl(&Window::all().with_clocks(&format!("{from}..")).unwrap());
    assert!(open.starts_with(&format!("{{\"clock\":{from},")), "{open}");
    assert_eq!(open.lines().count(), 5);
    let head = csv(&Window::all().with_clocks("..3").unwrap());
    assert_eq!(head.lines().count(), 4);
}

#[test]
fn bad_windows_and_filters_error() {
    let e = Window::all().with_clocks("20..5").unwrap_err();
    assert!(matches!(e, TraceError::Window { .. }));
    assert!(e.to_string().contains("reversed"), "{e}");
    let e = Window::all().with_clocks("7..7").unwrap_err();
    assert!(e.to_string().contains("empty"), "{e}");
    let e = Window::all().with_clocks("x").unwrap_err();
    assert!(e.to_string().contains("A..B"), "{e}");

    let w = Window::all().with_signals(["bus.valid", "array.q"]);
    let e = CsvSink::for_chip(Vec::new(), &chip(), &w).err().unwrap();
    let msg = e.to_string();
    assert!(msg.contains("unknown signal `array.q`"), "{msg}");
    assert!(msg.contains("bus.valid") && msg.contains("array.d.f") && msg.contains("wr.pass"));
    // A prefix that is not a whole scope part is not a scope.
    let w = Window::all().with_signals(["arr"]);
    assert!(JsonlSink::for_chip(Vec::new(), &chip(), &w).is_err());
}

#[test]
fn write_errors_come_back_from_finish() {
    for format in [Format::Csv, Format::Jsonl, Format::Vcd] {
        let mut sink =
            Sink::for_chip(format, Failing { left: 1000 }, &chip(), &Window::all()).unwrap();
        run(&mut sink);
        let e = sink.finish().err().expect("the write error is reported");
        assert_eq!(e.to_string(), "disk full", "{format}");
    }
}

#[test]
fn formats() {
    assert_eq!(
        Format::from_path(Path::new("a/t.csv")).unwrap(),
        Format::Csv
    );
    assert_eq!(
        Format::from_path(Path::new("t.JSONL")).unwrap(),
        Format::Jsonl
    );
    assert_eq!(
        Format::from_path(Path::new("t.ndjson")).unwrap(),
        Format::Jsonl
    );
    assert_eq!(Format::from_path(Path::new("t.vcd")).unwrap(), Format::Vcd);
    let e = Format::from_path(Path::new("t.txt"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("t.txt") && e.contains(".vcd"), "{e}");
    assert!(Format::from_path(Path::new("trace")).is_err());
    assert_eq!("csv".parse::<Format>().unwrap(), Format::Csv);
    assert_eq!("JSONL".parse::<Format>().unwrap(), Format::Jsonl);
    assert_eq!("vcd".parse::<Format>().unwrap(), Format::Vcd);
    assert!("png"
        .parse::<Format>()
        .unwrap_err()
        .to_string()
        .contains("`png`"));
}
