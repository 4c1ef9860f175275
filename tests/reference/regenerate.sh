#!/usr/bin/env bash
# Regenerates the stored engine reference values (tests/reference/<engine version>/) from the current
# build. Run it only for a deliberate change of results, in the same commit that bumps
# dem::engine_version() (dem/src/bevameter.cpp); then commit the new folder (and remove the old one
# once no branch needs it). Usage, from the repository root:
#   tests/reference/regenerate.sh [build-dir]        (default build/)
set -euo pipefail
build=${1:-build}
cmake --build "$build" --target test_dem -j2
SOILSWEEP_UPDATE_REFERENCE=1 "$build/tests/dem/test_dem" --gtest_filter='Reference.*'
git status --short tests/reference
