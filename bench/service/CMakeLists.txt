# Sweep-service benchmark: scheduler overhead per job and jobs/s with 8 workers on loopback, with real
# but minimal DEM jobs (the tiny preset cut to a very small, very short run). Not a timed test.
add_executable(bench_service bench_service.cpp)
target_link_libraries(bench_service PRIVATE soilsweep_scheduler soilsweep_worker soilsweep_db soilsweep_spec
                      soilsweep_flags spdlog::spdlog)
target_compile_definitions(bench_service PRIVATE SOILSWEEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
