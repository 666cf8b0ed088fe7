#!/usr/bin/env bash
# kai-adaptive against kai-cubic on the corpus at 1920x1080 (docs/method.md section 10): per
# scene, pixels per clock, the error against exact Phong (max, mean), the largest value jump
# across a shared edge, and the targets of issue 15 (kai-adaptive >= 0.85 pixels/clock on
# teapot, spot, fandisk, >= 0.45 on the bunny; Phong max <= kai-cubic's + 1, mean <= + 0.05).
# Extra arguments go to every command (e.g. --adaptive-bound 2). Needs python3.
#   ./scripts/adaptive-figures.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p shadelsi
B=./target/release/shadelsi
echo "| scene | method | pixels/clock | phong: max | phong: mean | edge jump max | target |"
echo "|---|---|---:|---:|---:|---:|---|"
for s in teapot spot fandisk bunny; do
  f=tests/corpus/$s-1920x1080.json
  rows=()
  for m in kai-cubic kai-adaptive; do
    r=$($B render --scene "$f" --method "$m" --out /dev/null --json "$@")
    p=$($B compare --scene "$f" --method "$m" --against phong --json "$@")
    j=$($B machband --scene "$f" --methods "$m" --json "$@")
    rows+=("$r" "$p" "$j")
  done
  python3 - "$s" "${rows[@]}" <<'PY'
import json, sys
s = sys.argv[1]
v = [json.loads(a) for a in sys.argv[2:]]
def fig(k):
    r, p, j = v[3 * k:3 * k + 3]
    d = p["diff"]
    t = j["rows"][0]["value"]["max"]
    return r["pixels_per_clock"], d["max_abs"], d["mean_abs"], t
c, a = fig(0), fig(1)
need = 0.45 if s == "bunny" else 0.85
ok = a[0] >= need and a[1] <= c[1] + 1 and a[2] <= c[2] + 0.05
for name, f, t in (("kai-cubic", c, ""), ("kai-adaptive", a, ("met" if ok else "NOT met") + f" (>= {need})")):
    print(f"| {s} | {name} | {f[0]:.3f} | {f[1]} | {f[2]:.4f} | {f[3]:.3f} | {t} |")
PY
done
