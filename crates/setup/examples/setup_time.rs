//! Times `setup` on the stress mesh (100,000 triangles at 1920x1080, kai-cubic), as
//! `shadelsi bench` does, without the model runs: `--runs N` (default 5), prints each run and
//! the median wall time, and the median CPU time of all threads (Linux `/proc/self/stat`, in
//! clock ticks), which a loaded machine disturbs less.

use shadelsi_setup::{setup, Method, SetupOptions};
use shadelsi_spec::Spec;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let runs = args
        .iter()
        .position(|a| a == "--runs")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(5usize);
    let method = args
        .iter()
        .position(|a| a == "--method")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| Method::parse(v))
        .unwrap_or(Method::KaiCubic);
    let spec = Spec::builtin();
    let stress = shadelsi_scene::stress_scene(100_000, 1920, 1080);
    let opts = SetupOptions {
        skip_triangles: true,
        ..Default::default()
    };
    let mut t = Vec::new();
    let mut cpu = Vec::new();
    for _ in 0..runs {
        let c0 = cpu_seconds();
        let t0 = Instant::now();
        let s = setup(&spec, &stress, method, opts).expect("setup");
        let dt = t0.elapsed().as_secs_f64();
        std::hint::black_box(&s);
        drop(s);
        t.push(dt);
        cpu.push(cpu_seconds() - c0);
    }
    cpu.sort_by(|a, b| a.total_cmp(b));
    let mut sorted = t.clone();
    sorted.sort_by(|a, b| a.total_cmp(b));
    let med = sorted[sorted.len() / 2];
    let runs_txt: Vec<String> = t.iter().map(|v| format!("{v:.3}")).collect();
    println!(
        "{method} setup s: [{}] median {med:.3}, cpu median {:.2}",
        runs_txt.join(", "),
        cpu[cpu.len() / 2]
    );
}

/// User + system time of the process so far (0 where /proc is missing).
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the command name (which ends with ')'): utime and stime are the 12th and
    // 13th of them, in clock ticks (100 per second on Linux).
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}
