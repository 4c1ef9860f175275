# cli/: the commands as real processes (exit codes and one-line errors of spec/sweep, the fit/match/plot
# commands on real files and a real database; export-soil with the LIGGGHTS binary running its fragment).
add_executable(cli_tests spec_command_test.cpp fit_commands_test.cpp export_soil_test.cpp)
target_link_libraries(cli_tests PRIVATE soilsweep_fitting soilsweep_db soilsweep_spec soilsweep_scheduler soilsweep_dem
                      soilsweep_flags GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_compile_definitions(cli_tests PRIVATE ${SOILSWEEP_TEST_DEFS})
add_dependencies(cli_tests soilsweep)
gtest_discover_tests(cli_tests DISCOVERY_TIMEOUT 60)
