//! `shadelsi trace`, `shadelsi vcd` and `shadelsi diff-trace`, run as a user runs them: the
//! binary on the built-in "triangle" scene, its files, its output and its exit codes.

use shadelsi_hw::{Chip, Signal};
use shadelsi_spec::{mask, Spec};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SCENE: [&str; 4] = ["--scene", "triangle", "--method", "kai-cubic"];

fn shadelsi(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shadelsi"))
        .args(args)
        .current_dir(dir)
        .env("SOURCE_DATE_EPOCH", "946684800")
        .output()
        .expect("the shadelsi binary runs")
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\n--- stdout\n{}--- stderr\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Run and expect exit status `code`.
#[track_caller]
fn expect(dir: &Path, args: &[&str], code: i32) -> Output {
    let o = shadelsi(dir, args);
    assert_eq!(
        o.status.code(),
        Some(code),
        "shadelsi {args:?}\n{}",
        text(&o)
    );
    o
}

/// `shadelsi <cmd> --scene triangle --method kai-cubic --out <out> <extra...>`, expecting success.
fn trace(dir: &Path, cmd: &str, out: &str, extra: &[&str]) -> PathBuf {
    let mut args = vec![cmd];
    args.extend(SCENE);
    args.extend(["--out", out]);
    args.extend(extra);
    let o = expect(dir, &args, 0);
    let s = stdout(&o);
    assert!(s.contains("traced ") && s.contains(out), "{}", text(&o));
    assert_eq!(s.lines().count(), 1, "a one-line summary\n{}", text(&o));
    dir.join(out)
}

fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary directory")
}

/// The names in a directory, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn signals() -> Vec<Signal> {
    // The triangle scene's frame; the signal list depends on the spec only.
    Chip::new(&Spec::builtin(), 64, 48).signals().to_vec()
}

/// A CSV trace: header names (without `clock`) and rows of (clock, values).
fn parse_csv(path: &Path) -> (Vec<String>, Vec<(u64, Vec<i128>)>) {
    let t = std::fs::read_to_string(path).unwrap();
    let mut lines = t.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    assert_eq!(header[0], "clock");
    let rows = lines
        .map(|l| {
            let mut f = l.split(',');
            let c = f.next().unwrap().parse().unwrap();
            (c, f.map(|v| v.parse().unwrap()).collect())
        })
        .collect();
    (header[1..].to_vec(), rows)
}

#[test]
fn csv_and_jsonl_traces_agree() {
    let d = tempdir();
    let csv = trace(d.path(), "trace", "t.csv", &[]);
    let jsonl = trace(d.path(), "trace", "t.jsonl", &[]);
    // --format wins over the extension.
    trace(d.path(), "trace", "f.csv", &["--format", "jsonl"]);
    let first = std::fs::read_to_string(&jsonl).unwrap();
    assert!(
        first.starts_with("{\"clock\":0,\"bus.valid\":"),
        "{}",
        &first[..80]
    );
    assert_eq!(
        first,
        std::fs::read_to_string(d.path().join("f.csv")).unwrap()
    );

    let (names, rows) = parse_csv(&csv);
    let sigs = signals();
    assert_eq!(
        names,
        sigs.iter().map(|s| s.name.clone()).collect::<Vec<_>>(),
        "every signal, named as the chip names them"
    );
    assert!(rows.len() > 1000);
    for (k, (c, _)) in rows.iter().enumerate() {
        assert_eq!(*c, k as u64, "one row per clock from 0");
    }
    assert_eq!(first.lines().count(), rows.len());

    for (a, b) in [
        ("t.csv", "t.jsonl"),
        ("t.jsonl", "t.csv"),
        ("t.csv", "t.csv"),
    ] {
        let o = expect(d.path(), &["diff-trace", a, b], 0);
        assert!(stdout(&o).contains("identical"), "{}", text(&o));
    }
    let o = expect(d.path(), &["diff-trace", "--json", "t.csv", "t.jsonl"], 0);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["clocks_compared"], rows.len() as u64);
    assert_eq!(v["clocks_differing"], 0);
    assert!(v["first_divergence"].is_null());
}

