# Sweep service tests: the database and the job state machine on real SQLite files (fast), the worker
# daemon's signal handling against an in-process broker, and integration/fault tests that start real
# soilsweep scheduler and worker processes on loopback (short heartbeats and leases, a few minutes).
add_executable(test_service_units
  test_db.cpp
  test_job_book.cpp
  test_daemon.cpp
)
target_link_libraries(test_service_units PRIVATE soilsweep_scheduler soilsweep_worker soilsweep_db soilsweep_spec
                      soilsweep_flags GTest::gtest_main SQLite::SQLite3 spdlog::spdlog)
target_compile_definitions(test_service_units PRIVATE ${SOILSWEEP_TEST_DEFS})
gtest_discover_tests(test_service_units DISCOVERY_TIMEOUT 60 PROPERTIES LABELS service ${SOILSWEEP_TIMING_LOCK})

add_executable(test_service_processes
  test_service.cpp
  test_faults.cpp
  test_resume.cpp
)
target_link_libraries(test_service_processes PRIVATE soilsweep_scheduler soilsweep_worker soilsweep_db
                      soilsweep_spec soilsweep_flags GTest::gtest_main spdlog::spdlog nlohmann_json::nlohmann_json)
target_compile_definitions(test_service_processes PRIVATE ${SOILSWEEP_TEST_DEFS})
add_dependencies(test_service_processes soilsweep)
gtest_discover_tests(test_service_processes DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "service;integration" TIMEOUT 180
                     ${SOILSWEEP_TIMING_LOCK})
