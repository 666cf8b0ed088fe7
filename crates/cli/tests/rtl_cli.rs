//! `shadelsi rtl --lint` and `--synth` with a relative and an absolute `--out` (issue 14: a
//! relative `--out` made yosys look for `rtl/rtl/synth_table_macro.ys`). These run the real
//! tools (verilator, yosys; `scripts/install-hdl-tools.sh`): a missing tool fails the test
//! with the CLI's message naming it. The chip of the `linear` mode alone keeps synthesis
//! short (its table is small either way).

use std::path::Path;
use std::process::{Command, Output};

fn rtl(cwd: &Path, out: &str, flag: &str) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shadelsi"))
        .current_dir(cwd)
        .args(["rtl", "--out", out, "--mode", "linear", flag])
        .output()
        .expect("run shadelsi")
}

fn check(o: &Output, expect: &[&str]) {
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.status.success(), "shadelsi rtl failed:\n{text}");
    for e in expect {
        assert!(text.contains(e), "the output lacks `{e}`:\n{text}");
    }
}

const LINT: [&str; 2] = [
    "lint clean: verilator --lint-only -Wall --top-module shadelsi_chip",
    "lint clean: verilator --lint-only -Wall --top-module shadelsi_sim",
];
const SYNTH: [&str; 2] = [
    "cells (", // a count for each of the two table variants, checked below
    "power table as flip-flops",
];

#[test]
fn lint_with_a_relative_out() {
    let t = tempfile::tempdir().unwrap();
    check(&rtl(t.path(), "rtl", "--lint"), &LINT);
    assert!(t.path().join("rtl/shadelsi_chip.v").is_file());
}

#[test]
fn lint_with_an_absolute_out() {
    let t = tempfile::tempdir().unwrap();
    let cwd = tempfile::tempdir().unwrap();
    let out = t.path().join("abs/rtl");
    check(&rtl(cwd.path(), out.to_str().unwrap(), "--lint"), &LINT);
    assert!(out.join("shadelsi_chip.v").is_file());
}

#[test]
fn synth_with_a_relative_out() {
    let t = tempfile::tempdir().unwrap();
    let o = rtl(t.path(), "rtl", "--synth");
    check(&o, &SYNTH);
    assert!(String::from_utf8_lossy(&o.stdout).contains("power table as a RAM macro"));
    assert!(t.path().join("rtl/stat.txt").is_file());
}

#[test]
fn synth_with_an_absolute_out() {
    let t = tempfile::tempdir().unwrap();
    let cwd = tempfile::tempdir().unwrap();
    let out = t.path().join("abs/rtl");
    let o = rtl(cwd.path(), out.to_str().unwrap(), "--synth");
    check(&o, &SYNTH);
    assert!(String::from_utf8_lossy(&o.stdout).contains("power table as a RAM macro"));
    assert!(out.join("stat.txt").is_file());
}
