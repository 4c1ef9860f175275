# tests for dem: the verification cases of `soilsweep verify`, engine invariants, the run command.
add_executable(test_dem
  verify_test.cpp
  world_test.cpp
  run_test.cpp
  bed_reuse_test.cpp
  procedure_test.cpp
  reference_test.cpp
  batched_test.cpp
  precision_test.cpp
)
target_link_libraries(test_dem PRIVATE soilsweep_dem soilsweep_simconfig soilsweep_spec soilsweep_flags
                      GTest::gtest_main)
target_compile_definitions(test_dem PRIVATE ${SOILSWEEP_TEST_DEFS})
add_dependencies(test_dem soilsweep)
gtest_discover_tests(test_dem DISCOVERY_TIMEOUT 60)
