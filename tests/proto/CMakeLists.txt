# The spec library (proto/spec): parsing, --set, validation against the ranges table, canonical keys.
add_executable(proto_tests spec_test.cpp ranges_test.cpp)
target_link_libraries(proto_tests PRIVATE soilsweep_flags soilsweep_spec soilsweep_dem soilsweep_simconfig GTest::gtest_main)
target_compile_definitions(proto_tests PRIVATE ${SOILSWEEP_TEST_DEFS})
gtest_discover_tests(proto_tests DISCOVERY_TIMEOUT 60)
