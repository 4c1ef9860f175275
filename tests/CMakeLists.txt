# GoogleTest suites mirroring the folders. Labels: `long` = studies that CI does not run.
include(GoogleTest)
# Path of the built CLI and the source tree, for tests that start real processes.
set(SOILSWEEP_TEST_DEFS
  SOILSWEEP_BIN="$<TARGET_FILE:soilsweep>"
  SOILSWEEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SOILSWEEP_SHARED_DIR="${PROJECT_SOURCE_DIR}/data/shared")
add_subdirectory(spec)
add_subdirectory(dem)
add_subdirectory(fitting)
add_subdirectory(service)
add_subdirectory(diagnose)
add_subdirectory(deploy)
add_subdirectory(perf)
add_subdirectory(reproduce)