#[test]
fn a_modified_trace_differs_at_the_right_clock_and_signal() {
    let d = tempdir();
    let csv = trace(d.path(), "trace", "t.csv", &[]);
    trace(d.path(), "trace", "t.jsonl", &[]);
    let (names, rows) = parse_csv(&csv);
    // Change one value of `out.pix` at the clock of the 100th shaded pixel, and one later value.
    let col = names.iter().position(|n| n == "out.pix").unwrap();
    let valid = names.iter().position(|n| n == "out.valid").unwrap();
    let hits: Vec<usize> = (0..rows.len()).filter(|&k| rows[k].1[valid] == 1).collect();
    let (k, k2) = (hits[100], hits[200]);
    let clock = rows[k].0;
    let was = rows[k].1[col];
    let body = std::fs::read_to_string(&csv).unwrap();
    let mut lines: Vec<String> = body.lines().map(String::from).collect();
    for (row, new) in [(k, was + 1), (k2, 0)] {
        let mut f: Vec<String> = lines[row + 1].split(',').map(String::from).collect();
        f[col + 1] = new.to_string();
        lines[row + 1] = f.join(",");
    }
    std::fs::write(d.path().join("m.csv"), lines.join("\n") + "\n").unwrap();

    for a in ["t.csv", "t.jsonl"] {
        let o = expect(d.path(), &["diff-trace", a, "m.csv"], 1);
        let s = stdout(&o);
        // CSV has a header line, JSON Lines does not.
        let line_a = if a.ends_with(".csv") { k + 2 } else { k + 1 };
        let want = format!(
            "first divergence:  clock {clock}, signal out.pix: expected {was} (A, line {line_a}), got {} (B, line {})",
            was + 1,
            k + 2
        );
        assert!(
            s.contains("traces differ") && s.contains(&want),
            "{want}\n{}",
            text(&o)
        );
        assert!(s.contains("clocks differing:  2"), "{}", text(&o));
        let e = stderr(&o);
        assert!(
            e.contains(&format!("clock {clock}, signal out.pix")) && e.contains("m.csv"),
            "{}",
            text(&o)
        );
    }
    let o = expect(d.path(), &["diff-trace", "--json", "t.jsonl", "m.csv"], 1);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let fd = &v["first_divergence"];
    assert_eq!(fd["clock"], clock);
    assert_eq!(fd["signal"], "out.pix");
    assert_eq!(fd["expected"], was as i64);
    assert_eq!(fd["actual"], (was + 1) as i64);
    assert_eq!(v["differing_signals"], serde_json::json!(["out.pix"]));

    // A truncated copy: a length mismatch, still exit 1.
    std::fs::write(
        d.path().join("short.csv"),
        lines[..lines.len() - 5].join("\n") + "\n",
    )
    .unwrap();
    let o = expect(d.path(), &["diff-trace", "t.csv", "short.csv"], 1);
    assert!(
        stdout(&o).contains("trace A has 5 more clocks"),
        "{}",
        text(&o)
    );
}

#[test]
fn unreadable_traces_exit_2_naming_the_file() {
    let d = tempdir();
    trace(d.path(), "trace", "t.csv", &["--cycles", "..50"]);
    std::fs::write(d.path().join("garbage.csv"), "hello, world\n1,2\n").unwrap();
    std::fs::write(
        d.path().join("noise.jsonl"),
        [0xffu8, 0xfe, 0x00, 0x41, b'\n'],
    )
    .unwrap();
    std::fs::write(d.path().join("bad.jsonl"), "{\"clock\":0,\"x\":1}\n{nope\n").unwrap();
    std::fs::write(d.path().join("empty.csv"), "").unwrap();
    std::fs::write(d.path().join("notes.txt"), "clock\n0\n").unwrap();
    for (a, b, file) in [
        ("t.csv", "garbage.csv", "garbage.csv"),
        ("garbage.csv", "t.csv", "garbage.csv"),
        ("noise.jsonl", "t.csv", "noise.jsonl"),
        ("t.csv", "bad.jsonl", "bad.jsonl"),
        ("empty.csv", "t.csv", "empty.csv"),
        ("t.csv", "missing.csv", "missing.csv"),
        ("t.csv", "notes.txt", "notes.txt"),
    ] {
        let o = expect(d.path(), &["diff-trace", a, b], 2);
        assert!(stderr(&o).contains(file), "{a} {b}\n{}", text(&o));
        assert!(!stderr(&o).contains("panicked"), "{}", text(&o));
    }
    // VCD is not a comparable format.
    trace(d.path(), "vcd", "t.vcd", &["--cycles", "..50"]);
    let o = expect(d.path(), &["diff-trace", "t.csv", "t.vcd"], 2);
    assert!(stderr(&o).contains("t.vcd"), "{}", text(&o));
}

