#!/usr/bin/env bash
# State hashes of the engine for a bit-identity check of an engine change (issue 22): the 20k
# Hertz-Mindlin peer bed (case a) and an EEPA triple-clump bed with rolling friction (case b at dt 3.5e-5 s,
# inserted, settled briefly, then stepped), each on 1 and 2 threads. Equal output before and after
# a change = the same results bit for bit.
#   bench/state-hashes.sh [BUILD_DIR]      (default build-perf; peer_bench is built there)
# Environment: STEPS (200), WARM (50), CLUMPS (2200: 6,600 spheres, enough for 2 threads), SETTLE (0.3 s).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=${1:-$ROOT/build-perf}
STEPS=${STEPS:-200}
WARM=${WARM:-50}
CLUMPS=${CLUMPS:-2200}
SETTLE=${SETTLE:-0.3}
[ -f "$BUILD/CMakeCache.txt" ] || cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j2 --target peer_bench >/dev/null
BED=$ROOT/data/shared/bench-peers/bed_20k.bench.data.gz
hash_of() { awk '{for (i = 1; i < NF; ++i) if ($i == "state_hash") print $(i+1)}'; }
for t in 1 2; do
  h=$(OMP_NUM_THREADS=$t "$BUILD/bench/peer_bench" run --data "$BED" --threads "$t" --warm "$WARM" --steps "$STEPS" | hash_of)
  echo "hertz_20k threads $t steps $((WARM + STEPS)) state_hash $h"
done
for t in 1 2; do
  h=$(OMP_NUM_THREADS=$t "$BUILD/bench/peer_bench" clumps --clumps "$CLUMPS" --box 0.45 --dt 3.5e-5 --settle "$SETTLE" --threads "$t" \
        --warm "$WARM" --steps "$STEPS" | hash_of)
  echo "eepa_clumps_${CLUMPS} threads $t settle $SETTLE steps $((WARM + STEPS)) state_hash $h"
done
