# soilsweep bench module (see docs/DESIGN.md): DEM throughput benchmark (bench/README.md).
add_executable(dem_bench dem_bench.cpp)
target_link_libraries(dem_bench PRIVATE soilsweep_dem soilsweep_simconfig soilsweep_spec soilsweep_flags spdlog::spdlog)
target_compile_definitions(dem_bench PRIVATE SOILSWEEP_SHARED_DIR="${PROJECT_SOURCE_DIR}/data/shared"
                           SOILSWEEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
include(${CMAKE_CURRENT_SOURCE_DIR}/peers.cmake)

# CURVE cost per job's traffic and per connection (deploy issue; bench/multihost_throughput.sh runs the
# whole service on 3 loopback "nodes").
add_executable(curve_bench curve_bench.cpp)
target_link_libraries(curve_bench PRIVATE soilsweep_scheduler soilsweep_transport soilsweep_flags spdlog::spdlog
                      benchmark::benchmark)

# Service: scheduler overhead per job and jobs/s with 8 workers (bench/service/).
add_subdirectory(service)

# Bed reuse of a finished sweep from its database (issue 8 item 4; bench/README.md "Bed reuse").
add_executable(reuse_report reuse_report.cpp)
target_link_libraries(reuse_report PRIVATE soilsweep_db soilsweep_proto soilsweep_flags)

# Coverage of the measured-curve fits (issue 19, docs/fitting.md "Coverage"): bias and 95% interval
# coverage of n and ln k on synthetic field-instrument files from the published soils.
add_executable(fit_coverage fit_coverage.cpp)
target_include_directories(fit_coverage PRIVATE ${PROJECT_SOURCE_DIR}/tests/fitting)
target_link_libraries(fit_coverage PRIVATE soilsweep_fitting soilsweep_flags)
target_compile_definitions(fit_coverage PRIVATE SOILSWEEP_SHARED_DIR="${PROJECT_SOURCE_DIR}/data/shared")

# What one paper-fidelity job costs on this machine (issue 22 item 6; bench/README.md "paper-job").
add_executable(paper_job paper_job.cpp)
target_link_libraries(paper_job PRIVATE soilsweep_dem soilsweep_simconfig soilsweep_spec soilsweep_fitting
                      soilsweep_worker soilsweep_flags spdlog::spdlog nlohmann_json::nlohmann_json)
target_compile_definitions(paper_job PRIVATE SOILSWEEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Calibration against the full grid (docs/calibration.md "Benchmark"; bench/README.md "calibrate-replay"):
# the stored paper-coarse grid replayed as the simulator of analysis/calibrate.hpp's search.
add_executable(calibrate_replay calibrate_replay.cpp)
target_link_libraries(calibrate_replay PRIVATE soilsweep_analysis soilsweep_scheduler soilsweep_flags)
target_compile_definitions(calibrate_replay PRIVATE SOILSWEEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SOILSWEEP_SHARED_DIR="${PROJECT_SOURCE_DIR}/data/shared")

# Cache-line transfer time between two cores (bench/README.md "Two vCPUs of unequal speed").
find_package(Threads REQUIRED)
add_executable(core_latency core_latency.cpp)
target_link_libraries(core_latency PRIVATE Threads::Threads soilsweep_flags)