/// The VCD read back with wellen: every signal at every clock equals the CSV trace.
fn check_vcd_against_csv(vcd: &Path, csv: &Path) {
    let spec = Spec::builtin();
    let period = u64::from(spec.clock.period_ns);
    let sigs = signals();
    let (names, rows) = parse_csv(csv);
    assert!(!rows.is_empty());
    let mut wave = wellen::simple::read(vcd).expect("wellen reads the dump");
    let h = wave.hierarchy();
    let ts = h.timescale().expect("a timescale");
    let unit_fs: u64 = match ts.unit {
        wellen::TimescaleUnit::FemtoSeconds => 1,
        wellen::TimescaleUnit::PicoSeconds => 1_000,
        wellen::TimescaleUnit::NanoSeconds => 1_000_000,
        wellen::TimescaleUnit::MicroSeconds => 1_000_000_000,
        u => panic!("unexpected unit {u:?}"),
    } * u64::from(ts.factor);
    assert_eq!((period * 1_000_000) % unit_fs, 0);
    let tpc = period * 1_000_000 / unit_fs;
    let mut refs = Vec::new();
    for n in &names {
        let mut path: Vec<&str> = vec!["chip"];
        path.extend(n.split('.'));
        let leaf = path.pop().unwrap();
        let var = h
            .lookup_var(&path, &leaf)
            .unwrap_or_else(|| panic!("{n} is in the dump"));
        let width = sigs.iter().find(|s| &s.name == n).unwrap().width;
        assert_eq!(h[var].length(), Some(width), "{n}");
        refs.push((h[var].signal_ref(), width));
    }
    let clk = h[h.lookup_var(&["chip"], &"clk").expect("chip.clk")].signal_ref();
    let mut all: Vec<_> = refs.iter().map(|r| r.0).collect();
    all.push(clk);
    wave.load_signals(&all);
    let times = wave.time_table().to_vec();
    assert_eq!(
        times[0],
        rows[0].0 * tpc,
        "the dump starts at the first clock traced"
    );
    let value = |r, t: u64| -> u64 {
        let idx = times
            .binary_search(&t)
            .unwrap_or_else(|_| panic!("a time step at {t}")) as u32;
        let s = wave.get_signal(r).unwrap();
        let off = s.get_offset(idx).expect("a value at or before the time");
        let bits = s.get_value_at(&off, 0).to_bit_string().unwrap();
        u64::from_str_radix(&bits, 2).unwrap()
    };
    for (c, vals) in &rows {
        assert_eq!(value(clk, c * tpc), 1, "clk rises at clock {c}");
        assert_eq!(value(clk, c * tpc + tpc / 2), 0, "clk falls in clock {c}");
        for ((n, v), (r, width)) in names.iter().zip(vals).zip(&refs) {
            assert_eq!(
                value(*r, c * tpc),
                (*v as u64) & mask(*width),
                "{n} at clock {c}"
            );
        }
    }
    let last = rows.last().unwrap().0;
    assert_eq!(
        *times.last().unwrap(),
        (last + 1) * tpc,
        "ends at the end of the last clock"
    );
}

#[test]
fn vcd_matches_the_csv_trace_at_every_clock() {
    let d = tempdir();
    let csv = trace(d.path(), "trace", "t.csv", &[]);
    let vcd = trace(d.path(), "vcd", "t.vcd", &[]);
    check_vcd_against_csv(&vcd, &csv);
    // With a signal filter: the same signals in both, in chip order.
    let csv = trace(d.path(), "trace", "f.csv", &["--signals", "out,bus.data"]);
    let vcd = trace(d.path(), "vcd", "f.vcd", &["--signals", "out,bus.data"]);
    let (names, _) = parse_csv(&csv);
    assert_eq!(
        names,
        [
            "bus.data",
            "out.valid",
            "out.x",
            "out.y",
            "out.idx",
            "out.spec",
            "out.pix"
        ]
    );
    let t = std::fs::read_to_string(&vcd).unwrap();
    assert_eq!(
        t.matches("$var ").count(),
        names.len() + 1,
        "the signals and clk"
    );
    check_vcd_against_csv(&vcd, &csv);
}

