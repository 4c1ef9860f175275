#!/usr/bin/env bash
# The pre-compression's time step as a speed lever of the paper job (issue 22 item 6): the compression
# and the rest after it at a larger fraction of the Rayleigh time (numerics.precompression_rayleigh_fraction;
# the bed's step is the paper's, 6 %), measured as a fixed-settled-bed A/B: one `quick` bed (the paper's
# contact law and grains, r = 0.01 m EEPA triple spheres; box 0.4 m, bed 0.2 m, pre-compression 0.05 m
# at 0.5 m/s) is filled and settled once; each fraction pre-compresses that same settled bed, and the
# plate then runs with `paper-fast`'s plate settings (0.2 m/s since 2026-12-18, 0.1 m/s before;
# penetration step 10 % of the Rayleigh time) on two plates (0.16 and 0.1 m). A null run (fraction 0.0601: a step 0.17 % longer than the
# reference's) measures the scatter a step change of no physical weight leaves (the pre-compressed bed
# takes a different trajectory). Prints the porosity, k, n, p(0.05 m) of the fit p = k z^n, their
# deviations from the reference (0 = the bed's step), and the pre-compression's steps and wall time.
# The compression plate's speed (bed.compression_speed_m_s, the preset's 0.5 m/s) is the other lever of the
# pre-compression: VARIANTS lists runs as FRACTION:SPEED (SPEED empty: the preset's), REFERENCE names the
# one the others are compared with (default 0:, the bed's step at the preset's speed); e.g.
# REFERENCE=0.10:0.5 VARIANTS="0.10:0.501 0.10:0.502 0.10:1.0" (a null pair and the lever, at paper-fast's step).
# Environment: BUILD (default build), OUT (default BUILD/precompression-step), PRESET (quick),
# DIAMETERS ("0.16 0.1"), FRACTIONS ("0 0.0601 0.10 0.15"; VARIANTS defaults to each at the preset's
# speed), REFERENCE, VARIANTS, SCALE (1: speedup_study --scale), JOBS (2).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
BUILD=${BUILD:-$ROOT/build}
OUT=${OUT:-$BUILD/precompression-step}
PRESET=${PRESET:-quick}
DIAMETERS=${DIAMETERS:-"0.16 0.1"}
FRACTIONS=${FRACTIONS:-"0 0.0601 0.10 0.15"}
REFERENCE=${REFERENCE:-0:}
VARIANTS=${VARIANTS:-$(for f in $FRACTIONS; do printf '%s: ' "$f"; done)}
JOBS=${JOBS:-2}
SCALE=${SCALE:-1}
for v in $REFERENCE $VARIANTS; do
  [[ $v =~ ^[0-9.]+:([0-9.]*)$ ]] || { echo "run-precompression-step.sh: VARIANTS/REFERENCE entry '$v': expected FRACTION:SPEED (SPEED may be empty)" >&2; exit 2; }
done
mkdir -p "$OUT"
[ -f "$BUILD/CMakeCache.txt" ] || cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j2 --target speedup_study >/dev/null
EXE=${EXE:-$BUILD/bench/speedup_study}
echo "pre-compression levers: $(date -u +%FT%TZ), $(nproc) cores, load $(cut -d' ' -f1 /proc/loadavg), preset $PRESET, scale $SCALE, fixed settled bed, reference $REFERENCE" | tee "$OUT/header.txt"
run() {  # FRACTION:SPEED, diameter
  local fr=${1%%:*} sp=${1#*:}
  local f="$OUT/run_${fr}_${sp:-preset}_$2.tsv"
  [ -s "$f" ] || { "$EXE" --preset "$PRESET" --scale "$SCALE" --speed 0.2 --fraction 0.10 --diameter "$2" --seed 1 --threads 1 \
    --precompression-fraction "$fr" ${sp:+--compression-speed "$sp"} --fixed-bed "$OUT/beds" >"$f.tmp" 2>"$f.err" &&
    { printf '%s\t%s\t' "$fr" "${sp:-preset}"; grep -E '^[0-9]' "$f.tmp"; } >"$f" && rm "$f.tmp"; }
}
export -f run
export OUT EXE PRESET SCALE
first=${DIAMETERS%% *}
# the reference prepares the settled bed; each variant's first-plate run pre-compresses it its way
run "$REFERENCE" "$first"
for v in $VARIANTS; do [ "$v" = "$REFERENCE" ] || echo "$v $first"; done | xargs -P "$JOBS" -L 1 bash -c 'run "$@"' bash || true
for d in ${DIAMETERS#* }; do for v in $REFERENCE $VARIANTS; do echo "$v $d"; done; done | awk '!seen[$0]++' |
  xargs -P "$JOBS" -L 1 bash -c 'run "$@"' bash || true

# columns: 1 pre-compression fraction, 2 compression speed, then speedup_study's line (3 plate speed ... 21
# diameter, 22 penetration sphere-steps, 23 pre-compression steps, 24 pre-compression wall s)
ref_f=${REFERENCE%%:*} ref_s=${REFERENCE#*:}
cat "$OUT"/run_*.tsv | grep -E '^[0-9]' | sort -t$'\t' -k21,21gr -k1,1g -k2,2g | awk -F'\t' -v rf="$ref_f" -v rs="${ref_s:-preset}" '
  $1 == rf && $2 == rs { rk[$21] = $7; rn[$21] = $8; rp[$21] = $7 * 0.05 ^ $8; rphi[$21] = $12; rst[$21] = $23 }
  { L[NR] = $0 }
  END {
    print "| plate m | pre-compression dt fraction | compression m/s | porosity | k kN/m^(n+2) | n | p(0.05 m) kPa | d porosity % | dk % | dn % | dp(0.05) % | pre-compression steps | steps vs ref | pre-compression wall s |"
    print "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    for (i = 1; i <= NR; ++i) { split(L[i], a, "\t"); d = a[21]
      if (!(d in rk)) { printf "| %s | reference missing |\n", d; continue }
      p = a[7] * 0.05 ^ a[8]
      printf "| %s | %s | %s | %.4f | %.5g | %.4f | %.2f | %+.2f | %+.2f | %+.2f | %+.2f | %d | %.3f | %.0f |\n", d, (a[1] == 0 ? "0 (bed, 0.06)" : a[1]), a[2], a[12],
        a[7] / 1e3, a[8], p / 1e3, 100 * (a[12] - rphi[d]) / rphi[d], 100 * (a[7] - rk[d]) / rk[d], 100 * (a[8] - rn[d]) / rn[d],
        100 * (p - rp[d]) / rp[d], a[23], a[23] / rst[d], a[24]
    }
  }' | tee "$OUT/table.md"
