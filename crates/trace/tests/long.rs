//! Long traces: many batches, formatted partly on the sinks' worker thread. The text must be
//! what a plain clock-by-clock formatting gives, in order, whatever thread formatted it.

mod common;

use common::Failing;
use shadelsi_hw::{Probe, Signal};
use shadelsi_spec::mask;
use shadelsi_trace::{signed_value, vcd_id, CsvSink, JsonlSink, Sink, VcdSink, Window};
use std::io::{self, Write};
use std::sync::{Arc, Mutex};

const CLOCKS: u64 = 60_000;
const PERIOD_NS: u32 = 100;

fn signals() -> Vec<Signal> {
    let s = |name: &str, width: u32, signed: bool| Signal {
        name: name.to_string(),
        width,
        signed,
    };
    vec![
        s("a.flag", 1, false),
        s("a.small", 3, false),
        s("a.byte", 8, false),
        s("b.s17", 17, true),
        s("b.word", 32, false),
        s("b.acc", 40, true),
        s("c.u64", 64, false),
        s("c.i64", 64, true),
        s("c.rare", 12, false),
    ]
}

/// A deterministic run: clocks (mostly rising by one, with some repeated and some going back,
/// which VCD drops) and raw snapshots (with bits above each signal's width set at times).
fn run() -> Vec<(u64, Vec<u64>)> {
    let sigs = signals();
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    let mut vals = vec![0u64; sigs.len()];
    let mut clock = 0u64;
    let mut out = Vec::new();
    for i in 0..CLOCKS {
        for (k, v) in vals.iter_mut().enumerate() {
            let r = next();
            // Signal k changes with probability about 1 / (k + 1) (the last one rarely).
            let odds = if k + 1 == sigs.len() {
                500
            } else {
                k as u64 + 1
            };
            if r % odds == 0 {
                let w = sigs[k].width;
                *v = match r % 5 {
                    0 => 0,
                    1 => mask(w),
                    2 => r >> 7,
                    _ => (r >> 11) & mask(w),
                };
            }
        }
        out.push((clock, vals.clone()));
        clock = match i % 9_973 {
            100 => clock,
            200 => clock.saturating_sub(3),
            _ => clock + 1,
        };
    }
    out
}

fn csv_plain(run: &[(u64, Vec<u64>)], sel: &[usize]) -> String {
    let sigs = signals();
    let mut t = String::from("clock");
    for &i in sel {
        t.push(',');
        t.push_str(&sigs[i].name);
    }
    t.push('\n');
    for (c, vals) in run {
        t.push_str(&c.to_string());
        for &i in sel {
            t.push(',');
            t.push_str(&signed_value(vals[i], sigs[i].width, sigs[i].signed).to_string());
        }
        t.push('\n');
    }
    t
}

fn jsonl_plain(run: &[(u64, Vec<u64>)], sel: &[usize]) -> String {
    let sigs = signals();
    let mut t = String::new();
    for (c, vals) in run {
        t.push_str(&format!("{{\"clock\":{c}"));
        for &i in sel {
            let v = signed_value(vals[i], sigs[i].width, sigs[i].signed);
            t.push_str(&format!(
                ",{}:{v}",
                serde_json::to_string(&sigs[i].name).unwrap()
            ));
        }
        t.push_str("}\n");
    }
    t
}

/// The dump of `run` over the signals `sel`: `header` (the text before the first clock), then
/// the clocks, changes only after the first, then the end of the last clock.
fn vcd_plain(header: &str, run: &[(u64, Vec<u64>)], sel: &[usize], start: u64) -> String {
    vcd_plain_at(header, run, sel, start, 100)
}

