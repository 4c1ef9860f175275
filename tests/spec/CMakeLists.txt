# Spec parsing, --set, axis expansion, validation errors and the ranges table, canonical keys; and the
# CLI's exit codes.
add_executable(spec_tests spec_test.cpp ranges_test.cpp expand_test.cpp cli_spec_test.cpp)
target_link_libraries(spec_tests PRIVATE soilsweep_flags soilsweep_spec soilsweep_scheduler soilsweep_dem soilsweep_simconfig GTest::gtest_main)
target_compile_definitions(spec_tests PRIVATE ${SOILSWEEP_TEST_DEFS})
add_dependencies(spec_tests soilsweep)
gtest_discover_tests(spec_tests DISCOVERY_TIMEOUT 60)
