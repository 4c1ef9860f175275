# tests for the paper reproduction (issue 9): the trend and claim rules on planted grids, and
# `soilsweep reproduce` as a real process on a real SQLite database written through db/.
add_executable(reproduce_tests
  test_trends.cpp
  test_command.cpp
)
target_link_libraries(reproduce_tests PRIVATE soilsweep_fitting soilsweep_db soilsweep_spec soilsweep_flags
                      GTest::gtest_main)
target_compile_definitions(reproduce_tests PRIVATE ${SOILSWEEP_TEST_DEFS})
add_dependencies(reproduce_tests soilsweep)
gtest_discover_tests(reproduce_tests DISCOVERY_TIMEOUT 60)
