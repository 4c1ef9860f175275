# worker/: the job result the worker builds from an engine run.
add_executable(worker_tests job_result_test.cpp)
target_link_libraries(worker_tests PRIVATE soilsweep_worker soilsweep_db soilsweep_flags GTest::gtest_main SQLite::SQLite3)
target_compile_definitions(worker_tests PRIVATE ${SOILSWEEP_TEST_DEFS})
gtest_discover_tests(worker_tests DISCOVERY_TIMEOUT 60)
