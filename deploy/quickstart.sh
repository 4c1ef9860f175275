#!/usr/bin/env bash
# The README's two quick-start commands (and CI, through .ci/run) go through this one script:
#   deploy/quickstart.sh sweep   install deps, build, run the main job (a small local sweep)
#   deploy/quickstart.sh test    install deps, build, run the whole test suite (ctest -LE long)
# Environment: BUILD_DIR (default build), JOBS (default: number of cores).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
mode=${1:-}
case "$mode" in sweep|test) ;; *) echo "usage: deploy/quickstart.sh sweep|test" >&2; exit 2 ;; esac

# The test mode also installs Slurm: the Slurm test (ctest label slurm) runs the deploy/slurm scripts
# on a one-node cluster it starts itself.
deps_args=()
[ "$mode" = test ] && deps_args=(--with-slurm)
if [ "$(id -u)" -eq 0 ]; then
  deploy/install-deps.sh "${deps_args[@]}"
elif command -v sudo >/dev/null 2>&1; then
  sudo deploy/install-deps.sh "${deps_args[@]}"
else
  echo "quickstart.sh: need root (or sudo) to install the Debian packages; run deploy/install-deps.sh as root" >&2
  exit 1
fi

BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR" -j "$JOBS"

case "$mode" in
  sweep)
    "$BUILD_DIR/cli/soilsweep" sweep sweeps/quick.textproto --workers 2 --db soils.db
    "$BUILD_DIR/cli/soilsweep" query --db soils.db
    ;;
  test)
    cd "$BUILD_DIR"
    ctest --output-on-failure -j "$JOBS" -LE long --timeout 900
    ;;
esac
