//! The streaming trace comparator.

mod common;

use common::*;
use shadelsi_trace::{
    diff_trace_files, diff_traces, CsvSink, Format, JsonlSink, Side, TraceError, Window,
};
use std::io::Cursor;

fn csv() -> String {
    let mut sink = CsvSink::for_chip(Vec::new(), &chip(), &Window::all()).unwrap();
    run(&mut sink);
    String::from_utf8(sink.finish().unwrap()).unwrap()
}

fn jsonl() -> String {
    let mut sink = JsonlSink::for_chip(Vec::new(), &chip(), &Window::all()).unwrap();
    run(&mut sink);
    String::from_utf8(sink.finish().unwrap()).unwrap()
}

fn diff(a: &str, b: &str, f: Format) -> Result<shadelsi_trace::DiffReport, TraceError> {
    diff_traces(Cursor::new(a), Cursor::new(b), f)
}

/// Replace field `col` of the CSV row of `clock`.
fn edit_csv(text: &str, clock: u64, col: usize, value: &str) -> (String, String) {
    let mut old = String::new();
    let out: Vec<String> = text
        .lines()
        .map(|l| {
            let mut f: Vec<String> = l.split(',').map(String::from).collect();
            if f[0] == clock.to_string() {
                old = std::mem::replace(&mut f[col], value.to_string());
            }
            f.join(",")
        })
        .collect();
    (out.join("\n") + "\n", old)
}

#[test]
fn identical_traces_have_no_differences() {
    let a = csv();
    let n = a.lines().count() as u64 - 1;
    let r = diff(&a, &a, Format::Csv).unwrap();
    assert!(r.is_identical(), "{r}");
    assert_eq!(r.clocks_compared, n);
    assert_eq!(r.signals_compared, signals().len());
    assert_eq!((r.clocks_differing, r.signals_differing), (0, 0));
    assert!(r.first_divergence.is_none() && r.length_mismatch.is_none());
    assert!(r.to_string().starts_with("traces are identical"), "{r}");
    let j = jsonl();
    assert!(diff(&j, &j, Format::Jsonl).unwrap().is_identical());
}

#[test]
fn one_changed_value_is_the_first_divergence() {
    let a = csv();
    let col = 1 + signals()
        .iter()
        .position(|s| s.name == "array.d.f")
        .unwrap();
    let (b, old) = edit_csv(&a, 12, col, "-12345");
    let r = diff(&a, &b, Format::Csv).unwrap();
    assert!(!r.is_identical());
    let d = r.first_divergence.as_ref().unwrap();
    assert_eq!((d.clock, d.signal.as_str()), (12, "array.d.f"));
    assert_eq!(d.expected, Some(old.parse().unwrap()));
    assert_eq!(d.actual, Some(-12345));
    assert_eq!((d.line_a, d.line_b), (14, 14));
    assert_eq!(r.clocks_differing, 1);
    assert_eq!(r.signals_differing, 1);
    assert_eq!(r.differing_signals, ["array.d.f"]);
    assert!(r.length_mismatch.is_none());
    let text = r.to_string();
    assert!(text.contains("clock 12, signal array.d.f"), "{text}");
    assert!(text.contains("got -12345"), "{text}");
    let json = serde_json::to_value(&r).unwrap();
    assert_eq!(json["first_divergence"]["actual"], -12345);
    assert_eq!(json["signals_differing"], 1);

    // Two changes in two clocks: the earlier one is first.
    let col2 = 1 + signals().iter().position(|s| s.name == "wr.pix").unwrap();
    // A later clock of the run (the last one at most), and new values that differ from
    // whatever the model holds there.
    let later = (a.lines().count() as u64 - 2).min(30);
    assert!(later > 12, "the run is long enough");
    let old_at = |c: usize| edit_csv(&b, later, c, "0").1.parse::<i128>().unwrap();
    let (b2, _) = edit_csv(&b, later, col2, &(old_at(col2) ^ 1).to_string());
    let (b2, _) = edit_csv(&b2, later, col, &(old_at(col) + 1).to_string());
    let r = diff(&a, &b2, Format::Csv).unwrap();
    assert_eq!(r.first_divergence.unwrap().clock, 12);
    assert_eq!((r.clocks_differing, r.signals_differing), (2, 2));
}

#[test]
fn jsonl_divergence_with_keys_in_any_order() {
    let a = jsonl();
    // serde_json's map sorts the keys: the reader matches them by name.
    let b: String = a
        .lines()
        .map(|l| {
            let mut v: serde_json::Map<String, serde_json::Value> =
                serde_json::from_str(l).unwrap();
            if v["clock"] == 9 {
                v.insert("out.pix".into(), 200.into());
            }
            serde_json::to_string(&v).unwrap() + "\n"
        })
        .collect();
    let r = diff(&a, &b, Format::Jsonl).unwrap();
    let d = r.first_divergence.unwrap();
    assert_eq!(
        (d.clock, d.signal.as_str(), d.actual),
        (9, "out.pix", Some(200))
    );
    assert_eq!(r.clocks_differing, 1);
}

#[test]
fn truncated_trace_is_a_length_mismatch() {
    let a = csv();
    let n = a.lines().count() - 1;
    let b: String = a
        .lines()
        .take(1 + n - 4)
        .map(|l| format!("{l}\n"))
        .collect();
    let r = diff(&a, &b, Format::Csv).unwrap();
    assert!(!r.is_identical());
    assert_eq!(r.clocks_differing, 0);
    assert_eq!(r.clocks_compared, n as u64 - 4);
    let m = r.length_mismatch.as_ref().unwrap();
    assert_eq!(m.longer, Side::A);
    assert_eq!(m.extra_clocks, 4);
    assert_eq!(m.first_extra_clock, n as u64 - 4);
    assert!(r.to_string().contains("trace A has 4 more clocks"), "{r}");
    let r = diff(&b, &a, Format::Csv).unwrap();
    assert_eq!(r.length_mismatch.unwrap().longer, Side::B);
}

