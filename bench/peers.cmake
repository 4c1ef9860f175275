# Peer comparison (bench/compare-peers.sh, bench/README.md "Peers"): soilsweep's side of the runs,
# and the speed-up study of bench/study/.
add_executable(peer_bench ${CMAKE_CURRENT_LIST_DIR}/peer_bench.cpp)
target_link_libraries(peer_bench PRIVATE soilsweep_dem soilsweep_flags spdlog::spdlog)
