# fitting/: laws and fits against known parameters, measured-data reading, matching, interval
# coverage, the trend and claim rules of the paper reproduction, and the effect detectors of
# diagnosis on planted effects in seeded synthetic data.
add_executable(fitting_tests
  bernstein_test.cpp
  bekker_test.cpp
  measured_test.cpp
  laws_test.cpp
  match_test.cpp
  coverage_test.cpp
  trends_test.cpp
  diagnose_detectors_test.cpp
  surrogate_test.cpp
)
target_link_libraries(fitting_tests PRIVATE soilsweep_fitting soilsweep_diagnose diagnose_synth soilsweep_flags
                      GTest::gtest_main)
target_compile_definitions(fitting_tests PRIVATE ${SOILSWEEP_TEST_DEFS})
gtest_discover_tests(fitting_tests DISCOVERY_TIMEOUT 60)

# Detection and false-positive rates over many seeds (the numbers in docs/diagnosis.md).
add_executable(diagnose_study diagnose_study_test.cpp)
target_link_libraries(diagnose_study PRIVATE diagnose_synth soilsweep_diagnose soilsweep_flags GTest::gtest_main)
target_compile_definitions(diagnose_study PRIVATE ${SOILSWEEP_TEST_DEFS})
gtest_discover_tests(diagnose_study DISCOVERY_TIMEOUT 60 PROPERTIES LABELS long)