#[test]
fn header_differences() {
    let a = csv();
    // Drop the last column (wr.pass) from B.
    let b: String = a
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string() + "\n")
        .collect();
    let r = diff(&a, &b, Format::Csv).unwrap();
    assert_eq!(r.only_in_a, ["wr.pass"]);
    assert!(r.only_in_b.is_empty());
    assert_eq!(r.clocks_differing, r.clocks_compared, "differs everywhere");
    assert_eq!(r.differing_signals, ["wr.pass"]);
    let d = r.first_divergence.unwrap();
    assert_eq!((d.clock, d.signal.as_str(), d.actual), (0, "wr.pass", None));
    let r = diff(&b, &a, Format::Csv).unwrap();
    assert_eq!(r.only_in_b, ["wr.pass"]);
    assert_eq!(r.first_divergence.unwrap().expected, None);
}

#[test]
fn garbage_is_a_parse_error() {
    let cases: &[(&str, Format, &str)] = &[
        (
            "clock,a\n0,1\n1,xyz\n",
            Format::Csv,
            "trace B: line 3:3: field `a`: expected an integer, got `xyz`",
        ),
        (
            "clock,a\n0,1,2\n",
            Format::Csv,
            "trace B: line 2: expected 2 fields",
        ),
        (
            "time,a\n0,1\n",
            Format::Csv,
            "trace B: line 1:1: expected a header row starting with `clock`",
        ),
        ("", Format::Csv, "trace B: line 1: the trace is empty"),
        ("clock,a,a\n", Format::Csv, "signal `a` appears twice"),
        (
            "clock,a\n-1,1\n",
            Format::Csv,
            "field `clock`: expected a clock number",
        ),
        (
            "{\"clock\":0,\"a\":1}\n{\"clock\":1,\"a\":\n",
            Format::Jsonl,
            "trace B: line 2:",
        ),
        (
            "{\"clock\":0,\"a\":1}\n{\"clock\":1,\"a\":1.5}\n",
            Format::Jsonl,
            "field `a`: bad JSON Lines row: expected an integer, got 1.5",
        ),
        (
            "{\"clock\":0,\"a\":\"1\"}\n",
            Format::Jsonl,
            "field `a`: bad JSON Lines row: invalid type: string \"1\", expected an integer",
        ),
        (
            "{\"clock\":0,\"a\":1}\n{\"clock\":1}\n",
            Format::Jsonl,
            "line 2: field `a`: missing signal `a`",
        ),
        (
            "{\"clock\":0,\"a\":1}\n{\"clock\":1,\"a\":1,\"b\":2}\n",
            Format::Jsonl,
            "signal `b` is not in the first row",
        ),
        ("{\"a\":1}\n", Format::Jsonl, "missing field `clock`"),
        ("[1,2]\n", Format::Jsonl, "expected a JSON object"),
    ];
    let good_csv = "clock,a\n0,1\n1,1\n";
    let good_jsonl = "{\"clock\":0,\"a\":1}\n{\"clock\":1,\"a\":1}\n";
    for (text, f, want) in cases {
        let good = if *f == Format::Csv {
            good_csv
        } else {
            good_jsonl
        };
        let e = diff(good, text, *f).expect_err(text);
        assert!(matches!(e, TraceError::Parse { .. }), "{e:?}");
        let msg = e.to_string();
        assert!(msg.contains(want), "{text:?}: got `{msg}`, want `{want}`");
        let e = diff(text, good, *f).unwrap_err().to_string();
        assert!(e.contains("trace A"), "{e}");
    }
    assert!(matches!(
        diff(good_csv, good_csv, Format::Vcd),
        Err(TraceError::Unsupported { .. })
    ));
}

#[test]
fn files_name_themselves_in_errors() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.csv");
    let b = dir.path().join("b.jsonl");
    let bad = dir.path().join("bad.csv");
    std::fs::write(&a, csv()).unwrap();
    std::fs::write(&b, jsonl()).unwrap();
    std::fs::write(&bad, "clock,x\n0,1\n1,one\n").unwrap();
    // A CSV and a JSON Lines trace of the same run are the same trace.
    let r = diff_trace_files(&a, &b).unwrap();
    assert!(r.is_identical(), "{r}");
    let e = diff_trace_files(&a, &bad).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!("{}:3:3: field `x`", bad.display())),
        "{e}"
    );
    let e = diff_trace_files(&bad, &a).unwrap_err().to_string();
    assert!(e.starts_with(&bad.display().to_string()), "{e}");
    let missing = dir.path().join("missing.csv");
    let e = diff_trace_files(&missing, &a).unwrap_err().to_string();
    assert!(e.starts_with(&missing.display().to_string()), "{e}");
    let v = dir.path().join("t.vcd");
    std::fs::write(&v, "").unwrap();
    let e = diff_trace_files(&a, &v).unwrap_err().to_string();
    assert!(
        e.contains("t.vcd") && e.contains("cannot compare VCD"),
        "{e}"
    );
    let e = diff_trace_files(&a, dir.path().join("t.txt"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("t.txt"), "{e}");
}
