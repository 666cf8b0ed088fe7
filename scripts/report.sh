#!/usr/bin/env bash
# Rebuild every generated table and figure of docs/results.md and docs/paper.md from the
# current code (release build), naming the commit in each doc. Arguments go to
# `shadelsi report` (e.g. --check, --only curve,ledger, --no-bench).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p shadelsi
# The trace-instructions block runs this example under valgrind.
cargo build --release -p shadelsi-lab --example trace_profile
exec target/release/shadelsi report --root . "$@"
