# analysis/ through its own API (the RunService seam, errors as values).
add_executable(analysis_tests run_service_test.cpp)
target_link_libraries(analysis_tests PRIVATE soilsweep_analysis diagnose_synth soilsweep_flags GTest::gtest_main)
target_compile_definitions(analysis_tests PRIVATE ${SOILSWEEP_TEST_DEFS})
gtest_discover_tests(analysis_tests DISCOVERY_TIMEOUT 60)
