#!/usr/bin/env bash
# The pre-compression's time step as a speed lever of the paper job (issue 22 item 6): the compression
# and the rest after it at a larger fraction of the Rayleigh time (numerics.precompression_rayleigh_fraction;
# the bed's step is the paper's, 6 %), measured as a fixed-settled-bed A/B: one `quick` bed (the paper's
# contact law and grains, r = 0.01 m EEPA triple spheres; box 0.4 m, bed 0.2 m, pre-compression 0.05 m
# at 0.5 m/s) is filled and settled once; each fraction pre-compresses that same settled bed, and the
# plate then runs with `paper-fast`'s plate settings (0.1 m/s, penetration step 10 % of the Rayleigh
# time) on two plates (0.16 and 0.1 m). A null run (fraction 0.0601: a step 0.17 % longer than the
# reference's) measures the scatter a step change of no physical weight leaves (the pre-compressed bed
# takes a different trajectory). Prints the porosity, k, n, p(0.05 m) of the fit p = k z^n, their
# deviations from the reference (0 = the bed's step), and the pre-compression's steps and wall time.
# Environment: BUILD (default build), OUT (default BUILD/precompression-step), PRESET (quick),
# DIAMETERS ("0.16 0.1"), FRACTIONS ("0 0.0601 0.10 0.15"), SCALE (1: speedup_study --scale), JOBS (2).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
BUILD=${BUILD:-$ROOT/build}
OUT=${OUT:-$BUILD/precompression-step}
PRESET=${PRESET:-quick}
DIAMETERS=${DIAMETERS:-"0.16 0.1"}
FRACTIONS=${FRACTIONS:-"0 0.0601 0.10 0.15"}
JOBS=${JOBS:-2}
SCALE=${SCALE:-1}
mkdir -p "$OUT"
[ -f "$BUILD/CMakeCache.txt" ] || cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j2 --target speedup_study >/dev/null
EXE=${EXE:-$BUILD/bench/speedup_study}
echo "pre-compression step: $(date -u +%FT%TZ), $(nproc) cores, load $(cut -d' ' -f1 /proc/loadavg), preset $PRESET, fixed settled bed" | tee "$OUT/header.txt"
run() {  # pre-compression fraction, diameter
  local f="$OUT/run_$1_$2.tsv"
  [ -s "$f" ] || { "$EXE" --preset "$PRESET" --scale "$SCALE" --speed 0.1 --fraction 0.10 --diameter "$2" --seed 1 --threads 1 \
    --precompression-fraction "$1" --fixed-bed "$OUT/beds" >"$f.tmp" 2>"$f.err" && { printf '%s\t' "$1"; grep -E '^[0-9]' "$f.tmp"; } >"$f" && rm "$f.tmp"; }
}
export -f run
export OUT EXE PRESET SCALE
first=${DIAMETERS%% *}
# the reference prepares the settled bed; each fraction's first-plate run pre-compresses it its way
run 0 "$first"
for f in $FRACTIONS; do [ "$f" = 0 ] || echo "$f $first"; done | xargs -P "$JOBS" -L 1 bash -c 'run "$@"' bash || true
for d in ${DIAMETERS#* }; do for f in $FRACTIONS; do echo "$f $d"; done; done | xargs -P "$JOBS" -L 1 bash -c 'run "$@"' bash || true

# columns: 1 pre-compression fraction, then speedup_study's line (2 speed ... 20 diameter, 21 penetration
# sphere-steps, 22 pre-compression steps, 23 pre-compression wall s)
cat "$OUT"/run_*.tsv | grep -E '^[0-9]' | sort -t$'\t' -k20,20gr -k1,1g | awk -F'\t' '
  $1 == 0 { rk[$20] = $6; rn[$20] = $7; rp[$20] = $6 * 0.05 ^ $7; rphi[$20] = $11; rs[$20] = $22 }
  { L[NR] = $0 }
  END {
    print "| plate m | pre-compression dt fraction | porosity | k kN/m^(n+2) | n | p(0.05 m) kPa | d porosity % | dk % | dn % | dp(0.05) % | pre-compression steps | steps vs ref | pre-compression wall s |"
    print "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    for (i = 1; i <= NR; ++i) { split(L[i], a, "\t"); d = a[20]
      if (!(d in rk)) { printf "| %s | reference missing |\n", d; continue }
      p = a[6] * 0.05 ^ a[7]
      printf "| %s | %s | %.4f | %.5g | %.4f | %.2f | %+.2f | %+.2f | %+.2f | %+.2f | %d | %.3f | %.0f |\n", d, (a[1] == 0 ? "0 (bed, 0.06)" : a[1]), a[11],
        a[6] / 1e3, a[7], p / 1e3, 100 * (a[11] - rphi[d]) / rphi[d], 100 * (a[6] - rk[d]) / rk[d], 100 * (a[7] - rn[d]) / rn[d],
        100 * (p - rp[d]) / rp[d], a[22], a[22] / rs[d], a[23]
    }
  }' | tee "$OUT/table.md"