#[test]
fn fst_matches_the_csv_trace_at_every_clock() {
    let d = tempdir();
    let csv = trace(d.path(), "trace", "t.csv", &[]);
    // The format from the extension, and named.
    let fst = trace(d.path(), "vcd", "t.fst", &[]);
    assert!(stdout(&shadelsi(
        d.path(),
        &[
            "vcd",
            "--scene",
            "triangle",
            "--method",
            "kai-cubic",
            "--format",
            "fst",
            "--out",
            "n.wave"
        ]
    ))
    .contains("(FST, "));
    assert_eq!(std::fs::read(&fst).unwrap()[0], 0, "an FST header block");
    check_vcd_against_csv(&fst, &csv);
    let csv = trace(d.path(), "trace", "f.csv", &["--signals", "span,wr.pix"]);
    let fst = trace(d.path(), "vcd", "f.fst", &["--signals", "span,wr.pix"]);
    check_vcd_against_csv(&fst, &csv);
    let vcd = trace(d.path(), "vcd", "t.vcd", &[]);
    let (v, f) = (
        std::fs::metadata(vcd).unwrap().len(),
        std::fs::metadata(d.path().join("t.fst")).unwrap().len(),
    );
    assert!(
        f * 3 < v,
        "FST ({f} bytes) is much smaller than VCD ({v} bytes)"
    );
}

#[test]
fn a_windowed_vcd_starts_with_a_full_dumpvars() {
    let d = tempdir();
    let vcd = trace(d.path(), "vcd", "w.vcd", &["--cycles", "100..200"]);
    let csv = trace(d.path(), "trace", "w.csv", &["--cycles", "100..200"]);
    let (names, rows) = parse_csv(&csv);
    assert_eq!(rows.len(), 100);
    assert_eq!((rows[0].0, rows[99].0), (100, 199));
    let tpc = u64::from(Spec::builtin().clock.period_ns); // 1 ns ticks for the built-in clock
    let t = std::fs::read_to_string(&vcd).unwrap();
    assert!(
        t.contains("$timescale 1 ns $end"),
        "built-in clock period in whole ns"
    );
    let body = &t[t.find("$enddefinitions $end\n").unwrap()..];
    let mut lines = body.lines().skip(1);
    assert_eq!(lines.next(), Some(format!("#{}", 100 * tpc).as_str()));
    assert_eq!(lines.next(), Some("$dumpvars"));
    let dump: Vec<&str> = lines.by_ref().take_while(|l| *l != "$end").collect();
    assert_eq!(dump.len(), names.len() + 1, "every signal and clk");
    assert_eq!(dump[0], "1!");
    // Every identifier of the definitions appears once in the dump.
    let ids: Vec<&str> = t
        .lines()
        .filter(|l| l.trim_start().starts_with("$var "))
        .map(|l| l.split_whitespace().nth(3).unwrap())
        .collect();
    for id in &ids {
        let n = dump
            .iter()
            .filter(|v| v.strip_prefix(['0', '1']).or_else(|| v.split(' ').nth(1)) == Some(id))
            .count();
        assert_eq!(n, 1, "{id} in $dumpvars");
    }
    let mut wave = wellen::simple::read(&vcd).unwrap();
    assert_eq!(wave.time_table()[0], 100 * tpc);
    let refs: Vec<_> = wave
        .hierarchy()
        .iter_vars()
        .map(|v| v.signal_ref())
        .collect();
    wave.load_signals(&refs);
    for r in refs {
        assert_eq!(wave.get_signal(r).unwrap().get_first_time_idx(), Some(0));
    }
    check_vcd_against_csv(&vcd, &csv);
}

