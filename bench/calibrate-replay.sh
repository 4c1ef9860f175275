#!/usr/bin/env bash
# Calibration against the full grid (docs/calibration.md "Benchmark: calibration against the full
# grid"): builds bench/calibrate_replay and runs it on the stored paper-coarse grid. Prints the
# Markdown tables of that section (10 % of the grid's runs, then no budget), the summary lines, the
# machine and the wall time on stdout; one progress line per target on stderr. Arguments are passed
# to the binary (e.g. --slots 2, --tolerance 0, --dump: see `calibrate_replay --help`).
# Nothing is simulated: the stored engine-1.1 results are replayed (`soilsweep calibrate` runs the DEM).
# Usage: bench/calibrate-replay.sh [ARGS...]     (BUILD=build-dir, default build)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$root/build}
[ -f "$build/CMakeCache.txt" ] || cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >&2
cmake --build "$build" --target calibrate_replay -j2 >&2
exec "$build/bench/calibrate_replay" "$@"
