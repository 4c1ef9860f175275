#!/usr/bin/env bash
# Numerical speed-up study (issue 8 item 3): k, n and porosity of the `coarse` preset on a scaled bed
# (bench/study/speedup_study.cpp, --scale 0.6: box 0.6 x 0.6 m, bed 0.3 m, pre-compression 0.09 m,
# plate 0.24 m, sinkage 0.09 m; particles as in coarse, r = 0.02 m triple spheres) at plate speeds
# 0.025/0.05/0.1 m/s x time-step fractions 0.06/0.15/0.25 of the Rayleigh step, seed 1 everywhere (the
# same fill; settle, pre-compression and penetration run at the setting's time step, as `coarse` would),
# plus seeds 2 and 3 at 0.1 m/s / 0.25 (the seed-to-seed scatter of k and n, for scale).
# Reference: 0.025 m/s and 0.06 (the paper's choice). Prints a markdown table and the fastest setting
# whose k and n differ from the reference by less than 2 %. Runs JOBS (2) runs at a time, 1 thread each.
# FIXED_BED=1: the bed is prepared once (at 0.06, by the reference run) and kept (bed reuse); every
# other seed-1 run starts from that same pre-compressed bed and only the penetration runs at its speed
# and time-step fraction (numerics.penetration_rayleigh_fraction), so the differences are the
# setting's alone, not a different bed's. Without it each setting settles its own bed.
# Environment: BUILD (build dir, default build-perf), OUT (results dir, default BUILD/study), SCALE (0.6), JOBS,
# FIXED_BED.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
BUILD=${BUILD:-$ROOT/build-perf}
OUT=${OUT:-$BUILD/study}
SCALE=${SCALE:-0.6}
JOBS=${JOBS:-2}
mkdir -p "$OUT"
[ -f "$BUILD/CMakeCache.txt" ] || cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j2 --target speedup_study >/dev/null
EXE=$BUILD/bench/speedup_study
echo "speed-up study: $(date -u +%FT%TZ), $(nproc) cores, load $(cut -d' ' -f1 /proc/loadavg), scale $SCALE, fixed bed ${FIXED_BED:-0}" | tee "$OUT/header.txt"
FIXED=""
if [ "${FIXED_BED:-0}" = 1 ]; then
  FIXED="--fixed-bed $OUT/beds"
  f="$OUT/run_0.025_0.06_1.tsv"  # the reference prepares the bed before the others start
  [ -s "$f" ] || { "$EXE" --speed 0.025 --fraction 0.06 --seed 1 --scale "$SCALE" --threads 1 $FIXED >"$f.tmp" 2>"$f.err" && mv "$f.tmp" "$f"; }
fi
export OUT EXE SCALE FIXED
{
  for v in 0.025 0.05 0.1; do for f in 0.06 0.15 0.25; do echo "$v $f 1"; done; done
  echo "0.1 0.25 2"
  echo "0.1 0.25 3"
} | xargs -P "$JOBS" -L 1 sh -c '
  f="$OUT/run_$1_$2_$3.tsv"
  [ -s "$f" ] || { "$EXE" --speed "$1" --fraction "$2" --seed "$3" --scale "$SCALE" --threads 1 $FIXED >"$f.tmp" 2>"$f.err" && mv "$f.tmp" "$f"; }
' sh || true

# table: deviations from the reference (0.025 m/s, 0.06), cost relative to it, the choice
cat "$OUT"/run_*.tsv | grep -E '^[0-9]' | sort -k3,3n -k1,1n -k2,2n | awk -F'\t' '
  $1 == 0.025 && $2 == 0.06 && $3 == 1 { rk = $5; rn = $6; rphi = $10; rcost = $17; rwall = $18 }
  { L[NR] = $0 }
  END {
    if (rk == "") { print "reference run (0.025 m/s, 0.06, seed 1) missing"; exit 1 }
    print "| plate speed m/s | dt fraction | seed | dt s | k N/m^(n+2) | n | dk % | dn % | porosity (+-) | inertial number I | sphere-steps | cost vs ref | wall s |"
    print "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    best = ""; bcost = 1e300
    for (i = 1; i <= NR; ++i) { split(L[i], a, "\t")
      dk = 100 * (a[5] - rk) / rk; dn = 100 * (a[6] - rn) / rn
      printf "| %s | %s | %s | %.3g | %.4g | %.4f | %+.2f | %+.2f | %.4f (%.4f) | %.3g | %.3g | %.3f | %.0f |\n", a[1], a[2], a[3], a[4], a[5], a[6], dk, dn, a[10], a[11], a[12], a[17], a[17] / rcost, a[18]
      if (a[3] == 1 && (dk < 0 ? -dk : dk) < 2 && (dn < 0 ? -dn : dn) < 2 && a[17] < bcost) { bcost = a[17]; best = a[1] " m/s, fraction " a[2] }
    }
    printf "\nfastest setting with |dk| < 2 %% and |dn| < 2 %% (seed 1): %s (cost %.3f of the reference)\n", best, bcost / rcost
  }' | tee "$OUT/table.md"
