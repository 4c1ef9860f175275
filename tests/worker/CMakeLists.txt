# worker/: the job result built from an engine run, and the daemon's signal handling against an
# in-process broker.
add_executable(worker_tests job_result_test.cpp daemon_test.cpp)
target_link_libraries(worker_tests PRIVATE soilsweep_worker soilsweep_scheduler soilsweep_db soilsweep_spec soilsweep_flags
                      GTest::gtest_main SQLite::SQLite3 spdlog::spdlog)
target_compile_definitions(worker_tests PRIVATE ${SOILSWEEP_TEST_DEFS})
gtest_discover_tests(worker_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS service ${SOILSWEEP_TIMING_LOCK})
