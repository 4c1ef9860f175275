# Integration and fault tests of the sweep service: real soilsweep scheduler and worker processes on
# loopback (short heartbeats and leases, a few minutes): end to end, kill -9, restarts, garbage on the
# socket, resume.
add_executable(integration_tests service_test.cpp faults_test.cpp resume_test.cpp)
target_link_libraries(integration_tests PRIVATE soilsweep_scheduler soilsweep_worker soilsweep_db soilsweep_spec
                      soilsweep_flags GTest::gtest_main spdlog::spdlog nlohmann_json::nlohmann_json)
target_compile_definitions(integration_tests PRIVATE ${SOILSWEEP_TEST_DEFS})
add_dependencies(integration_tests soilsweep)
gtest_discover_tests(integration_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "service;integration" TIMEOUT 180
                     ${SOILSWEEP_TIMING_LOCK})

# `soilsweep calibrate` end to end on tiny DEM beds through the embedded and a running scheduler
# (about 1-2 min on 2 cores).
add_executable(calibrate_e2e calibrate_e2e_test.cpp)
target_link_libraries(calibrate_e2e PRIVATE soilsweep_flags GTest::gtest_main nlohmann_json::nlohmann_json SQLite::SQLite3)
target_compile_definitions(calibrate_e2e PRIVATE ${SOILSWEEP_TEST_DEFS})
add_dependencies(calibrate_e2e soilsweep)
gtest_discover_tests(calibrate_e2e DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "service;integration" TIMEOUT 600
                     ${SOILSWEEP_TIMING_LOCK})
