# GoogleTest suites mirroring the folders. Labels: `long` = studies that CI does not run.
include(GoogleTest)
# Path of the built CLI and the source tree, for tests that start real processes.
set(SOILSWEEP_TEST_DEFS
  SOILSWEEP_BIN="$<TARGET_FILE:soilsweep>"
  SOILSWEEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SOILSWEEP_SHARED_DIR="${PROJECT_SOURCE_DIR}/data/shared")
# Tests whose heartbeats are sub-second and that count attempts exactly hold the resource lock
# `heartbeat_timing`; so do the tests that run DEM jobs on several processes or threads at once (the
# diagnose end to end, the --extend runs, the multi-host test). ctest never runs two holders of
# the lock together, so a DEM run beside it cannot starve a worker's heartbeat past the scheduler's
# liveness (0.1 s x 5 in tests/common/cluster.hpp) and turn one lease into two attempts.
set(SOILSWEEP_TIMING_LOCK RESOURCE_LOCK heartbeat_timing)
# One folder per module of the source tree (proto = the spec library), plus common/ (shared helpers),
# integration/ (the service as real processes) and bench/ (the benchmarks' plumbing).
add_subdirectory(common)
add_subdirectory(proto)
add_subdirectory(dem)
add_subdirectory(fitting)
add_subdirectory(db)
add_subdirectory(scheduler)
add_subdirectory(worker)
add_subdirectory(analysis)
add_subdirectory(cli)
add_subdirectory(integration)
add_subdirectory(deploy)
add_subdirectory(bench)
