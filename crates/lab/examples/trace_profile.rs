//! A short traced run of the bench's stress stream, for a profiler (`valgrind --tool=callgrind`):
//! `trace_profile FORMAT TRIANGLES CLOCKS OUT [SIGNALS]` with FORMAT `none`, `stepped` (a probe that only reads the snapshot), `csv`, `jsonl`, `vcd` or
//! `fst` (`fst-raw`: chains not packed; `fst:N`, `fst-raw:N`: blocks of N clocks), and SIGNALS as `--signals` takes them (default: all). Instruction counts per traced clock are the run's count less a `none` run's, over the
//! clocks. The text formats' worker thread writes the file, as in the bench; with
//! `TRACE_WRITE_HERE` set in the environment the calling thread writes it.

use shadelsi_hw::{Chip, NoProbe};
use shadelsi_setup::{setup, Method, SetupOptions};
use shadelsi_trace::{Format, FstOptions, FstPack, FstSink, Sink, Window};

/// A probe that only folds the snapshot in: the cost of stepping and capturing.
struct Sum(u64);
impl shadelsi_hw::Probe for Sum {
    fn clock(&mut self, _: u64, values: &[u64]) {
        // The values folded as a tree, then into the running sum: a fold through every value in
        // turn would be a chain of 78 dependent operations a clock (22 ns at 3.5 GHz), the probe's
        // cost rather than the model's.
        self.0 = self.0.rotate_left(1) ^ values.iter().fold(0, |a, &v| a ^ v);
    }
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let (format, triangles, clocks, out) = match &a[..] {
        [_, f, t, c, o] | [_, f, t, c, o, _] => (f, t, c, o),
        _ => {
            eprintln!("usage: trace_profile none|stepped|csv|jsonl|vcd|fst TRIANGLES CLOCKS OUT [SIGNALS]");
            std::process::exit(2);
        }
    };
    let spec = shadelsi_spec::Spec::builtin();
    let scene = shadelsi_lab::bench::stress_scene(triangles.parse().expect("triangles"));
    let opts = SetupOptions {
        skip_triangles: true,
        ..Default::default()
    };
    let s = setup(&spec, &scene, Method::KaiCubic, opts).expect("setup");
    let clocks: u64 = clocks.parse().expect("clocks");
    let mut chip = Chip::new(&spec, scene.width, scene.height);
    let f = std::io::BufWriter::new(std::fs::File::create(out).expect("out"));
    let w = match a.get(5) {
        Some(names) => Window::all().with_signals(names.split(',')),
        None => Window::all(),
    };
    let t0 = std::time::Instant::now();
    let r = match format.as_str() {
        "none" => shadelsi_hw::run(&mut chip, &s.words, &mut NoProbe, Some(clocks)),
        "stepped" => {
            let mut p = Sum(0);
            let r = shadelsi_hw::run(&mut chip, &s.words, &mut p, Some(clocks));
            println!("sum {}", p.0);
            r
        }
        fst if fst.starts_with("fst") => {
            // `fst`, `fst-raw` (chains not packed), and `:CLOCKS` for the block length.
            let (pack, block) = fst.split_once(":").unwrap_or((fst, ""));
            let mut opts = FstOptions::default();
            if pack == "fst-raw" {
                opts.pack = FstPack::Raw;
            }
            if let Ok(n) = block.parse() {
                opts.block_clocks = n;
            }
            let period = chip.spec().clock.period_ns;
            let mut sink =
                FstSink::with_options(f, chip.signals(), &w, period, opts).expect("sink");
            let r = shadelsi_hw::run(&mut chip, &s.words, &mut sink, Some(clocks));
            sink.finish().expect("finish");
            r
        }
        other => {
            let fmt: Format = other.parse().expect("format");
            let sink = Sink::for_chip(fmt, f, &chip, &w).expect("sink");
            // As the bench does, unless TRACE_WRITE_HERE is set: the worker owns the writer.
            let mut sink = match std::env::var_os("TRACE_WRITE_HERE") {
                Some(_) => sink,
                None => sink.with_writer_thread(),
            };
            let r = shadelsi_hw::run(&mut chip, &s.words, &mut sink, Some(clocks));
            sink.finish().expect("finish");
            r
        }
    };
    let t = t0.elapsed().as_secs_f64();
    println!(
        "{} clocks in {t:.3} s: {:.2} M clocks/s",
        r.counters.clocks,
        r.counters.clocks as f64 / t / 1e6
    );
}
