# Deployment: transport security (CURVE/ZAP on real sockets), keygen/health/backup commands, the
# deploy/ files (bash -n, YAML parse, one binary path everywhere), and the multi-host test.
add_executable(deploy_tests
  curve_auth_test.cpp
  deploy_files_test.cpp
  backup_test.cpp
  multihost_test.cpp
)
target_link_libraries(deploy_tests PRIVATE soilsweep_flags soilsweep_scheduler soilsweep_transport
                      SQLite::SQLite3 GTest::gtest_main)
target_compile_definitions(deploy_tests PRIVATE ${SOILSWEEP_TEST_DEFS})
add_dependencies(deploy_tests soilsweep)
gtest_discover_tests(deploy_tests DISCOVERY_TIMEOUT 60 PROPERTIES ${SOILSWEEP_TIMING_LOCK})

# Both deploy/slurm forms on a real one-node Slurm started by the test (drain, time limit, cancelled
# and killed workers, a cancelled host task). Needs root (slurmd); installs slurm-wlm and munge through
# deploy/install-deps.sh --with-slurm when they are missing; exit 77 = skipped (not root).
add_test(NAME slurm_forms
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:soilsweep> ${PROJECT_SOURCE_DIR})
# In CI (label `slurm`; `ctest -L slurm` runs it alone). Session 6 labelled it long after 2 failures
# in 4 runs on two timing assumptions: the resumed sweep of A always has two jobs left (it may have
# one), and the array C still has work when its last fault comes (8 jobs could end first). Since then
# A kills whichever worker holds a lease and C runs 16 jobs: 4 of 4 passes (90-94 s) beside the
# coarse-graining study on both cores. The heartbeat-timing lock keeps it off the other
# timing-sensitive tests.
set_tests_properties(slurm_forms PROPERTIES LABELS slurm TIMEOUT 600 SKIP_RETURN_CODE 77
                     RESOURCE_LOCK "slurm;heartbeat_timing")