/// [`vcd_plain`] for a clock of `tpc` ticks.
fn vcd_plain_at(
    header: &str,
    run: &[(u64, Vec<u64>)],
    sel: &[usize],
    start: u64,
    tpc: u64,
) -> String {
    let sigs = signals();
    let mut t = header.to_string();
    let mut prev: Option<&Vec<u64>> = None;
    let mut last: Option<u64> = None;
    for (c, vals) in run {
        if last.is_some_and(|l| *c <= l) {
            continue;
        }
        t.push_str(&format!("#{}\n", c * tpc));
        if prev.is_none() {
            t.push_str("$dumpvars\n");
        }
        t.push_str("1!\n");
        for (k, &i) in sel.iter().enumerate() {
            if prev.is_some_and(|p| p[i] == vals[i]) {
                continue;
            }
            let w = sigs[i].width;
            let id = vcd_id(k + 1);
            if w == 1 {
                t.push_str(&format!("{}{id}\n", vals[i] & 1));
            } else {
                t.push_str(&format!("b{:b} {id}\n", vals[i] & mask(w)));
            }
        }
        if prev.is_none() {
            t.push_str("$end\n");
        }
        t.push_str(&format!("#{}\n0!\n", c * tpc + tpc / 2));
        prev = Some(vals);
        last = Some(*c);
    }
    let end = last.map_or(start, |l| l + 1);
    t.push_str(&format!("#{}\n", end * tpc));
    t
}

/// The header a VCD sink writes: its whole text for no clock, but the final timestamp.
fn vcd_header(window: &Window) -> String {
    vcd_header_at(window, PERIOD_NS)
}

/// [`vcd_header`] for a clock of `period_ns`.
fn vcd_header_at(window: &Window, period_ns: u32) -> String {
    let sink = VcdSink::new(Vec::new(), &signals(), window, period_ns)
        .unwrap()
        .with_date("D");
    let text = String::from_utf8(sink.finish().unwrap()).unwrap();
    let cut = text.trim_end().rfind('\n').unwrap() + 1;
    text[..cut].to_string()
}

/// Hand every clock to `sink`, as the model does (the sink keeps those of its window).
fn feed(sink: &mut impl Probe, run: &[(u64, Vec<u64>)]) {
    for (c, vals) in run {
        sink.clock(*c, vals);
    }
}

/// A window, the signals it keeps, and which clocks it keeps.
type Case = (Window, Vec<usize>, Box<dyn Fn(u64) -> bool>);

fn windows() -> Vec<Case> {
    vec![
        (
            Window::all(),
            (0..signals().len()).collect(),
            Box::new(|_| true),
        ),
        (
            Window::all()
                .with_clocks("1000..45000")
                .unwrap()
                .with_signals(["c", "a.flag", "b.acc"]),
            vec![0, 5, 6, 7, 8],
            Box::new(|c| (1000..45000).contains(&c)),
        ),
    ]
}

#[test]
fn long_csv_and_jsonl_are_the_plain_text() {
    let run = run();
    for (window, sel, inside) in windows() {
        let kept: Vec<_> = run.iter().filter(|(c, _)| inside(*c)).cloned().collect();
        let mut sink = CsvSink::new(Vec::new(), &signals(), &window).unwrap();
        feed(&mut sink, &run);
        let text = String::from_utf8(sink.finish().unwrap()).unwrap();
        assert!(text == csv_plain(&kept, &sel), "CSV differs for {window:?}");
        let mut sink = JsonlSink::new(Vec::new(), &signals(), &window).unwrap();
        feed(&mut sink, &run);
        let text = String::from_utf8(sink.finish().unwrap()).unwrap();
        assert!(
            text == jsonl_plain(&kept, &sel),
            "JSONL differs for {window:?}"
        );
    }
}

#[test]
fn long_vcd_is_the_plain_dump() {
    let run = run();
    for (window, sel, inside) in windows() {
        let kept: Vec<_> = run.iter().filter(|(c, _)| inside(*c)).cloned().collect();
        let mut sink = VcdSink::new(Vec::new(), &signals(), &window, PERIOD_NS)
            .unwrap()
            .with_date("D");
        feed(&mut sink, &run);
        let text = String::from_utf8(sink.finish().unwrap()).unwrap();
        let want = vcd_plain(&vcd_header(&window), &kept, &sel, window.clocks.start);
        assert!(text == want, "VCD differs for {window:?}");
    }
}

