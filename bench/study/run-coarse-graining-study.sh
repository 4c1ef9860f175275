#!/usr/bin/env bash
# Coarse-graining validation (issue 16 item 5, PHYSICS.md 13.1): runs
# sweeps/study/coarse-graining.textproto (s = 1..3 x f0 0 / -60 N x pre-compression 0 / 0.15 m x 3 seeds
# on a 0.6 m box, 0.4 m bed, 0.2 m plate) and the porosity-step series (f0 = 0 .. -60 N at s = 1 and at
# the chosen s, sweeps/study/porosity-step.textproto) and the cohesive half again with the deposition at
# the fine bed's Bond number (sweeps/study/coarse-graining-bond.textproto) through the real service into one database, then
# prints the table (bench/study/coarse_graining_table.py; docs/coarse-graining.md holds its output).
#   bench/study/run-coarse-graining-study.sh [DB] [BIN]   (defaults: data/coarse-graining.db, build/cli/soilsweep)
# Cost on 2 cores (2026-12-16, 2 workers x 1 thread): see docs/coarse-graining.md.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
db=${1:-$here/data/coarse-graining.db}
bin=${2:-$here/build/cli/soilsweep}
beds=$(mktemp -d "${TMPDIR:-/tmp}/soilsweep-cg-beds.XXXXXX")
trap 'rm -rf "$beds"' EXIT
for s in coarse-graining porosity-step coarse-graining-bond; do
  echo "== study-$s ($(date -u +%H:%M:%S) UTC)"
  start=$(date +%s)
  # a sweep with failed jobs exits 1; the study goes on (the failures are part of its result)
  "$bin" sweep "$here/sweeps/study/$s.textproto" --db "$db" --workers 2 --threads 1 --bed-cache "$beds" ||
    echo "study-$s: some jobs failed (exit $?)"
  echo "== study-$s: $(( $(date +%s) - start )) s wall on $(nproc) cores"
done
python3 "$here/bench/study/coarse_graining_table.py" "$db" "$bin"
