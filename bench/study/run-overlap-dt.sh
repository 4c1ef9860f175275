#!/usr/bin/env bash
# Engine 1.2 item 4 (issue 16): max overlap / r under deep pre-compression tracks the pressure, not the
# time step (PHYSICS.md 3.8). The `tiny` bed (f0 = -60 N, paper contact values) pre-compressed
# 0.02 / 0.04 / 0.06 m, each at two time steps (6 % and 3 % of the Rayleigh time); prints per run the
# compression stage's largest overlap / r and 99th percentile, the penetration's, and the peak plate
# pressure. BUILD (default build/) holds the binary.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
bin=${BUILD:-$here/build}/cli/soilsweep
out=${OUT:-$here/out/overlap-dt}
mkdir -p "$out"
export SOILSWEEP_PRESETS=$here/presets
for pre in 0.02 0.04 0.06; do
  for rf in 0.06 0.03; do
    d=$out/pre$pre-rf$rf
    "$bin" run --preset tiny --quiet --out "$d" --set bed.precompression_m=$pre --set numerics.rayleigh_fraction=$rf \
      --set bevameter.duration_s=0.3 > "$d.log" 2>&1 &
  done
  wait
done
python3 - "$out" <<'PY'
import csv, json, os, sys
out = sys.argv[1]
print("pre-compression m | dt s | compress max d/r | compress p99 | penetrate max d/r | penetrate p99 | peak p kPa")
for pre in ("0.02", "0.04", "0.06"):
    for rf in ("0.06", "0.03"):
        d = os.path.join(out, f"pre{pre}-rf{rf}")
        j = json.load(open(os.path.join(d, "summary.json")))
        st = {s["name"]: s for s in j["stages"]}
        p = max(float(r["pressure_Pa"]) for r in csv.DictReader(open(os.path.join(d, "trace.csv"))))
        c, q = st["compress"], st["penetrate"]
        print(f"{pre} | {j['dt_s']:.3g} | {c['max_overlap_fraction']:.3f} | {c['p99_overlap_fraction']:.3f} | "
              f"{q['max_overlap_fraction']:.3f} | {q['p99_overlap_fraction']:.3f} | {p/1e3:.1f}")
PY
