#!/usr/bin/env bash
# Pixels per clock, command words and clocks of the corpus scenes at 1920x1080 with gouraud,
# kai-quad and kai-cubic, on the paper's spec and on the second spec (hw-spec/shadelsi-2.json,
# dense packing on a 64-bit bus). Prints a Markdown table; needs python3.
#   ./scripts/front-end-figures.sh [SPEC.json ...]   (default: the two specs)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p shadelsi
B=./target/release/shadelsi
specs=("$@")
[ ${#specs[@]} -gt 0 ] || specs=(hw-spec/shadelsi.json hw-spec/shadelsi-2.json)
echo "| spec | scene | method | words | clocks | pixels | pixels/clock |"
echo "|---|---|---|---:|---:|---:|---:|"
for spec in "${specs[@]}"; do
  for s in teapot spot fandisk bunny; do
    for m in gouraud kai-quad kai-cubic; do
      out=$(mktemp --suffix=.png)
      j=$($B render --spec "$spec" --scene "tests/corpus/$s-1920x1080.json" --method "$m" --json --out "$out")
      rm -f "$out"
      python3 - "$spec" "$s" "$m" "$j" <<'PY'
import json, sys
spec, s, m, j = sys.argv[1:]
d = json.loads(j); c = d["counters"]
print(f"| {spec} | {s} | {m} | {c['words']} | {c['clocks']} | {c['pixels']} | {d['pixels_per_clock']:.3f} |")
PY
    done
  done
done
