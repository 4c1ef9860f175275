# tests for the peer-comparison plumbing (issue 8): LAMMPS-format bed files. Speed itself is measured
# in bench/, never here.
add_executable(test_perf lammps_data_test.cpp)
target_link_libraries(test_perf PRIVATE soilsweep_dem soilsweep_flags GTest::gtest_main)
target_compile_definitions(test_perf PRIVATE ${SOILSWEEP_TEST_DEFS})
gtest_discover_tests(test_perf DISCOVERY_TIMEOUT 60)