#[test]
fn the_vcd_has_the_structure_gtkwave_needs() {
    let d = tempdir();
    let vcd = trace(d.path(), "vcd", "g.vcd", &[]);
    let t = std::fs::read_to_string(&vcd).unwrap();
    assert!(t.ends_with('\n'), "a final newline");
    assert!(
        t.starts_with("$date\n  2000-01-01 00:00:00 UTC\n$end\n"),
        "SOURCE_DATE_EPOCH"
    );
    assert!(t.contains("\n$version\n  shadelsi "));
    let spec = Spec::builtin();
    let ts = shadelsi_trace::VcdTimescale::from_period_ns(spec.clock.period_ns).unwrap();
    assert!(
        t.contains(&format!("\n$timescale {ts} $end\n")),
        "timescale from the spec clock"
    );
    assert_eq!(t.matches("$enddefinitions $end").count(), 1);
    let (defs, body) = t.split_at(t.find("$enddefinitions $end").unwrap());
    // Scopes: `chip` at the top, balanced, one module per dotted prefix.
    let mut depth = 0i32;
    let mut path: Vec<String> = Vec::new();
    let mut vars: HashMap<String, (u32, String)> = HashMap::new();
    for l in defs.lines().map(str::trim).filter(|l| l.starts_with('$')) {
        let w: Vec<&str> = l.split_whitespace().collect();
        match w[0] {
            "$scope" => {
                assert_eq!((w[1], w.last().copied()), ("module", Some("$end")), "{l}");
                if depth == 0 {
                    assert_eq!(w[2], "chip");
                }
                depth += 1;
                path.push(w[2].to_string());
            }
            "$upscope" => {
                depth -= 1;
                assert!(depth >= 0, "balanced scopes");
                path.pop();
            }
            "$var" => {
                assert_eq!(w.len(), 6, "$var wire <width> <id> <name> $end: {l}");
                assert_eq!((w[1], w[5]), ("wire", "$end"), "{l}");
                let name = path[1..]
                    .iter()
                    .map(String::as_str)
                    .chain([w[4]])
                    .collect::<Vec<_>>()
                    .join(".");
                let prev = vars.insert(name.clone(), (w[2].parse().unwrap(), w[3].to_string()));
                assert!(prev.is_none(), "{name} declared once");
                assert!(w[3].bytes().all(|b| (33..=126).contains(&b)), "{l}");
            }
            "$date" | "$end" | "$version" | "$timescale" => {}
            other => panic!("unexpected {other} in the definitions"),
        }
    }
    assert_eq!(depth, 0, "balanced scopes");
    // Every signal of the chip with its spec width, and clk.
    assert_eq!(vars.remove("clk").map(|v| v.0), Some(1));
    let sigs = signals();
    assert_eq!(vars.len(), sigs.len());
    for s in &sigs {
        assert_eq!(vars[&s.name].0, s.width, "{}", s.name);
    }
    let dz = spec.depth.fixed();
    for (name, width) in [
        ("bus.data", spec.bus.width),
        ("array.d.f", spec.channels.d.width),
        ("array.s.d3", spec.channels.s.width),
        ("span.z", dz.width),
        ("span.count", spec.frame.count_bits),
        ("out.x", spec.frame.coord_bits),
        ("out.pix", spec.output.pixel_bits),
        ("wr.z", spec.depth.zbuf_bits),
        ("wr.pass", 1),
    ] {
        assert_eq!(vars[name].0, width, "{name} has the spec's width");
    }
    // The value changes: increasing timestamps, values of the declared widths.
    let widths: HashMap<&str, u32> = vars
        .values()
        .map(|(w, id)| (id.as_str(), *w))
        .chain([("!", 1)])
        .collect();
    let mut last: Option<u64> = None;
    for l in body.lines().skip(1) {
        if let Some(ts) = l.strip_prefix('#') {
            let ts: u64 = ts.parse().unwrap();
            if let Some(p) = last {
                assert!(ts > p, "time goes forward: #{ts} after #{p}");
            }
            last = Some(ts);
        } else if let Some(v) = l.strip_prefix('b') {
            let (bits, id) = v.split_once(' ').expect("b<bits> <id>");
            assert!(bits.bytes().all(|b| b == b'0' || b == b'1'), "{l}");
            assert!(bits.len() as u32 <= widths[id], "{l}");
        } else if l == "$dumpvars" || l == "$end" {
        } else {
            let (v, id) = l.split_at(1);
            assert!(v == "0" || v == "1", "{l}");
            assert_eq!(widths[id], 1, "{l}");
        }
    }
}

