#!/usr/bin/env bash
# Plate-stage speed levers on the paper's grains (issue 22 item 6): the plate speed (paper 0.025 m/s)
# and the penetration time step (numerics.penetration_rayleigh_fraction; the bed's step is the
# paper's, 6 % of the Rayleigh time), measured as a fixed-bed A/B: one bed of the `quick` preset (the
# paper's contact law and grains, r = 0.01 m EEPA triple spheres, f0 = -60 N, mu 0.6; box 0.4 m, bed
# 0.2 m, pre-compression 0.05 m) is filled, settled and pre-compressed once, and every run starts
# from it, so a difference is the setting's alone. Two plates (DIAMETERS, default 0.16 and 0.1 m: 8 and
# 5 sphere diameters, ratio 1.6 like the paper's two plates' 2), plate travel 0.06 m, speeds SPEEDS
# (0.025 0.1) x fractions FRACTIONS (0.06 0.10 0.15), seed 1, 1 thread per run, JOBS (2) at a time.
# Prints a table against the reference (0.025 m/s, 0.06) of each plate: k, n, p(0.05 m) of the fit
# p = k z^n, their deviations, the plate stage's sphere-steps and its cost relative to the reference.
# Environment: BUILD (default build), OUT (default BUILD/plate-levers), PRESET (quick), DIAMETERS, SPEEDS,
# FRACTIONS, JOBS.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
BUILD=${BUILD:-$ROOT/build}
OUT=${OUT:-$BUILD/plate-levers}
PRESET=${PRESET:-quick}
DIAMETERS=${DIAMETERS:-"0.16 0.1"}
SPEEDS=${SPEEDS:-"0.025 0.1"}
FRACTIONS=${FRACTIONS:-"0.06 0.10 0.15"}
JOBS=${JOBS:-2}
mkdir -p "$OUT"
[ -f "$BUILD/CMakeCache.txt" ] || cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j2 --target speedup_study >/dev/null
EXE=${EXE:-$BUILD/bench/speedup_study}
echo "plate levers: $(date -u +%FT%TZ), $(nproc) cores, load $(cut -d' ' -f1 /proc/loadavg), preset $PRESET, fixed bed" | tee "$OUT/header.txt"
run() {  # speed fraction diameter
  local f="$OUT/run_$1_$2_$3.tsv"
  [ -s "$f" ] || { "$EXE" --preset "$PRESET" --scale 1 --speed "$1" --fraction "$2" --diameter "$3" --seed 1 --threads 1 \
    --fixed-bed "$OUT/beds" >"$f.tmp" 2>"$f.err" && mv "$f.tmp" "$f"; }
}
export -f run
export OUT EXE PRESET
first=${DIAMETERS%% *}
run 0.025 0.06 "$first"  # prepares the bed before the others start
for d in $DIAMETERS; do for v in $SPEEDS; do for f in $FRACTIONS; do echo "$v $f $d"; done; done; done |
  xargs -P "$JOBS" -L 1 bash -c 'run "$@"' bash || true

cat "$OUT"/run_*.tsv | grep -E '^[0-9]' | sort -t$'\t' -k19,19gr -k1,1g -k2,2g | awk -F'\t' '
  $1 == 0.025 && $2 == 0.06 { rk[$19] = $5; rn[$19] = $6; rp[$19] = $5 * 0.05 ^ $6; rc[$19] = $20 }
  { L[NR] = $0 }
  END {
    print "| plate m | speed m/s | pen. dt fraction | dt s | k kN/m^(n+2) | n | p(0.05 m) kPa | dk % | dn % | dp(0.05) % | plate-stage sphere-steps | cost vs ref | wall s |"
    print "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    for (i = 1; i <= NR; ++i) { split(L[i], a, "\t"); d = a[19]
      if (!(d in rk)) { printf "| %s | reference missing |\n", d; continue }
      p = a[5] * 0.05 ^ a[6]
      printf "| %s | %s | %s | %.3g | %.5g | %.4f | %.2f | %+.2f | %+.2f | %+.2f | %.3g | %.3f | %.0f |\n", d, a[1], a[2], a[4], a[5] / 1e3, a[6], p / 1e3,
        100 * (a[5] - rk[d]) / rk[d], 100 * (a[6] - rn[d]) / rn[d], 100 * (p - rp[d]) / rp[d], a[20], a[20] / rc[d], a[18]
    }
  }' | tee "$OUT/table.md"
