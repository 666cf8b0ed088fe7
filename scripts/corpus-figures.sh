#!/usr/bin/env bash
# Figures of the corpus (tests/corpus/) at 1920x1080: per scene and method, the model against
# the same method in f64 (max and mean error, coverage mismatches), against exact Phong (max and
# mean), and the setup's register-range contract counts. Prints a Markdown table; needs python3.
#   ./scripts/corpus-figures.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p shadelsi
B=./target/release/shadelsi
echo "| scene | method | same: max | same: mean | coverage mismatches | phong: max | phong: mean | range contract |"
echo "|---|---|---|---|---|---|---|---|"
for s in teapot spot fandisk bunny; do
  for m in gouraud bishop kai-quad kai-cubic kai-smooth; do
    f=tests/corpus/$s-1920x1080.json
    # compare exits 1 when the bound breaks; the figures are wanted either way.
    same=$($B compare --scene "$f" --method "$m" --against same --json || true)
    phong=$($B compare --scene "$f" --method "$m" --against phong --json || true)
    range=$($B compare --scene "$f" --method "$m" --against same | sed -n 's/^ *range contract: //p' || true)
    python3 - "$s" "$m" "$same" "$phong" "$range" <<'PY'
import json, sys
s, m, a, b, rc = sys.argv[1:]
a, b = json.loads(a)["diff"], json.loads(b)["diff"]
print(f"| {s} | {m} | {a['max_abs']} | {a['mean_abs']:.4f} | {a['coverage_mismatch']} "
      f"| {b['max_abs']} | {b['mean_abs']:.3f} | {rc} |")
PY
  done
done