/// Each bad input is exit 2 with a clear message, no panic and nothing left in the directory.
#[test]
fn bad_input_exits_2_and_leaves_no_file() {
    let d = tempdir();
    let dir = d.path();
    std::fs::write(dir.join("keep.txt"), "x").unwrap();
    let cases: Vec<(&str, Vec<&str>, &str)> = vec![
        (
            "trace",
            vec!["--cycles", "200..100", "--out", "x.csv"],
            "reversed",
        ),
        (
            "trace",
            vec!["--cycles", "100..100", "--out", "x.csv"],
            "empty",
        ),
        (
            "trace",
            vec!["--cycles", "ten..20", "--out", "x.csv"],
            "--cycles",
        ),
        (
            "vcd",
            vec!["--cycles", "200..100", "--out", "x.vcd"],
            "reversed",
        ),
        ("vcd", vec!["--cycles", "7..7", "--out", "x.vcd"], "empty"),
        (
            "trace",
            vec!["--signals", "bus,nosuch", "--out", "x.csv"],
            "unknown signal `nosuch`",
        ),
        (
            "vcd",
            vec!["--signals", "array.q", "--out", "x.vcd"],
            "unknown signal `array.q`",
        ),
        (
            "trace",
            vec!["--out", "/nonexistent/dir/x.csv"],
            "/nonexistent/dir/x.csv",
        ),
        (
            "vcd",
            vec!["--out", "/nonexistent/dir/x.vcd"],
            "/nonexistent/dir/x.vcd",
        ),
        ("trace", vec!["--out", "x.txt"], "extension"),
        ("trace", vec!["--out", "x.vcd"], "shadelsi vcd"),
        ("trace", vec!["--out", "x.fst"], "VCD or FST waveform"),
        ("trace", vec!["--format", "xml", "--out", "x.csv"], "`xml`"),
        // Found only once the run is over: the temporary file must go.
        (
            "trace",
            vec!["--cycles", "1000000..", "--out", "x.csv"],
            "before the window starts",
        ),
        (
            "vcd",
            vec!["--cycles", "1000000..", "--out", "x.vcd"],
            "before the window starts",
        ),
        (
            "trace",
            vec!["--cycles", "500..", "--max-clocks", "400", "--out", "x.csv"],
            "--max-clocks",
        ),
        (
            "vcd",
            vec!["--cycles", "1000000..", "--out", "x.fst", "--gtkw"],
            "before the window starts",
        ),
        ("vcd", vec!["--format", "lxt", "--out", "x.fst"], "`lxt`"),
        (
            "vcd",
            vec!["--out", "/nonexistent/dir/x.fst"],
            "/nonexistent/dir/x.fst",
        ),
    ];
    for (cmd, extra, msg) in cases {
        let mut args = vec![cmd];
        args.extend(SCENE);
        args.extend(extra);
        let o = expect(dir, &args, 2);
        let e = stderr(&o);
        assert!(
            e.contains(msg),
            "shadelsi {args:?}: want `{msg}`\n{}",
            text(&o)
        );
        assert!(!e.contains("panicked"), "{}", text(&o));
        assert_eq!(listing(dir), ["keep.txt"], "shadelsi {args:?} left a file");
    }
    // The unknown-signal message lists the valid ones.
    let mut args = vec!["trace"];
    args.extend(SCENE);
    args.extend(["--signals", "nosuch", "--out", "x.csv"]);
    let e = stderr(&expect(dir, &args, 2));
    for s in signals() {
        assert!(e.contains(&s.name), "{} listed\n{e}", s.name);
    }
    // An output path that is a directory.
    std::fs::create_dir(dir.join("d.vcd")).unwrap();
    let o = expect(dir, &["vcd", "--scene", "triangle", "--out", "d.vcd"], 2);
    assert!(stderr(&o).contains("d.vcd: is a directory"), "{}", text(&o));
    assert_eq!(listing(dir), ["d.vcd", "keep.txt"]);
    assert_eq!(listing(&dir.join("d.vcd")), Vec::<String>::new());
    std::fs::remove_dir(dir.join("d.vcd")).unwrap();
    // Unknown scene and method.
    for (cmd, out) in [("trace", "x.csv"), ("vcd", "x.vcd")] {
        let o = expect(dir, &[cmd, "--scene", "nosuch", "--out", out], 2);
        assert!(
            stderr(&o).contains("nosuch") && stderr(&o).contains("triangle"),
            "{}",
            text(&o)
        );
        let o = expect(
            dir,
            &[
                cmd, "--scene", "triangle", "--method", "phong9", "--out", out,
            ],
            2,
        );
        assert!(
            stderr(&o).contains("phong9") && stderr(&o).contains("kai-cubic"),
            "{}",
            text(&o)
        );
        assert_eq!(listing(dir), ["keep.txt"]);
    }
}

