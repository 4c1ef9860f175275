# tests for fitting
add_executable(fitting_tests
  test_bernstein.cpp
  test_bekker.cpp
  test_measured.cpp
  test_laws.cpp
  test_match.cpp
  test_coverage.cpp
)
target_link_libraries(fitting_tests PRIVATE soilsweep_fitting soilsweep_flags GTest::gtest_main)
target_compile_definitions(fitting_tests PRIVATE ${SOILSWEEP_TEST_DEFS})
gtest_discover_tests(fitting_tests DISCOVERY_TIMEOUT 60)

# The fit/match/plot commands as real processes (needs the soilsweep binary and db/).
add_executable(fitting_command_tests
  test_commands.cpp
)
target_link_libraries(fitting_command_tests PRIVATE soilsweep_fitting soilsweep_db soilsweep_flags GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_compile_definitions(fitting_command_tests PRIVATE ${SOILSWEEP_TEST_DEFS})
add_dependencies(fitting_command_tests soilsweep)
gtest_discover_tests(fitting_command_tests DISCOVERY_TIMEOUT 60)
