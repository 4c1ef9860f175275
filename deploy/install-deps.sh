#!/usr/bin/env bash
# Installs every build and run dependency of soilsweep from Debian 12 packages. Idempotent.
#   deploy/install-deps.sh               build, run and test dependencies
#   deploy/install-deps.sh --with-slurm  also slurm-wlm and munge, for the Slurm test
#                                        (tests/deploy/slurm_test.sh; it starts its own daemons)
set -euo pipefail
with_slurm=
for arg in "$@"; do
  case $arg in
    --with-slurm) with_slurm=1 ;;
    *) echo "install-deps.sh: unknown option '$arg' (known: --with-slurm)" >&2; exit 2 ;;
  esac
done
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps.sh: must run as root (try: sudo $0)" >&2
  exit 1
fi
PACKAGES=(
  build-essential cmake pkg-config git
  libzmq3-dev cppzmq-dev          # ZeroMQ + cppzmq
  libsqlite3-dev sqlite3          # SQLite
  libeigen3-dev                   # Eigen (incl. unsupported/LevenbergMarquardt)
  libprotobuf-dev protobuf-compiler
  libspdlog-dev                   # spdlog (+ fmt)
  libgtest-dev                    # GoogleTest
  libbenchmark-dev                # Google Benchmark (bench/)
  libcli11-dev                    # CLI11
  nlohmann-json3-dev              # JSON (every --json output)
  libnlopt-dev libnlopt-cxx-dev   # NLopt (calibrate: the surrogate's likelihood)
  gnuplot-nox                     # soilsweep plot
  liggghts                        # export-soil's acceptance test (runs the exported LIGGGHTS fragment)
  python3-yaml                    # manifest checks in the tests
  systemd                         # systemd-analyze verify of deploy/systemd in the tests
)
if [ -n "$with_slurm" ]; then
  PACKAGES+=(slurm-wlm munge iproute2 procps)   # slurmctld/slurmd/srun, its authentication, ss, pgrep
fi
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi
echo "install-deps.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y --no-install-recommends "${missing[@]}"
