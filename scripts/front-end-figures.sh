#!/usr/bin/env bash
# The corpus scenes at 1920x1080 with gouraud, kai-quad, kai-cubic and kai-adaptive on the
# paper's spec and on the second spec (hw-spec/shadelsi-2.json: dense packing on a 64-bit bus):
# command words, clocks, pixels per clock and the error against exact Phong (max, mean), and
# issue 15's target for kai-adaptive on each spec after the first (>= 0.9 pixels/clock on
# teapot, spot, fandisk, >= 0.7 on the bunny; Phong max <= kai-cubic's + 1 LSB, mean <= + 0.05
# on the same spec). Prints a Markdown table; needs python3.
#   ./scripts/front-end-figures.sh [SPEC.json ...]   (default: the two specs)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p shadelsi
specs=("$@")
[ ${#specs[@]} -gt 0 ] || specs=(hw-spec/shadelsi.json hw-spec/shadelsi-2.json)
python3 - "${specs[@]}" <<'PY'
import json, os, subprocess, sys, tempfile
B = "./target/release/shadelsi"
def run(*a):
    # compare exits 1 when a bound breaks; the figures are wanted either way.
    p = subprocess.run([B, *a], capture_output=True, text=True)
    if p.returncode not in (0, 1):
        sys.exit(f"{' '.join(a)}: {p.stderr}")
    return json.loads(p.stdout)
print("| spec | scene | method | words | clocks | pixels/clock | Phong max | Phong mean | target |")
print("|---|---|---|---:|---:|---:|---:|---:|---|")
out = os.path.join(tempfile.mkdtemp(), "frame.png")
for k, spec in enumerate(sys.argv[1:]):
    for s in ["teapot", "spot", "fandisk", "bunny"]:
        f = f"tests/corpus/{s}-1920x1080.json"
        fig = {}
        for m in ["gouraud", "kai-quad", "kai-cubic", "kai-adaptive"]:
            r = run("render", "--spec", spec, "--scene", f, "--method", m, "--json", "--out", out)
            d = run("compare", "--spec", spec, "--scene", f, "--method", m, "--against", "phong", "--json")["diff"]
            c = r["counters"]
            fig[m] = (r["pixels_per_clock"], d["max_abs"], d["mean_abs"])
            t = ""
            if m == "kai-adaptive" and k > 0:
                need = 0.7 if s == "bunny" else 0.9
                ppc, mx, mean = fig[m]
                _, cmx, cmean = fig["kai-cubic"]
                ok = ppc >= need and mx <= cmx + 1 and mean <= cmean + 0.05
                t = ("met" if ok else "NOT met") + f" (>= {need})"
            print(f"| {os.path.basename(spec)} | {s} | {m} | {c['words']} | {c['clocks']} "
                  f"| {r['pixels_per_clock']:.3f} | {d['max_abs']} | {d['mean_abs']:.4f} | {t} |")
PY