#[test]
fn a_window_holds_the_same_values_as_the_whole_trace() {
    // The clocks before a window run on the untraced fast path: the window's rows must be
    // those of the whole run, every signal (the first span's clocks, and in the middle of one).
    let d = tempdir();
    let (names, full) = parse_csv(&trace(d.path(), "trace", "full.csv", &[]));
    for (a, b) in [(2065u64, 2100u64), (2077, 2078), (3001, 3500)] {
        let w = format!("{a}..{b}");
        let (n, rows) = parse_csv(&trace(d.path(), "trace", "w.csv", &["--cycles", &w]));
        assert_eq!(n, names);
        assert_eq!(rows, full[a as usize..b as usize], "window {w}");
        let fst = trace(d.path(), "vcd", "w.fst", &["--cycles", &w]);
        assert!(std::fs::metadata(fst).unwrap().len() > 0);
    }
}

#[test]
fn windows_and_limits_bound_the_trace() {
    let d = tempdir();
    let csv = trace(d.path(), "trace", "a.csv", &["--cycles", "..300"]);
    let (_, rows) = parse_csv(&csv);
    assert_eq!(rows.len(), 300);
    let csv = trace(
        d.path(),
        "trace",
        "b.csv",
        &["--max-clocks", "250", "--cycles", "200.."],
    );
    let (_, rows) = parse_csv(&csv);
    assert_eq!((rows.len(), rows[0].0), (50, 200));
    // A window past the end of the frame holds the clocks up to the end.
    let full = parse_csv(&trace(d.path(), "trace", "full.csv", &[]))
        .1
        .len() as u64;
    let from = (full - 10).to_string();
    let spec = format!("{from}..{}", full + 1000);
    let o = trace(d.path(), "trace", "c.csv", &["--cycles", &spec]);
    let (_, rows) = parse_csv(&o);
    assert_eq!(rows.len(), 10);
    assert_eq!(rows[9].0, full - 1);
}

/// `shadelsi trace` writes the golden traces of the suite byte for byte (traces/README.md).
#[test]
fn the_cli_writes_the_golden_trace() {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../traces/triangle-gouraud.csv");
    assert!(
        golden.is_file(),
        "{} is missing: see traces/README.md to bless it",
        golden.display()
    );
    let d = tempdir();
    let o = expect(
        d.path(),
        &[
            "trace", "--scene", "triangle", "--method", "gouraud", "--out", "g.csv",
        ],
        0,
    );
    assert!(stdout(&o).contains("the whole frame"), "{}", text(&o));
    let g = golden.to_str().unwrap();
    let o = expect(d.path(), &["diff-trace", g, "g.csv"], 0);
    assert!(stdout(&o).contains("identical"), "{}", text(&o));
    assert!(
        std::fs::read(&golden).unwrap() == std::fs::read(d.path().join("g.csv")).unwrap(),
        "byte for byte"
    );
}

#[test]
fn a_format_that_contradicts_the_extension_is_refused_with_no_file() {
    let dir = tempfile::tempdir().unwrap();
    for (format, out) in [("fst", "x.vcd"), ("vcd", "x.fst")] {
        let o = Command::new(env!("CARGO_BIN_EXE_shadelsi"))
            .current_dir(dir.path())
            .args([
                "vcd", "--scene", "triangle", "--format", format, "--out", out,
            ])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains(&format!("--format {format}: --out {out}")),
            "{err}"
        );
        assert!(!dir.path().join(out).exists());
    }
}
