#!/usr/bin/env bash
# LSMK against a homogeneous `tiny` database with a pre-compression axis and replicates (issue 7,
# session 5): friction 0.2/0.6 x pull-off 0/-60 N x pre-compression 0/0.02/0.04 m x the measured
# plates 0.04/0.045 m x seeds 1-3 (72 jobs, real service), then
# `soilsweep diagnose shared/data/bevameter-frankiezoo/lsmk.csv --db --extend local` (the report is
# written to OUT/lsmk-extend.md and OUT/lsmk-extend.json).
#   [SETTLE=1] bench/study/run-lsmk-study.sh [OUT] [BIN]   (defaults: a temp dir, build/cli/soilsweep)
# SETTLE=1 sets bed.settle_after_compression (docs/reproduction-findings.md 6) in every soil; engine 1.2
# ignores it (every stage ends at rest), so SETTLE only matters for engine 1.1 binaries.
# Cost on 2 cores (2026-12-14): the database 79 s (68 of 72 jobs done; the cohesive soil at 0.04 m
# pre-compression trips the overlap guard), the diagnosis with its extension runs ~70 s.
set -uo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-$(mktemp -d "${TMPDIR:-/tmp}/soilsweep-lsmk.XXXXXX")}
bin=${2:-$here/build/cli/soilsweep}
measured=$here/../shared/data/bevameter-frankiezoo/lsmk.csv
mkdir -p "$out"
settle=$([ "${SETTLE:-0}" = 1 ] && echo true || echo false)
cat >"$out/lsmk-tiny.textproto" <<SWEEP
name: "lsmk-tiny"
base_preset: "tiny"
base { bed { settle_after_compression: $settle } bevameter { save_interval_s: 0.0025 duration_s: 0.45 } numerics { rayleigh_fraction: 0.06 } }
axes { path: "material.static_friction" values: ["0.2", "0.6"] }
axes { path: "material.eepa.pull_off_force_n" values: ["0", "-60"] }
axes { path: "bed.precompression_m" values: ["0", "0.02", "0.04"] }
axes { path: "bevameter.diameter_m" values: ["0.04", "0.045"] }
seeds: [1, 2, 3]
SWEEP
"$bin" sweep "$out/lsmk-tiny.textproto" --workers 2 --db "$out/lsmk-tiny.db" --spool "$out/spool" | tail -1
"$bin" diagnose "$measured" --db "$out/lsmk-tiny.db" --extend local --threads 1 --report "$out/lsmk-extend.md" \
  --json >"$out/lsmk-extend.json" 2>"$out/lsmk-extend.log"
"$bin" diagnose "$measured" --db "$out/lsmk-tiny.db" --extend local --threads 1 2>/dev/null |
  grep -v "reused from the database" | sed -n '/^database/,$p'
echo "study directory: $out"
