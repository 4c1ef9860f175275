# Shared test helpers: the seeded synthetic measured-data generator (used by fitting/ and analysis/).
add_library(diagnose_synth STATIC synth.cpp)
target_link_libraries(diagnose_synth PUBLIC soilsweep_diagnose PRIVATE soilsweep_flags)
target_compile_definitions(diagnose_synth PRIVATE ${SOILSWEEP_TEST_DEFS})
