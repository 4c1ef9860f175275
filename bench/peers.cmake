# Peer comparison (bench/compare-peers.sh, bench/README.md "Peers"): soilsweep's side of the runs,
# and the speed-up study of bench/study/.
add_executable(peer_bench ${CMAKE_CURRENT_LIST_DIR}/peer_bench.cpp)
target_link_libraries(peer_bench PRIVATE soilsweep_dem soilsweep_flags spdlog::spdlog)

add_executable(speedup_study ${CMAKE_CURRENT_LIST_DIR}/study/speedup_study.cpp)
target_link_libraries(speedup_study PRIVATE soilsweep_dem soilsweep_simconfig soilsweep_spec soilsweep_fitting soilsweep_flags
                      spdlog::spdlog)
target_compile_definitions(speedup_study PRIVATE SOILSWEEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
