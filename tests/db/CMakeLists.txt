# db/: schema, migrations and typed reads and writes on real SQLite files.
add_executable(db_tests database_test.cpp)
target_link_libraries(db_tests PRIVATE soilsweep_db soilsweep_scheduler soilsweep_spec soilsweep_flags GTest::gtest_main
                      SQLite::SQLite3 spdlog::spdlog)
target_compile_definitions(db_tests PRIVATE ${SOILSWEEP_TEST_DEFS})
gtest_discover_tests(db_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS service ${SOILSWEEP_TIMING_LOCK})
