#!/usr/bin/env bash
# Fidelity study of the paper-coarse preset (issue 9 item 1): runs sweeps/fidelity/*.textproto
# (4 grid points each; reference = paper-coarse as it is, then one coarsening put back to the paper's
# value per file: plate speed, container, grain size) through the real service into one database.
#   bench/study/run-fidelity-study.sh [DB] [BIN]     (defaults: data/fidelity.db, build/cli/soilsweep)
# Then: soilsweep reproduce --db data/paper-coarse.db --fidelity-db DB ... (docs/reproduction.md).
# Cost on 2 cores (2026-12-14): reference ~1 min, speed ~2.5 min, container ~2 min, grains (radius
# 0.0125 m) ~8 min until its beds stop on the overlap guard, grains-0.0167 and grains-0.02 a few min.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
db=${1:-$here/data/fidelity.db}
bin=${2:-$here/build/cli/soilsweep}
beds=$(mktemp -d "${TMPDIR:-/tmp}/soilsweep-fidelity-beds.XXXXXX")
trap 'rm -rf "$beds"' EXIT
for s in reference speed container grains grains-0.0167 grains-0.02; do
  echo "== fidelity-$s ($(date -u +%H:%M:%S) UTC)"
  # a sweep with failed jobs exits 1; the study goes on (the failures are part of its result)
  "$bin" sweep "$here/sweeps/fidelity/$s.textproto" --db "$db" --workers 2 --threads 1 --bed-cache "$beds" ||
    echo "fidelity-$s: some jobs failed (exit $?)"
done
"$bin" query --db "$db"
