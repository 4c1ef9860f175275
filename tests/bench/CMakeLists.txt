# bench/'s plumbing (issue 8): LAMMPS-format bed files. Speed itself is measured in bench/, never here.
add_executable(bench_tests lammps_data_test.cpp)
target_link_libraries(bench_tests PRIVATE soilsweep_dem soilsweep_flags GTest::gtest_main)
target_compile_definitions(bench_tests PRIVATE ${SOILSWEEP_TEST_DEFS})
gtest_discover_tests(bench_tests DISCOVERY_TIMEOUT 60)

# bench/calibrate_replay's plumbing (not its numbers): on 4 targets at 10 % of the grid, the replayed
# search's misfits equal the grid's for every soil it evaluates, and a stored soil's own curves are
# matched by that soil alone at misfit 0 (exit 1 and an ERROR line otherwise). About 3 s.
if(SOILSWEEP_BUILD_BENCH)
  add_test(NAME calibrate_replay_smoke
           COMMAND $<TARGET_FILE:calibrate_replay> --budgets 10% --max-targets 4 --no-roughness)
  set_tests_properties(calibrate_replay_smoke PROPERTIES TIMEOUT 60 FAIL_REGULAR_EXPRESSION "ERROR|calibrate_replay:")
endif()
