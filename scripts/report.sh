#!/usr/bin/env bash
# Rebuild every generated table and figure of docs/results.md and docs/paper.md from the
# current code (release build), naming the commit in each doc. Arguments go to
# `shadelsi report` (e.g. --check, --only curve,ledger, --no-bench).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p shadelsi
exec target/release/shadelsi report --root . "$@"
