#!/usr/bin/env bash
# Memory traffic of the time step, load-independent (issue 22): runs `peer_bench run` under
# valgrind --tool=cachegrind twice, WARM + S1 and WARM + S2 steps, and divides the difference of
# the whole-program counts by (S2 - S1) x spheres, so that reading the bed and the first neighbour
# build cancel out. Caches: 32 KB 8-way L1 D, a 32 MB 16-way last level (one EPYC CCX; the VM
# reports a bogus L3, so it is given explicitly, as in bench/README.md's profile).
#   bench/cachegrind-steps.sh [BUILD_DIR]     (default build-perf)
# Environment: TILES (5 = the 100k bed; 1 = 20k), THREADS (1), WARM (2), S1 (5), S2 (25), LL (33554432,16,64),
# PRECISION (double; mixed = numerics.precision MIXED, the contact history and sphere records in float).
# Prints per sphere-step: instructions, data references, L1 data misses, last-level misses, and
# last-level misses x 64 B (DRAM traffic).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=${1:-$ROOT/build-perf}
TILES=${TILES:-5}
THREADS=${THREADS:-1}
WARM=${WARM:-2}
S1=${S1:-5}
S2=${S2:-25}
LL=${LL:-33554432,16,64}
PRECISION=${PRECISION:-double}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
command -v valgrind >/dev/null || { echo "cachegrind-steps: valgrind not installed" >&2; exit 2; }
BED=$ROOT/data/shared/bench-peers/bed_20k.bench.data.gz
totals() {  # Ir Dr Dw D1mr D1mw DLmr DLmw of the whole run
  OMP_NUM_THREADS=$THREADS valgrind --tool=cachegrind --cache-sim=yes --D1=32768,8,64 --LL="$LL" \
    --cachegrind-out-file="$WORK/cg.$1" "$BUILD/bench/peer_bench" run --data "$BED" --tiles "$TILES" \
    --threads "$THREADS" --warm "$WARM" --steps "$1" --precision "$PRECISION" >"$WORK/run.$1" 2>"$WORK/log.$1"
  awk '/^summary:/ { print $2, $5, $8, $6, $9, $7, $10 }' "$WORK/cg.$1"
}
read -r a_ir a_dr a_dw a_d1r a_d1w a_llr a_llw <<<"$(totals "$S1")"
read -r b_ir b_dr b_dw b_d1r b_d1w b_llr b_llw <<<"$(totals "$S2")"
spheres=$(awk '{for (i = 1; i < NF; ++i) if ($i == "spheres") print $(i+1)}' "$WORK/run.$S2")
awk -v n="$spheres" -v s=$((S2 - S1)) -v ir=$((b_ir - a_ir)) -v dr=$((b_dr - a_dr)) -v dw=$((b_dw - a_dw)) \
    -v t="$THREADS" -v l="$LL" -v p="$PRECISION" -v d1=$((b_d1r + b_d1w - a_d1r - a_d1w)) -v ll=$((b_llr + b_llw - a_llr - a_llw)) 'BEGIN {
  k = n * s
  printf "cachegrind: %d spheres, %d steps (difference of two runs), threads %s, LL %s, precision %s\n", n, s, t, l, p
  printf "  per sphere-step: Ir %.1f | D refs %.1f | D1 misses %.2f | LL misses %.2f (%.0f B of DRAM traffic)\n", ir / k, (dr + dw) / k, d1 / k, ll / k, 64 * ll / k
}'
