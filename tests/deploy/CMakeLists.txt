# Deployment: transport security (CURVE/ZAP on real sockets), keygen/health/backup commands, the
# deploy/ files (bash -n, YAML parse, one binary path everywhere), and the multi-host test.
add_executable(deploy_tests
  curve_auth_test.cpp
  deploy_files_test.cpp
  backup_test.cpp
  multihost_test.cpp
)
target_link_libraries(deploy_tests PRIVATE soilsweep_flags soilsweep_scheduler soilsweep_curve_keys
                      SQLite::SQLite3 GTest::gtest_main)
target_compile_definitions(deploy_tests PRIVATE ${SOILSWEEP_TEST_DEFS})
add_dependencies(deploy_tests soilsweep)
gtest_discover_tests(deploy_tests DISCOVERY_TIMEOUT 60 PROPERTIES ${SOILSWEEP_TIMING_LOCK})
