#!/usr/bin/env bash
# Instruction-count guard for the DEM inner loop (issue 8 item 2). Wall-clock timings on this shared
# machine scatter by +-30-50 %; instruction counts under valgrind --tool=callgrind do not, so this is the
# regression check for the hot loop (a benchmark, not a timed test).
#   bench/callgrind-guard.sh            compare with bench/callgrind-baseline.txt (fails above +TOL %)
#   bench/callgrind-guard.sh --update   write the baseline
# Problem: the 20,000-sphere peer bed of compare-peers.sh (Hertz-Mindlin, periodic, 1 thread),
# WARM + STEPS steps; reported per sphere-step: instructions (Ir) of World::step (everything the
# time step does) and of the pair force loop World::pair_forces<...> alone, and Ir per contact.
# Environment: BUILD (default build-perf), STEPS (10), WARM (5), TOL (3).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=${BUILD:-$ROOT/build-perf}
STEPS=${STEPS:-10}
WARM=${WARM:-5}
TOL=${TOL:-3}
BASE=$ROOT/bench/callgrind-baseline.txt
WORK=$BUILD/callgrind
mkdir -p "$WORK"
command -v valgrind >/dev/null || { echo "callgrind-guard: valgrind not installed (apt-get install valgrind)" >&2; exit 2; }
[ -f "$BUILD/CMakeCache.txt" ] || cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j2 --target peer_bench >/dev/null
BED=$ROOT/data/shared/bench-peers/bed_20k.bench.data.gz
[ -f "$BED" ] || { [ -f "$WORK/bed.data" ] || "$BUILD/bench/peer_bench" make --out "$WORK/bed.data" --threads 2; BED=$WORK/bed.data; }
OMP_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$WORK/callgrind.out" \
  "$BUILD/bench/peer_bench" run --data "$BED" --threads 1 --warm "$WARM" --steps "$STEPS" >"$WORK/run.txt" 2>"$WORK/valgrind.log"
spheres=$(awk '{for (i = 1; i < NF; ++i) if ($i == "spheres") print $(i+1)}' "$WORK/run.txt")
contacts=$(awk '{for (i = 1; i < NF; ++i) if ($i == "contacts_per_sphere") print $(i+1)}' "$WORK/run.txt")
callgrind_annotate --inclusive=yes --threshold=100 "$WORK/callgrind.out" >"$WORK/annotate.txt"
# inclusive Ir of a function (sum over its template instances), first column of callgrind_annotate
ir_of() { awk -v pat="$1" 'index($0, pat) { gsub(",", "", $1); s += $1 } END { printf "%.0f", s }' "$WORK/annotate.txt"; }
step_ir=$(ir_of "World::step(")
pair_ir=$(ir_of "World::pair_forces")  # pair_forces<...> and pair_forces_batched<...> (whichever ran)
wall_ir=$(ir_of "World::wall_forces<")
build_ir=$(ir_of "World::build_lists(")
n=$((WARM + STEPS))
read -r step_ss pair_ss pair_c wall_ss build_ss <<<"$(awk -v a="$step_ir" -v b="$pair_ir" -v w="$wall_ir" -v l="$build_ir" -v s="$spheres" -v n="$n" -v c="$contacts" \
  'BEGIN { printf "%.1f %.1f %.1f %.1f %.1f", a / (s * n), b / (s * n), b / (s * n) / (c / 2), w / (s * n), l / (s * n) }')"
echo "callgrind: $spheres spheres, $n steps, contacts/sphere $contacts"
echo "  Ir per sphere-step: World::step $step_ss | pair_forces $pair_ss ($pair_c per contact) | wall_forces $wall_ss | build_lists $build_ss"
if [ "${1:-}" = --update ]; then
  printf 'step_ir_per_sphere_step %s\npair_ir_per_sphere_step %s\n# %s, valgrind %s, %s steps of the 20k peer bed\n' \
    "$step_ss" "$pair_ss" "$(date -u +%F)" "$(valgrind --version)" "$n" >"$BASE"
  echo "baseline written: $BASE"
  exit 0
fi
[ -f "$BASE" ] || { echo "callgrind-guard: no baseline ($BASE); run with --update" >&2; exit 2; }
fail=0
for key in step pair; do
  ref=$(awk -v k="${key}_ir_per_sphere_step" '$1 == k { print $2 }' "$BASE")
  cur=$([ $key = step ] && echo "$step_ss" || echo "$pair_ss")
  verdict=$(awk -v c="$cur" -v r="$ref" -v t="$TOL" 'BEGIN { d = 100 * (c - r) / r; printf "%+.2f%% %s", d, (d > t ? "REGRESSION" : "ok") }')
  echo "  $key: $cur vs baseline $ref: $verdict"
  case $verdict in *REGRESSION*) fail=1 ;; esac
done
exit $fail
