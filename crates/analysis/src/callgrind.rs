//! Instructions per traced clock (docs/results.md, block `trace-instructions`): valgrind's
//! callgrind over `crates/lab/examples/trace_profile.rs` on the bench's stress stream, each
//! trace of a long run less that of a short one, over the clocks between, so that the setup
//! drops out. Instruction counts repeat for the same binary and input whatever else the
//! machine does, unlike its wall-clock rates.

use std::path::Path;
use std::process::Command;

/// Triangles of the stress mesh the profile runs (bus-bound like the bench's).
pub const TRIANGLES: usize = 10_000;
/// The short and the long run's clocks.
pub const CLOCKS: [u64; 2] = [100_000, 300_000];
/// The profiled traces: `trace_profile`'s format and `--signals` (none: all).
pub const CASES: [(&str, Option<&str>); 7] = [
    ("none", None),
    ("stepped", None),
    ("csv", None),
    ("jsonl", None),
    ("vcd", None),
    ("fst", None),
    ("vcd", Some("out,wr")),
];
/// The example, relative to the repository root (`scripts/report.sh` builds it).
pub const EXAMPLE: &str = "target/release/examples/trace_profile";

/// All threads' instructions of one `trace_profile` run under callgrind.
fn instructions(
    root: &Path,
    dir: &Path,
    case: (&str, Option<&str>),
    clocks: u64,
) -> Result<u64, String> {
    let exe = root.join(EXAMPLE);
    if !exe.is_file() {
        return Err(format!(
            "{} is missing: build it with `cargo build --release -p shadelsi-lab --example trace_profile`",
            exe.display()
        ));
    }
    let out = dir.join("callgrind.out");
    let trace = dir.join("trace.out");
    let mut cmd = Command::new("valgrind");
    cmd.arg("--tool=callgrind")
        .arg(format!("--callgrind-out-file={}", out.display()))
        .arg(&exe)
        .args([case.0, &TRIANGLES.to_string(), &clocks.to_string()])
        .arg(&trace);
    if let Some(s) = case.1 {
        cmd.arg(s);
    }
    let o = cmd
        .output()
        .map_err(|e| format!("valgrind (from Debian's valgrind package) could not run: {e}"))?;
    if !o.status.success() {
        return Err(format!(
            "valgrind {} failed: {}",
            case.0,
            String::from_utf8_lossy(&o.stderr)
        ));
    }
    let text = std::fs::read_to_string(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let sum = total(&text).unwrap_or(0);
    let _ = std::fs::remove_file(&out);
    let _ = std::fs::remove_file(&trace);
    if sum == 0 {
        return Err(format!("{}: no instruction total", out.display()));
    }
    Ok(sum)
}

/// The instruction total of a callgrind output file: its `totals:` line (an older valgrind
/// writes only `summary:`), every thread's, as callgrind does not separate threads by default.
fn total(text: &str) -> Option<u64> {
    let find = |key: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix(key))
            .and_then(|v| v.split_whitespace().next()?.parse::<u64>().ok())
    };
    find("totals:").or_else(|| find("summary:"))
}

/// The table: instructions per traced clock of every case in [`CASES`].
pub fn markdown(root: &Path) -> Result<String, String> {
    let dir = std::env::temp_dir().join(format!("shadelsi-callgrind-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let [short, long] = CLOCKS;
    let mut s = format!(
        "Instructions per clock, all threads, user space: a {long}-clock run of the \
         {TRIANGLES}-triangle stress stream less a {short}-clock run, over the {} clocks between \
         (`valgrind --tool=callgrind {EXAMPLE} FORMAT {TRIANGLES} CLOCKS OUT [SIGNALS]`).\n\n\
         | trace | instructions a clock |\n| --- | ---: |\n",
        long - short
    );
    let rows: Result<Vec<(String, f64)>, String> = CASES
        .iter()
        .map(|&case| {
            let a = instructions(root, &dir, case, short)?;
            let b = instructions(root, &dir, case, long)?;
            let name = match case {
                ("none", _) => "untraced fast path (`none`)".to_string(),
                ("stepped", _) => {
                    "stepped, a probe that only reads the 39-signal snapshot (`stepped`)".into()
                }
                (f, None) => format!("{}, all signals", f.to_uppercase()),
                (f, Some(sig)) => format!("{}, `{sig}`", f.to_uppercase()),
            };
            Ok((name, b.saturating_sub(a) as f64 / (long - short) as f64))
        })
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    for (name, per) in rows? {
        s += &format!("| {name} | {per:.0} |\n");
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_total_is_the_totals_line_once() {
        let text = "version: 1\nevents: Ir\nsummary: 1234\nfn=main\n5 1234\ntotals: 1234\n";
        assert_eq!(total(text), Some(1234));
        assert_eq!(total("summary: 77\n"), Some(77));
        assert_eq!(total("events: Ir\n"), None);
    }
}