#[test]
fn long_write_errors_come_back_from_finish() {
    let run = run();
    let window = Window::all();
    for format in ["csv", "jsonl", "vcd"] {
        for left in [0, 5_000, 300_000] {
            let format = format.parse().unwrap();
            let mut sink =
                Sink::new(format, Failing { left }, &signals(), &window, PERIOD_NS).unwrap();
            feed(&mut sink, &run);
            let e = sink.finish().err().expect("the write error is reported");
            assert_eq!(e.to_string(), "disk full", "{format} after {left} bytes");
        }
    }
}

/// A writer whose bytes stay readable after the sink is gone.
#[derive(Clone, Default)]
struct Shared(Arc<Mutex<Vec<u8>>>);

impl Write for Shared {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.0.lock().unwrap().extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

#[test]
fn a_dropped_sink_writes_what_it_holds() {
    let run = run();
    let window = Window::all();
    let sel: Vec<usize> = (0..signals().len()).collect();
    let out = Shared::default();
    let mut sink = CsvSink::new(out.clone(), &signals(), &window).unwrap();
    feed(&mut sink, &run);
    drop(sink);
    let text = String::from_utf8(out.0.lock().unwrap().clone()).unwrap();
    assert!(
        text == csv_plain(&run, &sel),
        "the dropped sink's text differs"
    );
}

#[test]
fn long_fst_holds_every_value_across_blocks() {
    let run = run();
    for (window, sel, inside) in windows() {
        let sigs = signals();
        // Small blocks: the file has many value change blocks.
        let opts = shadelsi_trace::FstOptions {
            block_clocks: 500,
            ..Default::default()
        };
        let mut sink = shadelsi_trace::FstSink::with_options(
            io::Cursor::new(Vec::new()),
            &sigs,
            &window,
            PERIOD_NS,
            opts,
        )
        .unwrap();
        feed(&mut sink, &run);
        let bytes = sink.finish().unwrap().into_inner();
        let mut wave = wellen::simple::read_from_reader(io::Cursor::new(bytes)).unwrap();
        let h = wave.hierarchy();
        let refs: Vec<_> = sel
            .iter()
            .map(|&i| {
                let mut path: Vec<&str> = vec!["chip"];
                path.extend(sigs[i].name.split('.'));
                let leaf = path.pop().unwrap();
                h[h.lookup_var(&path, &leaf).unwrap()].signal_ref()
            })
            .collect();
        wave.load_signals(&refs);
        let times = wave.time_table().to_vec();
        let mut last: Option<u64> = None;
        let mut checked = 0;
        for (c, vals) in run.iter().filter(|(c, _)| inside(*c)) {
            if last.is_some_and(|l| *c <= l) {
                continue;
            }
            last = Some(*c);
            let idx = times.binary_search(&(c * 100)).unwrap() as u32;
            for (&i, r) in sel.iter().zip(&refs) {
                let s = wave.get_signal(*r).unwrap();
                let bits = s
                    .get_value_at(&s.get_offset(idx).unwrap(), 0)
                    .to_bit_string()
                    .unwrap();
                let got = u64::from_str_radix(&bits, 2).unwrap();
                assert_eq!(
                    got,
                    vals[i] & mask(sigs[i].width),
                    "{} at clock {c}",
                    sigs[i].name
                );
            }
            checked += 1;
        }
        assert!(checked > 40_000, "{checked}");
        assert_eq!(times.last(), Some(&((last.unwrap() + 1) * 100)));
    }
}

/// A writer that is slow (so that the worker owning it falls behind and the calling thread
/// formats batches too), keeping what it is given.
#[derive(Default)]
struct Slow(Vec<u8>);

impl Write for Slow {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        std::thread::sleep(std::time::Duration::from_millis(3));
        self.0.extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// The text of `format` for `run` through a sink whose worker owns the writer `w`.
fn on_writer_thread<W: Write + Send + 'static>(
    format: &str,
    w: W,
    window: &Window,
    run: &[(u64, Vec<u64>)],
) -> io::Result<W> {
    let mut sink = match format {
        "vcd" => Sink::Vcd(
            VcdSink::new(w, &signals(), window, PERIOD_NS)
                .unwrap()
                .with_date("D"),
        ),
        f => Sink::new(f.parse().unwrap(), w, &signals(), window, PERIOD_NS).unwrap(),
    }
    .with_writer_thread();
    feed(&mut sink, run);
    sink.finish()
}

#[test]
fn long_traces_written_on_the_worker_are_the_plain_text() {
    let run = run();
    for (window, sel, inside) in windows() {
        let kept: Vec<_> = run.iter().filter(|(c, _)| inside(*c)).cloned().collect();
        let want = [
            ("csv", csv_plain(&kept, &sel)),
            ("jsonl", jsonl_plain(&kept, &sel)),
            (
                "vcd",
                vcd_plain(&vcd_header(&window), &kept, &sel, window.clocks.start),
            ),
        ];
        for (format, want) in want {
            let fast = on_writer_thread(format, Vec::new(), &window, &run).unwrap();
            assert!(fast == want.as_bytes(), "{format} differs for {window:?}");
            // Batches formatted on both threads, written in order by the worker.
            let slow = on_writer_thread(format, Slow::default(), &window, &run).unwrap();
            assert!(
                slow.0 == want.as_bytes(),
                "{format} (slow writer) differs for {window:?}"
            );
        }
    }
}

#[test]
fn long_write_errors_on_the_worker_come_back_from_finish() {
    let run = run();
    for format in ["csv", "jsonl", "vcd"] {
        for left in [0, 5_000, 300_000] {
            let e = on_writer_thread(format, Failing { left }, &Window::all(), &run)
                .err()
                .expect("the write error is reported");
            assert_eq!(e.to_string(), "disk full", "{format} after {left} bytes");
        }
    }
}

#[test]
fn a_dropped_sink_on_the_worker_writes_what_it_holds() {
    let run = run();
    let sel: Vec<usize> = (0..signals().len()).collect();
    let out = Shared::default();
    let mut sink = CsvSink::new(out.clone(), &signals(), &Window::all())
        .unwrap()
        .with_writer_thread();
    feed(&mut sink, &run);
    drop(sink);
    let text = String::from_utf8(out.0.lock().unwrap().clone()).unwrap();
    assert!(
        text == csv_plain(&run, &sel),
        "the dropped sink's text differs"
    );
}

#[test]
fn vcd_timestamps_at_every_period_and_digit_count() {
    let run = run();
    let sel: Vec<usize> = (0..signals().len()).collect();
    let window = Window::all();
    // From clock 0, and across 10^8 and 10^9 (eight digits to nine, nine to ten); clocks of
    // 10^k ticks (100, 10, 1000, 10^7) and of others (2, 3000, 7000).
    for first in [0u64, 99_999_000, 999_999_000] {
        let run: Vec<_> = run[..3000]
            .iter()
            .enumerate()
            .map(|(k, (_, v))| (first + k as u64, v.clone()))
            .collect();
        for period in [100, 10, 1, 10_000, 2, 3, 7] {
            let tpc = shadelsi_trace::VcdTimescale::from_period_ns(period)
                .unwrap()
                .ticks_per_clock;
            let mut sink = VcdSink::new(Vec::new(), &signals(), &window, period)
                .unwrap()
                .with_date("D");
            feed(&mut sink, &run);
            let text = String::from_utf8(sink.finish().unwrap()).unwrap();
            let want = vcd_plain_at(&vcd_header_at(&window, period), &run, &sel, 0, tpc);
            assert!(text == want, "VCD differs from clock {first}, {period} ns");
        }
    }
}
