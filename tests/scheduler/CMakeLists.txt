# scheduler/: sweep expansion and the job state machine on real SQLite files; the results request
# against an in-process broker (real ZeroMQ on loopback).
add_executable(scheduler_tests expand_test.cpp job_book_test.cpp results_request_test.cpp)
target_link_libraries(scheduler_tests PRIVATE soilsweep_scheduler soilsweep_db soilsweep_spec soilsweep_flags
                      GTest::gtest_main SQLite::SQLite3 spdlog::spdlog)
target_compile_definitions(scheduler_tests PRIVATE ${SOILSWEEP_TEST_DEFS})
gtest_discover_tests(scheduler_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS service ${SOILSWEEP_TIMING_LOCK})
