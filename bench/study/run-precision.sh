#!/usr/bin/env bash
# Mixed precision on the bevameter (issue 22 item 1, numerics.precision): a fixed-bed A/B of the plate
# stage in double and in mixed precision (the contact history and sphere records in float) from the same bed, on the paper's
# grains (`quick`: r = 0.01 m EEPA triple spheres, f0 = -60 N, box 0.4 m; plates 0.16 and 0.1 m) and on
# `coarse` (r = 0.02 m triple clumps, box 1 m; plates 0.4 and 0.25 m), at the plate settings of
# `paper-fast` (SPEED, default 0.2 m/s since 2026-12-18, 0.1 m/s before; the plate stage's step at 10 % of
# the Rayleigh time). speedup_study's fixed-bed mixed run restores the double bed into a mixed world,
# which goes on bit for bit as numerics.penetration_precision's switch of the running world
# (BedReuse.PlateStageInMixedPrecisionFromTheDoubleBeds), so this is that option's validation too.
#
# Beside the mixed run, a null run: double again with the plate stage's step 0.1 % longer (fraction
# 0.1001), a change with no physical effect. A DEM bed is chaotic, so any perturbation (float rounding
# included) sends the grains along other paths; the null run's deviation is the size of that divergence
# by itself. Mixed precision passes where it stays within 0.5 % (the issue's bound) and within the
# null run's scatter.
# Prints a table per bed and plate: k, n, p(0.05 m) of the fit p = k z^n and their deviations from double,
# and the plate stage's wall time.
# Environment: BUILD (default build), OUT (default BUILD/precision-study), SPEED (0.2), JOBS (2 runs at a time).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
BUILD=${BUILD:-$ROOT/build}
OUT=${OUT:-$BUILD/precision-study}
JOBS=${JOBS:-2}
SPEED=${SPEED:-0.2}
mkdir -p "$OUT"
[ -f "$BUILD/CMakeCache.txt" ] || cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j2 --target speedup_study >/dev/null
EXE=${EXE:-$BUILD/bench/speedup_study}
echo "precision study: $(date -u +%FT%TZ), $(nproc) cores, load $(cut -d' ' -f1 /proc/loadavg), commit $(git -C "$ROOT" rev-parse --short HEAD)" |
  tee "$OUT/header.txt"
run() {  # preset scale diameter precision fraction
  local f="$OUT/run_$1_$3_$4_$5.tsv"
  [ -s "$f" ] || { "$EXE" --preset "$1" --scale "$2" --speed "$SPEED" --fraction "$5" --diameter "$3" --seed 1 --threads 1 \
    --precision "$4" --fixed-bed "$OUT/beds" >"$f.tmp" 2>"$f.err" && { printf '%s\t%s\t' "$1" "$4" | cat - "$f.tmp" >"$f"; rm -f "$f.tmp"; }; }
}
export -f run
export OUT EXE SPEED
# the beds first (one per preset, prepared by the double reference run of the first plate)
printf '%s\n' "quick 1 0.16 double 0.1" "coarse 1 0.4 double 0.1" | xargs -P "$JOBS" -L 1 bash -c 'run "$@"' bash || true
{
  for p in double mixed; do echo "quick 1 0.1 $p 0.1"; echo "coarse 1 0.25 $p 0.1"; done
  for d in 0.16 0.1; do echo "quick 1 $d double 0.1001"; done
  for d in 0.4 0.25; do echo "coarse 1 $d double 0.1001"; done
  echo "quick 1 0.16 mixed 0.1"; echo "coarse 1 0.4 mixed 0.1"
} | xargs -P "$JOBS" -L 1 bash -c 'run "$@"' bash || true

# columns: preset precision, then speedup_study's: speed fraction seed dt k n ... wall_s(20) diameter(21)
{
echo "| bed | plate m | run | k kN/m^(n+2) | n | p(0.05 m) kPa | dk % | dn % | dp(0.05) % | wall s | wall vs double |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
cat "$OUT"/run_*.tsv | awk -F'\t' '
  { key = $1 "|" $21; if ($2 == "double" && $4 == 0.1) { rk[key] = $7; rn[key] = $8; rw[key] = $20 } L[NR] = $0 }
  END {
    for (i = 1; i <= NR; ++i) { split(L[i], a, "\t"); key = a[1] "|" a[21]
      run = a[2] (a[4] == 0.1 ? "" : " (null: fraction " a[4] ")")
      if (!(key in rk)) { printf "| %s | %s | %s | reference missing |\n", a[1], a[21], run; continue }
      p = a[7] * 0.05 ^ a[8]; rp = rk[key] * 0.05 ^ rn[key]
      printf "| %s | %s | %s | %.5g | %.4f | %.2f | %+.2f | %+.2f | %+.2f | %.0f | %.3f |\n", a[1], a[21], run, a[7] / 1e3, a[8], p / 1e3,
        100 * (a[7] - rk[key]) / rk[key], 100 * (a[8] - rn[key]) / rn[key], 100 * (p - rp) / rp, a[20], a[20] / rw[key]
    }
  }' | sort -t'|' -k2,2 -k3,3r -k4,4
} | tee "$OUT/table.md"
