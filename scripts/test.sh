#!/usr/bin/env bash
# The whole test suite, on a fresh machine: installs what the tests need (the HDL tools for the
# RTL co-simulation: verilator, iverilog, yosys), then checks formatting and lints, then runs
# every test in release mode. A missing tool makes the co-simulation tests fail; they never skip.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v cargo >/dev/null 2>&1; then
  echo "error: cargo is not installed (the tests need a Rust toolchain)" >&2
  exit 2
fi
# Goldens are blessed only by an explicit SHADELSI_BLESS=1 run, never by the suite itself.
unset SHADELSI_BLESS
./scripts/install-hdl-tools.sh
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -- -D warnings
cargo test --workspace --release
