# bench/'s plumbing (issue 8): LAMMPS-format bed files. Speed itself is measured in bench/, never here.
add_executable(bench_tests lammps_data_test.cpp)
target_link_libraries(bench_tests PRIVATE soilsweep_dem soilsweep_flags GTest::gtest_main)
target_compile_definitions(bench_tests PRIVATE ${SOILSWEEP_TEST_DEFS})
gtest_discover_tests(bench_tests DISCOVERY_TIMEOUT 60)
